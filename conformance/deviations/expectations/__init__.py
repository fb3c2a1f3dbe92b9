"""What a backend is expected to get wrong: its known deviations from GL 2.1, one JSON file per backend.

A deviation with a ``model`` names the models (``conformance.deviations.scene_models``, or one of
``conformance.deviations.stream_models``) that compute what the implementation computes instead: a failing
case whose observation matches the model's prediction is *known* under that deviation's name, and any other
wrong value, even in the same scene, is a new failure. A deviation without a model but with ``test`` (and
optionally ``probe``) is *coarse*: it masks every failure of that (feature, test, probe), and the report says
so. Each deviation's minimal ``scene`` is replayed in every run, so one the implementation no longer has is
reported as fixed. Format: docs/expectations.md.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from functools import cache
from importlib.resources import files
from pathlib import Path
from typing import Any

from conformance.deviations.scene_models import DEVIATIONS
from conformance.deviations.stream_models import STREAM_DEVIATIONS, StreamDeviation
from conformance.vocabulary import FEATURES, PROBES, STREAM_PROBE
from oracle.calls import CallStream, StreamFormatError, stream_from_json
from oracle.scene import Scene, SceneError
from oracle.scene_json import scene_from_json

FORMAT_VERSION = 1


class ExpectationsError(ValueError):
    """An expectations file that cannot be used: the message names the file, the field and what is allowed."""


@dataclass(frozen=True)
class Deviation:
    """One known deviation: its name, the feature that owns it, why, and how to recognise it."""

    name: str
    feature: str
    summary: str = ""
    cause: str = ""
    model: tuple[str, ...] = ()  # scene_models / stream_models names; empty for a coarse expectation
    scene: Scene | None = None  # the minimal scene, replayed every run
    probes: tuple[str, ...] = PROBES[:2]  # the probes that can see it (points always take the front colour)
    test: str = ""  # coarse: the test name (without its module path) whose failures it masks
    probe: str = ""  # coarse: only this probe's failures ("" for every probe)
    raw: dict[str, Any] | None = None  # the file's entry as written, for the report
    stream: CallStream | None = None  # or the minimal call stream (a deviation of the state machine)

    @property
    def coarse(self) -> bool:
        return not self.model

    def masks(self, feature: str, test: str, probe: str) -> bool:
        """Whether this coarse expectation covers a case of (feature, test node id, probe)."""
        return (self.coarse and feature == self.feature and short_test_name(test) == self.test
                and self.probe in ("", probe))


@dataclass(frozen=True)
class Expectations:
    """A backend's known deviations, and where they came from ("" for none)."""

    deviations: tuple[Deviation, ...] = ()
    source: str = ""
    backend: str = ""

    @property
    def models(self) -> tuple[Deviation, ...]:
        """The deviations with a model of the lighting equation (conformance.deviations.scene_models)."""
        return tuple(d for d in self.deviations if d.model and all(m in DEVIATIONS for m in d.model))

    @property
    def error_models(self) -> dict[str, StreamDeviation]:
        """Deviation name -> its model of the state machine (conformance.deviations.stream_models)."""
        return {d.name: STREAM_DEVIATIONS[d.model[0]] for d in self.deviations
                if len(d.model) == 1 and d.model[0] in STREAM_DEVIATIONS}

    def run_record(self, allow_fixed: bool) -> dict[str, Any]:
        """What run.json records of them, for the report: the file, the deviations' names, --allow-fixed."""
        return {"source": self.source, "deviations": [d.name for d in self.deviations], "allow_fixed": allow_fixed}

    def named(self, name: str) -> Deviation:
        for d in self.deviations:
            if d.name == name:
                return d
        raise KeyError(f"no deviation named {name!r} in {self.source or 'the expectations'}")


NONE = Expectations()


def short_test_name(nodeid: str) -> str:
    """A test's name without its module path: what runs are matched on ("test_x[param]")."""
    return nodeid.rsplit("::", 1)[-1]


def _problem(where: str, field: str, message: str) -> ExpectationsError:
    return ExpectationsError(f"{where}: {field}: {message}")


def _deviation(entry: Any, where: str, k: int) -> Deviation:
    field = f"deviations[{k}]"
    if not isinstance(entry, dict):
        raise _problem(where, field, "must be an object with name, feature and a model or a test")
    name = entry.get("name")
    if not isinstance(name, str) or not name:
        raise _problem(where, f"{field}.name", "must be a non-empty string")
    feature = entry.get("feature")
    if feature not in FEATURES:
        raise _problem(where, f"{field}.feature", f"{feature!r} is not a feature; allowed: {', '.join(FEATURES)}")
    model = entry.get("model", [])
    stream_model = isinstance(model, list) and len(model) == 1 and model[0] in STREAM_DEVIATIONS
    if not isinstance(model, list) or (not stream_model and any(m not in DEVIATIONS for m in model)):
        raise _problem(where, f"{field}.model", f"{model!r}: must be a list of lighting-equation models from "
                       f"{', '.join(DEVIATIONS)}, or one state-machine deviation from {', '.join(STREAM_DEVIATIONS)}")
    test = entry.get("test", "")
    probe = entry.get("probe", "")
    if not model and not (isinstance(test, str) and test):
        raise _problem(where, field, "needs a model (a list of lighting-equation models) or, for a coarse expectation, "
                       "a test name")
    if not isinstance(test, str):
        raise _problem(where, f"{field}.test", "must be a test name such as 'test_diffuse'")
    if probe not in ("", *PROBES, "state"):
        raise _problem(where, f"{field}.probe", f"{probe!r}: must be one of {', '.join((*PROBES, 'state'))}")
    probes = entry.get("probes", [STREAM_PROBE] if stream_model else list(PROBES[:2]))
    if not isinstance(probes, list) or any(p not in (*PROBES, STREAM_PROBE) for p in probes):
        raise _problem(where, f"{field}.probes", f"{probes!r}: must be a list of {', '.join((*PROBES, STREAM_PROBE))}")
    scene = stream = None
    if "scene" in entry:
        try:
            scene = scene_from_json(entry["scene"])
        except SceneError as exc:
            raise _problem(where, f"{field}.scene", str(exc)) from None
    elif "stream" in entry:
        try:
            stream = stream_from_json(entry["stream"])
        except StreamFormatError as exc:
            raise _problem(where, f"{field}.stream", str(exc)) from None
    elif stream_model:
        raise _problem(where, f"{field}.stream", "a state-machine deviation needs its minimal call stream, replayed "
                       "every run")
    elif model:
        raise _problem(where, f"{field}.scene", "a deviation with a model needs its minimal scene, replayed every run")
    return Deviation(name, feature, str(entry.get("summary", "")), str(entry.get("cause", "")), tuple(model), scene,
                     tuple(probes), test, probe, entry, stream)


def parse_expectations(data: Any, where: str) -> Expectations:
    """Expectations from a parsed JSON document; ExpectationsError names the field that is wrong."""
    if not isinstance(data, dict) or not isinstance(data.get("deviations"), list):
        raise _problem(where, "(top level)", "must be an object with a list 'deviations'")
    version = data.get("version", FORMAT_VERSION)
    if version != FORMAT_VERSION:
        raise _problem(where, "version", f"{version!r}: this litmus reads version {FORMAT_VERSION}")
    deviations = tuple(_deviation(entry, where, k) for k, entry in enumerate(data["deviations"]))
    names = [d.name for d in deviations]
    if len(set(names)) != len(names):
        repeated = sorted(n for n in set(names) if names.count(n) > 1)
        raise _problem(where, "deviations", f"names must be unique: {', '.join(repeated)} appear more than once")
    return Expectations(deviations, where, str(data.get("backend", "")))


def read_expectations(path: str | Path) -> Expectations:
    """An expectations file given by the user (``--expectations FILE``)."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise ExpectationsError(f"{path}: cannot be read: {exc}") from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ExpectationsError(f"{path}: line {exc.lineno} column {exc.colno}: not valid JSON: {exc.msg}") from None
    return parse_expectations(data, str(path))


@cache
def builtin_expectations(backend: str) -> Expectations:
    """The expectations litmus ships for a built-in backend's name (none for any other)."""
    raw = load_expectations(backend)
    if not raw["deviations"]:
        return Expectations(backend=backend)
    return parse_expectations(raw, builtin_source(backend))


def builtin_source(backend: str) -> str:
    """How a run names the built-in expectations file of a backend (its ``source``)."""
    return f"conformance/deviations/expectations/{backend}.json"


def choose_expectations(backend: str, path: str | None = None, none: bool = False) -> Expectations:
    """``--expectations FILE`` for any backend, nothing with ``--no-expectations``, else the built-in file."""
    if none:
        return NONE
    if path:
        return read_expectations(path)
    return builtin_expectations(backend)


def load_expectations(backend: str) -> dict[str, Any]:
    """The built-in expectation file's content as written (the report and the fixtures read it)."""
    path = files("conformance.deviations.expectations") / f"{backend}.json"
    if not path.is_file():
        return {"backend": backend, "deviations": []}
    return json.loads(path.read_text(encoding="utf-8"))


def deviation_scene(name: str, backend: str = "osmesa-llvmpipe") -> Scene:
    scene = builtin_expectations(backend).named(name).scene
    assert scene is not None, f"deviation {name!r} has no scene"
    return scene
