"""Arrays that carry a bound on their own error through the lighting equation (running error analysis).

The oracle's lighting code is written once against the small set of functions below. Given plain numpy
arrays they are plain numpy (the fast path). Given ``Tracked`` values, every operation also propagates an
absolute error bound: the inputs' errors through the operation's sensitivity, plus ``u * |result|`` for the
rounding of the operation itself (``libm_factor * u`` for transcendental functions).

With ``u = 1e-5`` this is GL's own promise (spec 2.1.1: "about 1 part in 10^5" per operation), so the bound
is the tolerance an implementation deserves for exactly this scene and vertex. With ``u = 2**-53`` it is the
float64 oracle's bound on its own rounding, which the mpmath reference checks.

Elementary functions are propagated by evaluating them at both ends of the input interval (they are all
monotone on the domains used), so the bound stays valid where a first-order derivative would not
(``x**0``, ``sqrt`` near 0, ``x**128`` near 1).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np


@dataclass(frozen=True)
class ErrorModel:
    """Relative error allowed per arithmetic operation (``u``) and per elementary function (``libm * u``)."""

    u: float
    libm: float = 2.0
    name: str = ""


class Tracked:
    """A value array ``v`` and a non-negative array ``e`` bounding the absolute error of ``v``."""

    __slots__ = ("e", "model", "v")
    __array_priority__ = 100  # make ndarray (op) Tracked use Tracked's reflected operators

    def __init__(self, v: Any, e: Any, model: ErrorModel):
        self.v = np.asarray(v)
        self.e = np.asarray(e)
        self.model = model

    # --- construction helpers -------------------------------------------------------------------------
    def _new(self, v: np.ndarray, e: np.ndarray, libm: bool = False) -> Tracked:
        u = self.model.u * (self.model.libm if libm else 1.0)
        # inf * 0 in a propagation step means "no bound", never "no error": fmin turns NaN into inf and
        # leaves every other (non-negative) bound as it is, in one ufunc call
        return Tracked(v, np.fmin(e + u * np.abs(v), np.inf), self.model)

    @staticmethod
    def _split(x: Any) -> tuple[Any, Any]:
        if isinstance(x, Tracked):
            return x.v, x.e
        return x, 0.0

    # --- arithmetic ------------------------------------------------------------------------------------
    def __add__(self, other: Any) -> Tracked:
        ov, oe = self._split(other)
        return self._new(self.v + ov, self.e + oe)

    __radd__ = __add__

    def __sub__(self, other: Any) -> Tracked:
        ov, oe = self._split(other)
        return self._new(self.v - ov, self.e + oe)

    def __rsub__(self, other: Any) -> Tracked:
        ov, oe = self._split(other)
        return self._new(ov - self.v, self.e + oe)

    def __neg__(self) -> Tracked:
        return Tracked(-self.v, self.e, self.model)

    def __mul__(self, other: Any) -> Tracked:
        ov, oe = self._split(other)
        with np.errstate(invalid="ignore", over="ignore"):  # inf * 0 becomes "no bound" in _new
            e = np.abs(self.v) * oe + np.abs(ov) * self.e + self.e * oe
        return self._new(self.v * ov, e)

    __rmul__ = __mul__

    def __truediv__(self, other: Any) -> Tracked:
        ov, oe = self._split(other)
        with np.errstate(divide="ignore", invalid="ignore"):
            r = self.v / ov
            denom = np.abs(ov) - oe
            e = np.where(denom > 0, (self.e + np.abs(r) * oe) / np.where(denom > 0, denom, 1.0), np.inf)
        return self._new(r, e)

    def __rtruediv__(self, other: Any) -> Tracked:
        ov, oe = self._split(other)
        return Tracked(ov, oe, self.model) / self

    def __getitem__(self, key: Any) -> Tracked:
        return Tracked(self.v[key], np.broadcast_to(self.e, self.v.shape)[key], self.model)

    @property
    def shape(self) -> tuple[int, ...]:
        return self.v.shape

    def __repr__(self) -> str:
        return f"Tracked(v={self.v!r}, e={self.e!r})"


Value = np.ndarray | Tracked | float


def value(x: Value) -> np.ndarray:
    """The computed value, whether tracked or not."""
    return x.v if isinstance(x, Tracked) else np.asarray(x)


def error(x: Value) -> np.ndarray:
    """The error bound (zero for untracked values)."""
    if isinstance(x, Tracked):
        return x.e if x.e.shape == x.v.shape else np.broadcast_to(x.e, x.v.shape)
    return np.zeros(np.shape(x))


def track(x: Any, model: ErrorModel | None) -> Value:
    """Wrap exact inputs (error 0) for tracking under ``model``; with no model, return them unchanged."""
    return x if model is None else Tracked(x, np.zeros(np.shape(x)), model)


def rounded(x: Any, model: ErrorModel | None) -> Value:
    """A value computed outside the tracker with one rounding: error ``u * |x|``."""
    return x if model is None else Tracked(x, model.u * np.abs(np.asarray(x)), model)


def _monotone(f: Callable[[np.ndarray], np.ndarray], x: Value, lo: float = -np.inf) -> Value:
    """Apply a monotone f; its error bound is the larger of f's moves to the ends of [v - e, v + e]."""
    if not isinstance(x, Tracked):
        with np.errstate(over="ignore"):  # overflow to inf is flagged by the caller (beyond GL's range)
            return f(x)
    with np.errstate(all="ignore"):
        r = f(x.v)
        up = np.abs(f(x.v + x.e) - r)
        down = np.abs(r - f(np.maximum(x.v - x.e, lo)))
        e = np.maximum(up, down)
    return x._new(r, np.where(x.e > 0, e, 0.0), libm=True)


def sqrt(x: Value) -> Value:
    if not isinstance(x, Tracked):
        return np.sqrt(x)
    t = _monotone(np.sqrt, x, lo=0.0)
    # sqrt is correctly rounded (IEEE 754), unlike libm's functions
    return Tracked(t.v, t.e - (t.model.libm - 1.0) * t.model.u * np.abs(t.v), t.model)


def exp(x: Value) -> Value:
    return _monotone(np.exp, x)


def log1p(x: Value) -> Value:
    return _monotone(np.log1p, x, lo=-1.0)


def log(x: Value) -> Value:
    return _monotone(np.log, x, lo=0.0)


def power(x: Value, s: float) -> Value:
    """max(x, 0) ** s with 0 ** 0 = 1 (spec 2.1.1)."""
    if s == 0.0:
        return np.ones_like(value(x))
    return _monotone(lambda a: np.power(np.maximum(a, 0.0), s), x)


def maximum0(x: Value) -> Value:
    """max(x, 0): 1-Lipschitz, so the error bound passes through unchanged."""
    if not isinstance(x, Tracked):
        return np.maximum(x, 0.0)
    return Tracked(np.maximum(x.v, 0.0), x.e, x.model)


def clamp01(x: Value) -> Value:
    """GL's colour clamp to [0, 1] (2.14.6); 1-Lipschitz."""
    if not isinstance(x, Tracked):
        return np.clip(x, 0.0, 1.0)
    return Tracked(np.clip(x.v, 0.0, 1.0), x.e, x.model)


def where(cond: Any, a: Value, b: Value) -> Value:
    if not isinstance(a, Tracked) and not isinstance(b, Tracked):
        return np.where(cond, a, b)
    model = a.model if isinstance(a, Tracked) else b.model
    return Tracked(np.where(cond, value(a), value(b)), np.where(cond, error(a), error(b)), model)


def dot3(a: tuple[Value, Value, Value], b: tuple[Value, Value, Value]) -> Value:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def stack(parts: list[Value], axis: int = -1) -> Value:
    if not any(isinstance(p, Tracked) for p in parts):
        return np.stack([np.asarray(p) for p in parts], axis=axis)
    model = next(p.model for p in parts if isinstance(p, Tracked))
    shape = np.broadcast_shapes(*(np.shape(value(p)) for p in parts))
    return Tracked(
        np.stack([np.broadcast_to(value(p), shape) for p in parts], axis=axis),
        np.stack([np.broadcast_to(error(p), shape) for p in parts], axis=axis),
        model,
    )
