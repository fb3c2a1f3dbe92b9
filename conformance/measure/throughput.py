"""Throughput of every method, measured in one run: vertex-lights per second on one large scene (8 attenuated
spot lights, ``workloads.benchmark_scene``) and scenes per second end to end on small scenes.

Machines here are noisy, so each figure is the median of ``repeat`` runs with its min..max, and the table's
headline is each method's ratio to the float64 oracle measured in the same run. GL methods are timed from
this process (end to end: the scene crosses the process boundary, GL lights it, the result comes back); the
time the backend itself spent inside the worker (``ProbeResult.elapsed_s``) is given beside it.
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Sequence
from typing import Any

from conformance.measure.methods import GLMethod, ModelMethod
from conformance.measure.workloads import benchmark_scene, small_scene, timed_runs
from oracle.scene import Scene

__all__ = ["measure_gl", "measure_model", "timed_runs"]


def _rates(work: float, times: Sequence[float]) -> dict[str, float]:
    return {"median": work / statistics.median(times), "min": work / max(times), "max": work / min(times)}


def large_scene(vertices: int) -> Scene:
    return benchmark_scene(8, vertices)


def small_scenes(count: int) -> list[Scene]:
    return [small_scene(k) for k in range(count)]


def measure_model(method: ModelMethod, large: Scene, smalls: Sequence[Scene], repeat: int) -> dict[str, Any]:
    """vertex-lights/s on ``large`` and scenes/s on ``smalls``, each as median and min..max of ``repeat``."""
    work = len(large.vertices) * len(large.enabled_lights)
    method.run(smalls[0])  # warm up imports and caches
    method.run(large)
    vl_times = timed_runs(lambda: method.run(large), repeat)
    sc_times = timed_runs(lambda: [method.run(s) for s in smalls], repeat)
    return {"vertex_lights_per_s": _rates(work, vl_times), "scenes_per_s": _rates(len(smalls), sc_times),
            "large_vertices": len(large.vertices), "small_scenes": len(smalls), "repeat": repeat}


def measure_gl(method: GLMethod, large: Scene, smalls: Sequence[Scene], repeat: int) -> dict[str, Any]:
    """The same for a backend and probe; a probe that fails on the large scene is reported, not raised."""
    work = len(large.vertices) * len(large.enabled_lights)
    method.results(smalls[:2])  # warm up: shader compile for each state, framebuffers
    method.results([large])
    vl_times, inside, statuses = [], [], set()
    for _ in range(repeat):
        start = time.perf_counter()
        r = method.results([large])[0]
        vl_times.append(time.perf_counter() - start)
        inside.append(r.elapsed_s)
        statuses.add(r.status)
    sc_times = []
    for _ in range(repeat):
        start = time.perf_counter()
        rs = method.results(smalls)
        sc_times.append(time.perf_counter() - start)
        statuses |= {r.status for r in rs}
    if statuses != {"ok"}:
        return {"unavailable": f"not measurable: probe statuses {sorted(statuses)} on the throughput scenes"}
    out = {"vertex_lights_per_s": _rates(work, vl_times), "scenes_per_s": _rates(len(smalls), sc_times),
           "large_vertices": len(large.vertices), "small_scenes": len(smalls), "repeat": repeat}
    if all(t > 0 for t in inside):
        out["in_worker_vertex_lights_per_s"] = _rates(work, inside)
    return out
