"""``litmus run``: the conformance suite through pytest, then the results merged and the report written."""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path
from typing import Any

from conformance.commands.backends import positive_seconds
from conformance.commands.expectation_options import add_expectation_arguments, expectations_of_args
from conformance.versions import package_version
from conformance.vocabulary import DEFAULT_BACKEND, FEATURES, PROBES, PROFILES

PACKAGES_ROOT = Path(__file__).resolve().parents[2]
"""The folder holding the conformance package: site-packages, or the source checkout."""


def add_subcommand(sub: Any) -> None:
    p = sub.add_parser("run", help="run the conformance suite against a GL implementation")
    p.add_argument("--backend", default=DEFAULT_BACKEND,
                   help=f"built-in name, package.module:Class, or entry point (default {DEFAULT_BACKEND})")
    p.add_argument("--features", default="", help="comma-separated features (default all): " + ", ".join(FEATURES))
    p.add_argument("--probe", action="append", choices=PROBES, help="probe(s) to run (repeatable; default all)")
    p.add_argument("--profile", choices=PROFILES, default="ci",
                   help="hypothesis profile: dev (quick), ci (derandomised, fixed seed), thorough (10x), "
                   "calibrate (1000 derandomised examples per test)")
    p.add_argument("--shrink-seconds", type=positive_seconds, default=None, metavar="S",
                   help="how long hypothesis may shrink each failing test's example (default: 30 s in dev and ci, "
                   "60 s in calibrate, 300 s in thorough); a failure found on a busy machine shrinks less in the "
                   "same time, so give more where the minimal example matters")
    p.add_argument("--shrink-steps", type=_positive_count, default=None, metavar="N",
                   help="at most N successful shrinks of each failing test's example (hypothesis's default 500): "
                   "with the ci or calibrate profile the example shown is then the same however fast the machine")
    p.add_argument("--report", default=None, metavar="DIR",
                   help="report directory (default reports/<date>-<backend>); one that holds an earlier run is "
                   "refused unless --replace, one another run is writing to always")
    p.add_argument("--replace", action="store_true",
                   help="delete the earlier run in --report DIR (results, pages, scenes) before this one starts")
    p.add_argument("--junit", default=None, metavar="FILE", help="also write JUnit XML")
    p.add_argument("-n", "--workers", default=None,
                   help="pytest-xdist workers: a number, auto or 0 (one process). Default: one per CPU this "
                   "process may use, at most 4, when all features or at least 9 run; one process otherwise")
    p.add_argument("--pytest-args", default="", help="extra arguments passed to pytest, as one string")
    add_expectation_arguments(p)
    p.set_defaults(func=run_command)


def _positive_count(text: str) -> int:
    """argparse type: a whole number above 0 (anything else is a usage error, exit 2, naming the value)."""
    if not text.isdigit() or int(text) == 0:
        raise argparse.ArgumentTypeError(f"{text!r}: a whole number, more than 0")
    return int(text)


def forget_suite_modules() -> None:
    """Drop the suite's test modules an earlier run in this process imported (litmus fixtures reads their
    examples, the tests of litmus run it in process): hypothesis takes a test's settings from the profile current
    when its module is imported, so pytest must import them afresh under this run's profile."""
    for name in [m for m in sys.modules if m.startswith("conformance.suite.")]:
        del sys.modules[name]


def _unknown_features(names: list[str]) -> str:
    """The usage error for names that are no feature, or "" when every name is one."""
    unknown = [f for f in names if f not in FEATURES]
    return f"litmus run: --features: unknown feature(s) {', '.join(unknown)}; known: {', '.join(FEATURES)}" \
        if unknown else ""


def backend_problem(name: str) -> str:
    """Why ``--backend name`` cannot be used (an unknown name, a module that is not there), or ""."""
    import importlib.util

    from conformance.backends.registry import BUILTINS, entry_point_specs, resolve

    try:
        spec = resolve(name)
    except ValueError as exc:
        return str(exc)
    if name in BUILTINS or name in entry_point_specs():
        return ""
    module = spec.target.partition(":")[0]
    try:
        found = importlib.util.find_spec(module)
    except (ImportError, ValueError) as exc:
        return f"backend {name!r}: module {module!r} cannot be found: {exc}"
    return "" if found is not None else f"backend {name!r}: no module named {module!r} (is it on PYTHONPATH?)"


def _workers_problem(workers: str | None) -> str:
    """Why ``-n`` cannot be used, or ""."""
    import importlib.util

    if not workers or workers == "0":
        return ""
    if importlib.util.find_spec("xdist") is None:
        return (f"-n {workers} needs pytest-xdist, which is not installed: pip install pytest-xdist (a dependency "
                "of litmus), or give -n 0")
    if workers not in ("auto", "logical") and not workers.isdigit():
        return f"-n {workers}: a number of workers, auto or logical (as pytest-xdist takes them)"
    return ""


NO_AUTOLOAD = "PYTEST_DISABLE_PLUGIN_AUTOLOAD"
PLUGINS = ("_hypothesis_pytestplugin", "xdist.plugin", "conformance.plugin", "conformance.run_output")
"""The pytest plugins of a run: every other installed plugin stays out (pytest-randomly would reorder the tests,
pytest-benchmark warns under xdist); ``--pytest-args "-p NAME"`` adds one."""
MAX_DEFAULT_WORKERS = 4
"""Beyond this many xdist workers the ci profile's 60 tests gain little: each worker starts its own GL worker."""
MIN_FEATURES_FOR_WORKERS = 9
"""Below this many features, starting the workers (about 3 s) costs more than they save: measured on 2 CPUs,
3 features' dev run took 6.5-7.3 s in one process and 8.6-9.2 s on two workers; 8 features broke even."""


def default_workers(features: list[str]) -> str | None:
    """The -n a run gets when none is given: one worker per usable CPU (at most MAX_DEFAULT_WORKERS) when every
    feature runs, or at least MIN_FEATURES_FOR_WORKERS, and pytest-xdist is installed; None (one process)
    otherwise. Each test's examples and verdicts do not depend on the worker that runs it
    (tests/test_run_determinism.py)."""
    import importlib.util

    cpus = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    if cpus < 2 or 0 < len(features) < MIN_FEATURES_FOR_WORKERS or importlib.util.find_spec("xdist") is None:
        return None
    return str(min(cpus, MAX_DEFAULT_WORKERS))


def usage_problem(args: argparse.Namespace, features: list[str]) -> str:
    """The first reason this run cannot start (exit 2), checked before anything is written, or ""."""
    if problem := _unknown_features(features):
        return problem
    if problem := backend_problem(args.backend):
        return f"litmus run: --backend: {problem}"
    if problem := _workers_problem(args.workers):
        return f"litmus run: {problem}"
    return ""


def run_command(args: argparse.Namespace) -> int:
    import shlex

    import pytest

    from conformance.commands import process_tree, run_watch, signals
    from conformance.commands.report_dir import ReportDirError, check_writable_file, claim

    features = [f.strip() for f in args.features.split(",") if f.strip()]
    if problem := usage_problem(args, features):
        print(problem, file=sys.stderr)
        return 2
    expectations, problem = expectations_of_args(args)
    if problem:
        print(f"litmus run: {problem}", file=sys.stderr)
        return 2
    workers = args.workers if args.workers is not None else default_workers(features)
    stamp = time.strftime("%Y%m%d-%H%M%S")
    safe_backend = "".join(c if c.isalnum() or c in "-_." else "_" for c in args.backend)
    report_dir = Path(args.report or Path("reports") / f"{stamp}-{safe_backend}")
    try:
        if args.junit:
            check_writable_file("--junit", Path(args.junit))
        lock = claim(report_dir, replace=args.replace)
    except ReportDirError as exc:
        print(f"litmus run: {exc}", file=sys.stderr)
        return 2
    command = ["litmus", "run", *sys.argv[2:]] if sys.argv[1:2] == ["run"] else ["litmus", "run"]
    meta = {
        "backend": args.backend, "profile": args.profile, "features": features or list(FEATURES),
        "expectations": expectations.run_record(args.allow_fixed),
        "probes": args.probe or list(PROBES), "command": " ".join(shlex.quote(c) for c in command),
        "workers": int(workers) if workers and workers.isdigit() else workers or 0,
        "started": time.time(), "state": "running", "pid": os.getpid(), "litmus_version": package_version("litmus"),
        "libraries": {name: package_version(name) for name in ("numpy", "hypothesis", "pytest", "PyOpenGL", "mpmath")},
    }
    (report_dir / "run.json").write_text(json.dumps(meta, indent=1))
    pytest_args = ["--pyargs", "conformance.suite", "--backend", args.backend, "--hypothesis-profile", args.profile,
                   "--litmus-report", str(report_dir), "-p", "no:cacheprovider", "-q", "-rN",
                   # only the plugins a run needs (PLUGINS), whatever else is installed; a line per test group and
                   # warnings in one line (run_output.py), no per-test dots, no xdist start-up lines
                   *(arg for plugin in PLUGINS for arg in ("-p", plugin)), "--disable-warnings", "--no-header",
                   "-o", "console_output_style=classic",
                   # pytest cannot rewrite the asserts of conformance and oracle, imported before it starts: harmless
                   "-W", "ignore::pytest.PytestAssertRewriteWarning",
                   # pytest's hunt for exceptions raised in __del__ runs the garbage collector over and over when
                   # the session ends (half a second on a busy machine, also after a signal): not the user's concern
                   "-p", "no:unraisableexception",
                   # test ids relative to the installed packages: conformance/suite/test_x.py::test_y wherever litmus
                   # runs from, never the install path (JUnit classnames, the report's headings)
                   "--rootdir", str(PACKAGES_ROOT)]
    for probe in args.probe or ():
        pytest_args += ["--probe", probe]
    if features:
        pytest_args += ["-m", " or ".join(features)]
    if args.junit:
        pytest_args += ["--junitxml", args.junit]
    if args.shrink_seconds:
        pytest_args += ["--litmus-shrink-seconds", str(args.shrink_seconds)]
    if args.shrink_steps:
        pytest_args += ["--litmus-shrink-steps", str(args.shrink_steps)]
    if workers and workers != "0":
        pytest_args += ["-n", str(workers)]
    if args.expectations:
        pytest_args += ["--litmus-expectations", args.expectations]
    if args.no_expectations:
        pytest_args.append("--litmus-no-expectations")
    if args.allow_fixed:
        pytest_args.append("--litmus-allow-fixed")
    pytest_args += shlex.split(args.pytest_args)
    pytest_args.append("--litmus-no-final-report")  # written below, with the wall time
    watcher = run_watch.start(report_dir, lock)
    # a signal ends the xdist workers at once (process_tree.py says why), before it ends pytest here
    forget_workers = signals.on_signal(process_tree.kill_xdist_workers) if workers and workers != "0" else None
    started = time.time()
    code: Any = None
    autoload = os.environ.get(NO_AUTOLOAD)
    os.environ[NO_AUTOLOAD] = "1"  # for this process and the xdist workers it starts
    forget_suite_modules()
    try:
        code = pytest.main(pytest_args)
    finally:
        if autoload is None:
            os.environ.pop(NO_AUTOLOAD, None)
        else:
            os.environ[NO_AUTOLOAD] = autoload
        if forget_workers is not None:
            forget_workers()
        # whatever ended pytest (the end, a signal, pytest's own failure), the report is written and says which
        signum = signals.first_signal()
        state = "interrupted" if signum is not None else "finished" if code is not None else "failed"
        wall = time.time() - started
        ended = {**meta, "wall_s": wall, "state": state, "ended": time.time(),
                 **({"finished": time.time()} if state == "finished" else {}),
                 **({"signal": signals.name(signum)} if signum is not None else {}),
                 **({"pytest_exit": int(code)} if code is not None else {})}
        summary = _final_report(report_dir, ended, wall)
        if watcher is not None:
            watcher.done()
        os.close(lock)
    if summary:
        print(f"litmus: {summary}  report: {report_dir / 'index.html'}")
    if signum is not None:
        print(f"litmus: interrupted by {signals.name(signum)}; the report shows what was recorded before it",
              file=sys.stderr)
        return signals.exit_status(signum)
    if summary is None:
        return 2
    if code == pytest.ExitCode.OK:
        return 0
    if code == pytest.ExitCode.TESTS_FAILED:
        return 1
    return 2


def _final_report(report_dir: Path, meta: dict[str, Any], wall: float) -> str | None:
    """Write run.json and the report; the summary line, or None after saying why the report could not be written
    (the results and the JUnit file stay whatever happens here)."""
    from conformance.report import ReportInputError, load_run, write_report

    try:
        (report_dir / "run.json").write_text(json.dumps(meta, indent=1))
        # a run stopped by a signal must end within seconds: its chart is left to `litmus report DIR`
        summary = write_report(report_dir, wall_s=wall, chart=meta.get("state") != "interrupted")
        rewrites = load_run(report_dir, allow_empty=True).report_rewrites
    except (OSError, ReportInputError) as exc:
        print(f"litmus run: the report in {report_dir} could not be written: {exc}; the results are in "
              f"{report_dir}/results*.jsonl (litmus report {report_dir} rebuilds it)", file=sys.stderr)
        return None
    if rewrites["count"]:
        print(f"litmus: the report was rewritten {rewrites['count']:.0f} times during the run, "
              f"{rewrites['seconds']:.1f} s of {wall:.1f} s ({100 * rewrites['seconds'] / max(wall, 1e-9):.1f}%)")
    return summary
