"""Spot Exponent and Direction: (P_iV (.) s^)^e inside the cone, on positional and directional lights."""

from __future__ import annotations

import pytest
from hypothesis import example, given

from conformance.feature_scenes import VIEW, spot_exponent_direction
from oracle.scene import Light, Scene, Vertices

pytestmark = pytest.mark.spot_exponent_direction


# cos = 0.8 inside a 60 degree cone: 0.8^2 of the diffuse
@example(
    scene=Scene(
        lights=(
            Light(
                position=(0.0, 0.0, 2.0, 1.0),
                modelview=VIEW,
                spot_direction=(0.0, -0.6, -0.8),
                spot_cutoff=60.0,
                spot_exponent=2.0,
            ),
        ),
        primitive="points",
        modelview=VIEW,
        vertices=Vertices([(0.0, 0.0, 0.0, 1.0)]),
    )
)
# a directional spotlight: cos = 0.8 inside its 60 degree cone, so 0.8^2 of the diffuse (the cone applies to w = 0 too)
@example(
    scene=Scene(
        lights=(Light(position=(0.0, 0.6, 0.8, 0.0), spot_direction=(0.0, 0.0, -1.0), spot_cutoff=60.0,
                      spot_exponent=2.0),),
        primitive="points",
        modelview=VIEW,
        vertices=Vertices([(0.0, 0.0, 0.0, 1.0)], [(0.0, 0.6, 0.8)]),
    )
)
@given(scene=spot_exponent_direction())
def test_spot_exponent_direction(litmus, scene: Scene) -> None:
    litmus.check(scene)
