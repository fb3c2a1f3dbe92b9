"""Client vertex arrays (GL 2.1 section 2.8): the pointers, their errors, and reading the elements a draw uses.

A stream gives each array's data as rows (one row per element, ``size`` numbers). litmus models tightly
packed GL_FLOAT data (stride 0, or the packed stride); an array of another type or stride is accepted as GL
accepts it, but the vertices read from it are marked unjudged. A disabled normal or colour array leaves every
vertex the current normal or colour; without the vertex array no vertex is specified at all (2.8).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from oracle.gl_spec import ENUMS

TYPE_BYTES = {ENUMS[name]: size for name, size in (("GL_BYTE", 1), ("GL_UNSIGNED_BYTE", 1), ("GL_SHORT", 2),
                                                   ("GL_UNSIGNED_SHORT", 2), ("GL_INT", 4), ("GL_UNSIGNED_INT", 4),
                                                   ("GL_FLOAT", 4), ("GL_DOUBLE", 8))}
TYPE_NAMES = {ENUMS[name]: name for name in ("GL_BYTE", "GL_UNSIGNED_BYTE", "GL_SHORT", "GL_UNSIGNED_SHORT", "GL_INT",
                                             "GL_UNSIGNED_INT", "GL_FLOAT", "GL_DOUBLE")}
GL_FLOAT = ENUMS["GL_FLOAT"]
# per array: the types and sizes glXPointer accepts (2.8, table 2.4)
ARRAY_RULES: dict[str, tuple[frozenset[int], tuple[int, ...]]] = {
    "vertex": (frozenset(ENUMS[t] for t in ("GL_SHORT", "GL_INT", "GL_FLOAT", "GL_DOUBLE")), (2, 3, 4)),
    "normal": (frozenset(ENUMS[t] for t in ("GL_BYTE", "GL_SHORT", "GL_INT", "GL_FLOAT", "GL_DOUBLE")), (3,)),
    "color": (frozenset(TYPE_NAMES), (3, 4)),
}
ARRAY_ENUMS = {ENUMS[f"GL_{array.upper()}_ARRAY"]: array for array in ("vertex", "normal", "color")}
POINTER_CALLS = {"glVertexPointer": "vertex", "glNormalPointer": "normal", "glColorPointer": "color"}
# glDrawElements' index types and the largest index each holds
INDEX_TYPES = {ENUMS["GL_UNSIGNED_BYTE"]: 0xFF, ENUMS["GL_UNSIGNED_SHORT"]: 0xFFFF,
               ENUMS["GL_UNSIGNED_INT"]: 0xFFFFFFFF}


@dataclass(frozen=True)
class Pointer:
    """One glXPointer call's array: size, type, stride and the rows given, and the call that set it."""

    size: int
    type: int
    stride: int
    rows: tuple[tuple[float, ...], ...]
    call: int

    @cached_property
    def lengths(self) -> frozenset[int]:
        """How many numbers the rows hold (one length where every row is as long)."""
        return frozenset(map(len, self.rows))

    @cached_property
    def table(self) -> np.ndarray | None:
        """The rows as an (N, size) float64 array, or None where they are not all ``size`` numbers long."""
        if self.lengths - {self.size}:
            return None
        return np.asarray(self.rows, dtype=np.float64).reshape(len(self.rows), self.size)

    def problem(self, array: str) -> str:
        """Why litmus cannot read this array's elements as GL does, or ""."""
        if self.type != GL_FLOAT:
            return f"a {TYPE_NAMES.get(self.type, hex(self.type))} {array} array (litmus models GL_FLOAT only)"
        if self.stride not in (0, self.size * TYPE_BYTES[self.type]):
            return f"a {array} array with stride {self.stride} (litmus models packed arrays only)"
        if self.lengths - {self.size}:
            return f"a {array} array of size {self.size} given rows of {sorted(self.lengths - {self.size})[0]} numbers"
        return ""


def pointer_error(array: str, size: int, gl_type: int, stride: int) -> tuple[str, str] | None:
    """The error glXPointer(size, type, stride) records (2.8), or None."""
    types, sizes = ARRAY_RULES[array]
    if gl_type not in types:
        return "GL_INVALID_ENUM", f"{TYPE_NAMES.get(gl_type, hex(gl_type))} is not a {array} array type (2.8)"
    if size not in sizes:
        return "GL_INVALID_VALUE", f"size {size} is not one of {sizes} for the {array} array (2.8)"
    if stride < 0:
        return "GL_INVALID_VALUE", "negative stride (2.8)"
    return None


@dataclass(frozen=True)
class ClientArrays:
    """The client array state a draw reads: which arrays are enabled and their pointers (a display list
    compiles a copy: 5.4 dereferences arrays at compile time)."""

    enabled: frozenset[str] = frozenset()
    pointers: Mapping[str, Pointer] = field(default_factory=dict)


@dataclass
class Fetched:
    """The vertices a draw's elements give: (N, 4) positions, (N, 3) normals, (N, 4) colours, and why some
    cannot be judged (each reason once)."""

    positions: np.ndarray
    normals: np.ndarray
    colors: np.ndarray
    problems: list[str]
    colour_from_array: bool
    normal_from_array: bool


def _column(pointer: Pointer | None, elements: Sequence[int], width: int, fill: Sequence[float],
            problems: list[str], array: str) -> np.ndarray:
    """The elements of one array as (N, width) float64, padded with ``fill`` (z = 0, w = 1, alpha = 1)."""
    out = np.tile(np.asarray(fill, dtype=np.float64), (len(elements), 1))
    if pointer is None:
        problems.append(f"the {array} array is enabled but was never given a pointer")
        return out
    problem = pointer.problem(array)
    if problem:
        problems.append(problem)
    n_rows = len(pointer.rows)
    size = min(pointer.size, width)
    index = np.asarray(elements, dtype=np.int64).reshape(-1)
    inside = (index >= 0) & (index < n_rows)
    if not inside.all():
        problems.append(f"element {int(index[~inside][0])} read outside the {n_rows} rows of the {array} array")
    table = pointer.table
    if table is not None:
        out[inside, :size] = table[index[inside], :size]
    else:
        for i in np.flatnonzero(inside):
            row = pointer.rows[index[i]][:size]
            out[i, : len(row)] = row
    if pointer.type == GL_FLOAT:
        with np.errstate(over="ignore"):
            out = out.astype(np.float32).astype(np.float64)
    return out


def fetch(arrays: ClientArrays, elements: Sequence[int], normal: Sequence[float], color: Sequence[float]) -> Fetched:
    """The vertices of ``elements`` (2.8: each element as by ArrayElement), with the current normal and
    colour for a disabled normal or colour array. Without the vertex array no vertex is specified."""
    problems: list[str] = []
    if "vertex" not in arrays.enabled:
        elements = ()
    n = len(elements)
    positions = _column(arrays.pointers.get("vertex"), elements, 4, (0.0, 0.0, 0.0, 1.0), problems, "vertex") \
        if n else np.zeros((0, 4))
    use_normal = "normal" in arrays.enabled and n > 0
    use_color = "color" in arrays.enabled and n > 0
    normals = _column(arrays.pointers.get("normal"), elements, 3, (0.0, 0.0, 1.0), problems, "normal") \
        if use_normal else np.tile(np.asarray(normal, dtype=np.float64), (n, 1))
    colors = _column(arrays.pointers.get("color"), elements, 4, (0.0, 0.0, 0.0, 1.0), problems, "color") \
        if use_color else np.tile(np.asarray(color, dtype=np.float64), (n, 1))
    return Fetched(positions, normals, colors, list(dict.fromkeys(problems)), use_color, use_normal)
