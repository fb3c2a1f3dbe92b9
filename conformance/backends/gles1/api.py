"""The executor's OpenGL ES 1.1 dialect (worker side): the GLES 1 library's own entry points through ctypes.

``GLES1Api(library)`` gives stream_run.StreamExecutor what it calls on an OpenGL ES 1.1 context: each
function of calls.py's ``SIGNATURES`` (and the few the executor itself uses) straight from the library the
context chose, with ctypes argument types from the argument kinds (GLfixed as GLint, arrays as pointers;
PyOpenGL's array handling knows no GLfixed arrays), ES 1.1's four client arrays, and its glGetError. Imported
only after the context is current (gles1/run.py), since it imports the desktop executor's module.
"""

from __future__ import annotations

import ctypes
from typing import Any

import numpy as np

from conformance.backends.desktop.gl_errors import ERROR_NAMES
from conformance.backends.desktop.stream_run import GLApi
from conformance.backends.gles1.calls import GL_FIXED, SIGNATURES
from oracle.gl_spec import enum

_KIND_TYPES = {"enum": ctypes.c_uint, "intenum": ctypes.c_uint, "int": ctypes.c_int, "float": ctypes.c_float,
               "fixed": ctypes.c_int}
_OWN = {"glIsEnabled": (ctypes.c_ubyte, (ctypes.c_uint,)), "glGetPointerv": (None, (ctypes.c_uint, ctypes.c_void_p)),
        "glGetIntegerv": (None, (ctypes.c_uint, ctypes.c_void_p)), "glGetError": (ctypes.c_uint, ()),
        "glClearColor": (None, (ctypes.c_float,) * 4)}
"""Entry points the executor and the backend call that no probe stream holds: (restype, argtypes)."""
CLIENT_ARRAYS = tuple((enum(f"GL_{kind}_ARRAY"), enum(f"GL_{kind}_ARRAY_POINTER"))
                      for kind in ("VERTEX", "NORMAL", "COLOR", "TEXTURE_COORD"))
"""OpenGL ES 1.1's client arrays (vertex, normal, colour, texture coordinate) and the query of each pointer."""


class GLES1Api(GLApi):
    """The calls of the OpenGL ES 1.1 dialect on the GLES 1 library ``library`` (a ctypes.CDLL)."""

    desktop = False
    signatures = SIGNATURES

    def __init__(self, library: Any) -> None:
        super().__init__()
        self.library = library
        self.client_arrays = CLIENT_ARRAYS
        self._bound: dict[str, Any] = {}

    def function(self, name: str) -> Any:
        if name not in self._bound:
            self._bound[name] = self._bind(name)
        return self._bound[name]

    def _bind(self, name: str) -> Any:
        if name in _OWN:
            restype, argtypes = _OWN[name]
        elif name in SIGNATURES:
            restype, argtypes = None, tuple(_KIND_TYPES.get(kind, ctypes.c_void_p) for kind in SIGNATURES[name])
        else:
            return None
        fn = getattr(self.library, name, None)
        if fn is None:
            return None
        fn.restype = restype
        fn.argtypes = list(argtypes)
        return fn

    def error_codes(self) -> list[int]:
        out = []
        read = self.function("glGetError")
        for _ in range(16):
            code = int(read())
            if code == 0:
                break
            out.append(code)
        return out

    def error_names(self) -> list[str]:
        return [ERROR_NAMES.get(c, hex(c)) for c in self.error_codes()]

    def integer(self, pname: int) -> int:
        out = np.zeros(16, dtype=np.int32)
        self.function("glGetIntegerv")(pname, out.ctypes.data_as(ctypes.c_void_p))
        return int(out[0])

    def array_dtype(self, type_arg: Any) -> type:
        return np.int32 if type_arg == GL_FIXED else super().array_dtype(type_arg)
