"""The GL state the machine keeps (GL 2.1 tables 6.5 to 6.11, the lighting subset), starting from GL's
initial values (table 2.10 for lighting).

Numbers are stored as GL receives them (float32 through the ``f`` entry points, table 2.9 conversions for
the integer ones); the matrices are float64 products. A value the spec leaves undefined is NaN, with the
reason in ``undefined`` under the same key as the provenance.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from oracle.glstate.errors import ErrorFlags
from oracle.glstate.matrix import MatrixStack
from oracle.glstate.varray import ClientArrays, Pointer
from oracle.scene import BLACK, IDENTITY, WHITE, Matrix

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
    ambient: Vec = BLACK
    diffuse: Vec = BLACK
    specular: Vec = BLACK
    position: Vec = (0.0, 0.0, 1.0, 0.0)
    position_matrix: Matrix = IDENTITY
    eye_position: Vec = (0.0, 0.0, 1.0, 0.0)
    spot_direction: Vec = (0.0, 0.0, -1.0)
    spot_matrix: Matrix = IDENTITY
    eye_spot_direction: Vec = (0.0, 0.0, -1.0)
    spot_exponent: float = 0.0
    spot_cutoff: float = 180.0
    constant_attenuation: float = 1.0
    linear_attenuation: float = 0.0
    quadratic_attenuation: float = 0.0
    enabled: bool = False

    @classmethod
    def initial(cls, index: int) -> LightState:
        """Light 0's diffuse and specular are white, every other light's black (table 2.10)."""
        color = WHITE if index == 0 else BLACK
        return cls(index, diffuse=color, specular=color)


def initial_material() -> dict[str, dict[str, Vec | float]]:
    """Both faces' material (table 2.10): ambient 0.2, diffuse 0.8, specular and emission black, shininess 0,
    colour indexes (0, 1, 1)."""
    return {face: {"ambient": (0.2, 0.2, 0.2, 1.0), "diffuse": (0.8, 0.8, 0.8, 1.0), "specular": BLACK,
                   "emission": BLACK, "shininess": 0.0, "color_indexes": (0.0, 1.0, 1.0)}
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
    light_model_ambient: Vec = (0.2, 0.2, 0.2, 1.0)
    local_viewer: bool = False
    two_side: bool = False
    color_control: str = "single"
    color_material: bool = False
    color_material_face: str = "front_and_back"
    color_material_mode: str = "ambient_and_diffuse"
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
    depth_func: int = 0x0201  # GL_LESS
    depth_mask: bool = True
    depth_range: tuple[float, float] = (0.0, 1.0)
    clear_depth: float = 1.0
    depth_buffer: str = "no glClear of the depth buffer since the stream's start (its contents are undefined)"
    depth_epoch: int = 0
    color_epoch: int = 0
    # current values (2.7)
    color: Vec = WHITE
    normal: Vec = (0.0, 0.0, 1.0)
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
