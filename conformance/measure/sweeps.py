"""One-parameter sweeps through the hard regions: each method's error against the mpmath reference as the
input walks toward the singular point (log-spaced, so the last decades are seen).

Each sweep is a few scenes whose vertices carry the swept parameter (one scene per point where the parameter
is scene state: shininess, the modelview). The error at a sweep point is the largest channel error of the
front clamped primary colour over the vertices of that point (the compared quantity of
``conformance.measure.methods``). Points where the judge would accept either side of a discontinuity, or
where the spec leaves the result undefined (the oracle's GL_SPEC flags), are marked: there an error is
allowed to be as large as the jump.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from conformance.measure.methods import MODEL_METHODS, GLMethod, comparable
from oracle.bounds import GL_SPEC
from oracle.lighting import shade
from oracle.matrices import column_major_float32, rotation
from oracle.reference import reference_shade
from oracle.scene import Light, LightModel, Material, Materials, Scene, Vertices

__all__ = ["SWEEPS", "Sweep", "run_sweep"]

ERROR_FLOOR = 1e-18  # exact agreement is drawn here on a log axis


@dataclass
class Sweep:
    region: str
    title: str
    x_label: str
    x: np.ndarray
    scenes: list[Scene]
    groups: list[tuple[int, np.ndarray]]  # per sweep point: (scene index, its vertex indices)
    why: str  # what the method's failure there comes from (for the caption)
    phong: bool = False  # Phong is meaningful here (a specular sweep), as a model difference
    log_x: bool = True
    errors: dict[str, list[float | None]] = field(default_factory=dict)
    flagged: list[bool] = field(default_factory=list)


def _points_scene(lights: Sequence[Light], position: np.ndarray, normal: np.ndarray, **kw: Any) -> Scene:
    n = len(position)
    pos = np.c_[position, np.ones(n)] if position.shape[1] == 3 else position
    return comparable(Scene(lights=tuple(lights), vertices=Vertices(pos, normal), primitive="points", **kw))


def _one_scene(region: str, title: str, x_label: str, x: np.ndarray, scene: Scene, per_point: int, why: str,
               **kw: Any) -> Sweep:
    groups = [(0, np.arange(k * per_point, (k + 1) * per_point)) for k in range(len(x))]
    return Sweep(region, title, x_label, x, [scene], groups, why, **kw)


def spot_edge(points: int) -> Sweep:
    """Vertices at angle cutoff -/+ delta from the spot axis (one inside, one outside per point)."""
    delta = np.geomspace(1.0, 1e-7, points)  # degrees
    cutoff = 30.0
    rows, normals = [], []
    for d in delta:
        for theta in (cutoff - d, cutoff + d):
            t = math.radians(theta)
            u = np.array([math.sin(t), 0.0, -math.cos(t)])
            rows.append(2.0 * u)
            normals.append(-u)
    light = Light(index=0, position=(0.0, 0.0, 0.0, 1.0), spot_direction=(0.0, 0.0, -1.0), spot_cutoff=cutoff,
                  spot_exponent=2.0)
    mat = Material(ambient=(0.0, 0.0, 0.0, 1.0), diffuse=(0.8, 0.8, 0.8, 1.0))
    scene = _points_scene([light], np.array(rows), np.array(normals), material=Materials(mat, mat))
    return _one_scene("spot_edge", "Spot-cone edge", "angle to the cone edge (degrees)", delta, scene, 2,
                      "the cone test compares float32-rounded directions with cos(cutoff), so within a few float32 "
                      "ulp of the edge a vertex can fall either side and the colour jumps by the whole spot term")


def grazing(points: int) -> Sweep:
    """Normals tilted delta above and below the tangent plane of a directional light in a general direction
    (so n.VP is a sum of products that cancel); shininess 0, so the specular gate f_i switches the whole
    specular colour at n.VP = 0."""
    delta = np.geomspace(0.1, 1e-9, points)  # radians
    light_dir = np.array([1.0, 2.0, 2.0]) / 3.0
    tangent = np.array([2.0, -2.0, 1.0]) / 3.0  # orthogonal to light_dir
    normals = [math.cos(s) * tangent + math.sin(s) * light_dir for d in delta for s in (d, -d)]
    mat = Material(ambient=(0.0, 0.0, 0.0, 1.0), diffuse=(0.8, 0.8, 0.8, 1.0), specular=(0.5, 0.5, 0.5, 1.0),
                   shininess=0.0)
    n = len(normals)
    scene = _points_scene([Light(index=0, position=(*light_dir, 0.0))], np.zeros((n, 3)), np.array(normals),
                          material=Materials(mat, mat))
    return _one_scene("grazing", "Grazing light (n.VP near 0)", "n.VP", np.sin(delta), scene, 2,
                      "n.VP is a sum of products that cancel, so its sign (the specular gate, with 0^0 = 1 at "
                      "shininess 0 the whole specular colour) is decided by rounding")


def shininess(points: int) -> Sweep:
    """Shininess 1..128 at normals a little off the highlight centre (n.h just below 1)."""
    values = np.unique(np.round(np.geomspace(1.0, 128.0, points), 3))
    alphas = np.array([1e-3, 3e-3, 1e-2, 3e-2, 1e-1])
    normals = np.c_[np.sin(alphas), np.zeros_like(alphas), np.cos(alphas)]
    scenes, groups = [], []
    for k, s in enumerate(values):
        mat = Material(ambient=(0.0, 0.0, 0.0, 1.0), diffuse=(0.0, 0.0, 0.0, 1.0), specular=(1.0, 1.0, 1.0, 1.0),
                       shininess=float(s))
        scenes.append(_points_scene([Light(index=0, position=(0.0, 0.0, 1.0, 0.0))], np.zeros((len(alphas), 3)),
                                    normals, material=Materials(mat, mat), normalize=True))
        groups.append((k, np.arange(len(alphas))))
    return Sweep("exponent_limits", "Shininess up to 128 near n.h = 1", "shininess", values, scenes, groups,
                 "(n.h)^s amplifies a relative error in n.h s-fold, and llvmpipe evaluates pow as "
                 "exp2(s log2 x) with ~20-bit polynomials", phong=True)


def half_vector(points: int) -> Sweep:
    """Local viewer, the light straight behind the vertex as seen from the eye: h = VP + VPe -> 0."""
    xs = np.geomspace(0.1, 1e-9, points)
    position = np.c_[xs, np.zeros(points), np.full(points, -1.5)]
    normal = np.tile([-1.0 / math.sqrt(2.0), 0.0, -1.0 / math.sqrt(2.0)], (points, 1))  # n.VP > 0, n.h^ > 0
    mat = Material(ambient=(0.0, 0.0, 0.0, 1.0), diffuse=(0.0, 0.0, 0.0, 1.0), specular=(1.0, 1.0, 1.0, 1.0),
                   shininess=16.0)
    light = np.array([0.0, 0.0, -4.0])  # farther from the vertex than the eye: VP and VPe do not cancel exactly
    scene = _points_scene([Light(index=0, position=(*light, 1.0))], position, normal,
                          material=Materials(mat, mat), light_model=LightModel(local_viewer=True))
    vp = light - position
    h = vp / np.linalg.norm(vp, axis=1, keepdims=True) - position / np.linalg.norm(position, axis=1, keepdims=True)
    h = np.linalg.norm(h, axis=1)
    return _one_scene("opposite_eye", "Half vector near 0 (local viewer)", "|h|", h, scene, 1,
                      "h = VP + VPe cancels, so the rounding of two nearly opposite unit vectors is amplified by "
                      "1/|h| in h's direction (the one sweep where float64 itself loses digits; Phong has no h)",
                      phong=True)


def light_distance(points: int) -> Sweep:
    """A positional light at the eye's origin, vertices at distance d toward 0 (attenuation 1 + d + d^2)."""
    d = np.geomspace(1.0, 1e-20, points)
    u = np.array([0.36, 0.48, -0.8])
    mat = Material(ambient=(0.0, 0.0, 0.0, 1.0), diffuse=(0.5, 0.5, 0.5, 1.0), specular=(0.2, 0.2, 0.2, 1.0),
                   shininess=8.0)
    light = Light(index=0, position=(0.0, 0.0, 0.0, 1.0), linear_attenuation=1.0, quadratic_attenuation=1.0)
    scene = _points_scene([light], d[:, None] * u, np.tile(-u, (points, 1)), material=Materials(mat, mat))
    return _one_scene("light_at_vertex", "Distance to a positional light toward 0", "distance |VP|", d, scene, 1,
                      "|VP|^2 underflows in float32 below about 1e-19 (llvmpipe flushes it to 0), so the direction "
                      "VP = (P - V)/|P - V| becomes 0/0 (GL guarantees only magnitudes down to 2^-32)")


def normal_length(points: int) -> Sweep:
    """GL_NORMALIZE of normals of length l toward 0."""
    lengths = np.geomspace(1.0, 1e-25, points)
    u = np.array([0.6, 0.0, 0.8])
    mat = Material(ambient=(0.0, 0.0, 0.0, 1.0), diffuse=(0.8, 0.8, 0.8, 1.0), specular=(0.5, 0.5, 0.5, 1.0),
                   shininess=8.0)
    light = Light(index=0, position=(0.3, 0.4, 0.866, 0.0))
    scene = _points_scene([light], np.zeros((points, 3)), lengths[:, None] * u, material=Materials(mat, mat),
                          normalize=True)
    return _one_scene("tiny_normals", "Normal length toward 0 (GL_NORMALIZE)", "|n|", lengths, scene, 1,
                      "n.n underflows in float32 below |n| ~ 1e-19 and normalising 0 gives 0/0; GL guarantees "
                      "only magnitudes in [2^-32, 2^32], so the oracle calls it undefined before that")


def conditioning(points: int) -> Sweep:
    """GL_NORMALIZE under modelviews R1 diag(1, 1, 1/k) R2 with condition number k toward 1e10."""
    kappa = np.geomspace(1.0, 1e10, points)
    rng = np.random.default_rng(7)
    normals = rng.normal(size=(5, 3))
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    r1, r2 = rotation((1.0, 2.0, 3.0), 0.7), rotation((-2.0, 1.0, 0.5), 1.1)
    mat = Material(ambient=(0.0, 0.0, 0.0, 1.0), diffuse=(0.8, 0.8, 0.8, 1.0), specular=(0.5, 0.5, 0.5, 1.0),
                   shininess=8.0)
    scenes, groups = [], []
    for k, c in enumerate(kappa):
        m = r1 @ np.diag([1.0, 1.0, 1.0 / c, 1.0]) @ r2
        m[:3, 3] = (0.0, 0.0, -5.0)
        mv = column_major_float32(m)
        scenes.append(_points_scene([Light(index=0, position=(0.3, 0.4, 0.866, 0.0))], np.zeros((5, 3)), normals,
                                    material=Materials(mat, mat), normalize=True, modelview=mv))
        groups.append((k, np.arange(5)))
    return Sweep("conditioning", "Modelview conditioning (normal transform)", "condition number of the modelview",
                 kappa, scenes, groups,
                 "the normal matrix is the inverse transpose of the float32 modelview: the oracle's cofactor form "
                 "keeps the normal's direction even in float32, an implementation that inverts the matrix "
                 "numerically can lose it as the condition number grows")


SWEEPS: dict[str, Callable[[int], Sweep]] = {
    "spot_edge": spot_edge,
    "grazing": grazing,
    "shininess": shininess,
    "half_vector": half_vector,
    "light_distance": light_distance,
    "normal_length": normal_length,
    "conditioning": conditioning,
}


def _point_errors(sweep: Sweep, ref: list[np.ndarray], got: list[np.ndarray | None]) -> list[float | None]:
    out: list[float | None] = []
    for scene_index, verts in sweep.groups:
        g, r = got[scene_index], ref[scene_index]
        if g is None:
            out.append(None)
            continue
        e = np.abs(g[verts] - r[verts])
        finite_ref = np.all(np.isfinite(r[verts]), axis=1)
        if not finite_ref.any():
            out.append(None)  # the reference itself is undefined at this point
            continue
        e = e[finite_ref]
        out.append(float(np.inf) if not np.all(np.isfinite(e)) else float(e.max()))
    return out


def run_sweep(sweep: Sweep, gl: GLMethod | None) -> Sweep:
    """Fill ``sweep.errors`` (method name -> error per point, None where nothing could be measured; inf where a
    method returned NaN or infinity) and ``sweep.flagged``."""
    ref, judged = [], []
    for scene in sweep.scenes:
        r = reference_shade(scene).as_float64()
        ref.append(np.asarray(r.front.primary, dtype=np.float64))
        s = shade(scene, error_model=GL_SPEC)
        judged.append(s.ambiguous | s.undefined_any | r.undefined_any)
    sweep.flagged = [bool(judged[si][v].any()) for si, v in sweep.groups]
    for m in MODEL_METHODS:
        if m.kind == "reference" or not m.in_sweeps or (m.kind == "model-difference" and not sweep.phong):
            continue
        got = []
        for scene in sweep.scenes:
            try:
                got.append(np.asarray(m.run(scene), dtype=np.float64))
            except (FloatingPointError, ValueError, ZeroDivisionError):
                got.append(None)
        sweep.errors[m.name] = _point_errors(sweep, ref, got)
    if gl is not None and not gl.unavailable:
        colours, _ = gl.colours(sweep.scenes)
        sweep.errors[gl.name] = _point_errors(sweep, ref, colours)
    return sweep


def sweep_summary(sweep: Sweep) -> dict[str, Any]:
    """JSON-ready: the sweep's points, each method's errors, the worst point of each, flagged points."""
    def worst(errs: list[float | None]) -> dict[str, Any] | None:
        vals = [(e, k) for k, e in enumerate(errs) if e is not None]
        if not vals:
            return None
        e, k = max(vals)
        return {"error": e, "x": float(sweep.x[k]), "flagged": sweep.flagged[k]}

    return {"region": sweep.region, "title": sweep.title, "x_label": sweep.x_label, "x": sweep.x.tolist(),
            "errors": sweep.errors, "flagged": sweep.flagged, "why": sweep.why,
            "worst": {name: worst(errs) for name, errs in sweep.errors.items()},
            "worst_unflagged": {name: worst([e if not f else None for e, f in zip(errs, sweep.flagged, strict=True)])
                                for name, errs in sweep.errors.items()}}
