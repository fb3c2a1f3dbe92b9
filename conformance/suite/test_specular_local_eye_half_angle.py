"""Specular Local Eye Half Angle: h = VP + VPe with GL_LIGHT_MODEL_LOCAL_VIEWER."""

from __future__ import annotations

import pytest
from hypothesis import example, given

from conformance.feature_scenes import VIEW, specular_local_eye_half_angle
from oracle.scene import BLACK, Light, LightModel, Material, Materials, Scene, Vertices

pytestmark = pytest.mark.specular_local_eye_half_angle


# the light to the side: h between x and z (the vertex off the view axis, where the local eye vector differs)
@example(
    scene=Scene(
        lights=(Light(position=(1.0, 0.0, 0.0, 1.0), modelview=VIEW),),
        primitive="points",
        modelview=VIEW,
        light_model=LightModel(local_viewer=True),
        material=Materials(*(Material(diffuse=BLACK, specular=(1.0, 1.0, 1.0, 1.0), shininess=10.0),) * 2),
        vertices=Vertices([(-1.0, 0.5, 0.0, 1.0)], [(0.0, 0.0, 1.0)]),
    )
)
@given(scene=specular_local_eye_half_angle())
def test_specular_local_eye_half_angle(litmus, scene: Scene) -> None:
    litmus.check(scene)
