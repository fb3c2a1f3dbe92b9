"""The ``litmus`` command line.

One module per command, each thin over the library. Every command module imports what its command needs
only when it runs, since every invocation builds the whole parser.

Exit codes: 0 success, 1 a check failed, 2 bad usage or bad input (argparse's own convention), 128 + N when
signal N stopped it (130 Ctrl-C, 143 SIGTERM, 129 SIGHUP).
"""

from __future__ import annotations

import argparse
import functools
import os
import sys
from collections.abc import Sequence

from conformance.commands import backends, bench, expectations, fixtures, mutation, report, run, shade, signals, trace

COMMANDS = (shade, bench, run, report, fixtures, expectations, backends, trace, mutation)

DESCRIPTION = """\
litmus: a conformance suite and exact reference oracle for OpenGL 2.1 fixed-function lighting
(glLight, glLightModel, glMaterial, glColorMaterial). It drives a GL implementation, judges per-vertex
colours and pixels against a float64 oracle with error bounds, and writes an HTML report."""

EPILOG = """\
examples:
  litmus backends                                  which GL implementations run here
  litmus run --features diffuse --profile dev      a quick run of one feature on osmesa-llvmpipe
  litmus shade examples/lit_sphere.json            the oracle's colours for a scene
  litmus probe examples/lit_sphere.json            one probe on the GL beside the oracle
  litmus COMMAND --help                            each command's options

exit status: 0 success, 1 a check failed, 2 bad usage or bad input, 128+N stopped by signal N
(130 Ctrl-C, 143 SIGTERM). Documentation: docs/cli.md."""


def build_parser() -> argparse.ArgumentParser:
    from conformance.versions import package_version

    parser = argparse.ArgumentParser(prog="litmus", description=DESCRIPTION, epilog=EPILOG,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"litmus {package_version()}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for command in COMMANDS:
        command.add_subcommand(sub)
    return parser


@functools.cache
def _parser() -> argparse.ArgumentParser:
    """The parser, built once per process: main() called many times in one process (the tests) pays once."""
    return build_parser()


def main(argv: Sequence[str] | None = None) -> int:
    from conformance.commands.scene_input import InputError
    from oracle.calls import StreamFormatError
    from oracle.scene import SceneError

    if argv is None and "" not in sys.path and os.getcwd() not in sys.path:
        # as the litmus command: a --backend package.module:Class (yours, or tests.broken_backends) is found in
        # the current directory, as `python -m conformance.commands` finds it; xdist workers get this path too
        sys.path.insert(0, os.getcwd())
    args = _parser().parse_args(argv)
    previous = signals.install()
    try:
        return int(args.func(args) or 0)
    except InputError as exc:
        lines = exc.lines()
        print("\n".join([f"litmus: {lines[0]}", *lines[1:]]), file=sys.stderr)
        return 2
    except (SceneError, StreamFormatError) as exc:
        print(f"litmus: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as exc:
        signum = exc.signum if isinstance(exc, signals.Interrupted) else signals.first_signal()
        print(f"litmus: interrupted by {signals.name(signum)}", file=sys.stderr)
        return signals.exit_status(signum)
    except BrokenPipeError:  # the reader went away (litmus shade ... | head): nothing left to say to it
        sys.stderr.close()
        return 1
    finally:
        signals.restore(previous)
