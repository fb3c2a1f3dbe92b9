"""``litmus trace`` end to end on real Mesa: the five programs of tests/programs (and quad.c, whose frames' pixels
can be judged) built, traced with apitrace, every draw re-run on osmesa-llvmpipe and every frame's snapshot
judged, the results and the report pages read back; a deliberately wrong backend failing movelight's draws;
bad inputs; and the draw judging itself (segments, unjudged and unlit draws) on hand-written frames."""

from __future__ import annotations

import json
import re
import time
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from conformance.commands import main
from conformance.deviations.expectations import NONE
from conformance.harness import Session
from conformance.trace import dump, frames
from conformance.trace.check import TraceRun
from conformance.trace.draws import frame_draws, summary
from conformance.vocabulary import VERTEX_PROBES
from oracle.calls import Call, CallStream, call
from oracle.glstate import execute
from oracle.scene_json import scene_to_json
from tests.browser import Element, parse

PROGRAMS_DIR = Path(__file__).resolve().parent / "programs"
NAMES = ("movelight", "materials", "colormaterial", "twosided", "displaylist")
ALL = (*NAMES, "quad")  # quad: no depth test, so its frames' pixels are judged


@dataclass
class Checked:
    code: int
    report: Path
    records: list[dict]
    seconds: float

    def of(self, kind: str, **match: object) -> list[dict]:
        return [r for r in self.records if r["type"] == kind and all(r.get(k) == v for k, v in match.items())]

    def page(self, name: str) -> Element:
        return parse((self.report / "traces" / f"{name}.html").read_text())


def read_results(report: Path) -> list[dict]:
    return [json.loads(line) for line in (report / "results.jsonl").read_text().splitlines()]


@pytest.fixture(scope="module")
def checked(tmp_path_factory) -> Checked:
    report = tmp_path_factory.mktemp("trace-report")
    start = time.perf_counter()
    code = main(["trace", *(str(PROGRAMS_DIR / f"{n}.c") for n in ALL), "--backend", "osmesa-llvmpipe",
                 "--report", str(report)])
    seconds = time.perf_counter() - start
    print(f"\nlitmus trace of {len(ALL)} programs (build, trace, dump, replay, {len(ALL)} x 2 frames): "
          f"{seconds:.1f} s")
    return Checked(code, report, read_results(report), seconds)


def test_the_programs_pass_on_mesa(checked):
    assert checked.code == 0
    assert sorted(r["trace"] for r in checked.of("trace")) == sorted(ALL)
    assert {(t["nodeid"], t["outcome"]) for t in checked.of("test")} == {(f"trace {n}", "passed") for n in ALL}
    statuses = Counter(r["status"] for r in checked.of("case"))
    assert set(statuses) <= {"pass", "ambiguous", "unsupported"} and statuses["pass"] > 300


@pytest.mark.parametrize("name", ALL)
def test_every_draw_is_judged_through_both_vertex_probes(checked, name):
    (trace,) = checked.of("trace", trace=name)
    stream = dump.whole(Path(trace["trace_file"]))
    for f in trace["frames"]:
        assert f["draws"], f"frame {f['frame']} of {name} has no draw"
        for d in f["draws"]:
            assert d["not_judged"] == "" and d["segments"] == 1
            cases = checked.of("case", trace=name, frame=f["frame"], draw=d["draw"])
            assert sorted(c["probe"] for c in cases) == sorted(VERTEX_PROBES)
            for c in cases:
                assert c["feature"] == "traces" and c["test"] == f"{name} frame {f['frame']} draw {d['draw']}"
                assert c["vertices"] > 0 and c["call_number"] == d["call_number"]
                assert c["status"] in ("pass", "ambiguous") and c["worst_ratio"] < 1.0
            # the cited call numbers are apitrace's: the dump has that call there
            k = stream.meta["call_numbers"].index(d["call_number"])
            assert stream.calls[k].name in ("glEnd", "glCallList")


def test_provenance_cites_the_calls_that_set_the_state(checked):
    (trace,) = checked.of("trace", trace="movelight")
    stream = dump.whole(Path(trace["trace_file"]))
    numbers = stream.meta["call_numbers"]
    positions = []
    for f in trace["frames"]:
        marker, *sphere = f["draws"]
        assert not marker["lit"] and marker["primitive"] == "points" and all(d["lit"] for d in sphere)
        p = sphere[0]["provenance"]["GL_LIGHT0 GL_POSITION"]
        assert p["call"] == "glLightfv(GL_LIGHT0, GL_POSITION, {0, 0, 0, 1})"
        assert stream.calls[numbers.index(p["call_number"])] == call("glLightfv", "GL_LIGHT0", "GL_POSITION",
                                                                     (0.0, 0.0, 0.0, 1.0))
        assert p["call_number"] >= f["first_call_number"]  # set again in each frame, under the moved light's matrix
        positions.append(p["call_number"])
        assert sphere[0]["provenance"]["GL_FRONT GL_SHININESS"]["call"] == "glMaterialf(GL_FRONT, GL_SHININESS, 40)"
        cases = checked.of("case", trace="movelight", draw=sphere[0]["draw"])
        assert all(c["provenance"] == sphere[0]["provenance"] for c in cases)
    assert positions[0] < positions[1]


def test_a_display_lists_draws_cite_the_glcalllist(checked):
    (trace,) = checked.of("trace", trace="displaylist")
    for f in trace["frames"]:
        for d in f["draws"]:
            assert d["command"] == "glCallList(1)" and len(d["path"]) == 2
            assert d["provenance"]["GL_FRONT GL_DIFFUSE"]["call"] == "glCallList(1)"  # set inside the list


@pytest.mark.parametrize("name", NAMES)
def test_the_depth_tested_frames_pixels_are_judged_and_pass(checked, name):
    """Closed meshes under GL_DEPTH_TEST (cleared every frame): each pixel's winning triangle is judged."""
    (trace,) = checked.of("trace", trace=name)
    for f in trace["frames"]:
        (case,) = checked.of("case", trace=name, frame=f["frame"], probe="image")
        assert case["status"] == "pass" and case["vertices"] > 100, case["detail"]
        assert case["worst_ratio"] < 1.0
        assert case["call_number"] == f["last_call_number"] and "glretrace on Mesa" in case["pixel_source"]
        assert (checked.report / case["snapshot"]).is_file()


def test_the_quads_frames_pixels_pass(checked):
    for k in (0, 1):
        (case,) = checked.of("case", trace="quad", frame=k, probe="image")
        assert case["status"] == "pass" and case["vertices"] > 1000, case["detail"]
        assert case["worst_ratio"] < 2.0
        image = frames.read_frame(checked.report / case["snapshot"])
        assert image.shape == (128, 128, 4)


def test_one_execution_gives_each_frame_the_draws_its_own_prefix_gives(checked):
    for name in ALL:
        (trace,) = checked.of("trace", trace=name)
        found = dump.read_trace(Path(trace["trace_file"]))
        per_frame, _ = frame_draws(found)
        for fd in per_frame:
            alone = [d for d in execute(fd.frame.calls).draws if d.call >= fd.frame.first]
            assert [(d.ordinal, d.call, d.path, d.vertex_not_judged, d.pixel_not_judged) for d in alone] == [
                (d.ordinal, d.call, d.path, d.vertex_not_judged, d.pixel_not_judged) for d in fd.draws]
            assert [scene_to_json(d.scene) for d in alone] == [scene_to_json(d.scene) for d in fd.draws]


def test_the_index_lists_the_traces_apart_from_the_suites_matrix(checked):
    index = parse((checked.report / "index.html").read_text())
    rows = index.find("table", cls="traces").find_all("tr", data_trace=True)
    assert [r.attrs["data-trace"] for r in rows] == list(ALL)
    assert {a.attrs["href"] for r in rows for a in r.find_all("a")} == {f"traces/{n}.html" for n in ALL}
    assert {r.attrs["data-status"] for r in rows} <= {"pass", "ambiguous"}
    # the suite's matrix holds the suite's features only: with none run, it is not shown
    assert not index.find_all(id="matrix")
    assert index.find("table", cls="other-features").find("tr", data_feature="traces")
    summary_text = index.by_id("summary").text
    assert "6 passed, 0 failed" in re.sub(r"\s+", " ", summary_text)


def test_each_trace_page_lists_its_frames_draws_verdicts_and_provenance(checked):
    for name in ALL:
        page = checked.page(name)
        (trace,) = checked.of("trace", trace=name)
        for f in trace["frames"]:
            section = page.by_id(f"frame-{f['frame']}")
            img = section.find("img")
            assert img.attrs["src"] == f"../{f['snapshot']}" and (checked.report / f["snapshot"]).is_file()
            rows = section.find("table", cls="draws").find_all("tr", data_draw=True)
            assert [int(r.attrs["data-draw"]) for r in rows] == [d["draw"] for d in f["draws"]]
            for row, d in zip(rows, f["draws"], strict=True):
                assert row.attrs["data-status"] in ("pass", "ambiguous")
                assert {b.attrs["data-probe"] for b in row.find_all("span", data_probe=True)} == set(VERTEX_PROBES)
                assert row.find("td", data_call_number=True).attrs["data-call-number"] == str(d["call_number"])
                items = [li.text for li in row.find("details", cls="provenance").find_all("li")]
                assert items and all(re.fullmatch(r".+: call \d+: gl\w+\(.*", t) for t in items), items
    movelight = checked.page("movelight").by_id("frame-0")
    marker, sphere = (movelight.find("tr", data_draw=k) for k in ("0", "1"))
    assert "unlit" in marker.text and "unlit" not in sphere.text
    lighting = [next(li.text for li in row.find_all("li") if li.text.startswith("GL_LIGHTING:"))
                for row in (marker, sphere)]
    assert [t.rpartition(": ")[2] for t in lighting] == ["glDisable(GL_LIGHTING)", "glEnable(GL_LIGHTING)"]
    assert any(re.fullmatch(r"GL_LIGHT0 GL_POSITION: call \d+: glLightfv\(GL_LIGHT0, GL_POSITION, \{0, 0, 0, 1\}\)",
                            li.text) for li in sphere.find_all("li"))


def test_a_wrong_backend_fails_movelights_lit_draws(checked, tmp_path, capsys):
    trace = checked.report / "build" / "movelight" / "movelight.trace"  # the trace the module's run made
    code = main(["trace", str(trace), "--backend", "tests.broken_backends:PhongInsteadOfBlinn", "--no-frames",
                 "--report", str(tmp_path)])
    assert code == 1
    assert "1 failed" in capsys.readouterr().out
    records = read_results(tmp_path)
    cases = [r for r in records if r["type"] == "case"]
    assert not [c for c in cases if c["probe"] == "image"]  # --no-frames
    assert len([c for c in cases if c["lit"]]) == 2 * 16 * 2  # 16 strips a frame, two probes each
    failing = {(c["frame"], c["draw"], c["probe"]) for c in cases if c["status"] == "fail"}
    assert {c["status"] for c in cases} == {"pass", "fail"}
    # the strips the highlight falls on fail through both probes; the unlit marker has no specular term to get wrong
    assert {(f, d) for f, d, p in failing if p == "feedback"} == {(f, d) for f, d, p in failing if p == "point"}
    assert all(len({d for f, d, _ in failing if f == k}) >= 2 for k in (0, 1))
    assert all(c["lit"] for c in cases if c["status"] == "fail")
    worst = max(cases, key=lambda c: c["worst_ratio"])
    assert worst["worst_ratio"] > 10 and "scene" in worst  # a failing draw's scene, for litmus probe
    page = parse((tmp_path / "traces" / "movelight.html").read_text())
    assert page.by_id("trace").attrs["data-status"] == "fail"
    assert "not judged (--no-frames)" in parse((tmp_path / "index.html").read_text()).find("table", cls="traces").text
    row = page.find("tr", data_draw=str(min(d for f, d, _ in failing if f == 0)))
    assert row.attrs["data-status"] == "fail" and row.find("a").attrs["href"].startswith("../features/traces.html#")
    assert (tmp_path / "features" / "traces.html").is_file()


@pytest.mark.parametrize("content, why", [
    (None, "no such file"),
    (b"hello, not a trace\n", "not an apitrace trace (no trace header) nor a C program (.c)"),
])
def test_a_bad_input_is_exit_2_with_one_line(tmp_path, capsys, content, why):
    path = tmp_path / "input.trace"
    if content is not None:
        path.write_bytes(content)
    assert main(["trace", str(path), "--report", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err
    assert err == f"litmus trace: {path}: {why}\n"
    assert not (tmp_path / "r").exists()  # checked before anything ran


@pytest.mark.parametrize("content", [b"at\x00\x00garbage-garbage", b"at\x00\x00 a header, then nothing apitrace reads"])
def test_a_trace_apitrace_cannot_read_is_exit_2(tmp_path, capsys, content):
    path = tmp_path / "broken.trace"
    path.write_bytes(content)
    assert main(["trace", str(path), "--report", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"litmus trace: {path}: ") and "Traceback" not in err
    assert "apitrace reads no call in it (an empty or truncated trace)" in err or "apitrace pickle" in err


def test_a_program_that_does_not_build_is_exit_2(tmp_path, capsys):
    source = tmp_path / "broken.c"
    source.write_text("int main(void) { return undeclared; }\n")
    assert main(["trace", str(source), "--report", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err
    first, by_hand = err.strip().splitlines()
    assert first.startswith(f"litmus trace: {source}: building broken.c: exit status 1: ") and "undeclared" in first
    assert by_hand.strip().startswith("by hand: gcc -std=gnu99") and by_hand.endswith(
        "&& apitrace trace --api gl -o broken.trace ./broken")
    assert "Traceback" not in err


# ----------------------------------------------------------------------------------------------------------
# the draw judging on hand-written frames: segments, unjudged and unlit draws


def synthetic_frame() -> dump.TraceFrame:
    """Four draws: a lit triangle with glMaterial between its vertices (two segments), an incomplete triangle,
    an unlit point, then a point after an unmodelled glSecondaryColor3f. apitrace's numbers start at 100."""
    calls = [
        call("glEnable", "GL_LIGHTING"), call("glEnable", "GL_LIGHT0"),
        call("glMaterialfv", "GL_FRONT", "GL_SPECULAR", (1.0, 1.0, 1.0, 1.0)),
        call("glMaterialf", "GL_FRONT", "GL_SHININESS", 10.0),
        call("glBegin", "GL_TRIANGLES"), call("glNormal3f", 0.6, 0.0, 0.8), call("glVertex3f", -0.5, -0.5, 0.0),
        call("glVertex3f", 0.5, -0.5, 0.0), call("glMaterialfv", "GL_FRONT", "GL_DIFFUSE", (1.0, 0.0, 0.0, 1.0)),
        call("glVertex3f", 0.0, 0.5, 0.0), call("glEnd"),
        call("glBegin", "GL_TRIANGLES"), call("glVertex3f", 0.0, 0.0, 0.0), call("glVertex3f", 0.5, 0.0, 0.0),
        call("glEnd"),
        call("glDisable", "GL_LIGHTING"), call("glColor3f", 0.2, 0.4, 0.6), call("glBegin", "GL_POINTS"),
        call("glVertex3f", 0.1, 0.1, 0.0), call("glEnd"),
        Call("glSecondaryColor3f", (0.1, 0.2, 0.3)), call("glBegin", "GL_POINTS"), call("glVertex3f", 0.0, 0.0, 0.0),
        call("glEnd"), Call("glXSwapBuffers", ("<pointer 0x1>", "<pointer 0x2>")),
    ]
    return dump.TraceFrame(0, CallStream(tuple(calls), name="synthetic"), tuple(range(100, 100 + len(calls))), 0)


def judged_synthetic(backend: str, report: Path) -> tuple[list[dict], list]:
    session = Session(backend, VERTEX_PROBES, str(report), expectations=NONE)
    try:
        (fd,), _ = frame_draws([synthetic_frame()])
        run = TraceRun(session, report)
        for d in fd.draws:
            run.record_draw("synthetic", fd, d)
    finally:
        session.close()
    return [r for r in read_results(report) if r["type"] == "case"], list(fd.draws)


def test_segments_unjudged_and_unlit_draws(tmp_path):
    cases, draws = judged_synthetic("osmesa-llvmpipe", tmp_path)
    assert [len(d.segments) for d in draws] == [2, 0, 1, 1]
    by_draw = {d: [c for c in cases if c["draw"] == d] for d in range(4)}
    (seg,) = by_draw[0]  # two segments: one point-probe judgement over both
    assert seg["probe"] == "point" and seg["vertices"] == 3 and seg["status"] == "pass"
    assert seg["detail"].startswith("2 segments (glMaterial between vertices, 2.6.3)")
    assert by_draw[1] == [] and by_draw[3] == []
    assert sorted(c["probe"] for c in by_draw[2]) == ["feedback", "point"] and not by_draw[2][0]["lit"]
    assert all(c["status"] == "pass" for c in by_draw[2])
    frame = synthetic_frame()
    assert summary(draws[1], frame)["not_judged"] == "no complete primitive (2.6.1: an incomplete one is ignored)"
    why = summary(draws[3], frame)["not_judged"]
    assert why == "glSecondaryColor3f at call 120: litmus does not model it"  # index 20, apitrace's number 120
    assert summary(draws[0], frame)["command"] == "glBegin(GL_TRIANGLES) ... glEnd()"
    assert summary(draws[0], frame)["begin_call_number"] == 104 and summary(draws[0], frame)["call_number"] == 110


def test_a_segments_mismatches_are_numbered_in_the_draw(tmp_path):
    cases, _ = judged_synthetic("tests.broken_backends:PhongInsteadOfBlinn", tmp_path)
    (seg,) = [c for c in cases if c["draw"] == 0]
    assert seg["status"] == "fail" and seg["failed"] == 3
    assert sorted(m["vertex"] for m in seg["mismatches"]) == [0, 1, 2]  # vertex 2 is the second segment's first
    diffuse = np.array([m["expected"][:3] for m in sorted(seg["mismatches"], key=lambda m: m["vertex"])])
    assert diffuse[2, 1] < diffuse[0, 1]  # the red diffuse set between the vertices lights vertex 2 only


def test_why_not_judged_says_each_cause_once_with_how_many_calls_more() -> None:
    from conformance.trace.draws import cause_of, folded

    reasons = "; ".join([*(f"glColor3ubv at call {k}: litmus does not model it" for k in (5, 9, 12)),
                         "GL_FOG enabled at call 3: litmus does not model it"])
    assert folded(reasons) == ("glColor3ubv at call 5: litmus does not model it (and 2 more calls like it); "
                               "GL_FOG enabled at call 3: litmus does not model it")
    assert folded("no complete primitive (2.6.1: an incomplete one is ignored)") == \
        "no complete primitive (2.6.1: an incomplete one is ignored)"
    assert cause_of("glFoo (call 7) is unreadable") == "glFoo is unreadable"
