"""``litmus run``: the conformance suite through pytest, then the results merged and the report written."""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

from conformance.versions import package_version
from conformance.vocabulary import DEFAULT_BACKEND, FEATURES, PROBES, PROFILES


def add_subcommand(sub: Any) -> None:
    p = sub.add_parser("run", help="run the conformance suite against a GL implementation")
    p.add_argument("--backend", default=DEFAULT_BACKEND,
                   help=f"built-in name, package.module:Class, or entry point (default {DEFAULT_BACKEND})")
    p.add_argument("--features", default="", help="comma-separated features (default all): " + ", ".join(FEATURES))
    p.add_argument("--probe", action="append", choices=PROBES, help="probe(s) to run (repeatable; default all)")
    p.add_argument("--profile", choices=PROFILES, default="ci",
                   help="hypothesis profile: dev (quick), ci (derandomised, fixed seed), thorough (10x), "
                   "calibrate (1000 derandomised examples per test)")
    p.add_argument("--report", default=None, metavar="DIR",
                   help="report directory (default reports/<date>-<backend>)")
    p.add_argument("--junit", default=None, metavar="FILE", help="also write JUnit XML")
    p.add_argument("-n", "--workers", default=None, help="pytest-xdist workers (e.g. 2 or auto)")
    p.add_argument("--pytest-args", default="", help="extra arguments passed to pytest, as one string")
    add_expectation_arguments(p)
    p.set_defaults(func=run_command)


def add_expectation_arguments(p: argparse.ArgumentParser) -> None:
    """--expectations FILE, --no-expectations, --allow-fixed (litmus run and litmus fixtures check)."""
    group = p.add_mutually_exclusive_group()
    group.add_argument("--expectations", default=None, metavar="FILE",
                       help="known deviations to recognise, for any backend (default: the built-in file for the "
                       "backend's name; format: docs/expectations.md)")
    group.add_argument("--no-expectations", action="store_true",
                       help="recognise no known deviation: the raw view, every deviation a failure")
    p.add_argument("--allow-fixed", action="store_true",
                   help="a known deviation whose minimal scene now passes is reported as fixed, not a failure")


def expectations_of_args(args: argparse.Namespace) -> tuple[Any, str]:
    """(the Expectations the options choose, "") or (None, the usage error for a file that cannot be used)."""
    from conformance.expectations import ExpectationsError, choose_expectations

    try:
        return choose_expectations(args.backend, args.expectations, args.no_expectations), ""
    except ExpectationsError as exc:
        return None, f"--expectations: {exc}"


def _unknown_features(names: list[str]) -> str:
    """The usage error for names that are no feature, or "" when every name is one."""
    unknown = [f for f in names if f not in FEATURES]
    return f"litmus run: --features: unknown feature(s) {', '.join(unknown)}; known: {', '.join(FEATURES)}" \
        if unknown else ""


def run_command(args: argparse.Namespace) -> int:
    import shlex

    import pytest

    features = [f.strip() for f in args.features.split(",") if f.strip()]
    if problem := _unknown_features(features):
        print(problem, file=sys.stderr)
        return 2
    expectations, problem = expectations_of_args(args)
    if problem:
        print(f"litmus run: {problem}", file=sys.stderr)
        return 2
    stamp = time.strftime("%Y%m%d-%H%M%S")
    safe_backend = "".join(c if c.isalnum() or c in "-_." else "_" for c in args.backend)
    report_dir = Path(args.report or Path("reports") / f"{stamp}-{safe_backend}")
    report_dir.mkdir(parents=True, exist_ok=True)
    for old in report_dir.glob("results*.jsonl"):
        old.unlink()
    command = ["litmus", "run", *sys.argv[2:]] if sys.argv[1:2] == ["run"] else ["litmus", "run"]
    meta = {
        "backend": args.backend, "profile": args.profile, "features": features or list(FEATURES),
        "expectations": expectations.run_record(args.allow_fixed),
        "probes": args.probe or list(PROBES), "command": " ".join(shlex.quote(c) for c in command),
        "started": time.time(), "litmus_version": package_version("litmus"),
        "libraries": {name: package_version(name) for name in ("numpy", "hypothesis", "pytest", "PyOpenGL", "mpmath")},
    }
    (report_dir / "run.json").write_text(json.dumps(meta, indent=1))
    pytest_args = ["--pyargs", "conformance.suite", "--backend", args.backend, "--hypothesis-profile", args.profile,
                   "--litmus-report", str(report_dir), "-p", "no:cacheprovider", "-q", "-rN"]
    for probe in args.probe or ():
        pytest_args += ["--probe", probe]
    if features:
        pytest_args += ["-m", " or ".join(features)]
    if args.junit:
        pytest_args += ["--junitxml", args.junit]
    if args.workers:
        pytest_args += ["-n", str(args.workers)]
    if args.expectations:
        pytest_args += ["--litmus-expectations", args.expectations]
    if args.no_expectations:
        pytest_args.append("--litmus-no-expectations")
    if args.allow_fixed:
        pytest_args.append("--litmus-allow-fixed")
    pytest_args += shlex.split(args.pytest_args)
    pytest_args.append("--litmus-no-final-report")  # written below, with the wall time
    started = time.time()
    code = pytest.main(pytest_args)
    wall = time.time() - started
    from conformance.report import load_run, write_report

    (report_dir / "run.json").write_text(json.dumps({**meta, "wall_s": wall, "finished": time.time(),
                                                     "pytest_exit": int(code)}, indent=1))
    summary = write_report(report_dir, wall_s=wall)
    rewrites = load_run(report_dir, allow_empty=True).report_rewrites
    if rewrites["count"]:
        print(f"litmus: the report was rewritten {rewrites['count']:.0f} times during the run, "
              f"{rewrites['seconds']:.1f} s of {wall:.1f} s ({100 * rewrites['seconds'] / wall:.1f}%)")
    print(f"litmus: {summary}  report: {report_dir / 'index.html'}")
    if code == pytest.ExitCode.OK:
        return 0
    if code == pytest.ExitCode.TESTS_FAILED:
        return 1
    return 2
