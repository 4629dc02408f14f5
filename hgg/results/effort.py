"""The control-effort table: how hard each controller works the bank, per scenario.

Two per-episode columns of ``episodes.csv`` (:data:`hgg.evaluation.EPISODE_COLUMNS`) measure
the effort: ``bank_reversals``, the sign changes of the bank angle beyond a 1 deg dead band,
and ``bank_rate_rms_deg_s``, the RMS of the bank rate over the episode's guidance steps
[deg/s]. :func:`effort_stats` reduces one controller's episodes per scenario to the mean
number of reversals (with its Student-t 95 % interval and the largest count) and the mean
bank-rate RMS (with its interval); :func:`effort_table` puts several controllers side by side
and :func:`effort_sentence` reads the table in one sentence for the results page.

An ``episodes.csv`` written before the effort columns existed lacks them: its rows print
dashes (NaN in the CSV) rather than failing.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd

from hgg.results.stats import mean_ci
from hgg.results.summary import compare, scenario_order

__all__ = ["EFFORT_COLUMNS", "EFFORT_MD", "EFFORT_SOURCES", "effort_sentence", "effort_stats",
           "effort_table"]

EFFORT_COLUMNS: tuple[str, ...] = (
    "reversals_mean", "reversals_lo95", "reversals_hi95", "reversals_max",
    "bank_rate_rms_mean", "bank_rate_rms_lo95", "bank_rate_rms_hi95", "episodes",
)
"""Columns of the effort table: bank reversals per episode (mean, Student-t 95 % interval of
the mean, largest), bank-rate RMS [deg/s] (mean over episodes and its interval), and n."""

EFFORT_MD: dict[str, str] = {
    "reversals_mean": "Bank reversals μ", "reversals_ci": "Reversals 95 % CI",
    "reversals_max": "Reversals max", "bank_rate_rms_mean": "Bank-rate RMS μ (deg/s)",
    "bank_rate_rms_ci": "Bank-rate RMS 95 % CI", "episodes": "n",
}
"""Effort column -> Markdown header (each ``*_lo95``/``*_hi95`` pair prints as ``*_ci``)."""

EFFORT_SOURCES: dict[str, str] = {"policy": "hgg meta-RL", "lqr": "hgg LQR", "npc": "hgg NPC"}
"""Results-folder label -> the source name the effort table gives its rows."""

_IN_WORDS = {"hgg meta-RL": "the meta-RL policy", "hgg LQR": "the LQR", "hgg NPC": "the NPC"}
_PREFERRED_CASES = ("Optim", "Optim-E")  # the cases the page's other tables dwell on


def _mean_row(values: pd.Series, stem: str) -> dict[str, float]:
    """Mean, 95 % interval (and for counts the maximum) of one effort column's values."""
    x = values.dropna().to_numpy(dtype=float)
    lo, hi = mean_ci(x)
    row = {f"{stem}_mean": float(x.mean()) if x.size else math.nan,
           f"{stem}_lo95": lo, f"{stem}_hi95": hi}
    if stem == "reversals":
        row["reversals_max"] = float(x.max()) if x.size else math.nan
    return row


def _column(d: pd.DataFrame, name: str) -> pd.Series:
    """Column ``name`` of ``d``; all NaN where an older file lacks it."""
    return d[name] if name in d.columns else pd.Series(np.nan, index=d.index)


def effort_stats(df: pd.DataFrame) -> pd.DataFrame:
    """One controller's control effort per scenario.

    Args:
        df: a per-episode frame (``scenario`` and, when it has them, ``bank_reversals`` and
            ``bank_rate_rms_deg_s`` [deg/s]; a frame without them gives NaN statistics).

    Returns:
        Index: scenario (order of first appearance); columns :data:`EFFORT_COLUMNS`.
        ``episodes`` counts every episode of the scenario; the statistics skip empty cells.
    """
    rows = {}
    for name in scenario_order(df):
        d = df[df["scenario"] == name]
        rows[name] = {**_mean_row(_column(d, "bank_reversals"), "reversals"),
                      **_mean_row(_column(d, "bank_rate_rms_deg_s"), "bank_rate_rms"),
                      "episodes": len(d)}
    out = pd.DataFrame.from_dict(rows, orient="index", columns=list(EFFORT_COLUMNS))
    out.index.name = "scenario"
    return out


def effort_table(frames: Mapping[str, pd.DataFrame], order: Sequence[str] | None = None
                 ) -> pd.DataFrame:
    """Several controllers' control effort, the controllers' rows of each scenario together.

    Args:
        frames: source name (e.g. ``"hgg meta-RL"``) -> that controller's per-episode frame.
        order: scenarios in the order wanted (default: the first frame's order, then those
            only the others have).

    Returns:
        A frame with a (scenario, source) index and :data:`EFFORT_COLUMNS`; a controller
        that did not fly a scenario has no row for it.
    """
    stats = {k: effort_stats(v) for k, v in frames.items()}
    return compare(stats, order=order, columns=EFFORT_COLUMNS)


def _case_for_sentence(table: pd.DataFrame) -> str | None:
    """The case the page's sentence reads: the one most controllers have effort for
    ("Optim", then "Optim-E", then the table's order on ties); None if none has any."""
    have = table["reversals_mean"].notna()
    counts = have.groupby(level=0, sort=False).sum()
    counts = counts[counts > 0]
    if counts.empty:
        return None
    cases = list(counts.index)

    def rank(c: str) -> tuple[int, int, int]:
        pref = _PREFERRED_CASES.index(c) if c in _PREFERRED_CASES else len(_PREFERRED_CASES)
        return -int(counts[c]), pref, cases.index(c)

    return str(min(cases, key=rank))


def effort_sentence(table: pd.DataFrame) -> str:
    """One sentence reading an :func:`effort_table`: each controller's mean reversals per
    episode and mean bank-rate RMS on one case, or a note that the files lack the columns."""
    case = _case_for_sentence(table)
    if case is None:
        return ("The per-episode files predate the effort columns (`bank_reversals`, "
                "`bank_rate_rms_deg_s`): rerun the evaluations (`make eval-all`) to fill "
                "this table.")
    rows = table.xs(case, level=0)
    parts = []
    for source, r in rows.iterrows():
        if not math.isfinite(float(r["reversals_mean"])):
            continue
        who = _IN_WORDS.get(str(source), str(source))
        parts.append(f"{who} {float(r['reversals_mean']):.1f} "
                     f"(bank-rate RMS {float(r['bank_rate_rms_mean']):.1f} deg/s)")
    listed = parts[0] if len(parts) == 1 else ", ".join(parts[:-1]) + " and " + parts[-1]
    return f"Mean bank reversals per episode on \"{case}\": {listed}."
