"""The route table: "Beyond the paper: routes, zones and the globe".

One row per (controller, scenario) from ``episodes.csv`` frames that carry the route columns
(:data:`hgg.evaluation.ROUTE_COLUMNS`): success, path-or-zone violations and zone entries,
each with its 95 % Wilson interval; the least zone clearance over all episodes [km]; the
mean and largest miss [m]; the mean |cross-track error| at each waypoint [km]; and the
control effort a flight engineer reads, bank reversals and bank-rate RMS per episode.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd

from hgg.results.stats import wilson
from hgg.results.summary import accuracy_stats

__all__ = ["ROUTE_TABLE_COLUMNS", "TABLE7_BESIDE_COLUMNS", "route_markdown", "route_table",
           "table7_beside", "table7_markdown"]

ROUTE_TABLE_COLUMNS: tuple[str, ...] = (
    "controller", "scenario", "episodes", "success_pct", "success_ci", "violation_pct",
    "violation_ci", "zone_entry_pct", "zone_entry_ci", "clearance_min_km", "miss_mean_m",
    "miss_max_m", "xtrack_km", "reversals_mean", "bank_rate_rms_deg_s",
)


def _rate(flags: pd.Series) -> tuple[float, str]:
    n, k = len(flags), float(flags.astype(bool).sum())
    lo, hi = wilson(k, n)
    return 100.0 * k / n, f"[{lo:.2f}, {hi:.2f}]"


def _xtrack(d: pd.DataFrame) -> str:
    """Mean |cross-track| at each waypoint the scenario's episodes carry [km], "a / b"."""
    most = int(d["waypoints"].max()) if "waypoints" in d and len(d) else 0
    parts = []
    for k in range(most):
        v = d[f"xtrack_wp{k + 1}_m"].abs().dropna()
        parts.append(f"{v.mean() / 1e3:.1f}" if len(v) else "-")
    return " / ".join(parts) if parts else "-"


def route_table(frames: Mapping[str, pd.DataFrame], order: Sequence[str] | None = None
                ) -> pd.DataFrame:
    """The route table of several controllers.

    Args:
        frames: controller label -> its ``episodes.csv`` frame (with the route columns).
        order: scenarios in the order wanted (default: each frame's order of appearance);
            scenarios a frame lacks are skipped.

    Returns:
        A frame with :data:`ROUTE_TABLE_COLUMNS`, controllers in the order given.
    """
    rows = []
    for label, df in frames.items():
        names = list(dict.fromkeys(df["scenario"])) if order is None else [
            s for s in order if s in set(df["scenario"])]
        for name in names:
            d = df[df["scenario"] == name]
            succ, succ_ci = _rate(d["success"])
            viol, viol_ci = _rate(d["violation"])
            zone, zone_ci = _rate(d["zone_entry"])
            clr = d["zone_clearance_m"].dropna()
            rows.append({
                "controller": label, "scenario": name, "episodes": len(d),
                "success_pct": succ, "success_ci": succ_ci,
                "violation_pct": viol, "violation_ci": viol_ci,
                "zone_entry_pct": zone, "zone_entry_ci": zone_ci,
                "clearance_min_km": clr.min() / 1e3 if len(clr) else np.nan,
                "miss_mean_m": d["miss_m"].mean(), "miss_max_m": d["miss_m"].max(),
                "xtrack_km": _xtrack(d),
                "reversals_mean": d["bank_reversals"].mean(),
                "bank_rate_rms_deg_s": d["bank_rate_rms_deg_s"].mean(),
            })
    return pd.DataFrame(rows, columns=list(ROUTE_TABLE_COLUMNS))


_HEADERS = {
    "controller": "Controller", "scenario": "Case", "episodes": "Episodes",
    "success_pct": "Success %", "success_ci": "95 % CI", "violation_pct": "Violation %",
    "violation_ci": "95 % CI ", "zone_entry_pct": "Zone entry %", "zone_entry_ci": "95 % CI  ",
    "clearance_min_km": "Min clearance km", "miss_mean_m": "Miss mean m",
    "miss_max_m": "Miss max m", "xtrack_km": "|Cross-track| at waypoints km",
    "reversals_mean": "Bank reversals", "bank_rate_rms_deg_s": "Bank-rate RMS deg/s",
}


def _fmt(col: str, v: object) -> str:
    if isinstance(v, str):
        return v
    x = float(v)  # type: ignore[arg-type]
    if not np.isfinite(x):
        return "-"
    if col.endswith("_pct"):
        return f"{x:.2f}"
    if col == "episodes":
        return f"{int(x)}"
    if col in ("miss_mean_m", "miss_max_m"):
        return f"{x:.0f}" if x >= 10 else f"{x:.1f}"
    return f"{x:.1f}"


def route_markdown(table: pd.DataFrame) -> str:
    """The route table as a markdown table, numbers rounded for reading."""
    shown = pd.DataFrame({_HEADERS[c]: [_fmt(c, v) for v in table[c]] for c in table.columns})
    return shown.to_markdown(index=False, disable_numparse=True)


TABLE7_BESIDE_COLUMNS: tuple[str, ...] = (
    "scenario", "controller", "episodes", "success_pct", "success_ci", "violation_pct",
    "miss_mean_m", "miss_max_m", "speed_mean_mps",
)


def table7_beside(frames: Mapping[str, pd.DataFrame], order: Sequence[str],
                  episodes: int | None = None) -> pd.DataFrame:
    """Table 7's rows flown by several controllers, row by row, on the same episodes.

    Args:
        frames: controller label -> its ``episodes.csv`` frame.
        order: the scenarios, in order; those a frame lacks are skipped for it.
        episodes: keep only episodes ``0 .. episodes-1`` of each scenario (episode k of a
            scenario is the same flight whatever the count, so a 5000-episode run and a
            2000-episode one compare on their common 2000); None keeps all.

    Returns:
        A frame with :data:`TABLE7_BESIDE_COLUMNS`, grouped by scenario.
    """
    stats = {}
    for label, df in frames.items():
        d = df[df["scenario"].isin(order)]
        if episodes is not None:
            d = d[d["episode"] < episodes]
        if len(d):
            stats[label] = accuracy_stats(d)
    rows = []
    for name in order:
        for label, st in stats.items():
            if name not in st.index:
                continue
            r = st.loc[name]
            rows.append({
                "scenario": name, "controller": label, "episodes": int(r["episodes"]),
                "success_pct": r["success_pct"],
                "success_ci": f"[{r['success_lo95']:.2f}, {r['success_hi95']:.2f}]",
                "violation_pct": r["violation_pct"], "miss_mean_m": r["miss_mean"],
                "miss_max_m": r["miss_max"], "speed_mean_mps": r["speed_mean"],
            })
    return pd.DataFrame(rows, columns=list(TABLE7_BESIDE_COLUMNS))


def table7_markdown(table: pd.DataFrame) -> str:
    """:func:`table7_beside` as a markdown table, numbers rounded for reading."""
    heads = dict(_HEADERS, speed_mean_mps="Mean |V err| m/s")
    shown = pd.DataFrame({heads[c]: [_fmt(c, v) for v in table[c]] for c in table.columns})
    return shown.to_markdown(index=False, disable_numparse=True)
