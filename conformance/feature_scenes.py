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
        values["spot_cutoff"] = draw(st.one_of(st.just(180.0), f32(0, 90)))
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
        values["shininess"] = draw(st.one_of(st.just(0.0), st.sampled_from([1.0, 128.0]), f32(0, 128)))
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
    if draw(st.booleans()):  # put some normals on the highlight, where the exponent matters most
        scene = highlight_normals(scene)
    return scene


def specular_local_eye_half_angle() -> st.SearchStrategy[Scene]:
    return specular_exponent(local_viewer=True)


def highlight_normals(scene: Scene) -> Scene:
    """Replace every normal by the unit half vector of light 0 at that vertex (n.h = 1)."""
    from oracle.geometry import eye_light
    from oracle.matrices import matrix

    el = eye_light(scene.lights[0])
    p = np.array([float(np.asarray(c)) for c in el.position])
    mv = matrix(scene.modelview)
    eye = scene.vertices.position @ mv.T
    v = eye[:, :3] / eye[:, 3:4]
    to_light = np.broadcast_to(p[:3], v.shape) if p[3] == 0 else p[:3] / p[3] - v
    to_light = to_light / np.linalg.norm(to_light, axis=1, keepdims=True)
    to_eye = -v / np.linalg.norm(v, axis=1, keepdims=True) if scene.light_model.local_viewer else np.array([0, 0, 1.0])
    h = to_light + to_eye
    h = h / np.linalg.norm(h, axis=1, keepdims=True)
    normal_obj = h @ mv[:3, :3]  # inverse transpose of a rigid view: the transpose
    return scene.with_vertices(scene.vertices.position, normal_obj.astype(np.float32).astype(np.float64))


@st.composite
def attenuation_position(draw: st.DrawFn) -> Scene:
    lights = (draw(light(0, positional=True, attenuation=True, colors=("ambient", "diffuse"))),)
    return draw(points_scene(lights, material=_both(_material(draw, ("ambient", "diffuse")))))


@st.composite
def spot_exponent_direction(draw: st.DrawFn) -> Scene:
    lights = (draw(light(0, spot=True, colors=("diffuse",))),)
    return draw(points_scene(lights, z_min=-1.0, material=_both(_material(draw, ("diffuse",)))))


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
        if lt.position[3] != 0.0 and draw(st.booleans()):  # same point, other w: P/w is what counts
            w = draw(st.sampled_from([0.5, 2.0, 4.0, -1.0]))
            lt = replace(lt, position=tuple(x * w for x in lt.position))
        lights.append(lt)
    return draw(points_scene(tuple(lights), z_min=-1.0))


@st.composite
def many_lights(draw: st.DrawFn) -> Scene:
    enabled = draw(st.lists(st.booleans(), min_size=8, max_size=8))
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
    case = draw(st.sampled_from(["fixed_in_world", "moving_on_its_own", "moving_with_eye"]))
    if case == "fixed_in_world":
        light_mv = view
    elif case == "moving_on_its_own":
        light_mv = view @ rotation(draw(unit_vector()), np.radians(draw(f32(-180, 180))))
    else:
        light_mv = np.eye(4)
    lt = draw(light(0, spot=draw(st.booleans()), colors=("diffuse",)))
    lt = replace(lt, modelview=column_major(light_mv.astype(np.float32)))
    return draw(points_scene((lt,), z_min=-1.0, modelview=column_major(view.astype(np.float32))))


@st.composite
def two_sided(draw: st.DrawFn) -> Scene:
    """Triangles of either winding under two-sided lighting with distinct front and back materials."""
    lights = (draw(light(0, colors=("diffuse", "specular"))),)
    front = _material(draw, ("diffuse", "specular"), shininess=True)
    back = _material(draw, ("diffuse", "specular"), shininess=True)
    n_tri = draw(st.integers(1, 4))
    pos = draw(positions(3 * n_tri))
    normals = draw(st.lists(unit_vector(), min_size=3 * n_tri, max_size=3 * n_tri))
    primitive = draw(st.sampled_from(["triangles", "points"]))
    return Scene(lights=lights, material=Materials(front, back), primitive=primitive, modelview=VIEW,
                 light_model=LightModel(two_side=draw(st.booleans())), front_face=draw(st.sampled_from(["ccw", "cw"])),
                 vertices=Vertices(pos, normals))


@st.composite
def color_material(draw: st.DrawFn) -> Scene:
    face = draw(st.sampled_from(["front_and_back", "front", "back"]))
    mode = draw(st.sampled_from(["ambient_and_diffuse", "emission", "ambient", "diffuse", "specular"]))
    lights = (draw(light(0, colors=("ambient", "diffuse", "specular"))),)
    mat = _material(draw, ("ambient", "diffuse", "specular", "emission"), shininess=True, hi=0.5)
    scene = draw(points_scene(lights, material=_both(mat), color_material=ColorMaterial(True, face, mode),
                              light_model=LightModel(two_side=draw(st.booleans()))))
    n = len(scene.vertices)
    colors = draw(st.lists(color(alpha=True), min_size=n, max_size=n))
    return scene.with_vertices(scene.vertices.position, scene.vertices.normal, colors)


@st.composite
def rescale_normal(draw: st.DrawFn) -> Scene:
    scale = draw(st.one_of(st.just(1.0), f32(0.05, 20)))
    uniform = draw(st.booleans())
    s = np.diag([scale, scale if uniform else draw(f32(0.1, 10)), scale, 1.0])
    view = np.asarray(VIEW).reshape(4, 4).T @ rotation(draw(unit_vector()), np.radians(draw(f32(-180, 180)))) @ s
    mode = draw(st.sampled_from(["neither", "normalize", "rescale_normal", "both"]))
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
