"""GL's value ranges: the state GL rejects with GL_INVALID_VALUE, or GL_INVALID_ENUM for a light index
beyond GL_MAX_LIGHTS (shininess outside [0, 128], a cutoff of 95, a negative attenuation).

A Scene may break these on purpose (the conformance suite sends such state to GL to test its errors); the
JSON reader and the oracle refuse them unless asked not to. The format's own rules, which every Scene
satisfies, are ``oracle.scene.structure_problems``.
"""

from __future__ import annotations

from oracle.scene import MAX_LIGHTS, Problem, Scene, SceneError

SHININESS_RANGE = (0.0, 128.0)
SPOT_EXPONENT_RANGE = (0.0, 128.0)


def gl_range_problems(scene: Scene, max_lights: int = MAX_LIGHTS) -> list[Problem]:
    """What GL itself rejects (GL_INVALID_VALUE, or GL_INVALID_ENUM for a light beyond GL_MAX_LIGHTS)."""
    out: list[Problem] = []
    for k, light in enumerate(scene.lights):
        p = f"lights[{k}]"
        if light.index >= max_lights:
            out.append(Problem(f"{p}.index", light.index, f"must be < GL_MAX_LIGHTS ({max_lights})"))
        if not SPOT_EXPONENT_RANGE[0] <= light.spot_exponent <= SPOT_EXPONENT_RANGE[1]:
            out.append(Problem(f"{p}.spot_exponent", light.spot_exponent, "must be in [0, 128]"))
        if not (0.0 <= light.spot_cutoff <= 90.0 or light.spot_cutoff == 180.0):
            out.append(Problem(f"{p}.spot_cutoff", light.spot_cutoff, "must be in [0, 90] or exactly 180"))
        for name in ("constant_attenuation", "linear_attenuation", "quadratic_attenuation"):
            if getattr(light, name) < 0.0:
                out.append(Problem(f"{p}.{name}", getattr(light, name), "must be >= 0"))
    for face in ("front", "back"):
        s = getattr(scene.material, face).shininess
        if not SHININESS_RANGE[0] <= s <= SHININESS_RANGE[1]:
            out.append(Problem(f"material.{face}.shininess", s, "must be in [0, 128]"))
    if len(scene.viewport) == 4 and (scene.viewport[2] < 0 or scene.viewport[3] < 0):
        out.append(Problem("viewport", list(scene.viewport), "width and height must be >= 0"))
    return out


def check_gl_ranges(scene: Scene, max_lights: int = MAX_LIGHTS) -> None:
    """Raise SceneError if GL would reject any of the scene's values."""
    problems = gl_range_problems(scene, max_lights)
    if problems:
        raise SceneError(problems)
