"""Tables as printed: numbers the way the paper prints them, headers, and the three table files.

A statistics or comparison frame (:mod:`hgg.results.summary`) is printed by
:func:`display_frame`: integers from 10 up, one decimal below, rates with two decimals, and
each ``*_lo95``/``*_hi95`` pair of columns as one ``[lo, hi]`` cell. :func:`write_table`
writes a frame as ``.csv`` (full precision, the numbers themselves), ``.md`` and ``.tex`` (as
printed), all atomically. The header maps (:data:`ACC_MD`, :data:`ACC_TEX`, :data:`CON_MD`,
:data:`CONSTRAINT_LABEL`) name the columns of the accuracy (Tables 7 and 10) and constraint
(Tables 8 and 11) tables.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from hgg.common.atomic import atomic_path, atomic_write_text

__all__ = [
    "ACC_MD",
    "ACC_TEX",
    "CON_MD",
    "CONSTRAINT_LABEL",
    "INTEGER_COLUMNS",
    "fmt_number",
    "decimals_like",
    "display_frame",
    "display_columns",
    "write_table",
]

CONSTRAINT_LABEL = {"heating": "Heating rate (kW/m^2)", "load": "Load (m/s^2)",
                    "dyn_pressure": "Dynamic pressure (Pa)"}
"""Constraint row key -> the label a printed table shows (with its unit)."""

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
"""Accuracy column -> Markdown header."""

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
"""Accuracy column -> (group, sub-header) of the two-level LaTeX header."""

CON_MD = {"mean": "μ", "sd": "σ", "max": "Max", "limit": "Limit",
          "peak_mean": "Peak μ", "peak_sd": "Peak σ", "peak_max": "Peak max",
          "over_limit_pct": "Episodes over limit %", "episodes": "n"}
"""Constraint column -> Markdown header."""


INTEGER_COLUMNS: tuple[str, ...] = ("episodes", "steps", "reversals_max")
"""Columns that hold counts, printed as integers."""


def fmt_number(x: Any, col: str = "", decimals: int | None = None) -> str:
    """A number as the paper prints it: integers from 10 up, one decimal below.

    Args:
        x: the value (a string passes through; None or nan prints as a dash).
        col: its column: ``*_pct`` prints two decimals, the counts of
            :data:`INTEGER_COLUMNS` integers.
        decimals: fixed number of decimals, overriding the rule above (not for rates).
    """
    if isinstance(x, str):
        return x
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "–"
    if col.endswith("_pct"):
        return f"{x:.2f}"
    if col in INTEGER_COLUMNS:
        return f"{int(x)}"
    if decimals is not None:
        return f"{x:.{decimals}f}"
    return f"{x:.0f}" if abs(float(x)) >= 10 or x == 0 else f"{x:.1f}"


def decimals_like(b: float, col: str) -> int:
    """Decimals the paper printed ``b`` with (2 for rates, else as :func:`fmt_number`)."""
    if col.endswith("_pct"):
        return 2
    txt = fmt_number(b, col)
    return len(txt.split(".")[1]) if "." in txt else 0


# Constraint tables print load with one decimal and the others as integers (Table 8).
_ROW_DECIMALS = {"load": 1, CONSTRAINT_LABEL["load"]: 1, "heating": 0, "dyn_pressure": 0,
                 CONSTRAINT_LABEL["heating"]: 0, CONSTRAINT_LABEL["dyn_pressure"]: 0}


def display_frame(df: pd.DataFrame, rename: Mapping[str, Any], index_names: Sequence[str]
                  ) -> pd.DataFrame:
    """Numbers as the paper prints them, index as columns, column labels renamed.

    Args:
        df: a statistics or comparison frame.
        rename: column -> header (each ``*_lo95``/``*_hi95`` pair is looked up as ``*_ci``).
        index_names: headers of the index levels, which become the leading columns.

    Returns:
        A frame of strings.
    """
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
        body[c] = [fmt_number(v, c, _ROW_DECIMALS.get(k))
                   for v, k in zip(df[c], keys, strict=True)]
        cols.append(c)
    body = body[cols].reset_index()
    body.columns = list(index_names) + [rename.get(c, c) for c in cols]
    return body


def _ci(lo: Any, hi: Any) -> str:
    """A per-cent interval as printed: ``[99.13, 99.41]``; a dash when there is none."""
    if lo is None or hi is None or not (math.isfinite(float(lo)) and math.isfinite(float(hi))):
        return "–"
    return f"[{float(lo):.2f}, {float(hi):.2f}]"


def display_columns(columns: Sequence[str]) -> list[str]:
    """The columns :func:`display_frame` prints: each ``*_lo95``/``*_hi95`` pair is ``*_ci``."""
    out = []
    for c in columns:
        if c.endswith("_hi95") and f"{c[:-5]}_lo95" in columns:
            continue
        if c.endswith("_lo95") and f"{c[:-5]}_hi95" in columns:
            out.append(f"{c[:-5]}_ci")
        else:
            out.append(c)
    return out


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
    disp = display_frame(table, rename, index_names)
    atomic_write_text(paths[1], disp.to_markdown(index=False, disable_numparse=True) + "\n")
    tex_cols = None
    if tex_rename is not None:
        tex_cols = [(n, "") for n in index_names] + [
            tex_rename.get(c, (c, "")) for c in display_columns(table.columns)]
    atomic_write_text(paths[2], _to_latex(disp, tex_cols, caption))
    return paths
