"""Verdict stability: the same ci run twice gives the same verdicts, and one float32 ulp on every input
changes a verdict only where the judge calls the case ambiguous.

(1) ``repeated_run``: ``litmus run --profile ci`` (derandomised: fixed seed, no example database) twice on
the same features, in subprocesses, and the per-case verdicts compared: per (test, probe), the sequence of
statuses in the order the cases ran.

(2) ``nudged_verdicts``: each scene is judged on the backend's observation; then every number the scene sets
(every value its JSON form holds: colours, positions, normals, matrices, exponents, attenuations, cutoffs
other than 180) is moved by one float32 ulp up or down (seeded; inward at a range limit), the probe re-run
and the scene judged again. A change of verdict is expected only where either verdict is ambiguous: a
change between pass and fail elsewhere means a tolerance edge at one ulp, which the report lists.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from conformance.backends.base import run_probe
from conformance.verdict.scene import judge_vertices
from conformance.vocabulary import Status
from oracle.scene import Scene
from oracle.scene_json import scene_from_json, scene_to_json

__all__ = ["nudge_scene", "nudged_verdicts", "repeated_run"]

NOT_NUDGED = {"version", "index", "viewport", "enabled"}
LIMITS = {"shininess": (0.0, 128.0), "spot_exponent": (0.0, 128.0), "spot_cutoff": (0.0, 90.0),
          "constant_attenuation": (0.0, np.inf), "linear_attenuation": (0.0, np.inf),
          "quadratic_attenuation": (0.0, np.inf)}


def _step(x: float, up: bool, limits: tuple[float, float] | None) -> float:
    x32 = np.float32(x)
    direction = np.float32(np.inf if up else -np.inf)
    if limits is not None:
        lo, hi = limits
        if x32 <= lo:
            direction = np.float32(np.inf)
        elif x32 >= hi:
            direction = np.float32(-np.inf)
    return float(np.nextafter(x32, direction))


def nudge_scene(scene: Scene, rng: np.random.Generator, nudge_zeros: bool = False) -> Scene:
    """The scene with every number it sets moved one float32 ulp (direction from ``rng``).

    Exact zeros stay (unless ``nudge_zeros``): one ulp from 0 is a subnormal 1e-45, and a zero attenuation,
    spot exponent or shininess switches Mesa's generated lighting program to another path, which is a change
    of state rather than of rounding (``nudged_verdicts`` measures both)."""
    def walk(value: Any, key: str) -> Any:
        if isinstance(value, dict):
            return {k: (v if k in NOT_NUDGED else walk(v, k)) for k, v in value.items()}
        if isinstance(value, list):
            return [walk(v, key) for v in value]
        if isinstance(value, bool) or not isinstance(value, int | float):
            return value
        if (key == "spot_cutoff" and value == 180) or (value == 0 and not nudge_zeros):
            return value  # 180: the special value, not a number near 180; 0: see nudge_scene
        return _step(float(value), bool(rng.integers(2)), LIMITS.get(key))

    return scene_from_json(walk(scene_to_json(scene), ""))


def nudged_verdicts(scenes: Sequence[Scene], backend: Any, probe: str = "point", seed: int = 0,
                    nudge_zeros: bool = False) -> dict[str, Any]:
    """Judge each scene and its one-ulp nudge on ``backend``; count verdict changes and the ambiguous ones."""
    rng = np.random.default_rng(seed)
    nudged = [nudge_scene(s, rng, nudge_zeros) for s in scenes]
    before = [judge_vertices(s, r) for s, r in zip(scenes, run_probe(backend, probe, scenes), strict=True)]
    after = [judge_vertices(s, r) for s, r in zip(nudged, run_probe(backend, probe, nudged), strict=True)]
    changes = []
    counts: dict[str, int] = defaultdict(int)
    for k, (a, b) in enumerate(zip(before, after, strict=True)):
        counts[a.status.label] += 1
        if a.status != b.status:
            ambiguous = Status.AMBIGUOUS in (a.status, b.status)
            changes.append({"scene": k, "before": a.status.label, "after": b.status.label, "ambiguous": ambiguous,
                            "scene_json": None if ambiguous else scene_to_json(scenes[k]),
                            "nudged_json": None if ambiguous else scene_to_json(nudged[k]),
                            "detail": "" if ambiguous else (b if b.status > a.status else a).detail or
                            _first_mismatch(b if b.status > a.status else a)})
    return {"probe": probe, "nudge_zeros": nudge_zeros, "scenes": len(scenes), "verdicts_before": dict(counts),
            "changed": len(changes),
            "changed_on_ambiguous": sum(c["ambiguous"] for c in changes),
            "changed_elsewhere": sum(not c["ambiguous"] for c in changes), "changes": changes}


def _first_mismatch(j: Any) -> str:
    if not j.mismatches:
        return ""
    m = j.mismatches[0]
    return f"vertex {m.vertex}: expected {m.expected}, observed {m.observed}, ratio {m.ratio:.3g}"


def _verdicts(report_dir: Path) -> dict[str, list[str]]:
    from conformance.report import load_results

    _, cases = load_results(report_dir)
    out: dict[str, list[str]] = defaultdict(list)
    for c in cases:
        out[f"{c['test']} [{c['probe']}]"].append(c["status"])
    return dict(out)


def repeated_run(features: Sequence[str], backend: str = "osmesa-llvmpipe", profile: str = "ci",
                 timeout_s: float = 900.0, extra: Sequence[str] = ()) -> dict[str, Any]:
    """Run the suite twice on ``features`` and compare per-case verdicts."""
    runs = []
    root = str(Path(__file__).resolve().parents[2])  # litmus's checkout, wherever the child starts
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in (root, os.environ.get("PYTHONPATH", "")) if p)}
    with tempfile.TemporaryDirectory(prefix="litmus-stability-") as tmp:
        for k in range(2):
            report = Path(tmp) / f"run{k}"
            cmd = [sys.executable, "-m", "conformance.commands", "run", "--backend", backend, "--profile", profile,
                   "--features", ",".join(features), "--report", str(report), *extra]
            start = time.perf_counter()
            proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout_s, check=False, env=env)
            runs.append({"exit": proc.returncode, "wall_s": time.perf_counter() - start,
                         "verdicts": _verdicts(report), "tail": proc.stdout[-400:] + proc.stderr[-400:]})
    a, b = runs[0]["verdicts"], runs[1]["verdicts"]
    differences = [{"test": key, "first": a.get(key), "second": b.get(key)}
                   for key in sorted(set(a) | set(b)) if a.get(key) != b.get(key)]
    cases = sum(len(v) for v in a.values())
    return {"features": list(features), "profile": profile, "backend": backend, "cases": cases,
            "tests": len(a), "identical": not differences and cases > 0, "differences": differences,
            "exit_codes": [r["exit"] for r in runs], "wall_s": [r["wall_s"] for r in runs],
            "statuses": {s: sum(v.count(s) for v in a.values()) for s in sorted({x for v in a.values() for x in v})},
            "command": "litmus run --backend {} --profile {} --features {}".format(backend, profile,
                                                                                   ",".join(features)),
            "output_tail_if_empty": runs[0]["tail"] if cases == 0 else ""}


