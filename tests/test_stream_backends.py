"""The calls probe: call streams executed on osmesa-llvmpipe through the worker, the oracle backend's answer to
the same streams, and the deliberately order-buggy backends. Everything here runs on real Mesa; nothing is
skipped.
"""

from __future__ import annotations

import numpy as np
import pytest

from conformance.backends import open_backend, run_probe
from conformance.backends.base import ProbeResult
from conformance.backends.isolation.wire import decode_result, decode_stream, encode_result, encode_stream
from conformance.backends.software import faulty as F
from conformance.backends.software.oracle import OracleBackend
from conformance.backends.stream_feedback import (
    draws_of,
    feedback_floats,
    parse_stream_feedback,
    per_draw,
    stream_counts,
    tag,
    untag,
)
from conformance.vocabulary import STREAM_PROBE
from oracle.calls import Call, CallStream, call
from tests.load_limits import fresh_worker_limit

TRI = ((-0.5, -0.5, 0.0), (0.5, -0.5, 0.0), (0.0, 0.5, 0.0))
LIT = (call("glEnable", "GL_LIGHTING"), call("glEnable", "GL_LIGHT0"))


def stream(*calls: Call, name: str = "") -> CallStream:
    return CallStream(tuple(calls), name=name)


def triangle(*between: Call, primitive: str = "GL_TRIANGLES", vertices: tuple = TRI) -> list[Call]:
    """glBegin, ``between`` after the first vertex, the other vertices, glEnd."""
    first, *rest = vertices
    return [call("glBegin", primitive), call("glVertex3f", *first), *between,
            *(call("glVertex3f", *v) for v in rest), call("glEnd")]


@pytest.fixture(scope="module")
def osmesa():
    with open_backend("osmesa-llvmpipe", timeout_s=30) as backend:
        yield backend


def one(backend, s: CallStream, size: tuple[int, int] | None = None) -> ProbeResult:
    return run_probe(backend, STREAM_PROBE, [s], size=size)[0]


# ----------------------------------------------------------------------------------------------------------
# osmesa-llvmpipe


def test_draws_and_a_display_list_called_twice(osmesa) -> None:
    quad = ((-0.5, -0.5, 0.0), (0.5, -0.5, 0.0), (0.5, 0.5, 0.0), (-0.5, 0.5, 0.0))
    s = stream(*LIT, call("glNewList", 1, "GL_COMPILE"), *triangle(), call("glEndList"),
               *triangle(primitive="GL_QUADS", vertices=quad),
               call("glCallList", 1), call("glCallList", 1),
               call("glEnableClientState", "GL_VERTEX_ARRAY"), call("glVertexPointer", 3, "GL_FLOAT", 0, quad),
               call("glDrawElements", "GL_TRIANGLES", 6, "GL_UNSIGNED_BYTE", (3, 2, 1, 3, 1, 0)))
    r = one(osmesa, s)
    assert r.status == "ok" and not r.gl_errors, (r.detail, r.gl_errors)
    assert r.state["draws"] == 4
    assert r.state["draw_calls"] == [9, 3, 3, 19]  # the marker carries the index of the call that drew
    parts = draws_of(r)
    assert [len(p.vertex_index) for p in parts] == [len(p.window) for p in parts]
    assert sorted(parts[0].vertex_index.tolist()) == [0, 1, 2, 3] or len(parts[0].vertex_index) == 6  # quad split
    for p in parts[1:3]:
        assert p.vertex_index.tolist() == [0, 1, 2] and p.tokens == ["polygon"]
    assert sorted(set(parts[3].vertex_index.tolist())) == [0, 1, 2, 3]  # array elements, not draw order
    assert len(parts[3].tokens) == 2 and np.all(r.draw == np.sort(r.draw))
    # one vertex per call: the list's vertices land where the list put them, twice
    np.testing.assert_array_equal(parts[1].window, parts[2].window)
    np.testing.assert_allclose(parts[1].window[:, :2], (np.array(TRI)[:, :2] + 1) * 32)


def test_light_call_inside_begin_end_is_read_at_its_glend(osmesa) -> None:
    s = stream(*LIT, *triangle(call("glLightf", "GL_LIGHT0", "GL_SPOT_CUTOFF", 30.0)),
               call("glGetLightfv", "GL_LIGHT0", "GL_SPOT_CUTOFF"), call("glGetError"),
               call("glLightf", "GL_LIGHT0", "GL_SPOT_CUTOFF", 95.0), call("glGetError"))
    r = one(osmesa, s)
    assert r.status == "ok"  # errors do not change the status: the judge compares them with the oracle's
    assert r.gl_errors == [
        {"index": 7, "call": "glEnd()", "error": "GL_INVALID_OPERATION", "span": [2, 7]},
        {"index": 10, "call": "glLightf(GL_LIGHT0, GL_SPOT_CUTOFF, 95.0f)", "error": "GL_INVALID_VALUE"}]
    assert r.state["error_reads"] == [9, 11]
    assert r.state["queries"] == [{"index": 8, "call": "glGetLightfv(GL_LIGHT0, GL_SPOT_CUTOFF)",
                                   "value": [180.0]}]  # the rejected calls left it at its default
    assert r.state["draws"] == 1 and len(r.vertex_index) == 3


def test_queries_return_eye_space_light_and_tracked_material(osmesa) -> None:
    s = stream(call("glTranslatef", 1.0, 2.0, 3.0),
               call("glLightfv", "GL_LIGHT1", "GL_POSITION", (0.0, 0.0, 1.0, 1.0)),
               call("glGetLightfv", "GL_LIGHT1", "GL_POSITION"),
               call("glColor4f", 0.25, 0.5, 0.75, 1.0), call("glEnable", "GL_COLOR_MATERIAL"),
               call("glGetMaterialfv", "GL_BACK", "GL_DIFFUSE"),
               call("glGetFloatv", "GL_MODELVIEW_MATRIX"), call("glGetLightfv", "GL_LIGHT1", "0x1299"))
    r = one(osmesa, s)
    got = {q["index"]: q["value"] for q in r.state["queries"]}
    assert got[2] == [1.0, 2.0, 4.0, 1.0]
    assert got[5] == [0.25, 0.5, 0.75, 1.0]  # enabling GL_COLOR_MATERIAL loads the current colour
    assert got[6] == [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 1, 2, 3, 1]
    assert got[7] == []  # GL wrote nothing for a bad pname
    assert [(e["index"], e["error"]) for e in r.gl_errors] == [(7, "GL_INVALID_ENUM")]
    assert r.state["draws"] == 0 and r.colors.shape == (0, 4)


def test_image_pass_gives_a_lit_picture(osmesa) -> None:
    s = stream(call("glViewport", 0, 0, 32, 32), *LIT,
               call("glMaterialfv", "GL_FRONT", "GL_DIFFUSE", (1.0, 0.5, 0.0, 1.0)),
               *triangle(call("glNormal3f", 0.0, 0.0, 1.0), vertices=((-1, -1, 0), (1, -1, 0), (-1, 1, 0))))
    r = one(osmesa, s, size=(32, 32))
    assert r.status == "ok" and r.image.shape == (32, 32, 4) and r.image_float.shape == (32, 32, 4)
    lit = np.array([0.04 + 1.0, 0.04 + 0.5, 0.04, 1.0])  # scene ambient 0.2 * 0.2, diffuse n.L = 1
    # the first vertex takes the current normal (0, 0, 1) only after glNormal3f: its own normal is the
    # default (0, 0, 1) as well, so the whole triangle is one colour
    np.testing.assert_allclose(r.image_float[4, 4], np.clip(lit, 0, 1), atol=1e-5)
    np.testing.assert_allclose(r.image[4, 4], np.round(np.clip(lit, 0, 1) * 255) / 255, atol=1e-9)
    assert np.all(r.image[28, 28] == 0)  # the other half of the framebuffer: cleared, untouched
    np.testing.assert_allclose(r.colors, np.tile(np.clip(lit, 0, 1), (3, 1)), atol=1e-6)


def test_each_stream_starts_from_the_initial_state(osmesa) -> None:
    messy = stream(*LIT, call("glMatrixMode", "GL_PROJECTION"), call("glPushMatrix"), call("glScalef", 2, 2, 2),
                   call("glMatrixMode", "GL_MODELVIEW"), call("glPushMatrix"), call("glPushAttrib", 0x000FFFFF),
                   call("glNewList", 5, "GL_COMPILE"), call("glBegin", "GL_POINTS"), call("glVertex3f", 0, 0, 0))
    r = one(osmesa, messy)
    assert r.gl_errors == [] and r.state["draws"] == 0  # GL_COMPILE: the list's marker is not emitted
    clean = stream(call("glGetFloatv", "GL_PROJECTION_MATRIX"), call("glGetFloatv", "GL_MODELVIEW_STACK_DEPTH"),
                   call("glCallList", 5), call("glGetFloatv", "GL_CURRENT_COLOR"), call("glPopMatrix"),
                   call("glBegin", "GL_POINTS"), call("glVertex3f", 0, 0, 0), call("glEnd"))
    r = one(osmesa, clean)
    got = [q["value"] for q in r.state["queries"]]
    assert got[0] == list(np.eye(4).reshape(-1)) and got[1] == [1.0] and got[2] == [1.0, 1.0, 1.0, 1.0]
    assert [(e["index"], e["error"]) for e in r.gl_errors] == [(4, "GL_STACK_UNDERFLOW")]
    assert r.state["draws"] == 1  # list 5 is gone: calling it draws nothing
    np.testing.assert_allclose(r.colors, [[1, 1, 1, 1]])  # unlit: GL_LIGHTING did not leak


def test_unmodelled_calls_run_when_plain_and_are_skipped_otherwise(osmesa) -> None:
    s = stream(call("glClearColor", 0.1, 0.2, 0.3, 0.4), call("glFogfv", "0x0B66", (1, 0, 0, 1)),
               call("glTexCoordPointer", 2, "GL_FLOAT", 0, 1234), call("glRenderMode", "GL_RENDER"),
               call("glXSwapBuffers", 1, 2), call("glPassThrough", 3.0),
               call("glEnableClientState", "GL_VERTEX_ARRAY"),
               call("glDrawArrays", "GL_POINTS", 0, 3), call("glPopAttrib"),
               call("glGetFloatv", "0x0C22"))  # GL_COLOR_CLEAR_VALUE: glClearColor ran
    r = one(osmesa, s)
    reasons = {sk["index"]: sk["reason"] for sk in r.state["skipped"]}
    assert set(reasons) == {1, 2, 3, 4, 5, 7, 8}, reasons
    assert "pointer" in reasons[1] and "pointer" in reasons[2] and "probe" in reasons[3]
    assert "no data litmus was given" in reasons[7] and "litmus's own" in reasons[8]
    assert r.state["queries"][0]["value"] == pytest.approx([0.1, 0.2, 0.3, 0.4])
    assert r.state["draws"] == 1 and len(r.colors) == 0  # the skipped draw keeps its marker


def test_clipped_vertices_have_no_index_and_arrays_are_tagged_by_element(osmesa) -> None:
    wide = ((-0.5, -0.5, 0.0), (3.0, -0.5, 0.0), (0.0, 0.5, 0.0))
    s = stream(*triangle(vertices=wide), call("glEnableClientState", "GL_VERTEX_ARRAY"),
               call("glVertexPointer", 3, "GL_FLOAT", 0, (*TRI, (0.9, 0.9, 0.0))),
               call("glDrawArrays", "GL_TRIANGLE_STRIP", 1, 3))
    r = one(osmesa, s)
    first, second = draws_of(r)
    assert 1 not in first.vertex_index and -1 in first.vertex_index and {0, 2} <= set(first.vertex_index)
    assert sorted(set(second.vertex_index.tolist())) == [1, 2, 3]


# ----------------------------------------------------------------------------------------------------------
# Other backends


def test_a_backend_without_calls_is_unsupported() -> None:
    class SceneOnly:
        name = "scene-only"

    got = run_probe(SceneOnly(), STREAM_PROBE, [stream(), stream()])
    assert [(g.status, g.probe) for g in got] == [("unsupported", "calls")] * 2
    assert got[0].detail == "backend scene-only has no call-stream probe"


def test_a_crash_inside_a_stream_is_a_verdict_for_that_stream_only() -> None:
    def shiny(value: float) -> CallStream:
        return stream(*LIT, call("glMaterialf", "GL_FRONT", "GL_SHININESS", value), *triangle())

    faulty = "conformance.backends.software.faulty:FaultyBackend"
    with open_backend(faulty, timeout_s=fresh_worker_limit(faulty, "calls", [shiny(1.0)])) as backend:
        results = backend.calls([shiny(1.0), shiny(F.SEGFAULT), shiny(2.0), shiny(F.HANG), shiny(3.0)])
    assert [r.status for r in results] == ["ok", "crash", "ok", "timeout", "ok"]
    assert "SIGSEGV" in results[1].detail and "reproduced alone" in results[1].detail
    assert all(r.probe == "calls" for r in results) and results[4].state["draws"] == 1


def _material_change_in_begin_end() -> CallStream:
    return stream(*LIT, *triangle(call("glMaterialfv", "GL_FRONT", "GL_DIFFUSE", (1.0, 0.0, 0.0, 1.0))))


def _enable_after_colour() -> CallStream:
    return stream(*LIT, call("glColor4f", 0.0, 1.0, 0.0, 1.0), call("glEnable", "GL_COLOR_MATERIAL"),
                  call("glGetMaterialfv", "GL_FRONT", "GL_DIFFUSE"), *triangle(),
                  call("glColor4f", 0.0, 0.0, 1.0, 1.0), *triangle())


def _harmless() -> CallStream:
    """The same calls in orders both bugs handle: material outside Begin/End, colour after the enable."""
    return stream(*LIT, call("glMaterialfv", "GL_FRONT", "GL_DIFFUSE", (1.0, 0.0, 0.0, 1.0)), *triangle(),
                  call("glEnable", "GL_COLOR_MATERIAL"), call("glColor4f", 0.0, 1.0, 0.0, 1.0), *triangle(),
                  call("glDisable", "GL_COLOR_MATERIAL"), call("glEnable", "GL_COLOR_MATERIAL"),
                  *triangle(call("glColor4f", 0.0, 0.0, 1.0, 1.0)))


def test_faulty_backends_differ_from_osmesa_exactly_where_they_are_wrong(osmesa) -> None:
    streams = [_material_change_in_begin_end(), _enable_after_colour(), _harmless()]
    real = osmesa.calls(streams)
    for name, wrong in (("faulty-material-in-begin-end", 0), ("faulty-color-material-order", 1)):
        with open_backend(F.STREAM_FAULTS[name], timeout_s=30) as backend:
            got = backend.calls(streams)
            scene = backend.feedback([_scene()])[0]
        for k, (g, r) in enumerate(zip(got, real, strict=True)):
            assert g.status == r.status == "ok" and g.gl_errors == r.gl_errors == []
            assert g.state["queries"] == r.state["queries"] or k == wrong == 1, (name, k)
            same = np.array_equal(g.colors, r.colors)
            assert same == (k != wrong), (name, k, g.colors, r.colors)
        np.testing.assert_array_equal(scene.colors, osmesa.feedback([_scene()])[0].colors)  # scene probe exact
    # what each bug does: the material change is lost; the tracked material keeps its old diffuse
    assert np.allclose(real[0].colors[1:], [1.0, 0.04, 0.04, 1.0], atol=1e-6)  # 0.04 + 1.0, clamped
    assert real[1].state["queries"][0]["value"] == [0.0, 1.0, 0.0, 1.0]


def _scene():
    from oracle.scene import Light, Scene, Vertices

    return Scene(lights=(Light(index=0),), vertices=Vertices(list(TRI), [(0, 0, 1)] * 3))


# ----------------------------------------------------------------------------------------------------------
# Without GL


def test_tags_name_original_vertices_only() -> None:
    s = np.array([tag(i)[0] for i in range(5)] + [1.5, 2.0, 2.0])
    t = np.array([tag(i)[1] for i in range(5)] + [2.5, 5.0, 4.0])  # (1+3)/2 = 2 with t = (1+9)/2: made by clipping
    assert untag(s, t).tolist() == [0, 1, 2, 3, 4, -1, -1, 2]
    big = 123457
    assert untag(np.array([tag(big)[0]], dtype=np.float32), np.array([tag(big)[1]], dtype=np.float32)) == [big]


def test_stream_feedback_parses_markers_and_splits_draws() -> None:
    vertex = [0.0] * 12

    def v(i: int) -> list[float]:
        out = list(vertex)
        out[8], out[9], out[11] = tag(i)[0], tag(i)[1], 1.0
        return out

    buf = np.array([0x0700, 7, 0x0703, 3, *v(0), *v(1), *v(2), 0x0700, 9, 0x0700, 11, 0x0701, *v(0),
                    0x0701, *v(4)], dtype=np.float32)
    fb = parse_stream_feedback(buf)
    assert fb.problems == [] and fb.draws == 3 and fb.markers == [7.0, 9.0, 11.0]
    assert fb.draw.tolist() == [0, 0, 0, 2, 2] and fb.vertex_index.tolist() == [0, 1, 2, 0, 4]
    parts = per_draw(fb.draw, fb.window, fb.colors, fb.vertex_index, fb.polygon, fb.tokens, fb.draws)
    assert [len(p.vertex_index) for p in parts] == [3, 0, 2]
    assert parts[2].polygon.tolist() == [0, 1] and parts[2].tokens == ["point", "point"]
    assert parse_stream_feedback(buf[:-3]).problems == ["feedback buffer ends inside a point token"]


def test_buffer_size_counts_display_list_calls() -> None:
    s = stream(call("glNewList", 1, "GL_COMPILE"), *triangle(), call("glEndList"),
               call("glNewList", 2, "GL_COMPILE_AND_EXECUTE"), call("glCallList", 1), call("glCallList", 1),
               call("glEndList"), call("glCallList", 2), call("glDrawArrays", "GL_TRIANGLES", 0, 30))
    assert stream_counts(s) == (3 * 4 + 30, 4 + 1)
    assert feedback_floats(s) >= 4 * 42 * 12


def test_streams_and_results_cross_the_wire_exactly() -> None:
    s = stream(call("glLightfv", "GL_LIGHT0", "GL_POSITION", (float("inf"), 0.1, 1e-300, 1)),
               call("glVertexPointer", 3, "GL_FLOAT", 0, TRI), call("glLightf", "GL_LIGHT0"), name="n")
    assert decode_stream(encode_stream(s)) == s  # a malformed call (glLightf's missing value) kept as it is
    r = ProbeResult("ok", "calls", colors=np.ones((2, 4)), vertex_index=np.array([0, -1]), draw=np.array([0, 0]),
                    state={"draws": 1, "queries": [{"index": 0, "call": "x", "value": [1.0]}]})
    head, arrays = encode_result(r)
    back = decode_result(head, arrays)
    assert back.draw.dtype == np.int64 and back.draw.tolist() == [0, 0] and back.state == r.state


def test_oracle_backend_agrees_with_osmesa_on_a_lit_stream(osmesa) -> None:
    back_facing = (TRI[0], TRI[2], TRI[1])
    s = stream(call("glViewport", 0, 0, 32, 32), *LIT,
               call("glLightfv", "GL_LIGHT0", "GL_POSITION", (1.0, 2.0, 3.0, 1.0)),
               call("glMaterialfv", "GL_FRONT", "GL_SPECULAR", (0.5, 0.5, 0.5, 1.0)),
               call("glMaterialf", "GL_FRONT", "GL_SHININESS", 10.0),
               call("glNewList", 3, "GL_COMPILE"),
               *triangle(call("glNormal3f", 0.0, 0.6, 0.8), call("glMaterialfv", "GL_FRONT", "GL_DIFFUSE",
                                                                  (0.2, 0.9, 0.3, 1.0))),
               call("glEndList"), call("glCallList", 3), call("glRotatef", 20.0, 0.0, 0.0, 1.0), call("glCallList", 3),
               call("glLightModeli", "GL_LIGHT_MODEL_TWO_SIDE", 1), *triangle(vertices=back_facing),
               call("glColorMaterial", "GL_FRONT_AND_BACK", "GL_AMBIENT_AND_DIFFUSE"),
               call("glEnable", "GL_COLOR_MATERIAL"), call("glGetMaterialfv", "GL_BACK", "GL_DIFFUSE"),
               call("glEnableClientState", "GL_VERTEX_ARRAY"),
               call("glEnableClientState", "GL_COLOR_ARRAY"), call("glVertexPointer", 3, "GL_FLOAT", 0, TRI),
               call("glColorPointer", 4, "GL_FLOAT", 0, ((1, 0, 0, 1), (0, 1, 0, 1), (0, 0, 1, 1))),
               call("glDrawElements", "GL_TRIANGLES", 3, "GL_UNSIGNED_INT", (2, 0, 1)),
               call("glGetLightfv", "GL_LIGHT0", "GL_POSITION"),  # (the material is undefined now: 2.8)
               *triangle(call("glLightf", "GL_LIGHT0", "GL_SPOT_EXPONENT", 2.0)),
               call("glLightf", "GL_LIGHT0", "GL_SPOT_EXPONENT", 200.0))
    real, oracle = one(osmesa, s, size=(32, 32)), OracleBackend().calls([s], size=(32, 32))[0]
    assert oracle.status == real.status == "ok"
    assert oracle.state["draws"] == real.state["draws"] == 5
    assert oracle.gl_errors == real.gl_errors and len(real.gl_errors) == 2  # the span's and the bad exponent's
    assert [q["value"] for q in oracle.state["queries"]] == [q["value"] for q in real.state["queries"]]
    for o, g in zip(draws_of(oracle), draws_of(real), strict=True):
        order_o, order_g = np.argsort(o.vertex_index, kind="stable"), np.argsort(g.vertex_index, kind="stable")
        np.testing.assert_array_equal(o.vertex_index[order_o], g.vertex_index[order_g])
        np.testing.assert_allclose(o.colors[order_o], g.colors[order_g], atol=1e-5)
        np.testing.assert_allclose(o.window[order_o], g.window[order_g], atol=1e-4)
    assert not np.allclose(draws_of(real)[2].colors, draws_of(real)[0].colors[:3], atol=0.05)  # the back face
    covered = oracle.image_float[..., 3] > 0
    assert covered.sum() > 50 and np.array_equal(real.image[~covered], oracle.image[~covered])
