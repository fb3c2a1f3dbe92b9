"""Where a conformance run's wall time goes: a pytest plugin that times the run's parts in place.

    pytest -p conformance.measure.run_profile --pyargs conformance.suite --backend osmesa-llvmpipe \\
        --hypothesis-profile ci [-m "diffuse or spot_cutoff"] --litmus-report DIR

(or ``litmus run ... --pytest-args "-p conformance.measure.run_profile"``). At the end it prints, separately for
hypothesis's shrinking phase and the rest (generation, explicit examples, regressions), the seconds spent in:

* probes: the round trip to the backend worker; of which GL: the time the worker's backend itself reported
  (``ProbeResult.elapsed_s``: state calls, draw, readback, shader compiles for each new lighting state);
  the rest is the process boundary (wire format, pipes, the worker's own bookkeeping);
* oracle: ``judge.oracle_shading`` (``shade`` with GL_SPEC bounds);
* judging (``judge_vertices`` / ``judge_image``) and recording (results.jsonl, images, failure text);
* everything else: hypothesis drawing scenes, its engine, the strategies, pytest.

Under pytest-xdist each worker times its own tests and sends its figures to the controller, which prints them
summed (worker-seconds) and worker by worker beside the run's wall time.

Wall-clock timers around each call (no tracing profiler), so the figures are the run's own, give or take
a few microseconds per call.
"""

from __future__ import annotations

import time
from collections import defaultdict
from collections.abc import Callable
from typing import Any

import pytest

_SECONDS: dict[tuple[str, str], float] = defaultdict(float)
_CPU: dict[tuple[str, str], float] = defaultdict(float)  # this process's CPU seconds (the worker's are apart)
_CALLS: dict[tuple[str, str], int] = defaultdict(int)
_PHASE = ["generate"]
_START = [0.0]
_PATCHES: list[tuple[Any, str, Any]] = []


def _timed(owner: Any, name: str, bucket: str, after: Callable[[Any, float], None] | None = None) -> None:
    original = getattr(owner, name)

    def wrapper(*args: Any, **kwargs: Any) -> Any:
        start, cpu = time.perf_counter(), time.process_time()
        try:
            out = original(*args, **kwargs)
        finally:
            dt = time.perf_counter() - start
            _SECONDS[(_PHASE[0], bucket)] += dt
            _CPU[(_PHASE[0], bucket)] += time.process_time() - cpu
            _CALLS[(_PHASE[0], bucket)] += 1
        if after is not None:
            after(out, dt)
        return out

    _PATCHES.append((owner, name, original))
    setattr(owner, name, wrapper)


def _in_worker(result: Any, _dt: float) -> None:
    elapsed = getattr(result, "elapsed_s", None)
    if elapsed:
        _SECONDS[(_PHASE[0], "  of which GL (in the worker)")] += float(elapsed)


def _shrink_phase(owner: Any, name: str) -> None:
    original = getattr(owner, name)

    def wrapper(*args: Any, **kwargs: Any) -> Any:
        _PHASE[0] = "shrink"
        start, cpu = time.perf_counter(), time.process_time()
        try:
            return original(*args, **kwargs)
        finally:
            _SECONDS[("shrink", "phase total")] += time.perf_counter() - start
            _CPU[("shrink", "phase total")] += time.process_time() - cpu
            _PHASE[0] = "generate"

    _PATCHES.append((owner, name, original))
    setattr(owner, name, wrapper)


def pytest_configure(config: pytest.Config) -> None:
    from hypothesis.internal.conjecture.engine import ConjectureRunner

    from conformance import harness

    _timed(harness.Session, "run_probe", "probes (worker round trip)", _in_worker)
    _timed(harness, "oracle_shading", "oracle (shade, GL_SPEC bounds)")
    _timed(harness, "judge_vertices", "judging")
    _timed(harness, "judge_image", "judging")
    _timed(harness.Check, "_record", "recording")
    _timed(harness.Session, "save_images", "recording")
    _timed(harness, "failure_message", "recording")
    _shrink_phase(ConjectureRunner, "shrink_interesting_examples")
    _START[0] = time.perf_counter()
    _START.append(time.process_time())


_WORKERS: list[dict[str, Any]] = []  # under xdist, in the controller: each worker's figures as it ends

BUCKETS = ["probes (worker round trip)", "  of which GL (in the worker)", "oracle (shade, GL_SPEC bounds)",
           "judging", "recording"]
REST = "hypothesis, strategies, pytest (rest)"


@pytest.hookimpl(optionalhook=True)
def pytest_testnodedown(node: Any, error: Any) -> None:
    """xdist, in the controller: keep a worker's figures (sent in its ``workeroutput``)."""
    figures = getattr(node, "workeroutput", {}).get("litmus_run_profile")
    if figures:
        _WORKERS.append(figures)


def _figures() -> dict[str, Any]:
    """This process's buckets: seconds wall and CPU, calls, per (phase, bucket), as JSON-able dicts."""
    total, cpu_total = time.perf_counter() - _START[0], time.process_time() - _START[1]
    shrink, cpu_shrink = _SECONDS.get(("shrink", "phase total"), 0.0), _CPU.get(("shrink", "phase total"), 0.0)
    for phase, wall, cpu in (("generate", total - shrink, cpu_total - cpu_shrink), ("shrink", shrink, cpu_shrink)):
        own = [b for b in BUCKETS if not b.startswith(" ")]
        _SECONDS[(phase, REST)] = wall - sum(_SECONDS.get((phase, b), 0.0) for b in own)
        _CPU[(phase, REST)] = cpu - sum(_CPU.get((phase, b), 0.0) for b in own)
    return {"total": total, "cpu_total": cpu_total, "shrink": shrink,
            **{name: {f"{phase}|{b}": v for (phase, b), v in table.items()}
               for name, table in (("seconds", _SECONDS), ("cpu", _CPU), ("calls", _CALLS))}}


def _summed(workers: list[dict[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {"total": sum(w["total"] for w in workers), "cpu_total": sum(w["cpu_total"] for w in workers),
                           "shrink": sum(w["shrink"] for w in workers), "seconds": {}, "cpu": {}, "calls": {}}
    for w in workers:
        for name in ("seconds", "cpu", "calls"):
            for key, v in w[name].items():
                out[name][key] = out[name].get(key, 0) + v
    return out


def _table(f: dict[str, Any], heading: str) -> list[str]:
    lines = [f"\n[run profile] {heading}wall {f['total']:.1f} s (CPU {f['cpu_total']:.1f} s): shrinking "
             f"{f['shrink']:.1f} s, the rest {f['total'] - f['shrink']:.1f} s. Seconds wall (CPU of the test "
             "process; the GL worker's time is its own)"]
    lines.append(f"  {'':38} {'not shrinking':>18} {'shrinking':>18} {'calls':>7}")
    for b in [*BUCKETS, REST]:
        cells = []
        for phase in ("generate", "shrink"):
            wall = f["seconds"].get(f"{phase}|{b}", 0.0)
            cpu = "" if b.startswith(" ") else f"({f['cpu'].get(f'{phase}|{b}', 0.0):.1f})"
            cells.append(f"{wall:>9.1f} {cpu:>8}")
        calls = f["calls"].get(f"generate|{b}", 0) + f["calls"].get(f"shrink|{b}", 0)
        lines.append(f"  {b:38} {cells[0]} {cells[1]} {calls or '':>7}")
    return lines


def pytest_sessionfinish(session: pytest.Session) -> None:
    """An xdist worker: its figures go to the controller with the output xdist sends when the session ends."""
    if hasattr(session.config, "workeroutput"):
        session.config.workeroutput["litmus_run_profile"] = _figures()  # type: ignore[attr-defined]


def pytest_unconfigure(config: pytest.Config) -> None:
    wall = time.perf_counter() - _START[0]
    for owner, name, original in reversed(_PATCHES):
        setattr(owner, name, original)
    _PATCHES.clear()
    if hasattr(config, "workerinput"):  # an xdist worker: the controller prints
        return
    if not _WORKERS:
        print("\n".join(_table(_figures(), "")))
        return
    lines = [f"\n[run profile] wall {wall:.1f} s over {len(_WORKERS)} xdist workers; their figures summed "
             "(worker-seconds) below, then each worker's"]
    lines += _table(_summed(_WORKERS), f"{len(_WORKERS)} workers summed: ")
    for k, figures in enumerate(_WORKERS):
        lines += _table(figures, f"worker {k + 1}: ")
    print("\n".join(lines))
