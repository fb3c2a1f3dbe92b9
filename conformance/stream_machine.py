"""A hypothesis state machine that writes random GL call streams in the orders real programs use.

Each rule appends calls to a stream: lights and materials, glColor / glNormal, glColorMaterial and its
enable in every order, matrix modes and stacks, Begin/End with material and colour changes between the
vertices, client arrays, display lists that hold lighting state, queries; now and then a call that GL must
reject (inside Begin/End, an out-of-range value, a stack overflow). At the end (teardown) the whole stream
runs on the backend and on the oracle's state machine (``Check.check_stream``); hypothesis then shrinks a
failing stream to the fewest rules that still fail.

``groups`` picks which rules a test uses (one test per feature): "order" (material, colour, colour material,
enables), "matrices" (lights under matrix modes and stack depths), "lists" (display lists), "immediate"
(Begin/End against arrays); the drawing and query rules are always on.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from typing import Any

from hypothesis import strategies as st
from hypothesis.stateful import RuleBasedStateMachine, initialize, precondition, rule

from oracle.calls import Call, CallStream, call

LIGHTS = (0, 1, 2)
FACES = ("GL_FRONT", "GL_BACK", "GL_FRONT_AND_BACK")
CM_MODES = ("GL_EMISSION", "GL_AMBIENT", "GL_DIFFUSE", "GL_SPECULAR", "GL_AMBIENT_AND_DIFFUSE")
MATERIAL_COLORS = ("GL_AMBIENT", "GL_DIFFUSE", "GL_SPECULAR", "GL_EMISSION", "GL_AMBIENT_AND_DIFFUSE")
CAPS = ("GL_LIGHTING", "GL_LIGHT0", "GL_LIGHT1", "GL_LIGHT2", "GL_COLOR_MATERIAL", "GL_NORMALIZE",
        "GL_RESCALE_NORMAL", "GL_CULL_FACE")
PRIMITIVES = ("GL_POINTS", "GL_TRIANGLES", "GL_TRIANGLE_STRIP", "GL_QUADS", "GL_POLYGON", "GL_LINES")
MAX_DEPTH = 2  # pushes above the base matrix: GL guarantees 32 modelview and 2 projection entries
MAX_LISTS = 3
MAX_CALLS = 120

unit = st.floats(0.0, 1.0, allow_nan=False).map(lambda x: round(x, 3))
colors = st.tuples(unit, unit, unit, unit)
coords = st.floats(-0.8, 0.8, allow_nan=False).map(lambda x: round(x, 3))
points = st.tuples(coords, coords, coords)
normals = st.tuples(coords, coords, st.floats(0.2, 1.0).map(lambda x: round(x, 3)))
angles = st.floats(-60.0, 60.0).map(lambda x: round(x, 2))


class StreamMachine(RuleBasedStateMachine):
    """Builds one call stream per run; ``check(stream)`` judges it at teardown (set by ``machine_for``)."""

    groups: frozenset[str] = frozenset()
    check: Callable[[CallStream], Any] = staticmethod(lambda stream: None)

    def __init__(self) -> None:
        super().__init__()
        self.calls: list[Call] = []
        self.compiling: int | None = None  # the list being compiled
        self.depth = {"GL_MODELVIEW": 0, "GL_PROJECTION": 0}
        self.mode = "GL_MODELVIEW"

    def emit(self, name: str, *args: Any) -> None:
        self.calls.append(call(name, *args))

    def room(self) -> bool:
        return len(self.calls) < MAX_CALLS

    @initialize()
    def scene_setup(self) -> None:
        """A light the draws can see, so that colour differences show."""
        self.emit("glEnable", "GL_LIGHTING")
        self.emit("glEnable", "GL_LIGHT0")

    # -- lighting state ----------------------------------------------------------------------------------

    @precondition(lambda self: self.room())
    @rule(light=st.sampled_from(LIGHTS), pname=st.sampled_from(("GL_AMBIENT", "GL_DIFFUSE", "GL_SPECULAR")),
          value=colors)
    def light_color(self, light: int, pname: str, value: tuple) -> None:
        self.emit("glLightfv", f"GL_LIGHT{light}", pname, value)

    @precondition(lambda self: self.room())
    @rule(light=st.sampled_from(LIGHTS), xyz=points, w=st.sampled_from((0.0, 1.0)))
    def light_position(self, light: int, xyz: tuple, w: float) -> None:
        x, y, z = xyz
        self.emit("glLightfv", f"GL_LIGHT{light}", "GL_POSITION", (x, y, abs(z) + 1.0, w))

    @precondition(lambda self: self.room())
    @rule(light=st.sampled_from(LIGHTS), pname=st.sampled_from(("GL_SPOT_EXPONENT", "GL_SPOT_CUTOFF",
                                                                 "GL_LINEAR_ATTENUATION")),
          value=st.sampled_from((0.0, 2.0, 45.0, 180.0, 130.0, -1.0)))
    def light_scalar(self, light: int, pname: str, value: float) -> None:
        """Legal and illegal values (GL_INVALID_VALUE, leaving the light unchanged)."""
        self.emit("glLightf", f"GL_LIGHT{light}", pname, value)

    @precondition(lambda self: self.room() and "order" in self.groups)
    @rule(face=st.sampled_from(FACES), pname=st.sampled_from(MATERIAL_COLORS), value=colors)
    def material(self, face: str, pname: str, value: tuple) -> None:
        """Outside Begin/End (inside: the immediate rule)."""
        self.emit("glMaterialfv", face, pname, value)

    @precondition(lambda self: self.room() and "order" in self.groups)
    @rule(face=st.sampled_from(FACES), value=st.sampled_from((0.0, 5.0, 40.0, 128.0, 129.0)))
    def shininess(self, face: str, value: float) -> None:
        self.emit("glMaterialf", face, "GL_SHININESS", value)

    @precondition(lambda self: self.room())
    @rule(value=colors)
    def color(self, value: tuple) -> None:
        self.emit("glColor4f", *value)

    @rule(value=normals)
    def normal(self, value: tuple) -> None:
        """Always a valid step (so that a long stream never leaves hypothesis without one): past MAX_CALLS it
        makes no call."""
        if self.room():
            self.emit("glNormal3f", *value)

    @precondition(lambda self: self.room() and "order" in self.groups)
    @rule(face=st.sampled_from(FACES), mode=st.sampled_from(CM_MODES))
    def color_material(self, face: str, mode: str) -> None:
        self.emit("glColorMaterial", face, mode)

    @precondition(lambda self: self.room())
    @rule(cap=st.sampled_from(CAPS), on=st.booleans())
    def enable(self, cap: str, on: bool) -> None:
        if cap in ("GL_COLOR_MATERIAL", "GL_CULL_FACE") and "order" not in self.groups:
            return
        self.emit("glEnable" if on else "glDisable", cap)

    @precondition(lambda self: self.room() and "order" in self.groups)
    @rule(two_side=st.booleans(), local=st.booleans(), separate=st.booleans(), ambient=colors)
    def light_model(self, two_side: bool, local: bool, separate: bool, ambient: tuple) -> None:
        self.emit("glLightModeli", "GL_LIGHT_MODEL_TWO_SIDE", int(two_side))
        self.emit("glLightModeli", "GL_LIGHT_MODEL_LOCAL_VIEWER", int(local))
        self.emit("glLightModeli", "GL_LIGHT_MODEL_COLOR_CONTROL",
                  "GL_SEPARATE_SPECULAR_COLOR" if separate else "GL_SINGLE_COLOR")
        self.emit("glLightModelfv", "GL_LIGHT_MODEL_AMBIENT", ambient)

    # -- matrices ----------------------------------------------------------------------------------------

    @precondition(lambda self: self.room() and "matrices" in self.groups)
    @rule(mode=st.sampled_from(("GL_MODELVIEW", "GL_PROJECTION")))
    def matrix_mode(self, mode: str) -> None:
        self.emit("glMatrixMode", mode)
        self.mode = mode

    @precondition(lambda self: self.room() and "matrices" in self.groups)
    @rule(push=st.booleans())
    def push_pop(self, push: bool) -> None:
        """Kept within the depths GL guarantees (the state machine takes the backend's own limits too, so a
        stream that shrinking made deeper is still judged right); one pop too many is GL_STACK_UNDERFLOW."""
        if push and self.depth[self.mode] < MAX_DEPTH:
            self.emit("glPushMatrix")
            self.depth[self.mode] += 1
        elif not push:
            self.emit("glPopMatrix")
            self.depth[self.mode] = max(0, self.depth[self.mode] - 1)

    @precondition(lambda self: self.room() and "matrices" in self.groups)
    @rule(angle=angles, axis=normals, shift=points, kind=st.sampled_from(("rotate", "translate", "scale",
                                                                          "identity")))
    def transform(self, angle: float, axis: tuple, shift: tuple, kind: str) -> None:
        if kind == "rotate":
            self.emit("glRotatef", angle, *axis)
        elif kind == "translate":
            self.emit("glTranslatef", shift[0] / 4, shift[1] / 4, shift[2] / 4)
        elif kind == "scale":
            self.emit("glScalef", 1.0 + shift[0] / 2, 1.0 + shift[1] / 2, 1.0 + shift[2] / 2)
        else:
            self.emit("glLoadIdentity")

    # -- drawing -----------------------------------------------------------------------------------------

    @precondition(lambda self: self.room() and self.groups & {"immediate", "order", "lists"})
    @rule(primitive=st.sampled_from(PRIMITIVES), items=st.lists(st.one_of(
        st.tuples(st.just("vertex"), points), st.tuples(st.just("color"), colors),
        st.tuples(st.just("normal"), normals), st.tuples(st.just("material"), st.sampled_from(FACES), colors),
        st.tuples(st.just("illegal"), st.sampled_from(("glColorMaterial", "glLightf", "glShininess129")))),
        max_size=8))
    def immediate(self, primitive: str, items: list) -> None:
        """One glBegin ... glEnd as one rule (so that shrinking removes it whole): vertices with glColor,
        glNormal and glMaterial between them, and now and then a call GL must reject there."""
        self.emit("glBegin", primitive)
        for item in items:
            kind = item[0]
            if kind == "vertex":
                self.emit("glVertex3f", *item[1])
            elif kind == "color":
                self.emit("glColor4f", *item[1])
            elif kind == "normal":
                self.emit("glNormal3f", *item[1])
            elif "order" not in self.groups:
                continue
            elif kind == "material":
                self.emit("glMaterialfv", item[1], "GL_DIFFUSE", item[2])
            elif item[1] == "glColorMaterial":
                self.emit("glColorMaterial", "GL_FRONT", "GL_DIFFUSE")  # GL_INVALID_OPERATION inside
            elif item[1] == "glLightf":
                self.emit("glLightf", "GL_LIGHT0", "GL_SPOT_EXPONENT", 2.0)  # GL_INVALID_OPERATION inside
            else:
                self.emit("glMaterialf", "GL_FRONT", "GL_SHININESS", 129.0)  # GL_INVALID_VALUE
        self.emit("glEnd")

    @precondition(lambda self: self.room())
    @rule(primitive=st.sampled_from(PRIMITIVES), rows=st.lists(st.tuples(points, normals, colors), min_size=1,
                                                                max_size=6),
          with_normals=st.booleans(), with_colors=st.booleans(), indexed=st.booleans())
    def draw_arrays(self, primitive: str, rows: list, with_normals: bool, with_colors: bool, indexed: bool) -> None:
        self.emit("glEnableClientState", "GL_VERTEX_ARRAY")
        self.emit("glVertexPointer", 3, "GL_FLOAT", 0, tuple(r[0] for r in rows))
        for on, cap, pointer, data in ((with_normals, "GL_NORMAL_ARRAY", "glNormalPointer", [r[1] for r in rows]),
                                       (with_colors, "GL_COLOR_ARRAY", "glColorPointer", [r[2] for r in rows])):
            if on:
                self.emit("glEnableClientState", cap)
                if pointer == "glNormalPointer":
                    self.emit(pointer, "GL_FLOAT", 0, tuple(data))
                else:
                    self.emit(pointer, 4, "GL_FLOAT", 0, tuple(data))
            else:
                self.emit("glDisableClientState", cap)
        if indexed:
            self.emit("glDrawElements", primitive, len(rows), "GL_UNSIGNED_INT", tuple(reversed(range(len(rows)))))
        else:
            self.emit("glDrawArrays", primitive, 0, len(rows))

    # -- display lists -----------------------------------------------------------------------------------

    @precondition(lambda self: self.room() and self.compiling is None and "lists" in self.groups)
    @rule(number=st.integers(1, MAX_LISTS), execute=st.booleans())
    def new_list(self, number: int, execute: bool) -> None:
        self.emit("glNewList", number, "GL_COMPILE_AND_EXECUTE" if execute else "GL_COMPILE")
        self.compiling = number

    @precondition(lambda self: self.compiling is not None)
    @rule()
    def end_list(self) -> None:
        self.emit("glEndList")
        self.compiling = None

    @precondition(lambda self: self.room() and self.compiling is None and "lists" in self.groups)
    @rule(number=st.integers(1, MAX_LISTS))
    def call_list(self, number: int) -> None:
        """Any list number: one never compiled (or removed by shrinking) is no list, and calling it does nothing."""
        self.emit("glCallList", number)

    # -- queries -----------------------------------------------------------------------------------------

    @precondition(lambda self: self.room() and self.compiling is None)
    @rule(kind=st.sampled_from(("light", "material", "color", "normal")), light=st.sampled_from(LIGHTS),
          face=st.sampled_from(("GL_FRONT", "GL_BACK")),
          pname=st.sampled_from(("GL_AMBIENT", "GL_DIFFUSE", "GL_SPECULAR", "GL_POSITION")))
    def query(self, kind: str, light: int, face: str, pname: str) -> None:
        if kind == "light":
            self.emit("glGetLightfv", f"GL_LIGHT{light}", pname)
        elif kind == "material":
            self.emit("glGetMaterialfv", face, "GL_EMISSION" if pname == "GL_POSITION" else pname)
        else:
            self.emit("glGetFloatv", "GL_CURRENT_COLOR" if kind == "color" else "GL_CURRENT_NORMAL")

    def teardown(self) -> None:
        if _cut_short():
            return
        if self.compiling is not None:
            self.emit("glEndList")
        if any(c.name in ("glEnd", "glDrawArrays", "glDrawElements", "glCallList", "glGetLightfv", "glGetMaterialfv",
                          "glGetFloatv") for c in self.calls):
            type(self).check(stream_of(self.calls, sorted(self.groups)))


def _cut_short() -> bool:
    """Whether hypothesis stopped this example before its end (its data ran out, as when a saved example is
    replayed against changed rules). Hypothesis then discards the example together with any exception teardown
    raises (hypothesis.core: an error in a finally block while the data is frozen), so a stream checked here
    would be recorded as a failure in a test that passes."""
    from hypothesis.control import current_build_context, currently_in_test_context

    data = getattr(current_build_context(), "data", None) if currently_in_test_context() else None
    return bool(getattr(data, "frozen", False))


def stream_of(calls: Iterable[Call], groups: list[str]) -> CallStream:
    """The machine's calls after a 64x64 viewport, so that the stream's pixels have a known size."""
    return CallStream((call("glViewport", 0, 0, 64, 64), *calls), name="stateful: " + ", ".join(groups))


def machine_for(check: Callable[[CallStream], Any], groups: Iterable[str]) -> type[StreamMachine]:
    """A StreamMachine subclass that judges its streams with ``check`` and uses the rules of ``groups``."""
    return type("StreamMachine_" + "_".join(sorted(groups)), (StreamMachine,),
                {"groups": frozenset(groups), "check": staticmethod(check)})
