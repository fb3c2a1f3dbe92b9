"""The typed case (conformance/verdict/case.py): records the harness writes read back and written again are the
same line, byte for byte; old records (only the keys every case has) still load; a record that is not a case is
refused with the report's words; worst_of is the verdict order's maximum, raised to known where asked."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import pytest

from conformance.deviations.expectations import parse_expectations
from conformance.harness import Check, Session
from conformance.verdict.case import Case, CaseFormatError, worst_of
from conformance.verdict.scene import Judgement
from conformance.vocabulary import PROBES, Status
from oracle.examples import lecture_scenes
from oracle.scene import Light, Material, Materials, Scene, Vertices
from oracle.scene_calls import scene_stream
from tests.broken_backends import AttenuatedEmission

MASKED_TEST = "test_masked"


def attenuated(scene: Scene) -> Scene:
    """The scene with an emissive material and an attenuated positional light: AttenuatedEmission fails it."""
    glow = Material(emission=(0.3, 0.2, 0.2, 1.0))
    return replace(scene, material=Materials(glow, glow),
                   lights=(Light(index=0, position=(0.0, 0.0, 3.0, 1.0), linear_attenuation=0.5),))


class DarkStreams(AttenuatedEmission):
    """AttenuatedEmission whose call streams' feedback colours come back halved: a failing stream."""

    def calls(self, streams: list, **opts: object) -> list:
        return [replace(r, colors=None if r.colors is None else r.colors * 0.5) for r in super().calls(streams, **opts)]


@pytest.fixture(scope="module")
def records(tmp_path_factory: pytest.TempPathFactory) -> list[str]:
    """The case lines the harness writes for a defect backend: failing and passing scenes on every probe, a
    failing image (with its pictures), a state check, a coarse known case, a failing call stream, an
    unsupported feature."""
    report = tmp_path_factory.mktemp("cases")
    coarse = parse_expectations({"deviations": [{"name": "masked-emission", "feature": "emission",
                                                 "test": MASKED_TEST}]}, "test.json")
    session = Session("attenuated", PROBES, str(report), expectations=coarse, backend=DarkStreams())
    scenes = lecture_scenes(8, 4)
    try:
        check = Check(session, "emission", "test_cases")
        check.check(scenes["lit_sphere"])  # passes
        with pytest.raises(AssertionError):
            check.check(attenuated(scenes["lit_sphere"]))
        big = Scene(vertices=Vertices([(-0.9, -0.9, 0.0, 1.0), (0.9, -0.9, 0.0, 1.0), (0.0, 0.9, 0.0, 1.0)]))
        with pytest.raises(AssertionError):
            check.check_image(attenuated(big))
        check.check_state(scenes["lit_sphere"], {"lights.0.position": [1.0, 1.0, 1.0, 0.0]})
        Check(session, "emission", MASKED_TEST).check(attenuated(scenes["lit_sphere"]))  # known: coarse
        with pytest.raises(AssertionError):
            Check(session, "call_order", "test_stream").check_stream(
                scene_stream(attenuated(big)))
        Check(session, "vertex_w", "test_unsupported").unsupported_feature("the API lacks it")
    finally:
        session.close()
    lines = (report / "results.jsonl").read_text().splitlines()
    return [line for line in lines if json.loads(line)["type"] == "case"]


def test_every_record_the_harness_writes_reads_back_and_writes_the_same_line(records: list[str]) -> None:
    cases = [Case.from_json(json.loads(line)) for line in records]
    for line, case in zip(records, cases, strict=True):
        assert json.dumps(case.to_json()) == line
    statuses = {c.status for c in cases}
    assert {Status.PASS, Status.FAIL, Status.KNOWN, Status.UNSUPPORTED} <= statuses, statuses
    assert {c.probe for c in cases} >= {"feedback", "point", "image", "state", "calls"}
    failing = [c for c in cases if c.status == Status.FAIL and c.probe in ("feedback", "point")]
    assert failing and all(c.failed > 0 and c.worst_ratio > 1.0 and c.mismatches and "scene" in c.details
                           for c in failing)
    known = next(c for c in cases if c.status == Status.KNOWN)
    assert known.known == ("masked-emission",) and known.coarse and known.exact_status == Status.FAIL
    stream = next(c for c in cases if c.probe == "calls")
    assert stream.status == Status.FAIL and {"draws", "queries", "errors", "problems", "stream"} <= set(stream.details)
    image = next(c for c in cases if c.probe == "image")
    assert image.status == Status.FAIL and "worst_pixel" in image.details and "images" in image.details


def test_a_judgement_becomes_the_case_its_record_says() -> None:
    judgement = Judgement(Status.KNOWN, "point", vertices=3, failed=1, worst_ratio=2.5, known=("a", "b"),
                          exact_status="fail", model_worst_ratio=0.5, detail="why")
    case = Case.of_judgement(judgement.as_dict(), feature="diffuse", test="t", backend="b", scene={"x": 1})
    assert (case.status, case.vertices, case.failed, case.worst_ratio) == (Status.KNOWN, 3, 1, 2.5)
    assert (case.known, case.exact_status, case.model_worst_ratio) == (("a", "b"), Status.FAIL, 0.5)
    record = case.to_json()
    assert list(record)[:4] == ["type", "feature", "test", "backend"] and record["scene"] == {"x": 1}
    assert record["known"] == ["a", "b"] and record["exact_status"] == "fail" and "coarse" not in record


def test_an_old_record_with_only_the_required_keys_loads_and_writes_back_as_it_was() -> None:
    old = {"type": "case", "feature": "diffuse", "test": "t", "probe": "point", "status": "gl-error"}
    case = Case.from_json(old)
    assert case.status == Status.GL_ERROR and case.vertices == 0 and case.backend == ""
    assert case.to_json() == old


@pytest.mark.parametrize(("record", "words"), [
    ([1, 2], "a JSON object was expected"),
    ({"type": "case", "feature": "f", "test": "t", "probe": "point"}, "missing status"),
    ({"type": "run", "feature": "f", "test": "t", "probe": "point", "status": "pass"}, "type 'run'"),
    ({"type": "case", "feature": "f", "test": "t", "probe": "point", "status": "great"}, "status 'great' is not one"),
])
def test_what_is_not_a_case_is_refused(record: object, words: str) -> None:
    with pytest.raises(CaseFormatError, match=words):
        Case.from_json(record)


def test_the_report_refuses_a_bad_record_with_the_cases_words(tmp_path: Path) -> None:
    from conformance.report.load import ReportInputError, load_run

    (tmp_path / "results.jsonl").write_text(json.dumps({"type": "case", "feature": "f", "test": "t", "probe": "p",
                                                        "status": "great"}) + "\n" + "{}\n")
    with pytest.raises(ReportInputError, match=r"results.jsonl, line 1: status 'great' is not one of pass, "):
        load_run(tmp_path)


def test_worst_of_is_the_verdict_orders_maximum() -> None:
    assert worst_of([]) == Status.PASS
    assert worst_of([Status.AMBIGUOUS, Status.UNSUPPORTED, Status.PASS]) == Status.UNSUPPORTED
    assert worst_of([Status.KNOWN, Status.AMBIGUOUS]) == Status.KNOWN
    assert worst_of([Status.KNOWN, Status.FAIL, Status.PASS]) == Status.FAIL
    assert worst_of([Status.TIMEOUT, Status.CRASH, Status.GL_ERROR]) == Status.CRASH
    assert worst_of([Judgement(Status.AMBIGUOUS, "point"), Case("f", "t", Status.GL_ERROR, "point")]) == \
        Status.GL_ERROR


def test_worst_of_with_a_known_explanation_is_known_below_a_failure() -> None:
    assert worst_of([Status.PASS], known=True) == Status.KNOWN
    assert worst_of([], known=True) == Status.KNOWN
    assert worst_of([Status.PASS, Status.FAIL], known=True) == Status.FAIL
    assert worst_of([Status.CRASH], known=True) == Status.CRASH
