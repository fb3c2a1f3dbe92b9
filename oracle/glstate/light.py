"""The lighting commands (GL 2.1 sections 2.7 and 2.14): the current colour and normal, glLight*,
glLightModel*, glMaterial* and glColorMaterial.

glLight(GL_POSITION) transforms the position by the modelview current at the call, GL_SPOT_DIRECTION by its
upper 3x3 (2.14.2). While GL_COLOR_MATERIAL is enabled the properties it selects track the current colour
(2.14.3): they take it at glEnable, at each glColor and when glColorMaterial changes the selection, and a
glMaterial call on a tracked property has no effect (as Mesa's _mesa_Materialfv, which skips the tracked
bits: a tracked property "always" equals the current colour, so there is nothing for the call to leave).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from oracle.calls import Call
from oracle.gl_spec import ENUMS
from oracle.glstate.core import MachineBase
from oracle.glstate.params import (
    COLOR_CONTROLS,
    LIGHT_MODEL_SIZES,
    LIGHT_SIZES,
    MATERIAL_SIZES,
    parse,
    to_float32,
    ubyte_to_color,
)
from oracle.glstate.state import matrix_tuple

FACE_KEYS = {ENUMS[f"GL_{face.upper()}"]: face for face in ("front", "back", "front_and_back")}
FACES = {value: ("front", "back") if face == "front_and_back" else (face,) for value, face in FACE_KEYS.items()}
COLOR_MATERIAL_MODES = {ENUMS[f"GL_{mode.upper()}"]: mode
                        for mode in ("emission", "ambient", "diffuse", "specular", "ambient_and_diffuse")}
_LIGHT_FIELDS = {"GL_AMBIENT": "ambient", "GL_DIFFUSE": "diffuse", "GL_SPECULAR": "specular",
                 "GL_SPOT_EXPONENT": "spot_exponent", "GL_SPOT_CUTOFF": "spot_cutoff",
                 "GL_CONSTANT_ATTENUATION": "constant_attenuation", "GL_LINEAR_ATTENUATION": "linear_attenuation",
                 "GL_QUADRATIC_ATTENUATION": "quadratic_attenuation"}
_MATERIAL_PROPS = {"GL_AMBIENT": ("ambient",), "GL_DIFFUSE": ("diffuse",), "GL_SPECULAR": ("specular",),
                   "GL_EMISSION": ("emission",), "GL_SHININESS": ("shininess",),
                   "GL_AMBIENT_AND_DIFFUSE": ("ambient", "diffuse"), "GL_COLOR_INDEXES": ("color_indexes",)}


class LightingCalls(MachineBase):
    """The commands of sections 2.7 (current colour and normal) and 2.14."""

    # -- current values -----------------------------------------------------------------------------------

    def _values(self, table: str, call: Call, pname: str | None, arg: Any,
                path: tuple[int, ...]) -> tuple[float, ...] | None:
        """A glLight* / glLightModel* / glMaterial* call's values, or None after recording why it has none (an
        error the spec requires, or an argument litmus cannot read, which leaves later draws unjudged)."""
        parsed = parse(table, call.name, pname, arg)
        if parsed.unreadable:
            self.taint(f"{call.name}@{self.top}", f"{parsed.unreadable} (call {self.top})")
            return None
        if parsed.error:
            self.error(path, parsed.error, parsed.why)
            return None
        return parsed.values

    def _color(self, rgba: tuple[float, ...]) -> None:
        self.state.color = rgba
        self.stamp("GL_CURRENT_COLOR")
        self.track_color()

    def glColor3f(self, call: Call, path: tuple[int, ...]) -> None:
        self._color((*(to_float32(float(x)) for x in call.args), 1.0))

    def glColor4f(self, call: Call, path: tuple[int, ...]) -> None:
        self._color(tuple(to_float32(float(x)) for x in call.args))

    def glColor3fv(self, call: Call, path: tuple[int, ...]) -> None:
        self._color((*(to_float32(float(x)) for x in call.args[0]), 1.0))

    def glColor4fv(self, call: Call, path: tuple[int, ...]) -> None:
        self._color(tuple(to_float32(float(x)) for x in call.args[0]))

    def glColor3ub(self, call: Call, path: tuple[int, ...]) -> None:
        self._color((*(to_float32(ubyte_to_color(c)) for c in call.args), 1.0))

    def glColor4ub(self, call: Call, path: tuple[int, ...]) -> None:
        self._color(tuple(to_float32(ubyte_to_color(c)) for c in call.args))

    def glNormal3f(self, call: Call, path: tuple[int, ...]) -> None:
        self.state.normal = tuple(to_float32(float(x)) for x in call.args)
        self.stamp("GL_CURRENT_NORMAL")

    def glNormal3fv(self, call: Call, path: tuple[int, ...]) -> None:
        self.state.normal = tuple(to_float32(float(x)) for x in call.args[0])
        self.stamp("GL_CURRENT_NORMAL")

    # -- lights ----------------------------------------------------------------------------------------

    def _light(self, call: Call, path: tuple[int, ...]) -> None:
        index = self.light_index(call.args[0])
        if index is None:
            self.error(path, "GL_INVALID_ENUM", f"{call.name}: light is not GL_LIGHT0 .. "
                                                f"GL_LIGHT{self.state.max_lights - 1} (2.14.2)")
            return
        pname = self.enum_name(call.args[1])
        values = self._values("light", call, pname if pname in LIGHT_SIZES else None, call.args[2], path)
        if values is None:
            return
        light = self.state.lights[index]
        mv = self.state.modelview
        key = f"GL_LIGHT{index} {pname}"
        if pname == "GL_POSITION":
            light.position = values
            light.position_matrix = matrix_tuple(mv)
            light.eye_position = tuple(float(x) for x in mv @ np.asarray(values))
        elif pname == "GL_SPOT_DIRECTION":
            light.spot_direction = values
            light.spot_matrix = matrix_tuple(mv)
            light.eye_spot_direction = tuple(float(x) for x in mv[:3, :3] @ np.asarray(values))
        else:
            field = _LIGHT_FIELDS[pname]
            setattr(light, field, values if len(values) > 1 else values[0])
        self.stamp(key)
        if pname in ("GL_POSITION", "GL_SPOT_DIRECTION") and "modelview" in self.state.undefined:
            self.state.undefined[key] = self.state.undefined["modelview"]

    glLightf = glLighti = glLightfv = glLightiv = _light

    def _light_model(self, call: Call, path: tuple[int, ...]) -> None:
        pname = self.enum_name(call.args[0])
        arg = call.args[1]
        if isinstance(arg, str):  # glLightModeli(GL_LIGHT_MODEL_COLOR_CONTROL, GL_SEPARATE_SPECULAR_COLOR)
            arg = self.enum(arg)
        v = self._values("light_model", call, pname if pname in LIGHT_MODEL_SIZES else None, arg, path)
        if v is None:
            return
        st = self.state
        if pname == "GL_LIGHT_MODEL_AMBIENT":
            st.light_model_ambient = v
        elif pname == "GL_LIGHT_MODEL_LOCAL_VIEWER":
            st.local_viewer = v[0] != 0.0
        elif pname == "GL_LIGHT_MODEL_TWO_SIDE":
            st.two_side = v[0] != 0.0
        else:
            st.color_control = COLOR_CONTROLS[int(v[0])]
        self.stamp(pname)

    glLightModelf = glLightModeli = glLightModelfv = glLightModeliv = _light_model

    # -- materials -------------------------------------------------------------------------------------

    def _material(self, call: Call, path: tuple[int, ...]) -> None:
        faces = FACES.get(self.enum(call.args[0]))
        if faces is None:
            self.error(path, "GL_INVALID_ENUM", f"{call.name}: face is not GL_FRONT, GL_BACK or GL_FRONT_AND_BACK "
                                                "(2.14.2)")
            return
        pname = self.enum_name(call.args[1])
        values = self._values("material", call, pname if pname in MATERIAL_SIZES else None, call.args[2], path)
        if values is None:
            return
        st = self.state
        tracked = st.tracked()
        value = values if len(values) > 1 else values[0]
        changed = False
        for face in faces:
            for prop in _MATERIAL_PROPS[pname]:
                if (face, prop) in tracked:
                    continue  # 2.14.3: it tracks the current colour; see the module docstring
                changed = changed or st.material[face][prop] != value
                st.material[face][prop] = value
                self.stamp(f"GL_{face.upper()} GL_{prop.upper()}")
        if changed:
            self.start_epoch()

    glMaterialf = glMateriali = glMaterialfv = glMaterialiv = _material

    def glColorMaterial(self, call: Call, path: tuple[int, ...]) -> None:
        face = FACE_KEYS.get(self.enum(call.args[0]))
        mode = COLOR_MATERIAL_MODES.get(self.enum(call.args[1]))
        if face is None or mode is None:
            self.error(path, "GL_INVALID_ENUM", "glColorMaterial: face is not GL_FRONT, GL_BACK or "
                       "GL_FRONT_AND_BACK, or mode not a material colour (2.14.3)")
            return
        st = self.state
        st.color_material_face, st.color_material_mode = face, mode
        self.stamp("glColorMaterial")
        if st.color_material:
            self.track_color()
