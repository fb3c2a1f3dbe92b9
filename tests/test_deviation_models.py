"""The models of known deviations of the lighting equation (conformance/deviations/) against the real Mesa, and
against GL.

Each model must reproduce what osmesa-llvmpipe (Mesa 22.3.6) computes: on the minimal scene litmus records for
the deviation (conformance/deviations/expectations/osmesa-llvmpipe.json), and on further seeded scenes drawn so
that its cause applies, the judge passes Mesa's output against
``shade(scene, error_model=GL_SPEC, variant=shading_variant((name,)))`` (PASS, or AMBIGUOUS where a vertex sits
on a flagged edge) and fails it against GL's ``shade(scene)``. Where
the cause does not apply, the model is GL's oracle bit for bit. The backend must run here (CI installs
libosmesa6, see test_backends.py): a test that cannot open it fails.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Iterator, Sequence
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings

from conformance import strategies as S
from conformance.backends import open_backend, run_probe
from conformance.deviations.color_material import held_material
from conformance.deviations.scene_models import DEVIATION_FLAGS, DEVIATIONS, check_deviations
from conformance.deviations.variants import shading_variant
from conformance.verdict.scene import judge_vertices
from conformance.vocabulary import Status
from oracle.bounds import GL_SPEC
from oracle.float32 import float32_scene
from oracle.lighting import shade
from oracle.matrices import matrix
from oracle.scene import (
    ColorMaterial,
    ColorMaterialStage,
    Light,
    LightModel,
    Material,
    Materials,
    Scene,
    Vertices,
    effective_material,
)
from oracle.scene_json import scene_from_json
from oracle.shading import FACES, Shading
from oracle.shading_variant import GL, ShadingVariant

BACKEND = "osmesa-llvmpipe"
# the expectations file's deviation names -> the model of each
MODEL_OF = {
    "shininess-0-attenuated-specular": "attenuated_zero_shininess_lit",
    "vertex-w-not-divided": "eye_w_undivided",
    "color-material-switch-drops-color": "color_material_switch_alternates",
    "back-face-zero-shininess-lit-pow": "zero_shininess_lit_pow_back",
    "front-face-zero-shininess-two-sided": "zero_shininess_lit_pow_front",
}
RECORDED = {d["name"]: d for d in json.loads((Path(__file__).resolve().parents[1] / "conformance" / "deviations" /
                                             "expectations" / f"{BACKEND}.json").read_text())["deviations"]}
MATCHES = (Status.PASS, Status.AMBIGUOUS)
EYE = (1.0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, -5, 1)  # the scene 5 units in front of the eye
UP, RIGHT = np.array([0.0, 0.5]), np.array([0.5, 0.0])  # a triangle (p, p + UP, p + RIGHT) is clockwise
OUTPUTS = ("primary", "secondary", "primary_unclamped", "secondary_unclamped", "primary_error",
           "secondary_error", "primary_lo", "primary_hi", "secondary_lo", "secondary_hi")


@pytest.fixture(scope="module")
def mesa() -> Iterator:
    with open_backend(BACKEND) as gl:
        yield gl


def _judge(gl, probe: str, scenes: Sequence[Scene], deviations: Sequence[str]) -> list[tuple]:
    """(Mesa's result, the judgement against the model, the judgement against GL) per scene."""
    out = []
    for scene, r in zip(scenes, run_probe(gl, probe, scenes), strict=True):
        assert r.status == "ok", (r.status, r.detail)
        model = shade(scene, error_model=GL_SPEC, variant=shading_variant(deviations))
        out.append((r, judge_vertices(scene, r, model),
                    judge_vertices(scene, r, shade(scene, error_model=GL_SPEC))))
    return out


def _assert_model_matches(results: list[tuple], label: str, min_gl_failures: int) -> None:
    """Every scene matches the model, mostly without ambiguity; GL's oracle fails at least ``min_gl_failures``."""
    vertices = ambiguous = 0
    for k, (_, model, _) in enumerate(results):
        assert model.status in MATCHES, (label, k, model.as_dict())
        vertices += model.vertices
        ambiguous += model.ambiguous
    assert ambiguous <= vertices // 4, (label, ambiguous, vertices)  # the model predicts, not just allows
    failures = sum(gl.status == Status.FAIL for _, _, gl in results)
    assert failures >= min_gl_failures, (label, failures, len(results))


# ----------------------------------------------------------------------------------------------------------
# the registry and the parameter


def test_registry_names_the_models() -> None:
    """The five recorded deviations, and the sixth the research found (not in the expectations file yet)."""
    assert set(DEVIATIONS) == {*MODEL_OF.values(), "back_light_product_red_only"}
    assert all(len(text) > 200 for text in DEVIATIONS.values())
    assert set(DEVIATION_FLAGS) == {"n_dot_h_zero", "lit_overflow", "stale_light_product"}


def test_unknown_deviation_names_are_refused() -> None:
    scene = Scene(lights=(Light(),), primitive="points", vertices=Vertices([[0, 0, 0, 1]]))
    with pytest.raises(ValueError, match=r"'no_such_bug'.*attenuated_zero_shininess_lit"):
        shade(scene, variant=shading_variant(("eye_w_undivided", "no_such_bug")))
    with pytest.raises(ValueError, match="collection of names"):
        shade(scene, variant=shading_variant("eye_w_undivided"))
    with pytest.raises(ValueError, match="no_such_bug"):
        shading_variant(("no_such_bug",))
    assert check_deviations(["eye_w_undivided", "eye_w_undivided"]) == {"eye_w_undivided"}


def test_the_models_fill_in_the_oracle_s_generic_variation_points() -> None:
    assert shading_variant(()) == GL
    assert shading_variant(("eye_w_undivided",)) == ShadingVariant(divide_w=False)
    scene = Scene(lights=(Light(position=(0, 0, 2, 1)),), vertices=Vertices([[0.5, 0, 0, 0.5]]), modelview=EYE,
                  primitive="points")
    by_name = shade(scene, variant=shading_variant(("eye_w_undivided",)))
    by_hand = shade(scene, variant=ShadingVariant(divide_w=False))
    assert np.array_equal(by_name.front.primary, by_hand.front.primary)
    assert not np.array_equal(by_hand.front.primary, shade(scene).front.primary)
    with pytest.raises(ValueError, match="go together"):
        ShadingVariant(stepped_faces=lambda s: ("front",))


def test_phong_form_refuses_the_half_vector_models_only() -> None:
    scene = Scene(lights=(Light(position=(0, 0, 2, 1)),), light_model=LightModel(local_viewer=True),
                  material=Materials(Material(specular=(1, 1, 1, 1), shininess=5)),
                  vertices=Vertices([[0.5, 0, 0, 0.5]]), modelview=EYE, primitive="points")
    with pytest.raises(ValueError, match="half vector"):
        shade(scene, specular="phong", variant=shading_variant(("zero_shininess_lit_pow_front",)))
    phong = shade(scene, specular="phong", variant=shading_variant(("eye_w_undivided",)))
    assert not np.array_equal(phong.front.primary_unclamped, shade(scene, specular="phong").front.primary_unclamped)


# ----------------------------------------------------------------------------------------------------------
# the recorded minimal scenes, on Mesa itself


@pytest.mark.parametrize("name", MODEL_OF)
def test_model_reproduces_the_recorded_deviation_on_mesa(mesa, name: str) -> None:
    deviation = RECORDED[name]
    scene = scene_from_json(deviation["scene"])
    model = MODEL_OF[name]
    for probe in deviation["probes"]:
        ((r, with_model, with_gl),) = _judge(mesa, probe, [scene], (model,))
        assert with_model.status == Status.PASS, (probe, with_model.as_dict())
        assert with_gl.status == Status.FAIL, (probe, with_gl.as_dict())
    # and only that model explains it: every other one alone leaves the oracle failing
    others = [m for m in DEVIATIONS if m != model]
    probe = deviation["probes"][0]
    ((r, _, _),) = _judge(mesa, probe, [scene], ())
    assert judge_vertices(scene, r, shade(scene, error_model=GL_SPEC, variant=shading_variant(others))).status == \
        Status.FAIL


def test_recorded_values_follow_from_the_models() -> None:
    """The expectation file's numbers, computed: 0.041667 * 0.894^0.894 and the rest."""
    got = {}
    for name, model in MODEL_OF.items():
        s = shade(scene_from_json(RECORDED[name]["scene"]), variant=shading_variant((model,)))
        got[name] = s.back.primary[0, :3] if name == "back-face-zero-shininess-lit-pow" else s.front.primary[0, :3]
    np.testing.assert_allclose(got["shininess-0-attenuated-specular"], [0.037709, 0, 0], atol=1e-6)
    np.testing.assert_allclose(got["vertex-w-not-divided"], [0.04] * 3, atol=1e-6)
    np.testing.assert_allclose(got["color-material-switch-drops-color"], [1, 1, 1], atol=1e-6)
    np.testing.assert_allclose(got["back-face-zero-shininess-lit-pow"], [0.04] * 3, atol=1e-6)
    np.testing.assert_allclose(got["front-face-zero-shininess-two-sided"], [0.04] * 3, atol=1e-6)


# ----------------------------------------------------------------------------------------------------------
# further scenes where each cause applies, on Mesa


def _unit_rows(rng: np.random.Generator, n: int) -> np.ndarray:
    v = rng.normal(size=(n, 3))
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def _rgb(rng: np.random.Generator, lo: float = 0.0, hi: float = 1.0) -> tuple[float, ...]:
    return (*(float(x) for x in rng.uniform(lo, hi, 3)), 1.0)


def _points(rng: np.random.Generator, n: int, normals: np.ndarray, w: np.ndarray | None = None) -> Vertices:
    xy = rng.uniform(-1.0, 1.0, (n, 2))
    w = np.ones(n) if w is None else w
    pos = np.c_[xy * w[:, None], np.zeros(n), w]
    return Vertices(pos, normals, np.c_[rng.uniform(0, 1, (n, 3)), np.ones(n)])


def _attenuated_light(rng: np.random.Generator, kind: str) -> Light:
    common = {"ambient": _rgb(rng, 0, 0.3), "diffuse": _rgb(rng), "specular": _rgb(rng, 0.2, 1.0)}
    if kind == "positional":
        return Light(position=(*rng.uniform(-2, 2, 2), float(rng.uniform(0.5, 3)), 1.0),
                     constant_attenuation=float(rng.uniform(1.0, 3.0)),
                     linear_attenuation=float(rng.uniform(0, 0.5)), quadratic_attenuation=float(rng.uniform(0, 0.3)),
                     modelview=EYE, **common)
    direction = (*rng.uniform(-0.3, 0.3, 2), -1.0)
    position = (0.0, 0.0, 3.0, 1.0) if kind == "spot" else (*rng.uniform(-0.3, 0.3, 2), 1.0, 0.0)
    return Light(position=position, spot_direction=direction, spot_cutoff=float(rng.uniform(40, 90)),
                 spot_exponent=float(rng.uniform(0, 8)), modelview=EYE, **common)


def _zero_shininess_attenuated_scenes(seed: int) -> list[Scene]:
    rng = np.random.default_rng(seed)
    out = []
    for k in range(9):
        n = 8
        normals = _unit_rows(rng, n) * rng.uniform(0.3, 3.0, (n, 1))
        normals[:, 2] = np.abs(normals[:, 2])
        front = Material(ambient=_rgb(rng, 0, 0.3), diffuse=_rgb(rng, 0, 0.5), specular=_rgb(rng, 0.05, 0.4))
        out.append(Scene(lights=(_attenuated_light(rng, ("positional", "spot", "directional spot")[k % 3]),),
                         material=Materials(front, Material()), modelview=EYE, primitive="points",
                         light_model=LightModel(color_control=("single", "separate_specular")[k % 2]),
                         vertices=_points(rng, n, normals)))
    return out


@pytest.mark.parametrize("seed", [1, 11])
def test_attenuated_zero_shininess_model_matches_mesa(mesa, seed: int) -> None:
    scenes = _zero_shininess_attenuated_scenes(seed)
    _assert_model_matches(_judge(mesa, "point", scenes, ("attenuated_zero_shininess_lit",)), "point", 6)


def test_attenuated_zero_shininess_back_face_matches_mesa(mesa) -> None:
    """The back face (two-sided, both shininesses 0) through feedback: clockwise triangles face away."""
    scenes = []
    for s in _zero_shininess_attenuated_scenes(2)[:6]:
        v = s.vertices
        pos = v.position[:6].copy()
        pos[1::3, :2], pos[2::3, :2] = pos[0::3, :2] + UP, pos[0::3, :2] + RIGHT  # clockwise
        normals = -v.normal[:6]  # the back face lights with -n
        scenes.append(replace(s, primitive="triangles", light_model=LightModel(two_side=True),
                              material=Materials(s.material.front, s.material.front),
                              vertices=Vertices(pos, normals, v.color[:6])))
    _assert_model_matches(_judge(mesa, "feedback", scenes, ("attenuated_zero_shininess_lit",)), "feedback", 4)


def test_attenuated_zero_shininess_overflow_matches_mesa(mesa) -> None:
    """Where d^d overflows float32 (d = n.VP above about 26.9) the colour is white: inf, or 0 * inf = NaN,
    clamped to 1, whatever the specular colour and the attenuation. Below it, d^d is large but finite."""
    light = Light(ambient=(0, 0, 0, 1), diffuse=(0, 0, 0, 1), specular=(1, 1, 1, 1), position=(0, 0, 2, 1),
                  constant_attenuation=100.0, modelview=EYE)
    outside = replace(light, position=(0, 0, 3, 1), spot_direction=(0, 1, 0), spot_cutoff=10.0)  # att = 0
    normals = [[0, 0, 20], [0, 0, 24], [0, 0, 30], [0, 0, 60], [0, 0, 357]]
    scenes = []
    for li in (light, outside):
        for spec in ((0.25, 0, 0, 1), (0, 0, 0, 1)):
            scenes.append(Scene(lights=(li,), light_model=LightModel(ambient=(0, 0, 0, 1)), modelview=EYE,
                                material=Materials(Material(ambient=(0, 0, 0, 1), diffuse=(0, 0, 0, 1),
                                                            specular=spec)),
                                primitive="points", vertices=Vertices([[0, 0, 0, 1]] * 5, normals)))
    results = _judge(mesa, "point", scenes, ("attenuated_zero_shininess_lit",))
    for r, model, _ in results:
        assert model.status == Status.PASS, model.as_dict()
        np.testing.assert_array_equal(r.colors[2:, :3], 1.0)  # overflowed: white
    red_lit = results[0][0].colors
    np.testing.assert_allclose(red_lit[:2, :3], [[1, 0, 0]] * 2)  # finite: the red channel saturates, no more
    np.testing.assert_allclose(results[1][0].colors[:2, :3], 0.0)  # black specular, finite d^d: black
    assert all(gl.status == Status.FAIL for _, _, gl in results)
    s = shade(scenes[1], error_model=GL_SPEC, variant=shading_variant(("attenuated_zero_shininess_lit",)))
    assert np.all(np.isinf(s.front.primary_unclamped[2:, :3])) and not s.flags["lit_overflow"].any()


def test_attenuated_zero_shininess_overflow_of_a_negative_specular_colour_is_black(mesa) -> None:
    """A channel whose specular product is negative overflows to -inf, clamped to 0, not to white (found by the
    calibrate profile's hard regions: green 0 where the model said 1)."""
    light = Light(position=(0, 0, 0, 1), constant_attenuation=0.0, quadratic_attenuation=0.0009336652001366019)
    scene = Scene(lights=(light,), material=Materials(Material(specular=(0.5, -0.0275, 1.0, 0.27))),
                  primitive="points", vertices=Vertices([[-341.4, -232.3, -127.75, 1], [-80.1, -3.2, 264.0, 1]],
                                                        [[341.4, 232.3, 127.75], [80.1, 3.2, -264.0]]))
    for probe in ("feedback", "point"):
        ((r, model, gl),) = _judge(mesa, probe, [scene], ("attenuated_zero_shininess_lit",))
        np.testing.assert_array_equal(r.colors[:, :3], [[1, 0, 1]] * 2)  # Mesa: green clamped from -inf to 0
        assert model.status == Status.PASS and gl.status == Status.FAIL, model.as_dict()


def test_attenuated_zero_shininess_overflow_with_separate_specular_whitens_the_secondary(mesa) -> None:
    light = Light(ambient=(0.3, 0.2, 0.1, 1), diffuse=(0, 0, 0, 1), position=(0, 0, 2, 1), constant_attenuation=2.0,
                  modelview=EYE)
    black = Material(ambient=(1, 1, 1, 1), diffuse=(0, 0, 0, 1), specular=(0, 0, 0, 1))
    scene = Scene(lights=(light,), light_model=LightModel(ambient=(0, 0, 0, 1), color_control="separate_specular"),
                  material=Materials(black), modelview=EYE, primitive="points",
                  vertices=Vertices([[0, 0, 0, 1]] * 3, [[0, 0, 0.5], [0, 0, 20], [0, 0, 30]]))
    for probe, white in (("point", [1.15, 1.1, 1.05]), ("feedback", [0.15, 0.1, 0.05])):  # feedback: c_pri only
        ((r, model, gl),) = _judge(mesa, probe, [scene], ("attenuated_zero_shininess_lit",))
        assert model.status == Status.PASS and gl.status == (Status.FAIL if probe == "point" else Status.PASS)
        np.testing.assert_allclose(r.colors[:, :3], [[0.15, 0.1, 0.05]] * 2 + [white], atol=1e-6)


def test_attenuated_zero_shininess_near_the_overflow_is_ambiguous() -> None:
    """d^d crosses float32's largest value at d ln d = 128 ln 2: within the error bound, both sides are allowed."""
    d = 26.87
    for _ in range(60):  # Newton on d ln d = 128 ln 2
        d -= (d * np.log(d) - 128 * np.log(2)) / (np.log(d) + 1)
    light = Light(ambient=(0, 0, 0, 1), diffuse=(0, 0, 0, 1), position=(0, 0, 1, 0), spot_cutoff=90.0)
    scene = Scene(lights=(light,), material=Materials(Material(ambient=(0, 0, 0, 1), diffuse=(0, 0, 0, 1))),
                  light_model=LightModel(ambient=(0, 0, 0, 1)), primitive="points",
                  vertices=Vertices([[0, 0, 0, 1]] * 3, [[0, 0, d * 0.999], [0, 0, d], [0, 0, d * 1.001]]))
    s = shade(scene, error_model=GL_SPEC, variant=shading_variant(("attenuated_zero_shininess_lit",)))
    assert s.flags["lit_overflow"].tolist() == [False, True, False]
    assert s.front.primary[0, :3].tolist() == [0.0] * 3 and s.front.primary[2, :3].tolist() == [1.0] * 3
    assert s.front.primary_lo[1, :3].tolist() == [0.0] * 3 and s.front.primary_hi[1, :3].tolist() == [1.0] * 3


def test_attenuated_zero_shininess_bounds_hold_and_its_gate_is_gl_s() -> None:
    """The new term d^d carries a propagated bound: under FLOAT64 it contains the exact value (mpmath, 50 digits,
    from the same float32 inputs); under GL_SPEC it is wider than GL's for the factor 1, by d^d's sensitivity.
    At n.VP = 0 the term jumps from 1 (d^d -> 1 as d -> 0+) to 0: GL's specular_gate flags it, with both sides
    in the envelope."""
    import mpmath

    from oracle.bounds import FLOAT64

    scene = scene_from_json(RECORDED["shininess-0-attenuated-specular"]["scene"])
    normals = np.array([[0, 0, 1], [0, 0.3, 0.2], [0.1, 2.0, 1.5], [0, 0.02, 0.01], [0, 2, -1]], dtype=np.float32)
    scene = scene.with_vertices([[0, 0, 0, 1]] * 5, normals.astype(np.float64))
    model = shade(scene, error_model=FLOAT64, variant=shading_variant(("attenuated_zero_shininess_lit",)))
    mpmath.mp.dps = 50
    to_light = [mpmath.mpf(0), mpmath.mpf(1), mpmath.mpf(2)]  # light (0, 1, -3) - vertex (0, 0, -5) in eye space
    distance = mpmath.sqrt(sum(c * c for c in to_light))
    att = 1 / (1 + distance**2)
    for k, n in enumerate(normals):
        d = sum(mpmath.mpf(float(a)) * b for a, b in zip(n, to_light, strict=True)) / distance
        exact = float(mpmath.mpf(float(np.float32(0.25))) * att * d**d) if d > 0 else 0.0
        assert abs(model.front.primary_unclamped[k, 0] - exact) <= model.front.primary_error[k, 0], k
    assert np.all(model.front.primary_error[:4, 0] > 0)
    tracked = shade(scene, error_model=GL_SPEC, variant=shading_variant(("attenuated_zero_shininess_lit",))).front
    gl = shade(scene, error_model=GL_SPEC).front  # GL's own, for the factor 1 instead
    relative = tracked.primary_error[:4, 0] / tracked.primary[:4, 0]
    gl_relative = gl.primary_error[:4, 0] / gl.primary[:4, 0]
    assert np.all(relative > gl_relative) and np.all(relative < 10 * gl_relative)
    grazing = scene.with_vertices([[0, 0, 0, 1]], [[0.0, 2.0, -1.0]])  # n.VP = 0
    s = shade(grazing, error_model=GL_SPEC, variant=shading_variant(("attenuated_zero_shininess_lit",)))
    assert s.flags["specular_gate"].tolist() == [True]
    # the side where the term is on, widened by its own bound (the envelope holds every value either side allows)
    assert s.front.primary_lo[0, 0] == 0.0 and 0.25 / 6 <= s.front.primary_hi[0, 0] <= 0.25 / 6 * (1 + 1e-3)


def _w_scenes(seed: int) -> list[Scene]:
    rng = np.random.default_rng(seed)
    out = []
    for k in range(9):
        n = 8
        normals = _unit_rows(rng, n)
        normals[:, 2] = np.abs(normals[:, 2]) + 0.2
        light = _attenuated_light(rng, ("positional", "spot", "positional")[k % 3])
        if k % 3 == 2:
            light = replace(light, constant_attenuation=1.0, linear_attenuation=0.0, quadratic_attenuation=0.0)
        out.append(Scene(lights=(light,), modelview=EYE, primitive="points",
                         light_model=LightModel(local_viewer=bool(k % 2)),
                         material=Materials(Material(specular=_rgb(rng, 0.2, 0.8),
                                                     shininess=float(rng.uniform(1, 30)))),
                         vertices=_points(rng, n, normals, rng.uniform(0.3, 3.0, n) * rng.choice([-1, 1], n))))
    return out


@pytest.mark.parametrize("seed", [3, 13])
def test_eye_w_undivided_model_matches_mesa(mesa, seed: int) -> None:
    _assert_model_matches(_judge(mesa, "point", _w_scenes(seed), ("eye_w_undivided",)), "point", 7)


def test_eye_w_undivided_with_a_directional_light_and_negative_w(mesa) -> None:
    """A directional light under the local viewer: only VPe = -V / |V| sees w, and only its sign: the highlight
    of a vertex with w < 0 is seen from the opposite side (the point probe draws w < 0 too)."""
    light = Light(position=(0.3, 0.2, 1, 0), specular=(1, 1, 1, 1))
    scene = Scene(lights=(light,), light_model=LightModel(local_viewer=True), modelview=EYE,
                  material=Materials(Material(specular=(0.8, 0.8, 0.8, 1), shininess=20)), primitive="points",
                  vertices=Vertices([[0.2, 0.1, 0, 1], [0.4, 0.2, 0, 2], [-0.4, -0.2, 0, -2], [-0.1, -0.1, 0, -0.5]],
                                    [[0.1, 0.1, 1]] * 4))
    ((_, model, gl),) = _judge(mesa, "point", [scene], ("eye_w_undivided",))
    assert model.status == Status.PASS and gl.status == Status.FAIL
    assert [m.vertex for m in gl.mismatches] == [2, 3]


def _color_material_scenes(seed: int) -> list[Scene]:
    """0 to 4 colour-material stages over random faces and modes, with or without an earlier glMaterial call (of
    a random colour property), some with white vertex colours (no colour array), under a light whose ambient,
    diffuse and specular all reach the colour (emission adds itself)."""
    rng = np.random.default_rng(seed)
    faces = ("front", "back", "front_and_back")
    modes = ("emission", "ambient", "diffuse", "specular", "ambient_and_diffuse")
    out = []
    for k in range(20):
        stages = tuple(ColorMaterialStage(str(rng.choice(faces)), str(rng.choice(modes)), _rgb(rng))
                       for _ in range(k % 5))
        final = (str(rng.choice(faces)), str(rng.choice(modes)))
        front = replace(Material(), **{str(rng.choice(modes[:4])): _rgb(rng)}) if k % 2 else Material()
        n = 4
        normals = _unit_rows(rng, n)
        normals[:, 2] = np.abs(normals[:, 2]) + 0.5
        vertices = _points(rng, n, normals)
        if not stages and k % 2:
            vertices = Vertices(vertices.position, vertices.normal)  # white: no colour array is sent
        light = Light(ambient=(0.4, 0.4, 0.4, 1), diffuse=(0.5, 0.5, 0.5, 1), specular=(0.6, 0.6, 0.6, 1),
                      position=(0.2, 0.3, 1.0, 0.0))
        out.append(Scene(lights=(light,), material=Materials(front, Material()), primitive="points",
                         light_model=LightModel(two_side=bool(k % 3 == 0), ambient=(0.1, 0.1, 0.1, 1)),
                         color_material=ColorMaterial(True, final[0], final[1], stages), vertices=vertices))
    return out


@pytest.mark.parametrize("seed", [4, 14])
def test_color_material_model_matches_mesa(mesa, seed: int) -> None:
    scenes = _color_material_scenes(seed)
    results = _judge(mesa, "point", scenes, ("color_material_switch_alternates",))
    _assert_model_matches(results, "point", 6)
    for scene, (r, _, _) in zip(scenes, results, strict=True):  # glGetMaterialfv returns the model's material
        for face in FACES:
            held = held_material(scene, face)
            for prop in ("emission", "ambient", "diffuse", "specular"):
                np.testing.assert_array_equal(np.float32(r.state["material"][face][prop]),
                                              np.float32(getattr(held, prop)),
                                              err_msg=f"{face} {prop}: {scene.color_material}, {scene.material}")


def test_glmaterial_before_enabling_color_material_wins_without_vertex_colours(mesa) -> None:
    """glMaterial(GL_FRONT, GL_DIFFUSE), then glEnable(GL_COLOR_MATERIAL) tracking it: the enable copies the current
    colour (white) into the diffuse, then the next full flush copies the still buffered glMaterial value over it.
    With white vertex colours litmus sends no colour array and Mesa lights with that value; with a colour array
    it lights with the colours, as GL does."""
    plain = Scene(lights=(Light(position=(0, 0, 1, 0)),), material=Materials(Material(diffuse=(0.9, 0.1, 0.2, 0.5))),
                  color_material=ColorMaterial(True, "front", "diffuse"), primitive="points",
                  vertices=Vertices([[0, 0, 0, 1]] * 2))
    coloured = plain.with_vertices(plain.vertices.position, plain.vertices.normal, [[0.3, 0.6, 0.9, 1]] * 2)
    (white, model, gl), (_, coloured_model, coloured_gl) = _judge(mesa, "point", [plain, coloured],
                                                                  ("color_material_switch_alternates",))
    assert model.status == Status.PASS and gl.status == Status.FAIL
    np.testing.assert_allclose(white.colors, [[0.94, 0.14, 0.24, 0.5]] * 2, atol=1e-6)
    assert coloured_model.status == coloured_gl.status == Status.PASS
    assert white.state["material"]["front"]["diffuse"] == pytest.approx([0.9, 0.1, 0.2, 0.5])
    assert held_material(plain, "front").diffuse == \
        pytest.approx((0.9, 0.1, 0.2, 0.5))


def test_color_material_switch_after_a_glmaterial_call_is_right_on_mesa_and_in_the_model(mesa) -> None:
    """A glMaterial call before the stages leaves a flush pending: the first switch then keeps the colour."""
    base = scene_from_json(RECORDED["color-material-switch-drops-color"]["scene"])
    scene = replace(base, material=Materials(Material(specular=(0.5, 0.5, 0.5, 1)), Material()))
    ((_, model, gl),) = _judge(mesa, "point", [scene], ("color_material_switch_alternates",))
    assert model.status == Status.PASS and gl.status == Status.PASS
    assert held_material(scene, "front").diffuse == \
        (1.0, 0.0, 0.0, 1.0)


def _wedge_normals(rng: np.random.Generator, to_light: np.ndarray, half: np.ndarray) -> np.ndarray:
    """Unit normals with n.VP > 0 >= n.h, where GL's 0^0 = 1 and LIT's pow(0, 0) = 0 differ, or random ones."""
    c = np.sum(to_light * half, axis=1, keepdims=True)
    t = rng.uniform(0.05, 0.9, (len(c), 1)) * (1.0 / np.maximum(c, 1e-3) ** 2 - 1.0)
    n = to_light - (1.0 + t) * c * half  # n.h = -t c <= 0, n.VP = 1 - (1 + t) c^2 > 0
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    random = _unit_rows(rng, len(n))
    return np.where(rng.uniform(size=(len(n), 1)) < 0.6, n, random)


def _two_sided_zero_shininess_scenes(seed: int, face: str) -> list[Scene]:
    """Two-sided lighting with ``face``'s shininess 0 and the other face's not; most normals in the wedge
    n.VP > 0 >= n.h of that face (the light behind the surface as the eye sees it)."""
    rng = np.random.default_rng(seed)
    out = []
    for k in range(9):
        n = 9
        zero = Material(ambient=_rgb(rng, 0, 0.2), diffuse=_rgb(rng, 0, 0.3), specular=_rgb(rng, 0.3, 0.7))
        shiny = Material(specular=_rgb(rng, 0, 0.5), shininess=float(rng.uniform(1, 64)))
        direction = _unit_rows(rng, 1)[0]
        directional = bool(k % 2)
        local = bool(k % 4 == 1)
        light = Light(position=(*direction, 0.0) if directional else (*(4 * direction), 1.0),
                      specular=_rgb(rng, 0.5, 1), diffuse=_rgb(rng, 0, 0.5), spot_cutoff=180.0 if k % 3 else 90.0,
                      spot_direction=tuple(-direction), modelview=EYE)
        materials = Materials(zero, shiny) if face == "front" else Materials(shiny, zero)
        pos = np.zeros((n, 4))
        pos[:, 3] = 1
        if face == "front":
            pos[:, :2] = rng.uniform(-1, 1, (n, 2))
        else:  # clockwise triangles, back-facing
            corner = rng.uniform(-1, 0.5, (n // 3, 2))
            pos[0::3, :2], pos[1::3, :2], pos[2::3, :2] = corner, corner + UP, corner + RIGHT
        eye = pos[:, :3] + (0.0, 0.0, -5.0)
        to_light = np.tile(direction, (n, 1)) if directional else (4 * direction + (0.0, 0.0, -5.0)) - eye
        to_light /= np.linalg.norm(to_light, axis=1, keepdims=True)
        view = -eye / np.linalg.norm(eye, axis=1, keepdims=True) if local else np.array([0.0, 0.0, 1.0])
        half = to_light + view
        half /= np.linalg.norm(half, axis=1, keepdims=True)
        normals = _wedge_normals(rng, to_light, half) * (1.0 if face == "front" else -1.0)
        vertices = Vertices(pos, normals, np.c_[rng.uniform(0, 1, (n, 3)), np.ones(n)])
        out.append(Scene(lights=(light,), material=materials, light_model=LightModel(two_side=True, local_viewer=local),
                         modelview=EYE, primitive="points" if face == "front" else "triangles", vertices=vertices))
    return out


@pytest.mark.parametrize("seed", [5, 15])
@pytest.mark.parametrize("face", FACES)
def test_zero_shininess_lit_pow_models_match_mesa(mesa, face: str, seed: int) -> None:
    scenes = _two_sided_zero_shininess_scenes(seed, face)
    probe = "point" if face == "front" else "feedback"
    _assert_model_matches(_judge(mesa, probe, scenes, (f"zero_shininess_lit_pow_{face}",)), probe, 5)


def test_zero_shininess_lit_pow_flags_n_dot_h_zero() -> None:
    """VP = (1, 0, 0) and the infinite viewer: h = (1, 0, 1) / sqrt 2. A normal (1, 0, -1) has n.h = 0 (to
    rounding) with n.VP > 0: flagged, both sides allowed; tilted either way it is not."""
    light = Light(position=(1, 0, 0, 0), diffuse=(0, 0, 0, 1))
    scene = Scene(lights=(light,), light_model=LightModel(two_side=True), primitive="points",
                  material=Materials(Material(specular=(0.5, 0, 0, 1)), Material(shininess=5)),
                  vertices=Vertices([[0, 0, 0, 1]] * 3, [[0.5, 0, -0.5], [0.5, 0, -0.6], [0.5, 0, -0.4]]))
    s = shade(scene, error_model=GL_SPEC, variant=shading_variant(("zero_shininess_lit_pow_front",)))
    assert s.flags["n_dot_h_zero"].tolist() == [True, False, False]
    assert s.front.primary_lo[0, 0] == pytest.approx(0.04) and s.front.primary_hi[0, 0] == pytest.approx(0.54)
    assert s.front.primary[1, 0] == pytest.approx(0.04)  # n.h < 0: pow(0, 0) = 0
    assert s.front.primary[2, 0] == pytest.approx(0.54)  # n.h > 0: 1, as GL
    assert shade(scene).front.primary[:, 0] == pytest.approx([0.54] * 3)


def _back_tracking_scenes(seed: int) -> list[Scene]:
    """Two-sided lighting, colour material on GL_BACK alone, back-facing triangles with per-vertex colours."""
    rng = np.random.default_rng(seed)
    out = []
    for k, mode in enumerate(("ambient", "diffuse", "specular", "ambient_and_diffuse") * 2):
        n = 6
        pos = np.zeros((n, 4))
        pos[:, 3] = 1
        corner = rng.uniform(-1, 0.5, (n // 3, 2))
        pos[0::3, :2], pos[1::3, :2], pos[2::3, :2] = corner, corner + UP, corner + RIGHT
        normals = -_unit_rows(rng, n) * [1, 1, 0.3] - [0, 0, 0.5]  # the back face's normal -n faces the eye
        lights = tuple(Light(index=i, ambient=_rgb(rng, 0, 0.5), diffuse=_rgb(rng, 0, 0.7), specular=_rgb(rng, 0, 0.7),
                             position=(*rng.uniform(-1, 1, 2), 1.0, 0.0)) for i in range(1 + k % 2))
        out.append(Scene(lights=lights, light_model=LightModel(two_side=True, ambient=_rgb(rng, 0, 0.2),
                                                               color_control=("single", "separate_specular")[k // 4]),
                         material=Materials(Material(shininess=8), Material(shininess=4)), modelview=EYE,
                         color_material=ColorMaterial(True, "back", mode), primitive="triangles",
                         vertices=Vertices(pos, normals, np.c_[rng.uniform(0, 1, (n, 3)), np.ones(n)])))
    return out


def test_back_light_product_red_only_model_matches_mesa(mesa) -> None:
    """Red and alpha as GL, green and blue free: ambiguous, never a pass, and a wrong red still fails."""
    scenes = _back_tracking_scenes(6)
    results = _judge(mesa, "feedback", scenes, ("back_light_product_red_only",))
    for scene, (r, model, gl) in zip(scenes, results, strict=True):
        separate_specular = scene.light_model.separate_specular and scene.color_material.mode == "specular"
        if separate_specular:  # the stale product went to c_sec, which feedback does not show
            assert model.status == gl.status == Status.PASS
            continue
        assert model.status == Status.AMBIGUOUS and model.failed == 0, model.as_dict()
        assert gl.status == Status.FAIL
        assert all(m.reason for m in model.mismatches)
        red = replace(r, colors=np.add(r.colors, [0.01, 0, 0, 0]))
        shading = shade(scene, error_model=GL_SPEC, variant=shading_variant(("back_light_product_red_only",)))
        assert judge_vertices(scene, red, shading).status == Status.FAIL


def test_back_light_product_red_only_needs_back_only_tracking_and_vertex_colours(mesa) -> None:
    """GL_FRONT_AND_BACK tracking, emission, and white vertex colours (no colour array) are all right."""
    base = _back_tracking_scenes(7)[1]
    for scene in (replace(base, color_material=ColorMaterial(True, "front_and_back", "diffuse")),
                  replace(base, color_material=ColorMaterial(True, "back", "emission")),
                  base.with_vertices(base.vertices.position, base.vertices.normal)):
        ((_, model, gl),) = _judge(mesa, "feedback", [scene], ("back_light_product_red_only",))
        assert model.status == gl.status == Status.PASS
        assert not shade(scene, error_model=GL_SPEC, variant=shading_variant(("back_light_product_red_only",))).flags[
            "stale_light_product"].any()


# ----------------------------------------------------------------------------------------------------------
# where a cause does not apply, the model is GL's oracle bit for bit


def _lit_shininess(scene: Scene) -> dict[str, float]:
    s32 = float32_scene(scene)
    return {f: effective_material(s32, f).shininess for f in FACES}


def _eye_w_is_one(scene: Scene) -> bool:
    row = matrix(scene.modelview)[3]
    return bool(np.all(row == [0, 0, 0, 1]) and np.all(scene.vertices.position[:, 3] == 1.0))


NOT_APPLYING: dict[str, Callable[[Scene], bool]] = {
    "attenuated_zero_shininess_lit": lambda s: _lit_shininess(s)["front"] != 0.0 or all(
        not li.is_spot and li.attenuation == (1.0, 0.0, 0.0) for li in s.enabled_lights),
    "eye_w_undivided": lambda s: _eye_w_is_one(s) or (not s.light_model.local_viewer and all(
        li.is_directional and np.all(matrix(li.modelview)[3] == [0, 0, 0, 1]) for li in s.enabled_lights)),
    "color_material_switch_alternates": lambda s: not s.color_material.enabled or (
        not s.color_material.history and s.material == Materials()),
    "zero_shininess_lit_pow_front": lambda s: not s.light_model.two_side or _lit_shininess(s)["front"] != 0.0
    or _lit_shininess(s)["back"] == 0.0,
    "zero_shininess_lit_pow_back": lambda s: not s.light_model.two_side or _lit_shininess(s)["back"] != 0.0
    or _lit_shininess(s)["front"] == 0.0,
    "back_light_product_red_only": lambda s: not s.light_model.two_side or not s.color_material.enabled
    or s.color_material.face != "back" or s.color_material.mode == "emission"
    or (not s.color_material.history and bool(np.all(s.vertices.color == 1.0))),
}


def _assert_identical(gl: Shading, model: Shading, label: str, bounds: str = "equal") -> None:
    """Values bit for bit; ``bounds``: "equal" (and flags, envelopes), or "within" (the model's bounds no
    wider, its flags a subset: eye_w_undivided skips the division's rounding, so its bounds are smaller)."""
    for face in FACES:
        for name in OUTPUTS:
            a, b = getattr(gl.face(face), name), getattr(model.face(face), name)
            if name.endswith("_error") and bounds == "within":
                assert np.all(b <= a), (label, face, name)
            elif bounds == "equal" or not name.endswith(("_lo", "_hi")):
                np.testing.assert_array_equal(a, b, err_msg=f"{label} {face}.{name}")
        if gl.face(face).terms is not None:
            for name in ("ambient", "diffuse", "specular", "attenuation", "spot", "n_dot_vp", "n_dot_h"):
                np.testing.assert_array_equal(getattr(gl.face(face).terms, name),
                                              getattr(model.face(face).terms, name), err_msg=f"{label} {name}")
    assert gl.undefined.keys() == model.undefined.keys(), label
    for k in gl.undefined:
        np.testing.assert_array_equal(gl.undefined[k], model.undefined[k])
    for k, mask in model.flags.items():
        if k in gl.flags:
            assert np.array_equal(mask, gl.flags[k]) if bounds == "equal" else not np.any(mask & ~gl.flags[k]), \
                (label, k)
        else:
            assert not mask.any(), (label, k)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(S.scenes())
def test_models_are_gl_where_their_cause_does_not_apply(scene: Scene) -> None:
    quiet = [name for name, not_applying in NOT_APPLYING.items() if not_applying(scene)]
    exact = shade(scene)
    tracked = shade(scene, error_model=GL_SPEC)
    for names in [[name] for name in quiet] + [quiet]:
        _assert_identical(exact, shade(scene, variant=shading_variant(names)), f"{names} exact")
        _assert_identical(tracked, shade(scene, error_model=GL_SPEC, variant=shading_variant(names)),
                          f"{names} GL_SPEC", "within" if "eye_w_undivided" in names else "equal")


@pytest.mark.parametrize("seed", range(3))
def test_models_are_gl_where_their_cause_does_not_apply_on_drawn_scenes(seed: int) -> None:
    """The seeded scenes above with the one change that removes each cause."""
    rng = np.random.default_rng(seed)
    cases = []
    for s in _zero_shininess_attenuated_scenes(seed):
        shiny = replace(s, material=Materials(replace(s.material.front, shininess=float(rng.uniform(1, 9)))))
        cases.append(("attenuated_zero_shininess_lit", shiny))
    for s in _w_scenes(seed):
        cases.append(("eye_w_undivided", s.with_vertices(np.c_[s.vertices.position[:, :3] /
                                                               s.vertices.position[:, 3:], np.ones(len(s.vertices))],
                                                         s.vertices.normal, s.vertices.color)))
    for face in FACES:
        for s in _two_sided_zero_shininess_scenes(seed, face):
            cases.append((f"zero_shininess_lit_pow_{face}", replace(s, light_model=replace(s.light_model,
                                                                                          two_side=False))))
            both_zero = Materials(replace(s.material.front, shininess=0.0), replace(s.material.back, shininess=0.0))
            cases.append((f"zero_shininess_lit_pow_{face}", replace(s, material=both_zero)))
    for name, scene in cases:
        _assert_identical(shade(scene), shade(scene, variant=shading_variant((name,))), name)
        _assert_identical(shade(scene, error_model=GL_SPEC),
                          shade(scene, error_model=GL_SPEC, variant=shading_variant((name,))), name,
                          "within" if name == "eye_w_undivided" else "equal")


def test_all_models_together_still_each_explain_their_own_scene(mesa) -> None:
    """The five at once (float64 and float32) on the recorded scenes: each cause is another's absence."""
    everything = tuple(DEVIATIONS)
    for name in MODEL_OF:
        scene = scene_from_json(RECORDED[name]["scene"])
        (r,) = run_probe(mesa, RECORDED[name]["probes"][0], [scene])
        model = shade(scene, error_model=GL_SPEC, variant=shading_variant(everything))
        assert judge_vertices(scene, r, model).status == Status.PASS, name
        f64 = shade(scene, variant=shading_variant(everything))
        f32 = shade(scene, variant=shading_variant(everything), dtype=np.float32)
        for face in FACES:
            np.testing.assert_allclose(f32.face(face).primary, f64.face(face).primary, atol=1e-5)
