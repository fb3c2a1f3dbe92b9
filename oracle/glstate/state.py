"""The GL state the machine keeps (GL 2.1 tables 6.5 to 6.11, the lighting subset), starting from GL's
initial values (table 2.10 for lighting).

Numbers are stored as GL receives them (float32 through the ``f`` entry points, table 2.9 conversions for
the integer ones); the matrices are float64 products. A value the spec leaves undefined is NaN, with the
reason in ``undefined`` under the same key as the provenance.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from oracle import gl_spec as spec
from oracle.glstate.errors import ErrorFlags
from oracle.glstate.matrix import MatrixStack
from oracle.glstate.varray import ClientArrays, Pointer
from oracle.scene import IDENTITY, Matrix

Vec = tuple[float, ...]
FACE_NAMES = {"front": "GL_FRONT", "back": "GL_BACK"}
MATERIAL_COLOR_PARAMS = ("ambient", "diffuse", "specular", "emission")


def matrix_tuple(m: np.ndarray) -> Matrix:
    """A 4x4 array as GL's 16 column-major numbers."""
    return tuple(float(x) for x in np.asarray(m, dtype=np.float64).T.reshape(16))


@dataclass
class LightState:
    """One light's parameters (table 2.10). Position and spot direction are kept as given, with the
    modelview current at their glLight call, and in eye coordinates (what GL stores and glGetLightfv returns)."""

    index: int
    ambient: Vec = spec.LIGHT_AMBIENT
    diffuse: Vec = spec.LIGHT_COLOR
    specular: Vec = spec.LIGHT_COLOR
    position: Vec = spec.LIGHT_POSITION
    position_matrix: Matrix = IDENTITY
    eye_position: Vec = spec.LIGHT_POSITION
    spot_direction: Vec = spec.LIGHT_SPOT_DIRECTION
    spot_matrix: Matrix = IDENTITY
    eye_spot_direction: Vec = spec.LIGHT_SPOT_DIRECTION
    spot_exponent: float = spec.LIGHT_SPOT_EXPONENT
    spot_cutoff: float = spec.LIGHT_SPOT_CUTOFF
    constant_attenuation: float = spec.LIGHT_CONSTANT_ATTENUATION
    linear_attenuation: float = spec.LIGHT_LINEAR_ATTENUATION
    quadratic_attenuation: float = spec.LIGHT_QUADRATIC_ATTENUATION
    enabled: bool = False

    @classmethod
    def initial(cls, index: int) -> LightState:
        """Light 0's diffuse and specular are white, every other light's black (table 2.10)."""
        color = spec.light_color(index)
        return cls(index, diffuse=color, specular=color)


def initial_material() -> dict[str, dict[str, Vec | float]]:
    """Both faces' material (table 2.10): ambient 0.2, diffuse 0.8, specular and emission black, shininess 0,
    colour indexes (0, 1, 1)."""
    return {face: {"ambient": spec.MATERIAL_AMBIENT, "diffuse": spec.MATERIAL_DIFFUSE,
                   "specular": spec.MATERIAL_SPECULAR, "emission": spec.MATERIAL_EMISSION,
                   "shininess": spec.MATERIAL_SHININESS, "color_indexes": spec.MATERIAL_COLOR_INDEXES}
            for face in ("front", "back")}


@dataclass
class ListCompile:
    """A display list being compiled (glNewList .. glEndList): its name, mode and the entries so far."""

    name: int
    execute: bool  # GL_COMPILE_AND_EXECUTE
    entries: list = field(default_factory=list)
    call: int = 0


@dataclass
class GLState:
    """Everything the machine tracks; see the module docstring."""

    max_lights: int = 8
    max_depths: dict[str, int] = field(default_factory=lambda: {"modelview": 32, "projection": 2, "texture": 2})
    viewport: tuple[int, int, int, int] = (0, 0, 64, 64)
    # lighting (2.14)
    lighting: bool = False
    lights: list[LightState] = field(default_factory=list)
    material: dict[str, dict[str, Vec | float]] = field(default_factory=initial_material)
    light_model_ambient: Vec = spec.LIGHT_MODEL_AMBIENT
    local_viewer: bool = spec.LIGHT_MODEL_LOCAL_VIEWER
    two_side: bool = spec.LIGHT_MODEL_TWO_SIDE
    color_control: str = spec.LIGHT_MODEL_COLOR_CONTROL
    color_material: bool = False
    color_material_face: str = spec.COLOR_MATERIAL_FACE
    color_material_mode: str = spec.COLOR_MATERIAL_MODE
    normalize: bool = False
    rescale_normal: bool = False
    shade_model: str = "smooth"
    front_face: str = "ccw"
    cull_face: bool = False
    cull_mode: str = "back"
    # the depth buffer (4.1.6, 4.2), the depth range (2.11.1); depth_buffer: why its contents are not known to
    # be 1.0 where nothing drew since its clear ("" when they are); the epochs count its clears and the colour
    # buffer's (depth)
    depth_test: bool = False
    depth_func: int = spec.ENUMS["GL_LESS"]
    depth_mask: bool = True
    depth_range: tuple[float, float] = (0.0, 1.0)
    clear_depth: float = 1.0
    depth_buffer: str = "no glClear of the depth buffer since the stream's start (its contents are undefined)"
    depth_epoch: int = 0
    color_epoch: int = 0
    # current values (2.7)
    color: Vec = spec.CURRENT_COLOR
    normal: Vec = spec.CURRENT_NORMAL
    # matrices (2.11)
    matrix_mode: str = "modelview"
    stacks: dict[str, MatrixStack] = field(default_factory=dict)
    texture_unit_unknown: str = ""  # why the texture stack GL_TEXTURE mode addresses is not the one tracked
    # client arrays (2.8)
    client_enabled: set[str] = field(default_factory=set)
    other_client_arrays: dict[int, int] = field(default_factory=dict)  # enabled unmodelled array -> call
    pointers: dict[str, Pointer] = field(default_factory=dict)
    # display lists (5.4)
    lists: dict[int, tuple] = field(default_factory=dict)
    compiling: ListCompile | None = None
    # what the judged output cannot be trusted for
    pixel_caps: dict[int, int] = field(default_factory=dict)  # enabled pixel-only capability -> call
    unknown_caps: dict[int, int] = field(default_factory=dict)  # enabled capability litmus does not know -> call
    primitive_state: dict[str, tuple[int, frozenset[str]]] = field(default_factory=dict)  # call name -> (call, prims)
    pixel_state: dict[str, int] = field(default_factory=dict)  # unmodelled pixel-changing call -> call
    tainted: dict[str, str] = field(default_factory=dict)  # persistent reasons: key -> text, vertex and pixel
    # bookkeeping
    provenance: dict[str, int] = field(default_factory=dict)
    undefined: dict[str, str] = field(default_factory=dict)
    errors: ErrorFlags = field(default_factory=ErrorFlags)

    def __post_init__(self) -> None:
        if not self.lights:
            self.lights = [LightState.initial(i) for i in range(self.max_lights)]
        if not self.stacks:
            self.stacks = {mode: MatrixStack(depth) for mode, depth in self.max_depths.items()}

    @property
    def modelview(self) -> np.ndarray:
        return self.stacks["modelview"].top

    @property
    def projection(self) -> np.ndarray:
        return self.stacks["projection"].top

    def client_arrays(self) -> ClientArrays:
        return ClientArrays(frozenset(self.client_enabled), dict(self.pointers))

    def tracked(self) -> set[tuple[str, str]]:
        """The (face, property) pairs that follow the current colour now (2.14.3): none while
        GL_COLOR_MATERIAL is disabled."""
        if not self.color_material:
            return set()
        faces = ("front", "back") if self.color_material_face == "front_and_back" else (self.color_material_face,)
        props = ("ambient", "diffuse") if self.color_material_mode == "ambient_and_diffuse" else \
            (self.color_material_mode,)
        return {(f, p) for f in faces for p in props}
