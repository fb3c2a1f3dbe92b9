"""Specular Exponent Normal: GL's half vector with an infinite viewer, shininess 0 to 128,
including 0^0 = 1 (shininess 0 gives the full specular colour wherever n.VP > 0) and the highlight centre.
"""

from __future__ import annotations

import pytest
from hypothesis import example, given

from conformance.expectations import deviation_scene
from conformance.feature_scenes import VIEW, specular_exponent
from oracle.scene import Light, Material, Materials, Scene, Vertices

pytestmark = pytest.mark.specular_exponent


# n = h = L = z: 0.04 + 0.8 + 1 -> clamped to 1
@example(
    scene=Scene(
        lights=(Light(position=(0.0, 0.0, 1.0, 0.0)),),
        primitive="points",
        modelview=VIEW,
        material=Materials(*(Material(specular=(1.0, 1.0, 1.0, 1.0), shininess=128.0),) * 2),
        vertices=Vertices([(0.0, 0.0, 0.0, 1.0)]),
    )
)
@given(scene=specular_exponent())
def test_specular_exponent(litmus, scene: Scene) -> None:
    litmus.check(scene)


def test_specular_exponent_regression_found_in_mesa(litmus) -> None:
    """The minimal scene of a deviation litmus found in Mesa 22.3 (conformance/expectations/), replayed on its own
    so that a backend failing it still has the rest of the feature explored by the property above."""
    litmus.check(deviation_scene('shininess-0-attenuated-specular'))
