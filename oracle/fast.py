"""The oracle's fast path: the same float64 equation as lighting.py, one compiled pass per vertex over all lights.

lighting.py evaluates the equation one light at a time over whole arrays, through tracked.py, keeping every
term: general, but each of its ~60 operations per vertex-light is a numpy call writing an (N,) temporary.
Here a numba kernel (one loop iteration per vertex, every intermediate in registers; ``parallel=True`` from
PARALLEL_FROM vertices, a serial twin below) does the same operations in the same order, with the same
stable formulas:

* ``(n.h)^s`` and the spot factor as ``exp(s * (log|n| + log1p(-|a - b|^2 / 2)))``;
* ``cos(cutoff)`` as ``sin(90 - cutoff)`` (computed once per light, in Python, exactly as lighting.py does);
* normals by the cofactor matrix, |n| = 1 exactly under GL_NORMALIZE, unit vectors as ``v / |v|`` per
  component (three divisions, not a multiplication by ``1 / |v|``, which rounds differently).

So results agree with lighting.py to the last bit except where numba's libm exp / log1p / log and numpy's
differ (an ulp or two; tests/test_fast_oracle.py checks both the agreement and the mpmath reference).
It skips what cannot change a result: the spot power outside the cone, and the specular power where the
term is gated off (``n.VP < 0``) or scaled by 0, and ``|n| <= 1`` (so the power cannot leave GL's range).

What it does not do, it declines (``shade_fast`` returns None and ``shade`` takes the general path): an
error model, the per-term breakdown, float32, the Phong form, unlit scenes, numba missing, and scenes where
some vertex lies exactly on a discontinuity (spot margin 0, or n.VP = 0 with a non-zero specular term), whose
flags and two-sided envelopes only the general path builds.
"""

from __future__ import annotations

import os
import types

import numpy as np

from oracle.geometry import cofactors3, eye_light, matrix, norm, unit
from oracle.lighting import (
    FACES,
    GUARANTEED_RANGE,
    FaceShading,
    Shading,
    _beyond_range,
    _is_black,
    _material_colors,
)
from oracle.scene import Scene

try:  # numba is a dependency, but the oracle must still work (through the general path) without it
    import numba
except ImportError:  # then available() is False (tests/test_fast_oracle.py hides numba the same way)
    numba = None

# undefined-result kinds, one bit each in the kernel's per-vertex mask (names as lighting.py's Shading.undefined)
UNDEFINED_BITS = ("vertex_eye_w_zero", "zero_normal", "beyond_float_range", "light_at_vertex",
                  "infinite_attenuation", "degenerate_half", "eye_at_vertex")
_W_ZERO, _ZERO_NORMAL, _BEYOND, _AT_VERTEX, _INF_ATT, _DEG_HALF, _EYE_AT = (1 << k for k in range(7))
_BEYOND_FACE_BIT = 1 << 7  # (n.h)^s beyond GL's range on the front face; the back face's is the next bit
_BEYOND_FACE = (_BEYOND_FACE_BIT, _BEYOND_FACE_BIT << 1)
_TIE = 1 << 9  # a vertex exactly on a discontinuity: the general path must flag it

# normal transform modes (lighting.py / geometry.eye_geometry)
_SINGULAR, _NORMALIZE, _SCALED = 0, 1, 2


def _jit(**options: object):
    """numba.njit with the kernel's options (compiled on first call, cached on disk), or nothing without numba."""
    if numba is None:
        return lambda fn: fn
    return numba.njit(cache=True, fastmath=False, error_model="numpy", nogil=True, **options)


_prange = range if numba is None else numba.prange


@_jit(inline="always")
def _unit(x, y, z):
    """v / |v| component by component, and whether |v| is 0 (then the result is 0): geometry.unit."""
    length = np.sqrt(x * x + y * y + z * z)
    if length == 0.0:
        return 0.0, 0.0, 0.0, True
    return x / length, y / length, z / length, False


def _kernel_py(pos, nrm, mv, ct, normal_mode, normal_flip, normal_scale, local_viewer, lf, lv,
            em_f, am_f, dm_f, sm_f, al_f, em_b, am_b, dm_b, sm_b, al_b, shininess, two_faces, separate,
            pri_u, pri_c, sec_u, sec_c, mask):
    """Every vertex: geometry (geometry.eye_geometry), then each light for one or both faces (lighting.shade).

    ``lf[l]``: directional, attenuated, spot, wants_half, needs_specular, specular black (front, back).
    ``lv[0, :3]``: the light model's ambient; ``lv[l + 1]``: VP's light end (P/w, or the unit direction),
    k0 k1 k2, unit spot direction, spot exponent, cos(cutoff), ambient, diffuse, specular.
    Material colours are (1, 3) constants or (N, 3) per vertex (glColorMaterial).
    """
    n = pos.shape[0]
    n_lights = lf.shape[0]
    for i_ in _prange(n):
        i = np.int64(i_)  # prange's index may be unsigned: keep "i or 0" row choices integer
        bits = 0
        p0, p1, p2, p3 = pos[i, 0], pos[i, 1], pos[i, 2], pos[i, 3]
        e0 = mv[0, 0] * p0 + mv[0, 1] * p1 + mv[0, 2] * p2 + mv[0, 3] * p3
        e1 = mv[1, 0] * p0 + mv[1, 1] * p1 + mv[1, 2] * p2 + mv[1, 3] * p3
        e2 = mv[2, 0] * p0 + mv[2, 1] * p1 + mv[2, 2] * p2 + mv[2, 3] * p3
        w = mv[3, 0] * p0 + mv[3, 1] * p1 + mv[3, 2] * p2 + mv[3, 3] * p3
        if w == 0.0:
            bits |= _W_ZERO
            w = 1.0
        vx, vy, vz = e0 / w, e1 / w, e2 / w

        o0, o1, o2 = nrm[i, 0], nrm[i, 1], nrm[i, 2]
        c0 = ct[0, 0] * o0 + ct[0, 1] * o1 + ct[0, 2] * o2
        c1 = ct[1, 0] * o0 + ct[1, 1] * o1 + ct[1, 2] * o2
        c2 = ct[2, 0] * o0 + ct[2, 1] * o1 + ct[2, 2] * o2
        if normal_mode == _SINGULAR:
            nx, ny, nz = c0 * 0.0, c1 * 0.0, c2 * 0.0
        elif normal_mode == _NORMALIZE:
            if normal_flip:
                nx, ny, nz, _ = _unit(-c0, -c1, -c2)
            else:
                nx, ny, nz, _ = _unit(c0, c1, c2)
        else:  # GL_RESCALE_NORMAL's factor, or 1 / det
            nx, ny, nz = c0 * normal_scale, c1 * normal_scale, c2 * normal_scale
        ux, uy, uz, zero_normal = _unit(nx, ny, nz)
        if normal_mode == _NORMALIZE:
            if zero_normal:
                bits |= _ZERO_NORMAL
                length = 0.0
            else:
                squared = c0 * c0 + c1 * c1 + c2 * c2
                if squared < 2.0**-64 or squared > 2.0**64:
                    bits |= _BEYOND
                length = 1.0  # exactly, under GL_NORMALIZE
        else:
            length = np.sqrt(nx * nx + ny * ny + nz * nz)
        log_length = np.log(length) if length != 1.0 else 0.0

        if local_viewer:
            ex, ey, ez, eye_at = _unit(-vx, -vy, -vz)
        else:
            ex, ey, ez, eye_at = 0.0, 0.0, 1.0, False

        rf, af, df, sf = (0 if em_f.shape[0] == 1 else i), (0 if am_f.shape[0] == 1 else i), \
            (0 if dm_f.shape[0] == 1 else i), (0 if sm_f.shape[0] == 1 else i)
        rb, ab, db, sb = (0 if em_b.shape[0] == 1 else i), (0 if am_b.shape[0] == 1 else i), \
            (0 if dm_b.shape[0] == 1 else i), (0 if sm_b.shape[0] == 1 else i)
        # emission + a_cm * a_cs
        pf0 = em_f[rf, 0] + am_f[af, 0] * lv[0, 0]
        pf1 = em_f[rf, 1] + am_f[af, 1] * lv[0, 1]
        pf2 = em_f[rf, 2] + am_f[af, 2] * lv[0, 2]
        pb0 = em_b[rb, 0] + am_b[ab, 0] * lv[0, 0]
        pb1 = em_b[rb, 1] + am_b[ab, 1] * lv[0, 1]
        pb2 = em_b[rb, 2] + am_b[ab, 2] * lv[0, 2]
        qf0, qf1, qf2, qb0, qb1, qb2 = 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
        amf0, amf1, amf2 = am_f[af, 0], am_f[af, 1], am_f[af, 2]
        dmf0, dmf1, dmf2 = dm_f[df, 0], dm_f[df, 1], dm_f[df, 2]
        smf0, smf1, smf2 = sm_f[sf, 0], sm_f[sf, 1], sm_f[sf, 2]
        amb0, amb1, amb2 = am_b[ab, 0], am_b[ab, 1], am_b[ab, 2]
        dmb0, dmb1, dmb2 = dm_b[db, 0], dm_b[db, 1], dm_b[db, 2]
        smb0, smb1, smb2 = sm_b[sb, 0], sm_b[sb, 1], sm_b[sb, 2]

        for l_ in range(n_lights):
            li = l_ + 1
            wants_half, needs_specular = lf[l_, 3] != 0, lf[l_, 4] != 0
            if lf[l_, 0] != 0:  # directional
                t0, t1, t2 = lv[li, 0], lv[li, 1], lv[li, 2]
                att = 1.0
            else:
                q0, q1, q2 = lv[li, 0] - vx, lv[li, 1] - vy, lv[li, 2] - vz
                t0, t1, t2, at_vertex = _unit(q0, q1, q2)
                if at_vertex:
                    bits |= _AT_VERTEX
                q_squared = q0 * q0 + q1 * q1 + q2 * q2
                if q_squared > 0.0 and (q_squared < 2.0**-64 or q_squared > 2.0**64):
                    bits |= _BEYOND
                att = 1.0
                if lf[l_, 1] != 0:
                    d2 = q0 * q0 + q1 * q1 + q2 * q2
                    denom = lv[li, 3] + lv[li, 4] * np.sqrt(d2) + lv[li, 5] * d2
                    if np.abs(denom) < 1.0 / GUARANTEED_RANGE:
                        bits |= _BEYOND
                    if denom == 0.0:
                        bits |= _INF_ATT
                        att = 0.0
                    else:
                        att = 1.0 / denom
            spot = 1.0
            if lf[l_, 2] != 0:
                g0, g1, g2 = t0 + lv[li, 6], t1 + lv[li, 7], t2 + lv[li, 8]
                delta = 0.5 * (g0 * g0 + g1 * g1 + g2 * g2)
                cos = 1.0 * (1.0 - delta)  # P_iV . s^ = 1 - |VP_i + s^|^2 / 2
                margin = cos - lv[li, 10]
                if margin == 0.0:
                    bits |= _TIE
                spot = 0.0
                if margin >= 0.0:  # the power only inside the cone
                    if lv[li, 9] == 0.0:
                        spot = 1.0
                    elif delta < 1.0 and cos > 0.0:
                        spot = np.exp(lv[li, 9] * (0.0 + np.log1p(-delta)))
            if wants_half:
                h0, h1, h2, zero_half = _unit(t0 + ex, t1 + ey, t2 + ez)
                if zero_half and needs_specular:
                    bits |= _DEG_HALF
            else:
                h0, h1, h2 = ex, ey, ez
            if needs_specular and eye_at:
                bits |= _EYE_AT
            scale = att * spot

            for face in range(2 if two_faces else 1):  # lighting._light_face, once per face
                if face == 0:
                    sign, spec_black, shin = 1.0, lf[l_, 5] != 0, shininess[0]
                    am0, am1, am2, dm0, dm1, dm2, sm0, sm1, sm2 = amf0, amf1, amf2, dmf0, dmf1, dmf2, smf0, smf1, smf2
                else:
                    sign, spec_black, shin = -1.0, lf[l_, 6] != 0, shininess[1]
                    am0, am1, am2, dm0, dm1, dm2, sm0, sm1, sm2 = amb0, amb1, amb2, dmb0, dmb1, dmb2, smb0, smb1, smb2
                sx, sy, sz = sign * nx, sign * ny, sign * nz
                ndotl = sx * t0 + sy * t1 + sz * t2
                gate = ndotl > 0.0
                dfac = ndotl if (ndotl >= 0.0 or ndotl != ndotl) else 0.0  # np.maximum(ndotl, 0.0), NaN kept
                b0 = am0 * lv[li, 11] + dfac * (dm0 * lv[li, 14])
                b1 = am1 * lv[li, 12] + dfac * (dm1 * lv[li, 15])
                b2 = am2 * lv[li, 13] + dfac * (dm2 * lv[li, 16])
                s0, s1, s2 = 0.0, 0.0, 0.0
                if (shin > 0.0 and wants_half) or not spec_black:
                    powered = 0.0
                    if shin == 0.0:
                        powered = 1.0  # 0^0 = 1
                    # skipped where it cannot matter: gated off (n.VP < 0) or scaled by 0, and |n| <= 1
                    elif length > 1.0 or ndotl == 0.0 or (gate and scale != 0.0) or length != length:
                        w0, w1, w2 = sign * ux - h0, sign * uy - h1, sign * uz - h2
                        delta = 0.5 * (w0 * w0 + w1 * w1 + w2 * w2)
                        cos = length * (1.0 - delta)
                        if delta < 1.0 and cos > 0.0:
                            powered = np.exp(shin * (log_length + np.log1p(-delta)))
                    if np.abs(powered) > GUARANTEED_RANGE:
                        bits |= _BEYOND_FACE_BIT << face
                    if not spec_black:
                        on0 = powered * (sm0 * lv[li, 17])
                        on1 = powered * (sm1 * lv[li, 18])
                        on2 = powered * (sm2 * lv[li, 19])
                        if ndotl == 0.0 and (on0 != 0.0 or on1 != 0.0 or on2 != 0.0):
                            bits |= _TIE
                        if gate:
                            s0, s1, s2 = on0, on1, on2
                if face == 0:
                    if separate:
                        pf0, pf1, pf2 = pf0 + scale * b0, pf1 + scale * b1, pf2 + scale * b2
                        qf0, qf1, qf2 = qf0 + scale * s0, qf1 + scale * s1, qf2 + scale * s2
                    else:
                        pf0, pf1, pf2 = pf0 + scale * (b0 + s0), pf1 + scale * (b1 + s1), pf2 + scale * (b2 + s2)
                elif separate:
                    pb0, pb1, pb2 = pb0 + scale * b0, pb1 + scale * b1, pb2 + scale * b2
                    qb0, qb1, qb2 = qb0 + scale * s0, qb1 + scale * s1, qb2 + scale * s2
                else:
                    pb0, pb1, pb2 = pb0 + scale * (b0 + s0), pb1 + scale * (b1 + s1), pb2 + scale * (b2 + s2)

        mask[i] = bits
        _store(pri_u[0], pri_c[0], sec_u[0], sec_c[0], i, pf0, pf1, pf2, al_f[0 if al_f.shape[0] == 1 else i],
               qf0, qf1, qf2)
        if two_faces:
            _store(pri_u[1], pri_c[1], sec_u[1], sec_c[1], i, pb0, pb1, pb2,
                   al_b[0 if al_b.shape[0] == 1 else i], qb0, qb1, qb2)


def _twin(fn, name: str):
    """A copy of ``fn`` under another name, so numba compiles and caches it separately."""
    twin = types.FunctionType(fn.__code__, fn.__globals__, name, fn.__defaults__, fn.__closure__)
    twin.__qualname__ = name
    return twin


# threads pay off from a few thousand vertices; below that waking them costs more than the work (under load,
# milliseconds per call), and the suite's scenes have a handful of vertices
PARALLEL_FROM = 4096
_kernel = _jit(parallel=True)(_kernel_py)
_kernel_serial = _jit()(_twin(_kernel_py, "_kernel_serial"))


@_jit(inline="always")
def _clamp(x):
    return 0.0 if x < 0.0 else (1.0 if x > 1.0 else x)  # np.clip(x, 0, 1), NaN kept


@_jit(inline="always")
def _store(pu, pc, su, sc, i, r0, r1, r2, alpha, q0, q1, q2):
    pu[i, 0], pu[i, 1], pu[i, 2], pu[i, 3] = r0, r1, r2, alpha
    pc[i, 0], pc[i, 1], pc[i, 2], pc[i, 3] = _clamp(r0), _clamp(r1), _clamp(r2), _clamp(alpha)
    su[i, 0], su[i, 1], su[i, 2], su[i, 3] = q0, q1, q2, 1.0
    sc[i, 0], sc[i, 1], sc[i, 2], sc[i, 3] = _clamp(q0), _clamp(q1), _clamp(q2), 1.0


def available() -> bool:
    return numba is not None and os.environ.get("LITMUS_ORACLE_FAST", "1") != "0"


def _scalar(x: object) -> float:
    return float(np.asarray(x))


def _normal_transform(scene: Scene) -> tuple[np.ndarray, int, bool, float, bool]:
    """The cofactor matrix and how eye_geometry scales the cofactor normal (same numpy scalar arithmetic)."""
    mv = matrix(scene.modelview)
    c = cofactors3(mv)
    det = float(mv[0, :3] @ c[0, :])
    ct = np.array([[np.float64(c[r, k]) for k in range(3)] for r in range(3)])
    if det == 0.0:
        return ct, _SINGULAR, False, 0.0, True
    if scene.normalize:
        return ct, _NORMALIZE, not det > 0, 0.0, False
    if scene.rescale_normal:
        col = float(np.sign(det)) / norm((ct[0, 2], ct[1, 2], ct[2, 2]))
        return ct, _SCALED, False, _scalar(col), False
    a = [np.float64(mv[0, k]) for k in range(3)]
    inv_det = 1.0 / (a[0] * ct[0, 0] + a[1] * ct[0, 1] + a[2] * ct[0, 2])
    return ct, _SCALED, False, _scalar(inv_det), False


def _alpha(x: np.ndarray) -> np.ndarray:
    """() constant or (N,) per-vertex alpha as a C-contiguous (1 or N,) array."""
    return np.ascontiguousarray(np.atleast_1d(np.asarray(x, dtype=np.float64)))


def _row(x: np.ndarray) -> np.ndarray:
    """(3,) constant or (N, 3) per-vertex colour as a C-contiguous (1 or N, 3) array."""
    return np.ascontiguousarray(np.atleast_2d(np.asarray(x, dtype=np.float64)))


def shade_fast(scene: Scene) -> Shading | None:
    """``lighting.shade(scene)`` (float64, GL's half vector, no error model) through the compiled kernel.

    ``scene`` is already range-checked, float32-rounded and lit (``shade`` does that). Returns None where the
    general path must answer: numba missing, or a vertex exactly on a discontinuity.
    """
    if not available():
        return None
    n = len(scene.vertices)
    lights = scene.enabled_lights
    two_side = scene.light_model.two_side
    faces = FACES if two_side else ("front",)
    colors = [_material_colors(scene, face, np.float64) for face in faces]
    ct, normal_mode, normal_flip, normal_scale, singular = _normal_transform(scene)
    constant_undefined: dict[str, bool] = {"singular_modelview": singular}

    light_f = np.zeros((len(lights), 7), dtype=np.int8)
    light_v = np.zeros((len(lights) + 1, 20))
    light_v[0, :3] = scene.light_model.ambient[:3]
    for li, light in enumerate(lights):
        f, v = light_f[li], light_v[li + 1]
        el = eye_light(light, None, np.float64)
        if el.directional:
            to_light, zero = unit(tuple(el.position[:3]))
            constant_undefined["beyond_float_range"] = constant_undefined.get("beyond_float_range", False) \
                or bool(_beyond_range(el.position[:3]))
            f[0] = 1
            v[:3] = [_scalar(x) for x in to_light]
            constant_undefined["zero_light_direction"] = constant_undefined.get("zero_light_direction", False) \
                or bool(zero)
        else:
            w = el.position[3]
            v[:3] = [_scalar(el.position[k] / w) for k in range(3)]
            if light.attenuation != (1.0, 0.0, 0.0):
                f[1] = 1
                v[3:6] = [np.float64(k) for k in light.attenuation]
        if light.is_spot:
            s_hat, zero_dir = unit(tuple(el.spot_direction))
            constant_undefined["zero_spot_direction"] = constant_undefined.get("zero_spot_direction", False) \
                or bool(zero_dir)
            constant_undefined["beyond_float_range"] = constant_undefined.get("beyond_float_range", False) \
                or bool(_beyond_range(el.spot_direction))
            f[2] = 1
            v[6:9] = [_scalar(x) for x in s_hat]
            v[9] = float(light.spot_exponent)
            v[10] = np.float64(np.sin(np.deg2rad(90.0 - float(light.spot_cutoff))))
        black = [_is_black(c.specular * np.asarray(light.specular[:3])) for c in colors]
        needs_specular = not all(black)
        f[3] = needs_specular or any(c.shininess > 0.0 for c in colors)
        f[4] = needs_specular
        f[5:5 + len(black)] = black
        v[11:14], v[14:17], v[17:20] = light.ambient[:3], light.diffuse[:3], light.specular[:3]

    front, back = colors[0], colors[-1]
    pri_u, pri_c, sec_u, sec_c = (np.empty((len(faces), n, 4)) for _ in range(4))
    mask = np.empty(n, dtype=np.int32)
    v = scene.vertices
    kernel = _kernel if n >= PARALLEL_FROM else _kernel_serial
    kernel(np.ascontiguousarray(v.position), np.ascontiguousarray(v.normal), matrix(scene.modelview), ct,
           normal_mode, normal_flip, normal_scale, scene.light_model.local_viewer, light_f, light_v,
           _row(front.emission), _row(front.ambient), _row(front.diffuse), _row(front.specular),
           _alpha(front.alpha), _row(back.emission), _row(back.ambient), _row(back.diffuse), _row(back.specular),
           _alpha(back.alpha), np.array([front.shininess, back.shininess]), two_side,
           scene.light_model.separate_specular, pri_u, pri_c, sec_u, sec_c, mask)
    if np.any(mask & _TIE):
        return None

    undefined: dict[str, np.ndarray] = {}
    for k, name in enumerate(UNDEFINED_BITS):
        hit = (mask & (1 << k)) != 0
        if name == "beyond_float_range":
            shared_beyond = hit
            hit = hit | ((mask & (_BEYOND_FACE[0] | _BEYOND_FACE[1])) != 0)
        if hit.any():
            undefined[name] = hit
    for name, on in constant_undefined.items():
        if on:
            undefined[name] = np.ones(n, dtype=bool)
            if name == "beyond_float_range":
                shared_beyond = undefined[name]
    shared = np.zeros(n, dtype=bool)
    for name, m in undefined.items():
        if name != "beyond_float_range":
            shared |= m
    shared |= shared_beyond

    zeros = np.zeros((n, 4))
    for a in (zeros, pri_u, pri_c, sec_u, sec_c):
        a.setflags(write=False)
    shaded = []
    for k in range(len(faces)):
        undefined_face = shared | ((mask & _BEYOND_FACE[k]) != 0)
        pc, sc = pri_c[k], sec_c[k]
        if undefined_face.any():
            lo_p, hi_p, lo_s, hi_s = pc.copy(), pc.copy(), sc.copy(), sc.copy()
            for lo, hi in ((lo_p, hi_p), (lo_s, hi_s)):
                lo[undefined_face, :3] = 0.0  # the spec leaves these undefined: anything in [0, 1]
                hi[undefined_face, :3] = 1.0
                lo.setflags(write=False)
                hi.setflags(write=False)
        else:
            lo_p = hi_p = pc
            lo_s = hi_s = sc
        shaded.append(FaceShading(primary=pc, secondary=sc, primary_unclamped=pri_u[k],
                                  secondary_unclamped=sec_u[k], primary_error=zeros, secondary_error=zeros,
                                  primary_lo=lo_p, primary_hi=hi_p, secondary_lo=lo_s, secondary_hi=hi_s,
                                  terms=None))
    no_flags = np.zeros(n, dtype=bool)
    return Shading(shaded[0], shaded[-1], tuple(li.index for li in lights),
                   {"spot_edge": no_flags, "specular_gate": no_flags.copy()}, undefined)
