"""The queries (GL 2.1 sections 6.1.2 and 6.1.3, and glGetError, 2.5): the values GL must return.

glGetLightfv returns the stored eye-space position and spot direction; glGetMaterialfv takes GL_FRONT or
GL_BACK only and returns what the material holds, tracked colours included. glGetFloatv models the state
below; any other name is an unmodelled query (value undefined, and it may be GL_INVALID_ENUM).
"""

from __future__ import annotations

from collections.abc import Callable

from oracle.calls import Call
from oracle.gl_spec import ENUMS
from oracle.glstate.core import MachineBase
from oracle.glstate.errors import ERROR_CODES
from oracle.glstate.params import LIGHT_SIZES
from oracle.glstate.state import GLState, matrix_tuple

_LIGHT_VALUES: dict[str, Callable] = {
    "GL_AMBIENT": lambda li: li.ambient, "GL_DIFFUSE": lambda li: li.diffuse, "GL_SPECULAR": lambda li: li.specular,
    "GL_POSITION": lambda li: li.eye_position, "GL_SPOT_DIRECTION": lambda li: li.eye_spot_direction,
    "GL_SPOT_EXPONENT": lambda li: (li.spot_exponent,), "GL_SPOT_CUTOFF": lambda li: (li.spot_cutoff,),
    "GL_CONSTANT_ATTENUATION": lambda li: (li.constant_attenuation,),
    "GL_LINEAR_ATTENUATION": lambda li: (li.linear_attenuation,),
    "GL_QUADRATIC_ATTENUATION": lambda li: (li.quadratic_attenuation,),
}
_MATERIAL_QUERIES = {"GL_AMBIENT": "ambient", "GL_DIFFUSE": "diffuse", "GL_SPECULAR": "specular",
                     "GL_EMISSION": "emission", "GL_SHININESS": "shininess", "GL_COLOR_INDEXES": "color_indexes"}
_FACE_ENUMS = {face: ENUMS[f"GL_{face.upper()}"] for face in ("front", "back", "front_and_back")}
_MODE_ENUMS = {mode: ENUMS[f"GL_{mode.upper()}"]
               for mode in ("emission", "ambient", "diffuse", "specular", "ambient_and_diffuse")}
_CONTROL_ENUMS = {"single": ENUMS["GL_SINGLE_COLOR"], "separate_specular": ENUMS["GL_SEPARATE_SPECULAR_COLOR"]}
_CAPS = {"GL_LIGHTING": "lighting", "GL_COLOR_MATERIAL": "color_material", "GL_NORMALIZE": "normalize",
         "GL_RESCALE_NORMAL": "rescale_normal", "GL_CULL_FACE": "cull_face",
         "GL_LIGHT_MODEL_LOCAL_VIEWER": "local_viewer", "GL_LIGHT_MODEL_TWO_SIDE": "two_side",
         "GL_DEPTH_TEST": "depth_test", "GL_DEPTH_WRITEMASK": "depth_mask"}


def _float_values(st: GLState, name: str) -> tuple[float, ...] | None:
    """glGetFloatv(name) for the state the machine models (booleans as 0 / 1, enums as their values), or None."""
    if name in _CAPS:
        return (float(getattr(st, _CAPS[name])),)
    if name.startswith("GL_LIGHT") and name[8:].isdigit() and int(name[8:]) < st.max_lights:
        return (float(st.lights[int(name[8:])].enabled),)
    table: dict[str, Callable[[], tuple[float, ...]]] = {
        "GL_CURRENT_COLOR": lambda: st.color, "GL_CURRENT_NORMAL": lambda: st.normal,
        "GL_MODELVIEW_MATRIX": lambda: matrix_tuple(st.modelview),
        "GL_PROJECTION_MATRIX": lambda: matrix_tuple(st.projection),
        "GL_LIGHT_MODEL_AMBIENT": lambda: st.light_model_ambient,
        "GL_MODELVIEW_STACK_DEPTH": lambda: (st.stacks["modelview"].depth,),
        "GL_PROJECTION_STACK_DEPTH": lambda: (st.stacks["projection"].depth,),
        "GL_MAX_MODELVIEW_STACK_DEPTH": lambda: (st.max_depths["modelview"],),
        "GL_MAX_PROJECTION_STACK_DEPTH": lambda: (st.max_depths["projection"],),
        "GL_MATRIX_MODE": lambda: (ENUMS[f"GL_{st.matrix_mode.upper()}"],),
        "GL_MAX_LIGHTS": lambda: (st.max_lights,),
        "GL_VIEWPORT": lambda: st.viewport,
        "GL_SHADE_MODEL": lambda: (ENUMS[f"GL_{st.shade_model.upper()}"],),
        "GL_FRONT_FACE": lambda: (ENUMS[f"GL_{st.front_face.upper()}"],),
        "GL_CULL_FACE_MODE": lambda: (_FACE_ENUMS[st.cull_mode],),
        "GL_COLOR_MATERIAL_FACE": lambda: (_FACE_ENUMS[st.color_material_face],),
        "GL_COLOR_MATERIAL_PARAMETER": lambda: (_MODE_ENUMS[st.color_material_mode],),
        "GL_LIGHT_MODEL_COLOR_CONTROL": lambda: (_CONTROL_ENUMS[st.color_control],),
        "GL_DEPTH_FUNC": lambda: (st.depth_func,), "GL_DEPTH_RANGE": lambda: st.depth_range,
        "GL_DEPTH_CLEAR_VALUE": lambda: (st.clear_depth,),
    }
    get = table.get(name)
    return None if get is None else tuple(float(x) for x in get())


class QueryCalls(MachineBase):
    """glGetLightfv, glGetMaterialfv, glGetFloatv and glGetError."""

    def glGetLightfv(self, call: Call, path: tuple[int, ...]) -> None:
        index = self.light_index(call.args[0])
        pname = self.enum_name(call.args[1])
        if index is None or pname not in LIGHT_SIZES:
            self.error(path, "GL_INVALID_ENUM", "glGetLightfv: light beyond GL_MAX_LIGHTS or pname not a light "
                                                "parameter (6.1.3)")
            self.query(call, path, (), defined=False)
            return
        self.query(call, path, tuple(_LIGHT_VALUES[pname](self.state.lights[index])))

    def glGetMaterialfv(self, call: Call, path: tuple[int, ...]) -> None:
        face = {ENUMS["GL_FRONT"]: "front", ENUMS["GL_BACK"]: "back"}.get(self.enum(call.args[0]))
        prop = _MATERIAL_QUERIES.get(self.enum_name(call.args[1]))
        if face is None or prop is None:
            self.error(path, "GL_INVALID_ENUM", "glGetMaterialfv: face not GL_FRONT or GL_BACK, or pname not a "
                                                "material parameter (6.1.3)")
            self.query(call, path, (), defined=False)
            return
        value = self.state.material[face][prop]
        self.query(call, path, value if isinstance(value, tuple) else (value,))

    def glGetFloatv(self, call: Call, path: tuple[int, ...]) -> None:
        value = _float_values(self.state, self.enum_name(call.args[0]))
        if value is None:
            self.state.errors.mark_unknown(f"glGetFloatv({call.args[0]}) at call {self.top}: a query litmus does "
                                           "not model (GL_INVALID_ENUM if GL has no such state)")
            self.query(call, path, (), defined=False)
            return
        self.query(call, path, value)

    def glGetError(self, call: Call, path: tuple[int, ...]) -> None:
        value, pending, defined = self.state.errors.get_error()
        self.query(call, path, (float(ERROR_CODES[value]),), pending=pending, defined=defined)
