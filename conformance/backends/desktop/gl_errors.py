"""Reading GL's errors on the worker side: every pending error, by code and by name.

Imported after the platform module and after glrun has turned PyOpenGL's error checking off (glrun.py's
docstring says why): the raw glGetError has no checker around it.
"""

from __future__ import annotations

from OpenGL.raw.GL.VERSION import GL_1_0

ERROR_NAMES = {0x0500: "GL_INVALID_ENUM", 0x0501: "GL_INVALID_VALUE", 0x0502: "GL_INVALID_OPERATION",
               0x0503: "GL_STACK_OVERFLOW", 0x0504: "GL_STACK_UNDERFLOW", 0x0505: "GL_OUT_OF_MEMORY",
               0x0506: "GL_INVALID_FRAMEBUFFER_OPERATION", 0x0507: "GL_CONTEXT_LOST"}
NO_ERROR = 0


def error_codes() -> list[int]:
    """Every pending GL error, read until GL_NO_ERROR."""
    out = []
    for _ in range(16):  # an implementation may keep one flag per error kind
        err = int(GL_1_0.glGetError())
        if err == NO_ERROR:
            break
        out.append(err)
    return out


def error_names() -> list[str]:
    """Every pending GL error by name."""
    return [ERROR_NAMES.get(code, hex(code)) for code in error_codes()]
