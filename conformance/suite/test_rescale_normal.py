"""Rescale Normal: GL_NORMALIZE, GL_RESCALE_NORMAL and unnormalised normals under scaled modelviews."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import example, given

from conformance.feature_scenes import VIEW, rescale_normal
from oracle.matrices import column_major
from oracle.scene import Light, Scene, Vertices

pytestmark = pytest.mark.rescale_normal


# uniform scale 2: rescale restores the unit normal: 0.84
@example(
    scene=Scene(
        lights=(Light(),),
        primitive="points",
        rescale_normal=True,
        modelview=column_major(np.asarray(VIEW).reshape(4, 4).T @ np.diag([2.0, 2.0, 2.0, 1.0])),
        vertices=Vertices([(0.0, 0.0, 0.0, 1.0)]),
    )
)
# GL_NORMALIZE alone (no rescale), scale (1, 3, 1), a normal of length 2: only normalising makes it unit again
@example(
    scene=Scene(
        lights=(Light(),),
        primitive="points",
        normalize=True,
        modelview=column_major(np.asarray(VIEW).reshape(4, 4).T @ np.diag([1.0, 3.0, 1.0, 1.0])),
        vertices=Vertices([(0.0, 0.0, 0.0, 1.0)], [(0.0, 1.2, 1.6)]),
    )
)
@given(scene=rescale_normal())
def test_rescale_normal(litmus, scene: Scene) -> None:
    litmus.check(scene)
