"""The variation points of the state machine's draws: where ``execute`` draws something other than GL 2.1
says, for a model of an implementation that does.

A ``DrawVariant`` names nothing of any implementation: ``draws`` replaces the vertices a draw is made of,
``materials`` the material a draw is lit with; the default is GL 2.1. The models that fill them in live outside
the oracle (conformance/deviations/). A model that has an implementation run other calls than the stream's
(an undefined call, say) is a rewritten stream, which ``execute`` runs as it runs any.
"""

from __future__ import annotations

import copy
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

Key = tuple[str, str]  # (face, property): 'front' / 'back', 'emission' / 'ambient' / 'diffuse' / 'specular'
Color = tuple[float, ...]


@dataclass(frozen=True)
class DrawVariant:
    """Replacements for what the state machine draws; the default is GL 2.1.

    ``draws``: (primitive, n received vertices, executed from a display list) -> the received vertices (by
    index, repeated where they are drawn more than once) the draw is made of, or None for GL's.
    ``materials``: draw ordinal -> (face, property) -> the colour held at that array draw. A draw with an entry
    is lit with it for the properties GL_COLOR_MATERIAL does not track then (the tracked ones follow the vertex
    colours), where GL's value is defined (one the spec leaves undefined stays so). A glBegin/glEnd draw, whose
    material is per vertex, keeps GL's.
    """

    draws: Callable[[str, int, bool], list[int] | None] | None = None
    materials: Mapping[int, Mapping[Key, Color]] = field(default_factory=dict)


GL = DrawVariant()
"""GL 2.1's draws."""


def held_material(state: Any, held: Mapping[Key, Color]) -> dict:
    """The state's material (a GLState's) with the ``held`` values of the properties GL_COLOR_MATERIAL does not
    track now, where GL's value is defined."""
    material = copy.deepcopy(state.material)
    for (face, prop), value in held.items():
        if (face, prop) not in state.tracked() and np.all(np.isfinite(material[face][prop])):
            material[face][prop] = value
    return material
