"""What the report says about stored cases: the matrix, the failures to show, ambiguity reasons, crashes,
and the changes between runs. Plain data in, plain data out (the templates render it)."""

from __future__ import annotations

import re
from collections import Counter, defaultdict
from typing import Any

import numpy as np

from conformance.verdict.case import parse_status, worst_of
from conformance.vocabulary import PIXEL_COUNT_FRACTION, Status
from conformance.vocabulary import TOLERANCE_FLOOR as FLOOR

PROBLEM_STATUSES = ("crash", "timeout", "gl-error")
KNOWN = Status.KNOWN.label


def status_of(case: dict[str, Any]) -> Status:
    """A stored case's verdict (its record's status label, checked when the run was loaded)."""
    return parse_status(case["status"])


def distinct(cases: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """The cases themselves, without hypothesis's attempts to shrink a failure it had already raised."""
    return [c for c in cases if not c.get("shrinking")]


def not_reached(features: Any, cases: list[dict[str, Any]], tests: list[dict[str, Any]]) -> list[str]:
    """The run's features (as run.json lists them) of which no test or case was recorded: not reached by a run
    that stopped early, or with no test for the probes chosen."""
    if not isinstance(features, list):
        return []
    seen = {c.get("feature") for c in cases} | {t.get("feature") for t in tests}
    return [f for f in features if f not in seen]


def totals(cases: list[dict[str, Any]]) -> dict[str, int]:
    """Distinct cases by verdict (shrinking attempts are counted apart, by run_summary)."""
    return dict(Counter(c["status"] for c in distinct(cases)))


def is_new_failure(case: dict[str, Any]) -> bool:
    """A failure no expectation explains: fail, gl-error, timeout or crash, not the replay of a fixed deviation
    (that one is reported as fixed)."""
    return status_of(case) >= Status.FAIL and not case.get("fixed")


PROBE_BLIND_SPOTS: dict[str, str] = {
    "feedback": "nothing the vertex tolerance (1e-5 + the propagated bound) admits; not rasterisation",
    "point": "the back face (points are always front-facing); nothing the vertex tolerance admits",
    "image": "errors below its tolerance of at least 1/255: a bias of 0.002, colours computed at 10 bits; edge "
             "pixels (interior pixels only)",
    "calls": "only call-stream state, draws and errors: no lighting equation term on its own",
    "state": "what glGet* returns: nothing of the colours computed",
}
"""Per matrix column: the kinds of defect that probe cannot see, so a pass in it alone is read for what it is
(conformance/defects.py's Bias0002 and TenBitColours pass the image probe and fail the vertex probes)."""


def matrix(cases: list[dict[str, Any]]) -> dict[str, dict[str, dict[str, Any]]]:
    """feature -> probe -> {distinct cases by status, shrinking attempts, worst ratio among judged values, worst
    status}. The worst ratio and status take the shrinking attempts in too: they are failures all the same."""
    cells: dict[str, dict[str, dict[str, Any]]] = defaultdict(dict)
    for c in cases:
        cell = cells[c["feature"]].setdefault(c["probe"], {"counts": Counter(), "worst": 0.0, "shrinking": 0,
                                                           "fixed": 0, "status": Status.PASS.label, "cases": 0,
                                                           "model_worst": None})
        cell["fixed"] += 1 if c.get("fixed") else 0
        if c.get("shrinking"):
            cell["shrinking"] += 1
        else:
            cell["counts"][c["status"]] += 1
            cell["cases"] += 1
        ratio = c.get("worst_ratio") or 0.0
        if c["status"] in ("pass", "fail", "ambiguous") and ratio > cell["worst"]:
            cell["worst"] = ratio
        if c["status"] == KNOWN and c.get("model_worst_ratio") is not None:  # a known case's distance from its model
            cell["model_worst"] = max(cell["model_worst"] or 0.0, c["model_worst_ratio"])
        cell["status"] = worst_of([parse_status(cell["status"]), status_of(c)]).label
    return dict(cells)


def mark_minimal(cases: list[dict[str, Any]]) -> None:
    """Hypothesis replays the minimal failing example last: that record of each (test, probe) is the minimal.
    A known deviation's replay is not hypothesis's: its scene is minimal by construction, and not marked; nor is
    a traced program's draw (litmus trace), which is the program's, not shrunk."""
    last: dict[tuple[str, str], int] = {}
    for k, c in enumerate(cases):
        if c["status"] == "fail" and ("scene" in c or "stream" in c) and not c.get("deviation") and not c.get("trace"):
            last[(c["test"], c["probe"])] = k
    for k, c in enumerate(cases):
        c["minimal"] = last.get((c["test"], c["probe"])) == k


def _order(c: dict[str, Any]) -> tuple:
    return (not c.get("minimal"), -status_of(c), bool(c.get("shrinking")), -(c.get("worst_ratio") or 0.0))


def failures_by_feature(cases: list[dict[str, Any]]) -> dict[str, list[dict[str, Any]]]:
    """Non-passing cases per feature (a fixed deviation's replay too, whatever its status), minimal scenes first,
    then by status (worst first), distinct cases before shrinking attempts, and ratio."""
    out: dict[str, list[dict[str, Any]]] = defaultdict(list)
    for c in cases:
        if c["status"] != "pass" or c.get("fixed"):
            out[c["feature"]].append(c)
    for items in out.values():
        items.sort(key=_order)
    return dict(out)


def new_failures(cases: list[dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """feature -> {distinct new failures, shrinking attempts among them, the cases (minimal first)}."""
    out: dict[str, dict[str, Any]] = {}
    for c in cases:
        if is_new_failure(c):
            entry = out.setdefault(c["feature"], {"cases": 0, "shrinking": 0, "items": []})
            entry["shrinking" if c.get("shrinking") else "cases"] += 1
            entry["items"].append(c)
    for entry in out.values():
        entry["items"].sort(key=_order)
    return dict(sorted(out.items()))


def coarse_text(entry: dict[str, Any]) -> str:
    """What a coarse expectation (no model) masks, in words."""
    probe = entry.get("probe") or ""
    return f"coarse: masks any failure of {entry.get('test') or '?'} / {probe or 'every probe'}"


CASE_LINKS = 8  # per deviation and feature on the index; the rest are on the feature page


def known_deviations(cases: list[dict[str, Any]], names: list[str],
                     entries: dict[str, dict[str, Any]]) -> list[dict[str, Any]]:
    """Each deviation of the run's expectations (and any other a case names), with its known cases in this run.

    ``entries``: the expectations file's entries by name, as written ({} where the file could not be read).
    Per deviation: its distinct known cases (alone or in a combination), those per feature, its replay records,
    and its state: fixed, reproduced, replay-failed (the minimal scene gave another wrong value) or not seen.
    """
    order = list(dict.fromkeys([*names, *(n for c in cases for n in (c.get("known") or [])),
                                *(c["deviation"] for c in cases if c.get("deviation"))]))
    out = []
    for name in order:
        entry = entries.get(name) or {}
        mine = [c for c in distinct(cases) if c["status"] == KNOWN and name in (c.get("known") or [])]
        by_feature: dict[str, list[dict[str, Any]]] = defaultdict(list)
        for c in mine:
            by_feature[c["feature"]].append(c)
        replays = [c for c in cases if c.get("deviation") == name]
        fixed = any(c.get("fixed") for c in replays)
        failed = [c for c in replays if is_new_failure(c)]
        coarse = (bool(entry) and not entry.get("model")) or any(c.get("coarse") for c in mine)
        model = coarse_text(entry) if coarse and entry else ", ".join(entry.get("model") or [])
        out.append({
            "name": name, "entry": entry, "listed": name in names, "feature": entry.get("feature", ""),
            "summary": entry.get("summary", ""), "cause": entry.get("cause", ""), "model": model, "coarse": coarse,
            "expected": str(entry.get("expected") or ""), "observed": str(entry.get("observed") or ""),
            "cases": len(mine), "alone": sum(1 for c in mine if len(c.get("known") or []) == 1),
            "combinations": dict(Counter("+".join(c["known"]) for c in mine if len(c["known"]) > 1)),
            "by_feature": dict(sorted(by_feature.items())), "replays": replays, "fixed": fixed,
            "fixed_detail": next((c.get("detail") or "" for c in replays if c.get("fixed")), ""),
            "state": "fixed" if fixed else "replay-failed" if failed else "reproduced" if mine else "not-seen",
        })
    return out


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


_SIGNAL = re.compile(r"killed by (SIG[A-Z0-9]+)|exit(?:ed with)? status (-?\d+)")  # isolation/worker.py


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
    """The tolerance rule's numbers at the worst recorded value, in words (a known case: against GL 2.1, then
    against the model's prediction)."""
    lines = []
    known = case["status"] == KNOWN
    if case["probe"] in ("feedback", "point"):
        failing = [m for m in case.get("mismatches") or [] if not m.get("reason")] or case.get("mismatches") or []
        if failing:
            m = max(failing, key=lambda m: m.get("ratio") or 0.0)
            diffs = [abs(o - e) for o, e in zip(m["observed"], m["expected"], strict=False)]
            ch = max(range(len(diffs)), key=lambda i: diffs[i] / m["tolerance"][i] if m["tolerance"][i] else 0.0)
            name = "RGBA"[ch] if ch < 4 else str(ch)
            tol = m["tolerance"][ch]
            if m.get("reason"):
                verdict = f"but {m['reason']}: ambiguous"
            else:
                verdict = f"so GL 2.1's verdict is {case.get('exact_status') or 'fail'}" if known else "so it fails"
            lines.append(f"worst: vertex {m['vertex']} ({m['face']}), channel {name}: |observed - expected| = "
                         f"{diffs[ch]:.6g}; tolerance = {FLOOR:g} (floor) + B {max(tol - FLOOR, 0.0):.6g} "
                         f"(the oracle's bound for this vertex) = {tol:.6g}; ratio {m['ratio']:.4g}, "
                         f"{verdict}")
        if case.get("vertices"):
            lines.append(f"{case.get('failed', 0)} of {case['vertices']} vertices beyond their tolerance, "
                         f"{case.get('ambiguous', 0)} ambiguous")
    if known and case.get("model_worst_ratio") is not None:
        lines.append(f"against the prediction of {' + '.join(case.get('known') or [])}: worst |observed - "
                     f"predicted| / tolerance = {case['model_worst_ratio']:.4g}, within the model's tolerance: known")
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
    """Per key: the worst status over its cases, the worst ratio, how many distinct cases, a case to link to,
    and the deviations its known cases were known under."""
    out: dict[tuple[str, str, str], dict[str, Any]] = {}
    for c in cases:
        o = out.setdefault(case_key(c), {"status": Status.PASS, "worst": 0.0, "cases": 0, "case": None,
                                         "known": []})
        o["cases"] += 0 if c.get("shrinking") else 1
        if c["status"] == KNOWN:
            o["known"] = sorted({*o["known"], *(c.get("known") or [])})
        if status_of(c) > o["status"] or o["case"] is None:
            o["status"] = worst_of([o["status"], status_of(c)])
            o["case"] = c
        if c["status"] in ("pass", "fail", "ambiguous"):
            o["worst"] = max(o["worst"], c.get("worst_ratio") or 0.0)
    return out


def changes(before: list[dict[str, Any]], after: list[dict[str, Any]]) -> dict[str, list[dict[str, Any]]]:
    """piglit-style changes from one run to the next: regressions, fixes, new failures, no longer run.

    Known sits between unsupported and fail, so a key whose cases go from known to fail (no deviation explains
    them any more) is a regression, and one from fail to known a fix; such rows say so (``was_known``,
    ``now_known``)."""
    old, new = outcomes(before), outcomes(after)
    out: dict[str, list[dict[str, Any]]] = {"regressions": [], "fixes": [], "new_failures": [], "not_run": []}
    for key in sorted(set(old) | set(new)):
        o, n = old.get(key), new.get(key)
        row = {"feature": key[0], "test": key[1], "probe": key[2], "old": o, "new": n,
               "was_known": bool(o and n and o["status"] == Status.KNOWN and n["status"] >= Status.FAIL),
               "now_known": bool(o and n and o["status"] >= Status.FAIL and n["status"] == Status.KNOWN)}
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


def per_run_tables(runs: list[dict[str, Any]]) -> dict[str, list[dict[str, Any]]]:
    """For a comparison: each deviation's known-case count per run, and each feature's new failures per run.

    ``runs``: per run {"summary": run_summary(...), "deviations": the names its expectations listed, or None
    where the run recorded no expectations}. A cell is {"count", "fixed", "listed"} (None: the run recorded no
    expectations and no case names it).
    """
    names = list(dict.fromkeys(n for r in runs for n in [*(r["deviations"] or []), *r["summary"]["known"],
                                                         *r["summary"]["fixed"]]))
    deviations = []
    for name in names:
        cells = []
        for r in runs:
            listed = r["deviations"] is not None and name in r["deviations"]
            count = r["summary"]["known"].get(name, 0)
            fixed = name in r["summary"]["fixed"]
            cells.append({"count": count, "fixed": fixed, "listed": listed}
                         if listed or count or fixed or r["deviations"] is not None else None)
        deviations.append({"name": name, "cells": cells})
    features = sorted({f for r in runs for f in r["summary"]["new_failures"]})
    failures = [{"feature": f, "counts": [r["summary"]["new_failures"].get(f, 0) for r in runs]} for f in features]
    return {"deviations": deviations, "new_failures": failures}


def run_summary(cases: list[dict[str, Any]], tests: list[dict[str, Any]]) -> dict[str, Any]:
    """What a reader counts: tests passed and failed, new failures by feature, each known deviation with its
    cases, fixed deviations, ambiguous cases; hypothesis's shrinking attempts apart from the distinct cases."""
    own = distinct(cases)
    new = Counter(c["feature"] for c in own if is_new_failure(c))
    known: Counter[str] = Counter()
    for c in own:
        if c["status"] == KNOWN:
            known.update(c.get("known") or [])
    tested = Counter(t["outcome"] for t in tests)
    return {"tests": {"passed": tested.get("passed", 0), "failed": tested.get("failed", 0),
                      "skipped": tested.get("skipped", 0)},
            "cases": len(own), "shrinking_attempts": len(cases) - len(own),
            "new_failures": dict(sorted(new.items())), "known": dict(sorted(known.items())),
            "fixed": sorted({c["deviation"] for c in cases if c.get("fixed")}),
            "ambiguous": sum(1 for c in own if c["status"] == Status.AMBIGUOUS.label)}


def run_verdict(s: dict[str, Any], cases: list[dict[str, Any]]) -> dict[str, Any]:
    """Whether the run fails, as its exit status says (docs/expectations.md), and why, in words."""
    reasons = []
    new = sum(s["new_failures"].values())
    if new:
        reasons.append(f"{new} new failure{'s' if new != 1 else ''}")
    failing_fixed = sorted({c["deviation"] for c in cases if c.get("fixed") and status_of(c) >= Status.FAIL})
    if failing_fixed:
        reasons.append(f"{len(failing_fixed)} fixed deviation{'s' if len(failing_fixed) != 1 else ''} still in the "
                       "expectations")
    if s["tests"]["failed"] and not reasons:
        reasons.append(f"{s['tests']['failed']} failed test{'s' if s['tests']['failed'] != 1 else ''}")
    return {"fails": bool(reasons), "reasons": reasons}


def _count(n: int, noun: str) -> str:
    return f"{n} {noun}" if n == 1 else f"{n} {noun}s"


def summary_text(s: dict[str, Any]) -> str:
    """run_summary as one line for the terminal."""
    tests = f"{_count(s['tests']['passed'], 'test')} passed, {s['tests']['failed']} failed"
    if s["tests"].get("skipped"):  # the suite skips a test only for a feature the backend's API lacks
        tests += f", {s['tests']['skipped']} skipped (unsupported by the API)"
    new = sum(s["new_failures"].values())
    if s["tests"]["failed"] and not new and not s["fixed"]:  # a test that errored before any case was judged
        tests += " (with no judged failure: an error in the test, see its output)"
    new_text = _count(new, "new failure") + (" (" + ", ".join(f"{f} {n}" for f, n in s["new_failures"].items())
                                             + ")" if new else "")
    known = _count(len(s["known"]), "known deviation") + " reproduced" + (
        " (" + ", ".join(f"{k}: {_count(n, 'case')}" for k, n in s["known"].items()) + ")" if s["known"] else "")
    fixed = f"{len(s['fixed'])} fixed" + (" (" + ", ".join(s["fixed"]) + ")" if s["fixed"] else "")
    return (f"{tests}; {new_text}; {known}; {fixed}; {s['ambiguous']} ambiguous; {_count(s['cases'], 'case')} "
            f"(+{_count(s['shrinking_attempts'], 'shrinking attempt')})")
