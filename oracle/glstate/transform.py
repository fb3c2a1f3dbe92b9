"""The coordinate-transformation commands (GL 2.1 section 2.11): glMatrixMode, the matrix loads and products,
the stacks, glFrustum / glOrtho and glViewport.

``f`` entry points round their arguments to float32, ``d`` ones keep float64; products are float64.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from oracle.calls import Call
from oracle.gl_spec import ENUMS
from oracle.glstate.core import MachineBase
from oracle.glstate.matrix import (
    MatrixStack,
    frustum,
    frustum_problem,
    ortho,
    ortho_problem,
    rotate,
    scale,
    translate,
)
from oracle.glstate.params import to_float32

MATRIX_MODES = {ENUMS[f"GL_{mode.upper()}"]: mode for mode in ("modelview", "projection", "texture")}


def _numbers(call: Call) -> list[float]:
    """The call's float arguments as GL receives them (float32 for the ``f`` forms)."""
    flat = [x for a in call.args for x in (a if isinstance(a, tuple) else (a,))]
    if call.name.endswith(("f", "fv")):
        return [to_float32(float(x)) for x in flat]
    return [float(x) for x in flat]


def _column_major(m16: list[float]) -> np.ndarray:
    return np.asarray(m16, dtype=np.float64).reshape(4, 4).T


class TransformCalls(MachineBase):
    """The commands of section 2.11."""

    def _stack(self) -> MatrixStack:
        return self.state.stacks[self.state.matrix_mode]

    def _changed(self, why_undefined: str = "") -> None:
        """The current matrix changed at this call: provenance, and whether it is now undefined (NaN)."""
        st = self.state
        key = st.matrix_mode
        reason = st.undefined.get(key, "")
        self.stamp(key)
        if not np.all(np.isfinite(self._stack().top)):
            st.undefined[key] = why_undefined or reason or f"the {key} matrix is not finite"

    def _apply(self, call: Call, build: Callable[..., np.ndarray]) -> None:
        m = build(*_numbers(call))
        why = ""
        if not np.all(np.isfinite(m)):
            why = f"{call.name} at call {self.top} about a zero axis: the axis cannot be normalised (2.11.2)"
        self._stack().multiply(m)
        self._changed(why)

    def glMatrixMode(self, call: Call, path: tuple[int, ...]) -> None:
        mode = MATRIX_MODES.get(self.enum(call.args[0]))
        if mode is None:
            self.error(path, "GL_INVALID_ENUM", "glMatrixMode: not GL_MODELVIEW, GL_PROJECTION or GL_TEXTURE (2.11.2)")
            return
        self.state.matrix_mode = mode
        self.stamp("GL_MATRIX_MODE")

    def glLoadIdentity(self, call: Call, path: tuple[int, ...]) -> None:
        self._stack().load(np.eye(4))
        self._changed()

    def glLoadMatrixf(self, call: Call, path: tuple[int, ...]) -> None:
        self._stack().load(_column_major(_numbers(call)))
        self._changed()

    glLoadMatrixd = glLoadMatrixf

    def glMultMatrixf(self, call: Call, path: tuple[int, ...]) -> None:
        self._stack().multiply(_column_major(_numbers(call)))
        self._changed()

    glMultMatrixd = glMultMatrixf

    def glTranslatef(self, call: Call, path: tuple[int, ...]) -> None:
        self._apply(call, translate)

    glTranslated = glTranslatef

    def glRotatef(self, call: Call, path: tuple[int, ...]) -> None:
        self._apply(call, rotate)

    glRotated = glRotatef

    def glScalef(self, call: Call, path: tuple[int, ...]) -> None:
        self._apply(call, scale)

    glScaled = glScalef

    def glFrustum(self, call: Call, path: tuple[int, ...]) -> None:
        args = _numbers(call)
        problem = frustum_problem(*args)
        if problem:
            self.error(path, "GL_INVALID_VALUE", f"glFrustum: {problem} (2.11.2)")
            return
        self._apply(call, frustum)

    def glOrtho(self, call: Call, path: tuple[int, ...]) -> None:
        args = _numbers(call)
        problem = ortho_problem(*args)
        if problem:
            self.error(path, "GL_INVALID_VALUE", f"glOrtho: {problem} (2.11.2)")
            return
        self._apply(call, ortho)

    def _texture_unit(self, call: Call) -> bool:
        """Whether a stack command reaches the tracked stack (not an unknown unit's texture stack)."""
        st = self.state
        if st.matrix_mode == "texture" and st.texture_unit_unknown:
            st.errors.mark_unknown(f"{call.name} at call {self.top} on the texture stack of a unit litmus does not "
                                   f"track ({st.texture_unit_unknown})")
            return False
        return True

    def glPushMatrix(self, call: Call, path: tuple[int, ...]) -> None:
        if not self._texture_unit(call):
            return
        stack = self._stack()
        if not stack.push():
            self.error(path, "GL_STACK_OVERFLOW", f"glPushMatrix: the {self.state.matrix_mode} stack is full "
                                                  f"({stack.max_depth}) (2.11.2)")
            return
        self._changed()

    def glPopMatrix(self, call: Call, path: tuple[int, ...]) -> None:
        if not self._texture_unit(call):
            return
        stack = self._stack()
        if not stack.pop():
            self.error(path, "GL_STACK_UNDERFLOW", f"glPopMatrix: the {self.state.matrix_mode} stack has depth 1 "
                                                   "(2.11.2)")
            return
        self.state.undefined.pop(self.state.matrix_mode, None)
        self._changed()

    def glViewport(self, call: Call, path: tuple[int, ...]) -> None:
        x, y, width, height = (int(a) for a in call.args)
        if width < 0 or height < 0:
            self.error(path, "GL_INVALID_VALUE", "glViewport: negative width or height (2.11.1)")
            return
        self.state.viewport = (x, y, width, height)
        self.stamp("glViewport")
