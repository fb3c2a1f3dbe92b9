"""GL's errors: each out-of-range lighting parameter raises GL_INVALID_VALUE, a light beyond
GL_MAX_LIGHTS raises GL_INVALID_ENUM, and an erroneous call leaves the state as it was (GL 2.1 2.5)."""

from __future__ import annotations

import pytest

from oracle.scene import Light, Material, Materials, Scene, Vertices

pytestmark = pytest.mark.gl_errors

ONE_POINT = Vertices([(0.0, 0.0, 0.0, 1.0)])
BAD_LIGHT_VALUES = [
    ("spot_cutoff", 95.0, "GL_SPOT_CUTOFF"), ("spot_cutoff", -1.0, "GL_SPOT_CUTOFF"),
    ("spot_cutoff", 90.5, "GL_SPOT_CUTOFF"), ("spot_cutoff", 179.0, "GL_SPOT_CUTOFF"),
    ("spot_exponent", 128.5, "GL_SPOT_EXPONENT"), ("spot_exponent", -0.5, "GL_SPOT_EXPONENT"),
    ("constant_attenuation", -1.0, "GL_CONSTANT_ATTENUATION"), ("linear_attenuation", -0.25, "GL_LINEAR_ATTENUATION"),
    ("quadratic_attenuation", -2.0, "GL_QUADRATIC_ATTENUATION"),
]


@pytest.mark.parametrize(("name", "bad", "pname"), BAD_LIGHT_VALUES, ids=[f"{n}={v}" for n, v, _ in BAD_LIGHT_VALUES])
def test_out_of_range_light_parameter(litmus, name: str, bad: float, pname: str) -> None:
    light = Light(index=1, **{name: bad})  # built directly: the JSON reader would refuse it
    scene = Scene(lights=(light,), primitive="points", vertices=ONE_POINT)
    default = getattr(Light(index=1), name)
    litmus.check_state(scene, {f"lights.1.{name}": default}, rel=2.0**-24, abs_=0.0,
                       errors=[(pname, "GL_INVALID_VALUE")])


@pytest.mark.parametrize("bad", [128.5, -1.0, 1000.0])
def test_out_of_range_shininess(litmus, bad: float) -> None:
    scene = Scene(material=Materials(Material(shininess=bad), Material(shininess=bad)), primitive="points",
                  vertices=ONE_POINT)
    litmus.check_state(scene, {"material.front.shininess": 0.0, "material.back.shininess": 0.0}, rel=2.0**-24,
                       abs_=0.0, errors=[("GL_SHININESS", "GL_INVALID_VALUE")])


def test_light_beyond_max_lights(litmus) -> None:
    scene = Scene(lights=(Light(index=8),), primitive="points", vertices=ONE_POINT)
    litmus.check_state(scene, {"max_lights": 8}, errors=[("GL_LIGHT0 + 8", "GL_INVALID_ENUM")])
