"""What each GL API has: the pieces of state, probes and features a backend's API lacks, and why.

A backend says which API it runs (``describe()["api"]``); anything that API lacks is *unsupported* on it,
never a failure, and the harness neither draws nor sends it. Desktop OpenGL 2.1 lacks nothing this suite
uses. OpenGL ES 1.1 (the common profile, "ES-CM") keeps the lighting equation but drops the pieces below
(OpenGL ES 1.1 specification, "Differences from OpenGL 1.5" in each section).

Imports only the oracle's scene model, so every layer may use it (it sits beside vocabulary.py).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

from oracle.scene import ColorMaterial, Scene

GL_21 = "OpenGL 2.1"
GLES_11 = "OpenGL ES-CM 1.1"

GLES_11_LACKS: Mapping[str, str] = MappingProxyType({
    "local_viewer": "OpenGL ES 1.1 has no GL_LIGHT_MODEL_LOCAL_VIEWER: its viewer is always at infinity",
    "separate_specular": "OpenGL ES 1.1 has no GL_LIGHT_MODEL_COLOR_CONTROL (no separate specular colour)",
    "color_material_modes": "OpenGL ES 1.1 has no glColorMaterial: GL_COLOR_MATERIAL always tracks "
                            "GL_AMBIENT_AND_DIFFUSE of both faces",
    "face_materials": "OpenGL ES 1.1's glMaterial takes only GL_FRONT_AND_BACK: the front and back materials are "
                      "always the same",
    "feedback": "OpenGL ES 1.1 has no feedback mode (glRenderMode, glFeedbackBuffer)",
    "float_framebuffer": "OpenGL ES 1.1 has no floating-point colour buffer, and this implementation offers no "
                         "extension for one",
    "display_lists": "OpenGL ES 1.1 has no display lists",
    "immediate_mode": "OpenGL ES 1.1 has no glBegin/glEnd: it draws only from client arrays (glDrawArrays, "
                      "glDrawElements)",
    "quads": "OpenGL ES 1.1 has no GL_QUADS, GL_QUAD_STRIP or GL_POLYGON primitives",
})
"""Each piece OpenGL ES 1.1 lacks -> the reason the report gives. Rescale normal, two-sided lighting, spot
lights and 8 lights it has."""

FEATURE_NEEDS: Mapping[str, tuple[str, ...]] = MappingProxyType({
    "specular_local_eye_half_angle": ("local_viewer",),
    "separate_specular": ("separate_specular",),
    # the call-stream features draw with glBegin/glEnd and read the stream back through feedback
    "call_order": ("immediate_mode", "feedback"),
    "matrix_stacks": ("immediate_mode", "feedback"),
    "display_lists": ("display_lists", "immediate_mode", "feedback"),
    "immediate_mode": ("immediate_mode", "feedback"),
})
"""Features whose whole subject is a piece some API lacks: unsupported there as a whole, not scene by scene."""

PROBE_NEEDS: Mapping[str, tuple[str, ...]] = MappingProxyType({"feedback": ("feedback",),
                                                               "calls": ("immediate_mode", "feedback")})
STATE_NEEDS: Mapping[str, str] = MappingProxyType({"light_model.local_viewer": "local_viewer",
                                                   "light_model.color_control": "separate_specular"})
"""State paths (as ``Check.check_state`` names them) that only an API with the piece can report."""
QUAD_PRIMITIVES = ("quads", "quad_strip", "polygon")


@dataclass(frozen=True)
class Capabilities:
    """The API a backend runs and what it lacks (piece -> reason)."""

    api: str = GL_21
    lacks: Mapping[str, str] = field(default_factory=dict)

    def missing(self, pieces: tuple[str, ...] | list[str]) -> str | None:
        """The reason for the first piece this API lacks, or None when it has them all."""
        return next((self.lacks[p] for p in pieces if p in self.lacks), None)

    def feature_reason(self, feature: str) -> str | None:
        return self.missing(FEATURE_NEEDS.get(feature, ()))

    def probe_reason(self, probe: str) -> str | None:
        return self.missing(PROBE_NEEDS.get(probe, ()))

    def reports(self, state_path: str) -> bool:
        """Whether this API can report a piece of state through glGet."""
        return STATE_NEEDS.get(state_path) not in self.lacks

    def scene_reason(self, scene: Scene, probe: str = "point") -> str | None:
        """Why this API cannot hold the scene's state (or draw its primitive, for the image probe), or None."""
        return self.missing(scene_needs(scene, probe))


def scene_needs(scene: Scene, probe: str = "point") -> list[str]:
    """The pieces a scene's state needs beyond OpenGL ES 1.1's, for one probe (only the image probe draws the
    scene's own primitive; the point probe draws points)."""
    needs = []
    lm = scene.light_model
    if lm.local_viewer:
        needs.append("local_viewer")
    if lm.separate_specular:
        needs.append("separate_specular")
    if scene.material.front != scene.material.back:
        needs.append("face_materials")
    cm = scene.color_material
    default = ColorMaterial()
    stages = [(s.face, s.mode) for s in cm.history]
    if cm.enabled or cm.history:
        stages.append((cm.face, cm.mode))
    if any(stage != (default.face, default.mode) for stage in stages):
        needs.append("color_material_modes")
    if probe == "image" and scene.primitive in QUAD_PRIMITIVES:
        needs.append("quads")
    return needs


FULL = Capabilities()


def capabilities_of(info: Mapping[str, object]) -> Capabilities:
    """What a backend's API has, from its ``describe()``: ``api`` names it (no ``api``: desktop OpenGL)."""
    api = str(info.get("api") or GL_21)
    if api.startswith(GLES_11):
        return Capabilities(api, GLES_11_LACKS)
    return Capabilities(api, {})
