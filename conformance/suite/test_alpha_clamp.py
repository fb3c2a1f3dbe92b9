"""Alpha and clamping: alpha is d_cm's; each colour is clamped to [0, 1] (2.14.6) after the sum."""

from __future__ import annotations

import pytest
from hypothesis import example, given

from conformance.feature_scenes import VIEW, alpha_clamp
from oracle.scene import Light, Material, Materials, Scene, Vertices

pytestmark = pytest.mark.alpha_clamp


# red 2.04 - 0.5 clamps to 1, green to 0, alpha 0.25
@example(
    scene=Scene(
        lights=(Light(),),
        primitive="points",
        modelview=VIEW,
        material=Materials(*(Material(diffuse=(2.0, -1.0, 0.5, 0.25), emission=(-0.5, 0.0, 0.0, 1.0)),) * 2),
        vertices=Vertices([(0.0, 0.0, 0.0, 1.0)]),
    )
)
@given(scene=alpha_clamp())
def test_alpha_clamp(litmus, scene: Scene) -> None:
    litmus.check(scene)
