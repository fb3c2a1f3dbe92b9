"""Pixels under the depth test, judged against real Mesa (osmesa-llvmpipe) through the calls probe: a lit sphere
of triangle strips (front and back faces overlap everywhere), two overlapping quads drawn in either order, depth
and colour clears between draws; what the state machine says of the depth state (depth) and what Mesa
says of the same calls (their errors and queries); the frame prediction's rules on hand-made frames.

The calls probe's framebuffer objects carry a 24-bit depth renderbuffer (conformance/backends/desktop/glrun.py): without
one, GL 2.1 4.1.6 says "it is as if the depth test always passes", and Mesa would draw in call order.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence

import numpy as np
import pytest

from conformance.backends import open_backend, run_probe
from conformance.verdict.scene import expected_image
from conformance.verdict.stream import _frame_draw, judge_stream, judge_stream_pixels
from conformance.vocabulary import STREAM_PROBE, Status
from oracle.calls import Call, CallStream, call
from oracle.examples import sphere as sphere_vertices
from oracle.glstate import execute
from oracle.raster import DEPTH_MARGIN, FrameDraw, predict_frame, predict_pixels
from oracle.scene import Scene

SIZE = 128
CLEAR = call("glClear", "GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT")


@pytest.fixture(scope="module")
def mesa():
    with open_backend("osmesa-llvmpipe", timeout_s=60) as backend:
        yield backend


def probe(backend, calls: Sequence[Call], size: int = SIZE):
    stream = CallStream(tuple(calls))
    execution = execute(stream, viewport=(0, 0, size, size))
    result = run_probe(backend, STREAM_PROBE, [stream], size=(size, size))[0]
    assert result.status == "ok" and result.image is not None, result.detail
    return stream, execution, result


# ----------------------------------------------------------------------------------------------------------
# streams


def setup(*, lit: bool = True, frustum: bool = True) -> list[Call]:
    out = [call("glViewport", 0, 0, SIZE, SIZE)]
    if frustum:
        out += [call("glMatrixMode", "GL_PROJECTION"), call("glFrustum", -1.0, 1.0, -1.0, 1.0, 3.0, 10.0),
                call("glMatrixMode", "GL_MODELVIEW")]
    if lit:
        out += [call("glEnable", "GL_LIGHTING"), call("glEnable", "GL_LIGHT0"),
                call("glLightfv", "GL_LIGHT0", "GL_POSITION", (1.0, 1.0, 1.0, 0.0)),
                call("glMaterialfv", "GL_FRONT", "GL_DIFFUSE", (0.1, 0.5, 0.8, 1.0)),
                call("glMaterialfv", "GL_FRONT", "GL_SPECULAR", (1.0, 1.0, 1.0, 1.0)),
                call("glMaterialf", "GL_FRONT", "GL_SHININESS", 20.0)]
    return out


def sphere(slices: int = 24, stacks: int = 16, radius: float = 1.0) -> list[Call]:
    """movelight.c's sphere: a triangle strip between each two latitude rings, normals the directions."""
    out = []
    for i in range(stacks):
        a0, a1 = math.pi * (i / stacks - 0.5), math.pi * ((i + 1) / stacks - 0.5)
        out.append(call("glBegin", "GL_TRIANGLE_STRIP"))
        for j in range(slices + 1):
            b = 2.0 * math.pi * j / slices
            for a in (a1, a0):
                n = (math.cos(a) * math.cos(b), math.sin(a), math.cos(a) * math.sin(b))
                out += [call("glNormal3f", *n), call("glVertex3f", *(radius * x for x in n))]
        out.append(call("glEnd"))
    return out


def sphere_stream(*depth_state: Call) -> list[Call]:
    return [*setup(), call("glEnable", "GL_DEPTH_TEST"), *depth_state, CLEAR, call("glTranslatef", 0.0, 0.0, -5.0),
            call("glRotatef", 20.0, 1.0, 0.0, 0.0), *sphere()]


def quad(x0: float, x1: float, z: float, color: tuple[float, float, float]) -> list[Call]:
    """An unlit square from x0 to x1 (y from -0.6 to 0.6) at depth z, identity matrices: window z = (z + 1) / 2."""
    return [call("glColor3f", *color), call("glBegin", "GL_QUADS"),
            *(call("glVertex3f", x, y, z) for x, y in ((x0, -0.6), (x1, -0.6), (x1, 0.6), (x0, 0.6))), call("glEnd")]


RED, GREEN = (1.0, 0.0, 0.0), (0.0, 1.0, 0.0)
FAR = quad(-0.8, 0.3, 0.5, RED)
NEAR = quad(-0.3, 0.8, -0.5, GREEN)


def to_px(ndc: float) -> int:
    return int((ndc + 1.0) / 2.0 * SIZE)


def overlap_pixels() -> tuple[slice, slice]:
    """Pixel rows and columns inside both squares (x in (-0.3, 0.3), y in (-0.6, 0.6) in NDC)."""
    return slice(to_px(-0.6) + 2, to_px(0.6) - 2), slice(to_px(-0.3) + 2, to_px(0.3) - 2)


# ----------------------------------------------------------------------------------------------------------
# against Mesa


def test_a_lit_spheres_pixels_are_judged_under_the_depth_test(mesa) -> None:
    stream, execution, result = probe(mesa, sphere_stream())
    assert all(d.depth == "less" and d.pixel_not_judged == "" for d in execution.draws)
    start = time.perf_counter()
    px = judge_stream_pixels(execution, result.image)
    seconds = time.perf_counter() - start
    print(f"\nsphere, {SIZE}x{SIZE}: {px.vertices} pixels judged in {seconds:.3f} s; {px.detail}")
    assert px.status == Status.PASS and px.vertices > 1000 and px.worst_ratio < 1.0, px.detail
    whole = judge_stream(stream, execution, result)
    assert whole.status == Status.PASS and whole.pixels is not None and whole.pixels.vertices == px.vertices
    # every judged pixel lies on the sphere's visible half: Mesa drew something there, and so would back faces
    # drawn last, were there no depth test (the next test shows the prediction tells them apart)
    assert np.all(result.image[px.judged_mask][:, 3] == 1.0)


def test_the_far_side_of_the_sphere_fails_the_near_sides_prediction(mesa) -> None:
    """GL_GREATER into a buffer cleared to 0 keeps each pixel's farthest face: Mesa's picture of the back of the
    sphere, judged as the front's, fails on the pixels where the two differ."""
    _, near, _ = probe(mesa, sphere_stream())
    _, _, far = probe(mesa, sphere_stream(call("glDepthFunc", "GL_GREATER"), call("glClearDepth", 0.0)))
    px = judge_stream_pixels(near, far.image)
    assert px.status == Status.FAIL and px.failed > px.vertices // 4, px.detail


def test_greater_is_not_judged_and_says_why(mesa) -> None:
    stream, execution, result = probe(mesa, sphere_stream(call("glDepthFunc", "GL_GREATER")))
    k = next(k for k, c in enumerate(stream.calls) if c.name == "glDepthFunc")
    for d in execution.draws:
        assert d.depth == "greater"
        assert f"with glDepthFunc(GL_GREATER) at call {k}: litmus predicts GL_LESS and GL_LEQUAL only" in \
            d.pixel_not_judged and d.vertex_not_judged == ""
    j = judge_stream(stream, execution, result)
    assert j.status == Status.PASS  # the vertices are judged still
    assert j.pixels is not None and j.pixels.status == Status.UNSUPPORTED and "GL_GREATER" in j.pixels.detail


@pytest.mark.parametrize("order", ["far first", "near first"])
@pytest.mark.parametrize("func", ["GL_LESS", "GL_LEQUAL"])
def test_the_near_quad_wins_the_overlap_in_either_order(mesa, order, func) -> None:
    quads = [*FAR, *NEAR] if order == "far first" else [*NEAR, *FAR]
    stream, execution, result = probe(mesa, [*setup(lit=False, frustum=False), call("glEnable", "GL_DEPTH_TEST"),
                                             call("glDepthFunc", func), CLEAR, *quads])
    near = 1 if order == "far first" else 0
    rows, cols = overlap_pixels()
    frame = predict_frame([_frame_draw(d) for d in execution.draws], SIZE, SIZE)
    judged = frame.mask[rows, cols]  # all but the pixels near the squares' diagonals
    assert judged.mean() > 0.8 and np.all(frame.draw[rows, cols][judged] == near)
    np.testing.assert_array_equal(result.image[rows, cols], np.tile([0.0, 1.0, 0.0, 1.0], (*result.image[rows, cols]
                                                                                          .shape[:2], 1)))
    px = judge_stream_pixels(execution, result.image)
    assert px.status == Status.PASS and px.worst_ratio < 1.0, px.detail
    assert judge_stream(stream, execution, result).status == Status.PASS
    # both squares' own parts are judged too, with their own colours
    assert set(np.unique(frame.draw[frame.mask])) == {0, 1}


def test_a_depth_clear_between_draws_lets_the_far_quad_win(mesa) -> None:
    calls = [*setup(lit=False, frustum=False), call("glEnable", "GL_DEPTH_TEST"), CLEAR, *NEAR,
             call("glClear", "GL_DEPTH_BUFFER_BIT"), *FAR]
    _, execution, result = probe(mesa, calls)
    assert [d.depth_epoch for d in execution.draws] == [1, 2]
    rows, cols = overlap_pixels()
    frame = predict_frame([_frame_draw(d) for d in execution.draws], SIZE, SIZE)
    judged = frame.mask[rows, cols]
    assert judged.mean() > 0.8 and np.all(frame.draw[rows, cols][judged] == 1)
    assert np.all(result.image[rows, cols, 0] == 1.0)
    px = judge_stream_pixels(execution, result.image)
    assert px.status == Status.PASS, px.detail


def test_a_colour_clear_between_draws_leaves_the_first_unjudged(mesa) -> None:
    calls = [*setup(lit=False, frustum=False), call("glEnable", "GL_DEPTH_TEST"), CLEAR, *FAR,
             call("glClear", "GL_COLOR_BUFFER_BIT"), *NEAR]
    _, execution, result = probe(mesa, calls)
    assert [d.color_epoch for d in execution.draws] == [1, 2]
    frame = predict_frame([_frame_draw(d) for d in execution.draws], SIZE, SIZE)
    assert set(np.unique(frame.draw[frame.mask])) == {1}
    left = slice(to_px(-0.8) + 2, to_px(-0.3) - 2)  # the far quad's own part
    assert np.all(result.image[SIZE // 2, left] == 0.0)  # cleared: Mesa shows nothing there
    assert judge_stream_pixels(execution, result.image).status == Status.PASS


def test_depth_state_errors_and_queries_agree_with_mesa(mesa) -> None:
    calls = [call("glDepthFunc", "GL_LIGHT0"),  # GL_INVALID_ENUM
             call("glClear", 0x4108),  # 0x8: no buffer's bit: GL_INVALID_VALUE
             call("glDepthFunc", "GL_LEQUAL"), call("glDepthRange", 0.25, 1.5), call("glClearDepth", -2.0),
             call("glDepthMask", 0), call("glEnable", "GL_DEPTH_TEST"),
             *(call("glGetFloatv", n) for n in ("GL_DEPTH_FUNC", "GL_DEPTH_RANGE", "GL_DEPTH_CLEAR_VALUE",
                                                 "GL_DEPTH_WRITEMASK", "GL_DEPTH_TEST")),
             call("glBegin", "GL_POINTS"), call("glClear", "GL_DEPTH_BUFFER_BIT"), call("glEnd")]
    stream, execution, result = probe(mesa, calls, size=64)
    assert [q.value for q in execution.queries] == [(0x0203,), (0.25, 1.0), (0.0,), (0.0,), (1.0,)]
    assert [(e.call, e.error) for e in execution.errors] == [(0, "GL_INVALID_ENUM"), (1, "GL_INVALID_VALUE"),
                                                              (13, "GL_INVALID_OPERATION")]
    j = judge_stream(stream, execution, result)
    assert j.status == Status.PASS and len(j.queries) == 5 and all(q["status"] == "pass" for q in j.queries), j.detail
    assert [e["call"] for e in j.errors] == [0, 1, 14]  # inside glBegin/glEnd: read after the glEnd


# ----------------------------------------------------------------------------------------------------------
# the prediction itself


def test_without_depth_a_scenes_prediction_is_todays() -> None:
    scene = Scene(vertices=sphere_vertices(12, 6, radius=0.8), primitive="triangles")
    a, b = predict_pixels(scene, 64, 64), predict_pixels(scene, 64, 64, depth=None)
    assert np.array_equal(a.mask, b.mask) and np.array_equal(a.weights, b.weights)
    # the sphere's front and back overlap: the depth test decides where one triangle alone does not
    deep = predict_pixels(scene, 64, 64, depth="less")
    assert a.mask.sum() < 10 < 200 < deep.mask.sum()
    exp, _, mask = expected_image(scene, 64, 64)
    assert np.array_equal(mask, a.mask) and exp.shape == (64, 64, 4)
    with pytest.raises(ValueError, match="greater"):
        predict_pixels(scene, 64, 64, depth="greater")


def flat_scene(x0: float, x1: float, z: float) -> Scene:
    from oracle.scene import Vertices

    pos = np.array([[x0, -0.6, z, 1.0], [x1, -0.6, z, 1.0], [x1, 0.6, z, 1.0], [x0, 0.6, z, 1.0]])
    return Scene(primitive="quads", vertices=Vertices(pos, np.tile([0.0, 0.0, 1.0], (4, 1)), np.ones((4, 4))),
                 viewport=(0, 0, 32, 32))


def test_depth_ties_and_test_off_draws() -> None:
    a, b = flat_scene(-0.8, 0.3, 0.2), flat_scene(-0.3, 0.8, 0.2 + 0.5 * DEPTH_MARGIN)
    overlap = (16, 16)
    tie = predict_frame([FrameDraw(a, depth="less"), FrameDraw(b, depth="less")], 32, 32)
    assert not tie.mask[overlap]  # within the error bounds: not decided
    apart = predict_frame([FrameDraw(a, depth="less"), FrameDraw(flat_scene(-0.3, 0.8, -0.2), depth="less")], 32, 32)
    assert apart.mask[overlap] and apart.draw[overlap] == 1
    # a test-off draw after the winner may overwrite it: not judged; before it, it is overwritten: judged
    after = predict_frame([FrameDraw(flat_scene(-0.3, 0.8, -0.2), depth="less"), FrameDraw(a)], 32, 32)
    before = predict_frame([FrameDraw(a), FrameDraw(flat_scene(-0.3, 0.8, -0.2), depth="less")], 32, 32)
    assert not after.mask[overlap] and before.mask[overlap] and before.draw[overlap] == 1
    # an unjudged draw leaves every pixel it may touch unjudged; so do points (size 1, 2x2 pixels at most)
    blocked = predict_frame([FrameDraw(a, depth="less", judged=False), FrameDraw(b, depth="less")], 32, 32)
    assert not blocked.mask[overlap] and blocked.mask[16, 26]
    from oracle.scene import Vertices

    point = Scene(primitive="points", viewport=(0, 0, 32, 32),
                  vertices=Vertices(np.array([[0.5, 0.0, 0.0, 1.0]]), np.array([[0.0, 0.0, 1.0]]), np.ones((1, 4))))
    with_point = predict_frame([FrameDraw(b), FrameDraw(point)], 32, 32)
    assert with_point.touched[16, 24] == 2 and not with_point.mask[16, 24] and with_point.mask[16, 26]
    alone = predict_frame([FrameDraw(b)], 32, 32)
    assert (with_point.touched - alone.touched).sum() == 4
