"""A case: one judged input (a scene on one probe, a call stream, a trace's draw or frame) as litmus records it.

A Case is what the suite (conformance.harness), ``litmus trace`` (conformance.trace.check) and ``litmus fixtures
check`` (conformance.fixtures.check) write to results*.jsonl, one JSON object a line, and what the report
(conformance.report) reads back. It holds the verdict and the measurements every kind of case has (vertices or
pixels judged, failed, ambiguous, the worst |error| / tolerance, the rule that applied, the known deviations that
explain it), and, in ``details``, what one kind of case carries besides: the mismatching vertices, the worst pixel,
a stream's draws, queries, errors and pixels, the scene or stream of a non-passing case, its GL errors and images.

``to_json`` writes a record exactly as ``from_json`` read it, key for key and in the same order, so old results
load and a record read and written again is the same line. This module imports only the vocabulary: the report
reads cases without GL or the judge's maths.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any

from conformance.vocabulary import Status

RECORD_TYPE = "case"
REQUIRED = ("feature", "test", "probe", "status")
"""The keys every case record has (a record from an older litmus may have only these)."""
_MEASURED = ("vertices", "failed", "ambiguous", "worst_ratio", "rule", "detail")
_OPTIONAL = ("backend", *_MEASURED)  # written as read: a record of an older litmus may lack them
_KNOWN = ("known", "coarse", "exact_status", "model_worst_ratio")
_OWN = {"type", "feature", "test", "backend", "status", "probe", *_MEASURED, *_KNOWN}


class CaseFormatError(ValueError):
    """A record that is not a litmus case; the message says what is missing or wrong."""


@dataclass
class Case:
    """One judged input: its verdict, its measurements and what its kind carries (``details``).

    A record of an older litmus may lack the backend or a measurement: those default to what litmus writes for a
    case with nothing judged, and ``missing`` names them, so writing the case again leaves them out."""

    feature: str
    test: str
    status: Status
    probe: str
    backend: str = ""
    vertices: int = 0  # values judged: vertices, pixels or state values
    failed: int = 0
    ambiguous: int = 0
    worst_ratio: float = 0.0  # the largest |observed - expected| / tolerance over the judged values
    rule: str = ""  # the tolerance rule that applied, in words
    detail: str = ""
    # a known case (conformance.verdict.known): the deviations that explain it, whether by a coarse expectation
    # (no model), GL 2.1's own verdict, and the worst error / tolerance against the model's prediction
    known: tuple[str, ...] = ()
    coarse: bool = False
    exact_status: Status | None = None
    model_worst_ratio: float | None = None
    details: dict[str, Any] = field(default_factory=dict)
    missing: tuple[str, ...] = ()  # keys of _OPTIONAL the record read did not have (written again without them)

    @property
    def mismatches(self) -> list[dict[str, Any]]:
        """The values outside their tolerance that were kept, each as recorded."""
        return list(self.details.get("mismatches") or [])

    @property
    def fails(self) -> bool:
        """Whether this case fails a run (FAIL or worse), before asking whether it is a fixed deviation's replay."""
        return self.status >= Status.FAIL

    def to_json(self) -> dict[str, Any]:
        """The results*.jsonl record: type, feature, test, backend, the verdict and measurements, the known
        deviations where there are any, then ``details`` in their order."""
        out: dict[str, Any] = {"type": RECORD_TYPE, "feature": self.feature, "test": self.test}
        if "backend" not in self.missing:
            out["backend"] = self.backend
        out["status"] = self.status.label
        out["probe"] = self.probe
        for key in _MEASURED:
            if key not in self.missing:
                out[key] = getattr(self, key)
        if self.known:
            out["known"] = list(self.known)
        if self.coarse:
            out["coarse"] = True
        if self.exact_status is not None:
            out["exact_status"] = self.exact_status.label
        if self.model_worst_ratio is not None:
            out["model_worst_ratio"] = self.model_worst_ratio
        out.update(self.details)
        return out

    @classmethod
    def from_json(cls, record: Any) -> Case:
        """A case from its record; CaseFormatError if it is not one (not an object, not of type "case", a
        required key missing, a status that is not a verdict's label)."""
        if not isinstance(record, dict):
            raise CaseFormatError("not a litmus results record (a JSON object was expected)")
        missing = [k for k in REQUIRED if k not in record]
        if record.get("type") != RECORD_TYPE or missing:
            raise CaseFormatError(f"not a litmus case record (type {record.get('type')!r}; missing "
                                  f"{', '.join(missing) or 'nothing'}; expected type 'case' with "
                                  f"{', '.join(REQUIRED)})")
        status = parse_status(record["status"])
        exact = record.get("exact_status")
        return cls(feature=record["feature"], test=record["test"], status=status, probe=record["probe"],
                   **{k: record[k] for k in _OPTIONAL if k in record},
                   known=tuple(record.get("known") or ()), coarse=bool(record.get("coarse", False)),
                   exact_status=parse_status(exact) if exact else None,
                   model_worst_ratio=record.get("model_worst_ratio"),
                   details={k: v for k, v in record.items() if k not in _OWN},
                   missing=tuple(k for k in _OPTIONAL if k not in record))

    @classmethod
    def of_judgement(cls, judged: dict[str, Any], *, feature: str, test: str, backend: str,
                     **details: Any) -> Case:
        """A case from a judgement's own JSON (``Judgement.as_dict()``: the verdict, the measurements and what
        its kind carries) and the details a record adds (scene, GL errors, images, a trace's place)."""
        return cls.from_json({"type": RECORD_TYPE, "feature": feature, "test": test, "backend": backend,
                              **judged, **details})


def parse_status(label: Any) -> Status:
    """The verdict a record's status label names; CaseFormatError if it names none."""
    try:
        return Status.from_label(str(label))
    except KeyError:
        raise CaseFormatError(f"status {label!r} is not one of {', '.join(s.label for s in Status)}") from None


def worst_of(verdicts: Iterable[Status | Any], *, known: bool = False) -> Status:
    """The verdict over several (statuses, or cases and judgements with a ``status``): the highest in Status's
    order, PASS for none. ``known``: some difference among them was explained by a known deviation without a
    verdict of its own saying so (a stream's GL errors under an error model), so a verdict below FAIL is KNOWN."""
    worst = max((v if isinstance(v, Status) else v.status for v in verdicts), default=Status.PASS)
    return Status.KNOWN if known and worst < Status.FAIL else worst
