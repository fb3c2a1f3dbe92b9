"""The variation points of the lighting equation: where ``oracle.lighting.shade`` computes something other than
GL 2.1's formula, for a model of an implementation that does.

A ``ShadingVariant`` names nothing of any implementation: each field replaces one step of the equation, and is
left out (None, or the GL value) for GL 2.1. The models that fill them in, with the conditions under which
their implementation takes each replaced step, live outside the oracle (conformance/deviations/). Every point
changes only its own step: where a selector picks no light or face, the result is GL's, computed by the same
code (bit for bit without an error model). A replaced step's own discontinuities are flagged under the names
below and enveloped like GL's ``spot_edge`` and ``specular_gate``.
"""

from __future__ import annotations

from collections.abc import Callable, Collection
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from oracle import tracked as t
from oracle.scene import Material, Scene

# the flags of the replaced steps' own discontinuities (Shading.flags), present when their point is filled in
OVERFLOW_FLAG = "lit_overflow"  # the overflowing specular factor's term within its error bound of float32 overflow
STEP_FLAG = "n_dot_h_zero"  # the stepped specular factor's n.h within its error bound of 0
FREE_GREEN_BLUE_FLAG = "stale_light_product"  # a back colour whose green and blue are free
# float32 overflow in the log domain: exp(y) > FLT_MAX from y = this
FLOAT32_LOG_MAX = float(np.log(np.finfo(np.float32).max))


class OverflowingFactor(NamedTuple):
    """A specular factor that replaces (n.h)^s, computed in a range it can leave (float32's): the factor, capped
    at the largest finite value, and its natural log, from which shade finds where the term overflows."""

    factor: t.Value  # (N,), and 1 where not ``positive``: the limit from the positive side
    log_power: t.Value  # (N,) the factor's natural log, uncapped (0 where not ``positive``)
    positive: np.ndarray  # (N,) where the factor's base n.VP is > 0


StepFactor = tuple[np.ndarray, np.ndarray, np.ndarray]  # (factor, the factor on the step's other side, near the step)


@dataclass(frozen=True)
class ShadingVariant:
    """Replacements for steps of GL 2.1's lighting equation; the default is GL 2.1 itself.

    ``divide_w``: False to light with the eye-space vertex (M v).xyz, its w dropped instead of divided out.
    ``overflowing_lights`` / ``overflowing_factor``: the lights (indices; of the float32-rounded scene whose
    material is the held one) whose specular factor is ``overflowing_factor(n.VP)`` instead of (n.h)^s. Where
    that term overflows float32, every RGB channel it reaches is +inf (a channel where every overflowing term's
    specular product is negative, -inf); flag OVERFLOW_FLAG.
    ``stepped_faces`` / ``stepped_factor``: the faces (of the faces lit) whose specular factor is
    ``stepped_factor(n.h)`` instead of (n.h)^s: a step at n.h = 0, defined on GL's half vector (a variant with
    it raises ValueError for the Phong form); flag STEP_FLAG.
    ``held_material``: the material an implementation holds for a face when drawing starts, instead of
    ``oracle.scene.effective_material``'s (what its glMaterial calls and colour-material stages leave).
    ``free_green_blue``: the back colour ('primary' / 'secondary') whose green and blue may be anything (their
    envelope [0, 1] at every lit vertex, flag FREE_GREEN_BLUE_FLAG), or None; read from the scene as given.
    """

    divide_w: bool = True
    overflowing_lights: Callable[[Scene], Collection[int]] | None = None
    overflowing_factor: Callable[[t.Value], OverflowingFactor] | None = None
    stepped_faces: Callable[[Scene], Collection[str]] | None = None
    stepped_factor: Callable[[t.Value], StepFactor] | None = None
    held_material: Callable[[Scene, str], Material] | None = None
    free_green_blue: Callable[[Scene], str | None] | None = None

    def __post_init__(self) -> None:
        for selector, step in (("overflowing_lights", "overflowing_factor"), ("stepped_faces", "stepped_factor")):
            if (getattr(self, selector) is None) != (getattr(self, step) is None):
                raise ValueError(f"ShadingVariant: {selector} and {step} go together")


GL = ShadingVariant()
"""GL 2.1's equation, every step as the spec has it."""
