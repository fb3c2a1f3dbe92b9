"""The HTML report, end to end: real runs (a deliberately wrong backend and real Mesa llvmpipe), the report
rendered by headless Chromium, and the DOM checked against the stored results.

Two short runs are shared by every test (module fixture, about 15 s together): the wrong backend
(``tests.report_backends:PhongCrashingOnEmission``: vertex failures, image failures, a crash) and
osmesa-llvmpipe (its known specular deviation, known cases and their replay, ambiguous spot-edge cases), both
with the ``report-quick`` hypothesis profile (no shrinking: hypothesis only replays the failing example it
reports, which is not a shrinking attempt). Known deviations in every shape (combinations, coarse, fixed, a comparison
from known to fail, results from before them) come from runs built by hand at the end.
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
# one process (-n 0): these tests read, tear and splice results.jsonl, the file of a run without xdist workers
QUICK = ["--profile", "dev", "-n", "0", "--pytest-args", "-p tests.report_backends --hypothesis-profile report-quick"]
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
    assert mesa.returncode == 0, mesa.stdout[-3000:] + mesa.stderr[-3000:]  # Mesa's deviations are known, not failures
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
    info = dom.find("table", cls="run-info").text
    run_json = json.loads((report / "run.json").read_text())
    assert stored["backends"][0]["info"]["renderer"] in info and "GL_VERSION" in info
    assert run_json["command"] in info and f"{run_json['wall_s']:.1f} s" in info
    assert run_json["libraries"]["hypothesis"] in info and "litmus" in info
    assert not dom.find_all(id="incomplete")  # the run finished
    distinct = [c for c in stored["cases"] if not c.get("shrinking")]  # hypothesis's shrinking attempts apart
    totals = Counter(c["status"] for c in distinct)
    for status, n in totals.items():
        assert dom.find(data_total=status).text.strip() == f"{n} {status}"
    shrinking = len(stored["cases"]) - len(distinct)
    if shrinking:  # the report-quick profile may not shrink; the hand-built results test always does
        assert dom.find(data_total="shrinking").text.strip() == f"+{shrinking} shrinking attempts"
    assert stored["summary"]["cases"] == len(distinct) and stored["summary"]["shrinking_attempts"] == shrinking
    cells = matrix_cells(dom.find("table", cls="matrix"))
    by_cell: dict[tuple[str, str], Counter] = {}
    for c in distinct:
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
    assert proc.returncode == 1, proc.stderr[-2000:]  # the replayed case fails again: exit 1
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
    info = dom.find("table", cls="run-info").text
    assert "GL_RENDERER" in info and "llvmpipe" in info


def test_mesas_known_deviations_are_listed_with_their_counts_and_predictions(runs: dict[str, Path]) -> None:
    report = runs["mesa"]
    stored = results(report)
    known = stored["summary"]["known"]
    assert known.get("shininess-0-attenuated-specular") and not stored["summary"]["new_failures"]
    dom = dump_dom(report / "index.html")
    assert "passes" in dom.by_id("verdict").classes
    assert [e.attrs["data-known"] for e in dom.find_all(data_known=True)] == list(known)
    table = dom.find("table", cls="deviations")
    rows = {r.attrs["data-deviation"]: r for r in table.find_all("tr", data_deviation=True)}
    assert list(rows) == stored["run"]["expectations"]["deviations"]  # every deviation of the file, in its order
    for name, row in rows.items():
        assert int(row.attrs["data-cases"]) == known.get(name, 0)
    assert rows["shininess-0-attenuated-specular"].attrs["data-state"] == "reproduced"
    assert "ffvertex_prog.c" in rows["shininess-0-attenuated-specular"].text  # the cause, from the built-in file
    page = dump_dom(report / "features" / "specular_exponent.html")
    section = page.find("section", data_status="known")
    case = stored["cases"][int(section.attrs["id"].removeprefix("case-"))]
    assert case["known"] == ["shininess-0-attenuated-specular"] and case["exact_status"] == "fail"
    table = section.find("table", cls="with-predicted")
    assert [td.text for td in table.find_all("td", cls="predicted")] == [
        " ".join(f"{v:.6f}" for v in m["predicted"]) for m in case["mismatches"]]
    assert [td.text for td in table.find_all("td", cls="observed")] == [
        " ".join(f"{v:.6f}" for v in m["observed"]) for m in case["mismatches"]]


def test_filters_preset_from_the_address_hide_passing_and_other_features(runs: dict[str, Path]) -> None:
    index = runs["broken"] / "index.html"
    rows = dump_dom(index, "failed=1").find("table", cls="matrix").find_all("tr", data_feature=True)
    hidden = {r.attrs["data-feature"] for r in rows if "hidden-by-filter" in r.classes}
    bad = ("fail", "gl-error", "timeout", "crash")  # a row's worst verdict; known is not among them
    assert hidden == {r.attrs["data-feature"] for r in rows if r.attrs["data-status"] not in bad}
    assert hidden != {r.attrs["data-feature"] for r in rows}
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
    assert "1 torn last line skipped" in dom.find("table", cls="run-info").text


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


# --- known deviations: runs built by hand (records shaped as the harness writes them), rendered, the DOM checked

SCENE = {"version": 1, "lights": [{"index": 0, "position": [0.0, 0.0, 2.0, 1.0]}], "primitive": "points",
         "vertices": {"position": [[0.5, 0.0, 0.0, 0.5]]}}


def mismatch(vertex: int, expected: list, observed: list, predicted: list | None = None, reason: str = "") -> dict:
    tol = [1e-4] * 4
    ratio = max(abs(o - e) / t for o, e, t in zip(observed, expected, tol, strict=True))
    m = {"vertex": vertex, "face": "front", "expected": expected, "observed": observed, "tolerance": tol,
         "lo": expected, "hi": expected, "ratio": ratio, "reason": reason, "terms": {}}
    if predicted is not None:
        m["predicted"] = predicted
    return m


def case(feature: str, test: str, probe: str, status: str, **extra) -> dict:
    record = {"type": "case", "feature": feature, "test": test, "backend": "my-driver", "status": status,
              "probe": probe, "vertices": 3, "failed": 0, "ambiguous": 0, "worst_ratio": 0.1, "mismatches": [],
              "rule": "per channel: |observed - expected| <= 1e-5 + B", "detail": ""}
    if status != "pass":
        record["scene"] = SCENE
    record.update(extra)
    return record


def known_case(feature: str, test: str, probe: str, names: list, **extra) -> dict:
    return case(feature, test, probe, "known", known=names, exact_status="fail", model_worst_ratio=0.25,
                failed=1, worst_ratio=3800.0, mismatches=[
                    mismatch(0, [0.755542, 0.755542, 0.755542, 1.0], [0.04, 0.04, 0.04, 1.0],
                             [0.0400001, 0.0400001, 0.0400001, 1.0])], **extra)


EXPECTATIONS = {"version": 1, "backend": "my-driver", "deviations": [
    {"name": "w-undivided", "feature": "vertex_w", "model": ["eye_w_undivided"], "scene": SCENE,
     "summary": "the eye-space vertex is not divided by w", "cause": "SUB VPpli, Ppli, V uses V.w"},
    {"name": "spec-zero", "feature": "specular_exponent", "model": ["attenuated_zero_shininess_lit"],
     "scene": SCENE, "summary": "(n.VP)^(n.VP) for shininess 0", "cause": "LIT on dots"},
    {"name": "two-sided-coarse", "feature": "two_sided", "test": "test_two_sided", "probe": "feedback",
     "summary": "coarse: every failure of test_two_sided on feedback"},
    {"name": "old-bug", "feature": "diffuse", "model": ["eye_w_undivided"], "scene": SCENE,
     "summary": "a bug that was fixed", "cause": "since fixed"},
    {"name": "never-seen", "feature": "color_material", "model": ["color_material_switch_alternates"],
     "scene": SCENE, "summary": "not met in this run"}]}
REPLAY = "test_known_deviations.py::test_known_deviation"


def known_run(directory: Path, *, vertex_w_fails: bool = False, expectations: Path | None = None) -> Path:
    """A run with every kind of record: pass, ambiguous, a new failure and its shrinking attempt, known cases
    (one model, a combination, a coarse expectation), the replays (one reproduced, one fixed), test records.
    ``vertex_w_fails``: the vertex_w cases fail instead (a later run, for the comparison)."""
    directory.mkdir(parents=True)
    expectations = expectations or directory / "expectations.json"
    expectations.write_text(json.dumps(EXPECTATIONS))
    names = [d["name"] for d in EXPECTATIONS["deviations"]]
    (directory / "run.json").write_text(json.dumps({
        "backend": "my-driver", "profile": "ci", "features": ["diffuse", "specular_exponent", "vertex_w",
                                                              "two_sided", "hard_regions", "spot_cutoff"],
        "expectations": {"source": str(expectations), "deviations": names, "allow_fixed": False},
        "command": "litmus run --backend my-driver", "started": 1.7e9, "wall_s": 12.5, "finished": 1.7e9 + 13}))
    wrong = [mismatch(1, [0.5, 0.2, 0.1, 1.0], [0.9, 0.2, 0.1, 1.0])]
    if vertex_w_fails:
        vertex_w = [case("vertex_w", "test_vertex_w.py::test_vertex_w", p, "fail", failed=1, worst_ratio=3800.0,
                         mismatches=wrong) for p in ("feedback", "point")]
    else:
        vertex_w = [known_case("vertex_w", "test_vertex_w.py::test_vertex_w", p, ["w-undivided"])
                    for p in ("feedback", "point")]
    records = [
        {"type": "run", "backend": "my-driver", "info": {"vendor": "V", "renderer": "R", "version": "2.1"},
         "host": "h", "python": "3.11", "started": 1.7e9},
        case("diffuse", "test_diffuse.py::test_diffuse", "point", "pass"),
        case("spot_cutoff", "test_spot_cutoff.py::test_spot_cutoff", "point", "ambiguous", ambiguous=1,
             mismatches=[mismatch(2, [0.3, 0.3, 0.3, 1.0], [0.0, 0.0, 0.0, 1.0], reason="spot edge")]),
        case("specular_exponent", "test_specular_exponent.py::test_specular_exponent", "point", "fail", failed=1,
             worst_ratio=4000.0, mismatches=wrong),
        case("specular_exponent", "test_specular_exponent.py::test_specular_exponent", "point", "fail", failed=1,
             worst_ratio=4000.0, mismatches=wrong, shrinking=True),
        *vertex_w,
        known_case("hard_regions", "test_hard_regions.py::test_hard_region[grazing]", "point",
                   ["w-undivided", "spec-zero"]),
        case("two_sided", "test_two_sided.py::test_two_sided", "feedback", "known", known=["two-sided-coarse"],
             coarse=True, exact_status="fail", failed=1, worst_ratio=50.0, mismatches=wrong),
        known_case("vertex_w", f"{REPLAY}[w-undivided]", "point", ["w-undivided"], deviation="w-undivided",
                   fixed=False),
        case("diffuse", f"{REPLAY}[old-bug]", "point", "fail", deviation="old-bug", fixed=True,
             detail=f"deviation 'old-bug' is fixed: its minimal scene matches GL 2.1 on the point probe; remove it "
                    f"from {expectations} (or pass --allow-fixed)"),
    ]
    tests = [("test_diffuse.py::test_diffuse", "passed", "diffuse"),
             ("test_specular_exponent.py::test_specular_exponent", "failed", "specular_exponent"),
             ("test_vertex_w.py::test_vertex_w", "failed" if vertex_w_fails else "passed", "vertex_w"),
             ("test_two_sided.py::test_two_sided", "passed", "two_sided"),
             ("test_hard_regions.py::test_hard_region[grazing]", "passed", "hard_regions"),
             (f"{REPLAY}[w-undivided]", "passed", "vertex_w"), (f"{REPLAY}[old-bug]", "failed", "diffuse"),
             ("test_spot_cutoff.py::test_spot_cutoff", "skipped", "spot_cutoff")]
    records += [{"type": "test", "nodeid": n, "outcome": o, "feature": f} for n, o, f in tests]
    (directory / "results.jsonl").write_text("".join(json.dumps(r) + "\n" for r in records))
    return directory


def summary_numbers(dom: Element) -> dict[str, str]:
    return {e.attrs["data-summary"]: " ".join(e.text.split()) for e in dom.by_id("summary").find_all(data_summary=True)}


def test_the_summary_comes_first_and_counts_tests_new_failures_known_fixed_ambiguous_and_cases(
        tmp_path: Path) -> None:
    from conformance.report import write_report

    run = known_run(tmp_path / "run")
    line = write_report(run)
    dom = dump_dom(run / "index.html")
    headings = dom.find_all("h2")
    assert headings[0].text == "Summary" and headings[0] in dom.by_id("summary").children
    got = summary_numbers(dom)
    assert got["tests-passed"] == "5" and got["tests-failed"] == "2" and "1 skipped" in got["tests"]
    assert got["new-failures"] == "1: specular_exponent 1"  # the shrinking attempt is the same failure
    assert got["known"] == "3: spec-zero: 1 case, two-sided-coarse: 1 case, w-undivided: 4 cases"
    assert got["fixed"].startswith("1: old-bug") and "update the expectations" in got["fixed"]
    assert got["ambiguous"] == "1 case" and got["cases"] == "9" and got["shrinking"] == "1"
    assert "fails" in dom.by_id("verdict").classes and "1 new failure" in dom.by_id("verdict").text
    assert "1 fixed deviation still in the expectations" in dom.by_id("verdict").text
    totals = {e.attrs["data-total"]: e.text.strip() for e in dom.find_all(data_total=True)}
    assert totals == {"pass": "1 pass", "ambiguous": "1 ambiguous", "known": "5 known", "fail": "2 fail",
                      "shrinking": "+1 shrinking attempts"}
    stored = results(run)
    assert stored["summary"]["known"] == {"spec-zero": 1, "two-sided-coarse": 1, "w-undivided": 4}
    assert stored["summary"]["fixed"] == ["old-bug"] and line.startswith("5 tests passed, 2 failed")
    # the matrix: distinct cases, the shrinking attempt apart; known has a colour of its own
    cells = matrix_cells(dom.find("table", cls="matrix"))
    assert "1 fail" in cells[("specular_exponent", "point")] and "+1 shrinking" in cells[("specular_exponent", "point")]
    assert "1 known" in cells[("vertex_w", "feedback")] and "2 known" in cells[("vertex_w", "point")]
    known_cell = dom.find("table", cls="matrix").find("td", data_status="known")
    assert "known" in known_cell.classes


def test_new_failures_come_first_then_each_known_deviation_with_its_cases_and_the_fixed_one_prominently(
        tmp_path: Path) -> None:
    from conformance.report import write_report

    run = known_run(tmp_path / "run")
    write_report(run)
    dom = dump_dom(run / "index.html")
    order = [e.attrs["id"] for e in dom.iter() if e.tag == "h2" and "id" in e.attrs]
    assert order.index("failures") < order.index("known")
    listed = [e.attrs["data-feature"] for e in dom.find_all("div", cls="feature-summary")]
    assert listed == ["specular_exponent"]  # vertex_w (known), two_sided (coarse), diffuse (fixed) are not new
    block = dom.find("div", cls="feature-summary")
    assert block.attrs["data-new-failures"] == "1" and "+1 shrinking attempt" in block.find("h3").text
    assert "vertex_w" in dom.by_id("other-features").text
    table = dom.find("table", cls="deviations")
    rows = {r.attrs["data-deviation"]: r for r in table.find_all("tr", data_deviation=True)}
    assert list(rows) == [d["name"] for d in EXPECTATIONS["deviations"]]
    assert {n: (r.attrs["data-cases"], r.attrs["data-state"]) for n, r in rows.items()} == {
        "w-undivided": ("4", "reproduced"), "spec-zero": ("1", "reproduced"), "two-sided-coarse": ("1", "reproduced"),
        "old-bug": ("0", "fixed"), "never-seen": ("0", "not-seen")}
    w = rows["w-undivided"]
    assert "the eye-space vertex is not divided by w" in w.text and "SUB VPpli, Ppli, V uses V.w" in w.text
    assert "eye_w_undivided" in w.find("td", cls="model").text
    assert "3 alone; 1 as w-undivided+spec-zero" in " ".join(w.find("td", cls="count").text.split())
    assert "coarse: masks any failure of test_two_sided / feedback" in rows["two-sided-coarse"].text
    cases = results(run)["cases"]
    links = [a.attrs["href"] for a in w.find("td", cls="links").find_all("a")]
    want = [c for c in cases if "w-undivided" in (c.get("known") or [])]
    assert sorted(links) == sorted(c["page"] for c in want)
    for href in links:  # each link lands on its case's anchor on the feature page
        page, _, anchor = href.partition("#")
        assert parse((run / page).read_text()).by_id(anchor)
    banner = dom.by_id("fixed-old-bug")
    assert "fixed-banner" in banner.classes and "Update the expectations" in banner.text
    assert str(run / "expectations.json") in banner.text and "--allow-fixed" in banner.text


def test_a_known_case_names_its_deviation_its_exact_verdict_and_the_models_prediction(tmp_path: Path) -> None:
    from conformance.report import write_report

    run = known_run(tmp_path / "run")
    write_report(run)
    cases = results(run)["cases"]
    dom = dump_dom(run / "features" / "vertex_w.html")
    section = next(s for s in dom.find_all("section", cls="case") if "· point · test_vertex_w.py" in s.find("h3").text)
    record = cases[int(section.attrs["id"].removeprefix("case-"))]
    assert record["status"] == "known" and "known" in section.classes
    note = section.find("p", cls="known-note")
    assert [a.attrs["data-deviation"] for a in note.find_all("a")] == ["w-undivided"]
    assert note.find("a").attrs["href"] == "../index.html#known-w-undivided"
    assert note.find(data_exact_status=True).text == "fail" and "0.25" in note.text
    table = section.find("table", cls="mismatches")
    assert "with-predicted" in table.classes
    for m in record["mismatches"]:
        row = table.find("tr", data_vertex=str(m["vertex"]))
        assert row.find("td", cls="expected").text == " ".join(f"{v:.6f}" for v in m["expected"])
        assert table.find("td", cls="predicted").text == " ".join(f"{v:.6f}" for v in m["predicted"])
        assert table.find("td", cls="observed").text == " ".join(f"{v:.6f}" for v in m["observed"])
    assert "to the model 0.25" in section.find("h3").text and "worst ratio to GL 2.1 3800" in section.find("h3").text
    words = section.find("ul", cls="rule-numbers").text
    assert "GL 2.1's verdict is fail" in words and "against the prediction of w-undivided" in words
    combined = dump_dom(run / "features" / "hard_regions.html").find("section", cls="case")
    assert [a.text for a in combined.find("p", cls="known-note").find_all("a")] == ["w-undivided", "spec-zero"]
    assert "combination" in combined.find("p", cls="known-note").text
    coarse = dump_dom(run / "features" / "two_sided.html").find("section", cls="case")
    note = coarse.find("p", cls="known-note").text
    assert "coarse expectation two-sided-coarse" in note and "no model checked" in note
    assert "with-predicted" not in coarse.find("table", cls="mismatches").classes  # a coarse case predicts nothing
    fixed = dump_dom(run / "features" / "diffuse.html")
    assert "remove it from" in fixed.find("section", data_status="fail").find("p", cls="fixed-banner").text


def test_the_comparison_counts_each_deviation_and_each_features_new_failures_per_run(tmp_path: Path) -> None:
    from conformance.report import build_report

    before = known_run(tmp_path / "before")
    after = known_run(tmp_path / "after", vertex_w_fails=True)
    build_report([before, after], tmp_path / "out")
    dom = dump_dom(tmp_path / "out" / "index.html")
    table = dom.find("table", cls="deviations")
    counts = {r.attrs["data-deviation"]: [td.attrs["data-known-count"] for td in r.find_all("td", data_run=True)]
              for r in table.find_all("tr", data_deviation=True)}
    assert counts == {"w-undivided": ["4", "2"], "spec-zero": ["1", "1"], "two-sided-coarse": ["1", "1"],
                      "old-bug": ["0", "0"], "never-seen": ["0", "0"]}
    assert all("fixed" in r.text for r in table.find_all("tr", data_deviation="old-bug"))
    failures = {r.attrs["data-feature"]: [td.attrs["data-new-count"] for td in r.find_all("td", data_run=True)]
                for r in dom.find("table", cls="new-failures").find_all("tr", data_feature=True)}
    assert failures == {"specular_exponent": ["1", "1"], "vertex_w": ["0", "2"]}
    # known -> fail is a regression, and says so
    regressions = section_table(dom, dom.by_id("regressions-1"))
    rows = {(r.find_all("td")[0].text, r.find_all("td")[2].text): r
            for r in regressions.find_all("tr", data_feature=True)}
    assert set(rows) == {("vertex_w", "feedback"), ("vertex_w", "point")}
    for r in rows.values():
        old, new = r.find_all("td")[3:5]
        assert old.find(cls="badge").text == "known" and "w-undivided" in old.text
        assert new.find(cls="badge").text == "fail" and new.find(data_was_known=True)
    assert dom.find(data_was_known_count=True).attrs["data-was-known-count"] == "2"


def test_results_from_before_known_deviations_still_load_and_render(tmp_path: Path) -> None:
    from conformance.report import build_report, write_report

    old = tmp_path / "old"
    old.mkdir()
    records = [{"type": "run", "backend": "osmesa-llvmpipe", "info": {}, "host": "h", "started": 1.6e9},
               case("diffuse", "test_diffuse.py::test_diffuse", "point", "pass"),
               case("specular_exponent", "test_specular_exponent.py::test_specular_exponent", "point", "fail",
                    failed=1, worst_ratio=40.0, mismatches=[mismatch(0, [0.1, 0, 0, 1], [0.2, 0, 0, 1])])]
    (old / "results.jsonl").write_text("".join(json.dumps(r) + "\n" for r in records))
    (old / "run.json").write_text(json.dumps({"backend": "osmesa-llvmpipe", "profile": "dev", "command": "litmus run"}))
    write_report(old)
    dom = dump_dom(old / "index.html")
    got = summary_numbers(dom)
    assert "not recorded" in got["tests"] and got["new-failures"] == "1: specular_exponent 1"
    assert got["known"] == "0" and got["cases"] == "2"
    assert "did not record which expectations" in dom.find("p", cls="expectations-source").text
    assert "this run recorded no expectations" in dom.text and not dom.find_all("table", cls="deviations")
    stored = results(old)
    del stored["summary"], stored["tests"]  # a results.json written before both existed
    (tmp_path / "old.json").write_text(json.dumps(stored))
    build_report([tmp_path / "old.json", known_run(tmp_path / "new")], tmp_path / "out")
    table = dump_dom(tmp_path / "out" / "index.html").find("table", cls="deviations")
    cells = {r.attrs["data-deviation"]: [td.text.strip() for td in r.find_all("td", data_run=True)]
             for r in table.find_all("tr", data_deviation=True)}
    assert cells["w-undivided"] == ["—", "4"]  # the old run recorded no expectations


def test_an_expectations_file_that_is_gone_leaves_the_deviations_names(tmp_path: Path) -> None:
    from conformance.report import write_report

    source = tmp_path / "mine.json"
    run = known_run(tmp_path / "run", expectations=source)
    source.unlink()
    write_report(run)
    dom = dump_dom(run / "index.html")
    rows = dom.find("table", cls="deviations").find_all("tr", data_deviation=True)
    assert [r.attrs["data-deviation"] for r in rows] == [d["name"] for d in EXPECTATIONS["deviations"]]
    assert rows[0].attrs["data-cases"] == "4" and "not divided by w" not in rows[0].text
    assert "could not be read again" in dom.find("p", cls="expectations-source").text


def test_summary_line_says_when_a_test_failed_with_no_judged_failure() -> None:
    """A test that raised before judging anything fails the run; the line must not read as all clear."""
    from conformance.report.summary import run_summary, summary_text

    case = {"type": "case", "feature": "diffuse", "test": "t", "probe": "point", "status": "pass"}
    errored = run_summary([case], [{"nodeid": "t", "outcome": "failed"}])
    assert "with no judged failure" in summary_text(errored) and "0 new failures" in summary_text(errored)
    failing = run_summary([{**case, "status": "fail"}], [{"nodeid": "t", "outcome": "failed"}])
    assert "with no judged failure" not in summary_text(failing)
    clean = run_summary([case], [{"nodeid": "t", "outcome": "passed"}])
    assert "with no judged failure" not in summary_text(clean)


def test_summary_line_counts_the_tests_skipped_for_what_the_api_lacks() -> None:
    from conformance.report.summary import run_summary, summary_text

    case = {"type": "case", "feature": "separate_specular", "test": "t", "probe": "point", "status": "unsupported"}
    s = run_summary([case], [{"nodeid": "t", "outcome": "skipped"}, {"nodeid": "u", "outcome": "passed"}])
    assert "1 test passed, 0 failed, 1 skipped (unsupported by the API)" in summary_text(s)
    assert "skipped" not in summary_text(run_summary([], [{"nodeid": "u", "outcome": "passed"}]))
