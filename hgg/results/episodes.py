"""Reading per-episode results: ``episodes.csv`` files, checked before any table is made.

A results folder holds one ``episodes.csv`` per controller (``policy/``, ``lqr/``, ``npc/``,
and ``policy_e/`` for the policy on the LQR's cases), each written by ``hgg eval`` with a
``provenance.json`` beside it. :func:`read_episodes` refuses a file that is truncated,
damaged or from another run, with a message naming the file; :func:`read_run` reads one
controller's episodes from a results folder.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pandas as pd

from hgg.common.errors import UsageError
from hgg.common.results_folder import PROVENANCE_NAME
from hgg.model.episode_summary import CONSTRAINT_FLAGS, RATES

__all__ = ["REQUIRED_COLUMNS", "read_episodes", "read_run"]

REQUIRED_COLUMNS: tuple[str, ...] = (
    "scenario", "episode", "miss_m", "alt_err_m", "speed_err_mps", "success", "violation",
    "viol_heating", "viol_dyn_pressure", "viol_load", "peak_heating_w_m2",
    "peak_dyn_pressure_pa", "peak_load_mps2", "path_count", "heating_sum", "heating_sumsq",
    "dyn_pressure_sum", "dyn_pressure_sumsq", "load_sum", "load_sumsq",
)
"""Columns of ``episodes.csv`` the tables are made from; none may be empty."""
_FLAGS = (*RATES, *CONSTRAINT_FLAGS.values())  # the flags of hgg.model.episode_summary


def read_episodes(path: str | os.PathLike[str]) -> pd.DataFrame:
    """Read and check an ``episodes.csv`` before any table is made from it.

    The columns of :data:`REQUIRED_COLUMNS` must be there and filled (a truncated file
    leaves empty cells, which would otherwise count as successes), the flags must be
    true/false, and when ``provenance.json`` lies beside the file, every scenario it lists
    must have exactly its number of episodes (and no other scenario any).

    Raises:
        UsageError: naming the file and what is wrong with it.
    """
    f = Path(path)
    try:
        df = pd.read_csv(f)
    except (OSError, ValueError, pd.errors.ParserError) as exc:
        raise UsageError(f"{f}: cannot be read as CSV ({' '.join(str(exc).split())})") from None
    missing = [c for c in REQUIRED_COLUMNS if c not in df.columns]
    if missing:
        raise UsageError(f"{f}: missing columns {', '.join(missing)}; expected an episodes.csv "
                         "written by hgg eval")
    if df.empty:
        raise UsageError(f"{f}: holds no episodes")
    bad = df[list(REQUIRED_COLUMNS)].isna().any(axis=1)
    if bad.any():
        line = int(np.flatnonzero(bad.to_numpy())[0]) + 2  # 1-based, after the header
        cols = [c for c in REQUIRED_COLUMNS if pd.isna(df.loc[bad.idxmax(), c])]
        raise UsageError(f"{f}: {int(bad.sum())} rows with empty cells (first: line {line}, "
                         f"{', '.join(cols[:4])}); the file is truncated or damaged, rerun "
                         "the evaluation")
    for c in _FLAGS:
        vals = df[c]
        if vals.dtype != bool:
            txt = vals.astype(str).str.strip().str.lower()
            if not txt.isin(("true", "false", "1", "0", "1.0", "0.0")).all():
                raise UsageError(f"{f}: column {c} must hold True/False")
            df[c] = txt.isin(("true", "1", "1.0"))
    _check_counts(f, df)
    return df


def _check_counts(f: Path, df: pd.DataFrame) -> None:
    """Refuse ``df`` (read from ``f``) when its episode counts differ from its provenance's.

    A file with no ``provenance.json`` beside it, or one whose provenance does not list its
    scenarios and episode count, is not checked (older runs lack them).

    Raises:
        UsageError: the provenance is not JSON, a scenario has another number of episodes,
            or a scenario is not in the run.
    """
    prov_file = f.parent / PROVENANCE_NAME
    if not prov_file.exists():
        return
    try:
        prov = json.loads(prov_file.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise UsageError(f"{prov_file}: not readable JSON ({exc})") from None
    want = prov.get("episodes_per_scenario")
    names = prov.get("scenarios")
    if not isinstance(want, int) or not isinstance(names, list):
        return
    counts = df.groupby("scenario", sort=False).size()
    wrong = [f"{s}: {int(counts.get(s, 0))}" for s in names if int(counts.get(s, 0)) != want]
    extra = [s for s in counts.index if s not in names]
    if wrong or extra:
        raise UsageError(
            f"{f}: episode counts do not match {prov_file.name} ({want} per scenario): "
            + "; ".join(wrong + [f"{s}: not in the run" for s in extra])
            + "; the file is truncated or from another run, rerun the evaluation")


def read_run(results: Path, label: str) -> pd.DataFrame | None:
    """One controller's checked episodes from a results folder.

    Args:
        results: the results folder.
        label: ``policy``, ``lqr`` or ``npc``. For the policy, the ``policy_e`` rows (the
            policy on the LQR cases, from ``hgg eval-lqr --with-policy``) of scenarios
            ``policy`` lacks are added.

    Returns:
        The frame of ``results/label/episodes.csv`` (:func:`read_episodes`); None when the
        controller has no episodes there.
    """
    f = results / label / "episodes.csv"
    df = read_episodes(f) if f.exists() else None
    extra = results / "policy_e" / "episodes.csv"
    if label == "policy" and extra.exists():
        e = read_episodes(extra)
        if df is not None:
            e = e[~e["scenario"].isin(set(df["scenario"]))]
        df = e if df is None else pd.concat([df, e], ignore_index=True)
    return df
