"""An off-screen Mesa context (OSMesa); the Gallium driver comes from GALLIUM_DRIVER, set by the worker.

Imported only inside a backend worker, after PYOPENGL_PLATFORM=osmesa is in the environment.
"""

from __future__ import annotations

import os
from typing import Any

from conformance.backends.base import BackendUnavailable

SIZE = 16  # the context's own buffer; the probes render into framebuffer objects


class OSMesaContext:
    """Creates an OSMesa RGBA context with a small buffer and makes it current."""

    library = "libOSMesa.so.8 (Debian/Ubuntu package libosmesa6), loaded by PyOpenGL as 'OSMesa'"

    def __init__(self, name: str = "osmesa") -> None:
        try:
            from OpenGL import GL, arrays, osmesa
        except Exception as exc:  # PyOpenGL raises ImportError or OSError subclasses depending on the failure
            raise BackendUnavailable(name, f"cannot load {self.library}: {exc}") from None
        self._osmesa = osmesa
        try:
            self.ctx = osmesa.OSMesaCreateContextExt(osmesa.OSMESA_RGBA, 24, 0, 0, None)
        except Exception as exc:
            raise BackendUnavailable(name, f"OSMesaCreateContextExt failed: {exc}") from None
        if not self.ctx:
            raise BackendUnavailable(name, "OSMesaCreateContextExt returned no context "
                                     f"(GALLIUM_DRIVER={os.environ.get('GALLIUM_DRIVER', '')!r})")
        self.buffer = arrays.GLubyteArray.zeros((SIZE, SIZE, 4))
        if not osmesa.OSMesaMakeCurrent(self.ctx, self.buffer, GL.GL_UNSIGNED_BYTE, SIZE, SIZE):
            raise BackendUnavailable(name, "OSMesaMakeCurrent failed")

    def describe(self) -> dict[str, Any]:
        return {"api": "OSMesa", "gallium_driver": os.environ.get("GALLIUM_DRIVER", "(Mesa's default)")}

    def lost(self) -> str | None:
        return None if self._osmesa.OSMesaGetCurrentContext() else "OSMesaGetCurrentContext returned no context"

    def destroy(self) -> None:
        if self.ctx:
            self._osmesa.OSMesaDestroyContext(self.ctx)
            self.ctx = None
