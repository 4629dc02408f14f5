"""Interval and dispersion statistics shared by the tables, the sweeps and the study.

* :func:`wilson`: Wilson score 95 % interval of a proportion (SciPy's ``binomtest``), in
  per cent. Unlike the normal ("Wald") interval it stays inside [0, 100] and does not
  collapse to a point at 0 % or 100 %, which is where guidance success rates live.
* :func:`mean_ci`: Student-t 95 % interval of a mean.
* :func:`cep`: circular error probable, the radius about the target holding a share of the
  impacts, from their North and East offsets [m].
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

__all__ = ["CONFIDENCE", "wilson", "mean_ci", "cep"]

CONFIDENCE = 0.95
"""Confidence level of every interval hgg reports."""


def wilson(successes: float, n: int, confidence: float = CONFIDENCE) -> tuple[float, float]:
    """Wilson score interval of a proportion, in per cent.

    Args:
        successes: number of successes k (rounded to an integer; a count computed from a
            rounded percentage may be a hair off).
        n: number of trials, >= 1.
        confidence: confidence level (default 0.95).

    Returns:
        (low, high) in per cent.

    Raises:
        ValueError: n < 1 or k outside [0, n].
    """
    from scipy.stats import binomtest

    k, n = int(round(float(successes))), int(n)
    if n < 1 or not 0 <= k <= n:
        raise ValueError(f"need 0 <= successes <= n and n >= 1, got {k} of {n}")
    ci = binomtest(k, n).proportion_ci(confidence, method="wilson")
    return 100.0 * float(ci.low), 100.0 * float(ci.high)


def mean_ci(values: Sequence[float] | np.ndarray, confidence: float = CONFIDENCE
            ) -> tuple[float, float]:
    """Student-t interval of the mean of ``values`` (same units as the values).

    With fewer than two values there is no spread to go on, so the interval is the value
    itself (hgg's single-episode rows are deterministic flights).

    Returns:
        (low, high); (nan, nan) for no values.
    """
    from scipy.stats import t as student_t

    x = np.asarray(values, dtype=float)
    if x.size == 0:
        return math.nan, math.nan
    m = float(x.mean())
    if x.size < 2:
        return m, m
    half = float(student_t.ppf(0.5 + confidence / 2, x.size - 1)) * float(x.std(ddof=1)) \
        / math.sqrt(x.size)
    return m - half, m + half


def cep(north_m: Sequence[float] | np.ndarray, east_m: Sequence[float] | np.ndarray,
        fraction: float = 0.5) -> float:
    """Circular error probable: the radius about the target holding ``fraction`` of impacts.

    The radius of each impact is its distance from the target in the target-centred
    North-East frame (Fig. 6); the CEP is their ``fraction`` quantile (linear interpolation
    between order statistics, NumPy's default).

    Args:
        north_m, east_m: impact offsets from the target [m].
        fraction: share of impacts inside the circle, in (0, 1]; 0.5 gives CEP50, 0.9 CEP90.

    Returns:
        The radius [m]; nan for no impacts.
    """
    if not 0 < fraction <= 1:
        raise ValueError(f"fraction must lie in (0, 1], got {fraction}")
    r = np.hypot(np.asarray(north_m, dtype=float), np.asarray(east_m, dtype=float))
    if r.size == 0:
        return math.nan
    return float(np.quantile(r, fraction))
