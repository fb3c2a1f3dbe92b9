"""Issue 14, in-process: usage errors are exit 2 with a message (never a verdict, never a traceback), hostile
input is refused in bounded memory, a backend's nonsense is said as such, and every replay command a report
prints runs. The items that need real processes (signals, kills, two runs at once) are in
test_reliability_processes.py, the fuzzing in test_reliability_fuzz.py."""

from __future__ import annotations

import json
import os
import re
import shlex
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

from conformance.backends.base import BackendUnavailable
from conformance.backends.isolation.worker import WorkerBackend
from conformance.backends.registry import BackendSpec
from conformance.commands import build_parser, main

ROOT = Path(__file__).resolve().parents[1]
POINT = {"version": 1, "primitive": "points", "vertices": {"position": [[0, 0, 0, 1]]}}


def run_main(capsys: pytest.CaptureFixture[str], *argv: object) -> tuple[int, str, str]:
    """litmus ARGV in this process: (exit status, stdout, stderr); argparse's usage errors included."""
    try:
        code = main([str(a) for a in argv])
    except SystemExit as exc:
        code = int(exc.code or 0)
    out, err = capsys.readouterr()
    return code, out, err


def write(path: Path, data: object) -> Path:
    path.write_text(json.dumps(data))
    return path


def strict_json(text: str) -> object:
    """json.loads that refuses NaN and Infinity, which are not JSON."""
    def refuse(token: str) -> None:
        raise ValueError(f"{token} is not JSON")

    return json.loads(text, parse_constant=refuse)


# -- 6, 10: usage errors of litmus run are exit 2 before anything runs --------------------------------------

@pytest.mark.parametrize(("option", "words"), [
    (["--features", "difuse"], "--features: unknown feature(s) difuse"),
    (["--backend", "nosuch"], "--backend: unknown backend 'nosuch'"),
    (["--backend", "no_such_module:Backend"], "no module named 'no_such_module'"),
])
def test_item6_an_unknown_feature_or_backend_is_a_usage_error(capsys, tmp_path: Path, option: list[str],
                                                               words: str) -> None:
    code, _, err = run_main(capsys, "run", *option, "--report", tmp_path / "r")
    assert code == 2 and words in err and err.count("\n") == 1, err
    assert not (tmp_path / "r").exists()  # nothing was started, nothing written


def test_item10_workers_without_xdist_say_how_to_get_it(capsys, tmp_path: Path,
                                                        monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "xdist", None)  # as if pytest-xdist were not installed
    code, _, err = run_main(capsys, "run", "-n", "2", "--features", "diffuse", "--report", tmp_path / "r")
    assert code == 2 and "pytest-xdist" in err and "pip install pytest-xdist" in err, err
    assert not (tmp_path / "r").exists()


# -- 7, 15: litmus probe's numbers are checked by the parser ------------------------------------------------

@pytest.mark.parametrize(("option", "words"), [
    (["--timeout", "-5"], "--timeout: -5 s: must be more than 0"),
    (["--timeout", "0"], "--timeout: 0 s: must be more than 0"),
    (["--size", "-1", "5"], "--size: -1: must be 1 to 2048"),
    (["--size", "30000", "30000"], "--size: 30000: must be 1 to 2048"),
])
def test_item7_item15_bad_timeouts_and_sizes_are_usage_errors(capsys, tmp_path: Path, option: list[str],
                                                              words: str) -> None:
    scene = write(tmp_path / "s.json", POINT)
    code, out, err = run_main(capsys, "probe", "--probe", "image", *option, scene)
    assert code == 2 and words in err and not out and "Traceback" not in err, err


def test_item15_an_image_probe_of_a_huge_viewport_is_refused(capsys, tmp_path: Path) -> None:
    scene = write(tmp_path / "s.json", {**POINT, "primitive": "triangles", "viewport": [0, 0, 30000, 30000],
                                        "vertices": {"position": [[0, 0, 0, 1], [1, 0, 0, 1], [0, 1, 0, 1]]}})
    code, out, err = run_main(capsys, "probe", "--backend", "oracle", "--probe", "image", scene)
    assert code == 2 and "30000 x 30000" in err and "--size" in err and not out, err


# -- 9, 16: litmus report names what is missing or unwritable ----------------------------------------------

def test_item9_a_missing_report_directory_is_named(capsys, tmp_path: Path) -> None:
    code, _, err = run_main(capsys, "report", tmp_path / "nonexistent_dir")
    assert code == 2 and f"{tmp_path / 'nonexistent_dir'}: no such file or directory" in err and "--out" not in err


@pytest.fixture
def finished_run(tmp_path: Path) -> Path:
    """A run's stored results, as litmus run leaves them: one passing case."""
    report = tmp_path / "stored"
    report.mkdir()
    (report / "results.jsonl").write_text(json.dumps({"type": "case", "feature": "diffuse", "test": "test_diffuse",
                                                      "probe": "point", "status": "pass"}) + "\n")
    return report


def test_item16_unwritable_report_outputs_are_messages(capsys, tmp_path: Path, finished_run: Path) -> None:
    code, _, err = run_main(capsys, "report", finished_run, finished_run, "--out", "/proc/x")
    assert code == 2 and "cannot write the report to /proc/x" in err and "Traceback" not in err, err
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    code, _, err = run_main(capsys, "run", "--backend", "oracle", "--features", "diffuse", "--report",
                            blocker / "r")
    assert code == 2 and f"--report {blocker / 'r'}: cannot create the directory" in err, err


def test_item4_an_unwritable_junit_file_is_refused_before_the_run(capsys, tmp_path: Path) -> None:
    code, _, err = run_main(capsys, "run", "--backend", "oracle", "--features", "diffuse", "--report",
                            tmp_path / "r", "--junit", "/proc/x/junit.xml")
    assert code == 2 and "--junit /proc/x/junit.xml: cannot be written" in err, err
    assert not (tmp_path / "r").exists()


# -- 11, 12, 13: hostile scene files ----------------------------------------------------------------------

@pytest.mark.parametrize("command", [["shade"], ["probe", "--backend", "oracle"]])
def test_item11_deep_nesting_and_non_utf8_are_messages(capsys, tmp_path: Path, command: list[str]) -> None:
    deep = tmp_path / "deep.json"
    deep.write_text("[" * 100_000)
    binary = tmp_path / "binary.json"
    binary.write_bytes(b'{"version": 1, "lights": [\xff\xfe]}')
    for path, words in ((deep, "nests lists or objects too deeply"), (binary, "is not UTF-8 text (byte 0xff at")):
        code, out, err = run_main(capsys, *command, path)
        assert code == 2 and not out and err.count("\n") == 1 and f"litmus: {path}: " in err and words in err, err


def test_item12_a_huge_value_is_quoted_not_echoed(capsys, tmp_path: Path) -> None:
    scene = write(tmp_path / "s.json", {**POINT, "unknown_key": "x" * 10_000_000})
    code, _, err = run_main(capsys, "shade", scene)
    assert code == 2 and "unknown_key = 'xxxx" in err and "(10000000 characters)" in err and len(err) < 1000, err


def test_item13_beyond_float32_names_the_number_written(capsys, tmp_path: Path) -> None:
    scene = write(tmp_path / "s.json", {**POINT, "lights": [{"index": 0, "diffuse": [1e39, 0, 0, 1]}]})
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # numpy's overflow warning would fail the test
        code, _, err = run_main(capsys, "shade", scene)
    assert code == 2 and "lights[0].diffuse[0] = 1e+39: is beyond float32's range" in err and "inf" not in err, err
    assert err.count("\n") == 1


# -- 14: litmus shade streams its output --------------------------------------------------------------------

def _peak_rss_bytes(*argv: str) -> int:
    """litmus ARGV in a fresh process (output to /dev/null): its peak resident memory."""
    code = ("import resource, sys; from conformance.commands import main; rc = main(sys.argv[1:]); "
            "print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss, file=sys.stderr); sys.exit(rc)")
    proc = subprocess.run([sys.executable, "-c", code, *argv], cwd=ROOT, stdout=subprocess.DEVNULL,
                          stderr=subprocess.PIPE, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    return int(proc.stderr.split()[-1]) * 1024


def test_item14_shade_output_costs_no_memory_per_vertex_beyond_its_arrays(tmp_path: Path) -> None:
    n = 100_000
    rng = np.random.default_rng(1)
    big = tmp_path / "big.json"
    big.write_text(json.dumps({"version": 1, "lights": [{"index": 0, "position": [1, 2, 3, 1]}], "primitive": "points",
                               "vertices": {"position": np.c_[rng.uniform(-1, 1, (n, 3)), np.ones(n)].round(4).tolist(),
                                            "normal": rng.normal(size=(n, 3)).round(4).tolist()}}))
    small = write(tmp_path / "small.json", {**POINT, "lights": [{"index": 0}]})
    per_vertex = (_peak_rss_bytes("shade", str(big)) - _peak_rss_bytes("shade", str(small))) / n
    # reading the JSON input (Python lists of floats) costs ~500 bytes a vertex; the old output, every colour a
    # Python float and the whole text in memory, another ~1700
    assert per_vertex < 1000, f"{per_vertex:.0f} bytes per vertex"


# -- 17: litmus probe judges what a backend returns, as litmus run does ------------------------------------

@pytest.mark.parametrize(("backend", "words"), [
    ("WrongShape", "expected 1 colours of 4 channels, got shape (1, 3)"),
    ("NaNColours", "beyond the tolerance"),
    ("ReturnsNothing", "returned a list of 0 item(s) for 1 scene(s)"),
    ("ReturnsStrings", "returned a list holding str 'all fine'"),
])
def test_item17_probe_fails_a_backends_nonsense_and_prints_json(capsys, tmp_path: Path, backend: str,
                                                                words: str) -> None:
    scene = write(tmp_path / "s.json", {**POINT, "lights": [{"index": 0}]})
    code, out, err = run_main(capsys, "probe", "--backend", f"tests.reliability_backends:{backend}", scene)
    result = strict_json(out)
    assert code == 1 and result["verdict"] in ("fail", "crash") and words in result["detail"], (out[-600:], err)


def test_item18_a_hanging_constructor_is_reported_with_the_start_timeout() -> None:
    spec = BackendSpec("hangs", "tests.reliability_backends:HangsAtStart")
    with pytest.raises(BackendUnavailable) as caught:
        WorkerBackend(spec, timeout_s=10.0, start_timeout_s=1.5)
    assert "no answer within 1.5 s (the start timeout)" in caught.value.reason and "10 s" not in caught.value.reason


# -- 19: every replay command a report prints runs ----------------------------------------------------------

def test_item19_the_replay_commands_of_gl_error_failures_run(capsys, tmp_path: Path) -> None:
    report = tmp_path / "r"
    proc = subprocess.run([sys.executable, "-m", "conformance.commands", "run", "--backend",
                           "tests.reliability_backends:HidesGLErrors", "--features", "gl_errors", "--profile", "dev",
                           "--report", str(report)], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 1, proc.stdout[-2000:] + proc.stderr[-2000:]
    replays = [c["replay"] for c in json.loads((report / "results.json").read_text())["cases"] if c.get("replay")]
    assert len(replays) >= 10
    for k, command in enumerate(replays):
        argv = shlex.split(command)
        assert argv[:2] == ["litmus", "probe"]
        args = build_parser().parse_args(argv[1:])  # every one parses, and its scene file loads ...
        from conformance.commands.scene_input import load_input_file

        load_input_file(args.scene, gl_ranges=False)
        if k < 2:  # ... and a few are run through: the backend hides GL's errors, the probe says so
            code, out, err = run_main(capsys, *argv[1:])
            result = strict_json(out)
            assert code == 1 and result["verdict"] == "fail" and "GL 2.1 requires" in result["detail"], err
    first = shlex.split(replays[0])
    assert first[2] == "--backend"
    code, out, _ = run_main(capsys, *first[1:3], "oracle", *first[4:])
    assert code == 0 and strict_json(out)["verdict"] == "pass"  # the oracle raises the errors GL 2.1 requires


# -- 5, 8: fixtures ---------------------------------------------------------------------------------------

def test_item5_fixtures_verify_outside_a_checkout_writes_nothing(capsys, tmp_path: Path,
                                                                 monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    code, _, err = run_main(capsys, "fixtures", "verify")
    assert code == 2 and "no fixture set at fixtures/" in err and "--fixtures DIR" in err, err
    assert list(tmp_path.iterdir()) == []


def _check_fixtures(*argv: object) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(ROOT / "fixtures" / "check_fixtures.py"), *map(str, argv)],
                          capture_output=True, text=True, timeout=120)


def test_item8_check_fixtures_refuses_what_it_cannot_check(tmp_path: Path) -> None:
    fixtures = ROOT / "fixtures"
    first = json.loads((fixtures / "index.json").read_text())["fixtures"][0]["id"]
    empty = tmp_path / "empty"
    empty.mkdir()
    odd = tmp_path / "odd"
    (odd / first).parent.mkdir(parents=True)
    (odd / f"{first}.status.json").write_text(json.dumps({"point": {"status": "segfaulted"}}))
    cases = [((tmp_path / "missing",), "no such directory"), ((empty,), "empty"),
             ((odd, "--only", "no-such-fixture"), "--only: no fixture 'no-such-fixture'"),
             ((odd, "--only", first), "status 'segfaulted' is not one of")]
    for args, words in cases:
        proc = _check_fixtures(fixtures, *args)
        assert proc.returncode == 2 and words in proc.stdout + proc.stderr, (args, proc.stdout[-500:], proc.stderr)


# -- beyond the numbered items: --version, --help, test ids without the install path -----------------------

def test_version_and_a_top_level_help_that_reads_as_help(capsys) -> None:
    from conformance.versions import package_version

    code, out, _ = run_main(capsys, "--version")
    assert code == 0 and out.strip() == f"litmus {package_version()}"
    code, out, _ = run_main(capsys, "--help")
    assert code == 0 and "usage: litmus [-h] [--version] COMMAND ..." in out
    assert "OpenGL 2.1 fixed-function lighting" in out and "examples:" in out and "exit status:" in out
    assert "One module per command" not in out  # the module's docstring is for its readers, not the user's


def test_junit_classnames_and_case_ids_carry_no_install_path(tmp_path: Path) -> None:
    """Run from / (above the packages, as from the folder that holds a virtual environment)."""
    junit, report = tmp_path / "junit.xml", tmp_path / "r"
    proc = subprocess.run([sys.executable, "-m", "conformance.commands", "run", "--backend", "oracle", "--features",
                           "diffuse", "--profile", "dev", "--probe", "point", "--report", str(report), "--junit",
                           str(junit)], cwd="/", capture_output=True, text=True, timeout=300,
                          env={**os.environ, "PYTHONPATH": str(ROOT)})
    assert proc.returncode == 0, proc.stderr[-2000:]
    classnames = set(re.findall(r'classname="([^"]*)"', junit.read_text()))
    assert classnames == {"conformance.suite.test_diffuse"}, classnames
    tests = {json.loads(line).get("test") for line in (report / "results.jsonl").read_text().splitlines()}
    assert tests - {None} == {"conformance/suite/test_diffuse.py::test_diffuse"}
