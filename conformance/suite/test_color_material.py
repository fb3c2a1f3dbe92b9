"""glColorMaterial: the current colour replaces the chosen material colours of the chosen faces."""

from __future__ import annotations

import pytest
from hypothesis import example, given

from conformance.feature_scenes import VIEW, color_material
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
@given(scene=color_material())
def test_color_material(litmus, scene: Scene) -> None:
    litmus.check(scene)
