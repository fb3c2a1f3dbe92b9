"""All GL_MAX_LIGHTS lights at once, any subset enabled, each with every term."""

from __future__ import annotations

import pytest
from hypothesis import example, given

from conformance.feature_scenes import VIEW, many_lights
from oracle.scene import Light, Scene, Vertices

pytestmark = pytest.mark.many_lights


# eight dim lights add: 0.04 + 8 * 0.08
@example(
    scene=Scene(
        lights=tuple(Light(index=i, diffuse=(0.1, 0.1, 0.1, 1.0)) for i in range(8)),
        primitive="points",
        modelview=VIEW,
        vertices=Vertices([(0.0, 0.0, 0.0, 1.0)]),
    )
)
@given(scene=many_lights())
def test_many_lights(litmus, scene: Scene) -> None:
    litmus.check(scene)
