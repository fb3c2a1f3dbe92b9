"""Backend throughput: scenes/s and vertex-lights/s per probe, and what the process boundary costs.

    litmus bench probes [--backend osmesa-llvmpipe] [--small 200] [--large 100000]

Machines are noisy, so every comparison is a ratio of two numbers measured in the same run: the process
boundary's cost is the round-trip wall time over the time the backend itself spent on the same scenes
inside the worker (``ProbeResult.elapsed_s``, an in-process call there), batched and one scene per call.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from contextlib import closing
from typing import Any

from conformance.backends import open_backend, run_probe
from conformance.measure.workloads import small_scene, spot_triangles_scene
from conformance.vocabulary import PROBES


def _timed(fn: Callable[[], list]) -> tuple[float, list]:
    start = time.perf_counter()
    out = fn()
    return time.perf_counter() - start, out


def bench_backends(names: Sequence[str] = ("osmesa-llvmpipe",), small: int = 200, large: int = 100_000,
                   probes: Sequence[str] = PROBES, out: Callable[[str], None] = print) -> list[dict[str, Any]]:
    """Measure and print; returns one row per (backend, probe, scene size)."""
    rows: list[dict[str, Any]] = []
    smalls = [small_scene(i) for i in range(small)]
    big = spot_triangles_scene(large)
    out(f"{'backend':<16} {'probe':<9} {'scenes':<22} {'scenes/s':>10} {'vertex-lights/s':>16} "
        f"{'wall/in-worker':>15}")
    for name in names:
        with closing(open_backend(name, timeout_s=300)) as backend:
            for probe in probes:
                def run(scenes, backend=backend, probe=probe):
                    return run_probe(backend, probe, scenes)

                run(smalls[:3])  # warm up: shader compilation for this state, framebuffers
                wall, res = _timed(lambda run=run: run(smalls))
                inside = sum(r.elapsed_s for r in res)
                single = smalls[: max(1, small // 4)]
                wall1, res1 = _timed(lambda run=run, single=single: [run([s])[0] for s in single])
                inside1 = sum(r.elapsed_s for r in res1)
                bad = {r.status for r in res + res1} - {"ok"}
                for label, w, i, count in (("small, batched", wall, inside, len(smalls)),
                                           ("small, 1 per call", wall1, inside1, len(single))):
                    rows.append({"backend": name, "probe": probe, "scenes": label, "scenes_per_s": count / w,
                                 "vertex_lights_per_s": count * 3 / w, "boundary_ratio": w / i if i else float("nan"),
                                 "statuses": sorted(bad)})
                wall_l, res_l = _timed(lambda run=run: run([big]))
                n_l = len(big.vertices) * len(big.lights)
                rows.append({"backend": name, "probe": probe, "scenes": f"large ({len(big.vertices)} v, 8 lights)",
                             "scenes_per_s": 1 / wall_l, "vertex_lights_per_s": n_l / wall_l,
                             "boundary_ratio": wall_l / res_l[0].elapsed_s if res_l[0].elapsed_s else float("nan"),
                             "statuses": sorted({r.status for r in res_l} - {"ok"})})
                for row in rows[-3:]:
                    note = f"  ({', '.join(row['statuses'])})" if row["statuses"] else ""
                    out(f"{name:<16} {probe:<9} {row['scenes']:<22} {row['scenes_per_s']:>10.1f} "
                        f"{row['vertex_lights_per_s']:>16.3g} {row['boundary_ratio']:>15.2f}{note}")
    oracle = open_backend("oracle")
    wall_o, _ = _timed(lambda: oracle.point_probe([big]))
    out(f"{'oracle':<16} {'point':<9} {'large, in process':<22} {1 / wall_o:>10.2f} "
        f"{len(big.vertices) * len(big.lights) / wall_o:>16.3g}")
    gl_point = [r for r in rows if r["probe"] == "point" and r["scenes"].startswith("large")]
    if gl_point:
        out(f"point probe on {gl_point[0]['backend']} vs the oracle on the same large scene: "
            f"{gl_point[0]['vertex_lights_per_s'] * wall_o / (len(big.vertices) * len(big.lights)):.2f}x")
    return rows
