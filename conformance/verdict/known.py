"""Recognising known deviations: a failing case is *known* when a deviation's model predicts what was observed.

A model is a set of the oracle's deviation variants (``oracle.deviations``): the oracle with them computes
what the implementation computes instead, with the same error bounds and the same tolerance rules as the
exact judgement. A failure is tried against each model that changes this scene's prediction, then against
combinations of them (smallest first), so a scene that meets two deviations is known under both names. An
observation that no model predicts stays a failure: a new bug inside a known deviation's region is still
seen. Coarse expectations (no model) mask every failure of their (feature, test, probe).
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import replace
from itertools import combinations
from typing import Any

import numpy as np

from conformance.expectations import Deviation, Expectations
from conformance.verdict.scene import (
    Judgement,
    PixelJudgement,
    judge_image,
    judge_vertices,
    oracle_shading,
    predicted_colours,
)
from conformance.vocabulary import Status
from oracle.scene import Scene
from oracle.shading import Shading

MAX_COMBINED = 3  # models combined at most: more than three deviations in one scene is not a known case


def _changes_prediction(exact: Shading, model: Shading) -> bool:
    for face in ("front", "back"):
        a, b = exact.face(face), model.face(face)
        for name in ("primary", "secondary"):
            if not np.array_equal(getattr(a, name), getattr(b, name), equal_nan=True):
                return True
    return False


def _candidates(scene: Scene, deviations: Sequence[Deviation],
                exact: Shading) -> Iterator[tuple[tuple[Deviation, ...], Shading]]:
    """The models that change this scene's prediction, alone, then in combinations (smallest first), each with
    its shading (a single model's is the one already computed to see whether it changes anything)."""
    single = {d.name: oracle_shading(scene, d.model) for d in deviations}
    active = [d for d in deviations if _changes_prediction(exact, single[d.name])]
    for size in range(1, min(len(active), MAX_COMBINED) + 1):
        for combo in combinations(active, size):
            yield combo, (single[combo[0].name] if size == 1 else
                          oracle_shading(scene, tuple(v for d in combo for v in d.model)))


def recognise(scene: Scene, result: Any, judgement: Judgement, expectations: Expectations, *, feature: str,
              test: str, shading: Shading | None = None) -> Judgement:
    """``judgement`` unchanged unless it fails and a known deviation explains it; then a KNOWN judgement with
    the deviations' names and, per mismatching vertex, the model's prediction."""
    if judgement.status < Status.FAIL or not expectations.deviations:
        return judgement
    if judgement.status == Status.FAIL and scene.lighting and expectations.models:
        exact = shading or oracle_shading(scene)
        for combo, model in _candidates(scene, expectations.models, exact):
            if judgement.probe == "image":
                again: Judgement = judge_image(scene, result, model)
            else:
                again = judge_vertices(scene, result, model)
            if again.status <= Status.AMBIGUOUS:
                return _known(judgement, again, tuple(d.name for d in combo), model)
    for d in expectations.deviations:
        if d.masks(feature, test, judgement.probe):
            return replace(judgement, status=Status.KNOWN, known=(d.name,), coarse=True,
                           exact_status=judgement.status.label)
    return judgement


def _known(exact: Judgement, model: Judgement, names: tuple[str, ...], shading: Shading) -> Judgement:
    mismatches = exact.mismatches
    if not isinstance(exact, PixelJudgement):
        mismatches = [replace(m, predicted=predicted_colours(shading, exact.probe, m.face, m.vertex))
                      for m in exact.mismatches]
    return replace(exact, status=Status.KNOWN, known=names, exact_status=exact.status.label,
                   model_worst_ratio=model.worst_ratio, mismatches=mismatches)
