"""The HTML report, end to end: real runs (a deliberately wrong backend and real Mesa llvmpipe), the report
rendered by headless Chromium, and the DOM checked against the stored results.

Two short runs are shared by every test (module fixture, about 15 s together): the wrong backend
(``tests.report_backends:PhongCrashingOnEmission``: vertex failures, image failures, a crash) and
osmesa-llvmpipe (its known specular deviation, ambiguous spot-edge cases), both with the ``report-quick``
hypothesis profile (no shrinking).
"""

from __future__ import annotations

import json
import os
import shlex
import shutil
import signal
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path

import matplotlib
import numpy as np
import pytest
from PIL import Image

from conformance.vocabulary import Status
from tests.browser import Element, dump_dom, parse, screenshot
from tests.report_backends import CRASH_MESSAGE

ROOT = Path(__file__).resolve().parent.parent
BROKEN = "tests.report_backends:PhongCrashingOnEmission"
QUICK = ["--profile", "dev", "--pytest-args", "-p tests.report_backends --hypothesis-profile report-quick"]
BROKEN_FEATURES = "specular_exponent,shading_interpolation,emission"
MESA_FEATURES = "specular_exponent,shading_interpolation,spot_cutoff"


def litmus(*args: str | Path, timeout: int = 300) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "conformance.commands", *map(str, args)], cwd=ROOT,
                          capture_output=True, text=True, timeout=timeout)


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    base = tmp_path_factory.mktemp("report")
    out = {"broken": base / "broken", "mesa": base / "mesa", "base": base}
    broken = litmus("run", "--backend", BROKEN, "--features", BROKEN_FEATURES, "--report", out["broken"], *QUICK)
    assert broken.returncode == 1, broken.stdout[-3000:] + broken.stderr[-3000:]
    mesa = litmus("run", "--backend", "osmesa-llvmpipe", "--features", MESA_FEATURES, "--report", out["mesa"], *QUICK)
    assert mesa.returncode == 1, mesa.stdout[-3000:] + mesa.stderr[-3000:]  # Mesa's known specular deviation
    return out


def results(report: Path) -> dict:
    return json.loads((report / "results.json").read_text())


def images_loaded(dom: Element, *, some: bool = True) -> list[Element]:
    imgs = dom.find_all("img")
    assert imgs or not some
    broken = [i.attrs.get("src") for i in imgs if i.attrs.get("data-loaded") != "yes"]
    assert not broken, f"images that did not load: {broken}"
    assert not dom.find_all(cls="img-missing")
    return imgs


def matrix_cells(table: Element) -> dict[tuple[str, str], str]:
    header = [th.text.strip() for th in table.find_all("tr")[0].find_all("th")]
    cells = {}
    for row in table.find_all("tr", data_feature=True):
        tds = row.find_all("td")
        for name, td in zip(header[1:], tds[1:], strict=True):
            cells[(row.attrs["data-feature"], name)] = td.text
    return cells


def test_index_shows_run_information_matrix_and_totals_from_the_results(runs: dict[str, Path]) -> None:
    report = runs["broken"]
    stored = results(report)
    dom = dump_dom(report / "index.html")
    images_loaded(dom)
    info = dom.find("table", cls="info").text
    run_json = json.loads((report / "run.json").read_text())
    assert stored["backends"][0]["info"]["renderer"] in info and "GL_VERSION" in info
    assert run_json["command"] in info and f"{run_json['wall_s']:.1f} s" in info
    assert run_json["libraries"]["hypothesis"] in info and "litmus" in info
    assert not dom.find_all(id="incomplete")  # the run finished
    totals = Counter(c["status"] for c in stored["cases"])
    for status, n in totals.items():
        assert dom.find(data_total=status).text.strip() == f"{n} {status}"
    cells = matrix_cells(dom.find("table", cls="matrix"))
    by_cell: dict[tuple[str, str], Counter] = {}
    for c in stored["cases"]:
        by_cell.setdefault((c["feature"], c["probe"]), Counter())[c["status"]] += 1
    assert set(by_cell) <= set(cells)
    for key, counts in by_cell.items():
        judged = [c["worst_ratio"] for c in stored["cases"] if (c["feature"], c["probe"]) == key
                  and c["status"] in ("pass", "fail", "ambiguous")]
        for status, n in counts.items():
            assert f"{n} {status}" in cells[key], (key, cells[key])
        assert f"worst {max(judged, default=0.0):.3g}" in cells[key]
    assert cells[("emission", "image")] == "not run"
    links = {a.attrs["href"] for a in dom.find("table", cls="matrix").find_all("a")}
    assert "features/specular_exponent.html" in links and all((report / h).is_file() for h in links)


def test_failure_page_shows_the_minimal_scene_its_numbers_terms_and_a_replay_that_reproduces_it(
        runs: dict[str, Path]) -> None:
    report = runs["broken"]
    cases = results(report)["cases"]
    dom = dump_dom(report / "features" / "specular_exponent.html")
    images_loaded(dom, some=False)
    sections = dom.find_all("section", cls="case")
    minimal = [s for s in sections if s.find("h3").text.startswith("minimal failing scene")]
    assert minimal, "the minimal failing scene comes first"
    point = next(s for s in minimal if "· point ·" in s.find("h3").text)
    case = cases[int(point.attrs["id"].removeprefix("case-"))]
    assert case["status"] == "fail" and case["probe"] == "point" and case["feature"] == "specular_exponent"
    assert json.loads(point.find("pre", cls="scene-json").text) == case["scene"]
    assert f"worst ratio {case['worst_ratio']:.4g}" in point.find("h3").text
    rows = point.find("table", cls="mismatches").find_all("tr")[1:]
    assert len(rows) == len(case["mismatches"])
    for row, m in zip(rows, case["mismatches"], strict=True):
        tds = [td.text.strip() for td in row.find_all("td")]
        assert tds[0] == str(m["vertex"])
        assert tds[2] == " ".join(f"{v:.6f}" for v in m["expected"])
        assert tds[3] == " ".join(f"{v:.6f}" for v in m["observed"])
        assert tds[6] == f"{m['ratio']:.4g}"
    terms = point.find("details", cls="terms").text
    assert "specular" in terms and "n.h" in terms and "emission" in terms
    words = point.find("ul", cls="rule-numbers").text
    assert "floor" in words and "so it fails" in words
    c_text = point.find("pre", cls="c-source").text
    assert "glLightfv" in c_text and ("glDrawArrays" in c_text or "glBegin" in c_text)
    if shutil.which("gcc"):  # the C snippet compiles as printed
        (report / "snippet.c").write_text(c_text)
        cc = subprocess.run(["gcc", "-fsyntax-only", str(report / "snippet.c")], capture_output=True, text=True)
        assert cc.returncode == 0, cc.stderr
    # the one-line command replays the scene and sees the same wrong colours
    replay = shlex.split(point.find("code", cls="replay").text)
    assert replay[:2] == ["litmus", "probe"]
    proc = litmus(*replay[1:], timeout=120)
    assert proc.returncode == 0, proc.stderr[-2000:]
    colours = np.array(json.loads(proc.stdout)["colors"])
    for m in case["mismatches"]:
        np.testing.assert_allclose(colours[m["vertex"]], m["observed"], rtol=0, atol=1e-12)


def test_image_failure_has_heatmap_slider_magnifier_and_the_judged_pixel_values(runs: dict[str, Path]) -> None:
    report = runs["broken"]
    cases = results(report)["cases"]
    dom = dump_dom(report / "features" / "shading_interpolation.html")
    imgs = images_loaded(dom)
    section = next(s for s in dom.find_all("section", cls="case") if s.attrs["data-status"] == "fail")
    case = cases[int(section.attrs["id"].removeprefix("case-"))]
    assert case["probe"] == "image" and case["images"]
    kinds = {c for i in section.find_all("img", cls="px") for c in i.classes} & {"expected", "observed", "heat", "mask"}
    assert kinds == {"expected", "observed", "heat", "mask"}
    assert any(i.attrs.get("src", "").endswith("colour-scale.svg") for i in imgs)
    with np.load(report / case["images"]["pixels"]) as z:
        px = {k: z[k] for k in ("expected", "observed", "limit", "mask")}
    x, y = case["worst_pixel"]
    magnifier = section.find(cls="magnifier")
    assert magnifier.attrs.get("data-ready") == "yes" and (magnifier.attrs["data-x"], magnifier.attrs["data-y"]) == (
        str(x), str(y))
    readout = magnifier.find(cls="readout").text
    for name, label in (("expected", "expected"), ("observed", "observed"), ("limit", "limit L")):
        assert f"{label.ljust(9)} " + " ".join(f"{v:.4f}" for v in px[name][y, x]) in readout, readout
    assert "worst" in readout
    top = section.find(cls="compare").find("img", cls="top")
    assert "inset(0px 0px 0px 50%)" in top.attrs.get("style", "").replace("inset(0 0 0 50%)", "inset(0px 0px 0px 50%)")
    # the heatmap's colours are |observed - expected| / L through the colour map; unjudged pixels grey
    heat = np.asarray(Image.open(report / "heat" / f"{section.attrs['id']}.png").convert("RGB"))[::-1]
    ratio = (np.abs(px["observed"].astype(float) - px["expected"]) / np.where(px["limit"] > 0, px["limit"], 1)).max(-1)
    lut = (matplotlib.colormaps["magma"](np.linspace(0, 1, 256))[:, :3] * 255).astype(np.uint8)
    want = lut[(np.clip(ratio / 2.0, 0, 1) * 255).astype(np.uint8)]
    np.testing.assert_array_equal(heat[px["mask"]], want[px["mask"]])
    assert (heat[~px["mask"]] == (96, 110, 128)).all()
    assert ratio[y, x] == ratio[px["mask"]].max() and ratio[y, x] == pytest.approx(case["worst_ratio"], rel=1e-5)
    # the expected and observed PNGs are the judged values, lossless (observed exactly: an 8-bit framebuffer)
    observed_png = np.asarray(Image.open(report / case["images"]["observed"]))[::-1]
    np.testing.assert_array_equal(observed_png, np.round(px["observed"][..., :3] * 255).astype(np.uint8))


def test_crash_shows_signal_stderr_and_the_scene_that_caused_it(runs: dict[str, Path]) -> None:
    report = runs["broken"]
    cases = results(report)["cases"]
    crashes = [c for c in cases if c["status"] == "crash"]
    assert crashes and all(c["feature"] == "emission" and c["probe"] == "point" for c in crashes)
    dom = dump_dom(report / "index.html")
    rows = dom.find("table", cls="problems").find_all("tr", data_status="crash")
    assert len(rows) == len(crashes)
    assert "SIGSEGV" in rows[0].text and CRASH_MESSAGE in rows[0].find("pre", cls="stderr").text
    page = dump_dom(report / "features" / "emission.html")
    section = page.find("section", data_status="crash")
    case = cases[int(section.attrs["id"].removeprefix("case-"))]
    problem = section.find("table", cls="problem").text
    assert "SIGSEGV" in problem and CRASH_MESSAGE in problem
    scene = json.loads(section.find("pre", cls="scene-json").text)
    assert scene == case["scene"] and any(scene["material"]["front"]["emission"][:3])  # what the backend crashes on


def test_ambiguous_cases_are_counted_by_reason(runs: dict[str, Path]) -> None:
    report = runs["mesa"]
    cases = results(report)["cases"]
    want: Counter = Counter()
    for c in cases:
        if c["status"] == "ambiguous":
            want.update({r.strip() for m in c["mismatches"] for r in m["reason"].split(",") if r.strip()})
    assert want, "the spot-cutoff run should give ambiguous cone-edge cases"
    dom = dump_dom(report / "index.html")
    rows = dom.find("table", cls="ambiguity").find_all("tr", data_reason=True)
    got = {r.attrs["data-reason"]: int(r.find_all("td")[1].text) for r in rows}
    assert got == dict(want)
    assert "GL_RENDERER" in dom.find("table", cls="info").text and "llvmpipe" in dom.find("table", cls="info").text


def test_filters_preset_from_the_address_hide_passing_and_other_features(runs: dict[str, Path]) -> None:
    index = runs["broken"] / "index.html"
    rows = dump_dom(index, "failed=1").find("table", cls="matrix").find_all("tr", data_feature=True)
    hidden = {r.attrs["data-feature"] for r in rows if "hidden-by-filter" in r.classes}
    assert hidden == {r.attrs["data-feature"] for r in rows if r.attrs["data-status"] not in ("fail",)}
    rows = dump_dom(index, "feature=emission").find("table", cls="matrix").find_all("tr", data_feature=True)
    assert [r.attrs["data-feature"] for r in rows if "hidden-by-filter" not in r.classes] == ["emission"]
    plain = parse((runs["broken"] / "index.html").read_text())  # without JavaScript nothing is hidden
    assert not plain.find_all(cls="hidden-by-filter")


def test_screenshots_of_the_index_and_of_an_image_failure(runs: dict[str, Path], tmp_path: Path) -> None:
    keep = Path(os.environ["LITMUS_SCREENSHOTS"]) if os.environ.get("LITMUS_SCREENSHOTS") else tmp_path
    keep.mkdir(parents=True, exist_ok=True)
    index = np.asarray(Image.open(screenshot(runs["broken"] / "index.html", keep / "index.png")).convert("RGB"))
    page = np.asarray(Image.open(screenshot(runs["broken"] / "features" / "shading_interpolation.html",
                                            keep / "image-failure.png", (1280, 1400))).convert("RGB"))

    def has(picture: np.ndarray, rgb: tuple[int, int, int]) -> int:
        return int((picture == rgb).all(-1).sum())

    assert has(index, (248, 208, 208)) > 500  # failed matrix cells and headings are drawn in the fail colour
    assert has(index, (223, 243, 223)) > 100  # and passing cells in the pass colour
    assert has(page, (96, 110, 128)) > 2000  # the heatmap's unjudged grey, drawn large
    assert len(np.unique(page.reshape(-1, 3), axis=0)) > 200  # pictures, not a blank or an error page


def test_comparison_lists_regressions_fixes_and_new_failures_matched_by_feature_test_probe(
        runs: dict[str, Path]) -> None:
    out = runs["base"] / "compare"
    proc = litmus("report", runs["mesa"], runs["broken"] / "results.json", runs["mesa"] / "results.jsonl",
                  "--out", out)
    assert proc.returncode == 0, proc.stderr
    old, new = results(runs["mesa"])["cases"], results(runs["broken"])["cases"]

    def worst(cases: list[dict]) -> dict:
        out: dict = {}
        for c in cases:
            file, _, rest = c["test"].partition("::")  # the node id without its directory (pytest's rootdir)
            key = (c["feature"], f"{file.rsplit('/', 1)[-1]}::{rest}", c["probe"])
            out[key] = max(out.get(key, Status.PASS), Status.from_label(c["status"]))
        return out

    before, after = worst(old), worst(new)
    regressions = {k for k in before.keys() & after.keys() if after[k] > before[k]}
    fixes = {k for k in before.keys() & after.keys() if after[k] < before[k]}
    new_failures = {k for k in after.keys() - before.keys() if after[k] >= Status.FAIL}
    assert regressions and new_failures  # image failures where Mesa passed; emission's crash was not run before
    dom = dump_dom(out / "index.html")

    def listed(ident: str) -> set:
        section = dom.by_id(ident)
        table = section_table(dom, section)
        return {tuple(td.text for td in r.find_all("td")[:3]) for r in table.find_all("tr", data_feature=True)} \
            if table else set()

    assert listed("regressions-1") == regressions and listed("fixes-1") == fixes
    assert listed("new-1") == new_failures
    assert listed("fixes-2") == regressions  # and back again: what broke is fixed
    counts = {e.attrs["data-count"]: int(e.text.split()[0]) for e in dom.find_all(data_count=True)[:4]}
    assert counts == {"regressions": len(regressions), "fixes": len(fixes), "new_failures": len(new_failures),
                      "not_run": len(before.keys() - after.keys())}
    assert "(feature, test, probe)" in dom.text
    run_dirs = sorted((out / "runs").iterdir())
    assert len(run_dirs) == 3
    images_loaded(dump_dom(run_dirs[1] / "features" / "shading_interpolation.html"))  # copied: self-contained


def section_table(dom: Element, heading: Element) -> Element | None:
    """The table right after a heading (None where the page says "None.")."""
    siblings = next(e for e in dom.iter() if heading in e.children).children
    for e in siblings[siblings.index(heading) + 1:]:
        if isinstance(e, Element):
            return e if e.tag == "table" else None
    return None


def test_bad_inputs_exit_2_naming_the_file(tmp_path: Path, runs: dict[str, Path]) -> None:
    torn = tmp_path / "torn" / "results.json"
    torn.parent.mkdir()
    torn.write_text((runs["broken"] / "results.json").read_text()[:500])
    other = tmp_path / "other.json"
    other.write_text('{"hello": "world"}')
    middle = tmp_path / "middle" / "results.jsonl"
    middle.parent.mkdir()
    lines = (runs["broken"] / "results.jsonl").read_text().splitlines()
    middle.write_text("\n".join([lines[0], lines[1][:40], *lines[2:]]) + "\n")
    for bad, words in ((tmp_path / "missing.json", "no such file"), (torn, "torn or invalid JSON"),
                       (other, "not a litmus results.json"), (middle, "line 2")):
        proc = litmus("report", runs["broken"], bad, "--out", tmp_path / "out")
        assert proc.returncode == 2 and str(bad) in proc.stderr and words in proc.stderr, proc.stderr
    assert not (tmp_path / "out").exists()  # every input is checked before anything is written
    proc = litmus("report", tmp_path)
    assert proc.returncode == 2 and "no results*.jsonl" in proc.stderr


def test_a_killed_run_leaves_a_readable_report_and_litmus_report_completes_it(tmp_path: Path) -> None:
    report = tmp_path / "killed"
    features = "emission,ambient_scene,ambient_light,diffuse,specular_exponent,shading_interpolation,spot_cutoff"
    proc = subprocess.Popen([sys.executable, "-m", "conformance.commands", "run", "--backend", BROKEN, "--features",
                             features, "--report", str(report), *QUICK], cwd=ROOT, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        deadline = time.time() + 120
        while not (report / "index.html").exists() and proc.poll() is None and time.time() < deadline:
            time.sleep(0.05)
        assert proc.poll() is None, "the run ended before the test could kill it"
        os.killpg(proc.pid, signal.SIGKILL)  # the run and its backend worker
    finally:
        proc.wait(timeout=30)
    with (report / "results.jsonl").open("a") as f:
        f.write('{"type": "case", "feature": "diff')  # what a kill mid-write leaves
    recorded = Counter(json.loads(line)["status"] for line in (report / "results.jsonl").read_text().splitlines()[:-1]
                       if '"type": "case"' in line)
    dom = dump_dom(report / "index.html")
    assert dom.by_id("incomplete") and dom.find("table", cls="matrix")
    shown = {e.attrs["data-total"]: int(e.text.split()[0]) for e in dom.find_all(data_total=True)}
    assert shown and all(n <= recorded[s] for s, n in shown.items())  # what had finished when it was written
    rebuilt = litmus("report", report)
    assert rebuilt.returncode == 0, rebuilt.stderr
    dom = dump_dom(report / "index.html")
    assert {e.attrs["data-total"]: int(e.text.split()[0]) for e in dom.find_all(data_total=True)} == dict(recorded)
    assert "1 torn last line skipped" in dom.find("table", cls="info").text


def test_bench_charts_are_shown_even_without_results(tmp_path: Path) -> None:
    import matplotlib.pyplot as plt

    from conformance.report import write_report

    bench = tmp_path / "bench"
    bench.mkdir()
    fig, ax = plt.subplots(figsize=(3, 2))
    ax.plot([1, 2, 3], [3, 1, 2])
    fig.savefig(bench / "speed.svg", format="svg")
    plt.close(fig)
    (bench / "charts.json").write_text(json.dumps([
        {"file": "speed.svg", "title": "Oracle speed", "caption": "Vertex-lights per second, per method."},
        {"file": "gone.png", "title": "Missing", "caption": "not there"}]))
    write_report(tmp_path)
    dom = dump_dom(tmp_path / "index.html")
    section = dom.by_id("bench")
    figure = dom.find("figure", cls="bench")
    assert figure.find("img").attrs["src"] == "bench/speed.svg" and figure.find("img").attrs["data-loaded"] == "yes"
    assert "Oracle speed" in figure.text and "Vertex-lights per second, per method." in figure.text
    assert "gone.png is not in bench/" in dom.text and section
    assert litmus("report", tmp_path).returncode == 0


def test_failures_beyond_the_cap_are_listed_not_rendered(runs: dict[str, Path], tmp_path: Path,
                                                          monkeypatch: pytest.MonkeyPatch) -> None:
    import conformance.report as report_module

    copy = tmp_path / "copy"
    shutil.copytree(runs["broken"], copy)
    monkeypatch.setattr(report_module, "MAX_FAILURES_SHOWN", 1)
    report_module.write_report(copy)
    failing = [c for c in results(copy)["cases"] if c["feature"] == "specular_exponent" and c["status"] != "pass"]
    assert len(failing) > 1
    page = parse((copy / "features" / "specular_exponent.html").read_text())
    assert len(page.find_all("section", cls="case")) == 1
    listed = page.find("table", cls="more").find_all("tr", data_status=True)
    assert len(listed) == len(failing) - 1
    assert all(r.find("a").attrs["href"].startswith("../scenes/") for r in listed)


def test_report_rewrite_cost_is_read_from_the_results_and_summed_over_workers(tmp_path: Path) -> None:
    from conformance.report import load_run

    case = {"type": "case", "feature": "diffuse", "test": "t", "probe": "point", "status": "pass"}
    (tmp_path / "results-gw0.jsonl").write_text(json.dumps(case) + "\n" + json.dumps(
        {"type": "report_rewrites", "count": 2, "seconds": 0.5}) + "\n")
    (tmp_path / "results-gw1.jsonl").write_text(json.dumps({"type": "report_rewrites", "count": 3, "seconds": 1.25})
                                                + "\n")
    data = load_run(tmp_path)
    assert data.report_rewrites == {"count": 5, "seconds": 1.75}
    assert len(data.cases) == 1  # the cost is no case
