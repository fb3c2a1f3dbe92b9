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


def _dangling_attribute_get_error(stream: CallStream) -> dict[int, int]:
    """Mesa 22.3: while a display list is compiled with GL_COMPILE_AND_EXECUTE, after a glEnd whose
    Begin/End set a vertex attribute (glNormal, glColor, glMaterial, glTexCoord) after its last glVertex (one
    with no glVertex at all is not affected), a
    glGetError made before any other call returns GL_NO_ERROR but records GL_INVALID_OPERATION (as if still
    inside Begin/End); the next read returns the error recorded first: one the Begin/End raised, else that
    GL_INVALID_OPERATION. The calls probe reads after every call: the read after the glEnd moves to the read
    after the call that follows it."""
    out: dict[int, int] = {}
    compiling_ce = inside = dangling = False
    vertices = 0
    for k, c in enumerate(stream.calls):
        if c.name == "glNewList" and not inside and len(c.args) == 2:
            compiling_ce = enum_value(c.args[1]) == COMPILE_AND_EXECUTE
        elif c.name == "glEndList" and not inside:
            compiling_ce = False
        elif c.name == "glBegin" and not inside:
            inside, dangling, vertices = True, False, 0
        elif inside and c.name in VERTEX_CALLS:
            dangling, vertices = False, vertices + 1
        elif inside and c.name.startswith(ATTRIBUTE_PREFIXES):
            dangling = vertices > 0  # a Begin/End with no vertex at all leaves glGetError right
        elif inside and c.name == "glEnd":
            inside = False
            if compiling_ce and dangling and k + 1 < len(stream.calls):
                out[k] = k + 1
            dangling = False
    return out


def _dangling_list_attribute(stream: CallStream) -> CallStream:
    """Mesa 22.3: a vertex attribute (glMaterial, glNormal, glColor, glTexCoord) set after the last glVertex of
    a Begin/End (or in one with no vertex) while a display list is compiled is not stored right: with
    GL_COMPILE_AND_EXECUTE it is not applied when executed (the material or current normal keeps its old
    value), and glCallList of the list sets other values (seen for a material: the colour shifted by one
    component, and values from uninitialised memory such as 3e-41). Its effect is therefore undefined: the
    call becomes UNDEFINED_CALL, and nothing after it that it may reach is judged."""
    calls = list(stream.calls)
    compiling = inside = False
    since_vertex: list[int] = []
    for k, c in enumerate(stream.calls):
        if c.name == "glNewList" and not inside:
            compiling = True
        elif c.name == "glEndList" and not inside:
            compiling = False
        elif c.name == "glBegin" and not inside:
            inside, since_vertex = True, []
        elif inside and c.name in VERTEX_CALLS:
            since_vertex = []
        elif inside and c.name.startswith(ATTRIBUTE_PREFIXES):
            since_vertex.append(k)
        elif inside and c.name == "glEnd":
            inside = False
            if compiling:
                for j in since_vertex:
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
