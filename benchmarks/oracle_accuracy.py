"""Accuracy of the float64 oracle against the mpmath reference, per region of the input domain.

    python benchmarks/oracle_accuracy.py [--cases 200] [--seed 0] [--regions grazing,spot_edge,...]

For each region it draws ``--cases`` scenes (seeded, no shrinking) from conformance.strategies, compares
every unclamped and clamped channel (oracle.accuracy.measure) and prints one row: cases, vertices compared,
vertices excluded (flagged by either side), max and 99th-percentile error in ulp, the fraction within 4 ulp,
the largest error / the oracle's own bound, how many channels break max(4 ulp, bound) (must be 0), and
how many true values lie beyond float64's range (the oracle gave the right infinity; not in the ulp columns).
The last line is the reference's throughput in vertex-lights per second.
"""

from __future__ import annotations

import argparse
import sys
import time
import warnings
from collections.abc import Callable
from pathlib import Path

import numpy as np
from hypothesis import HealthCheck, Phase, given, seed, settings
from hypothesis import strategies as st

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from conformance import strategies as S
from oracle.accuracy import TARGET_ULP, Measurement, measure
from oracle.reference import reference_throughput

REGIONS: dict[str, tuple[Callable[[], st.SearchStrategy], str]] = {
    "whole_domain": (S.scenes, "blinn"),
    "whole_domain_phong": (S.scenes, "phong"),
    "well_conditioned": (S.well_conditioned_scenes, "blinn"),
    **{name: (strategy, "blinn") for name, strategy in S.REGIONS.items()},
}


def run_region(name: str, cases: int, seed_value: int) -> dict[str, float]:
    """Draw ``cases`` scenes of one region and summarise their measurements."""
    strategy, specular = REGIONS[name]
    results: list[Measurement] = []

    @seed(seed_value)
    @settings(max_examples=cases, deadline=None, database=None, phases=[Phase.generate],
              suppress_health_check=list(HealthCheck))
    @given(strategy())
    def collect(scene: object) -> None:
        results.append(measure(scene, specular=specular))  # type: ignore[arg-type]

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        collect()
    ulps = np.concatenate([m.ulp for m in results]) if results else np.zeros(0)
    ratio = np.concatenate([m.ratio for m in results]) if results else np.zeros(0)
    ok = np.concatenate([m.ok for m in results]) if results else np.zeros(0, dtype=bool)
    return {
        "cases": len(results),
        "vertices": sum(m.vertices for m in results),
        "excluded": sum(m.excluded for m in results),
        "max_ulp": float(ulps.max()) if ulps.size else 0.0,
        "p99_ulp": float(np.percentile(ulps, 99)) if ulps.size else 0.0,
        "within_4": float((ulps <= TARGET_ULP).mean()) if ulps.size else 1.0,
        "max_ratio": float(ratio.max()) if ratio.size else 0.0,
        "violations": int((~ok).sum()),
        "overflow": sum(m.overflow for m in results),
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=200)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--regions", default=",".join(REGIONS))
    args = parser.parse_args(argv)
    header = (f"{'region':<22} {'cases':>5} {'verts':>6} {'excl':>5} {'max ulp':>10} {'p99 ulp':>8} "
              f"{'<=4 ulp':>8} {'max err/bound':>13} {'violations':>10} {'overflow':>8}")
    print(header)
    print("-" * len(header))
    failed = False
    for name in args.regions.split(","):
        start = time.perf_counter()
        r = run_region(name, args.cases, args.seed)
        failed |= r["violations"] > 0
        print(f"{name:<22} {r['cases']:>5} {r['vertices']:>6} {r['excluded']:>5} {r['max_ulp']:>10.3g} "
              f"{r['p99_ulp']:>8.3g} {r['within_4']:>8.2%} {r['max_ratio']:>13.3g} "
              f"{r['violations']:>10} {r['overflow']:>8}"
              f"   ({time.perf_counter() - start:.0f} s)", flush=True)
    print(f"reference throughput: {reference_throughput():.0f} vertex-lights/s (8 spot lights, 50 digits)")
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
