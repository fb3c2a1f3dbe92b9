"""Ambient Light: each enabled light adds a_cm * a_cli, attenuated and spotted like the rest."""

from __future__ import annotations

import pytest
from hypothesis import example, given

from conformance.feature_scenes import VIEW, ambient_light
from oracle.scene import BLACK, Light, Scene, Vertices

pytestmark = pytest.mark.ambient_light


# 0.04 + 0.2 * (1, 0.5, 0) = (0.24, 0.14, 0.04)
@example(
    scene=Scene(
        lights=(Light(ambient=(1.0, 0.5, 0.0, 1.0), diffuse=BLACK, specular=BLACK),),
        primitive="points",
        modelview=VIEW,
        vertices=Vertices([(0.0, 0.0, 0.0, 1.0)]),
    )
)
@given(scene=ambient_light())
def test_ambient_light(litmus, scene: Scene) -> None:
    litmus.check(scene)
