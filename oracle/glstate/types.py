"""What the GL state machine (``oracle.glstate.machine``) reports for a call stream: the draws with the state each was
lit under, the queries with the values GL must return, the errors GL must record.

Plain frozen data, so that a stream's expectations can be compared, printed and judged without the machine.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from oracle.scene import Scene

if TYPE_CHECKING:
    from oracle.glstate.state import GLState


@dataclass(frozen=True)
class DrawVertices:
    """One draw command's vertices as the machine received them, before it builds their ``Draw``: what a draw
    hook (``execute(..., draw_hook=...)``) sees and may change.

    ``materials[epochs[i]]``: the material vertex i was specified under (glBegin/glEnd; None for an array draw,
    which takes the state's); ``elements``: the array element of each vertex (None for glBegin/glEnd);
    ``path``: (top-level call, display-list entry, ...), longer than one for a draw from a display list.
    """

    ordinal: int
    path: tuple[int, ...]
    primitive: str
    positions: np.ndarray
    normals: np.ndarray
    colors: np.ndarray
    materials: Sequence[dict] | None
    epochs: Sequence[int] | None
    elements: tuple[int, ...] | None


DrawHook = Callable[[DrawVertices, "GLState"], DrawVertices]
"""Given a draw's vertices and the state it is drawn under, the vertices to draw instead: a model of an
implementation that draws other vertices or lights them with another material (``oracle.stream_deviations``)."""


@dataclass(frozen=True)
class Segment:
    """Vertices [start, stop) of a draw lit under one lighting state.

    ``scene`` is that state with exactly those vertices, primitive "points" (any count is valid). A draw has
    more than one where glMaterial changed a property between glVertex calls (GL 2.1 section 2.6.3).
    """

    start: int
    stop: int
    scene: Scene


@dataclass(frozen=True)
class Draw:
    """One executed draw command (glBegin, glDrawArrays, glDrawElements): what GL drew and under which state.

    ``scene`` holds every vertex GL received (positions, normals, colours); its primitive is ``primitive``
    where the vertex count is a valid one for it, else "points" (a Scene may not hold 5 vertices of
    triangles). The segments cover the judged vertices only: those of complete primitives (2.6.1: an
    incomplete one is ignored), so a draw with none has no segment. ``pixel_not_judged`` repeats every reason of
    ``vertex_not_judged``: the pixels are made from the vertex colours.

    ``depth``: None with the depth test off, else its function ("less", "lequal", "greater"...); litmus predicts
    the pixels of "less" and "lequal" only, and where it cannot (another function, the mask off, a depth range
    other than [0, 1], a depth buffer not cleared to 1 in this frame) ``pixel_not_judged`` says why
    (``oracle.glstate.depth``). ``depth_epoch`` and ``color_epoch`` count the clears of the depth buffer and of
    the colour buffer (and frame boundaries) before the draw: draws of one depth epoch meet in the depth test,
    and a draw's colour is gone at the next colour epoch.
    """

    ordinal: int
    call: int
    path: tuple[int, ...]
    primitive: str
    scene: Scene
    segments: tuple[Segment, ...]
    elements: tuple[int, ...] | None
    cull: str | None
    vertex_not_judged: str
    pixel_not_judged: str
    provenance: dict[str, int] = field(compare=False)
    depth: str | None = None
    depth_epoch: int = 0
    color_epoch: int = 0

    @property
    def judged(self) -> int:
        """How many vertices (from the first) belong to complete primitives."""
        return self.segments[-1].stop if self.segments else 0


@dataclass(frozen=True)
class Query:
    """A glGet* / glGetError call and the value GL must return.

    glGetError: ``value`` is the error a GL with one error flag returns (the first recorded since the last
    glGetError, Mesa's behaviour), ``pending`` every error name a GL with several flag-code pairs may return
    instead (GL 2.1 section 2.5). ``defined`` is False where the spec leaves the value undefined.
    """

    call: int
    path: tuple[int, ...]
    name: str
    args: tuple[Any, ...]
    value: tuple[float, ...]
    pending: tuple[str, ...] = ()
    defined: bool = True


@dataclass(frozen=True)
class GLError:
    """An error GL must record: at which call, which error, and the rule (with its spec section)."""

    call: int
    path: tuple[int, ...]
    error: str
    why: str


@dataclass
class Execution:
    """Everything ``execute`` found, in the order the calls ran."""

    draws: list[Draw]
    queries: list[Query]
    errors: list[GLError]
    unmodelled: list[tuple[int, str]]
    state: GLState
