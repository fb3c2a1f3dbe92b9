"""The oracle's compiled fast path (oracle/fast.py) against the general path and the mpmath reference.

``shade(scene, terms=False)`` takes the fast path for float64 GL-form scenes without an error model. It must
give the general path's colours to within a few ulp (the same operations in the same order; only exp and
log1p differ: fast.py's written-out fdlibm ones, within 1 ulp, against libm's), the same undefined masks and
flags, and hand every case it does not cover
(an exact discontinuity, an error model, float32, Phong, numba missing) to the general path.
"""

from __future__ import annotations

import math
from unittest.mock import patch

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from mpmath import mpf

from conformance import strategies as S
from conformance.measure.oracle_accuracy import TARGET_ULP, ulp
from conformance.measure.workloads import benchmark_scene
from oracle import fast, tracked
from oracle.bounds import FLOAT64, GL_SPEC
from oracle.float32 import float32_scene
from oracle.lighting import shade
from oracle.reference import reference_shade
from oracle.scene import ColorMaterial, Light, LightModel, Material, Materials, Scene
from oracle.shading import FACES, Shading

AGREE_ULP = 4  # fast vs general, in ulp of max(|value|, 1), on top of what exp's and log1p's last bits move
OUTPUTS = ("primary", "secondary", "primary_unclamped", "secondary_unclamped", "primary_error",
           "secondary_error", "primary_lo", "primary_hi", "secondary_lo", "secondary_hi")
FAST_SETTINGS = settings(max_examples=20, deadline=None, database=None,
                         suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much,
                                                HealthCheck.data_too_large])


def _nudged(fn, direction: float):
    """fn's result moved one ulp towards direction (the tracked module's wrappers take it unchanged)."""
    return lambda a: np.nextafter(fn(a), direction)


def _last_bit_sensitivity(scene: Scene) -> list[Shading]:
    """How far the general path's outputs move when its exp and log1p each move by one ulp.

    fast.py's exp and log1p are fdlibm's and the general path's are numpy's; the two agree within 1 ulp
    (test_fdlibm_functions_are_within_one_ulp_of_numpys). Through (n.h)^s = exp(s (log|n| + log1p(..)))
    one ulp of log1p becomes s ulps of the exponent, so the paths may differ by far more than 4 ulp of the
    colour where s is large; this measures that amount instead of assuming it. Both nudged the same way is
    the worst case: exp and the power are increasing in log1p's result.
    """
    moved = []
    for direction in (math.inf, -math.inf):
        with patch.object(tracked, "exp", lambda x, d=direction: tracked._monotone(_nudged(np.exp, d), x)), \
                patch.object(tracked, "log1p",
                             lambda x, d=direction: tracked._monotone(_nudged(np.log1p, d), x, lo=-1.0)):
            moved.append(shade(scene))
    return moved


def _assert_same_shading(a: Shading, b: Shading, label: str = "", moved: list[Shading] | None = None) -> None:
    """Colours within AGREE_ULP plus b's last-bit sensitivity, flags and undefined masks identical."""
    for face in FACES:
        for name in OUTPUTS:
            x, y = getattr(a.face(face), name), getattr(b.face(face), name)
            assert x.shape == y.shape, (label, face, name)
            both_nan = np.isnan(x) & np.isnan(y)
            same_inf = np.isinf(x) & (x == y)
            with np.errstate(invalid="ignore"):
                tol = AGREE_ULP * np.spacing(np.maximum(np.maximum(np.abs(x), np.abs(y)), 1.0))
                for m in moved or ():
                    shift = np.abs(getattr(m.face(face), name) - y)
                    tol = tol + np.where(np.isfinite(shift), shift, 0.0)
                ok = both_nan | same_inf | (np.abs(x - y) <= tol)
            assert ok.all(), f"{label} {face}.{name}: worst |diff| {np.nanmax(np.abs(x - y)[~ok]):.3g} at " \
                             f"{np.argwhere(~ok)[:3].tolist()}"
    assert a.light_indices == b.light_indices
    assert a.flags.keys() == b.flags.keys()
    for k in a.flags:
        assert np.array_equal(a.flags[k], b.flags[k]), (label, k)
    assert a.undefined.keys() == b.undefined.keys(), (label, sorted(a.undefined), sorted(b.undefined))
    for k in a.undefined:
        assert np.array_equal(a.undefined[k], b.undefined[k]), (label, k)


def _compare(scene: Scene, used: list[bool]) -> None:
    quick, general = shade(scene, terms=False), shade(scene)
    took_fast = quick.front.terms is None
    used.append(took_fast)
    if scene.lighting and took_fast:
        assert fast.shade_fast(float32_scene(scene)) is not None
    _assert_same_shading(quick, general, moved=_last_bit_sensitivity(scene))


def test_fdlibm_functions_are_within_one_ulp_of_numpys() -> None:
    """The premise of the allowance above, over the arguments the kernel gives them."""
    rng = np.random.default_rng(7)
    x = np.r_[rng.uniform(-1.0, 0.0, 4000), -rng.uniform(0.0, 1.0, 2000) ** 8, -np.logspace(-300, -0.01, 500)]
    y = np.r_[rng.uniform(-745.0, 709.0, 4000), rng.uniform(-40.0, 40.0, 2000)]
    ours = np.array([fast._log1p(v) for v in x]), np.array([fast._exp(v) for v in y])
    theirs = np.log1p(x), np.exp(y)
    for name, o, t in zip(("log1p", "exp"), ours, theirs, strict=True):
        apart = np.abs(o - t) / np.spacing(np.maximum(np.abs(t), np.finfo(np.float64).tiny))
        assert apart.max() <= 1.0, f"{name}: {apart.max()} ulp apart"


def test_numba_is_there() -> None:
    """numba is a declared dependency: without it every test below would only exercise the fallback."""
    assert fast.available(), "numba is not importable (or LITMUS_ORACLE_FAST=0): the fast path is off"


@pytest.mark.parametrize("region", S.DOMAINS)
def test_fast_path_agrees_with_the_general_path(region: str) -> None:
    strategy = S.DOMAINS[region]()
    used: list[bool] = []

    @FAST_SETTINGS
    @given(strategy)
    def check(scene: Scene) -> None:
        _compare(scene, used)

    check()
    # most drawn scenes must really exercise the kernel (ties at exact discontinuities fall back)
    assert sum(used) >= len(used) // 2, f"{region}: the fast path ran on {sum(used)} of {len(used)} scenes"


@FAST_SETTINGS
@given(S.well_conditioned_scenes())
def test_fast_path_agrees_on_the_well_conditioned_domain(scene: Scene) -> None:
    _compare(scene, [])


@pytest.mark.parametrize("region", list(S.REGIONS))
def test_fast_path_against_the_reference_on_hard_regions(region: str) -> None:
    """|fast - mpmath| <= max(4 ulp, the general path's FLOAT64 bound) + the fast/general allowance."""
    compared = []

    @settings(max_examples=5, deadline=None, database=None,
              suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much, HealthCheck.data_too_large])
    @given(S.REGIONS[region]())
    def check(scene: Scene) -> None:
        quick = shade(scene, terms=False)
        bounded = shade(scene, error_model=FLOAT64)
        ref = reference_shade(scene)
        excluded = bounded.ambiguous | bounded.undefined_any | ref.undefined_any
        for face in (FACES if scene.light_model.two_side else ("front",)):
            for name, bound_name in (("primary_unclamped", "primary_error"), ("secondary_unclamped",
                                                                               "secondary_error")):
                q, r, b = getattr(quick.face(face), name), getattr(ref.face(face), name), \
                    getattr(bounded.face(face), bound_name)
                for i in np.flatnonzero(~excluded):
                    for k in range(4):
                        if abs(r[i, k]) > np.finfo(np.float64).max:
                            assert q[i, k] == (math.inf if r[i, k] > 0 else -math.inf)
                            continue
                        err = float(abs(mpf(float(q[i, k])) - r[i, k]))
                        spacing = ulp(float(r[i, k]))
                        allowed = max(TARGET_ULP * spacing, float(b[i, k])) + \
                            AGREE_ULP * float(np.spacing(max(abs(float(q[i, k])), 1.0)))
                        assert err <= allowed, f"{face}.{name}[{i}, {k}]: {err:.3g} > {allowed:.3g}"
                        compared.append(err / spacing)

    check()
    assert compared, f"{region}: no channel compared"


def test_benchmark_scene_and_per_vertex_materials_agree() -> None:
    """Enough vertices for the parallel kernel (the strategies' scenes take the serial one), through every
    branch: two faces, separate specular, colour-material per-vertex colours on both faces, local viewer,
    GL_NORMALIZE."""
    n = fast.PARALLEL_FROM + 1000
    base = benchmark_scene(8, n, seed=3)
    rng = np.random.default_rng(1)
    colors = np.c_[rng.uniform(-0.5, 1.5, (n, 3)), rng.uniform(0, 1, n)]
    variants = {
        "benchmark": base,
        "two-sided, separate, colour material": Scene(
            lights=base.lights, light_model=LightModel(two_side=True, local_viewer=True,
                                                       color_control="separate_specular"),
            material=Materials(Material(specular=(1, 0.5, 0.2, 1), shininess=100.0),
                               Material(specular=(0.3, 0.3, 1, 1), shininess=3.0, emission=(0.1, 0, 0, 1))),
            color_material=ColorMaterial(True, "front_and_back", "specular"), normalize=True, primitive="points",
            vertices=base.vertices.__class__(base.vertices.position, base.vertices.normal * 3.0, colors)),
    }
    for label, scene in variants.items():
        quick = shade(scene, terms=False)
        assert quick.front.terms is None, f"{label}: fell back to the general path"
        _assert_same_shading(quick, shade(scene), label)


def test_results_do_not_depend_on_the_thread_count() -> None:
    import numba

    scene = benchmark_scene(3, fast.PARALLEL_FROM + 1000, seed=2)
    before = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        one = shade(scene, terms=False)
        numba.set_num_threads(before)
        many = shade(scene, terms=False)
    finally:
        numba.set_num_threads(before)
    assert np.array_equal(one.front.primary_unclamped, many.front.primary_unclamped)


def _tie_scenes() -> dict[str, Scene]:
    white = (1.0, 1.0, 1.0, 1.0)
    shiny = Materials(Material(specular=white, shininess=0.0))
    return {
        # n.VP = 0 exactly with shininess 0: the gated specular term is the whole specular colour
        "specular gate": Scene(lights=(Light(position=(0.0, 0.0, 1.0, 0.0)),), material=shiny,
                               primitive="points").with_vertices([[0.0, 0.0, 0.0]], [[1.0, 0.0, 0.0]]),
        # cutoff 90: cos = 0 exactly, and the vertex straight beside the light gives P_iV.s = 0
        "spot edge": Scene(lights=(Light(position=(0.0, 0.0, 0.0, 1.0), spot_direction=(0.0, 0.0, -1.0),
                                         spot_cutoff=90.0),), primitive="points")
        .with_vertices([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0]], [[-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]),
    }


@pytest.mark.parametrize("name", list(_tie_scenes()))
def test_exact_discontinuities_fall_back_to_the_general_path(name: str) -> None:
    scene = _tie_scenes()[name]
    assert fast.shade_fast(float32_scene(scene)) is None
    quick, general = shade(scene, terms=False), shade(scene)
    assert quick.front.terms is not None  # the general path answered
    assert quick.ambiguous.any()  # and flagged the tie, which the fast path cannot
    _assert_same_shading(quick, general)


def test_what_the_fast_path_declines_goes_to_the_general_path() -> None:
    scene = benchmark_scene(2, 50)
    assert shade(scene).front.terms is not None  # default: today's behaviour, with the breakdown
    for kw in ({"error_model": GL_SPEC}, {"dtype": np.float32}, {"specular": "phong"}):
        s = shade(scene, terms=False, **kw)
        assert s.front.terms is not None, kw
        _assert_same_shading(s, shade(scene, **kw), str(kw))
    unlit = Scene(lighting=False, primitive="points").with_vertices([[0.0, 0.0, 0.0]], None, [[0.5, 2.0, -1.0, 1.0]])
    assert np.array_equal(shade(unlit, terms=False).front.primary, [[0.5, 1.0, 0.0, 1.0]])


def test_without_numba_the_general_path_answers(monkeypatch: pytest.MonkeyPatch) -> None:
    scene = benchmark_scene(2, 200)
    monkeypatch.setattr(fast, "numba", None)
    assert not fast.available()
    s = shade(scene, terms=False)
    assert s.front.terms is not None
    _assert_same_shading(s, shade(scene))


def test_fast_results_are_read_only() -> None:
    """Arrays may be shared (primary_lo is primary where nothing is undefined): writing must fail loudly."""
    s = shade(benchmark_scene(1, 10), terms=False)
    assert s.front.terms is None
    with pytest.raises(ValueError):
        s.front.primary[0, 0] = 0.5


def _elementwise(fn):
    """A compiled loop applying one of fast.py's inline math functions to every element."""
    import numba

    @numba.njit(error_model="numpy")
    def apply(xs):
        out = np.empty_like(xs)
        for j in range(xs.shape[0]):
            out[j] = fn(xs[j])
        return out
    return apply


def _worst_ulp(apply, reference, xs: np.ndarray) -> float:
    """The largest |fn(x) - reference(x)| in ulp of the correctly rounded result (mpmath at 40 digits)."""
    import mpmath

    got = apply(xs)
    worst = 0.0
    with mpmath.workdps(40):
        for x, y in zip(xs.tolist(), got.tolist(), strict=True):
            exact = reference(mpf(x))
            rounded = float(exact)
            if rounded == 0.0 or math.isinf(rounded):
                assert y == rounded, (x, y, rounded)
                continue
            worst = max(worst, float(abs(mpf(y) - exact)) / math.ulp(abs(rounded)))
    return worst


def _math_inputs(seed: int) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    delta = np.concatenate([rng.uniform(0.0, 1.0, 3000), 10.0 ** rng.uniform(-300, 0, 3000),
                            1.0 - 10.0 ** rng.uniform(-16, -0.5, 1000), [2.0**-1074, 2.0**-1022, 2.0**-53, 0.5]])
    return {
        # the kernel feeds log1p(-delta), delta = |a - b|^2 / 2 in [0, 1)
        "log1p": np.concatenate([-delta, rng.uniform(-0.3, 0.42, 2000), 10.0 ** rng.uniform(-300, 300, 2000)]),
        # and exp(s (log|n| + log1p(-delta))): mostly large negative, past the underflow to 0
        "exp": np.concatenate([rng.uniform(-760.0, 0.0, 4000), rng.uniform(-1.0, 1.0, 2000),
                               rng.uniform(0.0, 709.7, 1000), 10.0 ** rng.uniform(-320, -1, 500) * -1,
                               [-745.13, -745.14, -708.4, -708.3, 709.78, 709.79]]),
    }


@pytest.mark.parametrize("name", ["exp", "log1p"])
def test_inline_math_is_within_one_ulp(name: str) -> None:
    """fast.py's exp / log1p (written out so that loops vectorise) against mpmath, over what the kernel
    feeds them and their edges (0, tiny, subnormal, near -1, under- and overflow)."""
    import mpmath

    fn, reference = {"exp": (fast._exp, mpmath.exp), "log1p": (fast._log1p, mpmath.log1p)}[name]
    assert _worst_ulp(_elementwise(fn), reference, _math_inputs(7)[name]) <= 1.0


def test_inline_math_special_values() -> None:
    inf, nan = math.inf, math.nan
    cases = {
        fast._exp: [(0.0, 1.0), (-0.0, 1.0), (-inf, 0.0), (inf, inf), (-1e4, 0.0), (1e4, inf), (5e-324, 1.0)],
        fast._log1p: [(0.0, 0.0), (-1.0, -inf), (-2.0, nan), (inf, inf), (-inf, nan), (5e-324, 5e-324),
                      (-1e-310, -1e-310)],
    }
    for fn, pairs in cases.items():
        got = _elementwise(fn)(np.array([x for x, _ in pairs] + [nan]))
        want = np.array([y for _, y in pairs] + [nan])
        assert np.array_equal(got, want, equal_nan=True), (fn, got, want)
    assert math.copysign(1.0, _elementwise(fast._log1p)(np.array([-0.0]))[0]) == -1.0


def test_the_kernels_loops_vectorise() -> None:
    """The point of writing exp / log1p out: a loop over them compiles to 4-wide float64 AVX2 code."""
    import llvmlite.binding as llvm
    import numba

    if "avx2" not in llvm.get_host_cpu_features().flatten():
        pytest.skip("this CPU has no AVX2: the 4-lane claim cannot be checked here")
    apply = _elementwise(numba.njit(inline="always")(lambda x: fast._exp(x * (0.5 + fast._log1p(-x)))))
    apply(np.zeros(8))
    assert "<4 x double>" in apply.inspect_llvm(apply.signatures[0])
