"""OpenGL ES 1.1 backends: Mesa's GLES 1.1 runs, what the API lacks is unsupported (never a failure, never
sent), float and fixed-point entry points agree, a fixed-point slip is caught, a bad spec is exit 2.

Needs Mesa's GLES 1.1 (Debian package libgles1, which .ci/setup installs). About 25 s on 2 cores.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from conformance.backends import open_backend
from conformance.backends.gles1.calls import NotExpressible, translate
from conformance.backends.gles1.fixed import NotFixed, fixed_scene, representable, to_fixed
from conformance.capabilities import GLES_11, capabilities_of
from conformance.commands import main
from conformance.feature_scenes import attenuation_position, diffuse, spot_exponent_direction
from conformance.verdict.scene import judge_vertices
from conformance.vocabulary import Status
from oracle.calls import Call
from oracle.scene import ColorMaterial, Light, LightModel, Scene, Vertices
from oracle.scene_calls import state_calls

FIXED_SPEC = "egl-gles1:driver=llvmpipe,calls=fixed"
ONE_POINT = Vertices([(0.0, 0.0, 0.0, 1.0)], normal=[(0.0, 0.5, 0.75)])  # representable in 16.16
HALF_LIGHT = Scene(lights=(Light(diffuse=(0.5, 0.25, 0.75, 1.0), position=(0.0, 0.0, 2.0, 1.0),
                                 linear_attenuation=0.5),), primitive="points", vertices=ONE_POINT)


@pytest.fixture(scope="module")
def gles1():
    with open_backend("egl-gles1-llvmpipe") as backend:
        yield backend


@pytest.fixture(scope="module")
def gles1_fixed():
    with open_backend(FIXED_SPEC) as backend:
        yield backend


def test_mesa_gles1_says_what_it_runs(gles1) -> None:
    info = gles1.describe()
    assert info["api"] == GLES_11 and info["version"].startswith("OpenGL ES-CM 1.1 Mesa")
    assert info["max_lights"] == 8 and info["call_style"] == "float"
    assert {"local_viewer", "separate_specular", "color_material_modes", "feedback"} <= set(info["unsupported"])
    lacks = capabilities_of(info).lacks
    assert "rescale_normal" not in lacks and "two_side" not in lacks


def test_point_probe_is_8_bit_and_judged_with_its_step(gles1) -> None:
    result = gles1.point_probe([HALF_LIGHT])[0]
    assert result.status == "ok" and result.state["color_bits"] == 8
    assert np.all(np.rint(result.colors * 255) == result.colors * 255)  # exact steps of 1/255
    assert judge_vertices(HALF_LIGHT, result).status == Status.PASS


def test_what_gles1_lacks_is_unsupported_not_sent(gles1) -> None:
    local = Scene(light_model=LightModel(local_viewer=True), lights=(Light(),), vertices=ONE_POINT,
                  primitive="points")
    result = gles1.point_probe([local])[0]
    assert result.status == "unsupported" and "LOCAL_VIEWER" in result.detail
    assert gles1.feedback([HALF_LIGHT])[0].status == "unsupported"
    with pytest.raises(NotExpressible, match="glColorMaterial"):
        translate(state_calls(Scene(color_material=ColorMaterial(True, "front", "diffuse"))))
    # COLOR_MATERIAL's one mode in ES 1.1 is the GL default: expressible, glColorMaterial left out
    calls = translate(state_calls(Scene(color_material=ColorMaterial(True))))
    assert "glColorMaterial" not in [c.name for c in calls]


def test_suite_reports_missing_features_unsupported(tmp_path: Path) -> None:
    report = tmp_path / "r"
    rc = main(["run", "--backend", "egl-gles1-llvmpipe", "--profile", "dev", "--features",
               "separate_specular,call_order,two_sided", "--report", str(report)])
    assert rc == 0
    cases = [json.loads(line) for path in report.glob("results*.jsonl") for line in path.read_text().splitlines()]
    cases = [c for c in cases if c.get("type") == "case"]
    assert cases
    by_feature = {f: {c["status"] for c in cases if c["feature"] == f} for f in ("separate_specular", "call_order")}
    assert by_feature == {"separate_specular": {"unsupported"}, "call_order": {"unsupported"}}
    two_sided = [c for c in cases if c["feature"] == "two_sided"]
    assert {"pass"} <= {c["status"] for c in two_sided} and not any(c["status"] == "fail" for c in cases)
    assert all(c["probe"] != "feedback" or c["status"] == "unsupported" for c in cases)


def test_fixed_point_numbers() -> None:
    assert to_fixed([1.0, -0.5, 2.0**-16]).tolist() == [65536, -32768, 1]
    assert representable([32767.0]) and not representable([0.1]) and not representable([32768.0])
    with pytest.raises(NotFixed, match=r"0\.1"):
        to_fixed([0.1])
    fixed = fixed_scene(HALF_LIGHT.with_vertices([(0.1, 0.0, 0.0, 1.0)], normal=[(0.0, 0.6, 0.8)]))
    assert fixed is not None and representable(fixed.vertices.position) and representable(fixed.vertices.normal)
    assert fixed_scene(HALF_LIGHT.with_vertices([(40000.0, 0.0, 0.0, 1.0)])) is None
    calls = translate([Call("glLightfv", ("GL_LIGHT0", "GL_DIFFUSE", (0.5, 0.25, 1.0, 1.0)))], "fixed")
    assert calls == [Call("glLightxv", ("GL_LIGHT0", "GL_DIFFUSE", (32768, 16384, 65536, 65536)))]


SCENES = st.one_of(diffuse(), attenuation_position(), spot_exponent_direction()).map(fixed_scene).filter(
    lambda s: s is not None and not capabilities_of({"api": GLES_11}).scene_reason(s))


@settings(max_examples=12, derandomize=True, database=None, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(scene=SCENES)
def test_float_and_fixed_entry_points_agree(gles1, gles1_fixed, scene: Scene) -> None:
    """Representable in both, the same state through glLightfv & co. and through glLightxv & co. (GL_FIXED
    arrays, glNormal3x / glColor4x for constant ones) gives the same pixels, and both pass the judge."""
    via_f, via_x = gles1.point_probe([scene])[0], gles1_fixed.point_probe([scene])[0]
    assert via_f.status == via_x.status == "ok", (via_f.detail, via_x.detail)
    assert "fixed entry points" in via_x.detail
    np.testing.assert_array_equal(via_f.colors, via_x.colors)
    assert judge_vertices(scene, via_x).status <= Status.AMBIGUOUS


def test_fixed_point_slip_is_caught(gles1_fixed) -> None:
    """tests/gles1_broken.py: glLightx given int(value) instead of value * 65536 fails; the right one passes."""
    with open_backend("tests.gles1_broken:LightxAsIntegers") as broken:
        wrong = broken.point_probe([HALF_LIGHT])[0]
    assert judge_vertices(HALF_LIGHT, wrong).status == Status.FAIL
    assert judge_vertices(HALF_LIGHT, gles1_fixed.point_probe([HALF_LIGHT])[0]).status == Status.PASS


def test_the_suite_catches_the_slip(tmp_path: Path) -> None:
    assert main(["run", "--backend", "tests.gles1_broken:LightxAsIntegers", "--profile", "ci", "--features",
                 "attenuation_position", "--report", str(tmp_path / "r")]) == 1


@pytest.mark.parametrize(("spec", "field"), [
    ("egl-gles1:calls=double", "calls"), ("egl-gles1:egl=/no/such/libEGL.so", "egl"),
    ("egl-gles1:gles=/no/such/libGLESv1_CM.so", "gles"), ("egl-gles1:colour=red", "colour"),
    ("egl-gles1:calls=fixed,calls=float", "calls"), ("egl-gles1:env=1X", "env"),
])
def test_bad_spec_is_exit_2_naming_the_field(spec: str, field: str, tmp_path: Path, capsys) -> None:
    assert main(["run", "--backend", spec, "--report", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"field {field!r}" in err[0], err
