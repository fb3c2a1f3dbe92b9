"""glEnable / glDisable and the modes beside them: glShadeModel (GL 2.1 section 2.14.7), glFrontFace and
glCullFace (3.5.1).

The lighting capabilities and the depth test (depth) are state; the pixel-only ones litmus knows
(blending, fog, texturing, smoothing, stipple...) only mark the pixels of later draws unjudged while enabled;
a capability litmus does not know marks both vertices and pixels of every later draw, and may itself have been
GL_INVALID_ENUM.
"""

from __future__ import annotations

from oracle.calls import Call
from oracle.glstate.core import MachineBase
from oracle.glstate.unmodelled import HARMLESS_CAPS, PIXEL_CAPS

_CAPS = {0x0B50: "lighting", 0x0B57: "color_material", 0x0BA1: "normalize", 0x803A: "rescale_normal",
         0x0B44: "cull_face", 0x0B71: "depth_test"}
_CAP_NAMES = {0x0B50: "GL_LIGHTING", 0x0B57: "GL_COLOR_MATERIAL", 0x0BA1: "GL_NORMALIZE", 0x803A: "GL_RESCALE_NORMAL",
              0x0B44: "GL_CULL_FACE", 0x0B71: "GL_DEPTH_TEST"}
LIGHT_RANGE = range(0x4000, 0x5000)  # GL_LIGHT0 + i; beyond GL_MAX_LIGHTS they are GL_INVALID_ENUM


class EnableCalls(MachineBase):
    """glEnable, glDisable, glShadeModel, glFrontFace, glCullFace."""

    def _capability(self, call: Call, path: tuple[int, ...], on: bool) -> None:
        st = self.state
        cap = self.enum(call.args[0])
        if cap in _CAPS:
            was = getattr(st, _CAPS[cap])
            setattr(st, _CAPS[cap], on)
            self.stamp(_CAP_NAMES[cap])
            if cap == 0x0B57 and on and not was:
                self.track_color()  # 2.14.3: the selected properties take the current colour at once
        elif cap in LIGHT_RANGE:
            index = cap - 0x4000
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
        mode = {0x1D00: "flat", 0x1D01: "smooth"}.get(self.enum(call.args[0]))
        if mode is None:
            self.error(path, "GL_INVALID_ENUM", "glShadeModel: not GL_FLAT or GL_SMOOTH (2.14.7)")
            return
        self.state.shade_model = mode
        self.stamp("glShadeModel")

    def glFrontFace(self, call: Call, path: tuple[int, ...]) -> None:
        mode = {0x0900: "cw", 0x0901: "ccw"}.get(self.enum(call.args[0]))
        if mode is None:
            self.error(path, "GL_INVALID_ENUM", "glFrontFace: not GL_CW or GL_CCW (3.5.1)")
            return
        self.state.front_face = mode
        self.stamp("glFrontFace")

    def glCullFace(self, call: Call, path: tuple[int, ...]) -> None:
        mode = {0x0404: "front", 0x0405: "back", 0x0408: "front_and_back"}.get(self.enum(call.args[0]))
        if mode is None:
            self.error(path, "GL_INVALID_ENUM", "glCullFace: not GL_FRONT, GL_BACK or GL_FRONT_AND_BACK (3.5.1)")
            return
        self.state.cull_mode = mode
        self.stamp("glCullFace")
