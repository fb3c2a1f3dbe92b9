"""The ``litmus`` command line.

One module per command, each thin over the library. Every command module imports what its command needs
only when it runs, since every invocation builds the whole parser.

Exit codes: 0 success, 1 a check failed, 2 bad usage or bad input (argparse's own convention).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from conformance.commands import backends, bench, expectations, fixtures, report, run, shade, trace

COMMANDS = (shade, bench, run, report, fixtures, expectations, backends, trace)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="litmus", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    for command in COMMANDS:
        command.add_subcommand(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    from oracle.calls import StreamFormatError
    from oracle.scene import SceneError

    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except (SceneError, StreamFormatError) as exc:
        print(f"litmus: {exc}", file=sys.stderr)
        return 2
