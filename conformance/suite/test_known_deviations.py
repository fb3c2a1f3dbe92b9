"""Every run replays each known deviation's minimal scene (the backend's expectations,
conformance/deviations/expectations/): still as its model predicts is as expected; a pass against GL 2.1 means
the backend no longer has it, which fails the run until the expectations are updated (unless --allow-fixed);
any other value is a new failure."""

from __future__ import annotations

from conformance.deviations.expectations import Deviation


def test_known_deviation(litmus, known_deviation: Deviation) -> None:
    litmus.replay(known_deviation)
