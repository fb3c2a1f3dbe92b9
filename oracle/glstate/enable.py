"""glEnable / glDisable and the modes beside them: glShadeModel (GL 2.1 section 2.14.7), glFrontFace and
glCullFace (3.5.1).

The lighting capabilities and the depth test (depth) are state; the pixel-only ones litmus knows
(blending, fog, texturing, smoothing, stipple...) only mark the pixels of later draws unjudged while enabled;
a capability litmus does not know marks both vertices and pixels of every later draw, and may itself have been
GL_INVALID_ENUM.
"""

from __future__ import annotations

from oracle.calls import Call
from oracle.gl_spec import ENUMS
from oracle.glstate.core import MachineBase
from oracle.glstate.unmodelled import HARMLESS_CAPS, PIXEL_CAPS

_CAP_NAMES = {ENUMS[name]: name for name in ("GL_LIGHTING", "GL_COLOR_MATERIAL", "GL_NORMALIZE", "GL_RESCALE_NORMAL",
                                              "GL_CULL_FACE", "GL_DEPTH_TEST")}
_CAPS = {value: name[3:].lower() for value, name in _CAP_NAMES.items()}  # the GLState field each sets
LIGHT_RANGE = range(ENUMS["GL_LIGHT0"], ENUMS["GL_LIGHT0"] + 0x1000)  # GL_LIGHT0 + i; beyond GL_MAX_LIGHTS they are
# GL_INVALID_ENUM


class EnableCalls(MachineBase):
    """glEnable, glDisable, glShadeModel, glFrontFace, glCullFace."""

    def _capability(self, call: Call, path: tuple[int, ...], on: bool) -> None:
        st = self.state
        cap = self.enum(call.args[0])
        if cap in _CAPS:
            was = getattr(st, _CAPS[cap])
            setattr(st, _CAPS[cap], on)
            self.stamp(_CAP_NAMES[cap])
            if cap == ENUMS["GL_COLOR_MATERIAL"] and on and not was:
                self.track_color()  # 2.14.3: the selected properties take the current colour at once
        elif cap in LIGHT_RANGE:
            index = cap - ENUMS["GL_LIGHT0"]
            if index >= st.max_lights:
                self.error(path, "GL_INVALID_ENUM", f"{call.name}: GL_LIGHT{index} is beyond GL_MAX_LIGHTS "
                                                    f"({st.max_lights}) (2.14.2)")
                return
            st.lights[index].enabled = on
            self.stamp(f"GL_LIGHT{index}")
        elif cap in PIXEL_CAPS:
            if on:
                st.pixel_caps[cap] = self.top
            else:
                st.pixel_caps.pop(cap, None)
        elif cap not in HARMLESS_CAPS:
            why = f"{call.name}({call.args[0]}) at call {self.top}: litmus does not model this capability"
            self.taint(f"{call.name}@{self.top}", why)
            st.errors.mark_unknown(why)

    def glEnable(self, call: Call, path: tuple[int, ...]) -> None:
        self._capability(call, path, True)

    def glDisable(self, call: Call, path: tuple[int, ...]) -> None:
        self._capability(call, path, False)

    def glShadeModel(self, call: Call, path: tuple[int, ...]) -> None:
        mode = {ENUMS["GL_FLAT"]: "flat", ENUMS["GL_SMOOTH"]: "smooth"}.get(self.enum(call.args[0]))
        if mode is None:
            self.error(path, "GL_INVALID_ENUM", "glShadeModel: not GL_FLAT or GL_SMOOTH (2.14.7)")
            return
        self.state.shade_model = mode
        self.stamp("glShadeModel")

    def glFrontFace(self, call: Call, path: tuple[int, ...]) -> None:
        mode = {ENUMS["GL_CW"]: "cw", ENUMS["GL_CCW"]: "ccw"}.get(self.enum(call.args[0]))
        if mode is None:
            self.error(path, "GL_INVALID_ENUM", "glFrontFace: not GL_CW or GL_CCW (3.5.1)")
            return
        self.state.front_face = mode
        self.stamp("glFrontFace")

    def glCullFace(self, call: Call, path: tuple[int, ...]) -> None:
        mode = {ENUMS[f"GL_{face.upper()}"]: face for face in ("front", "back", "front_and_back")}.get(
            self.enum(call.args[0]))
        if mode is None:
            self.error(path, "GL_INVALID_ENUM", "glCullFace: not GL_FRONT, GL_BACK or GL_FRONT_AND_BACK (3.5.1)")
            return
        self.state.cull_mode = mode
        self.stamp("glCullFace")
