"""A dump line (DumpLine) -> the oracle.calls.Call it stands for.

Modelled calls (oracle.calls.SIGNATURES) get the argument forms the signature asks for: enums as litmus's
names, or hex where litmus has no name (apitrace's names are looked up in the GL headers); client arrays as
rows decoded from their blob with the call's own size, type and stride; glDrawElements' indices from theirs;
queries lose their output argument; the integer forms (glLightiv ...) keep integers, the float forms get
floats. Other calls keep what the text says: enums and strings as strings, numbers, arrays and structures
(their member values) as tuples, and ``"<pointer 0x...>"``, ``"<NULL>"``, ``"<blob ...>"``, ``"<?>"`` for what
has no value here. An argument of a modelled call that cannot take its form (a client array in a buffer
object, an enum no header names) keeps this plain form too, and oracle.calls.stream_problems reports it."""

from __future__ import annotations

import functools
import re
import struct
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from oracle.calls import ENUMS, QUERIES, SIGNATURES, Arg, Call, enum_arg

from .dump_lines import Bitmask, Blob, DumpLine, Missing, Pointer, Struct, Symbol, Value
from .exact import with_exact

GL_HEADERS = (Path("/usr/include/GL/gl.h"), Path("/usr/include/GL/glext.h"))


@functools.cache
def header_enums() -> dict[str, int]:
    """Every ``#define GL_...`` number in the GL headers present (gl.h, glext.h): apitrace's enum names to values."""
    out: dict[str, int] = {}
    pattern = re.compile(r"^#define\s+(GL_[A-Za-z0-9_]+)\s+(0x[0-9A-Fa-f]+|\d+)\s*$", re.MULTILINE)
    for header in GL_HEADERS:
        if header.is_file():
            for name, value in pattern.findall(header.read_text(errors="replace")):
                out.setdefault(name, int(value, 0))
    return out


def _symbol_value(name: str) -> int | None:
    return ENUMS[name] if name in ENUMS else header_enums().get(name)


def plain(value: Value) -> Arg:
    """What an argument of a call litmus does not model becomes: see the module docstring."""
    if isinstance(value, Symbol):
        return value.name
    if isinstance(value, Bitmask):
        return " | ".join(p if isinstance(p, str) else f"0x{p:x}" for p in value.parts)
    if isinstance(value, Pointer):
        return f"<pointer 0x{value.address:x}>" if value.address else "<NULL>"
    if isinstance(value, Blob):
        return f"<blob {value.size}>" if value.file is None else f"<blob {value.file}>"
    if isinstance(value, Struct):
        return tuple(plain(v) for _, v in value.members)
    if isinstance(value, Missing):
        return "<?>"
    if isinstance(value, tuple):
        return tuple(plain(v) for v in value)
    if value is None:
        return "<NULL>"
    return value


_TYPES = {"GL_FLOAT": "f", "GL_DOUBLE": "d", "GL_INT": "i", "GL_UNSIGNED_INT": "I", "GL_SHORT": "h",
          "GL_UNSIGNED_SHORT": "H", "GL_BYTE": "b", "GL_UNSIGNED_BYTE": "B"}


def _type_code(value: Value) -> str | None:
    if isinstance(value, Symbol):
        return _TYPES.get(value.name)
    if isinstance(value, int) and not isinstance(value, bool):
        return _TYPES.get(enum_arg(value))
    return None


def _blob_bytes(value: Value, blobs: Path | None) -> bytes | None:
    if isinstance(value, Blob) and value.file is not None and blobs is not None:
        path = blobs / value.file
        if path.is_file():
            return path.read_bytes()
    return None


def _rows(data: bytes, code: str, components: int, stride: int) -> tuple[tuple[int | float, ...], ...]:
    """A client array's elements: ``components`` values of type ``code`` every ``stride`` bytes (0: packed)."""
    element = struct.calcsize(f"<{components}{code}")
    step = stride or element
    count = (len(data) - element) // step + 1 if len(data) >= element else 0
    return tuple(struct.unpack_from(f"<{components}{code}", data, k * step) for k in range(count))


def _client_array(line: DumpLine, blobs: Path | None) -> Arg | None:
    """A gl*Pointer call's array, decoded from its blob with the call's own size, type and stride."""
    if line.name == "glNormalPointer":
        code, components, stride = _type_code(line.args[0]), 3, line.args[1]
    else:
        code, components, stride = _type_code(line.args[1]), line.args[0], line.args[2]
    data = _blob_bytes(line.args[-1], blobs)
    if data is None or code is None or not isinstance(components, int) or not isinstance(stride, int) or \
            not 1 <= components <= 4 or stride < 0:  # what GL itself rejects (a corrupted trace's numbers)
        return None
    return _rows(data, code, components, stride)


def _indices(line: DumpLine, blobs: Path | None) -> Arg | None:
    code, count, data = _type_code(line.args[2]), line.args[1], _blob_bytes(line.args[3], blobs)
    if data is None or code not in ("B", "H", "I") or not isinstance(count, int) or count < 0:
        return None
    return struct.unpack_from(f"<{count}{code}", data) if len(data) >= count * struct.calcsize(code) else None


def _number(value: Value, integer: bool) -> Arg:
    if isinstance(value, Symbol) and (v := _symbol_value(value.name)) is not None:
        value = v
    if isinstance(value, bool | int | float):
        if integer:
            return int(value) if isinstance(value, bool) or float(value).is_integer() else value
        return float(value)
    return plain(value)


def _argument(kind: str, value: Value, integer_vectors: bool) -> Arg:
    """One argument of a modelled call in the form its kind asks for (where the text allows it)."""
    if kind == "enum":
        if isinstance(value, Symbol):
            if value.name in ENUMS:
                return value.name
            known = header_enums().get(value.name)
            return value.name if known is None else enum_arg(known)
        if isinstance(value, int) and not isinstance(value, bool):
            return enum_arg(value)
        return plain(value)
    if kind == "intenum":
        if isinstance(value, Symbol) and value.name in ENUMS:
            return value.name
        return _number(value, integer=True)
    if kind in ("int", "float"):
        return _number(value, integer=kind == "int")
    if kind.startswith("floats") and isinstance(value, tuple):
        return tuple(_number(v, integer=integer_vectors) for v in value)
    return plain(value)


def to_call(line: DumpLine, blobs: Path | None = None, exact: Sequence[Any] | None = None) -> Call:
    """The Call a dump line stands for. ``blobs``: the folder ``apitrace dump --blobs`` wrote blobs to;
    ``exact``: the call's arguments from ``apitrace pickle`` (exact_arguments), whose numbers replace the
    text's in the float arguments of a modelled call."""
    kinds = SIGNATURES.get(line.name)
    args = line.args if exact is None else with_exact(line, exact)
    if kinds is not None and line.name in QUERIES and len(args) == len(kinds) + 1:
        args = args[:-1]  # the output the query wrote: litmus's queries take none
    if kinds is None or len(args) != len(kinds):
        return Call(line.name, tuple(plain(a) for a in args))
    integer_vectors = line.name.endswith(("iv", "i"))
    out: list[Arg] = []
    for kind, value in zip(kinds, args, strict=True):
        if kind == "array":
            out.append(_or_plain(_client_array(line, blobs), value))
        elif kind == "indices":
            out.append(_or_plain(_indices(line, blobs), value))
        else:
            out.append(_argument(kind, value, integer_vectors))
    return Call(line.name, tuple(out))


def _or_plain(decoded: Arg | None, value: Value) -> Arg:
    return plain(value) if decoded is None else decoded
