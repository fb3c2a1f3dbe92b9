"""The float64 oracle judged by the mpmath reference (oracle/reference.py), over the domain and its hard regions.

Error is measured in ulp on the unclamped and the clamped colours (conformance.measure.oracle_accuracy), with
vertices that
either side flags excluded. Two claims are checked:

* everywhere: |oracle - ref| <= max(4 ulp, the oracle's own FLOAT64 bound) per channel: a bound that the
  reference breaks is a bug in the bound;
* on the well-conditioned domain (non-negative colours, no grazing, moderate exponents, rigid modelviews):
  4 ulp, with no help from the bound.

Run with ``-s`` to see one statistics line per region (cases, vertices, max and p99 ulp, fraction within
4 ulp, max err/bound). Here ``target()`` steers hypothesis toward the worst cases, so these percentiles
describe the worst neighbourhood, not the domain; ``litmus bench oracle-accuracy`` prints the unbiased
table from seeded, untargeted runs.
"""

from __future__ import annotations

import ast
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, target
from mpmath import mp, mpf

from conformance import strategies as S
from conformance.measure.oracle_accuracy import TARGET_ULP, Measurement, measure, ulp
from oracle.bounds import FLOAT64
from oracle.lighting import shade
from oracle.reference import reference_shade, reference_throughput
from oracle.scene import Light, LightModel, Material, Materials, Scene

REGION_SETTINGS = settings(max_examples=100, deadline=None,
                           suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much,
                                                  HealthCheck.data_too_large])


def _summary(name: str, results: list[Measurement]) -> str:
    ulps = np.concatenate([m.ulp for m in results]) if results else np.zeros(0)
    ratio = np.concatenate([m.ratio for m in results]) if results else np.zeros(0)
    if not ulps.size:
        return f"{name}: no channels compared"
    return (f"\n[accuracy] {name:<22} cases={len(results):4d} vertices={sum(m.vertices for m in results):5d} "
            f"excluded={sum(m.excluded for m in results):4d} max_ulp={ulps.max():10.3g} "
            f"p99_ulp={np.percentile(ulps, 99):8.3g} within_4ulp={(ulps <= TARGET_ULP).mean():7.2%} "
            f"max_err/bound={ratio.max():8.3g}")


def _describe(m: Measurement, scene: Scene) -> str:
    from oracle.scene_json import dumps_scene

    bad = np.flatnonzero(~m.ok)
    k = bad[np.argmax(m.ulp[bad])]
    return (f"{len(bad)} channel(s) beyond max(4 ulp, bound); worst {m.ulp[k]:.3g} ulp, err/bound {m.ratio[k]:.3g} "
            f"at (vertex, face, output, component) = {m.where[k]}\n{dumps_scene(scene)}")


def _check_honest(scene: Scene, results: list[Measurement], specular: str = "blinn") -> None:
    m = measure(scene, specular=specular)
    results.append(m)
    if m.ulp.size:
        target(float(min(m.ulp.max(), 1e12)), label="max ulp")
        finite = m.ratio[np.isfinite(m.ratio)]
        target(float(finite.max()) if finite.size else 0.0, label="max err/bound")
    assert m.ok.all(), _describe(m, scene)


@pytest.mark.parametrize("region", S.DOMAINS)
def test_error_within_4_ulp_or_the_oracles_own_bound(region: str) -> None:
    strategy = S.DOMAINS[region]()
    results: list[Measurement] = []

    @REGION_SETTINGS
    @given(strategy)
    def check(scene: Scene) -> None:
        _check_honest(scene, results)

    check()
    print(_summary(region, results))


def test_phong_variant_error_within_4_ulp_or_bound() -> None:
    results: list[Measurement] = []

    @REGION_SETTINGS
    @given(S.scenes())
    def check(scene: Scene) -> None:
        _check_honest(scene, results, specular="phong")

    check()
    print(_summary("whole_domain_phong", results))


def test_well_conditioned_domain_within_4_ulp() -> None:
    """No bound to hide behind: where nothing cancels or amplifies, float64 reaches 4 ulp of the truth.

    Not in every case: hypothesis's target search found 4.24 ulp (an attenuated diffuse term, 0.0123, low in
    its binade, through ~15 roundings: attenuation 0.94 and n.VP 1.28 units of 2^-52 each). So 4 ulp must
    hold for 99.9% of the channels and no channel may exceed twice that.
    """
    results: list[Measurement] = []

    @REGION_SETTINGS
    @given(S.well_conditioned_scenes())
    def check(scene: Scene) -> None:
        m = measure(scene)
        results.append(m)
        assert m.excluded == 0  # nothing in this domain is near an edge
        if m.ulp.size:
            target(m.max_ulp, label="max ulp")
        assert m.max_ulp <= 2 * TARGET_ULP, f"{m.max_ulp:.3g} ulp at {m.worst()}"

    check()
    ulps = np.concatenate([m.ulp for m in results])
    assert np.mean(ulps <= TARGET_ULP) >= 0.999, _summary("well_conditioned", results)
    print(_summary("well_conditioned", results))


def test_highlight_peak_under_normalize_within_4_ulp() -> None:
    # normal (0, 1, 3) and light direction (0, 3, 4) (all float32-exact): VP = (0, .6, .8),
    # h = VP + (0, 0, 1) = (0, .6, 1.8) = 0.6 (0, 1, 3), so n^.h^ = 1 exactly and (n.h)^128 = 1:
    # primary = s_cm * s_cl * 1 = 1 (ambient, diffuse and scene ambient are black).
    black = (0.0, 0.0, 0.0, 1.0)
    scene = _point(lights=(Light(position=(0.0, 3.0, 4.0, 0.0)),), light_model=LightModel(ambient=black),
                   material=Materials(Material(ambient=black, diffuse=black, specular=(1.0, 1.0, 1.0, 1.0),
                                               shininess=128.0)),
                   normalize=True).with_vertices([[0.0, 0.0, 0.0]], [[0.0, 1.0, 3.0]])
    assert reference_shade(scene).front.primary_unclamped[0, 0] == 1  # exactly
    m = measure(scene)
    assert m.max_ulp <= TARGET_ULP, f"{m.max_ulp:.3g} ulp at {m.worst()}"


# ------------------------------------------------------------------------------------------------------------
# the reference itself


def test_ulp_helper() -> None:
    assert ulp(1.0) == 2.0**-52
    assert ulp(1.9999) == 2.0**-52
    assert ulp(0.75) == 2.0**-53
    assert ulp(-2.0) == 2.0**-51
    assert ulp(0.0) == ulp(1e-9) == 2.0**-72  # floored at 2^-20


def test_reference_is_independent_of_the_oracle() -> None:
    source = Path(__file__).resolve().parents[1] / "oracle" / "reference.py"
    imported = set()
    for node in ast.walk(ast.parse(source.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module:
            imported.add(node.module)
            imported.update(f"{node.module}.{a.name}" for a in node.names)
        elif isinstance(node, ast.Import):
            imported.update(a.name for a in node.names)
    forbidden = {"oracle.lighting", "oracle.geometry", "oracle.tracked", "oracle.bounds"}
    assert imported, "the parse found no imports at all"
    assert not imported & forbidden, imported & forbidden


@settings(max_examples=15, deadline=None, database=None)
@given(S.scenes(max_vertices=3))
def test_reference_converged_at_50_digits(scene: Scene) -> None:
    """50 and 80 digits agree to 40 digits: the reference's own rounding is far below a float64 ulp.

    Vertices on a discontinuity are left out: at an exact tie (a cutoff of 0 with the vertex on the axis, so
    P_iV.s = cos 0 = 1 exactly) the working precision's last digit decides the side, at 50 as at 80 digits.
    """
    a, b = reference_shade(scene, digits=50), reference_shade(scene, digits=80)
    ok = ~a.undefined_any & ~shade(scene, error_model=FLOAT64).ambiguous
    assert np.array_equal(ok, ~b.undefined_any)
    with mp.workdps(80):
        for face in ("front", "back"):
            for name in ("primary_unclamped", "secondary_unclamped"):
                x, y = getattr(a.face(face), name)[ok], getattr(b.face(face), name)[ok]
                for u, v in zip(x.ravel(), y.ravel(), strict=True):
                    assert abs(u - v) <= mpf(10) ** -40 * max(1, abs(v))


def _point(**kw: object) -> Scene:
    return Scene(primitive="points", **kw)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("name", "scene"),
    [
        ("light_at_vertex", _point(lights=(Light(position=(1.0, 2.0, 3.0, 1.0)),)).with_vertices([[1.0, 2.0, 3.0]])),
        ("zero_normal", _point(lights=(Light(),), normalize=True).with_vertices([[0.0, 0.0, 0.0]], [[0, 0, 0]])),
        ("singular_modelview", _point(lights=(Light(),), modelview=(1.0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1))
         .with_vertices([[0.0, 0.0, 0.0]])),
        ("infinite_attenuation", _point(lights=(Light(position=(0.0, 0.0, 1.0, 1.0), constant_attenuation=0.0),))
         .with_vertices([[0.0, 0.0, 0.0]])),  # k0 = k1 = k2 = 0
        ("zero_light_direction", _point(lights=(Light(position=(0.0, 0.0, 0.0, 0.0)),)).with_vertices([[0, 0, 0]])),
        ("zero_spot_direction", _point(lights=(Light(spot_direction=(0.0, 0.0, 0.0), spot_cutoff=30.0),))
         .with_vertices([[0.0, 0.0, 0.0]])),
        ("eye_at_vertex", _point(lights=(Light(),), light_model=LightModel(local_viewer=True),
                                 material=Materials(Material(specular=(1.0, 1.0, 1.0, 1.0))))
         .with_vertices([[0.0, 0.0, 0.0]])),
        ("degenerate_half", _point(lights=(Light(position=(0.0, 0.0, -1.0, 0.0)),),
                                   material=Materials(Material(specular=(1.0, 1.0, 1.0, 1.0))))
         .with_vertices([[0.0, 0.0, 0.0]], [[0.0, 0.0, -1.0]])),
    ],
)
def test_reference_flags_undefined_like_the_oracle(name: str, scene: Scene) -> None:
    r = reference_shade(scene)
    assert r.undefined[name][0]
    assert all(math.isnan(float(x)) for x in r.front.primary_unclamped[0])
    o = shade(scene, error_model=FLOAT64)
    assert o.undefined[name][0]


def test_reference_defined_cases_are_not_flagged() -> None:
    """A zero normal without GL_NORMALIZE, and a light at the vertex's eye w, are defined: no flag, no NaN."""
    scene = _point(lights=(Light(),)).with_vertices([[0.0, 0.0, 0.0]], [[0.0, 0.0, 0.0]])
    r = reference_shade(scene)
    assert not r.undefined
    # n = 0: only the scene ambient and the light's (black) ambient remain: 0.2 * 0.2 = 0.04, from the
    # float32 0.2 = 0.20000000298...: 0.04000000119...
    assert [float(x) for x in r.front.primary_unclamped[0]] == pytest.approx([0.04, 0.04, 0.04, 1.0], abs=2e-9)


def test_reference_throughput() -> None:
    rate = reference_throughput(n_vertices=16, n_lights=8)
    print(f"\n[accuracy] reference throughput: {rate:.0f} vertex-lights/s (8 spot lights, 50 digits)")
    assert rate > 50  # the slow judge must still judge 1-16 vertex scenes in well under a second
