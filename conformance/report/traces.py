"""The pages of traced programs (``litmus trace``): one per ``trace`` record, ``traces/<name>.html``, joined with
the trace's case records (feature ``traces``), and the rows of the index's table of them.

Plain data in, plain data out, like summary.py; the page's template is ``trace.html.j2``. A draw's verdict is
the worst of its probes' cases; a draw with no case was not judged, and its row says why (from the trace
record). A frame's verdict is its ``image`` case: the program's own picture, replayed by glretrace, not the
backend's. A trace's verdict is the worst of its cases, those that could not be judged (unsupported, mostly
frames whose pixels litmus cannot predict) left out unless every case is one.
"""

from __future__ import annotations

from collections import Counter, defaultdict
from collections.abc import Callable
from pathlib import Path
from typing import Any

from conformance.verdict.case import parse_status, worst_of
from conformance.vocabulary import Status

NOT_JUDGED = "not-judged"
UNSUPPORTED = Status.UNSUPPORTED.label  # a trace's verdict leaves out frames whose pixels could not be judged


def _worst(cases: list[dict[str, Any]]) -> str:
    return worst_of(parse_status(c["status"]) for c in cases).label


def _linked(case: dict[str, Any]) -> bool:
    """Whether the case has a block on its feature page (the report shows every case that did not pass)."""
    return case["status"] != Status.PASS.label or bool(case.get("fixed"))


def _draw_row(draw: dict[str, Any], cases: list[dict[str, Any]]) -> dict[str, Any]:
    cases = sorted(cases, key=lambda c: c["probe"])
    judged = [c for c in cases if c["status"] in ("pass", "fail", "ambiguous")]
    return {**draw, "cases": cases, "status": _worst(cases) if cases else NOT_JUDGED,
            "worst_ratio": max((c.get("worst_ratio") or 0.0 for c in judged), default=None),
            "known": sorted({k for c in cases for k in c.get("known") or []}),
            "links": [c for c in cases if _linked(c)]}


def trace_view(trace: dict[str, Any], cases: list[dict[str, Any]]) -> dict[str, Any]:
    """One trace record and its cases as its page shows them: per frame its verdict and its draws' rows."""
    name = trace["trace"]
    by_draw: dict[tuple[int, int], list[dict[str, Any]]] = defaultdict(list)
    by_frame: dict[int, dict[str, Any]] = {}
    for c in cases:
        if c.get("trace") != name:
            continue
        if c.get("draw") is None:
            by_frame[int(c["frame"])] = c
        else:
            by_draw[(int(c["frame"]), int(c["draw"]))].append(c)
    frames = []
    counts: Counter[str] = Counter()
    for f in trace.get("frames") or []:
        rows = [_draw_row(d, by_draw.get((int(f["frame"]), int(d["draw"])), [])) for d in f.get("draws") or []]
        counts.update(r["status"] for r in rows)
        frames.append({**f, "rows": rows, "verdict": by_frame.get(int(f["frame"])),
                       "judged": sum(1 for r in rows if r["status"] != NOT_JUDGED)})
    mine = [c for c in cases if c.get("trace") == name]
    return {**trace, "name": name, "page": f"traces/{name}.html", "frames": frames, "draw_counts": dict(counts),
            "draws": sum(len(f["rows"]) for f in frames), "judged": sum(f["judged"] for f in frames),
            "status": _worst([c for c in mine if c["status"] != UNSUPPORTED] or mine) if mine else NOT_JUDGED,
            "frame_statuses": [f["verdict"]["status"] if f["verdict"] else NOT_JUDGED for f in frames]}


def trace_views(traces: list[dict[str, Any]], cases: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Every trace of a run, in the order they were checked (a trace checked twice: its last record)."""
    last = {t["trace"]: t for t in traces}
    return [trace_view(t, cases) for t in last.values()]


def write_pages(traces: list[dict[str, Any]], cases: list[dict[str, Any]], out: Path, template: Any,
                context: dict[str, Any], write: Callable[[Path, str], None]) -> list[dict[str, Any]]:
    """Write each trace's page (``template`` rendered with the run's ``context``) with ``write(path, text)``;
    remove pages of traces no longer in the run; return the views, for the index."""
    views = trace_views(traces, cases)
    wanted = {f"{v['name']}.html" for v in views}
    if (out / "traces").is_dir():
        for old in (out / "traces").glob("*.html"):
            if old.name not in wanted:
                old.unlink()
    for v in views:
        write(out / v["page"], template.render(**{**context, "root": "../", "trace": v}))
    return views
