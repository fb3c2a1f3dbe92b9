"""``litmus bench oracle``: throughput of the float64 oracle (fast and general paths), of llvmpipe's own
float32 lighting on the same scene, and of the mpmath reference, in one run.

Machines here are noisy, so the methods are timed in interleaved rounds (llvmpipe lit and unlit draw, the
fast path, the general path), every figure is the median of ``--repeat`` rounds with min..max, and the
ratios are taken within each round, which survives noise better than absolute rates.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
from collections.abc import Callable

from conformance.measure.workloads import benchmark_scene, timed_runs
from oracle.lighting import shade


def _median_seconds(fn: Callable[[], object], repeat: int) -> tuple[float, float, float]:
    times = timed_runs(fn, repeat)
    return statistics.median(times), min(times), max(times)


def _spread(values: list[float]) -> dict[str, float]:
    return {"median": statistics.median(values), "min": min(values), "max": max(values)}


def first_call_seconds() -> float:
    """A fresh interpreter's first fast-path call on a tiny scene: numba's import plus the kernel's compile
    (first run in a checkout) or its load from the on-disk cache (every later run)."""
    code = ("import time; from conformance.measure.workloads import benchmark_scene; "
            "from oracle.lighting import shade; "
            "s = benchmark_scene(1, 3); t = time.perf_counter(); shade(s, terms=False); "
            "print(time.perf_counter() - t)")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600)
    if done.returncode != 0:
        raise RuntimeError(f"first-call measurement failed: {done.stderr.strip().splitlines()[-1:]}")
    return float(done.stdout.strip().splitlines()[-1])


def compare_rounds(n_lights: int, n_vertices: int, repeat: int, against: str | None,
                   general: bool = True) -> dict[str, object]:
    """Interleaved rounds of: llvmpipe lit + unlit draw, the oracle's fast path, its general path.

    Each round's ratios use timings taken moments apart, so load from other processes moves both sides;
    medians and min..max are over rounds.
    """
    from oracle.fast import available

    scene = benchmark_scene(n_lights, n_vertices)
    vl = n_lights * n_vertices
    timer = None
    if against:
        from conformance.measure.gl_lighting_timer import GLLightingTimer

        timer = GLLightingTimer(n_lights, n_vertices, against)
    fast_ok = available()
    if fast_ok:
        shade(scene, terms=False)  # compile or load the kernel, fault in the arrays
    rounds = []
    try:
        for _ in range(repeat):
            r: dict[str, float] = {}
            if timer is not None:
                r["gl_lit_s"], r["gl_unlit_s"] = timer.pair()
            if fast_ok:
                r["fast_s"] = timed_runs(lambda: shade(scene, terms=False), 1)[0]
            if general:
                r["general_s"] = timed_runs(lambda: shade(scene), 1)[0]
            rounds.append(r)
    finally:
        if timer is not None:
            timer.close()
    rates: dict[str, list[float]] = {}
    for r in rounds:
        for key, seconds in (("oracle fast path", r.get("fast_s")), ("oracle general path", r.get("general_s")),
                             ("llvmpipe lit draw", r.get("gl_lit_s"))):
            if seconds:
                rates.setdefault(key, []).append(vl / seconds)
        if "gl_lit_s" in r and r["gl_lit_s"] > r["gl_unlit_s"]:
            rates.setdefault("llvmpipe lit minus unlit", []).append(vl / (r["gl_lit_s"] - r["gl_unlit_s"]))
    ratios: dict[str, list[float]] = {}
    for r in rounds:
        if "fast_s" in r and "gl_lit_s" in r:
            ratios.setdefault("fast / llvmpipe lit draw", []).append(r["gl_lit_s"] / r["fast_s"])
            if r["gl_lit_s"] > r["gl_unlit_s"]:
                ratios.setdefault("fast / llvmpipe lit minus unlit", []).append(
                    (r["gl_lit_s"] - r["gl_unlit_s"]) / r["fast_s"])
        if "general_s" in r and "gl_lit_s" in r:
            ratios.setdefault("general / llvmpipe lit draw", []).append(r["gl_lit_s"] / r["general_s"])
        if "fast_s" in r and "general_s" in r:
            ratios.setdefault("fast / general", []).append(r["general_s"] / r["fast_s"])
    return {"lights": n_lights, "vertices": n_vertices, "rounds": rounds, "against": against,
            "renderer": timer.renderer if timer is not None else None,
            "rates": {k: _spread(v) for k, v in rates.items()},
            "ratios": {k: _spread(v) for k, v in ratios.items()}}


def bench_oracle(args: argparse.Namespace) -> int:
    against = None if getattr(args, "against", "osmesa-llvmpipe") in (None, "none") else args.against
    comparisons = []
    for n_lights in args.lights:
        for n_vertices in args.vertices:
            try:
                comparisons.append(compare_rounds(n_lights, n_vertices, args.repeat, against,
                                                  general=not getattr(args, "fast_only", False)))
            except RuntimeError as exc:  # the GL side failed: say so, and measure the oracle alone
                print(f"litmus bench oracle: {exc}; timing the oracle without it", file=sys.stderr)
                against = None
                comparisons.append(compare_rounds(n_lights, n_vertices, args.repeat, None,
                                                  general=not getattr(args, "fast_only", False)))
    reference = []
    try:
        from oracle.reference import reference_shade
    except ImportError:
        reference_shade = None
    if reference_shade is not None:
        for n_lights in args.lights:
            scene = benchmark_scene(n_lights, 20)
            med, lo, hi = _median_seconds(lambda scene=scene: reference_shade(scene), max(1, args.repeat // 2))
            reference.append({"lights": n_lights, "vertices": 20, "vertex_lights_per_s": n_lights * 20 / med,
                              "spread": [n_lights * 20 / hi, n_lights * 20 / lo]})
    first = first_call_seconds() if getattr(args, "first_call", True) else None
    if args.json:
        print(json.dumps({"comparisons": comparisons, "reference": reference, "fast_first_call_s": first},
                         indent=1))
        return 0
    print(f"{'method':28} {'lights':>6} {'vertices':>9} {'vertex-lights/s':>16} {'(min..max)':>20}")
    for c in comparisons:
        for name, s in c["rates"].items():
            print(f"{name:28} {c['lights']:>6} {c['vertices']:>9} {s['median']:>16.4g} "
                  f"{s['min']:>9.3g}..{s['max']:<9.3g}")
    for r in reference:
        print(f"{'mpmath reference (50 digits)':28} {r['lights']:>6} {r['vertices']:>9} "
              f"{r['vertex_lights_per_s']:>16.4g} {r['spread'][0]:>9.3g}..{r['spread'][1]:<9.3g}")
    print(f"\nratios, each from timings of the same round ({args.repeat} rounds): median (min..max)")
    for c in comparisons:
        for name, s in c["ratios"].items():
            print(f"  {name:34} {c['lights']} lights x {c['vertices']} vertices: {s['median']:8.3g} "
                  f"({s['min']:.3g}..{s['max']:.3g})")
        fast_rate = c["rates"].get("oracle fast path", {}).get("median")
        for r in reference:
            if r["lights"] == c["lights"] and fast_rate:
                ratio = fast_rate / r["vertex_lights_per_s"]
                print(f"  {'fast / mpmath reference':34} {c['lights']} lights: {ratio:8.3g}")
    if comparisons and comparisons[0]["renderer"]:
        print(f"  GL: {comparisons[0]['against']}, {comparisons[0]['renderer']}")
    if first is not None:
        print(f"fast path's first call in a fresh process (numba import + kernel compile or cache load): {first:.2f} s")
    return 0
