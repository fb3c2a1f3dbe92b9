"""The fixed-function lighting subset of GL 2.1 as a state machine: ``execute(stream)`` runs a call stream
(``oracle.calls.CallStream``) from GL's initial state, call by call, and returns every draw with the state
it was lit under, every query with the value GL must return, and every error GL must record.

The rules, each with its section of the GL 2.1 specification, live with the commands they govern:
``transform`` (2.11: matrices, stacks, viewport), ``light`` (2.7 and 2.14: current
colour and normal, lights, light model, materials, colour material), ``enable`` (glEnable and
the modes), ``depth`` (4.1.6, 4.2: the depth test, buffer clears, frame boundaries),
``draw`` (2.6 Begin/End, 2.8 vertex arrays), ``get`` (6.1, 2.5 glGetError),
``errors`` (2.5: the error flags), ``unmodelled`` (calls and capabilities litmus does not
model). This module dispatches the calls and holds what governs them all:

* 2.5: an erroneous call records its error and changes nothing else;
* 2.6.3: between glBegin and glEnd only glVertex, glColor, glNormal, glMaterial, glCallList, glEnd (and,
  unmodelled, glTexCoord, glEdgeFlag, glEvalCoord, glArrayElement...) are allowed; anything else is
  GL_INVALID_OPERATION and ignored (a query's value then undefined); for the client-state commands an
  error "may or may not be generated" and GL's operation is undefined;
* 5.4: display lists. glNewList(n, GL_COMPILE | GL_COMPILE_AND_EXECUTE) ... glEndList records the commands
  between them, except those executed at once (queries, client state and pointers, the list commands...);
  glDrawArrays / glDrawElements are recorded with their array data as it is at compile time; errors of
  recorded commands happen when the list executes; glCallList nests up to 64 levels (the minimum of
  GL_MAX_LIST_NESTING, and Mesa's) and beyond that is ignored; a list replaced by glNewList keeps its old
  contents until glEndList.

Input size is bounded (``StreamLimitError``, a ValueError): a stream of more than MAX_STREAM_CALLS calls, or one
whose display lists would have the machine execute more than MAX_EXECUTED_CALLS calls, is refused before any
runs. A few calls can make lists that expand to 2^64 (list k calls list k + 1 twice, 64 deep), which GL too
would spend centuries on; ``executed_calls`` counts what a stream executes without expanding it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from oracle.calls import QUERIES, SIGNATURES, Call, CallStream, enum_value, stream_problems
from oracle.glstate.draw import PRIMITIVE_MODES, DrawingCalls
from oracle.glstate.draw_scene import shade_draw
from oracle.glstate.enable import EnableCalls
from oracle.glstate.get import QueryCalls
from oracle.glstate.light import LightingCalls
from oracle.glstate.state import GLState, ListCompile
from oracle.glstate.transform import TransformCalls
from oracle.glstate.types import Draw, DrawHook, DrawVertices, Execution, GLError, Query, Segment
from oracle.glstate.unmodelled import TEXTURE_UNIT_CALLS, classify, compiled
from oracle.glstate.varray import ClientArrays

__all__ = ["Draw", "DrawHook", "DrawVertices", "Execution", "GLError", "GLState", "Query", "Segment",
           "StreamLimitError", "execute", "executed_calls", "shade_draw"]

MAX_LIST_NESTING = 64
MAX_STREAM_CALLS = 1_000_000
"""The most calls a stream may hold (docs/call-streams.md#limits: what 10^6 cost, measured)."""
MAX_EXECUTED_CALLS = 1_000_000
"""The most calls running a stream may execute, each display list's entries counted every time it runs."""
# 2.6.3: the modelled commands allowed between glBegin and glEnd
INSIDE_BEGIN_END = frozenset({
    "glVertex2f", "glVertex3f", "glVertex4f", "glVertex2fv", "glVertex3fv", "glVertex4fv", "glColor3f", "glColor4f",
    "glColor3fv", "glColor4fv", "glColor3ub", "glColor4ub", "glNormal3f", "glNormal3fv", "glMaterialf",
    "glMateriali", "glMaterialfv", "glMaterialiv", "glCallList", "glEnd",
})
# 2.6.3: not allowed between glBegin and glEnd, but GL may or may not record an error; if not, undefined
MAY_NOT_ERROR = frozenset({"glEnableClientState", "glDisableClientState", "glVertexPointer", "glNormalPointer",
                           "glColorPointer"})


@dataclass(frozen=True)
class CompiledDraw:
    """glDrawArrays / glDrawElements in a display list, with the client arrays at compile time (5.4)."""

    call: Call
    arrays: ClientArrays


Entry = Call | CompiledDraw


class StreamLimitError(ValueError):
    """A stream beyond the state machine's limits (MAX_STREAM_CALLS, MAX_EXECUTED_CALLS): which, and by how much."""


class _Over(Exception):
    """executed_calls' count has passed its limit."""


def executed_calls(stream: CallStream, limit: int = MAX_EXECUTED_CALLS) -> int:
    """How many calls ``Machine.run`` executes for ``stream`` (each one ``execute_entry`` is given): its own calls
    that are not only compiled into a list, and each entry of a display list every time the list runs, nested
    to MAX_LIST_NESTING; a number above ``limit`` as soon as the count passes it.

    It follows the machine's rules for what decides which calls run: glNewList / glEndList (5.4: a list 0, a
    mode other than GL_COMPILE(_AND_EXECUTE), a list already being compiled, and both between glBegin and glEnd,
    are errors that change nothing), GL_COMPILE recording without executing, and glBegin / glEnd (a list run
    between them may open or close a primitive). A list's run is counted once per (list, depth, primitive
    open) until a glEndList changes a list, so the work is at most the count: the stream's length plus
    ``limit``, never the 2^64 of a list bomb."""
    lists: dict[int, tuple[tuple[str, int], ...]] = {}
    memo: dict[tuple[int, int, bool], tuple[int, bool]] = {}
    total = 0

    def op(c: Call) -> tuple[str, int]:
        """What of a compiled entry the count needs: a glCallList's list, a glBegin's validity, a glEnd."""
        if c.name == "glCallList":
            return "call", int(c.args[0]) & 0xFFFFFFFF
        if c.name == "glBegin":
            return "begin", int(enum_value(c.args[0]) in PRIMITIVE_MODES)
        return ("end" if c.name == "glEnd" else "other"), 0

    def run_list(n: int, depth: int, is_open: bool, base: int) -> tuple[int, bool]:
        """(calls executed, primitive open after) of glCallList(n) given at ``depth`` (Machine.call_list), with
        ``base`` calls counted before it (to stop as soon as the whole count passes ``limit``)."""
        if depth >= MAX_LIST_NESTING or n not in lists:
            return 0, is_open
        key = (n, depth, is_open)
        if key in memo:
            return memo[key]
        count = 0
        for kind, value in lists[n]:
            count += 1
            if kind == "call":
                sub, is_open = run_list(value, depth + 1, is_open, base + count)
                count += sub
            elif kind == "begin" and not is_open:
                is_open = bool(value)
            elif kind == "end":
                is_open = False
            if base + count > limit:
                raise _Over
        memo[key] = (count, is_open)
        return count, is_open

    compiling: tuple[int, bool, list[tuple[str, int]]] | None = None
    is_open = False
    try:
        for c in stream.calls:
            name = c.name
            if compiling is not None and compiled(name):  # Machine.dispatch: recorded, and run unless GL_COMPILE
                compiling[2].append(op(c))
                if not compiling[1]:
                    continue
            total += 1
            if name not in SIGNATURES or (is_open and name not in INSIDE_BEGIN_END):
                continue  # unmodelled, or an error between glBegin and glEnd: no list changes, nothing opens
            if name == "glCallList":
                count, is_open = run_list(int(c.args[0]) & 0xFFFFFFFF, 0, is_open, total)
                total += count
            elif name == "glNewList":
                n, mode = int(c.args[0]) & 0xFFFFFFFF, enum_value(c.args[1])
                if n != 0 and mode in (0x1300, 0x1301) and compiling is None:
                    compiling = (n, mode == 0x1301, [])
            elif name == "glEndList" and compiling is not None:
                lists[compiling[0]] = tuple(compiling[2])
                memo.clear()  # a list changed: runs counted before may differ now
                compiling = None
            elif name == "glBegin":
                is_open = enum_value(c.args[0]) in PRIMITIVE_MODES
            elif name == "glEnd":
                is_open = False
            if total > limit:
                return total
    except _Over:
        return limit + 1
    return total


def check_limits(stream: CallStream) -> None:
    """StreamLimitError if the stream holds more than MAX_STREAM_CALLS calls or would execute more than
    MAX_EXECUTED_CALLS (display lists expanded); the message names the limit."""
    if len(stream.calls) > MAX_STREAM_CALLS:
        raise StreamLimitError(f"{len(stream.calls)} calls: litmus runs at most {MAX_STREAM_CALLS:,} calls a stream "
                               "(oracle.glstate.machine.MAX_STREAM_CALLS)")
    if executed_calls(stream, MAX_EXECUTED_CALLS) > MAX_EXECUTED_CALLS:
        raise StreamLimitError(f"its display lists would have it execute more than {MAX_EXECUTED_CALLS:,} calls "
                               "(each list's calls counted every time it runs, nested up to GL_MAX_LIST_NESTING "
                               f"{MAX_LIST_NESTING}): litmus runs at most that many "
                               "(oracle.glstate.machine.MAX_EXECUTED_CALLS)")


class Machine(TransformCalls, LightingCalls, EnableCalls, DrawingCalls, QueryCalls):
    """Runs calls against a GLState, collecting draws, queries and errors."""

    executed = 0  # calls given to execute_entry so far (executed_calls predicts it)

    def run(self, stream: CallStream) -> None:
        for k, c in enumerate(stream.calls):
            self.top = k
            self.dispatch(c, (k,), 0, from_list=False)
        if self.open is not None:
            self.top = self.open.call
            why = f"glBegin at call {self.open.call} has no glEnd: the primitive was never finished"
            self.finish_open(self.open.path, [why])

    def dispatch(self, entry: Entry, path: tuple[int, ...], depth: int, *, from_list: bool) -> None:
        """One call: recorded into the list being compiled and/or executed (5.4)."""
        st = self.state
        name = entry.call.name if isinstance(entry, CompiledDraw) else entry.name
        if not from_list and st.compiling is not None and compiled(name):
            assert isinstance(entry, Call)
            if name in ("glDrawArrays", "glDrawElements"):
                st.compiling.entries.append(CompiledDraw(entry, st.client_arrays()))
            else:
                st.compiling.entries.append(entry)
            if not st.compiling.execute:
                return
        self.execute_entry(entry, path, depth)

    def execute_entry(self, entry: Entry, path: tuple[int, ...], depth: int) -> None:
        self.executed += 1
        call = entry.call if isinstance(entry, CompiledDraw) else entry
        name = call.name
        if name not in SIGNATURES:
            self.unmodelled_call(call, path)
            return
        if self.open is not None and name not in INSIDE_BEGIN_END:
            self.inside_begin_end(call, path)
            return
        if name == "glCallList":
            self.call_list(call, path, depth)
        elif name in ("glNewList", "glEndList"):
            getattr(self, "_" + name)(call, path)
        elif isinstance(entry, CompiledDraw):
            getattr(self, name)(call, path, entry.arrays)
        else:
            getattr(self, name)(call, path)

    def inside_begin_end(self, call: Call, path: tuple[int, ...]) -> None:
        """A modelled command that 2.6.3 does not allow between glBegin and glEnd."""
        if call.name in MAY_NOT_ERROR:
            why = f"{call.name} at call {self.top} between glBegin and glEnd: GL may or may not record an error, " \
                  "and if not its operation is undefined (2.6.3)"
            self.taint(f"{call.name}@{self.top}", why)
            self.state.errors.mark_unknown(why)
            return
        self.error(path, "GL_INVALID_OPERATION", f"{call.name} between glBegin and glEnd (2.6.3)")
        if call.name in QUERIES:
            self.query(call, path, (), defined=False)

    # -- display lists (5.4) -----------------------------------------------------------------------------

    def _glNewList(self, call: Call, path: tuple[int, ...]) -> None:
        st = self.state
        n, mode = int(call.args[0]) & 0xFFFFFFFF, self.enum(call.args[1])
        if n == 0:
            self.error(path, "GL_INVALID_VALUE", "glNewList: list 0 (5.4)")
        elif mode not in (0x1300, 0x1301):
            self.error(path, "GL_INVALID_ENUM", "glNewList: mode is not GL_COMPILE or GL_COMPILE_AND_EXECUTE (5.4)")
        elif st.compiling is not None:
            self.error(path, "GL_INVALID_OPERATION", "glNewList while a list is being compiled (5.4)")
        else:
            st.compiling = ListCompile(n, mode == 0x1301, [], self.top)

    def _glEndList(self, call: Call, path: tuple[int, ...]) -> None:
        st = self.state
        if st.compiling is None:
            self.error(path, "GL_INVALID_OPERATION", "glEndList without glNewList (5.4)")
            return
        st.lists[st.compiling.name] = tuple(st.compiling.entries)
        st.compiling = None

    def call_list(self, call: Call, path: tuple[int, ...], depth: int) -> None:
        """glCallList: run the list's entries, unless nested deeper than GL_MAX_LIST_NESTING (then ignored)."""
        if depth >= MAX_LIST_NESTING:
            return
        for j, entry in enumerate(self.state.lists.get(int(call.args[0]) & 0xFFFFFFFF, ())):
            self.dispatch(entry, (*path, j), depth + 1, from_list=True)

    # -- unmodelled calls --------------------------------------------------------------------------------

    def unmodelled_call(self, call: Call, path: tuple[int, ...]) -> None:
        """A call outside SIGNATURES: what it may affect (unmodelled.classify) is marked unjudged."""
        st = self.state
        self.unmodelled.append((self.top, call.name))
        why = f"{call.name} at call {self.top}: litmus does not model it"
        st.errors.mark_unknown(why)
        if call.name in TEXTURE_UNIT_CALLS:
            st.texture_unit_unknown = why
        effect = classify(call.name, call.args)
        if effect.kind == "primitive":
            if effect.resets:
                st.primitive_state.pop(call.name, None)
            else:
                st.primitive_state[call.name] = (self.top, effect.primitives)
        elif effect.kind == "pixel":
            if effect.resets:
                st.pixel_state.pop(call.name, None)
            else:
                st.pixel_state[call.name] = self.top
        elif effect.kind == "vertex":
            self.taint(f"{call.name}@{self.top}", why)
        self.depth_effects(call)


def execute(stream: CallStream, *, max_lights: int = 8, max_modelview_depth: int = 32, max_projection_depth: int = 2,
            viewport: tuple[int, int, int, int] = (0, 0, 64, 64), max_texture_depth: int = 2,
            machine_class: type[Machine] = Machine, draw_hook: DrawHook | None = None) -> Execution:
    """Run ``stream`` from GL's initial state (``viewport``: the drawable's, which GL starts with; the limits:
    the implementation's, the spec's minimums by default). ``machine_class``: a Machine subclass that runs it
    instead. ``draw_hook``: what each draw's vertices go through before their Draw is built
    (``oracle.glstate.types.DrawHook``: a known deviation's model of what an implementation draws). Raises
    ValueError if a modelled call's arguments do not parse (``oracle.calls.stream_problems``), StreamLimitError
    (a ValueError) if the stream is beyond the limits (check_limits)."""
    problems = stream_problems(stream)
    if problems:
        raise ValueError(f"call stream {stream.name or '(unnamed)'}: {problems[0]}")
    check_limits(stream)
    depths = {"modelview": max_modelview_depth, "projection": max_projection_depth, "texture": max_texture_depth}
    state = GLState(max_lights=max_lights, max_depths=depths, viewport=tuple(int(v) for v in viewport))
    machine = machine_class(state, draw_hook)
    machine.run(stream)
    draws: Sequence[Draw] = sorted(machine.draws, key=lambda d: d.ordinal)
    return Execution(list(draws), machine.queries, machine.errors, machine.unmodelled, state)
