"""Charts (matplotlib, Agg, SVG or PNG by the file's suffix) and the Pareto front they draw."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

__all__ = ["ERROR_FLOOR", "judged_chart", "pareto_chart", "pareto_front", "sweep_chart", "tessellation_chart"]

ERROR_FLOOR = 1e-18  # where an error of exactly 0 is drawn on a log axis


def pareto_front(points: Sequence[tuple[float, float]]) -> list[int]:
    """Indices of the points (speed, error) no other point beats: none at least as fast and at least as
    accurate, and strictly better in one. Sorted by speed."""
    front = []
    for i, (s, e) in enumerate(points):
        dominated = any(s2 >= s and e2 <= e and (s2 > s or e2 < e) for j, (s2, e2) in enumerate(points) if j != i)
        if not dominated:
            front.append(i)
    return sorted(front, key=lambda i: points[i][0])


def _save(fig: Any, path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, bbox_inches="tight")
    plt.close(fig)


def pareto_chart(rows: Sequence[dict[str, Any]], path: Path) -> list[str]:
    """Accuracy (max error over the input set, colour units) against speed (vertex-lights/s), log-log, the
    Pareto front drawn; the p99 error beside each max as a small mark. Rows with ``other_input`` (the image
    probe: pixel error on other scenes) are drawn hollow and kept out of the front. Returns the front's names."""
    pts = [(r["speed"], max(r["max_error"], ERROR_FLOOR)) for r in rows]
    same_input = [i for i, r in enumerate(rows) if not r.get("other_input")]
    front = [same_input[k] for k in pareto_front([pts[i] for i in same_input])]
    fig, ax = plt.subplots(figsize=(9, 5))
    cmap = plt.get_cmap("tab20")
    for k, (r, (s, e)) in enumerate(zip(rows, pts, strict=True)):
        marker = {"model-difference": "s", "reference": "*", "gl": "o"}.get(r["kind"], "D")
        hollow = bool(r.get("other_input"))
        label = r["name"] + (" (exact by definition)" if r["kind"] == "reference" else "")
        ax.scatter([s], [e], marker=marker, s=140 if marker == "*" else 60, zorder=3, label=label,
                   facecolors="none" if hollow else cmap(k % 20), edgecolors=cmap(k % 20))
        ax.annotate(str(k + 1), (s, e), textcoords="offset points", xytext=(5, 3), fontsize=7)
        if r.get("p99_error") is not None:
            ax.scatter([s], [max(r["p99_error"], ERROR_FLOOR)], marker="_", s=80, color=cmap(k % 20), zorder=2)
    fx, fy = zip(*[pts[i] for i in front], strict=True)
    # the best error reachable at each speed by a method at least that fast
    ax.step(fx, fy, where="pre", color="tab:red", linewidth=1, label="Pareto front", zorder=1)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("vertex-lights per second (median, 8 attenuated spot lights)")
    ax.set_ylabel("max error vs mpmath, colour units (dash: p99)")
    ax.set_title("Speed against accuracy")
    ax.grid(True, which="major", alpha=0.3)
    handles, labels = ax.get_legend_handles_labels()
    labels = [f"{k + 1}. {lab}" if k < len(rows) else lab for k, lab in enumerate(labels)]
    ax.legend(handles, labels, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, frameon=False)
    _save(fig, path)
    return [rows[i]["name"] for i in front]


def judged_chart(rows: Sequence[dict[str, Any]], path: Path) -> None:
    """Per GL method, judged cases per second (the suite's own throughput) beside the probe's scenes per second
    alone, log scale: the gap is the oracle's bounds and the judge."""
    fig, ax = plt.subplots(figsize=(9, 0.5 + 0.45 * len(rows)))
    ys = range(len(rows))
    ax.barh([y + 0.2 for y in ys], [r["probe_only"] for r in rows], height=0.4, color="tab:gray",
            label="probe alone (scenes/s)")
    ax.barh([y - 0.2 for y in ys], [r["judged"] for r in rows], height=0.4, color="tab:blue",
            label="judged cases/s: scene, probe, oracle with bounds, verdict")
    ax.set_yticks(list(ys), [r["name"] for r in rows], fontsize=8)
    ax.invert_yaxis()
    ax.set_xscale("log")
    ax.set_xlabel("per second (one scene per round trip)")
    ax.set_title("The suite's own throughput")
    ax.grid(True, axis="x", which="major", alpha=0.3)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, frameon=False)
    _save(fig, path)


def sweep_chart(summary: dict[str, Any], path: Path) -> None:
    """Error of each method along one sweep, log-log, flagged points (either side accepted) shaded."""
    fig, ax = plt.subplots(figsize=(5, 3.4))
    x = summary["x"]
    for name, errs in summary["errors"].items():
        xs = [xi for xi, e in zip(x, errs, strict=True) if e is not None]
        ys = [min(max(e, ERROR_FLOOR), 10.0) for e in errs if e is not None]
        ax.plot(xs, ys, marker=".", markersize=3, linewidth=1, label=name)
    for xi, flagged in zip(x, summary["flagged"], strict=True):
        if flagged:
            ax.axvline(xi, color="orange", alpha=0.15, linewidth=3)
    ax.set_xscale("log")
    ax.set_yscale("log")
    if summary.get("decreasing", True) and x[0] > x[-1]:
        ax.invert_xaxis()  # the singular point to the right
    ax.set_xlabel(summary["x_label"] + (" (orange: judge accepts either side / undefined)"
                                        if any(summary["flagged"]) else ""), fontsize=8)
    ax.set_ylabel("max error, colour units", fontsize=8)
    ax.set_title(summary["title"], fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=6)
    _save(fig, path)


def tessellation_chart(rows: Sequence[dict[str, Any]], path: Path) -> None:
    """Two panels: mean and max Gouraud error against triangles, and against render time."""
    fig, (a, b) = plt.subplots(1, 2, figsize=(9, 3.6))
    for sphere in sorted({r["sphere"] for r in rows}):
        rs = [r for r in rows if r["sphere"] == sphere and r["oracle_gouraud"]["mean"] is not None]
        tri = [r["triangles"] for r in rs]
        a.plot(tri, [r["oracle_gouraud"]["mean"] for r in rs], marker="o", label=f"{sphere} oracle Gouraud, mean")
        a.plot(tri, [r["oracle_gouraud"]["max"] for r in rs], marker="o", linestyle=":",
               label=f"{sphere} oracle Gouraud, max")
        gl = [r for r in rs if r.get("gl_gouraud", {}).get("mean") is not None]
        if gl:
            a.plot([r["triangles"] for r in gl], [r["gl_gouraud"]["mean"] for r in gl], marker="x",
                   label=f"{sphere} {gl[0]['gl']}, mean")
            b.plot([r["gl_render_s"] * 1e3 for r in gl], [r["gl_gouraud"]["mean"] for r in gl], marker="x",
                   label=f"{sphere} {gl[0]['gl']}")
        b.plot([r["oracle_gouraud_s"] * 1e3 for r in rs], [r["oracle_gouraud"]["mean"] for r in rs], marker="o",
               label=f"{sphere} oracle Gouraud")
    for ax in (a, b):
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=6)
        ax.set_ylabel("error vs per-pixel lighting", fontsize=8)
    a.set_xlabel("front-facing triangles", fontsize=8)
    b.set_xlabel("render time, ms (median; GL: inside the worker)", fontsize=8)
    a.set_title("Tessellation against error", fontsize=10)
    b.set_title("Render time against error (mean)", fontsize=10)
    _save(fig, path)
