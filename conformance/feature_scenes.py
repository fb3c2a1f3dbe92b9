"""hypothesis strategies that build one scene per lighting feature, isolating that feature.

Each strategy sets only the state its feature needs and draws the rest from GL's defaults, and every
drawn value is ``one_of(just(default), ...)`` where a default exists, so hypothesis shrinks a failure to
the few lines of state that cause it. All numbers are float32-representable. Vertices are few (1 to 16
by default) because a failure is easier to read that way; ``many_vertices`` builds thousands.

The hard-region strategies (``conformance.strategies.REGIONS``: ``grazing_scenes``, ``spot_edge_scenes``...) aim
at the regions where methods fail.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

import numpy as np
from hypothesis import strategies as st

from conformance.strategies import f32
from oracle.examples import translation
from oracle.matrices import column_major, rotation
from oracle.scene import (
    BLACK,
    ColorMaterial,
    Light,
    LightModel,
    Material,
    Materials,
    Scene,
    Vertices,
)

VIEW = translation(0.0, 0.0, -5.0)  # the scene sits in front of the eye, as in the lecture


def color(lo: float = 0.0, hi: float = 1.0, alpha: bool = False) -> st.SearchStrategy[tuple[float, ...]]:
    c = f32(lo, hi)
    return st.tuples(c, c, c, f32(lo, hi) if alpha else st.just(1.0))


def unit_vector(z_min: float = -1.0) -> st.SearchStrategy[tuple[float, float, float]]:
    def build(v: tuple[float, float, float]) -> tuple[float, float, float]:
        a = np.asarray(v, dtype=np.float64)
        n = np.linalg.norm(a)
        a = np.array([0.0, 0.0, 1.0]) if n < 1e-3 else a / n
        if a[2] < z_min:  # lift toward +z: keeps the direction's azimuth, never reaches zero length
            a[2] = z_min + 1e-3
            a /= np.linalg.norm(a)
        return tuple(float(np.float32(x)) for x in a)

    return st.tuples(f32(-1, 1), f32(-1, 1), f32(-1, 1)).map(build)


def positions(n: int, spread: float = 1.0) -> st.SearchStrategy[list[tuple[float, float, float, float]]]:
    p = f32(-spread, spread)
    return st.lists(st.tuples(p, p, p, st.just(1.0)), min_size=n, max_size=n)


@st.composite
def points_scene(draw: st.DrawFn, lights: tuple[Light, ...] = (), n_max: int = 16, z_min: float = 0.0,
                 **kwargs) -> Scene:
    """A cloud of lit points in front of the eye: the vertex probes' favourite primitive."""
    n = draw(st.integers(1, n_max))
    pos = draw(positions(n))
    normals = draw(st.lists(unit_vector(z_min), min_size=n, max_size=n))
    kwargs.setdefault("modelview", VIEW)
    return Scene(lights=lights, primitive="points", vertices=Vertices(pos, normals), **kwargs)


@st.composite
def light(draw: st.DrawFn, index: int = 0, positional: bool | None = None, spot: bool = False,
          attenuation: bool = False, colors: tuple[str, ...] = ("diffuse",)) -> Light:
    kind = draw(st.booleans()) if positional is None else positional
    if kind:
        p = f32(-4, 4)
        position = (draw(p), draw(p), draw(f32(1.5, 4)), 1.0)  # in front of the points: eye z -3.5 to -1
    else:
        d = draw(unit_vector(0.1))
        position = (*d, 0.0)
    values: dict = {"index": index, "position": position, "modelview": VIEW if kind else
                    (1.0, 0, 0, 0, 0, 1.0, 0, 0, 0, 0, 1.0, 0, 0, 0, 0, 1.0)}
    for name in ("ambient", "diffuse", "specular"):
        values[name] = draw(color()) if name in colors else BLACK
    if spot:
        values["spot_direction"] = draw(unit_vector())
        # a cone (cutoff <= 90) in 3 draws of 4: cutoff 180 is no spotlight at all; 0 (the index) shrinks to 180
        values["spot_cutoff"] = 180.0 if draw(st.integers(0, 3)) == 0 else draw(f32(0, 90))
        values["spot_exponent"] = draw(st.one_of(st.just(0.0), f32(0, 128), st.sampled_from([1.0, 128.0])))
    if attenuation and kind:
        values["constant_attenuation"] = draw(st.one_of(st.just(1.0), f32(0.01, 4)))
        values["linear_attenuation"] = draw(st.one_of(st.just(0.0), f32(0, 2)))
        values["quadratic_attenuation"] = draw(st.one_of(st.just(0.0), f32(0, 1)))
    return Light(**values)


def _material(draw: st.DrawFn, props: tuple[str, ...], shininess: bool = False, lo: float = 0.0,
              hi: float = 1.0) -> Material:
    values: dict = {p: draw(color(lo, hi, alpha=p == "diffuse")) for p in props}
    if shininess:
        # 0 (where every specular form agrees: x^0 = 1) and the ends 1 and 128 in 1 draw of 6 each, a shininess
        # inside (0, 128] in the other 4, where the exponent's own defects show; the index shrinks to 0
        # (log-uniform: half of them below 8, where a highlight is broad enough for most normals to reach it)
        kind = draw(st.integers(0, 5))
        values["shininess"] = 0.0 if kind == 0 else draw(st.sampled_from([1.0, 128.0])) if kind == 1 else \
            float(np.float32(2.0 ** draw(f32(-1, 7))))
    return Material(**values)


def _both(m: Material) -> Materials:
    return Materials(m, m)


# --- one strategy per feature --------------------------------------------------------------------------


@st.composite
def emission(draw: st.DrawFn) -> Scene:
    """Emission alone, or beside an attenuated spotlight: neither attenuation nor spot may touch it."""
    mat = _material(draw, ("emission", "ambient"), lo=-0.5, hi=1.5)
    lights = draw(st.one_of(st.just(()), st.tuples(light(0, positional=True, attenuation=True, spot=True,
                                                         colors=("diffuse",)))))
    return draw(points_scene(lights, material=_both(mat), light_model=LightModel(ambient=draw(color()))))


@st.composite
def ambient_scene(draw: st.DrawFn) -> Scene:
    mat = _material(draw, ("ambient",))
    return draw(points_scene(material=_both(mat), light_model=LightModel(ambient=draw(color(-0.5, 1.5)))))


@st.composite
def ambient_light(draw: st.DrawFn) -> Scene:
    k = draw(st.integers(1, 3))
    lights = tuple(draw(light(i, colors=("ambient",))) for i in range(k))
    return draw(points_scene(lights, material=_both(_material(draw, ("ambient",)))))


@st.composite
def diffuse(draw: st.DrawFn) -> Scene:
    lights = (draw(light(0, colors=("diffuse",))),)
    return draw(points_scene(lights, z_min=-1.0, material=_both(_material(draw, ("diffuse",)))))


@st.composite
def specular_exponent(draw: st.DrawFn, local_viewer: bool = False) -> Scene:
    lights = (draw(light(0, attenuation=draw(st.booleans()), colors=("diffuse", "specular"))),)
    mat = _material(draw, ("diffuse", "specular"), shininess=True)
    scene = draw(points_scene(lights, z_min=-0.2, material=_both(mat), light_model=LightModel(
        local_viewer=local_viewer)))
    # every other normal near the highlight, the others just past the terminator (1 to 4), or on it (5): the
    # exponent, the half vector's form and the n.VP gate show there; 0 (the index) keeps the drawn normals
    aim = draw(st.integers(0, 5))
    if aim == 5:
        scene = highlight_normals(scene, every=2)
    elif aim:
        scene = near_highlight_normals(scene, draw(f32(0.05, 0.95)), draw(f32(0.1, 0.9)))
    return scene


@st.composite
def specular_exponent_zero(draw: st.DrawFn) -> Scene:
    """Shininess 0 where n.VP > 0 >= n.h at every vertex (grazing_normals), where GL's 0^0 = 1 gives the full
    specular colour; the light positional and attenuated in 3 draws of 4 (Mesa's LIT corner)."""
    lt = draw(light(0, positional=draw(st.integers(0, 3)) > 0, colors=("diffuse", "specular")))
    lt = replace(lt, specular=draw(color(0.3, 1.0)))
    if lt.position[3] != 0.0:
        lt = replace(lt, constant_attenuation=draw(f32(0.25, 2)), linear_attenuation=draw(f32(0, 1)),
                     quadratic_attenuation=draw(f32(0, 0.5)))
    mat = replace(_material(draw, ("diffuse",)), specular=draw(color(0.3, 1.0)), shininess=0.0)
    scene = draw(points_scene((lt,), material=_both(mat), light_model=LightModel(
        local_viewer=draw(st.booleans()))))
    n = len(scene.vertices)
    return grazing_normals(scene, draw(st.lists(f32(0.1, 0.9), min_size=n, max_size=n)))


def specular_local_eye_half_angle() -> st.SearchStrategy[Scene]:
    return specular_exponent(local_viewer=True)


def _eye_vectors(scene: Scene) -> tuple[np.ndarray, np.ndarray]:
    """(N, 3) unit vectors from each vertex to light 0 and to the eye, in eye coordinates."""
    from oracle.geometry import eye_light
    from oracle.matrices import matrix

    el = eye_light(scene.lights[0])
    p = np.array([float(np.asarray(c)) for c in el.position])
    eye = scene.vertices.position @ matrix(scene.modelview).T
    v = eye[:, :3] / eye[:, 3:4]
    to_light = np.broadcast_to(p[:3], v.shape) if p[3] == 0 else p[:3] / p[3] - v
    to_light = to_light / np.linalg.norm(to_light, axis=1, keepdims=True)
    to_eye = -v / np.linalg.norm(v, axis=1, keepdims=True) if scene.light_model.local_viewer else \
        np.broadcast_to(np.array([0, 0, 1.0]), v.shape)
    return to_light, to_eye


def _with_eye_normals(scene: Scene, normal_eye: np.ndarray, rows: np.ndarray | slice) -> Scene:
    """The scene with the normals of ``rows`` replaced by ``normal_eye`` (eye coordinates, a rigid view)."""
    from oracle.matrices import matrix

    normal_obj = normal_eye @ matrix(scene.modelview)[:3, :3]  # inverse transpose of a rigid view: the transpose
    normals = scene.vertices.normal.copy()
    normals[rows] = normal_obj.astype(np.float32).astype(np.float64)[rows]
    return scene.with_vertices(scene.vertices.position, normals, scene.vertices.color)


def highlight_normals(scene: Scene, every: int = 1) -> Scene:
    """Replace every ``every``-th normal (from the first) by the unit half vector of light 0 at that vertex
    (n.h = 1; there R.V = 1 too, so the others keep the draws where the specular form shows)."""
    to_light, to_eye = _eye_vectors(scene)
    h = to_light + to_eye
    return _with_eye_normals(scene, h / np.linalg.norm(h, axis=1, keepdims=True), slice(None, None, every))


def near_highlight_normals(scene: Scene, level: float, past: float) -> Scene:
    """Every other normal (from the first) tilted off light 0's half vector h toward its drawn normal until the
    specular factor (n.h)^s is ``level`` (in (0, 1); s the front shininess): near the highlight, where the
    exponent and the half vector's form show. The others just past the terminator: n.VP < 0 < n.h, turned
    from h's part across VP past it by ``past`` (in (0, 1)) of the most that keeps n.h > 0 (where a specular
    term not gated by n.VP shows)."""
    to_light, to_eye = _eye_vectors(scene)
    h = to_light + to_eye
    h = h / np.linalg.norm(h, axis=1, keepdims=True)
    shininess = scene.material.front.shininess
    tilt = np.arccos(level ** (1.0 / shininess) if shininess > 0 else level)
    w = scene.vertices.normal - np.sum(scene.vertices.normal * h, axis=1, keepdims=True) * h
    w = w / np.maximum(np.linalg.norm(w, axis=1, keepdims=True), 1e-12)
    normal = np.cos(tilt) * h + np.sin(tilt) * w
    cos_a = np.clip(np.sum(to_light * h, axis=1, keepdims=True), -1.0, 1.0)
    u = h - cos_a * to_light  # h's part across VP, length sin(alpha)
    beyond = u - past * np.sqrt(1.0 - cos_a ** 2) ** 2 / np.maximum(cos_a, 1e-6) * to_light
    beyond = beyond / np.maximum(np.linalg.norm(beyond, axis=1, keepdims=True), 1e-12)
    normal[1::2] = beyond[1::2]
    return _with_eye_normals(scene, normal, slice(None))


def grazing_normals(scene: Scene, fractions: list[float], sign: float = 1.0) -> Scene:
    """Normals (``sign`` times them: -1 for a back face, which is lit with -n) with n.VP > 0 >= n.h at each
    vertex for light 0: n turned from VP away from the half vector h, past 90 degrees from h by the share
    ``fractions[i]`` (in (0, 1)) of the angle between VP and h. There the specular factor is 0^s: 1 at shininess
    0 (GL's 0^0 = 1), the corner where implementations' pow(0, 0) and Mesa's LIT differ."""
    to_light, to_eye = _eye_vectors(scene)
    h = to_light + to_eye
    h = h / np.linalg.norm(h, axis=1, keepdims=True)
    alpha = np.arccos(np.clip(np.sum(to_light * h, axis=1), -1.0, 1.0))  # angle between VP and h
    u = h - np.sum(h * to_light, axis=1, keepdims=True) * to_light
    u = u / np.maximum(np.linalg.norm(u, axis=1, keepdims=True), 1e-12)
    theta = (np.pi / 2 - alpha * (1.0 - np.asarray(fractions)))[:, None]  # n.h = -sin(alpha * fraction)
    normal = np.cos(theta) * to_light - np.sin(theta) * u
    return _with_eye_normals(scene, sign * normal, slice(None))


@st.composite
def attenuation_position(draw: st.DrawFn) -> Scene:
    lights = (draw(light(0, positional=True, attenuation=True, colors=("ambient", "diffuse"))),)
    return draw(points_scene(lights, material=_both(_material(draw, ("ambient", "diffuse")))))


def aimed_spot_direction(lt: Light, modelview: tuple[float, ...], jitter: tuple[float, float, float],
                         spread: float) -> tuple[float, float, float]:
    """A spot direction (in the light's object coordinates) from the light toward the scene's origin, off by
    ``spread`` times the unit vector ``jitter``: most vertices then fall near or inside the cone."""
    from oracle.matrices import matrix

    m_light = matrix(lt.modelview)
    p = m_light @ np.asarray(lt.position, dtype=np.float64)
    centre = matrix(modelview) @ np.array([0.0, 0.0, 0.0, 1.0])
    toward = -p[:3] if p[3] == 0.0 else centre[:3] / centre[3] - p[:3] / p[3]
    if np.linalg.norm(toward) < 1e-3:
        return lt.spot_direction
    toward = toward / np.linalg.norm(toward) + spread * np.asarray(jitter)
    obj = np.linalg.solve(m_light[:3, :3], toward)
    return tuple(float(np.float32(x)) for x in obj / np.linalg.norm(obj))


@st.composite
def spot_exponent_direction(draw: st.DrawFn) -> Scene:
    """A spotlight, positional or directional, aimed at the points in 3 draws of 4 (a random direction leaves
    most vertices outside the cone, where exponent and direction do not show)."""
    lt = draw(light(0, spot=True, colors=("diffuse",)))
    if draw(st.integers(0, 3)):
        lt = replace(lt, spot_direction=aimed_spot_direction(lt, VIEW, draw(unit_vector()), draw(f32(0, 0.5))))
    if draw(st.integers(0, 3)):  # a cone wide enough to hold points and an exponent that shapes it, in 3 of 4
        lt = replace(lt, spot_cutoff=draw(f32(25, 90)), spot_exponent=draw(f32(0.5, 24)))
    # normals toward the viewer (and so toward the lights in front) in 3 draws of 4: an unlit point shows nothing
    z_min = -1.0 if draw(st.integers(0, 3)) == 0 else 0.2
    return draw(points_scene((lt,), z_min=z_min, material=_both(_material(draw, ("diffuse",)))))


@st.composite
def spot_cutoff(draw: st.DrawFn) -> Scene:
    """A positional spotlight aimed along -z at vertices placed at angles around its cutoff."""
    cutoff = draw(st.one_of(st.sampled_from([0.0, 1.0, 45.0, 89.0, 90.0]), f32(0, 90)))
    exponent = draw(st.one_of(st.just(0.0), f32(0, 128)))
    n = draw(st.integers(1, 12))
    offsets = draw(st.lists(f32(-3, 3), min_size=n, max_size=n))
    azimuth = draw(st.lists(f32(0, 6.283), min_size=n, max_size=n))
    source = (0.0, 0.0, 2.0, 1.0)
    pos = []
    for off, az in zip(offsets, azimuth, strict=True):
        angle = np.radians(np.clip(cutoff + off, 0.0, 89.0))
        r = 2.0 * np.tan(angle)
        pos.append((float(np.float32(r * np.cos(az))), float(np.float32(r * np.sin(az))), 0.0, 1.0))
    lt = Light(index=0, position=source, spot_direction=(0.0, 0.0, -1.0), spot_cutoff=cutoff,
               spot_exponent=exponent, modelview=VIEW)
    return Scene(lights=(lt,), primitive="points", modelview=VIEW, vertices=Vertices(pos))


@st.composite
def directional_positional(draw: st.DrawFn) -> Scene:
    lights = []
    for i in range(draw(st.integers(1, 3))):
        lt = draw(light(i, colors=("diffuse",)))
        if draw(st.booleans()):  # attenuation factors, which a directional light must ignore
            lt = replace(lt, constant_attenuation=draw(f32(0.25, 2)), linear_attenuation=draw(f32(0, 1)),
                         quadratic_attenuation=draw(f32(0, 0.5)))
        if lt.position[3] != 0.0 and draw(st.booleans()):  # same point, other w: P/w is what counts
            w = draw(st.sampled_from([0.5, 2.0, 4.0, -1.0]))
            lt = replace(lt, position=tuple(x * w for x in lt.position))
        lights.append(lt)
    return draw(points_scene(tuple(lights), z_min=-1.0))


@st.composite
def many_lights(draw: st.DrawFn) -> Scene:
    enabled = draw(st.lists(st.booleans(), min_size=8, max_size=8))
    enabled[7] = enabled[7] or draw(st.integers(0, 3)) > 0  # GL_LIGHT7 on in 7 draws of 8: the loop's end shows
    lights = []
    for i in range(8):
        lt = draw(light(i, spot=draw(st.booleans()), attenuation=True, colors=("ambient", "diffuse", "specular")))
        lights.append(replace(lt, enabled=enabled[i]))
    mat = _material(draw, ("ambient", "diffuse", "specular"), shininess=True, hi=0.3)
    return draw(points_scene(tuple(lights), material=_both(mat)))


@st.composite
def light_transform(draw: st.DrawFn) -> Scene:
    """The lecture's three cases: a light fixed in the world, moving on its own, moving with the eye."""
    view = np.asarray(VIEW).reshape(4, 4).T @ rotation(draw(unit_vector()), np.radians(draw(f32(-180, 180))))
    # moving on its own in 2 draws of 3: fixed in the world hides a light taking the draw-time modelview, moving
    # with the eye a light left untransformed; the index shrinks to fixed_in_world
    case = ["fixed_in_world", "moving_with_eye", "moving_on_its_own"][min(draw(st.integers(0, 5)), 2)]
    if case == "fixed_in_world":
        light_mv = view
    elif case == "moving_on_its_own":
        light_mv = view @ rotation(draw(unit_vector()), np.radians(draw(f32(-180, 180))))
    else:
        light_mv = np.eye(4)
    lt = draw(light(0, spot=draw(st.integers(0, 3)) > 0, colors=("diffuse",)))  # a spotlight in 3 draws of 4
    lt = replace(lt, modelview=column_major(light_mv.astype(np.float32)))
    scene_mv = column_major(view.astype(np.float32))
    if lt.is_spot and draw(st.integers(0, 3)):  # aimed at the points, a cone of 20 to 90 degrees: the
        # direction's transform then moves the cone off them
        lt = replace(lt, spot_direction=aimed_spot_direction(lt, scene_mv, draw(unit_vector()), draw(f32(0, 0.2))),
                     spot_cutoff=draw(f32(20, 90)))
    return draw(points_scene((lt,), z_min=-1.0, modelview=scene_mv))


def _facing_away(scene: Scene, first: int) -> Scene:
    """The scene with its first ``first`` triangles wound to face away (two vertices swapped where needed) and
    their normals turned so that -n faces light 0 (the back face is lit)."""
    from oracle.geometry import window_coordinates

    pos, normals = scene.vertices.position.copy(), scene.vertices.normal.copy()
    xy = window_coordinates(scene)[:, :2]
    for t in range(first):
        a, b, c = xy[3 * t:3 * t + 3]
        ccw = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]) > 0
        if ccw == (scene.front_face == "ccw"):
            pos[[3 * t + 1, 3 * t + 2]] = pos[[3 * t + 2, 3 * t + 1]]
            normals[[3 * t + 1, 3 * t + 2]] = normals[[3 * t + 2, 3 * t + 1]]
    scene = scene.with_vertices(pos, normals, scene.vertices.color)
    to_light, _ = _eye_vectors(scene)
    rows = np.arange(3 * first)
    faces_light = np.sum(scene.vertices.normal[rows] * to_light[rows], axis=1) > 0  # a translation view
    normals[rows[faces_light]] *= -1.0
    return scene.with_vertices(pos, normals, scene.vertices.color)


@st.composite
def two_sided(draw: st.DrawFn) -> Scene:
    """Triangles (5 draws in 6; else points) of either winding under two-sided lighting (5 in 6) with distinct
    front and back materials. In 7 draws of 8 the first triangle faces away and is lit from behind (-n toward
    the light), where the back material and -n show; the others keep any winding and normals."""
    lights = (draw(light(0, colors=("diffuse", "specular"))),)
    front = _material(draw, ("diffuse", "specular"), shininess=True)
    back = _material(draw, ("diffuse", "specular"), shininess=True)
    n_tri = draw(st.integers(1, 4))
    pos = draw(positions(3 * n_tri))
    normals = draw(st.lists(unit_vector(), min_size=3 * n_tri, max_size=3 * n_tri))
    primitive = "points" if draw(st.integers(0, 5)) == 5 else "triangles"  # 0 (the index) shrinks to triangles
    scene = Scene(lights=lights, material=Materials(front, back), primitive=primitive, modelview=VIEW,
                  light_model=LightModel(two_side=draw(st.integers(0, 5)) > 0),
                  front_face=draw(st.sampled_from(["ccw", "cw"])), vertices=Vertices(pos, normals))
    return _facing_away(scene, 1) if primitive == "triangles" and draw(st.integers(0, 7)) else scene


@st.composite
def two_sided_zero_shininess(draw: st.DrawFn) -> Scene:
    """A back-facing triangle under two-sided lighting, back shininess 0 and front not, its back normal -n at
    n.VP > 0 >= n.h (grazing_normals): the back face's 0^0 = 1, Mesa's corner (docs/mesa-findings.md)."""
    lights = (replace(draw(light(0, positional=False, colors=("diffuse", "specular"))),
                      specular=draw(color(0.3, 1.0))),)
    front = replace(_material(draw, ("diffuse", "specular"), shininess=True), shininess=draw(f32(1, 128)))
    back = replace(_material(draw, ("diffuse",)), specular=draw(color(0.3, 1.0)), shininess=0.0)
    scene = Scene(lights=lights, material=Materials(front, back), modelview=VIEW,
                  light_model=LightModel(two_side=True), front_face=draw(st.sampled_from(["ccw", "cw"])),
                  vertices=Vertices(draw(positions(3)), [(0.0, 0.0, 1.0)] * 3))
    scene = _facing_away(scene, 1)
    return grazing_normals(scene, draw(st.lists(f32(0.1, 0.9), min_size=3, max_size=3)), sign=-1.0)


@st.composite
def color_material(draw: st.DrawFn) -> Scene:
    # back in 2 draws of 4: points take the front colour, so a face ignored shows where only the back tracks
    face = ["front_and_back", "front", "back"][min(draw(st.integers(0, 3)), 2)]
    # ambient_and_diffuse and emission in 3 draws of 8 each: their own defects show only in their mode
    mode = ["ambient_and_diffuse"] * 3 + ["emission"] * 3 + ["ambient", "diffuse", "specular"]
    mode = mode[draw(st.integers(0, 8))]
    lights = (draw(light(0, colors=("ambient", "diffuse", "specular"))),)
    mat = _material(draw, ("ambient", "diffuse", "specular", "emission"), shininess=True, hi=0.3)
    scene = draw(points_scene(lights, material=_both(mat), color_material=ColorMaterial(True, face, mode),
                              light_model=LightModel(two_side=draw(st.booleans()))))
    n = len(scene.vertices)
    colors = draw(st.lists(color(0.5, 1.0, alpha=True), min_size=n, max_size=n))  # far from the material's
    return scene.with_vertices(scene.vertices.position, scene.vertices.normal, colors)


@st.composite
def rescale_normal(draw: st.DrawFn) -> Scene:
    scale = 1.0 if draw(st.integers(0, 7)) == 0 else draw(f32(0.05, 20))  # a non-unit scale in 7 draws of 8
    uniform = draw(st.booleans())
    s = np.diag([scale, scale if uniform else draw(f32(0.1, 10)), scale, 1.0])
    view = np.asarray(VIEW).reshape(4, 4).T @ rotation(draw(unit_vector()), np.radians(draw(f32(-180, 180)))) @ s
    # rescale_normal alone in 4 draws of 9, GL_NORMALIZE (alone or with it) in 4: neither hides both
    mode = ["neither", "normalize", "normalize", "rescale_normal", "rescale_normal", "rescale_normal",
            "rescale_normal", "both", "both"][draw(st.integers(0, 8))]
    lights = (draw(light(0, colors=("diffuse",))),)
    scene = draw(points_scene(lights, z_min=-1.0, modelview=column_major(view.astype(np.float32)),
                              normalize=mode in ("normalize", "both"),
                              rescale_normal=mode in ("rescale_normal", "both")))
    lengths = draw(st.lists(st.one_of(st.just(1.0), f32(0.01, 10)), min_size=len(scene.vertices),
                            max_size=len(scene.vertices)))
    normals = (scene.vertices.normal * np.asarray(lengths)[:, None]).astype(np.float32).astype(np.float64)
    return scene.with_vertices(scene.vertices.position, normals)


@st.composite
def separate_specular(draw: st.DrawFn) -> Scene:
    scene = draw(specular_exponent(local_viewer=draw(st.booleans())))
    return replace(scene, light_model=replace(scene.light_model, color_control="separate_specular"))


@st.composite
def alpha_clamp(draw: st.DrawFn) -> Scene:
    lights = (draw(light(0, colors=("ambient", "diffuse", "specular"))),)
    mat = _material(draw, ("ambient", "diffuse", "specular", "emission"), shininess=True, lo=-2.0, hi=3.0)
    return draw(points_scene(lights, material=_both(mat)))


@st.composite
def vertex_w(draw: st.DrawFn) -> Scene:
    scene = draw(specular_exponent(local_viewer=draw(st.booleans())))
    n = len(scene.vertices)
    w = np.asarray(draw(st.lists(st.sampled_from([0.25, 0.5, 2.0, 3.0, 10.0]), min_size=n, max_size=n)))
    pos = scene.vertices.position * w[:, None]  # the same point in space, another w
    return scene.with_vertices(pos, scene.vertices.normal)


FEATURE_STRATEGIES: dict[str, Callable[[], st.SearchStrategy[Scene]]] = {
    "emission": emission,
    "ambient_scene": ambient_scene,
    "ambient_light": ambient_light,
    "diffuse": diffuse,
    "specular_exponent": specular_exponent,
    "specular_local_eye_half_angle": specular_local_eye_half_angle,
    "attenuation_position": attenuation_position,
    "spot_exponent_direction": spot_exponent_direction,
    "spot_cutoff": spot_cutoff,
    "directional_positional": directional_positional,
    "many_lights": many_lights,
    "light_transform": light_transform,
    "two_sided": two_sided,
    "color_material": color_material,
    "rescale_normal": rescale_normal,
    "separate_specular": separate_specular,
    "alpha_clamp": alpha_clamp,
    "vertex_w": vertex_w,
}

SPLIT_STRATEGIES: dict[str, dict[str, Callable[[], st.SearchStrategy[Scene]]]] = {
    "specular_exponent": {"test_specular_exponent_zero": specular_exponent_zero},
    "two_sided": {"test_two_sided_zero_shininess": two_sided_zero_shininess},
}
"""Per feature, the strategies of the tests split off its main one (test name -> strategy), each aimed at a
corner of the feature's equation too narrow for a general draw to reach often (shininess 0 where n.h <= 0)."""


@st.composite
def shaded_triangles(draw: st.DrawFn) -> Scene:
    """Large triangles straight on to the viewer (orthographic, so Gouraud is plain barycentric), smooth or
    flat, each vertex with its own normal so the colours differ across the triangle."""
    n_tri = draw(st.integers(1, 2))
    c = f32(-0.95, 0.95)
    pos, normals = [], []
    for _ in range(n_tri):
        tri = [(draw(c), draw(c), 0.0, 1.0) for _ in range(3)]
        pos += tri
        normals += [draw(unit_vector(0.2)) for _ in range(3)]
    lt = draw(light(0, colors=("diffuse", "specular")))
    lt = replace(lt, modelview=(1.0, 0, 0, 0, 0, 1.0, 0, 0, 0, 0, 1.0, 0, 0, 0, 0, 1.0))
    mat = _material(draw, ("diffuse", "specular"), shininess=True)
    primitive = draw(st.sampled_from(["triangles", "triangle_strip", "triangle_fan"])) if n_tri == 2 else "triangles"
    if primitive != "triangles":
        pos, normals = pos[:4], normals[:4]
    return Scene(lights=(lt,), material=_both(mat), primitive=primitive, viewport=(0, 0, 48, 48),
                 shade_model=draw(st.sampled_from(["smooth", "flat"])),
                 light_model=LightModel(two_side=draw(st.booleans())), vertices=Vertices(pos, normals))


@st.composite
def color_material_switching(draw: st.DrawFn) -> Scene:
    """glColorMaterial switched while enabled: each earlier stage's colour must stay in what it tracked."""
    from oracle.scene import ColorMaterialStage

    faces = st.sampled_from(["front_and_back", "front", "back"])
    modes = st.sampled_from(["ambient_and_diffuse", "emission", "ambient", "diffuse", "specular"])
    history = tuple(ColorMaterialStage(draw(faces), draw(modes), draw(color())) for _ in range(draw(st.integers(1, 2))))
    scene = draw(color_material())
    cm = replace(scene.color_material, history=history)
    return replace(scene, color_material=cm)
