"""The NPC comparison: the NPC (filters on and off), the meta-RL policy, the LQR and the paper
on the same episodes, as Markdown tables for ``docs/npc.md``.

Run as ``python -m hgg.experiments.npc_report --out results/npc`` (see ``--help``). Each controller flies
the same episodes (same scenario seeds, :mod:`hgg.evaluation.seeds`); every run's
``episodes.csv`` is kept under ``OUT/<controller>/``, the tables go to ``OUT/tables.md`` and
the NPC's cost per guidance call to ``OUT/cost.json``.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from hgg.baselines.npc.config import NPCConfig
from hgg.baselines.npc.controller import NPCController
from hgg.evaluation.engine import evaluate
from hgg.results import paper, summary

__all__ = ["run_npc", "accuracy_rows", "constraint_rows", "main"]

TABLE7_ROWS = ("Ideal", "ICV", "Optim", "Divert=1.0-480", "Divert=1.0-720", "PV=5", "PV=10",
               "Short", "SN=1", "MV/SV=10%")
LQR_ROWS = ("Ideal-E", "ICV-E", "Optim-E", "PV=5-E", "SN=1-E")


def run_npc(scenarios: Sequence[str], episodes: int, seed: int = 0, filters: bool = True,
            progress: bool = False) -> tuple[pd.DataFrame, dict[str, dict[str, float]]]:
    """Fly the NPC on each scenario (in this process, one chunk per scenario).

    Returns:
        (episodes frame, per scenario: guidance calls, median and max wall time per call
        [ms], controller CPU time per episode [ms] (the calls after the first, which also
        loads the compiled code), wall time [s]).
    """
    frames, cost = [], {}
    for s in scenarios:
        ctrl = NPCController(NPCConfig(filters=filters))
        t0 = time.perf_counter()
        df = evaluate(ctrl, [s], episodes, seed, workers=1, progress=progress,
                      chunk_size=max(episodes, 1))
        wall = time.perf_counter() - t0
        c = ctrl.cost_summary()
        cost[s] = {"episodes": episodes, "calls": c["calls"], "median_ms": c["median_ms"],
                   "max_ms": c["max_ms"], "ms_per_episode": 1e3 * c["cpu_s"] / episodes,
                   "predictions_per_episode": c["predictions"] / episodes, "wall_s": wall}
        frames.append(df)
    return pd.concat(frames, ignore_index=True), cost


def _fmt(x: float, nd: int = 0) -> str:
    if not math.isfinite(x):
        return "-"
    return f"{x:.{nd}f}" if abs(x) < 1e5 else f"{x:.3g}"


def accuracy_rows(sources: dict[str, pd.DataFrame], scenarios: Sequence[str],
                  published: dict[str, dict[str, tuple[float, ...]]]) -> str:
    """A Markdown accuracy table (Tables 7 / 10 style), one row per scenario and source,
    success with its Wilson 95 % interval, then the paper's row."""
    head = ("| Case | Source | n | Success % (95 % CI) | Violation % | Miss μ (m) | Miss max "
            "| \\|Alt err\\| μ (m) | \\|Alt err\\| max | \\|V err\\| μ (m/s) |")
    lines = [head, "|" + "---|" * 10]
    stats = {k: summary.accuracy_stats(v) for k, v in sources.items() if not v.empty}
    for s in scenarios:
        for name, st in stats.items():
            if s not in st.index:
                continue
            r = st.loc[s]
            lines.append(
                f"| {s} | {name} | {int(r['episodes'])} | {r['success_pct']:.2f} "
                f"({r['success_lo95']:.1f}-{r['success_hi95']:.1f}) | "
                f"{r['violation_pct']:.2f} | {_fmt(r['miss_mean'])} | {_fmt(r['miss_max'])} | "
                f"{_fmt(r['alt_mean'])} | {_fmt(r['alt_max'])} | {_fmt(r['speed_mean'], 1)} |")
        for label, table in published.items():
            if s in table:
                p = table[s]
                lines.append(f"| {s} | {label} | 5000 | {p[9]:.2f} | {p[10]:.2f} | "
                             f"{_fmt(p[0])} | {_fmt(p[2])} | {_fmt(p[3])} | {_fmt(p[5])} | "
                             f"{_fmt(p[6], 1)} |")
    return "\n".join(lines)


def constraint_rows(sources: dict[str, pd.DataFrame], scenario: str) -> str:
    """A Markdown constraint table (Tables 8 / 11 style) of one scenario: mean, sd and max
    over all guidance steps, and the share of episodes over each limit."""
    lines = ["| Source | Quantity | μ | σ | max | limit | episodes over limit % |",
             "|---|---|---|---|---|---|---|"]
    names = {"heating": "heating (kW/m²)", "load": "load (m/s²)",
             "dyn_pressure": "dynamic pressure (Pa)"}
    for name, df in sources.items():
        if df.empty or scenario not in set(df["scenario"]):
            continue
        c = summary.constraint_stats(df, scenario)
        for q, r in c.iterrows():
            lines.append(f"| {name} | {names[str(q)]} | {r['mean']:.1f} | {r['sd']:.1f} | "
                         f"{r['max']:.1f} | {r['limit']:.1f} | {r['over_limit_pct']:.2f} |")
    return "\n".join(lines)


def _policy(scenarios: Sequence[str], episodes: int, seed: int) -> pd.DataFrame:
    from hgg.learn.policy_io import load_policy

    return evaluate(load_policy(None), list(scenarios), episodes, seed, workers=1,
                    progress=False)


def _lqr(scenarios: Sequence[str], episodes: int, seed: int) -> pd.DataFrame:
    from hgg.baselines.lqr.tracker import make_lqr_controller

    return evaluate(make_lqr_controller(None), list(scenarios), episodes, seed, workers=1,
                    progress=False)


def _plan(spec: str) -> dict[str, int]:
    """``"Optim=1000,PV=10=200"`` -> {scenario: episodes} (the last ``=`` splits)."""
    out: dict[str, int] = {}
    for item in spec.split(","):
        name, _, n = item.strip().rpartition("=")
        out[name] = int(n)
    return out


def main(argv: Sequence[str] | None = None) -> int:
    """Fly the comparison and write ``OUT/tables.md``, ``OUT/cost.json`` and the CSVs."""
    p = argparse.ArgumentParser(prog="python -m hgg.experiments.npc_report", description=__doc__)
    p.add_argument("--out", default="results/npc")
    p.add_argument("--plan", default=",".join(
        [f"{s}=1000" for s in ("Optim", "Optim-E", "ICV-E")]
        + [f"{s}=200" for s in TABLE7_ROWS + LQR_ROWS if s not in ("Optim", "Optim-E",
                                                                    "ICV-E")]),
        help="scenario=episodes pairs, comma-separated")
    p.add_argument("--ablation", default="Optim=200,PV=10=200,MV/SV=10%=200,Optim-E=200",
                   help="scenario=episodes pairs flown with the filters off")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--no-baselines", action="store_true",
                   help="skip the policy and LQR runs (reuse OUT/policy, OUT/lqr CSVs)")
    a = p.parse_args(argv)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    plan, abl = _plan(a.plan), _plan(a.ablation) if a.ablation else {}
    cost: dict[str, Any] = {}
    frames: dict[str, list[pd.DataFrame]] = {"NPC": [], "NPC (no filters)": [],
                                             "meta-RL (hgg)": [], "LQR (hgg)": []}
    for s, n in plan.items():
        df, c = run_npc([s], n, a.seed, filters=True)
        frames["NPC"].append(df)
        cost[s] = c[s]
        print(f"NPC {s}: {n} episodes, success {100 * df['success'].mean():.2f} %, "
              f"{c[s]['wall_s']:.0f} s, median {c[s]['median_ms']:.1f} ms per call", flush=True)
        if not a.no_baselines:
            frames["meta-RL (hgg)"].append(_policy([s], n, a.seed))
            if s in LQR_ROWS:
                frames["LQR (hgg)"].append(_lqr([s], n, a.seed))
    for s, n in abl.items():
        df, c = run_npc([s], n, a.seed, filters=False)
        frames["NPC (no filters)"].append(df)
        cost[f"{s} (no filters)"] = c[s]
        print(f"NPC (no filters) {s}: success {100 * df['success'].mean():.2f} %", flush=True)
    sources: dict[str, pd.DataFrame] = {}
    dirs = {"NPC": "npc", "NPC (no filters)": "npc-nofilters", "meta-RL (hgg)": "policy",
            "LQR (hgg)": "lqr"}
    for k, fs in frames.items():
        path = out / dirs[k] / "episodes.csv"
        if fs:
            df = pd.concat(fs, ignore_index=True)
            path.parent.mkdir(parents=True, exist_ok=True)
            df.to_csv(path, index=False)
        elif path.exists():
            df = pd.read_csv(path)
        else:
            continue
        sources[k] = df
    rows7 = [s for s in TABLE7_ROWS if s in plan]
    rows10 = [s for s in LQR_ROWS if s in plan]
    md = ["## Accuracy, Table 7 scenarios", "",
          accuracy_rows(sources, rows7, {"paper meta-RL": paper.TABLE7}), "",
          "## Accuracy, the LQR benchmark's scenarios (Table 10)", "",
          accuracy_rows(sources, rows10, {"paper LQR": paper.TABLE10}), ""]
    for s in ("Optim", "Optim-E"):
        if s in plan:
            md += [f"## Path constraints, {s} (Tables 8 / 11 style)", "",
                   constraint_rows(sources, s), ""]
    md += ["## NPC cost per guidance call (one batched call for all episodes of a chunk)", "",
           "| run | episodes | calls | median (ms) | max (ms) | per episode (ms) | "
           "predictions per episode | wall (s) |", "|---|---|---|---|---|---|---|---|"]
    for k, c in cost.items():
        md.append(f"| {k} | {c['episodes']} | {int(c['calls'])} | {c['median_ms']:.1f} | "
                  f"{c['max_ms']:.0f} | {c['ms_per_episode']:.1f} | "
                  f"{c['predictions_per_episode']:.0f} | {c['wall_s']:.0f} |")
    (out / "tables.md").write_text("\n".join(md) + "\n")
    (out / "cost.json").write_text(json.dumps(cost, indent=1))
    print("\n".join(md))
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
