"""``litmus bench``: the quick end-to-end run against real Mesa (llvmpipe, softpipe's hanging feedback), the
Pareto front, the one-ulp nudge and the sweeps' content."""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from conformance.commands import main
from conformance.measure.charts import pareto_front
from conformance.measure.sweeps import SWEEPS, run_sweep, sweep_summary
from conformance.measure.verdict_stability import nudge_scene
from oracle.scene import Light, Material, Materials, Scene, Vertices


def test_pareto_front_on_a_constructed_table() -> None:
    # (speed, error): c is beaten by b (faster and more accurate); d ties b's speed with a worse error;
    # e is the fastest; a is the most accurate
    points = [(1.0, 1e-16), (100.0, 1e-8), (50.0, 1e-6), (100.0, 1e-7), (1e4, 1e-2)]
    assert pareto_front(points) == [0, 1, 4]
    assert pareto_front([(1.0, 1.0)]) == [0]
    assert pareto_front([(2.0, 1.0), (2.0, 1.0)]) == [0, 1]  # equal points do not dominate each other


def test_nudge_moves_every_set_number_by_one_float32_ulp_within_gl_ranges() -> None:
    light = Light(index=0, position=(1.0, 2.0, 3.0, 1.0), spot_cutoff=90.0, spot_exponent=128.0,
                  linear_attenuation=0.5)
    scene = Scene(lights=(light,), material=Materials(Material(shininess=128.0)),
                  vertices=Vertices([[0.25, 0.5, 0.0, 1.0]], [[0.0, 0.6, 0.8]]), primitive="points")
    nudged = nudge_scene(scene, np.random.default_rng(0))
    n = nudged.lights[0]
    assert n.spot_cutoff < 90.0 and n.spot_exponent < 128.0  # at a range limit: inward
    assert nudged.material.front.shininess < 128.0
    for a, b in ((light.position, n.position), (scene.vertices.position[0], nudged.vertices.position[0]),
                 (scene.vertices.normal[0], nudged.vertices.normal[0])):
        for x, y in zip(a, b, strict=True):
            x32 = np.float32(x)
            if x == 0.0:
                assert y == 0.0  # a zero is a state switch in Mesa, not rounding: kept
            else:
                assert np.float32(y) in (np.nextafter(x32, np.float32(np.inf)), np.nextafter(x32, np.float32(-np.inf)))
    zeros = nudge_scene(scene, np.random.default_rng(0), nudge_zeros=True)
    assert zeros.vertices.position[0][2] != 0.0
    assert n.index == 0 and nudged.viewport == scene.viewport


def test_sweeps_find_where_float32_fails_and_float64_does_not() -> None:
    s = sweep_summary(run_sweep(SWEEPS["half_vector"](10), gl=None))
    f64, f32 = s["worst"]["oracle float64"]["error"], s["worst"]["oracle float32"]["error"]
    assert f32 > 100 * f64 and f32 > 1e-7
    assert "Phong (lecture)" in s["errors"]  # a specular sweep: Phong drawn, as a model difference
    spot = sweep_summary(run_sweep(SWEEPS["spot_edge"](10), gl=None))
    assert any(spot["flagged"]) and not all(spot["flagged"])  # near the edge the judge accepts either side
    assert "Phong (lecture)" not in spot["errors"]


@pytest.fixture(scope="module")
def quick_bench(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict, list, object]:
    out = tmp_path_factory.mktemp("bench")
    code = main(["bench", "--quick", "--backends", "osmesa-llvmpipe,osmesa-softpipe", "--report", str(out),
                 "--chart", str(out / "front.png"), "--stability"])
    assert code == 0
    return json.loads((out / "bench" / "bench.json").read_text()), \
        json.loads((out / "bench" / "charts.json").read_text()), out


def test_quick_bench_measures_every_method_and_charts_it(quick_bench: tuple) -> None:
    bench, manifest, out = quick_bench
    acc, thr = bench["accuracy"]["methods"], bench["throughput"]["methods"]
    # float64 beats float32 on the hard regions, by orders of magnitude
    assert acc["oracle float64"]["hard_regions"]["max_abs"] * 1e4 < acc["oracle float32"]["hard_regions"]["max_abs"]
    assert acc["oracle float64"]["all"]["max_ulp32"] < 1.0
    assert acc["Phong (lecture)"]["all"]["max_abs"] > acc["oracle float32"]["all"]["max_abs"]  # a model difference
    # llvmpipe measured through each probe, softpipe's feedback not measurable (it hangs or crashes) with why
    for probe in ("feedback", "point", "image"):
        assert thr[f"osmesa-llvmpipe {probe}"]["vertex_lights_per_s"]["median"] > 0
    assert acc["osmesa-llvmpipe point"]["all"]["channels"] > 0
    assert "not measurable" in acc["osmesa-softpipe feedback"]["unavailable"]
    assert thr["oracle float64"]["vertex_lights_ratio_to_float64"] == 1.0
    assert thr["mpmath reference"]["vertex_lights_ratio_to_float64"] < 0.1
    # the chart's front is the one computed from the table, and the reference (exact) is on it
    rows = [r for r in bench["pareto"] if not r["other_input"]]
    expected = [rows[i]["name"] for i in pareto_front([(r["speed"], max(r["max_error"], 1e-18)) for r in rows])]
    assert bench["pareto_front"] == expected and "mpmath reference" in expected
    # charts: every manifest entry is a real SVG with a computed caption; the --chart file is a PNG
    # the suite's own throughput: every measurable GL method judged end to end, slower than its probe alone
    for probe in ("feedback", "point", "image"):
        judged, raw = thr[f"osmesa-llvmpipe {probe}"]["judged"], thr[f"osmesa-llvmpipe {probe}"]["scenes_per_s"]
        assert judged["cases"] == sum(judged["verdicts"].values()) > 0
        assert 0 < judged["judged_cases_per_s"] < raw["max"]
        assert 0.99 < sum(judged["share"].values()) <= 1.0
    assert {"pass"} <= set(thr["osmesa-llvmpipe point"]["judged"]["verdicts"])
    assert {"pass"} <= set(thr["osmesa-llvmpipe image"]["judged"]["verdicts"])
    assert {m["file"] for m in manifest} >= {"pareto.svg", "judged.svg", "tessellation.svg",
                                             *(f"sweep-{n}.svg" for n in SWEEPS)}
    for m in manifest:
        assert ET.parse(out / "bench" / m["file"]).getroot().tag.endswith("svg")
        assert m["title"] and any(ch.isdigit() for ch in m["caption"])
    assert (out / "front.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (out / "index.html").exists()


def test_quick_bench_sweeps_and_tessellation_content(quick_bench: tuple) -> None:
    bench, _, _ = quick_bench
    sw = bench["sweeps"]
    assert set(sw) == set(SWEEPS)
    for s in sw.values():
        assert "osmesa-llvmpipe point" in s["errors"] and len(s["errors"]["oracle float64"]) == len(s["x"])
    shin = sw["shininess"]["worst_unflagged"]
    assert shin["osmesa-llvmpipe point"]["error"] > 10 * shin["oracle float32"]["error"]  # pow via exp2/log2
    rows = [r for r in bench["tessellation"]["rows"] if r["sphere"] == "lit_sphere"]
    means = [r["oracle_gouraud"]["mean"] for r in rows]
    assert means == sorted(means, reverse=True) and means[-1] < means[0] / 3  # finer is closer to per-pixel
    assert all(r["gl_vs_oracle_gouraud"]["max"] < 2.5 / 255 for r in rows)  # llvmpipe's Gouraud = the oracle's


def test_quick_bench_verdict_stability(quick_bench: tuple) -> None:
    stab = quick_bench[0]["stability"]
    rr = stab["repeated_run"]
    assert rr["cases"] > 0 and rr["identical"], rr["differences"]
    nudge = stab["nudge"]
    assert nudge["scenes"] > 0 and nudge["changed"] == nudge["changed_on_ambiguous"] + nudge["changed_elsewhere"]
    assert nudge["changed_elsewhere"] == 0, nudge["changes"]


def test_bench_rejects_bad_options(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["bench", "--parts", "accuracy,speed"]) == 2
    assert "speed" in capsys.readouterr().err
    assert main(["bench", "--backends", "nosuch"]) == 2
    assert "nosuch" in capsys.readouterr().err
    assert main(["bench", "--chart", "x.pdf"]) == 2
    assert ".svg or .png" in capsys.readouterr().err


def test_bench_probes_measures_each_probe_and_the_boundary(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["bench", "probes", "--backend", "oracle", "--small", "8", "--large", "300", "--probe", "point",
                 "image"]) == 0
    out = capsys.readouterr().out
    rows = [line.split() for line in out.splitlines() if line.startswith("oracle ") and "in process" not in line]
    assert sorted((r[1], " ".join(r[2:-3])) for r in rows) == sorted(
        (probe, kind) for probe in ("point", "image")
        for kind in ("small, batched", "small, 1 per call", "large (300 v, 8 lights)"))
    for r in rows:
        assert float(r[-3]) > 0 and float(r[-2]) > 0 and float(r[-1]) >= 0.5  # scenes/s, vertex-lights/s, ratio


def test_bench_oracle_accuracy_prints_a_row_per_region_and_checks_the_bound(
        capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["bench", "oracle-accuracy", "--cases", "3", "--regions", "grazing,spot_edge"]) == 0
    out = capsys.readouterr().out
    rows = {line.split()[0]: line.split() for line in out.splitlines()[2:] if line.split()
            and line.split()[0] in ("grazing", "spot_edge")}
    assert set(rows) == {"grazing", "spot_edge"}
    for r in rows.values():
        assert int(r[1]) == 3 and int(r[8]) == 0  # 3 cases drawn, no channel beyond max(4 ulp, bound)
    assert "reference throughput" in out
    assert main(["bench", "oracle-accuracy", "--regions", "nowhere"]) == 2
    assert "--regions: unknown region(s) nowhere" in capsys.readouterr().err
