"""Tables 7, 8, 10 and 11 from per-episode results, beside the paper's, and the results page.

Statistics (all with pandas):

* **Accuracy** (Tables 7 and 10), per scenario: mean, standard deviation and maximum of the
  miss distance [m], of |altitude error| [m] and of |speed error| [m/s]; success rate (miss
  < 1 km and |altitude error| < 1 km) and violation rate (any path constraint exceeded at
  any integration step) in per cent. Standard deviations are population values (ddof = 0),
  so a single-episode scenario has sd 0 as the paper's "Ideal" rows do. Beside them: the
  episode count n; Wilson 95 % intervals of the success and violation rates and Student-t
  95 % intervals of the three means (:mod:`hgg.results.stats`); CEP50 and CEP90 [m], the radii about
  the target holding 50 % and 90 % of the impacts in the target-centred North-East frame of
  Fig. 6; and the signed means of the altitude and speed errors, the bias the magnitudes hide
  (see :mod:`hgg.results.paper`).
* **Shortfalls**: a row falls short of the paper's only where the paper's value lies outside
  our 95 % interval on the worse side (maxima, which have no interval, are compared as
  printed).
* **Constraints** (Tables 8 and 11), per scenario: mean and standard deviation of the heating
  rate [kW/m^2], load [m/s^2] and dynamic pressure [Pa] over *all guidance steps of all
  episodes*, pooled exactly from each episode's sums and sums of squares, as the paper's
  statistics are over all time steps; "max" is the largest per-episode peak (peaks are taken
  at every integration step, so no spike between guidance steps is missed). Also the
  per-episode peaks' mean, sd and max, and the share of episodes over each limit.

Writers produce Markdown (``.md``), CSV (``.csv``, full precision) and LaTeX (``.tex``), all
written atomically. ``hgg tables`` rebuilds every table and ``docs/results.md`` from a saved
results folder without flying any episode.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import shutil
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from hgg.cli import args as checks

from hgg.results import paper
from hgg.common.errors import UsageError
from hgg.common.atomic import atomic_path, atomic_write_text
from hgg.common.results_folder import PROVENANCE_NAME
from hgg.results.stats import cep, mean_ci, wilson

__all__ = [
    "accuracy_stats",
    "constraint_stats",
    "compare",
    "shortfalls",
    "write_table",
    "write_run_tables",
    "build_tables",
    "render_page",
    "accuracy_markdown",
    "add_arguments",
    "run",
]

# Limits used when a frame does not say otherwise: Eq. 8 (heating in kW/m^2).
DEFAULT_LIMITS: dict[str, float] = {"heating": 3000.0, "load": 7 * 9.81, "dyn_pressure": 5.0e4}
_SCALE = {"heating": 1e-3, "load": 1.0, "dyn_pressure": 1.0}  # CSV units -> table units
_PEAK = {"heating": "peak_heating_w_m2", "load": "peak_load_mps2",
         "dyn_pressure": "peak_dyn_pressure_pa"}
_VIOL = {"heating": "viol_heating", "load": "viol_load", "dyn_pressure": "viol_dyn_pressure"}
CONSTRAINT_LABEL = {"heating": "Heating rate (kW/m^2)", "load": "Load (m/s^2)",
                    "dyn_pressure": "Dynamic pressure (Pa)"}

ACC_MD = {
    "miss_mean": "Miss μ (m)", "miss_sd": "Miss σ", "miss_max": "Miss max",
    # Markdown table cells cannot hold a bare "|"; "\\|" renders as one.
    "alt_mean": "\\|Alt err\\| μ (m)", "alt_sd": "\\|Alt err\\| σ",
    "alt_max": "\\|Alt err\\| max",
    "speed_mean": "\\|V err\\| μ (m/s)", "speed_sd": "\\|V err\\| σ",
    "speed_max": "\\|V err\\| max",
    "success_pct": "Success %", "violation_pct": "Violation %", "episodes": "n",
    "success_ci": "Success 95 % CI", "violation_ci": "Violation 95 % CI",
    "cep50_m": "CEP50 (m)", "cep90_m": "CEP90 (m)",
    "alt_signed_mean": "Alt err μ signed (m)", "speed_signed_mean": "V err μ signed (m/s)",
}
ACC_TEX = {
    "miss_mean": ("Miss (m)", r"$\mu$"), "miss_sd": ("Miss (m)", r"$\sigma$"),
    "miss_max": ("Miss (m)", "Max"),
    "alt_mean": (r"$|$Alt Err$|$ (m)", r"$\mu$"), "alt_sd": (r"$|$Alt Err$|$ (m)", r"$\sigma$"),
    "alt_max": (r"$|$Alt Err$|$ (m)", "Max"),
    "speed_mean": (r"$|V_{err}|$ (m/s)", r"$\mu$"),
    "speed_sd": (r"$|V_{err}|$ (m/s)", r"$\sigma$"),
    "speed_max": (r"$|V_{err}|$ (m/s)", "Max"),
    "success_pct": ("Success", r"\%"), "violation_pct": ("Violation", r"\%"),
    "episodes": ("$n$", ""),
    "success_ci": ("Success", r"95\,\% CI"), "violation_ci": ("Violation", r"95\,\% CI"),
    "cep50_m": ("CEP (m)", "50"), "cep90_m": ("CEP (m)", "90"),
    "alt_signed_mean": ("Alt Err (m)", r"signed $\mu$"),
    "speed_signed_mean": (r"$V_{err}$ (m/s)", r"signed $\mu$"),
}
CON_MD = {"mean": "μ", "sd": "σ", "max": "Max", "limit": "Limit",
          "peak_mean": "Peak μ", "peak_sd": "Peak σ", "peak_max": "Peak max",
          "over_limit_pct": "Episodes over limit %", "episodes": "n"}


# -- statistics --------------------------------------------------------------------------------
def _order(df: pd.DataFrame) -> list[str]:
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
    work = pd.DataFrame({
        "scenario": df["scenario"],
        "miss": df["miss_m"].astype(float),
        "alt": df["alt_err_m"].astype(float).abs(),
        "speed": df["speed_err_mps"].astype(float).abs(),
        "alt_s": df["alt_err_m"].astype(float),
        "speed_s": df["speed_err_mps"].astype(float),
        "success": df["success"].astype(bool).astype(float) * 100.0,
        "violation": df["violation"].astype(bool).astype(float) * 100.0,
    })
    g = work.groupby("scenario", sort=False)
    out = pd.DataFrame(index=pd.Index(_order(df), name="scenario"))
    for key in ("miss", "alt", "speed"):
        out[f"{key}_mean"] = g[key].mean()
        out[f"{key}_sd"] = g[key].std(ddof=0)
        out[f"{key}_max"] = g[key].max()
    out["success_pct"] = g["success"].mean()
    out["violation_pct"] = g["violation"].mean()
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
        for key in ("success", "violation"):
            k = float((d[key] > 0).sum())
            row[f"{key}_lo95"], row[f"{key}_hi95"] = wilson(k, n)
        for key in ("miss", "alt", "speed"):
            row[f"{key}_mean_lo95"], row[f"{key}_mean_hi95"] = mean_ci(d[key].to_numpy())
        row["cep50_m"] = cep(d["north"], d["east"], 0.5)
        row["cep90_m"] = cep(d["north"], d["east"], 0.9)
        extra[name] = row
    ext = pd.DataFrame.from_dict(extra, orient="index")
    for c in INTERVAL_COLUMNS:
        out[c] = ext[c]
    return out


INTERVAL_COLUMNS: tuple[str, ...] = (
    "success_lo95", "success_hi95", "violation_lo95", "violation_hi95",
    "miss_mean_lo95", "miss_mean_hi95", "alt_mean_lo95", "alt_mean_hi95",
    "speed_mean_lo95", "speed_mean_hi95", "cep50_m", "cep90_m",
)
"""Columns :func:`accuracy_stats` adds after the paper's: 95 % bounds and CEPs."""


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
            "over_limit_pct": float(d[_VIOL[c]].astype(bool).mean() * 100.0),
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
                ra = float(_num(a, c, _decimals_like(b, c)))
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


# -- formatting and writers --------------------------------------------------------------------
def _num(x: Any, col: str = "", decimals: int | None = None) -> str:
    """A number as the paper prints it: integers from 10 up, one decimal below."""
    if isinstance(x, str):
        return x
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "–"
    if col.endswith("_pct"):
        return f"{x:.2f}"
    if col in ("episodes", "steps"):
        return f"{int(x)}"
    if decimals is not None:
        return f"{x:.{decimals}f}"
    return f"{x:.0f}" if abs(float(x)) >= 10 or x == 0 else f"{x:.1f}"


def _decimals_like(b: float, col: str) -> int:
    """Decimals the paper printed ``b`` with (2 for rates, else as :func:`_num`)."""
    if col.endswith("_pct"):
        return 2
    txt = _num(b, col)
    return len(txt.split(".")[1]) if "." in txt else 0


# Constraint tables print load with one decimal and the others as integers (Table 8).
_ROW_DECIMALS = {"load": 1, CONSTRAINT_LABEL["load"]: 1, "heating": 0, "dyn_pressure": 0,
                 CONSTRAINT_LABEL["heating"]: 0, CONSTRAINT_LABEL["dyn_pressure"]: 0}


def _display(df: pd.DataFrame, rename: Mapping[str, Any], index_names: Sequence[str]
             ) -> pd.DataFrame:
    """Numbers as the paper prints them, index as columns, column labels renamed."""
    keys = [k[0] if isinstance(k, tuple) else k for k in df.index]
    body = pd.DataFrame(index=df.index)
    cols = []
    for c in df.columns:
        stem = c[:-5] if c.endswith(("_lo95", "_hi95")) else None
        if stem is not None and f"{stem}_lo95" in df.columns and f"{stem}_hi95" in df.columns:
            # a (lo, hi) pair prints as one "[lo, hi]" cell where its low column stood
            if c.endswith("_lo95"):
                body[f"{stem}_ci"] = [_ci(a, b) for a, b in
                                      zip(df[f"{stem}_lo95"], df[f"{stem}_hi95"], strict=True)]
                cols.append(f"{stem}_ci")
            continue
        body[c] = [_num(v, c, _ROW_DECIMALS.get(k)) for v, k in zip(df[c], keys, strict=True)]
        cols.append(c)
    body = body[cols].reset_index()
    body.columns = list(index_names) + [rename.get(c, c) for c in cols]
    return body


def _ci(lo: Any, hi: Any) -> str:
    """A per-cent interval as printed: ``[99.13, 99.41]``; a dash when there is none."""
    if lo is None or hi is None or not (math.isfinite(float(lo)) and math.isfinite(float(hi))):
        return "–"
    return f"[{float(lo):.2f}, {float(hi):.2f}]"


def _tex_escape(s: str) -> str:
    if s.startswith("$") or "\\" in s:
        return s
    s = s.replace("\\|", "|")
    for a, b in (("&", r"\&"), ("%", r"\%"), ("_", r"\_"), ("#", r"\#"), ("μ", r"$\mu$"),
                 ("σ", r"$\sigma$"), ("^2", r"$^2$"), ("–", "--")):
        s = s.replace(a, b)
    return s


def _to_latex(disp: pd.DataFrame, tex_columns: list[Any] | None, caption: str) -> str:
    body = disp.map(lambda v: _tex_escape(str(v)))
    if tex_columns is not None:
        body.columns = pd.MultiIndex.from_tuples(tex_columns)
    else:
        body.columns = [_tex_escape(str(c)) for c in body.columns]
    sty = body.style.hide(axis="index")
    return sty.to_latex(hrules=True, caption=_tex_escape(caption),
                        column_format="l" * 2 + "r" * (body.shape[1] - 2),
                        multicol_align="c", position="htbp")


def write_table(
    table: pd.DataFrame,
    stem: str | os.PathLike[str],
    *,
    rename: Mapping[str, Any],
    tex_rename: Mapping[str, tuple[str, str]] | None = None,
    index_names: Sequence[str] = ("Case",),
    caption: str = "",
) -> list[Path]:
    """Write ``stem.csv`` (numbers), ``stem.md`` and ``stem.tex`` (as printed), atomically.

    Args:
        table: a statistics or comparison frame (its index becomes leading columns).
        stem: path without suffix.
        rename: column -> Markdown header.
        tex_rename: column -> (group, sub-header) for a two-level LaTeX header.
        index_names: headers for the index levels.
        caption: LaTeX caption and Markdown title line.

    Returns:
        The three paths.
    """
    stem = Path(stem)
    paths = [stem.with_suffix(".csv"), stem.with_suffix(".md"), stem.with_suffix(".tex")]
    with atomic_path(paths[0]) as tmp:
        table.reset_index().to_csv(tmp, index=False, lineterminator="\n")
    disp = _display(table, rename, index_names)
    atomic_write_text(paths[1], disp.to_markdown(index=False, disable_numparse=True) + "\n")
    tex_cols = None
    if tex_rename is not None:
        tex_cols = [(n, "") for n in index_names] + [
            tex_rename.get(c, (c, "")) for c in _display_columns(table.columns)]
    atomic_write_text(paths[2], _to_latex(disp, tex_cols, caption))
    return paths


def _display_columns(columns: Sequence[str]) -> list[str]:
    """The columns :func:`_display` prints: each ``*_lo95``/``*_hi95`` pair becomes ``*_ci``."""
    out = []
    for c in columns:
        if c.endswith("_hi95") and f"{c[:-5]}_lo95" in columns:
            continue
        if c.endswith("_lo95") and f"{c[:-5]}_hi95" in columns:
            out.append(f"{c[:-5]}_ci")
        else:
            out.append(c)
    return out


# Every accuracy table shows n, the rates' 95 % intervals, the CEPs and the signed means
# (the paper's rows have none of these to show: dashes).
_ACC_KEEP = list(paper.ACCURACY_COLUMNS) + [
    "success_lo95", "success_hi95", "violation_lo95", "violation_hi95", "cep50_m", "cep90_m",
    "alt_signed_mean", "speed_signed_mean", "episodes"]


def accuracy_markdown(df: pd.DataFrame) -> str:
    """A quick Markdown accuracy table of a per-episode frame (printed by ``hgg eval``)."""
    acc = accuracy_stats(df)[_ACC_KEEP]
    return _display(acc, ACC_MD, ["Case"]).to_markdown(index=False, disable_numparse=True)


_CON_KEEP = ["mean", "sd", "max", "limit", "episodes"]
_PEAK_KEEP = ["peak_mean", "peak_sd", "peak_max", "limit", "over_limit_pct", "episodes"]


def _paper_accuracy(label: str) -> pd.DataFrame:
    return paper.accuracy_frame(paper.TABLE10 if label == "lqr" else paper.TABLE7)


def _paper_constraints(label: str) -> pd.DataFrame:
    return paper.constraint_frame(paper.TABLE11 if label == "lqr" else paper.TABLE8)


def _constraint_scenario(df: pd.DataFrame, label: str) -> str:
    names = _order(df)
    want = "Optim-E" if label == "lqr" else "Optim"
    return want if want in names else names[0]


def write_run_tables(df: pd.DataFrame, out_dir: str | os.PathLike[str],
                     label: str = "policy") -> list[Path]:
    """The accuracy and constraint tables of one run, beside the paper's, into ``out_dir``.

    Policy runs give ``table7`` and ``table8``, LQR runs ``table10`` and ``table11``; the
    constraint table is for "Optim" ("Optim-E"), or the first scenario when it is absent.
    ``constraints_all.csv`` holds the constraint statistics of every scenario.
    """
    out = Path(out_dir)
    t_acc, t_con = ("table10", "table11") if label == "lqr" else ("table7", "table8")
    name = {"lqr": "LQR", "npc": "NPC"}.get(label, "meta-RL")
    acc = accuracy_stats(df)
    cmp_acc = compare({"hgg": acc, "paper": _paper_accuracy(label)}, order=list(acc.index),
                      columns=_ACC_KEEP)
    paths = write_table(cmp_acc, out / t_acc, rename=ACC_MD, tex_rename=ACC_TEX,
                        index_names=("Case", "Source"),
                        caption=f"{name} performance, hgg beside the paper")
    scen = _constraint_scenario(df, label)
    con = constraint_stats(df, scen)
    paths += _write_constraints(con, _paper_constraints(label), out / t_con,
                                f"{name} constraint statistics (\"{scen}\")")
    allc = pd.concat({s: constraint_stats(df, s) for s in _order(df)}, names=["scenario"])
    with atomic_path(out / "constraints_all.csv") as tmp:
        allc.reset_index().to_csv(tmp, index=False, lineterminator="\n")
    paths.append(out / "constraints_all.csv")
    return paths


def _write_constraints(con: pd.DataFrame, published: pd.DataFrame | None, stem: Path,
                       caption: str, extra: Mapping[str, pd.DataFrame] | None = None
                       ) -> list[Path]:
    sources = {"hgg": con[_CON_KEEP]}
    if published is not None:
        sources["paper"] = published
    for k, v in (extra or {}).items():
        sources[k] = v[_CON_KEEP]
    cmp_con = compare(sources, order=list(paper.CONSTRAINTS), columns=_CON_KEEP)
    cmp_con = cmp_con.rename(index=CONSTRAINT_LABEL, level=0)
    paths = write_table(cmp_con, stem, rename=CON_MD, index_names=("Constraint", "Source"),
                        caption=caption + ", all time steps")
    peaks = con[_PEAK_KEEP].rename(index=CONSTRAINT_LABEL)
    paths += write_table(peaks, stem.parent / f"{stem.name}_peaks", rename=CON_MD,
                         index_names=("Constraint",),
                         caption=caption + ", per-episode peaks")
    return paths


# -- the whole results folder ------------------------------------------------------------------
REQUIRED_COLUMNS: tuple[str, ...] = (
    "scenario", "episode", "miss_m", "alt_err_m", "speed_err_mps", "success", "violation",
    "viol_heating", "viol_dyn_pressure", "viol_load", "peak_heating_w_m2",
    "peak_dyn_pressure_pa", "peak_load_mps2", "path_count", "heating_sum", "heating_sumsq",
    "dyn_pressure_sum", "dyn_pressure_sumsq", "load_sum", "load_sumsq",
)
"""Columns of ``episodes.csv`` the tables are made from; none may be empty."""
_FLAGS = ("success", "violation", "viol_heating", "viol_dyn_pressure", "viol_load")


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


def _read(results: Path, label: str) -> pd.DataFrame | None:
    """``results/label/episodes.csv``; for the policy, plus ``policy_e`` rows (the policy on
    the LQR cases, from ``hgg eval-lqr --with-policy``) of scenarios ``policy`` lacks."""
    f = results / label / "episodes.csv"
    df = read_episodes(f) if f.exists() else None
    extra = results / "policy_e" / "episodes.csv"
    if label == "policy" and extra.exists():
        e = read_episodes(extra)
        if df is not None:
            e = e[~e["scenario"].isin(set(df["scenario"]))]
        df = e if df is None else pd.concat([df, e], ignore_index=True)
    return df


def _npc_acc(npc: pd.DataFrame | None, rows: Sequence[str]) -> dict[str, pd.DataFrame]:
    """``{"hgg NPC": accuracy rows}`` of the NPC baseline's scenarios among ``rows``."""
    d = None if npc is None else npc[npc["scenario"].isin(rows)]
    return {} if d is None or d.empty else {"hgg NPC": accuracy_stats(d)}


def _npc_con(npc: pd.DataFrame | None, scen: str, full: bool = False) -> dict[str, pd.DataFrame]:
    """``{"hgg NPC": constraint statistics}`` of the NPC baseline on ``scen``, if flown."""
    if npc is None or scen not in set(npc["scenario"]):
        return {}
    c = constraint_stats(npc, scen)
    return {"hgg NPC": c if full else c[_CON_KEEP]}


def build_tables(results_dir: str | os.PathLike[str]) -> dict[str, Any]:
    """Rebuild every table from ``results/policy`` and ``results/lqr`` into ``results/tables``.

    Returns:
        A dict of the frames (``acc_policy``, ``con_policy``, ``acc_lqr``, ``con_lqr``,
        comparison frames ``table7`` ... ``table11`` and ``shortfalls_policy`` /
        ``shortfalls_lqr``) for the results page; absent results give absent keys.
    """
    results = Path(results_dir)
    out = results / "tables"
    pol, lqr = _read(results, "policy"), _read(results, "lqr")
    npc = _read(results, "npc")  # the NPC baseline (hgg.baselines.npc), rows beside the others
    if pol is None and lqr is None:
        raise FileNotFoundError(
            f"no results under {results}: expected {results}/policy/episodes.csv or "
            f"{results}/lqr/episodes.csv (run `hgg eval-all` or `hgg eval-lqr` first)")
    got: dict[str, Any] = {}
    if pol is not None:
        write_run_tables(pol, results / "policy", "policy")
        acc = accuracy_stats(pol)
        got["acc_policy"] = acc
        p7 = paper.accuracy_frame(paper.TABLE7)
        t7_rows = [s for s in acc.index if s in p7.index] or list(acc.index)
        got["table7"] = compare({"hgg": acc, "paper": p7, **_npc_acc(npc, t7_rows)},
                                order=t7_rows, columns=_ACC_KEEP)
        write_table(got["table7"], out / "table7", rename=ACC_MD, tex_rename=ACC_TEX,
                    index_names=("Case", "Source"),
                    caption="Meta-RL performance (Table 7), hgg beside the paper")
        extra_rows = [s for s in acc.index if s not in t7_rows]
        if extra_rows:
            got["policy_other"] = acc.loc[extra_rows, _ACC_KEEP]
        scen = _constraint_scenario(pol, "policy")
        got["con_policy"] = constraint_stats(pol, scen)
        got["con_policy_scenario"] = scen
        _write_constraints(got["con_policy"], paper.constraint_frame(paper.TABLE8),
                           out / "table8", f"Meta-RL constraint statistics (\"{scen}\")")
        got["table8"] = compare({"hgg": got["con_policy"][_CON_KEEP],
                                 "paper": paper.constraint_frame(paper.TABLE8),
                                 **_npc_con(npc, scen)},
                                order=list(paper.CONSTRAINTS), columns=_CON_KEEP)
        got["shortfalls_policy"] = shortfalls(acc, p7)
        with atomic_path(out / "shortfalls_policy.csv") as tmp:
            got["shortfalls_policy"].to_csv(tmp, index=False, lineterminator="\n")
    if lqr is not None:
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
        got["table10"] = compare(sources, order=list(acc.index), columns=_ACC_KEEP)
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
            {"hgg LQR": got["con_lqr"][_CON_KEEP],
             "paper LQR": paper.constraint_frame(paper.TABLE11),
             **{k: v[_CON_KEEP] for k, v in extra.items()}},
            order=list(paper.CONSTRAINTS), columns=_CON_KEEP)
        got["shortfalls_lqr"] = shortfalls(acc, p10)
        with atomic_path(out / "shortfalls_lqr.csv") as tmp:
            got["shortfalls_lqr"].to_csv(tmp, index=False, lineterminator="\n")
    return got


def _md(frame: pd.DataFrame, rename: Mapping[str, Any], index_names: Sequence[str]) -> str:
    return _display(frame, rename, index_names).to_markdown(index=False, disable_numparse=True)


def _shortfall_lines(sf: pd.DataFrame) -> list[str]:
    if sf.empty:
        return ["- none: every row matches or beats the paper on the metrics compared."]
    lines = []
    for s, g in sf.groupby("scenario", sort=False):
        parts = []
        for r in g.itertuples():
            name = ACC_MD.get(r.metric, r.metric)
            ratio = "" if r.metric.endswith("_pct") or not math.isfinite(r.ratio) \
                else f", x{r.ratio:.1f}"
            diff = _num(r.difference, r.metric)
            lo, hi = getattr(r, "ours_lo95", math.nan), getattr(r, "ours_hi95", math.nan)
            ci = f" [{_num(lo, r.metric)}, {_num(hi, r.metric)}]" \
                if math.isfinite(lo) and math.isfinite(hi) else ""
            parts.append(f"{name} {_num(r.ours, r.metric)}{ci} vs {_num(r.paper, r.metric)} "
                         f"({'+' if r.difference > 0 else ''}{diff}{ratio})")
        lines.append(f"- **{s}**: " + "; ".join(parts))
    return lines


def _provenance_lines(results: Path, label: str) -> list[str]:
    f = results / label / "provenance.json"
    if not f.exists():
        return []
    p = json.loads(f.read_text())
    model = (f"model `{p.get('model_path')}` (sha256 `{str(p.get('model_sha256'))[:12]}`)"
             if p.get("model_path") else f"controller `{p.get('controller', label)}` (no model file)")
    dirty = " (uncommitted changes)" if p.get("git_dirty") else ""
    return [
        f"- {label}: `{' '.join(p.get('command', []))}`; {model}, {p.get('episodes_per_scenario')} "
        f"episodes per scenario, seed {p.get('seed')}, commit `{p.get('git_commit')}`{dirty}, "
        f"{p.get('created_utc')}, {p.get('wall_time_s')} s"
    ]


FIGURE_CAPTIONS: tuple[tuple[str, str], ...] = (
    ("fig4_reward", "Fig. 4: optimisation reward history"),
    ("fig5_miss", "Fig. 5: optimisation miss history"),
    ("fig6_accuracy", "Fig. 6: meta-RL accuracy (\"Optim\", target-centred North-East frame)"),
    ("fig7_trajectory", "Fig. 7: sample trajectory (\"Optim\")"),
    ("fig8_constraints", "Fig. 8: sample constraints (\"Optim\")"),
    ("fig6_accuracy_lqr", "LQR accuracy (\"Optim-E\")"),
    ("fig7_trajectory_lqr", "LQR sample trajectory (\"Optim-E\")"),
    ("fig8_constraints_lqr", "LQR sample constraints (\"Optim-E\")"),
)


def render_page(results_dir: str | os.PathLike[str], page: str | os.PathLike[str],
                figures_dir: str | os.PathLike[str] | None = None,
                got: dict[str, Any] | None = None) -> Path:
    """Write the results page: our tables beside the paper's, shortfalls, figures.

    The figures' PNGs are copied into ``figures/`` beside the page (so a committed page
    shows them even though ``results/`` is not committed).

    Args:
        results_dir: the results folder (``policy/``, ``lqr/``, ``figures/``).
        page: the Markdown file to write (e.g. ``docs/results.md``).
        figures_dir: where the figures are (default ``results_dir/figures``).
        got: the tables :func:`build_tables` returned for this folder (None: build them).
    """
    results = Path(results_dir)
    page = Path(page)
    if got is None:
        got = build_tables(results)
    figs = Path(figures_dir) if figures_dir else results / "figures"
    L: list[str] = [
        "# Results",
        "",
        "Generated by `hgg tables` from the saved per-episode results; do not edit by hand.",
        "Our rows (\"hgg\") are beside the paper's published rows (Gaudet et al. 2020).",
        "Standard deviations are population values; altitude and speed errors are magnitudes, "
        "and their signed means (the bias) are given beside them. n is the number of "
        "episodes; the success and violation rates carry Wilson 95 % intervals; CEP50 and "
        "CEP90 are the radii about the target holding 50 % and 90 % of the impacts, in the "
        "target-centred North-East frame of Fig. 6.",
        "A shortfall is listed only where the paper's value lies outside our 95 % interval "
        "(Wilson for the rates, Student-t for the means, shown in brackets); maxima have no "
        "interval and are compared as printed.",
        "Constraint statistics are over all guidance steps of all episodes (the paper's "
        "Table 8 method); \"Max\" is the largest peak over every integration step.",
        "",
        "## Provenance",
        "",
        *(_provenance_lines(results, "policy") + _provenance_lines(results, "lqr")
          + _provenance_lines(results, "npc") or ["- no provenance records found"]),
        "",
    ]
    if "table7" in got:
        L += ["## Table 7: meta-RL performance", "",
              _md(got["table7"], ACC_MD, ("Case", "Source")), ""]
        if "policy_other" in got:
            L += ["Policy on further scenarios (no paper row):", "",
                  _md(got["policy_other"], ACC_MD, ("Case",)), ""]
        scen = got["con_policy_scenario"]
        L += [f"## Table 8: meta-RL constraint statistics (\"{scen}\")", "",
              _md(got["table8"].rename(index=CONSTRAINT_LABEL, level=0), CON_MD,
                  ("Constraint", "Source")), "",
              "Per-episode peaks:", "",
              _md(got["con_policy"][_PEAK_KEEP].rename(index=CONSTRAINT_LABEL), CON_MD,
                  ("Constraint",)), "",
              "## Where the policy falls short of the paper", "",
              *_shortfall_lines(got["shortfalls_policy"]), ""]
    if "table10" in got:
        scen = got["con_lqr_scenario"]
        L += ["## Table 10: LQR performance", "",
              "The paper's \"Ideal\" LQR row is hgg's \"Ideal-E\" (no actuator lag); "
              "\"SN=1-E\" has no paper row (the paper found it too poor to tabulate).", "",
              _md(got["table10"], ACC_MD, ("Case", "Source")), "",
              f"## Table 11: LQR constraint statistics (\"{scen}\")", "",
              _md(got["table11"].rename(index=CONSTRAINT_LABEL, level=0), CON_MD,
                  ("Constraint", "Source")), "",
              "Per-episode peaks:", "",
              _md(got["con_lqr"][_PEAK_KEEP].rename(index=CONSTRAINT_LABEL), CON_MD,
                  ("Constraint",)), "",
              "## Where the LQR differs from the paper's (worse than published)", "",
              *_shortfall_lines(got["shortfalls_lqr"]), ""]
    else:
        L += ["## Tables 10 and 11: LQR", "", "No LQR results in this results folder yet "
              "(`make eval-lqr`).", ""]
    shown = []
    fig_out = page.parent / "figures"
    for stem, caption in FIGURE_CAPTIONS:
        src = figs / f"{stem}.png"
        if src.exists():
            fig_out.mkdir(parents=True, exist_ok=True)
            with atomic_path(fig_out / src.name) as tmp:
                shutil.copyfile(src, tmp)
            shown.append(f"![{caption}](figures/{src.name})\n\n*{caption}*\n")
    L += ["## Figures", ""] + (shown or ["No figures yet (`make figures`).", ""])
    return atomic_write_text(page, "\n".join(L).rstrip() + "\n")


# -- command line ------------------------------------------------------------------------------
def add_arguments(p: argparse.ArgumentParser) -> None:
    """Arguments of ``hgg tables``."""
    p.add_argument("--results", default="results", help="results folder")
    p.add_argument("--page", default=None, help="also write this results page (Markdown)")
    p.add_argument("--figures", default=None, help="figures folder (default RESULTS/figures)")


def run(args: argparse.Namespace) -> int:
    """Run ``hgg tables``."""
    checks.input_folder("--results", args.results, "run `hgg eval-all` to make one")
    if args.page:
        checks.output_file("--page", args.page)
    if args.figures:
        checks.input_folder("--figures", args.figures)
    try:
        got = build_tables(args.results)
    except FileNotFoundError as exc:
        raise UsageError(str(exc)) from None
    print(f"wrote tables under {Path(args.results) / 'tables'}: "
          + ", ".join(k for k in ("table7", "table8", "table10", "table11") if k in got))
    if args.page:
        print(f"wrote {render_page(args.results, args.page, args.figures)}")
    return 0
