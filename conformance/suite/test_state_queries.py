"""State queries: glGetLightfv returns the position and spot direction in eye coordinates (transformed by
the modelview current at glLight time), every other light, material and light-model value as set, and
GL's defaults (table 2.10) for whatever a scene leaves alone."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from conformance.feature_scenes import light_transform, many_lights
from oracle.float32 import float32_scene
from oracle.geometry import eye_light
from oracle.scene import Light, LightModel, Material, Scene, Vertices
from oracle.tracked import value

pytestmark = pytest.mark.state_queries

ONE_POINT = Vertices([(0.0, 0.0, 0.0, 1.0)])
LIGHT_FIELDS = ("ambient", "diffuse", "specular", "spot_exponent", "spot_cutoff", "constant_attenuation",
                "linear_attenuation", "quadratic_attenuation")
MATERIAL_FIELDS = ("ambient", "diffuse", "specular", "emission", "shininess")


def expected_state(scene: Scene) -> dict:
    """What GL must report for this scene, from the scene itself (float32 as GL stores it)."""
    s = float32_scene(scene)
    out: dict = {}
    for lt in s.lights:
        el = eye_light(lt)
        out[f"lights.{lt.index}.position"] = [float(value(c)) for c in el.position]
        out[f"lights.{lt.index}.spot_direction"] = [float(value(c)) for c in el.spot_direction]
        out[f"lights.{lt.index}.enabled"] = bool(lt.enabled)
        for name in LIGHT_FIELDS:
            out[f"lights.{lt.index}.{name}"] = getattr(lt, name)
    for face in ("front", "back"):
        for name in MATERIAL_FIELDS:
            out[f"material.{face}.{name}"] = getattr(getattr(s.material, face), name)
    lm = s.light_model
    out.update({"light_model.ambient": lm.ambient, "light_model.local_viewer": lm.local_viewer,
                "light_model.two_side": lm.two_side, "light_model.color_control": lm.color_control,
                "max_lights": 8})
    return out


def test_defaults_of_every_parameter(litmus) -> None:
    """Eight lights enabled and nothing else set: every parameter must read back as table 2.10 says."""
    scene = Scene(lights=tuple(Light(index=i) for i in range(8)), primitive="points", vertices=ONE_POINT)
    expected = expected_state(scene)
    # the table's own numbers, not the scene's, for the values that differ between light 0 and the rest
    assert expected["lights.0.diffuse"] == (1.0, 1.0, 1.0, 1.0) and expected["lights.5.diffuse"] == (0, 0, 0, 1)
    assert Material() == Material(ambient=(0.2, 0.2, 0.2, 1.0), diffuse=(0.8, 0.8, 0.8, 1.0))
    assert LightModel().ambient == (0.2, 0.2, 0.2, 1.0)
    litmus.check_state(scene, expected, rel=2.0**-24, abs_=0.0)  # exact in float32


@given(scene=st.one_of(light_transform(), many_lights()))
def test_light_state_reads_back_in_eye_coordinates(litmus, scene: Scene) -> None:
    expected = expected_state(scene)
    # eye-space positions are a float32 matrix product in GL: a few float32 roundings of |M| |p|
    litmus.check_state(scene, expected, rel=4e-6, abs_=4e-6 * float(np.max(np.abs(scene.modelview))) * 8)
