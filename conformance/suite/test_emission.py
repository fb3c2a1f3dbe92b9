"""Emission: e_cm is added to every vertex, whatever the lights do (GL 2.1 section 2.14.1)."""

from __future__ import annotations

import pytest
from hypothesis import example, given

from conformance.feature_scenes import VIEW, emission
from oracle.scene import Material, Materials, Scene, Vertices

pytestmark = pytest.mark.emission


# the lecture's emissive material, no light: 0.3+0.04, 0.2+0.04, 0.2+0.04
@example(
    scene=Scene(
        primitive="points",
        modelview=VIEW,
        material=Materials(*(Material(emission=(0.3, 0.2, 0.2, 0.0)),) * 2),
        vertices=Vertices([(0.0, 0.0, 0.0, 1.0)]),
    )
)
@given(scene=emission())
def test_emission(litmus, scene: Scene) -> None:
    litmus.check(scene)
