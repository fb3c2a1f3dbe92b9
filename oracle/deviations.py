"""Known deviations as executable models: what a GL implementation computes instead of GL 2.1, by name.

``oracle.lighting.shade(scene, deviations=(...))`` and ``oracle.scene.effective_material(scene, face,
deviations=(...))`` take names from ``DEVIATIONS``. A known bug is then recognised by its predicted wrong value,
and any other wrong value is new. Every model changes only what its cause changes: where the cause does not
apply, the result is GL's, computed by the same code (bit for bit without an error model).

The models are Mesa 22.3.6's (src/mesa/main/ffvertex_prog.c and light.c, as llvmpipe runs them; the research
behind them is in conformance/expectations/osmesa-llvmpipe.json). This module holds the data of each model, its
conditions and the colour-material replay; the lighting code calls them where its GL formula is replaced
(oracle.lighting, which also holds the models' few tracked terms, oracle.geometry, oracle.scene). It imports
nothing of the oracle, so that the scene model can use it and stay free of the error-tracking arithmetic.

Where a model has a discontinuity GL's equation does not (n.h = 0 switching a factor 0 <-> 1, float32
overflow), the vertices within their error bound of it are flagged, under the names in ``DEVIATION_FLAGS``,
and their envelope covers both sides, as GL's own ``spot_edge`` and ``specular_gate``.
"""

from __future__ import annotations

from collections.abc import Collection, Iterable, Mapping

import numpy as np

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
        "(oracle.scene.effective_material: every property, tracked ones included, as glGetMaterialfv returns "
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
MAX_SHININESS = 128.0  # glMaterialf(GL_SHININESS) outside [0, 128] is GL_INVALID_VALUE and sets nothing
# float32 overflow in the log domain: exp2(x) is inf on llvmpipe from x = 128, exp(y) > FLT_MAX from y = this
FLOAT32_LOG_MAX = float(np.log(np.finfo(np.float32).max))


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


# --------------------------------------------------------------------------------------------------------------
# color_material_switch_alternates

Key = tuple[str, str]  # (face, property): 'front' / 'back', 'emission' / 'ambient' / 'diffuse' / 'specular'
Color = tuple[float, ...]
_FACES = {"front": ("front",), "back": ("back",), "front_and_back": ("front", "back")}
_MODES = {"emission": ("emission",), "ambient": ("ambient",), "diffuse": ("diffuse",), "specular": ("specular",),
          "ambient_and_diffuse": ("ambient", "diffuse")}
_DEFAULT_STATE = ("front_and_back", "ambient_and_diffuse")  # glColorMaterial's initial face and mode
_WHITE = (1.0, 1.0, 1.0, 1.0)  # the initial current colour


def _f32(color: Iterable[float]) -> Color:
    return tuple(float(np.float32(x)) for x in color)


def tracked_keys(face: str, mode: str) -> tuple[Key, ...]:
    """The material properties glColorMaterial(face, mode) tracks (Mesa's _ColorMaterialBitmask)."""
    return tuple((f, p) for f in _FACES[face] for p in _MODES[mode])


class _MesaMaterialState:
    """The part of Mesa's context a colour-material history touches: the material, the current colour, what
    the vbo module holds pending (glColor / glMaterial outside glBegin/glEnd are buffered), and two
    ctx->Driver.NeedFlush bits: S (FLUSH_STORED_VERTICES) and U (FLUSH_UPDATE_CURRENT)."""

    def __init__(self, material: Mapping[Key, Color], pending: Mapping[Key, Color], shininess_calls: Iterable[float]):
        self.material = {k: _f32(c) for k, c in material.items()}
        self.pending_material = {k: _f32(c) for k, c in pending.items()}
        self.pending_color: Color | None = None
        self.current = _WHITE
        # S and U going into the stages: a glMaterial call outside glBegin/glEnd is buffered like glColor
        self.stored = False
        self.update = bool(pending) or any(0.0 <= s <= MAX_SHININESS for s in shininess_calls)
        self.state = _DEFAULT_STATE
        self.enabled = False

    def _copy_to_current(self) -> None:  # vbo_exec_copy_to_current
        self.material.update(self.pending_material)
        changed = self.pending_color is not None and self.pending_color != self.current
        if self.pending_color is not None:
            self.current = self.pending_color
        if changed and self.enabled:
            self._update_color_material()

    def _update_color_material(self) -> None:  # _mesa_update_color_material(ctx, Current color)
        for key in tracked_keys(*self.state):
            self.material[key] = self.current

    def _flush_vertices(self) -> None:  # FLUSH_VERTICES: a full flush only while S is set
        if self.stored:
            self._copy_to_current()
            self.pending_material, self.pending_color = {}, None
            self.stored = self.update = False

    def _flush_current(self) -> None:  # FLUSH_CURRENT: leaves NeedFlush = ~FLUSH_UPDATE_CURRENT, so S is set
        if self.update:
            self._copy_to_current()
            self.update, self.stored = False, True

    def color_material(self, face: str, mode: str) -> None:  # _mesa_ColorMaterial
        if (face, mode) == self.state:
            return
        self._flush_vertices()
        self.state = (face, mode)
        if self.enabled:
            self._flush_current()
            self._update_color_material()

    def enable(self) -> None:  # glEnable(GL_COLOR_MATERIAL)
        self._flush_vertices()
        self._flush_current()
        self.enabled = True
        self._update_color_material()

    def color(self, color: Iterable[float]) -> None:  # glColor4fv outside glBegin/glEnd
        self.pending_color = _f32(color)
        self.update = True

    def query(self) -> dict[Key, Color]:  # glGetMaterialfv flushes first
        self._flush_vertices()
        self._flush_current()
        return dict(self.material)

    # The calls of a call stream beyond litmus's scene calls (oracle.stream_deviations runs them)

    def disable(self) -> None:  # glDisable(GL_COLOR_MATERIAL) while enabled
        self._flush_vertices()
        self._flush_current()
        self.enabled = False

    def attribute(self) -> None:  # glNormal (or another vertex attribute) outside glBegin/glEnd: buffered
        self.update = True

    def material_call(self, values: Mapping[Key, Color]) -> None:  # a valid glMaterial outside glBegin/glEnd
        self.pending_material.update({k: _f32(c) for k, c in values.items()})
        self.update = True

    def state_change(self) -> None:  # a call that changes other state: FLUSH_VERTICES
        self._flush_vertices()

    def current_query(self) -> None:  # glGetFloatv of a current attribute: FLUSH_CURRENT
        self._flush_current()

    def begin(self) -> None:  # glBegin, after the probe's marker: attributes set outside are flushed in full
        self._flush_vertices()
        if self.pending_color is not None or self.pending_material:
            self.stored = True
            self._flush_vertices()

    def end(self, vertices: int) -> None:  # glEnd: stored vertices to flush, if it had any
        self.stored = self.stored or vertices > 0


MesaMaterialState = _MesaMaterialState  # for oracle.stream_deviations, which runs it over call streams


def mesa_color_material(material: Mapping[Key, Color], pending: Mapping[Key, Color], shininess_calls: Iterable[float],
                        stages: Iterable[tuple[str, str, Iterable[float]]], final: tuple[str, str]) -> dict[Key, Color]:
    """Mesa's material after litmus's colour-material calls (what glGetMaterialfv returns before drawing).

    ``material``: every (face, property)'s value before the stages, ``pending``: those set by a glMaterial call
    (still buffered in vbo), ``shininess_calls``: the values of the glMaterialf(GL_SHININESS) calls emitted,
    ``stages``: (face, mode, colour) in order, ``final``: the last glColorMaterial's (face, mode), with
    GL_COLOR_MATERIAL enabled. The call order is conformance/glcalls.py's: glColorMaterial(stage 0), glEnable,
    glColor(stage 0), then per later stage glColorMaterial and glColor, then glColorMaterial(final); with no
    stages glColorMaterial(final), then glEnable. Values are rounded to float32 (what GL stores and compares).
    """
    mesa = _MesaMaterialState(material, pending, shininess_calls)
    for k, (face, mode, color) in enumerate(stages):
        mesa.color_material(face, mode)
        if k == 0:
            mesa.enable()
        mesa.color(color)
    mesa.color_material(*final)
    if not mesa.enabled:
        mesa.enable()
    return mesa.query()
