"""Diffuse: (n (.) VP) d_cm * d_cli, for unit normals at every angle to the light, front and behind."""

from __future__ import annotations

import pytest
from hypothesis import example, given

from conformance.feature_scenes import VIEW, diffuse
from oracle.scene import Light, Scene, Vertices

pytestmark = pytest.mark.diffuse


# n.L = 0.8: 0.04 + 0.8 * 0.8 = 0.68; facing away: 0.04
@example(
    scene=Scene(
        lights=(Light(position=(0.0, 0.6, 0.8, 0.0)),),
        primitive="points",
        modelview=VIEW,
        vertices=Vertices([(0.0, 0.0, 0.0, 1.0)] * 2, [(0.0, 0.0, 1.0), (0.0, 0.0, -1.0)]),
    )
)
@given(scene=diffuse())
def test_diffuse(litmus, scene: Scene) -> None:
    litmus.check(scene)
