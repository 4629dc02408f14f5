"""What a batch of flown episodes is summarised by: its measures, its rates, their statistics.

Every place that reports how a controller did over many episodes counts the same facts:

* three per-episode **measures** (:data:`MEASURES`): the terminal miss distance [m] as it
  is, and the altitude error [m] and speed error [m/s] as magnitudes (a signed error would
  let an undershoot cancel an overshoot); the closest-approach miss [m] (:data:`CLOSEST`)
  where the episodes have it;
* per-episode **flags** (:data:`RATES`): success (miss < 1 km and altitude error < 1 km,
  decided by the env) and violation (any path constraint exceeded at any integration
  step), and one violation flag per constraint (:data:`CONSTRAINT_FLAGS`);
* **statistics** over the episodes: mean, population standard deviation (ddof = 0, so one
  episode has sd 0) and maximum of the measures, and the share of episodes with each flag.

:func:`summarise_episodes` computes them with numpy from the end-of-episode infos that
:func:`hgg.evaluation.fly_episodes` returns (the checks during training choose the kept
policy by them); :func:`summarise_columns` from per-episode columns named as in
``episodes.csv`` (:data:`hgg.evaluation.EPISODE_COLUMNS`). :mod:`hgg.results.tables` takes
the same measures and flags from this module and reduces them per scenario with pandas.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

__all__ = ["CLOSEST", "CONSTRAINT_FLAGS", "MEASURES", "Measure", "RATES", "SD_DDOF",
           "episode_columns", "measure_values", "summarise_columns", "summarise_episodes"]


@dataclasses.dataclass(frozen=True)
class Measure:
    """One per-episode quantity the summary takes statistics of.

    Attributes:
        key: short name in the results tables (``miss`` -> ``miss_mean``, ``miss_sd``...).
        column: the per-episode field it is read from (an ``episodes.csv`` column and an
            end-of-episode info key), unit in the name.
        prefix: start of its keys in :func:`summarise_episodes` (``alt_err`` ->
            ``alt_err_mean_m``).
        unit: end of those keys (``m``, ``mps``).
        magnitude: summarised as ``|value|``.
        spread: :func:`summarise_episodes` reports its standard deviation too.
    """

    key: str
    column: str
    prefix: str
    unit: str
    magnitude: bool = False
    spread: bool = False


#: the measures of every summary (Tables 7 and 10 and the training checks), in report order
MEASURES: tuple[Measure, ...] = (
    Measure("miss", "miss_m", "miss", "m", magnitude=False, spread=True),
    Measure("alt", "alt_err_m", "alt_err", "m", magnitude=True),
    Measure("speed", "speed_err_mps", "speed_err", "mps", magnitude=True),
)
#: closest approach to the target [m]: summarised (mean, max) where every episode has it
CLOSEST = Measure("miss_closest", "miss_closest_m", "miss_closest", "m")
#: per-episode flags whose share of episodes is reported
RATES: tuple[str, ...] = ("success", "violation")
#: path constraint -> its per-episode violation flag column (``violations[name]`` in infos)
CONSTRAINT_FLAGS: dict[str, str] = {
    "heating": "viol_heating", "dyn_pressure": "viol_dyn_pressure", "load": "viol_load",
}
#: standard deviations are population values
SD_DDOF = 0


def measure_values(measure: Measure, values: Any) -> Any:
    """The values a measure is summarised over: floats, as magnitudes where it says so.

    Args:
        measure: which measure.
        values: the raw per-episode values (a sequence, numpy array or pandas Series; a
            Series stays a Series, so a frame's index is kept).
    """
    x = values.astype(float) if hasattr(values, "astype") else np.array(values, dtype=float)
    return abs(x) if measure.magnitude else x


def episode_columns(infos: Sequence[Mapping[str, Any]]) -> dict[str, np.ndarray]:
    """Per-episode columns (``episodes.csv`` names) of end-of-episode infos.

    Args:
        infos: one info per episode, as :class:`hgg.envs.GlideVecEnv` gives when it ends.

    Returns:
        The :data:`MEASURES` columns (float), :data:`CLOSEST`'s when every info has it,
        the :data:`RATES` and :data:`CONSTRAINT_FLAGS` columns (bool; a missing
        ``violations`` entry counts as not violated).
    """
    cols: dict[str, np.ndarray] = {
        m.column: np.array([i[m.column] for i in infos], dtype=float) for m in MEASURES}
    if all(CLOSEST.column in i for i in infos):
        cols[CLOSEST.column] = np.array([i[CLOSEST.column] for i in infos], dtype=float)
    for flag in RATES:
        cols[flag] = np.array([bool(i[flag]) for i in infos], dtype=bool)
    for name, column in CONSTRAINT_FLAGS.items():
        cols[column] = np.array(
            [bool(i.get("violations", {}).get(name, False)) for i in infos], dtype=bool)
    return cols


def summarise_columns(cols: Mapping[str, Any]) -> dict[str, float]:
    """Success, violation and error statistics of per-episode columns (numpy arithmetic).

    Args:
        cols: ``episodes.csv``-named columns: the :data:`MEASURES` and :data:`RATES`
            columns, :data:`CLOSEST`'s optionally, :data:`CONSTRAINT_FLAGS`' (absent:
            never violated).

    Returns:
        In this order: ``episodes``, ``success_rate``, ``violation_rate`` (fractions),
        ``miss_mean_m``, ``miss_std_m``, ``miss_max_m``, ``alt_err_mean_m`` / ``_max_m``,
        ``speed_err_mean_mps`` / ``_max_mps`` (magnitudes), ``miss_closest_mean_m`` /
        ``_max_m`` (where given), ``violation_<constraint>_rate`` per constraint. The
        training checks store this dict beside each policy, so its keys and their order
        are part of the saved files.
    """
    n = len(cols[MEASURES[0].column])
    out: dict[str, float] = {"episodes": float(n)}
    for flag in RATES:
        out[f"{flag}_rate"] = float(np.mean(np.asarray(cols[flag], dtype=bool)))
    for m in MEASURES:
        x = np.asarray(measure_values(m, cols[m.column]), dtype=float)  # numpy arithmetic
        out[f"{m.prefix}_mean_{m.unit}"] = float(x.mean())
        if m.spread:
            out[f"{m.prefix}_std_{m.unit}"] = float(x.std(ddof=SD_DDOF))
        out[f"{m.prefix}_max_{m.unit}"] = float(x.max())
    if CLOSEST.column in cols:
        close = np.asarray(measure_values(CLOSEST, cols[CLOSEST.column]), dtype=float)
        out[f"{CLOSEST.prefix}_mean_{CLOSEST.unit}"] = float(close.mean())
        out[f"{CLOSEST.prefix}_max_{CLOSEST.unit}"] = float(close.max())
    for name, column in CONSTRAINT_FLAGS.items():
        flags = cols[column] if column in cols else np.zeros(n, dtype=bool)
        out[f"violation_{name}_rate"] = float(np.mean(np.asarray(flags, dtype=bool)))
    return out


def summarise_episodes(infos: Sequence[Mapping[str, Any]]) -> dict[str, float]:
    """:func:`summarise_columns` of end-of-episode infos (see :func:`episode_columns`)."""
    return summarise_columns(episode_columns(infos))
