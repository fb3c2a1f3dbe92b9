"""Known deviations end to end against the real Mesa: a known bug is recognised by its predicted wrong value,
so Mesa as it is passes with its expectations, and any other error, even inside a known deviation's region,
fails; a repaired deviation is reported as fixed (tests/mesa_wrappers.py)."""

from __future__ import annotations

import json
import re
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
MESA_EXPECTATIONS = "conformance/deviations/expectations/osmesa-llvmpipe.json"


def litmus_run(backend: str, features: str, report: Path, *extra: str) -> tuple[int, dict, str]:
    proc = subprocess.run([sys.executable, "-m", "conformance.commands", "run", "--backend", backend, "--features",
                           features, "--profile", "ci", "--report", str(report), *extra], cwd=ROOT,
                          capture_output=True, text=True, timeout=900)
    results = report / "results.json"
    summary = json.loads(results.read_text())["summary"] if results.exists() else {}
    return proc.returncode, summary, proc.stdout[-4000:] + proc.stderr[-4000:]


def assert_clean_output(out: str, groups: set[str]) -> None:
    """A passing run prints one line per test group, pytest's count line and litmus's own lines: no warning, no
    per-test dots, no xdist start-up lines."""
    lines = [line for line in out.splitlines() if line.strip()]
    shown = {line.split()[0] for line in lines if line.startswith("  ")}
    assert groups <= shown <= groups | {"known_deviations"}, out  # the replays of known deviations: a group too
    others = [line for line in lines if not line.startswith("  ")]
    assert all(re.fullmatch(r"\d+ passed(, \d+ \w+)* in [\d.]+s( \(.*\))?", line) or line.startswith("litmus: ")
               for line in others), out
    assert "warning" not in out.lower() and "Traceback" not in out, out


def wrapper(name: str) -> str:
    return f"tests.mesa_wrappers:{name}"


def test_mesa_as_it_is_passes_with_its_expectations(tmp_path: Path) -> None:
    code, summary, out = litmus_run(wrapper("MesaAsIs"), "specular_exponent,vertex_w", tmp_path / "r",
                                    "--expectations", MESA_EXPECTATIONS, "--junit", str(tmp_path / "junit.xml"))
    assert code == 0, out
    assert summary["new_failures"] == {} and summary["fixed"] == [], out
    assert {"shininess-0-attenuated-specular", "vertex-w-not-divided"} <= set(summary["known"]), out
    assert summary["tests"]["failed"] == 0 and summary["tests"]["passed"] > 0
    assert "known deviations reproduced" in out and "0 new failures" in out
    assert_clean_output(out, {"specular_exponent", "vertex_w"})
    # JUnit names each test's feature and the known deviations it reproduced, with their case counts
    junit = ET.parse(tmp_path / "junit.xml").getroot()
    known = {}
    for case in junit.iter("testcase"):
        props = {p.get("name"): p.get("value") for p in case.iter("property")}
        assert props.get("litmus_feature") in ("specular_exponent", "vertex_w")
        for part in filter(None, props.get("litmus_known", "").split("; ")):
            names, n = part.rsplit(": ", 1)
            for name in names.split("+"):  # a case two models explain together counts for both
                known[name] = known.get(name, 0) + int(n)
    assert known == summary["known"]


def test_mesa_without_its_expectations_fails(tmp_path: Path) -> None:
    code, summary, out = litmus_run(wrapper("MesaAsIs"), "vertex_w", tmp_path / "r")  # not Mesa's name: none
    assert code == 1, out
    assert summary["new_failures"].get("vertex_w", 0) > 0 and summary["known"] == {}


def test_an_extra_error_inside_a_known_deviation_is_a_new_failure(tmp_path: Path) -> None:
    code, summary, out = litmus_run(wrapper("MesaPlusErrorInDeviation1"), "specular_exponent", tmp_path / "r",
                                    "--expectations", MESA_EXPECTATIONS)
    assert code == 1, out
    assert summary["new_failures"].get("specular_exponent", 0) > 0, out
    assert "new failure" in out and "(specular_exponent " in out


def test_an_error_elsewhere_is_a_new_failure(tmp_path: Path) -> None:
    code, summary, out = litmus_run(wrapper("MesaPlusErrorElsewhere"), "emission", tmp_path / "r",
                                    "--expectations", MESA_EXPECTATIONS)
    assert code == 1, out
    assert set(summary["new_failures"]) == {"emission"}, out


def test_a_repaired_deviation_is_reported_fixed_and_fails_the_run_unless_allowed(tmp_path: Path) -> None:
    code, summary, out = litmus_run(wrapper("MesaRepairedW"), "vertex_w", tmp_path / "r",
                                    "--expectations", MESA_EXPECTATIONS)
    assert code == 1, out
    assert summary["fixed"] == ["vertex-w-not-divided"] and summary["new_failures"] == {}, out
    assert "1 fixed (vertex-w-not-divided)" in out
    code, summary, out = litmus_run(wrapper("MesaRepairedW"), "vertex_w", tmp_path / "allowed",
                                    "--expectations", MESA_EXPECTATIONS, "--allow-fixed")
    assert code == 0, out
    assert summary["fixed"] == ["vertex-w-not-divided"] and summary["new_failures"] == {}


def test_a_coarse_starter_file_masks_what_the_run_found(tmp_path: Path) -> None:
    broken = "tests.broken_backends:PhongInsteadOfBlinn"
    code, summary, out = litmus_run(broken, "specular_exponent", tmp_path / "raw")
    assert code == 1 and summary["new_failures"].get("specular_exponent"), out
    starter = tmp_path / "mine.json"
    proc = subprocess.run([sys.executable, "-m", "conformance.commands", "expectations", "starter",
                           str(tmp_path / "raw"), "--out", str(starter)], cwd=ROOT, capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 0, proc.stderr
    entries = json.loads(starter.read_text())["deviations"]
    assert entries and all(e["feature"] == "specular_exponent" and "model" not in e for e in entries)
    code, summary, out = litmus_run(broken, "specular_exponent", tmp_path / "masked", "--expectations", str(starter))
    assert code == 0, out
    assert summary["new_failures"] == {} and set(summary["known"]) == {e["name"] for e in entries}
    again = subprocess.run([sys.executable, "-m", "conformance.commands", "expectations", "starter",
                            str(tmp_path / "raw"), "--out", str(starter)], cwd=ROOT, capture_output=True, text=True,
                           timeout=120)
    assert again.returncode == 2 and "already exists" in again.stderr  # nothing already written is lost


@pytest.mark.parametrize(("content", "field"), [
    ('{"deviations": [{"name": "x", "feature": "nope", "model": []}]}', "deviations[0].feature"),
    ('{"deviations": [{"name": "x", "feature": "diffuse", "model": ["no_such_variant"]}]}', "deviations[0].model"),
    ('{"deviations": [{"name": "x", "feature": "diffuse"}]}', "deviations[0]: needs a model"),
    ('{"deviations": 3}', "(top level)"),
    ('{"deviations": [', "not valid JSON"),
])
def test_a_bad_expectations_file_is_a_usage_error_naming_the_field(tmp_path: Path, content: str, field: str) -> None:
    bad = tmp_path / "bad.json"
    bad.write_text(content)
    proc = subprocess.run([sys.executable, "-m", "conformance.commands", "run", "--backend", "oracle", "--expectations",
                           str(bad), "--report", str(tmp_path / "r")], cwd=ROOT, capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 2, proc.stderr
    err = proc.stderr.strip()
    assert err.count("\n") == 0 and field in err and str(bad) in err and "Traceback" not in err
    assert not (tmp_path / "r").exists()  # nothing was started
