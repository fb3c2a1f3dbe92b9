"""Exact numbers for a trace's calls: ``apitrace pickle``.

``apitrace dump`` writes a float with 7 significant digits (a double with 16): a program's literal with at most
6 comes back as the float GL got, but a computed value (a sphere's sines) only to within about 5 ulp of
float32; on movelight 42% of the float arguments come back exact. ``apitrace pickle --symbolic`` writes the
same calls as Python pickle records holding the numbers exactly. They are read with an unpickler that builds
nothing but apitrace's pointer records (any other class is refused, so reading runs no code), and each number
replaces the dump's text only after checking that it prints as that text."""

from __future__ import annotations

import io
import math
import pickle
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from oracle.calls import SIGNATURES

from .dump_lines import DumpFormatError, DumpLine, Pointer, Value
from .programs import TIMEOUT_S, TOOL_MEMORY, TraceToolError, require, run_tool, unreadable

PICKLE = ("apitrace", "pickle", "--symbolic")


class _Unpickler(pickle.Unpickler):
    """apitrace pickle's records are tuples, lists, numbers, strings and bytes, and its pointers
    ``unpickle.Pointer(address)``: that one class is made a Pointer, any other refused (so no code runs)."""

    def find_class(self, module: str, name: str) -> Any:
        if (module, name) == ("unpickle", "Pointer"):
            return Pointer
        raise DumpFormatError(f"apitrace pickle: a {module}.{name} object, which litmus does not read")


def _float_slots(name: str) -> tuple[int, ...]:
    kinds = SIGNATURES.get(name, ())
    return tuple(j for j, kind in enumerate(kinds) if kind == "float" or kind.startswith("floats"))


def parse_pickle(data: bytes) -> dict[int, tuple[Any, ...]]:
    """``apitrace pickle --symbolic`` output -> call number -> arguments, for the modelled calls that take
    float arguments (records: number, name, [(argument name, value)], return value, flags)."""
    out: dict[int, tuple[Any, ...]] = {}
    stream = io.BytesIO(data)
    while stream.tell() < len(data):
        try:
            record = _Unpickler(stream).load()
        except DumpFormatError:
            raise
        except Exception as exc:  # a corrupted trace's output may break the reader anywhere: say so, never raise it
            raise DumpFormatError(f"apitrace pickle: unreadable output at byte {stream.tell()} "
                                  f"({type(exc).__name__}: {str(exc)[:120]})") from None
        try:
            number, name, args, _ret, _flags = record
            if _float_slots(name):
                out[int(number)] = tuple(value for _, value in args)
        except (TypeError, ValueError) as exc:
            raise DumpFormatError(f"apitrace pickle: not a call record: {record!r:.200}") from exc
    return out


def exact_arguments(path: Path) -> dict[int, tuple[Any, ...]]:
    """The exact arguments of a trace's modelled calls with float arguments, by apitrace's call number."""
    require("apitrace")
    try:
        data = run_tool([*PICKLE, str(Path(path).resolve())], f"pickling {Path(path).name}", timeout=TIMEOUT_S,
                        text=False, memory=TOOL_MEMORY).stdout
    except TraceToolError as exc:
        raise unreadable(exc, "apitrace pickle") from None
    return parse_pickle(data)


def _prints_as(exact: Any, text: Value) -> bool:
    """Whether an exact number is what the dump's text says (7 significant digits for a float, 16 a double)."""
    if isinstance(exact, bool) or not isinstance(exact, int | float) or isinstance(text, bool) or \
            not isinstance(text, int | float):
        return False
    if math.isnan(exact) or math.isnan(text):
        return math.isnan(exact) and math.isnan(text)
    return text in (float(format(exact, ".7g")), float(format(exact, ".16g")))


def with_exact(line: DumpLine, exact: Sequence[Any]) -> tuple[Value, ...]:
    """The line's arguments with each float argument of a modelled call as the pickle's exact number."""
    args = list(line.args)
    for j in _float_slots(line.name):
        if j >= len(args) or j >= len(exact):
            continue
        text, value = args[j], exact[j]
        pairs = list(zip(text, value, strict=False)) if isinstance(text, tuple) and isinstance(value, list) and \
            len(text) == len(value) else [(text, value)]
        if not all(_prints_as(e, s) for s, e in pairs):
            raise DumpFormatError(f"call {line.number} {line.name}: argument {j + 1} is {value!r} in apitrace "
                                  f"pickle but {text!r} in apitrace dump")
        args[j] = tuple(e for _, e in pairs) if isinstance(text, tuple) else value
    return tuple(args)
