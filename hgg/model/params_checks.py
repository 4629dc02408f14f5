"""Validation helpers shared by the parameter sections of :mod:`hgg.model.params`.

The sections live in :mod:`hgg.model.params_flight` and :mod:`hgg.model.params_episode`;
:mod:`hgg.model.params` gathers them with :class:`~hgg.model.params.Scenario`. The classes
say they belong to :mod:`hgg.model.params` (:data:`PUBLIC_MODULE`), their one public home:
a pickled scenario, an error's type and the dotted paths in configs all name it, as they did
when every class was defined there.
"""

from __future__ import annotations

import math
from dataclasses import fields
from typing import Any

__all__ = ["PUBLIC_MODULE", "ParameterError", "check", "check_finite", "check_range"]

PUBLIC_MODULE = "hgg.model.params"
"""The module every parameter class is reached by (and pickled as)."""


class ParameterError(ValueError):
    """A parameter set or an override is invalid; the message names the offending field."""


ParameterError.__module__ = PUBLIC_MODULE


def check(cond: bool, msg: str) -> None:
    """Raise :class:`ParameterError` with ``msg`` unless ``cond`` holds."""
    if not cond:
        raise ParameterError(msg)


def check_finite(obj: Any) -> None:
    """Refuse NaN or infinite numbers in any numeric field."""
    for f in fields(obj):
        v = getattr(obj, f.name)
        vals = v if isinstance(v, tuple) else (v,)
        for x in vals:
            if isinstance(x, float) and not math.isfinite(x):
                raise ParameterError(f"{type(obj).__name__}.{f.name} = {v!r} is not finite")


def check_range(obj: Any, name: str, lo_bound: float | None = None) -> None:
    """Refuse a ``(min, max)`` field whose min exceeds its max, or falls below ``lo_bound``."""
    lo, hi = getattr(obj, name)
    check(lo <= hi, f"{type(obj).__name__}.{name} = {(lo, hi)}: min must not exceed max")
    if lo_bound is not None:
        check(lo >= lo_bound, f"{type(obj).__name__}.{name} = {(lo, hi)}: must be >= {lo_bound}")

