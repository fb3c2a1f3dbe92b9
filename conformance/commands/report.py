"""``litmus report``: rebuild a run's HTML report from its stored results, or compare several runs."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any


def add_subcommand(sub: Any) -> None:
    p = sub.add_parser("report", help="rebuild a run's HTML report from its stored results (also after a killed run), "
                       "or compare several runs")
    p.add_argument("inputs", nargs="+", metavar="RESULTS",
                   help="a run's report directory (results*.jsonl), a results*.jsonl or a results.json; with one "
                   "directory and no --out the report is rebuilt in place")
    p.add_argument("--out", default=None, metavar="DIR",
                   help="write the report here; several inputs give a comparison (changes first) with each run's "
                   "report under DIR/runs/")
    p.set_defaults(func=report_command)


def report_command(args: argparse.Namespace) -> int:
    from conformance.report import ReportInputError, build_report, load_run, write_report

    inputs = [Path(p) for p in args.inputs]
    missing = [p for p in inputs if not p.exists()]
    if missing:
        print(f"litmus report: {missing[0]}: no such file or directory", file=sys.stderr)
        return 2
    try:
        if args.out is None:
            if len(inputs) > 1 or not inputs[0].is_dir():
                print("litmus report: --out DIR is needed unless a single report directory is rebuilt in place",
                      file=sys.stderr)
                return 2
            out = inputs[0]
            load_run(out)  # a clear error for a directory that holds no results
            summary = write_report(out)
        else:
            out = Path(args.out)
            summary = build_report(inputs, out)
    except ReportInputError as exc:
        print(f"litmus report: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:  # the output cannot be written (read-only, /proc, a file where a folder should be)
        where = exc.filename or (args.out or args.inputs[0])
        print(f"litmus report: cannot write the report to {where}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    print(f"litmus: {summary}  report: {out / 'index.html'}")
    return 0
