"""How fast a real GL lights vertices: the yardstick for the oracle's speed (``litmus bench oracle``).

    python -m conformance.measure.gl_lighting_timer --backend osmesa-llvmpipe --lights 8 --vertices 1000000 --repeat 5

Runs in a child process (the backend's environment, e.g. PYOPENGL_PLATFORM=osmesa, must be set before
OpenGL is imported; ``GLLightingTimer`` starts one and asks it for timings). The scene is
``conformance.measure.workloads.benchmark_scene``: its state calls come from oracle/scene_calls.py, its
vertices are drawn as GL_POINTS from client arrays into a small framebuffer, each draw timed to glFinish. The same draw
with GL_LIGHTING off is timed alternately, so "lit minus unlit" is the lighting's own cost (vertex fetch,
transform and the 16x16 point raster excluded). Alone, the child prints one JSON object: the renderer
string and every draw's seconds; with ``--serve`` it answers each ``go`` line on standard input with one
lit and one unlit timing.
"""

from __future__ import annotations

import argparse
import json
import os
import select
import subprocess
import sys
import time
from collections.abc import Sequence
from typing import Any

SIZE = 16  # framebuffer side: points cover it many times over, so the raster's cost stays small


def _setup(n_lights: int, n_vertices: int, backend: str):  # -> (draw(lit) -> seconds, renderer, context)
    """In the child: context, scene state and arrays. Imports OpenGL, so never call this in litmus's process."""
    from conformance.backends.registry import resolve

    spec = resolve(backend)
    module, _, cls = spec.target.partition(":")
    context = getattr(__import__(module, fromlist=[cls]), cls)(backend)
    from OpenGL import GL
    from OpenGL.raw.GL.VERSION import GL_1_1 as raw11

    from conformance.backends.desktop.stream_run import StreamExecutor, unchecked
    from conformance.measure.workloads import benchmark_scene
    from oracle.calls import CallStream
    from oracle.scene_calls import array_calls, state_calls

    scene = benchmark_scene(n_lights, n_vertices)
    fbo = int(GL.glGenFramebuffers(1))
    rb = int(GL.glGenRenderbuffers(1))
    GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, fbo)
    GL.glBindRenderbuffer(GL.GL_RENDERBUFFER, rb)
    GL.glRenderbufferStorage(GL.GL_RENDERBUFFER, GL.GL_RGBA32F, SIZE, SIZE)
    GL.glFramebufferRenderbuffer(GL.GL_FRAMEBUFFER, GL.GL_COLOR_ATTACHMENT0, GL.GL_RENDERBUFFER, rb)
    # the executor keeps the float32 arrays alive while GL holds pointers to them
    ex = StreamExecutor(CallStream((*state_calls(scene, viewport=(0, 0, SIZE, SIZE)), *array_calls(scene))),
                        feedback=False)
    with unchecked():
        ex.run()
    if ex.errors:
        raise RuntimeError(f"GL errors while setting up the benchmark scene: {ex.errors}")

    def draw(lit: bool) -> float:
        (GL.glEnable if lit else GL.glDisable)(GL.GL_LIGHTING)
        GL.glFinish()
        start = time.perf_counter()
        raw11.glDrawArrays(GL.GL_POINTS, 0, n_vertices)
        GL.glFinish()
        return time.perf_counter() - start

    draw(True)  # compile the lighting state's vertex program, fault in the arrays
    draw(False)
    error = int(GL.glGetError())
    if error:
        raise RuntimeError(f"GL error {error:#x} drawing the benchmark scene")
    renderer = GL.glGetString(GL.GL_RENDERER)
    return draw, renderer.decode() if isinstance(renderer, bytes) else str(renderer), context


class GLLightingTimer:
    """A child process holding a GL context with the benchmark scene; ``pair()`` times one lit and one unlit
    draw there, so the caller can interleave them with its own timings (ratios from the same moments)."""

    def __init__(self, n_lights: int, n_vertices: int, backend: str = "osmesa-llvmpipe",
                 timeout_s: float = 300.0) -> None:
        from conformance.backends.registry import resolve

        self.backend, self.timeout_s = backend, timeout_s
        env = {**os.environ, **resolve(backend).env}
        cmd = [sys.executable, "-m", "conformance.measure.gl_lighting_timer", "--serve", "--backend", backend,
               "--lights", str(n_lights), "--vertices", str(n_vertices)]
        self.proc = subprocess.Popen(cmd, env=env, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                     stderr=subprocess.PIPE, text=True)
        self.renderer = self._reply()["renderer"]

    def _reply(self) -> dict[str, Any]:
        ready, _, _ = select.select([self.proc.stdout], [], [], self.timeout_s)
        line = self.proc.stdout.readline() if ready else ""
        if not line:
            self.close()
            err = (self.proc.stderr.read() or "").strip().splitlines()[-3:] if self.proc.stderr else []
            raise RuntimeError(f"{self.backend}: the lighting benchmark child gave no answer within "
                               f"{self.timeout_s:.0f} s (exit {self.proc.returncode}): {' | '.join(err)}")
        return json.loads(line)

    def pair(self) -> tuple[float, float]:
        """(lit, unlit) seconds of one glDrawArrays each, to glFinish."""
        self.proc.stdin.write("go\n")
        self.proc.stdin.flush()
        r = self._reply()
        return r["lit_s"], r["unlit_s"]

    def close(self) -> None:
        if self.proc.poll() is None:
            try:
                self.proc.stdin.close()
                self.proc.wait(timeout=10)
            except (OSError, subprocess.TimeoutExpired):
                self.proc.kill()
                self.proc.wait()

    def __enter__(self) -> GLLightingTimer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--backend", default="osmesa-llvmpipe")
    parser.add_argument("--lights", type=int, default=8)
    parser.add_argument("--vertices", type=int, default=10**6)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--serve", action="store_true",
                        help="answer each 'go' line on standard input with one lit and one unlit timing")
    args = parser.parse_args(argv)
    draw, renderer, context = _setup(args.lights, args.vertices, args.backend)
    if args.serve:
        print(json.dumps({"renderer": renderer}), flush=True)
        for line in sys.stdin:
            if line.strip() == "go":
                print(json.dumps({"lit_s": draw(True), "unlit_s": draw(False)}), flush=True)
    else:
        pairs = [(draw(True), draw(False)) for _ in range(args.repeat)]
        print(json.dumps({"backend": args.backend, "renderer": renderer, "lights": args.lights,
                          "vertices": args.vertices, "lit_s": [p[0] for p in pairs],
                          "unlit_s": [p[1] for p in pairs]}))
    context.destroy()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
