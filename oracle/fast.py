"""The oracle's fast path: ``lighting.shade(scene, terms=False)`` for float64 and GL's half vector, compiled.

It computes what the general path (lighting.py) computes without an error model: each face's primary and
secondary colour, clamped and unclamped, and the per-vertex masks of undefined results. It does the same
operations in the same order, with the same stable formulas:

* ``(n.h)^s`` and the spot factor as ``exp(s * (log|n| + log1p(-|a - b|^2 / 2)))``;
* ``cos(cutoff)`` as ``sin(90 - cutoff)`` (once per light, in Python, exactly as lighting.py computes it);
* normals by the cofactor matrix, |n| = 1 exactly under GL_NORMALIZE, unit vectors as ``v / |v|`` per
  component (three divisions, not a multiplication by ``1 / |v|``, which rounds differently).

Structure: a numba kernel takes CHUNK vertices at a time and holds them structure-of-arrays in one scratch
vector that stays in cache; per light it runs a few branch-free loops over the chunk (selects, not branches;
the undefined-result kinds as integer bit masks) that LLVM vectorises (tests/test_fast_oracle.py checks for
``<4 x double>``). ``_kernel`` runs the chunks in parallel from PARALLEL_FROM vertices, its serial twin
``_kernel_serial`` below that; both call the same ``_chunk``. ``_exp`` and ``_log1p`` are fdlibm's, written out
branch-free (within 1 ulp), because a call to libm's scalar functions stops the vectorisation. log|n| (once
per vertex) is libm's, as in lighting.py: ``s log|n|`` multiplies its last bit by up to 128.

Skip rule: where a power cannot change a result (the spot power outside the cone; the specular power where
the term is gated off, ``n.VP < 0``, or scaled by 0, and ``|n| <= 1``) every lane still computes it, and 0
is used in its place.

Contract: colours agree with the general path within 4 ulp of max(|value|, 1) plus what one ulp of exp and
of log1p moves the general path's colour by (through a power s, one ulp of log1p is s ulps of the exponent),
and the undefined masks are identical. What the kernel does not cover it declines (``shade_fast``
returns None and ``shade`` takes the general path): an error model, the per-term breakdown, float32, the
Phong form, unlit scenes, numba missing, and scenes where some vertex lies exactly on a discontinuity (spot
margin 0, or n.VP = 0 with a non-zero specular term), whose flags and envelopes only the general path builds.
"""

from __future__ import annotations

import os
import types

import numpy as np

from oracle.geometry import cofactors3, eye_light, norm, unit
from oracle.matrices import matrix
from oracle.scene import Scene
from oracle.shading import FACES, GUARANTEED_RANGE, FaceShading, Shading, beyond_range, is_black, material_colors

try:  # numba is a dependency, but the oracle must still work (through the general path) without it
    import numba
except ImportError:  # then available() is False (tests/test_fast_oracle.py hides numba the same way)
    numba = None

# undefined-result kinds, one bit each in the kernel's per-vertex mask (the names of Shading.undefined)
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


if numba is not None:
    from llvmlite import ir as _ir
    from numba.extending import intrinsic as _intrinsic

    @_intrinsic
    def _bits(typingctx, x):
        """The float64's bit pattern as an int64 (a register bitcast, which vectorises)."""
        def codegen(context, builder, signature, args):
            return builder.bitcast(args[0], _ir.IntType(64))
        return numba.types.int64(numba.types.float64), codegen

    @_intrinsic
    def _from_bits(typingctx, x):
        """The float64 with this int64 bit pattern."""
        def codegen(context, builder, signature, args):
            return builder.bitcast(args[0], _ir.DoubleType())
        return numba.types.float64(numba.types.int64), codegen
else:  # never called without numba (available() is False); pure-Python stand-ins keep the module importable
    import struct

    def _bits(x: float) -> int:
        return struct.unpack("<q", struct.pack("<d", x))[0]

    def _from_bits(i: int) -> float:
        return struct.unpack("<d", struct.pack("<q", i))[0]


# exp and log1p written out (fdlibm's e_exp.c and s_log1p.c as musl has them, with selects for branches) so that
# LLVM can vectorise the loops that call them: a call to libm's scalar functions stops it
_SHIFT = 6755399441055744.0  # 1.5 * 2^52: x + _SHIFT rounds x to an integer, found in the low bits
_INV_LN2 = 1.44269504088896338700e+00
_LN2_HI, _LN2_LO = 6.93147180369123816490e-01, 1.90821492927058770002e-10
_P1, _P2, _P3 = 1.66666666666666019037e-01, -2.77777777770155933842e-03, 6.61375632143793436117e-05
_P4, _P5 = -1.65339022054652515390e-06, 4.13813679705723846039e-08
_LG1, _LG2, _LG3 = 6.666666666666735130e-01, 3.999999999940941908e-01, 2.857142874366239149e-01
_LG4, _LG5, _LG6 = 2.222219843214978396e-01, 1.818357216161805012e-01, 1.531383769920937332e-01
_LG7 = 1.479819860511658591e-01
_SHIFT_BITS = 0x4338000000000000


@_jit(inline="always")
def _exp(x):
    """e^x within 1 ulp (fdlibm), branch-free; NaN in, NaN out; 0 below -745.2, inf above 709.8."""
    x = -746.0 if x < -746.0 else x  # written so that NaN passes through
    x = 710.0 if x > 710.0 else x
    t = x * _INV_LN2 + _SHIFT
    k = _bits(t) - _SHIFT_BITS
    kd = t - _SHIFT
    hi = x - kd * _LN2_HI  # exact: _LN2_HI has 32 significant bits and |k| < 2^11
    lo = kd * _LN2_LO
    r = hi - lo
    rr = r * r
    c = r - rr * (_P1 + rr * (_P2 + rr * (_P3 + rr * (_P4 + rr * _P5))))
    y = 1.0 - ((lo - (r * c) / (2.0 - c)) - hi)
    k1 = k >> 1  # 2^k in two normal factors, so that subnormal results round once
    k2 = k - k1
    return (y * _from_bits((k1 + 1023) << 52)) * _from_bits((k2 + 1023) << 52)


@_jit(inline="always")
def _log_reduced(f, k, c):
    """log(2^k (1 + f)) + c for f in [sqrt(2)/2 - 1, sqrt(2) - 1] (fdlibm's polynomial in s = f / (2 + f))."""
    hfsq = 0.5 * f * f
    s = f / (2.0 + f)
    z = s * s
    w = z * z
    t1 = w * (_LG2 + w * (_LG4 + w * _LG6))
    t2 = z * (_LG1 + w * (_LG3 + w * (_LG5 + w * _LG7)))
    dk = _from_bits(k + _SHIFT_BITS) - _SHIFT  # float(k), vectorisably
    return s * (hfsq + (t2 + t1)) + (dk * _LN2_LO + c) - hfsq + f + dk * _LN2_HI


@_jit(inline="always")
def _log1p(x):
    """log(1 + x) within 1 ulp (fdlibm), branch-free; -inf at -1, NaN below, x itself for |x| < 2^-53."""
    u = 1.0 + x
    ui = _bits(u)
    hu = (ui >> 32) + (0x3ff00000 - 0x3fe6a09e)
    k = (hu >> 20) - 0x3ff
    c = (1.0 - (u - x)) if k >= 2 else (x - (u - 1.0))  # log(1+x) - log(u), to first order
    c = c / u if k < 54 else 0.0
    f = _from_bits((((hu & 0x000fffff) + 0x3fe6a09e) << 32) | (ui & 0xffffffff)) - 1.0  # u / 2^k - 1
    near_one = (x < 0.41421353816986084) & (x > -0.2928932188134524)  # 1 + x in [sqrt(2)/2, sqrt(2)): k = 0
    k = 0 if near_one else k
    c = 0.0 if near_one else c
    f = x if near_one else f
    y = _log_reduced(f, k, c)
    y = x if np.abs(x) < 2.0**-53 else y  # also 0, -0 and subnormals
    y = -np.inf if x == -1.0 else y
    y = np.nan if x < -1.0 else y
    return x if (x == np.inf or x != x) else y


@_jit(inline="always")
def _unit(x, y, z):
    """v / |v| component by component, and whether |v| is 0 (then the result is 0): geometry.unit."""
    length = np.sqrt(x * x + y * y + z * z)
    zero = length == 0.0
    return (0.0 if zero else x / length), (0.0 if zero else y / length), (0.0 if zero else z / length), zero
@_jit(inline="always")
def _clamp(x):
    return 0.0 if x < 0.0 else (1.0 if x > 1.0 else x)  # np.clip(x, 0, 1), NaN kept


@_jit(inline="always")
def _store(pu, pc, su, sc, i, S, P, Q, j, alpha):
    r0, r1, r2 = S[P * _STRIDE + j], S[(P + 1) * _STRIDE + j], S[(P + 2) * _STRIDE + j]
    q0, q1, q2 = S[Q * _STRIDE + j], S[(Q + 1) * _STRIDE + j], S[(Q + 2) * _STRIDE + j]
    pu[i, 0], pu[i, 1], pu[i, 2], pu[i, 3] = r0, r1, r2, alpha
    pc[i, 0], pc[i, 1], pc[i, 2], pc[i, 3] = _clamp(r0), _clamp(r1), _clamp(r2), _clamp(alpha)
    su[i, 0], su[i, 1], su[i, 2], su[i, 3] = q0, q1, q2, 1.0
    sc[i, 0], sc[i, 1], sc[i, 2], sc[i, 3] = _clamp(q0), _clamp(q1), _clamp(q2), 1.0


# the kernel works on chunks of CHUNK vertices held structure-of-arrays in one scratch vector, row r of a
# chunk at [r * _STRIDE, r * _STRIDE + CHUNK): per light, a few branch-free loops over the chunk that LLVM
# vectorises (4 float64 lanes with AVX2); the rows' constant offsets let it prove the rows apart
CHUNK = 256
(_VX, _VY, _VZ, _NX, _NY, _NZ, _UX, _UY, _UZ, _LEN, _LOGLEN, _EX, _EY, _EZ, _T0, _T1, _T2, _H0, _H1, _H2, _SCALE,
 _AMF, _DMF, _SMF, _AMB, _DMB, _SMB, _PF, _QF, _PB, _QB) = (*range(21), *range(21, 39, 3), *range(39, 51, 3))
_ROWS = 51
_STRIDE = CHUNK + 8  # row to row, in float64s: rows 2 KiB apart would share the L1 cache's sets
_P0, _O0 = _T0, _H1  # the inputs (position, normal) before the light rows are in use


@_jit(inline="always")
def _geometry_pass(S, B, mv, ct, normal_mode, normal_flip, normal_scale, local_viewer, any_specular):
    """Per vertex of the chunk: eye position, normal (geometry.eye_geometry), |n| and log|n|, eye vector."""
    m00, m01, m02, m03, m10, m11, m12, m13 = mv[0, 0], mv[0, 1], mv[0, 2], mv[0, 3], mv[1, 0], mv[1, 1], \
        mv[1, 2], mv[1, 3]
    m20, m21, m22, m23, m30, m31, m32, m33 = mv[2, 0], mv[2, 1], mv[2, 2], mv[2, 3], mv[3, 0], mv[3, 1], \
        mv[3, 2], mv[3, 3]
    c00, c01, c02, c10, c11, c12, c20, c21, c22 = ct[0, 0], ct[0, 1], ct[0, 2], ct[1, 0], ct[1, 1], ct[1, 2], \
        ct[2, 0], ct[2, 1], ct[2, 2]
    normalize = normal_mode == _NORMALIZE
    for j in range(CHUNK):
        p0, p1, p2, p3 = S[_P0 * _STRIDE + j], S[(_P0 + 1) * _STRIDE + j], S[(_P0 + 2) * _STRIDE + j], \
            S[(_P0 + 3) * _STRIDE + j]
        e0 = m00 * p0 + m01 * p1 + m02 * p2 + m03 * p3
        e1 = m10 * p0 + m11 * p1 + m12 * p2 + m13 * p3
        e2 = m20 * p0 + m21 * p1 + m22 * p2 + m23 * p3
        w = m30 * p0 + m31 * p1 + m32 * p2 + m33 * p3
        bits = _W_ZERO if w == 0.0 else 0
        w = 1.0 if w == 0.0 else w
        vx, vy, vz = e0 / w, e1 / w, e2 / w

        o0, o1, o2 = S[_O0 * _STRIDE + j], S[(_O0 + 1) * _STRIDE + j], S[(_O0 + 2) * _STRIDE + j]
        c0 = c00 * o0 + c01 * o1 + c02 * o2
        c1 = c10 * o0 + c11 * o1 + c12 * o2
        c2 = c20 * o0 + c21 * o1 + c22 * o2
        f0, f1, f2 = (-c0, -c1, -c2) if normal_flip else (c0, c1, c2)
        g0, g1, g2, _ = _unit(f0, f1, f2)
        if normal_mode == _SINGULAR:
            nx, ny, nz = c0 * 0.0, c1 * 0.0, c2 * 0.0
        elif normalize:
            nx, ny, nz = g0, g1, g2
        else:  # GL_RESCALE_NORMAL's factor, or 1 / det
            nx, ny, nz = c0 * normal_scale, c1 * normal_scale, c2 * normal_scale
        ux, uy, uz, zero_normal = _unit(nx, ny, nz)
        squared = c0 * c0 + c1 * c1 + c2 * c2
        if normalize:
            bits |= _ZERO_NORMAL if zero_normal else 0
            bits |= _BEYOND if (not zero_normal and (squared < 2.0**-64 or squared > 2.0**64)) else 0
        length = (0.0 if zero_normal else 1.0) if normalize else np.sqrt(nx * nx + ny * ny + nz * nz)
        ex, ey, ez, eye_at = _unit(-vx, -vy, -vz)
        if local_viewer:
            bits |= _EYE_AT if (any_specular and eye_at) else 0
        S[_VX * _STRIDE + j], S[_VY * _STRIDE + j], S[_VZ * _STRIDE + j] = vx, vy, vz
        S[_NX * _STRIDE + j], S[_NY * _STRIDE + j], S[_NZ * _STRIDE + j] = nx, ny, nz
        S[_UX * _STRIDE + j], S[_UY * _STRIDE + j], S[_UZ * _STRIDE + j] = ux, uy, uz
        S[_LEN * _STRIDE + j] = length
        S[_EX * _STRIDE + j] = ex if local_viewer else 0.0
        S[_EY * _STRIDE + j] = ey if local_viewer else 0.0
        S[_EZ * _STRIDE + j] = ez if local_viewer else 1.0
        B[j] = bits


@_jit(inline="always")
def _light_pass(S, B, directional, attenuated, spot, wants_half, needs_specular, l0, l1, l2, k0, k1, k2,
                d0, d1, d2, spot_exponent, cos_cutoff):
    """Per vertex of the chunk: the unit vector to the light, attenuation x spot factor, the half vector."""
    for j in range(CHUNK):
        bits = 0
        vx, vy, vz = S[_VX * _STRIDE + j], S[_VY * _STRIDE + j], S[_VZ * _STRIDE + j]
        q0, q1, q2 = l0 - vx, l1 - vy, l2 - vz
        u0, u1, u2, at_vertex = _unit(q0, q1, q2)
        q_squared = q0 * q0 + q1 * q1 + q2 * q2
        if not directional:
            bits |= _AT_VERTEX if at_vertex else 0
            bits |= _BEYOND if (q_squared > 0.0 and (q_squared < 2.0**-64 or q_squared > 2.0**64)) else 0
        t0, t1, t2 = (l0, l1, l2) if directional else (u0, u1, u2)
        denom = k0 + k1 * np.sqrt(q_squared) + k2 * q_squared
        with_att = attenuated and not directional
        if with_att:
            bits |= _BEYOND if np.abs(denom) < 1.0 / GUARANTEED_RANGE else 0
            bits |= _INF_ATT if denom == 0.0 else 0
        att = (0.0 if denom == 0.0 else 1.0 / denom) if with_att else 1.0
        g0, g1, g2 = t0 + d0, t1 + d1, t2 + d2
        delta = 0.5 * (g0 * g0 + g1 * g1 + g2 * g2)
        cos = 1.0 * (1.0 - delta)  # P_iV . s^ = 1 - |VP_i + s^|^2 / 2
        margin = cos - cos_cutoff
        powered = _exp(spot_exponent * (0.0 + _log1p(-delta)))
        inside = 1.0 if spot_exponent == 0.0 else (powered if (delta < 1.0 and cos > 0.0) else 0.0)
        factor = (inside if margin >= 0.0 else 0.0) if spot else 1.0
        if spot:
            bits |= _TIE if margin == 0.0 else 0
        ex, ey, ez = S[_EX * _STRIDE + j], S[_EY * _STRIDE + j], S[_EZ * _STRIDE + j]
        h0, h1, h2, zero_half = _unit(t0 + ex, t1 + ey, t2 + ez)
        if wants_half and needs_specular:
            bits |= _DEG_HALF if zero_half else 0
        S[_T0 * _STRIDE + j], S[_T1 * _STRIDE + j], S[_T2 * _STRIDE + j] = t0, t1, t2
        S[_H0 * _STRIDE + j] = h0 if wants_half else ex
        S[_H1 * _STRIDE + j] = h1 if wants_half else ey
        S[_H2 * _STRIDE + j] = h2 if wants_half else ez
        S[_SCALE * _STRIDE + j] = att * factor
        B[j] |= bits


@_jit(inline="always")
def _face_pass(S, B, AM, DM, SM, P, Q, sign, spec_black, shin, wants_half, separate, beyond_bit,
               la0, la1, la2, ld0, ld1, ld2, ls0, ls1, ls2):
    """One face's ambient, diffuse and specular terms of one light, added to the chunk's colour sums."""
    with_power = (shin > 0.0 and wants_half) or not spec_black
    for j in range(CHUNK):
        bits = 0
        sx, sy, sz = sign * S[_NX * _STRIDE + j], sign * S[_NY * _STRIDE + j], sign * S[_NZ * _STRIDE + j]
        t0, t1, t2 = S[_T0 * _STRIDE + j], S[_T1 * _STRIDE + j], S[_T2 * _STRIDE + j]
        h0, h1, h2 = S[_H0 * _STRIDE + j], S[_H1 * _STRIDE + j], S[_H2 * _STRIDE + j]
        scale, length = S[_SCALE * _STRIDE + j], S[_LEN * _STRIDE + j]
        ndotl = sx * t0 + sy * t1 + sz * t2
        gate = ndotl > 0.0
        dfac = ndotl if (ndotl >= 0.0 or ndotl != ndotl) else 0.0  # np.maximum(ndotl, 0.0), NaN kept
        b0 = S[AM * _STRIDE + j] * la0 + dfac * (S[DM * _STRIDE + j] * ld0)
        b1 = S[(AM + 1) * _STRIDE + j] * la1 + dfac * (S[(DM + 1) * _STRIDE + j] * ld1)
        b2 = S[(AM + 2) * _STRIDE + j] * la2 + dfac * (S[(DM + 2) * _STRIDE + j] * ld2)
        w0 = sign * S[_UX * _STRIDE + j] - h0
        w1 = sign * S[_UY * _STRIDE + j] - h1
        w2 = sign * S[_UZ * _STRIDE + j] - h2
        delta = 0.5 * (w0 * w0 + w1 * w1 + w2 * w2)
        cos = length * (1.0 - delta)
        value = _exp(shin * (S[_LOGLEN * _STRIDE + j] + _log1p(-delta)))
        # where it cannot matter (gated off, n.VP < 0, or scaled by 0, and |n| <= 1) it is 0, as in lighting.py
        needed = length > 1.0 or ndotl == 0.0 or (gate and scale != 0.0) or length != length
        powered = 1.0 if shin == 0.0 else (value if (needed and delta < 1.0 and cos > 0.0) else 0.0)
        powered = powered if with_power else 0.0
        bits |= beyond_bit if np.abs(powered) > GUARANTEED_RANGE else 0
        on0 = powered * (S[SM * _STRIDE + j] * ls0)
        on1 = powered * (S[(SM + 1) * _STRIDE + j] * ls1)
        on2 = powered * (S[(SM + 2) * _STRIDE + j] * ls2)
        if not spec_black:
            bits |= _TIE if (ndotl == 0.0 and (on0 != 0.0 or on1 != 0.0 or on2 != 0.0)) else 0
        lit = gate and not spec_black
        s0, s1, s2 = (on0, on1, on2) if lit else (0.0, 0.0, 0.0)
        p0, p1, p2 = S[P * _STRIDE + j], S[(P + 1) * _STRIDE + j], S[(P + 2) * _STRIDE + j]
        if separate:
            S[P * _STRIDE + j], S[(P + 1) * _STRIDE + j], S[(P + 2) * _STRIDE + j] = \
                p0 + scale * b0, p1 + scale * b1, p2 + scale * b2
            S[Q * _STRIDE + j] = S[Q * _STRIDE + j] + scale * s0
            S[(Q + 1) * _STRIDE + j] = S[(Q + 1) * _STRIDE + j] + scale * s1
            S[(Q + 2) * _STRIDE + j] = S[(Q + 2) * _STRIDE + j] + scale * s2
        else:
            S[P * _STRIDE + j], S[(P + 1) * _STRIDE + j], S[(P + 2) * _STRIDE + j] = \
                p0 + scale * (b0 + s0), p1 + scale * (b1 + s1), p2 + scale * (b2 + s2)
        B[j] |= bits


@_jit()
def _chunk(start, pos, nrm, mv, ct, normal_mode, normal_flip, normal_scale, local_viewer, lf, lv, em_f, am_f, dm_f,
           sm_f, al_f, em_b, am_b, dm_b, sm_b, al_b, shininess, two_faces, separate, any_specular,
           pu_f, pc_f, su_f, sc_f, pu_b, pc_b, su_b, sc_b, mask):
    """Vertices start to start + CHUNK (fewer at the end): one serial function that both kernels call."""
    n = pos.shape[0]
    n_lights = lf.shape[0]
    S = np.empty(_ROWS * _STRIDE)
    B = np.empty(CHUNK, dtype=np.int64)
    for j in range(CHUNK):  # the chunk's inputs as rows; the last chunk repeats the last vertex
        i = min(start + j, n - 1)
        for k in range(4):
            S[(_P0 + k) * _STRIDE + j] = pos[i, k]
        for k in range(3):
            S[(_O0 + k) * _STRIDE + j] = nrm[i, k]
        rf, af, df, sf = (0 if em_f.shape[0] == 1 else i), (0 if am_f.shape[0] == 1 else i), \
            (0 if dm_f.shape[0] == 1 else i), (0 if sm_f.shape[0] == 1 else i)
        rb, ab, db, sb = (0 if em_b.shape[0] == 1 else i), (0 if am_b.shape[0] == 1 else i), \
            (0 if dm_b.shape[0] == 1 else i), (0 if sm_b.shape[0] == 1 else i)
        for k in range(3):
            S[(_AMF + k) * _STRIDE + j], S[(_DMF + k) * _STRIDE + j] = am_f[af, k], dm_f[df, k]
            S[(_SMF + k) * _STRIDE + j], S[(_AMB + k) * _STRIDE + j] = sm_f[sf, k], am_b[ab, k]
            S[(_DMB + k) * _STRIDE + j], S[(_SMB + k) * _STRIDE + j] = dm_b[db, k], sm_b[sb, k]
            S[(_PF + k) * _STRIDE + j] = em_f[rf, k] + am_f[af, k] * lv[0, k]  # emission + a_cm * a_cs
            S[(_PB + k) * _STRIDE + j] = em_b[rb, k] + am_b[ab, k] * lv[0, k]
            S[(_QF + k) * _STRIDE + j] = 0.0
            S[(_QB + k) * _STRIDE + j] = 0.0
    _geometry_pass(S, B, mv, ct, normal_mode, normal_flip, normal_scale, local_viewer, any_specular)
    for j in range(CHUNK):  # libm's log, as lighting.py's: (n.h)^s = exp(s log|n| + ...) amplifies its last bit s-fold
        length = S[_LEN * _STRIDE + j]
        S[_LOGLEN * _STRIDE + j] = 0.0 if length == 1.0 else np.log(length)

    for l_ in range(n_lights):
        li = l_ + 1
        wants_half, needs_specular = lf[l_, 3] != 0, lf[l_, 4] != 0
        _light_pass(S, B, lf[l_, 0] != 0, lf[l_, 1] != 0, lf[l_, 2] != 0, wants_half, needs_specular,
                    lv[li, 0], lv[li, 1], lv[li, 2], lv[li, 3], lv[li, 4], lv[li, 5], lv[li, 6], lv[li, 7],
                    lv[li, 8], lv[li, 9], lv[li, 10])
        _face_pass(S, B, _AMF, _DMF, _SMF, _PF, _QF, 1.0, lf[l_, 5] != 0, shininess[0], wants_half, separate,
                   _BEYOND_FACE_BIT, lv[li, 11], lv[li, 12], lv[li, 13], lv[li, 14], lv[li, 15], lv[li, 16],
                   lv[li, 17], lv[li, 18], lv[li, 19])
        if two_faces:
            _face_pass(S, B, _AMB, _DMB, _SMB, _PB, _QB, -1.0, lf[l_, 6] != 0, shininess[1], wants_half,
                       separate, _BEYOND_FACE_BIT << 1, lv[li, 11], lv[li, 12], lv[li, 13], lv[li, 14],
                       lv[li, 15], lv[li, 16], lv[li, 17], lv[li, 18], lv[li, 19])

    for j in range(min(CHUNK, n - start)):
        i = start + j
        mask[i] = B[j]
        _store(pu_f, pc_f, su_f, sc_f, i, S, _PF, _QF, j, al_f[0 if al_f.shape[0] == 1 else i])
        if two_faces:
            _store(pu_b, pc_b, su_b, sc_b, i, S, _PB, _QB, j, al_b[0 if al_b.shape[0] == 1 else i])


def _kernel_py(pos, nrm, mv, ct, normal_mode, normal_flip, normal_scale, local_viewer, lf, lv,
            em_f, am_f, dm_f, sm_f, al_f, em_b, am_b, dm_b, sm_b, al_b, shininess, two_faces, separate,
            pri_u, pri_c, sec_u, sec_c, mask):
    """Every chunk of vertices: geometry (geometry.eye_geometry), then each light for one or both faces.

    ``lf[l]``: directional, attenuated, spot, wants_half, needs_specular, specular black (front, back).
    ``lv[0, :3]``: the light model's ambient; ``lv[l + 1]``: VP's light end (P/w, or the unit direction),
    k0 k1 k2, unit spot direction, spot exponent, cos(cutoff), ambient, diffuse, specular.
    Material colours are (1, 3) constants or (N, 3) per vertex (glColorMaterial).
    """
    n = pos.shape[0]
    n_lights = lf.shape[0]
    any_specular = False
    for l_ in range(n_lights):
        any_specular = any_specular or lf[l_, 4] != 0
    last = pri_u.shape[0] - 1  # the back face's outputs, or the front's again when one-sided
    pu_f, pc_f, su_f, sc_f = pri_u[0], pri_c[0], sec_u[0], sec_c[0]  # views made once: each costs refcounts
    pu_b, pc_b, su_b, sc_b = pri_u[last], pri_c[last], sec_u[last], sec_c[last]
    for c_ in _prange((n + CHUNK - 1) // CHUNK):
        _chunk(np.int64(c_) * CHUNK, pos, nrm, mv, ct, normal_mode, normal_flip, normal_scale, local_viewer, lf, lv,
               em_f, am_f, dm_f, sm_f, al_f, em_b, am_b, dm_b, sm_b, al_b, shininess, two_faces, separate,
               any_specular, pu_f, pc_f, su_f, sc_f, pu_b, pc_b, su_b, sc_b, mask)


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
    colors = [material_colors(scene, face, np.float64) for face in faces]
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
                or bool(beyond_range(el.position[:3]))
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
                or bool(beyond_range(el.spot_direction))
            f[2] = 1
            v[6:9] = [_scalar(x) for x in s_hat]
            v[9] = float(light.spot_exponent)
            v[10] = np.float64(np.sin(np.deg2rad(90.0 - float(light.spot_cutoff))))
        black = [is_black(c.specular * np.asarray(light.specular[:3])) for c in colors]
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
