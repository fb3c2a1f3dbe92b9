"""The state-machine models of Mesa 22.3's call-stream deviations (conformance/deviations/stream_models.py): each rule
against what Mesa did on small streams, each model explaining Mesa's own answer on real llvmpipe, and the
oracle backend, which has none of them, showing every minimal stream as fixed."""

from __future__ import annotations

import pytest

from conformance.backends import open_backend, run_probe
from conformance.deviations.expectations import load_expectations
from conformance.deviations.stream_models import STREAM_DEVIATIONS
from conformance.verdict.known import recognise_stream
from conformance.verdict.scene import Status
from conformance.verdict.stream import judge_stream
from conformance.vocabulary import STREAM_PROBE
from oracle.calls import CallStream, call, stream_from_json
from oracle.glstate import Machine, execute

STREAM_ENTRIES = [d for d in load_expectations("osmesa-llvmpipe")["deviations"] if "stream" in d]
DEFER = STREAM_DEVIATIONS["get_error_inside_after_dangling_attribute"]
PAD = STREAM_DEVIATIONS["list_incomplete_primitive_padded"]
V = call("glVertex3f", 0.1, 0.2, 0.0)
LIGHTF = call("glLightf", "GL_LIGHT0", "GL_SPOT_EXPONENT", 2.0)  # GL_INVALID_OPERATION inside Begin/End
WHITE = call("glColor4f", 1.0, 1.0, 1.0, 1.0)


def material(face: str = "GL_FRONT", pname: str = "GL_DIFFUSE") -> object:
    return call("glMaterialfv", face, pname, (0.1, 0.0, 0.0, 0.4))


def compile_and_execute(*inside, after=(WHITE,)) -> CallStream:
    """glNewList(1, GL_COMPILE_AND_EXECUTE); glBegin(GL_POINTS) (call 1); ``inside``; glEnd; ``after``;
    glEndList."""
    return CallStream((call("glNewList", 1, "GL_COMPILE_AND_EXECUTE"), call("glBegin", "GL_POINTS"), *inside,
                       call("glEnd"), *after, call("glEndList")))


C4, C3 = call("glColor4f", 1.0, 0.0, 0.0, 1.0), call("glColor3f", 1.0, 0.0, 0.0)
N = call("glNormal3f", 0.0, 0.0, 1.0)
# Begin/End contents, and whether Mesa 22.3 (llvmpipe) deferred the glEnd's errors to a later read
DEFERRED_ON_MESA = [
    ((V, material()), True), ((N, V, material()), True), ((V, material(), V), True), ((V, N), True),
    ((material(), V, material("GL_BACK")), True), ((material(), V, material("GL_FRONT", "GL_AMBIENT")), True),
    ((material("GL_BACK"), V, material("GL_FRONT_AND_BACK")), True), ((C3, V, C4), True),
    ((material(), V, material("GL_FRONT", "GL_AMBIENT_AND_DIFFUSE")), True),
    ((N, V, N), False), ((material(), V, material()), False), ((C4, V, C3), False),
    ((material("GL_FRONT_AND_BACK"), V, material("GL_BACK")), False),
    ((material("GL_FRONT", "GL_AMBIENT_AND_DIFFUSE"), V, material()), False), ((N,), False), ((), False),
    ((V, call("glMaterialf", "GL_FRONT", "GL_SHININESS", 129.0)), False),  # rejected: no attribute stored
]


@pytest.mark.parametrize(("inside", "deferred"), DEFERRED_ON_MESA)
def test_deferred_errors_follow_mesas_vertex_format_rule(inside: tuple, deferred: bool) -> None:
    s = compile_and_execute(LIGHTF, *inside)
    end = 2 + 1 + len(inside)
    assert DEFER.moved_reads(s) == ({end: end + 1} if deferred else {})


def test_deferred_errors_wait_for_the_next_call_the_list_records() -> None:
    # queries and client-state calls are executed at once: Mesa read nothing after them, the error came after
    # the glColor (or glEndList, or a draw's own glPassThrough marker)
    after = (call("glGetFloatv", "GL_CURRENT_NORMAL"), call("glDisableClientState", "GL_COLOR_ARRAY"), WHITE)
    s = compile_and_execute(LIGHTF, V, N, after=after)
    assert DEFER.moved_reads(s) == {5: 8}
    assert DEFER.moved_reads(compile_and_execute(V, N, after=after[1:2])) == {4: 6}  # glEndList
    compile_only = CallStream((call("glNewList", 1, "GL_COMPILE"), *s.calls[1:]))
    assert DEFER.moved_reads(compile_only) == {}


@pytest.mark.parametrize(("primitive", "n", "rows"), [
    ("triangles", 1, [0, 0, 0]), ("triangles", 2, [0, 1, 1]), ("triangles", 4, None), ("lines", 1, [0, 0]),
    ("lines", 3, None), ("line_loop", 1, [0, 0]), ("quads", 3, [0, 1, 2, 2]), ("quads", 5, None),
    ("quad_strip", 3, [0, 1, 2, 2]), ("polygon", 2, [0, 1, 1]), ("points", 1, None), ("triangles", 0, None),
])
def test_padding_rule(primitive: str, n: int, rows: list[int] | None) -> None:
    assert PAD.draws(primitive, n, True) == rows
    assert PAD.draws(primitive, n, False) is None  # outside a list (and GL_COMPILE_AND_EXECUTE's own run)


@pytest.fixture(scope="module")
def osmesa():
    with open_backend("osmesa-llvmpipe", timeout_s=30) as backend:
        yield backend


LISTED = (call("glViewport", 0, 0, 64, 64), call("glEnable", "GL_LIGHTING"), call("glEnable", "GL_LIGHT0"))
ROWS = ((0.1, 0.2, 0.0), (0.3, 0.2, 0.0), (0.3, 0.4, 0.0))


@pytest.mark.parametrize("draw", [
    [call("glBegin", "GL_QUADS"), *(call("glVertex3f", *r) for r in ROWS), call("glEnd")],
    [call("glMaterialfv", "GL_FRONT", "GL_DIFFUSE", (1.0, 0.0, 0.0, 1.0)), call("glBegin", "GL_LINE_STRIP"),
     call("glVertex3f", *ROWS[0]), call("glEnd")],
    [call("glEnableClientState", "GL_VERTEX_ARRAY"), call("glVertexPointer", 3, "GL_FLOAT", 0, ROWS),
     call("glDrawElements", "GL_TRIANGLES", 2, "GL_UNSIGNED_INT", (2, 1))],
], ids=["quads-3", "line-strip-1-material", "elements-2"])
@pytest.mark.parametrize("mode", ["GL_COMPILE", "GL_COMPILE_AND_EXECUTE"])
def test_padding_model_predicts_mesa_on_listed_draws(osmesa, draw: list, mode: str) -> None:
    s = CallStream((*LISTED, call("glNewList", 1, mode), *draw, call("glEndList"), call("glCallList", 1)))
    result = run_probe(osmesa, STREAM_PROBE, [s])[0]
    execution = execute(s)
    assert judge_stream(s, execution, result).status == Status.FAIL
    known = recognise_stream(s, execution, result, {"pad": PAD})
    assert known.status == Status.KNOWN and known.known == ("pad",), known.as_dict()


@pytest.fixture(scope="module")
def oracle_backend():
    backend = open_backend("oracle")
    yield backend
    backend.close()


@pytest.mark.parametrize("deviation", STREAM_ENTRIES, ids=lambda d: d["name"])
def test_the_oracle_backend_shows_each_minimal_stream_fixed(oracle_backend, deviation: dict) -> None:
    stream = stream_from_json(deviation["stream"])
    result = run_probe(oracle_backend, STREAM_PROBE, [stream])[0]
    assert judge_stream(stream, execute(stream), result).status <= Status.AMBIGUOUS


CM = STREAM_DEVIATIONS["color_material_switch_in_stream"]
BLUE, GREEN = (0.0, 0.0, 1.0, 1.0), (0.0, 1.0, 0.0, 1.0)
# GL_COLOR_MATERIAL on both faces; a red glColor flushed out by the query, which leaves a stored-vertices flush
# pending (Mesa's FLUSH_CURRENT); then blue, the calls between, green, and the switch to the back face alone
CM_BEFORE = (*LISTED, call("glEnable", "GL_COLOR_MATERIAL"), call("glColor4f", 1.0, 0.0, 0.0, 1.0),
             call("glGetFloatv", "GL_CURRENT_COLOR"), call("glColor4f", *BLUE))
CM_AFTER = (call("glColor4f", *GREEN), call("glColorMaterial", "GL_BACK", "GL_AMBIENT_AND_DIFFUSE"),
            call("glEnableClientState", "GL_VERTEX_ARRAY"), call("glVertexPointer", 3, "GL_FLOAT", 0, ROWS[:1]),
            call("glDrawArrays", "GL_POINTS", 0, 1))
# the calls between the blue and the green glColor, and whether Mesa 22.3 (llvmpipe) flushed the blue one out
# there (then the switch finds green pending and copies it to the back face only; else it flushes green first)
FLUSHED_ON_MESA = [
    ((), False), ((call("glEnable", "GL_NORMALIZE"),), True), ((call("glEnable", "GL_LIGHTING"),), False),
    ((call("glTranslatef", 0.0, 0.0, 0.0),), True), ((call("glPushMatrix"), call("glPopMatrix")), False),
    ((call("glLightfv", "GL_LIGHT0", "GL_AMBIENT", (0.0, 0.0, 0.0, 1.0)),), False),
    ((call("glLightfv", "GL_LIGHT0", "GL_AMBIENT", (0.0, 0.0, 0.0, 0.5)),), True),
    ((call("glGetMaterialfv", "GL_FRONT", "GL_AMBIENT"),), True),
    ((call("glGetLightfv", "GL_LIGHT0", "GL_AMBIENT"),), False),
    ((call("glEnableClientState", "GL_VERTEX_ARRAY"),), False), ((call("glBegin", "GL_POINTS"), call("glEnd")), True),
    ((call("glNormal3f", 0.0, 0.0, 1.0), call("glMatrixMode", "GL_PROJECTION"), call("glMatrixMode", "GL_MODELVIEW")),
     False),
]


def switch_stream(between: tuple) -> CallStream:
    return CallStream((*CM_BEFORE, *between, *CM_AFTER))


def between_id(value: object) -> str:
    return "+".join(c.name for c in value) or "nothing" if isinstance(value, tuple) else str(value)


@pytest.mark.parametrize(("between", "flushed"), FLUSHED_ON_MESA, ids=between_id)
def test_switch_model_follows_mesas_flush_points(between: tuple, flushed: bool) -> None:
    held = CM.materials(switch_stream(between), Machine)
    last = max(held)
    assert held[last][("front", "diffuse")] == (BLUE if flushed else GREEN)
    assert held[last][("back", "diffuse")] == GREEN


@pytest.mark.parametrize(("between", "flushed"), FLUSHED_ON_MESA, ids=between_id)
def test_switch_model_predicts_mesa(osmesa, between: tuple, flushed: bool) -> None:
    s = switch_stream(between)
    result = run_probe(osmesa, STREAM_PROBE, [s])[0]
    execution = execute(s)
    assert judge_stream(s, execution, result).status == (Status.FAIL if flushed else Status.PASS)
    modelled = recognise_stream(s, execution, result, {"cm": CM})
    assert modelled.status == (Status.KNOWN if flushed else Status.PASS), modelled.as_dict()


def test_switch_model_leaves_display_lists_to_gl() -> None:
    listed = CallStream((*CM_BEFORE, call("glNewList", 1, "GL_COMPILE"), call("glEndList"), *CM_AFTER))
    assert CM.materials(listed, Machine) == {}
