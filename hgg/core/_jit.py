"""The one numba compilation setting shared by the physics and the kernel.

Fast-math is limited to flags that keep NaN and infinity semantics (no ``nnan``/``ninf``):
fused multiply-add, reciprocal and reassociation, approximate library functions. Results
are deterministic for a given machine; they differ from strict IEEE evaluation at round-off.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, TypeVar

from numba import njit

FASTMATH = {"contract", "arcp", "nsz", "afn", "reassoc"}

F = TypeVar("F", bound=Callable[..., Any])


def jit(f: F) -> F:
    """Compile ``f`` in nopython mode with the project's cache and fast-math settings."""
    return njit(cache=True, fastmath=FASTMATH)(f)  # type: ignore[return-value]
