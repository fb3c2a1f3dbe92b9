"""``litmus expectations starter``: a starter expectations file from a run's new failures, for review."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any


def add_subcommand(sub: Any) -> None:
    p = sub.add_parser("expectations", help="write a starter expectations file from a run's new failures")
    esub = p.add_subparsers(dest="expectations_command", required=True)
    s = esub.add_parser("starter", help="one coarse expectation per (feature, test, probe) that failed in the run, "
                        "for review: each masks every failure there until a model replaces it")
    s.add_argument("results", metavar="RESULTS", help="a run's report directory, results*.jsonl or results.json")
    s.add_argument("--out", required=True, metavar="FILE", help="the expectations file to write (not overwritten)")
    s.add_argument("--backend", default=None, help="the backend it is for (default: the run's)")
    s.set_defaults(func=starter_command)


def starter_command(args: argparse.Namespace) -> int:
    from conformance.deviations.expectations import FORMAT_VERSION, short_test_name
    from conformance.report import ReportInputError, load_run
    from conformance.vocabulary import Status

    out = Path(args.out)
    if out.exists():
        print(f"litmus expectations: --out {out}: already exists; it is not overwritten (review and merge by hand)",
              file=sys.stderr)
        return 2
    try:
        data = load_run(Path(args.results))
    except ReportInputError as exc:
        print(f"litmus expectations: {exc}", file=sys.stderr)
        return 2
    seen: dict[tuple[str, str, str], dict[str, Any]] = {}
    for case in data.cases:
        if Status.from_label(case["status"]) < Status.FAIL or case.get("fixed"):
            continue
        key = (case["feature"], short_test_name(case["test"]), case["probe"])
        entry = seen.setdefault(key, {
            "name": f"{key[0]}-{key[1]}-{key[2]}".replace("[", "-").replace("]", "").replace("_", "-"),
            "feature": key[0], "test": key[1], "probe": key[2],
            "summary": "TODO: what the implementation does wrong here. Coarse: this masks every failure of this "
                       "test and probe; write a model (conformance/deviations/scene_models.py) to recognise the bug by "
                       "its value.",
            "cases": 0, "first_detail": case.get("detail", "")})
        entry["cases"] += 1
    document = {"version": FORMAT_VERSION, "backend": args.backend or data.backend,
                "about": f"Starter expectations from {args.results}: one coarse entry per failing (feature, test, "
                         "probe). Review each before use.",
                "deviations": list(seen.values())}
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(document, indent=2) + "\n")
    print(f"litmus expectations: {len(seen)} coarse expectation(s) from {len(data.cases)} cases written to {out}")
    return 0
