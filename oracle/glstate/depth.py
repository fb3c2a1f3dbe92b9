"""The depth buffer's state and its commands: glDepthFunc, glDepthMask (GL 2.1 sections 4.1.6 and 4.2.2),
glDepthRange (2.11.1), glClearDepth and glClear (4.2.3); GL_DEPTH_TEST itself is enabled in enable.

The pixels of a draw under the depth test are predictable (``Draw.depth`` "less" or "lequal", no pixel reason)
when the function is GL_LESS or GL_LEQUAL, the depth range the default [0, 1], the depth mask on, and the depth
buffer holds 1.0 where nothing drew since its last clear: cleared with glClear(GL_DEPTH_BUFFER_BIT) while the
clear value was 1.0, the mask on and the scissor test off, since the stream's start or the last frame boundary
(glXSwapBuffers and its kin: the machine does not follow the buffer across frames; a window's depth buffer
starts undefined). Each glClear of the depth buffer starts a new depth epoch and each of the colour buffer, or
frame boundary, a new colour epoch: the draws of one depth epoch compete in the depth test, and a draw's colour
survives only until the next colour epoch (``oracle.raster.predict_frame``).

Errors (2.5): glDepthFunc with a function that is none of the eight, GL_INVALID_ENUM (4.1.6); glClear with a
bit other than the colour, depth, stencil and accumulation buffers', GL_INVALID_VALUE (4.2.3). glDepthRange's
and glClearDepth's arguments are clamped to [0, 1] (2.11.1, 4.2.3).
"""

from __future__ import annotations

import math
from typing import Any

from oracle.calls import Call, enum_arg, enum_value
from oracle.gl_spec import ENUMS, enum
from oracle.glstate.core import MachineBase

DEPTH_FUNCS = {ENUMS[f"GL_{name.upper()}"]: name
               for name in ("never", "less", "equal", "lequal", "greater", "notequal", "gequal", "always")}
PREDICTED_FUNCS = frozenset({"less", "lequal"})
COLOR_BIT, DEPTH_BIT, STENCIL_BIT, ACCUM_BIT = (ENUMS[f"GL_{name}_BUFFER_BIT"]
                                                for name in ("COLOR", "DEPTH", "STENCIL", "ACCUM"))
CLEAR_BITS = COLOR_BIT | DEPTH_BIT | STENCIL_BIT | ACCUM_BIT
SCISSOR_TEST = enum("GL_SCISSOR_TEST")
# window-system calls that end a frame: the colour buffer drawn is shown and the next frame's undefined
FRAME_ENDS = frozenset({"glXSwapBuffers", "eglSwapBuffers", "wglSwapBuffers", "CGLFlushDrawable", "glutSwapBuffers"})
# unmodelled calls that set depth state (the ES / GL 4.1 float forms): what they set is unknown afterwards
DEPTH_VALUE_CALLS = {"glClearDepthf": "GL_DEPTH_CLEAR_VALUE", "glClearDepthx": "GL_DEPTH_CLEAR_VALUE",
                     "glDepthRangef": "GL_DEPTH_RANGE", "glDepthRangex": "GL_DEPTH_RANGE"}


def _clamp01(x: float) -> float:
    return x if math.isnan(x) else min(max(x, 0.0), 1.0)


def _mask(arg: Any) -> int | None:
    """A bitmask or boolean argument as a number (None if it is neither)."""
    if isinstance(arg, str):
        return enum_value(arg)
    return int(arg) if isinstance(arg, int | float) else None


class DepthCalls(MachineBase):
    """glDepthFunc, glDepthMask, glDepthRange, glClearDepth, glClear; frame boundaries; what a draw's depth is."""

    def glDepthFunc(self, call: Call, path: tuple[int, ...]) -> None:
        value = self.enum(call.args[0])
        if value not in DEPTH_FUNCS:
            self.error(path, "GL_INVALID_ENUM", "glDepthFunc: not one of the eight depth functions (4.1.6)")
            return
        self.state.depth_func = value
        self.stamp("GL_DEPTH_FUNC")

    def glDepthMask(self, call: Call, path: tuple[int, ...]) -> None:
        value = _mask(call.args[0])
        self.state.depth_mask = bool(value)  # GLboolean: any non-zero value is GL_TRUE
        self.stamp("GL_DEPTH_WRITEMASK")

    def glDepthRange(self, call: Call, path: tuple[int, ...]) -> None:
        self.state.depth_range = (_clamp01(float(call.args[0])), _clamp01(float(call.args[1])))
        self.stamp("GL_DEPTH_RANGE")
        if any(math.isnan(v) for v in self.state.depth_range):
            self.state.undefined["GL_DEPTH_RANGE"] = f"glDepthRange at call {self.top} with NaN"

    def glClearDepth(self, call: Call, path: tuple[int, ...]) -> None:
        self.state.clear_depth = _clamp01(float(call.args[0]))
        self.stamp("GL_DEPTH_CLEAR_VALUE")
        if math.isnan(self.state.clear_depth):
            self.state.undefined["GL_DEPTH_CLEAR_VALUE"] = f"glClearDepth at call {self.top} with NaN"

    def glClear(self, call: Call, path: tuple[int, ...]) -> None:
        st = self.state
        mask = _mask(call.args[0])
        if mask is None or mask & ~CLEAR_BITS:
            self.error(path, "GL_INVALID_VALUE", "glClear: a bit other than GL_COLOR_BUFFER_BIT, GL_DEPTH_BUFFER_BIT, "
                                                 "GL_STENCIL_BUFFER_BIT and GL_ACCUM_BUFFER_BIT (4.2.3)")
            return
        if mask & COLOR_BIT:
            st.color_epoch += 1
        if not mask & DEPTH_BIT or not st.depth_mask:
            return  # 4.2.3: the depth write mask applies to glClear too: the buffer keeps what it held
        st.depth_epoch += 1
        self.stamp("depth buffer")
        if SCISSOR_TEST in st.pixel_caps:
            st.depth_buffer = f"glClear at call {self.top} cleared only the scissor box of the depth buffer " \
                              f"(GL_SCISSOR_TEST enabled at call {st.pixel_caps[SCISSOR_TEST]})"
        elif "GL_DEPTH_CLEAR_VALUE" in st.undefined:
            st.depth_buffer = f"glClear at call {self.top} cleared the depth buffer to a value litmus does not " \
                              f"know ({st.undefined['GL_DEPTH_CLEAR_VALUE']})"
        elif st.clear_depth != 1.0:
            st.depth_buffer = f"glClear at call {self.top} cleared the depth buffer to {st.clear_depth:g}, not 1 " \
                              "(litmus predicts a depth buffer cleared to 1 only)"
        else:
            st.depth_buffer = ""

    # -- what the window system and unmodelled calls do to it ------------------------------------------

    def depth_effects(self, call: Call) -> None:
        """An unmodelled call's effect on the buffers: a frame boundary, or depth state it sets unknown."""
        st = self.state
        if call.name in FRAME_ENDS:
            st.color_epoch += 1
            st.depth_buffer = f"no glClear of the depth buffer since {call.name} at call {self.top} ended the frame"
        elif call.name in DEPTH_VALUE_CALLS:
            key = DEPTH_VALUE_CALLS[call.name]
            if key == "GL_DEPTH_RANGE":
                st.depth_range = (math.nan, math.nan)
            else:
                st.clear_depth = math.nan
            self.stamp(key)
            st.undefined[key] = f"{call.name} at call {self.top}: litmus does not model it"

    # -- a draw's depth --------------------------------------------------------------------------------

    def draw_depth(self) -> tuple[str | None, list[str]]:
        """(the depth function, None with the test off; why the draw's pixels cannot be predicted under it)."""
        st = self.state
        if not st.depth_test:
            return None, []
        func = DEPTH_FUNCS[st.depth_func]
        enabled = f"GL_DEPTH_TEST enabled at call {st.provenance.get('GL_DEPTH_TEST', '?')}"
        why = []
        if func not in PREDICTED_FUNCS:
            why.append(f"{enabled} with glDepthFunc({enum_arg(st.depth_func)}) at call "
                       f"{st.provenance.get('GL_DEPTH_FUNC', '?')}: litmus predicts GL_LESS and GL_LEQUAL only")
        if not st.depth_mask:
            why.append(f"{enabled} with glDepthMask(GL_FALSE) at call {st.provenance.get('GL_DEPTH_WRITEMASK', '?')}: "
                       "litmus predicts a depth buffer that is written")
        if "GL_DEPTH_RANGE" in st.undefined:
            why.append(f"{enabled} with an unknown depth range: {st.undefined['GL_DEPTH_RANGE']}")
        elif st.depth_range != (0.0, 1.0):
            near, far = st.depth_range
            why.append(f"{enabled} with glDepthRange({near:g}, {far:g}) at call "
                       f"{st.provenance.get('GL_DEPTH_RANGE', '?')}: litmus predicts the default range [0, 1] only")
        if st.depth_buffer:
            why.append(f"{enabled}: {st.depth_buffer}")
        return func, why
