"""litmus oracle: GL 2.1 fixed-function lighting (section 2.14.1) in float64, with no OpenGL import."""

from oracle.lighting import FaceShading, Shading, shade
from oracle.scene import (
    ColorMaterial,
    Light,
    LightModel,
    Material,
    Materials,
    Problem,
    Scene,
    SceneError,
    Vertices,
    check_gl_ranges,
    gl_range_problems,
    scene_from_json,
    scene_to_json,
)

__all__ = [
    "ColorMaterial", "FaceShading", "Light", "LightModel", "Material", "Materials", "Problem", "Scene",
    "SceneError", "Shading", "Vertices", "check_gl_ranges", "gl_range_problems", "scene_from_json",
    "scene_to_json", "shade",
]
