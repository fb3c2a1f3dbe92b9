"""How much of a traced program litmus judges: its lit draws, how many of them are judged, and why the others are
not, each cause counted once per draw ("glColor3ubv at call N: litmus does not model it" from every call of it
becomes one cause, "glColor3ubv: litmus does not model it: 120 draws").

A trace in which no lit draw is judged is never a pass (``litmus trace`` exits 1 and says so), and
``--min-judged FRACTION`` makes partial coverage fail too."""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

from conformance.trace.draws import FrameDraws, cause_of, not_judged

MAX_CAUSES_SAID = 3  # causes named in the summary line; the trace's page lists them all


@dataclass(frozen=True)
class Coverage:
    """``judged`` of ``lit`` lit draws judged; ``causes``: each cause and the lit draws it keeps from being judged,
    most first (a draw with two causes counts under both)."""

    lit: int
    judged: int
    causes: dict[str, int] = field(default_factory=dict)

    @property
    def fraction(self) -> float:
        return self.judged / self.lit if self.lit else 0.0

    def line(self) -> str:
        """"J of N lit draws judged", with the first causes of the rest and their counts."""
        text = f"{self.judged} of {self.lit} lit draw{'s' if self.lit != 1 else ''} judged"
        said = [f"{cause}: {n} draw{'s' if n != 1 else ''}" for cause, n in list(self.causes.items())[:MAX_CAUSES_SAID]]
        more = len(self.causes) - len(said)
        if said:
            text += " (not judged: " + "; ".join(said) + (f"; {more} more causes" if more > 0 else "") + ")"
        return text

    def to_json(self) -> dict[str, Any]:
        return {"lit": self.lit, "judged": self.judged, "causes": dict(self.causes)}


def coverage(per_frame: Sequence[FrameDraws]) -> Coverage:
    """The coverage of one trace's draws (``conformance.trace.draws.frame_draws``)."""
    lit = [d for fd in per_frame for d in fd.draws if d.scene.lighting]
    causes: Counter[str] = Counter()
    for d in lit:
        reason = not_judged(d)
        if reason:
            causes.update(list(dict.fromkeys(cause_of(r) for r in reason.split("; ") if r)))
    return Coverage(len(lit), sum(1 for d in lit if not not_judged(d)), dict(causes.most_common()))


def combined(parts: Iterable[Coverage]) -> Coverage:
    """Several traces' coverage as one."""
    parts = list(parts)
    causes: Counter[str] = Counter()
    for p in parts:
        causes.update(p.causes)
    return Coverage(sum(p.lit for p in parts), sum(p.judged for p in parts), dict(causes.most_common()))
