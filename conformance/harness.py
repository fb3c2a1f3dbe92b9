"""What a conformance test calls: run a scene through the backend's probes, judge it, record it, assert.

A Session owns the backend (opened on first use, in its worker process) and the results file; a Check is
one test's handle on it. Results go to ``results[-WORKER].jsonl`` line by line, flushed, so a run that is
killed still leaves everything that finished.
"""

from __future__ import annotations

import json
import os
import platform
import time
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from conformance.capabilities import FULL, Capabilities, capabilities_of
from conformance.deviations.expectations import NONE as NO_EXPECTATIONS
from conformance.deviations.expectations import Deviation, Expectations
from conformance.verdict.case import Case
from conformance.verdict.check import check_scene, check_stream
from conformance.verdict.known import fixed_verdict, recognise, recognise_stream
from conformance.verdict.scene import (
    Judgement,
    PixelJudgement,
    judge_vertices,
    oracle_shading,
    pixel_ratio,
    verdict_of_probe_status,
)
from conformance.verdict.stream import StreamJudgement, judge_stream
from conformance.vocabulary import STREAM_FEATURES, STREAM_PROBE, VERTEX_PROBES, Status
from oracle.calls import CallStream, stream_to_json, to_c
from oracle.scene import Scene
from oracle.scene_json import scene_to_json

CRASHES_BEFORE_GIVING_UP = 3
MAX_FAILURE_RECORDS_PER_TEST = 12


class Recorder:
    """Appends JSON records to a results file, one per line, flushed after each."""

    def __init__(self, report_dir: str | None, worker: str = ""):
        self.path: Path | None = None
        self._file = None
        if report_dir:
            Path(report_dir).mkdir(parents=True, exist_ok=True)
            self.path = Path(report_dir) / (f"results-{worker}.jsonl" if worker else "results.jsonl")
            self._file = self.path.open("a", encoding="utf-8")

    def write(self, record: dict[str, Any]) -> None:
        if self._file is not None:
            self._file.write(json.dumps(record, default=_json_default) + "\n")
            self._file.flush()

    def write_case(self, case: Case) -> None:
        self.write(case.to_json())

    def close(self) -> None:
        if self._file is not None:
            self._file.close()


def _json_default(value: Any) -> Any:
    """json.dumps's fallback for what results hold besides plain data: arrays, numpy scalars, verdicts."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    if isinstance(value, Status):
        return value.label
    return str(value)


class Session:
    """The backend, the results file and the known deviations a run judges with."""

    def __init__(self, backend_name: str, probes: Sequence[str], report_dir: str | None, worker: str = "",
                 expectations: Expectations = NO_EXPECTATIONS, allow_fixed: bool = False, backend: Any = None):
        """``backend``: a Backend object already built, used in this process as it is (no worker); by default
        the backend named ``backend_name`` is opened on first use, in its worker."""
        self.backend_name = backend_name
        self.probes = tuple(probes)
        self.expectations = expectations
        self.allow_fixed = allow_fixed
        self.recorder = Recorder(report_dir, worker)
        self._backend = backend
        self._open_error: str | None = None
        self.crashes: dict[str, int] = {}
        self.failure_records: dict[str, int] = {}
        self.started = time.time()
        self._image_count = 0
        self._shaded: tuple[Scene, Any] | None = None  # the last scene judged and the oracle's shading of it

    @property
    def backend(self):  # -> Backend | None
        if self._backend is None and self._open_error is None:
            from conformance.backends import open_backend

            try:
                self._backend = open_backend(self.backend_name)
                info = self._backend.describe()
            except Exception as exc:  # a backend that cannot start is a verdict, not a litmus crash
                self._open_error = f"{type(exc).__name__}: {exc}"
                info = {}
            self.recorder.write({"type": "run", "backend": self.backend_name, "info": info,
                                 "open_error": self._open_error, "host": platform.node(),
                                 "python": platform.python_version(), "started": self.started,
                                 "pid": os.getpid()})
        return self._backend

    @property
    def open_error(self) -> str | None:
        _ = self.backend
        return self._open_error

    def run_probe(self, probe: str, scene: Scene, **opts: Any):  # -> ProbeResult
        from conformance.backends.base import ProbeResult, run_probe

        if self.open_error:
            return ProbeResult(status="error", probe=probe, detail=f"backend {self.backend_name!r} did not start: "
                               f"{self.open_error}")
        if self.crashes.get(probe, 0) >= CRASHES_BEFORE_GIVING_UP:
            return ProbeResult(status="crash", probe=probe, detail=f"not run: the {probe} probe crashed or hung "
                               f"the backend {self.crashes[probe]} times in this session")
        result = run_probe(self.backend, probe, [scene], **opts)[0]
        if result.status in ("crash", "timeout"):
            self.crashes[probe] = self.crashes.get(probe, 0) + 1
        return result

    def execute(self, stream: CallStream) -> Any:
        """The oracle's state machine on a stream, with the backend's own implementation limits (GL_MAX_LIGHTS,
        the matrix stack depths: GL 2.1 sets only their minimums, table 6.42)."""
        from oracle.glstate import execute

        return execute(stream, **self.limits())

    @property
    def capabilities(self) -> Capabilities:
        """What the backend's API has (conformance/capabilities.py); all of GL 2.1 when it did not start."""
        backend = self.backend
        return capabilities_of(backend.describe()) if backend is not None else FULL

    def as_sent(self, scene: Scene, probe: str, exact: bool = False) -> tuple[Scene, str | None]:
        """The scene as this backend receives it, and why it cannot be sent at all (None if it can).

        What the API lacks is never sent. A backend whose lighting goes through OpenGL ES's 16.16 ``x`` entry
        points (``describe()["call_style"] == "fixed"``) receives the scene with every number rounded to 16.16,
        and that is the scene judged; ``exact``: the scene must already be representable (state checks compare
        the values as the test set them)."""
        capabilities = self.capabilities
        reason = capabilities.probe_reason(probe) or capabilities.scene_reason(scene, probe)
        if reason or self.backend is None or self.backend.describe().get("call_style") != "fixed":
            return scene, reason
        from conformance.backends.gles1.fixed import fixed_scene

        fixed = fixed_scene(scene)
        if fixed is None:
            return scene, "a value is beyond the range of 16.16 fixed point (+-32768)"
        if exact and fixed != scene:
            return scene, "a value is not representable in 16.16 fixed point, and this check compares values as set"
        return fixed, None

    def scene_verdict(self, scene: Scene, probe: str, *, feature: str = "", test: str = "",
                      **opts: Any) -> tuple[Judgement, Any, Scene]:
        """The suite's check of one scene on one probe: (the verdict, the probe's result, the scene as sent).

        The scene goes as the backend receives it (``as_sent``), through the probe, and is judged by
        ``conformance.verdict.check.check_scene`` with this session's expectations; nothing is recorded. The
        result is None where the probe cannot run the scene (the verdict is then unsupported, saying why).
        ``litmus probe`` calls this too, so a replayed case gets the verdict its run recorded."""
        sent, reason = self.as_sent(scene, probe)
        if reason:
            return Judgement(Status.UNSUPPORTED, probe, detail=reason), None, sent
        if self._shaded is None or self._shaded[0] != sent:  # the oracle once while the scene sent is the same
            self._shaded = (sent, oracle_shading(sent))
        result = self.run_probe(probe, sent, **opts)
        judgement = check_scene(sent, result, self.expectations, feature=feature, test=test, shading=self._shaded[1])
        return judgement, result, sent

    def stream_verdict(self, stream: CallStream, *, feature: str = "", test: str = "",
                       image: bool = True, size: tuple[int, int] | None = None) -> tuple[StreamJudgement, Any]:
        """The suite's check of one call stream: (the verdict, the calls probe's result; None where the backend's
        API has no calls probe).

        The oracle's state machine runs with the backend's own limits (``execute``), the probe renders the
        viewports' extent (or ``size``) when ``image`` and the session runs the image probe, and
        ``conformance.verdict.check.check_stream`` judges with this session's expectations; nothing is recorded.
        ``litmus probe`` calls this too."""
        reason = self.capabilities.probe_reason(STREAM_PROBE)
        if reason:
            return StreamJudgement(Status.UNSUPPORTED, STREAM_PROBE, detail=reason), None
        execution = self.execute(stream)
        if size is None and image and "image" in self.probes:
            size = stream_image_size(execution)
        result = self.run_probe(STREAM_PROBE, stream, size=size if image else None)
        judgement = check_stream(stream, execution, result, self.expectations, feature=feature, test=test,
                                 limits=self.limits())
        return judgement, result

    def limits(self) -> dict[str, int]:
        backend = self.backend
        info = backend.describe() if backend is not None else {}
        return {key: int(info[key]) for key in ("max_lights", "max_modelview_depth", "max_projection_depth")
                if isinstance(info.get(key), int)}

    def save_images(self, judgement: PixelJudgement, observed: np.ndarray) -> dict[str, str]:
        """Expected, observed, |difference| / limit and the judged mask as PNGs beside the results."""
        if self.recorder.path is None:
            return {}
        from PIL import Image

        folder = self.recorder.path.parent / "images"
        folder.mkdir(exist_ok=True)
        self._image_count += 1
        stem = f"{self.recorder.path.stem}-{self._image_count}"
        ratio = pixel_ratio(observed, judgement.expected_image, judgement.tolerance_image, judgement.judged_mask)
        pictures = {
            "expected": _to_8bit(judgement.expected_image),
            "observed": _to_8bit(observed),
            "ratio": np.repeat((np.clip(ratio / 2.0, 0.0, 1.0) * 255).astype(np.uint8)[..., None], 3, axis=-1),
            "mask": np.repeat((judgement.judged_mask * 255).astype(np.uint8)[..., None], 3, axis=-1),
        }
        out = {}
        for name, pixels in pictures.items():
            path = folder / f"{stem}-{name}.png"
            Image.fromarray(np.ascontiguousarray(pixels[::-1, :, :3])).save(path)  # GL rows are bottom-up; RGB
            out[name] = f"images/{path.name}"
        # the judged values themselves (bottom-up, as GL), for the report's heatmap, magnifier and pixel readout
        np.savez_compressed(folder / f"{stem}-pixels.npz", expected=judgement.expected_image.astype(np.float32),
                            observed=np.asarray(observed, dtype=np.float32),
                            limit=judgement.tolerance_image.astype(np.float32), mask=judgement.judged_mask)
        out["pixels"] = f"images/{stem}-pixels.npz"
        return out

    def close(self) -> None:
        if self._backend is not None:
            self._backend.close()
        self.recorder.close()


class Check:
    """One test's access to the backend: ``check(scene)`` judges it, ``probe(scene)`` returns raw results."""

    def __init__(self, session: Session, feature: str, test: str, properties: list | None = None):
        self.session = session
        self.feature = feature
        self.test = test
        self.properties = properties  # the test's JUnit properties (pytest's user_properties), if any
        self.failed = False  # once a failure is raised, hypothesis is shrinking: later cases are its attempts
        self.known: dict[str, int] = {}

    def _judged(self, scene: Scene, judgement: Judgement, result: Any) -> Judgement:
        """Record a judgement (known deviations already recognised) and steer hypothesis by its error."""
        self.record(scene, judgement, result)
        if judgement.status == Status.KNOWN:
            self._count_known(judgement)
            if judgement.model_worst_ratio is not None:  # steer by the distance from the model, not from GL 2.1
                _target(replace(judgement, worst_ratio=judgement.model_worst_ratio))
        else:
            _target(judgement)
        return judgement

    def _count_known(self, judgement: Judgement) -> None:
        """Count a known case under its deviations' names, in the test's JUnit properties too."""
        name = "+".join(judgement.known)
        self.known[name] = self.known.get(name, 0) + 1
        if self.properties is not None:
            self.properties[:] = [p for p in self.properties if p[0] != "litmus_known"]
            self.properties.append(("litmus_known", "; ".join(f"{k}: {n}" for k, n in self.known.items())))

    def _raise(self, scene: Scene, failing: Sequence[Judgement]) -> None:
        __tracebackhide__ = True
        self.failed = True
        raise AssertionError(failure_message(self.feature, self.session.backend_name, scene, failing))

    def probe(self, scene: Scene, probe: str = "point", **opts: Any):  # -> ProbeResult
        """The raw probe result (colours, GL errors, queried state) for tests that judge state themselves."""
        return self.session.run_probe(probe, scene, **opts)

    def check(self, scene: Scene, probes: Sequence[str] = VERTEX_PROBES) -> list[Judgement]:
        """Run the scene through each requested vertex probe, judge, record; raise AssertionError on failure."""
        __tracebackhide__ = True
        judgements = []
        for probe in (p for p in probes if p in self.session.probes):
            judgement, result, sent = self.session.scene_verdict(scene, probe, feature=self.feature, test=self.test)
            if result is None:
                judgements.append(self.unsupported(sent, probe, judgement.detail))
                continue
            judgements.append(self._judged(sent, judgement, result))
        failing = [j for j in judgements if j.status >= Status.FAIL]
        if failing:
            self._raise(scene, failing)
        return judgements

    def check_image(self, scene: Scene, size: tuple[int, int] | None = None) -> PixelJudgement | None:
        """Render the scene's triangles and judge the interior pixels; raise AssertionError on failure."""
        __tracebackhide__ = True
        if "image" not in self.session.probes:
            return None
        judgement, result, scene = self.session.scene_verdict(scene, "image", feature=self.feature, test=self.test,
                                                              size=size)
        if result is None:
            return self.unsupported(scene, "image", judgement.detail)  # type: ignore[return-value]
        judgement = self._judged(scene, judgement, result)
        if judgement.status >= Status.FAIL:
            self._raise(scene, [judgement])
        return judgement  # type: ignore[return-value]

    def check_state(self, scene: Scene, expected: dict[str, Any], *, rel: float = 1e-5, abs_: float = 1e-6,
                    errors: Sequence[tuple[str, str]] = ()) -> Any:
        """Compare what GL reports back (state paths like ``lights.0.position``) and the GL errors it raised.

        ``errors``: (fragment of the call's text, GL error name) pairs that must each appear; any other GL
        error is a failure. Numbers match within ``abs_ + rel * |expected|``.
        """
        __tracebackhide__ = True
        sent, reason = self.session.as_sent(scene, "point", exact=True)
        if reason:
            self.unsupported(scene, "state", reason)
            return None
        capabilities = self.session.capabilities
        expected = {path: want for path, want in expected.items() if capabilities.reports(path)}
        result = self.session.run_probe("point", sent)
        if result.status not in ("ok", "gl-error"):
            judgement = self._judged(scene, self._recognised(scene, result, Judgement(
                verdict_of_probe_status(result.status), "state", detail=result.detail)), result)
            if judgement.status >= Status.FAIL:
                self._raise(scene, [judgement])
            return result
        problems = []
        for path, want in expected.items():
            got = _lookup(result.state, path)
            if not _matches(got, want, rel, abs_):
                problems.append(f"{path}: GL reports {got!r}, expected {want!r}")
        seen = [(e.get("call", ""), e.get("error", "")) for e in result.gl_errors]
        for fragment, error in errors:
            if not any(fragment in call and error == err for call, err in seen):
                problems.append(f"expected {error} from a call containing {fragment!r}; GL raised {seen or 'nothing'}")
        for call, err in seen:
            if not any(f in call and e == err for f, e in errors):
                problems.append(f"unexpected {err} from {call}")
        status = Status.FAIL if problems else Status.PASS
        judgement = Judgement(status, "state", vertices=len(expected) + len(errors), failed=len(problems),
                              rule=f"state: |GL - expected| <= {abs_:g} + {rel:g} |expected|; GL errors exactly "
                              "those expected", detail="; ".join(problems))
        judgement = self._judged(scene, self._recognised(scene, result, judgement), result)
        if judgement.status >= Status.FAIL:
            self._raise(scene, [judgement])
        return result

    def _recognised(self, scene: Scene, result: Any, judgement: Judgement) -> Judgement:
        """A state check's judgement, known deviations recognised (a coarse expectation may mask it)."""
        return recognise(scene, result, judgement, self.session.expectations, feature=self.feature, test=self.test)

    def check_stream(self, stream: CallStream, *, image: bool = True) -> StreamJudgement:
        """Run a call stream on the backend (the "calls" probe), judge every draw, query and GL error against
        the oracle's state machine, and the pixels when ``image``; record; raise AssertionError on failure."""
        __tracebackhide__ = True
        judgement, result = self.session.stream_verdict(stream, feature=self.feature, test=self.test, image=image)
        if result is None:
            self._record_stream(stream, judgement, None)
            return judgement
        if judgement.status == Status.KNOWN:
            self._count_known(judgement)
        _target(judgement)
        self._record_stream(stream, judgement, result)
        if judgement.status >= Status.FAIL:
            self.failed = True
            raise AssertionError(stream_failure_message(self.feature, self.session.backend_name, stream, judgement))
        return judgement

    def _replay_stream(self, deviation: Deviation) -> None:
        """A state-machine deviation's minimal stream: known is as expected, a pass against GL 2.1 is fixed."""
        __tracebackhide__ = True

        stream = deviation.stream
        assert stream is not None
        execution = self.session.execute(stream)
        result = self.session.run_probe(STREAM_PROBE, stream, size=None)
        exact = judge_stream(stream, execution, result)
        judgement = recognise_stream(stream, execution, result, self.session.expectations.error_models, None,
                                     self.session.limits())
        fixed = exact.status <= Status.AMBIGUOUS
        if fixed:
            judgement = fixed_verdict(exact, deviation, self.session.expectations, self.session.allow_fixed)
        elif judgement.status == Status.KNOWN:
            judgement.exact_status = exact.status.label
            self._count_known(judgement)
        self._record_stream(stream, judgement, result, deviation=deviation.name, fixed=fixed)
        if judgement.status >= Status.FAIL:
            self.failed = True
            raise AssertionError(stream_failure_message(self.feature, self.session.backend_name, stream, judgement))

    def _record_stream(self, stream: CallStream, judgement: StreamJudgement, result: Any, **extra: Any) -> None:
        details: dict[str, Any] = dict(extra)
        if self.failed and not _final_example():
            details["shrinking"] = True
        if judgement.status != Status.PASS:
            details["stream"] = stream_to_json(stream)
            details["gl_errors"] = getattr(result, "gl_errors", [])
            px = judgement.pixels
            if px is not None and px.status >= Status.FAIL and px.expected_image is not None:
                details["images"] = self.session.save_images(px, result.image)
        self.session.recorder.write_case(self._case(judgement, details))

    def _case(self, judgement: Judgement, details: dict[str, Any]) -> Case:
        return Case.of_judgement(judgement.as_dict(), feature=self.feature, test=self.test,
                                 backend=self.session.backend_name, **details)

    def replay(self, deviation: Deviation) -> None:
        """Run a known deviation's minimal scene through the probes that see it: known (or ambiguous) is as
        expected; a pass against GL 2.1 on every probe means the backend no longer has it (*fixed*, a failure
        unless the session allows it); anything else is a new failure."""
        __tracebackhide__ = True
        if deviation.stream is not None:
            self._replay_stream(deviation)
            return
        assert deviation.scene is not None
        scene = deviation.scene
        probes = [p for p in deviation.probes if p in self.session.probes]
        reasons = {p: self.session.as_sent(scene, p, exact=True)[1] for p in probes}
        for probe, reason in reasons.items():
            if reason:
                self.unsupported(scene, probe, reason)
        probes = [p for p in probes if not reasons[p]]
        shading = oracle_shading(scene)  # once for every probe, as in check()
        judged = []
        for probe in probes:
            result = self.session.run_probe(probe, scene)
            exact = judge_vertices(scene, result, shading)
            judgement = recognise(scene, result, exact, self.session.expectations, feature=self.feature,
                                  test=self.test, shading=shading)
            judged.append((exact, judgement, result))
        fixed = bool(judged) and all(exact.status <= Status.AMBIGUOUS for exact, _, _ in judged)
        failing = []
        for exact, judgement, result in judged:
            if fixed:
                judgement = fixed_verdict(exact, deviation, self.session.expectations, self.session.allow_fixed)
            self.record(scene, judgement, result, deviation=deviation.name, fixed=fixed)
            if judgement.status == Status.KNOWN:
                self._count_known(judgement)
            if judgement.status >= Status.FAIL:
                failing.append(judgement)
        if failing:
            self._raise(scene, failing)

    def unsupported_feature(self, reason: str) -> None:
        """Record that the backend's API lacks this whole feature (one case, in the column of its probe)."""
        probe = STREAM_PROBE if self.feature in STREAM_FEATURES else "point"
        self.session.recorder.write_case(self._case(Judgement(Status.UNSUPPORTED, probe, detail=reason), {}))

    def unsupported(self, scene: Scene, probe: str, reason: str) -> Judgement:
        """Record that the backend's API cannot run this probe on this scene (nothing was sent)."""
        judgement = Judgement(Status.UNSUPPORTED, probe, detail=reason)
        self.record(scene, judgement, None)
        return judgement

    def record(self, scene: Scene, judgement: Judgement, result: Any, **extra: Any) -> Case:
        """Write one scene's case: the judgement, ``extra`` (a trace's place, a replayed deviation's name), and
        for a case that did not pass its scene, GL errors and images; past MAX_FAILURE_RECORDS_PER_TEST failing
        cases of a test and probe, only two of each one's mismatches."""
        details: dict[str, Any] = dict(extra)
        if self.failed and not _final_example():
            details["shrinking"] = True  # hypothesis's attempt to shrink a failure already raised: not a new case
        shorten = False
        if judgement.status != Status.PASS:
            key = self.test + "/" + judgement.probe
            count = self.session.failure_records.get(key, 0)
            self.session.failure_records[key] = count + 1
            shorten = count >= MAX_FAILURE_RECORDS_PER_TEST and judgement.status in (Status.FAIL, Status.KNOWN)
            details["scene"] = scene_to_json(scene)
            details["gl_errors"] = getattr(result, "gl_errors", [])
            if isinstance(judgement, PixelJudgement) and judgement.expected_image is not None:
                details["images"] = self.session.save_images(judgement, result.image)
        case = self._case(judgement, details)
        if shorten:
            case.details["mismatches"] = case.mismatches[:2]
        self.session.recorder.write_case(case)
        return case


def _final_example() -> bool:
    """Whether hypothesis is running the example it will report (the minimal one), not a shrinking attempt."""
    try:
        from hypothesis.control import current_build_context, currently_in_test_context
    except ImportError:  # pragma: no cover
        return False
    return currently_in_test_context() and bool(getattr(current_build_context(), "is_final", False))


def _target(judgement: Judgement) -> None:
    try:
        from hypothesis import target
        from hypothesis.control import currently_in_test_context
    except ImportError:  # pragma: no cover
        return
    if currently_in_test_context() and np.isfinite(judgement.worst_ratio):
        target(judgement.worst_ratio, label=f"{judgement.probe}: error / tolerance")


def _lookup(state: Any, path: str) -> Any:
    node = state
    for part in path.split("."):
        if isinstance(node, dict):
            node = node.get(part, node.get(int(part)) if part.isdigit() else None)
        else:
            return None
    return node


def _matches(got: Any, want: Any, rel: float, abs_: float) -> bool:
    if isinstance(want, (bool, str)) or want is None:
        return got == want
    try:
        g = np.asarray(got, dtype=np.float64)
        w = np.asarray(want, dtype=np.float64)
    except (TypeError, ValueError):
        return False
    return g.shape == w.shape and bool(np.all(np.abs(g - w) <= abs_ + rel * np.abs(w)))


def _to_8bit(image: np.ndarray) -> np.ndarray:
    return (np.clip(np.asarray(image, dtype=np.float64), 0.0, 1.0) * 255.0 + 0.5).astype(np.uint8)


def failure_message(feature: str, backend: str, scene: Scene, judgements: Sequence[Judgement]) -> str:
    """numpy.testing-style text: the rule, how many mismatched, the worst, then the vertices and the scene."""
    lines = []
    for j in judgements:
        lines.append(f"feature {feature!r}, probe {j.probe!r}, backend {backend!r}: {j.status.label}")
        if j.detail:
            lines.append(f"  {j.detail}")
        if j.status != Status.FAIL:
            continue
        lines.append(f"  tolerance: {j.rule}")
        pct = 100.0 * j.failed / max(j.vertices, 1)
        unit = {"state": "values", "image": "pixels"}.get(j.probe, "vertices")
        lines.append(f"  Mismatched {unit}: {j.failed} / {j.vertices} ({pct:.3g}%)")
        if j.probe != "state":
            lines.append(f"  Max |error| / tolerance: {j.worst_ratio:.4g}")
        for m in j.mismatches[:6]:
            if m.reason:
                continue
            lines.append(f"  vertex {m.vertex} ({m.face}): expected {_fmt(m.expected)}")
            lines.append(f"  {' ' * len(str(m.vertex))}         observed {_fmt(m.observed)}")
            lines.append(f"  {' ' * len(str(m.vertex))}        tolerance {_fmt(m.tolerance)}")
    lines.append("scene: " + json.dumps(scene_to_json(scene)))
    return "\n".join(lines)


def stream_image_size(execution: Any) -> tuple[int, int] | None:
    """The framebuffer a stream's pixels are read from: the extent of the viewports its draws use."""
    ports = [d.scene.viewport for d in execution.draws]
    if not ports:
        return None
    width = max(int(x) + int(w) for x, _, w, _ in ports)
    height = max(int(y) + int(h) for _, y, _, h in ports)
    return (width, height) if 0 < width <= 1024 and 0 < height <= 1024 else None


def stream_failure_message(feature: str, backend: str, stream: CallStream, j: StreamJudgement) -> str:
    """The verdict, what went wrong (draws, queries, errors, pixels) and the stream as C."""
    lines = [f"feature {feature!r}, probe {j.probe!r}, backend {backend!r}: {j.status.label}", f"  {j.detail}"]
    for d in j.draws:
        if d["status"] in ("fail", "gl-error", "crash", "timeout"):
            lines.append(f"  draw {d['draw']} (call {d['call']}, {d['primitive']}): {d['status']}, {d['failed']} of "
                         f"{d['observed']} vertices, worst |error| / tolerance {d['worst_ratio']:.4g}")
            for m in d["mismatches"][:3]:
                if not m["reason"]:
                    lines.append(f"    vertex {m['vertex']} ({m['face']}): expected {_fmt(m['expected'])}, observed "
                                 f"{_fmt(m['observed'])}, tolerance {_fmt(m['tolerance'])}")
    lines += [f"  {p}" for p in j.problems[:10]]
    lines.append(to_c(stream))
    return "\n".join(lines)


def _fmt(values: Sequence[float]) -> str:
    return "[" + ", ".join(f"{v:.7g}" for v in values) + "]"
