"""Every way litmus can light a scene, behind one call: scenes -> the front face's clamped primary colour.

Comparing like with like: every benchmark scene is drawn as points with GL_SINGLE_COLOR (``comparable``),
so the colour every method returns is the same quantity: the front face's clamped primary colour, (N, 4).
That is what the feedback probe reads back (clamped, primary only) and what the point probe reads (primary
+ secondary, and the secondary is black under GL_SINGLE_COLOR).

Model methods run in this process: the mpmath reference (50 digits, the yardstick), the float64 oracle, its
float32 variant and the lecture's Phong variant (a different model: its "error" against GL's Blinn reference
is a model difference, not rounding). GL methods run a backend through one probe in a worker process; a
backend that crashes or hangs on a probe (softpipe's feedback) is reported "not measurable" with the reason.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from conformance.backends.base import run_probe
from oracle.lighting import shade
from oracle.reference import reference_shade
from oracle.scene import LightModel, Scene

__all__ = ["MODEL_METHODS", "GLMethod", "ModelMethod", "comparable", "open_gl_methods"]



def comparable(scene: Scene) -> Scene:
    """The scene as points with GL_SINGLE_COLOR: one front-face clamped primary colour per vertex everywhere."""
    lm = scene.light_model
    return replace(scene, primitive="points",
                   light_model=LightModel(lm.ambient, lm.local_viewer, lm.two_side, "single"))


@dataclass(frozen=True)
class ModelMethod:
    """A method that runs in this process."""

    name: str
    kind: str  # "reference" | "oracle" | "variant" | "model-difference"
    run: Callable[[Scene], np.ndarray]  # (N, 4) front clamped primary
    note: str = ""
    in_sweeps: bool = True


def _reference(scene: Scene) -> np.ndarray:
    return np.asarray(reference_shade(scene).as_float64().front.primary, dtype=np.float64)


MODEL_METHODS: tuple[ModelMethod, ...] = (
    ModelMethod("mpmath reference", "reference", _reference, "50 significant digits, scalar: the yardstick"),
    ModelMethod("oracle float64", "oracle", lambda s: shade(s, terms=False).front.primary,
                "colours only (terms=False): the compiled fast path where oracle.fast can run"),
    ModelMethod("oracle float64 general", "oracle", lambda s: shade(s).front.primary,
                "the general numpy path with the per-term breakdown", in_sweeps=False),
    ModelMethod("oracle float32", "variant",
                lambda s: shade(s, dtype=np.float32, terms=False).front.primary.astype(np.float64),
                "the same code in float32"),
    ModelMethod("Phong (lecture)", "model-difference", lambda s: shade(s, specular="phong", terms=False).front.primary,
                "(R.V)^n instead of GL's (n.h)^n: its error is a model difference, not rounding"),
)


@dataclass
class GLMethod:
    """One backend through one probe. ``unavailable`` says why it cannot be measured here (then ``backend``
    is None)."""

    backend_name: str
    probe: str
    backend: Any = None
    unavailable: str = ""
    renderer: str = ""
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def name(self) -> str:
        return f"{self.backend_name} {self.probe}"

    def results(self, scenes: Sequence[Scene]) -> list[Any]:
        """ProbeResults, one per scene (statuses other than ok are verdicts, never exceptions)."""
        return run_probe(self.backend, self.probe, scenes)

    def colours(self, scenes: Sequence[Scene]) -> tuple[list[np.ndarray | None], list[str]]:
        """Per scene: (N, 4) front clamped primary (NaN rows where a vertex came back missing) or None, and
        the probe status ("ok" or why not)."""
        out: list[np.ndarray | None] = []
        statuses = []
        for scene, r in zip(scenes, self.results(scenes), strict=True):
            if not r.ok:
                out.append(None)
                statuses.append(f"{r.status}: {r.detail[:200]}" if r.detail else r.status)
                continue
            colors = np.asarray(r.colors, dtype=np.float64)
            if self.probe == "feedback":
                full = np.full((len(scene.vertices), 4), np.nan)
                full[np.asarray(r.vertex_index, dtype=np.int64)] = colors
                colors = full
            out.append(colors)
            statuses.append("ok")
        return out, statuses


def _probe_works(method: GLMethod, scene: Scene, timeout_s: float) -> str:
    """"" if one probe on one lit scene returns ok within ``timeout_s``, else the reason it does not."""
    saved = getattr(method.backend, "timeout_s", None)
    if saved is not None:
        method.backend.timeout_s = timeout_s  # a hang (softpipe's feedback) costs this, twice, not the full limit
    try:
        r = method.results([scene])[0]
    finally:
        if saved is not None:
            method.backend.timeout_s = saved
    return "" if r.ok else f"{r.status} on a one-light scene: {r.detail[:300]}"


def open_gl_methods(backends: Sequence[str], probes: Sequence[str], probe_scene: Scene,
                    timeout_s: float = 60.0, check_timeout_s: float = 4.0,
                    log: Callable[[str], None] = print) -> list[GLMethod]:
    """Start each backend once and check each probe on ``probe_scene``; every (backend, probe) gets a row,
    measurable or not. The "egl" backend counts only when it is not Mesa's software rasteriser again."""
    from conformance.backends import BackendUnavailable, open_backend

    methods: list[GLMethod] = []
    for name in backends:
        try:
            backend = open_backend(name, timeout_s=timeout_s)
            info = backend.describe()
        except (BackendUnavailable, ValueError) as exc:
            reason = getattr(exc, "reason", str(exc))
            methods += [GLMethod(name, p, unavailable=f"backend unavailable: {reason}") for p in probes]
            continue
        renderer = str(info.get("renderer", ""))
        if name == "egl" and any(sw in renderer.lower() for sw in ("llvmpipe", "softpipe")):
            backend.close()
            methods += [GLMethod(name, p, unavailable=f"EGL's default device is Mesa's {renderer} here (no GPU "
                                                      "driver): already measured as egl-llvmpipe", renderer=renderer)
                        for p in probes]
            continue
        for p in probes:
            m = GLMethod(name, p, backend=backend, renderer=renderer)
            start = time.perf_counter()
            why = _probe_works(m, probe_scene, check_timeout_s)
            if why:
                m.unavailable = f"not measurable: {why}"
                log(f"  {m.name}: {m.unavailable} ({time.perf_counter() - start:.1f} s)")
            methods.append(m)
    return methods


def close_gl_methods(methods: Sequence[GLMethod]) -> None:
    seen = set()
    for m in methods:
        if m.backend is not None and id(m.backend) not in seen:
            seen.add(id(m.backend))
            m.backend.close()
