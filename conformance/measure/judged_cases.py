"""The suite's own throughput: judged cases per second, scene -> probe -> oracle with GL_SPEC bounds -> verdict,
one scene per round trip as a suite test sends them, on scenes drawn from the whole domain.

This is what a conformance run's time is made of (beside hypothesis drawing the scenes), so ``litmus bench``
charts it beside each method's raw scenes per second: the gap between the two is the oracle's bounds and the
judge.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

from conformance.backends.base import run_probe
from conformance.measure.method_accuracy import INPUT_REGIONS, draw_scenes
from conformance.measure.methods import GLMethod
from conformance.measure.tessellation import front_half
from conformance.verdict.scene import judge_image, judge_vertices, oracle_shading
from oracle.examples import lecture_scenes
from oracle.scene import Scene

__all__ = ["judged_scenes", "measure_judged"]

IMAGE_SIZE = 64  # the image probe's cases: the lecture spheres' front halves at this many pixels a side


def judged_scenes(count: int, probe: str, seed: int = 0) -> list[Scene]:
    """The scenes a method is judged on: whole-domain draws for the vertex probes (the same for the same seed),
    the lecture's lit spheres (front halves, triangles) for the image probe."""
    if probe != "image":
        return draw_scenes(INPUT_REGIONS["whole_domain"](), count, seed)
    spheres = [front_half(s, IMAGE_SIZE) for name, s in lecture_scenes().items() if name != "unlit_disk"]
    return [spheres[k % len(spheres)] for k in range(count)]


def measure_judged(method: GLMethod, scenes: Sequence[Scene]) -> dict[str, Any]:
    """Judged cases per second over ``scenes`` and where each case's time went (probe round trip, the oracle
    with bounds, the judge), with the verdicts counted so a reader sees what was judged."""
    if method.unavailable:
        return {"unavailable": method.unavailable}
    method.results(scenes[:1])  # warm up: the worker's first shader compile is not a case's cost
    size = {"size": (IMAGE_SIZE, IMAGE_SIZE)} if method.probe == "image" else {}
    spent = {"probe_s": 0.0, "oracle_s": 0.0, "judge_s": 0.0}
    verdicts: dict[str, int] = {}
    start = time.perf_counter()
    for scene in scenes:
        t0 = time.perf_counter()
        result = run_probe(method.backend, method.probe, [scene], **size)[0]
        t1 = time.perf_counter()
        shading = oracle_shading(scene)
        t2 = time.perf_counter()
        judged = judge_image(scene, result, shading) if method.probe == "image" else \
            judge_vertices(scene, result, shading)
        t3 = time.perf_counter()
        spent["probe_s"] += t1 - t0
        spent["oracle_s"] += t2 - t1
        spent["judge_s"] += t3 - t2
        verdicts[judged.status.label] = verdicts.get(judged.status.label, 0) + 1
    wall = time.perf_counter() - start
    return {"cases": len(scenes), "judged_cases_per_s": len(scenes) / wall, "wall_s": wall,
            "share": {k.removesuffix("_s"): v / wall for k, v in spent.items()}, "verdicts": verdicts}
