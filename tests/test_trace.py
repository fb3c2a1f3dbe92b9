"""Real programs traced with apitrace (conformance/trace): the dump-line parser on literal lines of apitrace's
format, then the five programs of tests/programs built, traced on Mesa's llvmpipe under Xvfb, read as call
streams and replayed for their frames' images."""

from __future__ import annotations

import math
import pickle
import struct
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from conformance.trace import dump, exact, frames, programs
from conformance.trace.convert import to_call
from conformance.trace.dump_lines import (
    MISSING,
    Bitmask,
    Blob,
    DumpFormatError,
    DumpLine,
    Pointer,
    Struct,
    Symbol,
    parse_line,
)
from oracle.calls import SIGNATURES, Call, CallStream, call, stream_from_json, stream_problems, stream_to_json
from oracle.glstate import execute

PROGRAMS_DIR = Path(__file__).resolve().parent / "programs"
NAMES = ("movelight", "materials", "colormaterial", "twosided", "displaylist")


def converted(line: str, blobs: Path | None = None) -> Call:
    parsed = parse_line(line)
    assert parsed is not None
    return to_call(parsed, blobs)


# ----------------------------------------------------------------------------------------------------------
# the parser, on lines as apitrace 11 writes them (--arg-names=no --multiline=no)


def test_enums_numbers_and_arrays():
    line = parse_line("39 glLightfv(GL_LIGHT0, GL_POSITION, {0, 0, 0.5, 1})")
    assert line == DumpLine(39, "glLightfv", (Symbol("GL_LIGHT0"), Symbol("GL_POSITION"), (0, 0, 0.5, 1)))
    assert to_call(line) == Call("glLightfv", ("GL_LIGHT0", "GL_POSITION", (0.0, 0.0, 0.5, 1.0)))


def test_a_one_element_array_is_written_with_an_ampersand():
    assert converted("41 glMaterialfv(GL_FRONT, GL_SHININESS, &100)") == call(
        "glMaterialfv", "GL_FRONT", "GL_SHININESS", (100.0,))


def test_floats_in_the_forms_cpp_writes_them():
    c = converted("7 glColor4f(1e-05, -0.5, inf, -nan)")
    assert c.args[:3] == (1e-05, -0.5, math.inf) and math.isnan(c.args[3])
    assert converted("8 glTranslatef(-0, 1.5e+10, 3)").args == (-0.0, 1.5e10, 3.0)
    assert all(isinstance(a, float) for a in converted("9 glRotatef(30, 0, 1, 0)").args)


def test_enums_litmus_has_no_name_for_become_hex():
    assert converted("5 glEnable(GL_FOG)") == call("glEnable", "0x0B60")  # a name from the GL headers
    assert converted("6 glEnable(12345)") == call("glEnable", "0x3039")  # apitrace writes a value it cannot name
    assert converted("6 glEnable(16385)") == call("glEnable", "GL_LIGHT1")


def test_integer_parameters_and_enum_parameters():
    assert converted("20 glLightModeli(GL_LIGHT_MODEL_TWO_SIDE, 1)") == call(
        "glLightModeli", "GL_LIGHT_MODEL_TWO_SIDE", 1)
    assert converted("21 glLightModeli(GL_LIGHT_MODEL_COLOR_CONTROL, GL_SEPARATE_SPECULAR_COLOR)").args[1] == \
        "GL_SEPARATE_SPECULAR_COLOR"
    assert converted("22 glLightModeli(GL_LIGHT_MODEL_LOCAL_VIEWER, GL_TRUE)").args[1] == 1
    assert converted("24 glNewList(1, GL_COMPILE)") == call("glNewList", 1, "GL_COMPILE")
    assert converted("25 glLightiv(GL_LIGHT0, GL_DIFFUSE, {2147483647, 0, 0, 1})").args[2] == (2147483647, 0, 0, 1)


def test_return_values_and_fake_calls():
    line = parse_line("23 glGenLists(1) = 1")
    assert line.ret == 1 and to_call(line) == call("glGenLists", 1)
    line = parse_line("8 glViewport(0, 0, 128, 128) // fake")
    assert line.fake and to_call(line) == call("glViewport", 0, 0, 128, 128)
    assert not parse_line("30 glEnd()").fake


def test_queries_lose_their_output_argument():
    assert converted("70 glGetLightfv(GL_LIGHT0, GL_DIFFUSE, {1, 1, 1, 1})") == call(
        "glGetLightfv", "GL_LIGHT0", "GL_DIFFUSE")
    line = parse_line("71 glGetError() = GL_NO_ERROR")
    assert line.ret == Symbol("GL_NO_ERROR") and to_call(line) == call("glGetError")


def test_bitmasks_structures_pointers_and_strings():
    line = parse_line("25 glClear(GL_DEPTH_BUFFER_BIT | GL_COLOR_BUFFER_BIT | 0x8)")
    assert line.args == (Bitmask(("GL_DEPTH_BUFFER_BIT", "GL_COLOR_BUFFER_BIT", 8)),)
    assert to_call(line).args == ("GL_DEPTH_BUFFER_BIT | GL_COLOR_BUFFER_BIT | 0x8",)
    line = parse_line("3 glXGetVisualFromFBConfig(0x55d248aa8bd0, NULL) = &{visual = 0x55d2, visualid = 975}")
    assert line.args == (Pointer(0x55D248AA8BD0), Pointer(0))
    assert line.ret == (Struct((("visual", Pointer(0x55D2)), ("visualid", 975))),)
    assert to_call(line).args == ("<pointer 0x55d248aa8bd0>", "<NULL>")
    line = parse_line(r'4 glXGetProcAddressARB("say \"hi\"\\ \n\101", L"w", true, false, ?, {}) = 0x7f01')
    assert line.args == ('say "hi"\\ \nA', "w", True, False, MISSING, ())
    assert to_call(line).args == ('say "hi"\\ \nA', "w", True, False, "<?>", ())


def test_argument_names_and_thread_ids_are_read_too():
    assert converted("39 @7f2a glLightfv(light = GL_LIGHT0, pname = GL_POSITION, params = {1, 1, 1, 0})") == \
        converted("39 glLightfv(GL_LIGHT0, GL_POSITION, {1, 1, 1, 0})")


def test_client_arrays_and_indices_are_read_exactly_from_their_blobs(tmp_path):
    # two vertices 16 bytes apart (stride), three float32 each, the fourth float of each row not an element
    rows = [(0.1, -2.5, 3.0), (1e-7, 0.3333333, -0.0)]
    data = b"".join(struct.pack("<4f", *r, 99.0) for r in rows)
    (tmp_path / "blob_call30.bin").write_bytes(data)
    c = converted('30 glVertexPointer(3, GL_FLOAT, 16, blob("blob_call30.bin")) // fake', tmp_path)
    exact = tuple(tuple(struct.unpack("<3f", struct.pack("<3f", *r))) for r in rows)
    assert c == Call("glVertexPointer", (3, "GL_FLOAT", 16, exact))
    (tmp_path / "blob_call31.bin").write_bytes(struct.pack("<4H", 1, 0, 2, 65535))
    c = converted('31 glDrawElements(GL_TRIANGLE_STRIP, 4, GL_UNSIGNED_SHORT, blob("blob_call31.bin"))', tmp_path)
    assert c == Call("glDrawElements", ("GL_TRIANGLE_STRIP", 4, "GL_UNSIGNED_SHORT", (1, 0, 2, 65535)))
    (tmp_path / "blob_call32.bin").write_bytes(struct.pack("<6f", 0, 0, 1, 0, 1, 0))
    c = converted('32 glNormalPointer(GL_FLOAT, 0, blob("blob_call32.bin")) // fake', tmp_path)
    assert c.args[2] == ((0.0, 0.0, 1.0), (0.0, 1.0, 0.0))
    assert not stream_problems(CallStream((c,)))


def test_a_blob_without_its_bytes_stays_opaque_and_is_reported():
    line = parse_line("30 glVertexPointer(3, GL_FLOAT, 0, blob(108)) // fake")
    assert line.args[3] == Blob(size=108)
    stream = CallStream((to_call(line),))
    assert stream.calls[0].args[3] == "<blob 108>"
    assert stream_problems(stream) == ["calls[0][4]: glVertexPointer: must be a list of rows of numbers "
                                       "(the array's elements)"]


def test_exact_numbers_replace_the_texts_where_they_print_as_it():
    line = parse_line("9 glRotatef(0.1, 0, 1, 0.3333333)")
    numbers = (float(np.float32(0.1)), 0, 1, float(np.float32(1 / 3)))
    assert to_call(line, exact=numbers).args == (0.10000000149011612, 0.0, 1.0, 0.3333333432674408)
    line = parse_line("10 glLightfv(GL_LIGHT0, GL_POSITION, {0.1, 0, 0, 1})")
    assert to_call(line, exact=("GL_LIGHT0", "GL_POSITION", [float(np.float32(0.1)), 0.0, 0.0, 1.0])).args[2] == (
        0.10000000149011612, 0.0, 0.0, 1.0)
    line = parse_line("25 glLightiv(GL_LIGHT0, GL_DIFFUSE, {2147483647, 0, 0, 1})")
    assert to_call(line, exact=("GL_LIGHT0", "GL_DIFFUSE", [2147483647, 0, 0, 1])).args[2] == (2147483647, 0, 0, 1)
    with pytest.raises(DumpFormatError, match=r"argument 1 is 0\.2 in apitrace pickle but 0\.1 in apitrace dump"):
        to_call(parse_line("9 glRotatef(0.1, 0, 1, 0)"), exact=(0.2, 0, 1, 0))


def test_the_pickle_reader_takes_plain_records_and_refuses_objects():
    records = [(23, "glGenLists", [("range", 1)], 1, 0),
               (39, "glLightfv", [("light", "GL_LIGHT0"), ("pname", "GL_POSITION"), ("params", [0.5, 0.0, 0.0, 1.0])],
                None, 0)]
    data = b"".join(pickle.dumps(r, protocol=3) for r in records)
    assert exact.parse_pickle(data) == {39: ("GL_LIGHT0", "GL_POSITION", [0.5, 0.0, 0.0, 1.0])}
    hostile = pickle.dumps((1, "glRotatef", [("angle", Path("/"))], None, 0), protocol=3)
    with pytest.raises(DumpFormatError, match="which litmus does not read"):
        exact.parse_pickle(hostile)


def test_lines_that_are_not_calls():
    assert parse_line('// process.name = "/tmp/movelight"') is None
    assert parse_line("") is None
    for bad in ("glEnd()", "12 glEnable(GL_LIGHTING", "12 glEnable(GL_LIGHTING) trailing", '13 glFoo("open)',
                "14 glFoo(%)"):
        with pytest.raises(DumpFormatError):
            parse_line(bad)


# ----------------------------------------------------------------------------------------------------------
# the programs, built, traced, read and replayed once for the module


@dataclass
class Traced:
    trace: Path
    frames: list[dump.TraceFrame]
    whole: CallStream
    images: dict[int, Path]


@pytest.fixture(scope="module")
def traced(tmp_path_factory) -> dict[str, Traced]:
    out = tmp_path_factory.mktemp("traced")
    found, seconds = {}, {}
    start = time.perf_counter()
    for name in NAMES:
        t0 = time.perf_counter()
        exe = programs.build(PROGRAMS_DIR / f"{name}.c", out)
        t1 = time.perf_counter()
        trace = programs.trace(exe, out)
        t2 = time.perf_counter()
        stream = dump.whole(trace)
        found[name] = Traced(trace, dump.frames_of(stream), stream, {})
        t3 = time.perf_counter()
        found[name].images = frames.snapshots(trace, out / "frames")
        seconds[name] = (t1 - t0, t2 - t1, t3 - t2, time.perf_counter() - t3)
    total = time.perf_counter() - start
    print(f"\nbuild + trace + dump + snapshot of {len(NAMES)} programs: {total:.2f} s")
    for name, (b, t, d, s) in seconds.items():
        print(f"  {name}: build {b:.2f} s, trace {t:.2f} s, dump {d:.2f} s, snapshots {s:.2f} s")
    return found


@pytest.mark.parametrize("name", NAMES)
def test_each_program_traces_two_frames_that_carry_state_over(traced, name):
    t = traced[name]
    assert [f.index for f in t.frames] == [0, 1]
    zero, one = t.frames
    assert zero.first == 0 and one.first == len(zero.calls)
    assert one.calls.calls[: one.first] == zero.calls.calls  # frame 1 starts from GL's initial state too
    for f in t.frames:
        assert f.own[-1].name == "glXSwapBuffers" and [c.name for c in f.own].count("glXSwapBuffers") == 1
        assert len(f.call_numbers) == len(f.calls) and list(f.call_numbers) == sorted(set(f.call_numbers))
    assert t.whole.calls[: len(one.calls)] == one.calls.calls
    assert {c.name for c in t.whole.calls[len(one.calls):]} <= {"glXMakeContextCurrent", "glXDestroyContext"}
    assert [f.calls for f in dump.read_trace(t.trace)] == [f.calls for f in t.frames]
    # apitrace's own viewport call, made at the first glXMakeContextCurrent: GLX sets the viewport then
    fake = [zero.calls.calls[k] for k in zero.calls.meta["fake"]]
    assert fake[:2] == [call("glViewport", 0, 0, 128, 128), Call("glScissor", (0, 0, 128, 128))]


@pytest.mark.parametrize("name", NAMES)
def test_every_modelled_call_has_the_arguments_its_signature_wants(traced, name):
    t = traced[name]
    assert stream_problems(t.whole) == []
    for f in t.frames:
        assert stream_problems(f.calls) == []
        assert stream_from_json(stream_to_json(f.calls)).calls == f.calls.calls  # and survives JSON


EXPECTED = {
    "movelight": (["glXCreateNewContext", call("glEnable", "GL_LIGHTING"), call("glEnable", "GL_LIGHT0"),
                   call("glFrustum", -1.0, 1.0, -1.0, 1.0, 3.0, 10.0)],
                  lambda k: [call("glClear", "GL_DEPTH_BUFFER_BIT | GL_COLOR_BUFFER_BIT"), "glPushMatrix",
                             call("glTranslatef", 0.0, 0.0, -5.0), "glPushMatrix",
                             call("glRotatef", 30.0 + 30.0 * k, 0.0, 1.0, 0.0), call("glTranslatef", 0.0, 0.0, 1.5),
                             call("glLightfv", "GL_LIGHT0", "GL_POSITION", (0.0, 0.0, 0.0, 1.0)),
                             call("glDisable", "GL_LIGHTING"), call("glBegin", "GL_POINTS"),
                             call("glEnable", "GL_LIGHTING"), "glPopMatrix", call("glBegin", "GL_TRIANGLE_STRIP"),
                             "glNormal3f", "glVertex3f", "glEnd", "glPopMatrix", "glXSwapBuffers"]),
    "materials": ([call("glLightModelfv", "GL_LIGHT_MODEL_AMBIENT", (0.3, 0.3, 0.3, 1.0)),
                   call("glEnable", "GL_LIGHTING")],
                  lambda k: [x for shininess in (0.0, 100.0, 5.0, 0.0) for x in (
                      "glPushMatrix", "glTranslatef", call("glMaterialfv", "GL_FRONT", "GL_AMBIENT", "any"),
                      "glMaterialfv", "glMaterialfv", call("glMaterialfv", "GL_FRONT", "GL_SHININESS", (shininess,)),
                      "glMaterialfv", call("glBegin", "GL_TRIANGLE_STRIP"), "glPopMatrix")]),
    "colormaterial": ([call("glMaterialfv", "GL_FRONT", "GL_DIFFUSE", (0.5, 0.5, 0.5, 1.0)),
                       call("glMaterialf", "GL_FRONT", "GL_SHININESS", 25.0),
                       call("glColorMaterial", "GL_FRONT", "GL_AMBIENT_AND_DIFFUSE"),
                       call("glEnable", "GL_COLOR_MATERIAL")],
                      lambda k: [call("glColor3f", 0.9, 0.2, 0.2), "glBegin",
                                 call("glColor3f", *((0.2, 0.8, 0.3), (0.2, 0.3, 0.9))[k]), "glBegin",
                                 call("glColor4f", 0.9, 0.8, 0.1, 1.0), "glBegin", "glXSwapBuffers"]),
    "twosided": ([call("glLightModeli", "GL_LIGHT_MODEL_TWO_SIDE", 1), call("glEnable", "GL_LIGHTING")],
                 lambda k: [call("glMaterialfv", "GL_FRONT", "GL_DIFFUSE", (0.9, 0.5, 0.2, 1.0)),
                            call("glMaterialfv", "GL_BACK", "GL_DIFFUSE", (0.2, 0.5, 0.9, 1.0)),
                            call("glRotatef", 25.0, 1.0, 0.0, 0.0), call("glRotatef", 120.0 * (k + 1), 0.0, 1.0, 0.0),
                            call("glBegin", "GL_QUAD_STRIP"), "glNormal3f", "glVertex3f", "glVertex3f", "glEnd"]),
    "displaylist": ([call("glEnable", "GL_NORMALIZE"), call("glGenLists", 1), call("glNewList", 1, "GL_COMPILE"),
                     call("glMaterialfv", "GL_FRONT", "GL_DIFFUSE", (0.3, 0.7, 0.4, 1.0)),
                     call("glBegin", "GL_QUADS"), "glNormal3f", "glVertex3f", "glEnd", "glEndList"],
                    lambda k: ["glPushMatrix", call("glTranslatef", -1.1, 0.5, 0.0),
                               call("glRotatef", 20.0 + 30.0 * k, 1.0, 1.0, 0.0), call("glScalef", 0.6, 0.6, 0.6),
                               call("glCallList", 1), "glPopMatrix", "glPushMatrix",
                               call("glTranslatef", 1.1, -0.5, 0.0), call("glRotatef", -20.0 - 30.0 * k, 0.0, 1.0, 1.0),
                               call("glCallList", 1), "glPopMatrix", "glXSwapBuffers"]),
}


def same_arg(a: object, w: object) -> bool:
    """Arguments alike, numbers as the float32 GL gets (the program's 0.9f is 0.8999999761581421 exactly)."""
    if w == "any":
        return True
    if isinstance(w, tuple):
        return isinstance(a, tuple) and len(a) == len(w) and all(same_arg(x, y) for x, y in zip(a, w, strict=True))
    if isinstance(w, float):
        return isinstance(a, float) and np.float32(a) == np.float32(w)
    return a == w


def matches(c: Call, want: Call | str) -> bool:
    """A str matches any call of that name, a Call the same call ("any" matching any argument)."""
    if isinstance(want, str):
        return c.name == want
    return c.name == want.name and len(c.args) == len(want.args) and all(
        same_arg(a, w) for a, w in zip(c.args, want.args, strict=True))


def in_order(calls: tuple[Call, ...], expected: list[Call | str]) -> bool:
    """Whether the expected calls occur in ``calls`` in this order (others between them)."""
    k = 0
    for c in calls:
        if k < len(expected) and matches(c, expected[k]):
            k += 1
    return k == len(expected)


@pytest.mark.parametrize("name", NAMES)
def test_the_streams_hold_the_programs_calls_in_order(traced, name):
    setup, per_frame = EXPECTED[name]
    assert in_order(traced[name].frames[0].calls.calls, setup + per_frame(0))
    for f in traced[name].frames:
        assert in_order(f.own, per_frame(f.index)), f"frame {f.index} of {name}"


def test_the_two_frames_of_movelight_differ_in_the_lights_rotation(traced):
    angles = []
    for f in traced["movelight"].frames:
        own = f.own
        at = next(k for k, c in enumerate(own) if c.name == "glLightfv" and c.args[1] == "GL_POSITION")
        rotation = [c for c in own[:at] if c.name == "glRotatef"]
        assert len(rotation) == 1
        angles.append(rotation[0].args[0])
    assert angles == [30.0, 60.0]


def test_every_float_argument_is_the_float_gl_got(traced):
    # a sphere's computed normals are not short decimals: the dump's text alone gets most of them wrong
    for name in NAMES:
        calls = [c for f in traced[name].frames[-1:] for c in f.calls.calls
                 if c.name in SIGNATURES and c.name.endswith(("f", "fv"))]
        numbers = [x for c in calls for a in c.args for x in (a if isinstance(a, tuple) else (a,))
                   if isinstance(x, float)]
        assert numbers and all(float(np.float32(x)) == x for x in numbers), name
    text_only = [c for c in dump.whole(traced["movelight"].trace, exact=False).calls if c.name == "glNormal3f"]
    exact = [c for c in traced["movelight"].whole.calls if c.name == "glNormal3f"]
    assert len(text_only) == len(exact) == 1600
    wrong = sum(np.float32(a) != np.float32(b) for s, e in zip(text_only, exact, strict=True)
                for a, b in zip(s.args, e.args, strict=True))
    assert wrong > 1000
    assert all(abs(a - b) <= 6e-7 * abs(b) for s, e in zip(text_only, exact, strict=True)
               for a, b in zip(s.args, e.args, strict=True))


def test_the_immediate_mode_geometry_is_all_there(traced):
    # movelight's sphere: 16 strips of 25 vertex pairs, each vertex after its normal
    own = traced["movelight"].frames[0].own
    strips = [k for k, c in enumerate(own) if c == call("glBegin", "GL_TRIANGLE_STRIP")]
    assert len(strips) == 16
    body = own[strips[0] + 1: own.index(call("glEnd"), strips[0])]
    assert [c.name for c in body] == ["glNormal3f", "glVertex3f"] * 50
    normal = np.array(body[0].args)
    assert abs(np.linalg.norm(normal) - 1.0) < 1e-6  # 7 significant digits of a unit normal


@pytest.mark.parametrize("name", NAMES)
def test_the_snapshots_are_lit_128x128_images(traced, name):
    images = traced[name].images
    assert sorted(images) == [0, 1]
    for k, png in images.items():
        rgba = frames.read_frame(png)
        assert rgba.shape == (128, 128, 4) and rgba.dtype == np.float64
        assert rgba.min() >= 0.0 and rgba.max() <= 1.0 and (rgba[..., 3] == 1.0).all()
        rgb = rgba[..., :3]
        lit = rgb.max(axis=2) > 0.05
        assert 0.05 < lit.mean() < 0.95, f"frame {k}: {lit.mean():.1%} of the pixels lit"
        assert rgb.max() > 0.3 and rgb[lit].std() > 0.05, f"frame {k}: not a lit, shaded picture"


def test_read_frame_puts_the_windows_bottom_row_first(traced):
    # materials: the red diffuse sphere at the top left, the yellow emissive one at the bottom right
    rgba = frames.read_frame(traced["materials"].images[0])
    r, g, b = rgba[96, 32, :3]  # window x = 32, y = 96: top left
    assert r > 0.3 and r > 3 * g and r > 3 * b
    r, g, b = rgba[32, 96, :3]  # bottom right
    assert r > 0.3 and g > 0.3 and b < 0.5 * g


def test_frames_that_differ_in_the_program_differ_in_the_images(traced):
    for name in ("movelight", "colormaterial", "twosided", "displaylist"):
        a, b = (frames.read_frame(traced[name].images[k]) for k in (0, 1))
        assert np.abs(a - b).max() > 0.1, name
    a, b = (frames.read_frame(traced["materials"].images[k]) for k in (0, 1))
    assert (a == b).all()  # the same calls each frame: the same picture


def test_the_second_replay_pass_gives_the_frames_a_single_replay_gets_right(traced, tmp_path):
    # A single replay's frame 0 is drawn before Mesa's GLX sees glretrace's window grow (frames.py): not the
    # program's picture. Its frame 1 is, and the second pass of a double replay gives the same pixels.
    single = frames.replay_images(traced["movelight"].trace, tmp_path, passes=1)
    assert len(single) == 2
    pictures = {k: frames.read_frame(p) for k, p in traced["movelight"].images.items()}
    assert (frames.read_frame(single[1]) == pictures[1]).all()
    assert not (frames.read_frame(single[0]) == pictures[0]).all()


def test_missing_tools_are_named(monkeypatch):
    monkeypatch.setenv("PATH", "/nonexistent")
    with pytest.raises(programs.TraceToolError, match="apitrace not found on PATH: install the Debian package "
                                                      "apitrace apitrace-tracers"):
        dump.whole(Path("x.trace"))


def test_a_tool_that_hangs_is_stopped():
    with pytest.raises(programs.TraceToolError, match=r"sleeping: timed out after 0\.2 s: sleep 5"):
        programs.run_tool(["sleep", "5"], "sleeping", timeout=0.2)


def test_a_failing_build_says_why(tmp_path):
    source = tmp_path / "broken.c"
    source.write_text("int main(void) { return undeclared; }\n")
    with pytest.raises(programs.TraceToolError, match=r"building broken\.c: exit status 1(.|\n)*undeclared"):
        programs.build(source, tmp_path)


def test_the_state_machine_finds_movelights_lit_sphere_and_its_moving_light(traced):
    for f in traced["movelight"].frames:
        execution = execute(f.calls)
        assert execution.errors == []
        draws = [d for d in execution.draws if d.call >= f.first]  # this frame's own
        assert [(d.primitive, d.scene.lighting) for d in draws] == [("points", False)] + [
            ("triangle_strip", True)] * 16  # the light's unlit marker, then the sphere's strips
        assert all(d.judged == len(d.scene.vertices) == 50 and not d.vertex_not_judged for d in draws[1:])
        # the light was placed at (0, 0, 1.5) turned about y by 30 (60) degrees, 5 units in front of the eye
        angle = math.radians(30.0 + 30.0 * f.index)
        for d in draws[1:]:
            light = d.scene.lights[0]
            assert light.enabled and len(d.scene.lights) == 1
            eye = np.array(light.modelview).reshape(4, 4).T @ np.array(light.position)
            assert np.allclose(eye, (1.5 * math.sin(angle), 0.0, -5.0 + 1.5 * math.cos(angle), 1.0), atol=1e-6)


def test_a_classic_program_with_glu_and_m_pi_builds(tmp_path):
    # .ci/setup installs libglu1-mesa-dev, so GLU is linked; M_PI is in the C dialect classic programs assume
    source = tmp_path / "classic.c"
    source.write_text("#include <GL/freeglut.h>\n#include <GL/glu.h>\n#include <math.h>\n"
                      "int main(int argc, char **argv) {\n  glutInit(&argc, argv);\n"
                      "  gluPerspective(45.0, 1.0, 0.1, 10.0);\n"
                      "  return M_PI > 3.0 ? 0 : 1;\n}\n")
    assert programs.glu_installed()
    assert "-lGLU" in programs.build_command(source, tmp_path / "classic")
    assert programs.build(source, tmp_path).is_file()
