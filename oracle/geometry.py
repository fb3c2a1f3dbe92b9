"""Eye-space geometry for lighting (GL 2.1 sections 2.11.3 and 2.14.1) and window coordinates.

Vectors are kept as tuples of three component arrays (structure of arrays): dot products then need no
reduction over a short axis, and every component can be a ``Tracked`` value (see tracked.py).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from oracle import tracked as t
from oracle.matrices import matrix
from oracle.scene import Light, Scene

Vec = tuple[t.Value, t.Value, t.Value]


def transform4(m: np.ndarray, p: Sequence[t.Value], model: t.ErrorModel | None, dtype: type) -> list[t.Value]:
    """m @ p for a 4-vector p given as components."""
    mt = [[t.track(dtype(m[r, c]), model) for c in range(4)] for r in range(4)]
    return [mt[r][0] * p[0] + mt[r][1] * p[1] + mt[r][2] * p[2] + mt[r][3] * p[3] for r in range(4)]


def cofactors3(m: np.ndarray) -> np.ndarray:
    """Cofactor matrix of the upper-left 3x3: the inverse transpose times the determinant.

    The inverse transpose is what transforms normals (2.11.3). Using cofactors instead of a general inverse
    keeps each entry a single rounding away from exact (the float32 products are exact in float64), and
    lets GL_NORMALIZE and GL_RESCALE_NORMAL cancel the determinant instead of dividing by it.
    """
    a = m[:3, :3]
    c = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            r = [k for k in range(3) if k != i]
            s = [k for k in range(3) if k != j]
            c[i, j] = (-1) ** (i + j) * (a[r[0], s[0]] * a[r[1], s[1]] - a[r[0], s[1]] * a[r[1], s[0]])
    return c


def norm(v: Vec) -> t.Value:
    return t.sqrt(t.dot3(v, v))


def unit(v: Vec) -> tuple[Vec, np.ndarray]:
    """v / |v| and a mask of where |v| is zero (direction undefined; the result is 0 there)."""
    length = norm(v)
    zero = t.value(length) == 0.0
    safe = t.where(zero, 1.0, length)
    return (t.where(zero, 0.0, v[0] / safe), t.where(zero, 0.0, v[1] / safe), t.where(zero, 0.0, v[2] / safe)), zero


@dataclass
class EyeGeometry:
    """Per-vertex eye-space quantities shared by every light and both faces."""

    vertex: Vec  # V, divided by its eye-space w (or with w dropped: eye_geometry(divide_w=False))
    normal: Vec  # n after the inverse-transpose, GL_RESCALE_NORMAL, GL_NORMALIZE (not otherwise unit)
    normal_length: t.Value
    normal_unit: Vec  # n / |n| (0 where n is 0): used for the numerically stable n.h
    undefined: dict[str, np.ndarray]  # per-vertex masks where the spec's result is undefined


def eye_geometry(scene: Scene, model: t.ErrorModel | None, dtype: type = np.float64, *,
                 divide_w: bool = True) -> EyeGeometry:
    """The per-vertex eye-space quantities. ``divide_w=False``: V is (M v).xyz, its w dropped instead of divided
    out (``ShadingVariant.divide_w``, oracle.shading_variant); a w of 0 is then no undefined result."""
    v = scene.vertices
    n_vertices = len(v)
    pos = [t.track(v.position[:, k].astype(dtype), model) for k in range(4)]
    mv = matrix(scene.modelview)
    eye = transform4(mv, pos, model, dtype)
    if divide_w:
        w_zero = t.value(eye[3]) == 0.0
        w = t.where(w_zero, 1.0, eye[3])
        vertex: Vec = (eye[0] / w, eye[1] / w, eye[2] / w)
    else:
        w_zero = np.zeros(n_vertices, dtype=bool)
        vertex = (eye[0], eye[1], eye[2])

    c = cofactors3(mv)
    det = float(mv[0, :3] @ c[0, :])  # only its sign and whether it is zero are used untracked
    nobj = [t.track(v.normal[:, k].astype(dtype), model) for k in range(3)]
    ct = [[t.rounded(dtype(c[r, k]), model) for k in range(3)] for r in range(3)]
    cn = tuple(ct[r][0] * nobj[0] + ct[r][1] * nobj[1] + ct[r][2] * nobj[2] for r in range(3))
    if model is not None and det != 0.0:
        cn = _inversion_allowance(cn, mv, model)
    singular = np.full(n_vertices, det == 0.0)
    if det == 0.0:
        normal: Vec = (cn[0] * 0.0, cn[1] * 0.0, cn[2] * 0.0)
    elif scene.normalize:
        normal, _ = unit(cn if det > 0 else (-cn[0], -cn[1], -cn[2]))
    elif scene.rescale_normal:
        col = float(np.sign(det)) / norm((ct[0][2], ct[1][2], ct[2][2]))
        normal = (cn[0] * col, cn[1] * col, cn[2] * col)
    else:
        a = [t.track(dtype(mv[0, k]), model) for k in range(3)]
        inv_det = 1.0 / (a[0] * ct[0][0] + a[1] * ct[0][1] + a[2] * ct[0][2])
        normal = (cn[0] * inv_det, cn[1] * inv_det, cn[2] * inv_det)
    normal_unit, zero_normal = unit(normal)
    undefined = {"vertex_eye_w_zero": w_zero, "singular_modelview": singular}
    if scene.normalize:
        undefined["zero_normal"] = zero_normal & ~singular  # 0/0 under GL_NORMALIZE
        # |n|^2 outside GL's guaranteed floating-point range (2.1.1: magnitudes up to 2^32)
        squared = t.value(t.dot3(cn, cn))
        undefined["beyond_float_range"] = ~zero_normal & ((squared < 2.0**-64) | (squared > 2.0**64))
    if scene.normalize:
        # |n| is 1 by definition under GL_NORMALIZE: use it exactly, not as the rounded length of the rounded
        # unit vector (1 - 2^-53 raised to shininess 128 would be 128 ulp off at the highlight's peak)
        length: t.Value = np.where(zero_normal, 0.0, 1.0).astype(dtype)
    else:
        length = norm(normal)
    return EyeGeometry(vertex, normal, length, normal_unit, undefined)


def _inversion_allowance(cn: Vec, mv: np.ndarray, model: t.ErrorModel) -> Vec:
    """Widen the transformed normal's bound by what any inversion of the modelview may cost.

    The spec says normals go through the inverse transpose, not how to invert: an inverse accurate to u per
    operation is the exact inverse of M + dM with |dM| <= 3u |M|, and d(M^-T n) = -M^-T dM^T M^-T n, so the
    result may be off by kappa(M) 3u |M^-T n| (first order; kappa the 2-norm condition number). This also
    covers the cancellation in the oracle's own cofactors. A modelview with kappa near 1/u (1e5 for GL's
    allowance) leaves the normal's direction undetermined.
    """
    kappa = float(np.linalg.cond(mv[:3, :3]))
    allowance = 3.0 * model.u * kappa * t.value(norm(cn))
    return tuple(t.Tracked(t.value(x), t.error(x) + allowance, model) for x in cn)


@dataclass
class EyeLight:
    """A light's position and spot direction in eye coordinates (transformed at glLight time)."""

    position: list[t.Value]  # eye-space homogeneous position, 4 components
    spot_direction: list[t.Value]  # the upper 3x3 of the light's modelview applied, 3 components

    @property
    def directional(self) -> bool:
        return bool(t.value(self.position[3]) == 0.0)


def eye_light(light: Light, model: t.ErrorModel | None = None, dtype: type = np.float64) -> EyeLight:
    """What glLightfv(GL_POSITION / GL_SPOT_DIRECTION) store, and glGetLightfv returns."""
    m = matrix(light.modelview)
    p = transform4(m, [t.track(dtype(x), model) for x in light.position], model, dtype)
    d = transform4(m, [*(t.track(dtype(x), model) for x in light.spot_direction), 0.0], model, dtype)[:3]
    return EyeLight(p, d)


def window_coordinates(scene: Scene) -> np.ndarray:
    """(N, 3) window x, y, z of every vertex: modelview, projection, perspective divide, viewport (2.11)."""
    p = scene.vertices.position
    clip = p @ (matrix(scene.projection) @ matrix(scene.modelview)).T
    ndc = clip[:, :3] / clip[:, 3:4]
    x0, y0, width, height = scene.viewport
    return np.stack(
        [x0 + (ndc[:, 0] + 1.0) * width / 2.0, y0 + (ndc[:, 1] + 1.0) * height / 2.0, (ndc[:, 2] + 1.0) / 2.0],
        axis=1,
    )
