"""Deliberately wrong implementations, each getting one part of the lighting equation wrong.

They are the oracle backend with one defect each, so the tests can check that the feature owning that
part of the equation catches it (the tolerance must not hide a real defect). Use them with
``litmus run --backend tests.broken_backends:PhongInsteadOfBlinn`` to see what failures look like.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from typing import Any

import numpy as np

from conformance.backends.oracle_backend import OracleBackend
from oracle.lighting import shade
from oracle.scene import Scene
from oracle.shading import FaceShading, Shading


class _Broken(OracleBackend):
    defect = ""

    def __init__(self) -> None:
        super().__init__(name=type(self).__name__)

    def describe(self) -> dict[str, Any]:
        return {**super().describe(), "renderer": f"litmus oracle with a deliberate defect: {self.defect}"}

    def _prepare(self, scene: Scene, calls: Sequence[Any]) -> tuple[Scene, list[dict], dict, Shading]:
        fixed, errors, state, _ = super()._prepare(scene, calls)
        return fixed, errors, state, self.broken_shading(fixed)

    def broken_shading(self, scene: Scene) -> Shading:
        raise NotImplementedError


class PhongInsteadOfBlinn(_Broken):
    defect = "the lecture's reflection vector (R.V)^n instead of GL's half vector"

    def broken_shading(self, scene: Scene) -> Shading:
        return shade(scene, specular="phong")


class NoSpotExponent(_Broken):
    defect = "spot exponent ignored (treated as 0)"

    def broken_shading(self, scene: Scene) -> Shading:
        return shade(replace(scene, lights=tuple(replace(li, spot_exponent=0.0) for li in scene.lights)))


class AttenuatedEmission(_Broken):
    defect = "the first light's attenuation applied to the material emission too"

    def broken_shading(self, scene: Scene) -> Shading:
        s = shade(scene)

        def face(f: FaceShading) -> FaceShading:
            if not len(f.terms.attenuation):
                return f
            att = f.terms.attenuation[0][:, None]
            primary = f.primary_unclamped.copy()
            primary[:, :3] -= f.terms.emission * (1.0 - att)
            return replace(f, primary=np.clip(primary, 0.0, 1.0), primary_unclamped=primary)

        front = face(s.front)
        return replace(s, front=front, back=front if s.back is s.front else face(s.back))
