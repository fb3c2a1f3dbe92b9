"""The conformance suite end to end: the oracle passes everything, each deliberately wrong implementation
is caught by the feature that owns the defect, real Mesa passes what it implements right and still shows
the deviations litmus found in it, and the report carries the failing scene."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from conformance.backends import open_backend, run_probe
from conformance.backends.software.faulty import STREAM_FAULTS
from conformance.deviations.expectations import load_expectations
from conformance.deviations.stream_models import STREAM_DEVIATIONS
from conformance.verdict.known import recognise_stream
from conformance.verdict.scene import Status, judge_vertices, oracle_shading
from conformance.verdict.stream import judge_stream
from conformance.vocabulary import FEATURES, STREAM_PROBE
from oracle.calls import stream_from_json
from oracle.glstate import execute
from oracle.scene_json import scene_from_json

ROOT = Path(__file__).resolve().parent.parent


def litmus_run(tmp_path: Path, *args: str, profile: str = "ci") -> tuple[int, dict, str]:
    report = tmp_path / "report"
    proc = subprocess.run([sys.executable, "-m", "conformance.commands", "run", "--profile", profile, "--report",
                           str(report), *args], cwd=ROOT, capture_output=True, text=True, timeout=900)
    results = json.loads((report / "results.json").read_text())
    return proc.returncode, results, proc.stdout + proc.stderr


def statuses_by_feature(results: dict) -> dict[str, set[str]]:
    out: dict[str, set[str]] = {}
    for case in results["cases"]:
        out.setdefault(case["feature"], set()).add(case["status"])
    return out


def test_oracle_backend_passes_every_feature(tmp_path: Path) -> None:
    code, results, log = litmus_run(tmp_path, "--backend", "oracle")
    assert code == 0, log[-3000:]
    by_feature = statuses_by_feature(results)
    assert set(by_feature) == set(FEATURES), "every feature must have run"
    failing = {f: s for f, s in by_feature.items() if s & {"fail", "crash", "timeout", "gl-error"}}
    assert not failing
    assert results["summary"]["known"] == {} and not any(c["status"] == "known" for c in results["cases"])
    assert (tmp_path / "report" / "index.html").is_file()


def test_oracle_backend_with_mesa_expectations_shows_every_deviation_fixed(tmp_path: Path) -> None:
    # the exact oracle has none of Mesa's deviations: each replay matches GL 2.1, nothing is known
    code, results, log = litmus_run(tmp_path, "--backend", "oracle", "--features", "vertex_w,two_sided",
                                    "--expectations", "conformance/deviations/expectations/osmesa-llvmpipe.json")
    assert code == 1, log[-3000:]
    assert results["summary"]["fixed"] == ["back-face-zero-shininess-lit-pow", "front-face-zero-shininess-two-sided",
                                           "vertex-w-not-divided"]
    assert results["summary"]["known"] == {} and results["summary"]["new_failures"] == {}


@pytest.mark.parametrize(("defect", "feature"), [
    ("PhongInsteadOfBlinn", "specular_exponent"),
    ("NoSpotExponent", "spot_exponent_direction"),
    ("AttenuatedEmission", "emission"),
])
def test_deliberate_defect_is_caught_by_its_feature(tmp_path: Path, defect: str, feature: str) -> None:
    code, results, log = litmus_run(tmp_path, "--backend", f"tests.broken_backends:{defect}", "--features", feature)
    assert code == 1, log[-3000:]
    fails = [c for c in results["cases"] if c["status"] == "fail"]
    assert fails and all(c["feature"] == feature for c in fails)
    worst = max(fails, key=lambda c: c["worst_ratio"])
    assert worst["worst_ratio"] > 1.0 and worst["mismatches"]
    html = (tmp_path / "report" / "index.html").read_text()
    assert f'id="{feature}"' in html and "C that reproduces it" in html
    shown = next(c for c in fails if (tmp_path / "report" / "scenes" / f"case-{results['cases'].index(c)}.json")
                 .is_file())
    saved = json.loads((tmp_path / "report" / "scenes" / f"case-{results['cases'].index(shown)}.json").read_text())
    assert saved == shown["scene"]  # the replayable scene is the failing one


def test_llvmpipe_passes_the_features_it_implements_right(tmp_path: Path) -> None:
    # two_sided, color_material, specular_* and vertex_w hold Mesa's known deviations
    # (conformance/deviations/expectations)
    features = "diffuse,spot_cutoff,light_transform,rescale_normal,state_queries,gl_errors,shading_interpolation"
    code, results, log = litmus_run(tmp_path, "--backend", "osmesa-llvmpipe", "--features", features)
    assert code == 0, log[-3000:]
    assert set(statuses_by_feature(results)) == set(features.split(","))


def _stream_deviation_still_reported(deviation: dict) -> None:
    """A state-machine deviation: its minimal stream fails against GL 2.1, and its model explains all of it."""
    stream = stream_from_json(deviation["stream"])
    backend = open_backend("osmesa-llvmpipe")
    try:
        result = run_probe(backend, STREAM_PROBE, [stream])[0]
    finally:
        backend.close()
    execution = execute(stream)
    exact = judge_stream(stream, execution, result)
    assert exact.status == Status.FAIL, exact.as_dict()
    model = STREAM_DEVIATIONS[deviation["model"][0]]
    known = recognise_stream(stream, execution, result, {deviation["name"]: model})
    assert known.status == Status.KNOWN and known.known == (deviation["name"],), known.as_dict()
    assert deviation["feature"] in FEATURES and deviation["cause"]


@pytest.mark.parametrize("backend", ["faulty-material-in-begin-end"])
def test_order_bugs_are_caught_by_the_stateful_suite_not_by_the_scene_suite(tmp_path: Path, backend: str) -> None:
    """A backend whose scene probes are exact but whose call-stream executor mishandles call order."""
    spec = STREAM_FAULTS[backend]
    mesa = ("--expectations", "conformance/deviations/expectations/osmesa-llvmpipe.json")
    code, results, log = litmus_run(tmp_path / "scenes", "--backend", spec, "--features",
                                    "color_material,two_sided,emission", *mesa)
    assert code == 0, log[-3000:]
    # shrinking bounded by steps, not by time (30 s, which a busy machine fills with fewer steps): the derandomised
    # profile then shrinks to the same stream on any machine (60 steps: 11 distinct calls in 25, 21 s quiet)
    code, results, log = litmus_run(tmp_path / "streams", "--backend", spec, "--features", "call_order", *mesa,
                                    "--shrink-seconds", "3600", "--shrink-steps", "60")
    assert code == 1, log[-3000:]
    fails = [c for c in results["cases"] if c["status"] == "fail" and c["feature"] == "call_order"]
    assert fails and any(c.get("stream") for c in fails)
    minimal = [c for c in fails if c.get("stream")][-1]  # hypothesis runs the minimal example last
    calls = minimal["stream"]["calls"]
    # shrunk to a few distinct calls (hypothesis's stateful shrinking leaves some repeats of a no-op glColor, and
    # a rule step can be several calls: the light-model rule sets all four of its parameters)
    assert len({json.dumps(c) for c in calls}) <= 12, calls
    assert any(c[0] == "glBegin" for c in calls) and len(calls) <= 40, calls


@pytest.mark.parametrize("deviation", load_expectations("osmesa-llvmpipe")["deviations"], ids=lambda d: d["name"])
def test_known_mesa_deviation_is_still_reported(deviation: dict) -> None:
    """Each documented Mesa deviation must still fail, on every probe that can see it (and is explained)."""
    if "stream" in deviation:
        _stream_deviation_still_reported(deviation)
        return
    scene = scene_from_json(deviation["scene"])
    shading = oracle_shading(scene)
    backend = open_backend("osmesa-llvmpipe")
    try:
        probes = {"feedback": backend.feedback, "point": backend.point_probe}
        assert deviation["probes"]
        for name in deviation["probes"]:
            judgement = judge_vertices(scene, probes[name]([scene])[0], shading)
            assert judgement.status == Status.FAIL, (deviation["name"], judgement.as_dict())
            assert judgement.worst_ratio > 10.0
    finally:
        backend.close()
    assert deviation["feature"] in FEATURES and deviation["cause"]


def test_xdist_workers_write_their_own_results_and_the_report_merges_them(tmp_path: Path) -> None:
    code, results, log = litmus_run(tmp_path, "--backend", "oracle", "--features", "diffuse,emission,gl_errors",
                                    "-n", "2")
    assert code == 0, log[-3000:]
    files = sorted(p.name for p in (tmp_path / "report").glob("results*.jsonl"))
    assert files == ["results-gw0.jsonl", "results-gw1.jsonl"]
    assert set(statuses_by_feature(results)) == {"diffuse", "emission", "gl_errors"}
    assert len(results["backends"]) == 2  # one run record per worker


def test_report_rebuilds_from_a_killed_runs_results(tmp_path: Path) -> None:
    """A run killed mid-write leaves results.jsonl with a torn last line; `litmus report` still builds a page."""
    _, results, _ = litmus_run(tmp_path, "--backend", "tests.broken_backends:NoSpotExponent", "--features",
                               "spot_exponent_direction")
    report = tmp_path / "report"
    (report / "index.html").unlink()
    with (report / "results.jsonl").open("a") as f:
        f.write('{"type": "case", "feature": "diff')  # the line a killed run was writing
    proc = subprocess.run([sys.executable, "-m", "conformance.commands", "report", str(report)], cwd=ROOT,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    html = (report / "index.html").read_text()
    fails = sum(c["status"] == "fail" for c in results["cases"])
    assert fails and f"{fails} fail" in html and 'id="spot_exponent_direction"' in html
    empty = subprocess.run([sys.executable, "-m", "conformance.commands", "report", str(tmp_path)], cwd=ROOT,
                           capture_output=True, text=True, timeout=300)
    assert empty.returncode == 2 and "no results*.jsonl" in empty.stderr
