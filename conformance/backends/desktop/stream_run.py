"""The calls probe on a real GL context (worker side): execute a CallStream call by call through PyOpenGL.

``run_streams(backend, streams, size)`` runs each stream from GL's initial state (GLBackend.begin/end, the
texture matrix reset too, the viewport at INITIAL_VIEWPORT) and isolates it from the next (``isolate``, after
every pass, whether the stream ended or an exception cut it short): an unterminated glBegin or glNewList is
ended, the matrix and attribute stacks go back to their depth, the display lists the stream named are
deleted, Mesa's buffered vertex attributes are flushed, and then the state is read back and compared with GL's
initial state; what differs is reset explicitly, and failing that the backend gets a fresh GL context. The
result's ``detail`` says when either was needed.

Pass 1, feedback (GL_4D_COLOR_TEXTURE): a ``glPassThrough`` before every draw command outside glBegin/glEnd
(compiled into a display list when one is being compiled), and a texture coordinate naming each vertex
(stream_feedback.tag: ``glTexCoord4f`` before each glVertex, a texture coordinate array around each array
draw). glGetError is read after every call outside glBegin/glEnd; errors raised inside one are read after
its glEnd and recorded there with their span. The stream's own glGetError calls are not executed (errors
are already read), only noted. Queries are executed where they stand. Pass 2, when a size is given: the
stream again, unmarked, into a GL_RGBA8 and a GL_RGBA32F framebuffer object cleared to transparent black.

Calls litmus does not model are executed when every parameter of the GL function is a number or an enum
and every argument is one; otherwise (pointers, arrays, a function PyOpenGL lacks, one that would break the
probe itself) they are recorded in ``state["skipped"]``. An array draw that would read an enabled client
array litmus did not fill, or beyond its end, is skipped the same way (GL leaves that undefined; it may
crash).
"""

from __future__ import annotations

import contextlib
import ctypes
import inspect
import time
from collections.abc import Iterator, Sequence
from typing import Any

import numpy as np
import OpenGL.raw.GL._errors as _pyopengl_errors
from OpenGL import GL
from OpenGL import error as gl_error
from OpenGL.raw.GL.VERSION import GL_1_0, GL_1_1, GL_1_2, GL_1_3, GL_1_4, GL_1_5, GL_2_0, GL_2_1

from conformance.backends.base import ProbeResult
from conformance.backends.desktop.gl_errors import error_codes, error_names
from conformance.backends.stream_feedback import (
    VERTEX_CALLS,
    feedback_floats,
    parse_stream_feedback,
    tag,
    tag_rows,
)
from conformance.vocabulary import STREAM_PROBE
from oracle import gl_spec as spec
from oracle.calls import SIGNATURES, Call, CallStream, enum_value, point_loop_at
from oracle.scene import Scene

INITIAL_VIEWPORT = Scene().viewport  # the "window" a stream starts in, as the oracle's state machine assumes
OVERFLOW_RETRY = 8  # one retry with a buffer this many times larger
QUERY_FLOATS = 32
_SENTINEL = np.uint32(0x7FA5A5A5)  # a signalling NaN no GL query writes: the slots a query left alone
_RAW = (GL_1_0, GL_1_1, GL_1_2, GL_1_3, GL_1_4, GL_1_5, GL_2_0, GL_2_1)
_SCALARS = {ctypes.c_int, ctypes.c_uint, ctypes.c_float, ctypes.c_double, ctypes.c_short, ctypes.c_ushort,
            ctypes.c_byte, ctypes.c_ubyte, ctypes.c_long, ctypes.c_ulong, ctypes.c_longlong, ctypes.c_ulonglong,
            ctypes.c_char, ctypes.c_bool}
PROBE_OWNED = {
    "glRenderMode": "the probe's own feedback mode", "glFeedbackBuffer": "the probe's own feedback buffer",
    "glSelectBuffer": "the probe's own render mode", "glPassThrough": "the probe's draw markers",
    "glBindFramebuffer": "the probe's framebuffer", "glBindFramebufferEXT": "the probe's framebuffer",
    "glDrawBuffer": "the probe's framebuffer", "glDrawBuffers": "the probe's framebuffer",
    "glReadBuffer": "the probe's framebuffer", "glBindBuffer": "client arrays only (no buffer objects)",
    "glBindBufferARB": "client arrays only (no buffer objects)",
}
"""Unmodelled calls never executed, and why: they would change what the probe itself relies on."""
ARRAY_DTYPES = {"GL_BYTE": np.int8, "GL_UNSIGNED_BYTE": np.uint8, "GL_SHORT": np.int16,
                "GL_UNSIGNED_SHORT": np.uint16, "GL_INT": np.int32, "GL_UNSIGNED_INT": np.uint32,
                "GL_FLOAT": np.float32, "GL_DOUBLE": np.float64}
INDEX_DTYPES = {"GL_UNSIGNED_BYTE": np.uint8, "GL_UNSIGNED_SHORT": np.uint16, "GL_UNSIGNED_INT": np.uint32}
CLIENT_ARRAYS = (
    (GL.GL_VERTEX_ARRAY, GL.GL_VERTEX_ARRAY_POINTER), (GL.GL_NORMAL_ARRAY, GL.GL_NORMAL_ARRAY_POINTER),
    (GL.GL_COLOR_ARRAY, GL.GL_COLOR_ARRAY_POINTER), (GL.GL_TEXTURE_COORD_ARRAY, GL.GL_TEXTURE_COORD_ARRAY_POINTER),
    (GL.GL_SECONDARY_COLOR_ARRAY, GL.GL_SECONDARY_COLOR_ARRAY_POINTER),
    (GL.GL_FOG_COORD_ARRAY, GL.GL_FOG_COORD_ARRAY_POINTER), (GL.GL_EDGE_FLAG_ARRAY, GL.GL_EDGE_FLAG_ARRAY_POINTER),
    (GL.GL_INDEX_ARRAY, GL.GL_INDEX_ARRAY_POINTER),
)
"""The fixed-function client arrays a draw reads when enabled, and the query of each one's pointer."""
_QUERIES = ("glGetLightfv", "glGetMaterialfv", "glGetFloatv")
_COMPILE_MODES = (GL.GL_COMPILE, GL.GL_COMPILE_AND_EXECUTE)


def raw_function(name: str) -> Any:
    """The ctypes entry point of a GL function (no PyOpenGL wrapper), or None."""
    for module in _RAW:
        f = getattr(module, name, None)
        if f is not None:
            return f
    f = getattr(GL, name, None)
    while f is not None and not hasattr(f, "argtypes"):
        f = getattr(f, "wrappedOperation", None)
    return f


@contextlib.contextmanager
def unchecked() -> Iterator[None]:
    """PyOpenGL's own glGetError after every call off: the executor reads errors itself, and a glGetError
    between glBegin and glEnd would itself raise GL_INVALID_OPERATION. (PyOpenGL decides on error checking
    when it is first imported, which the context's module does before glrun can turn it off.)"""
    checker = getattr(_pyopengl_errors, "_error_checker", None)
    if not checker:
        yield
        return
    saved = checker._currentChecker
    checker._currentChecker = checker.nullGetError
    try:
        yield
    finally:
        checker._currentChecker = saved




class GLApi:
    """The entry points the executor calls and how it reads GL's answers: desktop GL through PyOpenGL's raw
    functions. Another API dialect (conformance/backends/gles1/api.py: OpenGL ES 1.1) gives its own
    functions, the signatures of its calls, its client arrays and its error read."""

    desktop = True
    signatures: dict[str, tuple[str, ...]] = SIGNATURES
    client_arrays: tuple[tuple[int, int], ...] = ()

    def __init__(self) -> None:
        self.client_arrays = CLIENT_ARRAYS
        self._functions: dict[str, Any] = {}

    def function(self, name: str) -> Any:
        """The ctypes entry point of ``name``, or None (a false one: PyOpenGL knows it, this context lacks it)."""
        if name not in self._functions:
            self._functions[name] = raw_function(name)
        return self._functions[name]

    def error_names(self) -> list[str]:
        return error_names()

    def integer(self, pname: int) -> int:
        return _integer(pname)

    def array_dtype(self, type_arg: Any) -> type:
        """The element type of a gl*Pointer array, by its type argument (GL_FLOAT where it names none)."""
        return ARRAY_DTYPES.get(type_arg if isinstance(type_arg, str) else "", np.float32)


def _integer(pname: int) -> int:
    value = ctypes.c_int(0)
    GL_1_0.glGetIntegerv(pname, ctypes.byref(value))
    return int(value.value)


def _enum(a: Any) -> int:
    v = enum_value(a)
    if v is not None:
        return v
    return int(a) if isinstance(a, int | float) else -1


def _is_plain(a: Any) -> bool:
    return isinstance(a, bool | int | float) or (isinstance(a, str) and enum_value(a) is not None)


def _vector_dtype(name: str) -> type:
    if name.endswith(("iv", "xv")) or name == "glLoadMatrixx":  # GLint, or OpenGL ES's GLfixed
        return np.int32
    if name.endswith("dv") or name in ("glLoadMatrixd", "glMultMatrixd"):
        return np.float64
    return np.float32


class _Injected:
    """One of litmus's own calls, written out only when it raised an error."""

    def __init__(self, name: str, args: tuple[Any, ...]):
        self.name, self.args = name, args

    def __str__(self) -> str:
        return f"{self.name}({', '.join(str(getattr(a, 'value', a)) for a in self.args)})"


class StreamExecutor:
    """Executes one CallStream on the current context, once; ``feedback`` adds the markers of pass 1.

    Subclasses change how single calls execute (faulty.py's deliberately wrong backends) by overriding
    ``execute(k, call)``; ``in_begin``, ``compiling`` and ``stream`` say where the stream is. ``api``: the
    dialect the calls go through (desktop GL unless given).

    With ``batch_points`` (the point probe's run, never marked for feedback), the per-vertex loop
    (``oracle.calls.point_loop_at``: glLoadMatrix + glDrawArrays(GL_POINTS, i, 1) per vertex) runs as one
    batch: the arrays are checked
    once, the loop runs on raw entry points, and GL's errors are read once after it, recorded at its last call
    with the loop's span.
    """

    def __init__(self, stream: CallStream, feedback: bool = True, api: GLApi | None = None,
                 batch_points: bool = False):
        self.stream = stream
        self.feedback = feedback
        self.batch_points = batch_points and not feedback
        self.api = api if api is not None else GLApi()
        self.keep: list[Any] = []  # arrays GL holds pointers to, alive until the stream is done
        self.elements: dict[int, int] = {}  # address of an array litmus filled -> its element count
        self.errors: list[dict[str, Any]] = []
        self.queries: list[dict[str, Any]] = []
        self.skipped: list[dict[str, Any]] = []
        self.error_reads: list[int] = []
        self.lists: set[int] = set()  # display list names the stream may have made (glNewList, glGenLists)
        self.in_begin = False  # between a glBegin and its glEnd (what the stream says, whatever GL accepted)
        self.begin_index = -1
        self.ordinal = 0  # the next vertex's ordinal inside the current glBegin/glEnd
        self.compiling: int | None = None  # GL_COMPILE or GL_COMPILE_AND_EXECUTE while a list is compiled
        self.k = -1
        self._tags = np.zeros((0, 4), dtype=np.float32)
        self._query = np.zeros(QUERY_FLOATS, dtype=np.uint32)
        self._base_depths = (self.api.integer(GL.GL_ATTRIB_STACK_DEPTH),
                             self.api.integer(GL.GL_CLIENT_ATTRIB_STACK_DEPTH)) if self.api.desktop else (0, 0)

    # -- recording --------------------------------------------------------------------------------------

    def _record_errors(self, k: int, what: object, injected: bool = False,
                       span: tuple[int, int] | None = None) -> None:
        for err in self.api.error_names():
            entry: dict[str, Any] = {"index": k, "call": str(what), "error": err}
            if span is not None:
                entry["span"] = list(span)
            if injected:
                entry["injected"] = True
            self.errors.append(entry)

    def skip(self, k: int, c: Call, reason: str) -> None:
        self.skipped.append({"index": k, "call": str(c), "reason": reason})

    def inject(self, name: str, *args: Any) -> None:
        """One call of litmus's own, its errors (outside glBegin/glEnd) recorded as injected."""
        self.api.function(name)(*args)
        if not self.in_begin:
            self._record_errors(self.k, _Injected(name, args), injected=True)

    # -- the stream -------------------------------------------------------------------------------------

    def run(self, start: int = 0, stop: int | None = None) -> None:
        """Execute calls ``start`` to ``stop`` (the end when None) and record their errors."""
        calls = self.stream.calls
        stop = len(calls) if stop is None else min(stop, len(calls))
        k = start
        while k < stop:
            pairs = min(point_loop_at(calls, k), (stop - k) // 2) if self.batch_points and not self.in_begin \
                and calls[k].name in ("glLoadMatrixf", "glLoadMatrixx") else 0
            if pairs >= 2 and self._point_loop(k, pairs):
                k += 2 * pairs
                continue
            self._run_one(k, calls[k])
            k += 1

    def _point_loop(self, k: int, pairs: int) -> bool:
        """Calls k .. k + 2 pairs - 1, the point loop, as one batch; False (nothing run) if a draw may not run."""
        calls = self.stream.calls
        first = int(calls[k + 1].args[1])
        if first < 0 or self._unsafe(first + pairs) is not None:
            return False
        fixed = calls[k].name == "glLoadMatrixx"
        mats = np.ascontiguousarray([calls[k + 2 * j].args[0] for j in range(pairs)],
                                    dtype=np.int32 if fixed else np.float32)
        if mats.shape != (pairs, 16):
            return False
        self.keep.append(mats)
        load, draw = self.api.function(calls[k].name), self.api.function("glDrawArrays")
        points, base, size = _enum("GL_POINTS"), mats.ctypes.data, mats.itemsize * 16
        pointer = ctypes.POINTER(ctypes.c_int32 if fixed else ctypes.c_float)
        self.k = k + 2 * pairs - 1
        for j in range(pairs):
            load(ctypes.cast(base + size * j, pointer))
            draw(points, first + j, 1)
        self._record_errors(self.k, calls[self.k], span=(k, self.k))
        return True

    def _run_one(self, k: int, c: Call) -> None:
        self.k = k
        was_inside = self.in_begin
        try:
            self.execute(k, c)
        except (TypeError, ValueError, OverflowError, ctypes.ArgumentError, gl_error.Error) as exc:
            self.skip(k, c, f"not executed: its arguments cannot be passed to GL ({type(exc).__name__}: {exc})")
        if c.name == "glEnd" and was_inside:
            self._record_errors(k, c, span=(self.begin_index, k))
        elif not self.in_begin:
            self._record_errors(k, c)

    def finish(self) -> None:
        """End what the stream left open (its errors recorded at its last call), back to the base stacks."""
        last = len(self.stream.calls) - 1
        if self.in_begin:
            GL_1_0.glEnd()
            self.in_begin = False
            self._record_errors(last, self.stream.calls[last], span=(self.begin_index, last))
        if _integer(GL.GL_LIST_INDEX) != 0:
            GL_1_0.glEndList()
            self._record_errors(last, "glEndList()", injected=True)
        _pop_stacks((*_MAIN_STACKS, (GL.GL_TEXTURE, GL.GL_TEXTURE_STACK_DEPTH)), self._base_depths)
        error_names()

    def execute(self, k: int, c: Call) -> None:
        """Execute call k (marked in pass 1), or record why it is not executed."""
        name = c.name
        if name == "glGetError":
            self.error_reads.append(k)
            return
        sig = self.api.signatures.get(name)
        if sig is None:
            self._unmodelled(k, c)
            return
        if len(c.args) != len(sig):
            self.skip(k, c, f"takes {len(sig)} arguments, not {len(c.args)}")
            return
        if name == "glBegin":
            if not self.in_begin:
                if self.feedback:
                    self.inject("glPassThrough", float(k))
                self.in_begin, self.begin_index, self.ordinal = True, k, 0
            GL_1_0.glBegin(_enum(c.args[0]))
        elif name == "glEnd":
            GL_1_0.glEnd()
            self.in_begin = False
        elif name in VERTEX_CALLS:
            if self.feedback and self.in_begin:
                GL_1_0.glTexCoord4f(*tag(self.ordinal))
                self.ordinal += 1
            self._call(c, sig)
        elif name in ("glDrawArrays", "glDrawElements"):
            self._draw(k, c)
        elif name in ("glVertexPointer", "glNormalPointer", "glColorPointer"):
            self._pointer(c)
        elif name in _QUERIES:
            self._query_call(k, c)
        elif name == "glNewList":
            self._call(c, sig)
            if int(c.args[0]) > 0:  # deleted after the stream whatever GL made of the call
                self.lists.add(int(c.args[0]))
            if not self.in_begin and self.compiling is None and int(c.args[0]) > 0 and \
                    _enum(c.args[1]) in _COMPILE_MODES:
                self.compiling = _enum(c.args[1])
        elif name == "glEndList":
            self._call(c, sig)
            if not self.in_begin:
                self.compiling = None
        else:
            self._call(c, sig)

    def _convert(self, name: str, kind: str, a: Any) -> Any:
        if kind == "enum":
            return _enum(a)
        if kind == "intenum":
            return _enum(a) if isinstance(a, str) else int(a) if isinstance(a, bool) else a
        if kind == "int":
            return int(a)
        if kind == "float":
            return float(a)
        if kind == "fixed":
            return int(a)
        if kind.startswith(("floats", "fixeds")):
            v = np.zeros(16, dtype=_vector_dtype(name))  # GL reads as many as the parameter has: never past
            flat = np.asarray(a, dtype=np.float64).reshape(-1)[:16]
            v[:len(flat)] = flat
            return v.ctypes.data_as(ctypes.c_void_p)
        raise AssertionError(kind)

    def _call(self, c: Call, sig: tuple[str, ...]) -> None:
        self.api.function(c.name)(*(self._convert(c.name, kind, a) for kind, a in zip(sig, c.args, strict=True)))

    def _pointer(self, c: Call) -> None:
        *head, rows = c.args
        type_arg = head[-2]
        dtype = self.api.array_dtype(type_arg)
        try:
            data = np.asarray(rows, dtype=np.float64)
        except ValueError:
            self.skip(self.k, c, "its rows are not all of one length")
            return
        data = data.reshape(len(rows), -1) if len(rows) else np.zeros((0, 1))
        stride = int(head[-1])
        width = data.shape[1]
        item = np.dtype(dtype).itemsize
        if stride > 0 and stride % item == 0 and stride // item > width:  # each row is one element, stride apart
            data = np.c_[data, np.zeros((len(data), stride // item - width))]
        data = np.ascontiguousarray(data.astype(dtype))
        self.keep.append(data)
        self.elements[data.ctypes.data] = len(data)
        args = [_enum(a) if j == len(head) - 2 else int(a) for j, a in enumerate(head)]
        self.api.function(c.name)(*args, ctypes.c_void_p(data.ctypes.data))

    def _indices(self, c: Call) -> np.ndarray:
        _, count, type_arg, indices = c.args
        dtype = INDEX_DTYPES.get(type_arg if isinstance(type_arg, str) else "", np.uint32)
        data = np.zeros(max(int(count), len(indices), 1), dtype=dtype)  # GL reads count: never past the end
        data[:len(indices)] = np.asarray(indices, dtype=np.int64).astype(dtype)
        self.keep.append(data)
        return data

    def _unsafe(self, needed: int) -> str | None:
        """Why an array draw reading elements 0..needed-1 must not run, or None."""
        enabled, pointer_of = self.api.function("glIsEnabled"), self.api.function("glGetPointerv")
        for array, pointer in self.api.client_arrays:
            if array == GL.GL_TEXTURE_COORD_ARRAY and self.feedback:
                continue  # replaced by the markers during the draw
            if not enabled(array):
                continue
            address = ctypes.c_void_p()
            pointer_of(pointer, ctypes.byref(address))
            have = self.elements.get(address.value or 0)
            if have is None:
                return f"an enabled client array (0x{array:04X}) holds no data litmus was given"
            if needed > have:
                return f"the draw reads element {needed - 1} of a client array of {have}"
        return None

    def _draw(self, k: int, c: Call) -> None:
        if c.name == "glDrawArrays":
            mode, first, count = _enum(c.args[0]), int(c.args[1]), int(c.args[2])
            needed = first + count if count > 0 and first >= 0 else 0

            def draw() -> None:
                self.api.function("glDrawArrays")(mode, first, count)
        else:
            mode, count, index_type = _enum(c.args[0]), int(c.args[1]), _enum(c.args[2])
            data = self._indices(c)
            needed = int(data[:count].max()) + 1 if count > 0 else 0

            def draw() -> None:
                GL_1_1.glDrawElements(mode, count, index_type, ctypes.c_void_p(data.ctypes.data))
        marked = self.feedback and not self.in_begin
        if marked:
            self.inject("glPassThrough", float(k))
        why = None if self.in_begin else self._unsafe(needed)
        if why is not None:
            self.skip(k, c, why)
            return
        if not marked:
            draw()
            return
        if len(self._tags) < needed:
            self._tags = tag_rows(max(needed, 2 * len(self._tags)))
            self.keep.append(self._tags)
        self.inject("glPushClientAttrib", GL.GL_CLIENT_VERTEX_ARRAY_BIT)
        self.inject("glClientActiveTexture", GL.GL_TEXTURE0)
        self.inject("glEnableClientState", GL.GL_TEXTURE_COORD_ARRAY)
        self.inject("glTexCoordPointer", 4, GL.GL_FLOAT, 0, ctypes.c_void_p(self._tags.ctypes.data))
        draw()
        self._record_errors(k, c)  # the draw's own errors, before the restore's
        self.inject("glPopClientAttrib")

    def _query_call(self, k: int, c: Call) -> None:
        buf = self._query
        buf[:] = _SENTINEL
        args = [_enum(a) for a in c.args]
        self.api.function(c.name)(*args, buf.ctypes.data_as(ctypes.c_void_p))
        written = np.flatnonzero(buf == _SENTINEL)
        n = int(written[0]) if len(written) else len(buf)
        self.queries.append({"index": k, "call": str(c), "value": [float(x) for x in buf[:n].view(np.float32)]})

    def _unmodelled(self, k: int, c: Call) -> None:
        if c.name in PROBE_OWNED:
            self.skip(k, c, f"not executed: it would change {PROBE_OWNED[c.name]}")
            return
        f = self.api.function(c.name)
        if f is None:
            self.skip(k, c, "not executed: not a GL function PyOpenGL knows")
            return
        if not f:  # PyOpenGL knows it, this context does not provide it
            self.skip(k, c, "not executed: this context has no such entry point")
            return
        types = list(getattr(f, "argtypes", None) or [])
        if len(types) != len(c.args):
            self.skip(k, c, f"not executed: {c.name} takes {len(types)} arguments, not {len(c.args)}")
            return
        if not all(_is_plain(a) for a in c.args) or not all(t in _SCALARS for t in types):
            self.skip(k, c, "not executed: it takes a pointer or an array")
            return
        if c.name in ("glPopAttrib", "glPopClientAttrib") and not self.in_begin and self.compiling is None:
            which = 0 if c.name == "glPopAttrib" else 1
            depth = self.api.integer(GL.GL_ATTRIB_STACK_DEPTH if which == 0 else GL.GL_CLIENT_ATTRIB_STACK_DEPTH)
            if depth <= self._base_depths[which]:
                self.skip(k, c, "not executed: it would pop litmus's own entry of the attribute stack")
                return
        result = f(*(_enum(a) if isinstance(a, str) else a for a in c.args))
        if c.name == "glGenLists" and isinstance(result, int) and result > 0:
            self.lists.update(range(result, result + int(c.args[0])))


def _reset_current() -> None:
    """GL's initial current colour and normal, set before a stream so that it starts where a fresh context
    does (the query flushes them out of vbo, as a fresh context holds them)."""
    GL_1_0.glColor4f(1.0, 1.0, 1.0, 1.0)
    GL_1_0.glNormal3f(0.0, 0.0, 1.0)
    GL_1_0.glGetFloatv(GL.GL_CURRENT_COLOR, (GL.GLfloat * 4)())
    error_names()


def _prepare(backend: Any, viewport: tuple[int, int, int, int]) -> None:
    backend.begin()
    _reset_current()
    GL_1_0.glMatrixMode(GL.GL_TEXTURE)
    GL_1_0.glLoadIdentity()
    GL_1_0.glMatrixMode(GL.GL_MODELVIEW)
    GL_1_0.glViewport(*viewport)
    error_names()


# -- isolation between streams ----------------------------------------------------------------------------
#
# Every pass runs between litmus's glPushAttrib and glPopAttrib (GLBackend.begin/end), and that alone does
# not isolate streams on Mesa 22.3 (tests/test_stream_isolation.py holds each case):
# - its vbo module buffers glColor, glNormal, glTexCoord and glMaterial and copies them into GL's state only
#   at its flush points; a value still buffered at glPopAttrib is copied over the restored one afterwards
#   (docs/mesa-findings.md, finding 7). A glMaterial after the last glVertex of a glBegin/glEnd, with lighting
#   off, is such a value: glBegin(GL_POINTS) glVertex3f glMaterialfv(GL_FRONT, GL_DIFFUSE, c) glEnd left every
#   later stream in the context with front diffuse c;
# - a stream can get past the push: a glPopAttrib compiled into a display list (and executed by
#   GL_COMPILE_AND_EXECUTE or a glCallList) pops litmus's own entry, so that glPopAttrib restores nothing.
# So after every pass the context is settled (open glBegin / glNewList ended, render mode, stacks, the
# stream's lists, vbo drained before the pop and again after it), then everything the oracle's state machine
# models, and every capability that changes what the probe reads, is read back and compared with GL's
# initial state (``differences``). What differs is set explicitly (``reset_state``) and read back again; if it
# still differs, the backend gets a fresh GL context (``fresh_context``).

_IDENTITY = tuple(float(x) for x in np.eye(4).reshape(-1))
_GLOBAL_STATE = (  # pname, GL 2.1's initial value (tables 6.5 to 6.38), as glGetFloatv returns it
    ("GL_MATRIX_MODE", (GL.GL_MODELVIEW,)), ("GL_MODELVIEW_STACK_DEPTH", (1,)),
    ("GL_PROJECTION_STACK_DEPTH", (1,)), ("GL_MODELVIEW_MATRIX", _IDENTITY), ("GL_PROJECTION_MATRIX", _IDENTITY),
    ("GL_ATTRIB_STACK_DEPTH", (0,)), ("GL_CLIENT_ATTRIB_STACK_DEPTH", (0,)), ("GL_LIST_INDEX", (0,)),
    ("GL_LIST_BASE", (0,)), ("GL_RENDER_MODE", (GL.GL_RENDER,)), ("GL_SHADE_MODEL", (GL.GL_SMOOTH,)),
    ("GL_CULL_FACE_MODE", (GL.GL_BACK,)), ("GL_FRONT_FACE", (GL.GL_CCW,)), ("GL_POLYGON_MODE", (GL.GL_FILL,) * 2),
    ("GL_COLOR_MATERIAL_FACE", (GL.GL_FRONT_AND_BACK,)),
    ("GL_COLOR_MATERIAL_PARAMETER", (GL.GL_AMBIENT_AND_DIFFUSE,)),
    ("GL_LIGHT_MODEL_AMBIENT", spec.LIGHT_MODEL_AMBIENT), ("GL_LIGHT_MODEL_LOCAL_VIEWER", (0,)),
    ("GL_LIGHT_MODEL_TWO_SIDE", (0,)), ("GL_LIGHT_MODEL_COLOR_CONTROL", (GL.GL_SINGLE_COLOR,)),
    ("GL_ACTIVE_TEXTURE", (GL.GL_TEXTURE0,)), ("GL_CLIENT_ACTIVE_TEXTURE", (GL.GL_TEXTURE0,)),
    ("GL_CURRENT_PROGRAM", (0,)), ("GL_CURRENT_COLOR", spec.CURRENT_COLOR),
    ("GL_CURRENT_SECONDARY_COLOR", (0.0, 0.0, 0.0, 1.0)), ("GL_CURRENT_NORMAL", spec.CURRENT_NORMAL),
    ("GL_CURRENT_FOG_COORD", (0.0,)), ("GL_CURRENT_INDEX", (1.0,)), ("GL_EDGE_FLAG", (1,)),
)
_UNIT_STATE = (("GL_CURRENT_TEXTURE_COORDS", (0.0, 0.0, 0.0, 1.0)), ("GL_TEXTURE_STACK_DEPTH", (1,)),
               ("GL_TEXTURE_MATRIX", _IDENTITY))
"""Per texture unit (glActiveTexture)."""
MATERIAL_DEFAULTS = (("GL_AMBIENT", spec.MATERIAL_AMBIENT), ("GL_DIFFUSE", spec.MATERIAL_DIFFUSE),
                     ("GL_SPECULAR", spec.MATERIAL_SPECULAR), ("GL_EMISSION", spec.MATERIAL_EMISSION),
                     ("GL_SHININESS", (spec.MATERIAL_SHININESS,)), ("GL_COLOR_INDEXES", spec.MATERIAL_COLOR_INDEXES))
"""GL 2.1's initial material, the same for both faces (table 6.11)."""
_CAPS_OFF = ("GL_LIGHTING", "GL_COLOR_MATERIAL", "GL_NORMALIZE", "GL_RESCALE_NORMAL", "GL_CULL_FACE", "GL_FOG",
             "GL_COLOR_SUM", "GL_BLEND", "GL_ALPHA_TEST", "GL_DEPTH_TEST", "GL_STENCIL_TEST", "GL_SCISSOR_TEST",
             "GL_COLOR_LOGIC_OP", "GL_POLYGON_OFFSET_FILL", "GL_POINT_SMOOTH", "GL_LINE_SMOOTH",
             "GL_POLYGON_SMOOTH", "GL_LINE_STIPPLE", "GL_POLYGON_STIPPLE", "GL_AUTO_NORMAL",
             "GL_VERTEX_PROGRAM_TWO_SIDE", "GL_VERTEX_PROGRAM_POINT_SIZE",
             *(f"GL_CLIP_PLANE{i}" for i in range(6)),
             *(f"GL_MAP{d}_{m}" for d in (1, 2) for m in ("VERTEX_3", "VERTEX_4", "NORMAL", "COLOR_4", "INDEX",
                                                           "TEXTURE_COORD_1", "TEXTURE_COORD_2",
                                                           "TEXTURE_COORD_3", "TEXTURE_COORD_4")))
_CAPS_ON = ("GL_DITHER", "GL_MULTISAMPLE")
_UNIT_CAPS_OFF = ("GL_TEXTURE_1D", "GL_TEXTURE_2D", "GL_TEXTURE_3D", "GL_TEXTURE_CUBE_MAP", "GL_TEXTURE_GEN_S",
                  "GL_TEXTURE_GEN_T", "GL_TEXTURE_GEN_R", "GL_TEXTURE_GEN_Q")
_ADOPTED: dict[int, dict[str, tuple[float, ...]]] = {}
"""Per backend (by id): initial values a fresh context of this implementation reports differently from the
tables above (its own reading of the spec), adopted as its initial state after one fresh context showed them."""


def light_defaults(i: int) -> tuple[tuple[str, tuple[float, ...]], ...]:
    """GL 2.1's initial parameters of light i (table 6.12); position and direction in eye coordinates."""
    bright = (1.0, 1.0, 1.0, 1.0) if i == 0 else (0.0, 0.0, 0.0, 1.0)
    return (("GL_AMBIENT", (0.0, 0.0, 0.0, 1.0)), ("GL_DIFFUSE", bright), ("GL_SPECULAR", bright),
            ("GL_POSITION", (0.0, 0.0, 1.0, 0.0)), ("GL_SPOT_DIRECTION", (0.0, 0.0, -1.0)),
            ("GL_SPOT_EXPONENT", (0.0,)), ("GL_SPOT_CUTOFF", (180.0,)), ("GL_CONSTANT_ATTENUATION", (1.0,)),
            ("GL_LINEAR_ATTENUATION", (0.0,)), ("GL_QUADRATIC_ATTENUATION", (0.0,)))


def _e(name: str) -> int:
    return int(getattr(GL, name))


def _units() -> tuple[int, int]:
    """(texture coordinate sets, fixed-function texture units) of this context."""
    return max(1, _integer(GL.GL_MAX_TEXTURE_COORDS)), max(1, _integer(GL.GL_MAX_TEXTURE_UNITS))


def _generic_attributes() -> int:
    return max(0, _integer(GL.GL_MAX_VERTEX_ATTRIBS))


_DRAIN = np.zeros(QUERY_FLOATS, dtype=np.float32)


def _drain() -> None:
    """Make Mesa's vbo copy every attribute it buffers into GL's own state: glFlush draws what it holds (a
    flush of stored vertices copies the attributes and resets them), the empty glBegin/glEnd flushes attributes
    set without a vertex (vbo_exec_Begin does), and the two queries copy what is still pending: a glMaterial
    after the last glVertex of a glBegin/glEnd reaches GL's material only at the glGetMaterialfv (seen on
    llvmpipe: the glFlush and the glBegin/glEnd alone leave it buffered). Harmless on other implementations."""
    GL_1_0.glFlush()
    GL_1_0.glBegin(GL.GL_POINTS)
    GL_1_0.glEnd()
    GL_1_0.glFlush()
    GL_1_0.glGetMaterialfv(GL.GL_FRONT, GL.GL_SHININESS, _DRAIN.ctypes.data_as(ctypes.c_void_p))
    GL_1_0.glGetFloatv(GL.GL_CURRENT_COLOR, _DRAIN.ctypes.data_as(ctypes.c_void_p))
    error_codes()



_MAIN_STACKS = ((GL.GL_MODELVIEW, GL.GL_MODELVIEW_STACK_DEPTH), (GL.GL_PROJECTION, GL.GL_PROJECTION_STACK_DEPTH))


def _pop_stacks(matrix_stacks: tuple[tuple[int, int], ...], base_depths: tuple[int, int]) -> None:
    """Pop each matrix stack in ``matrix_stacks`` ((mode, its depth query) pairs) to its first entry, then the
    attribute and client-attribute stacks down to ``base_depths`` (litmus's own entries stay)."""
    for mode, depth in matrix_stacks:
        GL_1_0.glMatrixMode(mode)
        for _ in range(_integer(depth) - 1):
            GL_1_0.glPopMatrix()
    for _ in range(_integer(GL.GL_ATTRIB_STACK_DEPTH) - base_depths[0]):
        GL_1_0.glPopAttrib()
    for _ in range(_integer(GL.GL_CLIENT_ATTRIB_STACK_DEPTH) - base_depths[1]):
        GL_1_1.glPopClientAttrib()


def settle(ex: StreamExecutor) -> None:
    """End whatever the stream (or an exception that cut it short) left open, with litmus's entries of the
    attribute stacks still on: glBegin, glNewList, feedback mode, matrix pushes on every texture unit, the
    attribute pushes above litmus's, the stream's display lists; then drain vbo, so that its copy of the
    stream's attributes lands in GL's own before glPopAttrib restores that. Errors raised here are litmus's."""
    error_codes()
    GL_1_0.glEnd()  # GL_INVALID_OPERATION (ignored) when no glBegin is open
    GL_1_0.glEndList()  # the same when no list is being compiled
    raw_function("glRenderMode")(GL.GL_RENDER)
    coords, _ = _units()
    for unit in range(coords):
        GL_1_3.glActiveTexture(GL.GL_TEXTURE0 + unit)
        GL_1_0.glMatrixMode(GL.GL_TEXTURE)
        for _ in range(_integer(GL.GL_TEXTURE_STACK_DEPTH) - 1):
            GL_1_0.glPopMatrix()
    GL_1_3.glActiveTexture(GL.GL_TEXTURE0)
    _pop_stacks(_MAIN_STACKS, ex._base_depths)
    for name in sorted(ex.lists):
        GL_1_0.glDeleteLists(name, 1)
    _drain()


_SLOT = 16  # floats per query in the read-back buffer: the longest value (a matrix)


class _Readback:
    """Every query ``differences`` makes, in order, with GL's initial value of each: glGet* into one float32
    buffer (one slot each), glIsEnabled into a list, then one comparison. Built once per context shape."""

    def __init__(self, max_lights: int) -> None:
        coords, units = _units()
        self.ops: list[tuple[Any, ...]] = []  # ("unit" | "client", unit) / ("get", fn, args) / ("cap", cap)
        self.get_keys: list[str] = []
        self.cap_keys: list[str] = []
        expected: list[tuple[float, ...]] = []
        cap_expected: list[float] = []

        def get(key: str, fn: Any, args: tuple[int, ...], want: tuple[float, ...]) -> None:
            self.ops.append(("get", fn, args))
            self.get_keys.append(key)
            expected.append(want)

        def cap(key: str, value: int, on: bool) -> None:
            self.ops.append(("cap", value))
            self.cap_keys.append(key)
            cap_expected.append(1.0 if on else 0.0)

        glget = GL_1_0.glGetFloatv
        for pname, want in _GLOBAL_STATE:
            get(pname, glget, (_e(pname),), want)
        for unit in range(max(coords, units)):
            self.ops.append(("unit", GL.GL_TEXTURE0 + unit))
            if unit < coords:
                for pname, want in _UNIT_STATE:
                    get(f"texture unit {unit} {pname}", glget, (_e(pname),), want)
            if unit < units:
                for name in _UNIT_CAPS_OFF:
                    cap(f"texture unit {unit} enabled {name}", _e(name), False)
        self.ops.append(("unit", GL.GL_TEXTURE0))
        for unit in range(coords):
            self.ops.append(("client", GL.GL_TEXTURE0 + unit))
            cap(f"texture unit {unit} enabled GL_TEXTURE_COORD_ARRAY", GL.GL_TEXTURE_COORD_ARRAY, False)
        self.ops.append(("client", GL.GL_TEXTURE0))
        for name in (*_CAPS_OFF, *(f"GL_LIGHT{i}" for i in range(max_lights))):
            cap(f"enabled {name}", _e(name), False)
        for name in _CAPS_ON:
            cap(f"enabled {name}", _e(name), True)
        for array, _pointer in CLIENT_ARRAYS:
            cap(f"enabled client array 0x{array:04X}", array, False)
        attrib = GL_2_0.glGetVertexAttribfv
        for i in range(_generic_attributes()):
            get(f"generic attribute {i} array", attrib, (i, GL.GL_VERTEX_ATTRIB_ARRAY_ENABLED), (0.0,))
            if i > 0:  # attribute 0 is the vertex itself: it has no current value
                get(f"generic attribute {i}", attrib, (i, GL.GL_CURRENT_VERTEX_ATTRIB), (0.0, 0.0, 0.0, 1.0))
        for face in ("GL_FRONT", "GL_BACK"):
            for pname, want in MATERIAL_DEFAULTS:
                get(f"{face} {pname}", GL_1_0.glGetMaterialfv, (_e(face), _e(pname)), want)
        for i in range(max_lights):
            for pname, want in light_defaults(i):
                get(f"GL_LIGHT{i} {pname}", GL_1_0.glGetLightfv, (GL.GL_LIGHT0 + i, _e(pname)), want)
        self.buffer = np.zeros((len(expected), _SLOT), dtype=np.float32)
        self.expected = np.full((len(expected), _SLOT), np.nan, dtype=np.float32)
        for row, want in enumerate(expected):
            self.expected[row, :len(want)] = want
        self.cap_expected = np.asarray(cap_expected)
        base = self.buffer.ctypes.data
        self.pointers = [ctypes.c_void_p(base + 4 * _SLOT * row) for row in range(len(expected))]

    def read(self, adopted: dict[str, tuple[float, ...]]) -> dict[str, tuple[float, ...]]:
        """What differs from the expected values (or from ``adopted``, where it names a key)."""
        self.buffer[:] = 0.0
        caps: list[float] = []
        pointers = iter(self.pointers)
        active, client, enabled = GL_1_3.glActiveTexture, GL_1_3.glClientActiveTexture, GL_1_0.glIsEnabled
        for op in self.ops:
            kind = op[0]
            if kind == "get":
                op[1](*op[2], next(pointers))
            elif kind == "cap":
                caps.append(float(enabled(op[1])))
            elif kind == "unit":
                active(op[1])
            else:
                client(op[1])
        out: dict[str, tuple[float, ...]] = {}
        free = np.isnan(self.expected)
        for row in np.flatnonzero(~np.all((self.buffer == self.expected) | free, axis=1)):
            out[self.get_keys[row]] = tuple(float(x) for x in self.buffer[row][~free[row]])
        for j in np.flatnonzero(np.asarray(caps) != self.cap_expected):
            out[self.cap_keys[j]] = (caps[j],)
        for key, want in adopted.items():  # the implementation's own initial values instead of the tables'
            if key in out and np.array_equal(np.float32(out[key]), np.float32(want)):
                del out[key]
        return out


_READBACKS: dict[tuple[int, int, int, int], _Readback] = {}


def differences(backend: Any, lists: Sequence[int] = ()) -> dict[str, tuple[float, ...]]:
    """What this context holds that GL's initial state does not, by name (``"GL_LIGHT3 GL_DIFFUSE"``,
    ``"enabled GL_FOG"``, ``"list 5"``): every piece of state the oracle's state machine models (materials of
    both faces, lights, light model, colour material, enables, current colour / normal / texture coordinates,
    matrices, stack depths, list nesting, the client arrays), the capabilities that change what the probe
    reads, and whether the display lists ``lists`` still exist. Empty when the context is as GL starts it."""
    error_codes()
    _integer(GL.GL_LIST_INDEX)
    if error_codes():  # a glGet raises an error only between glBegin and glEnd
        return {"inside glBegin/glEnd": ()}
    shape = (backend.max_lights, *_units(), _generic_attributes())
    if shape not in _READBACKS:
        _READBACKS[shape] = _Readback(backend.max_lights)
    out = _READBACKS[shape].read(_ADOPTED.get(id(backend), {}))
    for name in lists:
        if GL_1_0.glIsList(name):
            out[f"list {name}"] = ()
    error_codes()  # a capability this context does not know reads as disabled, with GL_INVALID_ENUM
    return out


def reset_state(backend: Any) -> None:
    """Set everything ``differences`` reads to GL's initial state, explicitly (not through glPopAttrib)."""
    error_codes()
    GL_1_0.glEnd()
    GL_1_0.glEndList()
    raw_function("glRenderMode")(GL.GL_RENDER)
    for _ in range(_integer(GL.GL_ATTRIB_STACK_DEPTH)):
        GL_1_0.glPopAttrib()
    for _ in range(_integer(GL.GL_CLIENT_ATTRIB_STACK_DEPTH)):
        GL_1_1.glPopClientAttrib()
    if raw_function("glUseProgram"):
        GL_2_0.glUseProgram(0)
    coords, units = _units()
    for unit in range(max(coords, units)):
        GL_1_3.glActiveTexture(GL.GL_TEXTURE0 + unit)
        if unit < coords:
            GL_1_0.glMatrixMode(GL.GL_TEXTURE)
            for _ in range(_integer(GL.GL_TEXTURE_STACK_DEPTH) - 1):
                GL_1_0.glPopMatrix()
            GL_1_0.glLoadIdentity()
            GL_1_3.glMultiTexCoord4f(GL.GL_TEXTURE0 + unit, 0.0, 0.0, 0.0, 1.0)
            GL_1_3.glClientActiveTexture(GL.GL_TEXTURE0 + unit)
            GL_1_1.glDisableClientState(GL.GL_TEXTURE_COORD_ARRAY)
        if unit < units:
            for cap in _UNIT_CAPS_OFF:
                GL_1_0.glDisable(_e(cap))
    GL_1_3.glActiveTexture(GL.GL_TEXTURE0)
    GL_1_3.glClientActiveTexture(GL.GL_TEXTURE0)
    for mode in (GL.GL_PROJECTION, GL.GL_MODELVIEW):
        GL_1_0.glMatrixMode(mode)
        for _ in range(_integer(GL.GL_MODELVIEW_STACK_DEPTH if mode == GL.GL_MODELVIEW
                                else GL.GL_PROJECTION_STACK_DEPTH) - 1):
            GL_1_0.glPopMatrix()
        GL_1_0.glLoadIdentity()
    for cap in (*_CAPS_OFF, *(f"GL_LIGHT{i}" for i in range(backend.max_lights))):
        GL_1_0.glDisable(_e(cap))  # GL_COLOR_MATERIAL off first: glMaterial leaves a tracked property alone
    for cap in _CAPS_ON:
        GL_1_0.glEnable(_e(cap))
    for array, _pointer in CLIENT_ARRAYS:
        GL_1_1.glDisableClientState(array)
    for i in range(_generic_attributes()):
        GL_2_0.glDisableVertexAttribArray(i)
        if i > 0:
            GL_2_0.glVertexAttrib4f(i, 0.0, 0.0, 0.0, 1.0)
    GL_1_0.glColorMaterial(GL.GL_FRONT_AND_BACK, GL.GL_AMBIENT_AND_DIFFUSE)
    for pname, value in MATERIAL_DEFAULTS:
        GL_1_0.glMaterialfv(GL.GL_FRONT_AND_BACK, _e(pname), np.asarray(value, np.float32).ctypes.data_as(
            ctypes.c_void_p))
    for i in range(backend.max_lights):  # under the identity modelview: eye coordinates as given
        for pname, value in light_defaults(i):
            GL_1_0.glLightfv(GL.GL_LIGHT0 + i, _e(pname), np.asarray(value, np.float32).ctypes.data_as(
                ctypes.c_void_p))
    GL_1_0.glLightModelfv(GL.GL_LIGHT_MODEL_AMBIENT, np.asarray(spec.LIGHT_MODEL_AMBIENT, np.float32).ctypes.data_as(
        ctypes.c_void_p))
    GL_1_0.glLightModeli(GL.GL_LIGHT_MODEL_LOCAL_VIEWER, 0)
    GL_1_0.glLightModeli(GL.GL_LIGHT_MODEL_TWO_SIDE, 0)
    GL_1_0.glLightModeli(GL.GL_LIGHT_MODEL_COLOR_CONTROL, GL.GL_SINGLE_COLOR)
    GL_1_0.glShadeModel(GL.GL_SMOOTH)
    GL_1_0.glCullFace(GL.GL_BACK)
    GL_1_0.glFrontFace(GL.GL_CCW)
    GL_1_0.glPolygonMode(GL.GL_FRONT_AND_BACK, GL.GL_FILL)
    GL_1_0.glListBase(0)
    GL_1_0.glColor4f(1.0, 1.0, 1.0, 1.0)
    GL_1_4.glSecondaryColor3f(0.0, 0.0, 0.0)
    GL_1_0.glNormal3f(0.0, 0.0, 1.0)
    GL_1_4.glFogCoordf(0.0)
    GL_1_0.glIndexf(1.0)
    GL_1_0.glEdgeFlag(GL.GL_TRUE)
    _drain()


def fresh_context(backend: Any) -> None:
    """Replace the backend's GL context with a new one of the same class (made current by its constructor)."""
    old = backend.context
    with contextlib.suppress(Exception):
        backend.fbos.release()
    destroy = getattr(old, "destroy", None)
    if callable(destroy):
        destroy()
    cls = type(old)
    backend.context = cls(name=backend.name) if "name" in inspect.signature(cls).parameters else cls()
    backend.fbos = type(backend.fbos)()
    error_codes()


def isolate(backend: Any, ex: StreamExecutor | None) -> str | None:
    """After a pass: settle it, pop litmus's entries, and check the context is at GL's initial state; if not,
    reset what differs, and failing that make a fresh context. Returns what was done, or None when the
    context was clean."""
    lists = sorted(ex.lists) if ex is not None else []
    try:
        if ex is not None:
            settle(ex)
        backend.end()
        _drain()
        off = differences(backend, lists)
        if not off:
            return None
        what = ", ".join(sorted(off)[:6]) + (f" and {len(off) - 6} more" if len(off) > 6 else "")
        reset_state(backend)
        for name in lists:
            GL_1_0.glDeleteLists(name, 1)
        error_codes()
        still = differences(backend, lists)
        if not still:
            return f"the context was not at GL's initial state after the stream ({what}): reset explicitly"
        reason = f"{', '.join(sorted(still)[:6])} could not be reset"
    except Exception as exc:  # a context litmus cannot read back or reset is not used for the next stream
        what, reason = "unknown", f"{type(exc).__name__}: {exc}"
    fresh_context(backend)
    left = differences(backend)
    if left:  # the implementation's own initial values: the reference from now on
        _ADOPTED.setdefault(id(backend), {}).update(left)
    return f"the context was not at GL's initial state after the stream ({what}; {reason}): " \
           "a fresh GL context was made for the next stream"


def _feedback_pass(backend: Any, stream: CallStream, executor: type[StreamExecutor],
                   floats: int, notes: list[str]) -> tuple[StreamExecutor, np.ndarray | None]:
    """Pass 1 into a buffer of ``floats``: the executor, and the buffer as GL filled it (None on overflow)."""
    buf = np.zeros(floats, dtype=np.float32)
    _prepare(backend, INITIAL_VIEWPORT)
    ex: StreamExecutor | None = None
    count = -1
    try:
        ex = executor(stream, feedback=True)
        GL_1_0.glFeedbackBuffer(floats, GL.GL_4D_COLOR_TEXTURE, buf.ctypes.data_as(ctypes.c_void_p))
        GL_1_0.glRenderMode(GL.GL_FEEDBACK)
        error_names()
        ex.run()
        ex.finish()
        count = int(GL_1_0.glRenderMode(GL.GL_RENDER))
    finally:
        note = isolate(backend, ex)
        if note:
            notes.append(note)
    assert ex is not None
    return ex, (buf[:count] if count >= 0 else None)


def _image_pass(backend: Any, stream: CallStream, executor: type[StreamExecutor], fmt: int,
                size: tuple[int, int], notes: list[str]) -> np.ndarray | None:
    """Pass 2 into a framebuffer object of ``fmt``: (H, W, 4) as read back, bottom-up; None without one."""
    width, height = size
    _prepare(backend, INITIAL_VIEWPORT)
    ex: StreamExecutor | None = None
    try:
        if not backend.fbos.bind(fmt, width, height):
            return None
        GL_1_0.glClearColor(0.0, 0.0, 0.0, 0.0)
        GL_1_0.glClearDepth(1.0)
        GL_1_0.glClear(GL.GL_COLOR_BUFFER_BIT | GL.GL_DEPTH_BUFFER_BIT)
        ex = executor(stream, feedback=False)
        ex.run()
        ex.finish()
        settle(ex)  # before the read: the framebuffer the stream drew into is still bound
        dtype, gl_type = (np.uint8, GL.GL_UNSIGNED_BYTE) if fmt == GL.GL_RGBA8 else (np.float32, GL.GL_FLOAT)
        out = np.empty((height, width, 4), dtype=dtype)
        GL_1_0.glPixelStorei(GL.GL_PACK_ALIGNMENT, 1)
        GL_1_0.glReadPixels(0, 0, width, height, GL.GL_RGBA, gl_type, out.ctypes.data_as(ctypes.c_void_p))
        error_names()
        return out
    finally:
        note = isolate(backend, ex)
        if note:
            notes.append(note)


def run_stream(backend: Any, stream: CallStream, size: tuple[int, int] | None = None,
               executor: type[StreamExecutor] = StreamExecutor) -> ProbeResult:
    """The calls probe for one stream on ``backend`` (a GLBackend: its begin/end and framebuffers)."""
    start = time.perf_counter()
    notes: list[str] = []  # what isolating the stream took, when more than popping litmus's entries
    with unchecked():
        floats = feedback_floats(stream)
        ex, buf = _feedback_pass(backend, stream, executor, floats, notes)
        if buf is None:
            floats *= OVERFLOW_RETRY
            ex, buf = _feedback_pass(backend, stream, executor, floats, notes)
        state: dict[str, Any] = {"queries": ex.queries, "error_reads": ex.error_reads, "skipped": ex.skipped}
        if buf is None:
            result = ProbeResult("error", STREAM_PROBE, gl_errors=ex.errors, state=state,
                                 detail="; ".join([f"the feedback buffer overflowed at {floats} floats", *notes]))
            result.elapsed_s = time.perf_counter() - start
            return result
        fb = parse_stream_feedback(buf)
        state["draws"] = fb.draws
        state["draw_calls"] = [int(m) for m in fb.markers]
        detail = f"{len(stream.calls)} calls, {fb.draws} draws, {len(fb.window)} feedback vertices " \
                 f"({len(buf)} of {floats} floats)"
        result = ProbeResult("error" if fb.problems else "ok", STREAM_PROBE, colors=fb.colors, window=fb.window,
                             vertex_index=fb.vertex_index, polygon=fb.polygon, draw=fb.draw, tokens=fb.tokens,
                             gl_errors=ex.errors, state=state, detail="; ".join([detail, *fb.problems]))
        if size is not None:
            size = (int(size[0]), int(size[1]))
            img8 = _image_pass(backend, stream, executor, GL.GL_RGBA8, size, notes)
            if img8 is None:
                result.detail += f"; no complete GL_RGBA8 framebuffer of {size[0]}x{size[1]}: no image"
            else:
                result.image = img8.astype(np.float64) / 255.0
                img32 = _image_pass(backend, stream, executor, GL.GL_RGBA32F, size, notes)
                if img32 is None:
                    result.detail += "; no GL_RGBA32F framebuffer: image_float left out"
                else:
                    result.image_float = img32.astype(np.float64)
                result.detail += "; image rows bottom-up (image[y, x] is window pixel (x, y))"
    for note in dict.fromkeys(notes):
        result.detail += f"; isolation: {note}"
    result.elapsed_s = time.perf_counter() - start
    return result


def run_streams(backend: Any, streams: Sequence[CallStream], size: tuple[int, int] | None = None,
                executor: type[StreamExecutor] = StreamExecutor) -> list[ProbeResult]:
    """The calls probe: one ProbeResult per stream, each run from GL's initial state."""
    return [run_stream(backend, s, size, executor) for s in streams]
