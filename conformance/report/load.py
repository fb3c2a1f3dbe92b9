"""Reading stored results: a run directory (results*.jsonl), a results*.jsonl file or a results.json file.

A torn *last* line of a results*.jsonl is what a killed run leaves and is skipped (and counted); anything
else that is not a litmus results record is an error naming the file and line.
"""

from __future__ import annotations

import contextlib
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from conformance.verdict.case import Case, CaseFormatError

# added by the report itself: dropped when a results.json is re-read (those in KEPT_FIELDS are also written to it)
DERIVED_FIELDS = ("id", "minimal", "shown", "scene_file", "scene_text", "c_source", "replay", "page", "heatmap",
                  "pixels_js", "rule_numbers", "show_rule", "problem", "worst_values", "has_limit", "has_predicted")
KEPT_FIELDS = ("id", "page", "minimal", "scene_file", "replay")


class ReportInputError(Exception):
    """A report input that is missing or is not litmus results; the message names the file."""


@dataclass
class RunData:
    """One run's stored results and where they came from (images are relative to ``base``)."""

    label: str
    base: Path  # the directory image and bench paths are relative to
    meta: dict[str, Any] = field(default_factory=dict)  # run.json: backend, profile, command, started, wall_s
    runs: list[dict[str, Any]] = field(default_factory=list)  # "run" records: GL strings, host, libraries
    tests: list[dict[str, Any]] = field(default_factory=list)  # "test" records: a suite test's outcome
    traces: list[dict[str, Any]] = field(default_factory=list)  # "trace" records: a traced program (litmus trace)
    cases: list[dict[str, Any]] = field(default_factory=list)
    torn_lines: int = 0  # torn last lines skipped (a killed run)
    # how often, and for how long, the run rewrote its report as it went (summed over worker processes)
    report_rewrites: dict[str, float] = field(default_factory=lambda: {"count": 0, "seconds": 0.0})
    sources: list[str] = field(default_factory=list)

    @property
    def backend(self) -> str:
        return self.meta.get("backend") or next((r.get("backend") for r in self.runs if r.get("backend")), "")


def _check_case(record: Any, where: str) -> None:
    """A record of a kind the report reads: a run, test, trace or rewrite record, or a case that
    ``Case.from_json`` reads; ReportInputError naming ``where`` otherwise."""
    if isinstance(record, dict) and record.get("type") in ("run", "report_rewrites", "test", "trace"):
        return
    try:
        Case.from_json(record)
    except CaseFormatError as exc:
        raise ReportInputError(f"{where}: {exc}") from None


def _read_jsonl(path: Path, data: RunData) -> None:
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise ReportInputError(f"{path}: cannot be read: {exc}") from None
    for number, line in enumerate(lines, 1):
        if not line.strip():
            continue
        try:
            record = json.loads(line)
        except json.JSONDecodeError as exc:
            if number == len(lines):
                data.torn_lines += 1  # the line a killed run was writing
                continue
            raise ReportInputError(f"{path}, line {number}: torn or invalid JSON ({exc.msg}) before the last "
                                   "line; only the last line of a killed run may be incomplete") from None
        _check_case(record, f"{path}, line {number}")
        if record.get("type") == "report_rewrites":
            for key in data.report_rewrites:
                data.report_rewrites[key] += float(record.get(key) or 0.0)
        else:
            kept = {"run": data.runs, "test": data.tests, "trace": data.traces}
            kept.get(record.get("type"), data.cases).append(record)
    data.sources.append(str(path))


def _read_meta(directory: Path) -> dict[str, Any]:
    path = directory / "run.json"
    if not path.exists():
        return {}
    try:
        meta = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError) as exc:
        raise ReportInputError(f"{path}: not valid JSON: {exc}") from None
    if not isinstance(meta, dict):
        raise ReportInputError(f"{path}: not a litmus run.json (a JSON object was expected)")
    return meta


def load_run(path: Path, label: str | None = None, *, allow_empty: bool = False) -> RunData:
    """One run from a report directory, a results*.jsonl or a results.json; ReportInputError if it is none.

    ``allow_empty``: a directory with no results yet (a run that has not recorded a case) is an empty run.
    """
    path = Path(path)
    if not path.exists():
        raise ReportInputError(f"{path}: no such file or directory")
    if path.is_dir():
        data = RunData(label or path.name, path, meta=_read_meta(path))
        for jsonl in sorted(path.glob("results*.jsonl")):
            _read_jsonl(jsonl, data)
        if not data.sources and not allow_empty and not (path / "bench" / "charts.json").exists():
            raise ReportInputError(f"{path}: no results*.jsonl here (is it a litmus run's report directory?)")
        return data
    if path.suffix == ".jsonl":
        data = RunData(label or path.parent.name, path.parent, meta=_read_meta(path.parent))
        _read_jsonl(path, data)
        return data
    try:
        stored = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as exc:
        raise ReportInputError(f"{path}: cannot be read: {exc}") from None
    except json.JSONDecodeError as exc:
        raise ReportInputError(f"{path}: torn or invalid JSON ({exc.msg}, line {exc.lineno}); "
                               "a litmus results.json was expected") from None
    if not isinstance(stored, dict) or not isinstance(stored.get("cases"), list):
        raise ReportInputError(f"{path}: not a litmus results.json (expected an object with 'run', 'backends' "
                               "and a list 'cases')")
    data = RunData(label or path.parent.name, path.parent, meta=dict(stored.get("run") or {}),
                   runs=list(stored.get("backends") or []), tests=list(stored.get("tests") or []),
                   traces=list(stored.get("traces") or []), sources=[str(path)])
    for k, case in enumerate(stored["cases"]):
        _check_case(case, f"{path}, cases[{k}]")
        data.cases.append({key: v for key, v in case.items() if key not in DERIVED_FIELDS})
    return data


def run_expectations(data: RunData) -> dict[str, Any]:
    """The expectations a run judged with, as run.json recorded them, with each deviation's entry as written.

    {recorded: whether run.json says (an older run, or plain pytest without ``litmus run``, does not), source,
    deviations: the names, allow_fixed, entries: name -> the file's entry (summary, cause, model or test/probe),
    note: why entries are missing, if they are}. The entries are read again from the source: the built-in file
    of the backend, or the file given; a source that no longer exists or cannot be read leaves names only.
    """
    recorded = data.meta.get("expectations")
    if not isinstance(recorded, dict):
        out = {"recorded": False, "source": "", "deviations": [], "allow_fixed": False, "entries": {}, "note": ""}
        if any(c.get("known") or c.get("deviation") for c in data.cases) and data.backend:
            from conformance.deviations.expectations import builtin_source

            with contextlib.suppress(Exception):  # plain pytest writes no run.json: the built-in file is likeliest
                out["entries"] = _entries(builtin_source(data.backend), data.backend)
            out["note"] = ("run.json does not say which expectations this run used: the entries shown are the "
                           "built-in ones of the same name, where there are any")
        return out
    source = str(recorded.get("source") or "")
    names = [str(n) for n in recorded.get("deviations") or []]
    out = {"recorded": True, "source": source, "deviations": names, "allow_fixed": bool(recorded.get("allow_fixed")),
           "entries": {}, "note": ""}
    if not source:
        return out
    try:
        entries = _entries(source, data.backend)
    except Exception as exc:  # the report must not die on a file that changed or went away since the run
        out["note"] = f"{source} could not be read again ({type(exc).__name__}: {exc}): names only"
        return out
    out["entries"] = {n: entries[n] for n in names if n in entries}
    missing = [n for n in names if n not in entries]
    if missing:
        out["note"] = f"{source} no longer has {', '.join(missing)}: names only for those"
    return out


def _entries(source: str, backend: str) -> dict[str, dict[str, Any]]:
    """name -> entry as written, from the built-in file (its source is named as builtin_expectations names it)
    or a file; validated where it still parses, else read as plain JSON (a model since renamed in the oracle
    does not hide a deviation's summary)."""
    from conformance.deviations.expectations import (
        ExpectationsError,
        builtin_expectations,
        builtin_source,
        load_expectations,
        read_expectations,
    )

    builtin = source == builtin_source(backend)
    if builtin and not load_expectations(backend)["deviations"]:
        raise FileNotFoundError("no built-in file for this backend")
    if not builtin and not Path(source).is_file():
        raise FileNotFoundError("no such file")
    try:
        parsed = builtin_expectations(backend) if builtin else read_expectations(source)
        return {d.name: dict(d.raw or {}) for d in parsed.deviations}
    except (ExpectationsError, ImportError):
        raw = load_expectations(backend) if builtin else json.loads(Path(source).read_text(encoding="utf-8"))
        return {e["name"]: e for e in raw.get("deviations") or [] if isinstance(e, dict) and "name" in e}
