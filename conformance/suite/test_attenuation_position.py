"""Attenuation Position: 1 / (k0 + k1 d + k2 d^2) on every term of a positional light,
never on emission or scene ambient, never on directional lights.
"""

from __future__ import annotations

import pytest
from hypothesis import example, given

from conformance.feature_scenes import VIEW, attenuation_position
from oracle.scene import Light, Scene, Vertices

pytestmark = pytest.mark.attenuation_position


# the lecture's k = (2, 1, 1) at d = 2: 1/8 of 0.8 plus 0.04
@example(
    scene=Scene(
        lights=(
            Light(
                position=(0.0, 0.0, 2.0, 1.0),
                modelview=VIEW,
                constant_attenuation=2.0,
                linear_attenuation=1.0,
                quadratic_attenuation=1.0,
            ),
        ),
        primitive="points",
        modelview=VIEW,
        vertices=Vertices([(0.0, 0.0, 0.0, 1.0)]),
    )
)
@given(scene=attenuation_position())
def test_attenuation_position(litmus, scene: Scene) -> None:
    litmus.check(scene)
