"""Deliberately failing backends, for testing the worker's isolation (and yours: ``--backend`` accepts them).

``FaultyBackend`` answers like the oracle, except for scenes whose front shininess is one of the triggers
below (for call streams: a glMaterialf / glMateriali of GL_SHININESS to one): then it segfaults, aborts,
hangs, loses its "context", or (``POISON`` then ``AFTER_POISON``) crashes only when a poisoning scene ran
earlier in the same process, which is what the worker's bisection finds.

``MaterialInBeginEnd`` and ``ColorMaterialOrder`` (``STREAM_FAULTS``) are real osmesa-llvmpipe GL backends
whose scene probes are untouched (the scene suite cannot see them) and whose call-stream executor has one
order bug of the kind real drivers have had: glMaterial between glBegin and glEnd dropped; glEnable(
GL_COLOR_MATERIAL) not loading the current colour into the tracked material until the next glColor.
"""

from __future__ import annotations

import ctypes
import os
from collections.abc import Sequence
from typing import Any

import numpy as np

from conformance.backends.base import ProbeResult
from conformance.backends.software.oracle import OracleBackend
from oracle.calls import Call, CallStream, enum_value
from oracle.scene import Scene

SEGFAULT = 13.0
HANG = 17.0
ABORT = 19.0
POISON = 23.0
AFTER_POISON = 29.0
LOSE_CONTEXT = 31.0
TRIGGERS = {"segfault": SEGFAULT, "hang": HANG, "abort": ABORT, "poison": POISON, "after_poison": AFTER_POISON,
            "lose_context": LOSE_CONTEXT}


class FaultyBackend(OracleBackend):
    def __init__(self, name: str = "faulty"):
        super().__init__(name)
        self.poisoned = False
        self.lost = ""

    def _fault(self, scene: Scene) -> None:
        self._trigger(scene.material.front.shininess)

    def _trigger(self, trigger: float) -> None:
        if trigger == SEGFAULT:
            ctypes.string_at(0)  # SIGSEGV
        elif trigger == ABORT:
            os.abort()
        elif trigger == HANG:
            while True:
                pass
        elif trigger == POISON:
            self.poisoned = True
        elif trigger == AFTER_POISON and self.poisoned:
            ctypes.string_at(0)
        elif trigger == LOSE_CONTEXT:
            self.lost = "simulated context loss"

    def context_lost(self) -> str | None:
        return self.lost or None

    def _each(self, scenes: Sequence[Scene], run: Any) -> list[ProbeResult]:
        out = []
        for scene in scenes:
            self._fault(scene)
            out += run([scene])
        return out

    def feedback(self, scenes: Sequence[Scene], **opts: Any) -> list[ProbeResult]:
        return self._each(scenes, lambda s: super(FaultyBackend, self).feedback(s, **opts))

    def point_probe(self, scenes: Sequence[Scene]) -> list[ProbeResult]:
        return self._each(scenes, super().point_probe)

    def image(self, scenes: Sequence[Scene], size: tuple[int, int] | None = None) -> list[ProbeResult]:
        return self._each(scenes, lambda s: super(FaultyBackend, self).image(s, size))

    def calls(self, streams: Sequence[CallStream], size: tuple[int, int] | None = None) -> list[ProbeResult]:
        out = []
        for stream in streams:
            for c in stream.calls:
                if c.name in ("glMaterialf", "glMateriali") and len(c.args) == 3 and c.args[1] == "GL_SHININESS":
                    self._trigger(float(c.args[2]))
            out += super().calls([stream], size)
        return out


# ----------------------------------------------------------------------------------------------------------
# Order bugs in a real GL's call-stream executor

STREAM_FAULTS = {"faulty-material-in-begin-end": "conformance.backends.software.faulty:MaterialInBeginEnd",
                 "faulty-color-material-order": "conformance.backends.software.faulty:ColorMaterialOrder"}
"""Name -> the spec that opens each (``open_backend(spec)``)."""

COLOR_CALLS = ("glColor3f", "glColor4f", "glColor3fv", "glColor4fv", "glColor3ub", "glColor4ub")


class _FaultyStreams:
    """osmesa-llvmpipe (a GLBackend in this worker) with a deliberately wrong call-stream executor."""

    default_name = "faulty-streams"

    def __init__(self, name: str = "") -> None:
        os.environ.setdefault("PYOPENGL_PLATFORM", "osmesa")  # before OpenGL is imported (only in the worker)
        os.environ.setdefault("GALLIUM_DRIVER", "llvmpipe")
        from conformance.backends.desktop.glrun import GLBackend
        from conformance.backends.desktop.osmesa import OSMesaContext

        self.name = name or self.default_name
        self.gl = GLBackend(OSMesaContext(self.name), self.name)

    def executor(self) -> type:
        raise NotImplementedError

    def describe(self) -> dict[str, Any]:
        return {**self.gl.describe(), "name": self.name}

    def context_lost(self) -> str | None:
        return self.gl.context_lost()

    def feedback(self, scenes: Sequence[Scene], **opts: Any) -> list[ProbeResult]:
        return self.gl.feedback(scenes, **opts)

    def point_probe(self, scenes: Sequence[Scene]) -> list[ProbeResult]:
        return self.gl.point_probe(scenes)

    def image(self, scenes: Sequence[Scene], size: tuple[int, int] | None = None) -> list[ProbeResult]:
        return self.gl.image(scenes, size)

    def calls(self, streams: Sequence[CallStream], size: tuple[int, int] | None = None) -> list[ProbeResult]:
        from conformance.backends.desktop.stream_run import run_streams

        return run_streams(self.gl, streams, size, self.executor())

    def close(self) -> None:
        self.gl.close()


class MaterialInBeginEnd(_FaultyStreams):
    """Drops every glMaterial* call made between glBegin and glEnd (also while compiling a display list)."""

    default_name = "faulty-material-in-begin-end"

    def executor(self) -> type:
        from conformance.backends.desktop.stream_run import StreamExecutor

        class DropsMaterialInBeginEnd(StreamExecutor):
            def execute(self, k: int, c: Call) -> None:
                if not (self.in_begin and c.name.startswith("glMaterial")):
                    super().execute(k, c)

        return DropsMaterialInBeginEnd


def _color_of(c: Call) -> tuple[float, ...]:
    """The RGBA a glColor call sets (GL 2.1 table 2.9: unsigned bytes map to c / 255)."""
    values = [float(x) for x in (c.args[0] if c.name.endswith("v") else c.args)]
    if c.name.endswith("ub"):
        values = [x / 255.0 for x in values]
    return (*values, 1.0)[:4] if len(values) == 3 else tuple(values[:4])


class ColorMaterialOrder(_FaultyStreams):
    """glEnable(GL_COLOR_MATERIAL) loads nothing: the tracked material keeps its value until the next glColor
    (or array draw with a colour array, or display list call), where the enable really happens. Inside a
    glBegin/glEnd the glColor is applied to the tracked material with glMaterialfv (what tracking does) and
    the enable happens after glEnd."""

    default_name = "faulty-color-material-order"

    def executor(self) -> type:
        from OpenGL import GL

        from conformance.backends.desktop.gl_errors import error_names
        from conformance.backends.desktop.stream_run import StreamExecutor

        cap = enum_value("GL_COLOR_MATERIAL")

        class DefersColorMaterialLoad(StreamExecutor):
            pending = False
            tracking: tuple[int, int] = (0, 0)  # (face, parameter) the pending enable will track
            colored = False  # a glColor inside this glBegin/glEnd was applied to the material

            def _enable(self) -> None:
                GL.glEnable(cap)
                self.pending = False

            def execute(self, k: int, c: Call) -> None:
                name, outside = c.name, not self.in_begin and self.compiling is None
                is_cap = len(c.args) == 1 and enum_value(c.args[0]) == cap
                if outside and name == "glEnable" and is_cap and not GL.glIsEnabled(cap):
                    self.pending = True  # enabled later, by the next glColor
                    return
                if outside and name == "glDisable" and is_cap:
                    self.pending = False
                elif self.pending and outside and (name in COLOR_CALLS or name == "glCallList" or (
                        name in ("glDrawArrays", "glDrawElements") and GL.glIsEnabled(GL.GL_COLOR_ARRAY))):
                    self._enable()
                elif self.pending and outside and name == "glBegin":
                    self.tracking = (int(GL.glGetIntegerv(GL.GL_COLOR_MATERIAL_FACE)),
                                     int(GL.glGetIntegerv(GL.GL_COLOR_MATERIAL_PARAMETER)))
                    error_names()
                super().execute(k, c)
                if self.pending and self.in_begin and self.compiling is None and name in COLOR_CALLS:
                    rgba = np.asarray(_color_of(c), dtype=np.float32)
                    GL.glMaterialfv(*self.tracking, rgba)  # what tracking would do, inside Begin/End
                    self.colored = True
                elif self.pending and name == "glEnd" and not self.in_begin and self.colored:
                    self.colored = False
                    self._enable()

        return DefersColorMaterialLoad
