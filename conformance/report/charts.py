"""The report's own charts (matplotlib, Agg, SVG). The benchmark's charts come in through bench/charts.json."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

RATIO_FLOOR = 1e-4  # a value judged exactly equal is drawn here on the log scale
STATUS_COLOURS = {"pass": "#3a9a3a", "ambiguous": "#d4a000", "known": "#2462a8", "fail": "#c62828"}


def error_distribution(cases: list[dict[str, Any]], path: Path) -> bool:
    """Worst |observed - expected| / tolerance of every judged case, one row per feature, log scale. Known cases
    are drawn at their distance from GL 2.1 (beyond 1: the exact verdict failed); hypothesis's shrinking attempts
    are left out.

    Returns False (and writes nothing) when no case has a ratio to show.
    """
    judged = [c for c in cases if c["status"] in STATUS_COLOURS and c.get("worst_ratio") is not None
              and not c.get("shrinking") and (c["status"] != "known" or c.get("exact_status") == "fail")]
    if not judged:
        return False
    from matplotlib.figure import Figure  # the object API: no pyplot, no GUI backend, Agg/SVG canvases only

    features = sorted({c["feature"] for c in judged})
    row = {f: k for k, f in enumerate(features)}
    rng = np.random.default_rng(0)  # vertical jitter only, so the picture is the same every time
    height = 1.3 + 0.36 * len(features)
    fig = Figure(figsize=(8.0, height))
    fig.subplots_adjust(left=2.1 / 8.0, right=0.98, top=1 - 0.45 / height, bottom=0.6 / height)
    ax = fig.add_subplot()
    for status, colour in STATUS_COLOURS.items():
        pts = [c for c in judged if c["status"] == status]
        if not pts:
            continue
        x = np.array([max(float(c["worst_ratio"]), RATIO_FLOOR) if np.isfinite(c["worst_ratio"]) else 1e12
                      for c in pts])
        y = np.array([row[c["feature"]] for c in pts]) + rng.uniform(-0.28, 0.28, len(pts))
        ax.scatter(x, y, s=12, alpha=0.6, color=colour, label=f"{status} ({len(pts)})", edgecolors="none")
    ax.axvline(1.0, color="#444", linewidth=1, linestyle="--")
    ax.text(1.05, -0.7, "tolerance", fontsize=7, color="#444")
    ax.set_xscale("log")
    ax.set_yticks(range(len(features)), features, fontsize=8)
    ax.set_ylim(len(features) - 0.5, -1.0)
    ax.set_xlabel(f"worst |observed − expected| / tolerance per case (log; {RATIO_FLOOR:g} = exact)", fontsize=8)
    ax.grid(axis="x", which="major", alpha=0.3)
    ax.legend(fontsize=7, loc="lower left", bbox_to_anchor=(0.0, 1.0), ncol=4, frameon=False)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, format="svg")
    return True


def bench_charts(report_dir: Path) -> tuple[list[dict[str, Any]], list[str]]:
    """The benchmark's charts listed in DIR/bench/charts.json ({file, title, caption}), and problems with it."""
    path = report_dir / "bench" / "charts.json"
    if not path.exists():
        return [], []
    try:
        listed = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError) as exc:
        return [], [f"{path}: not valid JSON: {exc}"]
    if not isinstance(listed, list):
        return [], [f"{path}: a JSON list of {{file, title, caption}} was expected"]
    charts, problems = [], []
    for k, entry in enumerate(listed):
        if not isinstance(entry, dict) or not isinstance(entry.get("file"), str):
            problems.append(f"{path}[{k}]: an object with 'file' (relative to bench/) was expected")
            continue
        file = report_dir / "bench" / entry["file"]
        if Path(entry["file"]).is_absolute() or ".." in Path(entry["file"]).parts:
            problems.append(f"{path}[{k}]: {entry['file']!r} must be a name inside bench/")
            continue
        if not file.is_file():
            problems.append(f"{path}[{k}]: {entry['file']} is not in bench/")
            continue
        charts.append({"file": entry["file"], "title": str(entry.get("title") or entry["file"]),
                       "caption": str(entry.get("caption") or "")})
    return charts, problems
