"""``litmus bench oracle``: throughput of the float64 oracle and of the mpmath reference, in one run.

Machines here are noisy, so every figure is the median of ``--repeat`` runs and the output also gives
ratios between methods measured in the same run, which survive noise better than absolute rates.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from collections.abc import Callable

import numpy as np

from oracle.lighting import shade
from oracle.scene import Light, Material, Materials, Scene, Vertices


def benchmark_scene(n_lights: int, n_vertices: int, seed: int = 0) -> Scene:
    """The issue's hard case: positional spot lights with attenuation and specular, random lit points."""
    rng = np.random.default_rng(seed)
    lights = tuple(
        Light(index=i, position=(*rng.uniform(-3.0, 3.0, 2), float(rng.uniform(1.0, 4.0)), 1.0),
              diffuse=(1.0, 0.9, 0.8, 1.0), specular=(1.0, 1.0, 1.0, 1.0),
              spot_direction=(0.0, 0.0, -1.0), spot_cutoff=60.0, spot_exponent=8.0,
              linear_attenuation=0.1, quadratic_attenuation=0.01)
        for i in range(n_lights)
    )
    xy = rng.uniform(-1.0, 1.0, (n_vertices, 2))
    position = np.concatenate([xy, np.zeros((n_vertices, 1)), np.ones((n_vertices, 1))], axis=1)
    normal = rng.normal(size=(n_vertices, 3))
    normal[:, 2] = np.abs(normal[:, 2])
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    material = Material(specular=(1.0, 1.0, 1.0, 1.0), shininess=32.0)
    return Scene(lights=lights, material=Materials(material, material), primitive="points",
                 vertices=Vertices(position, normal))


def _median_seconds(fn: Callable[[], object], repeat: int) -> tuple[float, float, float]:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times), min(times), max(times)


def bench_oracle(args: argparse.Namespace) -> int:
    rows = []
    for n_lights in args.lights:
        for n_vertices in args.vertices:
            scene = benchmark_scene(n_lights, n_vertices)
            med, lo, hi = _median_seconds(lambda scene=scene: shade(scene), args.repeat)
            rows.append({"method": "oracle float64", "lights": n_lights, "vertices": n_vertices,
                         "vertex_lights_per_s": n_lights * n_vertices / med,
                         "spread": [n_lights * n_vertices / hi, n_lights * n_vertices / lo]})
    try:
        from oracle.reference import reference_shade
    except ImportError:
        reference_shade = None
    if reference_shade is not None:
        for n_lights in args.lights:
            scene = benchmark_scene(n_lights, 20)
            med, lo, hi = _median_seconds(lambda scene=scene: reference_shade(scene), max(1, args.repeat // 2))
            rows.append({"method": "mpmath reference (50 digits)", "lights": n_lights, "vertices": 20,
                         "vertex_lights_per_s": n_lights * 20 / med,
                         "spread": [n_lights * 20 / hi, n_lights * 20 / lo]})
    best_ref = {r["lights"]: r["vertex_lights_per_s"] for r in rows if r["method"].startswith("mpmath")}
    for r in rows:
        ref = best_ref.get(r["lights"])
        r["ratio_to_reference"] = r["vertex_lights_per_s"] / ref if ref else None
    if args.json:
        print(json.dumps(rows, indent=1))
        return 0
    print(f"{'method':30} {'lights':>6} {'vertices':>9} {'vertex-lights/s':>16} {'(min..max)':>22} {'x reference':>12}")
    for r in rows:
        ratio = f"{r['ratio_to_reference']:.3g}" if r["ratio_to_reference"] else "-"
        spread = f"{r['spread'][0]:.3g}..{r['spread'][1]:.3g}"
        print(f"{r['method']:30} {r['lights']:>6} {r['vertices']:>9} {r['vertex_lights_per_s']:>16.4g} "
              f"{spread:>22} {ratio:>12}")
    return 0
