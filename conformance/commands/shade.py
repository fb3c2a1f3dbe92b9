"""``litmus shade``: light a scene with the oracle and print its colours as JSON."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any


def add_subcommand(sub: Any) -> None:
    p = sub.add_parser("shade", help="light a scene with the oracle and print its colours as JSON")
    p.add_argument("scene", help="scene JSON file ('-' for standard input)")
    p.add_argument("--terms", action="store_true", help="also print the per-term breakdown")
    p.add_argument("--specular", choices=("blinn", "phong"), default="blinn",
                   help="blinn: GL's half vector (default); phong: the lecture's (R.V)^n variant")
    p.add_argument("--float32", action="store_true", help="the float32 variant instead of float64")
    p.add_argument("--compact", action="store_true", help="one line of JSON")
    p.set_defaults(func=shade_command)


def shade_command(args: argparse.Namespace) -> int:
    import numpy as np

    from conformance.commands.scene_input import load_scene_file
    from oracle.lighting import shade
    from oracle.scene_json import json_text

    scene = load_scene_file(args.scene)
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
