"""Deviation names -> the oracle's variation points filled in: the ``ShadingVariant`` that
``oracle.lighting.shade(scene, variant=...)`` computes a set of known deviations with.

Each model of ``scene_models.DEVIATIONS`` fills the points its cause replaces, with Mesa's conditions for
where it applies (``scene_models``) and its replaced terms (LIT's specular factors, here); models combine, each
filling its own points.
"""

from __future__ import annotations

from collections.abc import Collection
from dataclasses import replace
from functools import cache, partial

import numpy as np

from conformance.deviations.color_material import held_material
from conformance.deviations.scene_models import (
    COLOR_MATERIAL_SWITCH,
    LIT_EXPONENT_LIMIT,
    check_deviations,
    light_has_attenuation,
    shininess_is_zero,
    stale_back_product,
)
from oracle import tracked as t
from oracle.geometry import eye_light
from oracle.scene import Scene, colour_array_sent
from oracle.shading_variant import FLOAT32_LOG_MAX, GL, OverflowingFactor, ShadingVariant, StepFactor

SELF_POWER = "attenuated_zero_shininess_lit"
W_UNDIVIDED = "eye_w_undivided"
POW_ZERO = {"front": "zero_shininess_lit_pow_front", "back": "zero_shininess_lit_pow_back"}
BACK_RED_ONLY = "back_light_product_red_only"


def shading_variant(names: Collection[str]) -> ShadingVariant:
    """The variant computing deviations ``names`` (from scene_models.DEVIATIONS); ``()`` is GL 2.1. ValueError
    for a bare string or an unknown name."""
    return _variant(check_deviations(names))


@cache
def _variant(chosen: frozenset[str]) -> ShadingVariant:
    variant = GL
    if W_UNDIVIDED in chosen:
        variant = replace(variant, divide_w=False)
    if SELF_POWER in chosen:
        variant = replace(variant, overflowing_lights=_self_power_lights, overflowing_factor=lit_self_power)
    stepped = frozenset(face for face, name in POW_ZERO.items() if name in chosen)
    if stepped:
        variant = replace(variant, stepped_faces=partial(_pow_zero_faces, stepped), stepped_factor=lit_pow_zero)
    if COLOR_MATERIAL_SWITCH in chosen:
        variant = replace(variant, held_material=held_material)
    if BACK_RED_ONLY in chosen:
        variant = replace(variant, free_green_blue=_stale_back_colour)
    return variant


# --------------------------------------------------------------------------------------------------------------
# Where each applies (Mesa's state key, ffvertex_prog.c make_state_key), on the scene shade lights


def _zero_key(scene: Scene) -> bool:
    two_side = scene.light_model.two_side
    back = scene.material.back if two_side else scene.material.front
    return shininess_is_zero(float(scene.material.front.shininess), float(back.shininess), two_side)


def _self_power_lights(scene: Scene) -> frozenset[int]:
    """attenuated_zero_shininess_lit: the lights with an attenuation factor, where the shininess-is-zero key is
    set."""
    if not _zero_key(scene):
        return frozenset()
    return frozenset(light.index for light in scene.enabled_lights if light_has_attenuation(
        light.is_spot, float(t.value(eye_light(light).position[3])), light.attenuation))


def _pow_zero_faces(faces: frozenset[str], scene: Scene) -> frozenset[str]:
    """zero_shininess_lit_pow_*: the faces (of ``faces``) with shininess 0, where the key is not set."""
    if _zero_key(scene):
        return frozenset()
    return frozenset(f for f in faces if float(getattr(scene.material, f).shininess) == 0.0)


def _stale_back_colour(scene: Scene) -> str | None:
    """back_light_product_red_only's cause: the back colour it reaches, if any."""
    cm = scene.color_material
    return stale_back_product(scene.lighting and scene.light_model.two_side, cm.enabled, cm.face, cm.mode,
                              scene.light_model.separate_specular, colour_array_sent(scene))


# --------------------------------------------------------------------------------------------------------------
# The replaced terms


def lit_self_power(d: t.Value) -> OverflowingFactor:
    """LIT's specular factor on (d, d, d, d), d = n.VP: d^clamp(d, -128, 128) for d > 0 (llvmpipe's pow is
    exp2(y log2 x)), with tracked bounds; 1 where d <= 0 (the limit from d > 0, the other side of GL's gate).

    The factor is capped at float32's largest value: beyond it Mesa has inf (``lit_overflow``), and the cap is
    the finite side of that edge.
    """
    dv = t.value(d)
    positive = dv > 0.0
    base = t.where(positive, d, 1.0)
    exponent = t.where(dv > LIT_EXPONENT_LIMIT, LIT_EXPONENT_LIMIT, base)
    log_power = exponent * t.log(base)
    capped = t.where(t.value(log_power) > FLOAT32_LOG_MAX, FLOAT32_LOG_MAX, log_power)
    return OverflowingFactor(t.where(positive, t.exp(capped), 1.0), log_power, positive)


def lit_pow_zero(n_dot_h: t.Value) -> StepFactor:
    """LIT's pow(max(n.h, 0), 0) on llvmpipe (pow(0, y) = 0): (factor, the factor on the other side of n.h = 0,
    where n.h is within its error bound of 0)."""
    v = t.value(n_dot_h)
    factor = (v > 0.0).astype(v.dtype)
    edge = np.abs(v) <= t.error(n_dot_h)
    return factor, np.where(edge, 1.0 - factor, factor).astype(v.dtype), edge
