"""Every probe on osmesa-llvmpipe, osmesa-softpipe and egl-llvmpipe, against the oracle at a loose tolerance.

CI installs libosmesa6, libegl1 and libegl-mesa0, so these three backends must run: a test that cannot open
one fails, it is never skipped. (softpipe's feedback mode hangs or crashes on lit polygons: that is tested
in test_worker.py; here softpipe's feedback runs on point scenes, which it handles.)
"""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from conformance.backends import BUILTINS, open_backend
from conformance.backends.base import Backend, ProbeResult
from conformance.backends.probes import (
    feedback_plan,
    front_facing,
    point_layout,
    point_matrices,
    primitives,
    signed_area,
)
from conformance.backends.software.oracle import OracleBackend
from oracle.geometry import eye_light, window_coordinates
from oracle.lighting import shade
from oracle.matrices import matrix
from oracle.scene import ColorMaterial, Light, LightModel, Material, Materials, Scene, Vertices
from tests.load_limits import fresh_worker_limit

TOL = 1e-3
GL_BACKENDS = ["osmesa-llvmpipe", "osmesa-softpipe", "egl-llvmpipe"]
TRANSLATE = (1.0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0.2, -0.1, -3, 1)
ROTATE_Z = (0.0, 1, 0, 0, -1, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1)
PERSPECTIVE = (2.0, 0, 0, 0, 0, 2, 0, 0, 0, 0, -1.2, -1, 0, 0, -2.2, 0)  # puts some vertices outside the volume


def _grid(n: int, z: float = 0.0, seed: int = 0) -> Vertices:
    rng = np.random.default_rng(seed)
    pos = np.c_[rng.uniform(-0.8, 0.8, (n, 2)), np.full(n, z), np.ones(n)]
    normal = rng.normal(size=(n, 3))
    normal[:, 2] = np.abs(normal[:, 2]) + 0.3
    color = np.c_[rng.uniform(0, 1, (n, 3)), np.ones(n)]
    return Vertices(pos, normal, color)


def scenes() -> dict[str, Scene]:
    spec = Materials(Material(specular=(0.9, 0.8, 0.7, 1), shininess=12), Material(diffuse=(0.1, 0.9, 0.2, 1)))
    spot = Light(index=0, position=(0.3, 0.2, 2, 1), spot_direction=(0, 0, -1), spot_cutoff=60, spot_exponent=4,
                 linear_attenuation=0.2, diffuse=(1, 0.9, 0.8, 1))
    two_tris = Vertices([[-0.8, -0.8, 0, 1], [-0.1, -0.8, 0, 1], [-0.8, -0.1, 0, 1],  # CCW: front
                         [0.1, 0.1, 0, 1], [0.1, 0.8, 0, 1], [0.8, 0.1, 0, 1]],  # CW: back
                        [[0, 0, 1]] * 6)
    return {
        "spot_specular": Scene(lights=(spot,), material=spec, vertices=_grid(9, seed=1)),
        "separate_specular": Scene(lights=(Light(index=0, position=(0, 1, 1, 0)),), material=spec,
                                   light_model=LightModel(color_control="separate_specular", local_viewer=True),
                                   vertices=_grid(6, seed=2)),
        "two_sided": Scene(lights=(Light(index=0, position=(0, 0, 1, 0)),), material=spec,
                           light_model=LightModel(two_side=True), vertices=two_tris),
        "color_material": Scene(lights=(Light(index=1, position=(1, 1, 1, 0), diffuse=(1, 1, 1, 1)),),
                                color_material=ColorMaterial(enabled=True, mode="diffuse"), vertices=_grid(6, seed=3)),
        "moved_lights_perspective": Scene(
            lights=(Light(index=0, position=(0, 0, 1, 1), modelview=TRANSLATE, quadratic_attenuation=0.1),
                    Light(index=2, position=(1, 0, 0, 0), spot_direction=(-1, 0, 0), spot_cutoff=80,
                          modelview=ROTATE_Z, diffuse=(0.3, 0.5, 0.7, 1))),
            modelview=TRANSLATE, projection=PERSPECTIVE, normalize=True, vertices=_grid(6, z=0.5, seed=4)),
        "strip_eight_lights": Scene(
            lights=tuple(Light(index=i, position=(np.cos(i), np.sin(i), 1.5, 1), diffuse=(0.15, 0.1, 0.05 * i, 1))
                         for i in range(8)),
            primitive="triangle_strip", vertices=_grid(7, seed=5)),
        "quads": Scene(lights=(Light(index=0),), primitive="quads",
                       vertices=Vertices([[-0.5, -0.5, 0], [0.5, -0.5, 0], [0.5, 0.5, 0], [-0.5, 0.5, 0]],
                                         [[0, 0, 1], [0.3, 0, 1], [0, 0.3, 1], [0.3, 0.3, 1]])),
    }


def _points(scene: Scene) -> Scene:
    return replace(scene, primitive="points", light_model=replace(scene.light_model, two_side=False))


@pytest.fixture(scope="module")
def opened() -> dict[str, Backend]:
    """One worker per backend for the whole module, opened on first use."""
    cache: dict[str, Backend] = {}
    yield cache
    for backend in cache.values():
        backend.close()


def _get(opened: dict[str, Backend], name: str) -> Backend:
    if name not in opened:
        opened[name] = open_backend(name, timeout_s=30)
    return opened[name]


@pytest.fixture(params=GL_BACKENDS)
def gl(request: pytest.FixtureRequest, opened: dict[str, Backend]) -> Backend:
    return _get(opened, request.param)


@pytest.fixture(params=[b for b in GL_BACKENDS if "softpipe" not in b])
def gl_feedback(request: pytest.FixtureRequest, opened: dict[str, Backend]) -> Backend:
    """The backends whose feedback mode works on lit polygons (softpipe's: test_softpipe_feedback)."""
    return _get(opened, request.param)


def _expected_feedback(scene: Scene, r: ProbeResult) -> np.ndarray:
    s = shade(scene)
    out = np.empty((len(r.vertex_index), 4))
    for p in np.unique(r.polygon):
        rows = np.flatnonzero(r.polygon == p)
        face = "front"
        if scene.light_model.two_side and len(rows) >= 3 and not front_facing(scene, r.window[rows, :2]):
            face = "back"
        out[rows] = s.face(face).primary[r.vertex_index[rows]]
    return out


def _assert_close(observed: np.ndarray, expected: np.ndarray, tol: float, what: str) -> None:
    __tracebackhide__ = True
    np.testing.assert_allclose(observed, expected, rtol=0, atol=tol, err_msg=what)


def test_describe_reports_gl_strings_and_libraries(gl: Backend) -> None:
    info = gl.describe()
    assert info["max_lights"] == 8
    assert ("softpipe" if "softpipe" in gl.name else "llvmpipe") in info["renderer"]
    assert "Mesa" in info["version"] and info["extensions"]
    assert info["libraries"]["PyOpenGL"] and any("LLVM" in k or "gallium" in k or "OSMesa" in k or "EGL" in k
                                                 for k in info["libraries"])


def test_feedback_matches_oracle(gl_feedback: Backend) -> None:
    gl = gl_feedback
    named = scenes()
    results = gl.feedback(list(named.values()))
    oracle = OracleBackend().feedback(list(named.values()))
    for (name, scene), r, o in zip(named.items(), results, oracle, strict=True):
        assert r.status == "ok", (name, r.status, r.detail, r.gl_errors)
        assert sorted(set(r.vertex_index.tolist())) == list(range(len(scene.vertices))), name
        _assert_close(r.colors, _expected_feedback(scene, r), TOL, name)
        # the oracle backend predicts the same vertices at the same window positions
        for k in range(len(scene.vertices)):
            _assert_close(r.window[r.vertex_index == k][0], o.window[o.vertex_index == k][0], 1e-2, name)


def test_softpipe_feedback() -> None:
    """Unlit points go through softpipe's feedback path; lit scenes crash or hang it (Mesa 22.3.6). Either
    way the verdict is a status, and whatever comes back "ok" must match the oracle."""
    lit = _points(scenes()["spot_specular"])
    unlit = replace(lit, lighting=False)
    with open_backend("osmesa-softpipe", timeout_s=fresh_worker_limit("osmesa-softpipe", "feedback", [unlit])) \
            as softpipe:
        results = softpipe.feedback([unlit, lit])
    assert results[0].status == "ok", results[0].detail
    for scene, r in zip((unlit, lit), results, strict=True):
        assert r.status in ("ok", "crash", "timeout"), r.detail
        if r.status == "ok":
            _assert_close(r.colors, _expected_feedback(scene, r), TOL, r.detail)


def test_feedback_reports_back_colour_for_back_facing_polygon(gl_feedback: Backend) -> None:
    gl = gl_feedback
    scene = scenes()["two_sided"]
    r = gl.feedback([scene])[0]
    s = shade(scene)
    back = r.vertex_index >= 3
    _assert_close(r.colors[back], s.back.primary[r.vertex_index[back]], TOL, "back face")
    _assert_close(r.colors[~back], s.front.primary[r.vertex_index[~back]], TOL, "front face")
    assert not np.allclose(s.front.primary[3:], s.back.primary[3:], atol=0.05)  # the test can tell them apart


def test_point_probe_matches_oracle_with_secondary_summed(gl: Backend) -> None:
    named = scenes()
    results = gl.point_probe(list(named.values()))
    for (name, scene), r in zip(named.items(), results, strict=True):
        assert r.status == "ok", (name, r.detail, r.gl_errors)
        s = shade(scene)
        expected = s.front.primary.copy()
        expected[:, :3] += s.front.secondary[:, :3]
        _assert_close(r.colors, expected, TOL, name)
    sep = results[list(named).index("separate_specular")]
    assert np.max(sep.colors[:, :3]) > 1.0  # the secondary colour really is summed in, unclamped


def _interior(mask: np.ndarray, margin: int = 1) -> np.ndarray:
    out = mask.copy()
    for dy in range(-margin, margin + 1):
        for dx in range(-margin, margin + 1):
            out &= np.roll(np.roll(mask, dy, 0), dx, 1)
    out[:margin] = out[-margin:] = False
    out[:, :margin] = out[:, -margin:] = False
    return out


@pytest.mark.parametrize("name", ["spot_specular", "two_sided", "separate_specular"])
def test_image_interior_pixels_match_oracle(gl: Backend, name: str) -> None:
    scene = scenes()[name]
    r = gl.image([scene], size=(48, 40))[0]
    o = OracleBackend().image([scene], size=(48, 40))[0]
    assert r.status == "ok", (r.detail, r.gl_errors)
    assert r.image.shape == (40, 48, 4) and r.image_float is not None
    inside = _interior(o.image_float[..., 3] > 0)
    assert inside.sum() > 50
    _assert_close(r.image_float[inside], o.image_float[inside], 2e-3, f"{name} float")
    _assert_close(r.image[inside], o.image[inside], 1.01 / 255 + 2e-3, f"{name} 8-bit")
    assert np.all(r.image[~(o.image_float[..., 3] > 0) & _interior(o.image_float[..., 3] == 0, 2)] == 0)


def test_gl_errors_and_state_after_them(gl: Backend) -> None:
    bad = Scene(lights=(Light(index=0, spot_cutoff=95.0, position=(1, 2, 3, 1)), Light(index=9)),
                material=Materials(Material(shininess=200.0), Material()), vertices=_grid(3))
    probe = gl.point_probe if "softpipe" in gl.name else gl.feedback
    r = probe([bad])[0]
    assert r.status == "gl-error"
    got = [(e["call"], e["error"]) for e in r.gl_errors]
    assert got == [("glLightf(GL_LIGHT0, GL_SPOT_CUTOFF, 95.0f)", "GL_INVALID_VALUE"),
                   ("glEnable(GL_LIGHT0 + 9)", "GL_INVALID_ENUM"),
                   ("glMaterialf(GL_FRONT, GL_SHININESS, 200.0f)", "GL_INVALID_VALUE")]
    assert r.state["lights"][0]["spot_cutoff"] == 180.0
    assert r.state["material"]["front"]["shininess"] == 0.0
    oracle = (OracleBackend().point_probe if "softpipe" in gl.name else OracleBackend().feedback)([bad])[0]
    assert oracle.gl_errors == r.gl_errors  # the oracle backend emulates GL's errors call for call
    _assert_close(r.colors, oracle.colors, TOL, "colours after rejected calls")


def test_state_reports_eye_space_light_position_and_direction(gl: Backend) -> None:
    scene = scenes()["moved_lights_perspective"]
    r = gl.point_probe([scene])[0]
    for light in scene.lights:
        el = eye_light(light)
        got = r.state["lights"][light.index]
        _assert_close(np.array(got["position"]), np.array([float(x) for x in el.position]), 1e-5, "position")
        _assert_close(np.array(got["spot_direction"]), np.array([float(x) for x in el.spot_direction]), 1e-5, "dir")
    assert r.state["max_lights"] == 8
    assert r.state["material"]["front"]["diffuse"] == pytest.approx([0.8, 0.8, 0.8, 1.0])


def test_oracle_backend_is_a_backend_and_runs_in_a_worker_too() -> None:
    scene = scenes()["spot_specular"]
    inproc = open_backend("oracle")
    assert isinstance(inproc, Backend)
    with open_backend("conformance.backends.software.oracle:OracleBackend", timeout_s=30) as isolated:
        a, b = inproc.point_probe([scene])[0], isolated.point_probe([scene])[0]
    assert a.status == b.status == "ok"
    np.testing.assert_array_equal(a.colors, b.colors)  # npy framing carries float64 exactly


# ----------------------------------------------------------------------------------------------------------
# The probes' own geometry, without GL


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(-3, 3), min_size=16, max_size=16), st.integers(0, 2 ** 16))
# found by CI: a z span of 1e-76 beside 2.2 made the fit's scale 1e76 and its shift meaningless
@example(m=[0.0] * 9 + [1.6083521201242434e-76, 1.4697637180911145] + [0.0] * 5, seed=1)
def test_feedback_plan_keeps_every_vertex_inside_and_every_polygon_facing(m: list[float], seed: int) -> None:
    proj = np.array(m).reshape(4, 4)
    proj[3] = [0, 0, 0, 1] if seed % 2 else [0, 0, -1, 0]
    scene = Scene(projection=tuple(proj.T.reshape(-1)), vertices=_grid(9, z=-1.5, seed=seed))
    plan = feedback_plan(scene)
    if not plan.supported:
        return
    new = replace(scene, projection=plan.projection)
    clip = scene.vertices.position @ (matrix(plan.projection) @ matrix(scene.modelview)).T
    assert np.all(clip[:, 3] > 0) and np.all(np.abs(clip[:, :3]) < clip[:, 3:4])
    w_old = scene.vertices.position @ (matrix(scene.projection) @ matrix(scene.modelview)).T
    if plan.kept or not np.all(w_old[:, 3] * w_old[0, 3] > 0):
        return
    before, after = window_coordinates(scene), window_coordinates(new)
    for prim in primitives("triangles", 9):
        idx = list(prim)
        a, b = signed_area(before[idx, :2]), signed_area(after[idx, :2])
        if abs(a) > 1e-9 * np.max(np.abs(before[idx, :2])) ** 2:  # not edge-on
            assert np.sign(a) == np.sign(b)


@settings(max_examples=30, deadline=None)
@given(st.integers(1, 3000), st.lists(st.floats(-4, 4), min_size=16, max_size=16))
def test_point_matrices_send_every_vertex_to_its_own_pixel_centre(n: int, m: list[float]) -> None:
    mv = np.array(m).reshape(4, 4).T
    if abs(np.linalg.det(mv)) < 1e-3:
        return
    scene = Scene(modelview=tuple(mv.T.reshape(-1)), primitive="points", vertices=_grid(n, seed=n))
    width, height = point_layout(n)
    eye = scene.vertices.position @ matrix(scene.modelview).T
    mats = point_matrices(scene).astype(np.float64).reshape(n, 4, 4).transpose(0, 2, 1)
    clip = np.einsum("nij,nj->ni", mats, eye)
    ok = np.abs(eye[:, 3]) > 1e-6
    assert np.all(clip[ok, 3] > 0)
    x = (clip[ok, 0] / clip[ok, 3] + 1) * width / 2
    y = (clip[ok, 1] / clip[ok, 3] + 1) * height / 2
    i = np.arange(n)[ok]
    np.testing.assert_allclose(x, i % width + 0.5, atol=1e-3)
    np.testing.assert_allclose(y, i // width + 0.5, atol=1e-3)


def test_cli_lists_backends_and_probes(tmp_path, capsys: pytest.CaptureFixture[str]) -> None:
    from conformance.commands import main

    assert main(["backends", "--json"]) == 0
    listed = {b["name"]: b for b in json.loads(capsys.readouterr().out)}
    assert set(BUILTINS) <= set(listed)
    for name in [*GL_BACKENDS, "oracle"]:
        assert listed[name]["available"], (name, listed[name]["reason"])
    path = tmp_path / "scene.json"
    path.write_text(json.dumps({"lights": [{"index": 0, "position": [0, 0, 1, 0]}],
                                "vertices": {"position": [[0, 0, 0], [0.5, 0, 0], [0, 0.5, 0]]}}))
    assert main(["probe", "--backend", "osmesa-llvmpipe", "--probe", "point", str(path)]) == 0
    out = json.loads(capsys.readouterr().out)
    np.testing.assert_allclose(out["colors"], out["oracle"], atol=TOL)
