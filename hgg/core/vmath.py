"""Sine, cosine, exponential, logarithm and power that the compiler can vectorise.

Why this module exists: the batched kernel integrates 8 episodes side by side so that LLVM
can run each line of the equations of motion on all 8 at once (AVX-512, or 2 x 4 on AVX2).
A loop that calls libm's ``sin`` or ``exp`` cannot be vectorised that way here: the LLVM
inside llvmlite has no vector math library to map them to (no SVML, no libmvec), so each
call stays a scalar call of about 20 ns and the physics costs about 100 ns per right-hand
side. The functions below are plain arithmetic (range reduction, then a polynomial), which
the vectoriser handles like any other multiply and add.

Accuracy, checked by the test suite against NumPy (libm) over wide ranges: sine and cosine
within 2 ulp for |x| below 1e4 rad, exponential and logarithm within 1 ulp, power (as
exp(y log x)) within a few 1e-15 relative. Subnormal arguments and |x| far above 1e5 rad are
outside what the physics meets and are not handled with care. Round-off differs from libm, so a trajectory differs from
one integrated with ``np.sin`` at the 1e-16 level; results are still deterministic.

From Python, the names are NumPy's own functions (``sin(x)`` is ``np.sin(x)``), so the
plain-Python originals of :mod:`hgg.core` (``f.py_func``) still accept arrays and CasADi
symbols. Inside numba-compiled code, :func:`numba.extending.overload` swaps in the
polynomial versions for float arguments.

The polynomial coefficients are those of the freely distributed fdlibm (Sun Microsystems),
as used by most C libraries: sine and cosine kernels on [-pi/4, pi/4], and the logarithm
kernel on [sqrt(2)/2 - 1, sqrt(2) - 1].
"""

from __future__ import annotations

from typing import Any

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.extending import intrinsic, overload

__all__ = ["sin", "cos", "exp", "log", "power"]

# No reassociation here: the range reductions rely on the order of their subtractions.
_FLAGS = {"contract", "nsz", "arcp"}

# pi/2 split in three parts of 33 significant bits, so k * part is exact for |k| < 2^20.
_TWO_OVER_PI = 0.63661977236758134308
_PIO2_1 = 1.57079632673412561417e00
_PIO2_2 = 6.07710050630396597660e-11
_PIO2_3 = 2.02226624879595063154e-21

_S1, _S2, _S3 = -1.66666666666666324348e-01, 8.33333333332248946124e-03, -1.98412698298579493134e-04
_S4, _S5, _S6 = 2.75573137070700676789e-06, -2.50507602534068634195e-08, 1.58969099521155010221e-10
_C1, _C2, _C3 = 4.16666666666666019037e-02, -1.38888888888741095749e-03, 2.48015872894767294178e-05
_C4, _C5, _C6 = -2.75573143513906633035e-07, 2.08757232129817482790e-09, -1.13596475577881948265e-11

_LN2_HI, _LN2_LO = 6.93147180369123816490e-01, 1.90821492927058770002e-10
_LOG2E = 1.44269504088896338700e00
_LG1, _LG2, _LG3 = 6.666666666666735130e-01, 3.999999999940941908e-01, 2.857142874366239149e-01
_LG4, _LG5, _LG6 = 2.222219843214978396e-01, 1.818357216161805012e-01, 1.531383769920937332e-01
_LG7 = 1.479819860511658591e-01
_SQRT2 = 1.41421356237309504880


# -- the NumPy meaning, used from Python ----------------------------------------------------
def sin(x: Any) -> Any:
    """sin(x), x in radians (NumPy's in Python; vectorisable polynomial when compiled)."""
    return np.sin(x)


def cos(x: Any) -> Any:
    """cos(x), x in radians (NumPy's in Python; vectorisable polynomial when compiled)."""
    return np.cos(x)


def exp(x: Any) -> Any:
    """e^x (NumPy's in Python; vectorisable polynomial when compiled)."""
    return np.exp(x)


def log(x: Any) -> Any:
    """Natural logarithm for x > 0 (NumPy's in Python; vectorisable when compiled)."""
    return np.log(x)


def power(x: Any, y: Any) -> Any:
    """x^y for x > 0 (NumPy's in Python; exp(y log x) when compiled)."""
    return np.power(x, y)


# -- bit casts (no arithmetic, so they vectorise) -------------------------------------------
@intrinsic
def _f64_from_bits(typingctx: Any, bits: Any) -> Any:
    sig = types.float64(types.int64)

    def codegen(context: Any, builder: Any, signature: Any, args: Any) -> Any:
        return builder.bitcast(args[0], ir.DoubleType())

    return sig, codegen


@intrinsic
def _bits_from_f64(typingctx: Any, x: Any) -> Any:
    sig = types.int64(types.float64)

    def codegen(context: Any, builder: Any, signature: Any, args: Any) -> Any:
        return builder.bitcast(args[0], ir.IntType(64))

    return sig, codegen


# -- compiled kernels -----------------------------------------------------------------------
@njit(fastmath=_FLAGS, cache=True, error_model="numpy")
def _sincos(x):  # type: ignore[no-untyped-def]
    """(sin x, cos x) by reduction to r in [-pi/4, pi/4] and the quadrant k mod 4."""
    k = np.floor(x * _TWO_OVER_PI + 0.5)
    r = ((x - k * _PIO2_1) - k * _PIO2_2) - k * _PIO2_3
    z = r * r
    s = r + r * z * (_S1 + z * (_S2 + z * (_S3 + z * (_S4 + z * (_S5 + z * _S6)))))
    c = 1.0 - 0.5 * z + z * z * (_C1 + z * (_C2 + z * (_C3 + z * (_C4 + z * (_C5 + z * _C6)))))
    q = k - 4.0 * np.floor(0.25 * k)  # 0, 1, 2 or 3
    odd = q == 1.0 or q == 3.0
    sn = c if odd else s
    cs = s if odd else c
    sn = -sn if q >= 2.0 else sn
    cs = -cs if (q == 1.0 or q == 2.0) else cs
    return sn, cs


@njit(fastmath=_FLAGS, cache=True, error_model="numpy")
def _exp(x):  # type: ignore[no-untyped-def]
    """e^x = 2^k e^r with |r| <= ln2 / 2; Taylor polynomial to r^13 (error below 1e-17)."""
    xc = min(max(x, -708.0), 709.0)
    k = np.floor(xc * _LOG2E + 0.5)
    r = (xc - k * _LN2_HI) - k * _LN2_LO
    p = 1.0 / 6227020800.0
    p = p * r + 1.0 / 479001600.0
    p = p * r + 1.0 / 39916800.0
    p = p * r + 1.0 / 3628800.0
    p = p * r + 1.0 / 362880.0
    p = p * r + 1.0 / 40320.0
    p = p * r + 1.0 / 5040.0
    p = p * r + 1.0 / 720.0
    p = p * r + 1.0 / 120.0
    p = p * r + 1.0 / 24.0
    p = p * r + 1.0 / 6.0
    p = p * r + 0.5
    p = p * r + 1.0
    p = p * r + 1.0
    y = p * _f64_from_bits((np.int64(k) + 1023) << 52)
    y = np.inf if x > 709.0 else y
    y = 0.0 if x < -708.0 else y
    return x if x != x else y  # NaN in, NaN out


@njit(fastmath=_FLAGS, cache=True, error_model="numpy")
def _log(x):  # type: ignore[no-untyped-def]
    """log x = e ln2 + log m for x > 0 (subnormals excepted), m in [sqrt(2)/2, sqrt(2)); fdlibm's kernel."""
    bits = _bits_from_f64(x)
    e = (bits >> 52) - 1023
    m = _f64_from_bits((bits & 0x000FFFFFFFFFFFFF) | 0x3FF0000000000000)  # in [1, 2)
    big = m > _SQRT2
    m = 0.5 * m if big else m
    ef = np.float64(e) + (1.0 if big else 0.0)
    f = m - 1.0
    s = f / (2.0 + f)
    z = s * s
    w = z * z
    t1 = w * (_LG2 + w * (_LG4 + w * _LG6))
    t2 = z * (_LG1 + w * (_LG3 + w * (_LG5 + w * _LG7)))
    hfsq = 0.5 * f * f
    y = ef * _LN2_HI - ((hfsq - (s * (hfsq + t1 + t2) + ef * _LN2_LO)) - f)
    # Edge cases as libm: log(+inf) = inf, log(0) = -inf, NaN for x < 0 or NaN.
    y = x if x == np.inf else y
    y = -np.inf if x == 0.0 else y
    return y if x >= 0.0 else np.nan


# -- overloads: what the names mean inside compiled code ------------------------------------
def _scalar(x: Any) -> bool:
    return isinstance(x, (types.Float, types.Integer))


@overload(sin, jit_options={"fastmath": _FLAGS, "error_model": "numpy"}, inline="always")
def _ol_sin(x):  # type: ignore[no-untyped-def]
    if _scalar(x):
        return lambda x: _sincos(np.float64(x))[0]
    return lambda x: np.sin(x)


@overload(cos, jit_options={"fastmath": _FLAGS, "error_model": "numpy"}, inline="always")
def _ol_cos(x):  # type: ignore[no-untyped-def]
    if _scalar(x):
        return lambda x: _sincos(np.float64(x))[1]
    return lambda x: np.cos(x)


@overload(exp, jit_options={"fastmath": _FLAGS, "error_model": "numpy"}, inline="always")
def _ol_exp(x):  # type: ignore[no-untyped-def]
    if _scalar(x):
        return lambda x: _exp(np.float64(x))
    return lambda x: np.exp(x)


@overload(log, jit_options={"fastmath": _FLAGS, "error_model": "numpy"}, inline="always")
def _ol_log(x):  # type: ignore[no-untyped-def]
    if _scalar(x):
        return lambda x: _log(np.float64(x))
    return lambda x: np.log(x)


@overload(power, jit_options={"fastmath": _FLAGS, "error_model": "numpy"}, inline="always")
def _ol_power(x, y):  # type: ignore[no-untyped-def]
    if _scalar(x) and _scalar(y):
        return lambda x, y: _exp(np.float64(y) * _log(np.float64(x)))
    return lambda x, y: np.power(x, y)
