"""The pixel side: the lecture's lit sphere at several tessellation levels, Gouraud-shaded, against a
per-pixel reference and against render time.

Per-pixel reference: each pixel centre's ray is intersected with the exact unit sphere, and the lighting
equation is evaluated there (the oracle, at the exact surface point with the exact sphere normal). The
Gouraud images are llvmpipe's (the image probe, 8-bit) and the oracle's (its vertex colours interpolated
perspective-correctly, as the pixel judge's ``expected_image`` does, but on every pixel whose centre is
inside exactly one triangle by 1/20 pixel instead of the judge's whole pixel: the finest spheres have
triangles only a few pixels wide). Litmus scenes have no culling or depth test, so the sphere's back-facing
triangles are dropped (they would overdraw the front half); pixels compared are those that the exact sphere
also covers.
"""

from __future__ import annotations

import statistics
import time
from dataclasses import replace
from typing import Any

import numpy as np

from conformance.measure.methods import GLMethod
from oracle.examples import lecture_scenes
from oracle.lighting import shade
from oracle.matrices import matrix
from oracle.raster import predict_pixels, triangles
from oracle.scene import Scene, Vertices

__all__ = ["LEVELS", "QUICK_LEVELS", "front_half", "per_pixel_reference", "tessellation_rows"]

LEVELS = ((4, 2), (6, 3), (8, 4), (12, 6), (16, 8), (24, 12), (32, 16), (48, 24))
QUICK_LEVELS = ((4, 2), (8, 4), (16, 8))
SPHERES = ("lit_sphere", "shiny_sphere")
INSIDE_MARGIN = 0.05  # pixels


def front_half(scene: Scene, size: int) -> Scene:
    """The scene at viewport size x size with only its front-facing triangles."""
    scene = replace(scene, viewport=(0, 0, size, size))
    pred = predict_pixels(scene, size, size)
    keep = [i for t, tri in enumerate(triangles(scene.primitive, len(scene.vertices))) if not pred.back_facing[t]
            for i in tri]
    v = scene.vertices
    color = None if v.color is None else v.color[keep]
    return replace(scene, vertices=Vertices(v.position[keep], v.normal[keep], color))


def per_pixel_reference(scene: Scene, size: int, radius: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """(image (H, W, 4) of the lighting at each pixel's exact sphere point, hit mask (H, W))."""
    inv = np.linalg.inv(matrix(scene.projection) @ matrix(scene.modelview))
    cx, cy = np.meshgrid((np.arange(size) + 0.5) / size * 2.0 - 1.0, (np.arange(size) + 0.5) / size * 2.0 - 1.0)
    ones = np.ones_like(cx)

    def unproject(z: float) -> np.ndarray:
        p = np.stack([cx, cy, z * ones, ones], axis=-1) @ inv.T
        return p[..., :3] / p[..., 3:4]

    near, far = unproject(-1.0), unproject(1.0)
    d = far - near
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    b = np.sum(near * d, axis=-1)
    disc = b**2 - (np.sum(near * near, axis=-1) - radius**2)
    hit = disc > 0
    t = -b - np.sqrt(np.where(hit, disc, 0.0))
    points = (near + t[..., None] * d)[hit]
    image = np.zeros((size, size, 4))
    if len(points):
        normals = points / np.linalg.norm(points, axis=1, keepdims=True)
        s = shade(replace(scene, primitive="points",
                          vertices=Vertices(np.c_[points, np.ones(len(points))], normals)))
        colour = s.front.primary.copy()
        colour[:, :3] += s.front.secondary[:, :3]
        image[hit] = np.clip(colour, 0.0, 1.0)
    return image, hit


def gouraud_image(scene: Scene, size: int) -> tuple[np.ndarray, np.ndarray]:
    """(image (H, W, 4) of the oracle's vertex colours interpolated, mask (H, W) of the pixels predicted)."""
    pred = predict_pixels(scene, size, size, margin=INSIDE_MARGIN)
    s = shade(scene)
    colour = s.front.primary.copy()
    colour[:, :3] += s.front.secondary[:, :3]
    colour = np.clip(colour, 0.0, 1.0)
    tris = np.array(triangles(scene.primitive, len(scene.vertices)))
    image = np.zeros((size, size, 4))
    if len(pred.x):
        image[pred.y, pred.x] = np.einsum("pk,pkc->pc", pred.weights, colour[tris[pred.triangle]])
    return image, pred.mask


def _err(a: np.ndarray, b: np.ndarray, mask: np.ndarray) -> dict[str, float | None]:
    if not mask.any():
        return {"max": None, "mean": None}
    e = np.abs(a[mask][:, :3] - b[mask][:, :3])
    return {"max": float(e.max()), "mean": float(e.mean())}


def tessellation_rows(levels: tuple[tuple[int, int], ...], size: int, repeat: int,
                      gl: GLMethod | None) -> list[dict[str, Any]]:
    """One row per sphere and level: triangles, pixels compared, errors of each Gouraud image against the
    per-pixel reference (max and mean over RGB), render times (median of ``repeat``)."""
    rows = []
    for slices, stacks in levels:
        spheres = lecture_scenes(slices, stacks)
        for name in SPHERES:
            scene = front_half(spheres[name], size)
            reference, hit = per_pixel_reference(scene, size)
            times = []
            for _ in range(repeat):
                start = time.perf_counter()
                gouraud, judged = gouraud_image(scene, size)
                times.append(time.perf_counter() - start)
            mask = judged & hit
            row: dict[str, Any] = {
                "sphere": name, "slices": slices, "stacks": stacks, "triangles": len(scene.vertices) // 3,
                "pixels": int(mask.sum()), "oracle_gouraud": _err(gouraud, reference, mask),
                "oracle_gouraud_s": statistics.median(times),
            }
            if gl is not None and not gl.unavailable:
                results = [gl.results([scene])[0] for _ in range(repeat)]
                if all(r.ok for r in results):
                    image = np.asarray(results[0].image, dtype=np.float64)
                    row["gl"] = gl.name
                    row["gl_gouraud"] = _err(image, reference, mask)
                    row["gl_vs_oracle_gouraud"] = _err(image, gouraud, mask)
                    row["gl_render_s"] = statistics.median(r.elapsed_s for r in results)
                else:
                    row["gl_unavailable"] = "; ".join(sorted({r.status for r in results if not r.ok}))
            rows.append(row)
    return rows
