"""Known deviations of implementations in call streams: what a GL does instead of GL 2.1, call by call.

``oracle.deviations`` models deviations of the lighting equation (what a draw's colours are instead);
these model deviations of the state machine around it, in one of two forms:

- ``moved_reads``: where a backend with the deviation reads errors instead, among the points where the
  calls probe reads them (after every call; after glEnd inside a Begin/End, docs/call-streams.md): a read
  that itself raises GL_INVALID_OPERATION and returns nothing, so that what it should have returned (or
  that GL_INVALID_OPERATION) comes at the next read;
- ``rewrite``: the stream the backend in effect executes, for oracle.glstate to run instead of the real
  one. A call whose effect is undefined in the implementation becomes an unmodelled call
  (``UNDEFINED_CALL``), so that the state machine judges nothing that depends on it.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from oracle.calls import Call, CallStream, enum_value

VERTEX_CALLS = frozenset({"glVertex2f", "glVertex3f", "glVertex4f", "glVertex2fv", "glVertex3fv", "glVertex4fv"})
ATTRIBUTE_PREFIXES = ("glNormal", "glColor", "glMaterial", "glTexCoord")
COMPILE_AND_EXECUTE = 0x1301


UNDEFINED_CALL = "litmusUndefinedInThisImplementation"


@dataclass(frozen=True)
class StreamDeviation:
    """A deviation of the state machine: its description, and the errors it adds or the stream it runs."""

    summary: str
    moved_reads: Callable[[CallStream], dict[int, int]] | None = None  # failing read point -> the next one
    rewrite: Callable[[CallStream], CallStream] | None = None


def _family(name: str) -> str | None:
    return next((p for p in ATTRIBUTE_PREFIXES if name.startswith(p)), None)


def _dangling_attribute_get_error(stream: CallStream) -> dict[int, int]:
    """Mesa 22.3: while a display list is compiled with GL_COMPILE_AND_EXECUTE, after a glEnd whose Begin/End
    set a vertex attribute (glNormal, glColor, glMaterial, glTexCoord) after a glVertex, glGetError made before
    any other call may return GL_NO_ERROR but record GL_INVALID_OPERATION (as if still inside Begin/End); the
    next read then returns the error recorded first: one the Begin/End raised, else that GL_INVALID_OPERATION.
    Seen on Mesa: "V C V" does it, "C V C V" does not, "C V | V C V" (the kind already set by an earlier
    Begin/End of the list) does not; the exact rule is Mesa's vertex-format bookkeeping, so the model allows
    the moved read at every such glEnd, and the judge takes it only where the read as the spec has it fails."""
    out: dict[int, int] = {}
    compiling_ce = inside = triggered = False
    vertices = 0
    for k, c in enumerate(stream.calls):
        if c.name == "glNewList" and not inside and len(c.args) == 2:
            compiling_ce = enum_value(c.args[1]) == COMPILE_AND_EXECUTE
        elif c.name == "glEndList" and not inside:
            compiling_ce = False
        elif c.name == "glBegin" and not inside:
            inside, triggered, vertices = True, False, 0
        elif inside and c.name in VERTEX_CALLS:
            vertices += 1
        elif inside and _family(c.name):
            triggered |= vertices > 0
        elif inside and c.name == "glEnd":
            inside = False
            if compiling_ce and triggered and k + 1 < len(stream.calls):
                out[k] = k + 1
    return out


def _dangling_list_attribute(stream: CallStream) -> CallStream:
    """Mesa 22.3: a vertex attribute (glMaterial, glNormal, glColor, glTexCoord) set after a glVertex of a
    Begin/End (or in one with no vertex) while a display list is compiled is not always stored right: with
    GL_COMPILE_AND_EXECUTE it is not applied when executed (the material or current normal keeps its old
    value), and glCallList of the list sets other values (seen for a material: the colour shifted by one
    component, and values from uninitialised memory such as 3e-41). Its effect is therefore undefined: the
    call becomes UNDEFINED_CALL, and nothing after it that it may reach is judged."""
    calls = list(stream.calls)
    compiling = inside = False
    before_vertex: list[int] | None = []  # attributes before the Begin/End's first vertex (None once one came)
    after: list[int] = []
    for k, c in enumerate(stream.calls):
        if c.name == "glNewList" and not inside:
            compiling = True
        elif c.name == "glEndList" and not inside:
            compiling = False
        elif c.name == "glBegin" and not inside:
            inside, before_vertex, after = True, [], []
        elif inside and c.name in VERTEX_CALLS:
            before_vertex, after = None, after
        elif inside and c.name.startswith(ATTRIBUTE_PREFIXES):
            (after if before_vertex is None else before_vertex).append(k)
        elif inside and c.name == "glEnd":
            inside = False
            if compiling:  # no vertex: every attribute dangles; else those after the first vertex
                for j in (before_vertex if before_vertex is not None else []) + after:
                    calls[j] = Call(UNDEFINED_CALL, ())
    return CallStream(tuple(calls), stream.name, stream.comment, stream.meta)


STREAM_DEVIATIONS: dict[str, StreamDeviation] = {
    "get_error_inside_after_dangling_attribute": StreamDeviation(
        "glGetError right after a Begin/End that ends with a vertex attribute, while a GL_COMPILE_AND_EXECUTE "
        "list is compiled, records GL_INVALID_OPERATION", moved_reads=_dangling_attribute_get_error),
    "dangling_list_attribute_undefined": StreamDeviation(
        "a vertex attribute set after the last glVertex of a Begin/End compiled into a display list has an "
        "undefined effect", rewrite=_dangling_list_attribute),
}
"""Name -> model, the names the expectations files use in ``model``."""
