"""Known deviations of the lighting equation, by name: what a GL implementation computes instead of GL 2.1.

``DEVIATIONS`` names and describes each model; ``conformance.deviations.variants.shading_variant(names)`` turns
names into the ``oracle.shading_variant.ShadingVariant`` that ``oracle.lighting.shade(scene, variant=...)``
computes with. A known bug is then recognised by its predicted wrong value, and any other wrong value is new.
Every model changes only what its cause changes: where the cause does not apply, the result is GL's, computed
by the same code (bit for bit without an error model).

The models are Mesa 22.3.6's (src/mesa/main/ffvertex_prog.c and light.c, as llvmpipe runs them; the research
behind them is in conformance/deviations/expectations/osmesa-llvmpipe.json). This module holds the names, the
descriptions and Mesa's conditions for each; it imports nothing of the error-tracking arithmetic, so that the
expectations loader (and the report through it) can check names against it.

Where a model has a discontinuity GL's equation does not (n.h = 0 switching a factor 0 <-> 1, float32
overflow), the vertices within their error bound of it are flagged, under the names in ``DEVIATION_FLAGS``,
and their envelope covers both sides, as GL's own ``spot_edge`` and ``specular_gate``.
"""

from __future__ import annotations

from collections.abc import Collection

DEVIATIONS: dict[str, str] = {
    "attenuated_zero_shininess_lit": (
        "Mesa 'shininess-0-attenuated-specular'. Applies where Mesa's shininess-is-zero flag is set (front "
        "shininess exactly 0 and, with two-sided lighting, back shininess 0 too; see shininess_is_zero) and the "
        "light has an attenuation factor (spot cutoff != 180, or eye-space w != 0 with attenuation != (1, 0, 0)). "
        "Then LIT runs on (d, d, d, d), d = n.VP_i of the face (-n.VP_i for the back face; n as transformed, not "
        "unit unless GL_NORMALIZE), and the face's specular factor is d^clamp(d, -128, 128) where d > 0 (0 "
        "where d <= 0, as GL's f_i), times the usual att_i spot_i s_cm s_cli, instead of (n.h_i)^0 = 1. "
        "Ambient and diffuse are GL's. Modelled overflow: where d^min(d, 128), or att_i spot_i times it, "
        "exceeds float32's range (d > about 26.9), the value is inf and every RGB channel the term reaches "
        "(c_pri, or c_sec with GL_SEPARATE_SPECULAR_COLOR) is inf or 0 * inf = NaN, which llvmpipe clamps to "
        "1: that colour's RGB is 1 (unclamped +inf), even with a black specular colour or att_i spot_i = 0; a "
        "channel where every overflowing term's specular product is negative is -inf instead, clamped to 0. "
        "Flags: 'lit_overflow' within the bound of the overflow threshold; d = 0 is GL's specular_gate."
    ),
    "eye_w_undivided": (
        "Mesa 'vertex-w-not-divided'. The eye-space vertex used for lighting is V = (M v).xyz, its w dropped "
        "instead of divided out: VP_i = P_i - V (the light position is divided by its own w, as in GL), the "
        "distance |P_i - V| in att_i, the spot term -VP_i.s_i, and both half vectors (VP_i + (0, 0, 1), and "
        "VP_i + VPe with VPe = -V / |V| under the local viewer) use it. It changes nothing where w_e = 1, or "
        "where lighting reads no vertex position (directional lights, infinite viewer). A vertex with w_e = 0 "
        "is lit as the finite point V (GL's result there is undefined; the model's is not flagged)."
    ),
    "color_material_switch_alternates": (
        "Mesa 'color-material-switch-drops-color'. The colour-material history is replayed with Mesa's flush "
        "logic (light.c _mesa_ColorMaterial, vbo copy-to-current) for the GL calls litmus emits: glMaterial "
        "calls, glColorMaterial(stage 0), glEnable(GL_COLOR_MATERIAL), glColor(stage 0), then glColorMaterial "
        "and glColor for each later stage and the final glColorMaterial. A switch that changes the tracked "
        "face/mode with no stored-vertices flush pending copies the pending glColor only into the newly "
        "tracked properties; the properties tracked before it keep the colour they took on entering their "
        "stage (white for the first). Pending flushes alternate, so with no glMaterial call emitted switches "
        "1, 3, 5, ... drop the colour, with some glMaterial call switches 2, 4, ... do. The same replay "
        "covers a second effect of that buffering (no stages needed): the glMaterial values are copied again "
        "by the first full flush after glEnable(GL_COLOR_MATERIAL) copied the current colour, so a tracked "
        "property that had a glMaterial call gets that value back (and keeps it unless a glColor copied at "
        "the same flush overwrites it). This changes the material that holds when drawing starts "
        "(the held material: every property, tracked ones included, as glGetMaterialfv returns "
        "it). At draw time the tracked properties come from the vertex colours where litmus sends a colour "
        "array (colours not all white, or after stages); without one Mesa reads them from that material."
    ),
    "zero_shininess_lit_pow_front": (
        "Mesa 'front-face-zero-shininess-two-sided'. Applies where Mesa's shininess-is-zero flag is not set "
        "(two-sided lighting with back shininess != 0) and the front shininess is 0: the front specular "
        "factor is LIT's pow(max(n.h_i, 0), 0) with llvmpipe's pow(0, y) = 0, i.e. 1 where n.h_i > 0 and 0 "
        "where n.h_i <= 0 (n.VP_i > 0; 0 where n.VP_i <= 0 as GL's f_i), instead of GL's 0^0 = 1. Flag "
        "'n_dot_h_zero' within the bound of n.h_i = 0."
    ),
    "zero_shininess_lit_pow_back": (
        "Mesa 'back-face-zero-shininess-lit-pow'. As zero_shininess_lit_pow_front for the back face: two-sided "
        "lighting, front shininess != 0, back shininess 0; the back specular factor is 1 where -n.h_i > 0 and "
        "0 where -n.h_i <= 0 (with -n.VP_i > 0), instead of 1. Flag 'n_dot_h_zero'."
    ),
    "back_light_product_red_only": (
        "Mesa 22.3.6 ffvertex_prog.c:1313 (not in the expectations file yet): with two-sided lighting, a back "
        "ambient, diffuse or specular that is per-vertex (glColorMaterial(GL_BACK, ...) tracking it with vertex "
        "colours sent: not all white, or after colour-material stages, as litmus emits a colour array then) has "
        "its light product a_cli * a_cm (d_cli * d_cm, s_cli * s_cm) computed into the red channel only ('MUL "
        "tmp, WRITEMASK_X'); green and blue are a stale temporary (NaN, clamped to 1, in the research's probes; "
        "0.6932 in litmus's feedback probe). Modelled: red and alpha are GL's; the green and blue of the back "
        "colour that product reaches (c_pri; c_sec for the specular with GL_SEPARATE_SPECULAR_COLOR) may be "
        "anything: their envelope is [0, 1] at every vertex, under the flag 'stale_light_product'. "
        "GL_FRONT_AND_BACK tracking is right (the temporary reused holds the equal front product)."
    ),
}

DEVIATION_FLAGS: dict[str, str] = {
    "n_dot_h_zero": "zero_shininess_lit_pow_*: n.h within its error bound of 0, where the factor switches 0 <-> 1",
    "lit_overflow": "attenuated_zero_shininess_lit: the specular term within its error bound of float32 overflow",
    "stale_light_product": "back_light_product_red_only: the back colour's green and blue are a stale register",
}

COLOR_MATERIAL_SWITCH = "color_material_switch_alternates"
LIT_EXPONENT_LIMIT = 128.0  # LIT clamps its exponent to [-128, 128]


def check_deviations(names: Collection[str]) -> frozenset[str]:
    """The deviation names as a set; ValueError for a bare string or a name not in DEVIATIONS."""
    if isinstance(names, str):
        raise ValueError(f"deviations = {names!r}: must be a collection of names, e.g. ({names!r},)")
    chosen = frozenset(names)
    unknown = sorted(chosen - DEVIATIONS.keys())
    if unknown:
        raise ValueError(f"unknown deviation(s) {unknown}: must be among {sorted(DEVIATIONS)}")
    return chosen


# --------------------------------------------------------------------------------------------------------------
# Mesa's state-key conditions (ffvertex_prog.c make_state_key)


def shininess_is_zero(front: float, back: float, two_side: bool) -> bool:
    """Mesa's material_shininess_is_zero: front shininess 0 and, with two-sided lighting, back shininess 0.

    (Shininess set per vertex, by glMaterial inside glBegin/glEnd, would clear it; litmus never does that.)
    """
    return front == 0.0 and (not two_side or back == 0.0)


def light_has_attenuation(is_spot: bool, eye_w: float, attenuation: tuple[float, float, float]) -> bool:
    """Whether Mesa's shader computes an attenuation factor for the light: a spot light, or a positional one
    (eye-space w != 0) whose attenuation is not (1, 0, 0). Only then does it take LIT's attenuated path."""
    return is_spot or (eye_w != 0.0 and tuple(attenuation) != (1.0, 0.0, 0.0))


# --------------------------------------------------------------------------------------------------------------
# back_light_product_red_only


def stale_back_product(two_side: bool, tracking: bool, face: str, mode: str, separate: bool,
                       colour_array: bool) -> str | None:
    """Which back colour ('primary' / 'secondary') gets a light product with stale green and blue, if any:
    colour material (``tracking``) on GL_BACK alone, for a light product (not emission), with per-vertex
    colours (``colour_array``)."""
    if not (two_side and tracking and face == "back" and mode != "emission" and colour_array):
        return None
    return "secondary" if mode == "specular" and separate else "primary"
