"""The command line as a whole: every command is reachable, and usage errors exit 2 with one line."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from conformance.commands import build_parser, main

ROOT = Path(__file__).resolve().parents[1]


def test_every_command_is_in_the_parser() -> None:
    sub = next(a for a in build_parser()._actions if a.dest == "command")
    assert set(sub.choices) == {"shade", "bench", "run", "report", "fixtures", "expectations", "backends", "probe",
                                "trace", "mutation"}
    bench = next(a for a in sub.choices["bench"]._actions if a.dest == "bench_target")
    assert set(bench.choices) == {"oracle", "probes", "oracle-accuracy"}


def test_python_dash_m_is_litmus() -> None:
    proc = subprocess.run([sys.executable, "-m", "conformance.commands", "--help"], cwd=ROOT, capture_output=True,
                          text=True, timeout=60)
    assert proc.returncode == 0 and "usage: litmus" in proc.stdout


def test_unknown_feature_is_a_usage_error(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    assert main(["run", "--features", "diffuse,nope", "--report", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "--features: unknown feature(s) nope; known: emission" in err
    assert not (tmp_path / "r").exists()  # nothing was started


def test_the_litmus_command_finds_a_backend_module_in_the_current_directory(tmp_path: Path) -> None:
    """As the README's broken-backend demo runs it: `litmus run --backend module:Class`, the module beside the
    caller (python -m finds it there; the installed console script must too, and so must its xdist workers)."""
    (tmp_path / "my_backend.py").write_text(
        "from conformance.backends.software.oracle import OracleBackend\n\n\n"
        "class Mine(OracleBackend):\n    def __init__(self, name='mine'):\n        super().__init__(name)\n")
    litmus = shutil.which("litmus")
    assert litmus, "the litmus console script is installed"
    proc = subprocess.run([litmus, "run", "--backend", "my_backend:Mine", "--features", "diffuse,emission",
                           "--profile", "dev", "--probe", "point", "-n", "2", "--report", str(tmp_path / "r")],
                          cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, (proc.stdout + proc.stderr)[-2000:]
    assert "0 new failures" in proc.stdout


def test_default_workers_spread_only_runs_big_enough_to_gain(monkeypatch: pytest.MonkeyPatch) -> None:
    from conformance.commands import run

    monkeypatch.setattr(run.os, "sched_getaffinity", lambda _pid: {0, 1}, raising=False)
    assert run.default_workers([]) == "2"  # every feature
    assert run.default_workers([f"f{k}" for k in range(run.MIN_FEATURES_FOR_WORKERS)]) == "2"
    assert run.default_workers(["diffuse", "emission"]) is None  # starting workers would cost more
    monkeypatch.setattr(run.os, "sched_getaffinity", lambda _pid: set(range(16)), raising=False)
    assert run.default_workers([]) == str(run.MAX_DEFAULT_WORKERS)
    monkeypatch.setattr(run.os, "sched_getaffinity", lambda _pid: {0}, raising=False)
    assert run.default_workers([]) is None
