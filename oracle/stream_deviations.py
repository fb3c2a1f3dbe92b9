"""Known deviations of implementations in call streams: what a GL does instead of GL 2.1, call by call.

``oracle.deviations`` models deviations of the lighting equation (what a draw's colours are instead);
these model deviations of the state machine around it: which errors a call raises, as a function of the
stream. Each takes the stream and gives the GL errors a backend with the deviation adds, at the points
where the calls probe reads errors (after every call; after glEnd inside a Begin/End, docs/call-streams.md).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from oracle.calls import CallStream, enum_value

VERTEX_CALLS = frozenset({"glVertex2f", "glVertex3f", "glVertex4f", "glVertex2fv", "glVertex3fv", "glVertex4fv"})
ATTRIBUTE_PREFIXES = ("glNormal", "glColor", "glMaterial", "glTexCoord")
COMPILE_AND_EXECUTE = 0x1301


@dataclass(frozen=True)
class StreamDeviation:
    """A deviation of the state machine: its description, and the errors it adds to a stream's."""

    summary: str
    extra_errors: Callable[[CallStream], list[tuple[int, str]]]  # (read point's call index, GL error name)


def _dangling_attribute_get_error(stream: CallStream) -> list[tuple[int, str]]:
    """Mesa 22.3: while a display list is compiled with GL_COMPILE_AND_EXECUTE, after a glEnd whose
    Begin/End set a vertex attribute (glNormal, glColor, glMaterial, glTexCoord) after its last glVertex, a
    glGetError made before any other call returns GL_NO_ERROR but records GL_INVALID_OPERATION (as if still
    inside Begin/End); the next read returns it. The calls probe reads after every call, so the error shows
    at the read after the call that follows the glEnd."""
    out: list[tuple[int, str]] = []
    compiling_ce = False
    inside = False
    dangling = False
    for k, c in enumerate(stream.calls):
        if c.name == "glNewList" and not inside and len(c.args) == 2:
            compiling_ce = enum_value(c.args[1]) == COMPILE_AND_EXECUTE
        elif c.name == "glEndList" and not inside:
            compiling_ce = False
        elif c.name == "glBegin" and not inside:
            inside, dangling = True, False
        elif inside and c.name in VERTEX_CALLS:
            dangling = False
        elif inside and c.name.startswith(ATTRIBUTE_PREFIXES):
            dangling = True
        elif inside and c.name == "glEnd":
            inside = False
            if compiling_ce and dangling and k + 1 < len(stream.calls):
                out.append((k + 1, "GL_INVALID_OPERATION"))
            dangling = False
    return out


STREAM_DEVIATIONS: dict[str, StreamDeviation] = {
    "get_error_inside_after_dangling_attribute": StreamDeviation(
        "glGetError right after a Begin/End that ends with a vertex attribute, while a GL_COMPILE_AND_EXECUTE "
        "list is compiled, records GL_INVALID_OPERATION", _dangling_attribute_get_error),
}
"""Name -> model, the names the expectations files use in ``model``."""
