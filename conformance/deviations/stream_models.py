"""Known deviations of implementations in call streams: what a GL does instead of GL 2.1, call by call.

``conformance.deviations.scene_models`` models deviations of the lighting equation (what a draw's colours are
instead); these model deviations of the state machine around it, in one of four forms:

- ``moved_reads``: where a backend with the deviation reads errors instead, among the points where the
  calls probe reads them (after every call; after glEnd inside a Begin/End, docs/call-streams.md): a read
  that itself raises GL_INVALID_OPERATION and returns nothing, so that what it should have returned (or
  that GL_INVALID_OPERATION) comes at a later read;
- ``rewrite``: the stream the backend in effect executes, for oracle.glstate to run instead of the real
  one (call for call, so that every call keeps its index). A call whose effect is undefined in the
  implementation becomes an unmodelled call (``UNDEFINED_CALL``), so that the state machine judges nothing
  that depends on it;
- ``draws``: the vertices the backend draws instead, where it draws others than GL 2.1 says: for a draw of
  ``n`` vertices of a primitive, executed from a display list or not, the received vertices (by index, a
  vertex repeated where the backend repeats it) it draws, or None where it draws them as the spec says
  (``oracle.glstate.variant.DrawVariant.draws``);
- ``materials``: the material the backend holds at each draw where it holds another than GL 2.1's: draw
  ordinal -> (face, property) -> colour (``oracle.glstate.variant.DrawVariant.materials``: the properties
  GL_COLOR_MATERIAL does not track then take these values, the tracked ones follow the vertex colours).

``conformance.verdict.known`` judges a failing stream again under them.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from conformance.deviations.color_material import MAX_SHININESS, Color, Key, MesaMaterialState
from oracle.calls import SIGNATURES, Call, CallStream, enum_value
from oracle.gl_spec import ENUMS
from oracle.glstate.state import GLState, initial_material
from oracle.glstate.unmodelled import compiled
from oracle.scene import PRIMITIVES

VERTEX_CALLS = frozenset({"glVertex2f", "glVertex3f", "glVertex4f", "glVertex2fv", "glVertex3fv", "glVertex4fv"})
ATTRIBUTE_PREFIXES = ("glNormal", "glColor", "glMaterial", "glTexCoord")
COMPILE_AND_EXECUTE = ENUMS["GL_COMPILE_AND_EXECUTE"]


UNDEFINED_CALL = "litmusUndefinedInThisImplementation"


@dataclass(frozen=True)
class StreamDeviation:
    """A deviation of the state machine: its description, and the errors it adds or the stream it runs."""

    summary: str
    moved_reads: Callable[[CallStream], dict[int, int]] | None = None  # failing read point -> a later one
    rewrite: Callable[[CallStream], CallStream] | None = None
    draws: Callable[[str, int, bool], list[int] | None] | None = None  # (primitive, n, from a list) -> rows
    # (stream, oracle.glstate.Machine) -> {draw: the material held}; the caller passes the state machine's class,
    # which imports the lighting code that conformance.report (through the expectations) must not reach
    materials: Callable[[CallStream, Any], dict[int, dict[Key, Color]]] | None = None


def _family(name: str) -> str | None:
    return next((p for p in ATTRIBUTE_PREFIXES if name.startswith(p)), None)


_FACES = {ENUMS["GL_FRONT"]: ("front",), ENUMS["GL_BACK"]: ("back",), ENUMS["GL_FRONT_AND_BACK"]: ("front", "back")}
# each material pname and the properties it sets: GL_AMBIENT_AND_DIFFUSE sets two
_MATERIAL_PNAMES = {**{ENUMS[name]: (ENUMS[name],)
                       for name in ("GL_AMBIENT", "GL_DIFFUSE", "GL_SPECULAR", "GL_EMISSION", "GL_SHININESS")},
                    ENUMS["GL_AMBIENT_AND_DIFFUSE"]: (ENUMS["GL_AMBIENT"], ENUMS["GL_DIFFUSE"])}
SHININESS = ENUMS["GL_SHININESS"]


def _material_attributes(c: Call) -> tuple[tuple[str, int], ...]:
    """The (face, property) slots a glMaterial call stores: none where it raises an error (a bad face or
    property, a shininess outside [0, 128])."""
    faces = _FACES.get(enum_value(c.args[0]) or -1, ()) if len(c.args) == 3 else ()
    pname = enum_value(c.args[1]) if faces else None
    value = c.args[2][0] if isinstance(c.args[-1], (list, tuple)) and c.args[-1] else c.args[-1]
    if pname == SHININESS and not (isinstance(value, (int, float)) and 0.0 <= value <= MAX_SHININESS):
        return ()
    return tuple((f, n) for f in faces for n in _MATERIAL_PNAMES.get(pname or -1, ()))


def _vertex_attributes(c: Call) -> dict[tuple, int]:
    """The vertex attributes a call inside Begin/End sets, each with its size (Mesa's vbo keeps one slot per
    material property and face, and a colour or texture coordinate's slot grows to the largest size seen)."""
    family = _family(c.name)
    if family == "glMaterial":
        return {("material", *slot): 1 for slot in _material_attributes(c)}
    if family is None:
        return {}
    digits = [ch for ch in c.name[len(family):] if ch.isdigit()]
    return {(family,): int(digits[0]) if digits else 3}


def _flush_point(stream: CallStream, after: int) -> int | None:
    """The first call after ``after`` that a list being compiled records (or glEndList): where Mesa's display-list
    save path flushes its pending vertices. Queries, glGetError and client-state calls are executed at once."""
    return next((j for j in range(after + 1, len(stream.calls))
                 if stream.calls[j].name == "glEndList" or compiled(stream.calls[j].name)), None)


def _dangling_attribute_get_error(stream: CallStream) -> dict[int, int]:
    """Mesa 22.3: while a display list is compiled with GL_COMPILE_AND_EXECUTE, after a glEnd whose Begin/End
    set a vertex attribute for the first time after a glVertex (a normal, colour, material property of a face or
    texture coordinate not yet set since its glBegin, or a colour with more components than before: Mesa's vbo
    then widens the vertex format mid-primitive), glGetError returns GL_NO_ERROR but records
    GL_INVALID_OPERATION, as if still inside Begin/End, until the next call the list records (a glPassThrough
    marker, glEndList ...; queries and client-state calls do not end it). The read after that call returns the
    error recorded first: one the Begin/End raised, else that GL_INVALID_OPERATION. Seen on Mesa: "V N", "V M V",
    "N V M", "Mfront V Mback", "Color3 V Color4" do it; "N V N", "M V M", "Color4 V Color3" and a Begin/End with
    no vertex do not."""
    out: dict[int, int] = {}
    compiling_ce = inside = triggered = False
    vertices = 0
    attributes: dict[tuple, int] = {}
    for k, c in enumerate(stream.calls):
        if c.name == "glNewList" and not inside and len(c.args) == 2:
            compiling_ce = enum_value(c.args[1]) == COMPILE_AND_EXECUTE
        elif c.name == "glEndList" and not inside:
            compiling_ce = False
        elif c.name == "glBegin" and not inside:
            inside, triggered, vertices, attributes = True, False, 0, {}
        elif inside and c.name in VERTEX_CALLS:
            vertices += 1
        elif inside and c.name == "glEnd":
            inside = False
            flush = _flush_point(stream, k) if compiling_ce and triggered else None
            if flush is not None:
                out[k] = flush
        elif inside:
            for key, size in _vertex_attributes(c).items():
                triggered |= vertices > 0 and size > attributes.get(key, 0)
                attributes[key] = max(size, attributes.get(key, 0))
    return out


def _dangling_list_attribute(stream: CallStream) -> CallStream:
    """Mesa 22.3: a vertex attribute (glMaterial, glNormal, glColor, glTexCoord) set after a glVertex of a
    Begin/End (or in one with no vertex) while a display list is compiled is not always stored right: with
    GL_COMPILE_AND_EXECUTE it is not applied when executed (the material or current normal keeps its old
    value), and glCallList of the list sets other values (seen for a material: the colour shifted by one
    component, and values from uninitialised memory such as 3e-41). Its effect is therefore undefined: the
    call becomes UNDEFINED_CALL, and nothing after it that it may reach is judged."""
    calls = list(stream.calls)
    compiling = inside = False
    before_vertex: list[int] | None = []  # attributes before the Begin/End's first vertex (None once one came)
    after: list[int] = []
    for k, c in enumerate(stream.calls):
        if c.name == "glNewList" and not inside:
            compiling = True
        elif c.name == "glEndList" and not inside:
            compiling = False
        elif c.name == "glBegin" and not inside:
            inside, before_vertex, after = True, [], []
        elif inside and c.name in VERTEX_CALLS:
            before_vertex, after = None, after
        elif inside and c.name.startswith(ATTRIBUTE_PREFIXES):
            (after if before_vertex is None else before_vertex).append(k)
        elif inside and c.name == "glEnd":
            inside = False
            if compiling:  # no vertex: every attribute dangles; else those after the first vertex
                for j in (before_vertex if before_vertex is not None else []) + after:
                    calls[j] = Call(UNDEFINED_CALL, ())
    return CallStream(tuple(calls), stream.name, stream.comment, stream.meta)


def _padded_list_draw(primitive: str, n: int, from_list: bool) -> list[int] | None:
    """Mesa 22.3 (the display-list save path, vbo_save): a draw compiled into a display list whose vertices make
    no complete primitive (glDrawArrays(GL_TRIANGLES, 0, 1), glBegin(GL_QUADS) with three glVertex) is, when
    the list executes, drawn with its last vertex repeated up to the primitive's least count (3 for triangles,
    strips, fans and polygons, 2 for lines, 4 for quads and quad strips), each copy lit as that vertex.
    GL 2.1 2.6.1: an incomplete primitive is ignored. A draw with enough vertices for one primitive loses its
    incomplete tail as the spec says, and the draw GL_COMPILE_AND_EXECUTE executes at once is right."""
    least = PRIMITIVES[primitive][0]
    return [*range(n), *[n - 1] * (least - n)] if from_list and 0 < n < least else None


# Mesa 22.3's FLUSH_VERTICES points among the modelled calls (seen on llvmpipe): these flush always, the ones
# below never, a glColorMaterial, glEnable / glDisable(GL_COLOR_MATERIAL) as Mesa's light.c and enable.c have it,
# and every other call that is not a vertex attribute or query exactly where it changes GL's state
_ALWAYS_FLUSH = frozenset({"glLoadIdentity", "glLoadMatrixf", "glLoadMatrixd", "glMultMatrixf", "glMultMatrixd",
                           "glTranslatef", "glTranslated", "glRotatef", "glRotated", "glScalef", "glScaled",
                           "glFrustum", "glOrtho", "glClear"})
_NEVER_FLUSH = frozenset({"glGetError", "glGetLightfv", "glPushMatrix", "glPopMatrix", "glMatrixMode",
                          "glEnableClientState", "glDisableClientState", "glVertexPointer", "glNormalPointer",
                          "glColorPointer"})
_CURRENT_ATTRIBUTES = (ENUMS["GL_CURRENT_COLOR"], ENUMS["GL_CURRENT_NORMAL"])  # glGetFloatv flushes them
_NOT_SIMULATED = frozenset({"glNewList", "glEndList", "glCallList"})
_COLOR_MATERIAL = ENUMS["GL_COLOR_MATERIAL"]
_STATE_FIELDS = ("lighting", "lights", "light_model_ambient", "local_viewer", "two_side", "color_control",
                 "normalize", "rescale_normal", "shade_model", "front_face", "cull_face", "cull_mode", "depth_test",
                 "depth_func", "depth_mask", "depth_range", "clear_depth", "viewport", "pixel_caps", "unknown_caps")
_MATERIAL_PROPERTIES = {ENUMS[f"GL_{prop.upper()}"]: prop for prop in ("ambient", "diffuse", "specular", "emission")}


def _fingerprint(state: GLState) -> str:
    return repr([getattr(state, name) for name in _STATE_FIELDS])


def _material_values(machine: Any, c: Call) -> dict[Key, Color]:
    """The colour properties a valid glMaterial call stored (those GL_COLOR_MATERIAL tracks it leaves)."""
    st = machine.state
    slots = [(f, _MATERIAL_PROPERTIES.get(p)) for f, p in _material_attributes(c)]
    return {(f, p): st.material[f][p] for f, p in slots if p and (f, p) not in st.tracked()}


def _mesa_color_material_draws(stream: CallStream, machine_class: Any) -> dict[int, dict[Key, Color]]:
    """Mesa 22.3: the material each array draw is lit with, where the stream's colour-material calls run through
    Mesa's buffering of glColor / glMaterial and its flush points (conformance.deviations.color_material, the
    colour-material switch of deviation color_material_switch_alternates: a glColorMaterial that changes the
    tracked face or property with no stored-vertices flush pending copies the pending glColor only into the newly
    tracked properties). glColor, glNormal and glMaterial are buffered alike inside glBegin/glEnd and outside;
    glBegin flushes what was set outside, and a glEnd after a glVertex leaves stored vertices to flush. The
    material of a glBegin/glEnd draw itself is not predicted (Mesa lights it when vbo flushes it), and the
    simulation ends at the first call it cannot follow (a display-list call, an unmodelled call): those draws
    and later ones are left out, and so judged with GL's material."""
    machine = machine_class(GLState())  # oracle.glstate.Machine: GL 2.1's state, to see where a call changes it
    st = machine.state
    mesa = MesaMaterialState({(f, p): v for f, props in initial_material().items() for p, v in props.items()
                              if p in _MATERIAL_PROPERTIES.values()}, {}, ())
    out: dict[int, dict[Key, Color]] = {}
    inside: int | None = None  # the vertices of the glBegin/glEnd open now
    for k, c in enumerate(stream.calls):
        if c.name not in SIGNATURES or c.name in _NOT_SIMULATED:
            break
        before, ordinal, errors, enabled = _fingerprint(st), machine.ordinal, len(machine.errors), st.color_material
        machine.top = k
        machine.dispatch(c, (k,), 0, from_list=False)
        if len(machine.errors) > errors:
            continue  # an erroneous call changes nothing (Mesa checks before it flushes)
        if c.name == "glBegin":
            mesa.begin()
            inside = 0
        elif c.name == "glEnd":
            mesa.end(inside or 0)
            inside = None
        elif c.name in VERTEX_CALLS:
            if inside is None:
                break  # outside glBegin/glEnd: no meaning (the state machine judges nothing after it)
            inside += 1
        elif c.name.startswith("glColor") and c.name not in ("glColorMaterial", "glColorPointer"):
            mesa.color(st.color)
        elif c.name.startswith("glNormal") and c.name != "glNormalPointer":
            mesa.attribute()
        elif c.name.startswith("glMaterial"):
            mesa.material_call(_material_values(machine, c))
        elif c.name == "glColorMaterial":
            mesa.color_material(st.color_material_face, st.color_material_mode)
        elif c.name in ("glEnable", "glDisable") and enum_value(c.args[0]) == _COLOR_MATERIAL:
            if st.color_material != enabled:
                (mesa.enable if st.color_material else mesa.disable)()
        elif c.name in ("glDrawArrays", "glDrawElements"):
            held = mesa.query()  # the marker's FLUSH_VERTICES, then the draw's flush of what vbo holds
            out.update({n: held for n in range(ordinal, machine.ordinal)})
        elif c.name == "glGetMaterialfv":
            mesa.query()
        elif c.name == "glGetFloatv":
            if enum_value(c.args[0]) in _CURRENT_ATTRIBUTES:
                mesa.current_query()
        elif c.name in _ALWAYS_FLUSH or (c.name not in _NEVER_FLUSH and _fingerprint(st) != before):
            mesa.state_change()
    return out


STREAM_DEVIATIONS: dict[str, StreamDeviation] = {
    "get_error_inside_after_dangling_attribute": StreamDeviation(
        "glGetError right after a Begin/End that ends with a vertex attribute, while a GL_COMPILE_AND_EXECUTE "
        "list is compiled, records GL_INVALID_OPERATION", moved_reads=_dangling_attribute_get_error),
    "dangling_list_attribute_undefined": StreamDeviation(
        "a vertex attribute set after the last glVertex of a Begin/End compiled into a display list has an "
        "undefined effect", rewrite=_dangling_list_attribute),
    "list_incomplete_primitive_padded": StreamDeviation(
        "a draw executed from a display list whose vertices make no complete primitive is drawn with its last "
        "vertex repeated up to the primitive's least count", draws=_padded_list_draw),
    "color_material_switch_in_stream": StreamDeviation(
        "a glColorMaterial switch leaves the properties tracked before it at an earlier glColor: each array draw "
        "is lit with the material Mesa's glColor / glMaterial buffering and flush points hold",
        materials=_mesa_color_material_draws),
}
"""Name -> model, the names the expectations files use in ``model``."""
