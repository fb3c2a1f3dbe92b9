"""``litmus shade``: light a scene with the oracle and print its colours as JSON."""

from __future__ import annotations

import argparse
import sys
from typing import Any


def add_subcommand(sub: Any) -> None:
    p = sub.add_parser("shade", help="light a scene or call stream with the oracle and print its colours as JSON")
    p.add_argument("scene", help="scene or call-stream JSON file ('-' for standard input)")
    p.add_argument("--terms", action="store_true", help="also print the per-term breakdown")
    p.add_argument("--specular", choices=("blinn", "phong"), default="blinn",
                   help="blinn: GL's half vector (default); phong: the lecture's (R.V)^n variant")
    p.add_argument("--float32", action="store_true", help="the float32 variant instead of float64")
    p.add_argument("--compact", action="store_true", help="one line of JSON")
    p.set_defaults(func=shade_command)


def shade_command(args: argparse.Namespace) -> int:
    import numpy as np

    from conformance.commands.json_out import write_json
    from conformance.commands.scene_input import load_input_file
    from oracle.calls import CallStream
    from oracle.lighting import shade

    scene = load_input_file(args.scene)
    if isinstance(scene, CallStream):
        write_json(sys.stdout, _stream_output(scene, args), compact=args.compact)
        return 0
    s = shade(scene, specular=args.specular, dtype=np.float32 if args.float32 else np.float64, terms=args.terms)
    del scene  # its vertices: the output is written while the colours are held, not both (docs/cli.md)
    out: dict = {  # arrays, not lists: write_json streams them a block at a time
        "front_primary": np.asarray(s.front.primary, dtype=np.float64),
        "front_secondary": np.asarray(s.front.secondary, dtype=np.float64),
        "back_primary": np.asarray(s.back.primary, dtype=np.float64),
        "back_secondary": np.asarray(s.back.secondary, dtype=np.float64),
    }
    if s.undefined:
        out["undefined"] = {k: np.flatnonzero(v) for k, v in s.undefined.items()}
    if args.terms:
        out["terms"] = {
            face: {k: np.asarray(v, dtype=np.float64) for k, v in vars(getattr(s, face).terms).items()}
            for face in ("front", "back")
        }
        out["terms"]["lights"] = list(s.light_indices)
    write_json(sys.stdout, out, compact=args.compact)
    return 0


_COLOURS = (("front_primary", "front", "primary"), ("front_secondary", "front", "secondary"),
            ("back_primary", "back", "primary"), ("back_secondary", "back", "secondary"))


def _stream_output(stream: Any, args: argparse.Namespace) -> dict[str, Any]:
    """Every draw's colours (the state machine's scene of it, lit per segment), every query's value and every
    GL error the spec requires."""
    import numpy as np

    from oracle.glstate import execute, shade_draw

    execution = execute(stream)
    draws = []
    for d in execution.draws:
        entry: dict[str, Any] = {"draw": d.ordinal, "call": d.call, "path": list(d.path), "primitive": d.primitive,
                                 "vertices": len(d.scene.vertices)}
        if d.vertex_not_judged:
            entry["not_judged"] = d.vertex_not_judged
        if len(d.scene.vertices):  # arrays, not lists: write_json streams them (a list is ~5x the memory)
            s = shade_draw(d, specular=args.specular, dtype=np.float32 if args.float32 else np.float64)
            entry.update({k: np.asarray(getattr(getattr(s, face), part), dtype=np.float64)
                          for k, face, part in _COLOURS})
        draws.append(entry)
    return {"draws": draws,
            "queries": [{"call": q.call, "query": q.name, "args": list(q.args), "value": list(q.value),
                         "defined": q.defined} for q in execution.queries],
            "errors": [{"call": e.call, "path": list(e.path), "error": e.error, "why": e.why}
                       for e in execution.errors],
            "unmodelled": [{"call": k, "name": n} for k, n in execution.unmodelled]}
