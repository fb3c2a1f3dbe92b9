"""The judge's rules: tolerance = floor + the oracle's GL error bound; ambiguity only inside the envelope;
statuses ordered so that a regression is old < new."""

from __future__ import annotations

import numpy as np

from conformance.backends.base import ProbeResult
from conformance.judge import FLOOR, Status, judge_vertices, oracle_shading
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
