"""The verdict on one input, the same code for every caller: the suite (conformance.harness), ``litmus probe``,
``litmus trace`` and ``litmus fixtures check``.

- ``check_scene``: one probe's result for a scene, judged against GL 2.1 (the vertex rule for the feedback and
  point probes, the pixel rule for the image probe: conformance.verdict.scene), then, if it fails, against the
  backend's known deviations (conformance.verdict.known).
- ``check_stream``: one call stream's "calls" probe result against the oracle's state machine
  (conformance.verdict.stream), each failing draw and the stream's GL errors against the known deviations.

A judgement made here becomes a record through ``conformance.verdict.case.Case``.
"""

from __future__ import annotations

from typing import Any

from conformance.deviations.expectations import NONE as NO_EXPECTATIONS
from conformance.deviations.expectations import Expectations
from conformance.verdict.known import draw_second_look, recognise, recognise_stream
from conformance.verdict.scene import Judgement, judge_image, judge_vertices, oracle_shading
from conformance.verdict.stream import StreamJudgement
from oracle.calls import CallStream
from oracle.glstate.machine import Execution
from oracle.scene import Scene
from oracle.shading import Shading


def check_scene(scene: Scene, result: Any, expectations: Expectations = NO_EXPECTATIONS, *, feature: str = "",
                test: str = "", shading: Shading | None = None) -> Judgement:
    """The verdict on ``result`` (a ProbeResult of the feedback, point or image probe on ``scene``): GL 2.1's,
    or KNOWN where one of ``expectations``' deviations explains a failure. ``feature`` and ``test`` name the
    case for coarse expectations (which mask a test's failures); ``shading``: the oracle's, if already computed."""
    if shading is None and result.status == "ok":
        shading = oracle_shading(scene)  # once for the judgement and the known deviations' look
    exact = judge_image(scene, result, shading) if result.probe == "image" else judge_vertices(scene, result, shading)
    return recognise(scene, result, exact, expectations, feature=feature, test=test, shading=shading)


def check_stream(stream: CallStream, execution: Execution, result: Any,
                 expectations: Expectations = NO_EXPECTATIONS, *, feature: str = "", test: str = "",
                 limits: dict[str, int] | None = None) -> StreamJudgement:
    """The verdict on ``result`` (the calls probe's ProbeResult for ``stream``) against ``execution`` (the
    oracle's state machine on it, run with the backend's ``limits``: GL_MAX_LIGHTS and the stack depths, which
    the known deviations' runs of the machine take too): GL 2.1's, or KNOWN where ``expectations`` explain it."""
    second_look = draw_second_look(expectations, feature=feature, test=test)
    return recognise_stream(stream, execution, result, expectations.error_models, second_look, limits)
