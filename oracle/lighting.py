"""The GL 2.1 lighting equation (section 2.14.1), vectorised over vertices, with a per-term breakdown.

For each vertex and light i (notation of the spec; ``a (.) b = max(a.b, 0)``):

    c_pri = e_cm + a_cm*a_cs + sum_i att_i spot_i [a_cm*a_cli + (n (.) VP_i) d_cm*d_cli + f_i (n (.) h_i)^s s_cm*s_cli]

with f_i = 1 where n.VP_i > 0, h_i = VP_i + VPe (local viewer) or VP_i + (0,0,1), and the specular term in
c_sec instead with GL_SEPARATE_SPECULAR_COLOR. Both colours are clamped to [0, 1]; alpha is d_cm's.

Inputs are first rounded to float32 (as GL receives them); the maths is float64 (or float32 for the
``dtype=np.float32`` variant). A scene pays only for the terms it uses: no spot maths at cutoff 180, no
attenuation for directional lights or (1, 0, 0), no specular work where the specular colour is black.

Two places where the direct formula loses accuracy and a stable one is used:
* ``(n.h)^s`` and ``(-VP.s)^e`` near the highlight / cone centre: ``a.b`` of unit vectors is computed as
  ``1 - |a - b|^2 / 2`` and the power as ``exp(s * log1p(-|a - b|^2 / 2))``. The direct form rounds ``a.b``
  to within 2^-53 of 1 and the exponent (up to 128) amplifies that 128-fold; this form keeps the small
  difference exact.
* ``cos(cutoff)`` is computed as ``sin(90 - cutoff)`` (in degrees), exact at 90 and accurate near it.

Discontinuities (the spot-cone edge, and f_i switching the specular term at n.VP = 0) make the true result
either side when an input is within its error bound of the edge. With an ``ErrorModel`` the oracle flags
those vertices and returns the envelope of both sides (``*_lo`` / ``*_hi``). Vertices where the spec's result
is undefined (a light at the vertex, a zero normal under GL_NORMALIZE, a zero half vector, ...) are flagged
separately and their envelope is the whole [0, 1].

``shade(scene, variant=...)`` computes something other than GL 2.1's equation where an ``oracle.shading_variant``
replaces a step of it (the models of implementations that fill one in are outside the oracle): the specular factor
in ``_light_face``, the undivided eye-space vertex in ``eye_geometry``, the material held when drawing starts, a
back colour's free green and blue; each replaced step's own discontinuities are flagged and enveloped like GL's.
"""

from __future__ import annotations

from collections.abc import Callable, Collection
from dataclasses import dataclass, replace

import numpy as np

from oracle import tracked as t
from oracle.float32 import float32_scene
from oracle.geometry import EyeGeometry, Vec, eye_geometry, eye_light, unit
from oracle.gl_ranges import check_gl_ranges
from oracle.scene import Light, Material, Materials, Scene, colour_array_sent
from oracle.shading import (
    FACES,
    GUARANTEED_RANGE,
    FaceShading,
    MaterialColors,
    Shading,
    Terms,
    any_mask,
    beyond_range,
    is_black,
    material_colors,
)
from oracle.shading_variant import (
    FLOAT32_LOG_MAX,
    FREE_GREEN_BLUE_FLAG,
    GL,
    OVERFLOW_FLAG,
    STEP_FLAG,
    OverflowingFactor,
    ShadingVariant,
    StepFactor,
)

SPECULAR_FORMS = ("blinn", "phong")  # GL's half vector, and the lecture's reflection vector (R.V)^n


def _pow_cos(a_minus_b: Vec, scale: t.Value, exponent: float) -> tuple[t.Value, t.Value]:
    """(scale * cos)^exponent where cos = a.b of unit vectors a, b, from a - b (see the module docstring).

    Returns (scale * cos, the power with max(., 0) and 0^0 = 1 applied).
    """
    delta = 0.5 * t.dot3(a_minus_b, a_minus_b)
    cos = scale * (1.0 - delta)
    if exponent == 0.0:
        return cos, np.ones_like(t.value(cos))
    inside = t.value(delta) < 1.0
    safe = t.where(inside, delta, 0.0)
    with np.errstate(divide="ignore"):
        log_scale = t.log(scale) if not np.all(t.value(scale) == 1.0) else 0.0
        powered = t.exp(exponent * (log_scale + t.log1p(-safe)))
    positive = inside & (t.value(cos) > 0.0)
    result = t.where(positive, powered, 0.0)
    if isinstance(cos, t.Tracked):
        # max(cos, 0)^s is 0 where the computed cos <= 0, but the exact cos may be as large as cos + e (a half
        # vector of length 1e-9 has a direction its inputs' rounding does not determine): bound by that
        reach = np.maximum(t.value(cos) + t.error(cos), 0.0)
        with np.errstate(over="ignore"):
            clamped_error = np.where(reach > 0.0, reach**exponent, 0.0)
        result = t.Tracked(t.value(result), np.where(positive, t.error(result), clamped_error), cos.model)
    return cos, result


def _cos_degrees(angle: float, model: t.ErrorModel | None, dtype: type) -> t.Value:
    """cos(angle degrees) as sin((90 - angle) degrees): exact at 90, accurate near it."""
    return t.rounded(dtype(np.sin(np.deg2rad(90.0 - angle))), model)


# ----------------------------------------------------------------------------------------------------------
# The variation points' own terms (oracle.shading_variant)


def _lit_overflow(power: OverflowingFactor, scale: t.Value, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Where the term att * spot * factor overflows float32 (its log beyond FLOAT32_LOG_MAX), and where that is
    within the error bound. A factor of inf overflows even where att * spot = 0 (0 * inf = NaN)."""
    sv = np.broadcast_to(t.value(scale), (n,))
    lift: t.Value = 0.0
    if np.any(sv > 1.0):  # att * spot > 1 (attenuation below 1) can overflow a finite factor
        grown = sv > 1.0
        lift = t.where(grown, t.log(t.where(grown, scale, 1.0)), 0.0)
    total = power.log_power + lift
    margin = t.value(total) - FLOAT32_LOG_MAX
    overflow = power.positive & ((t.value(power.log_power) > FLOAT32_LOG_MAX) | (margin > 0.0))
    edge = power.positive & (np.abs(margin) <= t.error(total))
    return np.broadcast_to(overflow, (n,)), np.broadcast_to(edge, (n,))


@dataclass
class _LightGeometry:
    """Face-independent quantities for one light over all vertices."""

    to_light: Vec  # VP_i unit
    half: Vec  # h_i unit (or the eye vector for the Phong form)
    eye_dir: Vec | None  # VPe unit or (0,0,1): the Phong form's V
    attenuation: t.Value
    spot: t.Value
    spot_alt: t.Value  # the spot factor on the other side of the cone edge
    spot_edge: np.ndarray  # (N,) bool
    undefined: dict[str, np.ndarray]


def _light_geometry(light: Light, geo: EyeGeometry, eye_dir: Vec, n: int, specular: bool, half_matters: bool,
                    model: t.ErrorModel | None, dtype: type) -> _LightGeometry:
    el = eye_light(light, model, dtype)
    undefined: dict[str, np.ndarray] = {}
    if el.directional:
        to_light, zero = unit(tuple(el.position[:3]))
        undefined["zero_light_direction"] = np.broadcast_to(zero, (n,)).copy()
        undefined["beyond_float_range"] = np.broadcast_to(beyond_range(el.position[:3]), (n,)).copy()
        attenuation: t.Value = 1.0
    else:
        w = el.position[3]
        vp = tuple(el.position[k] / w - geo.vertex[k] for k in range(3))
        to_light, at_vertex = unit(vp)
        undefined["light_at_vertex"] = at_vertex
        # a light 1e-19 from the vertex: |VP|^2 = 1e-38 is below float32's normal range (llvmpipe flushes it)
        undefined["beyond_float_range"] = np.broadcast_to(beyond_range(vp), (n,)).copy()
        if light.attenuation == (1.0, 0.0, 0.0):
            attenuation = 1.0
        else:
            k0, k1, k2 = (t.track(dtype(k), model) for k in light.attenuation)
            d2 = t.dot3(vp, vp)
            denom = k0 + k1 * t.sqrt(d2) + k2 * d2
            zero_denom = t.value(denom) == 0.0
            undefined["infinite_attenuation"] = zero_denom
            undefined["beyond_float_range"] |= np.abs(t.value(denom)) < 1.0 / GUARANTEED_RANGE
            attenuation = t.where(zero_denom, 0.0, 1.0 / t.where(zero_denom, 1.0, denom))

    spot: t.Value = 1.0
    spot_alt: t.Value = 1.0
    spot_edge = np.zeros(n, dtype=bool)
    if light.is_spot:
        s_hat, zero_dir = unit(tuple(el.spot_direction))
        undefined["zero_spot_direction"] = np.broadcast_to(zero_dir, (n,)).copy()
        undefined["beyond_float_range"] = undefined.get("beyond_float_range", np.zeros(n, dtype=bool)) | \
            beyond_range(el.spot_direction)
        # P_iV . s^ with P_iV = -VP_i: computed as 1 - |VP_i + s^|^2 / 2 (both unit)
        summed = tuple(to_light[k] + s_hat[k] for k in range(3))
        sdot, powered = _pow_cos(summed, 1.0, float(light.spot_exponent))
        margin = sdot - _cos_degrees(float(light.spot_cutoff), model, dtype)
        inside = t.value(margin) >= 0.0
        spot_edge = np.broadcast_to(np.abs(t.value(margin)) <= t.error(margin), (n,)).copy()
        spot = t.where(inside, powered, 0.0)
        spot_alt = t.where(inside, 0.0, powered)

    half = eye_dir
    if specular:
        h = tuple(to_light[k] + eye_dir[k] for k in range(3))
        half, zero_half = unit(h)
        if half_matters:
            undefined["degenerate_half"] = np.broadcast_to(zero_half, (n,)).copy()
    return _LightGeometry(to_light, half, eye_dir, attenuation, spot, spot_alt, spot_edge, undefined)


def _light_face(lg: _LightGeometry, light: Light, normal: Vec, normal_unit: Vec, normal_length: t.Value,
                colors: MaterialColors, specular_form: str, model: t.ErrorModel | None,
                dtype: type, overflowing: Callable[[t.Value], OverflowingFactor] | None = None,
                stepped: Callable[[t.Value], StepFactor] | None = None) -> dict:
    """One light's terms for one face (normal already negated for the back face).

    ``choices``: the specular term's values on every side of its flagged edges (the envelope's inputs).
    ``overflowing`` / ``stepped``: the specular factor of n.VP / of n.h that replaces GL's (oracle.shading_variant).
    """
    ndotl = t.dot3(normal, lg.to_light)
    gate = t.value(ndotl) > 0.0
    ambient = t.rounded(colors.ambient * np.asarray(light.ambient[:3], dtype=dtype), model)
    d_prod = t.rounded(colors.diffuse * np.asarray(light.diffuse[:3], dtype=dtype), model)
    s_prod = t.rounded(colors.specular * np.asarray(light.specular[:3], dtype=dtype), model)
    diffuse = _col(t.maximum0(ndotl)) * d_prod
    n = len(gate)
    zeros = np.zeros(n, dtype=dtype)
    power = overflowing(ndotl) if overflowing is not None else None
    if is_black(t.value(s_prod)):
        beyond = np.zeros(n, dtype=bool)
        if colors.shininess > 0.0 and lg.half is not lg.eye_dir:
            # the term is 0 * (n.h)^s, but (n.h)^s itself may be beyond GL's range (an unnormalised normal
            # raised to a high shininess), and an implementation that overflows gets inf * 0
            diff = tuple(t.value(normal_unit[k]) - t.value(lg.half[k]) for k in range(3))
            with np.errstate(over="ignore"):
                _, powered = _pow_cos(diff, t.value(normal_length), colors.shininess)
            beyond = np.broadcast_to(np.abs(powered) > GUARANTEED_RANGE, (n,))
        return {"ambient": ambient, "diffuse": diffuse, "specular": np.zeros((n, 3), dtype=dtype),
                "specular_on": np.zeros((n, 3), dtype=dtype), "n_dot_vp": ndotl, "n_dot_h": zeros,
                "gate": gate, "gate_edge": np.zeros(n, dtype=bool), "beyond": beyond,
                "choices": [np.zeros((n, 3), dtype=dtype)], "pow_edge": np.zeros(n, dtype=bool), "power": power}
    if specular_form == "blinn":
        diff = tuple(normal_unit[k] - lg.half[k] for k in range(3))
        ndoth, powered = _pow_cos(diff, normal_length, colors.shininess)
    else:  # the lecture's Phong form: R = 2 (n.L) n - L, (R (.) V)^s
        r = tuple(2.0 * ndotl * normal[k] - lg.to_light[k] for k in range(3))
        ndoth = t.dot3(r, lg.eye_dir)
        powered = t.power(ndoth, colors.shininess)
    factor: t.Value = powered if power is None else power.factor
    near_gate = np.abs(t.value(ndotl)) <= t.error(ndotl)
    pow_edge = np.zeros(n, dtype=bool)
    other: np.ndarray | None = None
    if stepped is not None:
        factor, other, edge = stepped(ndoth)
        pow_edge = edge & (gate | near_gate) & np.broadcast_to(np.any(t.value(s_prod) != 0.0, axis=-1), (n,))
    with np.errstate(over="ignore"):  # (n.h)^s beyond GL's range overflows here: flagged as beyond just below
        specular_on = _col(factor) * s_prod
    # the range check is of GL's factor: a model's own values are the implementation's (float32 overflow included)
    beyond = np.broadcast_to(np.abs(t.value(powered)) > GUARANTEED_RANGE, (n,))
    candidates = [t.value(specular_on)]
    if other is not None and pow_edge.any():
        candidates.append(other[:, None] * t.value(s_prod))
    # f_i switches the specular term at n.VP = 0: a discontinuity wherever the term it switches is not 0
    gate_edge = near_gate & np.any(candidates[0] != 0.0, axis=-1)
    for c in candidates[1:]:
        gate_edge |= near_gate & np.any(c != 0.0, axis=-1)
    specular = t.where(gate[:, None], specular_on, 0.0)
    choices = [t.value(specular), *(np.where(gate[:, None], c, 0.0) for c in candidates[1:])]
    if gate_edge.any():
        choices += [np.where(gate[:, None], 0.0, c) for c in candidates]
    return {"ambient": ambient, "diffuse": diffuse, "specular": specular, "specular_on": specular_on,
            "n_dot_vp": ndotl, "n_dot_h": ndoth, "gate": gate, "gate_edge": gate_edge, "beyond": beyond,
            "choices": choices, "pow_edge": pow_edge, "power": power}


def _scaled(scale: t.Value, rgb: t.Value) -> t.Value:
    """A per-vertex (N,) or constant factor times (N, 3) colours."""
    return scale * rgb if np.ndim(t.value(scale)) == 0 else _col(scale) * rgb


def _col(x: t.Value) -> t.Value:
    """(N,) -> (N, 1), to scale RGB triples."""
    if isinstance(x, t.Tracked):
        return t.Tracked(x.v[..., None], np.asarray(x.e)[..., None], x.model)
    return np.asarray(x)[..., None]


def _shade_face(scene: Scene, face: str, colors: MaterialColors, geo: EyeGeometry,
                lights: list[tuple[Light, _LightGeometry]], specular_form: str, model: t.ErrorModel | None,
                dtype: type, undefined: np.ndarray, overflowing: Collection[int] = (),
                variant: ShadingVariant = GL,
                stepped: bool = False) -> tuple[FaceShading, np.ndarray, np.ndarray, dict[str, np.ndarray]]:
    """One face's colours; also its specular-gate flags, beyond-range mask and the replaced steps' flags.

    ``overflowing``: the indices of the lights whose specular factor is ``variant.overflowing_factor``'s,
    ``stepped``: this face's specular factor is ``variant.stepped_factor``'s (oracle.shading_variant).
    """
    n = len(scene.vertices)
    sign = 1.0 if face == "front" else -1.0
    normal = tuple(sign * c for c in geo.normal)
    normal_unit = tuple(sign * c for c in geo.normal_unit)
    separate = scene.light_model.separate_specular

    emission = np.broadcast_to(colors.emission, (n, 3)).astype(dtype)
    scene_ambient = np.broadcast_to(colors.ambient * np.asarray(scene.light_model.ambient[:3], dtype=dtype),
                                    (n, 3)).astype(dtype)
    primary: t.Value = t.track(emission, model) + t.rounded(scene_ambient, model)
    secondary: t.Value = t.track(np.zeros((n, 3), dtype=dtype), model)
    lo_pri = t.value(primary).copy()
    hi_pri = lo_pri.copy()
    lo_sec = np.zeros((n, 3))
    hi_sec = np.zeros((n, 3))
    gate_edge = np.zeros(n, dtype=bool)
    beyond = np.zeros(n, dtype=bool)
    pow_edge = np.zeros(n, dtype=bool)
    overflow = np.zeros(n, dtype=bool)
    overflow_edge = np.zeros(n, dtype=bool)
    # per channel: every light whose term overflows (or may) has a negative specular product there, so the
    # overflowed sum is -inf (clamped to 0) rather than +inf or NaN (clamped to 1)
    overflow_negative = np.ones((n, 3), dtype=bool)
    overflow_seen = np.zeros(n, dtype=bool)
    parts: dict[str, list[np.ndarray]] = {k: [] for k in ("ambient", "diffuse", "specular", "attenuation", "spot",
                                                          "n_dot_vp", "n_dot_h")}
    for light, lg in lights:
        terms = _light_face(lg, light, normal, normal_unit, geo.normal_length, colors, specular_form, model, dtype,
                            variant.overflowing_factor if light.index in overflowing else None,
                            variant.stepped_factor if stepped else None)
        scale = lg.attenuation * lg.spot
        if terms["power"] is not None:
            over, edge = _lit_overflow(terms["power"], scale, n)
            overflow |= over
            overflow_edge |= edge
            reached = over | edge
            negative = np.broadcast_to(np.asarray(colors.specular) * np.asarray(light.specular[:3]) < 0.0, (n, 3))
            overflow_negative = np.where(reached[:, None], overflow_negative & negative, overflow_negative)
            overflow_seen |= reached
        pow_edge |= terms["pow_edge"]
        base = terms["ambient"] + terms["diffuse"]
        spec = terms["specular"]
        if separate:
            primary = primary + _scaled(scale, base)
            secondary = secondary + _scaled(scale, spec)
        else:
            primary = primary + _scaled(scale, base + spec)
        gate_edge |= terms["gate_edge"]
        beyond |= terms["beyond"]
        # the envelope over both sides of every flagged edge of this light
        # each side with its own error bound: the side not taken (inside a spot cone, say, where the exponent
        # amplifies every error) may be far less certain than the one computed
        low_pri, high_pri, low_sec, high_sec = [], [], [], []
        b, b_err = t.value(base), t.error(base)
        sp_err = np.broadcast_to(t.error(terms.get("specular_on", terms["specular"])), (n, 3))
        near_edge = np.broadcast_to(lg.spot_edge | terms["gate_edge"], (n,))[:, None]  # only flagged vertices widen
        spot_choices = [lg.spot, lg.spot_alt] if lg.spot_edge.any() else [lg.spot]
        for spot_v in spot_choices:
            side = lg.attenuation * spot_v
            sv = np.broadcast_to(t.value(side), (n,))[:, None]
            se = np.broadcast_to(t.error(side), (n,))[:, None]
            for sp in terms["choices"]:
                pri, pri_err = (b, b_err) if separate else (b + sp, b_err + sp_err)
                sec, sec_err = (sp, sp_err) if separate else (np.zeros((n, 3)), np.zeros((n, 3)))
                for value_, err_, low, high in ((pri, pri_err, low_pri, high_pri), (sec, sec_err, low_sec, high_sec)):
                    centre = sv * value_
                    spread = np.where(near_edge, _product_bound(sv, se, err_) + _product_bound(value_, err_, se), 0.0)
                    low.append(centre - spread)
                    high.append(centre + spread)
        lo_pri += np.minimum.reduce(low_pri)
        hi_pri += np.maximum.reduce(high_pri)
        lo_sec += np.minimum.reduce(low_sec)
        hi_sec += np.maximum.reduce(high_sec)
        for k in ("ambient", "diffuse", "specular"):
            parts[k].append(np.broadcast_to(t.value(terms[k]), (n, 3)))
        parts["attenuation"].append(np.broadcast_to(t.value(lg.attenuation), (n,)))
        parts["spot"].append(np.broadcast_to(t.value(lg.spot), (n,)))
        parts["n_dot_vp"].append(np.broadcast_to(t.value(terms["n_dot_vp"]), (n,)))
        parts["n_dot_h"].append(np.broadcast_to(t.value(terms["n_dot_h"]), (n,)))

    alpha = np.broadcast_to(colors.alpha, (n,)).astype(dtype)
    pri_v, pri_e = t.value(primary), t.error(primary)
    sec_v, sec_e = t.value(secondary), t.error(secondary)
    model_flags: dict[str, np.ndarray] = {}
    if overflowing:
        model_flags[OVERFLOW_FLAG] = overflow_edge
        negative = overflow_negative & overflow_seen[:, None]
        if separate:
            sec_v, sec_e, lo_sec, hi_sec = _overflowed_colour(sec_v, sec_e, lo_sec, hi_sec, overflow, overflow_edge,
                                                              negative)
        else:
            pri_v, pri_e, lo_pri, hi_pri = _overflowed_colour(pri_v, pri_e, lo_pri, hi_pri, overflow, overflow_edge,
                                                              negative)
    if stepped:
        model_flags[STEP_FLAG] = pow_edge
    undefined = undefined | beyond
    lo_pri = np.where(undefined[:, None], -np.inf, lo_pri)
    hi_pri = np.where(undefined[:, None], np.inf, hi_pri)
    lo_sec = np.where(undefined[:, None], -np.inf, lo_sec)
    hi_sec = np.where(undefined[:, None], np.inf, hi_sec)

    def rgba(rgb: np.ndarray, a: np.ndarray | float) -> np.ndarray:
        return np.concatenate([rgb, np.broadcast_to(a, (n,))[:, None]], axis=1)

    sec_alpha = np.ones(n, dtype=dtype)  # the alpha of c_sec is 1 (2.14.1)
    pri_unclamped = rgba(pri_v, alpha)
    sec_unclamped = rgba(sec_v, sec_alpha)
    zero = np.zeros(n)

    def stacked(key: str, shape: tuple[int, ...]) -> np.ndarray:
        return np.stack(parts[key]) if parts[key] else np.zeros(shape, dtype=dtype)

    return FaceShading(
        primary=np.clip(pri_unclamped, 0.0, 1.0),
        secondary=np.clip(sec_unclamped, 0.0, 1.0),
        primary_unclamped=pri_unclamped,
        secondary_unclamped=sec_unclamped,
        primary_error=rgba(pri_e, zero),
        secondary_error=rgba(sec_e, zero),
        primary_lo=np.clip(rgba(lo_pri, alpha), 0.0, 1.0),
        primary_hi=np.clip(rgba(hi_pri, alpha), 0.0, 1.0),
        secondary_lo=np.clip(rgba(lo_sec, sec_alpha), 0.0, 1.0),
        secondary_hi=np.clip(rgba(hi_sec, sec_alpha), 0.0, 1.0),
        terms=Terms(emission=emission, scene_ambient=scene_ambient,
                    ambient=stacked("ambient", (0, n, 3)), diffuse=stacked("diffuse", (0, n, 3)),
                    specular=stacked("specular", (0, n, 3)), attenuation=stacked("attenuation", (0, n)),
                    spot=stacked("spot", (0, n)), n_dot_vp=stacked("n_dot_vp", (0, n)),
                    n_dot_h=stacked("n_dot_h", (0, n))),
    ), gate_edge, beyond, model_flags


def _overflowed_colour(v: np.ndarray, e: np.ndarray, lo: np.ndarray, hi: np.ndarray, overflow: np.ndarray,
                       edge: np.ndarray, negative: np.ndarray) -> tuple[np.ndarray, ...]:
    """The colour an overflowing specular factor's term reaches: where it overflows float32 the RGB is inf, or
    NaN (0 * inf, inf - inf), which an implementation's clamp takes to 1; +inf stands for both. A channel where every
    overflowing term has a negative specular product (``negative``) is -inf instead, clamped to 0. Near the
    threshold (``edge``) the envelope spans both sides: the finite side computed (the factor capped at float32's
    largest value) and the overflowed one.

    Such a factor makes values far beyond 1 common, with bounds to match: where the whole interval v +- e clamps to the
    same end, the clamped colour is exact and its bound 0 (else every saturated vertex would go unjudged)."""
    over, near = overflow[:, None], edge[:, None]
    inf = np.where(negative, -np.inf, np.inf)  # the overflowed value of each channel
    v = np.where(over | (np.isnan(v) & ~negative), inf, v)
    e = np.where(over | (v - e >= 1.0) | (v + e <= 0.0), 0.0, e)
    lo = np.where(over & ~near & ~negative, np.inf, np.where((over | near) & negative, -np.inf, lo))
    hi = np.where((over | near) & ~negative, np.inf, np.where(over & ~near & negative, -np.inf, hi))
    return v, e, lo, hi


def _unlit(scene: Scene, dtype: type) -> Shading:
    n = len(scene.vertices)
    color = scene.vertices.color.astype(dtype)
    sec = np.tile(np.asarray([0.0, 0.0, 0.0, 1.0], dtype=dtype), (n, 1))
    zeros = np.zeros((n, 4), dtype=dtype)
    empty = Terms(np.zeros((n, 3)), np.zeros((n, 3)), *(np.zeros((0, n, 3)),) * 3, *(np.zeros((0, n)),) * 4)
    face = FaceShading(np.clip(color, 0.0, 1.0), sec, color, sec, zeros, zeros, np.clip(color, 0.0, 1.0),
                       np.clip(color, 0.0, 1.0), sec, sec, empty)
    return Shading(face, face, ())



def _product_bound(x: np.ndarray, x_error: np.ndarray, bound: np.ndarray) -> np.ndarray:
    """|x| * bound, the share of a product's error bound that the other factor's ``bound`` contributes. An x of
    exactly 0 without error (a spot factor outside the cone, a colour term of 0) contributes exactly 0, even
    against an unbounded (inf) other factor; an x of 0 that carries an error of its own, against inf, is
    unbounded (inf, as oracle.tracked reads 0 * inf). numpy's 0 * inf alone is NaN, which would lose the
    vertex's envelope."""
    with np.errstate(invalid="ignore"):
        product = np.abs(x) * bound
    return np.where((x == 0.0) & (x_error == 0.0), 0.0, np.fmin(product, np.inf))


def shade(scene: Scene, *, specular: str = "blinn", dtype: type = np.float64,
          error_model: t.ErrorModel | None = None, terms: bool = True, variant: ShadingVariant = GL) -> Shading:
    """Light every vertex of ``scene`` as GL 2.1 specifies.

    ``specular``: "blinn" (GL's half vector) or "phong" (the lecture's reflection-vector form).
    ``dtype``: np.float64 (the oracle) or np.float32 (the float32 variant).
    ``error_model``: propagate an error bound per output and flag vertices near discontinuities
    (bounds.GL_ERROR for GL's tolerance, bounds.FLOAT64 for the oracle's own rounding).
    ``terms=False``: leave out the per-term breakdown (``FaceShading.terms`` is None); float64 GL-form
    scenes without an error model then take the compiled fast path (oracle/fast.py), whose arrays are
    read-only and may be shared (``primary_lo is primary`` where no vertex is undefined).
    ``variant``: steps of the equation replaced (oracle.shading_variant; ``GL`` is GL 2.1), what a model of an
    implementation computes instead (conformance/deviations/ builds them by deviation name). Any other variant
    takes the general path, with bounds and flags as usual (a replaced step's own edges flagged under
    oracle.shading_variant's names); it combines with float32. A stepped specular factor is defined on GL's half
    vector: with the Phong form it raises ValueError (the other steps apply to it as they stand).
    Raises SceneError if GL would reject the scene's values.
    """
    if specular not in SPECULAR_FORMS:
        raise ValueError(f"specular = {specular!r}: must be one of {SPECULAR_FORMS}")
    if specular != "blinn" and variant.stepped_factor is not None:
        raise ValueError(f"a stepped specular factor models n.h, GL's half vector: it does not apply to "
                         f"specular = {specular!r}")
    check_gl_ranges(scene)
    free = variant.free_green_blue(scene) if variant.free_green_blue is not None else None  # the history unspent
    if variant.held_material is not None:
        scene = _held_material(scene, variant.held_material)  # before float32_scene: which calls are emitted counts
    scene = float32_scene(scene)
    if not scene.lighting:
        return _unlit(scene, dtype)
    if variant == GL and not terms and error_model is None and dtype is np.float64 and specular == "blinn":
        # imported on first use: ``import oracle`` stays free of numba, and fast.py's numeric literals stay out
        # of the pool of source constants hypothesis draws from until a fast-path call loads them
        from oracle.fast import shade_fast

        fast = shade_fast(scene)
        if fast is not None:
            return fast
    n = len(scene.vertices)
    geo = eye_geometry(scene, error_model, dtype, divide_w=variant.divide_w)
    lights = scene.enabled_lights
    faces = FACES if scene.light_model.two_side else ("front",)
    colors = {face: material_colors(scene, face, dtype) for face in faces}
    overflowing = frozenset(variant.overflowing_lights(scene)) if variant.overflowing_lights is not None else ()
    stepped = frozenset(variant.stepped_faces(scene)) if variant.stepped_faces is not None else frozenset()
    if scene.light_model.local_viewer:
        eye_dir, eye_at_vertex = unit(tuple(-c for c in geo.vertex))
    else:
        eye_dir, eye_at_vertex = (0.0, 0.0, 1.0), np.zeros(n, dtype=bool)

    undefined = dict(geo.undefined)
    light_geo = []
    for light in lights:
        needs_specular = any(not is_black(colors[f].specular * np.asarray(light.specular[:3])) for f in faces)
        # the half vector is also wanted for the range check of (n.h)^s where the specular colour is black
        wants_half = specular == "blinn" and (needs_specular or any(colors[f].shininess > 0.0 for f in faces))
        lg = _light_geometry(light, geo, eye_dir, n, wants_half, needs_specular, error_model, dtype)
        if needs_specular:
            lg.undefined["eye_at_vertex"] = eye_at_vertex
        light_geo.append((light, lg))
        for name, mask in lg.undefined.items():
            undefined[name] = undefined.get(name, np.zeros(n, dtype=bool)) | mask
    undefined_mask = any_mask(undefined, n)
    shaded = {}
    gate_edge = np.zeros(n, dtype=bool)
    model_flags = {name: np.zeros(n, dtype=bool) for name, on in (
        (OVERFLOW_FLAG, variant.overflowing_factor is not None), (STEP_FLAG, variant.stepped_factor is not None)) if on}
    for face in faces:
        shaded[face], edge, beyond, face_flags = _shade_face(scene, face, colors[face], geo, light_geo, specular,
                                                             error_model, dtype, undefined_mask, overflowing,
                                                             variant, face in stepped)
        gate_edge |= edge
        for name, mask in face_flags.items():
            model_flags[name] |= mask
        if beyond.any():
            undefined["beyond_float_range"] = undefined.get("beyond_float_range", np.zeros(n, dtype=bool)) | beyond
    undefined_mask = any_mask(undefined, n)
    spot_edge = np.zeros(n, dtype=bool)
    for _, lg in light_geo:
        spot_edge |= lg.spot_edge
    flags = {"spot_edge": spot_edge & ~undefined_mask, "specular_gate": gate_edge & ~undefined_mask}
    flags.update({name: mask & ~undefined_mask for name, mask in model_flags.items()})
    if variant.free_green_blue is not None:
        flags[FREE_GREEN_BLUE_FLAG] = np.full(n, free is not None and bool(lights)) & ~undefined_mask
        if flags[FREE_GREEN_BLUE_FLAG].any():
            shaded["back"] = _free_green_blue(shaded["back"], free, flags[FREE_GREEN_BLUE_FLAG])
    front = shaded["front"]
    return Shading(front, shaded.get("back", front), tuple(li.index for li in lights), flags,
                   {k: v for k, v in undefined.items() if v.any()})


def _held_material(scene: Scene, held_material: Callable[[Scene, str], Material]) -> Scene:
    """The scene with the material the implementation holds after its colour-material calls as its glMaterial
    state, the history then spent; without per-vertex colours the tracked properties are that material's too
    (colour material off)."""
    held = Materials(*(held_material(scene, face) for face in FACES))
    cm = scene.color_material
    return replace(scene, material=held, color_material=replace(cm, history=(),
                                                                enabled=cm.enabled and colour_array_sent(scene)))


def _free_green_blue(back: FaceShading, colour: str, where: np.ndarray) -> FaceShading:
    """The back face with its ``colour``'s green and blue free: envelope [0, 1] where flagged."""
    lo, hi = getattr(back, f"{colour}_lo").copy(), getattr(back, f"{colour}_hi").copy()
    lo[where, 1:3] = 0.0
    hi[where, 1:3] = 1.0
    return replace(back, **{f"{colour}_lo": lo, f"{colour}_hi": hi})
