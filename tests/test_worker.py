"""Isolation: crashes, hangs, lost contexts and broken data are verdicts on one scene, and the run goes on."""

from __future__ import annotations

import io
import os
import struct

import numpy as np
import pytest

from conformance.backends import BackendUnavailable, open_backend
from conformance.backends.base import ProbeResult
from conformance.backends.isolation.wire import (
    WireError,
    decode_probe_stream,
    decode_result,
    encode_probe_stream,
    encode_result,
    read_message,
    write_message,
)
from conformance.backends.isolation.worker import WorkerBackend
from conformance.backends.probes import probe_stream
from conformance.backends.registry import BackendSpec
from conformance.backends.software import faulty as F
from oracle.lighting import shade
from oracle.scene import Light, Material, Materials, Scene, Vertices
from tests.load_limits import fresh_worker_limit

FAULTY = "conformance.backends.software.faulty:FaultyBackend"
TRI = Vertices([[0, 0, 0, 1], [0.5, 0, 0, 1], [0, 0.5, 0, 1]], [[0, 0, 1], [0, 0.6, 0.8], [0.6, 0, 0.8]])


def scene(shininess: float = 0.0, primitive: str = "triangles") -> Scene:
    return Scene(lights=(Light(index=0, position=(1, 2, 3, 1)),),
                 material=Materials(Material(specular=(0.5, 0.5, 0.5, 1), shininess=shininess)),
                 primitive=primitive, vertices=TRI)


def test_segfault_abort_hang_and_lost_context_each_hit_only_their_scene() -> None:
    batch = [scene(1), scene(F.SEGFAULT), scene(2), scene(F.HANG), scene(F.ABORT), scene(3), scene(F.LOSE_CONTEXT),
             scene(4)]
    limit = fresh_worker_limit(FAULTY, "point_probe", [scene(1)])
    with open_backend(FAULTY, timeout_s=limit) as backend:
        results = backend.point_probe(batch)
    statuses = [r.status for r in results]
    assert statuses == ["ok", "crash", "ok", "timeout", "crash", "ok", "crash", "ok"], [r.detail for r in results]
    assert "SIGSEGV" in results[1].detail and "reproduced alone" in results[1].detail
    assert "SIGABRT" in results[4].detail
    assert f"no answer within {limit:g} s" in results[3].detail
    assert "context lost" in results[6].detail
    for s, r in zip(batch, results, strict=True):  # the scenes after each failure were really run
        if r.status == "ok":
            expected = shade(s).front.primary + np.c_[shade(s).front.secondary[:, :3], np.zeros(3)]
            np.testing.assert_allclose(r.colors, expected, atol=1e-12)


def test_bisection_finds_the_earlier_scene_a_crash_depends_on() -> None:
    batch = [scene(1), scene(F.POISON), scene(2), scene(3), scene(F.AFTER_POISON), scene(4)]
    with open_backend(FAULTY, timeout_s=10) as backend:
        results = backend.feedback(batch)
    assert [r.status for r in results] == ["ok", "ok", "ok", "ok", "crash", "ok"]
    assert "alone it passes" in results[4].detail and "scene 1 ran before it" in results[4].detail


def test_softpipe_feedback_crash_or_hang_is_a_verdict_and_the_run_continues() -> None:
    """The real case: Mesa 22.3.6 softpipe's feedback mode dies (SIGSEGV) or spins on lit scenes."""
    lit = scene(8)
    unlit_points = Scene(lighting=False, primitive="points", vertices=TRI)
    limit = fresh_worker_limit("osmesa-softpipe", "feedback", [unlit_points])
    with open_backend("osmesa-softpipe", timeout_s=limit) as softpipe:
        results = softpipe.feedback([lit, unlit_points])
        assert results[0].status in ("crash", "timeout"), (results[0].status, results[0].detail)
        assert results[1].status == "ok", results[1].detail
        np.testing.assert_allclose(results[1].colors, TRI.color[results[1].vertex_index], atol=1e-6)
        after = softpipe.point_probe([lit])[0]  # the restarted worker renders fine
    assert after.status == "ok"
    s = shade(lit)
    np.testing.assert_allclose(after.colors[:, :3], s.front.primary[:, :3] + s.front.secondary[:, :3], atol=1e-3)


def test_unavailable_backends_say_why() -> None:
    with pytest.raises(BackendUnavailable, match="cannot import no_such_module:Thing"):
        open_backend("no_such_module:Thing")
    egl = BackendSpec("egl-nowhere", "conformance.backends.desktop.egl:EGLContext",
                      {"PYOPENGL_PLATFORM": "egl", "EGL_PLATFORM": "no-such-platform"})
    with pytest.raises(BackendUnavailable, match=r"eglInitialize failed: EGL_NOT_INITIALIZED"):
        WorkerBackend(egl, timeout_s=10)
    broken_driver = BackendSpec("osmesa-nodriver", "conformance.backends.desktop.osmesa:OSMesaContext",
                                {"PYOPENGL_PLATFORM": "osmesa", "GALLIUM_DRIVER": "no-such-driver"})
    with pytest.raises(BackendUnavailable, match=r"did not start|no context"):  # Mesa 22.3.6 segfaults here
        WorkerBackend(broken_driver, timeout_s=10)
    with pytest.raises(ValueError, match="unknown backend"):
        open_backend("no-such-backend")


def test_results_survive_the_wire_exactly() -> None:
    r = ProbeResult("gl-error", "feedback", colors=np.random.default_rng(0).random((5, 4)),
                    vertex_index=np.arange(5), polygon=np.zeros(5, dtype=np.int64), tokens=["polygon"],
                    gl_errors=[{"call": "glEnable(GL_LIGHT0 + 9)", "error": "GL_INVALID_ENUM", "index": 3}],
                    state={"lights": {0: {"position": [0.0, 0.0, 1.0, 0.0]}}}, detail="x")
    read_fd, write_fd = os.pipe()
    head, arrays = encode_result(r)
    write_message(write_fd, {"result": head}, arrays)
    got_head, got_arrays = read_message(read_fd, deadline=None)
    back = decode_result(got_head["result"], got_arrays)
    os.close(read_fd)
    os.close(write_fd)
    np.testing.assert_array_equal(back.colors, r.colors)
    assert back.vertex_index.dtype == np.int64 and back.state == r.state and back.gl_errors == r.gl_errors


@pytest.mark.parametrize("probe", ["feedback", "point", "image"])
def test_probe_streams_survive_the_wire_exactly(probe: str) -> None:
    """Client arrays and the point loop's matrices travel as .npy arrays and come back as the same calls."""
    big = scene(5.0, "points").with_vertices([[0.1 * i, 1 / 3, 0, 1] for i in range(7)])
    ps = probe_stream(probe, big, size=(8, 8))
    head, arrays = encode_probe_stream(ps, "s3.")
    assert arrays and all(name.startswith("s3.") for name in arrays)
    if probe == "point":
        assert sum(1 for c in head["stream"]["calls"] if c[0] == "glLoadMatrixf") == 0  # one loop entry instead
    r, w = os.pipe()
    write_message(w, {"probe_streams": [head]}, arrays)
    got_head, got_arrays = read_message(r)
    assert decode_probe_stream(got_head["probe_streams"][0], got_arrays) == ps


def test_the_wire_refuses_pickles() -> None:
    buf = io.BytesIO()
    np.save(buf, np.array([{"evil": 1}], dtype=object), allow_pickle=True)
    blob = buf.getvalue()
    head = b'{"arrays": ["colors"]}'
    read_fd, write_fd = os.pipe()
    os.write(write_fd, struct.pack(">I", len(head)) + head + struct.pack(">Q", len(blob)) + blob)
    with pytest.raises(WireError, match=r"not a plain \.npy array"):
        read_message(read_fd, deadline=None)
    os.close(read_fd)
    os.close(write_fd)


def test_del_raises_nothing_once_module_globals_are_gone(monkeypatch: pytest.MonkeyPatch) -> None:
    """At interpreter exit Python sets a module's globals to None before the last objects die, so a WorkerBackend
    a script never closed meets ``contextlib`` and ``os`` as None in ``__del__``; an object whose constructor
    raised before it had a process has no ``_proc``. Neither may raise (Python would print "Exception ignored in
    WorkerBackend.__del__" with an AttributeError); the worker dies with its parent in any case."""
    import conformance.backends.isolation.worker as worker_module

    backend = open_backend(FAULTY, timeout_s=600)
    try:
        for name in ("contextlib", "os", "signal", "subprocess"):
            monkeypatch.setattr(worker_module, name, None)
        backend.__del__()
        WorkerBackend.__new__(WorkerBackend).__del__()
    finally:
        monkeypatch.undo()
        backend.close()
