"""Recognising known deviations: a failing case is *known* when a deviation's model predicts what was observed.

A scene's model is a set of lighting-equation models (``conformance.deviations.scene_models``): the oracle with
their variant computes what the implementation computes instead, with the same error bounds and the same
tolerance rules as the exact judgement. A failure is tried against each model that changes this scene's
prediction, then against combinations of them (smallest first), so a scene that meets two deviations is known
under both names. An observation that no model predicts stays a failure: a new bug inside a known deviation's
region is still seen. Coarse expectations (no model) mask every failure of their (feature, test, probe).

A call stream's models are state-machine models (``conformance.deviations.stream_models``): its errors are
judged again where a model moves the reads, then the whole stream under each model that has the backend run
another stream, other draws or another material (and under all of them together). A deviation's minimal scene
or stream that matches GL 2.1 is *fixed* (``fixed_verdict``).
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import replace
from itertools import combinations
from typing import Any

import numpy as np

from conformance.deviations.expectations import Deviation, Expectations
from conformance.deviations.stream_models import StreamDeviation
from conformance.deviations.variants import shading_variant
from conformance.verdict.scene import (
    Judgement,
    PixelJudgement,
    judge_image,
    judge_vertices,
    oracle_shading,
    predicted_colours,
)
from conformance.verdict.stream import (
    DrawJudge,
    ErrorReads,
    ErrorsJudge,
    StreamJudgement,
    compare_errors,
    judge_stream,
    read_point,
)
from conformance.vocabulary import Status
from oracle.calls import CallStream
from oracle.glstate import DrawVariant, Execution, Machine, execute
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
    single = {d.name: oracle_shading(scene, shading_variant(d.model)) for d in deviations}
    active = [d for d in deviations if _changes_prediction(exact, single[d.name])]
    for size in range(1, min(len(active), MAX_COMBINED) + 1):
        for combo in combinations(active, size):
            yield combo, (single[combo[0].name] if size == 1 else
                          oracle_shading(scene, shading_variant(tuple(v for d in combo for v in d.model))))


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


def draw_second_look(expectations: Expectations, *, feature: str, test: str) -> DrawJudge:
    """A stream's second look at a failing draw: the draw's scene recognised as a scene case is."""

    def second_look(draw: Any, sub: Any, judgement: Judgement, shading: Shading) -> Judgement:
        return recognise(draw.scene, sub, judgement, expectations, feature=feature, test=test, shading=shading)

    return second_look


# --------------------------------------------------------------------------------------------------------------
# Call streams


def recognise_stream(stream: CallStream, execution: Execution, result: Any, error_models: dict[str, StreamDeviation],
                     second_look: DrawJudge | None = None, limits: dict[str, int] | None = None) -> StreamJudgement:
    """The verdict on one stream's "calls" probe result, known deviations recognised: its errors judged again
    under each ``moved_reads`` model of ``error_models`` where they fail; a failure judged again under each model
    that runs another stream, other draws or another material, then under all of those together: known if that
    explains it. ``limits``: the backend's GL_MAX_LIGHTS and stack depths, for the state machine's runs."""
    errors_look = _moved_reads_look(error_models) if error_models else None
    exact = judge_stream(stream, execution, result, second_look, errors_look)
    if exact.status < Status.FAIL or not error_models:
        return exact
    runs = {name: m for name, m in error_models.items()
            if m.rewrite is not None or m.draws is not None or m.materials is not None}
    tries = [{name: m} for name, m in runs.items()] + ([runs] if len(runs) > 1 else [])
    for models in tries:
        again = judge_stream(stream, _model_execution(stream, list(models.values()), limits or {}), result,
                             second_look, errors_look)
        if again.status < Status.FAIL:
            names = "+".join(models)
            again.status, again.exact_status = Status.KNOWN, exact.status.label
            again.known = tuple(sorted({*again.known, *models}))
            again.detail = f"known ({names}): " + again.detail
            return again
    return exact


def _model_execution(stream: CallStream, models: list[StreamDeviation], limits: dict[str, int]) -> Execution:
    """The state machine on the stream as the models have the backend run it: each ``rewrite`` in turn, with
    the draws of the (first) ``draws`` model and the materials of the (first) ``materials`` model."""
    for model in models:
        if model.rewrite is not None:
            stream = model.rewrite(stream)
    redraw = next((m.draws for m in models if m.draws is not None), None)
    held = next((m.materials(stream, Machine) for m in models if m.materials is not None), None)
    if redraw is None and held is None:
        return execute(stream, **limits)
    return execute(stream, **limits, variant=DrawVariant(redraw, held or {}))


def _moved_reads_look(error_models: dict[str, StreamDeviation]) -> ErrorsJudge:
    """The second look at failing errors: the first ``moved_reads`` model whose moved reads explain every
    difference, its entries then known where the exact comparison failed."""

    def second_look(stream: CallStream, reads: ErrorReads) -> tuple[list[dict[str, Any]], list[str], list[str]] | None:
        def at(call: int) -> int:
            return read_point(reads.read_at, call)

        for name, model in error_models.items():
            if model.moved_reads is None:
                continue
            predicted = {k: list(v) for k, v in reads.want.items()}
            reasons = dict(reads.why)
            failed = {e["call"] for e in reads.entries if e["status"] == "fail"} | {at(k) for k in reads.injected}
            for failing, nxt in model.moved_reads(stream).items():
                k, n = at(failing), at(nxt)
                if k not in failed and n not in failed:  # read as the spec has it: nothing to explain here
                    continue
                moved = predicted.pop(k, []) or ["GL_INVALID_OPERATION"]
                predicted[n] = [*moved, *(e for e in predicted.get(n, []) if e not in moved)]
                for e in moved:
                    why = reads.why.get((k, e), f"known deviation {name}: read at call {k} failed")
                    reasons.setdefault((n, e), why)
            # a marker call stands where the model's moved read is: its read is that read
            seen = {k: set(v) for k, v in reads.got.items()}
            for k, v in reads.injected.items():
                seen.setdefault(at(k), set()).update(v)
            model_entries, model_problems = compare_errors(stream, predicted, reasons, seen)
            if not model_problems:
                for entry, exact in zip(model_entries, _index(reads.entries, model_entries), strict=True):
                    entry["status"] = "known" if exact == "fail" else entry["status"]
                return model_entries, [], [name]
        return None

    return second_look


def _index(exact: list[dict[str, Any]], model: list[dict[str, Any]]) -> list[str]:
    """The exact comparison's status at each read point of the model's comparison ("pass" where it had none)."""
    status = {e["call"]: e["status"] for e in exact}
    return [status.get(e["call"], "pass") for e in model]


# --------------------------------------------------------------------------------------------------------------
# A deviation's minimal case replayed


def fixed_verdict(exact: Judgement, deviation: Deviation, expectations: Expectations, allow_fixed: bool) -> Judgement:
    """The verdict on a deviation's minimal scene or stream that matches GL 2.1 (``exact``, one probe's): the
    backend no longer has it, a failure unless ``allow_fixed``."""
    source = expectations.source or "the expectations"
    where = ("its minimal stream matches GL 2.1" if deviation.stream is not None
             else f"its minimal scene matches GL 2.1 on the {exact.probe} probe")
    detail = (f"deviation {deviation.name!r} is fixed: {where}; remove it from {source}"
              + (" (allowed by --allow-fixed)" if allow_fixed else " (or pass --allow-fixed)"))
    return replace(exact, status=Status.PASS if allow_fixed else Status.FAIL, detail=detail)
