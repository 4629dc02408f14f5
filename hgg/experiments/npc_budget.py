"""The NPC's error budget (issue 23, item 1): what each term costs in miss, one term at a time.

Every setting flies the real evaluation path (:func:`hgg.evaluation.engine.evaluate`) with an
:class:`~hgg.baselines.npc.config.NPCConfig` and a scenario that differ from the defaults in
one named way (or, in the last rows, in several), on the deterministic "Ideal" episode and on
``--episodes`` dispersed episodes of ``--dispersed`` (ICV by default). Nothing of the NPC or
of the simulator is changed: only settings are passed in.

A second, open-loop check (:func:`predictor_check`) takes the states the NPC saw on the Ideal
flight and repeats each cycle's final prediction with the predictor's step against a 0.05 s
step, so the predictor's integration and end-interpolation error is measured in metres
without the closed loop hiding it.

Run as ``python -m hgg.experiments.npc_budget --episodes 50 --out results/npc_budget``; it
writes ``budget.csv``, ``predictor.csv`` and ``budget.md`` (the tables of ``docs/npc.md``,
"Error budget").
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from hgg.baselines.npc import predictor as pr
from hgg.baselines.npc.config import EVERY_CYCLE, NPCConfig, predictor_constants
from hgg.baselines.npc.controller import NPCController
from hgg.evaluation.engine import evaluate
from hgg.model.episode_summary import summarise_columns
from hgg.model.params import Scenario, apply_overrides
from hgg.model.scenarios import get_scenario

__all__ = ["Setting", "SETTINGS", "run_setting", "run_budget", "predictor_check",
           "budget_table", "main"]

FINE_DT_S = 0.05
"""Step of the reference prediction in :func:`predictor_check` [s] (the kernel's fine step
near the target)."""


@dataclass(frozen=True)
class Setting:
    """One row of the budget.

    Attributes:
        name: the row's label.
        term: the budget term it probes.
        npc: NPCConfig fields that differ from the defaults.
        scenario: scenario overrides (:func:`hgg.model.params.apply_overrides`).
    """

    name: str
    term: str
    npc: dict[str, Any] = field(default_factory=dict)
    scenario: dict[str, Any] = field(default_factory=dict)


FLOOR = {"dt_pred_s": 2.0, "dt_terminal_s": 0.5, "tol_m": 1.0, "max_predictions": 16}
REVERSAL = {"terminal_law": "reversal", "cycle_in_terminal": False, "predict_to_pass": False,
            "dt_terminal_s": 2.0}
"""The terminal phase before issue 23's item 2: reversals only, its predictions re-evaluating
the law at every 2 s step and ending at the target energy (the budget's first baseline)."""
SETTINGS: tuple[Setting, ...] = (
    Setting("default", "baseline"),
    Setting("reversal law", "terminal law", REVERSAL),
    Setting("Newton, no cycle model", "terminal law", {"cycle_in_terminal": False}),
    Setting("Newton, to e_f", "terminal law", {"predict_to_pass": False}),
    Setting("reversal, plant lag 0", "terminal law", REVERSAL, {"lag_s": 0.0}),
    Setting("dt_pred 5 s", "predictor step", {"dt_pred_s": 5.0}),
    Setting("dt_pred 2 s", "predictor step", {"dt_pred_s": 2.0}),
    Setting("dt_pred 1 s", "predictor step", {"dt_pred_s": 1.0}),
    Setting("dt_terminal 1 s", "terminal predictor step", {"dt_terminal_s": 1.0}),
    Setting("plant lag 0", "actuator lag (not in the predictor)", {}, {"lag_s": 0.0}),
    Setting("tol 50 m", "corrector tolerance", {"tol_m": 50.0}),
    Setting("tol 10 m", "corrector tolerance", {"tol_m": 10.0}),
    Setting("tol 1 m, 16 predictions", "corrector tolerance", {"tol_m": 1.0,
                                                               "max_predictions": 16}),
    Setting("guidance 2 s", "guidance cycle", {}, {"guidance_period_s": 2.0}),
    Setting("guidance 1 s", "guidance cycle", {}, {"guidance_period_s": 1.0}),
    Setting("every cycle (before item 4)", "corrector cadence", EVERY_CYCLE),
    Setting("re-plan every cycle", "corrector cadence", {"replan_every": 1}),
    Setting("no terminal phase", "terminal phase", {"terminal_time_s": 0.0}),
    Setting("terminal, no alpha", "terminal phase", {**REVERSAL, "terminal_alpha": False}),
    Setting("terminal 150 s", "terminal phase", {"terminal_time_s": 150.0}),
    Setting("fine predictor + tight corrector", "combined", FLOOR),
    Setting("... + guidance 1 s", "combined", FLOOR, {"guidance_period_s": 1.0}),
)
"""The budget's rows, in table order."""


def _scenario(name: str, overrides: dict[str, Any]) -> Scenario:
    # the scenario keeps its name, so its episodes' seeds (and draws) stay those of the name
    return apply_overrides(get_scenario(name), overrides)


def run_setting(st: Setting, scenarios: Sequence[str], episodes: dict[str, int],
                seed: int = 0) -> tuple[pd.DataFrame, NPCController]:
    """Fly one setting on each scenario; returns the episodes (with ``setting``, ``term``,
    ``ms_per_episode`` and ``predictions_per_episode`` columns) and the last controller."""
    frames = []
    ctrl = NPCController()
    for s in scenarios:
        ctrl = NPCController(NPCConfig().replace(**st.npc))
        ctrl.record = s == "Ideal"
        n = episodes[s]
        df = evaluate(ctrl, [_scenario(s, st.scenario)], n, seed, workers=1, progress=False,
                      chunk_size=n)
        c = ctrl.cost_summary()
        df.insert(0, "term", st.term)
        df.insert(0, "setting", st.name)
        # CPU time of the controller's calls (the first, which loads the compiled code, left
        # out), per episode
        df["ms_per_episode"] = 1e3 * c["cpu_s"] / n
        df["predictions_per_episode"] = c["predictions"] / n
        # Ideal: the cross-range at which the last cycle predicted the pass (terminal phase;
        # 0 where it never ran), to set beside the flown closest approach
        df["pred_xr_last_m"] = ctrl.history[-1]["xr"] if ctrl.history else float("nan")
        frames.append(df)
    return pd.concat(frames, ignore_index=True), ctrl


def predictor_check(history: list[dict[str, Any]], scenario: str = "Ideal",
                    dts: Sequence[float] = (10.0, 5.0, 2.0, 1.0)) -> pd.DataFrame:
    """Open-loop predictor error along a recorded flight.

    For every guidance cycle of ``history`` (:attr:`NPCController.history` of a default NPC)
    the cycle's plan (state, bank sign, sigma_0, alpha_f, kL, kD) is predicted to the target
    energy with each step in ``dts`` and with :data:`FINE_DT_S`; the rows give the
    differences of the range to go [m], altitude [m] and speed [m/s] at the target energy,
    and of the cross-range where the vehicle passes the target [m].
    """
    pc0 = predictor_constants(get_scenario(scenario), NPCConfig())
    out = np.empty(pr.NO)

    def pred(h: dict[str, Any], dt: float) -> np.ndarray:
        pc = pc0.copy()
        pc[pr.Q_DT] = dt
        pr.predict_one(h["x"], h["target"][0], h["target"][1], h["sign"], h["sigma0"],
                       h["alpha_f"], h["kL"], h["kD"], pc, out)
        return out.copy()

    rows = []
    for h in history:
        if h["sigma0"] < 0.0 or h["npred"] == 0:
            continue  # no plan yet, or a cycle that flew the last cycle's plan
        ref = pred(h, FINE_DT_S)
        for dt in dts:
            p = pred(h, dt)
            rows.append({"t_s": h["t"], "t_go_s": ref[pr.O_T], "dt_s": dt,
                         "d_range_m": p[pr.O_S] - ref[pr.O_S],
                         "d_alt_m": p[pr.O_H] - ref[pr.O_H],
                         "d_speed_mps": p[pr.O_V] - ref[pr.O_V],
                         "d_xr_m": p[pr.O_XR] - ref[pr.O_XR]})
    return pd.DataFrame(rows)


def run_budget(episodes: int, dispersed: str = "ICV", seed: int = 0,
               settings: Sequence[Setting] = SETTINGS, progress: bool = True) -> tuple[
                   pd.DataFrame, pd.DataFrame]:
    """Fly every setting on Ideal (one episode) and ``episodes`` of ``dispersed``.

    Returns:
        (all episodes, the open-loop predictor check of the first setting's Ideal flight).
    """
    frames, check = [], pd.DataFrame()
    eps = {"Ideal": 1, dispersed: episodes}
    for k, st in enumerate(settings):
        t0 = time.perf_counter()
        df, ideal_ctrl = run_setting(st, ["Ideal"], eps, seed)
        if k == 0:
            check = predictor_check(ideal_ctrl.history)
        dd, _ = run_setting(st, [dispersed], eps, seed)
        frames += [df, dd]
        if progress:
            print(f"{st.name:<36} {time.perf_counter() - t0:6.1f} s", flush=True)
    return pd.concat(frames, ignore_index=True), check


def _summary(df: pd.DataFrame) -> dict[str, float]:
    # the measures every summary counts (hgg.model.episode_summary), plus the NPC's cost
    s = summarise_columns({c: df[c].to_numpy() for c in df.columns})
    return {"miss": s["miss_mean_m"], "closest": s["miss_closest_mean_m"],
            "closest_max": s["miss_closest_max_m"], "alt": s["alt_err_mean_m"],
            "speed": s["speed_err_mean_mps"], "succ": 100.0 * s["success_rate"],
            "ms": df["ms_per_episode"].iloc[0], "npred": df["predictions_per_episode"].iloc[0],
            "xr": df["pred_xr_last_m"].iloc[0]}


def budget_table(df: pd.DataFrame, dispersed: str = "ICV") -> str:
    """The budget as a Markdown table: per setting, Ideal's miss, closest approach and the
    cross-range of the pass its last guidance cycle predicted, then
    the dispersed set's means (miss, closest approach, its max, |altitude error|, |speed
    error|), success and the NPC's cost per episode."""
    n = int((df["scenario"] == dispersed).sum() / max(df["setting"].nunique(), 1))
    head = (f"| Term | Setting | Ideal miss (m) | Ideal closest (m) "
            f"| Ideal last predicted \\|cross-range\\| (m) | {dispersed} miss μ (m) "
            f"| {dispersed} closest μ (m) | closest max (m) | \\|alt err\\| μ (m) "
            f"| \\|V err\\| μ (m/s) | success % | ms/episode ({dispersed}) "
            f"| predictions/episode |")
    lines = [f"<!-- {dispersed}: {n} episodes per setting -->", head, "|" + "---|" * 13]
    for name in dict.fromkeys(df["setting"]):
        d = df[df["setting"] == name]
        i = _summary(d[d["scenario"] == "Ideal"])
        s = _summary(d[d["scenario"] == dispersed])
        lines.append(
            f"| {d['term'].iloc[0]} | {name} | {i['miss']:.1f} | {i['closest']:.1f} "
            f"| {abs(i['xr']):.1f} "
            f"| {s['miss']:.1f} | {s['closest']:.1f} | {s['closest_max']:.0f} "
            f"| {s['alt']:.1f} | {s['speed']:.1f} | {s['succ']:.0f} | {s['ms']:.1f} "
            f"| {s['npred']:.0f} |")
    return "\n".join(lines) + "\n"


def predictor_table(check: pd.DataFrame) -> str:
    """The open-loop predictor check as a Markdown table: per step, the largest and the
    last-cycle differences to the 0.05 s prediction, over cycles by predicted time to go."""
    head = ("| Predictor step (s) | cycles | \\|Δ range\\| max, t_go > 300 s (m) "
            "| \\|Δ range\\| max, t_go ≤ 300 s (m) | \\|Δ range\\| last cycle (m) "
            "| \\|Δ alt\\| max (m) | \\|Δ V\\| max (m/s) | \\|Δ cross-range\\| max (m) |")
    lines = [head, "|" + "---|" * 8]
    for dt, d in check.groupby("dt_s", sort=False):
        far, near = d[d["t_go_s"] > 300.0], d[d["t_go_s"] <= 300.0]
        lines.append(
            f"| {dt:g} | {len(d)} | {far['d_range_m'].abs().max():.0f} "
            f"| {near['d_range_m'].abs().max():.0f} | {abs(d['d_range_m'].iloc[-1]):.1f} "
            f"| {d['d_alt_m'].abs().max():.0f} | {d['d_speed_mps'].abs().max():.1f} "
            f"| {d['d_xr_m'].abs().max():.0f} |")
    return "\n".join(lines) + "\n"


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m hgg.experiments.npc_budget``: fly the budget, write the CSVs and tables."""
    ap = argparse.ArgumentParser(prog="python -m hgg.experiments.npc_budget",
                                 description=__doc__.split("\n\n")[0])
    ap.add_argument("--episodes", type=int, default=50,
                    help="dispersed episodes per setting (default 50)")
    ap.add_argument("--dispersed", default="ICV", help="dispersed scenario (default ICV)")
    ap.add_argument("--seed", type=int, default=0, help="evaluation seed (default 0)")
    ap.add_argument("--only", nargs="*", default=None, metavar="SETTING",
                    help="run only these settings (names as in the table)")
    ap.add_argument("--out", default="results/npc_budget", help="output folder")
    a = ap.parse_args(argv)
    settings = SETTINGS if not a.only else tuple(s for s in SETTINGS if s.name in a.only)
    if not settings:
        ap.error(f"--only matches no setting; valid: {[s.name for s in SETTINGS]}")
    t0 = time.perf_counter()
    df, check = run_budget(a.episodes, a.dispersed, a.seed, settings)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    df.to_csv(out / "budget.csv", index=False)
    check.to_csv(out / "predictor.csv", index=False)
    md = budget_table(df, a.dispersed) + "\n" + predictor_table(check)
    (out / "budget.md").write_text(md)
    print(md)
    print(f"wrote {out}/budget.csv, predictor.csv, budget.md in "
          f"{time.perf_counter() - t0:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
