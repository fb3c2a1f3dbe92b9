"""Judging traced programs end to end (``litmus trace``): every draw of every frame re-run on a backend through
the scene probes, and each frame's own image judged pixel by pixel.

For each trace (apitrace's, or one made by building and tracing a C program: ``conformance.trace.inputs``),
the oracle's state machine runs the calls (``conformance.trace.draws``) and says, per draw, the Scene it was lit
under and why it may not be judged. A judgeable draw whose one lighting state covers all its vertices is re-run
as ``draw.scene`` through the feedback and point probes; a draw with glMaterial calls between its vertices
(several segments, 2.6.3) runs each segment's scene through the point probe. Each is judged like a suite case
(``judge_vertices``, then ``recognise`` for the known deviations), unlit draws included (the oracle passes the
colour through). A frame's snapshot is the program's own picture, replayed by glretrace on Mesa through GLX
(``conformance.trace.frames``), not the backend's: its pixels are judged with ``judge_stream_pixels`` over the
frame's own draws.

Records go to DIR/results.jsonl like a suite run's: a case per judged draw and probe and per frame (feature
``traces``), a ``trace`` record per trace (its frames, draws and unmodelled calls, for its page) and a ``test``
record per trace (passed unless a case of it is a new failure).
"""

from __future__ import annotations

import json
import shutil
import sys
import tempfile
import time
from collections.abc import Sequence
from dataclasses import dataclass, replace
from functools import cached_property
from pathlib import Path
from types import SimpleNamespace
from typing import Any, TextIO

from conformance.deviations.expectations import NONE as NO_EXPECTATIONS
from conformance.deviations.expectations import Expectations
from conformance.harness import Check, Session
from conformance.trace import dump, frames
from conformance.trace.coverage import Coverage, combined, coverage
from conformance.trace.draws import (
    FrameDraws,
    cited,
    frame_draws,
    not_judged,
    provenance,
    renumbered,
    summary,
    unmodelled_counts,
)
from conformance.trace.dump import TraceTooLarge
from conformance.trace.dump_lines import DumpFormatError
from conformance.trace.inputs import TraceInput, TraceInputError, check_inputs, prepare
from conformance.trace.programs import TIMEOUT_S, TraceToolError
from conformance.verdict.case import Case, worst_of
from conformance.verdict.check import check_scene
from conformance.verdict.scene import (
    MAX_MISMATCHES_KEPT,
    PIXEL_RULE,
    Judgement,
    Mismatch,
    PixelJudgement,
    judge_pixels,
    oracle_shading,
)
from conformance.verdict.stream import draw_shading, judge_stream_pixels
from conformance.vocabulary import VERTEX_PROBES, Status
from oracle.calls import stream_problems
from oracle.glstate.machine import Draw, Execution, StreamLimitError, check_limits
from oracle.scene import Scene

FEATURE = "traces"
PIXEL_SOURCE = ("the program's own frame, replayed by apitrace's glretrace on Mesa (llvmpipe through GLX under "
                "Xvfb), not on the backend")
IMAGES = Path("images") / "traces"  # under the report directory: the report copies images/ with it


def draw_test(name: str, frame: int, draw: int) -> str:
    return f"{name} frame {frame} draw {draw}"


def frame_test(name: str, frame: int) -> str:
    return f"{name} frame {frame}"


def _combined(parts: Sequence[tuple[int, Judgement]], probe: str) -> Judgement:
    """One judgement over a draw's segments (``(first vertex, judgement)``), vertices in the draw's numbering."""
    judged = [j for _, j in parts]
    status = worst_of(judged)
    mismatches: list[Mismatch] = [replace(m, vertex=m.vertex + start) for start, j in parts for m in j.mismatches]
    known = tuple(sorted({k for j in judged for k in j.known}))
    ratios = [j.model_worst_ratio for j in judged if j.model_worst_ratio is not None]
    exact = [Status.from_label(j.exact_status) for j in judged if j.exact_status]
    details = [f"segment {k} (from vertex {start}): {j.detail}" for k, (start, j) in enumerate(parts) if j.detail]
    return Judgement(status, probe, vertices=sum(j.vertices for j in judged), failed=sum(j.failed for j in judged),
                     ambiguous=sum(j.ambiguous for j in judged), worst_ratio=max(j.worst_ratio for j in judged),
                     mismatches=mismatches[:MAX_MISMATCHES_KEPT], rule=judged[0].rule, known=known,
                     coarse=any(j.coarse for j in judged), exact_status=worst_of(exact).label if exact else "",
                     model_worst_ratio=max(ratios) if ratios else None,
                     detail="; ".join([f"{len(parts)} segments (glMaterial between vertices, 2.6.3)", *details]))


class TraceRun:
    """One ``litmus trace`` run: a Session on the backend (with the expectations it recognises), the report
    directory, whether frames are judged."""

    def __init__(self, session: Session, report_dir: Path, *, judge_frames: bool = True, err: TextIO | None = None):
        self.session = session
        self.report_dir = Path(report_dir)
        self.judge_frames = judge_frames
        self.err = err or sys.stderr
        self.worst = Status.PASS  # the worst verdict of any case so far

    # -- one draw --------------------------------------------------------------------------------------

    def _checked(self, scene: Scene, result: Any, test: str, shading: Any) -> Judgement:
        return check_scene(scene, result, self.session.expectations, feature=FEATURE, test=test, shading=shading)

    def judge_draw(self, draw: Draw, test: str) -> list[tuple[Judgement, Any, Scene]]:
        """(judgement, probe result, the scene to record) per probe the draw is judged through (see the module
        docstring); for a draw of several segments, one point-probe judgement over them all, recorded with the
        scene of its worst segment."""
        n = len(draw.scene.vertices)
        segments = draw.segments
        out = []
        if len(segments) == 1 and segments[0].start == 0 and segments[0].stop == n:
            shading = draw_shading(draw)
            for probe in VERTEX_PROBES:
                result = self.session.run_probe(probe, draw.scene)
                out.append((self._checked(draw.scene, result, test, shading), result, draw.scene))
            return out
        parts, errors = [], []
        for seg in segments:
            shading = oracle_shading(seg.scene)
            result = self.session.run_probe("point", seg.scene)
            parts.append((seg.start, self._checked(seg.scene, result, test, shading)))
            errors.extend(getattr(result, "gl_errors", []) or [])
        worst = max(range(len(parts)), key=lambda k: (parts[k][1].status, parts[k][1].worst_ratio))
        return [(_combined(parts, "point"), SimpleNamespace(gl_errors=errors), segments[worst].scene)]

    def record_draw(self, name: str, fd: FrameDraws, draw: Draw) -> Status:
        """Judge and record one draw; its worst verdict (PASS when it is not judged)."""
        reason = not_judged(draw)
        if reason:
            return Status.PASS
        test = draw_test(name, fd.frame.index, draw.ordinal)
        check = Check(self.session, FEATURE, test)
        extra = {"trace": name, "frame": fd.frame.index, "draw": draw.ordinal,
                 "call_number": fd.frame.call_numbers[draw.call], "lit": draw.scene.lighting,
                 "provenance": provenance(draw, fd.frame)}
        judged = self.judge_draw(draw, test)
        for judgement, result, scene in judged:
            check.record(scene, judgement, result, **extra)  # the same record (scene, errors) as a suite case
        return worst_of(judgement for judgement, _, _ in judged)

    # -- one frame's pixels ------------------------------------------------------------------------------

    def judge_frame(self, fd: FrameDraws, png: Path | None, why_none: str) -> tuple[PixelJudgement, Any]:
        """The frame's snapshot judged over its own draws (``why_none``: why there is no snapshot); alpha is not
        observed (glretrace's snapshots have none), so each pixel's alpha is taken as expected."""
        if png is None:
            return PixelJudgement(Status.UNSUPPORTED, "image", rule=PIXEL_RULE, detail=f"not judged: {why_none}"), None
        reasons = sorted({d.pixel_not_judged or d.vertex_not_judged for d in fd.draws})
        if all(reasons):  # no draw's pixels can be judged: say why without predicting any (judge_stream_pixels would)
            return PixelJudgement(Status.UNSUPPORTED, "image", rule=PIXEL_RULE,
                                  detail="not judged: " + ("; ".join(reasons[:3]) or "no draw")), None
        image = frames.read_frame(png)
        px = judge_stream_pixels(SimpleNamespace(draws=list(fd.draws)), image)
        if px.expected_image is not None:
            image = image.copy()
            image[..., 3] = px.expected_image[..., 3]
            px = judge_pixels(image, px.expected_image, px.tolerance_image, px.judged_mask)
        return px, image

    def record_frame(self, name: str, fd: FrameDraws, png: Path | None, why_none: str) -> Status:
        px, observed = self.judge_frame(fd, png, why_none)
        f = fd.frame
        px.detail = renumbered(px.detail, f)
        details: dict[str, Any] = {"trace": name, "frame": f.index, "call_number": f.call_numbers[-1],
                                   "pixel_source": PIXEL_SOURCE}
        if png is not None:
            details["snapshot"] = png.relative_to(self.report_dir.resolve()).as_posix()
        if px.status >= Status.FAIL and px.expected_image is not None and observed is not None:
            details["images"] = self.session.save_images(px, observed)
        case = Case.of_judgement(px.as_dict(), feature=FEATURE, test=frame_test(name, f.index), backend="glretrace",
                                 **details)
        self.session.recorder.write_case(case)
        return px.status

    # -- one trace -------------------------------------------------------------------------------------

    def snapshots(self, item: TraceInput) -> tuple[dict[int, Path], str]:
        """Frame index -> its PNG under DIR/images/traces/<name>/, or ({}, why there are none)."""
        if not self.judge_frames:
            return {}, "--no-frames"
        try:
            return frames.snapshots(item.trace, self.report_dir.resolve() / IMAGES / item.name), ""
        except TraceToolError as exc:
            first = str(exc).splitlines()[0]
            print(f"litmus trace: {item.name}: no frame images: {first}", file=self.err)
            return {}, f"no snapshot: {first}"

    def check(self, loaded: LoadedTrace) -> Status:
        """Judge one trace (read by ``load``) and record it; the worst verdict of its cases, FAIL where no lit draw
        of it is judged (conformance.trace.coverage)."""
        item, per_frame, execution = loaded.item, loaded.per_frame, loaded.execution
        images, why_none = ({}, NO_FRAME_END) if loaded.whole_frame else self.snapshots(item)
        self.session.recorder.write(self.trace_record(item, per_frame, execution, images, why_none,
                                                      loaded.coverage))
        verdicts = []
        for fd in per_frame:
            verdicts += [self.record_draw(item.name, fd, draw) for draw in fd.draws]
            if self.judge_frames:
                png = images.get(fd.frame.index)
                reason = why_none or ("" if png is not None else "glretrace gave no snapshot of this frame")
                verdicts.append(self.record_frame(item.name, fd, png, reason))
        worst = worst_of(verdicts)
        if loaded.coverage.judged == 0:  # nothing judged is never a pass
            worst = worst_of([worst, Status.FAIL])
        failed = worst >= Status.FAIL
        self.session.recorder.write({"type": "test", "nodeid": f"trace {item.name}", "feature": FEATURE,
                                     "outcome": "failed" if failed else "passed"})
        return worst

    def trace_record(self, item: TraceInput, per_frame: list[FrameDraws], execution: Any, images: dict[int, Path],
                     why_none: str, judged: Coverage) -> dict[str, Any]:
        """The trace as its page lists it: frames with their draws (and why a draw is not judged), the calls litmus
        does not model, the GL errors the spec requires of the program."""
        root = self.report_dir.resolve()
        out_frames = []
        for fd in per_frame:
            f = fd.frame
            png = images.get(f.index)
            out_frames.append({
                "frame": f.index, "first_call_number": f.call_numbers[f.first] if f.first < len(f.calls) else None,
                "last_call_number": f.call_numbers[-1], "calls": len(f.calls) - f.first,
                "snapshot": png.relative_to(root).as_posix() if png is not None else None,
                "no_snapshot": "" if png is not None else why_none or "glretrace gave no snapshot of this frame",
                "draws": [summary(d, f) for d in fd.draws]})
        last = per_frame[-1].frame if per_frame else None
        errors = [] if execution is None or last is None else [
            {**cited(last, e.call), "error": e.error, "why": renumbered(e.why, last)} for e in execution.errors]
        return {"type": "trace", "trace": item.name, "trace_file": str(item.trace),
                "source": str(item.source) if item.source else None, "calls": len(last.calls) if last else 0,
                "frames": out_frames, "unmodelled": unmodelled_counts(execution), "gl_errors": errors,
                "pixel_source": PIXEL_SOURCE, "frames_judged": self.judge_frames,
                "backend": self.session.backend_name, "coverage": judged.to_json()}


@dataclass
class LoadedTrace:
    """A trace read and run through the state machine, before anything is judged: its frames' draws, the
    execution, and whether it had no frame end (then its calls are one frame with no image)."""

    item: TraceInput
    per_frame: list[FrameDraws]
    execution: Execution | None
    whole_frame: bool
    nothing: str = ""  # why no draw of it can be judged ("" when one can): then it is never a pass

    @cached_property
    def coverage(self) -> Coverage:
        """Its lit draws, how many are judged, why the rest are not (computed once, for the verdict, the trace's
        record and the run's summary line)."""
        return coverage(self.per_frame)


def load(item: TraceInput) -> LoadedTrace:
    """Read a trace's calls (apitrace dump and pickle) and run them through the state machine. TraceInputError
    (or the DumpFormatError, TraceTooLarge of reading it) for a trace that cannot be judged: one apitrace reads
    no call in, one beyond the state machine's limits, one whose modelled calls do not all parse. One that gives
    litmus nothing to judge (no draw, or no draw whose colours it can predict) is read, with ``nothing`` saying
    why: it is judged and never a pass."""
    stream = dump.whole(item.trace)
    if not stream.calls:
        raise TraceInputError("apitrace reads no call in it (an empty or truncated trace)")
    try:
        check_limits(stream)
    except StreamLimitError as exc:
        raise TraceInputError(f"too large: {exc}") from None
    found = dump.frames_of(stream)
    whole_frame = not found
    if whole_frame:  # no glXSwapBuffers: the whole trace as one frame, with no image
        found = [dump.TraceFrame(0, stream, tuple(stream.meta["call_numbers"]), 0)]
    problems = stream_problems(found[-1].calls)
    if problems:  # the state machine runs only streams whose modelled calls all parse
        more = f" (and {len(problems) - 1} more)" if len(problems) > 1 else ""
        raise TraceInputError(f"a call litmus models has arguments it cannot read: {problems[0]}{more}")
    per_frame, execution = frame_draws(found)
    return LoadedTrace(item, per_frame, execution, whole_frame,
                       nothing_to_judge(per_frame, len(stream.calls), whole_frame))


def nothing_to_judge(per_frame: Sequence[FrameDraws], calls: int, whole_frame: bool) -> str:
    """Why a trace gives litmus nothing to judge ("" when a draw of it can be judged): no draw at all, or every
    draw unjudged (a frame's pixels are judged only over draws whose colours are predicted, so then none is)."""
    draws = [(fd, d) for fd in per_frame for d in fd.draws]
    no_swap = " and no frame end (glXSwapBuffers)" if whole_frame else ""
    if not draws:
        return (f"nothing to judge: its {calls} calls make no draw (glBegin/glEnd, glDrawArrays, glDrawElements)"
                f"{no_swap}; a trace with no judged draw is never a pass")
    if any(not not_judged(d) for _, d in draws):
        return ""
    fd, first = draws[0]
    why = renumbered(not_judged(first), fd.frame)
    return (f"nothing to judge: none of its {len(draws)} draw(s) can be judged{no_swap} (the first, at call "
            f"{fd.frame.call_numbers[first.call]}: {why[:160]}); a trace with no judged draw is never a pass")


NO_FRAME_END = "the trace has no frame end (glXSwapBuffers)"
MESSAGE_CHARS = 400  # the most of an error's first line said; a tool's output below it: TAIL_LINES of TAIL_CHARS
TAIL_LINES, TAIL_CHARS = 25, 400


def error_lines(path: Path, exc: BaseException) -> str:
    """``litmus trace: PATH: what``, one line cut to MESSAGE_CHARS; what a tool wrote (a compiler's errors)
    follows it indented, at most TAIL_LINES lines of TAIL_CHARS."""
    lines = str(exc).splitlines() or [type(exc).__name__]
    first = f"litmus trace: {path}: {lines[0]}"
    first = first if len(first) <= MESSAGE_CHARS else first[:MESSAGE_CHARS] + "..."
    tail = [f"  {ln[:TAIL_CHARS]}" for ln in lines[1:] if ln.strip()][-TAIL_LINES:]
    return "\n".join([first, *tail])


def check_traces(paths: Sequence[Path], backend: str, report_dir: Path, *, judge_frames: bool = True,
                 expectations: Expectations = NO_EXPECTATIONS, command: str = "", out: TextIO | None = None,
                 err: TextIO | None = None, trace_timeout: float = TIMEOUT_S, min_judged: float = 0.0) -> int:
    """``litmus trace``: exit 0 when no case is a new failure (known deviations allowed), every trace has a lit
    draw judged and the traces' lit draws judged are at least ``min_judged`` of all (a fraction); 1 otherwise;
    2 for bad input, named in one line on ``err``: a missing file, one that is neither a trace nor a C program,
    a program that does not build, crashes, fails or runs past ``trace_timeout`` seconds, a trace apitrace
    cannot read, one too large (``load``).

    Every input is built, traced and read before the report directory is touched, so bad input leaves an
    earlier report there as it was: programs are built and traced in a temporary folder and moved to
    DIR/build/<name>/ only then."""
    out, err = out or sys.stdout, err or sys.stderr
    try:
        inputs = check_inputs(paths)
    except TraceInputError as exc:
        print(f"litmus trace: {exc}", file=err)
        return 2
    with tempfile.TemporaryDirectory(prefix="litmus-trace-") as tmp:
        loaded: list[LoadedTrace] = []
        for name, path, kind in inputs:
            try:
                loaded.append(load(prepare(name, path, kind, Path(tmp), trace_timeout=trace_timeout)))
            except (TraceToolError, TraceInputError, DumpFormatError, TraceTooLarge) as exc:
                print(error_lines(path, exc), file=err)
                return 2
        for item in loaded:
            if item.nothing:
                print(f"litmus trace: {item.item.source or item.item.trace}: {item.nothing}", file=err)
            if item.whole_frame:
                print(f"litmus trace: {item.item.source or item.item.trace}: no frame: {NO_FRAME_END}, so its "
                      "draws are judged as one frame and no pixel is", file=err)
        report_dir = Path(report_dir)
        report_dir.mkdir(parents=True, exist_ok=True)
        for entry in loaded:
            if entry.item.source is not None:  # the build and its trace, kept in the report
                entry.item = _moved(entry.item, Path(tmp) / entry.item.name, report_dir / "build" / entry.item.name)
        return _judge(loaded, paths, backend, report_dir, judge_frames, expectations, command, out, err, min_judged)


def _moved(item: TraceInput, built: Path, dest: Path) -> TraceInput:
    """Move a program's build folder to ``dest`` (replacing an earlier build of the same name); the input there."""
    shutil.rmtree(dest, ignore_errors=True)
    dest.parent.mkdir(parents=True, exist_ok=True)
    shutil.move(str(built), str(dest))
    return replace(item, trace=dest.resolve() / item.trace.name)


def _judge(loaded: Sequence[LoadedTrace], paths: Sequence[Path], backend: str, report_dir: Path, judge_frames: bool,
           expectations: Expectations, command: str, out: TextIO, err: TextIO, min_judged: float = 0.0) -> int:
    """Write the run's record, judge every trace on the backend and write the report; the exit status."""
    from conformance.report import write_report
    from conformance.versions import package_version

    for old in report_dir.glob("results*.jsonl"):
        old.unlink()
    shutil.rmtree(report_dir / IMAGES, ignore_errors=True)
    meta = {"backend": backend, "profile": "trace", "features": [FEATURE], "probes": list(VERTEX_PROBES),
            "command": command or " ".join(["litmus", *sys.argv[1:]]), "started": time.time(),
            "litmus_version": package_version(), "traces": [str(p) for p in paths],
            "frames_judged": judge_frames, "expectations": expectations.run_record(False)}
    (report_dir / "run.json").write_text(json.dumps(meta, indent=1))
    session = Session(backend, VERTEX_PROBES, str(report_dir), expectations=expectations)
    run = TraceRun(session, report_dir, judge_frames=judge_frames, err=err)
    started = time.time()
    try:
        for entry in loaded:
            run.worst = worst_of([run.worst, run.check(entry)])
    finally:
        session.close()
    wall = time.time() - started
    (report_dir / "run.json").write_text(json.dumps({**meta, "wall_s": wall, "finished": time.time()}, indent=1))
    line = write_report(report_dir, wall_s=wall)
    total = combined(entry.coverage for entry in loaded)
    print(f"litmus trace: {len(loaded)} trace(s), {total.line()}; {line}  report: {report_dir / 'index.html'}",
          file=out)
    short = _short_of(total, min_judged)
    if short:
        print(f"litmus trace: {short}", file=err)
    return 1 if run.worst >= Status.FAIL or short else 0


def _short_of(total: Coverage, min_judged: float) -> str:
    """Why the traces' coverage fails ``--min-judged`` ("" when it does not, or none is asked)."""
    if min_judged <= 0.0 or total.fraction >= min_judged:
        return ""
    return (f"{total.judged} of {total.lit} lit draws judged ({100 * total.fraction:.1f}%), below --min-judged "
            f"{min_judged:g}")
