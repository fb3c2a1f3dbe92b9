"""The machine's common part: its state and outputs, how a call records an error, and the bookkeeping every
command shares (provenance, undefined values, the draw being specified between glBegin and glEnd).

The commands themselves are in the modules that subclass ``MachineBase`` (transform, light,
get, draw); ``oracle.glstate.machine`` puts them together.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from oracle.calls import Call, enum_arg, enum_value
from oracle.glstate.state import GLState
from oracle.glstate.types import Draw, DrawHook, GLError, Query

NAN4 = (float("nan"),) * 4


@dataclass
class OpenDraw:
    """A glBegin whose glEnd has not come yet: the vertices so far, each with the material epoch it was
    specified in (a glMaterial call between vertices starts a new one: 2.6.3)."""

    ordinal: int
    primitive: str
    call: int
    path: tuple[int, ...]
    positions: list[tuple[float, ...]] = field(default_factory=list)
    normals: list[tuple[float, ...]] = field(default_factory=list)
    colors: list[tuple[float, ...]] = field(default_factory=list)
    epochs: list[int] = field(default_factory=list)
    materials: list[dict] = field(default_factory=list)  # epoch -> the material then
    provenance: dict[str, int] | None = None  # the state's provenance at the first vertex


class MachineBase:
    """State, outputs and shared helpers; ``top`` is the index of the top-level call now running.
    ``draw_hook``: what every draw's vertices go through before their Draw is built (none by default)."""

    def __init__(self, state: GLState, draw_hook: DrawHook | None = None):
        self.state = state
        self.draw_hook = draw_hook
        self.draws: list[Draw] = []
        self.queries: list[Query] = []
        self.errors: list[GLError] = []
        self.unmodelled: list[tuple[int, str]] = []
        self.ordinal = 0
        self.open: OpenDraw | None = None
        self.top = 0

    # -- errors, provenance, undefined values ----------------------------------------------------------

    def error(self, path: tuple[int, ...], code: str, why: str) -> None:
        """Record ``code`` for the call at ``path`` (2.5: the call is then ignored, by its caller returning)."""
        self.errors.append(GLError(self.top, path, code, why))
        self.state.errors.record(code)

    def stamp(self, key: str) -> None:
        """The current top-level call set ``key``; a value it set is defined again."""
        self.state.provenance[key] = self.top
        self.state.undefined.pop(key, None)

    def taint(self, key: str, why: str) -> None:
        """From now on no draw's vertices or pixels are judged, for ``why``."""
        self.state.tainted.setdefault(key, why)

    def start_epoch(self) -> None:
        """Inside glBegin/glEnd the material changed: later vertices belong to a new segment."""
        if self.open is not None:
            self.open.materials.append(copy.deepcopy(self.state.material))

    # -- the colour-material link (2.14.3) ----------------------------------------------------------------

    def track_color(self) -> None:
        """The material properties GL_COLOR_MATERIAL selects take the current colour now."""
        st = self.state
        for face, prop in st.tracked():
            st.material[face][prop] = st.color
            key = f"GL_{face.upper()} GL_{prop.upper()}"
            st.provenance[key] = self.top
            if "GL_CURRENT_COLOR" in st.undefined:
                st.undefined[key] = st.undefined["GL_CURRENT_COLOR"]
            else:
                st.undefined.pop(key, None)

    # -- arguments -------------------------------------------------------------------------------------

    @staticmethod
    def enum(arg: Any) -> int:
        value = enum_value(arg)
        return -1 if value is None else value

    @staticmethod
    def enum_name(arg: Any) -> str:
        value = enum_value(arg)
        return "" if value is None else enum_arg(value)

    def light_index(self, arg: Any) -> int | None:
        """The light a GL_LIGHTi argument names, None beyond GL_MAX_LIGHTS (GL_INVALID_ENUM, 2.14.2)."""
        i = self.enum(arg) - 0x4000
        return i if 0 <= i < self.state.max_lights else None

    # -- queries ---------------------------------------------------------------------------------------

    def query(self, call: Call, path: tuple[int, ...], value: tuple[float, ...], *, pending: tuple[str, ...] = (),
              defined: bool = True) -> None:
        finite = bool(np.all(np.isfinite(np.asarray(value, dtype=np.float64)))) if value else True
        self.queries.append(Query(self.top, path, call.name, call.args, tuple(float(x) for x in value),
                                  pending, defined and finite))
