"""Deliberately failing backends, for testing the worker's isolation (and yours: ``--backend`` accepts them).

``FaultyBackend`` answers like the oracle, except for scenes whose front shininess is one of the triggers
below: then it segfaults, aborts, hangs, loses its "context", or (``POISON`` then ``AFTER_POISON``) crashes
only when a poisoning scene ran earlier in the same process, which is what the worker's bisection finds.
"""

from __future__ import annotations

import ctypes
import os
from collections.abc import Sequence
from typing import Any

from conformance.backends.base import ProbeResult
from conformance.backends.oracle_backend import OracleBackend
from oracle.scene import Scene

SEGFAULT = 13.0
HANG = 17.0
ABORT = 19.0
POISON = 23.0
AFTER_POISON = 29.0
LOSE_CONTEXT = 31.0
TRIGGERS = {"segfault": SEGFAULT, "hang": HANG, "abort": ABORT, "poison": POISON, "after_poison": AFTER_POISON,
            "lose_context": LOSE_CONTEXT}


class FaultyBackend(OracleBackend):
    def __init__(self, name: str = "faulty"):
        super().__init__(name)
        self.poisoned = False
        self.lost = ""

    def _fault(self, scene: Scene) -> None:
        trigger = scene.material.front.shininess
        if trigger == SEGFAULT:
            ctypes.string_at(0)  # SIGSEGV
        elif trigger == ABORT:
            os.abort()
        elif trigger == HANG:
            while True:
                pass
        elif trigger == POISON:
            self.poisoned = True
        elif trigger == AFTER_POISON and self.poisoned:
            ctypes.string_at(0)
        elif trigger == LOSE_CONTEXT:
            self.lost = "simulated context loss"

    def context_lost(self) -> str | None:
        return self.lost or None

    def _each(self, scenes: Sequence[Scene], run: Any) -> list[ProbeResult]:
        out = []
        for scene in scenes:
            self._fault(scene)
            out += run([scene])
        return out

    def feedback(self, scenes: Sequence[Scene], **opts: Any) -> list[ProbeResult]:
        return self._each(scenes, lambda s: super(FaultyBackend, self).feedback(s, **opts))

    def point_probe(self, scenes: Sequence[Scene]) -> list[ProbeResult]:
        return self._each(scenes, super().point_probe)

    def image(self, scenes: Sequence[Scene], size: tuple[int, int] | None = None) -> list[ProbeResult]:
        return self._each(scenes, lambda s: super(FaultyBackend, self).image(s, size))
