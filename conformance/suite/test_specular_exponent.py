"""Specular Exponent Normal: GL's half vector with an infinite viewer, shininess 0 to 128,
including 0^0 = 1 (shininess 0 gives the full specular colour wherever n.VP > 0) and the highlight centre.
"""

from __future__ import annotations

import pytest
from hypothesis import example, given

from conformance.deviations.expectations import deviation_scene
from conformance.feature_scenes import VIEW, specular_exponent, specular_exponent_zero
from oracle.scene import BLACK, Light, Material, Materials, Scene, Vertices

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
# light 45 degrees up, normal between it and the view: n.h = 0.981 (R.V = 0.924), shininess 10: 0.041 + 0.8 * 0.92
# + 0.981^10; the Phong form, a 1% error in the exponent or a dropped half vector's normalisation all show here
@example(
    scene=Scene(
        lights=(Light(position=(0.0, 0.70710677, 0.70710677, 0.0)),),
        primitive="points",
        modelview=VIEW,
        material=Materials(*(Material(specular=(1.0, 1.0, 1.0, 1.0), shininess=10.0),) * 2),
        vertices=Vertices([(0.0, 0.0, 0.0, 1.0)], [(0.0, 0.5, 0.8660254)]),
    )
)
# shininess 0, n.VP = 0.56 > 0 > n.h: 0^0 = 1, the full specular colour (an implementation's pow(0, 0) = 0 loses it)
@example(
    scene=Scene(
        lights=(Light(position=(0.99875, 0.0, 0.0499376, 0.0)),),
        primitive="points",
        modelview=VIEW,
        material=Materials(*(Material(diffuse=BLACK, specular=(1.0, 1.0, 1.0, 1.0), shininess=0.0),) * 2),
        vertices=Vertices([(0.0, 0.0, 0.0, 1.0)], [(0.6, 0.0, -0.8)]),
    )
)
@given(scene=specular_exponent())
def test_specular_exponent(litmus, scene: Scene) -> None:
    litmus.check(scene)


@given(scene=specular_exponent_zero())
def test_specular_exponent_zero(litmus, scene: Scene) -> None:
    """Shininess 0 where n.VP > 0 >= n.h: the specular factor is 0^0 = 1, attenuated as the diffuse."""
    litmus.check(scene)


def test_specular_exponent_regression_found_in_mesa(litmus) -> None:
    """The minimal scene of a deviation litmus found in Mesa 22.3 (conformance/deviations/expectations/), replayed on
    its own so that a backend failing it still has the rest of the feature explored by the property above."""
    litmus.check(deviation_scene('shininess-0-attenuated-specular'))
