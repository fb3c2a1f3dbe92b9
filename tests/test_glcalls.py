"""Scene -> GL calls: only non-default state, each light under its own modelview, C that compiles."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conformance.backends.probes import feedback_calls, image_calls, point_calls
from conformance.glcalls import GLCall, GLenum, draw_calls, gl_calls, state_calls, to_c, to_python
from oracle.scene import (
    ColorMaterial,
    Light,
    LightModel,
    Material,
    Materials,
    Scene,
    Vertices,
)

TRANSLATE = (1.0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, -5, 1)
ROTATE_Z = (0.0, 1, 0, 0, -1, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1)
TRI = Vertices([[0, 0, 0, 1], [0.5, 0, 0, 1], [0, 0.5, 0, 1]], [[0, 0, 1], [0, 0.6, 0.8], [0.6, 0, 0.8]])


def rich_scene() -> Scene:
    return Scene(
        lights=(Light(index=0, position=(1, 2, 3, 1), spot_cutoff=30, spot_exponent=8, modelview=TRANSLATE,
                      linear_attenuation=0.1),
                Light(index=3, diffuse=(0.5, 0.2, 0.1, 1), modelview=ROTATE_Z, spot_direction=(1, 0, 0)),
                Light(index=5, enabled=False, ambient=(0.1, 0.1, 0.1, 1))),
        light_model=LightModel(ambient=(0.1, 0.1, 0.1, 1), local_viewer=True, two_side=True,
                               color_control="separate_specular"),
        material=Materials(Material(specular=(1, 1, 1, 1), shininess=64), Material(diffuse=(0, 1, 0, 1),
                                                                                   shininess=64)),
        color_material=ColorMaterial(enabled=True, face="front", mode="diffuse"),
        normalize=True, modelview=TRANSLATE, projection=(2.0, 0, 0, 0, 0, 2, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1),
        shade_model="flat", front_face="cw", vertices=TRI.__class__(TRI.position, TRI.normal,
                                                                    [[1, 0, 0, 1]] * 3),
    )


def names(calls: list) -> list[str]:
    return [str(c) for c in calls]


def test_default_scene_emits_only_viewport_and_lighting() -> None:
    assert names(state_calls(Scene())) == ["glViewport(0, 0, 64, 64)", "glEnable(GL_LIGHTING)"]
    assert names(state_calls(Scene(lighting=False))) == ["glViewport(0, 0, 64, 64)"]


def test_each_light_gets_its_own_modelview_before_position_and_direction() -> None:
    calls = names(state_calls(rich_scene()))
    i_pos0 = calls.index("glLightfv(GL_LIGHT0, GL_POSITION, (const GLfloat[]){1.0f, 2.0f, 3.0f, 1.0f})")
    assert calls[i_pos0 - 1].startswith("glLoadMatrixf((const GLfloat[]){1.0f, 0.0f")
    i_dir3 = calls.index("glLightfv(GL_LIGHT3, GL_SPOT_DIRECTION, (const GLfloat[]){1.0f, 0.0f, 0.0f})")
    # light 3 has a modelview of its own: its default position is given under it too
    assert calls[i_dir3 - 1] == "glLightfv(GL_LIGHT3, GL_POSITION, (const GLfloat[]){0.0f, 0.0f, 1.0f, 0.0f})"
    assert calls[i_dir3 - 2].startswith("glLoadMatrixf((const GLfloat[]){0.0f, 1.0f")
    # the scene's modelview is current after the lights (light 5's identity is loaded for nothing: no)
    assert "glEnable(GL_LIGHT5)" not in calls and "glEnable(GL_LIGHT3)" in calls
    last_matrix = max(i for i, c in enumerate(calls) if c.startswith(("glLoadMatrixf", "glLoadIdentity")))
    assert calls[last_matrix].startswith("glLoadMatrixf((const GLfloat[]){1.0f, 0.0f")
    assert calls[-1] == "glEnable(GL_LIGHTING)"
    for expected in ("glLightModeli(GL_LIGHT_MODEL_COLOR_CONTROL, GL_SEPARATE_SPECULAR_COLOR)",
                     "glMaterialf(GL_FRONT_AND_BACK, GL_SHININESS, 64.0f)",
                     "glColorMaterial(GL_FRONT, GL_DIFFUSE)", "glEnable(GL_COLOR_MATERIAL)", "glShadeModel(GL_FLAT)",
                     "glFrontFace(GL_CW)", "glEnable(GL_NORMALIZE)", "glLightf(GL_LIGHT0, GL_SPOT_CUTOFF, 30.0f)"):
        assert expected in calls


def test_values_gl_rejects_are_sent_as_they_are() -> None:
    scene = Scene(lights=(Light(index=9, spot_cutoff=95.0),), material=Materials(Material(shininess=200)))
    calls = names(state_calls(scene))
    assert "glLightf(GL_LIGHT0 + 9, GL_SPOT_CUTOFF, 95.0f)" in calls
    assert "glEnable(GL_LIGHT0 + 9)" in calls
    assert "glMaterialf(GL_FRONT, GL_SHININESS, 200.0f)" in calls


def test_immediate_mode_emits_attributes_only_when_they_change() -> None:
    scene = Scene(vertices=Vertices([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 0, 1], [0, 0, 1], [1, 0, 0]]))
    calls = names(draw_calls(scene, "immediate"))
    assert calls[0] == "glBegin(GL_TRIANGLES)" and calls[-1] == "glEnd()"
    assert [c for c in calls if c.startswith("glNormal3f")] == ["glNormal3f(1.0f, 0.0f, 0.0f)"]
    assert not [c for c in calls if c.startswith("glColor4f")]


def test_floats_print_as_the_float32_gl_receives() -> None:
    call = GLCall("glLightf", (GLenum.light(0), GLenum.named("GL_SPOT_EXPONENT"), 0.1))
    assert call.c() == "glLightf(GL_LIGHT0, GL_SPOT_EXPONENT, 0.1f);"
    assert np.float32(float(call.python().split(", ")[-1][:-1])) == np.float32(0.1)


def test_enum_values_match_pyopenglgl() -> None:
    code = ("import os; os.environ['PYOPENGL_PLATFORM']='osmesa'\n"
            "from OpenGL import GL\nfrom conformance.glcalls import ENUMS\n"
            "bad=[k for k,v in ENUMS.items() if int(getattr(GL,k))!=v]\nassert not bad, bad\n")
    subprocess.run(["python", "-c", code], check=True, timeout=60)


def _gcc(source: str, tmp_path: Path) -> None:
    gcc = shutil.which("gcc")
    assert gcc, "gcc is part of this project's CI image"
    path = tmp_path / "scene.c"
    path.write_text(source)
    proc = subprocess.run([gcc, "-std=c99", "-Wall", "-Werror", "-c", str(path), "-o", str(tmp_path / "scene.o")],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr + "\n" + source


@pytest.mark.parametrize("style", ["immediate", "arrays"])
def test_c_rendering_compiles(style: str, tmp_path: Path) -> None:
    scene = rich_scene()
    _gcc(to_c(gl_calls(scene, style), comment="rich scene */ with a comment end"), tmp_path)


def test_probe_call_lists_compile_as_c_and_python(tmp_path: Path) -> None:
    scene = rich_scene()
    fb, _ = feedback_calls(scene)
    parts = [to_c(fb, "feedback_probe"), to_c(point_calls(scene), "point_probe"),
             to_c(image_calls(scene, (8, 8), "immediate"), "image_probe")]
    for part in parts:
        _gcc(part, tmp_path)
    for calls in (fb, point_calls(scene), gl_calls(scene, "immediate")):
        compile(to_python(calls), "<scene>", "exec")


colors = st.tuples(*[st.floats(-2, 2, width=32)] * 3, st.just(1.0))


@settings(max_examples=40, deadline=None)
@given(index=st.integers(0, 7), ambient=colors, diffuse=colors, cutoff=st.sampled_from([180.0, 0.0, 45.0, 90.0]),
       two_side=st.booleans())
def test_a_default_valued_field_never_emits_a_call(index: int, ambient: tuple, diffuse: tuple, cutoff: float,
                                                    two_side: bool) -> None:
    light = Light(index=index, ambient=ambient, diffuse=diffuse, spot_cutoff=cutoff)
    calls = names(state_calls(Scene(lights=(light,), light_model=LightModel(two_side=two_side))))
    default = Light(index=index)
    assert any("GL_AMBIENT" in c for c in calls) == (light.ambient != default.ambient)
    assert any("GL_DIFFUSE" in c for c in calls) == (light.diffuse != default.diffuse)
    assert any("GL_SPOT_CUTOFF" in c for c in calls) == (cutoff != 180.0)
    assert not any("GL_POSITION" in c or "glLoadMatrixf" in c for c in calls)
    assert any("TWO_SIDE" in c for c in calls) == two_side
