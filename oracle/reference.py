"""The GL 2.1 lighting equation (section 2.14.1) again, in mpmath: the slow, independent judge of the oracle.

This module does not import ``oracle.lighting``, ``oracle.geometry`` or ``oracle.tracked``: it is a second
implementation written straight from the spec, one vertex and one light at a time, in plain scalar code at
``digits`` significant decimal digits (50 by default), so that a float64 result can be measured against it in
units in the last place. It shares only the data model (``oracle.scene``, ``oracle.gl_ranges``) and
``oracle.float32``: rounding GL's inputs to float32 is part of the setup, not of the equation, and both
implementations start from the same float32 numbers (each converts exactly to an mpf).

For each vertex, with ``u (.) v = max(u.v, 0)``::

    c_pri = e_cm + a_cm*a_cs
          + sum_i att_i spot_i [a_cm*a_cli + (n (.) VP_i) d_cm*d_cli + f_i (n (.) h^_i)^s_rm s_cm*s_cli]
    c_sec = (0, 0, 0, 1), or the specular part of the sum with GL_SEPARATE_SPECULAR_COLOR

then alpha = alpha of d_cm, and every component is clamped to [0, 1] (2.14.6).

How this implementation decides what the spec leaves open (see also ``UNDEFINED``):

* ``cos(cutoff)`` is ``mp.cospi(cutoff / 180)``, which is exactly 0 at 90 degrees and exactly 1 at 0.
* The cone test compares the raw dot product ``P_iV . s^`` with ``cos(cutoff)``: a vertex behind a spot
  light with cutoff exactly 90 is outside the cone (the spec's ``(.)`` would give ``0 >= cos 90 = 0`` and,
  with spot exponent 0, a spot factor ``0^0 = 1`` for the whole back half-space; Mesa and the float64 oracle
  both treat it as outside). Inside the cone the factor is ``max(P_iV . s^, 0) ^ s_rl``.
* ``0^0 = 1`` (spec 2.1.1) for both exponents.
* The alpha of c_sec is 1 (docs/oracle-numerics.md); the colour sum (3.11) uses only its RGB.
* The specular ``f_i`` gate is ``n . VP_i > 0``. The Phong variant uses ``R = 2 (n.VP_i) n - VP_i`` with the
  transformed (not renormalised) n, V = unit vector to the eye (local viewer) or (0, 0, 1), the same gate.
* GL_RESCALE_NORMAL: ``f = 1 / sqrt(m31^2 + m32^2 + m33^2)`` with m the inverse of the modelview's upper 3x3
  (its third row: the image of the object-space normal (0, 0, 1)). GL_NORMALIZE, when on, is applied after.

A vertex where a quantity the equation needs is undefined gets NaN in every output and ``True`` in the
matching ``undefined`` mask (same names as the oracle's).
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import mpmath
import numpy as np
from mpmath import mp, mpf

from oracle.float32 import float32_scene
from oracle.gl_ranges import check_gl_ranges
from oracle.scene import Light, LightModel, Material, Materials, Scene, effective_material

__all__ = ["UNDEFINED", "ReferenceFace", "ReferenceShading", "reference_shade", "reference_throughput"]

UNDEFINED = (
    "light_at_vertex",  # a positional light exactly at the vertex: VP_i has no direction
    "eye_at_vertex",  # local viewer and the vertex at the eye: VP_e has no direction (needed by specular)
    "degenerate_half",  # h_i = VP_i + VP_e = 0 where the specular term is needed
    "zero_normal",  # GL_NORMALIZE of a zero normal: 0 / 0
    "singular_modelview",  # the modelview's upper 3x3 has no inverse: no normal transform
    "infinite_attenuation",  # k0 + k1 d + k2 d^2 = 0
    "zero_light_direction",  # a directional light with position (0, 0, 0, 0)
    "zero_spot_direction",  # a spot light with spot direction (0, 0, 0)
    "vertex_eye_w_zero",  # the vertex's eye-space w is 0: no eye position
)

Vec3 = tuple[mpf, mpf, mpf]


class _Undefined(Exception):
    """Raised inside the per-vertex computation; carries the name of the undefined quantity."""

    def __init__(self, name: str):
        super().__init__(name)
        self.name = name


def _to_float(x: mpf) -> float:
    """Round an mpf to the nearest float64 (ties to even)."""
    return mpmath.libmp.to_float(mpf(x)._mpf_, rnd="n")


@dataclass(frozen=True)
class ReferenceFace:
    """One face's colours, (N, 4) each: numpy object arrays of mpf (or float64 after ``as_float64``)."""

    primary: np.ndarray
    secondary: np.ndarray
    primary_unclamped: np.ndarray
    secondary_unclamped: np.ndarray

    def as_float64(self) -> ReferenceFace:
        """The same colours, each correctly rounded to float64 (NaN where undefined)."""

        def conv(a: np.ndarray) -> np.ndarray:
            if a.dtype != object:
                return a
            if not a.size:
                return np.zeros(a.shape)
            with np.errstate(invalid="ignore"):  # an undefined colour (mpf NaN) becomes NaN, as documented
                return np.vectorize(_to_float, otypes=[np.float64])(a)

        return ReferenceFace(*(conv(a) for a in (self.primary, self.secondary, self.primary_unclamped,
                                                  self.secondary_unclamped)))


@dataclass(frozen=True)
class ReferenceShading:
    front: ReferenceFace
    back: ReferenceFace  # equal to front without two-sided lighting
    undefined: dict[str, np.ndarray] = field(default_factory=dict)  # name -> (N,) bool, only names that occur
    digits: int = 50

    @property
    def undefined_any(self) -> np.ndarray:
        out = np.zeros(self.front.primary.shape[0], dtype=bool)
        for mask in self.undefined.values():
            out |= mask
        return out

    def face(self, name: str) -> ReferenceFace:
        return self.front if name == "front" else self.back

    def as_float64(self) -> ReferenceShading:
        front = self.front.as_float64()
        back = front if self.back is self.front else self.back.as_float64()
        return replace(self, front=front, back=back)


# --------------------------------------------------------------------------------------------------------
# small scalar helpers


def _m(x: float) -> mpf:
    return mpf(float(x))  # exact: every float64 is an mpf


def _matrix4(m16: Sequence[float]) -> mpmath.matrix:
    """GL's 16 column-major numbers as an mpmath matrix indexed [row, column]."""
    m = mp.matrix(4, 4)
    for col in range(4):
        for row in range(4):
            m[row, col] = _m(m16[4 * col + row])
    return m


def _apply4(m: mpmath.matrix, v: Sequence[mpf]) -> list[mpf]:
    return [mp.fsum(m[r, c] * v[c] for c in range(4)) for r in range(4)]


def _dot(a: Sequence[mpf], b: Sequence[mpf]) -> mpf:
    return mp.fsum(a[k] * b[k] for k in range(3))


def _length(a: Sequence[mpf]) -> mpf:
    return mp.sqrt(_dot(a, a))


def _unit(a: Sequence[mpf], undefined_name: str) -> Vec3:
    length = _length(a)
    if length == 0:
        raise _Undefined(undefined_name)
    return (a[0] / length, a[1] / length, a[2] / length)


def _pow0(x: mpf, e: mpf) -> mpf:
    """x^e for x >= 0 with 0^0 = 1 (spec 2.1.1)."""
    if e == 0:
        return mpf(1)
    if x == 0:
        return mpf(0)
    return mp.power(x, e)


def _rgb(c: Sequence[float]) -> list[mpf]:
    return [_m(c[k]) for k in range(3)]


def _mul(a: Sequence[mpf], b: Sequence[mpf]) -> list[mpf]:
    return [a[k] * b[k] for k in range(3)]


def _clamp(x: mpf) -> mpf:
    return min(max(x, mpf(0)), mpf(1))


# --------------------------------------------------------------------------------------------------------
# the equation


@dataclass
class _EyeLight:
    light: Light
    position: list[mpf]  # eye-space homogeneous position (glGetLightfv(GL_POSITION))
    spot_direction: list[mpf]  # eye-space spot direction (upper 3x3 of the light's modelview applied)


def _eye_light(light: Light) -> _EyeLight:
    m = _matrix4(light.modelview)
    p = _apply4(m, [_m(x) for x in light.position])
    d = _apply4(m, [*(_m(x) for x in light.spot_direction), mpf(0)])[:3]
    return _EyeLight(light, p, d)


def _face_material(scene: Scene, face: str, color: Sequence[mpf]) -> dict[str, list[mpf]]:
    """e_cm, a_cm, d_cm, s_cm (RGBA) for one face and vertex, after glColorMaterial."""
    mat: Material = effective_material(scene, face)  # glMaterial, then colours left by switched colour material
    cm = scene.color_material
    out = {}
    for prop in ("emission", "ambient", "diffuse", "specular"):
        if cm.enabled and cm.face in (face, "front_and_back") and (
            cm.mode == prop or (cm.mode == "ambient_and_diffuse" and prop in ("ambient", "diffuse"))
        ):
            out[prop] = list(color)
        else:
            out[prop] = [_m(x) for x in getattr(mat, prop)]
    return out


def _light_vertex(scene: Scene, el: _EyeLight, V: Vec3, n: Sequence[mpf], mat: dict[str, list[mpf]],
                  shininess: mpf, specular_form: str) -> tuple[list[mpf], list[mpf]]:
    """One light's contribution to one vertex and face: (ambient + diffuse, specular), RGB, scaled by att*spot."""
    light = el.light
    P = el.position
    # VP_i: unit vector from the vertex to the light (the light's own direction if it is directional)
    if P[3] == 0:
        VP = _unit(P[:3], "zero_light_direction")
        att = mpf(1)
    else:
        Pxyz = [P[k] / P[3] for k in range(3)]
        d = [Pxyz[k] - V[k] for k in range(3)]
        dist = _length(d)
        if dist == 0:
            raise _Undefined("light_at_vertex")
        VP = (d[0] / dist, d[1] / dist, d[2] / dist)
        k0, k1, k2 = (_m(light.constant_attenuation), _m(light.linear_attenuation),
                      _m(light.quadratic_attenuation))
        denominator = k0 + k1 * dist + k2 * dist * dist
        if denominator == 0:
            raise _Undefined("infinite_attenuation")
        att = 1 / denominator
    # spot_i
    if light.spot_cutoff != 180.0:
        s_hat = _unit(el.spot_direction, "zero_spot_direction")
        PV_dot_s = _dot([-c for c in VP], s_hat)  # P_iV = -VP_i
        cos_cutoff = mp.cospi(_m(light.spot_cutoff) / 180)
        inside = PV_dot_s >= cos_cutoff  # the raw dot product: behind the light is outside (see above)
        spot = _pow0(max(PV_dot_s, mpf(0)), _m(light.spot_exponent)) if inside else mpf(0)
    else:
        spot = mpf(1)

    a_prod = _mul(mat["ambient"], _rgb(light.ambient))
    d_prod = _mul(mat["diffuse"], _rgb(light.diffuse))
    s_prod = _mul(mat["specular"], _rgb(light.specular))
    n_dot_VP = _dot(n, VP)
    diffuse_factor = max(n_dot_VP, mpf(0))
    base = [att * spot * (a_prod[k] + diffuse_factor * d_prod[k]) for k in range(3)]

    specular = [mpf(0)] * 3
    if any(s_prod):
        # VP_e: to the eye (local viewer) or (0, 0, 1) (infinite viewer)
        VPe = _unit([-c for c in V], "eye_at_vertex") if scene.light_model.local_viewer else (mpf(0), mpf(0), mpf(1))
        if specular_form == "blinn":
            h = [VP[k] + VPe[k] for k in range(3)]
            h_hat = _unit(h, "degenerate_half")
            cosine = _dot(n, h_hat)
        else:  # the lecture's Phong form: R = 2 (n.L) n - L, (R (.) V)^n
            R = [2 * n_dot_VP * n[k] - VP[k] for k in range(3)]
            cosine = _dot(R, VPe)
        f = 1 if n_dot_VP > 0 else 0
        if f:
            power = _pow0(max(cosine, mpf(0)), shininess)
            specular = [att * spot * power * s_prod[k] for k in range(3)]
    return base, specular


def _eye_normal(scene: Scene, normal_obj: Sequence[mpf], inverse: mpmath.matrix) -> list[mpf]:
    """n_eye = n_obj M^-1 (row vector times the inverse of the upper 3x3), GL_RESCALE_NORMAL, GL_NORMALIZE."""
    n = [mp.fsum(normal_obj[i] * inverse[i, j] for i in range(3)) for j in range(3)]
    if scene.rescale_normal and not scene.normalize:
        f = 1 / mp.sqrt(inverse[2, 0] ** 2 + inverse[2, 1] ** 2 + inverse[2, 2] ** 2)
        n = [f * c for c in n]
    if scene.normalize:
        n = list(_unit(n, "zero_normal"))
    return n


def _shade_vertex(scene: Scene, i: int, inverse: mpmath.matrix | None, mv: mpmath.matrix,
                  lights: list[_EyeLight], faces: Sequence[str], specular_form: str
                  ) -> dict[str, tuple[list[mpf], list[mpf]]]:
    """(primary RGBA, secondary RGBA), unclamped, for each face of vertex i. Raises _Undefined."""
    v = scene.vertices
    p = [_m(x) for x in v.position[i]]
    color = [_m(x) for x in v.color[i]]
    eye = _apply4(mv, p)
    if eye[3] == 0:
        raise _Undefined("vertex_eye_w_zero")
    V = (eye[0] / eye[3], eye[1] / eye[3], eye[2] / eye[3])
    if inverse is None:
        raise _Undefined("singular_modelview")
    n_front = _eye_normal(scene, [_m(x) for x in v.normal[i]], inverse)
    out = {}
    for face in faces:
        n = n_front if face == "front" else [-c for c in n_front]
        mat = _face_material(scene, face, color)
        shininess = _m(getattr(scene.material, face).shininess)
        a_cs = _rgb(scene.light_model.ambient)
        primary = [mat["emission"][k] + mat["ambient"][k] * a_cs[k] for k in range(3)]
        secondary = [mpf(0)] * 3
        for el in lights:
            base, spec = _light_vertex(scene, el, V, n, mat, shininess, specular_form)
            for k in range(3):
                primary[k] += base[k]
                if scene.light_model.separate_specular:
                    secondary[k] += spec[k]
                else:
                    primary[k] += spec[k]
        out[face] = ([*primary, mat["diffuse"][3]], [*secondary, mpf(1)])
    return out


def reference_shade(scene: Scene, digits: int = 50, specular: str = "blinn") -> ReferenceShading:
    """Light every vertex of ``scene`` at ``digits`` significant digits (GL 2.1, 2.14.1).

    The scene's numbers are first rounded to float32 (as GL receives them) and then taken exactly.
    ``specular``: "blinn" (GL's half vector) or "phong" (the lecture's (R.V)^n).
    Raises SceneError if GL would reject the scene's values.
    """
    if specular not in ("blinn", "phong"):
        raise ValueError(f"specular = {specular!r}: must be 'blinn' or 'phong'")
    check_gl_ranges(scene)
    scene = float32_scene(scene)
    n = len(scene.vertices)
    faces = ("front", "back") if scene.light_model.two_side else ("front",)
    with mp.workdps(digits):
        pri = {f: np.empty((n, 4), dtype=object) for f in faces}
        sec = {f: np.empty((n, 4), dtype=object) for f in faces}
        undefined: dict[str, np.ndarray] = {}
        if not scene.lighting:
            for i in range(n):
                for f in faces:
                    pri[f][i] = [_m(x) for x in scene.vertices.color[i]]
                    sec[f][i] = [mpf(0), mpf(0), mpf(0), mpf(1)]
        else:
            mv = _matrix4(scene.modelview)
            upper = mv[0:3, 0:3]
            inverse = None if mp.det(upper) == 0 else mp.inverse(upper)
            lights = [_eye_light(light) for light in scene.enabled_lights]
            nan = mpf("nan")
            for i in range(n):
                try:
                    result = _shade_vertex(scene, i, inverse, mv, lights, faces, specular)
                except _Undefined as why:
                    undefined.setdefault(why.name, np.zeros(n, dtype=bool))[i] = True
                    for f in faces:
                        pri[f][i] = [nan] * 4
                        sec[f][i] = [nan] * 4
                    continue
                for f in faces:
                    pri[f][i], sec[f][i] = result[f]

        def face(f: str) -> ReferenceFace:
            clamp = np.frompyfunc(_clamp, 1, 1)
            pc = clamp(pri[f]) if n else pri[f]
            sc = clamp(sec[f]) if n else sec[f]
            return ReferenceFace(pc.astype(object), sc.astype(object), pri[f], sec[f])

        front = face("front")
        back = face("back") if "back" in faces else front
    return ReferenceShading(front, back, undefined, digits)


def reference_throughput(n_vertices: int = 64, n_lights: int = 8, digits: int = 50) -> float:
    """Measured vertex-lights per second of ``reference_shade`` on a full-featured scene.

    Every light is a positional, attenuated spot light with specular, local viewer, two-sided lighting and
    separate specular: the most work per vertex-light the equation has.
    """
    rng = np.random.default_rng(0)
    lights = tuple(
        Light(index=k, position=(float(rng.uniform(-3, 3)), float(rng.uniform(-3, 3)), 4.0, 1.0),
              diffuse=(0.5, 0.5, 0.5, 1.0), specular=(1.0, 1.0, 1.0, 1.0), ambient=(0.1, 0.1, 0.1, 1.0),
              spot_direction=(0.0, 0.0, -1.0), spot_cutoff=60.0, spot_exponent=4.0, linear_attenuation=0.1,
              quadratic_attenuation=0.01)
        for k in range(n_lights)
    )
    scene = Scene(
        lights=lights,
        light_model=LightModel(local_viewer=True, two_side=True, color_control="separate_specular"),
        material=Materials(Material(specular=(1.0, 1.0, 1.0, 1.0), shininess=32.0)),
        normalize=True,
        primitive="points",
    ).with_vertices(rng.uniform(-1, 1, (n_vertices, 3)), rng.normal(size=(n_vertices, 3)))
    start = time.perf_counter()
    reference_shade(scene, digits=digits)
    elapsed = time.perf_counter() - start
    return n_vertices * n_lights / elapsed
