"""Reading GL's errors on the worker side: every pending error, by code and by name.

Imported after the platform module and after glrun has turned PyOpenGL's error checking off (glrun.py's
docstring says why): the raw glGetError has no checker around it.
"""

from __future__ import annotations

from OpenGL.raw.GL.VERSION import GL_1_0

from oracle.gl_spec import ERROR_CODES, ERROR_NAMES, error_name

__all__ = ["ERROR_NAMES", "error_codes", "error_names"]

NO_ERROR = ERROR_CODES["GL_NO_ERROR"]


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
    return [error_name(code) for code in error_codes()]
