"""Vertices with w != 1: the eye position is divided by w before lighting."""

from __future__ import annotations

import pytest
from hypothesis import example, given

from conformance.deviations.expectations import deviation_scene
from conformance.feature_scenes import VIEW, vertex_w
from oracle.scene import Light, LightModel, Scene, Vertices

pytestmark = pytest.mark.vertex_w


# (0.5, 0, 0, 0.5) is the point (1, 0, 0)
@example(
    scene=Scene(
        lights=(Light(position=(0.0, 0.0, 2.0, 1.0), modelview=VIEW),),
        primitive="points",
        modelview=VIEW,
        light_model=LightModel(local_viewer=True),
        vertices=Vertices([(0.5, 0.0, 0.0, 0.5)]),
    )
)
@given(scene=vertex_w())
def test_vertex_w(litmus, scene: Scene) -> None:
    litmus.check(scene)


def test_vertex_w_regression_found_in_mesa(litmus) -> None:
    """The minimal scene of a deviation litmus found in Mesa 22.3 (conformance/deviations/expectations/), replayed on
    its own so that a backend failing it still has the rest of the feature explored by the property above."""
    litmus.check(deviation_scene('vertex-w-not-divided'))
