"""The OpenGL ES 1.1 dialect of the probes' call streams (oracle/calls.py), float or fixed point. No OpenGL here.

OpenGL ES 1.1 has the lighting calls of desktop GL with fewer forms: glLightModelf / glLightModelx only (no
glLightModeli), glColor4f / glColor4x (no glColor4fv), and no glColorMaterial. ``translate(calls, style)``
rewrites a probe stream's calls into those forms; with ``style="fixed"`` every lighting value goes through the
``x`` entry points (glLightxv, glLightx, glMaterialxv, glMaterialx, glLightModelxv, glLightModelx, glColor4x,
glNormal3x, glLoadMatrixx) and the vertex arrays are GL_FIXED, as 16.16 integers (fixed.py). The point
probe's per-vertex projections (``oracle.calls.point_loop_at``) stay glLoadMatrixf in both styles: they place
points on pixel centres, which 16.16 need not hold. A call OpenGL ES 1.1 has no form for raises
``NotExpressible`` with the reason. ``SIGNATURES``: the argument kinds of every call the dialect emits, for the
executor (conformance/backends/desktop/stream_run.py); "fixed" and "fixeds" are GLfixed values and arrays.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from conformance.backends.gles1.fixed import to_fixed
from conformance.capabilities import GLES_11_LACKS
from oracle.calls import Call, enum_arg, enum_value, point_loop_at
from oracle.gl_spec import enum

STYLES = ("float", "fixed")
GL_FIXED = enum_arg(enum("GL_FIXED"))  # OpenGL ES's GLfixed array type, a stream enum with no desktop GL name
TRACKED_ONLY = ("GL_FRONT_AND_BACK", "GL_AMBIENT_AND_DIFFUSE")  # glColorMaterial: ES 1.1's only mode
_KEPT = {"glViewport", "glMatrixMode", "glLoadIdentity", "glEnable", "glDisable", "glShadeModel", "glFrontFace",
         "glClear", "glEnableClientState", "glDrawArrays"}
_FIXED_FORM = {"glLightfv": "glLightxv", "glLightf": "glLightx", "glMaterialfv": "glMaterialxv",
               "glMaterialf": "glMaterialx", "glLightModelfv": "glLightModelxv", "glLoadMatrixf": "glLoadMatrixx"}
_POINTERS = {"glVertexPointer", "glNormalPointer", "glColorPointer"}
_CURRENT = {"glNormalPointer": "glNormal3x", "glColorPointer": "glColor4x"}
_ES_PRIMITIVES = range(0, 7)  # GL_POINTS .. GL_TRIANGLE_FAN

_LIGHT = ("enum", "enum")
SIGNATURES: dict[str, tuple[str, ...]] = {
    "glViewport": ("int",) * 4, "glMatrixMode": ("enum",), "glLoadIdentity": (),
    "glLoadMatrixf": ("floats16",), "glLoadMatrixx": ("fixeds16",),
    "glLightf": (*_LIGHT, "float"), "glLightfv": (*_LIGHT, "floats"), "glLightx": (*_LIGHT, "fixed"),
    "glLightxv": (*_LIGHT, "fixeds"), "glMaterialf": (*_LIGHT, "float"), "glMaterialfv": (*_LIGHT, "floats"),
    "glMaterialx": (*_LIGHT, "fixed"), "glMaterialxv": (*_LIGHT, "fixeds"),
    "glLightModelf": ("enum", "float"), "glLightModelfv": ("enum", "floats"), "glLightModelx": ("enum", "fixed"),
    "glLightModelxv": ("enum", "fixeds"),
    "glColor4f": ("float",) * 4, "glColor4x": ("fixed",) * 4, "glNormal3f": ("float",) * 3,
    "glNormal3x": ("fixed",) * 3,
    "glEnable": ("enum",), "glDisable": ("enum",), "glShadeModel": ("enum",), "glFrontFace": ("enum",),
    "glCullFace": ("enum",), "glEnableClientState": ("enum",), "glDisableClientState": ("enum",),
    "glVertexPointer": ("int", "enum", "int", "array"), "glNormalPointer": ("enum", "int", "array"),
    "glColorPointer": ("int", "enum", "int", "array"), "glDrawArrays": ("enum", "int", "int"),
    "glClear": ("intenum",),
}
"""Every call of the OpenGL ES 1.1 dialect, with the kinds of its arguments."""


class NotExpressible(ValueError):
    """A call OpenGL ES 1.1 has no form for (the message says why)."""


def _x(value: float | tuple[float, ...]) -> int | tuple[int, ...]:
    fixed = to_fixed(np.atleast_1d(np.asarray(value, dtype=np.float64)))
    return tuple(int(v) for v in fixed) if isinstance(value, tuple) else int(fixed[0])


def _fixed_args(args: Sequence[object]) -> tuple[object, ...]:
    return tuple(_x(a) if isinstance(a, (float, tuple)) else a for a in args)


def _one(c: Call, style: str) -> list[Call]:
    name, args = c.name, c.args
    if name in _KEPT:
        if name == "glDrawArrays" and enum_value(args[0]) not in _ES_PRIMITIVES:
            raise NotExpressible(GLES_11_LACKS["quads"])
        return [c]
    if name in ("glMaterialfv", "glMaterialf") and args[0] != "GL_FRONT_AND_BACK":
        raise NotExpressible(GLES_11_LACKS["face_materials"])
    if name in _FIXED_FORM:
        return [Call(_FIXED_FORM[name], _fixed_args(args)) if style == "fixed" else c]
    if name == "glLightModeli":
        pname = args[0]
        if pname == "GL_LIGHT_MODEL_TWO_SIDE":
            return [Call("glLightModelx", (pname, _x(float(args[1])))) if style == "fixed"
                    else Call("glLightModelf", (pname, float(args[1])))]
        raise NotExpressible(GLES_11_LACKS["local_viewer" if "LOCAL_VIEWER" in str(pname) else "separate_specular"])
    if name == "glColorMaterial":
        if tuple(args) == TRACKED_ONLY:
            return []  # the mode ES 1.1 always has
        raise NotExpressible(GLES_11_LACKS["color_material_modes"])
    if name == "glColor4fv":
        color = tuple(float(v) for v in args[0])  # type: ignore[union-attr]
        return [Call("glColor4x", _x(color)) if style == "fixed" else Call("glColor4f", color)]  # type: ignore[arg-type]
    if name in ("glFeedbackBuffer", "glRenderMode"):
        raise NotExpressible(GLES_11_LACKS["feedback"])
    if name in ("glBegin", "glEnd", "glVertex4f", "glNormal3f", "glColor4f"):
        raise NotExpressible(GLES_11_LACKS["immediate_mode"])
    raise NotExpressible(f"litmus has no OpenGL ES 1.1 form of {name}")


def _pointer(c: Call, style: str) -> list[Call]:
    """A float array as given, or (fixed) as GL_FIXED; a normal or colour array that is the same at every
    vertex becomes the current normal or colour (glNormal3x, glColor4x)."""
    *head, rows = c.args
    if style != "fixed":
        return [c]
    data = np.asarray(rows, dtype=np.float32).astype(np.float64)  # the float32 arrays the float style sends
    if c.name in _CURRENT and len(data) and np.all(data == data[0]):
        return [Call(_CURRENT[c.name], _x(tuple(float(v) for v in data[0])))]  # type: ignore[arg-type]
    fixed = tuple(tuple(int(v) for v in row) for row in to_fixed(data).tolist())
    if c.name == "glNormalPointer":
        return [Call(c.name, (GL_FIXED, head[1], fixed))]
    return [Call(c.name, (head[0], GL_FIXED, head[2], fixed))]


def translate(calls: Sequence[Call], style: str = "float") -> list[Call]:
    """The calls in OpenGL ES 1.1's forms (``style``: "float" or "fixed"); NotExpressible if one has none, or
    (fixed) NotFixed if a value is not exactly representable in 16.16."""
    if style not in STYLES:
        raise ValueError(f"style = {style!r}: must be one of {STYLES}")
    out: list[Call] = []
    k = 0
    while k < len(calls):
        c = calls[k]
        pairs = point_loop_at(calls, k) if c.name == "glLoadMatrixf" else 0
        if pairs:
            out += calls[k:k + 2 * pairs]
            k += 2 * pairs
            continue
        if c.name in _POINTERS:
            replaced = _pointer(c, style)
            if replaced[0].name in _CURRENT.values():  # the array's glEnableClientState just before goes too
                enable = out.pop() if out and out[-1].name == "glEnableClientState" else None
                assert enable is not None and k > 0
            out += replaced
        else:
            out += _one(c, style)
        k += 1
    return out
