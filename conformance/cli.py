"""The ``litmus`` command line. Each subcommand imports what it needs only when it runs.

Exit codes: 0 success, 1 a check failed, 2 bad usage or bad input (argparse's own convention).
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path


def _load_scene_file(path: str):  # -> Scene
    from oracle.scene import Problem, SceneError, scene_from_json

    try:
        text = sys.stdin.read() if path == "-" else Path(path).read_text()
    except OSError as exc:
        raise SceneError([Problem(path, "(file)", f"cannot be read: {exc.strerror}")]) from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise SceneError([Problem(path, f"line {exc.lineno} column {exc.colno}", f"is not valid JSON: {exc.msg}")]) \
            from None
    return scene_from_json(data)


def _cmd_shade(args: argparse.Namespace) -> int:
    import numpy as np

    from oracle.lighting import shade
    from oracle.scene import json_text

    scene = _load_scene_file(args.scene)
    s = shade(scene, specular=args.specular, dtype=np.float32 if args.float32 else np.float64, terms=args.terms)
    out: dict = {
        "front_primary": s.front.primary.tolist(),
        "front_secondary": s.front.secondary.tolist(),
        "back_primary": s.back.primary.tolist(),
        "back_secondary": s.back.secondary.tolist(),
    }
    if s.undefined:
        out["undefined"] = {k: np.flatnonzero(v).tolist() for k, v in s.undefined.items()}
    if args.terms:
        out["terms"] = {
            face: {k: np.asarray(v).tolist() for k, v in vars(getattr(s, face).terms).items()}
            for face in ("front", "back")
        }
        out["terms"]["lights"] = list(s.light_indices)
    sys.stdout.write(json.dumps(out) + "\n" if args.compact else json_text(out))
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="litmus", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("shade", help="light a scene with the oracle and print its colours as JSON")
    p.add_argument("scene", help="scene JSON file ('-' for standard input)")
    p.add_argument("--terms", action="store_true", help="also print the per-term breakdown")
    p.add_argument("--specular", choices=("blinn", "phong"), default="blinn",
                   help="blinn: GL's half vector (default); phong: the lecture's (R.V)^n variant")
    p.add_argument("--float32", action="store_true", help="the float32 variant instead of float64")
    p.add_argument("--compact", action="store_true", help="one line of JSON")
    p.set_defaults(func=_cmd_shade)

    p = sub.add_parser("bench", help="measure throughput and accuracy (no target: every method, speed against "
                       "accuracy, hard-region sweeps; see conformance/benchmark)")
    from conformance.benchmark.options import add_arguments as add_bench_arguments

    add_bench_arguments(p)
    p.set_defaults(func=_cmd_bench)
    bench_sub = p.add_subparsers(dest="bench_target", required=False)
    b = bench_sub.add_parser("oracle", help="oracle (fast and general paths), llvmpipe and mpmath reference "
                             "throughput, vertex-lights per second, ratios from interleaved rounds")
    b.add_argument("--vertices", type=int, nargs="+", default=[10**5, 10**6])
    b.add_argument("--lights", type=int, nargs="+", default=[1, 2, 8])
    b.add_argument("--repeat", type=int, default=3)
    b.add_argument("--against", default="osmesa-llvmpipe",
                   help="GL backend whose own lighting is timed on the same scene ('none' to skip)")
    b.add_argument("--fast-only", action="store_true", help="leave out the (slow) general path")
    b.add_argument("--no-first-call", dest="first_call", action="store_false",
                   help="skip timing the fast path's first call in a fresh process")
    b.add_argument("--json", action="store_true")
    b.set_defaults(func=_cmd_bench_oracle)

    from conformance.run import add_report_subcommand
    from conformance.run import add_subcommand as add_run

    add_run(sub)
    add_report_subcommand(sub)
    from conformance.fixtures.cli import add_subcommand as add_fixtures

    add_fixtures(sub)
    try:
        from conformance.backends import cli as backends_cli
    except ImportError:
        backends_cli = None
    if backends_cli is not None:
        backends_cli.add_subcommands(sub)
    return parser


def _cmd_bench(args: argparse.Namespace) -> int:
    from conformance.benchmark.cli import bench_command

    return bench_command(args)


def _cmd_bench_oracle(args: argparse.Namespace) -> int:
    from conformance.bench import bench_oracle

    return bench_oracle(args)


def main(argv: Sequence[str] | None = None) -> int:
    from oracle.scene import SceneError

    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except SceneError as exc:
        print(f"litmus: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
