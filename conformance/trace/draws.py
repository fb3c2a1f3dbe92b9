"""A traced program's draws, frame by frame, as the oracle's state machine (``oracle.glstate``) sees them, and the
calls that set each piece of a draw's state, by apitrace's call numbers.

The machine runs every call from GL's initial state to the end of the last frame once: frame K's draws are
those of its own calls (from ``TraceFrame.first`` to its end). Running the prefix up to frame K alone gives
the same draws for frame K (the machine is deterministic and a prefix's draws do not depend on what follows),
and running it once keeps a trace of many frames linear in its length.
"""

from __future__ import annotations

import re
from collections import Counter
from dataclasses import dataclass
from typing import Any

from oracle.calls import Call
from oracle.glstate import Draw, Execution, execute

from .dump import TraceFrame

CALL_TEXT_CHARS = 160  # a client array's rows can be thousands of numbers: the page shows the call's start
_CALL_REF = re.compile(r"\bcall (\d+)\b")


@dataclass(frozen=True)
class FrameDraws:
    """One frame and the draws of its own calls."""

    frame: TraceFrame
    draws: tuple[Draw, ...]


def frame_draws(frames: list[TraceFrame]) -> tuple[list[FrameDraws], Execution | None]:
    """Each frame's own draws, and the execution of the whole (None for no frame)."""
    if not frames:
        return [], None
    execution = execute(frames[-1].calls)
    out = []
    for k, f in enumerate(frames):
        end = frames[k + 1].first if k + 1 < len(frames) else len(f.calls)
        out.append(FrameDraws(f, tuple(d for d in execution.draws if f.first <= d.call < end)))
    return out, execution


def _arg_text(a: Any) -> str:
    if isinstance(a, tuple):
        return "{" + ", ".join(_arg_text(x) for x in a) + "}"
    if isinstance(a, float):
        return format(a, ".7g")  # a float32 argument as the program wrote it (0.9f, not 0.8999999761581421)
    return str(a)


def call_text(c: Call) -> str:
    """A call as apitrace's dump writes it (vectors in braces, floats to 7 digits), shortened to CALL_TEXT_CHARS."""
    text = f"{c.name}({', '.join(_arg_text(a) for a in c.args)})"
    return text if len(text) <= CALL_TEXT_CHARS else text[: CALL_TEXT_CHARS - 5] + " ...)"


def cited(frame: TraceFrame, index: int) -> dict[str, Any]:
    """A call of the frame's stream by apitrace's number and its text."""
    return {"call_number": frame.call_numbers[index], "call": call_text(frame.calls.calls[index])}


def provenance(draw: Draw, frame: TraceFrame) -> dict[str, dict[str, Any]]:
    """Each piece of the draw's state -> the call that last set it (top-level: a glCallList for a list's call)."""
    return {piece: cited(frame, index) for piece, index in sorted(draw.provenance.items(), key=lambda kv: kv[1])}


def renumbered(text: str, frame: TraceFrame) -> str:
    """The state machine's reasons cite calls by their index in the stream ("at call 11"): as apitrace's numbers."""
    numbers = frame.call_numbers
    return _CALL_REF.sub(lambda m: f"call {numbers[int(m.group(1))]}" if int(m.group(1)) < len(numbers)
                         else m.group(0), text)


_CITED_CALL = re.compile(r" ?\((?:at )?call \d+\)| at call \d+")


def cause_of(reason: str) -> str:
    """One reason a draw is not judged, without the call it cites: the same cause for every call of a kind."""
    return _CITED_CALL.sub("", reason).strip()


def folded(reasons: str) -> str:
    """A draw's reasons ("; "-joined), one per cause: the first call of each cause as it is, then how many more
    calls of the same cause there were (a program that calls glColor3ubv before every draw: one line, not 120)."""
    first: dict[str, str] = {}
    count: dict[str, int] = {}
    for reason in (r for r in reasons.split("; ") if r):
        cause = cause_of(reason)
        first.setdefault(cause, reason)
        count[cause] = count.get(cause, 0) + 1
    return "; ".join(first[c] + (f" (and {count[c] - 1} more call{'s' if count[c] > 2 else ''} like it)"
                                 if count[c] > 1 else "") for c in first)


def begin_of(draw: Draw, frame: TraceFrame) -> int | None:
    """The index of the glBegin a top-level glEnd draw began at (None for other draws)."""
    calls = frame.calls.calls
    if len(draw.path) != 1 or calls[draw.call].name != "glEnd":
        return None
    return next((k for k in range(draw.call - 1, -1, -1) if calls[k].name == "glBegin"), None)


def not_judged(draw: Draw) -> str:
    """Why the draw's vertex colours are not judged ("" when they are)."""
    if draw.vertex_not_judged:
        return draw.vertex_not_judged
    if not draw.segments:
        return "no complete primitive (2.6.1: an incomplete one is ignored)"
    return ""


def summary(draw: Draw, frame: TraceFrame) -> dict[str, Any]:
    """The draw as the trace's record and page list it: its call (a glEnd's with its glBegin's), the command,
    what it drew, why it is not judged (calls cited by apitrace's numbers) and its state's provenance."""
    begin = begin_of(draw, frame)
    command = call_text(frame.calls.calls[draw.call])
    if begin is not None:
        command = f"{call_text(frame.calls.calls[begin])} ... {command}"
    return {"draw": draw.ordinal, "call": draw.call, "call_number": frame.call_numbers[draw.call],
            "begin_call_number": None if begin is None else frame.call_numbers[begin], "path": list(draw.path),
            "command": command, "primitive": draw.primitive, "vertices": len(draw.scene.vertices),
            "judged_vertices": draw.judged, "segments": len(draw.segments), "lit": draw.scene.lighting,
            "not_judged": folded(renumbered(not_judged(draw), frame)),
            "pixel_not_judged": renumbered(draw.pixel_not_judged, frame), "provenance": provenance(draw, frame)}


def unmodelled_counts(execution: Execution | None) -> dict[str, int]:
    """How often each call litmus does not model was met, most frequent first."""
    if execution is None:
        return {}
    return dict(Counter(name for _, name in execution.unmodelled).most_common())
