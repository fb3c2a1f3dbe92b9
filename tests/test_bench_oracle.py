"""``litmus bench oracle`` end to end against real Mesa: llvmpipe's own lighting timed in a child process,
interleaved with the oracle's two paths, ratios taken within each round."""

from __future__ import annotations

import json
import statistics

import pytest

from conformance.commands import main
from conformance.measure.gl_lighting_timer import GLLightingTimer


def test_bench_oracle_against_llvmpipe(capsys: pytest.CaptureFixture[str]) -> None:
    code = main(["bench", "oracle", "--vertices", "3000", "--lights", "2", "--repeat", "2", "--no-first-call",
                 "--json"])
    assert code == 0
    out = json.loads(capsys.readouterr().out)
    (c,) = out["comparisons"]
    assert "llvmpipe" in c["renderer"]
    assert set(c["rates"]) >= {"oracle fast path", "oracle general path", "llvmpipe lit draw"}
    assert all(s["min"] > 0 for s in c["rates"].values())
    assert len(c["rounds"]) == 2
    # every ratio comes from one round's own timings
    per_round = [r["general_s"] / r["fast_s"] for r in c["rounds"]]
    assert c["ratios"]["fast / general"]["median"] == pytest.approx(statistics.median(per_round))
    lit = [r["gl_lit_s"] / r["fast_s"] for r in c["rounds"]]
    assert c["ratios"]["fast / llvmpipe lit draw"]["min"] == pytest.approx(min(lit))
    assert out["reference"] and out["reference"][0]["vertex_lights_per_s"] > 0


def test_gl_timer_reports_a_dead_child_instead_of_hanging() -> None:
    with pytest.raises(RuntimeError, match="no answer"):
        GLLightingTimer(1, 10, backend="tests.broken_backends:NoSuchBackend", timeout_s=60)
