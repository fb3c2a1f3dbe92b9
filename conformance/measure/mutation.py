"""The mutation score: does every feature catch the defects it owns (conformance/defects.py)?

``caught(defect, feature, profile)`` runs the feature's own suite tests (conformance/suite/test_<feature>.py,
every test function of the module, explicit examples included, under the hypothesis profile) on the defect's
backend, in this process, through the same harness a ``litmus run`` uses (its judge, its ``target()``
steering, the same frozen hypothesis constants), and says whether any test failed. In the ci profile
(derandomised) the answer is the same every time; in the dev profile each call draws anew, so repeated calls
measure the dev catch rate. Shrinking is left out: it changes the failing scene, not whether one was found.

``visible_share(defect, feature, samples)`` draws scenes from the feature's strategy (derandomised) and counts
those in which the defect's output differs from the oracle's beyond tolerance on a probe the feature reads.
"""

from __future__ import annotations

import importlib
import inspect
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from typing import Any

from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

from conformance.defects import DEFECTS, Defect, owned_by
from conformance.feature_scenes import FEATURE_STRATEGIES, SPLIT_STRATEGIES, shaded_triangles
from conformance.harness import Check, Session
from conformance.strategies import REGIONS
from conformance.verdict.scene import judge_image, judge_vertices, oracle_shading
from conformance.vocabulary import PROBES, VERTEX_PROBES, Status
from oracle.scene import Scene

IMAGE_FEATURES = ("shading_interpolation",)
"""Features judged on the image probe rather than the vertex probes."""


def _strategies(feature: str) -> list[st.SearchStrategy[Scene]]:
    """The scene strategy of each of the feature's tests: its main one, the tests split off it
    (feature_scenes.SPLIT_STRATEGIES), one per region for hard_regions (a test per region)."""
    if feature == "hard_regions":
        return [REGIONS[name]() for name in sorted(REGIONS)]
    main = FEATURE_STRATEGIES[feature]() if feature in FEATURE_STRATEGIES else \
        shaded_triangles() if feature == "shading_interpolation" else None
    return [s for s in (main, *(make() for make in SPLIT_STRATEGIES.get(feature, {}).values())) if s is not None]


def _profile(profile: str) -> settings:
    """The suite's hypothesis profile (conformance/plugin.py) without its shrink phase."""
    from conformance.plugin import register_profiles

    register_profiles()
    base = settings.get_profile(profile)
    return settings(base, phases=[p for p in base.phases if p != Phase.shrink])


def suite_tests(feature: str) -> list[tuple[str, Callable[..., None], dict[str, Any]]]:
    """(name, function, extra arguments) for every test of conformance/suite/test_<feature>.py, one entry per
    ``pytest.mark.parametrize`` value."""
    module = importlib.import_module(f"conformance.suite.test_{feature}")
    out = []
    for name, fn in sorted(vars(module).items()):
        if not (name.startswith("test_") and inspect.isfunction(fn)):
            continue
        cases: list[dict[str, Any]] = [{}]
        for mark in getattr(fn, "pytestmark", []):
            if mark.name == "parametrize":
                names = [n.strip() for n in mark.args[0].split(",")] if isinstance(mark.args[0], str) else \
                    list(mark.args[0])
                values = [v if len(names) > 1 else (v,) for v in mark.args[1]]
                cases = [{**c, **dict(zip(names, getattr(v, "values", v), strict=True))} for c in cases
                         for v in values]
        out += [(f"{name}[{'-'.join(map(str, c.values()))}]" if c else name, fn, c) for c in cases]
    return out


_loaded: dict[str, str] = {}


def load_suite(profile: str) -> None:
    """Import every suite module under ``profile`` (hypothesis binds a test's settings when the module is
    imported, as pytest's ``--hypothesis-profile`` does before collection), then freeze the literals
    hypothesis mixes into draws as ``litmus run`` does, so the ci profile draws the scenes a ``litmus run``
    draws. One profile per process: ValueError for another once loaded."""
    if _loaded:
        if _loaded["profile"] != profile:
            raise ValueError(f"the suite is loaded under profile {_loaded['profile']!r}: {profile!r} needs a new "
                             "process")
        return
    import sys

    from conformance.plugin import freeze_hypothesis_constants
    from conformance.vocabulary import FEATURES, STREAM_FEATURES

    if any(name.startswith("conformance.suite.test_") for name in sys.modules):
        raise ValueError("the suite modules are already imported, under settings not chosen here")
    previous = settings.get_current_profile_name()
    settings.register_profile("litmus-mutation", _profile(profile))
    settings.load_profile("litmus-mutation")
    try:
        for feature in FEATURES:
            if feature not in STREAM_FEATURES:
                importlib.import_module(f"conformance.suite.test_{feature}")
        importlib.import_module("conformance.suite.test_call_streams")
    finally:
        settings.load_profile(previous)
    freeze_hypothesis_constants()
    _loaded["profile"] = profile


def caught(defect: Defect, feature: str, profile: str = "ci") -> bool:
    """Whether some test of ``feature`` fails on ``defect``'s backend under ``profile``."""
    load_suite(profile)
    session = Session(defect.name, PROBES, None, backend=defect.backend())
    try:
        for name, fn, extra in suite_tests(feature):
            check = Check(session, feature=feature, test=f"{feature}::{name}")
            try:
                fn(litmus=check, **extra)
            except (AssertionError, BaseExceptionGroup):  # one failure, or several distinct ones
                if not check.failed:
                    raise
            if check.failed:
                return True
        return False
    finally:
        session.close()


def _visible(defect_backend: Any, feature: str, scene: Scene) -> bool:
    """Whether the defect's output for ``scene`` fails the judge on a probe ``feature`` reads."""
    from conformance.backends import run_probe

    shading = oracle_shading(scene)
    if feature in IMAGE_FEATURES:
        result = run_probe(defect_backend, "image", [scene])[0]
        return judge_image(scene, result, shading).status >= Status.FAIL
    return any(judge_vertices(scene, run_probe(defect_backend, probe, [scene])[0], shading).status >= Status.FAIL
               for probe in VERTEX_PROBES)


def visible_shares(feature: str, samples: int, defects: Sequence[Defect] | None = None) -> dict[str, float]:
    """Per defect owned by ``feature``: the share of ``samples`` derandomised draws in which the defect shows
    (fails the judge), in the feature's test that shows it most (``_strategies``: its main test, a test split
    off it for a narrow corner, a hard region's own test). Empty where the feature has no scene strategy."""
    strategies = _strategies(feature)
    chosen = list(defects if defects is not None else owned_by(feature))
    if not strategies or not chosen:
        return {}
    best = {d.name: 0.0 for d in chosen}
    for strategy in strategies:
        for name, share in _shares(strategy, feature, samples, chosen).items():
            best[name] = max(best[name], share)
    return best


def _shares(strategy: st.SearchStrategy[Scene], feature: str, samples: int,
            chosen: Sequence[Defect]) -> dict[str, float]:
    backends = {d.name: d.backend() for d in chosen}
    shown = {d.name: 0 for d in chosen}
    drawn = [0]

    @settings(max_examples=samples, derandomize=True, database=None, deadline=None, phases=[Phase.generate],
              suppress_health_check=list(HealthCheck))
    @given(scene=strategy)
    def draw(scene: Scene) -> None:
        drawn[0] += 1
        for name, backend in backends.items():
            shown[name] += _visible(backend, feature, scene)

    draw()
    return {name: count / max(drawn[0], 1) for name, count in shown.items()}


@dataclass
class FeatureScore:
    """One feature's row: which of its defects its tests caught, in how many of the runs."""

    feature: str
    owned: list[str]
    caught: dict[str, int] = field(default_factory=dict)  # defect -> runs in which the feature failed
    runs: int = 1
    visible: dict[str, float] = field(default_factory=dict)
    seconds: float = 0.0

    @property
    def caught_every_run(self) -> list[str]:
        return [d for d in self.owned if self.caught.get(d, 0) == self.runs]

    @property
    def score(self) -> float:
        return len(self.caught_every_run) / len(self.owned) if self.owned else 1.0

    @property
    def rate(self) -> float:
        """Share of defect x run pairs caught."""
        total = len(self.owned) * self.runs
        return sum(self.caught.values()) / total if total else 1.0

    def as_dict(self) -> dict[str, Any]:
        return {"feature": self.feature, "owned": self.owned, "caught": self.caught, "runs": self.runs,
                "score": self.score, "rate": self.rate, "visible": self.visible, "seconds": round(self.seconds, 2)}


def owning_features(features: Sequence[str] | None = None) -> list[str]:
    owners = sorted({f for d in DEFECTS.values() for f in d.owners})
    return [f for f in owners if features is None or f in features]


def score_features(features: Sequence[str] | None = None, profile: str = "ci", runs: int = 1,
                   samples: int = 0) -> Iterator[FeatureScore]:
    """Each owning feature's score (``runs`` runs of every owned defect), with visible shares when ``samples``."""
    for feature in owning_features(features):
        start = time.perf_counter()
        owned = owned_by(feature)
        row = FeatureScore(feature, [d.name for d in owned], runs=runs)
        for d in owned:
            row.caught[d.name] = sum(caught(d, feature, profile) for _ in range(runs))
        if samples:
            row.visible = visible_shares(feature, samples, owned)
        row.seconds = time.perf_counter() - start
        yield row
