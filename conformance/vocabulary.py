"""The words every part of litmus shares: verdicts and their order, features, probes, profiles, the default
backend. It imports nothing of litmus, so anything may import it.
"""

from __future__ import annotations

from enum import IntEnum


class Status(IntEnum):
    """A case's verdict. Ordered like piglit's statuses, so a regression between two runs is ``old < new``.

    KNOWN: wrong, but exactly as one of the backend's known deviations predicts (or inside a coarse
    expectation); neither a pass nor a failure. Everything from FAIL on fails a run.
    """

    PASS = 0
    AMBIGUOUS = 1
    UNSUPPORTED = 2
    KNOWN = 3
    FAIL = 4
    GL_ERROR = 5
    TIMEOUT = 6
    CRASH = 7

    @property
    def label(self) -> str:
        return self.name.lower().replace("_", "-")

    @classmethod
    def from_label(cls, label: str) -> Status:
        return cls[label.upper().replace("-", "_")]


FEATURES: dict[str, str] = {
    "emission": "material emission e_cm",
    "ambient_scene": "global ambient a_cm * a_cs (GL_LIGHT_MODEL_AMBIENT)",
    "ambient_light": "per-light ambient a_cm * a_cli",
    "diffuse": "diffuse (n.VP) d_cm * d_cli",
    "specular_exponent": "specular with GL's half vector, shininess 0..128, infinite viewer",
    "specular_local_eye_half_angle": "specular with a local viewer (h = VP + VPe)",
    "attenuation_position": "constant, linear and quadratic attenuation of positional lights",
    "spot_exponent_direction": "spot exponent and direction, positional and directional spotlights",
    "spot_cutoff": "spot cutoff 0..90 and 180, the cone edge",
    "directional_positional": "directional (w = 0) against positional lights",
    "many_lights": "all GL_MAX_LIGHTS lights at once, any subset enabled",
    "light_transform": "light position and spot direction under the modelview current at glLight time",
    "two_sided": "two-sided lighting: back material, -n, back-facing polygons, points always front",
    "color_material": "glColorMaterial, every face and mode",
    "rescale_normal": "GL_NORMALIZE, GL_RESCALE_NORMAL and unnormalised normals",
    "separate_specular": "GL_SEPARATE_SPECULAR_COLOR",
    "alpha_clamp": "alpha from d_cm and clamping to [0, 1]",
    "vertex_w": "vertices with w != 1",
    "shading_interpolation": "flat (provoking vertex) and smooth (Gouraud) shading at pixel level",
    "state_queries": "glGetLightfv in eye coordinates, glGetMaterialfv, defaults of every parameter",
    "gl_errors": "GL_INVALID_VALUE / GL_INVALID_ENUM, and erroneous calls leave state unchanged",
    "hard_regions": "where methods fail: grazing light, cone edge, exponents 0 and 128, h near 0, light at the "
                    "vertex, extreme attenuation, tiny normals, the highlight centre",
    "call_order": "call streams: glMaterial, glColor, glColorMaterial and its enable in every order, material "
                  "changes inside glBegin/glEnd, tracked-material queries",
    "matrix_stacks": "call streams: lights set under each matrix mode and stack depth, push/pop, their errors",
    "display_lists": "call streams: display lists compiling lighting state and draws, COMPILE_AND_EXECUTE",
    "immediate_mode": "call streams: glBegin/glEnd with glNormal/glColor per vertex against client arrays",
}
"""Feature name -> what it covers. Each is a pytest marker and a row of the report's matrix."""

STREAM_FEATURES = ("call_order", "matrix_stacks", "display_lists", "immediate_mode")
"""The features judged on call streams (hypothesis's stateful testing) rather than on scenes."""

STREAM_PROBE = "calls"
"""How a backend runs a call stream: feedback of the whole stream, queries and errors call by call, an image."""

PROBES = ("feedback", "point", "image")
"""How a backend is read: feedback-mode vertex colours, one-pixel points in a float framebuffer, an image."""
VERTEX_PROBES = ("feedback", "point")
CHECKS = (*PROBES, STREAM_PROBE, "state")
"""What a recorded case judged: one of the probes (a call stream's: "calls"), or the state GL reports back
(glGet*). The report's matrix has a column for each."""

PROBE_STATUSES = ("ok", "crash", "timeout", "gl-error", "unsupported", "error")
"""What a backend says of one probe of one scene."""

PROFILES = ("dev", "ci", "thorough", "calibrate")
"""The hypothesis profiles ``litmus run --profile`` and the plugin know."""

DEFAULT_BACKEND = "osmesa-llvmpipe"

TOLERANCE_FLOOR = 1e-5
"""The absolute part of every vertex tolerance: what the equation does not model (the float32 read-back,
the order in which an implementation sums)."""

PIXEL_COUNT_FRACTION = 0.005
"""The pixel rule's second limit: at most this fraction of the judged pixels (and at least 1) beyond L."""
