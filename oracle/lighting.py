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
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from oracle import tracked as t
from oracle.float32 import float32_scene
from oracle.geometry import EyeGeometry, Vec, eye_geometry, eye_light, unit
from oracle.gl_ranges import check_gl_ranges
from oracle.scene import Light, Scene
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
                dtype: type) -> dict[str, t.Value | np.ndarray]:
    """One light's terms for one face (normal already negated for the back face)."""
    ndotl = t.dot3(normal, lg.to_light)
    gate = t.value(ndotl) > 0.0
    ambient = t.rounded(colors.ambient * np.asarray(light.ambient[:3], dtype=dtype), model)
    d_prod = t.rounded(colors.diffuse * np.asarray(light.diffuse[:3], dtype=dtype), model)
    s_prod = t.rounded(colors.specular * np.asarray(light.specular[:3], dtype=dtype), model)
    diffuse = _col(t.maximum0(ndotl)) * d_prod
    n = len(gate)
    zeros = np.zeros(n, dtype=dtype)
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
                "gate": gate, "gate_edge": np.zeros(n, dtype=bool), "beyond": beyond}
    if specular_form == "blinn":
        diff = tuple(normal_unit[k] - lg.half[k] for k in range(3))
        ndoth, powered = _pow_cos(diff, normal_length, colors.shininess)
    else:  # the lecture's Phong form: R = 2 (n.L) n - L, (R (.) V)^s
        r = tuple(2.0 * ndotl * normal[k] - lg.to_light[k] for k in range(3))
        ndoth = t.dot3(r, lg.eye_dir)
        powered = t.power(ndoth, colors.shininess)
    specular_on = _col(powered) * s_prod
    beyond = np.broadcast_to(np.abs(t.value(powered)) > GUARANTEED_RANGE, (n,))
    # f_i switches the specular term at n.VP = 0: a discontinuity wherever the term it switches is not 0
    gate_edge = (np.abs(t.value(ndotl)) <= t.error(ndotl)) & np.any(t.value(specular_on) != 0.0, axis=-1)
    specular = t.where(gate[:, None], specular_on, 0.0)
    return {"ambient": ambient, "diffuse": diffuse, "specular": specular, "specular_on": specular_on,
            "n_dot_vp": ndotl, "n_dot_h": ndoth, "gate": gate, "gate_edge": gate_edge, "beyond": beyond}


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
                dtype: type, undefined: np.ndarray) -> tuple[FaceShading, np.ndarray]:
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
    parts: dict[str, list[np.ndarray]] = {k: [] for k in ("ambient", "diffuse", "specular", "attenuation", "spot",
                                                          "n_dot_vp", "n_dot_h")}
    for light, lg in lights:
        terms = _light_face(lg, light, normal, normal_unit, geo.normal_length, colors, specular_form, model, dtype)
        scale = lg.attenuation * lg.spot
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
        options_pri, options_sec = [], []
        spot_choices = [lg.spot, lg.spot_alt] if lg.spot_edge.any() else [lg.spot]
        gate_choices = [terms["specular"], t.where(terms["gate"][:, None], 0.0, terms["specular_on"])] \
            if terms["gate_edge"].any() else [terms["specular"]]
        for spot_v in spot_choices:
            for spec_v in gate_choices:
                edge_scale = np.broadcast_to(t.value(lg.attenuation) * t.value(spot_v), (n,))[:, None]
                b, sp = t.value(base), t.value(spec_v)
                options_pri.append(edge_scale * (b if separate else b + sp))
                options_sec.append(edge_scale * sp if separate else np.zeros((n, 3)))
        lo_pri += np.minimum.reduce(options_pri)
        hi_pri += np.maximum.reduce(options_pri)
        lo_sec += np.minimum.reduce(options_sec)
        hi_sec += np.maximum.reduce(options_sec)
        for k in ("ambient", "diffuse", "specular"):
            parts[k].append(np.broadcast_to(t.value(terms[k]), (n, 3)))
        parts["attenuation"].append(np.broadcast_to(t.value(lg.attenuation), (n,)))
        parts["spot"].append(np.broadcast_to(t.value(lg.spot), (n,)))
        parts["n_dot_vp"].append(np.broadcast_to(t.value(terms["n_dot_vp"]), (n,)))
        parts["n_dot_h"].append(np.broadcast_to(t.value(terms["n_dot_h"]), (n,)))

    alpha = np.broadcast_to(colors.alpha, (n,)).astype(dtype)
    pri_v, pri_e = t.value(primary), t.error(primary)
    sec_v, sec_e = t.value(secondary), t.error(secondary)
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
    ), gate_edge, beyond


def _unlit(scene: Scene, dtype: type) -> Shading:
    n = len(scene.vertices)
    color = scene.vertices.color.astype(dtype)
    sec = np.tile(np.asarray([0.0, 0.0, 0.0, 1.0], dtype=dtype), (n, 1))
    zeros = np.zeros((n, 4), dtype=dtype)
    empty = Terms(np.zeros((n, 3)), np.zeros((n, 3)), *(np.zeros((0, n, 3)),) * 3, *(np.zeros((0, n)),) * 4)
    face = FaceShading(np.clip(color, 0.0, 1.0), sec, color, sec, zeros, zeros, np.clip(color, 0.0, 1.0),
                       np.clip(color, 0.0, 1.0), sec, sec, empty)
    return Shading(face, face, ())


def shade(scene: Scene, *, specular: str = "blinn", dtype: type = np.float64,
          error_model: t.ErrorModel | None = None, terms: bool = True) -> Shading:
    """Light every vertex of ``scene`` as GL 2.1 specifies.

    ``specular``: "blinn" (GL's half vector) or "phong" (the lecture's reflection-vector form).
    ``dtype``: np.float64 (the oracle) or np.float32 (the float32 variant).
    ``error_model``: propagate an error bound per output and flag vertices near discontinuities
    (bounds.GL_ERROR for GL's tolerance, bounds.FLOAT64 for the oracle's own rounding).
    ``terms=False``: leave out the per-term breakdown (``FaceShading.terms`` is None); float64 GL-form
    scenes without an error model then take the compiled fast path (oracle/fast.py), whose arrays are
    read-only and may be shared (``primary_lo is primary`` where no vertex is undefined).
    Raises SceneError if GL would reject the scene's values.
    """
    if specular not in SPECULAR_FORMS:
        raise ValueError(f"specular = {specular!r}: must be one of {SPECULAR_FORMS}")
    check_gl_ranges(scene)
    scene = float32_scene(scene)
    if not scene.lighting:
        return _unlit(scene, dtype)
    if not terms and error_model is None and dtype is np.float64 and specular == "blinn":
        # imported on first use: ``import oracle`` stays free of numba, and fast.py's numeric literals stay out
        # of the pool of source constants hypothesis draws from until a fast-path call loads them
        from oracle.fast import shade_fast

        fast = shade_fast(scene)
        if fast is not None:
            return fast
    n = len(scene.vertices)
    geo = eye_geometry(scene, error_model, dtype)
    lights = scene.enabled_lights
    faces = FACES if scene.light_model.two_side else ("front",)
    colors = {face: material_colors(scene, face, dtype) for face in faces}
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
    for face in faces:
        shaded[face], edge, beyond = _shade_face(scene, face, colors[face], geo, light_geo, specular, error_model,
                                                 dtype, undefined_mask)
        gate_edge |= edge
        if beyond.any():
            undefined["beyond_float_range"] = undefined.get("beyond_float_range", np.zeros(n, dtype=bool)) | beyond
    undefined_mask = any_mask(undefined, n)
    spot_edge = np.zeros(n, dtype=bool)
    for _, lg in light_geo:
        spot_edge |= lg.spot_edge
    flags = {"spot_edge": spot_edge & ~undefined_mask, "specular_gate": gate_edge & ~undefined_mask}
    front = shaded["front"]
    return Shading(front, shaded.get("back", front), tuple(li.index for li in lights), flags,
                   {k: v for k, v in undefined.items() if v.any()})
