"""GL's numbers in one table: enum names and values, the error codes and their names, and the initial values
of the lighting state (GL 2.1 table 2.10). Everything in litmus that names a GL constant, reads an error or
starts from GL's defaults takes it from here: the call streams (``oracle.calls``), the scene's defaults
(``oracle.scene``), the state machine (``oracle.glstate``), the GL error reader, OpenGL ES 1.1's calls, the
stateful suite's rules. Plain data, importing nothing, so the oracle needs no OpenGL.
"""

from __future__ import annotations

ENUMS: dict[str, int] = {
    "GL_POINTS": 0x0000, "GL_LINES": 0x0001, "GL_LINE_LOOP": 0x0002, "GL_LINE_STRIP": 0x0003,
    "GL_TRIANGLES": 0x0004, "GL_TRIANGLE_STRIP": 0x0005, "GL_TRIANGLE_FAN": 0x0006, "GL_QUADS": 0x0007,
    "GL_QUAD_STRIP": 0x0008, "GL_POLYGON": 0x0009,
    "GL_NO_ERROR": 0x0000, "GL_INVALID_ENUM": 0x0500, "GL_INVALID_VALUE": 0x0501, "GL_INVALID_OPERATION": 0x0502,
    "GL_STACK_OVERFLOW": 0x0503, "GL_STACK_UNDERFLOW": 0x0504, "GL_OUT_OF_MEMORY": 0x0505,
    "GL_FRONT": 0x0404, "GL_BACK": 0x0405, "GL_FRONT_AND_BACK": 0x0408,
    "GL_CW": 0x0900, "GL_CCW": 0x0901,
    "GL_CULL_FACE": 0x0B44, "GL_CULL_FACE_MODE": 0x0B45, "GL_FRONT_FACE": 0x0B46,
    "GL_LIGHTING": 0x0B50, "GL_LIGHT_MODEL_LOCAL_VIEWER": 0x0B51, "GL_LIGHT_MODEL_TWO_SIDE": 0x0B52,
    "GL_LIGHT_MODEL_AMBIENT": 0x0B53, "GL_SHADE_MODEL": 0x0B54, "GL_COLOR_MATERIAL_FACE": 0x0B55,
    "GL_COLOR_MATERIAL_PARAMETER": 0x0B56, "GL_COLOR_MATERIAL": 0x0B57, "GL_DEPTH_TEST": 0x0B71,
    "GL_MATRIX_MODE": 0x0BA0, "GL_NORMALIZE": 0x0BA1, "GL_VIEWPORT": 0x0BA2,
    "GL_MODELVIEW_STACK_DEPTH": 0x0BA3, "GL_PROJECTION_STACK_DEPTH": 0x0BA4,
    "GL_MODELVIEW_MATRIX": 0x0BA6, "GL_PROJECTION_MATRIX": 0x0BA7,
    "GL_CURRENT_COLOR": 0x0B00, "GL_CURRENT_NORMAL": 0x0B02,
    "GL_MAX_LIGHTS": 0x0D31, "GL_MAX_MODELVIEW_STACK_DEPTH": 0x0D36, "GL_MAX_PROJECTION_STACK_DEPTH": 0x0D38,
    "GL_RESCALE_NORMAL": 0x803A, "GL_LIGHT_MODEL_COLOR_CONTROL": 0x81F8, "GL_SINGLE_COLOR": 0x81F9,
    "GL_SEPARATE_SPECULAR_COLOR": 0x81FA,
    "GL_AMBIENT": 0x1200, "GL_DIFFUSE": 0x1201, "GL_SPECULAR": 0x1202, "GL_POSITION": 0x1203,
    "GL_SPOT_DIRECTION": 0x1204, "GL_SPOT_EXPONENT": 0x1205, "GL_SPOT_CUTOFF": 0x1206,
    "GL_CONSTANT_ATTENUATION": 0x1207, "GL_LINEAR_ATTENUATION": 0x1208, "GL_QUADRATIC_ATTENUATION": 0x1209,
    "GL_COMPILE": 0x1300, "GL_COMPILE_AND_EXECUTE": 0x1301,
    "GL_BYTE": 0x1400, "GL_UNSIGNED_BYTE": 0x1401, "GL_SHORT": 0x1402, "GL_UNSIGNED_SHORT": 0x1403,
    "GL_INT": 0x1404, "GL_UNSIGNED_INT": 0x1405, "GL_FLOAT": 0x1406, "GL_DOUBLE": 0x140A,
    "GL_EMISSION": 0x1600, "GL_SHININESS": 0x1601, "GL_AMBIENT_AND_DIFFUSE": 0x1602, "GL_COLOR_INDEXES": 0x1603,
    "GL_MODELVIEW": 0x1700, "GL_PROJECTION": 0x1701, "GL_TEXTURE": 0x1702,
    "GL_FLAT": 0x1D00, "GL_SMOOTH": 0x1D01,
    "GL_VERTEX_ARRAY": 0x8074, "GL_NORMAL_ARRAY": 0x8075, "GL_COLOR_ARRAY": 0x8076,
    "GL_TEXTURE_COORD_ARRAY": 0x8078,
    "GL_RENDER": 0x1C00, "GL_FEEDBACK": 0x1C01, "GL_3D_COLOR": 0x0602, "GL_4D_COLOR_TEXTURE": 0x0604,
    "GL_LIGHT0": 0x4000, "GL_LIGHT1": 0x4001, "GL_LIGHT2": 0x4002, "GL_LIGHT3": 0x4003, "GL_LIGHT4": 0x4004,
    "GL_LIGHT5": 0x4005, "GL_LIGHT6": 0x4006, "GL_LIGHT7": 0x4007,
    "GL_COLOR_BUFFER_BIT": 0x4000, "GL_DEPTH_BUFFER_BIT": 0x0100, "GL_STENCIL_BUFFER_BIT": 0x0400,
    "GL_ACCUM_BUFFER_BIT": 0x0200,
    "GL_DEPTH_RANGE": 0x0B70, "GL_DEPTH_WRITEMASK": 0x0B72, "GL_DEPTH_CLEAR_VALUE": 0x0B73, "GL_DEPTH_FUNC": 0x0B74,
    "GL_NEVER": 0x0200, "GL_LESS": 0x0201, "GL_EQUAL": 0x0202, "GL_LEQUAL": 0x0203, "GL_GREATER": 0x0204,
    "GL_NOTEQUAL": 0x0205, "GL_GEQUAL": 0x0206, "GL_ALWAYS": 0x0207,
}
"""Spec name -> value, for every enum the modelled calls (``oracle.calls.SIGNATURES``) take."""

ENUM_NAMES: dict[int, str] = {}
for _name, _value in ENUMS.items():
    # the buffer bits and GL_NO_ERROR share values with GL_LIGHT0, GL_NEVER, GL_FRONT_LEFT and GL_POINTS
    if _name not in ("GL_COLOR_BUFFER_BIT", "GL_ACCUM_BUFFER_BIT", "GL_STENCIL_BUFFER_BIT", "GL_NO_ERROR"):
        ENUM_NAMES.setdefault(_value, _name)

MORE_ENUMS: dict[str, int] = {
    "GL_FIXED": 0x140C,  # OpenGL ES 1.1's 16.16 fixed-point type
    "GL_FILL": 0x1B02, "GL_TRUE": 1, "GL_FALSE": 0,
    # glEnable capabilities and client arrays litmus does not model (oracle.glstate.unmodelled)
    "GL_SCISSOR_TEST": 0x0C11,
    "GL_ALPHA_TEST": 0x0BC0,
    "GL_BLEND": 0x0BE2,
    "GL_COLOR_LOGIC_OP": 0x0BF2,
    "GL_INDEX_LOGIC_OP": 0x0BF1,
    "GL_FOG": 0x0B60,
    "GL_LINE_SMOOTH": 0x0B20,
    "GL_LINE_STIPPLE": 0x0B24,
    "GL_POINT_SMOOTH": 0x0B10,
    "GL_POLYGON_SMOOTH": 0x0B41,
    "GL_POLYGON_STIPPLE": 0x0B42,
    "GL_POLYGON_OFFSET_FILL": 0x8037,
    "GL_POLYGON_OFFSET_LINE": 0x2A02,
    "GL_POLYGON_OFFSET_POINT": 0x2A01,
    "GL_STENCIL_TEST": 0x0B90,
    "GL_TEXTURE_1D": 0x0DE0,
    "GL_TEXTURE_2D": 0x0DE1,
    "GL_TEXTURE_3D": 0x806F,
    "GL_TEXTURE_CUBE_MAP": 0x8513,
    "GL_TEXTURE_RECTANGLE": 0x84F5,
    "GL_TEXTURE_GEN_S": 0x0C60,
    "GL_TEXTURE_GEN_T": 0x0C61,
    "GL_TEXTURE_GEN_R": 0x0C62,
    "GL_TEXTURE_GEN_Q": 0x0C63,
    "GL_COLOR_SUM": 0x8458,
    "GL_SAMPLE_ALPHA_TO_COVERAGE": 0x809E,
    "GL_SAMPLE_ALPHA_TO_ONE": 0x809F,
    "GL_SAMPLE_COVERAGE": 0x80A0,
    "GL_POINT_SPRITE": 0x8861,
    "GL_VERTEX_PROGRAM_POINT_SIZE": 0x8642,
    "GL_FRAGMENT_PROGRAM_ARB": 0x8804,
    "GL_COLOR_TABLE": 0x80D0,
    "GL_CONVOLUTION_1D": 0x8010,
    "GL_CONVOLUTION_2D": 0x8011,
    "GL_SEPARABLE_2D": 0x8012,
    "GL_HISTOGRAM": 0x8024,
    "GL_MINMAX": 0x802E,
    "GL_DITHER": 0x0BD0,
    "GL_MULTISAMPLE": 0x809D,
    "GL_AUTO_NORMAL": 0x0D80,
    "GL_VERTEX_PROGRAM_TWO_SIDE": 0x8643,
    "GL_INDEX_ARRAY": 0x8077,
    "GL_EDGE_FLAG_ARRAY": 0x8079,
    "GL_FOG_COORD_ARRAY": 0x8457,
    "GL_SECONDARY_COLOR_ARRAY": 0x845E,
    **{f"GL_CLIP_PLANE{i}": 0x3000 + i for i in range(6)},
    "GL_INVALID_FRAMEBUFFER_OPERATION": 0x0506, "GL_CONTEXT_LOST": 0x0507,
    # the client arrays' pointer queries (glGetPointerv)
    "GL_VERTEX_ARRAY_POINTER": 0x808E, "GL_NORMAL_ARRAY_POINTER": 0x808F, "GL_COLOR_ARRAY_POINTER": 0x8090,
    "GL_TEXTURE_COORD_ARRAY_POINTER": 0x8092,
    # OpenGL ES 1.1's framebuffer objects (OES_framebuffer_object), pixel reads and strings
    "GL_RGBA8_OES": 0x8058, "GL_FRAMEBUFFER_OES": 0x8D40, "GL_RENDERBUFFER_OES": 0x8D41,
    "GL_COLOR_ATTACHMENT0_OES": 0x8CE0, "GL_FRAMEBUFFER_COMPLETE_OES": 0x8CD5,
    "GL_RGBA": 0x1908, "GL_PACK_ALIGNMENT": 0x0D05,
    "GL_VENDOR": 0x1F00, "GL_RENDERER": 0x1F01, "GL_VERSION": 0x1F02, "GL_EXTENSIONS": 0x1F03,
}
"""Enums litmus names outside the modelled calls' arguments (kept apart from ENUMS: a value there is written
by its name in a call stream, one here by its number)."""


def enum(name: str) -> int:
    """The value of a GL enum litmus knows by name (ENUMS, then MORE_ENUMS); KeyError for any other."""
    return ENUMS[name] if name in ENUMS else MORE_ENUMS[name]


ERRORS = ("GL_NO_ERROR", "GL_INVALID_ENUM", "GL_INVALID_VALUE", "GL_INVALID_OPERATION", "GL_STACK_OVERFLOW",
          "GL_STACK_UNDERFLOW", "GL_OUT_OF_MEMORY", "GL_INVALID_FRAMEBUFFER_OPERATION", "GL_CONTEXT_LOST")
"""The error names glGetError may return: GL 2.1's seven (2.5), then the framebuffer object extension's and
GL 4.5's context loss, which a driver may report too."""
ERROR_CODES: dict[str, int] = {name: enum(name) for name in ERRORS}
ERROR_NAMES: dict[int, str] = {code: name for name, code in ERROR_CODES.items()}


def error_name(code: int) -> str:
    """A glGetError code by name (hex for a code no table names)."""
    return ERROR_NAMES.get(int(code), hex(int(code)))


# ----------------------------------------------------------------------------------------------------------
# GL's initial state for lighting (GL 2.1 table 2.10, and 2.7's current values)

BLACK = (0.0, 0.0, 0.0, 1.0)
WHITE = (1.0, 1.0, 1.0, 1.0)
IDENTITY = (1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0)

LIGHT_AMBIENT = BLACK
LIGHT_POSITION = (0.0, 0.0, 1.0, 0.0)
LIGHT_SPOT_DIRECTION = (0.0, 0.0, -1.0)
LIGHT_SPOT_EXPONENT = 0.0
LIGHT_SPOT_CUTOFF = 180.0
LIGHT_CONSTANT_ATTENUATION = 1.0
LIGHT_LINEAR_ATTENUATION = 0.0
LIGHT_QUADRATIC_ATTENUATION = 0.0


LIGHT_COLOR = BLACK  # the initial diffuse and specular of every light but light 0
LIGHT0_COLOR = WHITE  # light 0's


def light_color(index: int) -> tuple[float, float, float, float]:
    """A light's initial diffuse and specular: white for light 0, black for every other light."""
    return LIGHT0_COLOR if index == 0 else LIGHT_COLOR


MATERIAL_AMBIENT = (0.2, 0.2, 0.2, 1.0)
MATERIAL_DIFFUSE = (0.8, 0.8, 0.8, 1.0)
MATERIAL_SPECULAR = BLACK
MATERIAL_EMISSION = BLACK
MATERIAL_SHININESS = 0.0
MATERIAL_COLOR_INDEXES = (0.0, 1.0, 1.0)

LIGHT_MODEL_AMBIENT = (0.2, 0.2, 0.2, 1.0)
LIGHT_MODEL_LOCAL_VIEWER = False
LIGHT_MODEL_TWO_SIDE = False
LIGHT_MODEL_COLOR_CONTROL = "single"

COLOR_MATERIAL_FACE = "front_and_back"
COLOR_MATERIAL_MODE = "ambient_and_diffuse"
CURRENT_COLOR = WHITE
CURRENT_NORMAL = (0.0, 0.0, 1.0)
