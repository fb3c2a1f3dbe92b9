"""The HTML report of conformance runs, built only from the stored results (results*.jsonl / results.json).

Because it reads nothing but stored results, a report can be rebuilt after the fact, a run that was killed
still gives a report of what finished, and several runs can be compared. The site is static and
self-contained: ``index.html`` opens from disk, readable without JavaScript (which only adds the
expected/observed slider, the magnifier and the filters).

One run in directory D::

    D/index.html            the summary (tests, new failures, known deviations, fixed ones, ambiguous, cases and
                            shrinking attempts), the conformance matrix, new failures by feature, then each known
                            deviation of the run's expectations with its cases, ambiguity, crashes, charts, run
                            information
    D/features/<f>.html     every non-passing case of feature f on its own anchor (the first MAX_FAILURES_SHOWN
                            in full, the rest listed); a known case names its deviations and shows the model's
                            prediction beside GL 2.1's and the observation
    D/scenes/ heat/ pixels/ charts/ static/    scenes as JSON, heatmaps, pixel values, charts, CSS and JS
    D/images/ bench/        written by the harness and by ``litmus bench`` (copied when D is a new directory)

Several runs: OUT/index.html compares them (changes first, known to fail among the regressions; then each
deviation's known cases and each feature's new failures per run) and OUT/runs/<k>-<label>/ holds each run's
report.
"""

from __future__ import annotations

import json
import os
import shlex
import shutil
import time
from pathlib import Path
from typing import Any

from conformance.report import charts, images, summary, traces
from conformance.report.load import DERIVED_FIELDS, KEPT_FIELDS, ReportInputError, RunData, load_run, run_expectations
from conformance.versions import package_version
from conformance.vocabulary import CHECKS, FEATURES, Status
from oracle.scene_json import json_text

__all__ = ["MAX_FAILURES_SHOWN", "ReportInputError", "build_report", "load_results", "load_run", "write_report"]

MAX_FAILURES_SHOWN = 20  # per feature; the rest are listed by test, probe, status and ratio
STATIC = Path(__file__).parent / "static"


def load_results(report_dir: Path) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    """(run records, case records) from every results*.jsonl in the directory; a torn last line is skipped."""
    data = load_run(Path(report_dir), allow_empty=True)
    return data.runs, data.cases


def _write(path: Path, text: str) -> None:
    """Atomic: a reader (or a run killed meanwhile) sees the old file or the new one, never half of one."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)


def _write_if_changed(path: Path, text: str) -> None:
    """For the many small files (scenes, pixel values) that a rewrite during the run mostly leaves as they were."""
    if path.is_file() and path.read_text(encoding="utf-8") == text:
        return
    _write(path, text)


def _bytecode_cache():  # -> jinja2.BytecodeCache | None
    import jinja2

    try:
        return jinja2.FileSystemBytecodeCache()
    except (OSError, RuntimeError):  # no private folder can be made: compile every time
        return None


def _environment():  # -> jinja2.Environment
    import jinja2

    # compiled templates are kept on disk (jinja2's per-user cache folder in the temporary directory, keyed by
    # each template's source): the final report after a signal must be quick, and compiling costs most of it
    env = jinja2.Environment(loader=jinja2.PackageLoader("conformance.report", "templates"),
                             autoescape=jinja2.select_autoescape(["html", "j2"]), trim_blocks=True,
                             lstrip_blocks=True, undefined=jinja2.ChainableUndefined,
                             bytecode_cache=_bytecode_cache())
    env.filters["fmt"] = lambda v, spec="%.6g": "—" if v is None else spec % v
    env.filters["vec"] = lambda vs, spec="%.6f": " ".join(spec % v for v in (vs or []))
    env.filters["when"] = lambda t: time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime(t)) if t else "—"
    env.filters["anchor"] = lambda name: "".join(ch if ch.isalnum() or ch in "-_" else "-" for ch in str(name))
    return env


def _stream_c_source(stream: dict[str, Any], what: str) -> str:
    try:
        from oracle.calls import stream_from_json, to_c

        parsed = stream_from_json(stream)
        return to_c(type(parsed)(parsed.calls, parsed.name, what, parsed.meta))
    except Exception as exc:  # the report must not die on one stream
        return f"/* C rendering unavailable: {type(exc).__name__}: {exc} */"


def _c_source(scene: dict[str, Any], what: str) -> str:
    try:
        from oracle.calls import to_c
        from oracle.scene_calls import scene_stream
        from oracle.scene_json import scene_from_json

        return to_c(scene_stream(scene_from_json(scene, gl_ranges=False), comment=what), "litmus_scene")
    except Exception as exc:  # the report must not die on one scene
        return f"/* C rendering unavailable: {type(exc).__name__}: {exc} */"


def _copy_inputs(data: RunData, out: Path) -> None:
    """Images and bench charts next to the new report, so the site stays self-contained."""
    if data.base.resolve() == out.resolve():
        return
    for name in ("images", "bench"):
        if (data.base / name).is_dir():
            shutil.copytree(data.base / name, out / name, dirs_exist_ok=True)
    if (data.base / "run.json").is_file() and not (out / "run.json").exists():
        shutil.copy2(data.base / "run.json", out / "run.json")


def replay_options(data: RunData) -> str:
    """What a replay command adds so ``litmus probe`` recognises the known deviations the run did: nothing for the
    backend's built-in ones (the probe's default too), else ``--expectations FILE`` or ``--no-expectations``."""
    recorded = data.meta.get("expectations")
    if not isinstance(recorded, dict):
        return ""
    from conformance.deviations.expectations import builtin_source, load_expectations

    source = str(recorded.get("source") or "")
    if source:
        return "" if source == builtin_source(data.backend) else f" --expectations {shlex.quote(source)}"
    return " --no-expectations" if load_expectations(data.backend)["deviations"] else ""


def _prepare_cases(data: RunData, out: Path, backend: str) -> dict[str, list[dict[str, Any]]]:
    """Ids, minimal flags, scene files for every non-passing case; full detail for those shown."""
    cases = data.cases
    options = replay_options(data)
    for k, c in enumerate(cases):
        c["id"] = f"case-{k}"
        c["page"] = f"features/{c['feature']}.html#{c['id']}"
    summary.mark_minimal(cases)
    failures = summary.failures_by_feature(cases)
    scale_needed = False
    for items in failures.values():
        for rank, c in enumerate(items):
            if "scene" in c:
                c["scene_file"] = f"scenes/{c['id']}.json"
                _write_if_changed(out / c["scene_file"], json_text(c["scene"]))
                c["replay"] = (f"litmus probe --backend {c.get('backend') or backend}{options} --probe "
                               f"{'point' if c['probe'] == 'state' else c['probe']} {out / c['scene_file']}")
            if "stream" in c:
                c["scene_file"] = f"streams/{c['id']}.json"
                _write_if_changed(out / c["scene_file"], json_text(c["stream"]))
                c["replay"] = f"litmus probe --backend {c.get('backend') or backend}{options} {out / c['scene_file']}"
            if rank >= MAX_FAILURES_SHOWN:
                continue
            c["shown"] = True
            c["rule_numbers"] = summary.rule_numbers(c)
            c["show_rule"] = c["status"] in ("pass", "fail", "ambiguous") or (
                c["status"] == summary.KNOWN and c.get("exact_status") == "fail")
            c["has_predicted"] = any(m.get("predicted") for m in c.get("mismatches") or [])
            c["problem"] = summary.problem(c) if (c.get("exact_status") or c["status"]) in summary.PROBLEM_STATUSES \
                else None
            if "scene" in c:
                c["scene_text"] = json_text(c["scene"])
                c["c_source"] = _c_source(c["scene"], f"litmus: {c['status']} of {c['test']} ({c['probe']} probe) on "
                                                                   f"{c.get('backend') or backend}")
            if "stream" in c:
                c["input_kind"] = "call stream"
                c["c_source"] = _stream_c_source(c["stream"], f"litmus: {c['status']} of {c['test']} (call stream) "
                                                              f"on {c.get('backend') or backend}")
            if c.get("images"):
                px = images.load_pixels(data.base, c)
                if px is not None:
                    images.write_heatmap(px, out / "heat" / f"{c['id']}.png")
                    c["heatmap"] = f"heat/{c['id']}.png"
                    _write_if_changed(out / "pixels" / f"{c['id']}.js",
                                      images.pixel_script(c["id"], px, c.get("worst_pixel")))
                    c["pixels_js"] = f"pixels/{c['id']}.js"
                    c["worst_values"] = images.worst_pixel_values(px, c.get("worst_pixel"))
                    c["has_limit"] = bool(px["limit"].any())
                    c["rule_numbers"] = summary.pixel_rule_numbers(px, c.get("worst_values"))
                    scale_needed = True
    if scale_needed and not (out / "static" / "colour-scale.svg").exists():
        images.write_colour_scale(out / "static" / "colour-scale.svg")
        images.write_heat_lut(out / "static" / "heat-lut.js")
    return failures


def _copy_static(out: Path) -> None:
    (out / "static").mkdir(parents=True, exist_ok=True)
    for f in STATIC.iterdir():
        if f.is_file():
            shutil.copy2(f, out / "static" / f.name)


def _run_info(data: RunData) -> dict[str, Any]:
    meta = data.meta
    first = data.runs[0] if data.runs else {}
    profile = meta.get("profile") or ""
    command = meta.get("command") or ""
    if "--hypothesis-seed" in command:
        seed = "fixed by --hypothesis-seed in the command"
    elif profile in ("ci", "calibrate"):
        seed = "derandomised: a fixed seed per test, the same examples every run"
    elif profile in ("dev", "thorough"):
        seed = "random per test (hypothesis prints it for a failure; add --hypothesis-seed=N to fix it)"
    else:
        seed = "—"
    state = meta.get("state") or ("finished" if meta.get("finished") else "unknown" if meta else "")
    return {"backend": data.backend, "info": first.get("info") or {}, "open_error": first.get("open_error"),
            "state": state, "ended": meta.get("ended") or meta.get("finished"), "signal": meta.get("signal"),
            "not_reached": summary.not_reached(meta.get("features"), data.cases, data.tests),
            "host": first.get("host"), "python": first.get("python"), "workers": len(data.runs),
            "profile": profile, "seed": seed, "started": meta.get("started") or first.get("started"),
            "wall_s": meta.get("wall_s"), "command": command, "finished": meta.get("finished"),
            "litmus": meta.get("litmus_version") or package_version(), "libraries": meta.get("libraries") or {},
            "features": meta.get("features"), "probes": meta.get("probes"), "torn_lines": data.torn_lines,
            "sources": data.sources}


def render_run(data: RunData, out: Path, *, charts_too: bool = True, chart: bool = True, up: str = "") -> str:
    """Write one run's report into ``out`` (index, feature pages, results.json); return a one-line summary.
    ``chart=False`` leaves the error chart out (the page says ``litmus report DIR`` draws it)."""
    out.mkdir(parents=True, exist_ok=True)
    _copy_inputs(data, out)
    _copy_static(out)
    backend = data.backend
    failures = _prepare_cases(data, out, backend)
    error_chart = charts_too and chart and charts.error_distribution(data.cases, out / "charts" / "errors.svg")
    bench, bench_problems = charts.bench_charts(out)
    info = _run_info(data)
    run_summary = summary.run_summary(data.cases, data.tests)
    expectations = run_expectations(data)
    known = summary.known_deviations(data.cases, expectations["deviations"], expectations["entries"])
    context = {"run": info, "known": known, "expectations": expectations, "probes": CHECKS,
               "statuses": [s.label for s in Status], "totals": summary.totals(data.cases),
               "matrix": summary.matrix(data.cases), "probe_blind_spots": summary.PROBE_BLIND_SPOTS,
               "failures": failures,
               "new_failures": summary.new_failures(data.cases), "tests_recorded": bool(data.tests),
               "ambiguity": summary.ambiguity(data.cases), "features_described": FEATURES,
               "problems": [c for c in data.cases if c["status"] in summary.PROBLEM_STATUSES],
               "error_chart": "charts/errors.svg" if error_chart else None, "bench": bench,
               "bench_problems": bench_problems, "generated": time.time(), "max_shown": MAX_FAILURES_SHOWN,
               "up": up, "n_cases": len(data.cases), "summary": run_summary,
               "verdict": summary.run_verdict(run_summary, data.cases)}
    env = _environment()
    context["traces"] = traces.write_pages(data.traces, data.cases, out, env.get_template("trace.html.j2"), context,
                                           _write)
    if charts_too:  # the merged results; a rewrite during the run leaves them to the end
        stored = [{k: v for k, v in c.items() if k in KEPT_FIELDS or k not in DERIVED_FIELDS} for c in data.cases]
        _write(out / "results.json", json.dumps({"run": data.meta, "summary": run_summary, "backends": data.runs,
                                                 "tests": data.tests, "cases": stored, "traces": data.traces},
                                                default=str))
    for feature, items in failures.items():
        _write(out / "features" / f"{feature}.html",
               env.get_template("feature.html.j2").render(root="../", feature=feature, items=items, **context))
    _write(out / "index.html", env.get_template("index.html.j2").render(root="", **context))
    return summary.summary_text(run_summary)


def write_report(report_dir: Path, wall_s: float | None = None, *, final: bool = True, chart: bool = True) -> str:
    """Write results.json, index.html and the feature pages into report_dir; return a one-line summary.

    ``final=False`` is the cheap rewrite done while a run goes on: the same pages without the charts.
    ``chart=False``: the final pages and results without the error chart (a run stopped by a signal must end
    quickly; matplotlib costs a second or more).
    """
    report_dir = Path(report_dir)
    data = load_run(report_dir, allow_empty=True)
    if wall_s is not None:
        data.meta["wall_s"] = wall_s
    if not final and not data.meta.get("state"):  # a rewrite while plain pytest runs (no run.json says so)
        data.meta["state"] = "running"
    return render_run(data, report_dir, charts_too=final, chart=chart)


def _label(data: RunData, k: int) -> str:
    safe = "".join(ch if ch.isalnum() or ch in "-_." else "_" for ch in (data.backend or data.label))
    return f"{k + 1}-{safe}"[:80]


def build_report(inputs: list[Path], out: Path) -> str:
    """A report of one or more stored runs (directories, results*.jsonl or results.json) in ``out``.

    One input: that run's report. Several: a comparison page (changes between consecutive inputs first,
    then the matrix per run) with each run's own report under runs/. Raises ReportInputError naming the file.
    """
    out = Path(out)
    loaded = [load_run(Path(p)) for p in inputs]  # every input checked before anything is written
    if len(loaded) == 1:
        return render_run(loaded[0], out)
    out.mkdir(parents=True, exist_ok=True)
    _copy_static(out)
    runs = []
    for k, data in enumerate(loaded):
        folder = _label(data, k)
        line = render_run(data, out / "runs" / folder, up="../../")
        expectations = run_expectations(data)
        runs.append({"folder": f"runs/{folder}", "label": f"{k + 1}: {data.backend or data.label}",
                     "run": _run_info(data), "matrix": summary.matrix(data.cases), "summary": line,
                     "counts": summary.run_summary(data.cases, data.tests), "source": str(inputs[k]),
                     "expectations": expectations,
                     "deviations": expectations["deviations"] if expectations["recorded"] else None})
    comparisons = [{"before": runs[k - 1], "after": runs[k], **summary.changes(loaded[k - 1].cases, loaded[k].cases)}
                   for k in range(1, len(runs))]
    features = sorted({f for r in runs for f in r["matrix"]})
    tables = summary.per_run_tables([{"summary": r["counts"], "deviations": r["deviations"]} for r in runs])
    html = _environment().get_template("compare.html.j2").render(
        root="", runs=runs, comparisons=comparisons, features=features, probes=CHECKS, tables=tables,
        statuses=[s.label for s in Status], generated=time.time())
    _write(out / "index.html", html)
    return "; ".join(f"{r['label']}: {r['summary']}" for r in runs)
