"""Issue 14 with real processes: a run stopped by SIGINT, SIGTERM or SIGHUP says so (exit 128 + N, its report
"interrupted" with the features it never reached), a run killed by SIGKILL leaves no GL worker behind and a
report brought up to date with every record, and two runs never share a report folder."""

from __future__ import annotations

import fcntl
import json
import os
import re
import signal
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SLOW_MESA = "tests.reliability_backends:SlowMesa"
HANGS_LATER = "tests.reliability_backends:HangsLater"

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc; PR_SET_PDEATHSIG")


def start_run(report: Path, backend: str, features: str, *extra: str, slow_s: float = 0.2,
              hang_after: int = 40) -> subprocess.Popen:
    """``litmus run`` as a real process of its own (its output in files beside the report; a HangsLater backend
    marks ``<report>.hanging`` when it starts to hang)."""
    report.parent.mkdir(parents=True, exist_ok=True)
    log = (report.parent / f"{report.name}.log").open("w")
    env = {**os.environ, "LITMUS_TEST_SLOW_S": str(slow_s), "LITMUS_TEST_HANG_MARK": str(hang_mark(report)),
           "LITMUS_TEST_HANG_AFTER": str(hang_after)}
    return subprocess.Popen([sys.executable, "-m", "conformance.commands", "run", "--backend", backend, "--features",
                             features, "--profile", "dev", "--report", str(report), *extra], cwd=ROOT, stdout=log,
                            stderr=subprocess.STDOUT, env=env, preexec_fn=signals_as_from_a_terminal)


def signals_as_from_a_terminal() -> None:
    """SIGINT, SIGTERM and SIGHUP at their defaults in the run, as a shell at a terminal starts a command: a CI
    runner started in the background (``cmd &`` in a script) ignores SIGINT, and a child inherits that; a run
    leaves an ignored signal ignored on purpose (``nohup``), which is not what these tests signal."""
    for signum in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        signal.signal(signum, signal.SIG_DFL)


def hang_mark(report: Path) -> Path:
    return report.parent / f"{report.name}.hanging"


def wait_for(condition, timeout: float, what: str):  # -> the condition's first true value
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = condition()
        if value:
            return value
        time.sleep(0.05)
    raise AssertionError(f"timed out after {timeout} s waiting for {what}")


def alive(pid: int) -> bool:
    """Running (not gone, not a zombie waiting to be reaped)."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (FileNotFoundError, ProcessLookupError, IndexError):
        return False
    return state != "Z"


def workers_of(pid: int) -> list[int]:
    """The GL worker processes whose parent is ``pid``."""
    out = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            ppid = int(stat.read_text().rsplit(")", 1)[1].split()[1])
            cmdline = (stat.parent / "cmdline").read_bytes()
        except (OSError, IndexError, ValueError):
            continue
        if ppid == pid and b"conformance.backends.isolation.worker" in cmdline:
            out.append(int(stat.parent.name))
    return out


def signal_each_when_it_hangs(runs: dict[signal.Signals, subprocess.Popen], tmp_path: Path,
                              watched: dict[signal.Signals, list[int]], processes_of, die_within: float) -> None:
    """Send each run its signal once a GL worker of it hangs, keeping in ``watched`` the processes
    ``processes_of(pid)`` found below it then; wait for the run to end and those processes to die. Whatever
    fails, no run and no watched process is left behind."""
    try:
        for s, proc in runs.items():
            report = tmp_path / s.name
            wait_for(lambda r=report, p=proc: hang_mark(r).exists() or p.poll() is not None, 120,
                     f"a GL worker of the {s.name} run to hang")
            assert proc.poll() is None, (report.parent / f"{report.name}.log").read_text()[-2000:]
            watched[s] = processes_of(proc.pid)
            assert watched[s], f"no GL worker under the {s.name} run"
            proc.send_signal(s)
        for s, proc in runs.items():
            proc.wait(timeout=60)
            wait_for(lambda s=s: not any(alive(w) for w in watched[s]), die_within,
                     f"every watched process of the {s.name} run to end")
    finally:
        for proc in runs.values():
            if proc.poll() is None:
                proc.kill()
        for pid in (w for ws in watched.values() for w in ws if alive(w)):  # a failure must leave no orphan either
            os.kill(pid, signal.SIGKILL)


def descendants_of(pid: int) -> list[int]:
    """Every process below ``pid``: xdist workers, their GL workers, the report watcher."""
    children: dict[int, list[int]] = {}
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            children.setdefault(int(stat.read_text().rsplit(")", 1)[1].split()[1]), []).append(int(stat.parent.name))
        except (OSError, IndexError, ValueError):
            continue
    out, todo = [], [pid]
    while todo:
        below = children.get(todo.pop(), [])
        out += below
        todo += below
    return out


def case_records(report: Path) -> list[dict]:
    records = []
    for line in (report / "results.jsonl").read_text().splitlines():
        try:
            record = json.loads(line)
        except json.JSONDecodeError:  # the torn last line of a killed run
            continue
        if record.get("type") == "case":
            records.append(record)
    return records


def shown_totals(report: Path) -> dict[str, int]:
    """The report's distinct cases by verdict, as its first screen shows them."""
    html = (report / "index.html").read_text()
    return {status: int(n) for status, n in re.findall(r'data-total="([a-z-]+)">(\d+) ', html)}


def recorded_totals(report: Path) -> dict[str, int]:
    return dict(Counter(r["status"] for r in case_records(report) if not r.get("shrinking")))


def lock_free(report: Path) -> bool:
    """No process (the run, its watcher) holds the report folder's lock any more."""
    with (report / ".litmus-run.lock").open("a") as f:
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            return False
        fcntl.flock(f, fcntl.LOCK_UN)
        return True


def test_items1_2_signals_end_runs_cleanly_and_sigkill_leaves_an_up_to_date_report(tmp_path: Path) -> None:
    """Four runs at once, each signalled while its GL worker hangs (busy, reading no pipe, as softpipe spun) after
    some 40 cases: SIGINT, SIGTERM and SIGHUP must end the run cleanly, SIGKILL must still take the worker with it
    and leave a report with every record."""
    signals = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP, signal.SIGKILL)
    features = "ambient_light,ambient_scene,diffuse,emission,specular_exponent"  # run in this order
    runs = {s: start_run(tmp_path / s.name, HANGS_LATER, features, "--probe", "point", "-n", "0") for s in signals}
    workers: dict[signal.Signals, list[int]] = {}
    signal_each_when_it_hangs(runs, tmp_path, workers, workers_of, 10)
    for s, proc in runs.items():
        report = tmp_path / s.name
        if s == signal.SIGKILL:
            assert proc.returncode == -signal.SIGKILL
            wait_for(lambda r=report: lock_free(r), 60, "the killed run's watcher to finish")
        else:
            assert proc.returncode == 128 + s, (report.parent / f"{report.name}.log").read_text()[-2000:]
        meta = json.loads((report / "run.json").read_text())
        html = (report / "index.html").read_text()
        if s == signal.SIGKILL:
            assert meta["state"] == "killed" and 'data-state="killed"' in html
        else:
            assert meta["state"] == "interrupted" and meta["signal"] == s.name
            assert 'data-state="interrupted"' in html and f"interrupted</b> by {s.name}" in html
        unreached = re.search(r'data-not-reached="([^"]*)"', html)  # on the first screen
        assert unreached and "specular_exponent" in unreached.group(1).split(",")
        assert "ambient_light" not in unreached.group(1)
        recorded = recorded_totals(report)
        assert sum(recorded.values()) >= 20 and shown_totals(report) == recorded  # every record, none fewer


def test_item3_two_runs_never_share_a_report_folder(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """The first run is a real process; the second is refused before it runs anything, so it runs here."""
    from conformance.commands import main

    report = tmp_path / "shared"
    again = ["run", "--backend", "oracle", "--features", "diffuse", "--profile", "dev", "--probe", "point",
             "--report", str(report)]
    first = start_run(report, SLOW_MESA, "diffuse", "--probe", "point", slow_s=0.05)
    try:
        wait_for(lambda: (report / "run.json").exists(), 60, "the first run to claim the folder")
        assert main(again) == 2
        err = capsys.readouterr().err
        assert "another litmus run (pid" in err and str(first.pid) in err, err
        assert first.wait(timeout=120) == 0, (tmp_path / "shared.log").read_text()[-2000:]
    finally:
        if first.poll() is None:
            first.kill()
    kept = case_records(report)
    assert kept and all(r["backend"] == SLOW_MESA for r in kept)  # the first run's results, whole
    assert main(again) == 2
    err = capsys.readouterr().err
    assert "holds an earlier run of" in err and "--replace" in err, err
    assert case_records(report) == kept
    again = [sys.executable, "-m", "conformance.commands", *again]
    (report / "features" / "stale.html").parent.mkdir(exist_ok=True)
    (report / "features" / "stale.html").write_text("an earlier run's page")
    replaced = subprocess.run([*again, "--replace"], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert replaced.returncode == 0, replaced.stderr[-2000:]
    assert not (report / "features" / "stale.html").exists()
    assert {r["backend"] for r in case_records(report)} == {"oracle"}


def test_signals_end_a_run_spread_over_xdist_workers_and_leave_no_process(tmp_path: Path) -> None:
    """The default run on two CPUs is two xdist workers, each with a GL worker of its own: SIGTERM ends it like
    one process (128 + 15, report "interrupted"), SIGKILL of the run still takes every process below it."""
    features = "ambient_light,ambient_scene,diffuse,emission,specular_exponent"
    runs = {s: start_run(tmp_path / s.name, HANGS_LATER, features, "--probe", "point", "-n", "2", hang_after=10)
            for s in (signal.SIGTERM, signal.SIGKILL)}
    below: dict[signal.Signals, list[int]] = {}
    signal_each_when_it_hangs(runs, tmp_path, below, descendants_with_gl_workers, 30)
    assert runs[signal.SIGTERM].returncode == 128 + signal.SIGTERM
    assert json.loads((tmp_path / "SIGTERM" / "run.json").read_text())["state"] == "interrupted"
    assert runs[signal.SIGKILL].returncode == -signal.SIGKILL
    wait_for(lambda: lock_free(tmp_path / "SIGKILL"), 60, "the killed run's watcher to finish")
    assert json.loads((tmp_path / "SIGKILL" / "run.json").read_text())["state"] == "killed"


def descendants_with_gl_workers(pid: int) -> list[int]:
    """Every process below ``pid`` if GL workers are among them (below its xdist workers), else none."""
    below = descendants_of(pid)
    return below if any(workers_of(p) for p in below) else []


SHUTDOWN_BOUND_S = 5.0
"""After SIGTERM or SIGINT every process of a run's tree is gone within this, on a machine at load 5."""


@pytest.fixture
def busy_machine():
    """Two busy processes per CPU beside the test (as .ci/load makes them), for as long as the test runs."""
    busy = [subprocess.Popen(["sh", "-c", "while :; do :; done"]) for _ in range(2 * (os.cpu_count() or 1))]
    try:
        yield
    finally:
        for proc in busy:
            proc.kill()
            proc.wait()


@pytest.mark.alone
@pytest.mark.parametrize("how", [("SIGTERM", "2"), ("SIGINT", "2"), ("SIGTERM", "0")],
                         ids=["sigterm-xdist", "sigint-xdist", "sigterm-one-process"])
def test_shutdown_after_a_signal_is_bounded_under_load(tmp_path: Path, busy_machine, how: tuple[str, str]) -> None:
    """A run whose GL workers hang, signalled on a loaded machine: the run, its xdist workers, their GL workers and
    the report watcher are all gone within SHUTDOWN_BOUND_S of the signal, the exit status is 128 + N and the
    report says interrupted."""
    name, workers = how
    s = signal.Signals[f"{name}"]
    report = tmp_path / "run"
    proc = start_run(report, HANGS_LATER, "ambient_light,ambient_scene,diffuse,emission,specular_exponent",
                     "--probe", "point", "-n", workers, hang_after=10)
    tree: list[int] = []
    try:
        wait_for(lambda: hang_mark(report).exists() or proc.poll() is not None, 300, "a GL worker to hang")
        assert proc.poll() is None, (tmp_path / "run.log").read_text()[-2000:]
        tree = wait_for(lambda: [*descendants_of(proc.pid), proc.pid] if (
            workers == "0" or descendants_with_gl_workers(proc.pid)) else [], 60, "the run's whole tree")
        signalled = time.monotonic()
        proc.send_signal(s)
        while any(alive(p) for p in tree) and time.monotonic() - signalled < 60:
            time.sleep(0.02)
        took = time.monotonic() - signalled
        left = [p for p in tree if alive(p)]
    finally:
        for p in [proc.pid, *tree]:
            if alive(p):
                os.kill(p, signal.SIGKILL)
    log = (tmp_path / "run.log").read_text()
    assert not left and took <= SHUTDOWN_BOUND_S, (f"{len(tree)} processes, {len(left)} left, {took:.1f} s",
                                                   log[-2000:])
    assert proc.wait(timeout=10) == 128 + s, log[-2000:]
    meta = json.loads((report / "run.json").read_text())
    assert meta["state"] == "interrupted" and meta["signal"] == name
    assert 'data-state="interrupted"' in (report / "index.html").read_text()
    assert "Traceback" not in log and "Exception ignored" not in log, log[-2000:]
    print(f"\n{name}, -n {workers}, beside {2 * (os.cpu_count() or 1)} busy processes: {len(tree)} processes gone "
          f"in {took:.2f} s")
