"""The draw commands: glBegin / glVertex / glEnd (GL 2.1 sections 2.6 and 2.7) and the client arrays with
glDrawArrays / glDrawElements (2.8), each turned into a ``Draw``.

A draw command is counted (``Draw.ordinal``) whenever it executes, also when it is erroneous and draws nothing,
but not when it is rejected inside glBegin/glEnd. A vertex takes the current normal and colour at its
glVertex call; a glMaterial call between vertices starts a new segment. After glDrawArrays / glDrawElements the
current normal and colour are undefined where their array was enabled (2.8), and so are the material
properties that track the colour. A draw's depth state is ``depth``'s.
"""

from __future__ import annotations

import copy
from collections.abc import Sequence
from dataclasses import replace

import numpy as np

from oracle.calls import Call
from oracle.glstate.core import NAN4, OpenDraw
from oracle.glstate.depth import DepthCalls
from oracle.glstate.draw_scene import build_scene, judged_count
from oracle.glstate.params import to_float32
from oracle.glstate.types import Draw, DrawVertices, Segment
from oracle.glstate.unmodelled import OTHER_CLIENT_ARRAYS, PIXEL_CAPS, VERTEX_CLIENT_ARRAYS
from oracle.glstate.varray import (
    ARRAY_ENUMS,
    INDEX_TYPES,
    POINTER_CALLS,
    ClientArrays,
    Pointer,
    fetch,
    pointer_error,
)
from oracle.scene import PRIMITIVES

# glBegin's modes, GL_POINTS = 0 .. GL_POLYGON = 9 (GL_LINE_LOOP is 2, GL_LINE_STRIP 3)
PRIMITIVE_MODES = {0: "points", 1: "lines", 2: "line_loop", 3: "line_strip", 4: "triangles", 5: "triangle_strip",
                   6: "triangle_fan", 7: "quads", 8: "quad_strip", 9: "polygon"}
assert set(PRIMITIVE_MODES.values()) == set(PRIMITIVES)


def _join(reasons: Sequence[str]) -> str:
    return "; ".join(dict.fromkeys(r for r in reasons if r))


class DrawingCalls(DepthCalls):
    """glBegin, glEnd, glVertex*, the client-array commands, glDrawArrays, glDrawElements."""

    # -- what a draw cannot be judged for ------------------------------------------------------------------

    def _not_judged(self, primitive: str) -> tuple[list[str], list[str]]:
        """The reasons from the state at large: (vertex, pixel)."""
        st = self.state
        both = list(st.tainted.values())
        vertex = [*both, *(f"{OTHER_CLIENT_ARRAYS[a]} enabled at call {k}: litmus does not model it"
                           for a, k in st.other_client_arrays.items() if a in VERTEX_CLIENT_ARRAYS)]
        pixel = [*both, *self.draw_depth()[1],
                 *(f"{PIXEL_CAPS[cap]} enabled at call {k}" for cap, k in st.pixel_caps.items()),
                 *(f"{name} at call {k}" for name, k in st.pixel_state.items()),
                 *(f"{name} at call {k} applies to {primitive}" for name, (k, prims) in st.primitive_state.items()
                   if primitive in prims)]
        return vertex, pixel

    def _emit(self, ordinal: int, path: tuple[int, ...], primitive: str, positions: np.ndarray, normals: np.ndarray,
              colors: np.ndarray, materials: Sequence[dict] | None, epochs: Sequence[int] | None,
              elements: tuple[int, ...] | None, extra: Sequence[str] = (), provenance: dict | None = None) -> None:
        """Build the Draw of these vertices under the current state (``materials[epochs[i]]``: the material
        vertex i was specified under, for glBegin/glEnd) and record it; the machine's ``draw_hook`` first, if
        it has one."""
        if self.draw_hook is not None:
            got = self.draw_hook(DrawVertices(ordinal, path, primitive, positions, normals, colors, materials, epochs,
                                              elements), self.state)
            positions, normals, colors = got.positions, got.normals, got.colors
            materials, epochs, elements = got.materials, got.epochs, got.elements
        st = self.state
        n = len(positions)
        first = materials[epochs[0]] if materials and epochs else None
        scene, vertex, pixel = build_scene(st, primitive, positions, normals, colors, first)
        judged = judged_count(primitive, n)
        runs: list[tuple[int, int, dict | None]] = []
        start = 0
        for i in range(1, judged + 1):
            if i == judged or (epochs and epochs[i] != epochs[start]):
                runs.append((start, i, materials[epochs[start]] if materials and epochs else None))
                start = i
        segments = []
        for a, b, material in runs:
            if a == 0 and b == n and material is first:
                seg_scene = replace(scene, primitive="points")
            else:
                seg_scene, v2, p2 = build_scene(st, "points", positions[a:b], normals[a:b], colors[a:b], material)
                vertex, pixel = [*vertex, *v2], [*pixel, *p2]
            segments.append(Segment(a, b, seg_scene))
        state_vertex, state_pixel = self._not_judged(primitive)
        vertex_reasons = [*extra, *state_vertex, *vertex]
        self.draws.append(Draw(
            ordinal=ordinal, call=self.top, path=path, primitive=primitive, scene=scene, segments=tuple(segments),
            elements=elements, cull=st.cull_mode if st.cull_face else None,
            vertex_not_judged=_join(vertex_reasons),
            pixel_not_judged=_join([*vertex_reasons, *state_pixel, *pixel]),  # pixels are made of vertex colours
            provenance=dict(provenance if provenance is not None else st.provenance),
            depth=self.draw_depth()[0], depth_epoch=st.depth_epoch, color_epoch=st.color_epoch))

    def _empty_draw(self, path: tuple[int, ...], primitive: str, elements: tuple[int, ...] | None) -> None:
        empty4, empty3 = np.zeros((0, 4)), np.zeros((0, 3))
        self._emit(self.ordinal, path, primitive, empty4, empty3, empty4, None, None, elements)
        self.ordinal += 1

    # -- glBegin / glEnd ---------------------------------------------------------------------------------

    def glBegin(self, call: Call, path: tuple[int, ...]) -> None:
        primitive = PRIMITIVE_MODES.get(self.enum(call.args[0]))
        if primitive is None:
            self.error(path, "GL_INVALID_ENUM", "glBegin: mode is not a primitive (2.6.1)")
            self._empty_draw(path, "points", None)
            return
        self.open = OpenDraw(self.ordinal, primitive, self.top, path, materials=[copy.deepcopy(self.state.material)])
        self.ordinal += 1

    def glEnd(self, call: Call, path: tuple[int, ...]) -> None:
        if self.open is None:
            self.error(path, "GL_INVALID_OPERATION", "glEnd without glBegin (2.6.3)")
            return
        self.finish_open(path)

    def finish_open(self, path: tuple[int, ...], extra: Sequence[str] = ()) -> None:
        """Turn the open glBegin into its Draw (at glEnd, or at the stream's end with ``extra`` saying so)."""
        d = self.open
        assert d is not None
        self.open = None
        n = len(d.positions)
        positions = np.asarray(d.positions, dtype=np.float64).reshape(n, 4)
        normals = np.asarray(d.normals, dtype=np.float64).reshape(n, 3)
        colors = np.asarray(d.colors, dtype=np.float64).reshape(n, 4)
        self._emit(d.ordinal, path, d.primitive, positions, normals, colors, d.materials, d.epochs, None, extra,
                   d.provenance)

    def _vertex(self, call: Call, path: tuple[int, ...], xyzw: Sequence[float]) -> None:
        d = self.open
        if d is None:
            self.taint(f"{call.name}@{self.top}", f"{call.name} at call {self.top} outside glBegin/glEnd: the spec "
                       "gives it no meaning (2.7)")
            return
        position = [0.0, 0.0, 0.0, 1.0]
        position[: len(xyzw)] = [to_float32(float(x)) for x in xyzw]
        if d.provenance is None:
            d.provenance = dict(self.state.provenance)
        d.positions.append(tuple(position))
        d.normals.append(tuple(self.state.normal))
        d.colors.append(tuple(self.state.color))
        d.epochs.append(len(d.materials) - 1)

    def glVertex2f(self, call: Call, path: tuple[int, ...]) -> None:
        self._vertex(call, path, call.args)

    glVertex3f = glVertex4f = glVertex2f

    def glVertex2fv(self, call: Call, path: tuple[int, ...]) -> None:
        self._vertex(call, path, call.args[0])

    glVertex3fv = glVertex4fv = glVertex2fv

    # -- client arrays -----------------------------------------------------------------------------------

    def _client_state(self, call: Call, path: tuple[int, ...], on: bool) -> None:
        st = self.state
        value = self.enum(call.args[0])
        if value in ARRAY_ENUMS:
            (st.client_enabled.add if on else st.client_enabled.discard)(ARRAY_ENUMS[value])
            self.stamp(f"{call.args[0]}")
        elif value in OTHER_CLIENT_ARRAYS:
            if on:
                st.other_client_arrays[value] = self.top
            else:
                st.other_client_arrays.pop(value, None)
        else:
            self.error(path, "GL_INVALID_ENUM", f"{call.name}: not a client array (2.8)")

    def glEnableClientState(self, call: Call, path: tuple[int, ...]) -> None:
        self._client_state(call, path, True)

    def glDisableClientState(self, call: Call, path: tuple[int, ...]) -> None:
        self._client_state(call, path, False)

    def _pointer(self, call: Call, path: tuple[int, ...]) -> None:
        array = POINTER_CALLS[call.name]
        if array == "normal":
            size, (gl_type, stride, rows) = 3, call.args
        else:
            size, gl_type, stride, rows = call.args
        problem = pointer_error(array, int(size), self.enum(gl_type), int(stride))
        if problem:
            self.error(path, *problem)
            return
        self.state.pointers[array] = Pointer(int(size), self.enum(gl_type), int(stride), tuple(rows), self.top)
        self.stamp(call.name)

    glVertexPointer = glNormalPointer = glColorPointer = _pointer

    # -- glDrawArrays / glDrawElements -------------------------------------------------------------------

    def _array_draw(self, call: Call, path: tuple[int, ...], elements: Sequence[int], arrays: ClientArrays,
                    extra: Sequence[str]) -> None:
        primitive = PRIMITIVE_MODES[self.enum(call.args[0])]
        st = self.state
        got = fetch(arrays, elements, st.normal, st.color)
        used = tuple(elements) if "vertex" in arrays.enabled else ()
        problems = [f"{call.name} at call {self.top}: {p}" for p in (*extra, *got.problems)]
        self._emit(self.ordinal, path, primitive, got.positions, got.normals, got.colors, None, None, used, problems)
        self.ordinal += 1
        why = f"undefined after {call.name} at call {self.top} with its array enabled (2.8)"
        if "color" in arrays.enabled:
            st.color = NAN4
            self.stamp("GL_CURRENT_COLOR")
            st.undefined["GL_CURRENT_COLOR"] = f"GL_CURRENT_COLOR is {why}"
            self.track_color()
        if "normal" in arrays.enabled:
            st.normal = NAN4[:3]
            self.stamp("GL_CURRENT_NORMAL")
            st.undefined["GL_CURRENT_NORMAL"] = f"GL_CURRENT_NORMAL is {why}"

    def _mode_error(self, call: Call, path: tuple[int, ...], count: int) -> bool:
        """glDrawArrays / glDrawElements' shared errors (2.8): a negative count, a mode that is no primitive.
        True (after recording the error and an empty draw) if there is one."""
        mode = PRIMITIVE_MODES.get(self.enum(call.args[0]))
        if count < 0:
            self.error(path, "GL_INVALID_VALUE", f"{call.name}: negative count (2.8)")
        elif mode is None:
            self.error(path, "GL_INVALID_ENUM", f"{call.name}: mode is not a primitive (2.8)")
        else:
            return False
        self._empty_draw(path, mode or "points", ())
        return True

    def glDrawArrays(self, call: Call, path: tuple[int, ...], arrays: ClientArrays | None = None) -> None:
        first, count = int(call.args[1]), int(call.args[2])
        if self._mode_error(call, path, count):
            return
        extra = ["a negative first element (2.8 defines no element before 0)"] if first < 0 else []
        self._array_draw(call, path, range(first, first + count), arrays or self.state.client_arrays(), extra)

    def glDrawElements(self, call: Call, path: tuple[int, ...], arrays: ClientArrays | None = None) -> None:
        count = int(call.args[1])
        if self._mode_error(call, path, count):
            return
        largest = INDEX_TYPES.get(self.enum(call.args[2]))
        if largest is None:
            self.error(path, "GL_INVALID_ENUM", "glDrawElements: type is not GL_UNSIGNED_BYTE, GL_UNSIGNED_SHORT or "
                                                "GL_UNSIGNED_INT (2.8)")
            self._empty_draw(path, PRIMITIVE_MODES[self.enum(call.args[0])], ())
            return
        indices = tuple(int(i) for i in call.args[3])
        extra = []
        if len(indices) < count:
            extra.append(f"{count} indices read, {len(indices)} given")
        if any(i > largest for i in indices[:count]):
            extra.append(f"an index beyond {call.args[2]}'s range")
        self._array_draw(call, path, indices[:count], arrays or self.state.client_arrays(), extra)
