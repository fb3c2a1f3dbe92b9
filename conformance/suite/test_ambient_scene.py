"""Ambient Scene: a_cm * a_cs, the light model's ambient times the material's ambient."""

from __future__ import annotations

import pytest
from hypothesis import example, given

from conformance.feature_scenes import VIEW, ambient_scene
from oracle.scene import LightModel, Scene, Vertices

pytestmark = pytest.mark.ambient_scene


# 0.2 * (0.5, 0.25, 1.0) = (0.1, 0.05, 0.2)
@example(
    scene=Scene(
        primitive="points",
        modelview=VIEW,
        light_model=LightModel(ambient=(0.5, 0.25, 1.0, 1.0)),
        vertices=Vertices([(0.0, 0.0, 0.0, 1.0)]),
    )
)
@given(scene=ambient_scene())
def test_ambient_scene(litmus, scene: Scene) -> None:
    litmus.check(scene)
