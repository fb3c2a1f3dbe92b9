"""Error models: how much error each operation of the lighting equation may carry.

The oracle propagates a model's per-operation error through the whole equation (tracked.py) to get a
bound per output channel, and flags vertices whose discontinuities (spot-cone edge, the specular gate at
n.VP = 0) lie within that bound. Two models matter:

* ``GL_SPEC``: GL 2.1 section 2.1.1, "individual results of floating-point operations are accurate to
  about 1 part in 10^5". This is what a conforming implementation may deviate by, per operation.
* ``FLOAT64``: IEEE double rounding (2^-53 per basic operation, 2 ulp for libm's exp/log/pow/sin): the
  oracle's bound on its own error, which the mpmath reference checks.
"""

from __future__ import annotations

from oracle.tracked import ErrorModel

GL_SPEC = ErrorModel(u=1e-5, libm=1.0, name="GL 2.1 section 2.1.1: 1 part in 10^5 per operation")
FLOAT64 = ErrorModel(u=2.0**-53, libm=2.0, name="float64 rounding (2^-53 per operation, 2 ulp per libm call)")
FLOAT32 = ErrorModel(u=2.0**-24, libm=2.0, name="float32 rounding (2^-24 per operation, 2 ulp per libm call)")

__all__ = ["FLOAT32", "FLOAT64", "GL_SPEC", "ErrorModel"]
