"""pytest plugin for the conformance suite: options, hypothesis profiles, one marker per feature, fixtures.

Loaded through the ``pytest11`` entry point; it imports nothing heavy until a suite test asks for the
``litmus`` fixture, so test runs that do not use the suite pay nothing for it.

Options (each also an ini key): ``--backend NAME`` (default osmesa-llvmpipe), ``--probe`` (repeatable:
feedback, point, image; default all), ``--litmus-report DIR`` (results.jsonl written as the run goes).
Profiles: ``--hypothesis-profile dev|ci|thorough|calibrate`` (calibrate: 1000 derandomised examples per test).
"""

from __future__ import annotations

import inspect
import sys
from collections.abc import Iterable, Iterator, MutableSet
from pathlib import Path
from typing import Any

import pytest

from conformance.vocabulary import DEFAULT_BACKEND, FEATURES, PROBES

# Seconds hypothesis may spend shrinking one failure, per profile. Each new lighting state costs a GL
# implementation a shader compile (llvmpipe: tens of milliseconds), so hypothesis's own 300 s would let two
# failing features take most of a CI run; the scene found by then is already short.
SHRINK_SECONDS = {"dev": 30, "ci": 30, "thorough": 300, "calibrate": 60}


def register_profiles() -> None:
    from hypothesis import HealthCheck, Phase, settings

    # no explain phase: on a failure it replays variations of the minimal example to point at source lines,
    # each one a GL round trip, for an explanation the report does not use
    phases = [Phase.explicit, Phase.reuse, Phase.generate, Phase.target, Phase.shrink]
    common: dict[str, Any] = {"deadline": None, "print_blob": True, "phases": phases,
                              "suppress_health_check": [HealthCheck.too_slow, HealthCheck.data_too_large,
                                                        HealthCheck.function_scoped_fixture,
                                                        HealthCheck.filter_too_much]}
    settings.register_profile("dev", max_examples=15, **common)
    settings.register_profile("ci", max_examples=25, derandomize=True, database=None, **common)
    settings.register_profile("thorough", max_examples=250, **common)
    settings.register_profile("calibrate", max_examples=1000, derandomize=True, database=None, **common)


def pytest_addoption(parser: pytest.Parser) -> None:
    register_profiles()  # before hypothesis's own pytest_configure loads --hypothesis-profile
    group = parser.getgroup("litmus", "litmus conformance suite")
    group.addoption("--backend", default=None, help=f"GL implementation to test (default {DEFAULT_BACKEND}); "
                    "a built-in name, package.module:Class, or a litmus.backends entry point")
    group.addoption("--probe", action="append", choices=PROBES, default=None,
                    help="probe(s) to run (repeatable; default: all that apply to each test)")
    group.addoption("--litmus-report", default=None, metavar="DIR",
                    help="directory for results.jsonl (written as the run goes)")
    group.addoption("--litmus-shrink-seconds", type=float, default=None, metavar="S",
                    help="how long hypothesis may shrink one failing test (default per profile: "
                    + ", ".join(f"{k} {v:g} s" for k, v in SHRINK_SECONDS.items()) + ")")
    group.addoption("--litmus-shrink-steps", type=int, default=None, metavar="N",
                    help="at most N successful shrinks of one failing test (hypothesis's default: 500); with a "
                    "derandomised profile the example shrunk to is then the same however fast the machine is")
    group.addoption("--litmus-no-final-report", action="store_true", default=False,
                    help="write no report or summary at the session's end: the caller does (litmus run does)")
    group.addoption("--litmus-expectations", default=None, metavar="FILE",
                    help="known deviations to recognise (default: the built-in file for the backend's name)")
    group.addoption("--litmus-no-expectations", action="store_true", default=False,
                    help="recognise no known deviation: every deviation is a failure")
    group.addoption("--litmus-allow-fixed", action="store_true", default=False,
                    help="a known deviation whose minimal scene now passes is reported, not a failure")
    parser.addini("litmus_backend", "default for --backend", default=DEFAULT_BACKEND)
    parser.addini("litmus_report", "default for --litmus-report", default="")


def pytest_configure(config: pytest.Config) -> None:
    profile = config.getoption("hypothesis_profile", None) or "default"
    from hypothesis.internal.conjecture import engine  # no public setting for this limit exists

    seconds = config.getoption("--litmus-shrink-seconds", None) or SHRINK_SECONDS.get(profile)
    if hasattr(engine, "MAX_SHRINKING_SECONDS") and seconds:
        engine.MAX_SHRINKING_SECONDS = seconds
    steps = config.getoption("--litmus-shrink-steps", None)
    if hasattr(engine, "MAX_SHRINKS") and steps:
        engine.MAX_SHRINKS = steps
    for name, description in FEATURES.items():
        config.addinivalue_line("markers", f"{name}: litmus feature: {description}")


EXPECTATIONS_KEY = pytest.StashKey[Any]()  # the session's Expectations, read once
SUMMARY_KEY = pytest.StashKey[str]()  # the report's summary line, for the terminal summary


def expectations_of(config: pytest.Config):  # -> conformance.deviations.expectations.Expectations
    """The known deviations this session judges with (read once; a bad file is a usage error)."""
    cached = config.stash.get(EXPECTATIONS_KEY, None)
    if cached is None:
        from conformance.deviations.expectations import ExpectationsError, choose_expectations

        backend = _option(config, "--backend", "litmus_backend") or DEFAULT_BACKEND
        try:
            cached = choose_expectations(backend, config.getoption("--litmus-expectations"),
                                         config.getoption("--litmus-no-expectations"))
        except ExpectationsError as exc:
            raise pytest.UsageError(f"--litmus-expectations: {exc}") from None
        config.stash[EXPECTATIONS_KEY] = cached
    return cached


def pytest_generate_tests(metafunc: pytest.Metafunc) -> None:
    """The replay of every known deviation's minimal scene (conformance/suite/test_known_deviations.py), one
    test per deviation, marked with the feature that owns it."""
    if "known_deviation" in metafunc.fixturenames:
        deviations = [d for d in expectations_of(metafunc.config).deviations
                      if d.scene is not None or d.stream is not None]
        metafunc.parametrize("known_deviation", [pytest.param(d, id=d.name, marks=getattr(pytest.mark, d.feature))
                                                 for d in deviations])


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """With no known deviation to replay, the replay test is left out (not skipped: there is nothing to run)."""
    empty = [i for i in items if "known_deviation" in getattr(i, "fixturenames", ())
             and not hasattr(getattr(i, "callspec", None), "params")]
    if empty:
        config.hook.pytest_deselected(items=empty)
        items[:] = [i for i in items if i not in empty]


def _option(config: pytest.Config, name: str, ini: str) -> str | None:
    value = config.getoption(name)
    return value if value is not None else (config.getini(ini) or None)


REPORT_REWRITE_SECONDS = 5.0  # at most one rewrite of the report per this many seconds, so it stays cheap
REPORT_REWRITE_COST = 20.0  # and at most one per 20 times what the last one cost: under 5% of the run
_last_rewrite: dict[str, float] = {}
_last_cost: dict[str, float] = {}
_rewrites: dict[str, float] = {"count": 0, "seconds": 0.0}  # in this process; recorded in the results at its end


def pytest_collection_finish(session: pytest.Session) -> None:
    """Make each test's examples independent of which tests ran before it (see freeze_hypothesis_constants)."""
    freeze_hypothesis_constants()


SCENE_DOMAIN_MODULES = ("conformance.strategies", "conformance.feature_scenes", "conformance.suite", "oracle.scene",
                        "oracle.examples", "oracle.matrices")
"""The modules whose literals define the scenes a test draws: the strategies, the suite's examples and GL's
defaults. Hypothesis mixes literals into its draws; only these are allowed to."""


def freeze_hypothesis_constants() -> bool:
    """Fix the literal constants hypothesis mixes into its draws; True where this hypothesis allows it.

    Hypothesis draws about 5% of its numbers from the literals in the source of every loaded local module.
    Left alone, a derandomised test's examples would then depend on which modules happen to be loaded: the
    command line's, those a test imports lazily (the report, the oracle's fast path), those of the project's
    own tests. Frozen to the literals of SCENE_DOMAIN_MODULES once collection has imported every suite module,
    the examples are the same for any selection of features, however the suite is started, and whatever the
    rest of litmus's code contains. (Private hypothesis API, 6.1xx; without it hypothesis's own rule stays.)

    Each module's literals are read from its source, never from hypothesis's cache of them
    (``.hypothesis/constants``): the cache lists them in another order than the source walk, and hypothesis
    picks a literal by its position, so a checkout's first run would draw other examples than every later one.
    Strings and bytes (whose set order follows the per-process hash seed) are put in sorted order.
    """
    try:
        from hypothesis.internal.conjecture import providers
        from hypothesis.internal.constants_ast import Constants, _constants_from_source
    except ImportError:  # pragma: no cover
        return False
    current = getattr(providers, "_get_local_constants", None)
    if current is None:
        return False
    if getattr(current, "litmus_frozen", False):
        return True
    frozen = Constants()
    for name, module in sorted(sys.modules.items()):
        if module is not None and any(name == p or name.startswith(p + ".") for p in SCENE_DOMAIN_MODULES):
            frozen |= _module_constants(module, _constants_from_source)
    frozen.strings, frozen.bytes = _SortedSet(frozen.strings), _SortedSet(frozen.bytes)

    def frozen_constants():  # -> hypothesis's private Constants
        return frozen

    frozen_constants.litmus_frozen = True  # type: ignore[attr-defined]
    providers._get_local_constants = frozen_constants
    providers.CONSTANTS_CACHE.cache.clear()
    return True


def _module_constants(module: Any, from_source: Any) -> Any:
    """The literals hypothesis finds in ``module``'s source, walked in source order (hypothesis's Constants)."""
    try:
        source = Path(inspect.getsourcefile(module) or "").read_bytes()
        return from_source(source, limit=True)
    except (OSError, TypeError, SyntaxError, RecursionError):
        return from_source(b"", limit=True)


class _SortedSet(MutableSet):
    """A set that iterates in sorted order, whatever the hash seed."""

    def __init__(self, items: Iterable[Any] = ()) -> None:
        self._items = dict.fromkeys(sorted(items))

    def __contains__(self, item: object) -> bool:
        return item in self._items

    def __iter__(self) -> Iterator[Any]:
        return iter(self._items)

    def __len__(self) -> int:
        return len(self._items)

    def add(self, item: Any) -> None:
        self._items = dict.fromkeys(sorted([*self._items, item]))

    def discard(self, item: Any) -> None:
        self._items.pop(item, None)


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_protocol(item: pytest.Item, nextitem: pytest.Item | None):
    """After a suite test, rewrite the HTML report (no charts) when the last rewrite is REPORT_REWRITE_SECONDS old
    (or REPORT_REWRITE_COST times what it cost, whichever is longer; times the number of xdist workers), so the
    report of a run still going, or killed, lags its results by little (a killed ``litmus run``'s watcher then
    brings it up to date)."""
    yield
    if "litmus" not in getattr(item, "fixturenames", ()):
        return
    report_dir = _option(item.config, "--litmus-report", "litmus_report")
    if report_dir and nextitem is not None:  # after the last test, the full report (pytest_sessionfinish)
        import time

        from conformance.report import write_report

        # xdist workers each rewrite the whole report (every worker's results): together, as often as one would
        workers = int(_xdist_worker(item.config).get("workercount", 1))
        wait = workers * max(REPORT_REWRITE_SECONDS, REPORT_REWRITE_COST * _last_cost.get(report_dir, 0.0))
        if time.monotonic() - _last_rewrite.get(report_dir, -1e9) < wait:
            return
        _last_rewrite[report_dir] = time.monotonic()
        try:
            write_report(report_dir, final=False)
            _last_cost[report_dir] = time.monotonic() - _last_rewrite[report_dir]
            _rewrites["count"] += 1
            _rewrites["seconds"] += _last_cost[report_dir]
        except Exception as exc:  # the report must never stop the run it reports on
            import warnings

            warnings.warn(f"litmus: report not rewritten: {type(exc).__name__}: {exc}", pytest.PytestWarning,
                          stacklevel=1)


def _xdist_worker(config: pytest.Config) -> dict[str, Any]:
    """What xdist tells this process, when it is one of xdist's workers (its id, the number of workers); {}
    otherwise. Read from the config, never from PYTEST_XDIST_WORKER: a litmus run started by a process that is
    itself an xdist worker (litmus's own tests under xdist) inherits that variable and is no worker."""
    return dict(getattr(config, "workerinput", None) or {})


def pytest_sessionfinish(session: pytest.Session) -> None:
    """With --litmus-report, the full report at the end, unless --litmus-no-final-report leaves it to the caller
    (``litmus run`` writes it itself, with the run's wall time)."""
    report_dir = _option(session.config, "--litmus-report", "litmus_report")
    if not report_dir or _xdist_worker(session.config) or session.config.getoption("--litmus-no-final-report"):
        return
    from pathlib import Path

    if not any(Path(report_dir).glob("results*.jsonl")):
        return
    from conformance.report import write_report

    try:
        session.config.stash[SUMMARY_KEY] = write_report(report_dir)
    except Exception as exc:
        import warnings

        warnings.warn(f"litmus: report not written: {type(exc).__name__}: {exc}", pytest.PytestWarning, stacklevel=1)


def pytest_terminal_summary(terminalreporter: Any, config: pytest.Config) -> None:
    """The run's summary line (tests, new failures, known deviations, fixed, ambiguous) under pytest's own."""
    line = config.stash.get(SUMMARY_KEY, None)
    if line:
        terminalreporter.write_line(f"litmus: {line}")


@pytest.fixture(scope="session")
def litmus_session(request: pytest.FixtureRequest):  # -> conformance.harness.Session
    from conformance.harness import Session

    config = request.config
    worker = str(_xdist_worker(config).get("workerid", ""))
    session = Session(
        backend_name=_option(config, "--backend", "litmus_backend") or DEFAULT_BACKEND,
        probes=tuple(config.getoption("--probe") or PROBES),
        report_dir=_option(config, "--litmus-report", "litmus_report"),
        worker=worker,
        expectations=expectations_of(config),
        allow_fixed=config.getoption("--litmus-allow-fixed"),
    )
    _sessions.append(session)
    yield session
    _sessions.remove(session)
    if _rewrites["count"]:  # what keeping the report current cost this process, for `litmus run` to say
        session.recorder.write({"type": "report_rewrites", **_rewrites})
    session.close()


@pytest.fixture
def litmus(litmus_session, request: pytest.FixtureRequest):  # -> conformance.harness.Check
    from conformance.harness import Check

    feature = next((m.name for m in request.node.iter_markers() if m.name in FEATURES), "unknown")
    request.node.user_properties.append(("litmus_feature", feature))
    check = Check(litmus_session, feature=feature, test=request.node.nodeid, properties=request.node.user_properties)
    reason = litmus_session.capabilities.feature_reason(feature)
    if reason:  # the API lacks the feature's subject: one unsupported case, and no scene drawn or sent
        check.unsupported_feature(reason)
        pytest.skip(f"unsupported: {reason}")
    return check


_sessions: list = []  # the litmus sessions of this process (at most one), for the per-test records


def pytest_runtest_logreport(report: pytest.TestReport) -> None:
    """One record per suite test and outcome, so the results count tests as well as cases."""
    feature = dict(report.user_properties).get("litmus_feature")
    if not _sessions or feature is None:
        return
    if report.when == "call" or (report.when == "setup" and report.outcome != "passed"):
        _sessions[-1].recorder.write({"type": "test", "nodeid": report.nodeid, "outcome": report.outcome,
                                      "feature": feature})
