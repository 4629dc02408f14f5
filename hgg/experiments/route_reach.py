"""How large a lateral divert can the glider fly at all? A bound from optimal control.

The route scenarios ``Lateral-10%`` and ``Lateral-25%`` put one waypoint at mid-route, 10 % or
25 % of the initial range off the great circle. Whether any guidance can fly them is a
question about the vehicle, not about a policy, and this experiment answers it with the LQR's
optimal-control machinery (:mod:`hgg.baselines.lqr.waypoint_problem`): the nominal vehicle and
atmosphere, the nominal start (100 km, 7450 m/s, fpa -0.5 deg, heading to the target), the
waypoint placed as the scenarios place it, the target 8000 km away at 25 km and 1500 m/s, the
path limits, the attitude and rate limits, the AoA hold and the 4000 s limit.

It writes into ``--out``:

* ``reach.csv``: one row per question. ``sweep`` rows pin the offset (a fraction of the range)
  and ask IPOPT for any flight through the waypoint, warm-started from the last feasible
  answer (continuation); ``max`` rows free the offset and maximise it on one side, also with
  limits removed (the sensitivity rows) and with the waypoint elsewhere along the route.
  A feasible answer carries its flight time, the peaks of the path quantities (fractions of
  the limits), the speed and altitude at the waypoint and where the heading turns fastest
  on the way to it,
  and, for the nominal questions, the check of flying it open loop in hgg's simulator (the
  cross-track error at the waypoint and the miss at the target).
* ``reach.md``: the same as a Markdown table.
* ``provenance.json``.

Run::

    python -m hgg.experiments.route_reach --out results/route_reach
"""

from __future__ import annotations

import argparse
import functools
import math
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from hgg.baselines.lqr import waypoint_problem as wp
from hgg.baselines.lqr.replay import reintegrate
from hgg.baselines.lqr.solution import load_reference
from hgg.baselines.lqr.transcription import setup
from hgg.common.provenance import provenance
from hgg.common.results_folder import write_provenance
from hgg.model import kernel as kn

__all__ = ["SWEEP", "SENSITIVITY", "FRACTIONS", "main", "reach_table", "reach_markdown",
           "summarise"]

SWEEP: tuple[float, ...] = (0.01, 0.02, 0.025, 0.05, 0.10, 0.15, 0.20, 0.25)
"""Offsets pinned in the sweep, fractions of the range (left of the track)."""

INF = math.inf
SENSITIVITY: tuple[tuple[str, dict[str, Any]], ...] = (
    ("nominal", {}),
    ("no heating limit", {"margins": (INF, 1.0, 1.0)}),
    ("no dynamic-pressure limit", {"margins": (1.0, INF, 1.0)}),
    ("no load limit", {"margins": (1.0, 1.0, INF)}),
    ("no path limits", {"margins": (INF, INF, INF)}),
    ("rate limits x2", {"rate_margin": 2.0}),
    ("no AoA hold", {"hold": False}),
    ("no AoA hold, no path limits", {"hold": False, "margins": (INF, INF, INF)}),
    ("waypoint only (no target)", {"terminal": False}),
    ("waypoint only, no hold, no path limits",
     {"terminal": False, "hold": False, "margins": (INF, INF, INF)}),
)
"""The max-offset questions at mid-route: the nominal one and each limit removed."""

FRACTIONS: tuple[float, ...] = (0.25, 0.625, 0.75)
"""Other places of the waypoint along the route (fractions of the way) for the max offset."""

D2R = math.pi / 180.0


def summarise(wn: wp.WaypointNlp, o: wp.Outcome) -> dict[str, Any]:
    """The numbers of one answer: the trajectory's figures when feasible, else NaN."""
    P = wn.P
    row: dict[str, Any] = {"status": o.status, "feasible": o.success,
                           "iterations": o.iterations, "solve_s": round(o.wall_s, 2)}
    keys = ("offset_pct", "offset_km", "t_final_s", "t_gate_s", "v_gate_mps", "h_gate_km",
            "peak_qdot", "peak_q", "peak_n", "max_bank_deg", "max_turn_deg_s", "turn_v_mps",
            "turn_h_km", "h_min_before_gate_km")
    row.update(dict.fromkeys(keys, float("nan")))
    if not o.success:
        return row
    r = o.ref
    x = r.x
    path = np.asarray(P.g.map(len(r.t))(x.T)).T / P.g_sc
    kg = int(np.searchsorted(r.t, o.t_gate))
    turn = np.abs(r.xdot[:, kn.S_PSI])  # heading rate [rad/s]
    kt = int(np.argmax(turn[:kg + 1]))  # the fastest turn on the way to the waypoint
    row.update({
        "offset_pct": 100.0 * o.offset, "offset_km": o.offset * wn.gate.range_m / 1e3,
        "t_final_s": r.t_final, "t_gate_s": o.t_gate, "v_gate_mps": x[kg, kn.S_V],
        "h_gate_km": (x[kg, kn.S_R] - P.re) / 1e3,
        "peak_qdot": path[:, 0].max(), "peak_q": path[:, 1].max(), "peak_n": path[:, 2].max(),
        "max_bank_deg": np.degrees(np.abs(x[:, kn.S_SIGMA]).max()),
        "max_turn_deg_s": np.degrees(turn[kt]), "turn_v_mps": x[kt, kn.S_V],
        "turn_h_km": (x[kt, kn.S_R] - P.re) / 1e3,
        "h_min_before_gate_km": (x[:kg + 1, kn.S_R].min() - P.re) / 1e3,
    })
    return row


def fly_check(wn: wp.WaypointNlp, o: wp.Outcome) -> dict[str, float]:
    """Fly a feasible answer's attitude profile open loop in hgg's simulator (5 s held rates,
    :func:`~hgg.baselines.lqr.replay.reintegrate`): the cross-track error where the flight
    crosses the waypoint's gate [km] and the terminal miss [km]."""
    info = reintegrate(o.ref)
    tr = info["trajectory"]
    along, cross = wn.gate.cross(tr[:, 1 + kn.S_THETA], tr[:, 1 + kn.S_PHI])
    k = int(np.argmax(along > 0.0))
    at = float(np.interp(0.0, along[k - 1:k + 1], cross[k - 1:k + 1])) if k else float("nan")
    return {"sim_gate_err_km": (at - o.offset * wn.gate.range_m) / 1e3,
            "sim_miss_km": float(info.get("miss_m", float("nan"))) / 1e3}


def _row(mission: str, case: str, frac: float, side: float, asked: float | None,
         wn: wp.WaypointNlp, o: wp.Outcome, check: bool) -> dict[str, Any]:
    row = {"mission": mission, "case": case, "frac": frac, "side": "left" if side > 0 else "right",
           "asked_pct": float("nan") if asked is None else 100.0 * asked, **summarise(wn, o),
           "sim_gate_err_km": float("nan"), "sim_miss_km": float("nan")}
    if check and o.success:
        row.update(fly_check(wn, o))
    return row


def sweep_rows(mission: str, wn: wp.WaypointNlp, offsets: Sequence[float],
               check: bool) -> list[dict[str, Any]]:
    """Pin each offset in turn (left), warm-started from the last feasible answer."""
    rows = []
    for off in offsets:
        o = wp.solve(wn, wp.Settings(offset=off))
        rows.append(_row(mission, "sweep", wn.frac, 1.0, off, wn, o, check))
        print(f"{mission} sweep {100 * off:5.1f} %: {o.status}", flush=True)
    return rows


def max_rows(mission: str, wn: wp.WaypointNlp, cases: Sequence[tuple[str, dict[str, Any]]],
             sides: Sequence[float], check: bool) -> list[dict[str, Any]]:
    """Maximise the offset for each case and side, each from the same first guess."""
    rows = []
    guess = wn.guess.copy()
    for case, kw in cases:
        for side in sides:
            o = wp.solve(wn, wp.Settings(offset=None, side=side, **kw), guess=guess, keep=False)
            rows.append(_row(mission, f"max: {case}", wn.frac, side, None, wn, o,
                             check and case == "nominal"))
            print(f"{mission} max {case} ({'left' if side > 0 else 'right'}): {o.status}, "
                  f"{100 * o.offset:.2f} %", flush=True)
    return rows


def _built(mission: str, nodes: int, frac: float,
           order: tuple[str, str, str] = wp.GATE_IN_HOLD) -> wp.WaypointNlp:
    return wp.build(setup(mission, nodes, None), load_reference(mission), frac=frac, order=order)


def reach_table(nodes: int = 60, missions: Sequence[str] = ("lat0", "lat30"),
                check: bool = True) -> pd.DataFrame:
    """Every question of the experiment (see the module docstring), one row each.

    Args:
        nodes: collocation intervals per phase (three phases).
        missions: the LQR missions to start from (``lat0`` is the nominal Optim start).
        check: fly the nominal feasible answers in the simulator.
    """
    rows: list[dict[str, Any]] = []
    main_mission = missions[0]
    wn = _built(main_mission, nodes, 0.5)
    rows += sweep_rows(main_mission, wn, SWEEP, check)
    wn = _built(main_mission, nodes, 0.5)
    rows += max_rows(main_mission, wn, SENSITIVITY, (1.0,), check)
    rows += max_rows(main_mission, wn, SENSITIVITY[:1], (-1.0,), check)
    # The same questions with the waypoint passed after the hold. Its first guess (the
    # great-circle reference, whose hold ends far beyond mid-route) is poor, so a pinned
    # zero offset without the target or the path limits comes first (not a row).
    after = _built(main_mission, nodes, 0.5, wp.GATE_AFTER_HOLD)
    wp.solve(after, wp.Settings(offset=0.0, terminal=False, margins=(INF, INF, INF)))
    for row in max_rows(main_mission, after, [SENSITIVITY[0], *SENSITIVITY[-2:]], (1.0,), False):
        row["case"] += ", waypoint after the AoA hold"
        rows.append(row)
    for frac in FRACTIONS:
        rows += max_rows(main_mission, _built(main_mission, nodes, frac), SENSITIVITY[:1],
                         (1.0,), False)
    for mission in missions[1:]:
        rows += max_rows(mission, _built(mission, nodes, 0.5), SENSITIVITY[:1], (1.0, -1.0),
                         False)
    return pd.DataFrame(rows)


def _cell(ok: bool, v: float, fmt: str) -> str:
    """A figure of a feasible answer, formatted; "-" for an infeasible one or a missing value."""
    return "-" if not ok or not np.isfinite(v) else format(v, fmt)


def reach_markdown(df: pd.DataFrame) -> str:
    """The table as Markdown: offsets in % and km, figures of feasible answers."""
    head = ("| mission | question | waypoint at | side | offset % | offset km | IPOPT | "
            "t_f s | V at wp m/s | h at wp km | peak Qdot / q / n | fastest turn before wp "
            "deg/s (at V m/s, h km) | sim check: wp err km, miss km |")
    lines = [head, "|" + "---|" * 13]
    for r in df.itertuples(index=False):
        off = r.asked_pct if r.case == "sweep" else r.offset_pct
        f = functools.partial(_cell, bool(r.feasible))
        chk = ("-" if not np.isfinite(r.sim_miss_km) else
               f"{r.sim_gate_err_km:+.1f}, {r.sim_miss_km:.1f}")
        off_s = "-" if not np.isfinite(off) else f"{off:.2f}"
        km = off * 80.0 if np.isfinite(off) else float("nan")  # 1 % of 8000 km
        lines.append(
            f"| {r.mission} | {r.case} | {r.frac:g} | {r.side} | {off_s} | "
            f"{'-' if not np.isfinite(km) else f'{km:.0f}'} | {r.status} | "
            f"{f(r.t_final_s, '.0f')} | {f(r.v_gate_mps, '.0f')} | {f(r.h_gate_km, '.1f')} | "
            f"{f(r.peak_qdot, '.2f')} / {f(r.peak_q, '.2f')} / {f(r.peak_n, '.2f')} | "
            f"{f(r.max_turn_deg_s, '.3f')} ({f(r.turn_v_mps, '.0f')}, {f(r.turn_h_km, '.1f')}) "
            f"| {chk} |")
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    """Run every question and write the table, its Markdown and the provenance."""
    ap = argparse.ArgumentParser(prog="python -m hgg.experiments.route_reach",
                                 description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default="results/route_reach")
    ap.add_argument("--nodes", type=int, default=60, help="collocation intervals per phase")
    ap.add_argument("--no-check", action="store_true", help="skip the simulator checks")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    df = reach_table(args.nodes, check=not args.no_check)
    df.to_csv(out / "reach.csv", index=False, float_format="%.6g")
    md = reach_markdown(df)
    (out / "reach.md").write_text(md + "\n")
    write_provenance(out, provenance(label="route-reach", nodes=args.nodes,
                                     sweep=list(SWEEP), fractions=list(FRACTIONS),
                                     wall_time_s=round(time.perf_counter() - t0, 3)))
    print(md)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
