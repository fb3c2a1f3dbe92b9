"""How far the float64 oracle is from the mpmath reference, in units in the last place, and against its bound.

``measure(scene)`` shades the scene with both (the oracle with the FLOAT64 error model), drops the vertices
either flags (the oracle's discontinuity flags and undefined masks, the reference's undefined masks), and
returns per-channel errors for the unclamped and clamped primary and secondary colours of every lit face:

* ``ulp``: ``|oracle - ref| / ulp(max(|ref|, 2^-20))`` with ``ulp(x) = 2^(floor(log2 x) - 52)``;
* ``ratio``: ``|oracle - ref| / bound`` where bound is the oracle's own ``*_error`` (inf if the bound is 0
  and the error is not);
* ``ok``: ``|oracle - ref| <= max(4 ulp, bound)``: the oracle's accuracy target, or else its own bound.

A true value beyond float64's range (an unnormalised normal through a nearly singular modelview raised to
shininess 128 can reach 1e756) cannot be represented: there the oracle must return the infinity of the
right sign; such channels count as ``overflow`` and are left out of the ulp statistics.

``region_summary(name, cases, seed)`` draws seeded scenes of one region of the input domain (the whole
domain, the well-conditioned part, each hard region of conformance.strategies) and summarises them: cases,
vertices compared and excluded, max and 99th-percentile ulp, the fraction within 4 ulp, the largest
error / bound, the channels that break max(4 ulp, bound) (must be none) and the overflows.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from hypothesis import HealthCheck, Phase, given, seed, settings
from hypothesis import strategies as st
from mpmath import mpf

from conformance import strategies as S
from oracle.bounds import FLOAT64
from oracle.lighting import shade
from oracle.reference import reference_shade
from oracle.scene import Scene

__all__ = ["CHANNELS", "REGIONS", "TARGET_ULP", "Measurement", "measure", "region_summary", "ulp", "ulp_floor"]

TARGET_ULP = 4.0
DOUBLE_MAX = float(np.finfo(np.float64).max)
ulp_floor = 2.0**-20
# (output, the oracle's bound for it)
CHANNELS = (
    ("primary_unclamped", "primary_error"),
    ("secondary_unclamped", "secondary_error"),
    ("primary", "primary_error"),
    ("secondary", "secondary_error"),
)


def ulp(x: float) -> float:
    """2^(floor(log2 max(|x|, 2^-20)) - 52): the float64 spacing at x, floored at 2^-20."""
    _, e = math.frexp(max(abs(x), ulp_floor))  # x = m 2^e with m in [0.5, 1): floor(log2 x) = e - 1
    return math.ldexp(1.0, e - 1 - 52)


@dataclass(frozen=True)
class Measurement:
    """One scene's compared channels (flat arrays, one entry per vertex x face x output x component)."""

    ulp: np.ndarray
    ratio: np.ndarray
    ok: np.ndarray
    clamped: np.ndarray  # bool: the entry is a clamped output
    where: list[tuple[int, str, str, int]]  # (vertex, face, output, component)
    vertices: int  # vertices compared (not excluded)
    excluded: int  # vertices dropped because either side flags them
    overflow: int = 0  # channels whose true value is beyond float64's range (the oracle gave the right inf)

    @property
    def max_ulp(self) -> float:
        return float(self.ulp.max()) if self.ulp.size else 0.0

    def worst(self) -> tuple[float, tuple[int, str, str, int]] | None:
        if not self.ulp.size:
            return None
        k = int(np.argmax(self.ulp))
        return float(self.ulp[k]), self.where[k]


def measure(scene: Scene, specular: str = "blinn", digits: int = 50) -> Measurement:
    """Compare ``shade(scene)`` (float64, FLOAT64 bounds) with ``reference_shade(scene)``."""
    o = shade(scene, specular=specular, error_model=FLOAT64)
    r = reference_shade(scene, digits=digits, specular=specular)
    excluded = o.ambiguous | o.undefined_any | r.undefined_any
    faces = ("front", "back") if scene.light_model.two_side and scene.lighting else ("front",)
    ulps, ratios, oks, clamped, where = [], [], [], [], []
    overflow = 0
    for face in faces:
        of, rf = o.face(face), r.face(face)
        for name, bound_name in CHANNELS:
            ov, rv, bv = getattr(of, name), getattr(rf, name), getattr(of, bound_name)
            for i in np.flatnonzero(~excluded):
                for k in range(4):
                    if abs(rv[i, k]) > DOUBLE_MAX:
                        overflow += 1
                        if ov[i, k] != (math.inf if rv[i, k] > 0 else -math.inf):
                            ulps.append(math.inf)
                            ratios.append(math.inf)
                            oks.append(False)
                            clamped.append(not name.endswith("unclamped"))
                            where.append((int(i), face, name, k))
                        continue
                    err = float(abs(mpf(float(ov[i, k])) - rv[i, k]))
                    spacing = ulp(float(rv[i, k]))
                    bound = float(bv[i, k])
                    ulps.append(err / spacing)
                    ratios.append(err / bound if bound > 0 else (0.0 if err == 0 else math.inf))
                    oks.append(err <= max(TARGET_ULP * spacing, bound))
                    clamped.append(not name.endswith("unclamped"))
                    where.append((int(i), face, name, k))
    return Measurement(np.array(ulps), np.array(ratios), np.array(oks, dtype=bool), np.array(clamped, dtype=bool),
                       where, int((~excluded).sum()), int(excluded.sum()), overflow)


REGIONS: dict[str, tuple[Callable[[], st.SearchStrategy], str]] = {
    "whole_domain": (S.scenes, "blinn"),
    "whole_domain_phong": (S.scenes, "phong"),
    "well_conditioned": (S.well_conditioned_scenes, "blinn"),
    **{name: (strategy, "blinn") for name, strategy in S.REGIONS.items()},
}


def region_summary(name: str, cases: int, seed_value: int) -> dict[str, float]:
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
