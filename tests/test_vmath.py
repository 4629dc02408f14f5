"""The vectorisable elementary functions of hgg.core.vmath, against NumPy's (libm's)."""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest
from numba import njit

from hgg.core import vmath

FLAGS = {"contract", "arcp", "nsz", "afn"}  # as the kernel compiles


@njit(fastmath=FLAGS, error_model="numpy")
def _all(x, out):  # type: ignore[no-untyped-def]
    """Every function over an array, in a loop that LLVM vectorises."""
    for i in range(x.shape[0]):
        out[0, i] = vmath.sin(x[i])
        out[1, i] = vmath.cos(x[i])
        out[2, i] = vmath.exp(x[i])
        out[3, i] = vmath.log(x[i])
        out[4, i] = vmath.power(x[i], 3.13)


@njit(fastmath=FLAGS, error_model="numpy")
def _one(x):  # type: ignore[no-untyped-def]
    """The same on one scalar, compiled without any loop."""
    return vmath.sin(x), vmath.cos(x), vmath.exp(x), vmath.log(x), vmath.power(x, 3.13)


def _eval(x: np.ndarray) -> np.ndarray:
    out = np.empty((5, x.size))
    _all(np.ascontiguousarray(x, dtype=np.float64), out)
    return out


def _ulps(got: np.ndarray, ref: np.ndarray) -> float:
    return float(np.max(np.abs(got - ref) / np.spacing(np.abs(ref))))


@pytest.mark.parametrize("lo, hi", [(-2 * math.pi, 2 * math.pi), (-1e4, 1e4), (-1e-6, 1e-6)])
def test_sin_cos_within_2_ulp_of_libm(lo, hi):
    x = np.random.default_rng(0).uniform(lo, hi, 200_000)
    out = _eval(x)
    assert _ulps(out[0], np.sin(x)) <= 2.0
    assert _ulps(out[1], np.cos(x)) <= 2.0


def test_sin_cos_exact_at_quadrant_points():
    x = np.array([0.0, math.pi / 2, math.pi, 3 * math.pi / 2, -math.pi / 2])
    out = _eval(x)
    np.testing.assert_allclose(out[0], [0.0, 1.0, 0.0, -1.0, -1.0], atol=1e-15)
    np.testing.assert_allclose(out[1], [1.0, 0.0, -1.0, 0.0, 0.0], atol=1e-15)
    assert out[0, 0] == 0.0 and out[1, 0] == 1.0


def test_exp_log_power_close_to_libm():
    rng = np.random.default_rng(1)
    x = rng.uniform(-700, 700, 200_000)
    assert _ulps(_eval(x)[2], np.exp(x)) <= 1.0
    # density's argument, -h / h_s for h in the flight envelope
    x = rng.uniform(-25.0, 1.0, 200_000)
    assert _ulps(_eval(x)[2], np.exp(x)) <= 1.0
    x = np.exp(rng.uniform(-700, 700, 200_000))
    assert _ulps(_eval(x)[3], np.log(x)) <= 1.0
    v = rng.uniform(1.0, 8000.0, 200_000)  # speeds [m/s] in the heating rate V^3.13
    np.testing.assert_allclose(_eval(v)[4], v**3.13, rtol=1e-14)


def test_special_values_follow_libm():
    x = np.array([np.nan, np.inf, -np.inf, 0.0, -1.0, 800.0, -800.0, 1e-310])
    out = _eval(x)
    with np.errstate(all="ignore"):
        ref = np.stack([np.sin(x), np.cos(x), np.exp(x), np.log(x), np.power(x, 3.13)])
    for row in (0, 1):  # sin, cos: NaN for NaN and +-inf
        np.testing.assert_array_equal(np.isnan(out[row]), np.isnan(ref[row]))
    np.testing.assert_array_equal(out[2, :7], ref[2, :7])  # exp: NaN, inf, 0, 1, e^-1, inf, 0
    np.testing.assert_array_equal(out[3, :5], ref[3, :5])  # log: NaN, inf, NaN, -inf, NaN
    # power, for x >= 0 as documented, and NaN for finite x < 0
    np.testing.assert_array_equal(out[4, [0, 1, 3, 4]], ref[4, [0, 1, 3, 4]])


def test_vectorised_loop_and_scalar_call_agree_bit_for_bit():
    """The kernel relies on each lane getting the same instructions, wherever it sits."""
    x = np.random.default_rng(2).uniform(-10.0, 10.0, 37)
    out = _eval(np.abs(x) + 0.5)
    for i, xi in enumerate(np.abs(x) + 0.5):
        assert np.array_equal(np.array(_one(xi)), out[:, i]), i


def test_python_names_are_numpy_and_take_casadi_symbols():
    x = np.linspace(0.1, 3.0, 7)
    np.testing.assert_array_equal(vmath.sin(x), np.sin(x))
    np.testing.assert_array_equal(vmath.power(x, 3.13), np.power(x, 3.13))
    s = ca.SX.sym("s")
    f = ca.Function("f", [s], [vmath.exp(s) * vmath.cos(s) + vmath.power(s, 2.0)])
    assert float(f(0.5)) == pytest.approx(math.exp(0.5) * math.cos(0.5) + 0.25, rel=1e-15)
