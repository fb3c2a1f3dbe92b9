"""``litmus probe`` gives the verdict the run recorded: the replay command the report prints under a case, run as
printed, says what the case says. Both run the suite's own check (``Session.scene_verdict`` /
``Session.stream_verdict``), with the backend's own limits and the same known deviations.

Shown on scenes (a defect that fails every probe; real Mesa's known deviation, recognised by its built-in
expectations, and the same cases in a run told to recognise none, whose replay says so) and on call streams (an
order bug only a stream shows, on real Mesa)."""

from __future__ import annotations

import json
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

from conformance.commands import main

ROOT = Path(__file__).resolve().parents[1]
CASES_REPLAYED = 4  # per run: distinct cases first, then hypothesis's shrinking attempts

RUNS = {  # backend, features, the verdict of the cases replayed, litmus run's options
    "scenes-failing": ("tests.broken_backends:AttenuatedEmission", "emission", "fail", ()),
    "scenes-known": ("osmesa-llvmpipe", "vertex_w", "known", ()),  # the built-in expectations, by default
    "scenes-without-expectations": ("osmesa-llvmpipe", "vertex_w", "fail", ("--no-expectations",)),
    "streams-failing": ("conformance.backends.software.faulty:MaterialInBeginEnd", "call_order", "fail", ()),
}


def recorded_cases(report: Path, backend: str, features: str, options: tuple[str, ...]) -> list[dict]:
    """The run's non-passing cases that carry a replay command (results.json, as the report wrote it)."""
    proc = subprocess.run([sys.executable, "-m", "conformance.commands", "run", "--backend", backend, "--features",
                           features, "--profile", "ci", "--report", str(report), "-n", "0", "--shrink-steps", "5",
                           *options], cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert proc.returncode in (0, 1), proc.stdout[-3000:] + proc.stderr[-3000:]
    cases = [c for c in json.loads((report / "results.json").read_text())["cases"] if c.get("replay")]
    return sorted(cases, key=lambda c: bool(c.get("shrinking")))


@pytest.mark.parametrize("run", list(RUNS))
def test_the_printed_replay_gives_the_recorded_verdict(capsys: pytest.CaptureFixture[str], tmp_path: Path,
                                                      run: str) -> None:
    backend, features, status, options = RUNS[run]
    cases = recorded_cases(tmp_path / "r", backend, features, options)
    chosen = [c for c in cases if c["status"] == status][:CASES_REPLAYED]
    assert chosen, f"the {backend} run recorded no {status} case with a replay command"
    if "stream" in chosen[0]:
        assert all(c["probe"] == "calls" for c in chosen)
    else:
        assert {c["probe"] for c in chosen} == {"feedback", "point"}  # both vertex probes replayed
    for case in chosen:
        argv = shlex.split(case["replay"])
        assert argv[:2] == ["litmus", "probe"]
        try:
            code = main(argv[1:])
        except SystemExit as exc:  # pragma: no cover - a usage error is a failure of this test
            code = int(exc.code or 0)
        out, err = capsys.readouterr()
        replayed = json.loads(out)
        assert (replayed["verdict"], replayed.get("known", [])) == (case["status"], case.get("known", [])), \
            (case["replay"], replayed.get("detail"), case.get("detail"), err[-2000:])
        assert code == (1 if status == "fail" else 0)
        if "stream" in case:  # the same judgement, problem by problem and draw by draw
            assert replayed["problems"] == case["problems"]
            assert [d["status"] for d in replayed["draws"]] == [d["status"] for d in case["draws"]]
