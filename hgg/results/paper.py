"""The paper's published result rows (Gaudet et al. 2020, Tables 7, 8, 10 and 11), as data.

Numbers are transcribed from the paper as printed, in its units: metres, m/s, per cent;
heating rate in kW/m^2 (the paper's column says "KW/s"; the limit, 3000, is Eq. 8a's
3.0e6 W/m^2 in kW/m^2), load in m/s^2, dynamic pressure in Pa.

The accuracy tables' altitude-error column is headed "|Alt Err|", but some of its means are
far below their standard deviations (Short: mean 10 m, sd 105 m, max 763 m), which is
impossible for a magnitude with that spread unless almost all of it sits near zero; the
paper may have averaged signed errors. :mod:`hgg.results.summary` reports magnitudes as the
header says and also gives the signed means in the CSV.
"""

from __future__ import annotations

import pandas as pd

__all__ = [
    "ACCURACY_COLUMNS",
    "CONSTRAINT_COLUMNS",
    "TABLE7",
    "TABLE8",
    "TABLE10",
    "TABLE11",
    "PAPER_LABEL",
    "accuracy_frame",
    "constraint_frame",
]

ACCURACY_COLUMNS: tuple[str, ...] = (
    "miss_mean", "miss_sd", "miss_max",
    "alt_mean", "alt_sd", "alt_max",
    "speed_mean", "speed_sd", "speed_max",
    "success_pct", "violation_pct",
)
"""Columns of an accuracy table: miss [m], |altitude error| [m], |speed error| [m/s]
(mean, standard deviation, maximum each), success and violation rates [%]."""

CONSTRAINT_COLUMNS: tuple[str, ...] = ("mean", "sd", "max", "limit")
"""Columns of a constraint table (statistics over all time steps, and the limit)."""

CONSTRAINTS: tuple[str, ...] = ("heating", "load", "dyn_pressure")
"""Rows of a constraint table, in the paper's order."""

# Table 7: meta-RL performance, 5000 episodes per case.
TABLE7: dict[str, tuple[float, ...]] = {
    "Ideal": (19, 0, 19, 26, 0, 26, 18, 0, 18, 100.0, 0.0),
    "ICV": (47, 20, 99, 13, 43, 191, 33, 17, 110, 100.0, 0.0),
    "Optim": (47, 20, 135, 40, 95, 585, 44, 37, 227, 100.0, 0.0),
    "Divert=1.0-480": (49, 23, 369, 20, 117, 2369, 40, 44, 279, 99.88, 0.0),
    "Divert=1.0-720": (49, 23, 470, 48, 107, 797, 49, 43, 260, 100.0, 0.0),
    "PV=5": (50, 26, 1047, 47, 127, 747, 46, 51, 424, 99.98, 0.0),
    "PV=10": (74, 100, 3891, 70, 263, 6658, 352, 96, 1274, 99.90, 0.1),
    "Short": (49, 21, 151, 10, 105, 763, 33, 42, 206, 100.0, 0.0),
    "SN=1": (48, 26, 1178, 34, 99, 589, 42, 38, 229, 99.98, 0.0),
    "MV/SV=10%": (53, 23, 164, 42, 100, 556, 44, 57, 276, 100.0, 0.0),
}

# Table 8: meta-RL constraint statistics, "Optim" case (heating kW/m^2, load m/s^2, q Pa).
TABLE8: dict[str, tuple[float, float, float, float]] = {
    "heating": (678, 258, 2575, 3000),
    "load": (6.5, 5.1, 47.0, 68.7),
    "dyn_pressure": (4582, 8042, 42635, 50000),
}

# Table 10: LQR tracking the GPOPS-II trajectory. The paper's "Ideal" row is flown without
# actuator lag, which is hgg's "Ideal-E"; the keys are hgg scenario names.
TABLE10: dict[str, tuple[float, ...]] = {
    "Ideal-E": (69, 0, 69, 24, 0, 24, 0, 0, 0, 100.0, 0.0),
    "ICV-E": (145, 95, 352, 183, 581, 2497, 1, 1.2, 22, 89.2, 3.5),
    "Optim-E": (1234, 1340, 13004, 298, 1522, 8238, 1, 18, 189, 39.5, 8.9),
    "PV=5-E": (3053, 6090, 232920, 728, 2786, 15000, 27, 75, 1192, 19.75, 42.1),
}

# Table 11: LQR constraint statistics, "Optim-E" case.
TABLE11: dict[str, tuple[float, float, float, float]] = {
    "heating": (591, 469, 3307, 3000),
    "load": (8.1, 12.6, 110.9, 68.7),
    "dyn_pressure": (3567, 7847, 97330, 50000),
}

PAPER_LABEL: dict[str, str] = {"Ideal-E": "Ideal"}
"""hgg scenario name -> the paper's row label, where they differ."""


def accuracy_frame(table: dict[str, tuple[float, ...]]) -> pd.DataFrame:
    """A published accuracy table (:data:`TABLE7` or :data:`TABLE10`) as a DataFrame.

    Returns:
        Index: hgg scenario names; columns: :data:`ACCURACY_COLUMNS`.
    """
    df = pd.DataFrame.from_dict(table, orient="index", columns=list(ACCURACY_COLUMNS))
    df.index.name = "scenario"
    return df.astype(float)


def constraint_frame(table: dict[str, tuple[float, float, float, float]]) -> pd.DataFrame:
    """A published constraint table (:data:`TABLE8` or :data:`TABLE11`) as a DataFrame.

    Returns:
        Index: ``heating`` [kW/m^2], ``load`` [m/s^2], ``dyn_pressure`` [Pa]; columns:
        :data:`CONSTRAINT_COLUMNS`.
    """
    df = pd.DataFrame.from_dict(table, orient="index", columns=list(CONSTRAINT_COLUMNS))
    df.index.name = "constraint"
    return df.astype(float)
