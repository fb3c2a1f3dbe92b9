"""The probes on a real GL context, in this process (the worker's side; never imported by litmus's own).

``GLBackend(context)`` takes any object that has made a GL context current (osmesa.py, egl.py, or a
third-party one) and runs each probe's call stream (conformance/backends/probes.py ``probe_stream``) on it
with the one executor (stream_run.py, through probe_run.py for the feedback, point and image probes). The
platform module (OpenGL.osmesa / OpenGL.EGL) must be imported before this one: PyOpenGL's EGL bindings break
when error checking is off at their import, and litmus turns it off here to read glGetError itself after
every call.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import Any

import numpy as np
import OpenGL

OpenGL.ERROR_CHECKING = False  # litmus calls glGetError itself, after every call, and records what it says
from OpenGL import GL  # noqa: E402
from OpenGL.raw.GL.VERSION import GL_1_0 as raw10  # noqa: E402

from conformance.backends.base import ProbeResult  # noqa: E402
from conformance.backends.desktop.gl_errors import error_codes  # noqa: E402
from conformance.backends.probes import ProbeStream, probe_stream  # noqa: E402
from oracle.calls import CallStream  # noqa: E402
from oracle.scene import Scene  # noqa: E402


class _Framebuffers:
    """Framebuffer objects by (colour format, width, height), so that 8-bit readback never meets RGB565; each
    with a GL_DEPTH_COMPONENT24 renderbuffer, so that a depth test has a buffer to test against (without one
    it always passes, GL 2.1 4.1.6)."""

    def __init__(self) -> None:
        self.cache: dict[tuple[int, int, int], tuple[int, int, int] | None] = {}

    def bind(self, fmt: int, width: int, height: int) -> bool:
        key = (fmt, width, height)
        if key not in self.cache:
            if len(self.cache) > 8:
                self.release()
            fbo, color, depth = int(GL.glGenFramebuffers(1)), int(GL.glGenRenderbuffers(1)), \
                int(GL.glGenRenderbuffers(1))
            GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, fbo)
            for rb, internal, attachment in ((color, fmt, GL.GL_COLOR_ATTACHMENT0),
                                             (depth, GL.GL_DEPTH_COMPONENT24, GL.GL_DEPTH_ATTACHMENT)):
                GL.glBindRenderbuffer(GL.GL_RENDERBUFFER, rb)
                GL.glRenderbufferStorage(GL.GL_RENDERBUFFER, internal, width, height)
                GL.glFramebufferRenderbuffer(GL.GL_FRAMEBUFFER, attachment, GL.GL_RENDERBUFFER, rb)
            complete = GL.glCheckFramebufferStatus(GL.GL_FRAMEBUFFER) == GL.GL_FRAMEBUFFER_COMPLETE
            error_codes()
            self.cache[key] = (fbo, color, depth) if complete else None
        entry = self.cache[key]
        GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, entry[0] if entry else 0)
        return entry is not None

    def release(self) -> None:
        GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, 0)
        for entry in self.cache.values():
            if entry:
                GL.glDeleteFramebuffers(1, [entry[0]])
                GL.glDeleteRenderbuffers(2, [entry[1], entry[2]])
        self.cache.clear()


def mapped_libraries() -> dict[str, str]:
    """The GL-side shared libraries this process has loaded, by file name (their names carry versions)."""
    out: dict[str, str] = {}
    keys = ("OSMesa", "EGL", "GL", "gallium", "LLVM", "glapi", "dri", "nvidia", "vulkan", "swrast")
    try:
        with open("/proc/self/maps") as fh:
            for line in fh:
                path = line.split()[-1]
                base = os.path.basename(path)
                if ".so" in base and any(k in base for k in keys):
                    out.setdefault(base, os.path.realpath(path))
    except OSError:
        pass
    return out


class GLBackend:
    """The Backend protocol on whatever GL context ``context`` made current in this process."""

    def __init__(self, context: Any, name: str = "gl"):
        self.context = context
        self.name = name
        self.fbos = _Framebuffers()
        self.max_lights = int(GL.glGetIntegerv(GL.GL_MAX_LIGHTS))
        error_codes()

    def describe(self) -> dict[str, Any]:
        def text(e: int) -> str:
            v = GL.glGetString(e)
            return v.decode(errors="replace") if isinstance(v, bytes) else str(v or "")

        count = int(GL.glGetIntegerv(GL.GL_NUM_EXTENSIONS))
        ext = [GL.glGetStringi(GL.GL_EXTENSIONS, i).decode() for i in range(count)] if count else \
            text(GL.GL_EXTENSIONS).split()
        error_codes()
        libs = {"PyOpenGL": OpenGL.__version__, "numpy": np.__version__, **mapped_libraries()}
        info = {"name": self.name, "vendor": text(GL.GL_VENDOR), "renderer": text(GL.GL_RENDERER),
                "version": text(GL.GL_VERSION), "extensions": ext, "max_lights": self.max_lights,
                "max_modelview_depth": int(GL.glGetIntegerv(GL.GL_MAX_MODELVIEW_STACK_DEPTH)),
                "max_projection_depth": int(GL.glGetIntegerv(GL.GL_MAX_PROJECTION_STACK_DEPTH)),
                "libraries": libs}
        extra = getattr(self.context, "describe", None)
        if callable(extra):
            info["platform"] = extra()
        return info

    def context_lost(self) -> str | None:
        check = getattr(self.context, "lost", None)
        reason = check() if callable(check) else None
        if reason:
            return reason
        if bool(GL.glGetGraphicsResetStatus) and int(GL.glGetGraphicsResetStatus()) != GL.GL_NO_ERROR:
            return "glGetGraphicsResetStatus reports a reset"
        return None

    # -- one probe ----------------------------------------------------------------------------------------

    def begin(self) -> None:
        """Before a probe's pass: GL's initial state kept on the attribute stacks (glPushAttrib,
        glPushClientAttrib of everything), the projection and modelview identity."""
        error_codes()
        GL.glPushAttrib(GL.GL_ALL_ATTRIB_BITS)
        GL.glPushClientAttrib(GL.GL_CLIENT_ALL_ATTRIB_BITS)
        for mode in (GL.GL_PROJECTION, GL.GL_MODELVIEW):
            GL.glMatrixMode(mode)
            GL.glLoadIdentity()

    def end(self) -> None:
        """After a pass: render mode back to GL_RENDER, the attribute stacks popped, the matrices identity,
        the default framebuffer bound, pending errors dropped."""
        raw10.glRenderMode(GL.GL_RENDER)
        GL.glPopClientAttrib()
        GL.glPopAttrib()
        for mode in (GL.GL_PROJECTION, GL.GL_MODELVIEW):
            GL.glMatrixMode(mode)
            GL.glLoadIdentity()
        GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, 0)
        error_codes()

    def _probe(self, probe: str, scenes: Sequence[Scene], **opts: Any) -> list[ProbeResult]:
        return self.run_probe_streams([probe_stream(probe, s, **opts) for s in scenes])

    # -- the protocol -----------------------------------------------------------------------------------

    def run_probe_streams(self, streams: Sequence[ProbeStream]) -> list[ProbeResult]:
        """The feedback, point or image probe from each scene's probe stream (probes.probe_stream)."""
        from conformance.backends.desktop.probe_run import run_probe_stream

        return [run_probe_stream(self, ps) for ps in streams]

    def feedback(self, scenes: Sequence[Scene], **opts: Any) -> list[ProbeResult]:
        return self._probe("feedback", scenes)

    def point_probe(self, scenes: Sequence[Scene]) -> list[ProbeResult]:
        return self._probe("point", scenes)

    def image(self, scenes: Sequence[Scene], size: tuple[int, int] | None = None) -> list[ProbeResult]:
        return self._probe("image", scenes, size=size)

    def calls(self, streams: Sequence[CallStream], size: tuple[int, int] | None = None) -> list[ProbeResult]:
        """The call-stream probe (conformance/backends/desktop/stream_run.py): one result per CallStream."""
        from conformance.backends.desktop.stream_run import run_streams

        return run_streams(self, streams, size)

    def close(self) -> None:
        self.fbos.release()
        destroy = getattr(self.context, "destroy", None)
        if callable(destroy):
            destroy()
