"""Backends that misbehave the ways tests/test_reliability*.py need: slow, hanging at start, answering with the
wrong things, failing every case, hiding GL's errors. Used as ``--backend tests.reliability_backends:NAME``
(from the repository root, so the worker can import them)."""

from __future__ import annotations

import os
import time
from collections.abc import Sequence
from dataclasses import replace
from typing import Any

import numpy as np

os.environ.setdefault("PYOPENGL_PLATFORM", "osmesa")  # before OpenGL is imported, in the worker process
os.environ.setdefault("GALLIUM_DRIVER", "llvmpipe")

from conformance.backends.base import ProbeResult
from conformance.backends.software.oracle import OracleBackend
from oracle.scene import Scene

SLOW_S = float(os.environ.get("LITMUS_TEST_SLOW_S", "0.2"))


class SlowMesa:
    """Mesa's llvmpipe through OSMesa, SLOW_S slower per batch: a real GL worker that lives long enough to be
    signalled in the middle of a run."""

    delay_s = SLOW_S

    def __init__(self, name: str = "slow-mesa"):
        from conformance.backends.desktop.glrun import GLBackend
        from conformance.backends.desktop.osmesa import OSMesaContext

        self.name = name
        self.gl = GLBackend(OSMesaContext(name), name)

    def describe(self) -> dict[str, Any]:
        return {**self.gl.describe(), "name": self.name}

    def _slow(self, method: str, *args: Any, **kw: Any) -> list[Any]:
        time.sleep(self.delay_s)
        return getattr(self.gl, method)(*args, **kw)

    def feedback(self, scenes: Sequence[Scene], **opts: Any) -> list[Any]:
        return self._slow("feedback", scenes, **opts)

    def point_probe(self, scenes: Sequence[Scene]) -> list[Any]:
        return self._slow("point_probe", scenes)

    def image(self, scenes: Sequence[Scene], size: tuple[int, int] | None = None) -> list[Any]:
        return self._slow("image", scenes, size=size)

    def close(self) -> None:
        self.gl.close()


class HangsLater(SlowMesa):
    """Mesa, quickly, until LITMUS_TEST_HANG_AFTER probe batches have run (cases recorded one after another, faster
    than the report is rewritten); then it touches LITMUS_TEST_HANG_MARK and hangs, as softpipe did: a worker busy
    in GL, reading no pipe, that nothing but its parent's cleanup (or its death) can end."""

    delay_s = SLOW_S / 20

    def __init__(self, name: str = "hangs-later"):
        super().__init__(name)
        self.batches = 0
        self.hang_after = int(os.environ.get("LITMUS_TEST_HANG_AFTER", "40"))

    def _slow(self, method: str, *args: Any, **kw: Any) -> list[Any]:
        self.batches += 1
        if self.batches > self.hang_after:
            mark = os.environ.get("LITMUS_TEST_HANG_MARK")
            if mark:
                with open(mark, "w") as f:
                    f.write(str(os.getpid()))
            while True:
                time.sleep(0.5)
        return super()._slow(method, *args, **kw)


class HangsAtStart(OracleBackend):
    """A constructor that never returns."""

    def __init__(self, name: str = "hangs-at-start"):
        while True:
            time.sleep(1)


class ReturnsNothing(OracleBackend):
    """Every probe returns [] instead of one result per scene."""

    def point_probe(self, scenes: Sequence[Scene]) -> list[Any]:
        return []


class ReturnsStrings(OracleBackend):
    """Every probe returns strings instead of ProbeResults."""

    def point_probe(self, scenes: Sequence[Scene]) -> list[Any]:
        return ["all fine" for _ in scenes]


class WrongShape(OracleBackend):
    """Point-probe colours with 3 channels instead of 4."""

    def point_probe(self, scenes: Sequence[Scene]) -> list[Any]:
        return [replace(r, colors=np.asarray(r.colors)[:, :3]) for r in super().point_probe(scenes)]


class NaNColours(OracleBackend):
    """Point-probe colours that are all NaN."""

    def point_probe(self, scenes: Sequence[Scene]) -> list[Any]:
        return [replace(r, colors=np.full_like(np.asarray(r.colors), np.nan)) for r in super().point_probe(scenes)]


class HidesGLErrors(OracleBackend):
    """The oracle, reporting no GL error ever: the gl_errors feature fails on every case."""

    def _result(self, probe: str, errors: list[dict], start: float, **kw: Any) -> ProbeResult:
        return super()._result(probe, [], start, **kw)
