"""The matrices of GL 2.1 section 2.11.2 as float64 4x4 arrays (m[row, col]), and the matrix stacks.

Each builder returns the matrix the spec gives for its command; the caller multiplies the current matrix by
it on the right (C' = C M). A matrix the spec leaves undefined (glRotate about a zero axis, which cannot be
normalised) is all NaN, so that everything computed from it is NaN too and the draws and queries that read
it are marked undefined rather than given a made-up value.
"""

from __future__ import annotations

import math

import numpy as np

UNDEFINED = np.full((4, 4), np.nan)
UNDEFINED.setflags(write=False)


def translate(x: float, y: float, z: float) -> np.ndarray:
    """glTranslate: the identity with (x, y, z) in the last column."""
    m = np.eye(4)
    m[:3, 3] = (x, y, z)
    return m


def scale(x: float, y: float, z: float) -> np.ndarray:
    """glScale: diag(x, y, z, 1)."""
    return np.diag([x, y, z, 1.0])


def rotate(angle_degrees: float, x: float, y: float, z: float) -> np.ndarray:
    """glRotate: rotation by ``angle_degrees`` about (x, y, z), which the spec normalises first (2.11.2).

    A zero axis cannot be normalised: the result is undefined (UNDEFINED). Mesa (m_matrix.c
    _math_matrix_rotate) leaves the matrix unchanged for a zero axis, and also for any axis off the
    coordinate axes shorter than 1e-4, which the spec rotates about like any other.
    """
    length = math.sqrt(x * x + y * y + z * z)
    if not length > 0.0 or not math.isfinite(length):
        return UNDEFINED.copy()
    u = np.array([x, y, z]) / length
    theta = math.radians(angle_degrees)
    c, s = math.cos(theta), math.sin(theta)
    k = np.array([[0.0, -u[2], u[1]], [u[2], 0.0, -u[0]], [-u[1], u[0], 0.0]])
    m = np.eye(4)
    # R = u u^T (1 - c) + I c + [u]x s, the matrix 2.11.2 displays
    m[:3, :3] = np.outer(u, u) * (1.0 - c) + np.eye(3) * c + k * s
    return m


def frustum_problem(left: float, right: float, bottom: float, top: float, near: float, far: float) -> str | None:
    """Why glFrustum's arguments are GL_INVALID_VALUE (2.11.2), or None."""
    if near <= 0.0 or far <= 0.0:
        return "n and f must be positive"
    if left == right or bottom == top or near == far:
        return "l = r, b = t or n = f"
    return None


def frustum(left: float, right: float, bottom: float, top: float, near: float, far: float) -> np.ndarray:
    """glFrustum's perspective matrix (2.11.2)."""
    m = np.zeros((4, 4))
    m[0, 0] = 2.0 * near / (right - left)
    m[0, 2] = (right + left) / (right - left)
    m[1, 1] = 2.0 * near / (top - bottom)
    m[1, 2] = (top + bottom) / (top - bottom)
    m[2, 2] = -(far + near) / (far - near)
    m[2, 3] = -2.0 * far * near / (far - near)
    m[3, 2] = -1.0
    return m


def ortho_problem(left: float, right: float, bottom: float, top: float, near: float, far: float) -> str | None:
    """Why glOrtho's arguments are GL_INVALID_VALUE (2.11.2), or None."""
    if left == right or bottom == top or near == far:
        return "l = r, b = t or n = f"
    return None


def ortho(left: float, right: float, bottom: float, top: float, near: float, far: float) -> np.ndarray:
    """glOrtho's parallel projection (2.11.2)."""
    m = np.eye(4)
    m[0, 0] = 2.0 / (right - left)
    m[1, 1] = 2.0 / (top - bottom)
    m[2, 2] = -2.0 / (far - near)
    m[:3, 3] = (-(right + left) / (right - left), -(top + bottom) / (top - bottom), -(far + near) / (far - near))
    return m


class MatrixStack:
    """One of the matrix stacks (2.11.2): the top is the current matrix; depth starts at 1."""

    def __init__(self, max_depth: int):
        self.max_depth = max_depth
        self.entries: list[np.ndarray] = [np.eye(4)]

    @property
    def top(self) -> np.ndarray:
        return self.entries[-1]

    @property
    def depth(self) -> int:
        return len(self.entries)

    def load(self, m: np.ndarray) -> None:
        self.entries[-1] = np.array(m, dtype=np.float64)

    def multiply(self, m: np.ndarray) -> None:
        """C' = C M: the new matrix is applied to vertices before the current one."""
        self.entries[-1] = self.entries[-1] @ m

    def push(self) -> bool:
        """Duplicate the top; False (GL_STACK_OVERFLOW, nothing changed) when the stack is full."""
        if self.depth >= self.max_depth:
            return False
        self.entries.append(self.top.copy())
        return True

    def pop(self) -> bool:
        """Drop the top; False (GL_STACK_UNDERFLOW, nothing changed) at depth 1."""
        if self.depth <= 1:
            return False
        self.entries.pop()
        return True
