"""The oracle with a deliberate defect: the public way to build a wrong implementation on purpose.

A DefectBackend answers every probe exactly as the oracle backend does (GL's errors, queried state, feedback
order, faces, the rasteriser), except that the colours it lights with are

    transform_output(lit, shade(lit))    where    lit = transform_scene(scene)

``transform_scene`` changes the scene before it is lit (a term's colour set to black, a factor dropped, a
light's matrix replaced: what the implementation in effect computes with); ``transform_output`` changes the
``oracle.shading.Shading`` after it, with the per-term breakdown (``FaceShading.terms``) and the unclamped
colours at hand. Only the lighting is wrong: the window coordinates, the faces and the queried state stay
GL's. Write one by passing functions or by subclassing and overriding the two public methods::

    from dataclasses import replace
    from conformance.backends.software.defect import DefectBackend

    class NoEmission(DefectBackend):
        defect = "material emission left out"

        def transform_scene(self, scene):
            black = replace(scene.material.front, emission=(0.0, 0.0, 0.0, 1.0))
            return replace(scene, material=replace(scene.material, front=black, back=black))

    litmus run --backend mymodule:NoEmission

``edit_terms`` builds an output transform from a function that edits one face's ``Terms``: the colours are
then summed again from the edited terms as GL 2.1's equation sums them (``colours_from_terms``).
"""

from __future__ import annotations

from collections.abc import Callable, Collection
from dataclasses import replace
from typing import Any

import numpy as np

from conformance.backends.software.oracle import OracleBackend
from conformance.deviations.variants import shading_variant
from oracle.glstate.machine import Draw
from oracle.lighting import shade
from oracle.scene import MAX_LIGHTS, Scene
from oracle.shading import FaceShading, Shading, Terms

SceneTransform = Callable[[Scene], Scene]
OutputTransform = Callable[[Scene, Shading], Shading]
TermsEdit = Callable[[Scene, str, Terms, Shading], Terms]


class DefectBackend(OracleBackend):
    """The oracle backend lighting with ``transform_output(lit, shade(lit))``, ``lit = transform_scene(scene)``.

    ``defect``: one line saying what it does wrong (shown as the renderer in reports). ``specular``: the
    specular form the oracle computes ("blinn", GL's; "phong", the lecture's R.V). ``deviations``: names of
    conformance.deviations.scene_models.DEVIATIONS to compute (the known deviations of real implementations).
    """

    defect: str = ""
    specular: str = "blinn"
    deviations: tuple[str, ...] = ()

    def __init__(self, scene_transform: SceneTransform | None = None,
                 output_transform: OutputTransform | None = None, *, name: str | None = None,
                 defect: str | None = None, specular: str | None = None, deviations: Collection[str] | None = None,
                 max_lights: int = MAX_LIGHTS):
        super().__init__(name=name or type(self).__name__, max_lights=max_lights)
        self._scene_transform = scene_transform
        self._output_transform = output_transform
        if defect is not None:
            self.defect = defect
        if specular is not None:
            self.specular = specular
        if deviations is not None:
            self.deviations = tuple(deviations)

    def describe(self) -> dict[str, Any]:
        return {**super().describe(), "renderer": f"litmus oracle with a deliberate defect: {self.defect}"}

    def transform_scene(self, scene: Scene) -> Scene:
        """The scene the defect lights instead of ``scene`` (default: the function given, else ``scene``)."""
        return self._scene_transform(scene) if self._scene_transform else scene

    def transform_output(self, scene: Scene, shading: Shading) -> Shading:
        """The colours the defect returns for ``scene`` (already transformed) given the oracle's ``shading`` of it,
        terms included (default: the function given, else ``shading``)."""
        return self._output_transform(scene, shading) if self._output_transform else shading

    def shade(self, scene: Scene) -> Shading:
        """The defect's colours for the scene GL ends up with."""
        lit = self.transform_scene(scene)
        return self.transform_output(lit, shade(lit, specular=self.specular, variant=shading_variant(self.deviations)))

    def probe_shading(self, scene: Scene, draw: Draw, rejected: bool) -> Shading:
        """The oracle backend's hook for every scene probe: the defect's colours for the scene GL accepted, the
        scene as sent, or where GL rejected a call the state machine's draw of it (rejected values at GL's
        defaults). GL's errors, state, faces and window coordinates stay the machine's."""
        return self.shade(draw.scene if rejected else scene)


def each_face(shading: Shading, change: Callable[[str, FaceShading], FaceShading]) -> Shading:
    """``shading`` with ``change(face_name, face)`` applied to each face (once where back is front)."""
    front = change("front", shading.front)
    back = front if shading.back is shading.front else change("back", shading.back)
    return replace(shading, front=front, back=back)


def with_colours(face: FaceShading, primary_unclamped: np.ndarray,
                 secondary_unclamped: np.ndarray | None = None) -> FaceShading:
    """``face`` returning these unclamped (N, 4) colours, clamped to [0, 1] as GL clamps them."""
    secondary_unclamped = face.secondary_unclamped if secondary_unclamped is None else secondary_unclamped
    return replace(face, primary=np.clip(primary_unclamped, 0.0, 1.0), primary_unclamped=primary_unclamped,
                   secondary=np.clip(secondary_unclamped, 0.0, 1.0), secondary_unclamped=secondary_unclamped)


def colours_from_terms(scene: Scene, terms: Terms, alpha: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unclamped (N, 4) primary and secondary colours summed from ``terms`` as GL 2.1 sums them:
    e_cm + a_cm a_cs + sum_i att_i spot_i (ambient_i + diffuse_i [+ specular_i]), the specular terms in the
    secondary colour under GL_SEPARATE_SPECULAR_COLOR. ``alpha``: (N,) the primary alpha."""
    scale = (terms.attenuation * terms.spot)[..., None]
    primary = terms.emission + terms.scene_ambient + (scale * (terms.ambient + terms.diffuse)).sum(axis=0)
    specular = (scale * terms.specular).sum(axis=0)
    if scene.light_model.separate_specular:
        secondary = specular
    else:
        primary = primary + specular
        secondary = np.zeros_like(primary)
    n = len(alpha)
    return (np.concatenate([primary, alpha[:, None]], axis=1),
            np.concatenate([secondary, np.ones((n, 1))], axis=1))


def edit_terms(edit: TermsEdit) -> OutputTransform:
    """An output transform from ``edit(scene, face_name, terms, shading) -> terms``: each face's colours are
    summed again from its edited terms. Unlit scenes (no terms to edit) are left as they are."""

    def transform(scene: Scene, shading: Shading) -> Shading:
        if not scene.lighting:
            return shading

        def change(face_name: str, face: FaceShading) -> FaceShading:
            assert face.terms is not None, "edit_terms needs the per-term breakdown (shade(..., terms=True))"
            edited = edit(scene, face_name, face.terms, shading)
            primary, secondary = colours_from_terms(scene, edited, face.primary_unclamped[:, 3])
            return replace(with_colours(face, primary, secondary), terms=edited)

        return each_face(shading, change)

    return transform


__all__ = ["DefectBackend", "OutputTransform", "SceneTransform", "TermsEdit", "colours_from_terms",
           "each_face", "edit_terms", "with_colours"]
