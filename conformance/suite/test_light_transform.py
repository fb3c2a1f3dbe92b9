"""Light position and spot direction are transformed by the modelview current at glLight time:
fixed in the world, moving on its own, moving with the viewpoint (the lecture's three cases).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import example, given

from conformance.feature_scenes import VIEW, light_transform
from oracle.matrices import column_major, rotation
from oracle.scene import Light, Scene, Vertices

pytestmark = pytest.mark.light_transform


# +y rotated 90 degrees about x becomes +z: full diffuse
@example(
    scene=Scene(
        lights=(Light(position=(0.0, 1.0, 0.0, 0.0), modelview=column_major(rotation((1.0, 0.0, 0.0), np.pi / 2))),),
        primitive="points",
        modelview=VIEW,
        vertices=Vertices([(0.0, 0.0, 0.0, 1.0)]),
    )
)
@given(scene=light_transform())
def test_light_transform(litmus, scene: Scene) -> None:
    litmus.check(scene)
