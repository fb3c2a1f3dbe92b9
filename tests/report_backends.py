"""Backends and a hypothesis profile for the report's tests (tests/test_report.py).

``PhongCrashingOnEmission`` gets specular wrong (Phong's reflection vector, like
``tests.broken_backends:PhongInsteadOfBlinn``) and its point probe segfaults on scenes with a material
emission after writing a line to stderr, so one short run of specular_exponent, shading_interpolation and
emission yields vertex failures, image failures and crashes with a signal and stderr for the report to show.

Loaded as a pytest plugin (``-p tests.report_backends``) it also registers the hypothesis profile
``report-quick``: few examples and no shrinking, so a run that fails takes seconds, not the 30 s shrink cap.
"""

from __future__ import annotations

import ctypes
import sys
from collections.abc import Sequence
from typing import Any

from hypothesis import HealthCheck, Phase, settings

from tests.broken_backends import PhongInsteadOfBlinn

CRASH_MESSAGE = "PhongCrashingOnEmission: an emissive material, crashing on purpose"

settings.register_profile(
    "report-quick", max_examples=10, derandomize=True, database=None, deadline=None,
    phases=[Phase.explicit, Phase.generate],
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.function_scoped_fixture,
                           HealthCheck.filter_too_much])


class PhongCrashingOnEmission(PhongInsteadOfBlinn):
    defect = "the lecture's (R.V)^n instead of GL's half vector; the point probe segfaults on emission"

    def point_probe(self, scenes: Sequence[Any]) -> list[Any]:
        for scene in scenes:
            if any(scene.material.front.emission[:3]):
                print(CRASH_MESSAGE, file=sys.stderr, flush=True)
                ctypes.string_at(0)  # SIGSEGV, in the worker process
        return super().point_probe(scenes)
