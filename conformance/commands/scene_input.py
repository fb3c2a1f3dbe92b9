"""Reading a scene or call-stream file given on the command line: every problem an InputError (exit 2).

Whatever the file holds (bytes that are not UTF-8, JSON nested 100,000 deep, a 100 MB string under an unknown
key, a number beyond float32), the user gets short lines naming the file and each problem, never a traceback:
values are quoted to at most QUOTE_CHARS characters.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

from oracle.calls import CallStream, StreamFormatError, is_stream_json, stream_from_json
from oracle.scene import Problem, Scene, SceneError
from oracle.scene_json import quote, scene_from_json

QUOTE_CHARS = 60
"""The most of a value, a key or a message that an error line quotes."""
MAX_PROBLEMS_SHOWN = 20


class InputError(Exception):
    """A scene or call-stream file that cannot be used: the file, what it is not, and each problem.

    One problem is one line (``FILE: invalid scene: path = value: allowed``); several are a headline and then one
    indented line each (at most MAX_PROBLEMS_SHOWN).
    """

    def __init__(self, path: str, what: str, problems: list[str] | tuple[str, ...] = ()):
        self.path = path
        self.what = what
        self.problems = list(problems)
        super().__init__("\n".join(self.lines()))

    def lines(self) -> list[str]:
        where = _short(self.path, 8 * QUOTE_CHARS)
        if len(self.problems) <= 1:
            return [": ".join([where, self.what, *self.problems])]
        shown = [f"  {p}" for p in self.problems[:MAX_PROBLEMS_SHOWN]]
        if len(self.problems) > MAX_PROBLEMS_SHOWN:
            shown.append(f"  ... and {len(self.problems) - MAX_PROBLEMS_SHOWN} more")
        return [f"{where}: {self.what} ({len(self.problems)} problems):", *shown]


def _short(text: str, limit: int = QUOTE_CHARS) -> str:
    return text if len(text) <= limit else f"{text[:limit]}... ({len(text)} characters)"


def problem_line(p: Problem) -> str:
    """One problem as ``path = value: allowed``, each part cut to a few dozen characters."""
    return f"{_short(str(p.path))} = {quote(p.value, QUOTE_CHARS)}: {_short(str(p.allowed), 4 * QUOTE_CHARS)}"


class Written(float):
    """A number too large for a float64, kept with the text the file gave it: its value is an infinity (which the
    format refuses), its repr what the user wrote, so the message quotes that and not ``inf``."""

    text: str

    def __new__(cls, text: str) -> Written:
        number = super().__new__(cls, float(text))
        number.text = text
        return number

    def __repr__(self) -> str:
        return _short(self.text, QUOTE_CHARS // 2)


def _parse_float(text: str) -> float:
    value = float(text)
    return value if value - value == 0.0 else Written(text)  # finite, or kept as written


def _parse_int(text: str) -> int | float:
    if len(text.lstrip("-")) > 300:  # beyond float64 for certain (and past Python's 4300-digit limit, maybe)
        return Written(text)
    value = int(text)
    return value if abs(value) <= _FLOAT64_MAX else Written(text)


def _no_constant(text: str) -> Any:
    raise ValueError(f"{text} is not a JSON number (JSON has no NaN or Infinity)")


_FLOAT64_MAX = 1.7976931348623157e308


def _read_json(path: str) -> Any:
    try:
        if path == "-":  # standard input's bytes (a replaced sys.stdin may have text only)
            stdin = getattr(sys.stdin, "buffer", None)
            data = stdin.read() if stdin is not None else sys.stdin.read().encode("utf-8", "surrogateescape")
        else:
            data = Path(path).read_bytes()
    except OSError as exc:
        raise InputError(path, f"cannot be read: {exc.strerror or exc}") from None
    except MemoryError:
        raise InputError(path, "is too large to read into memory") from None
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise InputError(path, f"is not UTF-8 text (byte 0x{data[exc.start]:02x} at offset {exc.start}): a JSON "
                         "scene or call stream was expected") from None
    del data
    try:
        return json.loads(text, parse_float=_parse_float, parse_int=_parse_int, parse_constant=_no_constant)
    except json.JSONDecodeError as exc:
        raise InputError(path, f"is not valid JSON: {exc.msg} at line {exc.lineno} column {exc.colno}") from None
    except ValueError as exc:  # a NaN or Infinity token
        raise InputError(path, f"is not valid JSON: {_short(str(exc), 2 * QUOTE_CHARS)}") from None
    except RecursionError:
        raise InputError(path, "is not a scene: its JSON nests lists or objects too deeply "
                         f"(more than {sys.getrecursionlimit()} levels)") from None


def _scene(path: str, data: Any, gl_ranges: bool) -> Scene:
    try:
        return scene_from_json(data, gl_ranges=gl_ranges)
    except SceneError as exc:
        raise InputError(path, "invalid scene", [problem_line(p) for p in exc.problems]) from None
    except RecursionError:
        raise InputError(path, "invalid scene", ["a value nests lists or objects too deeply"]) from None


def load_scene_file(path: str, *, gl_ranges: bool = True) -> Scene:
    """The scene in ``path`` ('-' for standard input); unreadable files and bad JSON are InputErrors too."""
    return _scene(path, _read_json(path), gl_ranges)


def load_input_file(path: str, *, gl_ranges: bool = True) -> Scene | CallStream:
    """A scene, or a call stream (JSON with ``"format": "litmus-calls"``, docs/call-streams.md).

    ``gl_ranges=False`` accepts scenes with values GL rejects (a cutoff of 95): ``litmus probe`` replays them,
    since the suite's gl_errors feature makes them on purpose.
    """
    data = _read_json(path)
    if not is_stream_json(data):
        return _scene(path, data, gl_ranges)
    if "meta" in data and not isinstance(data["meta"], dict):  # oracle/calls.py would fail on dict() of it
        raise InputError(path, "invalid call stream", [f"meta = {quote(data['meta'], QUOTE_CHARS)}: must be a JSON "
                                                       "object (free-form, kept)"])
    from oracle.glstate import (  # streams only: scenes need none
        MAX_STREAM_CALLS,
        StreamLimitError,
        check_limits,
    )

    calls = data.get("calls")
    if isinstance(calls, list) and len(calls) > MAX_STREAM_CALLS:  # before a Call is made of any of them
        raise InputError(path, "call stream too large", [f"{len(calls):,} calls: litmus runs at most "
                                                         f"{MAX_STREAM_CALLS:,} (oracle.glstate.MAX_STREAM_CALLS)"])
    try:
        stream = stream_from_json(data)
        del data
        check_limits(stream)  # display lists that would expand past what the machine runs
        return stream
    except StreamLimitError as exc:
        raise InputError(path, "call stream too large", [str(exc)]) from None
    except StreamFormatError as exc:
        raise InputError(path, "invalid call stream", [_short(str(exc), 4 * QUOTE_CHARS)]) from None
    except RecursionError:
        raise InputError(path, "invalid call stream", ["a value nests lists or objects too deeply"]) from None
    except (TypeError, ValueError, AttributeError) as exc:  # oracle/calls.py assumes some shapes it does not check
        raise InputError(path, "invalid call stream",
                         [_short(f"{type(exc).__name__}: {exc}", 4 * QUOTE_CHARS)]) from None
