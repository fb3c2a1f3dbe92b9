"""Spot Cutoff: the cone edge (P_iV . s^ >= cos(cutoff)), cutoffs 0 to 90 and 180. Vertices within GL's error
of the edge are ambiguous: either side is right.
"""

from __future__ import annotations

import pytest
from hypothesis import example, given

from conformance.feature_scenes import VIEW, spot_cutoff
from oracle.scene import Light, Scene, Vertices

pytestmark = pytest.mark.spot_cutoff


# 26.6 degrees off axis is inside a 45 degree cone, 56.3 is outside
@example(
    scene=Scene(
        lights=(Light(position=(0.0, 0.0, 2.0, 1.0), modelview=VIEW, spot_cutoff=45.0),),
        primitive="points",
        modelview=VIEW,
        vertices=Vertices([(1.0, 0.0, 0.0, 1.0), (3.0, 0.0, 0.0, 1.0)]),
    )
)
@given(scene=spot_cutoff())
def test_spot_cutoff(litmus, scene: Scene) -> None:
    litmus.check(scene)
