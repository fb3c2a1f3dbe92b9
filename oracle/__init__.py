"""litmus oracle: GL 2.1 fixed-function lighting (section 2.14.1) in float64, with no OpenGL import.

The public face of the package; each name lives in one module: the scene model (``oracle.scene``), GL's value
ranges (``oracle.gl_ranges``), the JSON form (``oracle.scene_json``), the float32 rounding GL applies on input
(``oracle.float32``), the lighting equation (``oracle.lighting``) and its result types (``oracle.shading``).
"""

from oracle.float32 import float32_scene
from oracle.gl_ranges import check_gl_ranges, gl_range_problems
from oracle.lighting import shade
from oracle.scene import (
    MAX_LIGHTS,
    ColorMaterial,
    ColorMaterialStage,
    Light,
    LightModel,
    Material,
    Materials,
    Problem,
    Scene,
    SceneError,
    Vertices,
    effective_material,
    structure_problems,
)
from oracle.scene_json import dumps_scene, json_text, scene_from_json, scene_to_json
from oracle.shading import FaceShading, Shading, Terms

__all__ = [
    "MAX_LIGHTS", "ColorMaterial", "ColorMaterialStage", "FaceShading", "Light", "LightModel", "Material",
    "Materials", "Problem", "Scene", "SceneError", "Shading", "Terms", "Vertices", "check_gl_ranges",
    "dumps_scene", "effective_material", "float32_scene", "gl_range_problems", "json_text", "scene_from_json",
    "scene_to_json", "shade", "structure_problems",
]
