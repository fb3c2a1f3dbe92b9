"""``litmus trace``: judge traced programs end to end (conformance/trace/check.py, docs/traces.md)."""

from __future__ import annotations

import argparse
import shlex
import sys
import time
from pathlib import Path
from typing import Any

from conformance.trace.programs import TIMEOUT_S
from conformance.vocabulary import DEFAULT_BACKEND

MAX_TRACE_TIMEOUT_S = 86400.0  # a day: beyond it a number is a typo


def add_subcommand(sub: Any) -> None:
    p = sub.add_parser("trace", help="judge apitrace traces (or C programs, built and traced first): every draw "
                       "re-run on a backend, every frame's pixels")
    p.add_argument("inputs", nargs="+", metavar="TRACE_OR_PROGRAM",
                   help="an apitrace .trace file, or a .c program (built with gcc against freeglut and traced under "
                   "Xvfb on llvmpipe)")
    p.add_argument("--backend", default=DEFAULT_BACKEND,
                   help=f"where the draws are re-run: as for litmus run (default {DEFAULT_BACKEND})")
    p.add_argument("--report", default=None, metavar="DIR",
                   help="report directory (default reports/<date>-trace-<backend>)")
    p.add_argument("--no-frames", action="store_true",
                   help="judge the draws only, not the frames' pixels (no replay with glretrace)")
    p.add_argument("--trace-timeout", type=float, default=TIMEOUT_S, metavar="S",
                   help=f"seconds a .c program may run while it is traced before it is taken to hang and stopped, with "
                   f"its X server (default {TIMEOUT_S:g})")
    p.add_argument("--min-judged", type=float, default=0.0, metavar="FRACTION",
                   help="fail (exit 1) when fewer than this fraction of the traces' lit draws are judged (0 to 1; "
                   "default 0: a trace with no lit draw judged fails all the same)")
    group = p.add_mutually_exclusive_group()
    group.add_argument("--expectations", default=None, metavar="FILE",
                       help="known deviations to recognise (default: the built-in file for the backend's name)")
    group.add_argument("--no-expectations", action="store_true",
                       help="recognise no known deviation: every deviation a failure")
    p.set_defaults(func=trace_command)


def trace_command(args: argparse.Namespace) -> int:
    from conformance.commands.expectation_options import expectations_of_args
    from conformance.trace.check import check_traces

    expectations, problem = expectations_of_args(args)
    if not problem and not 0 < args.trace_timeout <= MAX_TRACE_TIMEOUT_S:  # also refuses nan
        problem = f"--trace-timeout {args.trace_timeout:g}: must be more than 0 and at most {MAX_TRACE_TIMEOUT_S:g} s"
    if not problem and not 0.0 <= args.min_judged <= 1.0:  # also refuses nan
        problem = f"--min-judged {args.min_judged:g}: must be a fraction from 0 to 1"
    if problem:
        print(f"litmus trace: {problem}", file=sys.stderr)
        return 2
    safe = "".join(ch if ch.isalnum() or ch in "-_." else "_" for ch in args.backend)
    report = Path(args.report or Path("reports") / f"{time.strftime('%Y%m%d-%H%M%S')}-trace-{safe}")
    command = ["litmus", "trace", *sys.argv[2:]] if sys.argv[1:2] == ["trace"] else ["litmus", "trace", *args.inputs]
    return check_traces([Path(p) for p in args.inputs], args.backend, report, judge_frames=not args.no_frames,
                        expectations=expectations, command=" ".join(shlex.quote(c) for c in command),
                        trace_timeout=args.trace_timeout, min_judged=args.min_judged)
