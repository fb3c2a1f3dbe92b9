"""Time limits for tests whose subject is a timeout, derived from the machine as loaded now, so that a test's
verdict never depends on how fast or how busy the machine is (CI runners are shared: .ci/load makes one)."""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from typing import Any

HEALTHY_MARGIN = 10.0
"""How many times a healthy round trip, measured now, a hang's time limit allows."""
HEALTHY_FLOOR_S = 3.0


def limit_from_healthy(round_trip: Callable[[], object], margin: float = HEALTHY_MARGIN,
                       floor_s: float = HEALTHY_FLOOR_S) -> float:
    """``round_trip`` (a healthy request to a fresh worker, first-use costs included) timed now, times
    ``margin``, at least ``floor_s``. The fault under test hangs for ever, so it meets any limit; a healthy
    request meets this one whatever the machine's speed or load, since the limit scales with them."""
    start = time.monotonic()
    round_trip()
    return round(max(floor_s, margin * (time.monotonic() - start)), 1)


def fresh_worker_limit(name: str, probe: str, healthy: Sequence[Any]) -> float:
    """The hang limit for backend ``name``: a healthy batch's round trip through ``probe`` in a fresh worker,
    after one worker has filled the disk caches every later worker reads (numba's kernels, Mesa's shaders), with
    limit_from_healthy's margin. Every worker a faulty batch restarts pays the same first-use costs."""
    from conformance.backends import open_backend

    with open_backend(name, timeout_s=600) as warm:
        getattr(warm, probe)(healthy)
    with open_backend(name, timeout_s=600) as fresh:
        return limit_from_healthy(lambda: getattr(fresh, probe)(healthy))
