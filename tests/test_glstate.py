"""The GL state machine (oracle.glstate): scenes survive the trip through their GL calls, each GL 2.1 rule on a
small hand-written stream (expected values derived in the comments), and the queries, errors and feedback
colours against real Mesa (OSMesa, in a child process: this process stays free of OpenGL)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from conformance import feature_scenes as F
from conformance import strategies as S
from oracle.calls import Call, CallStream, read_stream, write_stream
from oracle.calls import call as c
from oracle.examples import lecture_scenes
from oracle.glstate import DrawVariant, Execution, execute, shade_draw
from oracle.glstate.errors import ERROR_CODES, ERROR_NAMES
from oracle.lighting import shade
from oracle.matrices import matrix
from oracle.scene import IDENTITY, ColorMaterial, Light, Material, Materials, Scene, Vertices
from oracle.scene_calls import scene_stream

ROOT = Path(__file__).resolve().parents[1]
E = c("glGetError")
MV = c("glGetFloatv", "GL_MODELVIEW_MATRIX")
RED, GREEN, BLUE, WHITE = (1.0, 0.0, 0.0, 1.0), (0.0, 1.0, 0.0, 1.0), (0.0, 0.0, 1.0, 1.0), (1.0, 1.0, 1.0, 1.0)


def run(*calls: Call, **kw: object) -> Execution:
    return execute(CallStream(tuple(calls)), **kw)


def errs(ex: Execution) -> list[tuple[int, str]]:
    return [(e.call, e.error) for e in ex.errors]


def value(ex: Execution, call: int) -> tuple[float, ...]:
    (q,) = [q for q in ex.queries if q.call == call]
    assert q.defined, q
    return q.value


def error_at(ex: Execution, call: int) -> str:
    (q,) = [q for q in ex.queries if q.call == call]
    return ERROR_NAMES[int(q.value[0])]


def same_shading(a, b) -> bool:
    """Bit for bit: both faces' colours (NaN where both are NaN: an undefined vertex), flags, undefined masks."""
    faces = all(np.array_equal(getattr(getattr(a, f), k), getattr(getattr(b, f), k), equal_nan=True)
                for f in ("front", "back") for k in ("primary", "secondary", "primary_unclamped",
                                                     "secondary_unclamped"))
    masks = all(x.keys() == y.keys() and all(np.array_equal(x[k], y[k]) for k in x)
                for x, y in ((a.flags, b.flags), (a.undefined, b.undefined)))
    return faces and masks


# ----------------------------------------------------------------------------------------------------------
# round trip: Scene -> scene_stream -> execute -> the same shading


ROUND_TRIP = {"well_conditioned": S.well_conditioned_scenes, **S.DOMAINS, **F.FEATURE_STRATEGIES,
              "shaded_triangles": F.shaded_triangles, "color_material_switching": F.color_material_switching}


def check_round_trip(scene: Scene, style: str) -> None:
    ex = execute(scene_stream(scene, style))
    assert not ex.errors and not ex.unmodelled
    (draw,) = ex.draws
    assert draw.vertex_not_judged == "" and draw.pixel_not_judged == ""
    assert draw.primitive == scene.primitive and draw.scene.primitive == scene.primitive
    assert len(draw.segments) == 1 and draw.judged == len(scene.vertices)
    assert draw.scene.color_material.history == ()
    assert draw.elements == (tuple(range(len(scene.vertices))) if style == "arrays" else None)
    assert same_shading(shade(draw.scene), shade(scene))
    assert same_shading(shade_draw(draw), shade(scene))


@pytest.mark.parametrize("domain", sorted(ROUND_TRIP))
@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                                                  HealthCheck.filter_too_much])
@given(data=st.data())
def test_round_trip_gives_the_same_shading(domain: str, data: st.DataObject) -> None:
    check_round_trip(data.draw(ROUND_TRIP[domain]()), data.draw(st.sampled_from(["arrays", "immediate"])))


@pytest.mark.parametrize("style", ["arrays", "immediate"])
@pytest.mark.parametrize("name", sorted(lecture_scenes(8, 4)))
def test_round_trip_of_the_lecture_scenes(name: str, style: str) -> None:
    check_round_trip(lecture_scenes(8, 4)[name], style)


def test_colour_material_history_is_resolved_into_the_material() -> None:
    # glColorMaterial(FRONT, DIFFUSE), enable, glColor(red), glColorMaterial(FRONT, AMBIENT), glColor(green):
    # front diffuse keeps red (tracked until the switch), front ambient follows the vertex colours
    from oracle.scene import ColorMaterialStage

    scene = Scene(color_material=ColorMaterial(True, "front", "ambient",
                                               (ColorMaterialStage("front", "diffuse", RED),)),
                  lights=(Light(index=0),), primitive="points",
                  vertices=Vertices([[0, 0, 0, 1]], [[0, 0, 1]], [GREEN]))
    (draw,) = execute(scene_stream(scene)).draws
    assert draw.scene.material.front.diffuse == RED
    assert draw.scene.color_material == ColorMaterial(True, "front", "ambient")
    assert same_shading(shade(draw.scene), shade(scene))


# ----------------------------------------------------------------------------------------------------------
# matrices (2.11)


def test_matrix_commands_multiply_on_the_right_and_rotate_about_the_normalised_axis() -> None:
    # M = T(1,2,3) R(90 about (0,0,2), i.e. about z) S(2): (1,0,0) -> S (2,0,0) -> R (0,2,0) -> T (1,4,3)
    ex = run(c("glTranslatef", 1, 2, 3), c("glRotatef", 90, 0, 0, 2), c("glScalef", 2, 2, 2), MV)
    m = matrix(value(ex, 3))
    assert np.allclose(m @ [1, 0, 0, 1], [1, 4, 3, 1], atol=1e-12)
    # glMultMatrixf is on the right too: after glLoadIdentity, (M T(5,0,0)) (0,0,0) = (5,0,0)
    ex = run(c("glMultMatrixf", (1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 5, 0, 0, 1)), c("glScaled", 2, 1, 1), MV)
    assert np.allclose(matrix(value(ex, 2)) @ [1, 0, 0, 1], [7, 0, 0, 1])


def test_frustum_and_ortho_matrices() -> None:
    # glFrustum(-1, 1, -1, 1, 1, 3): 2n/(r-l) = 1, -(f+n)/(f-n) = -2, -2fn/(f-n) = -3, bottom row (0, 0, -1, 0)
    ex = run(c("glMatrixMode", "GL_PROJECTION"), c("glFrustum", -1, 1, -1, 1, 1, 3), c("glGetFloatv",
                                                                                      "GL_PROJECTION_MATRIX"))
    expect = np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, -2, -3], [0, 0, -1, 0]], dtype=float)
    assert np.array_equal(matrix(value(ex, 2)), expect)
    # glOrtho(0, 2, 0, 4, -1, 1): scale (1, 0.5, -1), translation (-(r+l)/(r-l), ...) = (-1, -1, 0)
    ex = run(c("glMatrixMode", "GL_PROJECTION"), c("glOrtho", 0, 2, 0, 4, -1, 1),
             c("glGetFloatv", "GL_PROJECTION_MATRIX"))
    expect = np.array([[1, 0, 0, -1], [0, 0.5, 0, -1], [0, 0, -1, 0], [0, 0, 0, 1]], dtype=float)
    assert np.array_equal(matrix(value(ex, 2)), expect)


def test_degenerate_frustum_ortho_and_viewport_are_invalid_value_and_change_nothing() -> None:
    ex = run(c("glFrustum", -1, 1, -1, 1, 0, 3), c("glFrustum", -1, 1, -1, 1, 2, -3), c("glFrustum", 1, 1, -1, 1, 1, 3),
             c("glOrtho", -1, 1, 2, 2, 0, 1), c("glOrtho", -1, 1, -1, 1, 1, 1), c("glViewport", 0, 0, -1, 5),
             c("glViewport", 0, 0, 5, -1), MV, c("glGetFloatv", "GL_VIEWPORT"))
    assert errs(ex) == [(k, "GL_INVALID_VALUE") for k in range(7)]
    assert value(ex, 7) == IDENTITY and value(ex, 8) == (0, 0, 64, 64)


def test_stacks_overflow_underflow_and_restore() -> None:
    pushes = [c("glPushMatrix")] * 31  # depth 1 -> 32: the modelview stack's limit
    ex = run(c("glTranslatef", 1, 0, 0), *pushes, c("glTranslatef", 0, 1, 0),
             c("glPushMatrix"),  # 33: the 32nd push overflows
             c("glGetFloatv", "GL_MODELVIEW_STACK_DEPTH"),  # 34: 32
             *[c("glPopMatrix")] * 31, MV,  # 35..65, 66: back to T(1,0,0)
             c("glPopMatrix"),  # 67: underflow at depth 1
             c("glMatrixMode", "GL_PROJECTION"), c("glPushMatrix"), c("glPushMatrix"),  # 70 overflows (limit 2)
             c("glGetFloatv", "GL_PROJECTION_STACK_DEPTH"), c("glGetFloatv", "GL_MATRIX_MODE"))
    assert errs(ex) == [(33, "GL_STACK_OVERFLOW"), (67, "GL_STACK_UNDERFLOW"), (70, "GL_STACK_OVERFLOW")]
    assert value(ex, 34) == (32.0,)
    assert np.allclose(matrix(value(ex, 66)) @ [0, 0, 0, 1], [1, 0, 0, 1])
    assert value(ex, 71) == (2.0,) and value(ex, 72) == (float(0x1701),)
    # a GL whose projection stack is 32 deep (Mesa) takes both pushes
    assert not run(c("glMatrixMode", "GL_PROJECTION"), c("glPushMatrix"), c("glPushMatrix"),
                   max_projection_depth=32).errors


def test_texture_mode_is_tracked_and_other_modes_are_invalid_enum() -> None:
    ex = run(c("glMatrixMode", "GL_TEXTURE"), c("glPushMatrix"), c("glPushMatrix"), c("glTranslatef", 1, 0, 0),
             c("glMatrixMode", "0x1703"), c("glGetFloatv", "GL_MATRIX_MODE"), MV)
    assert errs(ex) == [(2, "GL_STACK_OVERFLOW"), (4, "GL_INVALID_ENUM")]
    assert value(ex, 5) == (float(0x1702),) and value(ex, 6) == IDENTITY  # the texture matrix moved, not the modelview


def test_rotation_about_a_zero_axis_is_undefined() -> None:
    ex = run(c("glRotatef", 30, 0, 0, 0), MV, c("glBegin", "GL_POINTS"), c("glVertex3f", 0, 0, 0), c("glEnd"))
    assert not ex.queries[0].defined
    (draw,) = ex.draws
    assert "zero axis" in draw.pixel_not_judged
    assert draw.vertex_not_judged == ""  # unlit: the vertex colour does not depend on the modelview
    ex = run(c("glEnable", "GL_LIGHTING"), c("glRotatef", 30, 0, 0, 0), c("glBegin", "GL_POINTS"),
             c("glVertex3f", 0, 0, 0), c("glEnd"), c("glLoadIdentity"), c("glBegin", "GL_POINTS"),
             c("glVertex3f", 0, 0, 0), c("glEnd"))
    assert "zero axis" in ex.draws[0].vertex_not_judged and ex.draws[1].vertex_not_judged == ""


# ----------------------------------------------------------------------------------------------------------
# lights, light model, materials (2.14)

T = (1.0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, -5, 1)  # glTranslatef(0, 0, -5)
POINT = (c("glBegin", "GL_POINTS"), c("glVertex3f", 0, 0, 0), c("glEnd"))


def test_light_position_and_direction_take_the_modelview_at_their_call() -> None:
    ex = run(c("glTranslatef", 0, 0, -5),
             c("glLightfv", "GL_LIGHT1", "GL_POSITION", (1, 0, 0, 1)),  # eye (1, 0, -5, 1)
             c("glLightfv", "GL_LIGHT1", "GL_SPOT_DIRECTION", (0, 1, 0)),  # upper 3x3 only: (0, 1, 0)
             c("glLoadIdentity"),  # does not move what is stored
             c("glGetLightfv", "GL_LIGHT1", "GL_POSITION"), c("glGetLightfv", "GL_LIGHT1", "GL_SPOT_DIRECTION"),
             c("glEnable", "GL_LIGHT1"), c("glEnable", "GL_LIGHTING"), *POINT)
    assert value(ex, 4) == (1, 0, -5, 1) and value(ex, 5) == (0, 1, 0)
    (light,) = ex.draws[0].scene.lights  # set under one matrix: given as the oracle takes them
    assert light == Light(index=1, position=(1, 0, 0, 1), spot_direction=(0, 1, 0), modelview=T)


def test_light_set_under_two_matrices_is_given_in_eye_coordinates() -> None:
    ex = run(c("glTranslatef", 0, 0, -5), c("glLightfv", "GL_LIGHT2", "GL_POSITION", (1, 0, 0, 1)), c("glLoadIdentity"),
             c("glRotatef", 90, 0, 0, 1), c("glLightfv", "GL_LIGHT2", "GL_SPOT_DIRECTION", (1, 0, 0)),  # eye (0, 1, 0)
             c("glEnable", "GL_LIGHT2"), c("glEnable", "GL_LIGHTING"), *POINT)
    (light,) = ex.draws[0].scene.lights
    assert light.modelview == IDENTITY and light.position == (1, 0, -5, 1)
    assert np.allclose(light.spot_direction, (0, 1, 0), atol=1e-15)
    assert light.diffuse == (0, 0, 0, 1)  # never set: light 2's default is black


def test_untouched_lights_keep_their_defaults() -> None:
    ex = run(c("glEnable", "GL_LIGHT0"), c("glEnable", "GL_LIGHTING"), *POINT,
             c("glGetLightfv", "GL_LIGHT0", "GL_SPECULAR"), c("glGetLightfv", "GL_LIGHT5", "GL_DIFFUSE"),
             c("glGetLightfv", "GL_LIGHT5", "GL_POSITION"), c("glGetLightfv", "GL_LIGHT5", "GL_SPOT_CUTOFF"))
    assert ex.draws[0].scene.lights == (Light(index=0),)  # white diffuse and specular, at (0, 0, 1, 0)
    assert value(ex, 5) == WHITE and value(ex, 6) == (0, 0, 0, 1)
    assert value(ex, 7) == (0, 0, 1, 0) and value(ex, 8) == (180,)


def test_light_errors_leave_the_light_unchanged() -> None:
    ex = run(c("glLightf", "0x4008", "GL_SPOT_EXPONENT", 1),  # 0: beyond GL_MAX_LIGHTS
             c("glLightf", "GL_LIGHT0", "GL_SHININESS", 1),  # 1: not a light parameter
             c("glLightf", "GL_LIGHT0", "GL_POSITION", 1),  # 2: a vector parameter through the scalar form
             c("glLightf", "GL_LIGHT0", "GL_SPOT_EXPONENT", 128.5), c("glLighti", "GL_LIGHT0", "GL_SPOT_EXPONENT", -1),
             c("glLightf", "GL_LIGHT0", "GL_SPOT_CUTOFF", 90.5), c("glLightf", "GL_LIGHT0", "GL_SPOT_CUTOFF", -1),
             c("glLightf", "GL_LIGHT0", "GL_LINEAR_ATTENUATION", -0.5),  # 3..7: out of range
             c("glLightf", "GL_LIGHT0", "GL_SPOT_EXPONENT", 128), c("glLightf", "GL_LIGHT0", "GL_SPOT_CUTOFF", 90),
             c("glLightf", "GL_LIGHT0", "GL_QUADRATIC_ATTENUATION", 0),  # 8..10: the ends of the ranges are valid
             c("glGetLightfv", "GL_LIGHT0", "GL_SPOT_EXPONENT"), c("glGetLightfv", "GL_LIGHT0", "GL_POSITION"),
             c("glGetLightfv", "GL_LIGHT0", "GL_LINEAR_ATTENUATION"), c("glGetLightfv", "GL_LIGHT0", "GL_SPOT_CUTOFF"))
    assert errs(ex) == [(0, "GL_INVALID_ENUM"), (1, "GL_INVALID_ENUM"), (2, "GL_INVALID_ENUM"),
                        *[(k, "GL_INVALID_VALUE") for k in range(3, 8)]]
    assert value(ex, 11) == (128,) and value(ex, 12) == (0, 0, 1, 0) and value(ex, 13) == (0,)
    assert value(ex, 14) == (90,)
    # with GL_MAX_LIGHTS 4, GL_LIGHT4 is beyond it
    assert errs(run(c("glLightf", "GL_LIGHT4", "GL_SPOT_CUTOFF", 180), max_lights=4)) == [(0, "GL_INVALID_ENUM")]


def test_a_vector_shorter_than_its_parameter_cannot_be_judged() -> None:
    ex = run(c("glLightfv", "GL_LIGHT0", "GL_AMBIENT", (0.5, 0.5)), *POINT)
    assert "given 2 value(s): GL reads 4" in ex.draws[0].vertex_not_judged
    assert ex.draws[0].pixel_not_judged


def test_light_model_parameters() -> None:
    ex = run(c("glLightModelfv", "GL_LIGHT_MODEL_AMBIENT", (0.5, 0.25, 0, 1)),
             c("glLightModeli", "GL_LIGHT_MODEL_TWO_SIDE", 2),  # any non-zero value is true
             c("glLightModelf", "GL_LIGHT_MODEL_LOCAL_VIEWER", 1),
             c("glLightModeli", "GL_LIGHT_MODEL_COLOR_CONTROL", "GL_SEPARATE_SPECULAR_COLOR"),
             c("glLightModeli", "GL_LIGHT_MODEL_COLOR_CONTROL", 5),  # 4: not a colour control
             c("glLightModelf", "GL_LIGHT_MODEL_AMBIENT", 0.5),  # 5: a vector through the scalar form
             c("glLightModelf", "GL_LIGHT0", 0.5),  # 6: not a light-model parameter
             c("glGetFloatv", "GL_LIGHT_MODEL_AMBIENT"), c("glGetFloatv", "GL_LIGHT_MODEL_TWO_SIDE"),
             c("glLightModeliv", "GL_LIGHT_MODEL_AMBIENT", (2147483647, -2147483648, 0, 2147483647)),
             c("glGetFloatv", "GL_LIGHT_MODEL_AMBIENT"), *POINT)
    assert errs(ex) == [(4, "GL_INVALID_ENUM"), (5, "GL_INVALID_ENUM"), (6, "GL_INVALID_ENUM")]
    assert value(ex, 7) == (0.5, 0.25, 0, 1) and value(ex, 8) == (1,)
    # table 2.9: (2c + 1) / (2^32 - 1): 2^31 - 1 -> 1, -2^31 -> -1, 0 -> 1 / (2^32 - 1), as float32
    assert np.allclose(value(ex, 10), (1, -1, 2.0 ** -32, 1), rtol=1e-7, atol=0)
    lm = ex.draws[0].scene.light_model
    assert (lm.two_side, lm.local_viewer, lm.color_control) == (True, True, "separate_specular")


def test_material_faces_ranges_and_queries() -> None:
    ex = run(c("glMaterialfv", "GL_FRONT_AND_BACK", "GL_AMBIENT_AND_DIFFUSE", (0.5, 0.5, 0, 1)),
             c("glMaterialfv", "GL_BACK", "GL_EMISSION", (0, 0, 0.25, 1)),
             c("glMaterialf", "GL_FRONT", "GL_SHININESS", 8),
             c("glMaterialf", "GL_FRONT", "GL_SHININESS", 128.5),  # 3: out of range
             c("glMaterialf", "GL_FRONT", "GL_AMBIENT", 0.5),  # 4: a vector through the scalar form
             c("glMaterialfv", "GL_CW", "GL_AMBIENT", (1, 1, 1, 1)),  # 5: not a face
             c("glGetMaterialfv", "GL_FRONT_AND_BACK", "GL_AMBIENT"),  # 6: a query takes one face
             c("glGetMaterialfv", "GL_FRONT", "GL_AMBIENT_AND_DIFFUSE"),  # 7: not queryable
             c("glGetMaterialfv", "GL_BACK", "GL_AMBIENT"), c("glGetMaterialfv", "GL_FRONT", "GL_EMISSION"),
             c("glGetMaterialfv", "GL_FRONT", "GL_SHININESS"), c("glGetMaterialfv", "GL_BACK", "GL_COLOR_INDEXES"),
             c("glEnable", "GL_LIGHTING"), *POINT)
    assert errs(ex) == [(3, "GL_INVALID_VALUE"), (4, "GL_INVALID_ENUM"), (5, "GL_INVALID_ENUM"),
                        (6, "GL_INVALID_ENUM"), (7, "GL_INVALID_ENUM")]
    assert value(ex, 8) == (0.5, 0.5, 0, 1) and value(ex, 9) == (0, 0, 0, 1) and value(ex, 10) == (8,)
    assert value(ex, 11) == (0, 1, 1)
    mat = ex.draws[0].scene.material
    assert mat == Materials(Material((0.5, 0.5, 0, 1), (0.5, 0.5, 0, 1), shininess=8.0),
                            Material((0.5, 0.5, 0, 1), (0.5, 0.5, 0, 1), emission=(0, 0, 0.25, 1)))


def test_current_colour_and_normal() -> None:
    ex = run(c("glColor3f", 0.5, 0.25, 2), c("glGetFloatv", "GL_CURRENT_COLOR"),  # 3f: alpha 1, not clamped
             c("glColor4ub", 255, 51, 0, 128), c("glGetFloatv", "GL_CURRENT_COLOR"),  # c / 255
             c("glColor3ub", 256 + 51, 0, 0), c("glGetFloatv", "GL_CURRENT_COLOR"),  # as a GLubyte: 51
             c("glNormal3fv", (0, 2, 0)), c("glGetFloatv", "GL_CURRENT_NORMAL"))
    assert value(ex, 1) == (0.5, 0.25, 2, 1)
    assert value(ex, 3) == tuple(float(np.float32(x)) for x in (1, 0.2, 0, 128 / 255))
    assert value(ex, 5) == (float(np.float32(0.2)), 0, 0, 1)
    assert value(ex, 7) == (0, 2, 0)


def test_colour_material_tracks_the_current_colour() -> None:
    ex = run(c("glColor4f", 1, 0, 0, 1),  # 0: red; GL_COLOR_MATERIAL off: the material does not follow
             c("glColorMaterial", "GL_FRONT", "GL_DIFFUSE"), c("glGetMaterialfv", "GL_FRONT", "GL_DIFFUSE"),  # 2: 0.8
             c("glEnable", "GL_COLOR_MATERIAL"),  # 3: front diffuse takes red at once
             c("glGetMaterialfv", "GL_FRONT", "GL_DIFFUSE"), c("glGetMaterialfv", "GL_BACK", "GL_DIFFUSE"),  # 4, 5
             c("glColor4f", 0, 1, 0, 1),  # 6: front diffuse green
             c("glMaterialfv", "GL_FRONT_AND_BACK", "GL_DIFFUSE", (0, 0, 1, 1)),  # 7: tracked front: no effect; back
             c("glGetMaterialfv", "GL_FRONT", "GL_DIFFUSE"), c("glGetMaterialfv", "GL_BACK", "GL_DIFFUSE"),  # 8, 9
             c("glColorMaterial", "GL_BACK", "GL_AMBIENT"),  # 10: back ambient takes green; front diffuse keeps it
             c("glColor4f", 0, 0, 0.5, 1),  # 11: back ambient follows, front diffuse does not
             c("glGetMaterialfv", "GL_FRONT", "GL_DIFFUSE"), c("glGetMaterialfv", "GL_BACK", "GL_AMBIENT"),  # 12, 13
             c("glDisable", "GL_COLOR_MATERIAL"), c("glColor4f", 1, 1, 1, 1),  # 14, 15: nothing follows
             c("glGetMaterialfv", "GL_BACK", "GL_AMBIENT"), c("glEnable", "GL_COLOR_MATERIAL"),  # 16, 17
             c("glEnable", "GL_LIGHTING"), c("glColor4f", 0.5, 0.5, 0.5, 1), *POINT)
    assert value(ex, 2) == (0.8, 0.8, 0.8, 1) and value(ex, 4) == RED and value(ex, 5) == (0.8, 0.8, 0.8, 1)
    assert value(ex, 8) == GREEN and value(ex, 9) == BLUE
    assert value(ex, 12) == GREEN and value(ex, 13) == (0, 0, 0.5, 1) and value(ex, 16) == (0, 0, 0.5, 1)
    scene = ex.draws[0].scene
    assert scene.color_material == ColorMaterial(True, "back", "ambient")
    assert scene.material.front.diffuse == GREEN and scene.material.back.ambient == (0.5, 0.5, 0.5, 1)
    assert ex.draws[0].provenance["GL_FRONT GL_DIFFUSE"] == 6 and ex.draws[0].provenance["glColorMaterial"] == 10


# ----------------------------------------------------------------------------------------------------------
# glBegin / glEnd (2.6, 2.7)


def test_begin_end_vertices_segments_and_the_commands_not_allowed_inside() -> None:
    ex = run(c("glBegin", "GL_TRIANGLES"),  # 0
             c("glNormal3f", 0, 1, 0), c("glColor4f", 1, 0, 0, 1),  # 1, 2
             c("glVertex2f", 1, 2),  # 3: (1, 2, 0, 1) with normal (0, 1, 0), red
             c("glEnable", "GL_LIGHTING"),  # 4: not allowed: GL_INVALID_OPERATION, ignored
             c("glGetFloatv", "GL_CURRENT_COLOR"),  # 5: not allowed either; value undefined
             c("glVertex3f", 3, 4, 5),  # 6: (3, 4, 5, 1)
             c("glMaterialfv", "GL_FRONT", "GL_DIFFUSE", (0, 0, 1, 1)),  # 7: a new segment from vertex 2
             c("glVertex4fv", (1, 1, 1, 2)),  # 8
             c("glEnd"),  # 9: draw 0
             c("glEnd"),  # 10: no glBegin
             c("glBegin", "0x0020"),  # 11: not a primitive: draw 1, with no vertex
             c("glGetFloatv", "GL_LIGHTING"))  # 12: 0: the glEnable at 4 was ignored
    assert errs(ex) == [(4, "GL_INVALID_OPERATION"), (5, "GL_INVALID_OPERATION"), (10, "GL_INVALID_OPERATION"),
                        (11, "GL_INVALID_ENUM")]
    assert not ex.queries[0].defined and value(ex, 12) == (0,)
    d0, d1 = ex.draws
    assert (d0.ordinal, d0.call, d0.primitive, d0.elements) == (0, 9, "triangles", None)
    v = d0.scene.vertices
    assert v.position.tolist() == [[1, 2, 0, 1], [3, 4, 5, 1], [1, 1, 1, 2]]
    assert v.normal.tolist() == [[0, 1, 0]] * 3 and v.color.tolist() == [list(RED)] * 3
    assert [(s.start, s.stop) for s in d0.segments] == [(0, 2), (2, 3)]
    assert d0.scene.material.front.diffuse == (0.8, 0.8, 0.8, 1)  # the state at the first vertex
    assert d0.segments[1].scene.material.front.diffuse == BLUE and d0.segments[1].scene.primitive == "points"
    assert (d1.ordinal, d1.call, len(d1.scene.vertices), d1.segments) == (1, 11, 0, ())


def test_incomplete_primitives_are_not_judged() -> None:
    five = [c("glVertex3f", i, 0, 0) for i in range(5)]
    ex = run(c("glBegin", "GL_TRIANGLES"), *five, c("glEnd"),  # 3 judged, 2 ignored (2.6.1)
             c("glBegin", "GL_QUAD_STRIP"), *five, c("glEnd"),  # 4 judged
             c("glBegin", "GL_LINE_LOOP"), five[0], c("glEnd"),  # none
             c("glBegin", "GL_POLYGON"), *five, c("glEnd"))  # all
    assert [d.judged for d in ex.draws] == [3, 4, 0, 5]
    assert [d.scene.primitive for d in ex.draws] == ["points", "points", "points", "polygon"]
    assert [len(d.scene.vertices) for d in ex.draws] == [5, 5, 1, 5]  # every vertex kept
    assert [d.primitive for d in ex.draws] == ["triangles", "quad_strip", "line_loop", "polygon"]


def test_a_begin_without_end_and_a_vertex_outside_begin_end_cannot_be_judged() -> None:
    ex = run(c("glVertex3f", 0, 0, 0), c("glBegin", "GL_POINTS"), c("glVertex3f", 0, 0, 0))
    (draw,) = ex.draws
    assert draw.call == 1 and "no glEnd" in draw.vertex_not_judged
    assert "glVertex3f at call 0 outside glBegin/glEnd" in draw.pixel_not_judged


def test_a_query_inside_begin_end_is_undefined_and_glGetError_too() -> None:
    ex = run(c("glBegin", "GL_POINTS"), c("glGetLightfv", "GL_LIGHT0", "GL_DIFFUSE"), E, c("glEnd"), E, E)
    assert [q.defined for q in ex.queries] == [False, False, True, True]
    assert error_at(ex, 4) == "GL_INVALID_OPERATION" and error_at(ex, 5) == "GL_NO_ERROR"


def test_client_state_inside_begin_end_may_or_may_not_be_an_error() -> None:
    ex = run(c("glBegin", "GL_POINTS"), c("glEnableClientState", "GL_VERTEX_ARRAY"), c("glEnd"), E)
    assert not ex.errors and not ex.queries[0].defined
    assert "may or may not record an error" in ex.draws[0].vertex_not_judged


# ----------------------------------------------------------------------------------------------------------
# vertex arrays (2.8)

ROWS3 = ((0, 0, 0), (1, 0, 0), (2, 0, 0), (3, 0, 0))


def test_draw_arrays_and_elements_read_the_enabled_arrays() -> None:
    ex = run(c("glEnableClientState", "GL_VERTEX_ARRAY"), c("glVertexPointer", 3, "GL_FLOAT", 0, ROWS3),
             c("glNormal3f", 0, 1, 0), c("glColor4f", 0.5, 0.5, 0.5, 1),
             c("glDrawArrays", "GL_LINES", 1, 3),  # 4: elements 1, 2, 3; 2 judged; current normal and colour
             c("glEnableClientState", "GL_COLOR_ARRAY"),
             c("glColorPointer", 3, "GL_FLOAT", 0, ((1, 0, 0), (0, 1, 0), (0, 0, 1), (1, 1, 1))),
             c("glDrawElements", "GL_POINTS", 2, "GL_UNSIGNED_SHORT", (3, 0, 1)),  # 7: elements 3, 0
             c("glGetFloatv", "GL_CURRENT_COLOR"),  # 8: undefined after a colour array (2.8)
             c("glGetFloatv", "GL_CURRENT_NORMAL"),  # 9: still (0, 1, 0): the normal array was disabled
             c("glDisableClientState", "GL_VERTEX_ARRAY"), c("glDrawArrays", "GL_POINTS", 0, 2))  # 11: no vertex
    d0, d1, d2 = ex.draws
    assert d0.elements == (1, 2, 3) and d0.judged == 2 and d0.call == 4
    assert d0.scene.vertices.position.tolist() == [[1, 0, 0, 1], [2, 0, 0, 1], [3, 0, 0, 1]]
    assert d0.scene.vertices.normal.tolist() == [[0, 1, 0]] * 3
    assert d0.scene.vertices.color.tolist() == [[0.5, 0.5, 0.5, 1]] * 3
    assert d1.elements == (3, 0) and d1.scene.vertices.color.tolist() == [[1, 1, 1, 1], [1, 0, 0, 1]]
    assert not ex.queries[0].defined and value(ex, 9) == (0, 1, 0)
    assert d2.elements == () and len(d2.scene.vertices) == 0
    assert d1.provenance["glColorPointer"] == 6 and d1.provenance["GL_COLOR_ARRAY"] == 5


def test_an_undefined_current_colour_makes_the_draws_that_read_it_unjudged() -> None:
    arrays = (c("glEnableClientState", "GL_VERTEX_ARRAY"), c("glVertexPointer", 2, "GL_FLOAT", 0, ((0, 0),)),
              c("glEnableClientState", "GL_COLOR_ARRAY"), c("glColorPointer", 4, "GL_FLOAT", 0, (RED,)),
              c("glDrawArrays", "GL_POINTS", 0, 1), c("glDisableClientState", "GL_COLOR_ARRAY"))
    ex = run(*arrays, c("glDrawArrays", "GL_POINTS", 0, 1), c("glColor4f", 0, 1, 0, 1),
             c("glDrawArrays", "GL_POINTS", 0, 1))
    assert "GL_CURRENT_COLOR is undefined after glDrawArrays at call 4" in ex.draws[1].vertex_not_judged
    assert ex.draws[2].vertex_not_judged == "" and ex.draws[2].scene.vertices.color.tolist() == [list(GREEN)]
    # lit without colour material, the colour is not read: judged
    ex = run(c("glEnable", "GL_LIGHTING"), *arrays, c("glDrawArrays", "GL_POINTS", 0, 1))
    assert ex.draws[1].vertex_not_judged == ""


def test_array_errors_and_arrays_litmus_cannot_read() -> None:
    ex = run(c("glVertexPointer", 5, "GL_FLOAT", 0, ()), c("glVertexPointer", 3, "GL_BYTE", 0, ()),
             c("glColorPointer", 4, "GL_FLOAT", -4, ()), c("glNormalPointer", "GL_UNSIGNED_BYTE", 0, ()),
             c("glEnableClientState", "GL_FLOAT"),  # 0..4: errors
             c("glDrawArrays", "GL_POINTS", 0, -1), c("glDrawArrays", "0x0020", 0, 1),
             c("glDrawElements", "GL_POINTS", 1, "GL_FLOAT", (0,)),  # 5..7: errors, each still a draw command
             c("glEnableClientState", "GL_VERTEX_ARRAY"), c("glVertexPointer", 3, "GL_FLOAT", 0, ROWS3),
             c("glEnableClientState", "GL_NORMAL_ARRAY"), c("glNormalPointer", "GL_SHORT", 0, ROWS3),
             c("glDrawArrays", "GL_POINTS", 0, 4),  # 12: a GL_SHORT normal array: not modelled
             c("glDisableClientState", "GL_NORMAL_ARRAY"), c("glDrawArrays", "GL_POINTS", 2, 3),  # 14: 4 beyond
             c("glBegin", "GL_POINTS"), c("glDrawArrays", "GL_POINTS", 0, 1), c("glEnd"))  # 16: not a draw command
    assert errs(ex) == [(0, "GL_INVALID_VALUE"), (1, "GL_INVALID_ENUM"), (2, "GL_INVALID_VALUE"),
                        (3, "GL_INVALID_ENUM"), (4, "GL_INVALID_ENUM"), (5, "GL_INVALID_VALUE"),
                        (6, "GL_INVALID_ENUM"), (7, "GL_INVALID_ENUM"), (16, "GL_INVALID_OPERATION")]
    assert [d.ordinal for d in ex.draws] == [0, 1, 2, 3, 4, 5]
    assert [len(d.scene.vertices) for d in ex.draws[:3]] == [0, 0, 0]
    assert "GL_SHORT normal array" in ex.draws[3].vertex_not_judged
    assert "element 4 read outside the 4 rows" in ex.draws[4].pixel_not_judged
    assert ex.draws[5].call == 17 and ex.draws[5].elements is None


# ----------------------------------------------------------------------------------------------------------
# enables and modes


def test_capabilities_and_modes() -> None:
    ex = run(c("glEnable", "GL_NORMALIZE"), c("glEnable", "GL_RESCALE_NORMAL"), c("glShadeModel", "GL_FLAT"),
             c("glFrontFace", "GL_CW"), c("glEnable", "GL_CULL_FACE"), c("glCullFace", "GL_FRONT"),
             c("glEnable", "GL_LIGHT3"), c("glEnable", "0x4008"), c("glShadeModel", "GL_CW"),
             c("glFrontFace", "GL_FRONT"), c("glCullFace", "GL_CW"),  # 7..10: GL_INVALID_ENUM
             c("glEnable", "0x0B71"),  # 11: GL_DEPTH_TEST: pixels only (and the depth buffer was never cleared)
             *POINT, c("glDisable", "0x0B71"), *POINT, c("glEnable", "0x1234"), *POINT,
             c("glDisable", "0x1234"), *POINT)
    assert errs(ex) == [(k, "GL_INVALID_ENUM") for k in range(7, 11)]
    d = ex.draws[0]
    s = d.scene
    assert (s.normalize, s.rescale_normal, s.shade_model, s.front_face, d.cull) == (True, True, "flat", "cw", "front")
    assert [li.index for li in s.lights if li.enabled] == [3]
    assert d.pixel_not_judged == "GL_DEPTH_TEST enabled at call 11: no glClear of the depth buffer since the " \
        "stream's start (its contents are undefined)" and d.vertex_not_judged == "" and d.depth == "less"
    assert ex.draws[1].pixel_not_judged == "" and ex.draws[1].depth is None
    for draw in ex.draws[2:]:  # an unknown capability, once touched, makes every later draw unjudged
        assert "glEnable(0x1234) at call 19" in draw.vertex_not_judged and draw.pixel_not_judged


# ----------------------------------------------------------------------------------------------------------
# the depth buffer (depth: 4.1.6, 4.2)

DEPTH = c("glEnable", "GL_DEPTH_TEST")
CLEAR = c("glClear", "GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT")


def test_draws_under_the_depth_test_are_predictable_after_a_clear_to_one() -> None:
    ex = run(DEPTH, CLEAR, *POINT,  # 2..4: less, cleared: judged
             c("glDepthFunc", "GL_LEQUAL"), *POINT,  # 6..8
             c("glDepthFunc", "GL_GREATER"), *POINT,  # 10..12
             c("glDepthFunc", "GL_LESS"), c("glDepthMask", 0), *POINT,  # 15..17: not written
             c("glDepthMask", 1), c("glDepthRange", 0.0, 0.5), *POINT,  # 20..22
             c("glDepthRange", 0.0, 1.0), *POINT,  # 24..26: judged again
             c("glDisable", "GL_DEPTH_TEST"), *POINT)  # 28..30: no test
    assert [d.depth for d in ex.draws] == ["less", "lequal", "greater", "less", "less", "less", None]
    assert [d.pixel_not_judged == "" for d in ex.draws] == [True, True, False, False, False, True, True]
    assert ex.draws[2].pixel_not_judged == "GL_DEPTH_TEST enabled at call 0 with glDepthFunc(GL_GREATER) at call 9: " \
        "litmus predicts GL_LESS and GL_LEQUAL only"
    assert "glDepthMask(GL_FALSE) at call 14" in ex.draws[3].pixel_not_judged
    assert "glDepthRange(0, 0.5) at call 19: litmus predicts the default range [0, 1] only" in \
        ex.draws[4].pixel_not_judged
    assert all(d.vertex_not_judged == "" for d in ex.draws)
    assert ex.draws[0].provenance["GL_DEPTH_TEST"] == 0 and ex.draws[0].provenance["depth buffer"] == 1


def test_what_a_depth_clear_leaves_in_the_buffer() -> None:
    ex = run(DEPTH, *POINT,  # 1..3: never cleared
             c("glDepthMask", 0), CLEAR, c("glDepthMask", 1), *POINT,  # 4..8: a masked clear clears nothing
             c("glClearDepth", 0.5), CLEAR, *POINT,  # 9..12: cleared to 0.5
             c("glClearDepth", 7.0), CLEAR, *POINT,  # 13..16: clamped to 1: predictable
             c("glEnable", "0x0C11"), c("glClear", "GL_DEPTH_BUFFER_BIT"), c("glDisable", "0x0C11"),
             *POINT,  # 17..22: under the scissor test: part of the buffer
             c("glClearDepthf", 1.0), CLEAR, *POINT,  # 23..26: a value litmus does not model
             c("glClearDepth", 1.0), CLEAR, *POINT,  # 27..30
             c("glXSwapBuffers"), *POINT,  # 31..34: a frame boundary
             c("glClear", "GL_DEPTH_BUFFER_BIT"), *POINT)  # 35..38
    why = [d.pixel_not_judged for d in ex.draws]
    assert "no glClear of the depth buffer since the stream's start" in why[0]
    assert why[1] == why[0]
    assert "glClear at call 11 cleared the depth buffer to 0.5, not 1" in why[2]
    assert why[3] == ""
    assert why[4] == "GL_DEPTH_TEST enabled at call 0: glClear at call 21 cleared only the scissor box of the " \
        "depth buffer (GL_SCISSOR_TEST enabled at call 20)"
    assert "glClear at call 27 cleared the depth buffer to a value litmus does not know (glClearDepthf at call 26" \
        in why[5]
    assert why[6] == ""
    assert "no glClear of the depth buffer since glXSwapBuffers at call 36 ended the frame" in why[7]
    assert why[8] == ""
    assert [d.depth_epoch for d in ex.draws] == [0, 0, 1, 2, 3, 4, 5, 5, 6]
    assert [d.color_epoch for d in ex.draws] == [0, 1, 2, 3, 3, 4, 5, 6, 6]  # a masked depth clear clears colour
    assert ex.unmodelled == [(26, "glClearDepthf"), (36, "glXSwapBuffers")]


def test_depth_errors_queries_and_lists() -> None:
    ex = run(c("glDepthFunc", "GL_LIGHT0"), c("glClear", 0x4108), c("glClear", "GL_LIGHT1"),  # 0..2: errors
             c("glDepthRange", -1.0, 2.0), c("glClearDepth", -0.5), c("glDepthFunc", "GL_ALWAYS"),
             c("glDepthMask", 0), DEPTH,
             *(c("glGetFloatv", n) for n in ("GL_DEPTH_FUNC", "GL_DEPTH_RANGE", "GL_DEPTH_CLEAR_VALUE",
                                             "GL_DEPTH_WRITEMASK", "GL_DEPTH_TEST")),  # 8..12
             c("glNewList", 1, "GL_COMPILE"), c("glClear", "GL_DEPTH_BUFFER_BIT"), c("glEndList"),  # 13..15
             c("glDepthMask", 1), c("glDepthFunc", "GL_LESS"), c("glClearDepth", 1.0),
             *POINT,  # 16..21: the list is not run yet
             c("glCallList", 1), *POINT)  # 22..25
    assert errs(ex) == [(0, "GL_INVALID_ENUM"), (1, "GL_INVALID_VALUE"), (2, "GL_INVALID_VALUE")]
    assert [q.value for q in ex.queries] == [(0x0207,), (0.0, 1.0), (0.0,), (0.0,), (1.0,)]
    assert "since the stream's start" in ex.draws[0].pixel_not_judged and ex.draws[1].pixel_not_judged == ""
    assert ex.draws[1].depth_epoch == 1 and ex.draws[1].provenance["depth buffer"] == 22


# ----------------------------------------------------------------------------------------------------------
# display lists (5.4)


def test_compile_and_compile_and_execute() -> None:
    ex = run(c("glNewList", 1, "GL_COMPILE"), c("glColor4f", 1, 0, 0, 1), c("glPopMatrix"),  # 1, 2: recorded only
             c("glGetFloatv", "GL_CURRENT_COLOR"),  # 3: queries execute at once, and are not recorded
             c("glEndList"), c("glGetFloatv", "GL_CURRENT_COLOR"), E,  # 5: still white, 6: no error yet
             c("glCallList", 1), E, c("glGetFloatv", "GL_CURRENT_COLOR"),  # 8: the pop's underflow, now; 9: red
             c("glNewList", 1, "GL_COMPILE_AND_EXECUTE"), c("glColor4f", 0, 1, 0, 1),  # 11: executed at once
             c("glCallList", 1),  # 12: list 1 is still the old one until glEndList: red
             c("glGetFloatv", "GL_CURRENT_COLOR"), c("glEndList"),  # 13: red
             c("glColor4f", 0, 0, 0, 1), c("glCallList", 1), c("glGetFloatv", "GL_CURRENT_COLOR"))  # 17: green
    # the new list 1 is (green, glCallList(1)): it calls itself, green at every level, until the nesting limit
    assert value(ex, 3) == WHITE and value(ex, 5) == WHITE and error_at(ex, 6) == "GL_NO_ERROR"
    assert error_at(ex, 8) == "GL_STACK_UNDERFLOW" and value(ex, 9) == RED
    assert value(ex, 13) == RED and value(ex, 17) == GREEN
    # the pop's underflow, at each execution of the old list, with its place inside the list
    assert [(e.call, e.path) for e in ex.errors] == [(7, (7, 1)), (12, (12, 1))]


def test_list_errors_and_nesting() -> None:
    ex = run(c("glNewList", 0, "GL_COMPILE"), c("glNewList", 2, "GL_RENDER"), c("glEndList"),  # 0..2: errors
             c("glNewList", 2, "GL_COMPILE"), c("glNewList", 3, "GL_COMPILE"),  # 4: while compiling
             c("glTranslatef", 1, 0, 0), c("glCallList", 2), c("glEndList"),  # list 2 calls itself
             c("glCallList", 2), MV, c("glCallList", 99))  # 8: 64 levels of nesting, then ignored; 10: no list
    assert errs(ex) == [(0, "GL_INVALID_VALUE"), (1, "GL_INVALID_ENUM"), (2, "GL_INVALID_OPERATION"),
                        (4, "GL_INVALID_OPERATION")]
    assert matrix(value(ex, 9))[0, 3] == 64.0


def test_client_state_is_not_compiled_and_arrays_are_read_at_compile_time() -> None:
    ex = run(c("glNewList", 1, "GL_COMPILE"), c("glEnableClientState", "GL_VERTEX_ARRAY"),  # 1: executed at once
             c("glVertexPointer", 2, "GL_FLOAT", 0, ((0, 0), (1, 1))),  # 2: executed at once
             c("glDrawArrays", "GL_POINTS", 0, 2),  # 3: recorded with the arrays as they are now
             c("glBegin", "GL_POINTS"), c("glVertex2f", 5, 5), c("glEnd"), c("glEndList"),
             c("glVertexPointer", 2, "GL_FLOAT", 0, ((7, 7), (8, 8))), c("glDisableClientState", "GL_VERTEX_ARRAY"),
             c("glCallList", 1), c("glDrawArrays", "GL_POINTS", 0, 2))
    d0, d1, d2 = ex.draws  # nothing drew while compiling
    assert (d0.ordinal, d0.call, d0.path) == (0, 10, (10, 0))
    assert d0.scene.vertices.position[:, :2].tolist() == [[0, 0], [1, 1]]
    assert (d1.call, d1.path, d1.scene.vertices.position[:, :2].tolist()) == (10, (10, 3), [[5, 5]])
    assert (d2.call, len(d2.scene.vertices)) == (11, 0)  # the vertex array is disabled now


# ----------------------------------------------------------------------------------------------------------
# errors (2.5) and queries (6.1)


def test_glGetError_returns_the_first_error_and_a_multi_flag_GL_the_others() -> None:
    ex = run(c("glPopMatrix"), c("glEnable", "0x4008"), c("glPopMatrix"), E, E, E)
    # one flag (Mesa): STACK_UNDERFLOW, then nothing; several flag-code pairs: either code, then the other
    both = ("GL_STACK_UNDERFLOW", "GL_INVALID_ENUM")
    assert [(ERROR_NAMES[int(q.value[0])], q.pending) for q in ex.queries] == [
        ("GL_STACK_UNDERFLOW", both), ("GL_NO_ERROR", both), ("GL_NO_ERROR", ())]
    assert errs(ex) == [(0, "GL_STACK_UNDERFLOW"), (1, "GL_INVALID_ENUM"), (2, "GL_STACK_UNDERFLOW")]
    assert all("(2.11.2)" in e.why or "(2.14.2)" in e.why for e in ex.errors)


def test_an_unmodelled_call_makes_the_next_glGetError_undefined() -> None:
    ex = run(c("glFooBar", 1), E, E, c("glGetFloatv", "0x0B25"), E)  # GL_LINE_STIPPLE_PATTERN: a query litmus does
    # not model
    assert [q.defined for q in ex.queries] == [False, True, False, False]
    assert ex.unmodelled == [(0, "glFooBar")]


def test_modelled_float_queries() -> None:
    ex = run(c("glEnable", "GL_LIGHTING"), c("glColorMaterial", "GL_BACK", "GL_SPECULAR"), c("glViewport", 1, 2, 3, 4),
             *[c("glGetFloatv", n) for n in ("GL_LIGHTING", "GL_COLOR_MATERIAL", "GL_COLOR_MATERIAL_FACE",
                                             "GL_COLOR_MATERIAL_PARAMETER", "GL_VIEWPORT", "GL_MAX_LIGHTS",
                                             "GL_SHADE_MODEL", "GL_LIGHT0", "GL_MAX_PROJECTION_STACK_DEPTH")],
             viewport=(0, 0, 16, 16))
    assert [q.value for q in ex.queries] == [(1,), (0,), (0x0405,), (0x1202,), (1, 2, 3, 4), (8,), (0x1D01,), (0,),
                                             (2,)]
    assert execute(CallStream((c("glGetFloatv", "GL_VIEWPORT"),)), viewport=(0, 0, 16, 16)).queries[0].value == (
        0, 0, 16, 16)


# ----------------------------------------------------------------------------------------------------------
# unmodelled calls


def test_unmodelled_calls_mark_what_they_may_affect() -> None:
    ex = run(c("glClearStencil", 0), c("glXSwapBuffers"), *POINT,  # 2..4: harmless: judged
             c("glLineWidth", 2.0), *POINT,  # 6..8: a line width does not reach points
             c("glBegin", "GL_LINES"), c("glVertex2f", 0, 0), c("glVertex2f", 1, 0), c("glEnd"),  # 9..12: lines: yes
             c("glLineWidth", 1.0), c("glBegin", "GL_LINES"), c("glVertex2f", 0, 0), c("glVertex2f", 1, 0),
             c("glEnd"),  # 13..17: back to the default
             c("glColorMask", 0, 1, 1, 1), *POINT,  # 18..21: pixels
             c("glBlendFunc", 1, 1), *POINT,  # 22..25: only while GL_BLEND is enabled
             c("glSecondaryColor3f", 1, 0, 0), *POINT)  # 26..29: vertices and pixels, from now on
    judged = [(d.vertex_not_judged == "", d.pixel_not_judged == "") for d in ex.draws]
    assert judged == [(True, True), (True, True), (True, False), (True, True), (True, False), (True, False),
                      (False, False)]
    assert ex.draws[2].pixel_not_judged == "glLineWidth at call 5 applies to lines"
    assert ex.draws[6].vertex_not_judged.startswith("glSecondaryColor3f at call 26: litmus does not model it")
    assert [name for _, name in ex.unmodelled] == ["glClearStencil", "glXSwapBuffers", "glLineWidth", "glLineWidth",
                                                   "glColorMask", "glBlendFunc", "glSecondaryColor3f"]


# ----------------------------------------------------------------------------------------------------------
# shade_draw, scene_stream


def test_shade_draw_lights_each_segment_under_its_material() -> None:
    ex = run(c("glEnable", "GL_LIGHTING"), c("glEnable", "GL_LIGHT0"), c("glBegin", "GL_POINTS"),
             c("glVertex3f", 0, 0, 0), c("glMaterialfv", "GL_FRONT_AND_BACK", "GL_DIFFUSE", (0.5, 0, 0, 1)),
             c("glVertex3f", 0, 0, 0), c("glEnd"))
    (draw,) = ex.draws
    got = shade_draw(draw, terms=True).front.primary
    # light 0 white from +z, normal +z, ambient 0.2 * 0.2: 0.04 + diffuse; vertex 0: 0.8, vertex 1: (0.5, 0, 0)
    assert np.allclose(got, [[0.84, 0.84, 0.84, 1], [0.54, 0.04, 0.04, 1]])
    one = Scene(lights=(Light(index=0),), primitive="points", vertices=Vertices([[0, 0, 0, 1]]),
                material=Materials(Material(diffuse=(0.5, 0, 0, 1)), Material(diffuse=(0.5, 0, 0, 1))))
    assert np.array_equal(got[1:], shade(one).front.primary)


def test_a_draw_variant_replaces_the_vertices_drawn_and_the_material_held() -> None:
    stream = CallStream((c("glEnable", "GL_LIGHTING"), c("glEnable", "GL_LIGHT0"), c("glBegin", "GL_POINTS"),
                         c("glVertex3f", 0, 0, 0), c("glVertex3f", 1, 0, 0), c("glEnd")))
    (gl,) = execute(stream).draws
    assert len(gl.scene.vertices) == 2
    calls = []

    def last_twice(primitive: str, n: int, from_list: bool) -> list[int]:
        calls.append((primitive, n, from_list))
        return [n - 1, n - 1, 0]

    (drawn,) = execute(stream, variant=DrawVariant(draws=last_twice)).draws
    assert calls == [("points", 2, False)]
    assert drawn.scene.vertices.position[:, 0].tolist() == [1.0, 1.0, 0.0]
    # the material held replaces an array draw's (its properties colour material does not track); a glBegin/glEnd
    # draw keeps the material its vertices were given
    held = DrawVariant(materials={0: {("front", "diffuse"): (0.5, 0.0, 0.0, 1.0)}})
    (same,) = execute(stream, variant=held).draws
    assert np.array_equal(shade_draw(same).front.primary, shade_draw(gl).front.primary)
    array = CallStream((c("glEnable", "GL_LIGHTING"), c("glEnable", "GL_LIGHT0"),
                        c("glEnableClientState", "GL_VERTEX_ARRAY"), c("glVertexPointer", 2, "GL_FLOAT", 0, ((0, 0),)),
                        c("glDrawArrays", "GL_POINTS", 0, 1)))
    (plain,) = execute(array).draws
    (reddened,) = execute(array, variant=held).draws
    # light 0 white from +z, normal +z, ambient 0.2 * 0.2: 0.04 + diffuse (0.8 grey, or the held (0.5, 0, 0))
    assert np.allclose(shade_draw(plain).front.primary, [[0.84, 0.84, 0.84, 1]])
    assert np.allclose(shade_draw(reddened).front.primary, [[0.54, 0.04, 0.04, 1]])


def test_scene_stream_names_enums_and_gives_arrays_as_rows() -> None:
    scene = Scene(lights=(Light(index=9, spot_cutoff=45.0),), primitive="points",
                  vertices=Vertices([[0, 1, 2, 1], [3, 4, 5, 1]]))
    stream = scene_stream(scene)
    assert Call("glLightf", ("GL_LIGHT0 + 9", "GL_SPOT_CUTOFF", 45.0)) in stream.calls
    (pointer,) = [c for c in stream.calls if c.name == "glVertexPointer"]
    assert pointer.args[3] == ((0, 1, 2, 1), (3, 4, 5, 1))
    assert read_stream(write_stream(stream)) == stream


# ----------------------------------------------------------------------------------------------------------
# against Mesa (OSMesa, llvmpipe), in a child process: queries, errors and feedback colours

MESA_RUNNER = r'''
"""Run call streams on OSMesa, each from a fresh context; print every query's result (and, for a stream with
meta "feedback", the colours of the points it fed back) as JSON."""
import ctypes, json, math, os, sys
os.environ["PYOPENGL_PLATFORM"] = "osmesa"
os.environ.setdefault("GALLIUM_DRIVER", "llvmpipe")
import numpy as np
import OpenGL
OpenGL.ERROR_CHECKING = False
from OpenGL import arrays, osmesa
from OpenGL.raw.GL.VERSION import GL_1_0 as g0, GL_1_1 as g1
from oracle.calls import SIGNATURES, enum_value, read_stream

INDEX_TYPES = {0x1401: ctypes.c_ubyte, 0x1403: ctypes.c_ushort, 0x1405: ctypes.c_uint}


def arg(call, kind, a, keep):
    if kind == "enum":
        return enum_value(a)
    if kind == "intenum":
        return enum_value(a) if isinstance(a, str) else int(a)
    if kind == "int":
        return int(a)
    if kind == "float":
        return float(a)
    if kind == "array":
        data = np.ascontiguousarray(np.asarray(a, dtype=np.float32).reshape(-1))
        keep.append(data)
        return ctypes.c_void_p(data.ctypes.data)
    if kind == "indices":
        arr = (INDEX_TYPES.get(enum_value(call.args[2]), ctypes.c_uint) * max(len(a), 1))(*a)
        keep.append(arr)
        return ctypes.cast(arr, ctypes.c_void_p)
    ctype = ctypes.c_int if call.name.endswith("iv") else ctypes.c_double if call.name.endswith("d") else ctypes.c_float
    arr = (ctype * len(a))(*(int(x) if ctype is ctypes.c_int else x for x in a))
    keep.append(arr)
    return arr


def run(stream):
    ctx = osmesa.OSMesaCreateContextExt(osmesa.OSMESA_RGBA, 24, 0, 0, None)
    buf = arrays.GLubyteArray.zeros((16, 16, 4))
    assert osmesa.OSMesaMakeCurrent(ctx, buf, 0x1401, 16, 16)
    keep, out = [], {"queries": [], "feedback": []}
    fb = (ctypes.c_float * 4096)()
    if stream.meta.get("feedback"):
        g0.glFeedbackBuffer(4096, 0x0602, fb)  # GL_3D_COLOR
        g0.glRenderMode(0x1C01)  # GL_FEEDBACK
    for k, call in enumerate(stream.calls):
        fn = getattr(g0, call.name, None) or getattr(g1, call.name)
        if call.name == "glGetError":
            out["queries"].append([int(fn())])
        elif call.name.startswith("glGet"):
            res = (ctypes.c_float * 16)(*([math.nan] * 16))
            fn(*(enum_value(a) for a in call.args), res)
            out["queries"].append(list(res))
        else:
            fn(*(arg(call, kind, a, keep) for kind, a in zip(SIGNATURES[call.name], call.args)))
    if stream.meta.get("feedback"):
        n, i = int(g0.glRenderMode(0x1C00)), 0
        while i < n:
            assert fb[i] == 0x0701, fb[i]  # GL_POINT_TOKEN, then x, y, z, r, g, b, a
            out["feedback"].append(list(fb[i + 4:i + 8]))
            i += 8
    osmesa.OSMesaDestroyContext(ctx)
    return out


json.dump([run(read_stream(text)) for text in json.load(sys.stdin)], sys.stdout)
'''


def on_mesa(streams: list[CallStream]) -> list[dict]:
    proc = subprocess.run([sys.executable, "-c", MESA_RUNNER], input=json.dumps([write_stream(s) for s in streams]),
                          capture_output=True, text=True, cwd=ROOT, timeout=120,
                          env={**os.environ, "PYTHONPATH": str(ROOT)})
    assert proc.returncode == 0, f"the OSMesa runner failed ({proc.returncode}):\n{proc.stderr[-3000:]}"
    return json.loads(proc.stdout)


class Stream:
    """A stream under construction; ``differs`` adds a query where Mesa is known to disagree, and why."""

    def __init__(self, name: str):
        self.name, self.calls, self.known = name, [], {}

    def add(self, *calls: Call) -> Stream:
        self.calls += calls
        return self

    def differs(self, query: Call, why: str) -> Stream:
        self.known[len(self.calls)] = why
        self.calls.append(query)
        return self

    def stream(self) -> CallStream:
        return CallStream(tuple(self.calls), name=self.name)


def mesa_query_streams() -> list[Stream]:
    light3 = "GL_LIGHT3"
    return [
        Stream("matrices and stacks").add(
            *[c("glPushMatrix")] * 31, c("glGetFloatv", "GL_MODELVIEW_STACK_DEPTH"), c("glPushMatrix"), E,
            c("glMatrixMode", "GL_PROJECTION"), c("glGetFloatv", "GL_MATRIX_MODE"), c("glPushMatrix"),
            c("glFrustum", -1, 1, -1, 1, 1, 10), c("glGetFloatv", "GL_PROJECTION_MATRIX"), c("glPopMatrix"),
            c("glOrtho", -2, 2, -1, 3, -1, 5), c("glGetFloatv", "GL_PROJECTION_MATRIX"), c("glPopMatrix"), E,
            c("glFrustum", -1, 1, -1, 1, 0, 10), E, c("glOrtho", 1, 1, -1, 1, 0, 10), E,
            c("glMatrixMode", "GL_MODELVIEW"), c("glTranslatef", 1, 2, 3), c("glRotatef", 90, 0, 0, 1),
            c("glScalef", 2, 2, 2), MV, c("glMultMatrixf", (1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 5, 0, 0, 1)), MV,
            c("glLoadMatrixd", (2, 0, 0, 0, 0, 3, 0, 0, 0, 0, 4, 0, 0, 0, 0, 1)), MV, c("glRotated", 30, 1, 2, 3), MV,
            c("glLoadIdentity"), c("glRotatef", 30, 1e-5, 1e-5, 1e-5)).differs(
            MV, "Mesa leaves the matrix as it is for an axis off the coordinate axes shorter than 1e-4; GL 2.1 "
                "2.11.2 normalises any non-zero axis").add(
            c("glMatrixMode", "0x1703"), E, c("glViewport", 1, 2, -3, 4), E, c("glViewport", 1, 2, 3, 4),
            c("glGetFloatv", "GL_VIEWPORT"), c("glGetFloatv", "GL_MAX_LIGHTS")),
        Stream("lights and ranges").add(
            c("glTranslatef", 1, 2, 3), c("glRotatef", 90, 0, 0, 1), c("glScalef", 2, 2, 2),
            c("glLightfv", "GL_LIGHT2", "GL_POSITION", (1, 0, 0, 1)), c("glLightfv", "GL_LIGHT2", "GL_SPOT_DIRECTION",
                                                                         (1, 0, 0)),
            c("glGetLightfv", "GL_LIGHT2", "GL_POSITION"), c("glGetLightfv", "GL_LIGHT2", "GL_SPOT_DIRECTION"),
            c("glGetLightfv", "GL_LIGHT0", "GL_DIFFUSE"), c("glGetLightfv", light3, "GL_SPECULAR"),
            c("glGetLightfv", "0x4008", "GL_DIFFUSE"), E, c("glGetLightfv", light3, "GL_SHININESS"), E,
            c("glLightf", light3, "GL_SPOT_CUTOFF", 90.5), E, c("glLightf", light3, "GL_SPOT_EXPONENT", -1), E,
            c("glLightf", light3, "GL_QUADRATIC_ATTENUATION", -0.1), E, c("glLightf", light3, "GL_SPOT_CUTOFF", 180),
            E, c("glLightf", light3, "GL_SPOT_EXPONENT", 128), c("glGetLightfv", light3, "GL_SPOT_EXPONENT"),
            c("glMaterialf", "GL_FRONT", "GL_SHININESS", 128.5), E, c("glMaterialf", "0x0406", "GL_SHININESS", 1), E,
            c("glLightModeli", "GL_LIGHT_MODEL_COLOR_CONTROL", "GL_SEPARATE_SPECULAR_COLOR"),
            c("glGetFloatv", "GL_LIGHT_MODEL_COLOR_CONTROL"), c("glLightModeli", "GL_LIGHT_MODEL_COLOR_CONTROL", 5), E,
            c("glLightModeli", "GL_LIGHT_MODEL_TWO_SIDE", 2), c("glGetFloatv", "GL_LIGHT_MODEL_TWO_SIDE"),
            c("glEnable", "0x4008"), E, c("glEnable", "GL_LIGHT7"), c("glGetFloatv", "GL_LIGHT7"),
            c("glShadeModel", "GL_FLAT"), c("glGetFloatv", "GL_SHADE_MODEL"), c("glShadeModel", "GL_FRONT"), E,
            c("glCullFace", "GL_FRONT"), c("glGetFloatv", "GL_CULL_FACE_MODE"), c("glFrontFace", "GL_CW"),
            c("glGetFloatv", "GL_FRONT_FACE"), c("glFrontFace", "GL_FRONT"), E,
            c("glColorMaterial", "GL_BACK", "GL_SPECULAR"), c("glGetFloatv", "GL_COLOR_MATERIAL_FACE"),
            c("glGetFloatv", "GL_COLOR_MATERIAL_PARAMETER"), c("glColorMaterial", "GL_BACK", "GL_SHININESS"), E),
        Stream("conversions").add(
            c("glColor4ub", 255, 128, 0, 64), c("glGetFloatv", "GL_CURRENT_COLOR"), c("glColor3ub", 1, 2, 3),
            c("glGetFloatv", "GL_CURRENT_COLOR"), c("glColor3f", 0.25, 0.5, 2.0), c("glGetFloatv", "GL_CURRENT_COLOR"),
            c("glLightiv", "GL_LIGHT1", "GL_DIFFUSE", (2147483647, 1073741824, 0, -2147483648)),
            c("glGetLightfv", "GL_LIGHT1", "GL_DIFFUSE"), c("glLightiv", "GL_LIGHT1", "GL_POSITION", (1, 2, 3, 0)),
            c("glGetLightfv", "GL_LIGHT1", "GL_POSITION"), c("glLighti", "GL_LIGHT1", "GL_SPOT_CUTOFF", 45),
            c("glGetLightfv", "GL_LIGHT1", "GL_SPOT_CUTOFF"),
            c("glMaterialiv", "GL_BACK", "GL_EMISSION", (1073741823, 0, 0, 2147483647)),
            c("glGetMaterialfv", "GL_BACK", "GL_EMISSION"), c("glMateriali", "GL_BACK", "GL_SHININESS", 7),
            c("glGetMaterialfv", "GL_BACK", "GL_SHININESS"),
            c("glLightModeliv", "GL_LIGHT_MODEL_AMBIENT", (0, 2147483647, 0, 2147483647)),
            c("glGetFloatv", "GL_LIGHT_MODEL_AMBIENT"), c("glNormal3f", 1, 2, 3), c("glGetFloatv", "GL_CURRENT_NORMAL"),
            c("glGetMaterialfv", "GL_FRONT", "GL_COLOR_INDEXES"), E),
        Stream("colour material").add(
            c("glColorMaterial", "GL_FRONT", "GL_DIFFUSE"), c("glEnable", "GL_COLOR_MATERIAL"),
            c("glGetMaterialfv", "GL_FRONT", "GL_DIFFUSE"), c("glColor4f", 1, 0, 0, 1),
            c("glGetMaterialfv", "GL_FRONT", "GL_DIFFUSE"), c("glMaterialfv", "GL_FRONT", "GL_DIFFUSE", (0, 0, 1, 1)),
            c("glGetMaterialfv", "GL_FRONT", "GL_DIFFUSE"),
            c("glMaterialfv", "GL_FRONT_AND_BACK", "GL_DIFFUSE", (0, 1, 0, 1)),
            c("glGetMaterialfv", "GL_BACK", "GL_DIFFUSE"), c("glGetMaterialfv", "GL_FRONT", "GL_DIFFUSE"),
            c("glColorMaterial", "GL_FRONT", "GL_AMBIENT"), c("glGetMaterialfv", "GL_FRONT", "GL_AMBIENT"),
            c("glGetMaterialfv", "GL_FRONT", "GL_DIFFUSE"), c("glColor4f", 0, 0, 1, 1),
            c("glGetMaterialfv", "GL_FRONT", "GL_AMBIENT"), c("glGetMaterialfv", "GL_FRONT", "GL_DIFFUSE"),
            c("glDisable", "GL_COLOR_MATERIAL"), c("glColor4f", 1, 1, 0, 1),
            c("glGetMaterialfv", "GL_FRONT", "GL_AMBIENT"),
            c("glGetMaterialfv", "GL_FRONT_AND_BACK", "GL_AMBIENT"), E),
        Stream("colour material switch").add(
            c("glColorMaterial", "GL_FRONT", "GL_DIFFUSE"), c("glEnable", "GL_COLOR_MATERIAL"),
            c("glColor4f", 1, 0, 0, 1), c("glColorMaterial", "GL_FRONT", "GL_AMBIENT")).differs(
            c("glGetMaterialfv", "GL_FRONT", "GL_DIFFUSE"),
            "known deviation color_material_switch_alternates (docs/mesa-findings.md 3): the glColor pending when "
            "glColorMaterial switches lands in the newly tracked property only").add(
            c("glGetMaterialfv", "GL_FRONT", "GL_AMBIENT")),
        Stream("begin/end and display lists").add(
            c("glBegin", "GL_POINTS"), c("glGetLightfv", "GL_LIGHT0", "GL_DIFFUSE"), c("glMatrixMode", "GL_PROJECTION"),
            c("glEnd"), E, c("glGetFloatv", "GL_MATRIX_MODE"), c("glEnd"), E, c("glBegin", "0x0020"), E, c("glEnd"),
            E, c("glPopMatrix"), c("glPushMatrix"), c("glPopMatrix"), c("glPopMatrix"), E, E,
            c("glNewList", 5, "GL_COMPILE"), c("glPopMatrix"), c("glDrawArrays", "GL_POINTS", 0, -2),
            c("glGetFloatv", "GL_CURRENT_COLOR"), c("glEndList"), E, c("glCallList", 5), E, E,
            c("glNewList", 1, "GL_COMPILE"), c("glTranslatef", 1, 0, 0), c("glCallList", 1), c("glEndList"),
            c("glCallList", 1), MV, c("glNewList", 2, "GL_COMPILE"), c("glColor4f", 1, 0, 0, 1), c("glEndList"),
            c("glNewList", 2, "GL_COMPILE_AND_EXECUTE"), c("glColor4f", 0, 1, 0, 1), c("glCallList", 2),
            c("glGetFloatv", "GL_CURRENT_COLOR"), c("glColor4f", 0, 0, 1, 1), c("glEndList"),
            c("glColor4f", 0, 0, 0, 1),
            c("glCallList", 2), c("glGetFloatv", "GL_CURRENT_COLOR"), c("glNewList", 0, "GL_COMPILE"), E,
            c("glNewList", 3, "GL_RENDER"), E, c("glEndList"), E, c("glNewList", 3, "GL_COMPILE"),
            c("glNewList", 4, "GL_COMPILE"), E, c("glEndList"), c("glDrawArrays", "GL_POINTS", 0, -1), E,
            c("glDrawArrays", "0x0020", 0, 1), E, c("glDrawElements", "GL_POINTS", 1, "GL_FLOAT", (0,)), E,
            c("glVertexPointer", 5, "GL_FLOAT", 0, ((0, 0),)), E, c("glEnableClientState", "GL_FLOAT"), E),
        Stream("single-valued forms").add(c("glLightf", "GL_LIGHT0", "GL_POSITION", 1.0)).differs(
            E, "Mesa accepts a vector parameter through glLight{if} (GL 2.1 2.14.2 takes single-valued ones only)"
        ).differs(c("glGetLightfv", "GL_LIGHT0", "GL_POSITION"), "and stores (1, 0, 0, 0)").add(
            c("glLightModelf", "GL_LIGHT_MODEL_AMBIENT", 0.5)).differs(
            E, "Mesa accepts GL_LIGHT_MODEL_AMBIENT through glLightModelf").add(
            c("glMaterialf", "GL_FRONT", "GL_AMBIENT", 0.5)).differs(
            E, "Mesa accepts GL_AMBIENT through glMaterialf, and reads 3 floats past the one given"),
        Stream("a GL 3.2 primitive").add(c("glBegin", "0x000A")).differs(
            E, "Mesa takes 0x000A, GL_LINES_ADJACENCY (GL 3.2), which GL 2.1 2.6.1 does not have").add(
            c("glEnd"), E),
    ]


def test_queries_and_errors_agree_with_mesa() -> None:
    streams = mesa_query_streams()
    results = on_mesa([s.stream() for s in streams])
    compared, disagreements = 0, {}
    for spec, result in zip(streams, results, strict=True):
        ex = execute(spec.stream(), viewport=(0, 0, 16, 16), max_projection_depth=32, max_texture_depth=10)
        assert len(ex.queries) == len(result["queries"])
        for q, got in zip(ex.queries, result["queries"], strict=True):
            if not q.defined:
                continue
            compared += 1
            if q.name == "glGetError":
                agree = got[0] == int(q.value[0])
            else:  # the values GL writes, and nothing beyond them
                n = len(q.value)
                agree = np.allclose(got[:n], q.value, rtol=1e-6, atol=1e-6) and (n == 16 or np.isnan(got[n]))
            if not agree:
                disagreements[(spec.name, q.call)] = (str(spec.calls[q.call]), q.value, got[:len(q.value) or 1])
    expected = {(s.name, k) for s in streams for k in s.known}
    assert set(disagreements) == expected, {k: v for k, v in disagreements.items() if k not in expected}
    assert compared >= 90  # every defined query of the streams above


def test_feedback_colours_agree_with_mesa() -> None:
    # points inside the view volume, so each vertex is fed back once, in order: glBegin/glEnd with glMaterial
    # between vertices (segments), colour material per vertex, glDrawElements and glDrawArrays
    calls = (c("glEnable", "GL_LIGHTING"), c("glEnable", "GL_LIGHT0"), c("glLightfv", "GL_LIGHT0", "GL_POSITION",
                                                                         (0.3, 0.2, 1, 0)),
             c("glBegin", "GL_POINTS"), c("glNormal3f", 0, 0, 1), c("glVertex3f", 0, 0, 0),
             c("glMaterialfv", "GL_FRONT", "GL_DIFFUSE", (1, 0, 0, 1)), c("glVertex3f", 0.1, 0, 0),
             c("glNormal3f", 0.6, 0, 0.8), c("glVertex3f", 0.2, 0, 0),
             c("glMaterialfv", "GL_FRONT", "GL_EMISSION", (0, 0.2, 0, 1)), c("glVertex2f", 0.3, 0.1), c("glEnd"),
             c("glColorMaterial", "GL_FRONT", "GL_AMBIENT_AND_DIFFUSE"), c("glEnable", "GL_COLOR_MATERIAL"),
             c("glBegin", "GL_POINTS"), c("glColor3f", 0, 0, 1), c("glVertex3f", 0, 0.5, 0),
             c("glMaterialfv", "GL_FRONT", "GL_DIFFUSE", (1, 1, 1, 1)),  # tracked: no effect
             c("glColor3f", 0, 1, 1), c("glVertex3f", 0, 0.6, 0), c("glMaterialfv", "GL_FRONT", "GL_SPECULAR", WHITE),
             c("glMaterialf", "GL_FRONT", "GL_SHININESS", 10), c("glVertex3f", 0, 0.7, 0), c("glEnd"),
             c("glEnableClientState", "GL_VERTEX_ARRAY"),
             c("glVertexPointer", 2, "GL_FLOAT", 0, ((0.5, 0.5), (0.6, 0.6), (0.7, 0.7))),
             c("glEnableClientState", "GL_COLOR_ARRAY"), c("glColorPointer", 3, "GL_FLOAT", 0, ((1, 0, 0), (0, 1, 0),
                                                                                                (0, 0, 1))),
             c("glDrawElements", "GL_POINTS", 3, "GL_UNSIGNED_BYTE", (2, 0, 1)),
             c("glDisableClientState", "GL_COLOR_ARRAY"), c("glColor4f", 0.5, 0.5, 0.5, 1),
             c("glDrawArrays", "GL_POINTS", 1, 2))
    stream = CallStream(calls, meta={"feedback": True})
    ex = execute(stream)
    assert [[(s.start, s.stop) for s in d.segments] for d in ex.draws] == [[(0, 1), (1, 3), (3, 4)], [(0, 2), (2, 3)],
                                                                          [(0, 3)], [(0, 2)]]
    assert all(d.vertex_not_judged == "" for d in ex.draws)
    ours = np.concatenate([shade_draw(d).front.primary for d in ex.draws])
    mesa = np.asarray(on_mesa([stream])[0]["feedback"])
    assert mesa.shape == ours.shape and np.allclose(mesa, ours, atol=1e-5)


def test_error_names_are_the_spec_values() -> None:
    assert ERROR_CODES["GL_INVALID_ENUM"] == 0x0500 and ERROR_CODES["GL_STACK_UNDERFLOW"] == 0x0504


def test_values_a_scene_cannot_hold_make_the_draws_that_read_them_unjudged() -> None:
    # a NaN colour (2.1.1: unspecified), a vertex with w = 0, a light beyond the oracle's 8
    ex = run(c("glColor4f", float("nan"), 0, 0, 1), *POINT, c("glEnable", "GL_LIGHTING"), *POINT,
             c("glBegin", "GL_POINTS"), c("glVertex4f", 1, 0, 0, 0), c("glEnd"),
             c("glEnable", "0x4009"), *POINT, max_lights=10)
    unlit, lit, w0, light9 = ex.draws
    assert "the colour of vertex 0: a non-finite value, set at call 0" in unlit.vertex_not_judged
    assert lit.vertex_not_judged == ""  # lit, without colour material: the colour is not read
    assert "w = 0" in w0.vertex_not_judged and w0.scene.vertices.position.tolist() == [[1, 0, 0, 1]]
    assert "GL_LIGHT9 is enabled" in light9.vertex_not_judged and "GL_LIGHT9" in light9.pixel_not_judged
    assert all(li.index < 8 for li in light9.scene.lights)
