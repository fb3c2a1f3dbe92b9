"""Hypothesis strategies for lighting scenes: the whole valid input domain, and its hard regions.

Every strategy here builds scenes that GL accepts (``check_gl_ranges`` passes: shininess and spot exponent in
[0, 128], cutoff in [0, 90] or 180, attenuation >= 0, light indices < 8) with float32-representable numbers
(what GL receives through the ``f``/``fv`` entry points). Each choice is written as
``one_of(just(GL's default), <alternatives>)``, so hypothesis shrinks a failing scene toward GL's defaults and
the minimal example reads as the few lines of state that cause the failure.

The whole domain (``scenes``):
    1 to 8 lights on any subset of GL_LIGHT0..7 (some disabled), positional and directional, spot and not,
    attenuated, with their own modelviews; local viewer, two-sided lighting, separate specular; colour
    material in every face and mode; GL_NORMALIZE / GL_RESCALE_NORMAL; modelviews that rotate, scale
    non-uniformly, translate, and nearly singular ones; vertex w != 1; unnormalised normals; colours with
    negative and > 1 components.

The hard regions (``REGIONS``, name -> strategy), each built around one place where the equation is
sensitive or discontinuous, with 1 to 16 vertices so the mpmath reference stays fast:
    grazing, spot_edge, exponent_limits, opposite_eye, light_at_vertex, attenuation_extremes,
    tiny_normals, highlight_centre.

``well_conditioned_scenes`` is the domain where float64 is expected to reach a few ulp: non-negative
colours, light directions well away from grazing, moderate exponents and attenuation, rigid modelviews.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np
from hypothesis import strategies as st

from oracle import gl_spec as spec
from oracle.matrices import column_major_float32, rotation
from oracle.scene import (
    COLOR_CONTROLS,
    COLOR_MATERIAL_FACES,
    COLOR_MATERIAL_MODES,
    IDENTITY,
    MAX_LIGHTS,
    ColorMaterial,
    Light,
    LightModel,
    Material,
    Materials,
    Scene,
    Vertices,
)

__all__ = [
    "DOMAINS",
    "REGIONS",
    "attenuation_extremes_scenes",
    "colors",
    "exponent_limits_scenes",
    "f32",
    "grazing_scenes",
    "highlight_centre_scenes",
    "light_at_vertex_scenes",
    "lights",
    "materials",
    "modelviews",
    "opposite_eye_scenes",
    "scenes",
    "spot_edge_scenes",
    "tiny_normal_scenes",
    "well_conditioned_scenes",
]

Matrix = tuple[float, ...]


# --------------------------------------------------------------------------------------------------------
# numbers


def _r32(x: float) -> float:
    """x rounded to the nearest float32, as a Python float."""
    return float(np.float32(x))


def f32(lo: float, hi: float) -> st.SearchStrategy[float]:
    """Finite float32 values in [lo, hi] (bounds rounded inward to float32; no NaN, infinity, subnormals)."""
    lo32, hi32 = np.float32(lo), np.float32(hi)
    if lo32 < lo:
        lo32 = np.nextafter(lo32, np.float32(np.inf))
    if hi32 > hi:
        hi32 = np.nextafter(hi32, np.float32(-np.inf))
    return st.floats(float(lo32), float(hi32), width=32, allow_nan=False, allow_infinity=False,
                     allow_subnormal=False)


def _or_default(default: object, strategy: st.SearchStrategy) -> st.SearchStrategy:
    """``default`` first (what hypothesis shrinks toward), else a value from ``strategy``."""
    return st.one_of(st.just(default), strategy)


def colors(lo: float = -1.0, hi: float = 2.0) -> st.SearchStrategy[tuple[float, float, float, float]]:
    """RGBA, every component a float32 in [lo, hi] (GL takes any real colour; lighting clamps at the end)."""
    c = f32(lo, hi)
    return st.tuples(c, c, c, c)


def _vec(lo: float, hi: float, n: int) -> st.SearchStrategy[tuple[float, ...]]:
    return st.tuples(*(f32(lo, hi),) * n)


def _nonzero_vec3(lo: float = -10.0, hi: float = 10.0) -> st.SearchStrategy[tuple[float, float, float]]:
    return _vec(lo, hi, 3).filter(lambda v: math.hypot(*v) > 1e-3)


# --------------------------------------------------------------------------------------------------------
# matrices (GL's 16 numbers, column-major)


@st.composite
def _rotations(draw: st.DrawFn) -> np.ndarray:
    axis = draw(_nonzero_vec3(-1.0, 1.0))
    angle = draw(st.floats(-math.pi, math.pi, allow_nan=False))
    return rotation(axis, angle)


def _scale(sx: float, sy: float, sz: float) -> np.ndarray:
    return np.diag([sx, sy, sz, 1.0])


def _translate(tx: float, ty: float, tz: float) -> np.ndarray:
    m = np.eye(4)
    m[:3, 3] = (tx, ty, tz)
    return m


_factor = st.one_of(f32(0.1, 10.0), f32(-10.0, -0.1))


@st.composite
def _affine(draw: st.DrawFn, nearly_singular: bool) -> np.ndarray:
    """Translation * rotation * scale * rotation: rotations, non-uniform scale (reflections too), translation."""
    m = np.eye(4)
    if draw(st.booleans()):
        m = m @ draw(_rotations())
    scales = list(draw(st.tuples(_factor, _factor, _factor)))
    if draw(st.booleans()):
        scales = [scales[0]] * 3  # uniform scale: GL_RESCALE_NORMAL's case
    if nearly_singular:
        k = draw(st.integers(0, 2))
        scales[k] = draw(st.one_of(f32(1e-7, 1e-4), f32(-1e-4, -1e-7)))
    m = m @ _scale(*scales)
    if draw(st.booleans()):
        m = m @ draw(_rotations())
    if draw(st.booleans()):
        m = _translate(*draw(_vec(-10.0, 10.0, 3))) @ m
    return m


def modelviews(nearly_singular: bool = True) -> st.SearchStrategy[Matrix]:
    """Identity (GL's default, shrunk toward), rotations, translations, non-uniform scale, nearly singular."""
    parts = [
        st.builds(column_major_float32, _rotations()),
        st.builds(column_major_float32, st.builds(_translate, *(f32(-10.0, 10.0),) * 3)),
        st.builds(column_major_float32, _affine(False)),
    ]
    if nearly_singular:
        parts.append(st.builds(column_major_float32, _affine(True)))
    return _or_default(IDENTITY, st.one_of(*parts))


@st.composite
def _rigid_modelviews(draw: st.DrawFn) -> Matrix:
    """Rotation, uniform positive scale in [0.5, 2], translation to eye z in [-8, -4]: well conditioned."""
    m = draw(_rotations()) @ _scale(*(draw(f32(0.5, 2.0)),) * 3)
    return column_major_float32(_translate(*draw(_vec(-1.0, 1.0, 2)), draw(f32(-8.0, -4.0))) @ m)


# --------------------------------------------------------------------------------------------------------
# lights, materials, light model


@st.composite
def _light(draw: st.DrawFn, index: int, color: st.SearchStrategy, nearly_singular: bool) -> Light:
    w = _or_default(1.0, st.one_of(f32(0.25, 4.0), f32(-4.0, -0.25)))
    position = draw(_or_default(spec.LIGHT_POSITION, st.one_of(
        st.builds(lambda v: (*v, 0.0), _nonzero_vec3()),
        st.builds(lambda v, w_: (*v, w_), _vec(-10.0, 10.0, 3), w))))
    directional = position[3] == 0.0
    default = Light(index=index)
    spot = draw(st.booleans())
    kwargs: dict = {
        "enabled": draw(_or_default(True, st.just(False))),
        "ambient": draw(_or_default(default.ambient, color)),
        "diffuse": draw(_or_default(default.diffuse, color)),
        "specular": draw(_or_default(default.specular, color)),
        "position": position,
        "modelview": draw(_or_default(IDENTITY, modelviews(nearly_singular))),
    }
    if spot:
        kwargs["spot_cutoff"] = draw(st.one_of(f32(0.0, 90.0), st.sampled_from([0.0, 90.0, 45.0])))
        kwargs["spot_exponent"] = draw(_or_default(spec.LIGHT_SPOT_EXPONENT,
                                                   st.one_of(f32(0.0, 128.0), st.just(128.0))))
        kwargs["spot_direction"] = draw(_or_default(default.spot_direction, _nonzero_vec3()))
    if not directional and draw(st.booleans()):
        k = f32(0.0, 2.0)
        kwargs["constant_attenuation"] = draw(_or_default(spec.LIGHT_CONSTANT_ATTENUATION, k))
        kwargs["linear_attenuation"] = draw(_or_default(spec.LIGHT_LINEAR_ATTENUATION, k))
        kwargs["quadratic_attenuation"] = draw(_or_default(spec.LIGHT_QUADRATIC_ATTENUATION, k))
    return Light(index=index, **kwargs)


def lights(color: st.SearchStrategy | None = None, nearly_singular: bool = True, min_size: int = 1,
           max_size: int = MAX_LIGHTS) -> st.SearchStrategy[tuple[Light, ...]]:
    """1 to 8 lights on distinct indices in 0..7, shrinking toward the single default GL_LIGHT0."""
    color = colors() if color is None else color

    @st.composite
    def build(draw: st.DrawFn) -> tuple[Light, ...]:
        indices = draw(st.lists(st.integers(0, MAX_LIGHTS - 1), min_size=min_size, max_size=max_size, unique=True))
        return tuple(draw(_light(i, color, nearly_singular)) for i in sorted(indices))

    return build()


@st.composite
def _material(draw: st.DrawFn, color: st.SearchStrategy, shininess: st.SearchStrategy) -> Material:
    d = Material()
    return Material(
        ambient=draw(_or_default(d.ambient, color)),
        diffuse=draw(_or_default(d.diffuse, color)),
        specular=draw(_or_default(d.specular, color)),
        emission=draw(_or_default(d.emission, color)),
        shininess=draw(_or_default(spec.MATERIAL_SHININESS, shininess)),
    )


def materials(color: st.SearchStrategy | None = None,
              shininess: st.SearchStrategy | None = None) -> st.SearchStrategy[Materials]:
    """Front and back materials, each property GL's default or drawn."""
    color = colors() if color is None else color
    shininess = st.one_of(f32(0.0, 128.0), st.sampled_from([1.0, 128.0])) if shininess is None else shininess
    m = _material(color, shininess)
    return st.builds(Materials, _or_default(Material(), m), _or_default(Material(), m))


def _light_models(color: st.SearchStrategy) -> st.SearchStrategy[LightModel]:
    d = LightModel()
    return st.builds(
        LightModel,
        ambient=_or_default(d.ambient, color),
        local_viewer=st.booleans(),
        two_side=st.booleans(),
        color_control=st.sampled_from(COLOR_CONTROLS),
    )


_color_materials = _or_default(ColorMaterial(), st.builds(
    ColorMaterial, enabled=st.just(True), face=st.sampled_from(COLOR_MATERIAL_FACES),
    mode=st.sampled_from(COLOR_MATERIAL_MODES)))


# --------------------------------------------------------------------------------------------------------
# vertices


@st.composite
def _vertices(draw: st.DrawFn, max_vertices: int, color: st.SearchStrategy, extent: float = 5.0,
              w_free: bool = True) -> Vertices:
    n = draw(st.integers(1, max_vertices))
    pos = []
    for _ in range(n):
        xyz = draw(_vec(-extent, extent, 3))
        w = draw(_or_default(1.0, st.one_of(f32(0.25, 4.0), f32(-4.0, -0.25)))) if w_free else 1.0
        pos.append((*xyz, w))
    normal = draw(st.lists(_or_default(spec.CURRENT_NORMAL, _vec(-2.0, 2.0, 3)), min_size=n, max_size=n))
    col = draw(st.lists(_or_default(spec.CURRENT_COLOR, color), min_size=n, max_size=n))
    return Vertices(pos, normal, col)


# --------------------------------------------------------------------------------------------------------
# the whole domain


@st.composite
def scenes(draw: st.DrawFn, max_vertices: int = 8, color: st.SearchStrategy | None = None,
           nearly_singular: bool = True, lighting: bool = True) -> Scene:
    """Any valid scene (see the module docstring), drawn as points so any vertex count is a valid primitive."""
    color = colors() if color is None else color
    return Scene(
        lighting=lighting,
        lights=draw(lights(color, nearly_singular)),
        light_model=draw(_light_models(color)),
        material=draw(materials(color)),
        color_material=draw(_color_materials),
        normalize=draw(st.booleans()),
        rescale_normal=draw(st.booleans()),
        modelview=draw(modelviews(nearly_singular)),
        primitive="points",
        vertices=draw(_vertices(max_vertices, color)),
    )


@st.composite
def well_conditioned_scenes(draw: st.DrawFn, max_vertices: int = 8) -> Scene:
    """Scenes where every term is non-negative and no input sits near an edge or a steep spot.

    Colours in [0, 1]; rigid modelviews (rotation, uniform scale, translation) for the scene and the lights;
    GL_NORMALIZE on, so n is a unit vector; directional lights whose direction is at least ~25 degrees from
    every normal's tangent plane (n.VP >= ~0.5), positional ones far (eye z 12 to 20) on the same side as
    the eye (vertices at eye z -8 to -4); shininess in [0, 2] (pow amplifies n.h's rounding s-fold), no
    spot cone, attenuation k1, k2 <= 0.1.
    """
    color = colors(0.0, 1.0)
    mv = draw(_rigid_modelviews())
    m = np.asarray(mv).reshape(4, 4).T
    n = draw(st.integers(1, max_vertices))
    pos, normals = [], []
    # normals pointing roughly along +z in eye space; lights from roughly +z: n.VP well away from 0
    for _ in range(n):
        pos.append((*draw(_vec(-1.0, 1.0, 3)), 1.0))
        eye_normal = np.array([*draw(_vec(-0.3, 0.3, 2)), 1.0])
        # object normal = M^T n_eye maps to n_eye under the inverse transpose (up to the uniform scale)
        normals.append(tuple(_r32(x) for x in m[:3, :3].T @ eye_normal))
    indices = draw(st.lists(st.integers(0, MAX_LIGHTS - 1), min_size=1, max_size=4, unique=True))
    inverse = np.linalg.inv(m)
    ls = []
    for i in sorted(indices):
        if draw(st.booleans()):  # directional, given in eye space (identity modelview at glLight time)
            position, light_mv = (*draw(_vec(-0.3, 0.3, 2)), 1.0, 0.0), IDENTITY
        else:  # positional, at eye-space z in [12, 20], given through the scene's modelview
            eye_p = np.array([*draw(_vec(-1.0, 1.0, 2)), draw(f32(12.0, 20.0)), 1.0])
            position, light_mv = _r32v(inverse @ eye_p), mv
        k = f32(0.0, 0.1)
        ls.append(Light(
            index=i, position=position, modelview=light_mv,
            ambient=draw(_or_default(spec.LIGHT_AMBIENT, color)), diffuse=draw(color), specular=draw(color),
            constant_attenuation=draw(_or_default(spec.LIGHT_CONSTANT_ATTENUATION, f32(0.5, 2.0))),
            linear_attenuation=draw(_or_default(spec.LIGHT_LINEAR_ATTENUATION, k)),
            quadratic_attenuation=draw(_or_default(spec.LIGHT_QUADRATIC_ATTENUATION, k))))
    return Scene(
        lights=tuple(ls),
        light_model=LightModel(ambient=draw(_or_default(spec.LIGHT_MODEL_AMBIENT, color)),
                               local_viewer=draw(st.booleans()), color_control=draw(st.sampled_from(COLOR_CONTROLS))),
        material=draw(materials(color, st.one_of(st.just(1.0), f32(0.0, 2.0)))),
        color_material=draw(_color_materials),
        normalize=True,
        modelview=mv,
        primitive="points",
        vertices=Vertices(pos, normals, draw(st.lists(color, min_size=n, max_size=n))),
    )


# --------------------------------------------------------------------------------------------------------
# hard regions


def _unit3(v: Sequence[float]) -> np.ndarray:
    a = np.asarray(v, dtype=np.float64)
    return a / np.linalg.norm(a)


def _perpendicular(a: np.ndarray, hint: Sequence[float]) -> np.ndarray:
    """A unit vector perpendicular to unit ``a``, chosen by ``hint``."""
    p = np.cross(a, np.asarray(hint, dtype=np.float64))
    if np.linalg.norm(p) < 1e-6:
        p = np.cross(a, [1.0, 0.0, 0.0]) if abs(a[0]) < 0.9 else np.cross(a, [0.0, 1.0, 0.0])
    return p / np.linalg.norm(p)


def _r32v(v: Sequence[float]) -> tuple[float, ...]:
    return tuple(_r32(x) for x in v)


def _region_scene(draw: st.DrawFn, lights_: Sequence[Light], vertices: Vertices, **kw: object) -> Scene:
    """A region scene: the region's own state plus optional unrelated state drawn toward the defaults."""
    color = colors(-0.5, 1.5)
    base = {
        "light_model": draw(_or_default(LightModel(), _light_models(color))),
        "material": draw(_or_default(
            Materials(Material(specular=(1.0, 1.0, 1.0, 1.0), shininess=8.0)), materials(color))),
        "normalize": draw(st.booleans()),
        "primitive": "points",
    }
    base.update(kw)
    return Scene(lights=tuple(lights_), vertices=vertices, **base)  # type: ignore[arg-type]


_small_n = st.integers(1, 8)


@st.composite
def grazing_scenes(draw: st.DrawFn) -> Scene:
    """n.VP_i near 0: normals within ~1e-3 rad of the light's tangent plane at each vertex (some exactly in it)."""
    directional = draw(st.booleans())
    L = _unit3(draw(_nonzero_vec3(-1.0, 1.0)))
    P = np.array([*draw(_vec(-5.0, 5.0, 2)), draw(f32(2.0, 5.0))])  # at least 1 from every vertex
    n = draw(_small_n)
    pos, normals = [], []
    for _ in range(n):
        v = np.array(_r32v(draw(_vec(-1.0, 1.0, 3))))
        to_light = L if directional else _unit3(np.array(_r32v(P)) - v)
        t = _perpendicular(to_light, draw(_vec(-1.0, 1.0, 3)))
        eps = draw(st.one_of(st.just(0.0), f32(-1e-3, 1e-3), f32(-1e-7, 1e-7)))
        normals.append(_r32v(t + eps * to_light))
        pos.append((*v, 1.0))
    position = (*_r32v(L), 0.0) if directional else (*_r32v(P), 1.0)
    light = Light(index=0, position=position, specular=draw(_or_default((1.0, 1.0, 1.0, 1.0), colors())))
    return _region_scene(draw, [light], Vertices(pos, normals))


@st.composite
def spot_edge_scenes(draw: st.DrawFn) -> Scene:
    """Vertices at an angle just inside or just outside the spot cutoff (relative offsets 1e-7 to 1e-2)."""
    cutoff = draw(st.one_of(f32(1.0, 89.0), st.sampled_from([5.0, 30.0, 45.0, 60.0, 89.0, 90.0])))
    axis = _unit3(draw(_nonzero_vec3(-1.0, 1.0)))
    apex = np.array(draw(_vec(-2.0, 2.0, 3)))
    n = draw(_small_n)
    pos = []
    for _ in range(n):
        delta = draw(st.one_of(st.just(0.0), f32(-1e-2, 1e-2), f32(-1e-6, 1e-6)))
        angle = math.radians(cutoff) * (1.0 + delta)
        side = _perpendicular(axis, draw(_vec(-1.0, 1.0, 3)))
        d = math.cos(angle) * axis + math.sin(angle) * side
        pos.append((*_r32v(apex + draw(f32(0.5, 5.0)) * d), 1.0))
    light = Light(index=0, position=(*_r32v(apex), 1.0), spot_direction=_r32v(axis), spot_cutoff=cutoff,
                  spot_exponent=draw(_or_default(0.0, st.one_of(f32(0.0, 128.0), st.just(128.0)))))
    normals = [_r32v(-np.asarray(p[:3]) + apex) for p in pos]  # facing the light: diffuse is lit
    return _region_scene(draw, [light], Vertices(pos, normals))


_exponents = st.sampled_from([0.0, _r32(1e-6), _r32(0.5), 1.0, _r32(127.9999), 127.0, 128.0])


@st.composite
def exponent_limits_scenes(draw: st.DrawFn) -> Scene:
    """Shininess and spot exponent exactly 0 and 128 and next to them, including n.h <= 0 (0^0 = 1)."""
    shininess = draw(_exponents)
    mat = Material(specular=draw(_or_default((1.0, 1.0, 1.0, 1.0), colors(0.0, 1.0))), shininess=shininess)
    spot = draw(st.booleans())
    kw: dict = {}
    if spot:
        kw = {"spot_cutoff": draw(st.sampled_from([30.0, 60.0, 90.0])), "spot_exponent": draw(_exponents),
              "spot_direction": (0.0, 0.0, -1.0)}
    light = Light(index=0, position=(0.0, 0.0, 4.0, 1.0) if spot else (*draw(_vec(-1.0, 1.0, 2)), 1.0, 0.0), **kw)
    n = draw(_small_n)
    pos = [(*draw(_vec(-1.0, 1.0, 2)), 0.0, 1.0) for _ in range(n)]
    normals = [draw(st.one_of(_vec(-1.0, 1.0, 3), st.just((0.0, 0.0, 1.0)))) for _ in range(n)]
    return _region_scene(draw, [light], Vertices(pos, normals), material=Materials(mat, mat))


@st.composite
def opposite_eye_scenes(draw: st.DrawFn) -> Scene:
    """Local viewer with the light nearly opposite the eye: VP_i close to -VP_e, so h_i is near zero."""
    n = draw(_small_n)
    pos, normals, ls = [], [], []
    V = np.array([*draw(_vec(-0.5, 0.5, 2)), -draw(f32(1.0, 5.0))])
    to_eye = -V / np.linalg.norm(V)
    for _ in range(n):
        offset = np.array(draw(_vec(-1.0, 1.0, 3))) * draw(st.sampled_from([0.0, 1e-7, 1e-5, 1e-3]))
        pos.append((*_r32v(V + offset), 1.0))
        normals.append(draw(_or_default(_r32v(to_eye), _vec(-1.0, 1.0, 3))))
    behind = V - draw(f32(0.5, 5.0)) * to_eye
    ls.append(Light(index=0, position=(*_r32v(behind), 1.0)))
    return _region_scene(draw, ls, Vertices(pos, normals), light_model=LightModel(
        local_viewer=True, two_side=draw(st.booleans())))


@st.composite
def light_at_vertex_scenes(draw: st.DrawFn) -> Scene:
    """A positional light exactly at a vertex or a few float32 ulps from it (with and without attenuation)."""
    n = draw(_small_n)
    P = np.array(draw(_vec(-2.0, 2.0, 3)))
    pos = []
    for _ in range(n):
        steps = draw(st.tuples(*(st.integers(-3, 3),) * 3))
        q = [float(np.float32(P[k]) + np.float32(steps[k]) * np.spacing(np.float32(P[k] if P[k] else 1.0)))
             for k in range(3)]
        pos.append((*q, 1.0))
    light = Light(index=0, position=(*_r32v(P), 1.0), quadratic_attenuation=draw(_or_default(0.0, f32(0.0, 1.0))))
    normals = [draw(_vec(-1.0, 1.0, 3)) for _ in range(n)]
    return _region_scene(draw, [light], Vertices(pos, normals))


@st.composite
def attenuation_extremes_scenes(draw: st.DrawFn) -> Scene:
    """Huge and tiny attenuation coefficients and distances (k in {0} and [1e-6, 1e6], d in [1e-3, 1e3])."""
    k = st.one_of(st.just(0.0), f32(1e-6, 1e-3), f32(1e3, 1e6), f32(0.0, 1.0))
    k0, k1, k2 = draw(k), draw(k), draw(k)
    if k0 == k1 == k2 == 0.0:
        k0 = 1.0
    n = draw(_small_n)
    P = np.zeros(3)
    pos = []
    for _ in range(n):
        d = draw(st.one_of(f32(1e-3, 1e-1), f32(1.0, 10.0), f32(100.0, 1000.0)))
        direction = _unit3(draw(_nonzero_vec3(-1.0, 1.0)))
        pos.append((*_r32v(P + d * direction), 1.0))
    normals = [_r32v(-np.asarray(p[:3])) for p in pos]
    light = Light(index=0, position=(0.0, 0.0, 0.0, 1.0), constant_attenuation=k0, linear_attenuation=k1,
                  quadratic_attenuation=k2, ambient=draw(_or_default((0.0, 0.0, 0.0, 1.0), colors(0.0, 1.0))))
    return _region_scene(draw, [light], Vertices(pos, normals))


@st.composite
def tiny_normal_scenes(draw: st.DrawFn) -> Scene:
    """Normals of length 1e-30 to 1e-3 (and exactly zero), with GL_NORMALIZE, GL_RESCALE_NORMAL or neither."""
    n = draw(_small_n)
    normals = []
    for _ in range(n):
        scale = draw(st.sampled_from([0.0, 1e-30, 1e-20, 1e-10, 1e-3]))
        normals.append(_r32v(np.asarray(draw(_nonzero_vec3(-1.0, 1.0))) * scale))
    pos = [(*draw(_vec(-1.0, 1.0, 3)), 1.0) for _ in range(n)]
    mode = draw(st.sampled_from(["none", "normalize", "rescale"]))
    s = draw(_or_default(1.0, f32(0.1, 10.0)))
    return _region_scene(
        draw, [Light(index=0, position=(*draw(_vec(-1.0, 1.0, 2)), 1.0, 0.0))], Vertices(pos, normals),
        normalize=mode == "normalize", rescale_normal=mode == "rescale",
        modelview=column_major_float32(_scale(s, s, s)))


@st.composite
def highlight_centre_scenes(draw: st.DrawFn) -> Scene:
    """n.h within 1e-8 to 1e-2 of 1 at shininess up to 128: the peak of the highlight, where pow amplifies."""
    L = _unit3([*draw(_vec(-0.5, 0.5, 2)), 1.0])
    h = _unit3(L + np.array([0.0, 0.0, 1.0]))
    n = draw(_small_n)
    normals = []
    for _ in range(n):
        tilt = draw(st.sampled_from([0.0, 1e-8, 1e-6, 1e-4, 1e-2]))
        normals.append(_r32v(h + tilt * _perpendicular(h, draw(_vec(-1.0, 1.0, 3)))))
    pos = [(*draw(_vec(-1.0, 1.0, 3)), 1.0) for _ in range(n)]
    shininess = draw(st.one_of(st.sampled_from([64.0, 127.0, 128.0]), f32(16.0, 128.0)))
    mat = Material(specular=(1.0, 1.0, 1.0, 1.0), shininess=shininess)
    return _region_scene(draw, [Light(index=0, position=(*_r32v(L), 0.0))], Vertices(pos, normals),
                         material=Materials(mat, mat), normalize=True,
                         light_model=LightModel(two_side=draw(st.booleans())))


REGIONS: dict[str, Callable[[], st.SearchStrategy[Scene]]] = {
    "grazing": grazing_scenes,
    "spot_edge": spot_edge_scenes,
    "exponent_limits": exponent_limits_scenes,
    "opposite_eye": opposite_eye_scenes,
    "light_at_vertex": light_at_vertex_scenes,
    "attenuation_extremes": attenuation_extremes_scenes,
    "tiny_normals": tiny_normal_scenes,
    "highlight_centre": highlight_centre_scenes,
}
# the whole domain and each hard region, by name: what the accuracy tests and ``litmus bench`` sweep over
DOMAINS: dict[str, Callable[[], st.SearchStrategy[Scene]]] = {"whole_domain": scenes, **REGIONS}
