"""The probes' call streams in the form the oracle backend's GL error emulation reads (software/oracle.py).

That emulation looks at each call's enum arguments as ``GLenum`` (its spec text and value); ``legacy_calls``
gives it the calls of a probe stream (conformance/backends/probes.py) so, each printed exactly as the stream's
own call (``str`` of the ``oracle.calls.Call``), which is how the GL backends name the call of each error.
Enum values come from ``oracle.calls.ENUMS`` by name.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

from oracle.calls import ENUMS, Call, enum_value

__all__ = ["ENUMS", "GLCall", "GLenum", "legacy_calls"]


@dataclass(frozen=True)
class GLenum:
    """An enum argument: the C spelling and its value (GL_LIGHT0 + 9 has no name of its own)."""

    text: str
    value: int

    @classmethod
    def named(cls, name: str) -> GLenum:
        return cls(name, ENUMS[name])

    def __str__(self) -> str:
        return self.text


@dataclass(frozen=True)
class GLCall:
    """One call of a probe stream with its enum arguments as GLenum; printed as the stream's call."""

    name: str
    args: tuple[Any, ...] = ()
    source: Call | None = field(default=None, compare=False)

    def __str__(self) -> str:
        return str(self.source if self.source is not None else Call(self.name, self.args))


def _arg(a: Any) -> Any:
    if isinstance(a, str):
        value = enum_value(a)
        return GLenum(a, value) if value is not None else a
    return a


def legacy_calls(calls: Sequence[Call]) -> list[GLCall]:
    """The calls with every enum argument a GLenum."""
    return [GLCall(c.name, tuple(_arg(a) for a in c.args), c) for c in calls]
