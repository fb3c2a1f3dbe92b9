"""Hand-worked lighting cases (numbers derived in the comment beside each) and invariants of the equation.

Inputs are chosen float32-exact where possible (0.25, 0.5, ...), so the hand numbers are exact and the
tolerance only covers float64 rounding. Each case runs on the float64 oracle and on the mpmath reference.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from conformance import strategies as S
from oracle.bounds import FLOAT64
from oracle.lighting import shade
from oracle.reference import reference_shade
from oracle.scene import ColorMaterial, Light, LightModel, Material, Materials, Scene, Vertices

BLACK = (0.0, 0.0, 0.0, 1.0)
WHITE = (1.0, 1.0, 1.0, 1.0)
NO_AMBIENT = LightModel(ambient=BLACK)


def _pt(**kw: object) -> Scene:
    return Scene(primitive="points", **kw)  # type: ignore[arg-type]


def _both(scene: Scene, face: str = "front", specular: str = "blinn") -> list[tuple[str, object]]:
    """(name, FaceShading-like) from the oracle and the reference."""
    o = shade(scene, specular=specular).face(face)
    r = reference_shade(scene, specular=specular).as_float64().face(face)
    return [("oracle", o), ("reference", r)]


def _check(scene: Scene, primary: object, secondary: object = (0.0, 0.0, 0.0, 1.0), *, face: str = "front",
           unclamped: bool = True, tol: float = 1e-12, specular: str = "blinn") -> None:
    __tracebackhide__ = True
    for who, f in _both(scene, face, specular):
        pri = f.primary_unclamped if unclamped else f.primary
        sec = f.secondary_unclamped if unclamped else f.secondary
        np.testing.assert_allclose(pri[0], primary, atol=tol, rtol=0, err_msg=f"{who} primary")
        np.testing.assert_allclose(sec[0], secondary, atol=tol, rtol=0, err_msg=f"{who} secondary")


# ------------------------------------------------------------------------------------------------------------
# the lecture's sphere, one vertex at a time


def test_unlit_disk_colour_is_the_current_colour() -> None:
    # lighting off: primary = current colour, clamped to [0, 1] (the lecture's "2D disk")
    scene = _pt(lighting=False).with_vertices([[0.0, 0.0, 0.0]], [[0.0, 0.0, 1.0]], [[0.25, 0.5, 1.5, 0.75]])
    _check(scene, [0.25, 0.5, 1.5, 0.75])
    _check(scene, [0.25, 0.5, 1.0, 0.75], unclamped=False)


LIT = Material(ambient=(0.25, 0.25, 0.25, 1.0), diffuse=(0.5, 0.5, 0.5, 1.0))


def test_lit_sphere_diffuse_only() -> None:
    # one directional light (0,0,1), normal (0,3,4) normalised = (0,.6,.8): n.L = 0.8
    # c = a_cm*a_cs + d_cm*d_cl*(n.L) = 0.25*0.5 + 0.5*1*0.8 = 0.125 + 0.4 = 0.525
    scene = _pt(lights=(Light(),), light_model=LightModel(ambient=(0.5, 0.5, 0.5, 1.0)), material=Materials(LIT),
                normalize=True).with_vertices([[0.0, 0.0, 0.0]], [[0.0, 3.0, 4.0]])
    _check(scene, [0.525, 0.525, 0.525, 1.0])


def test_emissive_sphere_adds_emission() -> None:
    # the lit sphere plus e_cm = (0.25, 0.125, 0): 0.525 + e
    mat = replace(LIT, emission=(0.25, 0.125, 0.0, 1.0))
    scene = _pt(lights=(Light(),), light_model=LightModel(ambient=(0.5, 0.5, 0.5, 1.0)), material=Materials(mat),
                normalize=True).with_vertices([[0.0, 0.0, 0.0]], [[0.0, 3.0, 4.0]])
    _check(scene, [0.775, 0.65, 0.525, 1.0])


SIN60 = float(np.float32(math.sqrt(3.0) / 2.0))
SHINY = Material(ambient=BLACK, diffuse=(0.5, 0.5, 0.5, 1.0), specular=WHITE, shininess=5.0)


def _shiny(**kw: object) -> Scene:
    # light at 60 degrees from the eye axis: L = (sin 60, 0, cos 60), n = (0, 0, 1), infinite viewer:
    # h = L + (0,0,1) bisects L and z, 30 degrees from n: n.h = cos 30 (up to float32 rounding of sin 60)
    return _pt(lights=(Light(position=(SIN60, 0.0, 0.5, 0.0)),), material=Materials(SHINY),
               **kw).with_vertices([[0.0, 0.0, 0.0]])


# the exact angles of the float32 light direction, so the hand numbers are the spec's to 1e-12
_L = np.array([SIN60, 0.0, 0.5]) / math.hypot(SIN60, 0.5)
N_DOT_L = _L[2]  # ~0.5
N_DOT_H = (_L[2] + 1.0) / math.sqrt(_L[0] ** 2 + (_L[2] + 1.0) ** 2)  # ~cos 30 = 0.8660254


def test_shiny_specular_cos30_to_the_5th() -> None:
    # c = d_cm*(n.L) + (n.h)^5 = 0.5*0.5 + (cos 30)^5 = 0.25 + 0.48713929 = 0.73713929
    assert abs(N_DOT_H - math.cos(math.radians(30.0))) < 1e-7
    expected = 0.5 * N_DOT_L + N_DOT_H**5
    assert expected == pytest.approx(0.25 + 0.4871392896, abs=1e-6)
    _check(_shiny(light_model=NO_AMBIENT), [expected] * 3 + [1.0])


def test_separate_specular_moves_the_specular_into_secondary() -> None:
    # the shiny case with GL_SEPARATE_SPECULAR_COLOR: primary 0.25 (diffuse), secondary (cos 30)^5, alpha 1
    scene = _shiny(light_model=LightModel(ambient=BLACK, color_control="separate_specular"))
    _check(scene, [0.5 * N_DOT_L] * 3 + [1.0], [N_DOT_H**5] * 3 + [1.0])


def test_attenuation() -> None:
    # light at (0,0,2,1), vertex at the origin: d = 2; k = (1, .5, .25): 1 + .5*2 + .25*4 = 3, att = 1/3
    # n.VP = 1, d_cm = 0.75: c = 0.75/3 = 0.25; ambient terms black
    light = Light(position=(0.0, 0.0, 2.0, 1.0), linear_attenuation=0.5, quadratic_attenuation=0.25)
    scene = _pt(lights=(light,), light_model=NO_AMBIENT,
                material=Materials(Material(ambient=BLACK, diffuse=(0.75, 0.75, 0.75, 1.0)))
                ).with_vertices([[0.0, 0.0, 0.0]])
    _check(scene, [0.25, 0.25, 0.25, 1.0])


def _spot(x: float, exponent: float = 2.0, cutoff: float = 45.0) -> Scene:
    light = Light(position=(0.0, 0.0, 1.0, 1.0), spot_direction=(0.0, 0.0, -1.0), spot_cutoff=cutoff,
                  spot_exponent=exponent)
    return _pt(lights=(light,), light_model=NO_AMBIENT, material=Materials(Material(ambient=BLACK, diffuse=WHITE))
               ).with_vertices([[x, 0.0, 0.0]])


def test_spot_light_inside_the_cone() -> None:
    # vertex (0.5,0,0), light (0,0,1): P_iV = (0.5,0,-1)/sqrt(1.25); . (0,0,-1) = 1/sqrt(1.25) = 0.894 > cos 45
    # spot = 0.894^2 = 0.8; n.VP = 0.894: c = 0.8 * 0.894427191 = 0.715541753
    c = 0.8 / math.sqrt(1.25)
    _check(_spot(0.5), [c, c, c, 1.0])


def test_spot_light_outside_the_cone() -> None:
    # vertex (2,0,0): cos = 1/sqrt(5) = 0.447 < cos 45 = 0.707: spot = 0, c = 0
    _check(_spot(2.0), [0.0, 0.0, 0.0, 1.0])


def test_spot_exponent_zero_is_one_inside_the_cone() -> None:
    # 0^0 aside, x^0 = 1: spot = 1 inside; c = n.VP = 1/sqrt(1.25)
    c = 1.0 / math.sqrt(1.25)
    _check(_spot(0.5, exponent=0.0), [c, c, c, 1.0])


def test_spot_cutoff_90_behind_the_light_is_outside() -> None:
    # cutoff 90, exponent 0, vertex behind the light: P_iV.s = -1 < cos 90 = 0: outside, spot 0 (the spec's
    # (.) would read max(-1, 0) = 0 >= 0 and 0^0 = 1; oracle, reference and Mesa all take it as outside)
    light = Light(position=(0.0, 0.0, 0.0, 1.0), spot_direction=(0.0, 0.0, -1.0), spot_cutoff=90.0)
    scene = _pt(lights=(light,), light_model=NO_AMBIENT, material=Materials(Material(ambient=BLACK, diffuse=WHITE))
                ).with_vertices([[0.0, 0.0, 1.0]])
    _check(scene, [0.0, 0.0, 0.0, 1.0])


ZERO_SHINE = Material(ambient=BLACK, diffuse=BLACK, specular=(0.25, 0.5, 0.75, 1.0), shininess=0.0)


def test_zero_to_the_zero_gives_full_specular() -> None:
    # L = (1,0,0), n = (1,0,-2): n.VP = 1 > 0 so f = 1; h = (1,0,1)/sqrt2: n.h = (1-2)/sqrt2 < 0, max -> 0;
    # 0^0 = 1 (spec 2.1.1): specular = s_cm*s_cl = (0.25, 0.5, 0.75)
    scene = _pt(lights=(Light(position=(1.0, 0.0, 0.0, 0.0)),), light_model=NO_AMBIENT,
                material=Materials(ZERO_SHINE)).with_vertices([[0.0, 0.0, 0.0]], [[1.0, 0.0, -2.0]])
    _check(scene, [0.25, 0.5, 0.75, 1.0])


def test_specular_gate_off_when_facing_away() -> None:
    # same but L = (-1,0,0): n.VP = -1 <= 0, f = 0: no specular even though 0^0 = 1
    scene = _pt(lights=(Light(position=(-1.0, 0.0, 0.0, 0.0)),), light_model=NO_AMBIENT,
                material=Materials(ZERO_SHINE)).with_vertices([[0.0, 0.0, 0.0]], [[1.0, 0.0, -2.0]])
    _check(scene, [0.0, 0.0, 0.0, 1.0])


def test_two_sided_back_colour_uses_back_material_and_minus_n() -> None:
    # light (0,0,1) directional, n = (0,0,-1): front n.L = -1 -> diffuse 0; back uses -n: n.L = 1,
    # back d_cm = (0, .5, 0): back = (0, 0.5, 0); ambient terms black; alpha = back d_cm alpha 0.5
    mats = Materials(Material(ambient=BLACK, diffuse=WHITE), Material(ambient=BLACK, diffuse=(0.0, 0.5, 0.0, 0.5)))
    scene = _pt(lights=(Light(),), light_model=LightModel(ambient=BLACK, two_side=True), material=mats
                ).with_vertices([[0.0, 0.0, 0.0]], [[0.0, 0.0, -1.0]])
    _check(scene, [0.0, 0.0, 0.0, 1.0])
    _check(scene, [0.0, 0.5, 0.0, 0.5], face="back")
    one_sided = replace(scene, light_model=NO_AMBIENT)
    _check(one_sided, [0.0, 0.0, 0.0, 1.0], face="back")  # back gets the front colour


# colour material: base material e=0, a=.25, d=.5 (alpha 1), s=0; a_cs = a_cl = .5, d_cl = s_cl = 1; n = h = L = z,
# shininess 0: c = e + a*.5 + a*.5 + d*1 + s*1 = e + a + d + s; vertex colour col = (.5, .25, 1, .5)
CM_BASE = Material(ambient=(0.25, 0.25, 0.25, 1.0), diffuse=(0.5, 0.5, 0.5, 1.0))
COL = (0.5, 0.25, 1.0, 0.5)


@pytest.mark.parametrize(("mode", "expected"), [
    (None, [0.75, 0.75, 0.75, 1.0]),  # 0 + .25 + .5 + 0
    ("emission", [1.25, 1.0, 1.75, 1.0]),  # col + .75
    ("ambient", [1.0, 0.75, 1.5, 1.0]),  # col + .5 + 0
    ("diffuse", [0.75, 0.5, 1.25, 0.5]),  # .25 + col; alpha from d_cm = col's 0.5
    ("specular", [1.25, 1.0, 1.75, 1.0]),  # .25 + .5 + col
    ("ambient_and_diffuse", [1.0, 0.5, 2.0, 0.5]),  # 2 col; alpha 0.5
])
def test_color_material_modes(mode: str | None, expected: list[float]) -> None:
    cm = ColorMaterial() if mode is None else ColorMaterial(enabled=True, mode=mode)
    light = Light(ambient=(0.5, 0.5, 0.5, 1.0))
    scene = _pt(lights=(light,), light_model=LightModel(ambient=(0.5, 0.5, 0.5, 1.0)), material=Materials(CM_BASE),
                color_material=cm).with_vertices([[0.0, 0.0, 0.0]], [[0.0, 0.0, 1.0]], [COL])
    _check(scene, expected)
    # tracking only the back face leaves the front material alone
    if mode is not None:
        _check(replace(scene, color_material=ColorMaterial(enabled=True, face="back", mode=mode)),
               [0.75, 0.75, 0.75, 1.0])


@pytest.mark.parametrize(("normalize", "rescale", "expected"), [
    (False, False, 0.25),  # modelview 2I: normal (0,0,1) -> inverse transpose (0,0,.5): n.L = .5, c = .5*.5
    (False, True, 0.5),  # f = 1/sqrt(0 + 0 + .5^2) = 2: n = (0,0,1), c = .5
    (True, False, 0.5),  # normalised: c = .5
    (True, True, 0.5),
])
def test_rescale_normal_and_normalize_under_uniform_scale(normalize: bool, rescale: bool, expected: float) -> None:
    scene = _pt(lights=(Light(),), light_model=NO_AMBIENT,
                material=Materials(Material(ambient=BLACK, diffuse=(0.5, 0.5, 0.5, 1.0))),
                modelview=(2.0, 0, 0, 0, 0, 2.0, 0, 0, 0, 0, 2.0, 0, 0, 0, 0, 1.0), normalize=normalize,
                rescale_normal=rescale).with_vertices([[0.0, 0.0, 0.0]])
    _check(scene, [expected] * 3 + [1.0])


def test_rescale_normal_is_not_normalize_under_non_uniform_scale() -> None:
    # modelview diag(1, 1, 2): inverse diag(1, 1, .5); normal (0, 3, 4) -> (0, 3, 2); rescale f = 1/.5 = 2:
    # n = (0, 6, 4) with light (0,1,0): n.L = 6 (GL_NORMALIZE would give 6/sqrt(52) = 0.83205)
    base = _pt(lights=(Light(position=(0.0, 1.0, 0.0, 0.0)),), light_model=NO_AMBIENT,
               material=Materials(Material(ambient=BLACK, diffuse=(0.5, 0.5, 0.5, 1.0))),
               modelview=(1.0, 0, 0, 0, 0, 1.0, 0, 0, 0, 0, 2.0, 0, 0, 0, 0, 1.0)
               ).with_vertices([[0.0, 0.0, 0.0]], [[0.0, 3.0, 4.0]])
    _check(replace(base, rescale_normal=True), [3.0, 3.0, 3.0, 1.0])
    c = 0.5 * 6.0 / math.sqrt(52.0)
    _check(replace(base, normalize=True), [c, c, c, 1.0])


def test_phong_variant_hand_case() -> None:
    # Phong: L = (sin 60, 0, cos 60), n = z: R = 2(n.L)n - L = (-sin 60, 0, cos 60); R.V = cos 60 = 0.5
    # c = d_cm*(n.L) + (R.V)^5 = 0.25 + 0.5^5 = 0.28125 (up to float32 rounding of sin 60)
    rv = 2 * N_DOT_L * 1.0 - _L[2]  # R.V = R.z = 2 (n.L) n.z - L.z with n = z
    assert rv == pytest.approx(0.5, abs=1e-7)
    _check(_shiny(light_model=NO_AMBIENT), [0.5 * N_DOT_L + N_DOT_L**5] * 3 + [1.0], specular="phong")


# ------------------------------------------------------------------------------------------------------------
# invariants


FEW = settings(max_examples=40, deadline=None, database=None, suppress_health_check=[HealthCheck.too_slow,
                                                                                     HealthCheck.filter_too_much])


def _ok(*shadings: object) -> np.ndarray:
    mask = None
    for s in shadings:
        m = ~(s.ambiguous | s.undefined_any)
        mask = m if mask is None else mask & m
    return mask


def _close(a: np.ndarray, b: np.ndarray, scale: np.ndarray, rel: float = 1e-9) -> None:
    __tracebackhide__ = True
    np.testing.assert_array_less(np.abs(a - b), rel * (1.0 + np.abs(scale)) + 1e-300)


@FEW
@given(S.scenes(max_vertices=4), st.data())
def test_a_disabled_light_changes_nothing(scene: Scene, data: st.DataObject) -> None:
    k = data.draw(st.integers(0, len(scene.lights) - 1))
    disabled = replace(scene, lights=tuple(replace(li, enabled=False) if i == k else li
                                           for i, li in enumerate(scene.lights)))
    removed = replace(scene, lights=tuple(li for i, li in enumerate(scene.lights) if i != k))
    a, b = shade(disabled), shade(removed)
    for face in ("front", "back"):
        np.testing.assert_array_equal(a.face(face).primary_unclamped, b.face(face).primary_unclamped)
        np.testing.assert_array_equal(a.face(face).secondary_unclamped, b.face(face).secondary_unclamped)


def _enabled(scene: Scene) -> Scene:
    return replace(scene, lights=tuple(replace(li, enabled=True) for li in scene.lights))


@FEW
@given(S.scenes(max_vertices=4), st.data())
def test_lights_add(scene: Scene, data: st.DataObject) -> None:
    # c(A + B) = c(A) + c(B) - c(no light): emission and scene ambient are counted once
    scene = _enabled(scene)
    assume(len(scene.lights) >= 2)
    cut = data.draw(st.integers(1, len(scene.lights) - 1))
    parts = [replace(scene, lights=ls) for ls in (scene.lights, scene.lights[:cut], scene.lights[cut:], ())]
    both, a, b, none = (shade(p, error_model=FLOAT64) for p in parts)
    ok = _ok(both, a, b)
    for face in ("front", "back"):
        for name, err in (("primary_unclamped", "primary_error"), ("secondary_unclamped", "secondary_error")):
            x = getattr(both.face(face), name)[ok]
            y = (getattr(a.face(face), name) + getattr(b.face(face), name) - getattr(none.face(face), name))[ok]
            tol = (getattr(both.face(face), err) + getattr(a.face(face), err) + getattr(b.face(face), err)
                   + getattr(none.face(face), err))[ok]
            np.testing.assert_array_less(np.abs(x - y)[:, :3], 2 * tol[:, :3] + 1e-300 + 4e-16 * np.abs(x[:, :3]))


@FEW
@given(S.scenes(max_vertices=4), st.data())
def test_scaling_a_lights_colours_scales_its_contribution(scene: Scene, data: st.DataObject) -> None:
    # contribution of light k = c(scene) - c(scene without k); doubling its ambient, diffuse and specular
    # (exact in float32) doubles it
    scene = _enabled(scene)
    k = data.draw(st.integers(0, len(scene.lights) - 1))
    light = scene.lights[k]

    def doubled(c: tuple[float, ...]) -> tuple[float, ...]:
        return (*(2.0 * x for x in c[:3]), c[3])

    assume(all(abs(x) < 1e30 for x in (*light.ambient, *light.diffuse, *light.specular)))
    two = replace(light, ambient=doubled(light.ambient), diffuse=doubled(light.diffuse),
                  specular=doubled(light.specular))
    rest = tuple(li for i, li in enumerate(scene.lights) if i != k)
    with_one, with_two, without = (shade(replace(scene, lights=ls), error_model=FLOAT64)
                                   for ls in (scene.lights, (*rest, two), rest))
    ok = _ok(with_one, with_two, without)
    for face in ("front", "back"):
        for name, err in (("primary_unclamped", "primary_error"), ("secondary_unclamped", "secondary_error")):
            one = (getattr(with_one.face(face), name) - getattr(without.face(face), name))[ok, :3]
            twice = (getattr(with_two.face(face), name) - getattr(without.face(face), name))[ok, :3]
            tol = (2 * getattr(with_one.face(face), err) + getattr(with_two.face(face), err)
                   + 3 * getattr(without.face(face), err))[ok, :3]
            np.testing.assert_array_less(np.abs(twice - 2 * one), tol + 1e-300)


@FEW
@given(S.scenes(max_vertices=4))
def test_one_sided_lighting_gives_back_the_front_colour(scene: Scene) -> None:
    s = shade(replace(scene, light_model=replace(scene.light_model, two_side=False)))
    np.testing.assert_array_equal(s.back.primary, s.front.primary)
    np.testing.assert_array_equal(s.back.secondary, s.front.secondary)


# 90 degrees about z: a signed permutation, exact in float32, det 1
QZ = np.array([[0.0, -1.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]])


def _gl(m: np.ndarray) -> tuple[float, ...]:
    return tuple(float(x) for x in m.T.reshape(16))


def _mat(m16: tuple[float, ...]) -> np.ndarray:
    return np.asarray(m16, dtype=np.float64).reshape(4, 4).T


@FEW
@given(S.well_conditioned_scenes(max_vertices=4))
def test_invariant_under_a_change_of_object_coordinates(scene: Scene) -> None:
    # M -> M Q and every light's M_l -> M_l Q, with every object-space input mapped by Q^-1 (normals by
    # Q^T = Q^-1 for a rotation): eye space is unchanged, so every colour is (to rounding) the same
    qi = np.linalg.inv(QZ)
    v = scene.vertices
    lights = tuple(replace(li, modelview=_gl(_mat(li.modelview) @ QZ), position=tuple(qi @ np.array(li.position)),
                           spot_direction=tuple(qi[:3, :3] @ np.array(li.spot_direction))) for li in scene.lights)
    moved = replace(scene, modelview=_gl(_mat(scene.modelview) @ QZ), lights=lights).with_vertices(
        v.position @ qi.T, v.normal @ qi[:3, :3].T, v.color)
    a, b = shade(scene), shade(moved)
    _close(a.front.primary_unclamped, b.front.primary_unclamped, a.front.primary_unclamped, rel=1e-13)
    _close(a.front.secondary_unclamped, b.front.secondary_unclamped, a.front.secondary_unclamped, rel=1e-13)


@FEW
@given(S.well_conditioned_scenes(max_vertices=4))
def test_float32_variant_stays_close_on_well_conditioned_scenes(scene: Scene) -> None:
    a, b = shade(scene), shade(scene, dtype=np.float32)
    for face in ("front", "back"):
        _close(a.face(face).primary_unclamped, b.face(face).primary_unclamped, a.face(face).primary_unclamped,
               rel=1e-5)
        _close(a.face(face).secondary_unclamped, b.face(face).secondary_unclamped,
               a.face(face).secondary_unclamped, rel=1e-5)


@FEW
@given(st.lists(S.f32(-1.0, 1.0), min_size=3, max_size=3).filter(lambda n: math.hypot(*n) > 0.1),
       st.sampled_from([1.0, 5.0, 64.0]))
def test_phong_and_blinn_with_the_light_along_the_view_direction(normal: list[float], shininess: float) -> None:
    # light and viewer both along z: V = L = z, h = z, so for a unit n at angle t from z, n.h = cos t and
    # R.V = (2 (n.L) n - L).z = 2 cos^2 t - 1 = cos 2t: Phong's cosine is 2 (Blinn's)^2 - 1
    mat = Material(specular=WHITE, shininess=shininess)
    scene = _pt(lights=(Light(),), material=Materials(mat), normalize=True).with_vertices([[0.0, 0.0, 0.0]], [normal])
    blinn, phong = shade(scene).front.terms, shade(scene, specular="phong").front.terms
    c = blinn.n_dot_h[0, 0]
    assert phong.n_dot_h[0, 0] == pytest.approx(2 * c * c - 1, abs=1e-12)
    if c > 0 and 2 * c * c - 1 > 0:
        assert phong.specular[0, 0, 0] == pytest.approx((2 * c * c - 1) ** shininess, rel=1e-10, abs=1e-300)


def test_gl_spec_bound_covers_a_half_vector_whose_direction_rounding_decides() -> None:
    # Eye at the origin, vertex at (0,0,-1), light at (x,0,-2): VP ~ (0,0,-1) and VPe = (0,0,1) nearly cancel,
    # h ~ (x, 0, 0), so h^ is +x or -x by the sign of a 1e-7 offset, far below GL's 1e-5 per operation. With
    # n = (0.6, 0, -0.8) (n.VP = 0.8) the specular term is 0.6^8 on one side and 0 (max(n.h, 0)) on the other:
    # the bound on each side must reach the other side's value, also where the computed n.h is clamped at 0.
    from oracle.bounds import GL_SPEC

    values = {}
    for x in (1e-7, -1e-7):
        scene = Scene(lights=(Light(index=0, position=(x, 0.0, -2.0, 1.0), diffuse=(0.0, 0.0, 0.0, 1.0)),),
                      light_model=LightModel(local_viewer=True, ambient=(0.0, 0.0, 0.0, 1.0)),
                      material=Materials(*(Material(specular=(1.0, 1.0, 1.0, 1.0), shininess=8.0),) * 2),
                      primitive="points",
                      vertices=Vertices(np.array([[0.0, 0.0, -1.0, 1.0]]), np.array([[0.6, 0.0, -0.8]])))
        s = shade(scene, error_model=GL_SPEC)
        values[x] = (float(s.front.primary[0, 0]), float(s.front.primary_error[0, 0]))
    (v_pos, e_pos), (v_neg, e_neg) = values[1e-7], values[-1e-7]
    assert v_pos == pytest.approx(0.6**8, rel=1e-3)
    assert v_neg == 0.0
    assert e_pos >= v_pos - v_neg
    assert e_neg >= v_pos - v_neg


@pytest.mark.parametrize(("tiny", "ordinary"), [
    # |VP|^2 = 1e-38: below float32's normal range; 1e-3 away is fine
    (Light(position=(0.0, 0.0, 1e-19, 1.0)), Light(position=(0.0, 0.0, 1e-3, 1.0))),
    # a directional light whose direction has length 1e-30
    (Light(position=(0.0, 0.0, 1e-30, 0.0)), Light(position=(0.0, 0.0, 1e-3, 0.0))),
    (Light(position=(0.0, 0.0, 2.0, 1.0), spot_direction=(0.0, 0.0, -1e-30), spot_cutoff=45.0),
     Light(position=(0.0, 0.0, 2.0, 1.0), spot_direction=(0.0, 0.0, -1e-3), spot_cutoff=45.0)),
])
def test_vectors_normalised_from_beyond_gls_range_are_undefined(tiny: Light, ordinary: Light) -> None:
    # spec 2.1.1 guarantees magnitudes from 2^-32 to 2^32 only; an implementation may flush 1e-38 to 0
    vertices = Vertices(np.array([[0.0, 0.0, 0.0, 1.0]]), np.array([[0.0, 0.0, 1.0]]))
    scene = Scene(lights=(tiny,), primitive="points", vertices=vertices)
    for s in (shade(scene), shade(scene, terms=False)):
        assert s.undefined["beyond_float_range"][0]
        assert s.front.primary_lo[0, 0] == 0.0 and s.front.primary_hi[0, 0] == 1.0
    control = shade(Scene(lights=(ordinary,), primitive="points", vertices=vertices))
    assert not any(mask[0] for mask in control.undefined.values())
