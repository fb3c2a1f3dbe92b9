"""glColorMaterial: the current colour replaces the chosen material colours of the chosen faces, in every face
and mode; and switched while enabled, the colours the earlier modes tracked stay in the material."""

from __future__ import annotations

import pytest
from hypothesis import example, given

from conformance.deviations.expectations import deviation_scene
from conformance.feature_scenes import VIEW, color_material, color_material_switching
from oracle.scene import ColorMaterial, Light, Scene, Vertices

pytestmark = pytest.mark.color_material


# diffuse tracks red with alpha 0.5: 0.04 + (1, 0, 0), alpha 0.5
@example(
    scene=Scene(
        lights=(Light(),),
        primitive="points",
        modelview=VIEW,
        color_material=ColorMaterial(True, "front", "diffuse"),
        vertices=Vertices([(0.0, 0.0, 0.0, 1.0)], None, [(1.0, 0.0, 0.0, 0.5)]),
    )
)
# emission tracks (0.5, 0.25, 0), nothing lit but the scene ambient: 0.5 + 0.04, 0.25 + 0.04, 0.04
@example(
    scene=Scene(
        primitive="points",
        modelview=VIEW,
        color_material=ColorMaterial(True, "front", "emission"),
        vertices=Vertices([(0.0, 0.0, 0.0, 1.0)], None, [(0.5, 0.25, 0.0, 1.0)]),
    )
)
@given(scene=color_material())
def test_color_material(litmus, scene: Scene) -> None:
    litmus.check(scene)


@given(scene=color_material_switching())
def test_color_material_switching(litmus, scene: Scene) -> None:
    litmus.check(scene)


def test_color_material_regression_found_in_mesa(litmus) -> None:
    """Diffuse tracks red, then the mode switches to ambient: diffuse must stay red (Mesa 22.3 leaves it white)."""
    litmus.check(deviation_scene("color-material-switch-drops-color"))
