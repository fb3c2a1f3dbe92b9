"""The small rasterisation model the pixel judge needs: which vertices make which triangle, the provoking
vertex, which pixels are safely inside a triangle, and the colour GL interpolates there (GL 2.1 3.5.1).

It does not guess edge coverage: only pixels whose centre lies at least ``margin`` pixels inside every edge
of exactly one triangle are predicted (``predict_pixels``), or, over a frame of draws under the depth test, of
the one triangle that surely wins the test there (``predict_frame``). Colours are interpolated
perspective-correctly (with 1/w_clip); with an orthographic projection that is plain barycentric
interpolation. Window z is interpolated linearly in window coordinates (3.5.1).
"""

from __future__ import annotations

from collections.abc import Sequence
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
                   cull: str | None = None, depth: str | None = None) -> PixelPrediction:
    """``cull``: the face GL_CULL_FACE discards ("front", "back", "front_and_back"), or None: culled triangles
    neither own nor touch a pixel (GL 2.1 3.5.1). ``depth``: None, the depth test off: a pixel is judged where
    exactly one triangle may touch it; "less" or "lequal": the scene drawn alone under the depth test into a
    cleared depth buffer, its triangles meeting in the test as ``predict_frame`` says."""
    if depth is not None:
        if depth not in ("less", "lequal"):
            raise ValueError(f"depth {depth!r}: litmus predicts 'less' and 'lequal' only")
        return predict_frame([FrameDraw(scene, cull, depth)], width, height, margin).of_draw(0)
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


# ----------------------------------------------------------------------------------------------------------
# a frame: every draw's triangles, in draw order, under the depth test or without it

GL_OP_ERROR = 1e-5
"""GL 2.1 2.1.1: positions are transformed with about 1 part in 10^5 per operation."""
SUBPIXEL = 2.0 ** -5
"""Half a step of the coarsest subpixel grid GL allows (GL_SUBPIXEL_BITS >= 4, table 6.38): how far an
implementation may move a window position before it rasterises."""
TOUCH_SLACK = 0.25
"""Pixels (plus each vertex's position error bound): a triangle makes a fragment only where the pixel centre is
inside it as the implementation placed it (3.5.1, point sampling); one whose edges pass within this distance of a
pixel centre may touch that pixel."""
DEPTH_MARGIN = 2.0 / (2 ** 24 - 1)
"""The z gap beyond both triangles' error bounds that a depth test must see to be decided.

A 24-bit depth buffer stores window z as k / (2^24 - 1) (2.11.1, 4.1.6): the incoming and the stored value are
each within half a step (a step, if the implementation truncates) of the true ones, so two values further apart
than two steps keep their order. The rest of the difference two triangles' z may make at a pixel is bounded per
triangle (``_depth_errors``): the vertex's window z, transformed with GL_OP_ERROR per operation through the
modelview, the projection and the division by w; the plane through the three vertices evaluated at the pixel
centre (3.5.1: window z is interpolated linearly in window coordinates, z = a za + b zb + c zc, not with the
perspective-correct weights of the colours), with GL_OP_ERROR per operation on terms as large as the plane's
gradient times the framebuffer's size; and the vertices' window positions moved by up to SUBPIXEL before the
plane is set up, which changes the barycentric weights at a pixel by at most 2 SUBPIXEL times the perimeter
over the area. A pixel's depth winner is judged only if its z is below every other touching triangle's by
DEPTH_MARGIN plus both bounds (and inside [0, 1] by its bound: 2.11 clips at the near and far planes)."""


@dataclass(frozen=True)
class FrameDraw:
    """One draw of a frame as the pixel prediction needs it.

    ``primitive``: the draw's own (a scene of an incomplete primitive is "points"; None: the scene's);
    ``depth``: None with the depth test off, else "less" or "lequal"; ``judged``: whether its pixels' colours
    may be predicted (if not, every pixel it may touch is left unjudged); the epochs as ``oracle.glstate.Draw``
    counts them. Points and lines are taken at GL's default size and width, 1 pixel, and never judged."""

    scene: Scene
    cull: str | None = None
    depth: str | None = None
    judged: bool = True
    depth_epoch: int = 0
    color_epoch: int = 0
    primitive: str | None = None


@dataclass
class FramePrediction:
    """Per pixel of a frame: whether it is judged, and by which draw's triangle with which weights."""

    mask: np.ndarray  # (H, W) bool
    draw: np.ndarray  # (H, W) int: index into the frame's draws, -1 where not judged
    triangle: np.ndarray  # (H, W) int: index into that draw's triangles(...)
    weights: np.ndarray  # (H, W, 3) perspective-correct weights of the triangle's vertices (for colours)
    z: np.ndarray  # (H, W) the judged triangle's window z at the pixel centre (NaN elsewhere)
    touched: np.ndarray  # (H, W) int: how many drawn triangles may touch each pixel (points, lines: 1 each)
    back_facing: list[np.ndarray]  # per draw, (T,) bool per triangle
    window: list[np.ndarray]  # per draw, (N, 2) window x, y of each vertex at the frame's size

    def of_draw(self, k: int) -> PixelPrediction:
        """Draw k's judged pixels as a PixelPrediction of its own scene."""
        mask = self.mask & (self.draw == k)
        ys, xs = np.nonzero(mask)
        return PixelPrediction(xs, ys, self.triangle[ys, xs], self.weights[ys, xs], mask, self.back_facing[k],
                               self.window[k], self.touched)


@dataclass
class _Window:
    """A draw's vertices in window coordinates at the frame's size, with error bounds."""

    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    w: np.ndarray  # clip w
    err_xy: np.ndarray  # bound on the position error, pixels
    err_z: np.ndarray  # bound on the window z error


def _window(scene: Scene, width: int, height: int) -> _Window:
    u = GL_OP_ERROR
    p, m = matrix(scene.projection), matrix(scene.modelview)
    v = scene.vertices.position
    clip = v @ (p @ m).T
    size = np.abs(v) @ (np.abs(p) @ np.abs(m)).T  # magnitude of the terms each clip coordinate sums
    err = 10.0 * u * size  # two 4-term dot products and the matrices' own rounding
    w = clip[:, 3]
    safe = np.where(w != 0.0, w, 1.0)
    ndc = clip[:, :3] / safe[:, None]
    err_ndc = (err[:, :3] + np.abs(ndc) * err[:, 3:4]) / np.abs(safe)[:, None] + u * np.abs(ndc)
    x0, y0, vw, vh = scene.viewport
    sx, sy = width / vw, height / vh
    wx = ((ndc[:, 0] + 1.0) * vw / 2.0) * sx + x0 * sx
    wy = ((ndc[:, 1] + 1.0) * vh / 2.0) * sy + y0 * sy
    err_xy = np.maximum(err_ndc[:, 0] * vw * sx, err_ndc[:, 1] * vh * sy) / 2.0 + u * (np.abs(wx) + np.abs(wy)) \
        + SUBPIXEL
    return _Window(wx, wy, (ndc[:, 2] + 1.0) / 2.0, w, err_xy, err_ndc[:, 2] / 2.0 + u)


@dataclass
class _Pairs:
    """(pixel, triangle) pairs of one draw whose triangle may touch the pixel."""

    pixel: np.ndarray  # flat pixel index y * W + x
    tri: np.ndarray
    inside: np.ndarray  # the centre at least ``margin`` inside every edge
    z: np.ndarray
    err: np.ndarray  # the triangle's z error bound
    weights: np.ndarray  # (P, 3) perspective-correct


_CHUNK = 1 << 21  # pairs per batch


def _pairs(win: _Window, tris: np.ndarray, width: int, height: int, margin: float, total_size: int) -> _Pairs:
    a, b, c = tris[:, 0], tris[:, 1], tris[:, 2]
    xs, ys, zs = (np.stack([q[a], q[b], q[c]], axis=1) for q in (win.x, win.y, win.z))
    area2 = (xs[:, 1] - xs[:, 0]) * (ys[:, 2] - ys[:, 0]) - (xs[:, 2] - xs[:, 0]) * (ys[:, 1] - ys[:, 0])
    exy = win.err_xy[tris].max(axis=1)
    slack = TOUCH_SLACK + exy
    # the depth error bound of each triangle (DEPTH_MARGIN's docstring)
    edges = np.hypot(xs - np.roll(xs, -1, axis=1), ys - np.roll(ys, -1, axis=1))  # |ab|, |bc|, |ca|
    z_range = zs.max(axis=1) - zs.min(axis=1)
    grad = z_range * edges.max(axis=1) / np.maximum(np.abs(area2) / 2.0, 1e-300)  # >= |grad z| (per pixel)
    err_z = (win.err_z[tris].max(axis=1) + 4.0 * GL_OP_ERROR * (1.0 + grad * total_size)
             + 2.0 * exy * edges.sum(axis=1) * z_range / np.maximum(np.abs(area2) / 2.0, 1e-300))
    ix0 = np.clip(np.ceil(xs.min(axis=1) - slack - 0.5), 0, width).astype(np.int64)
    ix1 = np.clip(np.floor(xs.max(axis=1) + slack - 0.5), -1, width - 1).astype(np.int64)
    iy0 = np.clip(np.ceil(ys.min(axis=1) - slack - 0.5), 0, height).astype(np.int64)
    iy1 = np.clip(np.floor(ys.max(axis=1) + slack - 0.5), -1, height - 1).astype(np.int64)
    nx, ny = np.maximum(ix1 - ix0 + 1, 0), np.maximum(iy1 - iy0 + 1, 0)
    counts = nx * ny
    inv_w = 1.0 / win.w[tris]
    out: list[tuple[np.ndarray, ...]] = []
    start = 0
    while start < len(tris):
        stop = start + 1
        budget = counts[start]
        while stop < len(tris) and budget + counts[stop] <= _CHUNK:
            budget += counts[stop]
            stop += 1
        t = np.repeat(np.arange(start, stop), counts[start:stop])
        first = np.cumsum(counts[start:stop]) - counts[start:stop]
        off = np.arange(len(t)) - np.repeat(first, counts[start:stop])
        px = ix0[t] + off % np.maximum(nx[t], 1)
        py = iy0[t] + off // np.maximum(nx[t], 1)
        cx, cy = px + 0.5, py + 0.5
        lam = []
        dist = []
        for p, q in ((1, 2), (2, 0), (0, 1)):  # the edges facing vertices a, b, c
            ex = xs[t, q] - xs[t, p]
            ey = ys[t, q] - ys[t, p]
            e = ex * (cy - ys[t, p]) - ey * (cx - xs[t, p])  # positive toward vertex r for area2 > 0
            lam.append(e / area2[t])
            dist.append(e * np.sign(area2[t]) / np.hypot(ex, ey))
        lam_a = np.stack(lam, axis=-1)
        nearest = np.min(np.stack(dist, axis=-1), axis=-1)
        touch = nearest >= -slack[t]
        t, px, py, lam_a, nearest = t[touch], px[touch], py[touch], lam_a[touch], nearest[touch]
        persp = lam_a * inv_w[t]
        persp /= persp.sum(axis=-1, keepdims=True)
        z = (lam_a * zs[t]).sum(axis=-1)
        out.append((py * width + px, t, nearest >= margin + exy[t], z, err_z[t], persp))
        start = stop
    cat = [np.concatenate(parts) for parts in zip(*out, strict=True)] if out else \
        [np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0, bool), np.zeros(0), np.zeros(0), np.zeros((0, 3))]
    return _Pairs(*cat)


def polygons_of(primitive: str, n: int) -> list[tuple[int, ...]]:
    """The quads and polygons a draw assembles, as vertex indices in order (GL 2.1 2.6.1)."""
    if primitive == "quads":
        return [(i, i + 1, i + 2, i + 3) for i in range(0, n - 3, 4)]
    if primitive == "quad_strip":
        return [(i, i + 1, i + 3, i + 2) for i in range(0, n - 3, 2)]
    if primitive == "polygon" and n >= 4:
        return [tuple(range(n))]
    return []


def nonconvex_footprint(win: _Window, primitive: str, n: int, width: int, height: int) -> np.ndarray:
    """(H, W) bool: the bounding boxes, one pixel wider, of the draw's quads and polygons that are not convex in
    window coordinates. GL leaves how those are split into triangles to the implementation (2.6.1: only
    convex polygons are guaranteed to be drawn correctly), so what they cover is not predicted."""
    out = np.zeros((height, width), dtype=bool)
    for poly in polygons_of(primitive, n):
        x, y = win.x[list(poly)], win.y[list(poly)]
        cross = (np.roll(x, -1) - x) * (np.roll(y, -2) - np.roll(y, -1)) - \
            (np.roll(y, -1) - y) * (np.roll(x, -2) - np.roll(x, -1))
        if np.all(cross > 0) or np.all(cross < 0):
            continue
        x0, x1 = int(max(0, np.floor(x.min()) - 1)), int(min(width, np.ceil(x.max()) + 1))
        y0, y1 = int(max(0, np.floor(y.min()) - 1)), int(min(height, np.ceil(y.max()) + 1))
        out[y0:y1, x0:x1] = True
    return out


def _footprint(win: _Window, primitive: str, n: int, width: int, height: int) -> np.ndarray | None:
    """The pixels a points or lines draw of size 1 may touch (H, W), or None if it may touch any (a line
    through w = 0, which GL clips into pieces litmus does not follow)."""
    cx, cy = np.meshgrid(np.arange(width) + 0.5, np.arange(height) + 0.5)
    out = np.zeros((height, width), dtype=bool)
    reach = 0.5 + TOUCH_SLACK
    if primitive == "points":
        for i in np.flatnonzero(win.w[:n] > 0):  # a point behind the eye is clipped away (2.12)
            r = reach + win.err_xy[i]
            out |= (np.abs(cx - win.x[i]) <= r) & (np.abs(cy - win.y[i]) <= r)
        return out
    if primitive == "lines":
        segments = [(i, i + 1) for i in range(0, n - 1, 2)]
    else:
        segments = [(i, i + 1) for i in range(n - 1)] + ([(n - 1, 0)] if primitive == "line_loop" and n > 2 else [])
    for i, j in segments:
        if win.w[i] <= 0 and win.w[j] <= 0:
            continue
        if win.w[i] <= 0 or win.w[j] <= 0:
            return None
        dx, dy = win.x[j] - win.x[i], win.y[j] - win.y[i]
        length2 = dx * dx + dy * dy
        s = np.clip(((cx - win.x[i]) * dx + (cy - win.y[i]) * dy) / length2, 0.0, 1.0) if length2 > 0 else 0.0
        r = np.sqrt(0.5) + TOUCH_SLACK + max(win.err_xy[i], win.err_xy[j])
        out |= np.hypot(cx - win.x[i] - s * dx, cy - win.y[i] - s * dy) <= r
    return out


def predict_frame(draws: Sequence[FrameDraw], width: int, height: int, margin: float = 1.0) -> FramePrediction:
    """Which pixels of a frame of ``draws`` (in draw order) litmus can predict, and from which triangle.

    A pixel is judged where one triangle surely makes its final colour. Every triangle that may touch the pixel
    (TOUCH_SLACK) takes part, of every draw; culled triangles (GL_CULL_FACE, 3.5.1) and those behind the eye
    (all w <= 0) do not. With the depth test on, the triangles of one depth epoch that touch the pixel meet in
    the test: the winner is the one with the smallest window z at the pixel centre, judged if its centre is
    ``margin`` inside all its edges and its z below every other's by DEPTH_MARGIN and both error bounds (then
    both GL_LESS and GL_LEQUAL keep it); a later depth epoch starts again from the cleared buffer, and a
    depth-test-off triangle touching the pixel after the winner could overwrite it, so then the pixel is not
    judged. Where only depth-test-off triangles touch, later overwrite earlier: the pixel is judged only if one
    triangle alone touches it, margin inside. A draw that is not ``judged``, points and lines, and the draws of
    an older colour epoch than the last (a glClear of the colour buffer or a frame boundary came after them)
    judge no pixel, and leave unjudged every pixel they may touch (older colour epochs: their own only).
    """
    shape = (height, width)
    size = height * width
    touched = np.zeros(size, dtype=np.int64)
    blocked = np.zeros(size, dtype=bool)
    # depth-test-off: the one triangle inside each pixel, and the last such draw to touch it
    off_draw, off_tri = np.full(size, -1), np.full(size, -1)
    off_z, off_err = np.full(size, np.nan), np.zeros(size)
    off_w = np.zeros((size, 3))
    last_off = np.full(size, -1)
    # depth-test-on: the current epoch at each pixel and its best triangle so far
    epoch = np.full(size, -1)
    best_z, best_err = np.full(size, np.inf), np.zeros(size)
    best_draw, best_tri, best_inside = np.full(size, -1), np.full(size, -1), np.zeros(size, dtype=bool)
    best_w = np.zeros((size, 3))
    lowest_other = np.full(size, np.inf)  # min over the epoch's other triangles of (z - error bound)
    backs: list[np.ndarray] = []
    windows: list[np.ndarray] = []
    last_color = max((d.color_epoch for d in draws), default=0)
    for k, d in enumerate(draws):
        scene = d.scene
        primitive = d.primitive or scene.primitive
        n = len(scene.vertices)
        win = _window(scene, width, height) if n else None
        tris = np.asarray(triangles(primitive, n), dtype=np.int64).reshape(-1, 3)
        back = np.zeros(len(tris), dtype=bool)
        windows.append(np.stack([win.x, win.y], axis=1) if win is not None else np.zeros((0, 2)))
        backs.append(back)
        if win is None:
            continue
        if not len(tris):
            fp = _footprint(win, primitive, n, width, height)
            if fp is None:
                blocked[:] = True
            else:
                touched += fp.reshape(-1)
                blocked |= fp.reshape(-1)
            continue
        xa, ya = win.x[tris], win.y[tris]
        area2 = (xa[:, 1] - xa[:, 0]) * (ya[:, 2] - ya[:, 0]) - (xa[:, 2] - xa[:, 0]) * (ya[:, 1] - ya[:, 0])
        back[:] = (area2 > 0) != (scene.front_face == "ccw")
        culled = np.zeros(len(tris), dtype=bool) if d.cull is None else \
            np.ones(len(tris), dtype=bool) if d.cull == "front_and_back" else back == (d.cull == "back")
        ahead = win.w[tris] > 0
        if np.any(~culled & ahead.any(axis=1) & ~ahead.all(axis=1)):
            blocked[:] = True  # through w = 0: GL clips it into pieces litmus does not follow
            continue
        keep = np.flatnonzero(~culled & ahead.all(axis=1) & (np.abs(area2) >= 1e-9))
        odd = nonconvex_footprint(win, primitive, n, width, height).reshape(-1)
        touched += odd
        blocked |= odd
        pairs = _pairs(win, tris[keep], width, height, margin, width + height)
        pairs.tri = keep[pairs.tri]
        touched += np.bincount(pairs.pixel, minlength=size)
        own = d.judged and d.color_epoch == last_color  # whether it may make a judged pixel
        if not d.judged:
            blocked[pairs.pixel] = True
        if d.depth is None:
            last_off[pairs.pixel] = k
            if own:
                inside = pairs.inside
                pix = pairs.pixel[inside]
                off_draw[pix], off_tri[pix] = k, pairs.tri[inside]
                off_z[pix], off_err[pix], off_w[pix] = pairs.z[inside], pairs.err[inside], pairs.weights[inside]
            continue
        # the depth test: a new epoch at these pixels starts from the cleared buffer
        pix_all = np.unique(pairs.pixel)
        fresh = pix_all[epoch[pix_all] < d.depth_epoch]
        epoch[fresh] = d.depth_epoch
        best_z[fresh], lowest_other[fresh], best_draw[fresh] = np.inf, np.inf, -1
        order = np.lexsort((pairs.z, pairs.pixel))
        pix = pairs.pixel[order]
        first = np.ones(len(pix), dtype=bool)
        first[1:] = pix[1:] != pix[:-1]
        rest = order[~first]
        np.minimum.at(lowest_other, pairs.pixel[rest], pairs.z[rest] - pairs.err[rest])
        top = order[first]
        p = pairs.pixel[top]
        z, err = pairs.z[top], pairs.err[top]
        new = z < best_z[p]
        old = p[new]
        lowest_other[old] = np.minimum(lowest_other[old], best_z[old] - best_err[old])
        stay = p[~new]
        lowest_other[stay] = np.minimum(lowest_other[stay], z[~new] - err[~new])
        won, t = p[new], top[new]
        best_z[won], best_err[won], best_tri[won] = pairs.z[t], pairs.err[t], pairs.tri[t]
        best_draw[won] = k if own else -1
        best_inside[won], best_w[won] = pairs.inside[t] & own, pairs.weights[t]
    on = epoch >= 0
    with np.errstate(invalid="ignore"):  # inf - inf where no triangle of the test touches
        decided = (lowest_other - best_z >= DEPTH_MARGIN + best_err) & (best_z >= DEPTH_MARGIN + best_err) & \
            (best_z <= 1.0 - DEPTH_MARGIN - best_err)
    judged_on = on & best_inside & (best_draw >= 0) & decided & (last_off < best_draw)
    judged_off = ~on & (touched == 1) & (off_draw >= 0) & (off_z >= off_err) & (off_z <= 1.0 - off_err)
    mask = (judged_on | judged_off) & ~blocked
    draw = np.where(judged_on, best_draw, np.where(judged_off, off_draw, -1))
    draw = np.where(mask, draw, -1)
    tri = np.where(judged_on, best_tri, off_tri)
    weights = np.where(judged_on[:, None], best_w, off_w)
    z_at = np.where(mask, np.where(judged_on, best_z, off_z), np.nan)
    return FramePrediction(mask.reshape(shape), draw.reshape(shape), np.where(mask, tri, -1).reshape(shape),
                           weights.reshape(*shape, 3), z_at.reshape(shape), touched.reshape(shape).astype(np.int32),
                           backs, windows)
