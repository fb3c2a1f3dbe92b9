"""The Backend protocol and the result every probe returns (see docs/backends.md)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import numpy as np

from conformance.backends.probes import ProbeStream
from conformance.vocabulary import PROBE_STATUSES, PROBES, STREAM_PROBE
from oracle.calls import CallStream
from oracle.scene import Scene

ARRAY_FIELDS = ("colors", "window", "vertex_index", "polygon", "image", "image_float", "draw")
INDEX_FIELDS = ("vertex_index", "polygon", "draw")
"""The ARRAY_FIELDS that hold indices (int64); the others are float64."""


@dataclass
class ProbeResult:
    """What one probe observed for one scene. Arrays are float64 (indices int64) whatever GL returned.

    feedback: ``colors`` (M, 4) and ``window`` (M, 3) per emitted feedback vertex, ``vertex_index`` (M,) the
    scene vertex each one is, ``polygon`` (M,) which emitted primitive it belongs to, ``tokens`` the kind of
    each primitive ("point", "line", "line_reset", "polygon").
    point: ``colors`` (N, 4) per scene vertex, front face, primary + secondary as the pipeline summed them
    (NaN where the vertex drew nothing).
    image: ``image`` (H, W, 4) the 8-bit framebuffer / 255, ``image_float`` the same from a GL_RGBA32F one;
    row 0 is window y = 0 (GL's bottom-up order), so image[y, x] is the pixel centred at (x + .5, y + .5).
    calls (one call stream): the feedback fields of the whole stream, ``draw`` (M,) the draw each vertex
    belongs to (0-based, in execution order) and ``vertex_index`` its ordinal inside its glBegin/glEnd or its
    array element (-1: a vertex clipping made); ``image``/``image_float`` when a size was given; ``gl_errors``
    call by call (the status stays "ok": a stream may err on purpose); ``state``: ``draws``, ``queries``,
    ``error_reads``, ``skipped`` (see conformance/backends/desktop/stream_run.py).
    """

    status: str
    probe: str
    colors: np.ndarray | None = None
    window: np.ndarray | None = None
    vertex_index: np.ndarray | None = None
    polygon: np.ndarray | None = None
    image: np.ndarray | None = None
    gl_errors: list[dict] = field(default_factory=list)
    state: dict = field(default_factory=dict)
    detail: str = ""
    tokens: list[str] | None = None
    image_float: np.ndarray | None = None
    elapsed_s: float = 0.0  # time the backend spent on this scene (inside the worker)
    draw: np.ndarray | None = None

    def __post_init__(self) -> None:
        if self.status not in PROBE_STATUSES:
            raise ValueError(f"status = {self.status!r}: must be one of {PROBE_STATUSES}")
        if self.probe not in PROBES and self.probe != STREAM_PROBE:
            raise ValueError(f"probe = {self.probe!r}: must be one of {(*PROBES, STREAM_PROBE)}")

    @property
    def ok(self) -> bool:
        return self.status == "ok"


@runtime_checkable
class Backend(Protocol):
    """Anything that can run the three probes on batches of scenes. Each method returns one result per scene."""

    name: str

    def describe(self) -> dict[str, Any]:
        """vendor, renderer, version, extensions (list), max_lights, libraries {name: version or path}."""
        ...

    def feedback(self, scenes: Sequence[Scene], **opts: Any) -> list[ProbeResult]: ...

    def point_probe(self, scenes: Sequence[Scene]) -> list[ProbeResult]: ...

    def image(self, scenes: Sequence[Scene], size: tuple[int, int] | None = None) -> list[ProbeResult]: ...

    def close(self) -> None: ...


PROBE_METHODS = {"feedback": "feedback", "point": "point_probe", "image": "image", STREAM_PROBE: "calls"}
"""Probe name -> the Backend method that runs it. ``calls`` is optional: a backend without it answers
"unsupported" to the call-stream probe."""
PROBE_STREAMS_METHOD = "run_probe_streams"
"""The optional method that runs the feedback, point and image probes from their streams (``ProbeStream``s,
probes.probe_stream): a GL backend has it, so the parent builds each scene's stream and the wire carries it."""


def takes_probe_streams(backend: Any) -> bool:
    return callable(getattr(backend, PROBE_STREAMS_METHOD, None))


def run_probe(backend: Backend, probe: str, scenes: Sequence[Scene] | Sequence[CallStream] | Sequence[ProbeStream],
              **opts: Any) -> list[ProbeResult]:
    """Run one probe through ``backend``: one ProbeResult per scene (per CallStream for the "calls" probe, per
    ProbeStream where the scene's probe stream was built already), in order.

    ``opts`` go to the method: ``size=(W, H)`` for the image and calls probes, the feedback probe's own options
    (a ProbeStream holds its own).
    """
    if probe not in PROBE_METHODS:
        raise ValueError(f"probe = {probe!r}: must be one of {tuple(PROBE_METHODS)}")
    if scenes and isinstance(scenes[0], ProbeStream):
        if not takes_probe_streams(backend):
            return [ProbeResult("unsupported", probe, detail=f"backend {backend.name} takes scenes, not probe "
                                "streams") for _ in scenes]
        return getattr(backend, PROBE_STREAMS_METHOD)(list(scenes))
    method = getattr(backend, PROBE_METHODS[probe], None) if probe == STREAM_PROBE else \
        getattr(backend, PROBE_METHODS[probe])
    if method is None:
        return [ProbeResult("unsupported", probe, detail=f"backend {backend.name} has no call-stream probe")
                for _ in scenes]
    return method(list(scenes), **opts)


class BackendUnavailable(RuntimeError):
    """The backend cannot run here: which library or context was missing, and why."""

    def __init__(self, name: str, reason: str):
        self.name = name
        self.reason = reason
        super().__init__(f"backend {name!r} is not available: {reason}")
