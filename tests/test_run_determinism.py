"""The ci profile's records are the same in every run: a checkout's first run (no hypothesis cache yet), any
later one, and one spread over pytest-xdist workers judge the same examples with the same verdicts."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
FEATURES = "color_material,vertex_w,spot_cutoff"
"""Features whose drawn examples meet known Mesa deviations and ambiguous cone edges, so a changed draw shows
as a changed count of known, ambiguous and passing cases."""


def _run(report: Path, storage: Path, *args: str) -> list[str]:
    env = {**os.environ, "HYPOTHESIS_STORAGE_DIRECTORY": str(storage)}
    proc = subprocess.run([sys.executable, "-m", "conformance.commands", "run", "--backend", "osmesa-llvmpipe",
                           "--profile", "ci", "--features", FEATURES, "--report", str(report), *args],
                          cwd=ROOT, env=env, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, (proc.stdout + proc.stderr)[-3000:]
    return _records(report)


def _records(report: Path) -> list[str]:
    """Every judged case as (test, probe, status, counts, worst ratio), each test's cases in the order judged;
    tests in name order (xdist runs each test whole on one worker, in its own order)."""
    by_test: dict[str, list[str]] = {}
    for path in sorted(report.glob("results*.jsonl")):
        for line in path.read_text().splitlines():
            r = json.loads(line)
            if r["type"] == "case":
                by_test.setdefault(r["test"], []).append(json.dumps(
                    [r["probe"], r["status"], r["vertices"], r["failed"], r["ambiguous"], r["worst_ratio"]]))
    return [f"{test} {case}" for test in sorted(by_test) for case in by_test[test]]


def test_first_run_later_run_and_two_workers_judge_the_same_examples(tmp_path: Path) -> None:
    storage = tmp_path / "hypothesis"  # empty: this checkout's first run, hypothesis caches nothing yet
    first = _run(tmp_path / "first", storage, "-n", "0")
    assert (storage / "constants").is_dir(), "hypothesis should have cached the modules' literals"
    later = _run(tmp_path / "later", storage, "-n", "0")
    spread = _run(tmp_path / "spread", storage, "-n", "2")
    assert len(first) > 100
    assert {line.split('"')[3] for line in first} >= {"pass", "known"}, "the features should meet known cases"
    assert later == first
    assert spread == first
