"""GL's matrices: conversion between the 16 column-major numbers glLoadMatrixf takes and 4x4 numpy arrays
indexed m[row, col], and the rotations scenes are built from.

``matrix`` and ``column_major`` convert between the two forms (``column_major_float32`` also rounds each entry
to float32, as glLoadMatrixf receives it); ``rotation`` (about any axis, radians) and ``rotation_x`` (about x,
degrees) build 4x4 arrays. glTranslatef and gluPerspective, which build the lecture scenes, are
``oracle.examples.translation`` and ``oracle.examples.perspective``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from oracle.scene import Matrix


def matrix(m16: Sequence[float]) -> np.ndarray:
    """A 4x4 matrix (row-major indexing, m[row, col]) from GL's 16 column-major numbers."""
    return np.asarray(m16, dtype=np.float64).reshape(4, 4).T


def column_major(m: np.ndarray) -> Matrix:
    """A 4x4 matrix (m[row, col]) as GL's 16 column-major numbers, each a Python float of its float64 value."""
    return tuple(float(x) for x in np.asarray(m, dtype=np.float64).T.reshape(16))


def column_major_float32(m: np.ndarray) -> Matrix:
    """A 4x4 matrix (m[row, col]) as glLoadMatrixf's 16 column-major float32 values, as Python floats."""
    return tuple(float(np.float32(x)) for x in np.asarray(m, dtype=np.float64).T.reshape(16))


def rotation(axis: Sequence[float], angle: float) -> np.ndarray:
    """The 4x4 rotation by ``angle`` radians about ``axis`` (Rodrigues), as float64."""
    a = np.asarray(axis, dtype=np.float64)
    a = a / np.linalg.norm(a)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    r = np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * (k @ k)
    m = np.eye(4)
    m[:3, :3] = r
    return m


def rotation_x(degrees: float) -> np.ndarray:
    """The 4x4 rotation by ``degrees`` about the x axis, its entries exactly cos and sin (unlike ``rotation``,
    whose diagonal is 1 - (1 - cos))."""
    c, s = np.cos(np.radians(degrees)), np.sin(np.radians(degrees))
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1]], dtype=np.float64)
