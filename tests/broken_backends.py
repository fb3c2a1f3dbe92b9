"""Deliberately wrong implementations, each getting one part of the lighting equation wrong.

They are the oracle with one defect each, written on the public defect API (a DefectBackend with a scene or
output transform, conformance/backends/software/defect.py), so the tests can check that the feature owning
that part of the equation catches it. Use them with ``litmus run --backend tests.broken_backends:PhongInsteadOfBlinn``
to see what failures look like. The whole catalogue, with owners: conformance/defects.py, docs/defects.md.
"""

from __future__ import annotations

from dataclasses import replace

from conformance.backends.software.defect import DefectBackend, edit_terms
from oracle.scene import Scene
from oracle.shading import Shading, Terms


class PhongInsteadOfBlinn(DefectBackend):
    defect = "the lecture's reflection vector (R.V)^n instead of GL's half vector"
    specular = "phong"


class NoSpotExponent(DefectBackend):
    defect = "spot exponent ignored (treated as 0)"

    def transform_scene(self, scene: Scene) -> Scene:
        return replace(scene, lights=tuple(replace(li, spot_exponent=0.0) for li in scene.lights))


def _attenuated_emission(scene: Scene, face: str, terms: Terms, shading: Shading) -> Terms:
    if not len(terms.attenuation):
        return terms
    return replace(terms, emission=terms.emission * terms.attenuation[0][:, None])


class AttenuatedEmission(DefectBackend):
    defect = "the first light's attenuation applied to the material emission too"

    def __init__(self, name: str | None = None) -> None:
        super().__init__(output_transform=edit_terms(_attenuated_emission), name=name)
