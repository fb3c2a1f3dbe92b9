"""``litmus bench``: every method's speed against its accuracy in one run, the sweeps through the hard
regions, the tessellation study and (with ``--stability``) verdict stability.

    litmus bench [--quick] [--repeat N] [--backends a,b] [--json] [--chart FILE] [--report DIR] [--stability]

With ``--report DIR`` it writes ``DIR/bench/bench.json``, one SVG per chart and ``DIR/bench/charts.json``
(the manifest the HTML report reads: file, title, caption), then rebuilds ``DIR/index.html``.
"""

from __future__ import annotations

import json
import math
import platform
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from conformance.measure import BENCH_BACKENDS, BENCH_PARTS, charts, sweeps, tessellation, throughput
from conformance.measure import method_accuracy as acc
from conformance.measure.judged_cases import judged_scenes, measure_judged
from conformance.measure.methods import MODEL_METHODS, GLMethod, close_gl_methods, open_gl_methods
from conformance.vocabulary import PROBES

__all__ = ["Config", "jsonable", "run_benchmark", "text_table", "write_outputs"]

STABILITY_FEATURES = ("diffuse", "spot_cutoff", "specular_exponent")


@dataclass
class Config:
    quick: bool = False
    repeat: int = 5
    backends: tuple[str, ...] = BENCH_BACKENDS
    parts: tuple[str, ...] = BENCH_PARTS[:4]
    seed: int = 0

    @property
    def per_region(self) -> int:
        return 2 if self.quick else 12

    @property
    def large_vertices(self) -> int:
        return 2000 if self.quick else 100_000

    @property
    def reference_vertices(self) -> int:
        return 4 if self.quick else 16

    @property
    def small_scenes(self) -> int:
        return 10 if self.quick else 100

    @property
    def sweep_points(self) -> int:
        return 12 if self.quick else 60

    @property
    def nudge_per_region(self) -> int:
        return 3 if self.quick else 25

    @property
    def stability_features(self) -> tuple[str, ...]:
        return ("emission",) if self.quick else STABILITY_FEATURES


def log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def jsonable(x: Any) -> Any:
    if isinstance(x, dict):
        return {str(k): jsonable(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [jsonable(v) for v in x]
    if isinstance(x, np.generic):
        x = x.item()
    if isinstance(x, float) and not math.isfinite(x):
        return None if math.isnan(x) else ("inf" if x > 0 else "-inf")
    if isinstance(x, np.ndarray):
        return jsonable(x.tolist())
    return x


def _image_accuracy(gl: GLMethod, size: int = 64) -> dict[str, Any]:
    """The image probe's pixel error against the oracle's expected image (the pixel judge's interior pixels)
    over the lecture's lit spheres (front halves): its accuracy is quantisation and interpolation."""
    from conformance.verdict.scene import expected_image
    from oracle.examples import lecture_scenes

    scenes = [tessellation.front_half(s, size) for name, s in lecture_scenes().items() if name != "unlit_disk"]
    errs = []
    for scene, r in zip(scenes, gl.results(scenes), strict=True):
        if not r.ok:
            return {"unavailable": f"not measurable: {r.status}: {r.detail[:200]}"}
        exp, _, mask = expected_image(scene, size, size)
        errs.append(np.abs(np.asarray(r.image)[mask][:, :3] - exp[mask][:, :3]).ravel())
    e = np.concatenate(errs)
    return {"input": f"{len(scenes)} lecture spheres (front halves), {e.size // 3} interior pixels",
            "max_abs": float(e.max()), "p99_abs": float(np.percentile(e, 99)), "max_8bit_steps": float(e.max() * 255),
            "p99_8bit_steps": float(np.percentile(e, 99) * 255), "metric": "pixels vs the oracle's expected image"}


def run_benchmark(cfg: Config) -> dict[str, Any]:
    """Measure every part in ``cfg.parts``; return bench.json's content (arrays as lists)."""
    from conformance.measure.workloads import small_scene

    out: dict[str, Any] = {"config": {"quick": cfg.quick, "repeat": cfg.repeat, "backends": list(cfg.backends),
                                      "parts": list(cfg.parts), "seed": cfg.seed},
                           "machine": {"python": platform.python_version(), "platform": platform.platform()},
                           "started": time.time(), "methods": {}}
    probes = PROBES
    needs_gl = {"accuracy", "throughput", "sweeps", "tessellation", "stability"} & set(cfg.parts)
    log(f"litmus bench: starting backends {', '.join(cfg.backends)}")
    gl_methods = open_gl_methods(cfg.backends, probes, small_scene(0), log=log) if needs_gl else []
    try:
        for m in gl_methods:
            out["methods"][m.name] = {"kind": "gl", "backend": m.backend_name, "probe": m.probe,
                                      "renderer": m.renderer, "unavailable": m.unavailable}
        for m in MODEL_METHODS:
            out["methods"][m.name] = {"kind": m.kind, "note": m.note}
        llvm_point = next((m for m in gl_methods if m.backend_name == "osmesa-llvmpipe" and m.probe == "point"
                           and not m.unavailable), None)
        llvm_image = next((m for m in gl_methods if m.backend_name == "osmesa-llvmpipe" and m.probe == "image"
                           and not m.unavailable), None)
        if "accuracy" in cfg.parts:
            out["accuracy"] = _accuracy(cfg, gl_methods)
        if "throughput" in cfg.parts:
            out["throughput"] = _throughput(cfg, gl_methods)
        if "sweeps" in cfg.parts:
            out["sweeps"] = {}
            for name, build in sweeps.SWEEPS.items():
                start = time.perf_counter()
                out["sweeps"][name] = sweeps.sweep_summary(sweeps.run_sweep(build(cfg.sweep_points), llvm_point))
                log(f"  sweep {name}: {time.perf_counter() - start:.1f} s")
        if "tessellation" in cfg.parts:
            start = time.perf_counter()
            levels, size = (tessellation.QUICK_LEVELS, 64) if cfg.quick else (tessellation.LEVELS, 192)
            out["tessellation"] = {"size": size, "rows": tessellation.tessellation_rows(
                levels, size, 1 if cfg.quick else 3, llvm_image)}
            log(f"  tessellation: {time.perf_counter() - start:.1f} s")
        if "stability" in cfg.parts:
            out["stability"] = _stability(cfg, llvm_point)
    finally:
        close_gl_methods(gl_methods)
    if "accuracy" in out and "throughput" in out:
        out["pareto"] = _pareto_rows(out)
    out["wall_s"] = time.time() - out["started"]
    return out


def _accuracy(cfg: Config, gl_methods: list[GLMethod]) -> dict[str, Any]:
    start = time.perf_counter()
    inputs = acc.accuracy_inputs(cfg.per_region, cfg.seed)
    log(f"  accuracy inputs: {len(inputs.scenes)} scenes, {inputs.vertex_lights} vertex-lights, reference in "
         f"{time.perf_counter() - start:.1f} s")
    rows: dict[str, Any] = {}
    for m in MODEL_METHODS:
        if m.kind == "reference":
            rows[m.name] = {"note": "the yardstick: 0 by definition"}
            continue
        rows[m.name] = acc.error_summary(acc.errors_against(inputs, [m.run(s) for s in inputs.scenes]))
    for m in gl_methods:
        if m.unavailable:
            rows[m.name] = {"unavailable": m.unavailable}
        elif m.probe == "image":
            rows[m.name] = _image_accuracy(m)
        else:
            colours, statuses = m.colours(inputs.scenes)
            summary = acc.error_summary(acc.errors_against(inputs, colours))
            bad = [s for s in statuses if s != "ok"]
            if bad:
                summary["probe_failures"] = {"count": len(bad), "first": bad[0]}
            rows[m.name] = summary
    log(f"  accuracy: {time.perf_counter() - start:.1f} s")
    return {"scenes": len(inputs.scenes), "vertex_lights": inputs.vertex_lights,
            "regions": sorted(set(inputs.region)), "per_region": cfg.per_region,
            "quantity": "front face clamped primary colour (points, GL_SINGLE_COLOR); ulp32 = error / float32 "
                        "spacing of the reference value (floored at 2^-20); vertices the judge calls ambiguous or "
                        "undefined left out", "methods": rows}


def _throughput(cfg: Config, gl_methods: list[GLMethod]) -> dict[str, Any]:
    start = time.perf_counter()
    large = throughput.large_scene(cfg.large_vertices)
    smalls = throughput.small_scenes(cfg.small_scenes)
    rows: dict[str, Any] = {}
    for m in MODEL_METHODS:
        if m.kind == "reference":
            rows[m.name] = throughput.measure_model(m, throughput.large_scene(cfg.reference_vertices),
                                                    smalls[: max(2, cfg.small_scenes // 10)], max(1, cfg.repeat // 2))
        else:
            rows[m.name] = throughput.measure_model(m, large, smalls, cfg.repeat)
    for m in gl_methods:
        rows[m.name] = {"unavailable": m.unavailable} if m.unavailable else \
            throughput.measure_gl(m, large, smalls, cfg.repeat)
        if not m.unavailable:
            rows[m.name]["judged"] = measure_judged(m, judged_scenes(cfg.small_scenes, m.probe, cfg.seed))
    base = rows["oracle float64"]
    for row in rows.values():
        if "vertex_lights_per_s" in row:
            row["vertex_lights_ratio_to_float64"] = row["vertex_lights_per_s"]["median"] / \
                base["vertex_lights_per_s"]["median"]
            row["scenes_ratio_to_float64"] = row["scenes_per_s"]["median"] / base["scenes_per_s"]["median"]
    log(f"  throughput: {time.perf_counter() - start:.1f} s")
    return {"large_scene": f"conformance.measure.workloads.benchmark_scene(8, {cfg.large_vertices}) "
                           f"(mpmath: {cfg.reference_vertices} vertices)",
            "small_scenes": f"{cfg.small_scenes} x conformance.measure.workloads.small_scene (1 light, 3 vertices)",
            "repeat": cfg.repeat, "methods": rows}


def _stability(cfg: Config, llvm_point: GLMethod | None) -> dict[str, Any]:
    from conformance.measure.verdict_stability import nudged_verdicts, repeated_run

    start = time.perf_counter()
    result: dict[str, Any] = {}
    extra = ["--probe", "point"] if cfg.quick else []
    result["repeated_run"] = repeated_run(cfg.stability_features, extra=extra)
    if llvm_point is None:
        result["nudge"] = {"unavailable": "osmesa-llvmpipe's point probe is not available here"}
    else:
        scenes = []
        for k, name in enumerate(acc.INPUT_REGIONS):
            scenes += acc.draw_scenes(acc.INPUT_REGIONS[name](), cfg.nudge_per_region, 1000 + k)
        result["nudge"] = nudged_verdicts(scenes, llvm_point.backend, seed=cfg.seed)
        result["nudge_zeros_too"] = nudged_verdicts(scenes, llvm_point.backend, seed=cfg.seed, nudge_zeros=True)
    log(f"  stability: {time.perf_counter() - start:.1f} s")
    return result


def _pareto_rows(out: dict[str, Any]) -> list[dict[str, Any]]:
    rows = []
    for name, a in out["accuracy"]["methods"].items():
        t = out["throughput"]["methods"].get(name, {})
        if "vertex_lights_per_s" not in t or "unavailable" in a:
            continue
        kind = out["methods"][name]["kind"]
        if kind == "reference":
            mx, p99 = 0.0, 0.0
        elif "all" in a:
            mx, p99 = a["all"]["max_abs"], a["all"]["p99_abs"]
        else:
            mx, p99 = a["max_abs"], a["p99_abs"]
            name = f"{name} (pixels, lecture spheres)"
        if mx is None:
            continue
        rows.append({"name": name, "kind": "gl" if kind == "gl" else kind, "speed": t["vertex_lights_per_s"]["median"],
                     "max_error": mx, "p99_error": p99, "other_input": "all" not in a and kind != "reference"})
    return rows


# ----------------------------------------------------------------------------------------------------------
# output


def _fmt(x: Any, spec: str = ".3g") -> str:
    return "-" if x is None else format(x, spec) if isinstance(x, int | float) else str(x)


def text_table(result: dict[str, Any]) -> str:
    lines = []
    if "throughput" in result or "accuracy" in result:
        acc_rows = result.get("accuracy", {}).get("methods", {})
        thr_rows = result.get("throughput", {}).get("methods", {})
        lines.append(f"{'method':<26} {'vertex-lights/s':>15} {'(min..max)':>19} {'x float64':>9} {'scenes/s':>9} "
                     f"{'x f64':>7} {'max err':>9} {'p99 err':>9} {'max ulp32':>10} {'hard max':>9}")
        for name in result["methods"]:
            a, t = acc_rows.get(name, {}), thr_rows.get(name, {})
            why = a.get("unavailable") or t.get("unavailable")
            if why:
                lines.append(f"{name:<26} {why}")
                continue
            vl = t.get("vertex_lights_per_s", {})
            sc = t.get("scenes_per_s", {})
            span = f"{_fmt(vl.get('min'))}..{_fmt(vl.get('max'))}" if vl else "-"
            whole = a.get("all", a)
            hard = a.get("hard_regions", {})
            lines.append(f"{name:<26} {_fmt(vl.get('median')):>15} {span:>19} "
                         f"{_fmt(t.get('vertex_lights_ratio_to_float64')):>9} {_fmt(sc.get('median')):>9} "
                         f"{_fmt(t.get('scenes_ratio_to_float64')):>7} {_fmt(whole.get('max_abs')):>9} "
                         f"{_fmt(whole.get('p99_abs')):>9} {_fmt(whole.get('max_ulp32')):>10} "
                         f"{_fmt(hard.get('max_abs')):>9}")
        judged = {name: t["judged"] for name, t in thr_rows.items() if "judged_cases_per_s" in t.get("judged", {})}
        if judged:
            lines.append(f"{'judged cases (suite)':<26} {'cases/s':>9} {'probe-only scenes/s':>20} {'probe':>6} "
                         f"{'oracle':>7} {'judge':>6}  verdicts")
        for name, j in judged.items():
            raw = thr_rows[name].get("scenes_per_s", {}).get("median")
            share = j["share"]
            lines.append(f"{name:<26} {_fmt(j['judged_cases_per_s']):>9} {_fmt(raw):>20} {share['probe']:>6.0%} "
                         f"{share['oracle']:>7.0%} {share['judge']:>6.0%}  "
                         + ", ".join(f"{k} {v}" for k, v in sorted(j["verdicts"].items())))
        if "accuracy" in result:
            lines.append(f"accuracy input: {result['accuracy']['scenes']} scenes ({result['accuracy']['regions']}), "
                         f"{result['accuracy']['quantity']}")
    for name, s in result.get("sweeps", {}).items():
        worst = ", ".join(f"{m} {_fmt(w['error'] if w else None, '.2g')}" for m, w in s["worst_unflagged"].items())
        lines.append(f"sweep {name:<15} worst unflagged error: {worst}")
    stab = result.get("stability")
    if stab:
        rr = stab["repeated_run"]
        lines.append(f"repeated ci run ({rr['command']}): {rr['cases']} cases, identical: {rr['identical']}, "
                     f"{len(rr['differences'])} differences")
        for key in ("nudge", "nudge_zeros_too"):
            n = stab.get(key, {})
            if "scenes" in n:
                lines.append(f"one-ulp nudge{' (zeros too)' if n['nudge_zeros'] else ''}: {n['scenes']} scenes, "
                             f"{n['changed']} verdicts changed, {n['changed_on_ambiguous']} of them ambiguous, "
                             f"{n['changed_elsewhere']} elsewhere")
    return "\n".join(lines)


def _ratio(result: dict[str, Any], name: str, base: str) -> float | None:
    t = result.get("throughput", {}).get("methods", {})
    if "vertex_lights_per_s" not in t.get(name, {}) or "vertex_lights_per_s" not in t.get(base, {}):
        return None
    return t[name]["vertex_lights_per_s"]["median"] / t[base]["vertex_lights_per_s"]["median"]


def pareto_caption(result: dict[str, Any], front: list[str]) -> str:
    a = result["accuracy"]["methods"]
    r64 = _ratio(result, "oracle float64", "mpmath reference")
    r32 = _ratio(result, "oracle float32", "oracle float64")
    rgl = _ratio(result, "osmesa-llvmpipe point", "oracle float64")
    parts = [f"Over {result['accuracy']['scenes']} scenes (hard regions included) the Pareto front is "
             f"{', '.join(front)} (image probes, hollow, show pixel error on the lecture spheres and are not in it)"]
    if r64:
        parts.append(f"the float64 oracle runs {r64:.3g}x the mpmath reference's rate with max error "
                     f"{_fmt(a['oracle float64']['all']['max_abs'], '.2g')}")
    if r32:
        parts.append(f"float32 runs {r32:.3g}x float64's rate with max error "
                     f"{_fmt(a['oracle float32']['all']['max_abs'], '.2g')}")
    if rgl and "all" in a.get("osmesa-llvmpipe point", {}):
        parts.append(f"llvmpipe's point probe runs {rgl:.3g}x float64 end to end with max error "
                     f"{_fmt(a['osmesa-llvmpipe point']['all']['max_abs'], '.2g')}")
    return "; ".join(parts) + "."


def judged_rows(result: dict[str, Any]) -> list[dict[str, Any]]:
    """Per GL method: judged cases/s (scene -> probe -> oracle with bounds -> verdict) beside its probe-only
    scenes/s, for the chart."""
    rows = []
    for name, t in result.get("throughput", {}).get("methods", {}).items():
        j = t.get("judged", {})
        if "judged_cases_per_s" in j and "scenes_per_s" in t:
            rows.append({"name": name, "judged": j["judged_cases_per_s"], "probe_only": t["scenes_per_s"]["median"],
                         "share": j["share"], "cases": j["cases"]})
    return rows


def judged_caption(rows: list[dict[str, Any]]) -> str:
    parts = [f"{r['name']} judges {r['judged']:.3g} cases/s against {r['probe_only']:.3g} scenes/s for the probe "
             f"alone (of a case's time: probe {r['share']['probe']:.0%}, oracle with bounds "
             f"{r['share']['oracle']:.0%}, judge {r['share']['judge']:.0%})" for r in rows]
    return ("One scene per round trip, as a suite test sends them, whole-domain draws (image: the lecture spheres); "
            + "; ".join(parts) + ".")


def sweep_caption(s: dict[str, Any]) -> str:
    w = s["worst_unflagged"]
    gl = next((m for m in w if m not in {mm.name for mm in MODEL_METHODS}), None)
    text = (f"{s['title']}: away from points the judge accepts either side, float64 stays within "
            f"{_fmt((w.get('oracle float64') or {}).get('error'), '.1e')}, float32 reaches "
            f"{_fmt((w.get('oracle float32') or {}).get('error'), '.1e')} at {s['x_label']} = "
            f"{_fmt((w.get('oracle float32') or {}).get('x'), '.2g')}")
    if gl and w.get(gl):
        text += f", {gl} reaches {_fmt(w[gl]['error'], '.1e')} at {_fmt(w[gl]['x'], '.2g')}"
    if w.get("Phong (lecture)"):
        text += f" (Phong differs by up to {_fmt(w['Phong (lecture)']['error'], '.2g')}: a model difference)"
    flagged = sum(s["flagged"])
    text += (f"; {flagged} of {len(s['x'])} points are ambiguous or undefined for the judge" if flagged
             else "; the judge flags none of these points")
    return text + f"; why: {s['why']}."


def tessellation_caption(t: dict[str, Any]) -> str:
    rows = [r for r in t["rows"] if r["sphere"] == "lit_sphere" and r["oracle_gouraud"]["mean"] is not None]
    if not rows:
        return "No tessellation level had pixels to compare."
    first, last = rows[0], rows[-1]
    text = (f"Mean Gouraud error of the lecture's lit sphere against per-pixel lighting ({t['size']} px) falls "
            f"from {first['oracle_gouraud']['mean']:.3g} at {first['triangles']} front triangles to "
            f"{last['oracle_gouraud']['mean']:.3g} at {last['triangles']}")
    gl = [r for r in rows if "gl_vs_oracle_gouraud" in r and r["gl_vs_oracle_gouraud"]["max"] is not None]
    if gl:
        worst = max(r["gl_vs_oracle_gouraud"]["max"] for r in gl)
        text += (f"; llvmpipe's image stays within {worst:.3g} ({worst * 255:.2g} 8-bit steps) of the oracle's "
                 f"Gouraud image, rendering in {min(r['gl_render_s'] for r in gl) * 1e3:.2g}.."
                 f"{max(r['gl_render_s'] for r in gl) * 1e3:.2g} ms")
    return text + "."


def write_outputs(result: dict[str, Any], bench_dir: Path) -> list[dict[str, str]]:
    """bench.json, the charts and charts.json in ``bench_dir``; returns the manifest."""
    bench_dir.mkdir(parents=True, exist_ok=True)
    manifest = []
    if result.get("pareto"):
        front = charts.pareto_chart(result["pareto"], bench_dir / "pareto.svg")
        result["pareto_front"] = front
        manifest.append({"file": "pareto.svg", "title": "Speed against accuracy",
                         "caption": pareto_caption(result, front)})
    judged = judged_rows(result)
    if judged:
        charts.judged_chart(judged, bench_dir / "judged.svg")
        manifest.append({"file": "judged.svg", "title": "The suite's own throughput",
                         "caption": judged_caption(judged)})
    for name, s in result.get("sweeps", {}).items():
        charts.sweep_chart(s, bench_dir / f"sweep-{name}.svg")
        manifest.append({"file": f"sweep-{name}.svg", "title": s["title"], "caption": sweep_caption(s)})
    if result.get("tessellation"):
        charts.tessellation_chart(result["tessellation"]["rows"], bench_dir / "tessellation.svg")
        manifest.append({"file": "tessellation.svg", "title": "Tessellation: Gouraud against per-pixel lighting",
                         "caption": tessellation_caption(result["tessellation"])})
    (bench_dir / "bench.json").write_text(json.dumps(jsonable(result), indent=1))
    (bench_dir / "charts.json").write_text(json.dumps(manifest, indent=1))
    return manifest
