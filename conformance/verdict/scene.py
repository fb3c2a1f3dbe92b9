"""Judging observed colours against the oracle: verdicts, tolerances and the rule that applied.

Vertex tolerance (feedback and point probes), per vertex and channel:

    tol = FLOOR + bound_GL

where ``bound_GL`` is the oracle's propagated error bound for this very scene and vertex under GL 2.1's allowance
of 1 part in 10^5 per operation (spec 2.1.1, ``oracle.bounds.GL_SPEC``), and ``FLOOR`` = 1e-5 absorbs what the
equation does not model (the float32 read-back, the order in which an implementation sums); a vertex probe read
from a fixed-point colour buffer (OpenGL ES 1.1's 8-bit point probe) adds one step of that buffer
(``quantisation_step``). An observed value passes when ``|observed - expected| <= tol`` in every channel. A vertex
the oracle flags (spot-cone edge, specular gate at n.VP = 0, undefined maths) or whose polygon is nearly edge-on
(front or back colour) is *ambiguous* when the observed value lies inside ``[lo - tol, hi + tol]``, the envelope of
every side of its discontinuities: reported, never a failure.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from conformance.vocabulary import PIXEL_COUNT_FRACTION, Status
from conformance.vocabulary import TOLERANCE_FLOOR as FLOOR
from oracle.bounds import GL_SPEC
from oracle.lighting import shade
from oracle.scene import Scene
from oracle.shading import FaceShading, Shading
from oracle.shading_variant import GL, ShadingVariant

MAX_MISMATCHES_KEPT = 16
TOLERANCE_RULE = (
    "per channel: |observed - expected| <= 1e-5 + B, B = the oracle's error bound for this scene and vertex "
    "with 1e-5 relative error per operation (GL 2.1 section 2.1.1); near a flagged discontinuity, inside the "
    "envelope of both sides widened by the same tolerance is ambiguous; a vertex whose tolerance is 1 or more in "
    "some channel admits every colour and is not judged (ambiguous, ill-conditioned)"
)
FACING_EPSILON = 1e-3  # window-space area (pixels^2) below which a polygon's facing is ambiguous


_RESULT_STATUS = {"ok": Status.PASS, "crash": Status.CRASH, "timeout": Status.TIMEOUT, "gl-error": Status.GL_ERROR,
                  "unsupported": Status.UNSUPPORTED, "error": Status.CRASH}


def verdict_of_probe_status(status: str) -> Status:
    """The verdict for a probe that did not return "ok" data (an unknown or "error" status counts as a crash)."""
    return _RESULT_STATUS.get(status, Status.CRASH)


@dataclass
class Mismatch:
    """One vertex outside its tolerance: what was expected, what came, and why it was allowed or not."""

    vertex: int
    face: str
    expected: list[float]
    observed: list[float]
    tolerance: list[float]
    lo: list[float]
    hi: list[float]
    ratio: float  # worst |observed - expected| / tolerance over the channels
    reason: str  # "" for a failure, else why it is ambiguous
    terms: dict[str, Any] = field(default_factory=dict)  # the oracle's per-term breakdown at this vertex
    predicted: list[float] | None = None  # a known case: what the deviation's model predicts here

    def as_dict(self) -> dict[str, Any]:
        return {k: v for k, v in vars(self).items() if k != "predicted" or v is not None}


@dataclass
class Judgement:
    status: Status
    probe: str
    vertices: int = 0
    failed: int = 0
    ambiguous: int = 0
    worst_ratio: float = 0.0  # max |observed - expected| / tolerance over every judged value
    mismatches: list[Mismatch] = field(default_factory=list)
    rule: str = TOLERANCE_RULE
    detail: str = ""
    # a known case (conformance.verdict.known): which deviations explain it, whether by a coarse expectation (no
    # model), what the exact judgement said, and the worst error / tolerance against the model's prediction
    known: tuple[str, ...] = ()
    coarse: bool = False
    exact_status: str = ""
    model_worst_ratio: float | None = None

    def as_dict(self) -> dict[str, Any]:
        unset = {"known": (), "coarse": False, "exact_status": "", "model_worst_ratio": None}
        out = {k: v for k, v in vars(self).items() if k != "mismatches" and not (k in unset and v == unset[k])}
        out["status"] = self.status.label
        if self.known:
            out["known"] = list(self.known)
        out["mismatches"] = [m.as_dict() for m in self.mismatches]
        return out


def oracle_shading(scene: Scene, variant: ShadingVariant = GL) -> Shading:
    """The oracle's verdict material for a scene: GL's tolerance model, flags and envelopes; with a ``variant``
    (oracle.shading_variant), what a model of a known deviation predicts instead."""
    return shade(scene, error_model=GL_SPEC, variant=variant)


def predicted_colours(shading: Shading, probe: str, face: str, vertex: int) -> list[float]:
    """The colour a vertex probe should read at one vertex and face under ``shading``."""
    return _expected(shading.face(face), with_secondary=probe == "point")[0][vertex].tolist()


def _expected(face: FaceShading, with_secondary: bool) -> tuple[np.ndarray, ...]:
    """Expected value, error bound, envelope lo/hi (N, 4) as the probe sees it."""
    if not with_secondary:
        return face.primary, face.primary_error, face.primary_lo, face.primary_hi

    def summed(p: np.ndarray, s: np.ndarray) -> np.ndarray:
        out = p.copy()
        out[:, :3] += s[:, :3]  # GL's colour sum adds RGB; alpha is the primary's
        return out

    return (summed(face.primary, face.secondary), summed(face.primary_error, face.secondary_error),
            summed(face.primary_lo, face.secondary_lo), summed(face.primary_hi, face.secondary_hi))


def _polygon_faces(scene: Scene, window: np.ndarray, polygon: np.ndarray,
                   primitive: str | None = None) -> tuple[np.ndarray, np.ndarray]:
    """For each emitted vertex: 'back' or 'front' by the polygon's window-space area, and facing ambiguity."""
    faces = np.full(len(polygon), "front", dtype=object)
    unsure = np.zeros(len(polygon), dtype=bool)
    if not scene.light_model.two_side or (primitive or scene.primitive) in ("points", "lines", "line_strip",
                                                                              "line_loop"):
        return faces, unsure
    for p in np.unique(polygon):
        idx = np.flatnonzero(polygon == p)
        x, y = window[idx, 0], window[idx, 1]
        area = 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))
        front = (area > 0) == (scene.front_face == "ccw")
        faces[idx] = "front" if front else "back"
        unsure[idx] = abs(area) <= FACING_EPSILON
    return faces, unsure


def judge_vertices(scene: Scene, result: Any, shading: Shading | None = None,
                   primitive: str | None = None) -> Judgement:
    """Judge a feedback or point-probe result (see conformance.backends.base.ProbeResult). ``primitive``: what
    GL drew, where it is not the scene's (a call stream's draw whose vertex count fits no primitive is a scene
    of points; GL drew its complete primitives)."""
    probe = result.probe
    if result.status != "ok":
        return Judgement(verdict_of_probe_status(result.status), probe, detail=result.detail or "")
    shading = shading or oracle_shading(scene)
    observed = np.asarray(result.colors, dtype=np.float64)
    n = len(scene.vertices)
    if probe == "point":
        index = np.arange(n)
        faces = np.full(n, "front", dtype=object)
        unsure_face = np.zeros(n, dtype=bool)
    else:
        index = np.asarray(result.vertex_index, dtype=np.int64)
        faces, unsure_face = _polygon_faces(scene, np.asarray(result.window), np.asarray(result.polygon), primitive)
    if observed.shape != (len(index), 4):
        return Judgement(Status.FAIL, probe, detail=f"expected {len(index)} colours of 4 channels, got shape "
                         f"{observed.shape}")
    with_secondary = probe == "point"
    per_face = {f: _expected(shading.face(f), with_secondary) for f in ("front", "back")}
    exp = np.empty((len(index), 4))
    bound = np.empty_like(exp)
    lo = np.empty_like(exp)
    hi = np.empty_like(exp)
    for f in ("front", "back"):
        sel = faces == f
        e, b, low, high = per_face[f]
        exp[sel], bound[sel], lo[sel], hi[sel] = e[index[sel]], b[index[sel]], low[index[sel]], high[index[sel]]
    other = np.where(faces == "front", "back", "front")
    for f in ("front", "back"):  # an edge-on polygon may take either face's colour
        sel = unsure_face & (other == f)
        _, _, low, high = per_face[f]
        lo[sel] = np.minimum(lo[sel], low[index[sel]])
        hi[sel] = np.maximum(hi[sel], high[index[sel]])
    tol = FLOOR + bound
    step = quantisation_step(result)
    if step:  # a fixed-point colour buffer clamps to [0, 1] and rounds (or truncates) to a step of 1 / (2^m - 1)
        exp, lo, hi = np.clip(exp, 0.0, 1.0), np.clip(lo, 0.0, 1.0), np.clip(hi, 0.0, 1.0)
        tol = tol + step
    with np.errstate(invalid="ignore"):
        ratio = np.abs(observed - exp) / tol
    ratio = np.where(np.isnan(ratio), np.inf, ratio)
    worst = ratio.max(axis=1) if len(ratio) else np.zeros(0)
    flagged = (shading.ambiguous | shading.undefined_any)[index] | unsure_face
    inside = np.all((observed >= lo - tol) & (observed <= hi + tol), axis=1)
    bad = worst > 1.0
    # a tolerance of 1 or more admits every clamped colour: the vertex is not judged at all (its bound says the
    # spec's error allowance does not determine it, e.g. a half vector of length 1e-9), so it cannot pass
    unjudged = ~bad & np.any(tol >= 1.0, axis=1)
    ambiguous = (bad & flagged & inside) | unjudged
    failed = bad & ~ambiguous
    reasons = _reasons(shading, index, unsure_face)
    mismatches = [
        Mismatch(int(index[m]), str(faces[m]), exp[m].tolist(), observed[m].tolist(), tol[m].tolist(),
                 lo[m].tolist(), hi[m].tolist(), float(worst[m]),
                 "" if failed[m] else UNJUDGED_REASON if unjudged[m] else reasons[m],
                 term_breakdown(shading, str(faces[m]), int(index[m])))
        for m in np.flatnonzero(bad | unjudged)[:MAX_MISMATCHES_KEPT]
    ]
    status = Status.FAIL if failed.any() else Status.AMBIGUOUS if ambiguous.any() else Status.PASS
    judged = worst[~ambiguous]
    return Judgement(status, probe, vertices=len(index), failed=int(failed.sum()), ambiguous=int(ambiguous.sum()),
                     worst_ratio=float(judged.max()) if len(judged) else 0.0, mismatches=mismatches)


def quantisation_step(result: Any) -> float:
    """One step of the colour buffer a vertex probe read, where it was fixed point (``state["color_bits"]``,
    e.g. 8 for an OpenGL ES 1.1 point probe into GL_RGBA8_OES): 1 / (2^m - 1), the spec's conversion of a
    colour to m-bit fixed point rounding to either neighbour; 0 for a float buffer."""
    bits = (getattr(result, "state", None) or {}).get("color_bits")
    return 1.0 / (2 ** int(bits) - 1) if bits else 0.0


UNJUDGED_REASON = "ill-conditioned: the error bound spans the whole colour range (tolerance >= 1)"


def term_breakdown(shading: Shading, face: str, vertex: int) -> dict[str, Any]:
    """The unclamped pieces of one vertex's colour, so a reader sees which term is off."""
    t = shading.face(face).terms
    lights = []
    for k, index in enumerate(shading.light_indices):
        entry: dict[str, Any] = {"light": index}
        for name in ("ambient", "diffuse", "specular"):
            entry[name] = getattr(t, name)[k, vertex].tolist()
        for name in ("attenuation", "spot", "n_dot_vp", "n_dot_h"):
            entry[name] = float(getattr(t, name)[k, vertex])
        lights.append(entry)
    return {"emission": t.emission[vertex].tolist(), "scene_ambient": t.scene_ambient[vertex].tolist(),
            "lights": lights}


def _reasons(shading: Shading, index: np.ndarray, unsure_face: np.ndarray) -> list[str]:
    names = [(k, v[index]) for k, v in {**shading.flags, **shading.undefined}.items()]
    out = []
    for m in range(len(index)):
        why = [k.replace("_", " ") for k, mask in names if mask[m]]
        if unsure_face[m]:
            why.append("polygon nearly edge-on (front or back colour)")
        out.append(", ".join(why))
    return out


PIXEL_RULE = (
    "interior pixels only (centre >= 1 pixel inside every edge of exactly one triangle); per pixel and channel "
    "L = 1/255 (one step of an 8-bit channel, rounding or truncation) + T (the largest vertex tolerance of the "
    "triangle) + |grad c| * 1/8 pixel (vertex snapping); limit 1: no pixel beyond 2 L; limit 2: at most "
    "0.5% of judged pixels (and at least 1) beyond L"
)
SNAP_PIXELS = 0.125


@dataclass
class PixelJudgement(Judgement):
    expected_image: np.ndarray | None = None
    tolerance_image: np.ndarray | None = None
    judged_mask: np.ndarray | None = None
    worst_pixel: tuple[int, int] | None = None

    def as_dict(self) -> dict[str, Any]:
        out = super().as_dict()
        for key in ("expected_image", "tolerance_image", "judged_mask"):
            out.pop(key, None)
        return out


def expected_image(scene: Scene, width: int, height: int, shading: Shading | None = None, cull: str | None = None):
    """(expected (H, W, 4), per-pixel limit L (H, W, 4), judged mask (H, W)) for an 8-bit framebuffer.

    ``cull``: the face GL_CULL_FACE discards, if it is on (culled triangles own no pixel)."""
    from oracle.raster import predict_pixels

    return expected_pixels(scene, predict_pixels(scene, width, height, cull=cull), width, height, shading)


def expected_pixels(scene: Scene, pred: Any, width: int, height: int, shading: Shading | None = None):
    """``expected_image`` on the pixels of a given prediction (``oracle.raster.PixelPrediction`` of ``scene``'s
    triangles): the expected colour and limit L of each, and the judged mask less the flagged triangles'."""
    from oracle.raster import provoking_vertex, screen_gradient, triangles

    shading = shading or oracle_shading(scene)
    tris = triangles(scene.primitive, len(scene.vertices))
    two_side = scene.light_model.two_side
    # primary and secondary are clamped per vertex (2.14.8), interpolated each on its own, and summed and
    # clamped per fragment (3.9): interpolating the clamped sums would be too dark where a sum exceeds 1
    primaries, secondaries, tols = {}, {}, {}
    for f in ("front", "back"):
        face = shading.face(f)
        primaries[f] = face.primary
        secondaries[f] = np.concatenate([face.secondary[:, :3], np.zeros((len(face.secondary), 1))], axis=1)
        tols[f] = FLOOR + _expected(face, with_secondary=True)[1]
    exp = np.zeros((height, width, 4))
    lim = np.zeros((height, width, 4))
    flagged = shading.ambiguous | shading.undefined_any
    mask = pred.mask.copy()
    for t, tri in enumerate(tris):
        sel = pred.triangle == t
        if not sel.any():
            continue
        face = "back" if (two_side and pred.back_facing[t]) else "front"
        idx = np.array(tri)
        if flagged[idx].any():  # an ambiguous vertex colours the whole triangle: not judged here
            mask[pred.y[sel], pred.x[sel]] = False
            continue
        vp, vs, vt = primaries[face][idx], secondaries[face][idx], tols[face][idx]
        if scene.shade_model == "flat":
            pv = provoking_vertex(scene.primitive, t, tri)
            value = np.broadcast_to(primaries[face][pv] + secondaries[face][pv], (sel.sum(), 4))
            grad = np.zeros(4)
        else:
            value = pred.weights[sel] @ vp + pred.weights[sel] @ vs
            grad = screen_gradient(pred.window[idx], vp) + screen_gradient(pred.window[idx], vs)
        exp[pred.y[sel], pred.x[sel]] = np.clip(value, 0.0, 1.0)
        lim[pred.y[sel], pred.x[sel]] = 1.0 / 255.0 + vt.max(axis=0) + grad * SNAP_PIXELS
    return exp, lim, mask


def judge_image(scene: Scene, result: Any, shading: Shading | None = None) -> PixelJudgement:
    """Judge an 8-bit image probe against the interpolated oracle colours with the two limits of PIXEL_RULE."""
    if result.status != "ok":
        return PixelJudgement(verdict_of_probe_status(result.status), "image", rule=PIXEL_RULE,
                              detail=result.detail or "")
    observed = np.asarray(result.image, dtype=np.float64)
    height, width = observed.shape[:2]
    return judge_pixels(observed, *expected_image(scene, width, height, shading))


def pixel_ratio(observed: np.ndarray, exp: np.ndarray, lim: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """(H, W): the largest |observed - expected| / L over the channels on judged pixels, 0 elsewhere."""
    diff = np.abs(np.asarray(observed) - exp)
    return np.where(mask[..., None], diff / np.where(lim > 0, lim, 1.0), 0.0).max(axis=-1)


def judge_pixels(observed: np.ndarray, exp: np.ndarray, lim: np.ndarray, mask: np.ndarray) -> PixelJudgement:
    """PIXEL_RULE's two limits on the judged pixels (``mask``) of an image, given its expected colour and L."""
    judged = int(mask.sum())
    if judged == 0:
        return PixelJudgement(Status.UNSUPPORTED, "image", rule=PIXEL_RULE,
                              detail="no interior pixel to judge: every triangle too small, overlapping or flagged",
                              judged_mask=mask)
    ratio = pixel_ratio(observed, exp, lim, mask)
    over_hard = int((ratio > 2.0).sum())
    over_soft = int((ratio > 1.0).sum())
    allowed_soft = max(1, int(PIXEL_COUNT_FRACTION * judged))
    failed = over_hard > 0 or over_soft > allowed_soft
    wy, wx = np.unravel_index(int(np.argmax(ratio)), ratio.shape)
    detail = (f"{judged} pixels judged; {over_soft} beyond L (allowed {allowed_soft}), {over_hard} beyond 2 L; "
              f"worst at x={wx}, y={wy}: expected {_rgba(exp[wy, wx])}, observed {_rgba(observed[wy, wx])}")
    return PixelJudgement(Status.FAIL if failed else Status.PASS, "image", vertices=judged, failed=over_soft,
                          worst_ratio=float(ratio.max()), rule=PIXEL_RULE, detail=detail, expected_image=exp,
                          tolerance_image=lim, judged_mask=mask, worst_pixel=(int(wx), int(wy)))


def _rgba(v: np.ndarray) -> str:
    return "(" + ", ".join(f"{x:.4f}" for x in v) + ")"
