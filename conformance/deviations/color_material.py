"""Mesa 22.3's colour-material buffering: the material it holds after a history of glColorMaterial, glColor and
glMaterial calls, where a switch of the tracked face or property can drop the pending colour (deviation
color_material_switch_alternates of the scene models, color_material_switch_in_stream of the stream models).

``MesaMaterialState`` follows Mesa's light.c _mesa_ColorMaterial and the vbo module's copy-to-current call by
call; ``mesa_color_material`` runs litmus's scene calls through it, ``held_material`` a scene's history.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import replace

import numpy as np

from oracle.scene import MATERIAL_COLORS, Material, Scene, effective_material

MAX_SHININESS = 128.0  # glMaterialf(GL_SHININESS) outside [0, 128] is GL_INVALID_VALUE and sets nothing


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


class MesaMaterialState:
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

    # The calls of a call stream beyond litmus's scene calls (conformance.deviations.stream_models runs them)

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


def mesa_color_material(material: Mapping[Key, Color], pending: Mapping[Key, Color], shininess_calls: Iterable[float],
                        stages: Iterable[tuple[str, str, Iterable[float]]], final: tuple[str, str]) -> dict[Key, Color]:
    """Mesa's material after litmus's colour-material calls (what glGetMaterialfv returns before drawing).

    ``material``: every (face, property)'s value before the stages, ``pending``: those set by a glMaterial call
    (still buffered in vbo), ``shininess_calls``: the values of the glMaterialf(GL_SHININESS) calls emitted,
    ``stages``: (face, mode, colour) in order, ``final``: the last glColorMaterial's (face, mode), with
    GL_COLOR_MATERIAL enabled. The call order is oracle/scene_calls.py's: glColorMaterial(stage 0), glEnable,
    glColor(stage 0), then per later stage glColorMaterial and glColor, then glColorMaterial(final); with no
    stages glColorMaterial(final), then glEnable. Values are rounded to float32 (what GL stores and compares).
    """
    mesa = MesaMaterialState(material, pending, shininess_calls)
    for k, (face, mode, color) in enumerate(stages):
        mesa.color_material(face, mode)
        if k == 0:
            mesa.enable()
        mesa.color(color)
    mesa.color_material(*final)
    if not mesa.enabled:
        mesa.enable()
    return mesa.query()


def held_material(scene: Scene, face: str) -> Material:
    """The material Mesa holds for ``face`` when drawing starts (what its glGetMaterialfv returns): with colour
    material enabled, every face's colours after the history's calls as Mesa runs them; else GL's."""
    mat = effective_material(scene, face)
    if not scene.color_material.enabled:
        return mat
    held = _mesa_material(scene)
    return replace(mat, **{p: held[(face, p)] for p in MATERIAL_COLORS})


def _mesa_material(scene: Scene) -> dict[Key, Color]:
    """Every face's colours after the history's calls as Mesa runs them (``mesa_color_material``).

    oracle/scene_calls.py emits a glMaterial call for each property that differs from GL's default on some face, so
    those are the values buffered when the stages start.
    """
    default = Material()
    faces = {f: getattr(scene.material, f) for f in ("front", "back")}
    material = {(f, p): getattr(m, p) for f, m in faces.items() for p in MATERIAL_COLORS}
    pending = {k: c for k, c in material.items() if c != getattr(default, k[1])}
    shininess_calls = [m.shininess for m in faces.values() if m.shininess != default.shininess]
    cm = scene.color_material
    stages = [(stage.face, stage.mode, stage.color) for stage in cm.history]
    return mesa_color_material(material, pending, shininess_calls, stages, (cm.face, cm.mode))
