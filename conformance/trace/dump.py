"""A trace -> its calls as call streams (oracle.calls), whole and split into frames.

The calls are ``apitrace dump``'s lines (dump_lines.py) made Calls (convert.py), their float arguments exact
from ``apitrace pickle`` (exact.py; ``exact=False``: the dump's 7 significant digits alone), client arrays
from the blobs ``--blobs`` writes. A frame ends at glXSwapBuffers, which is kept in it."""

from __future__ import annotations

import re
import struct
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from oracle.calls import Call, CallStream
from oracle.glstate import MAX_STREAM_CALLS

from .convert import plain, to_call
from .dump_lines import DumpFormatError, DumpLine, parse_dump
from .exact import exact_arguments
from .programs import TIMEOUT_S, TOOL_MEMORY, TraceToolError, require, run_tool, unreadable

DUMP = ("apitrace", "dump", "--color=never", "--arg-names=no", "--multiline=no", "--blobs")
FRAME_ENDS = frozenset({"glXSwapBuffers", "eglSwapBuffers", "wglSwapBuffers", "CGLFlushDrawable"})
_WINDOW_SYSTEM = ("glX", "egl", "wgl", "CGL")  # their returns are handles and configurations
_CALL_LINE = re.compile(r"^\d", re.MULTILINE)


class TraceTooLarge(ValueError):
    """A trace of more calls than litmus runs: how many, and the limit."""


@dataclass(frozen=True)
class TraceFrame:
    """Frame ``index`` of a trace (frames end at glXSwapBuffers, which ends its frame and is kept in it).

    ``calls`` holds every call from the trace's start to this frame's end, so that it starts from GL's initial
    state; this frame's own calls start at ``first``. ``call_numbers`` is apitrace's number of each call in
    ``calls``, for citing them."""

    index: int
    calls: CallStream
    call_numbers: tuple[int, ...]
    first: int

    @property
    def own(self) -> tuple[Call, ...]:
        """This frame's own calls."""
        return self.calls.calls[self.first:]

    @property
    def own_numbers(self) -> tuple[int, ...]:
        return self.call_numbers[self.first:]


def dump_text(path: Path, blobs: Path) -> str:
    """``apitrace dump`` of a trace, writing its blobs into the folder ``blobs``."""
    require("apitrace")
    try:
        return run_tool([*DUMP, str(Path(path).resolve())], f"dumping {Path(path).name}", cwd=blobs,
                        timeout=TIMEOUT_S, memory=TOOL_MEMORY).stdout
    except TraceToolError as exc:
        raise unreadable(exc, "apitrace dump") from None


def read_lines(path: Path, exact: bool = True) -> tuple[list[DumpLine], list[Call]]:
    """Every call of a trace, as the dump says it and as a Call (``exact``: see the module docstring).

    A trace of more than MAX_STREAM_CALLS calls (oracle.glstate) is a TraceTooLarge, said once the dump's lines
    are counted and before any is parsed. apitrace pickle runs first: of the two, it is the one that says what
    is wrong with a trace apitrace cannot read."""
    numbers = exact_arguments(path) if exact else {}
    with tempfile.TemporaryDirectory(prefix="litmus-blobs-") as tmp:
        text = dump_text(path, Path(tmp))
        # one call a line (apitrace's number first), besides a few comment lines
        if text.count("\n") > MAX_STREAM_CALLS and (calls := len(_CALL_LINE.findall(text))) > MAX_STREAM_CALLS:
            raise TraceTooLarge(f"{calls:,} calls: litmus runs at most {MAX_STREAM_CALLS:,} calls a trace "
                                "(oracle.glstate.MAX_STREAM_CALLS)")
        try:
            lines = parse_dump(text)
        except DumpFormatError as exc:
            raise DumpFormatError(f"apitrace dump wrote what litmus cannot read (a corrupted trace?): {exc}") from None
        del text
        return lines, [_call(line, Path(tmp), numbers.get(line.number)) for line in lines]


def _call(line: DumpLine, blobs: Path, exact: Any) -> Call:
    """to_call, with whatever a corrupted trace's arguments make it raise (a negative count, a size no struct
    format takes) said as a DumpFormatError naming the call."""
    try:
        return to_call(line, blobs, exact)
    except DumpFormatError:
        raise
    except (ValueError, TypeError, OverflowError, IndexError, KeyError, struct.error, RecursionError) as exc:
        raise DumpFormatError(f"call {line.number} {line.name}: litmus cannot read its arguments "
                              f"({type(exc).__name__}: {str(exc)[:120]})") from None


def whole(path: Path, exact: bool = True) -> CallStream:
    """Every call of a trace, in order (those after the last frame's end too). Its meta holds what the Calls
    leave out: apitrace's number of each call (``call_numbers``), which are apitrace's fakes (``fake``, indices)
    and what the GL calls returned (``returns``: ``[index, value]``; glGenLists' names, glGetError's errors)."""
    lines, calls = read_lines(path, exact)
    meta = {"source": "apitrace", "trace": str(path), "call_numbers": [ln.number for ln in lines],
            "fake": [k for k, ln in enumerate(lines) if ln.fake],
            "returns": [[k, plain(ln.ret)] for k, ln in enumerate(lines)
                        if ln.ret is not None and not ln.name.startswith(_WINDOW_SYSTEM)]}
    return CallStream(tuple(calls), name=Path(path).stem, comment=f"apitrace of {Path(path).name}", meta=meta)


def frames_of(stream: CallStream) -> list[TraceFrame]:
    """A whole trace's stream (``whole``) split into frames, each as the calls from the trace's start to its end."""
    numbers = tuple(stream.meta["call_numbers"])
    ends = [k for k, c in enumerate(stream.calls) if c.name in FRAME_ENDS]
    frames, first = [], 0
    for index, end in enumerate(ends):
        n = end + 1
        meta = {**stream.meta, "frame": index, "first": first, "call_numbers": list(numbers[:n]),
                "fake": [k for k in stream.meta["fake"] if k < n],
                "returns": [r for r in stream.meta["returns"] if r[0] < n]}
        calls = CallStream(stream.calls[:n], name=f"{stream.name} frame {index}",
                           comment=f"{stream.comment}, calls up to the end of frame {index}", meta=meta)
        frames.append(TraceFrame(index, calls, numbers[:n], first))
        first = n
    return frames


def read_trace(path: Path, exact: bool = True) -> list[TraceFrame]:
    """A trace's frames (see TraceFrame); ``exact``: see the module docstring."""
    return frames_of(whole(path, exact))
