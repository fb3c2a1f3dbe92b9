"""How each probe turns a scene into GL calls, and how its output maps back to the scene's vertices.

Pure functions (no OpenGL): the GL backends execute what these return, the oracle backend and the tests
use the same mappings, so a probe's own geometry is testable without GL.

Lighting happens in eye space and never reads the projection or the viewport, so a probe may change those
two freely, with one exception: which face of a polygon is lit (two-sided lighting) follows the sign of its
window-space area. The feedback probe therefore keeps the scene's projection when it already keeps every
vertex inside the clip volume, and otherwise composes it with a positive scale-and-shift in normalized
device coordinates (x' = s*x + t with s > 0 on each axis), which moves every vertex inside and leaves the
sign of every window-space area unchanged. Only when the scene's projection puts some vertices behind the
eye (clip w <= 0, where GL's own result depends on clipping) does it fall back to an orthographic view of
eye space, and it says so in the plan's ``note``.

The point probe draws vertex i alone as a one-pixel point with its own projection ``P_i``, whose only
non-zero column is the last: P_i e = e_w (x_i, y_i, 0, 1), which sends any eye-space point e to the centre of
pixel i whatever its x, y, z. Points always take the front colour, so the point probe reads the front face.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from conformance.glcalls import (
    ArrayRef,
    GLCall,
    GLenum,
    OutBuffer,
    PointLoop,
    array_setup_calls,
    draw_calls,
    primitive_enum,
    state_calls,
)
from oracle.matrices import column_major, matrix
from oracle.scene import IDENTITY, Scene

FEEDBACK_VERTEX_FLOATS = 12  # GL_4D_COLOR_TEXTURE: x y z w, r g b a, s t r q
INSIDE = 0.999  # |ndc| below this counts as safely inside the clip volume
POLYGON_PRIMITIVES = ("triangles", "triangle_strip", "triangle_fan", "quads", "quad_strip", "polygon")
LINE_PRIMITIVES = ("lines", "line_strip", "line_loop")


def _e(name: str) -> GLenum:
    return GLenum.named(name)


# ----------------------------------------------------------------------------------------------------------
# Primitive structure (GL 2.1 section 2.6.1), shared by the oracle backend and the judges


def primitives(primitive: str, n: int) -> list[tuple[int, ...]]:
    """Each primitive GL assembles from n vertices, as vertex indices in the order that decides facing.

    Odd triangles of a strip are listed as (i+1, i, i+2), which is how GL orients them; quads and polygons
    are kept whole (an implementation may split them into triangles in feedback; facing is the same).
    """
    if primitive == "points":
        return [(i,) for i in range(n)]
    if primitive == "lines":
        return [(i, i + 1) for i in range(0, n - 1, 2)]
    if primitive == "line_strip":
        return [(i, i + 1) for i in range(n - 1)]
    if primitive == "line_loop":
        return [(i, i + 1) for i in range(n - 1)] + ([(n - 1, 0)] if n > 1 else [])
    if primitive == "triangles":
        return [(i, i + 1, i + 2) for i in range(0, n - 2, 3)]
    if primitive == "triangle_strip":
        return [(i, i + 1, i + 2) if i % 2 == 0 else (i + 1, i, i + 2) for i in range(n - 2)]
    if primitive == "triangle_fan":
        return [(0, i + 1, i + 2) for i in range(n - 2)]
    if primitive == "quads":
        return [(i, i + 1, i + 2, i + 3) for i in range(0, n - 3, 4)]
    if primitive == "quad_strip":
        return [(i, i + 1, i + 3, i + 2) for i in range(0, n - 3, 2)]
    if primitive == "polygon":
        return [tuple(range(n))] if n >= 3 else []
    raise ValueError(f"unknown primitive {primitive!r}")


def provoking_vertex(primitive: str, prim: tuple[int, ...]) -> int:
    """The vertex whose colour a flat-shaded primitive takes (GL 2.1 table 2.12)."""
    if primitive == "polygon":
        return prim[0]
    if primitive == "quad_strip":
        return max(prim)
    return prim[-1]  # strips list odd triangles as (i+1, i, i+2): the provoking i+2 stays last


def signed_area(window_xy: np.ndarray) -> float:
    """Twice the signed window-space area of a polygon (GL 2.1 eq. 2.6, times 2): positive is CCW."""
    x, y = window_xy[:, 0], window_xy[:, 1]
    return float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def front_facing(scene: Scene, window_xy: np.ndarray) -> bool:
    a = signed_area(window_xy)
    return a > 0 if scene.front_face == "ccw" else a < 0


# ----------------------------------------------------------------------------------------------------------
# Feedback


@dataclass(frozen=True)
class FeedbackPlan:
    projection: tuple[float, ...]  # the projection the probe loads (the scene's when ``kept``)
    kept: bool  # the scene's own projection already keeps every vertex inside
    note: str  # how facing relates to the scene's projection
    supported: bool = True


def _fit(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """A scale-and-shift per axis (positive scales) taking [lo, hi] into [-0.5, 0.5]."""
    span = hi - lo
    # a span that is only rounding noise (1e-76 beside 2.2) would give a scale that destroys the shift
    wide = span > 1e-6 * np.maximum(1.0, np.maximum(np.abs(lo), np.abs(hi)))
    scale = np.where(wide, 1.0 / np.where(wide, span, 1.0), 1.0)
    s = np.eye(4)
    for k in range(3):
        s[k, k] = scale[k]
        s[k, 3] = -scale[k] * (lo[k] + hi[k]) / 2.0
    return s


def feedback_plan(scene: Scene) -> FeedbackPlan:
    """Choose the feedback projection: every vertex inside the clip volume, every polygon's facing kept."""
    p = scene.vertices.position
    if len(p) == 0:
        return FeedbackPlan(tuple(scene.projection), True, "no vertices")
    proj = matrix(scene.projection)
    clip = p @ (proj @ matrix(scene.modelview)).T
    w = clip[:, 3]
    scale = np.max(np.abs(clip), axis=1)
    if np.all(w > 1e-6 * scale) or np.all(w < -1e-6 * scale):
        ndc = clip[:, :3] / w[:, None]
        if np.all(w > 0) and np.all(np.abs(ndc) < INSIDE):
            return FeedbackPlan(tuple(scene.projection), True, "the scene's own projection")
        sign = 1.0 if np.all(w > 0) else -1.0
        m = sign * (_fit(ndc.min(axis=0), ndc.max(axis=0)) @ proj)
        return FeedbackPlan(column_major(m), False,
                            "the scene's projection followed by a positive scale and shift in NDC "
                            "(same window-space orientation of every polygon)")
    eye = p @ matrix(scene.modelview).T
    ew = eye[:, 3]
    if not (np.all(ew > 0) or np.all(ew < 0)):
        return FeedbackPlan(tuple(scene.projection), True,
                            "vertices with eye w of both signs or 0: no projection keeps them all", False)
    v = eye[:, :3] / ew[:, None]
    m = np.sign(ew[0]) * _fit(v.min(axis=0), v.max(axis=0))
    return FeedbackPlan(column_major(m), False,
                        "the scene's projection puts vertices behind the eye: an orthographic view of eye space "
                        "is used instead, so facing follows that view, not the scene's projection")


def feedback_buffer_size(scene: Scene) -> int:
    """Floats enough for every primitive split into triangles, with its token and count."""
    n = len(scene.vertices)
    if scene.primitive == "points":
        return 2 * (n * (FEEDBACK_VERTEX_FLOATS + 1)) + 16
    if scene.primitive in LINE_PRIMITIVES:
        return 2 * (n + 1) * (2 * FEEDBACK_VERTEX_FLOATS + 1) + 16
    return 2 * (3 * max(n, 1)) * (3 * FEEDBACK_VERTEX_FLOATS + 2) + 16


def feedback_calls(scene: Scene) -> tuple[list[GLCall], FeedbackPlan]:
    """The feedback probe: the scene's state under the plan's projection, each vertex tagged with its index
    as texture coordinate (s = i), drawn in GL_FEEDBACK mode with GL_4D_COLOR_TEXTURE."""
    plan = feedback_plan(scene)
    n = len(scene.vertices)
    index = np.zeros((n, 4), dtype=np.float32)
    index[:, 0] = np.arange(n)
    index[:, 3] = 1.0
    size = feedback_buffer_size(scene)
    calls = [
        GLCall("glFeedbackBuffer", (size, _e("GL_4D_COLOR_TEXTURE"), OutBuffer("feedback", size))),
        GLCall("glRenderMode", (_e("GL_FEEDBACK"),)),
        *state_calls(scene, projection=plan.projection),
        *array_setup_calls(scene, {"texcoords": index}),
        GLCall("glDrawArrays", (primitive_enum(scene.primitive), 0, n)),
        GLCall("glRenderMode", (_e("GL_RENDER"),)),
    ]
    return calls, plan


TOKENS = {0x0700: "pass_through", 0x0701: "point", 0x0702: "line", 0x0703: "polygon", 0x0704: "bitmap",
          0x0705: "draw_pixel", 0x0706: "copy_pixel", 0x0707: "line_reset"}


@dataclass
class ParsedFeedback:
    window: np.ndarray  # (M, 3)
    colors: np.ndarray  # (M, 4)
    vertex_index: np.ndarray  # (M,) from the texture coordinate s
    polygon: np.ndarray  # (M,)
    tokens: list[str]  # one per emitted primitive
    problems: list[str]


@dataclass
class FeedbackWalk:
    """A GL_4D_COLOR_TEXTURE feedback buffer token by token: every emitted vertex, in order."""

    data: np.ndarray  # (M, FEEDBACK_VERTEX_FLOATS) float64: x y z w, r g b a, s t r q
    polygon: np.ndarray  # (M,) the emitted primitive each belongs to (index into tokens)
    markers_before: np.ndarray  # (M,) how many pass-through tokens came before it
    tokens: list[str]  # one per emitted primitive
    markers: list[float]  # the value of each pass-through token, in order
    problems: list[str]  # an unknown token, a buffer ending inside a token


def walk_feedback(buf: np.ndarray) -> FeedbackWalk:
    """Read a GL_4D_COLOR_TEXTURE feedback buffer up to its end or the first thing that makes no sense."""
    rows: list[np.ndarray] = []
    prim: list[int] = []
    before: list[int] = []
    tokens: list[str] = []
    markers: list[float] = []
    problems: list[str] = []
    i, size = 0, len(buf)
    while i < size:
        token = TOKENS.get(int(buf[i]))
        i += 1
        if token is None:
            problems.append(f"unknown feedback token {float(buf[i - 1])!r} at float {i - 1}")
            break
        if token == "pass_through":
            if i >= size:
                problems.append("feedback buffer ends inside a pass-through token")
                break
            markers.append(float(buf[i]))
            i += 1
            continue
        if token == "polygon":
            count = int(buf[i]) if i < size else 0
            i += 1
        else:
            count = 2 if token in ("line", "line_reset") else 1
        end = i + count * FEEDBACK_VERTEX_FLOATS
        if end > size:
            problems.append(f"feedback buffer ends inside a {token} token")
            break
        rows.append(buf[i:end].reshape(count, FEEDBACK_VERTEX_FLOATS))
        prim += [len(tokens)] * count
        before += [len(markers)] * count
        tokens.append(token)
        i = end
    data = np.concatenate(rows).astype(np.float64) if rows else np.zeros((0, FEEDBACK_VERTEX_FLOATS))
    return FeedbackWalk(data, np.asarray(prim, dtype=np.int64), np.asarray(before, dtype=np.int64), tokens,
                        markers, problems)


def parse_feedback(buf: np.ndarray, n_vertices: int) -> ParsedFeedback:
    """Read a GL_4D_COLOR_TEXTURE feedback buffer; ``problems`` lists whatever does not make sense."""
    walk = walk_feedback(buf)
    data, prim, tokens, problems = walk.data, walk.polygon, walk.tokens, walk.problems
    s = data[:, 8]
    index = np.rint(s).astype(np.int64)
    if np.any(index != s) or np.any((index < 0) | (index >= n_vertices)):
        problems.append("a feedback vertex carries a texture coordinate that is not a vertex index "
                        "(a clipped or invented vertex)")
    elif n_vertices and len(np.unique(index)) != n_vertices:
        missing = sorted(set(range(n_vertices)) - set(index.tolist()))
        problems.append(f"vertices missing from feedback: {missing[:10]}")
    return ParsedFeedback(data[:, :3].copy(), data[:, 4:8].copy(), index, prim, tokens, problems)


# ----------------------------------------------------------------------------------------------------------
# Point probe


POINT_PROBE_WIDTH = 1024
UNDRAWN = -1.0  # the float framebuffer is cleared to this; a lit colour is never negative


def point_layout(n: int) -> tuple[int, int]:
    """(width, height) of the float framebuffer: vertex i at pixel (i % width, i // width)."""
    width = max(1, min(n, POINT_PROBE_WIDTH))
    return width, max(1, -(-n // width))


def point_matrices(scene: Scene) -> np.ndarray:
    """(N, 16) column-major projections, the i-th sending vertex i's eye position to the centre of pixel i.

    P_i's last column is s (x_i, y_i, 0, 1) and the rest zero: clip = s e_w (x_i, y_i, 0, 1), so the NDC is
    (x_i, y_i, 0) for any eye position; s = sign(e_w) keeps clip w positive.
    """
    n = len(scene.vertices)
    width, height = point_layout(n)
    i = np.arange(n)
    ew = scene.vertices.position @ matrix(scene.modelview)[3]
    sign = np.where(ew < 0, -1.0, 1.0)
    m = np.zeros((n, 16))
    m[:, 12] = sign * ((2.0 * (i % width) + 1.0) / width - 1.0)
    m[:, 13] = sign * ((2.0 * (i // width) + 1.0) / height - 1.0)
    m[:, 15] = sign
    return m.astype(np.float32)


def point_calls(scene: Scene) -> list[GLCall]:
    """The point probe: the scene's state (projection left identity), then one point per vertex."""
    width, height = point_layout(len(scene.vertices))
    point_scene = replace(scene, primitive="points", projection=IDENTITY)
    return [
        GLCall("glClearColor", (UNDRAWN, UNDRAWN, UNDRAWN, UNDRAWN)),
        GLCall("glClear", (_e("GL_COLOR_BUFFER_BIT"),)),
        *state_calls(point_scene, viewport=(0, 0, width, height)),
        *array_setup_calls(point_scene),
        GLCall("glMatrixMode", (_e("GL_PROJECTION"),)),
        PointLoop(ArrayRef("probe_matrices", point_matrices(scene))),
    ]


# ----------------------------------------------------------------------------------------------------------
# Image


def image_size(scene: Scene, size: tuple[int, int] | None) -> tuple[int, int]:
    """(width, height): the given size, or the scene's viewport's."""
    if size is not None:
        return int(size[0]), int(size[1])
    return max(1, int(scene.viewport[2])), max(1, int(scene.viewport[3]))


def image_calls(scene: Scene, size: tuple[int, int] | None = None, style: str = "arrays") -> list[GLCall]:
    """The image probe: clear to transparent black, the scene with its viewport at (0, 0, width, height)."""
    width, height = image_size(scene, size)
    return [
        GLCall("glClearColor", (0.0, 0.0, 0.0, 0.0)),
        GLCall("glClear", (_e("GL_COLOR_BUFFER_BIT"),)),
        *state_calls(scene, viewport=(0, 0, width, height)),
        *draw_calls(scene, style),
    ]
