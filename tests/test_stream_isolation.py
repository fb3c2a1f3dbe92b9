"""Streams run one after another in one GL context are isolated: a probe stream run after a stream that leaves
state behind gives exactly what it gives alone in a fresh worker, and the oracle's state machine passes it. Real
Mesa (osmesa-llvmpipe) throughout; the isolation is conformance/backends/desktop/stream_run.py's ``isolate``.

The leaks found (each failed here before ``isolate``): a glMaterial after the last glVertex of a glBegin/glEnd
with lighting off stays buffered in Mesa's vbo through glPopAttrib and lands in the next stream's material; a
glPopAttrib or glPopClientAttrib compiled into a display list and executed (GL_COMPILE_AND_EXECUTE, or a later
glCallList) pops litmus's own entry of the attribute stacks, so that nothing is restored after the stream; and a
stream cut short by an exception in litmus's executor left its glBegin, display list and matrix pushes open.
The other kinds (material, colour and normal pending in vbo, colour material on with a pending glColor, an
open glBegin / glNewList, unpopped stacks, client arrays and lights left on, GL errors) were already handled
and are checked so that they stay so.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import Any

import numpy as np
import pytest

from conformance.backends import open_backend
from conformance.backends.base import ProbeResult
from conformance.verdict.stream import judge_stream
from conformance.vocabulary import Status
from oracle.calls import Call, CallStream, call
from oracle.glstate import execute

TRI = ((-0.5, -0.5, 0.0), (0.5, -0.5, 0.0), (0.0, 0.5, 0.0))
LIT = (call("glEnable", "GL_LIGHTING"), call("glEnable", "GL_LIGHT0"),
       call("glLightfv", "GL_LIGHT0", "GL_POSITION", (0.3, 0.4, 1.0, 0.0)))
RED = (1.0, 0.0, 0.0, 1.0)
SIZE = (64, 64)
THIS = "tests.test_stream_isolation"


def stream(*calls: Call) -> CallStream:
    return CallStream(tuple(calls))


def vertex(v: Sequence[float]) -> Call:
    return call("glVertex3f", *v)


def specular(face: str = "GL_FRONT", value: tuple[float, ...] = RED) -> Call:
    return call("glMaterialfv", face, "GL_SPECULAR", value)


def _state_queries() -> list[Call]:
    out = [call("glGetMaterialfv", face, p) for face in ("GL_FRONT", "GL_BACK")
           for p in ("GL_AMBIENT", "GL_DIFFUSE", "GL_SPECULAR", "GL_EMISSION", "GL_SHININESS")]
    out += [call("glGetFloatv", p) for p in (
        "GL_CURRENT_COLOR", "GL_CURRENT_NORMAL", "GL_MODELVIEW_MATRIX", "GL_PROJECTION_MATRIX",
        "GL_MODELVIEW_STACK_DEPTH", "GL_PROJECTION_STACK_DEPTH", "GL_LIGHT_MODEL_AMBIENT", "GL_LIGHT_MODEL_TWO_SIDE",
        "GL_COLOR_MATERIAL_PARAMETER", "GL_MATRIX_MODE", "GL_SHADE_MODEL",
        # names the call-stream format does not know: current texture coordinates, texture matrix, attribute
        # and client attribute stack depths, the list being compiled
        "0x0B03", "0x0BA8", "0x0BB0", "0x0BB1", "0x0B33")]
    out += [call("glGetLightfv", f"GL_LIGHT{i}", "GL_DIFFUSE") for i in range(8)]
    return out


PROBE = stream(call("glViewport", 0, 0, 64, 64), *_state_queries(), *LIT,
               call("glEnableClientState", "GL_VERTEX_ARRAY"), call("glVertexPointer", 3, "GL_FLOAT", 0, TRI),
               call("glDrawArrays", "GL_TRIANGLES", 0, 3),
               call("glBegin", "GL_TRIANGLES"), *map(vertex, TRI), call("glEnd"),
               *(call("glCallList", n) for n in (1, 2, 3, 5)), *_state_queries(), call("glGetError"))
"""Reads back the state a leak would change, and draws lit by the default material and current normal
(light 0's specular is white, so a leaked specular material shows), by arrays and by glBegin/glEnd, and calls
the lists a leaking stream makes."""

LEAKS: dict[str, CallStream] = {
    # found: a glMaterial after the last glVertex of a glBegin/glEnd, lighting off, survives glPopAttrib
    "material-after-the-last-vertex": stream(call("glBegin", "GL_TRIANGLES"), *map(vertex, TRI), specular(),
                                             call("glEnd")),
    "diffuse-after-the-only-point": stream(call("glBegin", "GL_POINTS"), vertex(TRI[0]),
                                           call("glMaterialfv", "GL_FRONT", "GL_DIFFUSE", (0.25, 0.5, 0.0, 1.0)),
                                           call("glEnd")),
    # found: glPopAttrib / glPopClientAttrib run from a display list pop litmus's own entry
    "pop-attrib-in-compile-and-execute-list": stream(
        call("glNewList", 1, "GL_COMPILE_AND_EXECUTE"), call("glPopAttrib"), call("glPopClientAttrib"),
        call("glEndList"), *LIT, specular(), call("glLightModeli", "GL_LIGHT_MODEL_TWO_SIDE", 1),
        call("glEnableClientState", "GL_NORMAL_ARRAY")),
    "pop-attrib-through-call-list": stream(
        call("glNewList", 2, "GL_COMPILE"), call("glPopAttrib"), call("glEndList"), call("glCallList", 2),
        *LIT, specular(), call("glEnable", "GL_LIGHT3"), call("glShadeModel", "GL_FLAT")),
    # guarded against
    "material-pending-in-vbo": stream(*LIT, specular(), specular("GL_BACK", (0.0, 1.0, 0.0, 1.0))),
    "material-in-begin-end": stream(*LIT, call("glBegin", "GL_TRIANGLES"), vertex(TRI[0]), specular(),
                                    vertex(TRI[1]), vertex(TRI[2]), specular("GL_FRONT_AND_BACK"), call("glEnd")),
    "material-in-compile-and-execute-list": stream(
        *LIT, call("glNewList", 1, "GL_COMPILE_AND_EXECUTE"), call("glBegin", "GL_TRIANGLES"), *map(vertex, TRI),
        specular(), call("glEnd"), call("glEndList")),
    "color-material-with-pending-color": stream(
        *LIT, call("glColorMaterial", "GL_FRONT", "GL_SPECULAR"), call("glEnable", "GL_COLOR_MATERIAL"),
        call("glColor4f", *RED), call("glNormal3f", 1.0, 0.0, 0.0)),
    "open-list-and-begin": stream(*LIT, call("glNewList", 3, "GL_COMPILE_AND_EXECUTE"),
                                  call("glBegin", "GL_TRIANGLES"), vertex(TRI[0]), specular()),
    "open-begin": stream(*LIT, call("glBegin", "GL_TRIANGLES"), vertex(TRI[0]), specular(),
                         call("glNormal3f", 1.0, 0.0, 0.0)),
    "stacks-left-pushed": stream(
        call("glPushMatrix"), call("glScalef", 2.0, 2.0, 2.0), call("glMatrixMode", "GL_PROJECTION"),
        call("glPushMatrix"), call("glRotatef", 30.0, 0.0, 0.0, 1.0), call("glMatrixMode", "GL_TEXTURE"),
        call("glPushMatrix"), call("glScalef", 3.0, 3.0, 3.0), call("glPushAttrib", 0x000FFFFF), *LIT, specular(),
        call("glPushClientAttrib", 0xFFFFFFFF), call("glEnableClientState", "GL_NORMAL_ARRAY")),
    "arrays-and-lights-left-on": stream(
        call("glEnableClientState", "GL_COLOR_ARRAY"), call("glColorPointer", 4, "GL_FLOAT", 0, (RED,) * 3),
        *(call("glEnable", f"GL_LIGHT{i}") for i in range(8)), call("glLightfv", "GL_LIGHT3", "GL_DIFFUSE", RED),
        call("glLightModelfv", "GL_LIGHT_MODEL_AMBIENT", RED), call("glEnable", "GL_COLOR_MATERIAL")),
    "gl-errors": stream(*LIT, call("glMaterialf", "GL_FRONT", "GL_SHININESS", 129.0), call("glPopMatrix"),
                        specular(), call("glBegin", "GL_TRIANGLES"),
                        call("glLightf", "GL_LIGHT0", "GL_SPOT_EXPONENT", 2.0), specular(), call("glEnd")),
}
RESET = ("pop-attrib-in-compile-and-execute-list", "pop-attrib-through-call-list")
"""The leaks draining Mesa's vbo before glPopAttrib does not prevent: the context is reset explicitly."""

CUT = stream(*LIT, call("glNewList", 1, "GL_COMPILE_AND_EXECUTE"), call("glPushMatrix"),
             call("glScalef", 2.0, 2.0, 2.0), specular(), call("glEndList"), call("glBegin", "GL_TRIANGLES"),
             vertex(TRI[0]), specular(), call("glNormal3f", 1.0, 0.0, 0.0), call("glFinish"), vertex(TRI[1]))
"""Cut short at its glFinish (inside glBegin/glEnd) by CutShort's executor."""


# ----------------------------------------------------------------------------------------------------------
# Backends for the worker (``open_backend("tests.test_stream_isolation:...")``)


class _Streams:
    """osmesa-llvmpipe in the worker, its calls probe through ``run``."""

    def __init__(self, name: str = "isolation") -> None:
        os.environ.setdefault("PYOPENGL_PLATFORM", "osmesa")  # before OpenGL is imported (only in the worker)
        os.environ.setdefault("GALLIUM_DRIVER", "llvmpipe")
        from conformance.backends.desktop.glrun import GLBackend
        from conformance.backends.desktop.osmesa import OSMesaContext

        self.name = name
        self.gl = GLBackend(OSMesaContext(name), name)

    def describe(self) -> dict[str, Any]:
        return {**self.gl.describe(), "name": self.name}

    def feedback(self, scenes: Sequence[Any], **opts: Any) -> list[ProbeResult]:
        return self.gl.feedback(scenes, **opts)

    def point_probe(self, scenes: Sequence[Any]) -> list[ProbeResult]:
        return self.gl.point_probe(scenes)

    def image(self, scenes: Sequence[Any], size: tuple[int, int] | None = None) -> list[ProbeResult]:
        return self.gl.image(scenes, size)

    def close(self) -> None:
        self.gl.close()


class CutShort(_Streams):
    """The calls probe with an executor that raises (as a bug in litmus would) when it reaches a glFinish."""

    def calls(self, streams: Sequence[CallStream], size: tuple[int, int] | None = None) -> list[ProbeResult]:
        from conformance.backends.desktop.stream_run import StreamExecutor, run_streams

        class RaisesAtGlFinish(StreamExecutor):
            def execute(self, k: int, c: Call) -> None:
                if c.name == "glFinish":
                    raise RuntimeError(f"litmus cut the stream short at call {k}")
                super().execute(k, c)

        return run_streams(self.gl, streams, size, RaisesAtGlFinish)


class NoReset(_Streams):
    """The calls probe with the explicit reset disabled, so that a leak can only be repaired by a fresh context."""

    def calls(self, streams: Sequence[CallStream], size: tuple[int, int] | None = None) -> list[ProbeResult]:
        from conformance.backends.desktop import stream_run

        stream_run.reset_state = lambda backend: None
        return stream_run.run_streams(self.gl, streams, size)


# ----------------------------------------------------------------------------------------------------------


def assert_same(paired: ProbeResult, alone: ProbeResult) -> None:
    """Everything the judge reads (status, GL errors, queries, draws, skipped calls, colours, pixels) as alone,
    and the oracle's state machine passes it."""
    judgement = judge_stream(PROBE, execute(PROBE), paired)
    assert judgement.status == Status.PASS, judgement.detail
    assert paired.status == alone.status, (paired.detail, alone.detail)
    assert paired.gl_errors == alone.gl_errors
    assert paired.state["queries"] == alone.state["queries"]
    assert paired.state["draws"] == alone.state["draws"] and paired.state["skipped"] == alone.state["skipped"]
    for field in ("colors", "window", "vertex_index", "draw", "image", "image_float"):
        np.testing.assert_array_equal(getattr(paired, field), getattr(alone, field), err_msg=field)


@pytest.fixture(scope="module")
def alone() -> ProbeResult:
    with open_backend("osmesa-llvmpipe", timeout_s=120) as gl:
        result = gl.calls([PROBE], SIZE)[0]
    assert result.status == "ok" and result.state["draws"] == 2 and len(result.colors) == 6, result.detail
    assert result.gl_errors == [], result.gl_errors
    assert "isolation" not in result.detail, result.detail  # GL's initial state is what the tables say
    return result


@pytest.mark.parametrize("kind", sorted(LEAKS))
def test_a_probe_after_a_leaking_stream_sees_what_it_sees_alone(kind: str, alone: ProbeResult) -> None:
    with open_backend("osmesa-llvmpipe", timeout_s=120) as gl:
        leaky, probe, again = gl.calls([LEAKS[kind], PROBE, PROBE], SIZE)
    assert_same(probe, alone)
    assert_same(again, alone)
    if kind in RESET:  # glPopAttrib after the stream restored nothing: the reset did
        assert "isolation: the context was not at GL's initial state" in leaky.detail, leaky.detail
        assert "reset explicitly" in leaky.detail
    else:
        assert "isolation" not in leaky.detail, leaky.detail


def test_a_stream_cut_short_by_an_exception_leaves_nothing_open(alone: ProbeResult) -> None:
    with open_backend(f"{THIS}:CutShort", timeout_s=120) as gl:
        cut, probe = gl.calls([CUT, PROBE], SIZE)
    assert cut.status == "error" and "RuntimeError: litmus cut the stream short at call 12" in cut.detail
    assert_same(probe, alone)


def test_a_leak_the_reset_cannot_repair_gets_a_fresh_context(alone: ProbeResult) -> None:
    with open_backend(f"{THIS}:NoReset", timeout_s=120) as gl:
        leaky, probe = gl.calls([LEAKS["pop-attrib-through-call-list"], PROBE], SIZE)
    assert "a fresh GL context was made for the next stream" in leaky.detail, leaky.detail
    assert_same(probe, alone)
    assert "isolation" not in probe.detail, probe.detail
