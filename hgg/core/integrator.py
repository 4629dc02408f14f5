"""Classical fourth-order Runge-Kutta step (paper Sec. II.A), for lanes integrated side by side."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from hgg.core._jit import jit


def make_rk4_lanes(f: Callable[..., None], n: int, w: int, x_row: int, k_row: int, h_row: int) -> Any:
    """Compile an RK4 step that advances ``w`` lanes side by side, each with its own step.

    Everything lives in one flat workspace ``F`` in rows of ``w`` numbers (row r at
    ``r * w .. r * w + w - 1``), at offsets fixed when compiling: the compiler can then run
    each line of ``f`` on all lanes at once (SIMD) with no run-time alias checks. A lane with
    a zero step is left exactly as it was.

    Args:
        f: compiled derivative ``f(F, src, dst, args)`` that writes dx/dt of the states in
            rows ``src .. src + n - 1`` to rows ``dst .. dst + n - 1``.
        n: number of state components.
        w: number of lanes.
        x_row: first row of the state.
        k_row: first of the 5 n scratch rows (k1, k2, k3, k4, trial state).
        h_row: the row holding each lane's step [s].

    Returns:
        ``rk4(F, args)``: advances the state rows of ``F`` in place by one step per lane.
    """
    k1, k2, k3, k4, xt = (k_row + m * n for m in range(5))

    @jit
    def rk4(F, args):  # type: ignore[no-untyped-def]
        f(F, x_row, k1, args)
        for j in range(n):
            for lane in range(w):
                F[(xt + j) * w + lane] = (
                    F[(x_row + j) * w + lane] + 0.5 * F[h_row * w + lane] * F[(k1 + j) * w + lane]
                )
        f(F, xt, k2, args)
        for j in range(n):
            for lane in range(w):
                F[(xt + j) * w + lane] = (
                    F[(x_row + j) * w + lane] + 0.5 * F[h_row * w + lane] * F[(k2 + j) * w + lane]
                )
        f(F, xt, k3, args)
        for j in range(n):
            for lane in range(w):
                F[(xt + j) * w + lane] = (
                    F[(x_row + j) * w + lane] + F[h_row * w + lane] * F[(k3 + j) * w + lane]
                )
        f(F, xt, k4, args)
        for j in range(n):
            for lane in range(w):
                h = F[h_row * w + lane]
                x = F[(x_row + j) * w + lane]
                step = h / 6.0 * (
                    F[(k1 + j) * w + lane] + 2.0 * F[(k2 + j) * w + lane]
                    + 2.0 * F[(k3 + j) * w + lane] + F[(k4 + j) * w + lane]
                )
                # select, not "+ 0 * step": a resting lane stays put even if its rate is inf
                F[(x_row + j) * w + lane] = x + step if h > 0.0 else x

    return rk4
