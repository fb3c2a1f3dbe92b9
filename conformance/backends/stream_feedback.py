"""The calls probe's feedback, without OpenGL: how vertices are tagged, how big the buffer must be, and how a
whole stream's feedback buffer splits into draws.

The GL side (stream_run.py) puts a ``glPassThrough`` before every draw command and gives every vertex a
texture coordinate that names it: ``tag(i) = (i, i*i, 0, 1)``, i the vertex's ordinal inside its
glBegin/glEnd or its array element. Draw d's vertices are the ones after the (d+1)-th pass-through token. A
vertex clipping made interpolates both s and t, and t = s*s holds only at the ends of a segment (s = a + u (b
- a) and t = a^2 + u (b^2 - a^2) give t - s^2 = u (1 - u) (b - a)^2), so a vertex is an original one exactly
when s is a whole number and t = s*s; any other gets vertex_index -1.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from conformance.backends.probes import FEEDBACK_VERTEX_FLOATS, walk_feedback
from oracle.calls import SIGNATURES, Call, CallStream, enum_value
from oracle.glstate import MAX_EXECUTED_CALLS, StreamLimitError, check_limits

DRAW_COMMANDS = ("glBegin", "glDrawArrays", "glDrawElements")
VERTEX_CALLS = ("glVertex2f", "glVertex3f", "glVertex4f", "glVertex2fv", "glVertex3fv", "glVertex4fv")
CLIP_MARGIN = 4  # clipping a polygon against six planes adds vertices; a strip repeats each vertex thrice
MAX_LIST_NESTING = 64  # GL_MAX_LIST_NESTING's minimum (GL 2.1 table 6.38)
_COMPILE_MODES = (enum_value("GL_COMPILE"), enum_value("GL_COMPILE_AND_EXECUTE"))  # glNewList's valid modes


def tag(i: int) -> tuple[float, float, float, float]:
    """The texture coordinate that marks vertex ordinal (or array element) i."""
    return float(i), float(np.float32(float(i) * float(i))), 0.0, 1.0


def tag_rows(n: int) -> np.ndarray:
    """(n, 4) float32: row e is tag(e), the texture coordinate array for array elements 0..n-1."""
    e = np.arange(n, dtype=np.float64)
    out = np.zeros((n, 4), dtype=np.float32)
    out[:, 0] = e
    out[:, 1] = e * e
    out[:, 3] = 1.0
    return out


def untag(s: np.ndarray, t: np.ndarray) -> np.ndarray:
    """The vertex index each (s, t) names, -1 where it names none (a vertex made by clipping)."""
    s = np.asarray(s, dtype=np.float64)
    t = np.asarray(t, dtype=np.float64)
    whole = (s == np.rint(s)) & (s >= 0) & np.isfinite(s)
    index = np.where(whole, np.rint(np.where(whole, s, 0.0)), -1.0).astype(np.int64)
    square = (index.astype(np.float64) ** 2).astype(np.float32).astype(np.float64)
    return np.where(whole & (t == square), index, -1)


def error_read_points(stream: CallStream) -> list[tuple[int, tuple[int, int] | None]]:
    """For each call: where the calls probe reads the errors it raises, and the span that read covers.

    Inside a glBegin/glEnd (from a glBegin made outside one to the next glEnd) glGetError is itself an error,
    so errors are read after the glEnd: (glEnd's index, (glBegin's index, glEnd's index)); an unterminated one
    is read at the stream's last call. Anywhere else: (the call's own index, None).
    """
    out: list[tuple[int, tuple[int, int] | None]] = []
    opened = -1
    for k, c in enumerate(stream.calls):
        if opened < 0 and c.name == "glBegin":
            opened = k
        if opened < 0:
            out.append((k, None))
        elif c.name == "glEnd":
            out += [(k, (opened, k))] * (k - opened + 1)
            opened = -1
    if opened >= 0:
        last = len(stream.calls) - 1
        out += [(last, (opened, last))] * (last - opened + 1)
    return out


# ----------------------------------------------------------------------------------------------------------
# Buffer size


def _vertices_of(c: Call) -> int:
    if c.name in VERTEX_CALLS:
        return 1
    where = {"glDrawArrays": 2, "glDrawElements": 1}.get(c.name)  # the count argument
    if where is not None and len(c.args) > where and isinstance(c.args[where], int):
        return max(0, int(c.args[where]))
    return 0


def check_stream(stream: CallStream) -> None:
    """StreamLimitError (a ValueError: the worker answers it as a result with status "error" and its one-line
    message) for a stream the calls probe must not run: one beyond the oracle's limits
    (``oracle.glstate.machine.check_limits``: more than MAX_STREAM_CALLS calls, or display lists that would have it
    execute more than MAX_EXECUTED_CALLS, counted without expanding them), as ``litmus probe`` refuses it
    before anything runs. A list bomb (list k calls list k + 1 twice, 64 deep) sent straight to a backend is
    refused here, in the time it takes to read its calls, before GL or ``stream_counts`` could spend 2^64 runs
    on it. A modelled call with the wrong number of arguments is left out of the count (the executor skips it);
    a stream whose calls the count cannot read is left to ``stream_counts``' own bound."""
    runnable = CallStream(tuple(c for c in stream.calls
                                if c.name not in SIGNATURES or len(c.args) == len(SIGNATURES[c.name])))
    try:
        check_limits(runnable)
    except StreamLimitError as exc:
        raise StreamLimitError(f"call stream too large: {exc}") from None
    except (TypeError, ValueError, IndexError, OverflowError):  # arguments the count cannot read
        pass


def stream_counts(stream: CallStream) -> tuple[int, int]:
    """(vertices, draw commands) the stream executes, display lists expanded as they stand when called.

    Refuses what ``check_stream`` refuses, and bounds its own expansion the same way: past
    len(stream.calls) + MAX_EXECUTED_CALLS calls visited it raises StreamLimitError, so no stream (even one
    whose lists this count follows where GL would not) can make it expand without end."""
    check_stream(stream)
    lists: dict[int, list[Call]] = {}
    compiling: tuple[int, int, list[Call]] | None = None  # (name, mode, calls)
    budget = len(stream.calls) + MAX_EXECUTED_CALLS
    visited = 0

    def run(calls: Sequence[Call], depth: int) -> tuple[int, int]:
        nonlocal compiling, visited
        vertices = draws = 0
        for c in calls:
            visited += 1
            if visited > budget:
                raise StreamLimitError(f"call stream too large: its display lists would have the calls probe "
                                       f"expand more than {budget:,} calls (each list's calls counted every "
                                       f"time it runs, nested up to GL_MAX_LIST_NESTING {MAX_LIST_NESTING})")
            if compiling is not None and depth == 0 and c.name != "glEndList":
                compiling[2].append(c)
                if compiling[1] == enum_value("GL_COMPILE"):
                    continue
            if c.name == "glNewList" and depth == 0 and compiling is None and len(c.args) == 2 and \
                    int(c.args[0]) > 0 and enum_value(c.args[1]) in _COMPILE_MODES:  # as the executor tracks it
                compiling = (int(c.args[0]), enum_value(c.args[1]), [])
            elif c.name == "glEndList" and depth == 0 and compiling is not None:
                lists[compiling[0]] = compiling[2]
                compiling = None
            elif c.name == "glCallList" and c.args and depth < MAX_LIST_NESTING:
                v, d = run(lists.get(int(c.args[0]), []), depth + 1)
                vertices, draws = vertices + v, draws + d
            else:
                vertices += _vertices_of(c)
                draws += c.name in DRAW_COMMANDS
        return vertices, draws

    return run(stream.calls, 0)


def feedback_floats(stream: CallStream) -> int:
    """Floats enough for the stream's feedback: each vertex in GL_4D_COLOR_TEXTURE (12 floats) with its share
    of primitive tokens, CLIP_MARGIN times over, and two floats per pass-through marker."""
    vertices, draws = stream_counts(stream)
    return CLIP_MARGIN * vertices * (FEEDBACK_VERTEX_FLOATS + 2) + 2 * draws + 64


# ----------------------------------------------------------------------------------------------------------
# Parsing


@dataclass
class StreamFeedback:
    """Every feedback vertex of a stream, in the order GL emitted them."""

    window: np.ndarray  # (M, 3)
    colors: np.ndarray  # (M, 4)
    vertex_index: np.ndarray  # (M,) ordinal in its Begin/End or array element; -1: made by clipping
    polygon: np.ndarray  # (M,) the emitted primitive (index into tokens), over the whole stream
    draw: np.ndarray  # (M,) pass-through markers before it, minus 1
    tokens: list[str]  # one per emitted primitive
    markers: list[float]  # the value of each pass-through token, in order
    problems: list[str]

    @property
    def draws(self) -> int:
        return len(self.markers)


def parse_stream_feedback(buf: np.ndarray) -> StreamFeedback:
    """Read a GL_4D_COLOR_TEXTURE feedback buffer holding a whole stream; ``problems`` lists what makes no
    sense (an unknown token, a buffer ending inside a primitive)."""
    walk = walk_feedback(buf)
    data = walk.data
    return StreamFeedback(data[:, :3].copy(), data[:, 4:8].copy(), untag(data[:, 8], data[:, 9]), walk.polygon,
                          walk.markers_before - 1, walk.tokens, walk.markers, walk.problems)


@dataclass
class DrawFeedback:
    """The feedback of one draw: its vertices, with its primitives numbered from 0."""

    draw: int
    window: np.ndarray
    colors: np.ndarray
    vertex_index: np.ndarray
    polygon: np.ndarray
    tokens: list[str]


def per_draw(draw: np.ndarray, window: np.ndarray, colors: np.ndarray, vertex_index: np.ndarray,
             polygon: np.ndarray, tokens: Sequence[str], draws: int) -> list[DrawFeedback]:
    """Split a stream's feedback into its ``draws`` draws (a draw GL emitted nothing for is empty)."""
    draw = np.asarray(draw, dtype=np.int64)
    polygon = np.asarray(polygon, dtype=np.int64)
    out = []
    for d in range(draws):
        rows = np.flatnonzero(draw == d)
        prims, local = np.unique(polygon[rows], return_inverse=True)
        out.append(DrawFeedback(d, np.asarray(window)[rows], np.asarray(colors)[rows],
                                np.asarray(vertex_index)[rows], local.astype(np.int64).reshape(-1),
                                [tokens[int(p)] for p in prims]))
    return out


def draws_of(result: Any) -> list[DrawFeedback]:
    """Per-draw feedback of a "calls" ProbeResult (empty when it carries no feedback)."""
    if result.draw is None:
        return []
    return per_draw(result.draw, result.window, result.colors, result.vertex_index, result.polygon,
                    result.tokens or [], int((result.state or {}).get("draws", 0)))
