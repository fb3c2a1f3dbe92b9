"""``litmus bench``: speed against accuracy for every method (no target), ``litmus bench oracle`` (the
oracle's speed against GL's own lighting), ``litmus bench probes`` (each probe's throughput and the process
boundary's cost) and ``litmus bench oracle-accuracy`` (the oracle's error against mpmath, per region).

The options are declared here without importing what the measurements need: every ``litmus`` command builds
the whole parser.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

from conformance.measure import BENCH_BACKENDS, BENCH_PARTS
from conformance.vocabulary import DEFAULT_BACKEND, PROBES


def add_subcommand(sub: Any) -> None:
    p = sub.add_parser("bench", help="measure throughput and accuracy (no target: every method, speed against "
                       "accuracy, hard-region sweeps; see conformance/measure)")
    p.add_argument("--json", action="store_true", help="print bench.json's content instead of the table")
    p.add_argument("--chart", metavar="FILE", help="also write the speed/accuracy chart here (.svg or .png)")
    p.add_argument("--report", metavar="DIR", help="write DIR/bench/ (bench.json, charts, charts.json) and "
                                                   "rebuild DIR/index.html")
    p.add_argument("--quick", action="store_true", help="small sizes (tests, CI)")
    p.add_argument("--repeat", type=int, default=None, help="timing repeats (default 5, --quick 2)")
    p.add_argument("--backends", default=",".join(BENCH_BACKENDS),
                   help=f"comma-separated backends (default {','.join(BENCH_BACKENDS)}; '' for none)")
    p.add_argument("--parts", default=",".join(BENCH_PARTS[:4]),
                   help=f"comma-separated parts of {', '.join(BENCH_PARTS)}")
    p.add_argument("--stability", action="store_true", help="also measure verdict stability (two ci runs, nudges)")
    p.set_defaults(func=study_command)
    bench_sub = p.add_subparsers(dest="bench_target", required=False)

    b = bench_sub.add_parser("oracle", help="oracle (fast and general paths), llvmpipe and mpmath reference "
                             "throughput, vertex-lights per second, ratios from interleaved rounds")
    b.add_argument("--vertices", type=int, nargs="+", default=[10**5, 10**6])
    b.add_argument("--lights", type=int, nargs="+", default=[1, 2, 8])
    b.add_argument("--repeat", type=int, default=3)
    b.add_argument("--against", default=DEFAULT_BACKEND,
                   help="GL backend whose own lighting is timed on the same scene ('none' to skip)")
    b.add_argument("--fast-only", action="store_true", help="leave out the (slow) general path")
    b.add_argument("--no-first-call", dest="first_call", action="store_false",
                   help="skip timing the fast path's first call in a fresh process")
    b.add_argument("--json", action="store_true")
    b.set_defaults(func=oracle_speed_command)

    b = bench_sub.add_parser("probes", help="each probe's scenes/s and vertex-lights/s, and the process "
                             "boundary's cost as a ratio")
    b.add_argument("--backend", nargs="+", default=[DEFAULT_BACKEND])
    b.add_argument("--small", type=int, default=200, help="number of small scenes (1 light, 3 vertices)")
    b.add_argument("--large", type=int, default=100_000, help="vertices of the large scene (8 lights)")
    b.add_argument("--probe", nargs="+", choices=PROBES, default=list(PROBES))
    b.set_defaults(func=probe_speed_command)

    b = bench_sub.add_parser("oracle-accuracy", help="the oracle's error against the mpmath reference in ulp, "
                             "per hard region (exit 1 if a channel breaks max(4 ulp, its bound))")
    b.add_argument("--cases", type=int, default=200, help="scenes drawn per region")
    b.add_argument("--seed", type=int, default=0)
    b.add_argument("--regions", default="", help="comma-separated regions (default all)")
    b.set_defaults(func=oracle_accuracy_command)


def oracle_speed_command(args: argparse.Namespace) -> int:
    from conformance.measure.oracle_speed import bench_oracle

    return bench_oracle(args)


def probe_speed_command(args: argparse.Namespace) -> int:
    from conformance.measure.probe_speed import bench_backends

    bench_backends(args.backend, args.small, args.large, args.probe)
    return 0


def oracle_accuracy_command(args: argparse.Namespace) -> int:
    from conformance.measure import oracle_accuracy as oa
    from oracle.reference import reference_throughput

    regions = [r.strip() for r in args.regions.split(",") if r.strip()] or list(oa.REGIONS)
    unknown = [r for r in regions if r not in oa.REGIONS]
    if unknown:
        print(f"litmus bench oracle-accuracy: --regions: unknown region(s) {', '.join(unknown)}; known: "
              f"{', '.join(oa.REGIONS)}", file=sys.stderr)
        return 2
    if args.cases < 1:
        print(f"litmus bench oracle-accuracy: --cases {args.cases}: must be at least 1", file=sys.stderr)
        return 2
    header = (f"{'region':<22} {'cases':>5} {'verts':>6} {'excl':>5} {'max ulp':>10} {'p99 ulp':>8} "
              f"{'<=4 ulp':>8} {'max err/bound':>13} {'violations':>10} {'overflow':>8}")
    print(header)
    print("-" * len(header))
    failed = False
    for name in regions:
        start = time.perf_counter()
        r = oa.region_summary(name, args.cases, args.seed)
        failed |= r["violations"] > 0
        print(f"{name:<22} {r['cases']:>5} {r['vertices']:>6} {r['excluded']:>5} {r['max_ulp']:>10.3g} "
              f"{r['p99_ulp']:>8.3g} {r['within_4']:>8.2%} {r['max_ratio']:>13.3g} "
              f"{r['violations']:>10} {r['overflow']:>8}"
              f"   ({time.perf_counter() - start:.0f} s)", flush=True)
    print(f"reference throughput: {reference_throughput():.0f} vertex-lights/s (8 spot lights, 50 digits)")
    return 1 if failed else 0




def study_command(args: argparse.Namespace) -> int:
    from conformance.measure import study

    parts = tuple(p.strip() for p in args.parts.split(",") if p.strip())
    if args.stability and "stability" not in parts:
        parts += ("stability",)
    unknown = [p for p in parts if p not in BENCH_PARTS]
    if unknown:
        print(f"litmus bench: --parts: unknown part(s) {', '.join(unknown)}; known: {', '.join(BENCH_PARTS)}",
              file=sys.stderr)
        return 2
    repeat = args.repeat if args.repeat is not None else (2 if args.quick else 5)
    if repeat < 1:
        print(f"litmus bench: --repeat {repeat}: must be at least 1", file=sys.stderr)
        return 2
    backends = tuple(b.strip() for b in args.backends.split(",") if b.strip())
    from conformance.backends.registry import resolve

    for b in backends:
        try:
            resolve(b)
        except ValueError as exc:
            print(f"litmus bench: --backends: {exc}", file=sys.stderr)
            return 2
    if args.chart and Path(args.chart).suffix.lower() not in (".svg", ".png"):
        print(f"litmus bench: --chart {args.chart}: the file must end in .svg or .png", file=sys.stderr)
        return 2
    result = study.run_benchmark(study.Config(quick=args.quick, repeat=repeat, backends=backends, parts=parts))
    if args.report:
        report_dir = Path(args.report)
        manifest = study.write_outputs(result, report_dir / "bench")
        study.log(f"litmus bench: {len(manifest)} charts, bench.json in {report_dir / 'bench'}")
        try:
            from conformance.report import write_report

            write_report(report_dir)
            study.log(f"litmus bench: report {report_dir / 'index.html'}")
        except Exception as exc:  # the report's bench section is another engineer's; never lose the numbers
            study.log(f"litmus bench: the HTML report could not be rebuilt ({type(exc).__name__}: {exc}); "
                 f"bench.json and the charts are in {report_dir / 'bench'}")
    if args.chart and result.get("pareto"):
        result["pareto_front"] = study.charts.pareto_chart(result["pareto"], Path(args.chart))
    if args.json:
        print(json.dumps(study.jsonable(result), indent=1))
    else:
        print(study.text_table(result))
        if result.get("pareto_front"):
            print("Pareto front: " + ", ".join(result["pareto_front"]))
    return 0
