"""The probes' GL calls (conformance/glcalls.py, probes.py) as OpenGL ES 1.1 calls, float or fixed point.

OpenGL ES 1.1 has the lighting calls of desktop GL with fewer forms: glLightModelf / glLightModelx only (no
glLightModeli), glColor4f / glColor4x (no glColor4fv), and no glColorMaterial. ``translate(calls, style)``
rewrites a call list into those forms; with ``style="fixed"`` every lighting value goes through the ``x``
entry points (glLightxv, glLightx, glMaterialxv, glMaterialx, glLightModelxv, glLightModelx, glColor4x,
glNormal3x, glLoadMatrixx) and the vertex arrays are GL_FIXED, as 16.16 integers (gles1_fixed.py). A call
OpenGL ES 1.1 has no form for raises ``NotExpressible`` with the reason. No OpenGL here.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from conformance.backends.gles1.fixed import to_fixed
from conformance.capabilities import GLES_11_LACKS
from conformance.glcalls import ArrayRef, GLCall, GLenum, PointLoop
from oracle.gl_spec import ENUMS, enum

STYLES = ("float", "fixed")
GL_FIXED = GLenum("GL_FIXED", enum("GL_FIXED"))
TRACKED_ONLY = (ENUMS["GL_FRONT_AND_BACK"], ENUMS["GL_AMBIENT_AND_DIFFUSE"])  # glColorMaterial's only mode in ES 1.1
_KEPT = {"glViewport", "glMatrixMode", "glLoadIdentity", "glEnable", "glDisable", "glShadeModel", "glFrontFace",
         "glClear", "glClearColor", "glEnableClientState", "glDrawArrays"}
_FIXED_FORM = {"glLightfv": "glLightxv", "glLightf": "glLightx", "glMaterialfv": "glMaterialxv",
               "glMaterialf": "glMaterialx", "glLightModelfv": "glLightModelxv", "glLoadMatrixf": "glLoadMatrixx"}
_POINTERS = {"glVertexPointer", "glNormalPointer", "glColorPointer", "glTexCoordPointer"}
_CURRENT = {"glNormalPointer": "glNormal3x", "glColorPointer": "glColor4x"}
_ES_PRIMITIVES = range(0, 7)  # GL_POINTS .. GL_TRIANGLE_FAN
LIGHT_MODEL_TWO_SIDE = ENUMS["GL_LIGHT_MODEL_TWO_SIDE"]
FRONT_AND_BACK = ENUMS["GL_FRONT_AND_BACK"]


class NotExpressible(ValueError):
    """A call OpenGL ES 1.1 has no form for (the message says why)."""


Call = GLCall | PointLoop


def _x(value: float | tuple[float, ...]) -> int | tuple[int, ...]:
    fixed = to_fixed(np.atleast_1d(np.asarray(value, dtype=np.float64)))
    return tuple(int(v) for v in fixed) if isinstance(value, tuple) else int(fixed[0])


def _fixed_args(args: Sequence[object]) -> tuple[object, ...]:
    return tuple(_x(a) if isinstance(a, (float, tuple)) else a for a in args)


def _one(call: GLCall, style: str) -> list[Call]:
    name, args = call.name, call.args
    if name in _KEPT:
        if name == "glDrawArrays" and isinstance(args[0], GLenum) and args[0].value not in _ES_PRIMITIVES:
            raise NotExpressible(GLES_11_LACKS["quads"])
        return [call]
    if name in ("glMaterialfv", "glMaterialf") and getattr(args[0], "value", None) != FRONT_AND_BACK:
        raise NotExpressible(GLES_11_LACKS["face_materials"])
    if name in _FIXED_FORM:
        return [GLCall(_FIXED_FORM[name], _fixed_args(args)) if style == "fixed" else call]
    if name == "glLightModeli":
        pname = args[0]
        if isinstance(pname, GLenum) and pname.value == LIGHT_MODEL_TWO_SIDE:
            return [GLCall("glLightModelx", (pname, _x(float(args[1])))) if style == "fixed"
                    else GLCall("glLightModelf", (pname, float(args[1])))]
        raise NotExpressible(GLES_11_LACKS["local_viewer" if "LOCAL_VIEWER" in str(pname) else "separate_specular"])
    if name == "glColorMaterial":
        if tuple(a.value for a in args if isinstance(a, GLenum)) == TRACKED_ONLY:
            return []  # the mode ES 1.1 always has
        raise NotExpressible(GLES_11_LACKS["color_material_modes"])
    if name == "glColor4fv":
        color = tuple(float(c) for c in args[0])  # type: ignore[union-attr]
        return [GLCall("glColor4x", _x(color)) if style == "fixed" else GLCall("glColor4f", color)]
    if name in ("glFeedbackBuffer", "glRenderMode"):
        raise NotExpressible(GLES_11_LACKS["feedback"])
    if name in ("glBegin", "glEnd", "glVertex4f", "glNormal3f", "glColor4f"):
        raise NotExpressible(GLES_11_LACKS["immediate_mode"])
    raise NotExpressible(f"litmus has no OpenGL ES 1.1 form of {name}")


def _pointer(call: GLCall, style: str) -> list[Call]:
    """A float array as given, or (fixed) as GL_FIXED; a normal or colour array that is the same at every
    vertex becomes the current normal or colour (glNormal3x, glColor4x)."""
    *head, ref = call.args
    assert isinstance(ref, ArrayRef)
    if style != "fixed":
        return [call]
    rows = np.asarray(ref.data, dtype=np.float64)
    if call.name in _CURRENT and len(rows) and np.all(rows == rows[0]):
        return [GLCall(_CURRENT[call.name], _x(tuple(float(v) for v in rows[0])))]  # type: ignore[arg-type]
    fixed = ArrayRef(ref.name, to_fixed(rows))
    if call.name == "glNormalPointer":
        return [GLCall(call.name, (GL_FIXED, head[1], fixed))]
    return [GLCall(call.name, (head[0], GL_FIXED, head[2], fixed))]


def translate(calls: Sequence[Call], style: str = "float") -> list[Call]:
    """The calls in OpenGL ES 1.1's forms (``style``: "float" or "fixed"); NotExpressible if one has none, or
    (fixed) if a value is not exactly representable in 16.16."""
    if style not in STYLES:
        raise ValueError(f"style = {style!r}: must be one of {STYLES}")
    out: list[Call] = []
    for k, call in enumerate(calls):
        if isinstance(call, PointLoop):
            out.append(call)
        elif call.name in _POINTERS:
            replaced = _pointer(call, style)
            if replaced[0].name in _CURRENT.values():  # the array's glEnableClientState just before goes too
                enable = out.pop() if out and getattr(out[-1], "name", "") == "glEnableClientState" else None
                assert enable is not None and k > 0
            out += replaced
        else:
            out += _one(call, style)
    return out
