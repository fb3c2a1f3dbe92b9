"""A headless OpenGL ES 1.1 context through EGL: a pbuffer config with 8 bits per channel and
EGL_OPENGL_ES_BIT, EGL_CONTEXT_CLIENT_VERSION 1.

Imported only inside a backend worker, with PYOPENGL_PLATFORM=egl in the environment. Which EGL and which
GLES 1 library PyOpenGL binds is chosen here, before anything of PyOpenGL's EGL or GLES1 is imported: by
default the system's (libEGL.so.1, libGLESv1_CM.so.1, through glvnd for Mesa), or the files named by
LITMUS_GLES1_EGL and LITMUS_GLES1_LIBRARY (what a backend spec ``egl-gles1:egl=PATH,gles=PATH`` sets), which
are loaded RTLD_GLOBAL and put in place of the libraries PyOpenGL's EGL platform would look up by name.
"""

from __future__ import annotations

import ctypes
import os
from typing import Any

from conformance.backends.base import BackendUnavailable
from conformance.backends.desktop.egl import EGLContext

EGL_ENV = "LITMUS_GLES1_EGL"
GLES_ENV = "LITMUS_GLES1_LIBRARY"
EGL_CONTEXT_CLIENT_VERSION = 0x3098


def _load(path: str, what: str, name: str) -> ctypes.CDLL:
    try:
        return ctypes.CDLL(path, mode=ctypes.RTLD_GLOBAL)
    except OSError as exc:
        raise BackendUnavailable(name, f"cannot load the {what} library {path!r}: {exc}") from None


def choose_libraries(name: str) -> dict[str, str]:
    """Bind PyOpenGL's EGL platform to the libraries the environment names; what was chosen, by role."""
    egl_path, gles_path = os.environ.get(EGL_ENV, ""), os.environ.get(GLES_ENV, "")
    if os.environ.get("PYOPENGL_PLATFORM") != "egl":
        raise BackendUnavailable(name, "PYOPENGL_PLATFORM must be 'egl' before OpenGL is imported")
    from OpenGL import platform

    chosen = {}
    if egl_path:
        platform.PLATFORM.EGL = _load(egl_path, "EGL", name)  # in place of PyOpenGL's lazy lookup of 'EGL'
        chosen["EGL"] = egl_path
    if gles_path:
        platform.PLATFORM.GLES1 = _load(gles_path, "GLES 1", name)
        chosen["GLES1"] = gles_path
    return chosen


class _ES1:
    """PyOpenGL's EGL module as EGLContext's context creation sees it, asking for OpenGL ES 1 instead of desktop
    GL: the renderable bit, the bound API and the context's client version."""

    def __init__(self, egl: Any):
        self._egl = egl
        self.EGL_OPENGL_BIT = egl.EGL_OPENGL_ES_BIT
        self.EGL_OPENGL_API = egl.EGL_OPENGL_ES_API

    def __getattr__(self, name: str) -> Any:
        return getattr(self._egl, name)

    def eglCreateContext(self, display: Any, config: Any, share: Any, attrs: Any) -> Any:
        version = (self._egl.EGLint * 3)(EGL_CONTEXT_CLIENT_VERSION, 1, self._egl.EGL_NONE)
        return self._egl.eglCreateContext(display, config, share, version)


class GLES1Context(EGLContext):
    """Makes an OpenGL ES 1.1 context current on an EGL pbuffer (the probes render into framebuffer objects)."""

    library = "libEGL.so.1 (or LITMUS_GLES1_EGL), loaded by PyOpenGL as 'EGL'"

    def __init__(self, name: str = "egl-gles1") -> None:
        self.chosen = choose_libraries(name)
        super().__init__(name)

    def create_context(self) -> None:
        """EGLContext's sequence with the ES choices: EGL_OPENGL_ES_BIT, EGL_OPENGL_ES_API, client version 1."""
        real = self.egl
        self.egl = _ES1(real)  # type: ignore[assignment]
        try:
            super().create_context()
        except BackendUnavailable as exc:
            raise BackendUnavailable(self.name, exc.reason.replace("desktop OpenGL", "OpenGL ES 1")) from None
        finally:
            self.egl = real
        real.eglGetProcAddress.restype = ctypes.c_void_p

    def proc(self, name: str, restype: Any, *argtypes: Any) -> Any:
        """An extension entry point by eglGetProcAddress (PyOpenGL's GLES1 extension wrappers look for it in
        the wrong place), or None where the implementation has none."""
        address = self.egl.eglGetProcAddress(name.encode())
        return ctypes.CFUNCTYPE(restype, *argtypes)(address) if address else None

    def describe(self) -> dict[str, Any]:
        return {**super().describe(), "chosen_libraries": self.chosen}
