"""GL's error flags (GL 2.1 section 2.5) as the state machine models them.

The spec allows one flag or several flag-code pairs. Each error sets a flag if it is clear; glGetError
returns the code of one set flag and clears it, and with several pairs later calls return the others, in an
unspecified order, until none is left. So for each glGetError the model gives the code a GL with one flag
returns (the first error since the last glGetError: what Mesa does) and every code a GL with several pairs
may return instead. An unmodelled call may itself have set a flag: until the next glGetError the error
state is unknown, and that query's value undefined.
"""

from __future__ import annotations

from oracle.gl_spec import ERROR_CODES, ERROR_NAMES

__all__ = ["ERROR_CODES", "ERROR_NAMES", "ErrorFlags"]


class ErrorFlags:
    """The recorded error codes since the last glGetError, and what a multi-flag GL may still hold.

    With several flag-code pairs each glGetError returns one of the set flags, in an unspecified order: after
    n distinct codes, n - 1 calls may still return any of them (the one a call returned is not known).
    """

    def __init__(self) -> None:
        self.recorded: list[str] = []  # distinct codes in order of first occurrence since the last glGetError
        self.leftover: list[str] = []  # codes a GL with several flag-code pairs may still return
        self.remaining = 0  # how many more calls such a GL may return one of them
        self.unknown = ""  # why an unmodelled call may have set a flag since the last glGetError

    def record(self, error: str) -> None:
        if error not in self.recorded:
            self.recorded.append(error)

    def mark_unknown(self, why: str) -> None:
        if not self.unknown:
            self.unknown = why

    def get_error(self) -> tuple[str, tuple[str, ...], bool]:
        """glGetError: (what a one-flag GL returns, every code a multi-flag GL may return, defined); then the
        one flag is clear, and a multi-flag GL holds one code fewer."""
        value = self.recorded[0] if self.recorded else "GL_NO_ERROR"
        remaining = self.remaining + len(self.recorded)
        pending = tuple(dict.fromkeys([*self.leftover, *self.recorded])) if remaining else ()
        defined = not self.unknown
        self.remaining = max(remaining - 1, 0)
        self.leftover = list(pending) if self.remaining else []
        self.recorded = []
        self.unknown = ""
        return value, pending, defined
