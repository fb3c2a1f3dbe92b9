"""The options that choose the known deviations a command recognises (docs/expectations.md): ``litmus run``,
``litmus fixtures check``, ``litmus trace`` and ``litmus probe`` take them alike."""

from __future__ import annotations

import argparse
from typing import Any


def add_expectation_arguments(p: argparse.ArgumentParser) -> None:
    """--expectations FILE, --no-expectations, --allow-fixed (litmus run and litmus fixtures check)."""
    add_expectation_choice(p)
    p.add_argument("--allow-fixed", action="store_true",
                   help="a known deviation whose minimal scene now passes is reported as fixed, not a failure")


def add_expectation_choice(p: argparse.ArgumentParser) -> None:
    """--expectations FILE or --no-expectations (litmus run, litmus fixtures check and litmus probe)."""
    group = p.add_mutually_exclusive_group()
    group.add_argument("--expectations", default=None, metavar="FILE",
                       help="known deviations to recognise, for any backend (default: the built-in file for the "
                       "backend's name; format: docs/expectations.md)")
    group.add_argument("--no-expectations", action="store_true",
                       help="recognise no known deviation: the raw view, every deviation a failure")


def expectations_of_args(args: argparse.Namespace) -> tuple[Any, str]:
    """(the Expectations the options choose, "") or (None, the usage error for a file that cannot be used)."""
    from conformance.deviations.expectations import ExpectationsError, choose_expectations

    try:
        return choose_expectations(args.backend, args.expectations, args.no_expectations), ""
    except ExpectationsError as exc:
        return None, f"--expectations: {exc}"
