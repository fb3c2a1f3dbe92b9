"""What ``litmus trace`` is given: apitrace traces, or C programs it builds and traces first (programs.py).

Every input is checked before anything runs, so that a missing file or one that is neither a trace nor a C
program is a usage error naming it (``TraceInputError``). A trace is recognised by its first bytes, since
``apitrace dump`` of any other file prints nothing and succeeds: apitrace writes snappy-framed traces
(``at``) and reads gzip ones too.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from .programs import TIMEOUT_S, build, trace

TRACE_MAGIC = (b"at", b"\x1f\x8b")  # snappy (what apitrace writes), gzip
PROGRAM_SUFFIXES = (".c",)


class TraceInputError(ValueError):
    """An input that cannot be checked: missing, or neither an apitrace trace nor a C program."""


@dataclass(frozen=True)
class TraceInput:
    """One input: its ``name`` in the report (unique in the run), the trace, and the program it was built from."""

    name: str
    trace: Path
    source: Path | None = None


def is_trace(path: Path) -> bool:
    """Whether a file starts as an apitrace trace does."""
    with Path(path).open("rb") as f:
        return f.read(2) in TRACE_MAGIC


def kind_of(path: Path) -> str:
    """"program" or "trace"; TraceInputError naming the file if it is neither (or missing, a directory,
    unreadable)."""
    path = Path(path)
    if path.is_dir():
        raise TraceInputError(f"{path}: is a directory: an apitrace trace or a C program (.c) was expected")
    if not path.is_file():
        raise TraceInputError(f"{path}: no such file")
    try:
        if path.suffix in PROGRAM_SUFFIXES:
            with path.open("rb"):
                return "program"
        if is_trace(path):
            return "trace"
    except OSError as exc:
        raise TraceInputError(f"{path}: cannot be read: {exc.strerror or exc}") from None
    raise TraceInputError(f"{path}: not an apitrace trace (no trace header) nor a C program (.c)")


def report_names(paths: Sequence[Path]) -> list[str]:
    """A name per input for its page: the file's stem with only [A-Za-z0-9_.-] kept, made unique by -2, -3..."""
    names: list[str] = []
    for path in paths:
        base = re.sub(r"[^A-Za-z0-9_.-]", "_", Path(path).stem) or "trace"
        name, k = base, 1
        while name in names:
            k += 1
            name = f"{base}-{k}"
        names.append(name)
    return names


def check_inputs(paths: Sequence[Path]) -> list[tuple[str, Path, str]]:
    """(name, path, kind) per input, every one checked first; TraceInputError for the first bad one."""
    kinds = [kind_of(Path(p)) for p in paths]
    return list(zip(report_names(paths), (Path(p) for p in paths), kinds, strict=True))


def prepare(name: str, path: Path, kind: str, build_dir: Path, *, trace_timeout: float = TIMEOUT_S) -> TraceInput:
    """The input as a trace: a program is compiled and traced (under Xvfb, on llvmpipe) into ``build_dir``/name,
    given ``trace_timeout`` seconds to end (programs.trace)."""
    if kind == "trace":
        return TraceInput(name, Path(path))
    exe = build(Path(path), build_dir / name)
    return TraceInput(name, trace(exe, build_dir / name, timeout=trace_timeout), Path(path))
