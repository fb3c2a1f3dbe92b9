"""What the report says about stored cases: the matrix, the failures to show, ambiguity reasons, crashes,
and the changes between runs. Plain data in, plain data out (the templates render it)."""

from __future__ import annotations

import re
from collections import Counter, defaultdict
from typing import Any

import numpy as np

from conformance.vocabulary import PIXEL_COUNT_FRACTION, Status
from conformance.vocabulary import TOLERANCE_FLOOR as FLOOR

PROBLEM_STATUSES = ("crash", "timeout", "gl-error")


def status_of(case: dict[str, Any]) -> Status:
    return Status.from_label(case["status"])


def matrix(cases: list[dict[str, Any]]) -> dict[str, dict[str, dict[str, Any]]]:
    """feature -> probe -> {counts by status, worst ratio among judged values, worst status}."""
    cells: dict[str, dict[str, dict[str, Any]]] = defaultdict(dict)
    for c in cases:
        cell = cells[c["feature"]].setdefault(c["probe"], {"counts": Counter(), "worst": 0.0,
                                                           "status": Status.PASS.label, "cases": 0})
        cell["counts"][c["status"]] += 1
        cell["cases"] += 1
        ratio = c.get("worst_ratio") or 0.0
        if c["status"] in ("pass", "fail", "ambiguous") and ratio > cell["worst"]:
            cell["worst"] = ratio
        if status_of(c) > Status.from_label(cell["status"]):
            cell["status"] = c["status"]
    return dict(cells)


def mark_minimal(cases: list[dict[str, Any]]) -> None:
    """Hypothesis replays the minimal failing example last: that record of each (test, probe) is the minimal."""
    last: dict[tuple[str, str], int] = {}
    for k, c in enumerate(cases):
        if c["status"] == "fail" and "scene" in c:
            last[(c["test"], c["probe"])] = k
    for k, c in enumerate(cases):
        c["minimal"] = last.get((c["test"], c["probe"])) == k


def failures_by_feature(cases: list[dict[str, Any]]) -> dict[str, list[dict[str, Any]]]:
    """Non-passing cases per feature, minimal scenes first, then by status (worst first) and ratio."""
    out: dict[str, list[dict[str, Any]]] = defaultdict(list)
    for c in cases:
        if c["status"] != "pass":
            out[c["feature"]].append(c)
    for items in out.values():
        items.sort(key=lambda c: (not c.get("minimal"), -status_of(c), -(c.get("worst_ratio") or 0.0)))
    return dict(out)


def ambiguity(cases: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Why cases were ambiguous: per reason (discontinuity), how many cases and recorded vertices, which features."""
    reasons: dict[str, dict[str, Any]] = {}
    for c in cases:
        if c["status"] != "ambiguous":
            continue
        seen_here = set()
        for m in c.get("mismatches") or []:
            for why in filter(None, (w.strip() for w in (m.get("reason") or "").split(","))):
                entry = reasons.setdefault(why, {"reason": why, "cases": 0, "vertices": 0, "features": Counter(),
                                                 "examples": []})
                entry["vertices"] += 1
                if why not in seen_here:
                    seen_here.add(why)
                    entry["cases"] += 1
                    entry["features"][c["feature"]] += 1
                    if len(entry["examples"]) < 5:
                        entry["examples"].append(c)
        if not seen_here:  # an ambiguous verdict without recorded reasons (e.g. an image)
            entry = reasons.setdefault("(no reason recorded)", {"reason": "(no reason recorded)", "cases": 0,
                                                               "vertices": 0, "features": Counter(), "examples": []})
            entry["cases"] += 1
            entry["features"][c["feature"]] += 1
            if len(entry["examples"]) < 5:
                entry["examples"].append(c)
    return sorted(reasons.values(), key=lambda e: -e["cases"])


_SIGNAL = re.compile(r"killed by (SIG[A-Z0-9]+)|exit(?:ed with)? status (-?\d+)")  # conformance/backends/worker.py


def problem(case: dict[str, Any]) -> dict[str, str]:
    """A crash / timeout / GL error split into what happened, the signal, and the worker's stderr."""
    detail = case.get("detail") or ""
    what, _, stderr = detail.partition("; stderr: ")
    match = _SIGNAL.search(what)
    signal = (match.group(1) or f"exit status {match.group(2)}") if match else ""
    if not signal and case["status"] == "timeout":
        signal = "SIGKILL, sent by litmus at the time limit"
    return {"what": what, "signal": signal, "stderr": stderr}


def rule_numbers(case: dict[str, Any]) -> list[str]:
    """The tolerance rule's numbers at the worst recorded value, in words."""
    lines = []
    if case["probe"] in ("feedback", "point"):
        failing = [m for m in case.get("mismatches") or [] if not m.get("reason")] or case.get("mismatches") or []
        if failing:
            m = max(failing, key=lambda m: m.get("ratio") or 0.0)
            diffs = [abs(o - e) for o, e in zip(m["observed"], m["expected"], strict=False)]
            ch = max(range(len(diffs)), key=lambda i: diffs[i] / m["tolerance"][i] if m["tolerance"][i] else 0.0)
            name = "RGBA"[ch] if ch < 4 else str(ch)
            tol = m["tolerance"][ch]
            lines.append(f"worst: vertex {m['vertex']} ({m['face']}), channel {name}: |observed - expected| = "
                         f"{diffs[ch]:.6g}; tolerance = {FLOOR:g} (floor) + B {max(tol - FLOOR, 0.0):.6g} "
                         f"(the oracle's bound for this vertex) = {tol:.6g}; ratio {m['ratio']:.4g}, "
                         f"{'so it fails' if not m.get('reason') else 'but ' + m['reason'] + ': ambiguous'}")
        if case.get("vertices"):
            lines.append(f"{case.get('failed', 0)} of {case['vertices']} vertices beyond their tolerance, "
                         f"{case.get('ambiguous', 0)} ambiguous")
    return lines


def pixel_rule_numbers(px: dict[str, Any], worst: dict[str, Any] | None) -> list[str]:
    """The pixel rule's two limits with this image's numbers, recomputed from the stored judged values."""

    from conformance.report.images import ratio_image

    ratio = ratio_image(px)
    judged = int(px["mask"].sum())
    over_soft, over_hard = int(np.nansum(ratio > 1.0)), int(np.nansum(ratio > 2.0))
    allowed = max(1, int(PIXEL_COUNT_FRACTION * judged))
    lines = [f"limit 1: {over_hard} of {judged} judged pixels beyond 2 L (allowed 0)"
             f"{', fails' if over_hard else ', holds'}",
             f"limit 2: {over_soft} beyond L (allowed {allowed} = max(1, 0.5% of {judged}))"
             f"{', fails' if over_soft > allowed else ', holds'}"]
    if worst and any(worst["limit"]):
        quantum = 1.0 / 255.0
        lines.append(f"worst pixel x={worst['x']}, y={worst['y']}: L = 1/255 ({quantum:.5f}) + T + |grad c| / 8 = "
                     f"({', '.join(f'{v:.5f}' for v in worst['limit'])}) per channel; |observed - expected| / L = "
                     f"{worst['ratio']:.4g}")
    return lines


def case_key(case: dict[str, Any]) -> tuple[str, str, str]:
    """How runs are matched: hypothesis's examples differ between runs, so by (feature, test, probe).

    The test is its node id without the directory, which depends on pytest's rootdir (where the run started).
    """
    file, sep, rest = case["test"].partition("::")
    return (case["feature"], file.rsplit("/", 1)[-1] + sep + rest, case["probe"])


def outcomes(cases: list[dict[str, Any]]) -> dict[tuple[str, str, str], dict[str, Any]]:
    """Per key: the worst status over its cases, the worst ratio, how many cases, a case to link to."""
    out: dict[tuple[str, str, str], dict[str, Any]] = {}
    for c in cases:
        o = out.setdefault(case_key(c), {"status": Status.PASS, "worst": 0.0, "cases": 0, "case": None})
        o["cases"] += 1
        if status_of(c) > o["status"] or o["case"] is None:
            o["status"] = max(o["status"], status_of(c))
            o["case"] = c
        if c["status"] in ("pass", "fail", "ambiguous"):
            o["worst"] = max(o["worst"], c.get("worst_ratio") or 0.0)
    return out


def changes(before: list[dict[str, Any]], after: list[dict[str, Any]]) -> dict[str, list[dict[str, Any]]]:
    """piglit-style changes from one run to the next: regressions, fixes, new failures, no longer run."""
    old, new = outcomes(before), outcomes(after)
    out: dict[str, list[dict[str, Any]]] = {"regressions": [], "fixes": [], "new_failures": [], "not_run": []}
    for key in sorted(set(old) | set(new)):
        o, n = old.get(key), new.get(key)
        row = {"feature": key[0], "test": key[1], "probe": key[2], "old": o, "new": n}
        if o is None:
            if n["status"] >= Status.FAIL:
                out["new_failures"].append(row)
        elif n is None:
            out["not_run"].append(row)
        elif n["status"] > o["status"]:
            out["regressions"].append(row)
        elif n["status"] < o["status"]:
            out["fixes"].append(row)
    return out
