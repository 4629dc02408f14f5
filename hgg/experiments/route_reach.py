"""How large a lateral divert can the glider fly? Bounds from optimal control.

The route scenarios ``Lateral-10%`` and ``Lateral-25%`` put one waypoint at mid-route, 10 % or
25 % of the initial range off the great circle, and start the flight heading along the route
spline's tangent (:func:`hgg.model.randomisation.sample_route`): 16.4 deg off the great
circle for 10 %, 37.6 deg for 25 %. Whether a guidance can fly them through the waypoint is a
question about the vehicle, not about a policy, and this experiment answers it with the LQR's
optimal-control machinery (:mod:`hgg.baselines.lqr.waypoint_problem`): the nominal vehicle and
atmosphere, the nominal start (lon 25 deg, lat 0, 100 km, 7450 m/s, fpa -0.5 deg), the
waypoint placed as the scenarios place it, the target 8000 km east at 25 km and 1500 m/s, the
path limits, the attitude and rate limits, the AoA hold and the 4000 s limit. Three start
headings: the **scenario**'s (:func:`~hgg.baselines.lqr.waypoint_problem.scenario_heading`,
a function of the offset), a **free** one (the best start for each question) and the
**great circle**'s (the mission's start, as for a route that changes after launch).

It writes into ``--out``:

* ``reach.csv``: one row per question. ``window`` rows (scenario heading) free the offset
  and find the smallest and the largest offset at which the flight can cross the waypoint's
  gate from that start and still reach the target: the waypoint is flyable when it lies in
  the window. ``sweep`` rows pin the offset and ask for any flight through the waypoint,
  warm-started from the last feasible answer or the nearer window end (continuation).
  ``max`` rows find the largest flyable offset: free offset maximised (free or great-circle
  heading), or bisection on the window (scenario heading, whose start moves with the offset);
  also with limits removed (the sensitivity rows). A feasible answer carries its start
  heading, flight time, the peaks of the path quantities (fractions of the limits), the speed
  and altitude at the waypoint, the fastest turn (when, at which speed and altitude), and, for
  the nominal questions, the check of flying it open loop in hgg's simulator (the cross-track
  error at the waypoint and the miss at the target).
* ``reach.md``: the same as a Markdown table.
* ``provenance.json``.

Run::

    python -m hgg.experiments.route_reach --out docs/study/route_reach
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

__all__ = ["SWEEP", "SENSITIVITY", "FRACTIONS", "HEADINGS", "main", "reach_table",
           "reach_markdown", "summarise", "start_heading", "window", "flyable"]

SWEEP: tuple[float, ...] = (0.01, 0.025, 0.05, 0.10, 0.15, 0.20, 0.25, 0.30)
"""Offsets pinned in the sweep, fractions of the range (left of the track)."""

HEADINGS: tuple[str, ...] = ("scenario", "free", "great circle")
"""The start headings: the route scenario's, free, the great circle's."""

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
"""The questions with each limit removed: the nominal one first."""

FRACTIONS: tuple[float, ...] = (0.25, 0.625, 0.75)
"""Other places of the waypoint along the route (fractions of the way) for the max offset
from the great-circle heading."""

WINDOW_AT = 0.10
"""The offset (Lateral-10%) whose scenario-heading window is asked with each limit removed."""

D2R = math.pi / 180.0


def start_heading(case: str, wn: wp.WaypointNlp, offset: float) -> float | None:
    """The start heading of a case for a waypoint ``offset`` across [rad, relative to the
    great circle's]; None: free."""
    if case == "scenario":
        return wp.scenario_heading(wn.P, wn.frac, offset)
    return None if case == "free" else 0.0


def summarise(wn: wp.WaypointNlp, o: wp.Outcome) -> dict[str, Any]:
    """The numbers of one answer: the trajectory's figures when feasible, else NaN."""
    P = wn.P
    row: dict[str, Any] = {"status": o.status, "feasible": o.success,
                           "iterations": o.iterations, "solve_s": round(o.wall_s, 2)}
    keys = ("offset_pct", "offset_km", "heading_deg", "t_final_s", "t_gate_s", "v_gate_mps",
            "h_gate_km", "peak_qdot", "peak_q", "peak_n", "max_bank_deg", "max_turn_deg_s",
            "turn_t_s", "turn_v_mps", "turn_h_km", "h_min_before_gate_km")
    row.update(dict.fromkeys(keys, float("nan")))
    if not o.success:
        return row
    r = o.ref
    x = r.x
    path = np.asarray(P.g.map(len(r.t))(x.T)).T / P.g_sc
    kg = int(np.searchsorted(r.t, o.t_gate))
    turn = np.abs(r.xdot[:, kn.S_PSI])  # heading rate [rad/s]
    kt = int(np.argmax(turn))  # the fastest turn of the flight
    row.update({
        "offset_pct": 100.0 * o.offset, "offset_km": o.offset * wn.gate.range_m / 1e3,
        "heading_deg": math.degrees(o.heading),
        "t_final_s": r.t_final, "t_gate_s": o.t_gate, "v_gate_mps": x[kg, kn.S_V],
        "h_gate_km": (x[kg, kn.S_R] - P.re) / 1e3,
        "peak_qdot": path[:, 0].max(), "peak_q": path[:, 1].max(), "peak_n": path[:, 2].max(),
        "max_bank_deg": np.degrees(np.abs(x[:, kn.S_SIGMA]).max()),
        "max_turn_deg_s": np.degrees(turn[kt]), "turn_t_s": r.t[kt],
        "turn_v_mps": x[kt, kn.S_V], "turn_h_km": (x[kt, kn.S_R] - P.re) / 1e3,
        "h_min_before_gate_km": (x[:kg + 1, kn.S_R].min() - P.re) / 1e3,
    })
    return row


def fly_check(wn: wp.WaypointNlp, o: wp.Outcome) -> dict[str, float]:
    """Fly a feasible answer's attitude profile open loop in hgg's simulator from the answer's
    start (5 s held rates, :func:`~hgg.baselines.lqr.replay.reintegrate`): the cross-track
    error where the flight crosses the waypoint's gate [km] and the terminal miss [km]."""
    info = reintegrate(o.ref)
    tr = info["trajectory"]
    along, cross = wn.gate.cross(tr[:, 1 + kn.S_THETA], tr[:, 1 + kn.S_PHI])
    k = int(np.argmax(along > 0.0))
    at = float(np.interp(0.0, along[k - 1:k + 1], cross[k - 1:k + 1])) if k else float("nan")
    return {"sim_gate_err_km": (at - o.offset * wn.gate.range_m) / 1e3,
            "sim_miss_km": float(info.get("miss_m", float("nan"))) / 1e3}


def _row(mission: str, heading: str, case: str, wn: wp.WaypointNlp, o: wp.Outcome,
         side: float, asked: float | None, check: bool) -> dict[str, Any]:
    row = {"mission": mission, "heading": heading, "case": case, "frac": wn.frac,
           "side": "left" if side > 0 else "right",
           "asked_pct": float("nan") if asked is None else 100.0 * asked, **summarise(wn, o),
           "sim_gate_err_km": float("nan"), "sim_miss_km": float("nan")}
    if check and o.success:
        row.update(fly_check(wn, o))
    return row


def window(wn: wp.WaypointNlp, heading: float, guesses: dict[float, np.ndarray],
           **kw: Any) -> dict[float, wp.Outcome]:
    """The smallest (-1) and largest (+1) gate offset reachable from a start heading, each
    side warm-started from ``guesses[side]`` and, on success, updating it."""
    out = {}
    for side in (-1.0, 1.0):
        o = wp.solve(wn, wp.Settings(offset=None, side=side, heading=heading, **kw),
                     guess=guesses.get(side), keep=True)
        if o.success:
            guesses[side] = wn.guess.copy()
        out[side] = o
    return out


def flyable(win: dict[float, wp.Outcome], offset: float) -> bool:
    """The waypoint lies within a window (both ends solved)."""
    lo, hi = win[-1.0], win[1.0]
    return lo.success and hi.success and lo.offset - 1e-6 <= offset <= hi.offset + 1e-6


def scenario_rows(mission: str, wn: wp.WaypointNlp, offsets: Sequence[float],
                  check: bool) -> list[dict[str, Any]]:
    """Scenario heading: the window of each pinned offset's start, then the pinned offset
    warm-started from the nearer window end; then the largest flyable offset by bisection."""
    rows: list[dict[str, Any]] = []
    guesses: dict[float, np.ndarray] = {}
    feasible: list[float] = []
    infeasible: list[float] = []
    for off in offsets:
        h = wp.scenario_heading(wn.P, wn.frac, off)
        win = window(wn, h, guesses)
        for side, o in win.items():
            rows.append(_row(mission, "scenario", "window", wn, o, side, off, False))
        near = min((s for s in win if win[s].success), default=None,
                   key=lambda s: abs(win[s].offset - off))
        o = wp.solve(wn, wp.Settings(offset=off, heading=h),
                     guess=None if near is None else guesses[near], keep=False)
        rows.append(_row(mission, "scenario", "sweep", wn, o, 1.0, off, check))
        (feasible if o.success else infeasible).append(off)
        print(f"scenario {100 * off:5.1f} % ({math.degrees(h):.1f} deg): window "
              f"{100 * win[-1.0].offset:.2f}..{100 * win[1.0].offset:.2f} %, {o.status}",
              flush=True)
    if feasible:
        a = max(feasible)
        b = min((x for x in infeasible if x > a), default=None)
        if b is not None:
            for _ in range(7):  # the window moves with the offset: bisect on flyability
                mid = 0.5 * (a + b)
                a, b = (mid, b) if flyable(window(wn, wp.scenario_heading(wn.P, wn.frac, mid),
                                                  guesses), mid) else (a, mid)
        o = wp.solve(wn, wp.Settings(offset=a, heading=wp.scenario_heading(wn.P, wn.frac, a)),
                     guess=guesses.get(-1.0), keep=False)
        rows.append(_row(mission, "scenario", "max: nominal", wn, o, 1.0, a, check))
    return rows


def window_sensitivity(mission: str, wn: wp.WaypointNlp,
                       cases: Sequence[tuple[str, dict[str, Any]]]) -> list[dict[str, Any]]:
    """The window of Lateral-10%'s scenario start with each limit removed (which one binds)."""
    rows: list[dict[str, Any]] = []
    h = wp.scenario_heading(wn.P, wn.frac, WINDOW_AT)
    base: dict[float, np.ndarray] = {}
    window(wn, h, base)
    for case, kw in cases:
        win = window(wn, h, dict(base), **kw)
        for side, o in win.items():
            rows.append(_row(mission, "scenario", f"window: {case}", wn, o, side, WINDOW_AT,
                             False))
        print(f"scenario window {case}: {100 * win[-1.0].offset:.2f}.."
              f"{100 * win[1.0].offset:.2f} %", flush=True)
    return rows


def sweep_rows(mission: str, heading: str, wn: wp.WaypointNlp, offsets: Sequence[float],
               check: bool) -> list[dict[str, Any]]:
    """Pin each offset in turn (left), warm-started from the last feasible answer."""
    rows = []
    for off in offsets:
        o = wp.solve(wn, wp.Settings(offset=off, heading=start_heading(heading, wn, off)))
        rows.append(_row(mission, heading, "sweep", wn, o, 1.0, off, check))
        print(f"{heading} sweep {100 * off:5.1f} %: {o.status}", flush=True)
    return rows


def max_rows(mission: str, heading: str, wn: wp.WaypointNlp,
             cases: Sequence[tuple[str, dict[str, Any]]], sides: Sequence[float],
             check: bool) -> list[dict[str, Any]]:
    """Maximise the offset for each case and side, each from the same first guess (free or
    great-circle heading)."""
    rows = []
    guess = wn.guess.copy()
    for case, kw in cases:
        for side in sides:
            st = wp.Settings(offset=None, side=side, heading=start_heading(heading, wn, 0.0),
                             **kw)
            o = wp.solve(wn, st, guess=guess, keep=False)
            rows.append(_row(mission, heading, f"max: {case}", wn, o, side, None,
                             check and case == "nominal"))
            print(f"{heading} max {case} ({'left' if side > 0 else 'right'}): {o.status}, "
                  f"{100 * o.offset:.2f} %", flush=True)
    return rows


def _built(mission: str, nodes: int, frac: float) -> wp.WaypointNlp:
    return wp.build(setup(mission, nodes, None), load_reference(mission), frac=frac)


def reach_table(nodes: int = 60, missions: Sequence[str] = ("lat0", "lat30"),
                check: bool = True) -> pd.DataFrame:
    """Every question of the experiment (see the module docstring), one row each.

    Args:
        nodes: collocation intervals per phase (three phases).
        missions: the LQR missions to start from (``lat0`` is the nominal Optim start).
        check: fly the nominal feasible answers in the simulator.
    """
    rows: list[dict[str, Any]] = []
    m0 = missions[0]
    wn = _built(m0, nodes, 0.5)
    first = wn.guess.copy()
    rows += scenario_rows(m0, wn, SWEEP, check)
    wn.guess = first.copy()
    rows += window_sensitivity(m0, wn, SENSITIVITY)
    for heading in HEADINGS[1:]:
        wn.guess = first.copy()
        rows += sweep_rows(m0, heading, wn, SWEEP, check)
        wn.guess = first.copy()
        rows += max_rows(m0, heading, wn, SENSITIVITY, (1.0,), check)
    wn.guess = first.copy()
    rows += max_rows(m0, "great circle", wn, SENSITIVITY[:1], (-1.0,), check)
    for frac in FRACTIONS:
        rows += max_rows(m0, "great circle", _built(m0, nodes, frac), SENSITIVITY[:1], (1.0,),
                         False)
    for mission in missions[1:]:
        rows += max_rows(mission, "great circle", _built(mission, nodes, 0.5), SENSITIVITY[:1],
                         (1.0, -1.0), False)
    return pd.DataFrame(rows)


def _cell(ok: bool, v: float, fmt: str) -> str:
    """A figure of a feasible answer, formatted; "-" for an infeasible one or a missing value."""
    return "-" if not ok or not np.isfinite(v) else format(v, fmt)


def _question(r: Any) -> str:
    """A row's question in words."""
    if r.case.startswith("window"):
        end = "smallest" if r.side == "right" else "largest"
        rest = r.case.partition(": ")[2]
        return f"window of {r.asked_pct:g} %'s start: {end}" + (f" ({rest})" if rest else "")
    return r.case if r.case == "sweep" else f"{r.case} ({r.side})"


def reach_markdown(df: pd.DataFrame) -> str:
    """The table as Markdown: offsets in % and km, figures of feasible answers."""
    head = ("| mission | start heading | question | waypoint at | offset % | offset km | "
            "start heading deg | IPOPT | t_f s | V at wp m/s | h at wp km | peak Qdot / q / n | "
            "fastest turn deg/s (at t s, V m/s, h km) | sim check: wp err km, miss km |")
    lines = [head, "|" + "---|" * 14]
    for r in df.itertuples(index=False):
        off = r.asked_pct if r.case == "sweep" else r.offset_pct
        f = functools.partial(_cell, bool(r.feasible))
        chk = ("-" if not np.isfinite(r.sim_miss_km) else
               f"{r.sim_gate_err_km:+.1f}, {r.sim_miss_km:.1f}")
        ok = np.isfinite(off) and (r.case == "sweep" or bool(r.feasible))
        off_s, km_s = (f"{off:.2f}", f"{off * 80.0:.0f}") if ok else ("-", "-")  # 1 % = 80 km
        lines.append(
            f"| {r.mission} | {r.heading} | {_question(r)} | {r.frac:g} | {off_s} | {km_s} | "
            f"{f(r.heading_deg, '.2f')} | {r.status} | "
            f"{f(r.t_final_s, '.0f')} | {f(r.v_gate_mps, '.0f')} | {f(r.h_gate_km, '.1f')} | "
            f"{f(r.peak_qdot, '.2f')} / {f(r.peak_q, '.2f')} / {f(r.peak_n, '.2f')} | "
            f"{f(r.max_turn_deg_s, '.3f')} ({f(r.turn_t_s, '.0f')}, {f(r.turn_v_mps, '.0f')}, "
            f"{f(r.turn_h_km, '.1f')}) | {chk} |")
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
                                     headings=list(HEADINGS),
                                     wall_time_s=round(time.perf_counter() - t0, 3)))
    print(md)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
