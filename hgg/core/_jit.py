"""The one numba compilation setting shared by the physics and the kernel.

Fast-math is limited to fused multiply-add, reciprocals, the sign of zero and approximate
library functions. It keeps NaN and infinity semantics (no ``nnan``/``ninf``) and the order
of additions (no ``reassoc``, which would undo the range reductions of :mod:`hgg.core.vmath`
and could make a vectorised lane differ from a scalar one). Division by zero gives inf or
NaN as in NumPy (``error_model="numpy"``) rather than raising: the Python check would put a
branch in every division and stop the kernel's loops from vectorising. Results are
deterministic for a given machine; they differ from strict IEEE evaluation at round-off.

numba checks a cached function against its own source file only, so an edit to
``hgg/core/eom.py`` would leave a cached kernel running the old physics. The cache therefore
lives in a folder named after a hash of every compiled source file (``hgg/core/*.py`` and
``hgg/model/kernel*.py``, ``hgg/baselines/npc/*.py``): any edit starts a fresh cache. ``NUMBA_CACHE_DIR`` set by the user wins.
"""

from __future__ import annotations

import hashlib
import os
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

import numba
from numba import njit

FASTMATH = {"contract", "arcp", "nsz", "afn"}

F = TypeVar("F", bound=Callable[..., Any])


def _source_hash() -> str:
    pkg = Path(__file__).resolve().parent.parent
    h = hashlib.sha256(numba.__version__.encode())
    # The NPC's compiled functions call each other across its files (filters and corrector use
    # predictor's), so its folder is hashed too.
    files = (sorted(pkg.joinpath("core").glob("*.py")) + sorted(pkg.joinpath("model").glob("kernel*.py"))
             + sorted(pkg.joinpath("baselines", "npc").glob("*.py")))
    for path in files:
        h.update(path.name.encode())
        h.update(path.read_bytes())
    return h.hexdigest()[:16]


if not os.environ.get("NUMBA_CACHE_DIR"):
    _base = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache"))
    numba.config.CACHE_DIR = str(_base / "hgg" / "numba" / _source_hash())  # type: ignore[attr-defined]


def jit(f: F) -> F:
    """Compile ``f`` in nopython mode with the project's cache and fast-math settings."""
    return njit(cache=True, fastmath=FASTMATH, error_model="numpy")(f)  # type: ignore[return-value]


def jit_inline(f: F) -> F:
    """:func:`jit`, and inlined into compiled callers at numba's IR level.

    For the per-lane physics: LLVM vectorises a loop over lanes only if its whole body is one
    function, and it will not inline a numba function as large as the equations of motion into
    its caller. Use it only for functions with scalar arguments: an inlined array argument
    brings reference counting into the loop, which stops the vectoriser.
    """
    return njit(cache=True, fastmath=FASTMATH, error_model="numpy", inline="always")(f)  # type: ignore[return-value]
