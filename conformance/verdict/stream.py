"""Judging a call stream: every draw's vertex colours, every query's answer, every GL error, and the pixels.

The oracle's state machine (``oracle.glstate.machine.execute``) says what each draw must be lit as, what each query
must return and which errors each call must raise; the backend's "calls" probe (conformance/backends,
``stream_run``) says what it did. The two line up by draw ordinal (a pass-through marker before every draw
command) and by call index.

- Draws: each judgeable draw is judged as a scene (``judge.judge_vertices``) on the feedback vertices that
  came back unclipped, with the draw's own shading (``oracle.glstate.machine.shade_draw``: one segment per lighting
  state inside a Begin/End). A vertex GL did not emit (clipped away, culled) is not judged.
- Queries: within ``QUERY_ABS + QUERY_REL * |expected|`` per value, where the spec defines the value.
- Errors: at each point where errors are read (after every call; inside a Begin/End, after its glEnd, where
  glGetError is no longer an error), the first error the spec requires must be raised and nothing it does not
  require.
- Pixels (when the probe rendered an image): the pixels one triangle of one draw surely makes, over all the
  draws in order and under the depth test where it is on (``oracle.raster.predict_frame``), under
  ``judge.PIXEL_RULE``; a stream with a points or lines draw whose pixels litmus cannot predict, or a draw
  reaching behind the eye, judges no pixel and says why.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from types import SimpleNamespace
from typing import Any

import numpy as np

from conformance.backends.stream_feedback import error_read_points
from conformance.verdict.case import worst_of
from conformance.verdict.scene import (
    PIXEL_RULE,
    Judgement,
    PixelJudgement,
    expected_pixels,
    judge_pixels,
    judge_vertices,
    verdict_of_probe_status,
)
from conformance.vocabulary import STREAM_PROBE, Status
from oracle.bounds import GL_SPEC
from oracle.calls import CallStream
from oracle.glstate.machine import Draw, Execution, shade_draw
from oracle.raster import FrameDraw, clip_coordinates, predict_frame, triangles
from oracle.shading import Shading

QUERY_REL = 1e-5  # GL 2.1 2.1.1: 1 part in 10^5 per operation; a query is a transform at most
QUERY_ABS = 1e-6
MAX_DRAW_MISMATCHES = 4
STREAM_RULE = ("every draw's vertices as a scene (the vertex rule); every query within 1e-6 + 1e-5 |expected|; "
               "every call raises exactly the GL errors the spec requires (inside Begin/End: read after glEnd)")

DrawJudge = Callable[[Draw, Any, Judgement, Shading], Judgement]
"""A second look at a failing draw (conformance.verdict.known recognises known deviations with it)."""


@dataclass(frozen=True)
class ErrorReads:
    """The errors of a stream as compared: the read point of each call, the errors required at each read point
    (and why), those the backend read there (``got``) and after litmus's own marker calls (``injected``), and
    the comparison's entries."""

    read_at: list[int]
    want: dict[int, list[str]]
    why: dict[tuple[int, str], str]
    got: dict[int, set[str]]
    injected: dict[int, set[str]]
    entries: list[dict[str, Any]]


ErrorsJudge = Callable[[CallStream, ErrorReads], tuple[list[dict[str, Any]], list[str], list[str]] | None]
"""A second look at failing errors: None, or (the entries, the problems left, the known deviations' names)."""


@dataclass
class StreamJudgement(Judgement):
    """A stream's verdict, with what was judged of each draw, query and error."""

    draws: list[dict[str, Any]] = field(default_factory=list)
    queries: list[dict[str, Any]] = field(default_factory=list)
    errors: list[dict[str, Any]] = field(default_factory=list)
    problems: list[str] = field(default_factory=list)
    pixels: PixelJudgement | None = None

    def as_dict(self) -> dict[str, Any]:
        out = super().as_dict()
        out.pop("pixels", None)
        if self.pixels is not None:
            out["pixels"] = self.pixels.as_dict()
        return out


def draw_shading(draw: Draw) -> Shading:
    """The draw's verdict material: GL's tolerance model over each of its segments."""
    return shade_draw(draw, error_model=GL_SPEC)


def _draw_rows(draw: Draw, result: Any, rows: np.ndarray) -> SimpleNamespace:
    """The feedback rows of one draw as a feedback ProbeResult over the draw's own vertex numbering."""
    raw = np.asarray(result.vertex_index, dtype=np.int64)[rows]
    n = len(draw.scene.vertices)
    if draw.elements is None:
        index = raw
    else:  # an array draw's marker is the array element: the first draw vertex that used that element
        first: dict[int, int] = {}
        for k, e in enumerate(draw.elements):
            first.setdefault(int(e), k)
        index = np.array([first.get(int(e), -1) for e in raw], dtype=np.int64)
    keep = (index >= 0) & (index < n)
    rows, index = rows[keep], index[keep]
    return SimpleNamespace(status="ok", probe="feedback", colors=np.asarray(result.colors)[rows],
                           window=np.asarray(result.window)[rows], vertex_index=index,
                           polygon=np.asarray(result.polygon)[rows], detail="")


def _judge_draws(execution: Execution, result: Any, second_look: DrawJudge | None,
                 out: StreamJudgement) -> list[Judgement]:
    draw_of = np.asarray(result.draw if result.draw is not None else np.zeros(0), dtype=np.int64)
    judged: list[Judgement] = []
    for d in execution.draws:
        entry: dict[str, Any] = {"draw": d.ordinal, "call": d.call, "path": list(d.path), "primitive": d.primitive,
                                 "vertices": len(d.scene.vertices)}
        if d.vertex_not_judged:
            entry.update(status="not-judged", reason=d.vertex_not_judged)
            out.draws.append(entry)
            continue
        sub = _draw_rows(d, result, np.flatnonzero(draw_of == d.ordinal))
        missing = _missing_points(d, sub)
        if missing:
            out.problems.append(f"draw {d.ordinal} (call {d.call}): GL returned nothing for point(s) "
                                f"{missing[:8]} inside the clip volume")
        if len(sub.vertex_index) == 0:  # nothing came back to judge: no shading needed
            entry.update(status="pass", observed=0, failed=0, worst_ratio=0.0, mismatches=[])
            out.draws.append(entry)
            continue
        shading = draw_shading(d)
        lit = len(shading.front.primary)  # the vertices of complete primitives (the segments cover no others)
        stray = np.asarray(sub.vertex_index) >= lit
        if stray.any():
            out.problems.append(f"draw {d.ordinal} (call {d.call}): GL returned vertex(es) "
                                f"{sorted(set(np.asarray(sub.vertex_index)[stray].tolist()))[:8]} of no complete "
                                f"{d.primitive} primitive")
            keep = ~stray
            sub = SimpleNamespace(**{**vars(sub), "colors": sub.colors[keep], "window": sub.window[keep],
                                     "vertex_index": sub.vertex_index[keep], "polygon": sub.polygon[keep]})
            if not keep.any():
                entry.update(status="fail", observed=0, failed=int(stray.sum()), worst_ratio=0.0, mismatches=[])
                out.draws.append(entry)
                continue
        j = judge_vertices(d.scene, sub, shading, primitive=d.primitive)
        if j.status >= Status.FAIL and second_look is not None:
            j = second_look(d, sub, j, shading)
        entry.update(status=j.status.label, observed=len(sub.vertex_index), failed=j.failed,
                     worst_ratio=j.worst_ratio, mismatches=[m.as_dict() for m in j.mismatches[:MAX_DRAW_MISMATCHES]])
        if j.known:
            entry["known"] = list(j.known)
        out.draws.append(entry)
        judged.append(j)
    return judged


def _missing_points(draw: Draw, sub: Any) -> list[int]:
    """The vertices of a GL_POINTS draw safely inside the clip volume that GL returned nothing for (a point is
    never culled, and one inside the volume is never clipped: GL 2.1 2.12, 5.3)."""
    if draw.primitive != "points" or len(draw.scene.vertices) == 0:
        return []
    clip = clip_coordinates(draw.scene)
    w = clip[:, 3]
    inside = (w > 0) & np.all(np.abs(clip[:, :3]) < 0.99 * w[:, None], axis=1)
    seen = set(np.asarray(sub.vertex_index, dtype=np.int64).tolist())
    return [int(i) for i in np.flatnonzero(inside) if int(i) not in seen]


def _judge_queries(execution: Execution, result: Any, out: StreamJudgement) -> None:
    got = {int(q["index"]): q for q in (result.state or {}).get("queries", [])}
    for q in execution.queries:
        if q.name == "glGetError":
            continue  # the probe reads errors after every call; they are judged call by call below
        entry: dict[str, Any] = {"call": q.call, "query": f"{q.name}({', '.join(map(str, q.args))})",
                                 "expected": list(q.value)}
        seen = got.get(q.call)
        if not q.defined:
            entry.update(status="not-judged", reason="the spec leaves this value undefined")
        elif seen is None:
            entry.update(status="fail", reason="the backend returned no value")
        else:
            value = np.asarray(seen.get("value", []), dtype=np.float64).reshape(-1)
            want = np.asarray(q.value, dtype=np.float64).reshape(-1)
            entry["observed"] = value.tolist()
            if value.shape != want.shape:
                entry.update(status="fail", reason=f"{len(value)} values, expected {len(want)}")
            else:
                ok = np.abs(value - want) <= QUERY_ABS + QUERY_REL * np.abs(want)
                entry["status"] = "pass" if bool(ok.all()) else "fail"
        out.queries.append(entry)
        if entry["status"] == "fail":
            reason = f" ({entry['reason']})" if "reason" in entry else ""
            out.problems.append(f"call {q.call}: {entry['query']} returned {entry.get('observed')}, "
                                f"expected {entry['expected']}{reason}")


def compare_errors(stream: CallStream, want: dict[int, list[str]], why: dict[tuple[int, str], str],
                    got: dict[int, set[str]]) -> tuple[list[dict[str, Any]], list[str]]:
    """At each read point: the first error required there must be raised, and nothing not required."""
    text = {k: str(c) for k, c in enumerate(stream.calls)}
    entries, problems = [], []
    for k in sorted(set(want) | set(got)):
        w, g = want.get(k, []), got.get(k, set())
        missing = [w[0]] if w and w[0] not in g else []
        extra = sorted(g - set(w))
        entries.append({"call": k, "text": text.get(k, "?"), "expected": w, "observed": sorted(g),
                        "status": "fail" if missing or extra else "pass"})
        for m in missing:
            problems.append(f"call {k}: {text.get(k)} must raise {m} ({why[(k, m)]}); GL raised "
                            f"{sorted(g) or 'nothing'}")
        for x in extra:
            problems.append(f"call {k}: {text.get(k)} raised {x}, which the spec does not require there")
    return entries, problems


def _judge_errors(stream: CallStream, execution: Execution, result: Any, out: StreamJudgement,
                  second_look: ErrorsJudge | None) -> list[str]:
    """Errors against the spec's; where they differ, a second look (``conformance.verdict.known``'s: the names of
    the known deviations that explain every difference, the errors then known). An implementation with one error
    flag records only the first error of a Begin/End (GL 2.1 2.5), so later ones may be missing."""
    read_at = [k for k, _ in error_read_points(stream)]
    want: dict[int, list[str]] = {}
    why: dict[tuple[int, str], str] = {}
    for e in execution.errors:
        k = read_point(read_at, e.call)
        if e.error not in want.setdefault(k, []):
            want[k].append(e.error)
        why.setdefault((k, e.error), e.why)
    got: dict[int, set[str]] = {}
    injected: dict[int, set[str]] = {}  # read after a marker call of litmus's own, at the read point it falls in
    for e in result.gl_errors or []:
        target = injected if e.get("injected") else got
        target.setdefault(int(e.get("index", -1)), set()).add(str(e.get("error")))
    entries, problems = compare_errors(stream, want, why, got)
    marker_problems = [f"call {k}: litmus's own marker call raised {', '.join(sorted(v))}"
                       for k, v in sorted(injected.items())]
    problems += marker_problems
    known: list[str] = []
    if problems and second_look is not None:
        again = second_look(stream, ErrorReads(read_at, want, why, got, injected, entries))
        if again is not None:
            entries, problems, known = again
    out.errors.extend(entries)
    out.problems.extend(problems)
    return known


def read_point(read_at: list[int], call: int) -> int:
    """The read point (a call index) where the errors of ``call`` are read."""
    return read_at[call] if 0 <= call < len(read_at) else call


def judge_stream(stream: CallStream, execution: Execution, result: Any, second_look: DrawJudge | None = None,
                 second_look_errors: ErrorsJudge | None = None) -> StreamJudgement:
    """The verdict on one stream's "calls" probe result against the oracle's execution of it, with a second look
    at each failing draw and at failing errors where given (``conformance.verdict.known.recognise_stream`` judges
    a failing stream again under the known deviations' models)."""
    if result.status != "ok":
        return StreamJudgement(verdict_of_probe_status(result.status), STREAM_PROBE, rule=STREAM_RULE,
                               detail=result.detail or "")
    out = StreamJudgement(Status.PASS, STREAM_PROBE, rule=STREAM_RULE)
    seen = int((result.state or {}).get("draws", -1))
    if seen != len(execution.draws):
        out.problems.append(f"the backend executed {seen} draw commands, the oracle {len(execution.draws)}: "
                            "draws cannot be matched")
        judged: list[Judgement] = []
    else:
        judged = _judge_draws(execution, result, second_look, out)
    _judge_queries(execution, result, out)
    known_errors = _judge_errors(stream, execution, result, out, second_look_errors)
    if getattr(result, "image", None) is not None:
        out.pixels = judge_stream_pixels(execution, np.asarray(result.image, dtype=np.float64))
        if out.pixels.status >= Status.FAIL:
            out.problems.append(f"pixels: {out.pixels.detail}")
    statuses = [j.status for j in judged] + ([Status.FAIL] if out.problems else [])
    if out.pixels is not None and out.pixels.status >= Status.FAIL:
        statuses.append(out.pixels.status)
    worst = worst_of(statuses, known=bool(known_errors))  # a known draw is KNOWN in the order already
    failing = [j for j in judged if j.status >= Status.FAIL] or [j for j in judged if j.status == Status.KNOWN]
    out.status = worst
    out.vertices = sum(j.vertices for j in judged)
    out.failed = sum(j.failed for j in judged) + len(out.problems)
    out.ambiguous = sum(j.ambiguous for j in judged)
    out.worst_ratio = max((j.worst_ratio for j in judged), default=0.0)
    out.mismatches = [m for j in failing[:1] for m in j.mismatches]
    known = sorted({k for j in judged for k in j.known} | set(known_errors))
    if known:
        out.known = tuple(known)
    if out.status == Status.KNOWN:
        out.exact_status = Status.FAIL.label
    parts = [f"{len(execution.draws)} draws ({sum(1 for d in out.draws if d['status'] != 'not-judged')} judged)",
             f"{len(out.queries)} queries", f"{sum(len(e['expected']) for e in out.errors)} required GL errors"]
    out.detail = "; ".join(parts + out.problems[:6])
    return out


def _frame_draw(d: Draw) -> FrameDraw:
    """A draw as the frame prediction takes it: its pixels judged only if litmus predicts them and its scene holds
    its own primitive (a scene of an incomplete primitive is "points")."""
    judged = not (d.pixel_not_judged or d.vertex_not_judged) and d.scene.primitive == d.primitive
    return FrameDraw(d.scene, d.cull, d.depth, judged, d.depth_epoch, d.color_epoch, d.primitive)


def judge_stream_pixels(execution: Execution, image: np.ndarray) -> PixelJudgement:
    """The pixels one triangle of one draw surely makes, over every draw of the stream or frame in order and
    under the depth test where it is on (``oracle.raster.predict_frame``), under PIXEL_RULE."""
    height, width = image.shape[:2]
    draws = [d for d in execution.draws if len(d.scene.vertices)]
    judgeable = [d for d in draws if not (d.pixel_not_judged or d.vertex_not_judged)
                 and triangles(d.primitive, len(d.scene.vertices))]
    if not judgeable:  # decided without predicting a pixel
        reasons = sorted({d.pixel_not_judged or d.vertex_not_judged for d in execution.draws} - {""})
        return PixelJudgement(Status.UNSUPPORTED, "image", rule=PIXEL_RULE,
                              detail="not judged: " + ("; ".join(reasons[:3]) or "no draw of triangles"))
    for d in draws:
        why = d.pixel_not_judged or d.vertex_not_judged
        if why and not triangles(d.primitive, len(d.scene.vertices)):  # its size may not be 1: its pixels unknown
            return PixelJudgement(Status.UNSUPPORTED, "image", rule=PIXEL_RULE,
                                  detail=f"not judged: draw {d.ordinal} (call {d.call}) draws {d.primitive}, whose "
                                         f"pixels litmus does not predict ({why})")
        if np.any(clip_coordinates(d.scene)[:, 3] <= 0) and triangles(d.primitive, len(d.scene.vertices)):
            return PixelJudgement(Status.UNSUPPORTED, "image", rule=PIXEL_RULE,
                                  detail=f"not judged: draw {d.ordinal} (call {d.call}) reaches behind the eye")
    frame = predict_frame([_frame_draw(d) for d in draws], width, height)
    exp = np.zeros((height, width, 4))
    lim = np.zeros((height, width, 4))
    mask = np.zeros((height, width), dtype=bool)
    for k in np.unique(frame.draw[frame.mask]):
        d = draws[int(k)]
        e, lm, mk = expected_pixels(d.scene, frame.of_draw(int(k)), width, height, draw_shading(d))
        exp[mk], lim[mk] = e[mk], lm[mk]
        mask |= mk
    return judge_pixels(image, exp, lim, mask)
