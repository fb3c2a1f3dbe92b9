"""The judge's rules: tolerance = floor + the oracle's GL error bound; ambiguity only inside the envelope;
statuses ordered so that a regression is old < new."""

from __future__ import annotations

import numpy as np

from conformance.backends.base import ProbeResult
from conformance.verdict.scene import FLOOR, Status, judge_vertices, oracle_shading
from oracle.examples import translation
from oracle.scene import Light, LightModel, Material, Materials, Scene, Vertices

VIEW = translation(0.0, 0.0, -5.0)


def point_result(colors: np.ndarray) -> ProbeResult:
    return ProbeResult(status="ok", probe="point", colors=np.asarray(colors, dtype=np.float64))


def test_statuses_are_ordered_like_piglit() -> None:
    assert Status.PASS < Status.AMBIGUOUS < Status.FAIL < Status.GL_ERROR < Status.TIMEOUT < Status.CRASH
    assert Status.from_label("gl-error") is Status.GL_ERROR and Status.GL_ERROR.label == "gl-error"


def test_tolerance_is_floor_plus_bound_and_fails_just_outside() -> None:
    scene = Scene(lights=(Light(position=(0.3, 0.4, 1.0, 0.0)),), primitive="points", modelview=VIEW,
                  material=Materials(*(Material(specular=(1, 1, 1, 1), shininess=128.0),) * 2),
                  vertices=Vertices([(0.0, 0.0, 0.0, 1.0), (0.2, 0.1, 0.0, 1.0)], [(0, 0, 1), (0.1, 0.2, 0.97)]))
    shading = oracle_shading(scene)
    expected = shading.front.primary + np.concatenate([shading.front.secondary[:, :3], np.zeros((2, 1))], axis=1)
    tol = FLOOR + shading.front.primary_error + shading.front.secondary_error
    assert judge_vertices(scene, point_result(expected + 0.9 * tol), shading).status == Status.PASS
    outside = judge_vertices(scene, point_result(expected - 1.1 * tol), shading)
    assert outside.status == Status.FAIL and 1.05 < outside.worst_ratio < 1.15
    # shininess 128 deserves a wider tolerance than shininess 1 at the same geometry
    dull = Scene(**{**vars(scene), "material": Materials(*(Material(specular=(1, 1, 1, 1), shininess=1.0),) * 2)})
    assert oracle_shading(dull).front.primary_error[1, 0] < shading.front.primary_error[1, 0]


def test_spot_edge_is_ambiguous_only_inside_the_envelope() -> None:
    cutoff = 45.0
    r = 2.0 * np.tan(np.radians(cutoff))  # exactly on the cone's edge
    scene = Scene(lights=(Light(position=(0.0, 0.0, 2.0, 1.0), spot_cutoff=cutoff, modelview=VIEW),),
                  primitive="points", modelview=VIEW, vertices=Vertices([(float(np.float32(r)), 0.0, 0.0, 1.0)]))
    shading = oracle_shading(scene)
    assert shading.flags["spot_edge"][0]
    lit, unlit = shading.front.primary_hi[0], shading.front.primary_lo[0]
    assert lit[0] > unlit[0] + 0.1
    for either_side in (lit, unlit):
        assert judge_vertices(scene, point_result([either_side]), shading).status <= Status.AMBIGUOUS
    beyond = lit.copy()
    beyond[0] += 0.2
    assert judge_vertices(scene, point_result([beyond]), shading).status == Status.FAIL


def test_nan_and_wrong_shape_fail() -> None:
    scene = Scene(lights=(Light(),), primitive="points", vertices=Vertices([(0.0, 0.0, 0.0, 1.0)]))
    assert judge_vertices(scene, point_result([[np.nan, 0, 0, 1]])).status == Status.FAIL
    assert judge_vertices(scene, point_result(np.zeros((2, 4)))).status == Status.FAIL


def test_probe_failures_become_verdicts() -> None:
    scene = Scene(lights=(Light(),), primitive="points", vertices=Vertices([(0.0, 0.0, 0.0, 1.0)]))
    for status, verdict in (("crash", Status.CRASH), ("timeout", Status.TIMEOUT), ("gl-error", Status.GL_ERROR)):
        j = judge_vertices(scene, ProbeResult(status=status, probe="feedback", detail="SIGSEGV"))
        assert j.status == verdict and j.detail == "SIGSEGV"


def test_a_vertex_whose_tolerance_admits_every_colour_is_ambiguous_not_a_pass() -> None:
    # a half vector of length ~1e-7 (light opposite the eye, seen from the vertex): h's direction, and with it
    # the specular term, is not determined by inputs known to 1e-5, so the bound exceeds the colour range
    scene = Scene(lights=(Light(position=(1e-7, 0.0, -2.0, 1.0), diffuse=(0.0, 0.0, 0.0, 1.0)),),
                  light_model=LightModel(local_viewer=True), primitive="points",
                  material=Materials(*(Material(specular=(1, 1, 1, 1), shininess=8.0),) * 2),
                  vertices=Vertices([(0.0, 0.0, -1.0, 1.0), (0.5, 0.0, -1.0, 1.0)],
                                    [(0.6, 0.0, -0.8), (-0.6, 0.0, -0.8)]))
    shading = oracle_shading(scene)
    assert shading.front.primary_error[0, 0] >= 1.0 > shading.front.primary_error[1, 0]
    observed = shading.front.primary.copy()
    judgement = judge_vertices(scene, point_result(observed), shading)
    assert judgement.status == Status.AMBIGUOUS and judgement.ambiguous == 1 and judgement.failed == 0
    assert [m.vertex for m in judgement.mismatches] == [0] and "ill-conditioned" in judgement.mismatches[0].reason
    observed[1, 0] += 0.5  # the well-conditioned vertex is still judged
    assert judge_vertices(scene, point_result(observed), shading).status == Status.FAIL


def test_envelope_carries_the_other_sides_own_bound_at_a_spot_cone_edge() -> None:
    """A vertex 3e-10 outside a 1.9-degree cone with spot exponent 128 (found by the calibrate profile): GL may
    put it inside, where the exponent amplifies every error 128-fold, so the envelope's inside value must carry
    that side's bound, not only the outside's. llvmpipe's inside value is then ambiguous, not a failure."""
    from conformance.backends import open_backend, run_probe
    from oracle.scene_json import scene_from_json

    scene = scene_from_json({
        "lights": [{"position": [-1.4514769315719604, -4.7738412504266706e-33, 0.5809860825538635, 1.0],
                    "spot_direction": [0.32222095131874084, -0.9445590972900391, 0.06310112029314041],
                    "spot_exponent": 128.0, "spot_cutoff": 1.899999976158142}],
        "light_model": {"local_viewer": True, "two_side": True, "color_control": "separate_specular"},
        "material": {"front": {"specular": [1.0, 1.0, 1.0, 1.0], "shininess": 8.0}}, "primitive": "points",
        "vertices": {"position": [[-1.131482481956482, -1.0497725009918213, 0.6556934118270874, 1.0]],
                     "normal": [[-0.3199944496154785, 1.0497725009918213, -0.07470732927322388]]}})
    shading = oracle_shading(scene)
    assert shading.flags["spot_edge"][0]
    with open_backend("osmesa-llvmpipe") as gl:
        for probe in ("feedback", "point"):
            result = run_probe(gl, probe, [scene])[0]
            assert result.colors[0, 0] > 0.5  # llvmpipe lights it as inside the cone
            assert judge_vertices(scene, result, shading).status == Status.AMBIGUOUS
