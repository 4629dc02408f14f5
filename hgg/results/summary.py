"""Per-scenario summaries of per-episode results: the statistics of Tables 7, 8, 10 and 11.

* **Accuracy** (Tables 7 and 10), per scenario: mean, standard deviation and maximum of the
  miss distance [m], of |altitude error| [m] and of |speed error| [m/s]; success rate (miss
  < 1 km and |altitude error| < 1 km) and violation rate (any path constraint exceeded at
  any integration step) in per cent. Standard deviations are population values (ddof = 0),
  so a single-episode scenario has sd 0 as the paper's "Ideal" rows do. Beside them: the
  episode count n; Wilson 95 % intervals of the success and violation rates and Student-t
  95 % intervals of the three means (:mod:`hgg.results.stats`); CEP50 and CEP90 [m], the
  radii about the target holding 50 % and 90 % of the impacts in the target-centred
  North-East frame of Fig. 6; and the signed means of the altitude and speed errors, the
  bias the magnitudes hide (see :mod:`hgg.results.paper`).
* **Constraints** (Tables 8 and 11), per scenario: mean and standard deviation of the heating
  rate [kW/m^2], load [m/s^2] and dynamic pressure [Pa] over *all guidance steps of all
  episodes*, pooled exactly from each episode's sums and sums of squares, as the paper's
  statistics are over all time steps; "max" is the largest per-episode peak (peaks are taken
  at every integration step, so no spike between guidance steps is missed). Also the
  per-episode peaks' mean, sd and max, and the share of episodes over each limit.
* **Comparison** (:func:`compare`): our rows interleaved with the paper's.
* **Shortfalls**: a row falls short of the paper's only where the paper's value lies outside
  our 95 % interval on the worse side (maxima, which have no interval, are compared as
  printed).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd

from hgg.model.episode_summary import CONSTRAINT_FLAGS, MEASURES, RATES, SD_DDOF, measure_values
from hgg.model.params import DYN_PRESSURE_MAX_PA, HEATING_MAX_W_M2, LOAD_MAX_MPS2
from hgg.results import paper
from hgg.results.display import decimals_like, fmt_number
from hgg.results.stats import cep, mean_ci, wilson

__all__ = [
    "DEFAULT_LIMITS",
    "INTERVAL_COLUMNS",
    "scenario_order",
    "accuracy_stats",
    "constraint_stats",
    "compare",
    "shortfalls",
]

# Eq. 8's limits, heating in kW/m^2 as the tables print it (3.0e6 / 1e3 is exactly 3000.0)
DEFAULT_LIMITS: dict[str, float] = {"heating": HEATING_MAX_W_M2 / 1e3, "load": LOAD_MAX_MPS2,
                                    "dyn_pressure": DYN_PRESSURE_MAX_PA}
_SCALE = {"heating": 1e-3, "load": 1.0, "dyn_pressure": 1.0}  # CSV units -> table units
_PEAK = {"heating": "peak_heating_w_m2", "load": "peak_load_mps2",
         "dyn_pressure": "peak_dyn_pressure_pa"}


INTERVAL_COLUMNS: tuple[str, ...] = (
    "success_lo95", "success_hi95", "violation_lo95", "violation_hi95",
    "miss_mean_lo95", "miss_mean_hi95", "alt_mean_lo95", "alt_mean_hi95",
    "speed_mean_lo95", "speed_mean_hi95", "cep50_m", "cep90_m",
)
"""Columns :func:`accuracy_stats` adds after the paper's: 95 % bounds and CEPs."""


def scenario_order(df: pd.DataFrame) -> list[str]:
    """The scenarios of a per-episode frame in the order they first appear."""
    return list(dict.fromkeys(df["scenario"].tolist()))


def accuracy_stats(df: pd.DataFrame) -> pd.DataFrame:
    """Accuracy statistics per scenario (Tables 7 and 10).

    Args:
        df: per-episode frame with ``scenario, miss_m, alt_err_m, speed_err_mps, success,
            violation``.

    Returns:
        Index: scenario (order of first appearance); columns
        :data:`hgg.results.paper.ACCURACY_COLUMNS`, then ``episodes``, ``alt_signed_mean`` [m] and
        ``speed_signed_mean`` [m/s], then :data:`INTERVAL_COLUMNS`: ``success_lo95``,
        ``success_hi95``, ``violation_lo95``, ``violation_hi95`` (Wilson, per cent),
        ``miss_mean_lo95`` ... ``speed_mean_hi95`` (Student-t, m and m/s), and ``cep50_m``,
        ``cep90_m`` [m] (from ``miss_north_m`` and ``miss_east_m``; from ``miss_m`` when a
        frame lacks them).
    """
    # The measures and flags are hgg.model.episode_summary's (the training checks count the
    # same); reduced here per scenario with pandas.
    work = pd.DataFrame({
        "scenario": df["scenario"],
        **{m.key: measure_values(m, df[m.column]) for m in MEASURES},
        "alt_s": df["alt_err_m"].astype(float),
        "speed_s": df["speed_err_mps"].astype(float),
        **{flag: df[flag].astype(bool).astype(float) * 100.0 for flag in RATES},
    })
    g = work.groupby("scenario", sort=False)
    out = pd.DataFrame(index=pd.Index(scenario_order(df), name="scenario"))
    for m in MEASURES:
        out[f"{m.key}_mean"] = g[m.key].mean()
        out[f"{m.key}_sd"] = g[m.key].std(ddof=SD_DDOF)
        out[f"{m.key}_max"] = g[m.key].max()
    for flag in RATES:
        out[f"{flag}_pct"] = g[flag].mean()
    out["episodes"] = g.size().astype(np.int64)
    out["alt_signed_mean"] = g["alt_s"].mean()
    out["speed_signed_mean"] = g["speed_s"].mean()
    if "miss_north_m" in df.columns and "miss_east_m" in df.columns:
        work["north"] = df["miss_north_m"].astype(float)
        work["east"] = df["miss_east_m"].astype(float)
    else:  # an older frame: the miss distance is the radius in that frame
        work["north"], work["east"] = work["miss"], 0.0
    extra: dict[str, dict[str, float]] = {}
    for name, d in work.groupby("scenario", sort=False):
        n = len(d)
        row: dict[str, float] = {}
        for flag in RATES:
            k = float((d[flag] > 0).sum())
            row[f"{flag}_lo95"], row[f"{flag}_hi95"] = wilson(k, n)
        for m in MEASURES:
            row[f"{m.key}_mean_lo95"], row[f"{m.key}_mean_hi95"] = mean_ci(d[m.key].to_numpy())
        row["cep50_m"] = cep(d["north"], d["east"], 0.5)
        row["cep90_m"] = cep(d["north"], d["east"], 0.9)
        extra[name] = row
    ext = pd.DataFrame.from_dict(extra, orient="index")
    for c in INTERVAL_COLUMNS:
        out[c] = ext[c]
    return out


def constraint_stats(
    df: pd.DataFrame, scenario: str | None = None, limits: Mapping[str, float] | None = None
) -> pd.DataFrame:
    """Path-constraint statistics of one scenario (Tables 8 and 11).

    Args:
        df: per-episode frame with the path sums (``path_count``, ``heating_sum``,
            ``heating_sumsq``... see :data:`hgg.evaluation.EPISODE_COLUMNS`), peaks and
            violation flags.
        scenario: which scenario (None: all rows of ``df`` pooled).
        limits: limits in table units (heating kW/m^2, load m/s^2, dynamic pressure Pa);
            default Eq. 8's.

    Returns:
        Index: ``heating``, ``load``, ``dyn_pressure``; columns ``mean, sd, max, limit``
        (all time steps; heating in kW/m^2), ``peak_mean, peak_sd, peak_max`` (per-episode
        peaks), ``over_limit_pct`` (episodes that exceeded the limit), ``steps`` and
        ``episodes``.
    """
    lim = dict(DEFAULT_LIMITS)
    lim.update(limits or {})
    d = df if scenario is None else df[df["scenario"] == scenario]
    if d.empty:
        raise ValueError(f"no episodes of scenario {scenario!r}")
    n = float(d["path_count"].sum())
    rows = {}
    for c in paper.CONSTRAINTS:
        k = _SCALE[c]
        s1 = float(d[f"{c}_sum"].sum())
        s2 = float(d[f"{c}_sumsq"].sum())
        mean = s1 / n
        var = max(s2 / n - mean * mean, 0.0)
        peaks = d[_PEAK[c]].astype(float) * k
        rows[c] = {
            "mean": mean * k,
            "sd": math.sqrt(var) * k,
            "max": float(peaks.max()),
            "limit": lim[c],
            "peak_mean": float(peaks.mean()),
            "peak_sd": float(peaks.std(ddof=0)),
            "peak_max": float(peaks.max()),
            "over_limit_pct": float(d[CONSTRAINT_FLAGS[c]].astype(bool).mean() * 100.0),
            "steps": int(n),
            "episodes": len(d),
        }
    out = pd.DataFrame.from_dict(rows, orient="index")
    out.index.name = "constraint"
    return out


def compare(sources: Mapping[str, pd.DataFrame], order: Sequence[str] | None = None,
            columns: Sequence[str] | None = None) -> pd.DataFrame:
    """Interleave tables row by row: each row of the first source, then the others' rows.

    Args:
        sources: source label -> table indexed like the others (scenario or constraint).
        order: row keys in output order (default: the first source's index, then keys only
            the others have).
        columns: columns to keep (default: the first source's).

    Returns:
        Frame with a (key, source) MultiIndex; a source lacking a key has no row for it.
    """
    frames = list(sources.items())
    if order is None:
        keys: list[Any] = []
        for _, f in frames:
            keys += [k for k in f.index if k not in keys]
        order = keys
    cols = list(columns) if columns is not None else list(frames[0][1].columns)
    parts = []
    idx = []
    for key in order:
        for label, f in frames:
            if key in f.index:
                parts.append([f.loc[key].get(c, np.nan) for c in cols])
                idx.append((key, label))
    names = [frames[0][1].index.name or "key", "source"]
    return pd.DataFrame(parts, index=pd.MultiIndex.from_tuples(idx, names=names), columns=cols)


_WORSE_IF_HIGHER = ("miss_mean", "miss_max", "alt_mean", "alt_max", "speed_mean", "speed_max",
                    "violation_pct")


def shortfalls(ours: pd.DataFrame, published: pd.DataFrame,
               columns: Sequence[str] = ("success_pct", "violation_pct", "miss_mean",
                                         "miss_max", "alt_mean", "speed_mean")) -> pd.DataFrame:
    """Every (scenario, metric) where our row is worse than the paper's, and by how much.

    Worse means a lower success rate or a higher value of any other metric. Where ``ours``
    has a 95 % interval for the metric (:func:`_interval_of`: the rates and the means), a
    gap is called only when the paper's value lies outside it on the worse side, so that a
    difference the episode count cannot resolve is not reported. Maxima have no interval and
    are compared as printed (our value rounded as the paper prints it). Scenarios missing
    from either table are skipped.

    Returns:
        Columns ``scenario, metric, ours, paper, difference`` (ours - paper), ``ratio``,
        ``ours_lo95`` and ``ours_hi95`` (nan where there is no interval).
    """
    out = []
    for s in ours.index:
        if s not in published.index:
            continue
        for c in columns:
            a, b = float(ours.at[s, c]), float(published.at[s, c])
            lo, hi = _interval_of(ours, s, c)
            if math.isfinite(lo) and math.isfinite(hi):
                worse = b > hi if c == "success_pct" else b < lo
            else:
                # compare as printed: our value rounded the way the paper's table prints it
                ra = float(fmt_number(a, c, decimals_like(b, c)))
                worse = ra < b if c == "success_pct" else ra > b
            if worse:
                out.append({"scenario": s, "metric": c, "ours": a, "paper": b,
                            "difference": a - b, "ratio": a / b if b else math.inf,
                            "ours_lo95": lo, "ours_hi95": hi})
    return pd.DataFrame(out, columns=["scenario", "metric", "ours", "paper", "difference",
                                      "ratio", "ours_lo95", "ours_hi95"])


def _interval_of(table: pd.DataFrame, scenario: Any, metric: str) -> tuple[float, float]:
    """Our 95 % interval of a metric (nan, nan when the table has none for it)."""
    stem = metric[:-4] if metric.endswith("_pct") else metric
    lo_c, hi_c = f"{stem}_lo95", f"{stem}_hi95"
    if lo_c in table.columns and hi_c in table.columns:
        return float(table.at[scenario, lo_c]), float(table.at[scenario, hi_c])
    return math.nan, math.nan

