"""``litmus bench``'s options, without importing what the benchmark needs (every ``litmus`` command builds
the whole parser)."""

from __future__ import annotations

import argparse

DEFAULT_BACKENDS = ("osmesa-llvmpipe", "osmesa-softpipe", "egl-llvmpipe", "egl")
PARTS = ("accuracy", "throughput", "sweeps", "tessellation", "stability")


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--json", action="store_true", help="print bench.json's content instead of the table")
    p.add_argument("--chart", metavar="FILE", help="also write the speed/accuracy chart here (.svg or .png)")
    p.add_argument("--report", metavar="DIR", help="write DIR/bench/ (bench.json, charts, charts.json) and "
                                                   "rebuild DIR/index.html")
    p.add_argument("--quick", action="store_true", help="small sizes (tests, CI)")
    p.add_argument("--repeat", type=int, default=None, help="timing repeats (default 5, --quick 2)")
    p.add_argument("--backends", default=",".join(DEFAULT_BACKENDS),
                   help=f"comma-separated backends (default {','.join(DEFAULT_BACKENDS)}; '' for none)")
    p.add_argument("--parts", default=",".join(PARTS[:4]), help=f"comma-separated parts of {', '.join(PARTS)}")
    p.add_argument("--stability", action="store_true", help="also measure verdict stability (two ci runs, nudges)")
