"""Classical fourth-order Runge-Kutta step (paper Sec. II.A)."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from hgg.core._jit import jit


def make_rk4(f: Callable[..., None]) -> Any:
    """Compile an in-place RK4 step for the derivative ``f``.

    Args:
        f: compiled derivative ``f(x, args, out)`` that writes dx/dt into ``out``.

    Returns:
        ``rk4(x, h, args, work)``: advances the state vector ``x`` in place by one step of
        ``h`` seconds; ``work`` is scratch of shape (5, len(x)), so the step allocates nothing.
    """

    @jit
    def rk4(x, h, args, work):  # type: ignore[no-untyped-def]
        n = x.shape[0]
        k1, k2, k3, k4, xt = work[0], work[1], work[2], work[3], work[4]
        f(x, args, k1)
        for j in range(n):
            xt[j] = x[j] + 0.5 * h * k1[j]
        f(xt, args, k2)
        for j in range(n):
            xt[j] = x[j] + 0.5 * h * k2[j]
        f(xt, args, k3)
        for j in range(n):
            xt[j] = x[j] + h * k3[j]
        f(xt, args, k4)
        for j in range(n):
            x[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])

    return rk4
