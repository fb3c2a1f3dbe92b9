"""A headless EGL context: a pbuffer config with 8 bits per channel and EGL_OPENGL_BIT, desktop GL bound.

Imported only inside a backend worker, after PYOPENGL_PLATFORM=egl (and, for Mesa, EGL_PLATFORM=surfaceless)
are in the environment. Asking for 8 bits per channel avoids the RGB565 config that a bare request can get;
the probes render into framebuffer objects anyway.
"""

from __future__ import annotations

import ctypes
import os
from typing import Any

from conformance.backends.base import BackendUnavailable

SIZE = 16


def _address(handle: Any) -> int | None:
    """EGL handles come back as ctypes pointers, which compare by identity: compare their addresses."""
    return ctypes.cast(handle, ctypes.c_void_p).value if handle is not None else None


class EGLContext:
    library = "libEGL.so.1 (packages libegl1 + libegl-mesa0 for Mesa), loaded by PyOpenGL as 'EGL'"

    def __init__(self, name: str = "egl") -> None:
        try:
            from OpenGL import EGL
        except Exception as exc:
            raise BackendUnavailable(name, f"cannot load {self.library}: {exc}") from None
        self.egl = EGL
        self.name = name
        try:
            self.create_context()
        except BackendUnavailable:
            raise
        except Exception as exc:  # PyOpenGL's EGLError: name the call and the EGL error, not the repr
            op = getattr(getattr(exc, "baseOperation", None), "__name__", "an EGL call")
            err = getattr(exc, "err", exc)
            raise BackendUnavailable(name, f"{op} failed: {getattr(err, 'name', err)} "
                                     f"(EGL_PLATFORM={os.environ.get('EGL_PLATFORM', '')!r})") from None

    def create_context(self) -> None:
        """Display, config, pbuffer and context, made current; a subclass with other choices overrides it."""
        EGL = self.egl
        self.display = EGL.eglGetDisplay(EGL.EGL_DEFAULT_DISPLAY)
        if not self.display:
            self._fail("eglGetDisplay(EGL_DEFAULT_DISPLAY) returned no display")
        major, minor = EGL.EGLint(), EGL.EGLint()
        if not EGL.eglInitialize(self.display, ctypes.pointer(major), ctypes.pointer(minor)):
            self._fail("eglInitialize failed")
        attrs = [EGL.EGL_SURFACE_TYPE, EGL.EGL_PBUFFER_BIT, EGL.EGL_RENDERABLE_TYPE, EGL.EGL_OPENGL_BIT,
                 EGL.EGL_RED_SIZE, 8, EGL.EGL_GREEN_SIZE, 8, EGL.EGL_BLUE_SIZE, 8, EGL.EGL_ALPHA_SIZE, 8,
                 EGL.EGL_NONE]
        config, count = EGL.EGLConfig(), EGL.EGLint()
        if not EGL.eglChooseConfig(self.display, (EGL.EGLint * len(attrs))(*attrs), ctypes.pointer(config), 1,
                                   ctypes.pointer(count)) or count.value < 1:
            self._fail("no EGL config with a pbuffer, desktop OpenGL and 8 bits per channel")
        if not EGL.eglBindAPI(EGL.EGL_OPENGL_API):
            self._fail("eglBindAPI(EGL_OPENGL_API) failed: this EGL has no desktop OpenGL")
        pbuffer = [EGL.EGL_WIDTH, SIZE, EGL.EGL_HEIGHT, SIZE, EGL.EGL_NONE]
        self.surface = EGL.eglCreatePbufferSurface(self.display, config, (EGL.EGLint * 5)(*pbuffer))
        if not self.surface:
            self._fail("eglCreatePbufferSurface failed")
        self.ctx = EGL.eglCreateContext(self.display, config, EGL.EGL_NO_CONTEXT, None)
        if not self.ctx:
            self._fail("eglCreateContext failed")
        if not EGL.eglMakeCurrent(self.display, self.surface, self.surface, self.ctx):
            self._fail("eglMakeCurrent failed")
        self.version = f"{major.value}.{minor.value}"

    def _fail(self, what: str) -> None:
        code = self.egl.eglGetError()
        raise BackendUnavailable(self.name, f"{what} (eglGetError 0x{int(code):04X}; "
                                 f"EGL_PLATFORM={os.environ.get('EGL_PLATFORM', '')!r})")

    def _query(self, what: int) -> str:
        v = self.egl.eglQueryString(self.display, what)
        return v.decode(errors="replace") if isinstance(v, bytes) else str(v or "")

    def describe(self) -> dict[str, Any]:
        return {"api": "EGL", "egl_version": self._query(self.egl.EGL_VERSION),
                "egl_vendor": self._query(self.egl.EGL_VENDOR),
                "egl_platform": os.environ.get("EGL_PLATFORM", ""),
                "gallium_driver": os.environ.get("GALLIUM_DRIVER", "")}

    def lost(self) -> str | None:
        if _address(self.egl.eglGetCurrentContext()) != _address(self.ctx):
            return "eglGetCurrentContext is no longer litmus's context"
        code = int(self.egl.eglGetError())
        return "EGL_CONTEXT_LOST" if code == self.egl.EGL_CONTEXT_LOST else None

    def destroy(self) -> None:
        egl = self.egl
        egl.eglMakeCurrent(self.display, egl.EGL_NO_SURFACE, egl.EGL_NO_SURFACE, egl.EGL_NO_CONTEXT)
        egl.eglDestroyContext(self.display, self.ctx)
        egl.eglDestroySurface(self.display, self.surface)
        egl.eglTerminate(self.display)
