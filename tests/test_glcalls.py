"""Scene -> call stream (oracle/scene_calls.py, probes.probe_stream): only non-default state, each light under its
own modelview, the scene back out of the oracle's state machine, C that compiles."""

from __future__ import annotations

import shutil
import subprocess
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conformance.backends.probes import point_matrices, probe_stream, read_back_text
from oracle.calls import Call, CallStream, enum_value, point_loop_at, read_stream, stream_problems, to_c, write_stream
from oracle.glstate.machine import execute
from oracle.lighting import shade
from oracle.scene import (
    ColorMaterial,
    Light,
    LightModel,
    Material,
    Materials,
    Scene,
    Vertices,
)
from oracle.scene_calls import draw_calls, scene_stream, state_calls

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


def test_light_beyond_gl_light7_is_the_c_expression_and_its_value() -> None:
    (enable,) = [c for c in state_calls(Scene(lights=(Light(index=9),))) if c.name == "glEnable" and
                 c.args[0] != "GL_LIGHTING"]
    assert enable == Call("glEnable", ("GL_LIGHT0 + 9",)) and enum_value(enable.args[0]) == 0x4009


def test_client_arrays_are_the_scenes_own_values_and_survive_json() -> None:
    scene = Scene(vertices=Vertices([[0.1, 0, 0, 1], [0, 0.3, 0, 1], [0, 0, 0.7, 1]], [[0, 0, 1], [0, 0.6, 0.8],
                                                                                       [0.6, 0, 0.8]]))
    stream = scene_stream(scene)
    pointer = next(c for c in stream.calls if c.name == "glVertexPointer")
    assert pointer.args[3] == tuple(tuple(r) for r in scene.vertices.position.tolist())
    assert not stream_problems(stream) and read_stream(write_stream(stream)) == stream


def test_static_arrays_print_as_the_float32_gl_receives() -> None:
    scene = Scene(vertices=Vertices([[0.1 + 0.2, 0, 0, 1]]), primitive="points")
    text = to_c(scene_stream(scene))
    assert "static const GLfloat vertices[1][4] = {\n    {0.3f, 0.0f, 0.0f, 1.0f}\n};" in text
    assert "glVertexPointer(4, GL_FLOAT, 0, vertices);" in text


def test_point_probe_loop_is_plain_calls_and_a_c_loop() -> None:
    scene = replace(rich_scene(), primitive="points").with_vertices([[0, 0, 0, 1], [1, 0, 0, 1], [0, 1, 0, 1],
                                                                      [0, 0, 1, 1]])
    ps = probe_stream("point", scene)
    calls = ps.stream.calls
    start = next(k for k, c in enumerate(calls) if c.name == "glLoadMatrixf" and point_loop_at(calls, k))
    assert point_loop_at(calls, start) == 4 and start + 8 == len(calls)
    assert calls[start - 1] == Call("glMatrixMode", ("GL_PROJECTION",))
    for i in range(4):
        assert calls[start + 2 * i] == Call("glLoadMatrixf", (tuple(point_matrices(scene)[i].tolist()),))
        assert calls[start + 2 * i + 1] == Call("glDrawArrays", ("GL_POINTS", i, 1))
    text = to_c(ps.stream)
    assert "static const GLfloat probe_matrices[4][16]" in text and "for (int i = 0; i < 4; ++i)" in text
    assert ps.read == "float_pixels" and ps.size == (4, 1) and ps.vertices == 4
    assert calls[ps.query_at].name == "glEnableClientState" and ps.lights == (0, 3, 5)


def test_feedback_and_image_streams_say_what_is_read_back() -> None:
    scene = rich_scene()
    fb = probe_stream("feedback", scene)
    assert fb.read == "feedback" and fb.feedback_floats > 0 and "GL_FEEDBACK" in read_back_text(fb)
    assert [c.name for c in fb.stream.calls[fb.query_at:]][-1] == "glDrawArrays"
    image = probe_stream("image", scene, size=(8, 4), style="immediate")
    assert image.size == (8, 4) and image.stream.calls[0] == Call("glViewport", (0, 0, 8, 4))
    assert image.stream.calls[-1].name == "glEnd" and "glReadPixels" in read_back_text(image)
    with pytest.raises(ValueError, match="probe"):
        probe_stream("calls", scene)


def test_enum_values_match_pyopengl() -> None:
    code = ("import os; os.environ['PYOPENGL_PLATFORM']='osmesa'\n"
            "from OpenGL import GL\nfrom oracle.calls import ENUMS\n"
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
    stream = scene_stream(scene, style, comment="rich scene */ with a comment end")
    _gcc(to_c(stream, "litmus_scene"), tmp_path)


def test_probe_streams_compile_as_c(tmp_path: Path) -> None:
    scene = rich_scene()
    for probe, opts in (("feedback", {}), ("point", {}), ("image", {"size": (8, 8), "style": "immediate"})):
        ps = probe_stream(probe, scene, **opts)
        _gcc(to_c(CallStream(ps.stream.calls, comment=read_back_text(ps)), f"{probe}_probe"), tmp_path)


TRIP_SCENES = {"rich": rich_scene(), "default": Scene(vertices=TRI),
               "two-sided directional": Scene(lights=(Light(index=2, position=(1, 1, 1, 0)),),
                                              light_model=LightModel(two_side=True), vertices=TRI)}


@pytest.mark.parametrize("style", ["arrays", "immediate"])
@pytest.mark.parametrize("name", sorted(TRIP_SCENES))
def test_scene_survives_stream_and_state_machine(name: str, style: str) -> None:
    """scene -> stream -> oracle.glstate.execute -> the draw's scene: the same vertices, the same shading."""
    scene = TRIP_SCENES[name]
    ex = execute(scene_stream(scene, style))
    assert not ex.errors and not ex.unmodelled
    (draw,) = ex.draws
    assert draw.primitive == scene.primitive and draw.judged == len(scene.vertices)
    if style == "arrays":
        assert np.array_equal(draw.scene.vertices.position, scene.vertices.position)
    got, want = shade(draw.scene), shade(scene)
    for face in ("front", "back"):
        assert np.array_equal(got.face(face).primary, want.face(face).primary)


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
