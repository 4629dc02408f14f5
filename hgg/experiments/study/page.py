"""The study's page (``README.md``): recipes side by side, their choice by the checks and the
validation conditions only, and per recipe the Table 7 rows over its seeds, the targets, the
rows per seed and the training times."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import pandas as pd

from callbacks.selection import OPTIM_BAR, PAPER_SPEED_ERR_MPS

__all__ = ["comparison_lines", "recipe_choice", "render_page"]


def _fmt(x: Any, nd: int = 0) -> str:
    try:
        v = float(x)
    except (TypeError, ValueError):
        return ""
    if math.isnan(v):
        return ""
    if abs(v) >= 1e5:
        return f"{v:.2g}"
    return f"{v:,.{nd}f}"


def _target_lines(df: pd.DataFrame) -> list[str]:
    """The main recipe's targets against the worst seed, and by how much each misses."""
    from hgg.model.scenarios import TEST_SCENARIOS
    from hgg.results.paper import TABLE7

    lines = []

    def check(label: str, values: pd.Series, ok: Any, unit: str, goal: str,
              higher: bool = False) -> None:
        """One row: met, or which seeds miss and their values (NaN: never reached)."""
        bad = values[~values.map(ok)]
        if len(bad):
            detail = ", ".join(
                f"seed {s}: " + ("never reached" if v != v else f"{_fmt(v, 2)}{unit}")
                for s, v in bad.items())
            lines.append(f"| {label} | {goal} | **not met** on {len(bad)} of {len(values)} "
                         f"seeds ({detail}) |")
        else:
            worst = values.min() if higher else values.max()
            lines.append(f"| {label} | {goal} | met (worst seed {_fmt(worst, 2)}{unit}) |")

    by = {s: g.set_index("seed") for s, g in df.groupby("scenario")}
    if "Optim" in by:
        o = by["Optim"]
        success = OPTIM_BAR["success_rate"] * 100.0  # 0.999 * 100 is exactly 99.9
        violations = OPTIM_BAR["violation_rate"] * 100.0
        miss_mean, miss_max = OPTIM_BAR["miss_mean_m"], OPTIM_BAR["miss_max_m"]
        check("Optim success", o["success_pct"], lambda v: v >= success, " %",
              f">= {success:g} %", True)
        check("Optim violations", o["violation_pct"], lambda v: v <= violations, " %",
              f"{violations:g} %")
        check("Optim miss mean", o["miss_mean_m"], lambda v: v <= miss_mean, " m",
              f"<= {miss_mean:g} m")
        check("Optim miss max", o["miss_max_m"], lambda v: v <= miss_max, " m",
              f"<= {miss_max:g} m")
        check("Optim mean abs(V err)", o["speed_err_mean_mps"],
              lambda v: v <= PAPER_SPEED_ERR_MPS, " m/s", f"<= {PAPER_SPEED_ERR_MPS:g} m/s")
        bar = o["bar_wall_s"].astype(float)
        check("time to the Optim bar", bar, lambda v: v == v and v <= 300.0, " s",
              "<= 300 s of training")
    for scen in TEST_SCENARIOS:
        if scen == "Optim" or scen not in by:
            continue
        paper = TABLE7[scen]
        g = by[scen]
        check(f"{scen} success", g["success_pct"], lambda v, p=paper[9]: v >= p, " %",
              f">= {paper[9]:g} %", True)
        check(f"{scen} violations", g["violation_pct"], lambda v, p=paper[10]: v <= p, " %",
              f"<= {paper[10]:g} %")
    return lines


def comparison_lines(df: pd.DataFrame, order: Sequence[str]) -> list[str]:
    """Recipe x seed table: the Optim test, validation, generalisation rows, speed, time.

    Recipes are compared here by their validation columns; the Table 7 columns beside them
    were measured after each run's policy was chosen and are there to report, not to choose.
    """
    from hgg.model.scenarios import VALIDATION_SCENARIOS

    def cell(g: pd.DataFrame, scen: str, col: str = "success_pct", nd: int = 1) -> str:
        r = g[g["scenario"] == scen]
        return _fmt(r[col].iloc[0], nd) if len(r) else ""

    lines = ["| recipe | seed | Optim success / viol. | Optim miss mean / max | worst validation "
             "success | Short | PV=10 | Divert=1.0-480 | Divert=1.0-720 | Optim abs(V err) "
             "(signed) | time to the Optim bar | policy chosen at |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for cfg in order:
        d = df[df["config"] == cfg]
        for seed in sorted(int(x) for x in d["seed"].unique()):
            g = d[d["seed"] == seed]
            o = g[g["scenario"] == "Optim"]
            if not len(o):
                continue
            o = o.iloc[0]
            val = g[g["scenario"].isin(VALIDATION_SCENARIOS)]["success_pct"]
            bar = o["bar_wall_s"]
            bar_txt = "never" if bar != bar or bar is None else \
                f"{_fmt(bar)} s ({float(o['bar_steps']) / 1e6:.2f}M)"
            lines.append(
                f"| {cfg} | {seed} | {o['success_pct']:.2f} / {o['violation_pct']:.2f} | "
                f"{_fmt(o['miss_mean_m'])} / {_fmt(o['miss_max_m'])} | "
                f"{_fmt(val.min(), 2) if len(val) else ''} | {cell(g, 'Short')} | "
                f"{cell(g, 'PV=10', nd=2)} | {cell(g, 'Divert=1.0-480', nd=2)} | "
                f"{cell(g, 'Divert=1.0-720', nd=2)} | {_fmt(o['speed_err_mean_mps'])} "
                f"({_fmt(o['speed_err_signed_mps'])}) | {bar_txt} | "
                f"{float(o['train_steps']) / 1e6:.2f}M |")
    return lines


def recipe_choice(df: pd.DataFrame, order: Sequence[str]) -> pd.DataFrame:
    """Rank recipes by the training scenario's checks and the validation conditions only.

    Per recipe: the share of seeds whose run reached the Optim bar at a check (the selection
    rule then keeps a check at the bar, :func:`callbacks.evaluation.selection_key`); from
    round 7 on (rows with ``check_speed_err_mps``), then the share of seeds whose kept check
    is also within the paper's 44 m/s mean terminal speed error on its own Optim check seeds;
    from round 29 on (when every recipe's rows have ``checks_at_speed_pct``), then the worst
    seed's share of checks within 44 m/s from its first check at the bar on, which tells a
    speed the run learnt from one its rule picked out (issue 25: on another machine the pick
    can fall the other way); then the worst seed's worst validation success, then the mean validation
    success. No Table 6 row enters (the Optim rows give only the check figures,
    ``bar_steps``, ``check_speed_err_mps`` and ``checks_at_speed_pct``, which come from the
    training checks). Returns one row per recipe, best first.
    """
    from hgg.model.scenarios import VALIDATION_SCENARIOS

    rows = []
    for cfg in order:
        d = df[df["config"] == cfg]
        o = d[d["scenario"] == "Optim"]
        v = d[d["scenario"].isin(VALIDATION_SCENARIOS)]
        if not len(o) or not len(v):
            continue
        worst = v.groupby("seed")["success_pct"].min()
        speed = pd.to_numeric(o.get("check_speed_err_mps", pd.Series(dtype=float)),
                              errors="coerce")
        at_speed = o["bar_steps"].notna() & (speed <= PAPER_SPEED_ERR_MPS)
        late = pd.to_numeric(o.get("checks_at_speed_pct", pd.Series(dtype=float)),
                             errors="coerce")
        rows.append({
            "recipe": cfg, "seeds": int(o["seed"].nunique()),
            "seeds_at_bar": int(o["bar_steps"].notna().sum()),
            "seeds_at_speed": int(at_speed.sum()),
            # a seed without the figure (an older study) leaves the key empty
            "worst_checks_at_speed_pct": float(late.min()) if late.notna().all() and len(late)
            else float("nan"),
            "worst_validation_pct": float(worst.min()),
            "mean_validation_pct": float(v["success_pct"].mean()),
        })
    out = pd.DataFrame(rows)
    if not len(out):
        return out
    out["share_at_bar"] = out["seeds_at_bar"] / out["seeds"]
    out["share_at_speed"] = out["seeds_at_speed"] / out["seeds"]
    # the late-speed key only where every recipe has it: an older study has no figure, and
    # ranking it last for that would not compare like with like
    late = ["worst_checks_at_speed_pct"] if out["worst_checks_at_speed_pct"].notna().all() else []
    return out.sort_values(["share_at_bar", "share_at_speed", *late,
                            "worst_validation_pct", "mean_validation_pct"],
                           ascending=False, kind="stable").reset_index(drop=True)


def render_page(df: pd.DataFrame, configs: Sequence[str] | None = None,
                note: str | None = None) -> str:
    """The study's Markdown page: per config, mean and worst seed per scenario, targets, rows.

    Args:
        df: the ``study.csv`` frame.
        configs: recipe order (default: order of appearance).
        note: a paragraph placed under the introduction (e.g. where the runs came from).
    """
    from hgg.model.scenarios import TEST_SCENARIOS, VALIDATION_SCENARIOS

    lines = ["# Recipe study", "",
             "Made by `hgg study` (`hgg/experiments/study/`). Each seed's policy is the one its run's "
             "checks chose, by the training scenario and hgg's validation conditions only "
             "(`callbacks.evaluation.selection_key`); the Table 7 rows were flown after that "
             "choice, on the evaluation seeds of `make eval-all`. Success and violation in %, "
             "miss in m, |V err| in m/s (mean over episodes); `[lo, hi]` is the Wilson 95 % "
             "interval of the success rate.", ""]
    if note:
        lines += [note.strip(), ""]
    order = [c for c in (configs or []) if c in set(df["config"])] or \
        list(dict.fromkeys(df["config"]))
    scen_order = list(TEST_SCENARIOS) + list(VALIDATION_SCENARIOS)
    if len(order) > 1:
        lines += _side_by_side(df, order)
    for cfg in order:
        lines += _recipe_section(cfg, df[df["config"] == cfg], scen_order)
    return "\n".join(lines) + "\n"


def _side_by_side(df: pd.DataFrame, order: Sequence[str]) -> list[str]:
    """The recipes side by side, and their ranking by the checks and validation only."""
    lines = ["## Recipes side by side", "",
             "One row per recipe and seed (success in %, miss in m, speed in m/s; the "
             "time to the Optim bar is training time, checks excluded). Recipes are "
             "chosen between by the validation column; the Table 7 columns were flown "
             "afterwards and only report.", ""]
    lines += comparison_lines(df, order) + [""]
    choice = recipe_choice(df, order)
    if len(choice):
        speed_rule = "check_speed_err_mps" in df and df["check_speed_err_mps"].notna().any()
        late_rule = bool(choice["worst_checks_at_speed_pct"].notna().any())
        lines += ["### Recipe choice, by the checks and the validation conditions only", "",
                  "| rank | recipe | seeds whose run reached the Optim bar | "
                  + ("seeds kept at the bar within 44 m/s on their check | " if speed_rule
                     else "")
                  + ("worst seed's checks within 44 m/s from the bar on | " if late_rule
                     else "")
                  + "worst seed's worst validation success | mean validation success |",
                  "|---|---|---|---|---|" + ("---|" if speed_rule else "")
                  + ("---|" if late_rule else "")]
        for k, r in choice.iterrows():
            late = r["worst_checks_at_speed_pct"]
            lines.append(f"| {k + 1} | {r['recipe']} | {r['seeds_at_bar']} of {r['seeds']} "
                         + (f"| {r['seeds_at_speed']} of {r['seeds']} " if speed_rule
                            else "")
                         + ((f"| {late:.0f} % " if late == late else "| - ") if late_rule
                            else "")
                         + f"| {r['worst_validation_pct']:.2f} % | "
                         f"{r['mean_validation_pct']:.2f} % |")
        lines.append("")
    return lines


def _recipe_section(cfg: str, d: pd.DataFrame, scen_order: Sequence[str]) -> list[str]:
    """One recipe's section: the scenarios over its seeds, its targets, per seed, training."""
    seeds = sorted(int(s) for s in d["seed"].unique())
    lines = [f"## {cfg}", "", f"Seeds {', '.join(map(str, seeds))}; "
             f"{int(d['episodes'].min()) if len(d) else 0} episodes per scenario and seed.", ""]
    lines += _scenario_lines(d, scen_order)
    lines += ["", "Targets (issue 12), against the worst seed:", "",
              "| target | goal | result |", "|---|---|---|"]
    lines += _target_lines(d)
    lines += ["", "Per seed (success % / violations % / miss mean m / miss max m):", ""]
    lines += _per_seed_lines(d, seeds, scen_order)
    lines += _training_lines(d, seeds)
    lines.append("")
    return lines


def _scenario_lines(d: pd.DataFrame, scen_order: Sequence[str]) -> list[str]:
    """Per scenario: the paper, the mean over seeds and the worst seed with its intervals."""
    from hgg.results.paper import TABLE7

    lines = ["| scenario | paper success / viol. | mean success / viol. | worst seed: "
             "success [95 % CI], viol. [95 % CI] | mean miss mean / max | worst miss max "
             "| worst CEP50 / CEP90 | mean abs(V err) (signed) |",
             "|---|---|---|---|---|---|---|---|"]
    for scen in scen_order:
        g = d[d["scenario"] == scen]
        if not len(g):
            continue
        w = g.sort_values(["success_pct", "violation_pct"], ascending=[True, False]).iloc[0]
        paper = TABLE7.get(scen)
        ptxt = f"{paper[9]:g} / {paper[10]:g}" if paper else "(validation)"
        lines.append(
            f"| {scen} | {ptxt} | {g['success_pct'].mean():.2f} / "
            f"{g['violation_pct'].mean():.2f} | seed {int(w['seed'])}: "
            f"{w['success_pct']:.2f} [{w['success_lo95']:.2f}, {w['success_hi95']:.2f}], "
            f"{w['violation_pct']:.2f} [{_fmt(w['violation_lo95'], 2)}, "
            f"{_fmt(w['violation_hi95'], 2)}] | {_fmt(g['miss_mean_m'].mean())} / "
            f"{_fmt(g['miss_max_m'].mean())} | {_fmt(g['miss_max_m'].max())} | "
            f"{_fmt(g['cep50_m'].max())} / {_fmt(g['cep90_m'].max())} | "
            f"{_fmt(g['speed_err_mean_mps'].mean())} "
            f"({_fmt(g['speed_err_signed_mps'].mean())}) |")
    return lines


def _per_seed_lines(d: pd.DataFrame, seeds: Sequence[int], scen_order: Sequence[str]
                    ) -> list[str]:
    """Scenario x seed: success, violations, miss mean and max."""
    head = "| scenario | " + " | ".join(f"seed {s}" for s in seeds) + " |"
    lines = [head, "|---|" + "---|" * len(seeds)]
    for scen in scen_order:
        g = d[d["scenario"] == scen].set_index("seed")
        if not len(g):
            continue
        cells = []
        for s in seeds:
            if s in g.index:
                r = g.loc[s]
                cells.append(f"{r['success_pct']:.2f} / {r['violation_pct']:.2f} / "
                             f"{_fmt(r['miss_mean_m'])} / {_fmt(r['miss_max_m'])}")
            else:
                cells.append("")
        lines.append(f"| {scen} | " + " | ".join(cells) + " |")
    return lines


def _training_lines(d: pd.DataFrame, seeds: Sequence[int]) -> list[str]:
    """Per seed: env steps and training time to the chosen policy, to the bar, in all."""
    o = d[d["scenario"] == "Optim"].set_index("seed")
    if not len(o):
        return []
    lines = ["", "Training (env steps and training wall time, checks excluded):", "",
             "| seed | chosen policy | first check at the Optim bar | whole run |",
             "|---|---|---|---|"]
    for s in seeds:
        if s not in o.index:
            continue
        r = o.loc[s]
        bar = ("never" if r["bar_steps"] != r["bar_steps"] or r["bar_steps"] is None
               else f"{float(r['bar_steps']) / 1e6:.2f}M, {_fmt(r['bar_wall_s'])} s")
        lines.append(f"| {s} | {float(r['train_steps']) / 1e6:.2f}M, "
                     f"{_fmt(r['train_wall_s'])} s | {bar} | "
                     f"{float(r['run_steps']) / 1e6:.2f}M, {_fmt(r['run_wall_s'])} s |")
    return lines
