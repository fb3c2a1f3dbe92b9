"""Accuracy of every method against the mpmath reference, on one seeded input set with the hard regions.

The input set is drawn (seeded, no shrinking) from ``conformance.strategies``: the whole domain and each
hard region (REGIONS), every scene made ``comparable`` (points, GL_SINGLE_COLOR). The compared quantity is
the front face's clamped primary colour per vertex and channel. A vertex is left out when the judge could
accept either side of a discontinuity or the spec leaves it undefined (the oracle's GL_SPEC flags and
undefined masks, the reference's undefined masks): there no single value is right, for any method.

Errors are in colour units and in float32 ulp: ``|x - ref| / ulp32(ref)`` with ulp32 the float32 spacing at
the reference value, floored at 2^-20 like ``oracle_accuracy.ulp`` (so a colour near 0 is not measured in
subnormal steps). The float64 oracle's float64-ulp figure is that times 2^-29.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from hypothesis import HealthCheck, Phase, given, seed, settings
from hypothesis import strategies as st

from conformance import strategies as S
from conformance.measure.methods import comparable
from conformance.measure.oracle_accuracy import ulp
from oracle.bounds import GL_SPEC
from oracle.lighting import shade
from oracle.scene import Scene

__all__ = ["INPUT_REGIONS", "AccuracyInputs", "accuracy_inputs", "draw_scenes", "error_summary", "errors_against",
           "ulp32"]

FLOAT32_TO_64_ULP = 2.0**29

INPUT_REGIONS = S.DOMAINS


def draw_scenes(strategy: st.SearchStrategy[Scene], count: int, seed_value: int) -> list[Scene]:
    """``count`` scenes from ``strategy``, the same ones for the same seed (hypothesis, generate phase only)."""
    out: list[Scene] = []

    @seed(seed_value)
    @settings(max_examples=count, deadline=None, database=None, phases=[Phase.generate],
              suppress_health_check=list(HealthCheck))
    @given(strategy)
    def collect(scene: Scene) -> None:
        out.append(scene)

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        collect()
    return out[:count]


def ulp32(ref: np.ndarray) -> np.ndarray:
    """The float32 spacing at each reference value, floored at 2^-20 (``oracle_accuracy.ulp`` times 2^29)."""
    return np.vectorize(lambda x: ulp(float(x)) * FLOAT32_TO_64_ULP, otypes=[np.float64])(ref)


@dataclass
class AccuracyInputs:
    """The input set with its reference colours, computed once and shared by every method."""

    region: list[str]  # per scene
    scenes: list[Scene]
    reference: list[np.ndarray]  # (N, 4) front clamped primary, float64 rounding of the 50-digit value
    keep: list[np.ndarray]  # (N,) bool: vertices compared

    @property
    def vertex_lights(self) -> int:
        return sum(len(s.vertices) * len(s.enabled_lights) for s in self.scenes)


def _kept(scene: Scene, ref_undefined: np.ndarray) -> np.ndarray:
    judged = shade(scene, error_model=GL_SPEC)
    return ~(judged.ambiguous | judged.undefined_any | ref_undefined)


def accuracy_inputs(per_region: int, seed_value: int = 0, reference: Callable[[Scene], Any] | None = None,
                    regions: Sequence[str] = tuple(INPUT_REGIONS)) -> AccuracyInputs:
    """Draw ``per_region`` scenes of each region and shade each once with the mpmath reference."""
    from oracle.reference import reference_shade

    reference = reference or reference_shade
    inputs = AccuracyInputs([], [], [], [])
    for k, name in enumerate(regions):
        for scene in draw_scenes(INPUT_REGIONS[name](), per_region, seed_value + k):
            scene = comparable(scene)
            r = reference(scene)
            inputs.region.append(name)
            inputs.scenes.append(scene)
            inputs.reference.append(np.asarray(r.as_float64().front.primary, dtype=np.float64))
            inputs.keep.append(_kept(scene, r.undefined_any))
    return inputs


def errors_against(inputs: AccuracyInputs, colours: Sequence[np.ndarray | None]) -> dict[str, dict[str, np.ndarray]]:
    """Per region: ``abs`` and ``ulp`` (flat arrays over kept vertices x 4 channels), ``missing`` (vertices a
    method returned nothing or NaN for)."""
    out: dict[str, dict[str, Any]] = {}
    for name, ref, keep, got in zip(inputs.region, inputs.reference, inputs.keep, colours, strict=True):
        bucket = out.setdefault(name, {"abs": [], "ulp": [], "missing": 0, "vertices": 0})
        bucket["vertices"] += int(keep.sum())
        if got is None:
            bucket["missing"] += int(keep.sum())
            continue
        sel = keep & np.all(np.isfinite(got), axis=1) & np.all(np.isfinite(ref), axis=1)
        bucket["missing"] += int((keep & ~np.all(np.isfinite(got), axis=1)).sum())
        err = np.abs(got[sel] - ref[sel]).ravel()
        bucket["abs"].append(err)
        bucket["ulp"].append(err / ulp32(ref[sel]).ravel())
    for bucket in out.values():
        bucket["abs"] = np.concatenate(bucket["abs"]) if bucket["abs"] else np.zeros(0)
        bucket["ulp"] = np.concatenate(bucket["ulp"]) if bucket["ulp"] else np.zeros(0)
    return out


def _stats(values: np.ndarray) -> tuple[float | None, float | None]:
    if not values.size:
        return None, None
    return float(values.max()), float(np.percentile(values, 99))


def error_summary(per_region: dict[str, dict[str, Any]]) -> dict[str, Any]:
    """max and p99 in colour units and float32 ulp, over all regions and per region (JSON-ready)."""
    def row(abs_: np.ndarray, ulps: np.ndarray, missing: int, vertices: int) -> dict[str, Any]:
        mx, p99 = _stats(abs_)
        umx, up99 = _stats(ulps)
        return {"max_abs": mx, "p99_abs": p99, "max_ulp32": umx, "p99_ulp32": up99, "channels": int(abs_.size),
                "vertices": vertices, "missing_vertices": missing}

    def merged(buckets: list[dict[str, Any]]) -> dict[str, Any]:
        def joined(key: str) -> np.ndarray:
            return np.concatenate([b[key] for b in buckets]) if buckets else np.zeros(0)

        return row(joined("abs"), joined("ulp"), sum(b["missing"] for b in buckets),
                   sum(b["vertices"] for b in buckets))

    regions = {name: merged([b]) for name, b in per_region.items()}
    hard = [b for name, b in per_region.items() if name != "whole_domain"]
    return {"all": merged(list(per_region.values())), "hard_regions": merged(hard), "regions": regions}


def finite_or_none(x: float | None) -> float | None:
    return None if x is None or not math.isfinite(x) else x
