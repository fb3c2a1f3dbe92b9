"""The parameters of glLight*, glLightModel* and glMaterial* (GL 2.1 section 2.14.2, table 2.11): which names each
form accepts, how many values each takes, how the integer forms convert, and the ranges (oracle.gl_ranges)
beyond which GL records GL_INVALID_VALUE.

``parse`` turns one call's pname and argument into the float values GL stores, or the error GL records, or
(``unreadable``) a reason the call cannot be modelled: a vector shorter than the parameter needs, which a
real program would read past the end of.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from oracle.gl_ranges import SHININESS_RANGE, SPOT_EXPONENT_RANGE
from oracle.gl_spec import ENUMS

LIGHT_SIZES: dict[str, int] = {
    "GL_AMBIENT": 4, "GL_DIFFUSE": 4, "GL_SPECULAR": 4, "GL_POSITION": 4, "GL_SPOT_DIRECTION": 3,
    "GL_SPOT_EXPONENT": 1, "GL_SPOT_CUTOFF": 1, "GL_CONSTANT_ATTENUATION": 1, "GL_LINEAR_ATTENUATION": 1,
    "GL_QUADRATIC_ATTENUATION": 1,
}
MATERIAL_SIZES: dict[str, int] = {
    "GL_AMBIENT": 4, "GL_DIFFUSE": 4, "GL_SPECULAR": 4, "GL_EMISSION": 4, "GL_SHININESS": 1,
    "GL_AMBIENT_AND_DIFFUSE": 4, "GL_COLOR_INDEXES": 3,
}
LIGHT_MODEL_SIZES: dict[str, int] = {
    "GL_LIGHT_MODEL_AMBIENT": 4, "GL_LIGHT_MODEL_LOCAL_VIEWER": 1, "GL_LIGHT_MODEL_TWO_SIDE": 1,
    "GL_LIGHT_MODEL_COLOR_CONTROL": 1,
}
# the integer forms map colours linearly onto [-1, 1] (table 2.9) and convert everything else directly
COLOR_PARAMS = frozenset({"GL_AMBIENT", "GL_DIFFUSE", "GL_SPECULAR", "GL_EMISSION", "GL_AMBIENT_AND_DIFFUSE",
                          "GL_LIGHT_MODEL_AMBIENT"})
COLOR_CONTROLS = {ENUMS["GL_SINGLE_COLOR"]: "single", ENUMS["GL_SEPARATE_SPECULAR_COLOR"]: "separate_specular"}


def to_float32(x: float) -> float:
    """x as the float32 GL receives through an ``f`` entry point (out of range: +-inf)."""
    with np.errstate(over="ignore"):
        return float(np.float32(x))


def int_to_color(c: int) -> float:
    """Table 2.9: a GLint colour component c maps to (2c + 1) / (2^32 - 1)."""
    return (2.0 * c + 1.0) / 4294967295.0


def ubyte_to_color(c: int) -> float:
    """Table 2.9: a GLubyte component maps to c / 255 (the argument taken modulo 256, as C converts it)."""
    return (int(c) % 256) / 255.0


@dataclass(frozen=True)
class Parsed:
    """One parameter call's outcome: ``values`` to store, or an ``error`` with ``why``, or ``unreadable``."""

    values: tuple[float, ...] = ()
    error: str = ""
    why: str = ""
    unreadable: str = ""


def _range_problem(table: str, pname: str, value: float) -> str:
    """Why ``value`` is GL_INVALID_VALUE for ``pname`` (written so that NaN passes, as in Mesa: the spec leaves
    a non-number's result unspecified, 2.1.1), or ""."""
    if table == "light":
        if pname == "GL_SPOT_EXPONENT" and (value < SPOT_EXPONENT_RANGE[0] or value > SPOT_EXPONENT_RANGE[1]):
            return "GL_SPOT_EXPONENT outside [0, 128] (2.14.2)"
        if pname == "GL_SPOT_CUTOFF" and (value < 0.0 or value > 90.0) and value != 180.0:
            return "GL_SPOT_CUTOFF outside [0, 90] and not 180 (2.14.2)"
        if pname.endswith("_ATTENUATION") and value < 0.0:
            return f"{pname} negative (2.14.2)"
    if table == "material" and pname == "GL_SHININESS" and (value < SHININESS_RANGE[0] or value > SHININESS_RANGE[1]):
        return "GL_SHININESS outside [0, 128] (2.14.2)"
    return ""


def _convert(form: str, pname: str, raw: Sequence[Any]) -> tuple[float, ...]:
    if form == "f":
        return tuple(to_float32(float(x)) for x in raw)
    if form == "d":
        return tuple(float(x) for x in raw)
    ints = [int(x) if math.isfinite(float(x)) else 0 for x in raw]  # C's GLint array
    if pname in COLOR_PARAMS:
        return tuple(to_float32(int_to_color(c)) for c in ints)
    return tuple(to_float32(float(c)) for c in ints)


def parse(table: str, call_name: str, pname: str | None, arg: Any) -> Parsed:
    """The values of glLight* (``table`` "light"), glMaterial* ("material") or glLightModel* ("light_model").

    ``call_name`` gives the form (scalar or v, float or int); ``pname`` is the spec name or None for an enum
    litmus does not know (GL_INVALID_ENUM).
    """
    sizes = {"light": LIGHT_SIZES, "material": MATERIAL_SIZES, "light_model": LIGHT_MODEL_SIZES}[table]
    if pname not in sizes:
        return Parsed(error="GL_INVALID_ENUM", why=f"{call_name}: pname is not a {table.replace('_', ' ')} "
                                                  "parameter (2.14.2, table 2.11)")
    vector = call_name.endswith("v")
    form = "i" if call_name.rstrip("v").endswith("i") else "f"
    size = sizes[pname]
    if not vector:
        if size != 1:
            return Parsed(error="GL_INVALID_ENUM", why=f"{call_name}: {pname} takes {size} values; the non-vector "
                                                      "form accepts only single-valued parameters (2.14.2)")
        raw: Sequence[Any] = (arg,)
    else:
        raw = tuple(arg)
        if len(raw) < size:
            return Parsed(unreadable=f"{call_name}({pname}) given {len(raw)} value(s): GL reads {size}")
        raw = raw[:size]
    values = _convert(form, pname, raw)
    control = table == "light_model" and pname == "GL_LIGHT_MODEL_COLOR_CONTROL"
    if control and values[0] not in (float(k) for k in COLOR_CONTROLS):
        return Parsed(error="GL_INVALID_ENUM", why=f"{call_name}: GL_LIGHT_MODEL_COLOR_CONTROL must be "
                                                  "GL_SINGLE_COLOR or GL_SEPARATE_SPECULAR_COLOR (2.14.2)")
    if size == 1:
        problem = _range_problem(table, pname, values[0])
        if problem:
            return Parsed(error="GL_INVALID_VALUE", why=f"{call_name}: {problem}")
    return Parsed(values=values)
