"""GL_SEPARATE_SPECULAR_COLOR: the specular term moves to the secondary colour (summed in by the
point probe, absent from feedback).
"""

from __future__ import annotations

import pytest
from hypothesis import example, given

from conformance.feature_scenes import VIEW, separate_specular
from oracle.scene import Light, LightModel, Material, Materials, Scene, Vertices

pytestmark = pytest.mark.separate_specular


# primary 0.84, secondary 1
@example(
    scene=Scene(
        lights=(Light(),),
        primitive="points",
        modelview=VIEW,
        light_model=LightModel(color_control="separate_specular"),
        material=Materials(*(Material(specular=(1.0, 1.0, 1.0, 1.0), shininess=8.0),) * 2),
        vertices=Vertices([(0.0, 0.0, 0.0, 1.0)]),
    )
)
@given(scene=separate_specular())
def test_separate_specular(litmus, scene: Scene) -> None:
    litmus.check(scene)
