"""``litmus mutation``: the mutation score, per feature: the deliberate defects it owns (conformance/defects.py)
that its own tests catch, and in what share of drawn scenes each shows."""

from __future__ import annotations

import argparse
import sys
from typing import Any


def add_subcommand(sub: Any) -> None:
    p = sub.add_parser("mutation", help="mutation score: does each feature catch the deliberate defects it owns?")
    p.add_argument("--profile", choices=("ci", "dev"), default="ci",
                   help="ci: derandomised, the same every run (default); dev: each run draws anew")
    p.add_argument("--runs", type=int, default=1, metavar="N",
                   help="runs of every defect on every owner (the dev catch rate); default 1")
    p.add_argument("--features", default=None, help="comma-separated features (default: every owning feature)")
    p.add_argument("--samples", type=int, default=0, metavar="N",
                   help="also measure each defect's visible share over N drawn scenes of its owner (default 0: no)")
    p.add_argument("--json", default=None, metavar="FILE", help="also write the rows as JSON")
    p.set_defaults(func=mutation_command)


def _usage(message: str) -> int:
    print(f"litmus mutation: {message}", file=sys.stderr)
    return 2


def mutation_command(args: argparse.Namespace) -> int:
    import json
    import warnings

    from conformance.measure.mutation import owning_features, score_features

    if not 1 <= args.runs <= 100000:
        return _usage(f"--runs: {args.runs} must be in 1..100000")
    if not 0 <= args.samples <= 100000:
        return _usage(f"--samples: {args.samples} must be in 0..100000")
    features = args.features.split(",") if args.features else None
    if features:
        unknown = sorted(set(features) - set(owning_features()))
        if unknown:
            return _usage(f"--features: {','.join(unknown)} own no defect; allowed: {','.join(owning_features())}")
    warnings.simplefilter("ignore", RuntimeWarning)  # the oracle's inf / nan where GL leaves results undefined
    rows = []
    print(f"{'feature':32} {'caught/owned':>12} {'score':>6} {'runs':>5} {'rate':>7} {'visible':>8}  missed")
    for row in score_features(features, args.profile, args.runs, args.samples):
        rows.append(row)
        missed = [f"{d} ({row.caught[d]}/{row.runs})" for d in row.owned if d not in row.caught_every_run]
        visible = f"{min(row.visible.values()):.0%}" if row.visible else "-"
        print(f"{row.feature:32} {len(row.caught_every_run):>5}/{len(row.owned):<6} {row.score:>6.0%} {row.runs:>5} "
              f"{row.rate:>7.2%} {visible:>8}  {', '.join(missed)}", flush=True)
    owned = sum(len(r.owned) for r in rows)
    every = sum(len(r.caught_every_run) for r in rows)
    runs_caught = sum(sum(r.caught.values()) for r in rows)
    print(f"mutation score ({args.profile}, {args.runs} run(s)): {every}/{owned} defect x owner pairs caught in "
          f"every run; {runs_caught}/{owned * args.runs} runs caught")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as f:
            json.dump({"profile": args.profile, "runs": args.runs, "samples": args.samples,
                       "features": [r.as_dict() for r in rows]}, f, indent=1)
    return 0 if every == owned else 1
