"""What ``litmus run`` prints while it runs: one line per test group (a feature's test module) as it completes,
instead of pytest's dots, and any warning in one line at the end instead of pytest's warnings summary.

A pytest plugin that ``litmus run`` loads with ``-p conformance.run_output`` (plain ``pytest --pyargs
conformance.suite`` keeps pytest's own output). It runs where the reports arrive: in the one process, or in
xdist's controller, which hears of every worker's tests and warnings.
"""

from __future__ import annotations

import time
from collections import Counter
from typing import Any

import pytest

_totals: Counter[str] = Counter()  # tests per group, from collection
_done: Counter[str] = Counter()
_outcomes: dict[str, Counter[str]] = {}
_started: dict[str, float] = {}
_warnings: list[str] = []
_counted = False  # the totals are known (one process's collection, or xdist's first worker's)
_config: list[pytest.Config] = []


def group_of(nodeid: str) -> str:
    """``conformance/suite/test_diffuse.py::test_x[...]`` -> ``diffuse``."""
    module = nodeid.split("::", 1)[0].rsplit("/", 1)[-1]
    return module.removesuffix(".py").removeprefix("test_")


def _count(nodeids: list[str]) -> None:
    global _counted
    if _counted:
        return
    _counted = True
    _totals.update(group_of(n) for n in nodeids)


def pytest_collection_finish(session: pytest.Session) -> None:
    if not hasattr(session.config, "workerinput"):  # in one process; xdist's controller collects nothing
        _count([item.nodeid for item in session.items])


@pytest.hookimpl(optionalhook=True)
def pytest_xdist_node_collection_finished(node: Any, ids: list[str]) -> None:
    _count(list(ids))  # every worker collects the same tests


@pytest.hookimpl(wrapper=True)
def pytest_report_teststatus(report: pytest.TestReport, config: pytest.Config) -> Any:
    """pytest's category (the counts of its last line), without the letter or word it would print per test."""
    category, _letter, _word = yield
    return category, "", ""


def pytest_runtest_logstart(nodeid: str, location: Any) -> None:
    _started.setdefault(group_of(nodeid), time.monotonic())


def pytest_runtest_logreport(report: pytest.TestReport) -> None:
    outcome = report.outcome if report.when == "call" or report.outcome != "passed" else ""
    if report.when in ("setup", "teardown") and report.outcome == "failed":
        outcome = "error"
    if outcome:
        _outcomes.setdefault(group_of(report.nodeid), Counter())[outcome] += 1


def pytest_runtest_logfinish(nodeid: str, location: Any) -> None:
    group = group_of(nodeid)
    _done[group] += 1
    if _counted and _done[group] == _totals[group]:
        _group_line(group)


def _group_line(group: str) -> None:
    reporter = _reporter()
    if reporter is None:
        return
    counts = _outcomes.get(group, Counter())
    said = ", ".join(f"{n} {what}" for what, n in sorted(counts.items())) or "nothing judged"
    seconds = time.monotonic() - _started.get(group, time.monotonic())
    reporter.write_line(f"  {group:<36} {said:<40} {seconds:6.1f} s")


def pytest_configure(config: pytest.Config) -> None:
    """A new run (``main`` may run several in one process, as the tests do): nothing counted yet."""
    global _counted
    _config[:] = [config]
    _counted = False
    for state in (_totals, _done, _outcomes, _started):
        state.clear()
    _warnings.clear()


def _reporter() -> Any:
    return _config[0].pluginmanager.getplugin("terminalreporter") if _config else None


@pytest.hookimpl(tryfirst=True)
def pytest_keyboard_interrupt(excinfo: pytest.ExceptionInfo[BaseException]) -> None:
    """A run stopped by a signal must end within seconds: pytest would render every frame of the traceback
    (reading and parsing each frame's source, about a second on a busy machine) only to print the last one."""
    if len(excinfo.traceback) > 1:
        excinfo.traceback = excinfo.traceback[-1:]


def pytest_warning_recorded(warning_message: Any, when: str, nodeid: str, location: Any) -> None:
    message = str(warning_message.message).splitlines()[0] if str(warning_message.message) else ""
    where = f"{warning_message.filename}:{warning_message.lineno}"
    _warnings.append(f"{warning_message.category.__name__}: {message[:160]} ({where})")


def pytest_terminal_summary(terminalreporter: Any) -> None:
    """Every warning a run met, in one line: the most frequent first (a passing run of litmus has none)."""
    if not _warnings:
        return
    common = Counter(_warnings).most_common()
    first, n = common[0]
    more = f"; and {len(_warnings) - n} more of {len(common) - 1} other kind(s)" if len(common) > 1 else ""
    terminalreporter.write_line(f"litmus: {len(_warnings)} warning(s) during the run: {first} x{n}{more}")
