"""What the two float64 lighting paths share: their result types and the per-scene inputs both derive.

``oracle.lighting`` (the general path) and ``oracle.fast`` (the compiled one) both return a ``Shading``: per face
a ``FaceShading`` (clamped and unclamped colours, error bounds, the envelope over flagged discontinuities, and
``Terms``, the per-term breakdown, from the general path only), the discontinuity flags and the masks of
vertices whose result the spec leaves undefined. Both read a face's material colours after glColorMaterial
(``material_colors``) and flag vectors whose length leaves GL's guaranteed range (``beyond_range``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from oracle import tracked as t
from oracle.geometry import Vec
from oracle.scene import Material, Scene, effective_material

DISCONTINUITY_FLAGS = ("spot_edge", "specular_gate")
# GL 2.1 section 2.1.1 only requires magnitudes up to 2^32 to be representable: where an intermediate of the
# equation leaves [2^-32, 2^32] (an unnormalised normal raised to shininess 128, a light almost at the vertex
# with no constant attenuation, a normal of length 1e-30 under GL_NORMALIZE) an implementation may overflow
# or underflow, and the result is undefined.
GUARANTEED_RANGE = 2.0**32
FACES = ("front", "back")


@dataclass(frozen=True)
class Terms:
    """The unclamped pieces of one face's colour, RGB only. L is the number of enabled lights."""

    emission: np.ndarray  # (N, 3) e_cm
    scene_ambient: np.ndarray  # (N, 3) a_cm * a_cs
    ambient: np.ndarray  # (L, N, 3) a_cm * a_cli, before attenuation and spot
    diffuse: np.ndarray  # (L, N, 3) (n (.) VP_i) d_cm * d_cli
    specular: np.ndarray  # (L, N, 3) f_i (n (.) h_i)^s s_cm * s_cli
    attenuation: np.ndarray  # (L, N)
    spot: np.ndarray  # (L, N)
    n_dot_vp: np.ndarray  # (L, N) before max(., 0)
    n_dot_h: np.ndarray  # (L, N) before max(., 0) (R.V for the Phong form)


@dataclass(frozen=True)
class FaceShading:
    """One face's colours, (N, 4) each: clamped, unclamped, error bound, and the envelope over edge cases."""

    primary: np.ndarray
    secondary: np.ndarray
    primary_unclamped: np.ndarray
    secondary_unclamped: np.ndarray
    primary_error: np.ndarray  # bound on |primary - exact| under the error model (0 without one)
    secondary_error: np.ndarray
    primary_lo: np.ndarray  # lowest / highest value over both sides of every flagged discontinuity
    primary_hi: np.ndarray
    secondary_lo: np.ndarray
    secondary_hi: np.ndarray
    terms: Terms | None  # None from ``shade(..., terms=False)``


@dataclass(frozen=True)
class Shading:
    """Both faces' colours, and per vertex the discontinuity flags and the kinds of undefined result."""

    front: FaceShading
    back: FaceShading  # the same object as front without two-sided lighting
    light_indices: tuple[int, ...]  # order of the L axis in Terms
    # name -> (N,) bool, see DISCONTINUITY_FLAGS (and oracle.shading_variant's flags with a variant)
    flags: dict[str, np.ndarray] = field(default_factory=dict)
    undefined: dict[str, np.ndarray] = field(default_factory=dict)  # name -> (N,) bool

    @property
    def ambiguous(self) -> np.ndarray:
        """Vertices near a discontinuity: either side's value is correct."""
        return any_mask(self.flags, len(self.front.primary))

    @property
    def undefined_any(self) -> np.ndarray:
        """Vertices whose result the spec leaves undefined."""
        return any_mask(self.undefined, len(self.front.primary))

    def face(self, name: str) -> FaceShading:
        return self.front if name == "front" else self.back


def any_mask(masks: dict[str, np.ndarray], n: int) -> np.ndarray:
    """(N,) bool: where any of ``masks`` is true."""
    out = np.zeros(n, dtype=bool)
    for mask in masks.values():
        out |= mask
    return out


@dataclass
class MaterialColors:
    """One face's material colours after glColorMaterial: (3,) constants or (N, 3) per-vertex, and alpha."""

    emission: np.ndarray
    ambient: np.ndarray
    diffuse: np.ndarray
    specular: np.ndarray
    alpha: np.ndarray  # d_cm's alpha, () or (N,)
    shininess: float


def material_colors(scene: Scene, face: str, dtype: type) -> MaterialColors:
    """``face``'s colours as lighting reads them: the effective material, with the properties
    glColorMaterial tracks taken from each vertex's colour."""
    mat: Material = effective_material(scene, face)
    color = scene.vertices.color.astype(dtype)
    cm = scene.color_material

    def prop(name: str) -> np.ndarray:
        return color if cm.tracks(face, name) else np.asarray(getattr(mat, name), dtype=dtype)

    diffuse = prop("diffuse")
    return MaterialColors(prop("emission")[..., :3], prop("ambient")[..., :3], diffuse[..., :3],
                          prop("specular")[..., :3], diffuse[..., 3], float(mat.shininess))


def is_black(c: np.ndarray) -> bool:
    """Whether every component is 0: a term with this colour adds nothing."""
    return not np.any(c)


def beyond_range(v: Vec) -> np.ndarray:
    """Where a vector to be normalised is non-zero but its length is outside [2^-32, 2^32] (spec 2.1.1)."""
    squared = t.value(t.dot3(tuple(v), tuple(v)))
    return (squared > 0.0) & ((squared < GUARANTEED_RANGE**-2) | (squared > GUARANTEED_RANGE**2))
