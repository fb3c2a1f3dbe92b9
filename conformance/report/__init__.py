"""The HTML report of a conformance run, built only from the stored results (results*.jsonl).

Because it reads nothing but stored results, a report can be rebuilt after the fact, and a run that was
killed still gives a report of what finished.
"""

from __future__ import annotations

import json
import time
from collections import defaultdict
from pathlib import Path
from typing import Any

from conformance.judge import Status

MAX_FAILURES_SHOWN = 20  # per feature; the rest are listed by test and ratio only


def load_results(report_dir: Path) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    """(run records, case records) from every results*.jsonl in the directory; a torn last line is skipped."""
    runs, cases = [], []
    for path in sorted(report_dir.glob("results*.jsonl")):
        for line in path.read_text(encoding="utf-8").splitlines():
            try:
                record = json.loads(line)
            except json.JSONDecodeError:
                continue  # the line a killed run was writing
            (runs if record.get("type") == "run" else cases).append(record)
    return runs, cases


def _matrix(cases: list[dict[str, Any]]) -> dict[str, dict[str, dict[str, Any]]]:
    cells: dict[str, dict[str, dict[str, Any]]] = defaultdict(dict)
    for c in cases:
        cell = cells[c["feature"]].setdefault(c["probe"], {"counts": defaultdict(int), "worst": 0.0,
                                                           "status": Status.PASS.label})
        cell["counts"][c["status"]] += 1
        ratio = c.get("worst_ratio") or 0.0
        if c["status"] in ("pass", "fail", "ambiguous") and ratio > cell["worst"]:
            cell["worst"] = ratio
        if Status.from_label(c["status"]) > Status.from_label(cell["status"]):
            cell["status"] = c["status"]
    return cells


def _c_source(scene: dict[str, Any]) -> str:
    try:
        from conformance.glcalls import c_source
        from oracle.scene import scene_from_json

        return c_source(scene_from_json(scene, gl_ranges=False))
    except Exception as exc:  # the report must not die on one scene
        return f"/* C rendering unavailable: {type(exc).__name__}: {exc} */"


def write_report(report_dir: Path, wall_s: float | None = None) -> str:
    """Write results.json and index.html into report_dir; return a one-line summary."""
    import jinja2

    report_dir = Path(report_dir)
    runs, cases = load_results(report_dir)
    meta_path = report_dir / "run.json"
    meta = json.loads(meta_path.read_text()) if meta_path.exists() else {}
    if wall_s is not None:
        meta["wall_s"] = wall_s
    totals: dict[str, int] = defaultdict(int)
    for c in cases:
        totals[c["status"]] += 1
    failures_by_feature: dict[str, list[dict[str, Any]]] = defaultdict(list)
    scenes_dir = report_dir / "scenes"
    for k, c in enumerate(cases):
        if c["status"] == "pass" or "scene" not in c:
            continue
        c["id"] = f"case-{k}"
        failures_by_feature[c["feature"]].append(c)
    last_failure = {}
    for c in cases:  # hypothesis replays the minimal failing example last: that record is the minimal scene
        if c["status"] == "fail" and "scene" in c:
            last_failure[(c["test"], c["probe"])] = c["id"]
    for c in cases:
        c["minimal"] = last_failure.get((c.get("test"), c.get("probe"))) == c.get("id")
    for items in failures_by_feature.values():
        items.sort(key=lambda c: (not c["minimal"], -Status.from_label(c["status"]), -(c.get("worst_ratio") or 0.0)))
        for c in items[:MAX_FAILURES_SHOWN]:
            scenes_dir.mkdir(exist_ok=True)
            path = scenes_dir / f"{c['id']}.json"
            path.write_text(json.dumps(c["scene"], indent=1))
            c["scene_file"] = f"scenes/{path.name}"
            c["scene_text"] = json.dumps(c["scene"], indent=1)
            c["c_source"] = _c_source(c["scene"])
            c["replay"] = f"litmus probe --backend {c['backend']} --probe {c['probe']} {path}"
            c["shown"] = True
    (report_dir / "results.json").write_text(json.dumps({"run": meta, "backends": runs, "cases": cases},
                                                        default=str))
    env = jinja2.Environment(loader=jinja2.PackageLoader("conformance.report", "templates"),
                             autoescape=jinja2.select_autoescape(["html"]))
    from conformance.expectations import load_expectations

    known = load_expectations(meta.get("backend", ""))["deviations"]
    html = env.get_template("index.html.j2").render(
        meta=meta, known=known, probes=("feedback", "point", "image", "state"), runs=runs, totals=dict(totals),
        matrix=_matrix(cases), failures=failures_by_feature, statuses=[s.label for s in Status],
        generated=time.strftime("%Y-%m-%d %H:%M:%S"), max_shown=MAX_FAILURES_SHOWN)
    (report_dir / "index.html").write_text(html, encoding="utf-8")
    return ", ".join(f"{n} {s}" for s, n in sorted(totals.items(), key=lambda kv: Status.from_label(kv[0])))
