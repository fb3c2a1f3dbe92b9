"""A deliberately wrong OpenGL ES 1.1 backend: Mesa's GLES 1.1 driven through the 16.16 ``x`` entry points,
except that glLightx / glLightxv receive each value as an integer (the float truncated) instead of value *
65536, the classic fixed-point slip. The suite must catch it (tests/test_gles1.py).

Run it: ``litmus run --backend tests.gles1_broken:LightxAsIntegers --features diffuse``.
"""

from __future__ import annotations

import os
from collections.abc import Sequence

from conformance.backends.registry import BUILTINS

# the worker imports this module before OpenGL: the environment of Mesa's GLES 1.1
os.environ.update(BUILTINS["egl-gles1-llvmpipe"].env)

from conformance.backends.gles1.fixed import ONE
from conformance.backends.gles1.run import GLES1Backend
from oracle.calls import Call


def _as_integer(x: object) -> object:
    """The 16.16 value x / 65536 sent as the integer part of the float it stands for (truncated)."""
    if isinstance(x, tuple):
        return tuple(_as_integer(v) for v in x)
    return int(x / ONE) if isinstance(x, int) else x


class LightxAsIntegers(GLES1Backend):
    """glLightx(v) given int(value) where OpenGL ES wants value * 65536; the fixed-point entry points."""

    def __init__(self, name: str = "gles1-lightx-as-integers", calls: str = "fixed"):
        super().__init__(name, calls)

    def dialect_calls(self, calls: Sequence[Call]) -> list[Call]:
        return [Call(c.name, (*c.args[:2], _as_integer(c.args[2]))) if c.name in ("glLightx", "glLightxv") else c
                for c in super().dialect_calls(calls)]
