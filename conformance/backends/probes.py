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

from oracle.calls import Call, CallStream, call
from oracle.matrices import column_major, matrix
from oracle.scene import IDENTITY, Scene
from oracle.scene_calls import array_calls, draw_calls, state_calls

FEEDBACK_VERTEX_FLOATS = 12  # GL_4D_COLOR_TEXTURE: x y z w, r g b a, s t r q
INSIDE = 0.999  # |ndc| below this counts as safely inside the clip volume
POLYGON_PRIMITIVES = ("triangles", "triangle_strip", "triangle_fan", "quads", "quad_strip", "polygon")
LINE_PRIMITIVES = ("lines", "line_strip", "line_loop")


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


def point_draw_calls(scene: Scene) -> list[Call]:
    """Vertex i alone as a GL_POINT under projection ``point_matrices(scene)[i]``: glLoadMatrixf and
    glDrawArrays(GL_POINTS, i, 1) per vertex (the projection matrix mode current)."""
    out = [call("glMatrixMode", "GL_PROJECTION")]
    for i, m in enumerate(point_matrices(scene).tolist()):
        out += [Call("glLoadMatrixf", (tuple(m),)), Call("glDrawArrays", ("GL_POINTS", i, 1))]
    return out



# ----------------------------------------------------------------------------------------------------------
# Image


def image_size(scene: Scene, size: tuple[int, int] | None) -> tuple[int, int]:
    """(width, height): the given size, or the scene's viewport's."""
    if size is not None:
        return int(size[0]), int(size[1])
    return max(1, int(scene.viewport[2])), max(1, int(scene.viewport[3]))



# ----------------------------------------------------------------------------------------------------------
# Each probe's stream and what the worker reads back


@dataclass(frozen=True)
class ProbeStream:
    """One probe's work for one scene: the call stream to execute from GL's initial state, and what to read.

    ``read``: "feedback" (the stream in GL_FEEDBACK mode, GL_4D_COLOR_TEXTURE, into ``feedback_floats``
    floats, each vertex tagged with its index), "float_pixels" (the point probe: a GL_RGBA32F framebuffer of
    ``size``, cleared to ``clear``, read back after the stream) or "pixels" (the image probe: a GL_RGBA8
    framebuffer, then a GL_RGBA32F one, cleared to ``clear``). ``query_at``: the scene's state is read back by
    glGet just before that call (after the state calls, before the arrays), for ``lights``.
    """

    probe: str
    stream: CallStream
    read: str
    vertices: int
    query_at: int
    lights: tuple[int, ...]
    size: tuple[int, int] = (0, 0)
    clear: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)
    feedback_floats: int = 0
    note: str = ""
    supported: bool = True


def probe_stream(probe: str, scene: Scene, *, size: tuple[int, int] | None = None,
                 style: str = "arrays") -> ProbeStream:
    """The stream the ``probe`` ("feedback", "point" or "image") sends for ``scene``, and what it reads back.

    feedback: the scene's state under ``feedback_plan``'s projection, drawn with client arrays.
    point: the scene's state with the projection left identity and the viewport the float framebuffer's, then
    ``point_draw_calls``. image: the scene's state with its viewport at (0, 0, width, height) (``size`` or
    the scene's viewport's), drawn as ``style`` says ("arrays" or "immediate").
    """
    lights = tuple(int(light.index) for light in scene.lights)
    n = len(scene.vertices)
    if probe == "feedback":
        plan = feedback_plan(scene)
        state = state_calls(scene, projection=plan.projection)
        stream = CallStream((*state, *draw_calls(scene)), name="feedback probe")
        return ProbeStream("feedback", stream, "feedback", n, len(state), lights,
                           feedback_floats=feedback_buffer_size(scene) + 2, note=plan.note,
                           supported=plan.supported)
    if probe == "point":
        width, height = point_layout(n)
        point_scene = replace(scene, primitive="points", projection=IDENTITY)
        state = state_calls(point_scene, viewport=(0, 0, width, height))
        stream = CallStream((*state, *array_calls(point_scene), *point_draw_calls(scene)), name="point probe")
        return ProbeStream("point", stream, "float_pixels", n, len(state), lights, size=(width, height),
                           clear=(UNDRAWN,) * 4)
    if probe == "image":
        width, height = image_size(scene, size)
        state = state_calls(scene, viewport=(0, 0, width, height))
        stream = CallStream((*state, *draw_calls(scene, style)), name="image probe")
        return ProbeStream("image", stream, "pixels", n, len(state), lights, size=(width, height))
    raise ValueError(f"probe = {probe!r}: must be feedback, point or image")


def read_back_text(ps: ProbeStream) -> str:
    """One line for a C replay's comment: what the probe does around its stream and reads back."""
    if ps.read == "feedback":
        return (f"run in GL_FEEDBACK mode (glFeedbackBuffer({ps.feedback_floats}, GL_4D_COLOR_TEXTURE, buf), "
                "each vertex tagged with its index as texture coordinate s); then glRenderMode(GL_RENDER) and "
                "read the buffer")
    width, height = ps.size
    what = "a GL_RGBA32F" if ps.read == "float_pixels" else "a GL_RGBA8 (and a GL_RGBA32F)"
    return (f"into {what} framebuffer of {width}x{height} cleared by glClearColor({', '.join(map(str, ps.clear))}) "
            "and glClear(GL_COLOR_BUFFER_BIT); then glReadPixels")
