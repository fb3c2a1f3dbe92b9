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


def pytest_unconfigure(config: pytest.Config) -> None:
    total, cpu_total = time.perf_counter() - _START[0], time.process_time() - _START[1]
    for owner, name, original in reversed(_PATCHES):
        setattr(owner, name, original)
    _PATCHES.clear()
    shrink, cpu_shrink = _SECONDS.get(("shrink", "phase total"), 0.0), _CPU.get(("shrink", "phase total"), 0.0)
    buckets = ["probes (worker round trip)", "  of which GL (in the worker)", "oracle (shade, GL_SPEC bounds)",
               "judging", "recording"]
    rest_name = "hypothesis, strategies, pytest (rest)"
    for phase, wall, cpu in (("generate", total - shrink, cpu_total - cpu_shrink), ("shrink", shrink, cpu_shrink)):
        own = [b for b in buckets if not b.startswith(" ")]
        _SECONDS[(phase, rest_name)] = wall - sum(_SECONDS.get((phase, b), 0.0) for b in own)
        _CPU[(phase, rest_name)] = cpu - sum(_CPU.get((phase, b), 0.0) for b in own)
    lines = [f"\n[run profile] wall {total:.1f} s (this process's CPU {cpu_total:.1f} s): shrinking {shrink:.1f} s, "
             f"the rest {total - shrink:.1f} s. Seconds wall (CPU of this process; the worker's GL time is its own)"]
    lines.append(f"  {'':38} {'not shrinking':>18} {'shrinking':>18} {'calls':>7}")
    for b in [*buckets, rest_name]:
        cells = []
        for phase in ("generate", "shrink"):
            wall = _SECONDS.get((phase, b), 0.0)
            cpu = "" if b.startswith(" ") else f"({_CPU.get((phase, b), 0.0):.1f})"
            cells.append(f"{wall:>9.1f} {cpu:>8}")
        calls = _CALLS.get(("generate", b), 0) + _CALLS.get(("shrink", b), 0)
        lines.append(f"  {b:38} {cells[0]} {cells[1]} {calls or '':>7}")
    print("\n".join(lines))
