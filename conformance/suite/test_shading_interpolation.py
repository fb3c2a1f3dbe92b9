"""Flat and smooth shading at pixel level: Gouraud interpolation of the lit vertex colours inside each
triangle, and the provoking vertex's colour under glShadeModel(GL_FLAT). Judged on interior pixels only."""

from __future__ import annotations

import pytest
from hypothesis import example, given

from conformance.feature_scenes import shaded_triangles
from oracle.scene import Light, Scene, Vertices

pytestmark = pytest.mark.shading_interpolation


# one big triangle lit from +z, normals fanning out: colours 0.84 at the top vertex down to 0.04 + 0.8 * 0.6
@example(
    scene=Scene(
        lights=(Light(),),
        viewport=(0, 0, 48, 48),
        vertices=Vertices(
            [(-0.9, -0.9, 0.0, 1.0), (0.9, -0.9, 0.0, 1.0), (0.0, 0.9, 0.0, 1.0)],
            [(0.8, 0.0, 0.6), (-0.8, 0.0, 0.6), (0.0, 0.0, 1.0)],
        ),
    )
)
@given(scene=shaded_triangles())
def test_shading_interpolation(litmus, scene: Scene) -> None:
    litmus.check_image(scene)
