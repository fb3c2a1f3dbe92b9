"""What litmus knows about the GL it does not model: calls outside ``oracle.calls.SIGNATURES`` and the
capabilities glEnable takes besides the lighting ones.

Every unmodelled call falls in one class, from the most to the least trusting:

* harmless: changes nothing a draw is judged on (clearing the other buffers, flushing, hints, pixel storage,
  queries, the window system's calls: its swaps end a frame, ``oracle.glstate.depth``);
* cap-gated: state that matters only while a capability is enabled (blending, fog, texturing, stencil,
  scissor, stipple, clip planes...): the capability itself marks the pixels unjudged;
* primitive: state that matters for some primitives only, until the call restores its default
  (glLineWidth for lines, glPointSize for points, glPolygonMode for polygons);
* pixel: changes the pixels but no vertex colour (colour mask, draw buffer, raster drawing);
* vertex: may change vertex colours (secondary colour, generic attributes, programs, attribute stacks,
  other matrix loads, list deletion, buffer objects, anything litmus has never heard of).

The float forms of the depth commands (glClearDepthf, glDepthRangef) are harmless here and leave the value
they set unknown (``oracle.glstate.depth.DEPTH_VALUE_CALLS``). Where a call's class is not known it is
``vertex``: a draw is never judged that an unknown call might affect. Which commands a display list does not
compile but executes at once is here too (5.4).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from oracle.calls import enum_value
from oracle.gl_spec import ENUMS, MORE_ENUMS, enum

HARMLESS_CALLS = frozenset({
    "glClearColor", "glClearStencil", "glClearAccum", "glClearIndex",
    "glClearDepthf", "glClearDepthx", "glDepthRangef", "glDepthRangex",  # their depth values: depth
    "glFlush", "glFinish", "glHint", "glPixelStorei", "glPixelStoref", "glReadPixels", "glPixelZoom",
    "glGenLists", "glDeleteQueries", "glGenQueries", "glBeginQuery", "glEndQuery",
    "glPassThrough", "glInitNames", "glLoadName", "glPushName", "glPopName",
})
# window-system bindings and state queries: never GL state that lighting or rasterisation reads
HARMLESS_PREFIXES = ("glX", "egl", "wgl", "agl", "CGL", "glut", "OSMesa", "glGet", "glIs")
# state read only while its capability is enabled (the capability marks the pixels unjudged) or only by
# texturing, fog, the colour index mode, polygon edges: nothing a vertex colour depends on
CAP_GATED_PREFIXES = (
    "glBlend", "glFog", "glTex", "glBindTexture", "glGenTextures", "glDeleteTextures", "glPrioritizeTextures",
    "glCopyTex", "glCompressedTex", "glAlphaFunc", "glStencil", "glScissor",
    "glLineStipple", "glPolygonStipple", "glLogicOp", "glClipPlane", "glPolygonOffset", "glSampleCoverage",
    "glColorTable", "glColorSubTable", "glConvolution", "glSeparableFilter", "glHistogram", "glMinmax",
    "glResetHistogram", "glResetMinmax", "glMultiTexCoord", "glEdgeFlag", "glIndex", "glClientActiveTexture",
    "glActiveTexture",
)
# the texture unit the matrix stack commands address in GL_TEXTURE mode
TEXTURE_UNIT_CALLS = frozenset({"glActiveTexture", "glActiveTextureARB"})
LINES = frozenset({"lines", "line_strip", "line_loop"})
POLYGONS = frozenset({"triangles", "triangle_strip", "triangle_fan", "quads", "quad_strip", "polygon"})
# call -> (the primitives its state applies to, its default arguments)
PRIMITIVE_CALLS: dict[str, tuple[frozenset[str], tuple[Any, ...]]] = {
    "glLineWidth": (LINES, (1.0,)),
    "glPointSize": (frozenset({"points"}), (1.0,)),
    "glPolygonMode": (POLYGONS, (ENUMS["GL_FRONT_AND_BACK"], enum("GL_FILL"))),
}
PIXEL_CALLS = frozenset({
    "glColorMask", "glDrawBuffer", "glDrawBuffers", "glReadBuffer", "glAccum",
    "glDrawPixels", "glCopyPixels", "glBitmap", "glPointParameterf", "glPointParameteri", "glPointParameterfv",
    "glPointParameteriv", "glBindFramebuffer", "glBindFramebufferEXT", "glPixelTransferf", "glPixelTransferi",
    "glPixelMapfv", "glPixelMapuiv", "glPixelMapusv", "glShadeModelEXT",
})
PIXEL_PREFIXES = ("glRasterPos", "glWindowPos")
PIXEL_DEFAULTS: dict[str, tuple[Any, ...]] = {"glColorMask": (1, 1, 1, 1)}


@dataclass(frozen=True)
class Effect:
    """The class of an unmodelled call (see the module docstring) and, for "primitive" and "pixel", whether
    this call restores the default (its state then no longer matters)."""

    kind: str  # "harmless", "cap_gated", "primitive", "pixel", "vertex"
    primitives: frozenset[str] = frozenset()
    resets: bool = False


def _number(a: Any) -> float | None:
    if isinstance(a, str):
        value = MORE_ENUMS.get(a, enum_value(a))
        return None if value is None else float(value)
    return float(a) if isinstance(a, int | float) else None


def _is_default(args: tuple[Any, ...], default: tuple[Any, ...]) -> bool:
    return len(args) == len(default) and all(_number(a) == float(b) for a, b in zip(args, default, strict=True))


def classify(name: str, args: tuple[Any, ...] = ()) -> Effect:
    """The class of the unmodelled call ``name(args)``."""
    if name in HARMLESS_CALLS or name.startswith(HARMLESS_PREFIXES):
        return Effect("harmless")
    if name in PRIMITIVE_CALLS:
        prims, default = PRIMITIVE_CALLS[name]
        return Effect("primitive", prims, _is_default(args, default))
    if name in PIXEL_CALLS or name.startswith(PIXEL_PREFIXES):
        default = PIXEL_DEFAULTS.get(name)
        return Effect("pixel", resets=default is not None and _is_default(args, default))
    if name.startswith(CAP_GATED_PREFIXES):
        return Effect("cap_gated")
    return Effect("vertex")


# glEnable / glDisable capabilities besides the lighting ones, by value
PIXEL_CAPS: dict[int, str] = {enum(name): name for name in (
    "GL_ALPHA_TEST", "GL_BLEND", "GL_COLOR_LOGIC_OP", "GL_INDEX_LOGIC_OP", "GL_FOG", "GL_LINE_SMOOTH",
    "GL_LINE_STIPPLE", "GL_POINT_SMOOTH", "GL_POLYGON_SMOOTH", "GL_POLYGON_STIPPLE", "GL_POLYGON_OFFSET_FILL",
    "GL_POLYGON_OFFSET_LINE", "GL_POLYGON_OFFSET_POINT", "GL_SCISSOR_TEST", "GL_STENCIL_TEST", "GL_TEXTURE_1D",
    "GL_TEXTURE_2D", "GL_TEXTURE_3D", "GL_TEXTURE_CUBE_MAP", "GL_TEXTURE_RECTANGLE", "GL_TEXTURE_GEN_S",
    "GL_TEXTURE_GEN_T", "GL_TEXTURE_GEN_R", "GL_TEXTURE_GEN_Q", "GL_COLOR_SUM", "GL_SAMPLE_ALPHA_TO_COVERAGE",
    "GL_SAMPLE_ALPHA_TO_ONE", "GL_SAMPLE_COVERAGE", "GL_POINT_SPRITE", "GL_VERTEX_PROGRAM_POINT_SIZE",
    "GL_FRAGMENT_PROGRAM_ARB", "GL_COLOR_TABLE", "GL_CONVOLUTION_1D", "GL_CONVOLUTION_2D", "GL_SEPARABLE_2D",
    "GL_HISTOGRAM", "GL_MINMAX",
    *(f"GL_CLIP_PLANE{i}" for i in range(6)),
)}
# enabled by default or read only by commands litmus does not model (evaluators): no judged effect
HARMLESS_CAPS: dict[int, str] = {
    **{enum(name): name for name in ("GL_DITHER", "GL_MULTISAMPLE", "GL_AUTO_NORMAL", "GL_VERTEX_PROGRAM_TWO_SIDE")},
    **{v: f"GL_MAP1_0x{v:04X}" for v in range(0x0D90, 0x0D99)},
    **{v: f"GL_MAP2_0x{v:04X}" for v in range(0x0DB0, 0x0DB9)},
}
# client arrays glEnableClientState takes besides the three modelled ones; the secondary colour reaches vertex
# colours (colour sum), the others only texturing, fog, colour index mode and polygon edges
OTHER_CLIENT_ARRAYS: dict[int, str] = {enum(name): name for name in (
    "GL_INDEX_ARRAY", "GL_TEXTURE_COORD_ARRAY", "GL_EDGE_FLAG_ARRAY", "GL_FOG_COORD_ARRAY",
    "GL_SECONDARY_COLOR_ARRAY",
)}
VERTEX_CLIENT_ARRAYS = frozenset({enum("GL_SECONDARY_COLOR_ARRAY")})

# 5.4: commands a display list does not compile; they execute at once, also while a list is being compiled
_NOT_COMPILED = frozenset({
    "glNewList", "glEndList", "glGenLists", "glDeleteLists", "glFeedbackBuffer", "glSelectBuffer", "glRenderMode",
    "glColorPointer", "glFogCoordPointer", "glEdgeFlagPointer", "glIndexPointer", "glNormalPointer",
    "glTexCoordPointer", "glSecondaryColorPointer", "glVertexPointer", "glVertexAttribPointer",
    "glClientActiveTexture", "glInterleavedArrays", "glEnableClientState", "glDisableClientState",
    "glEnableVertexAttribArray", "glDisableVertexAttribArray", "glPushClientAttrib", "glPopClientAttrib",
    "glPixelStorei", "glPixelStoref", "glReadPixels", "glGenTextures", "glDeleteTextures",
    "glAreTexturesResident", "glGenQueries", "glDeleteQueries", "glBindBuffer", "glDeleteBuffers", "glGenBuffers",
    "glBufferData", "glBufferSubData", "glMapBuffer", "glUnmapBuffer", "glFlush", "glFinish", "glCreateProgram",
    "glCreateShader", "glDeleteProgram", "glDeleteShader", "glAttachShader", "glBindAttribLocation",
    "glCompileShader", "glDetachShader", "glLinkProgram", "glShaderSource", "glValidateProgram",
})
_WINDOW_SYSTEM = ("glX", "egl", "wgl", "agl", "CGL", "glut", "OSMesa")


def compiled(name: str) -> bool:
    """Whether a display list being compiled records ``name`` (5.4): queries, client state and the list
    commands themselves execute at once instead; window-system calls are no GL commands at all."""
    return not (name in _NOT_COMPILED or name.startswith(("glGet", "glIs")) or name.startswith(_WINDOW_SYSTEM))
