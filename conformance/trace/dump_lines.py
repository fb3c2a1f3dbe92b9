"""The lines of ``apitrace dump --color=never --arg-names=no --multiline=no --blobs`` as data (DumpLine).

One call a line::

    39 glLightfv(GL_LIGHT0, GL_POSITION, {0, 0, 0, 1})
    41 glMaterialfv(GL_FRONT, GL_SHININESS, &100)
    30 glVertexPointer(3, GL_FLOAT, 0, blob("blob_call30.bin")) // fake
    23 glGenLists(1) = 1

apitrace's own call number first, then the call; arrays are ``{a, b}`` (one element: ``&a``), structures
``{name = value, ...}``, enums by apitrace's name (a value it has no name for as a decimal number), bit masks
``A | B``, pointers ``0x55d2...`` (``NULL``), client memory ``blob(N)`` (with ``--blobs``: the file it was written
to), a return value after ``=``, and ``// fake`` on calls apitrace made up to record state (the viewport GLX
sets when a context is first made current, a client array's contents at the draw that reads it). Numbers are
C++'s ostream text: 7 significant digits for a float, 16 for a double (``exact`` has the exact ones)."""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any


class DumpFormatError(ValueError):
    """A dump line (or apitrace pickle record) litmus does not read, or the two disagreeing: what, and where."""


@dataclass(frozen=True)
class Symbol:
    """An enum (or X's True/False) by the name apitrace prints."""

    name: str


@dataclass(frozen=True)
class Bitmask:
    """``A | B | 0x10``: flag names, and the bits apitrace has no name for as a number."""

    parts: tuple[str | int, ...]


@dataclass(frozen=True)
class Pointer:
    """An address (0 for NULL): what it points at is not in the dump."""

    address: int


@dataclass(frozen=True)
class Blob:
    """Client memory the tracer copied: its size (``blob(108)``) or, dumped with --blobs, its file."""

    size: int | None = None
    file: str | None = None


@dataclass(frozen=True)
class Struct:
    """``{name = value, ...}``."""

    members: tuple[tuple[str, Any], ...]


@dataclass(frozen=True)
class Missing:
    """``?``: an argument the trace holds no value for."""


MISSING = Missing()

Value = None | bool | int | float | str | Symbol | Bitmask | Pointer | Blob | Struct | Missing | tuple[Any, ...]


@dataclass(frozen=True)
class DumpLine:
    """One call as the dump writes it: apitrace's call number, the function, its arguments, its return value
    (None when it returns nothing), and whether apitrace made the call up (``// fake``)."""

    number: int
    name: str
    args: tuple[Value, ...]
    ret: Value = None
    fake: bool = False


_CALL = re.compile(r"(\d+) (?:@[0-9a-fA-F]+ )?([A-Za-z_][A-Za-z0-9_:]*)\(")
_NUMBER = re.compile(r"-?(?:inf|nan|\d+\.?\d*(?:[eE][+-]?\d+)?|\.\d+(?:[eE][+-]?\d+)?)(?![A-Za-z0-9_])")
_HEX = re.compile(r"0x[0-9a-fA-F]+")
_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_NAMED = re.compile(r"([A-Za-z_][A-Za-z0-9_]*) = ")
_SIZE = re.compile(r"\d+")
_OCTAL = re.compile(r"[0-7]{1,3}")
_ESCAPES = {'"': '"', "\\": "\\", "n": "\n", "t": "\t", "r": "\r"}


class _Reader:
    """A recursive-descent reader of one line's values."""

    def __init__(self, text: str, pos: int) -> None:
        self.text, self.pos = text, pos

    def fail(self, what: str) -> DumpFormatError:
        shown = self.text if len(self.text) <= 200 else f"{self.text[:200]}... ({len(self.text)} characters)"
        return DumpFormatError(f"{what} at column {self.pos + 1}: {shown!r}")

    def take(self, s: str) -> bool:
        if self.text.startswith(s, self.pos):
            self.pos += len(s)
            return True
        return False

    def expect(self, s: str) -> None:
        if not self.take(s):
            raise self.fail(f"expected {s!r}")

    def match(self, pattern: re.Pattern[str]) -> str | None:
        m = pattern.match(self.text, self.pos)
        if m is None:
            return None
        self.pos = m.end()
        return m.group()

    def named(self) -> str | None:
        """``name = `` before a value (argument names, structure members), consumed; else None."""
        m = _NAMED.match(self.text, self.pos)
        if m is None:
            return None
        self.pos = m.end()
        return m.group(1)

    def values(self, close: str) -> list[tuple[str | None, Value]]:
        out: list[tuple[str | None, Value]] = []
        if self.take(close):
            return out
        while True:
            name = self.named()
            out.append((name, self.value()))
            if self.take(close):
                return out
            self.expect(", ")

    def value(self) -> Value:
        if self.take("{"):
            items = self.values("}")
            if items and all(name is not None for name, _ in items):
                return Struct(tuple((str(name), v) for name, v in items))
            return tuple(v for _, v in items)
        if self.take("&"):
            return (self.value(),)
        if self.take('L"') or self.take('"'):
            return self.string()
        if self.take("?"):
            return MISSING
        hex_text = self.match(_HEX)
        if hex_text is not None:
            return self.bitmask(int(hex_text, 16)) if self.text.startswith(" | ", self.pos) else Pointer(
                int(hex_text, 16))
        number = self.match(_NUMBER)
        if number is not None:
            return float(number) if any(c in number for c in ".eEin") else int(number)
        ident = self.match(_IDENT)
        if ident is None:
            raise self.fail("expected a value")
        if ident == "blob" and self.take("("):
            if self.take('"'):
                blob = Blob(file=self.string())
            else:
                size = self.match(_SIZE)
                if size is None:
                    raise self.fail("expected a blob's size")
                blob = Blob(size=int(size))
            self.expect(")")
            return blob
        if ident in ("true", "false"):
            return ident == "true"
        if ident == "NULL":
            return Pointer(0)
        if self.text.startswith(" | ", self.pos):
            return self.bitmask(ident)
        return Symbol(ident)

    def bitmask(self, first: str | int) -> Bitmask:
        parts = [first]
        while self.take(" | "):
            hex_text = self.match(_HEX)
            ident = None if hex_text else self.match(_IDENT)
            if hex_text is None and ident is None:
                raise self.fail("expected a flag")
            parts.append(int(hex_text, 16) if hex_text else str(ident))
        return Bitmask(tuple(parts))

    def string(self) -> str:
        out = []
        while True:
            if self.pos >= len(self.text):
                raise self.fail("unterminated string")
            c = self.text[self.pos]
            self.pos += 1
            if c == '"':
                return "".join(out)
            if c != "\\":
                out.append(c)
                continue
            octal = self.match(_OCTAL)
            if octal is not None:
                out.append(chr(int(octal, 8)))
            elif self.pos < len(self.text) and self.text[self.pos] in _ESCAPES:
                out.append(_ESCAPES[self.text[self.pos]])
                self.pos += 1
            else:
                raise self.fail("unknown escape")


def parse_line(line: str) -> DumpLine | None:
    """One line of the dump: a DumpLine, or None for what is not a call (``// process.name = ...``, blank)."""
    line = line.rstrip("\n")
    m = _CALL.match(line)
    if m is None:
        if not line.strip() or line.lstrip().startswith("//"):
            return None
        more = f"... ({len(line)} characters)" if len(line) > 200 else ""
        raise DumpFormatError(f"not a call: {line[:200]!r}{more}")
    reader = _Reader(line, m.end())
    try:
        args = tuple(v for _, v in reader.values(")"))
        ret = reader.value() if reader.take(" = ") else None
    except RecursionError:  # a corrupted trace's values nested thousands deep
        raise DumpFormatError(f"call {m.group(1)} {m.group(2)}: its arguments nest too deeply to read") from None
    fake = False
    if reader.take(" //"):
        flags = line[reader.pos:].split()
        fake = "fake" in flags
        reader.pos = len(line)
    if reader.pos != len(line):
        raise reader.fail("unexpected text after the call")
    return DumpLine(int(m.group(1)), m.group(2), args, ret, fake)


def parse_dump(text: str) -> list[DumpLine]:
    """Every call line of a dump, in order."""
    out = []
    for line in text.splitlines():
        parsed = parse_line(line)
        if parsed is not None:
            out.append(parsed)
    return out
