"""Directional and positional lights: w = 0 is a direction (no attenuation), w != 0 a point
divided by w.
"""

from __future__ import annotations

import pytest
from hypothesis import example, given

from conformance.feature_scenes import VIEW, directional_positional
from oracle.scene import Light, Scene, Vertices

pytestmark = pytest.mark.directional_positional


# the light at (0, 0, 2): w = 2 halves the position
@example(
    scene=Scene(
        lights=(Light(position=(0.0, 0.0, 4.0, 2.0), modelview=VIEW),),
        primitive="points",
        modelview=VIEW,
        vertices=Vertices([(1.0, 0.0, 0.0, 1.0)]),
    )
)
@given(scene=directional_positional())
def test_directional_positional(litmus, scene: Scene) -> None:
    litmus.check(scene)
