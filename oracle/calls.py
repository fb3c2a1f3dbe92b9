"""Call streams: GL calls as plain data, and their JSON form (docs/call-streams.md).

A ``Call`` is a GL function name and its arguments: enums as their spec names (``"GL_LIGHT0"``), or as
``"0x4008"`` where a value has no name litmus knows; numbers as numbers; the ``v`` forms' arrays and client
arrays as (nested) tuples of numbers. A ``CallStream`` is the ordered calls of one program or test, from a
freshly made context. Query calls (glGetLightfv, glGetMaterialfv, glGetFloatv, glGetError) take no output
pointer: what they return is what the stream is judged on.

Calls litmus does not model may appear (a trace holds glTexImage2D, glFogf, glutSwapBuffers' glXSwapBuffers
...): ``SIGNATURES`` lists the modelled ones, and ``stream_problems`` checks only those; the state machine
(oracle/glstate/machine.py) says which draws an unmodelled call leaves unjudged, and why.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from itertools import chain
from typing import Any

import numpy as np

from oracle.gl_spec import ENUM_NAMES, ENUMS

FORMAT = "litmus-calls"
VERSION = 1

# Argument kinds: enum, int, float, bool, floats (a fixed-size float vector: the v forms), array (client array
# data: rows of numbers), indices (a list of ints).
SIGNATURES: dict[str, tuple[str, ...]] = {
    # matrices
    "glMatrixMode": ("enum",), "glLoadIdentity": (), "glLoadMatrixf": ("floats16",), "glLoadMatrixd": ("floats16",),
    "glMultMatrixf": ("floats16",), "glMultMatrixd": ("floats16",),
    "glTranslatef": ("float", "float", "float"), "glTranslated": ("float", "float", "float"),
    "glRotatef": ("float", "float", "float", "float"), "glRotated": ("float", "float", "float", "float"),
    "glScalef": ("float", "float", "float"), "glScaled": ("float", "float", "float"),
    "glPushMatrix": (), "glPopMatrix": (),
    "glFrustum": ("float",) * 6, "glOrtho": ("float",) * 6,
    "glViewport": ("int", "int", "int", "int"),
    # lighting state
    "glLightf": ("enum", "enum", "float"), "glLighti": ("enum", "enum", "int"),
    "glLightfv": ("enum", "enum", "floats"), "glLightiv": ("enum", "enum", "floats"),
    "glLightModelf": ("enum", "float"), "glLightModeli": ("enum", "intenum"),
    "glLightModelfv": ("enum", "floats"), "glLightModeliv": ("enum", "floats"),
    "glMaterialf": ("enum", "enum", "float"), "glMateriali": ("enum", "enum", "int"),
    "glMaterialfv": ("enum", "enum", "floats"), "glMaterialiv": ("enum", "enum", "floats"),
    "glColorMaterial": ("enum", "enum"),
    "glColor3f": ("float",) * 3, "glColor4f": ("float",) * 4, "glColor3fv": ("floats3",), "glColor4fv": ("floats4",),
    "glColor3ub": ("int",) * 3, "glColor4ub": ("int",) * 4,
    "glNormal3f": ("float",) * 3, "glNormal3fv": ("floats3",),
    # drawing
    "glBegin": ("enum",), "glEnd": (),
    "glVertex2f": ("float",) * 2, "glVertex3f": ("float",) * 3, "glVertex4f": ("float",) * 4,
    "glVertex2fv": ("floats2",), "glVertex3fv": ("floats3",), "glVertex4fv": ("floats4",),
    "glEnableClientState": ("enum",), "glDisableClientState": ("enum",),
    "glVertexPointer": ("int", "enum", "int", "array"), "glNormalPointer": ("enum", "int", "array"),
    "glColorPointer": ("int", "enum", "int", "array"),
    "glDrawArrays": ("enum", "int", "int"), "glDrawElements": ("enum", "int", "enum", "indices"),
    # enables and modes
    "glEnable": ("enum",), "glDisable": ("enum",), "glShadeModel": ("enum",), "glFrontFace": ("enum",),
    "glCullFace": ("enum",),
    # the depth buffer (4.1.6, 4.2.2, 4.2.3) and the depth range (2.11.1); glClear's mask is a number or
    # "GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT"
    "glDepthFunc": ("enum",), "glDepthMask": ("intenum",), "glDepthRange": ("float", "float"),
    "glClearDepth": ("float",), "glClear": ("intenum",),
    # display lists
    "glNewList": ("int", "enum"), "glEndList": (), "glCallList": ("int",),
    # queries: no output pointer; the value is what the stream is judged on
    "glGetLightfv": ("enum", "enum"), "glGetMaterialfv": ("enum", "enum"), "glGetFloatv": ("enum",),
    "glGetError": (),
}
"""Every call the state machine models, with the kinds of its arguments."""

QUERIES = ("glGetLightfv", "glGetMaterialfv", "glGetFloatv", "glGetError")

Arg = str | int | float | bool | tuple[Any, ...]


@dataclass(frozen=True)
class Call:
    """One GL call: the function name and its arguments (see the module docstring for their forms)."""

    name: str
    args: tuple[Arg, ...] = ()

    def c(self) -> str:
        """The call as C (arrays and indices as compound literals)."""
        kinds = SIGNATURES.get(self.name, ())
        text = (_c_arg(a, kinds[j] if j < len(kinds) else "") for j, a in enumerate(self.args))
        return f"{self.name}({', '.join(text)});"

    def __str__(self) -> str:
        return self.c()[:-1]


@dataclass(frozen=True)
class CallStream:
    """The ordered calls of one program or test, from a freshly made context (GL's initial state)."""

    calls: tuple[Call, ...]
    name: str = ""
    comment: str = ""
    meta: dict[str, Any] = field(default_factory=dict, compare=False)

    def __len__(self) -> int:
        return len(self.calls)


def enum_value(arg: Arg) -> int | None:
    """The value of an enum argument ("GL_LIGHT0", "0x4008" or "GL_LIGHT0 + 8"), or of a bitmask of them as C
    and apitrace write it ("GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT | 0x8": the parts or'ed), or None if it
    is neither."""
    if isinstance(arg, str):
        if arg in ENUMS:
            return ENUMS[arg]
        if re.fullmatch(r"0x[0-9a-fA-F]+", arg):
            return int(arg, 16)
        offset = re.fullmatch(r"(GL_[A-Z0-9_]+) \+ (-?[0-9]+)", arg)
        if offset and offset.group(1) in ENUMS:  # "GL_LIGHT0 + 8": a C expression, for values with no name
            return ENUMS[offset.group(1)] + int(offset.group(2))
        if "|" in arg:
            parts = [enum_value(p.strip()) for p in arg.split("|")]
            if all(p is not None for p in parts):
                value = 0
                for p in parts:
                    value |= p  # type: ignore[operator]
                return value
    return None


def enum_arg(value: int) -> str:
    """The argument form of an enum value: its name where litmus knows one, else hex."""
    return ENUM_NAMES.get(int(value), f"0x{int(value):04X}")


def _plain(a: Any) -> Arg:
    if isinstance(a, list | tuple):
        return tuple(_plain(x) for x in a)
    if isinstance(a, bool):
        return a
    if isinstance(a, int):
        return a
    if isinstance(a, float):
        return a
    if hasattr(a, "tolist"):  # numpy scalars and arrays
        return _plain(a.tolist())
    return a


def call(name: str, *args: Any) -> Call:
    """A Call with its arguments made plain (lists and numpy arrays become tuples, numpy scalars numbers)."""
    return Call(name, tuple(_plain(a) for a in args))


def _c_number(x: Any) -> str:
    if isinstance(x, bool):
        return "GL_TRUE" if x else "GL_FALSE"
    if isinstance(x, int):
        return str(x)
    return repr(float(x)) + "f" if math.isfinite(float(x)) else ("INFINITY" if x > 0 else "-INFINITY" if x < 0
                                                                  else "NAN")


def _c_arg(a: Arg, kind: str = "") -> str:
    if isinstance(a, str):
        return a
    if isinstance(a, tuple):
        flat = list(_flatten(a))
        if kind == "indices":
            return f"(const GLuint[]){{{', '.join(str(int(x)) for x in flat)}}}"
        return f"(const GLfloat[]){{{', '.join(_c_number(float(x)) for x in flat)}}}"
    if kind == "float":
        return _c_number(float(a))
    return _c_number(a)


def _flatten(a: Any) -> Iterable[Any]:
    if isinstance(a, tuple | list):
        for x in a:
            yield from _flatten(x)
    else:
        yield a


C_ARRAY_TYPES = {"GL_BYTE": "GLbyte", "GL_UNSIGNED_BYTE": "GLubyte", "GL_SHORT": "GLshort",
                 "GL_UNSIGNED_SHORT": "GLushort", "GL_INT": "GLint", "GL_UNSIGNED_INT": "GLuint", "GL_FLOAT": "GLfloat",
                 "GL_DOUBLE": "GLdouble"}
"""A client array's C element type, by its gl*Pointer type argument."""
_ARRAY_NAMES = {"glVertexPointer": "vertices", "glNormalPointer": "normals", "glColorPointer": "colors"}


def _c_float32(x: float) -> str:
    """The shortest text that reads back as the same float32 (what GL receives), with C's f suffix."""
    f = np.float32(x)
    if not np.isfinite(f):
        return "INFINITY" if f > 0 else "-INFINITY" if f < 0 else "NAN"
    s = str(f)
    return (s if any(ch in s for ch in ".en") else s + ".0") + "f"


def _c_element(x: Any, c_type: str) -> str:
    return _c_float32(x) if c_type == "GLfloat" else (repr(float(x)) if c_type == "GLdouble" else str(int(x)))


def _c_static(name: str, c_type: str, rows: Sequence[Sequence[Any]]) -> str:
    width = max((len(r) for r in rows), default=1)
    body = ",\n    ".join("{" + ", ".join(_c_element(x, c_type) for x in r) + "}" for r in rows)
    return f"static const {c_type} {name}[{max(len(rows), 1)}][{width}] = {{\n    {body}\n}};"


def point_loop_at(calls: Sequence[Call], k: int) -> int:
    """How many (glLoadMatrixf/x, glDrawArrays(GL_POINTS, i, 1)) pairs, i counting up by one, start at call k:
    the point probe's per-vertex draw (conformance/backends/probes.py). 0 where none does."""
    pairs = 0
    while k + 2 * pairs + 1 < len(calls):
        load, draw = calls[k + 2 * pairs], calls[k + 2 * pairs + 1]
        first = calls[k + 1].args[1] if pairs else None
        if load.name not in ("glLoadMatrixf", "glLoadMatrixx") or draw.name != "glDrawArrays" or \
                len(draw.args) != 3 or draw.args[0] != "GL_POINTS" or draw.args[2] != 1 or \
                not isinstance(draw.args[1], int) or (pairs and draw.args[1] != first + pairs) or \
                load.name != calls[k].name:
            break
        pairs += 1
    return pairs


def to_c(stream: CallStream, name: str = "litmus_calls") -> str:
    """The stream as a C function that makes its calls, in order, on the current context.

    Client arrays become static arrays before the function; the point probe's per-vertex loop (two or more
    ``point_loop_at`` pairs) a C loop over a static array of its matrices. Queries become reads into a
    scratch variable, glGetError a call whose result is dropped. Each call's comment is its index.
    """
    statics: list[str] = []
    used: set[str] = set()

    def static(base: str, c_type: str, rows: Sequence[Sequence[Any]]) -> str:
        label, n = base, 2
        while label in used:
            label, n = f"{base}_{n}", n + 1
        used.add(label)
        statics.append(_c_static(label, c_type, rows))
        return label

    body: list[str] = []
    calls = stream.calls
    k = 0
    while k < len(calls):
        c = calls[k]
        pairs = point_loop_at(calls, k) if c.name in ("glLoadMatrixf", "glLoadMatrixx") else 0
        if pairs >= 2:
            c_type = "GLfloat" if c.name == "glLoadMatrixf" else "GLfixed"
            label = static("probe_matrices", c_type, [calls[k + 2 * j].args[0] for j in range(pairs)])
            first = int(calls[k + 1].args[1])
            body += [f"    for (int i = 0; i < {pairs}; ++i) {{  /* {k} to {k + 2 * pairs - 1} */",
                     f"        {c.name}({label}[i]);", f"        glDrawArrays(GL_POINTS, {first} + i, 1);"
                     if first else "        glDrawArrays(GL_POINTS, i, 1);", "    }"]
            k += 2 * pairs
            continue
        if c.name in ("glGetLightfv", "glGetMaterialfv", "glGetFloatv"):
            text = f"{c.name}({', '.join(_c_arg(a, 'enum') for a in c.args)}, got);"
        elif c.name == "glGetError":
            text = "(void)glGetError();"
        elif c.name in _ARRAY_NAMES and c.args and isinstance(c.args[-1], tuple) and \
                all(isinstance(r, tuple) for r in c.args[-1]):
            type_arg = c.args[-3] if len(c.args) >= 3 else "GL_FLOAT"
            c_type = C_ARRAY_TYPES.get(type_arg if isinstance(type_arg, str) else "", "GLfloat")
            label = static(_ARRAY_NAMES[c.name], c_type, c.args[-1])
            head = ", ".join(_c_arg(a) for a in c.args[:-1])
            text = f"{c.name}({head}, {label});"
        else:
            text = c.c()
        body.append(f"    {text}  /* {k} */")
        k += 1
    lines = ["#include <GL/gl.h>", ""]
    if stream.comment:
        lines += ["/* " + stream.comment.replace("*/", "* /") + " */"]
    lines += statics + ([""] if statics else [])
    lines += [f"void {name}(void)", "{", "    GLfloat got[16];", "    (void)got;", *body, "}", ""]
    return "\n".join(lines)


# ----------------------------------------------------------------------------------------------------------
# JSON


class StreamFormatError(ValueError):
    """A call stream that does not parse: the field path and what is wrong, one line."""


def stream_to_json(stream: CallStream) -> dict[str, Any]:
    out: dict[str, Any] = {"format": FORMAT, "version": VERSION}
    if stream.name:
        out["name"] = stream.name
    if stream.comment:
        out["comment"] = stream.comment
    if stream.meta:
        out["meta"] = stream.meta
    out["calls"] = [[c.name, *(_json_arg(a) for a in c.args)] for c in stream.calls]
    return out


def _json_arg(a: Arg) -> Any:
    if isinstance(a, tuple):
        return [_json_arg(x) for x in a]
    if isinstance(a, float) and not math.isfinite(a):
        return "inf" if a > 0 else "-inf" if a < 0 else "nan"
    return a


def _from_json_arg(a: Any) -> Arg:
    if isinstance(a, list):
        return tuple(_from_json_arg(x) for x in a)
    if a in ("inf", "-inf", "nan"):
        return float(a)
    return a


def is_stream_json(data: Any) -> bool:
    return isinstance(data, dict) and data.get("format") == FORMAT


def stream_from_json(data: Any) -> CallStream:
    """Parse the JSON form; every problem is a StreamFormatError naming its field (``calls[3][1]``)."""
    if not isinstance(data, dict):
        raise StreamFormatError(f"call stream: a JSON object is needed, not {type(data).__name__}")
    if data.get("format") != FORMAT:
        raise StreamFormatError(f"format: {data.get('format')!r}: must be {FORMAT!r}")
    version = data.get("version")
    if version != VERSION:
        raise StreamFormatError(f"version: {version!r}: this litmus reads version {VERSION}")
    unknown = sorted(set(data) - {"format", "version", "name", "comment", "meta", "calls"})
    if unknown:
        raise StreamFormatError(f"{unknown[0]}: unknown field (allowed: format, version, name, comment, meta, calls)")
    raw = data.get("calls")
    if not isinstance(raw, list):
        raise StreamFormatError("calls: must be a list of [name, arg, ...] lists")
    calls = []
    for k, entry in enumerate(raw):
        if not isinstance(entry, list) or not entry or not isinstance(entry[0], str):
            raise StreamFormatError(f"calls[{k}]: must be a list [name, arg, ...] with the GL function's name first")
        calls.append(Call(entry[0], tuple(_from_json_arg(a) for a in entry[1:])))
    stream = CallStream(tuple(calls), name=str(data.get("name", "")), comment=str(data.get("comment", "")),
                        meta=dict(data.get("meta") or {}))
    problems = stream_problems(stream)
    if problems:
        raise StreamFormatError(problems[0])
    return stream


def read_stream(text: str) -> CallStream:
    return stream_from_json(json.loads(text))


def write_stream(stream: CallStream) -> str:
    return json.dumps(stream_to_json(stream), indent=None, separators=(",", ":")).replace('],["', '],\n["') + "\n"


_VECTOR_SIZES = {"floats2": 2, "floats3": 3, "floats4": 4, "floats16": 16}


def _is_number(x: Any) -> bool:
    return isinstance(x, int | float) and not isinstance(x, bool)


def _arg_problem(kind: str, a: Any) -> str | None:
    """What is wrong with one argument of a modelled call, or None. Values GL itself rejects are not
    problems: a stream may make erroneous calls on purpose, to judge GL's errors."""
    if kind == "enum":
        return None if enum_value(a) is not None else f"{a!r}: must be a GL enum name or 0x hex value"
    if kind == "intenum":
        return None if (_is_number(a) or isinstance(a, bool) or enum_value(a) is not None) else \
            f"{a!r}: must be a number or a GL enum"
    if kind == "int":
        return None if isinstance(a, int) and not isinstance(a, bool) else f"{a!r}: must be an integer"
    if kind == "float":
        return None if _is_number(a) else f"{a!r}: must be a number"
    if kind == "floats":
        ok = isinstance(a, tuple) and 1 <= len(a) <= 16 and all(_is_number(x) for x in a)
        return None if ok else f"{a!r}: must be a list of 1 to 16 numbers"
    if kind in _VECTOR_SIZES:
        n = _VECTOR_SIZES[kind]
        ok = isinstance(a, tuple) and len(a) == n and all(_is_number(x) for x in a)
        return None if ok else f"{a!r}: must be a list of {n} numbers"
    if kind == "array":
        ok = isinstance(a, tuple) and all(isinstance(r, tuple) for r in a) and (
            set(map(type, chain.from_iterable(a))) <= {float, int}  # the common case, a set of types at once
            or all(_is_number(x) for r in a for x in r))
        return None if ok else "must be a list of rows of numbers (the array's elements)"
    if kind == "indices":
        ok = isinstance(a, tuple) and all(isinstance(x, int) and not isinstance(x, bool) and x >= 0 for x in a)
        return None if ok else "must be a list of non-negative integers"
    raise AssertionError(kind)


def stream_problems(stream: CallStream) -> list[str]:
    """Structural problems of the modelled calls (arity and argument kinds), each naming its field."""
    out = []
    for k, c in enumerate(stream.calls):
        sig = SIGNATURES.get(c.name)
        if sig is None:
            if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", c.name):
                out.append(f"calls[{k}][0]: {c.name!r}: must be a GL function name")
            continue  # unmodelled: kept, and judged as 'not judged' where it matters
        if len(c.args) != len(sig):
            out.append(f"calls[{k}]: {c.name} takes {len(sig)} argument(s) ({', '.join(sig) or 'none'}), "
                       f"not {len(c.args)}")
            continue
        for j, (kind, a) in enumerate(zip(sig, c.args, strict=True)):
            problem = _arg_problem(kind, a)
            if problem:
                out.append(f"calls[{k}][{j + 1}]: {c.name}: {problem}")
    return out


def modelled(calls: Sequence[Call]) -> bool:
    return all(c.name in SIGNATURES for c in calls)
