"""Two-sided lighting: back-facing polygons take the back material and -n; without it, both faces
take the front colour; points always take the front colour.
"""

from __future__ import annotations

import pytest
from hypothesis import example, given

from conformance.deviations.expectations import deviation_scene
from conformance.feature_scenes import VIEW, two_sided, two_sided_zero_shininess
from oracle.scene import Light, LightModel, Material, Materials, Scene, Vertices

pytestmark = pytest.mark.two_sided


# clockwise on screen: back face, -n faces the light: green
@example(
    scene=Scene(
        lights=(Light(),),
        light_model=LightModel(two_side=True),
        modelview=VIEW,
        material=Materials(Material(), Material(diffuse=(0.0, 1.0, 0.0, 1.0))),
        vertices=Vertices([(0.0, 0.0, 0.0, 1.0), (0.0, 1.0, 0.0, 1.0), (1.0, 0.0, 0.0, 1.0)], [(0.0, 0.0, -1.0)] * 3),
    )
)
@given(scene=two_sided())
def test_two_sided(litmus, scene: Scene) -> None:
    litmus.check(scene)


@given(scene=two_sided_zero_shininess())
def test_two_sided_zero_shininess(litmus, scene: Scene) -> None:
    """Back shininess 0 on a back face lit at n.VP > 0 >= n.h: the back specular factor is 0^0 = 1."""
    litmus.check(scene)


def test_two_sided_regression_found_in_mesa(litmus) -> None:
    """Back shininess 0, front not: 0^0 = 1 must hold on the back face where n.h <= 0 < n.VP."""
    litmus.check(deviation_scene("back-face-zero-shininess-lit-pow"))


def test_two_sided_front_face_regression_found_in_mesa(litmus) -> None:
    """Front shininess 0, back not, two-sided: 0^0 = 1 must hold on the front face too (a point shows it)."""
    litmus.check(deviation_scene("front-face-zero-shininess-two-sided"))
