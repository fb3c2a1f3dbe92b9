"""The small rasterisation model the pixel judge needs: which vertices make which triangle, the provoking
vertex, which pixels are safely inside a triangle, and the colour GL interpolates there (GL 2.1 3.5.1).

It does not guess edge coverage: only pixels whose centre lies at least ``margin`` pixels inside every edge
of exactly one triangle are predicted. Colours are interpolated perspective-correctly (with 1/w_clip);
with an orthographic projection that is plain barycentric interpolation.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from oracle.matrices import matrix
from oracle.scene import Scene


def triangles(primitive: str, n: int) -> list[tuple[int, int, int]]:
    """Vertex index triples of the triangles a primitive makes (quads split as GL's polygons would be)."""
    if primitive == "triangles":
        return [(i, i + 1, i + 2) for i in range(0, n - 2, 3)]
    if primitive == "triangle_strip":  # odd triangles keep the winding of the first
        return [(i, i + 1, i + 2) if i % 2 == 0 else (i + 1, i, i + 2) for i in range(n - 2)]
    if primitive in ("triangle_fan", "polygon"):
        return [(0, i, i + 1) for i in range(1, n - 1)]
    if primitive == "quads":
        return [t for i in range(0, n - 3, 4) for t in ((i, i + 1, i + 2), (i, i + 2, i + 3))]
    if primitive == "quad_strip":
        return [t for i in range(0, n - 3, 2) for t in ((i, i + 1, i + 3), (i, i + 3, i + 2))]
    return []


def provoking_vertex(primitive: str, tri_index: int, tri: tuple[int, int, int]) -> int:
    """The vertex whose colour a flat-shaded triangle takes (GL 2.1 table 2.12)."""
    if primitive == "polygon":
        return 0
    if primitive == "quads":
        return 4 * (tri_index // 2) + 3
    if primitive == "quad_strip":
        return 2 * (tri_index // 2) + 3
    return max(tri) if primitive != "triangle_strip" else tri_index + 2


@dataclass
class PixelPrediction:
    """Judged pixels: where, from which triangle, with which barycentric weights (perspective-correct)."""

    x: np.ndarray  # (P,) pixel column
    y: np.ndarray  # (P,) pixel row (window y)
    triangle: np.ndarray  # (P,) index into triangles(...)
    weights: np.ndarray  # (P, 3) weights of the triangle's three vertices
    mask: np.ndarray  # (H, W) bool: the judged pixels
    back_facing: np.ndarray  # (T,) bool per triangle
    window: np.ndarray  # (N, 2) window x, y of every vertex at the probed size
    touched: np.ndarray | None = None  # (H, W) int: how many drawn triangles may touch each pixel


def clip_coordinates(scene: Scene) -> np.ndarray:
    return scene.vertices.position @ (matrix(scene.projection) @ matrix(scene.modelview)).T


def predict_pixels(scene: Scene, width: int, height: int, margin: float = 1.0,
                   cull: str | None = None) -> PixelPrediction:
    """``cull``: the face GL_CULL_FACE discards ("front", "back", "front_and_back"), or None: culled triangles
    neither own nor touch a pixel (GL 2.1 3.5.1)."""
    clip = clip_coordinates(scene)
    x0, y0, vw, vh = scene.viewport
    sx, sy = width / vw, height / vh  # the probe may render at another size than the viewport
    wx = ((clip[:, 0] / clip[:, 3] + 1.0) * vw / 2.0) * sx + x0 * sx
    wy = ((clip[:, 1] / clip[:, 3] + 1.0) * vh / 2.0) * sy + y0 * sy
    tris = triangles(scene.primitive, len(clip))
    cx, cy = np.meshgrid(np.arange(width) + 0.5, np.arange(height) + 0.5)
    coverage = np.zeros((height, width), dtype=np.int32)
    owner = np.full((height, width), -1)
    weights = np.zeros((height, width, 3))
    back = np.zeros(len(tris), dtype=bool)
    for t, (a, b, c) in enumerate(tris):
        pa, pb, pc = (np.array([wx[i], wy[i]]) for i in (a, b, c))
        area2 = (pb[0] - pa[0]) * (pc[1] - pa[1]) - (pc[0] - pa[0]) * (pb[1] - pa[1])
        front = (area2 > 0) == (scene.front_face == "ccw")
        back[t] = not front
        if cull == "front_and_back" or cull == ("back" if back[t] else "front"):
            continue
        if abs(area2) < 1e-9 or not np.all(clip[[a, b, c], 3] > 0):
            continue
        lam = []
        inside = np.ones_like(cx, dtype=bool)
        for p, q, r in ((pb, pc, pa), (pc, pa, pb), (pa, pb, pc)):
            # signed distance of each pixel centre from edge p-q, positive toward r
            e = (q[0] - p[0]) * (cy - p[1]) - (q[1] - p[1]) * (cx - p[0])
            er = (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])
            length = np.hypot(q[0] - p[0], q[1] - p[1])
            inside &= (e * np.sign(er)) / length >= margin
            lam.append(e / er)  # barycentric weight of vertex r
        touched = (np.stack(lam, axis=-1) >= -margin / 4).all(axis=-1) | inside
        coverage += touched
        owner[inside] = t
        w = np.stack([lam[0], lam[1], lam[2]], axis=-1)  # weights of a, b, c
        inv_w = 1.0 / clip[[a, b, c], 3]
        persp = w * inv_w
        persp /= persp.sum(axis=-1, keepdims=True)
        weights[inside] = persp[inside]
    mask = (owner >= 0) & (coverage == 1)
    ys, xs = np.nonzero(mask)
    return PixelPrediction(xs, ys, owner[ys, xs], weights[ys, xs], mask, back, np.stack([wx, wy], axis=1),
                           coverage)


def screen_gradient(window: np.ndarray, colors: np.ndarray) -> np.ndarray:
    """|d c / dx| + |d c / dy| per channel of the plane through three (window xy, colour) points."""
    edges = window[1:] - window[0]
    if abs(np.linalg.det(edges)) < 1e-12:
        return np.zeros(colors.shape[1])
    grad = np.linalg.solve(edges, colors[1:] - colors[0])  # (2, channels)
    return np.abs(grad).sum(axis=0)
