"""The comparison tables of a results folder: Tables 7, 8, 10 and 11, ours beside the paper's.

Beside them, ``tables/effort`` holds every controller's control effort (bank reversals and
bank-rate RMS per episode, :mod:`hgg.results.effort`), which the paper does not tabulate.

:func:`write_run_tables` writes one run's accuracy and constraint tables beside the paper's
(``hgg eval``); :func:`build_tables` rebuilds every table of a saved results folder into its
``tables/`` folder, with the policy, the LQR and the NPC baseline side by side, and returns
the frames for the results page (:mod:`hgg.results.page`). The statistics are
:mod:`hgg.results.summary`'s, the files :func:`hgg.results.display.write_table`'s.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from hgg.common.atomic import atomic_path
from hgg.results import paper
from hgg.results.display import (
    ACC_MD,
    ACC_TEX,
    CON_MD,
    CONSTRAINT_LABEL,
    display_frame,
    write_table,
)
from hgg.results.effort import EFFORT_MD, EFFORT_SOURCES, effort_table
from hgg.results.episodes import read_run
from hgg.results.summary import (
    accuracy_stats,
    compare,
    constraint_stats,
    scenario_order,
    shortfalls,
)

__all__ = [
    "ACC_COLUMNS",
    "CON_COLUMNS",
    "PEAK_COLUMNS",
    "accuracy_markdown",
    "write_run_tables",
    "build_tables",
]

# Every accuracy table shows n, the rates' 95 % intervals, the CEPs and the signed means
# (the paper's rows have none of these to show: dashes).
ACC_COLUMNS: list[str] = list(paper.ACCURACY_COLUMNS) + [
    "success_lo95", "success_hi95", "violation_lo95", "violation_hi95", "cep50_m", "cep90_m",
    "alt_signed_mean", "speed_signed_mean", "episodes"]
"""Columns of every accuracy table: the paper's, then n, intervals, CEPs and signed means."""

CON_COLUMNS: list[str] = ["mean", "sd", "max", "limit", "episodes"]
"""Columns of a constraint table over all time steps (the paper's, then n)."""

PEAK_COLUMNS: list[str] = ["peak_mean", "peak_sd", "peak_max", "limit", "over_limit_pct",
                           "episodes"]
"""Columns of a constraint table of per-episode peaks."""


def accuracy_markdown(df: pd.DataFrame) -> str:
    """A quick Markdown accuracy table of a per-episode frame (printed by ``hgg eval``)."""
    acc = accuracy_stats(df)[ACC_COLUMNS]
    return display_frame(acc, ACC_MD, ["Case"]).to_markdown(index=False, disable_numparse=True)


def _paper_accuracy(label: str) -> pd.DataFrame:
    return paper.accuracy_frame(paper.TABLE10 if label == "lqr" else paper.TABLE7)


def _paper_constraints(label: str) -> pd.DataFrame:
    return paper.constraint_frame(paper.TABLE11 if label == "lqr" else paper.TABLE8)


def _constraint_scenario(df: pd.DataFrame, label: str) -> str:
    """The scenario of the constraint table: "Optim" ("Optim-E" for the LQR), else the first."""
    names = scenario_order(df)
    want = "Optim-E" if label == "lqr" else "Optim"
    return want if want in names else names[0]


def write_run_tables(df: pd.DataFrame, out_dir: str | os.PathLike[str],
                     label: str = "policy") -> list[Path]:
    """The accuracy and constraint tables of one run, beside the paper's, into ``out_dir``.

    Policy runs give ``table7`` and ``table8``, LQR runs ``table10`` and ``table11``; the
    constraint table is for "Optim" ("Optim-E"), or the first scenario when it is absent.
    ``constraints_all.csv`` holds the constraint statistics of every scenario.

    Args:
        df: the run's per-episode frame.
        out_dir: folder to write into.
        label: ``policy``, ``lqr`` or ``npc`` (which paper table, and the captions).

    Returns:
        The paths written.
    """
    out = Path(out_dir)
    t_acc, t_con = ("table10", "table11") if label == "lqr" else ("table7", "table8")
    name = {"lqr": "LQR", "npc": "NPC"}.get(label, "meta-RL")
    acc = accuracy_stats(df)
    cmp_acc = compare({"hgg": acc, "paper": _paper_accuracy(label)}, order=list(acc.index),
                      columns=ACC_COLUMNS)
    paths = write_table(cmp_acc, out / t_acc, rename=ACC_MD, tex_rename=ACC_TEX,
                        index_names=("Case", "Source"),
                        caption=f"{name} performance, hgg beside the paper")
    scen = _constraint_scenario(df, label)
    con = constraint_stats(df, scen)
    paths += _write_constraints(con, _paper_constraints(label), out / t_con,
                                f"{name} constraint statistics (\"{scen}\")")
    allc = pd.concat({s: constraint_stats(df, s) for s in scenario_order(df)}, names=["scenario"])
    with atomic_path(out / "constraints_all.csv") as tmp:
        allc.reset_index().to_csv(tmp, index=False, lineterminator="\n")
    paths.append(out / "constraints_all.csv")
    return paths


def _write_constraints(con: pd.DataFrame, published: pd.DataFrame | None, stem: Path,
                       caption: str, extra: Mapping[str, pd.DataFrame] | None = None
                       ) -> list[Path]:
    """Write a constraint table (ours, the paper's, ``extra`` sources) and its peaks table."""
    sources = {"hgg": con[CON_COLUMNS]}
    if published is not None:
        sources["paper"] = published
    for k, v in (extra or {}).items():
        sources[k] = v[CON_COLUMNS]
    cmp_con = compare(sources, order=list(paper.CONSTRAINTS), columns=CON_COLUMNS)
    cmp_con = cmp_con.rename(index=CONSTRAINT_LABEL, level=0)
    paths = write_table(cmp_con, stem, rename=CON_MD, index_names=("Constraint", "Source"),
                        caption=caption + ", all time steps")
    peaks = con[PEAK_COLUMNS].rename(index=CONSTRAINT_LABEL)
    paths += write_table(peaks, stem.parent / f"{stem.name}_peaks", rename=CON_MD,
                         index_names=("Constraint",),
                         caption=caption + ", per-episode peaks")
    return paths


def _npc_acc(npc: pd.DataFrame | None, rows: Sequence[str]) -> dict[str, pd.DataFrame]:
    """``{"hgg NPC": accuracy rows}`` of the NPC baseline's scenarios among ``rows``."""
    d = None if npc is None else npc[npc["scenario"].isin(rows)]
    return {} if d is None or d.empty else {"hgg NPC": accuracy_stats(d)}


def _npc_con(npc: pd.DataFrame | None, scen: str, full: bool = False) -> dict[str, pd.DataFrame]:
    """``{"hgg NPC": constraint statistics}`` of the NPC baseline on ``scen``, if flown."""
    if npc is None or scen not in set(npc["scenario"]):
        return {}
    c = constraint_stats(npc, scen)
    return {"hgg NPC": c if full else c[CON_COLUMNS]}


def _write_shortfalls(sf: pd.DataFrame, path: Path) -> None:
    with atomic_path(path) as tmp:
        sf.to_csv(tmp, index=False, lineterminator="\n")


def _policy_tables(pol: pd.DataFrame, npc: pd.DataFrame | None, results: Path
                   ) -> dict[str, Any]:
    """Tables 7 and 8 of the policy (and the NPC baseline's rows) into ``results/tables``."""
    out = results / "tables"
    got: dict[str, Any] = {}
    write_run_tables(pol, results / "policy", "policy")
    acc = accuracy_stats(pol)
    got["acc_policy"] = acc
    p7 = paper.accuracy_frame(paper.TABLE7)
    t7_rows = [s for s in acc.index if s in p7.index] or list(acc.index)
    got["table7"] = compare({"hgg": acc, "paper": p7, **_npc_acc(npc, t7_rows)},
                            order=t7_rows, columns=ACC_COLUMNS)
    write_table(got["table7"], out / "table7", rename=ACC_MD, tex_rename=ACC_TEX,
                index_names=("Case", "Source"),
                caption="Meta-RL performance (Table 7), hgg beside the paper")
    extra_rows = [s for s in acc.index if s not in t7_rows]
    if extra_rows:
        got["policy_other"] = acc.loc[extra_rows, ACC_COLUMNS]
    scen = _constraint_scenario(pol, "policy")
    got["con_policy"] = constraint_stats(pol, scen)
    got["con_policy_scenario"] = scen
    _write_constraints(got["con_policy"], paper.constraint_frame(paper.TABLE8),
                       out / "table8", f"Meta-RL constraint statistics (\"{scen}\")")
    got["table8"] = compare({"hgg": got["con_policy"][CON_COLUMNS],
                             "paper": paper.constraint_frame(paper.TABLE8),
                             **_npc_con(npc, scen)},
                            order=list(paper.CONSTRAINTS), columns=CON_COLUMNS)
    got["shortfalls_policy"] = shortfalls(acc, p7)
    _write_shortfalls(got["shortfalls_policy"], out / "shortfalls_policy.csv")
    return got


def _lqr_tables(lqr: pd.DataFrame, pol: pd.DataFrame | None, npc: pd.DataFrame | None,
                results: Path) -> dict[str, Any]:
    """Tables 10 and 11 of the LQR, with the policy's and the NPC's rows, into ``tables/``."""
    out = results / "tables"
    got: dict[str, Any] = {}
    write_run_tables(lqr, results / "lqr", "lqr")
    acc = accuracy_stats(lqr)
    got["acc_lqr"] = acc
    p10 = paper.accuracy_frame(paper.TABLE10)
    sources = {"hgg LQR": acc, "paper LQR": p10}
    if pol is not None:
        pol_e = pol[pol["scenario"].isin(acc.index)]
        if not pol_e.empty:
            sources["hgg meta-RL"] = accuracy_stats(pol_e)
    sources.update(_npc_acc(npc, list(acc.index)))
    got["table10"] = compare(sources, order=list(acc.index), columns=ACC_COLUMNS)
    write_table(got["table10"], out / "table10", rename=ACC_MD, tex_rename=ACC_TEX,
                index_names=("Case", "Source"),
                caption="LQR performance (Table 10), hgg beside the paper and the policy")
    scen = _constraint_scenario(lqr, "lqr")
    got["con_lqr"] = constraint_stats(lqr, scen)
    got["con_lqr_scenario"] = scen
    extra = {}
    if pol is not None and scen in set(pol["scenario"]):
        extra["hgg meta-RL"] = constraint_stats(pol, scen)
    extra.update({k: v for k, v in _npc_con(npc, scen, full=True).items()})
    _write_constraints(got["con_lqr"], paper.constraint_frame(paper.TABLE11),
                       out / "table11", f"LQR constraint statistics (\"{scen}\")", extra)
    got["table11"] = compare(
        {"hgg LQR": got["con_lqr"][CON_COLUMNS],
         "paper LQR": paper.constraint_frame(paper.TABLE11),
         **{k: v[CON_COLUMNS] for k, v in extra.items()}},
        order=list(paper.CONSTRAINTS), columns=CON_COLUMNS)
    got["shortfalls_lqr"] = shortfalls(acc, p10)
    _write_shortfalls(got["shortfalls_lqr"], out / "shortfalls_lqr.csv")
    return got


def _effort_tables(runs: Mapping[str, pd.DataFrame | None], results: Path) -> dict[str, Any]:
    """The control-effort table of every controller flown into ``tables/effort``."""
    frames = {EFFORT_SOURCES[k]: v for k, v in runs.items() if v is not None}
    order: list[str] = []
    for df in frames.values():
        order += [s for s in scenario_order(df) if s not in order]
    table = effort_table(frames, order)
    write_table(table, results / "tables" / "effort", rename=EFFORT_MD,
                index_names=("Case", "Source"),
                caption="Control effort: bank reversals and bank-rate RMS per episode")
    return {"effort": table}


def build_tables(results_dir: str | os.PathLike[str]) -> dict[str, Any]:
    """Rebuild every table from ``results/policy`` and ``results/lqr`` into ``results/tables``.

    Args:
        results_dir: the results folder (``policy/``, ``lqr/``, optionally ``npc/`` and
            ``policy_e/``, each with an ``episodes.csv``).

    Returns:
        A dict of the frames (``acc_policy``, ``con_policy``, ``acc_lqr``, ``con_lqr``,
        comparison frames ``table7`` ... ``table11``, ``shortfalls_policy`` /
        ``shortfalls_lqr`` and ``effort``, the control effort of every controller flown,
        :mod:`hgg.results.effort`) for the results page; absent results give absent keys.

    Raises:
        FileNotFoundError: neither the policy's nor the LQR's episodes are there.
        UsageError: an ``episodes.csv`` is damaged (:func:`~hgg.results.episodes.read_episodes`).
    """
    results = Path(results_dir)
    pol, lqr = read_run(results, "policy"), read_run(results, "lqr")
    npc = read_run(results, "npc")  # the NPC baseline (hgg.baselines.npc), rows beside the others
    if pol is None and lqr is None:
        raise FileNotFoundError(
            f"no results under {results}: expected {results}/policy/episodes.csv or "
            f"{results}/lqr/episodes.csv (run `hgg eval-all` or `hgg eval-lqr` first)")
    got: dict[str, Any] = {}
    if pol is not None:
        got.update(_policy_tables(pol, npc, results))
    if lqr is not None:
        got.update(_lqr_tables(lqr, pol, npc, results))
    got.update(_effort_tables({"policy": pol, "lqr": lqr, "npc": npc}, results))
    return got
