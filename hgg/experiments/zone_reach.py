"""Which no-fly-zone routes can the glider fly at all? Optimal control around each episode's zones.

``NFZ-1`` and ``NFZ-2`` put one or two zones of 200-400 km radius near the great circle,
30-70 % along an 8000 km route, and start the flight on the planner's route around them
(:func:`hgg.core.zones.plan_route`). Whether any guidance can keep out of them and still
reach the target is a question about the vehicle, and this experiment asks it of the LQR's
optimal-control machinery (:mod:`hgg.baselines.lqr.zone_problem`): for every test episode of
the row (the seeds ``hgg eval`` and ``make eval-all`` fly), the nominal vehicle from the
episode's own start on its own heading, to its own target, with every collocation point
outside every zone. Each episode is asked:

1. **pinned**: from the scenario's start heading (the route spline's tangent), first
   directly from the warm start, then, if IPOPT finds nothing, by continuation in the zones'
   radius (0, 0.5, 0.8, 1 of it);
2. **free**: where (1) found nothing, the same with the start heading free (a bound for a
   guidance that may also choose its launch heading); and where that finds a flight, the
   heading walked back from the free answer's to the scenario's, which tries the zones on
   the sides the free answer passed them (``how`` = "from the free heading").

A feasible answer is flown open loop in hgg's simulator (:func:`~hgg.baselines.lqr.replay.
reintegrate` with the episode, so the simulator monitors the zones): its terminal miss and
its smallest zone clearance at the simulator's guidance steps (every 5 s). Answers are local: the first
guess follows the planner's route, so a zone is tried on the planner's side only.

It writes into ``--out``:

* ``reach.csv``: per episode its seed, zone geometry (fraction along, offset from the great
  circle, radius), whether the zones lie on opposite sides of the great circle (a weaving
  route), the verdicts and the numbers of each feasible answer;
* ``reach.md``: the share flyable, by kind of route, and, for each controller folder given
  with ``--flown`` (an ``episodes.csv`` of the row), its success without a zone entry on the
  flyable episodes and on the others;
* ``provenance.json``.

Run::

    python -m hgg.experiments.zone_reach --out docs/study/zone_reach --episodes 300 \\
        --flown "results/routes/route policy" --flown results/routes/NPC
"""

from __future__ import annotations

import argparse
import math
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from gymnasium.utils import seeding

from hgg.baselines.lqr import zone_problem as zp
from hgg.baselines.lqr.replay import reintegrate
from hgg.common.provenance import provenance
from hgg.common.results_folder import write_provenance
from hgg.core.geometry import haversine, unit_vector
from hgg.evaluation.seeds import episode_seed
from hgg.experiments.global_reach import read_flown
from hgg.model import kernel as kn
from hgg.model.randomisation import Episode, sample_episode
from hgg.model.scenarios import get_scenario
from hgg.results.stats import wilson

__all__ = ["CONTINUATION", "HEADING_STEPS", "geometry", "ask", "reach_table", "reach_markdown", "main"]

CONTINUATION: tuple[float, ...] = (0.0, 0.5, 0.8, 1.0)
"""The zones' radius scales of the continuation, when the direct solve finds nothing."""

HEADING_STEPS: tuple[float, ...] = (0.25, 0.5, 0.75, 1.0)
"""Fractions of the way from a free answer's start heading back to the scenario's."""


def geometry(ep: Episode, re: float) -> dict[str, Any]:
    """Each zone's fraction along the start-target great circle, signed offset from it
    (left of travel positive) and radius [km], and whether the zones lie on both sides."""
    s = np.array(unit_vector(ep.state0[kn.S_THETA], ep.state0[kn.S_PHI]))
    t = np.array(unit_vector(ep.target_lon, ep.target_lat))
    left = np.cross(s, t)
    arc = math.atan2(float(np.linalg.norm(left)), float(s @ t))
    left /= np.linalg.norm(left)
    fwd = np.cross(left, s)
    row: dict[str, Any] = {"zones": len(ep.zones)}
    sides = []
    for k, z in enumerate(ep.zones, start=1):
        c = np.array(unit_vector(z.lon, z.lat))
        along = math.atan2(float(c @ fwd), float(c @ s)) / arc
        off = re * math.asin(float(np.clip(c @ left, -1.0, 1.0)))
        sides.append(math.copysign(1.0, off))
        row |= {f"z{k}_frac": along, f"z{k}_offset_km": off / 1e3,
                f"z{k}_radius_km": z.radius / 1e3}
    row["weave"] = len(set(sides)) > 1
    return row


def _answer(prefix: str, zn: zp.ZoneNlp, o: zp.ZoneOutcome, check: bool) -> dict[str, Any]:
    row: dict[str, Any] = {f"{prefix}_status": o.status, f"{prefix}": o.success}
    if not o.success:
        return row
    row |= {f"{prefix}_clearance_km": o.clearance_m / 1e3, f"{prefix}_t_final_s": o.t[-1],
            f"{prefix}_heading_deg": math.degrees(o.heading),
            f"{prefix}_max_bank_deg": math.degrees(float(np.abs(o.x[:, kn.S_SIGMA]).max()))}
    if check:
        info = reintegrate(zp.as_reference(zn, o), episode=zp.start_episode(zn, o))
        flown = info["trajectory"][:, 1:]  # the states at every 5 s guidance step
        row |= {f"{prefix}_sim_miss_km": float(info.get("miss_m", math.nan)) / 1e3,
                f"{prefix}_sim_clearance_km": zp.clearance_m(zn, flown) / 1e3}
    return row


def _continued(zn: zp.ZoneNlp, heading: float | None) -> tuple[zp.ZoneOutcome, str]:
    """The zones from ``heading``: directly from the current guess, then, if IPOPT finds
    nothing, by continuation in their radius from a fresh guess (:data:`CONTINUATION`)."""
    o = zp.solve(zn, zp.ZoneSettings(scale=1.0, heading=heading))
    if o.success:
        return o, "direct"
    zn.guess = zn.initial.copy()
    for sc in CONTINUATION:
        o = zp.solve(zn, zp.ZoneSettings(scale=sc, heading=heading))
        if not o.success:
            break
    return o, "continuation" if o.success else "-"


def ask(ep: Episode, nodes: int = 40, check: bool = True) -> dict[str, Any]:
    """The pinned and (where needed) free-heading questions for one episode.

    Pinned first (:func:`_continued`). Where that finds nothing, the heading is freed; and
    where the free start finds a flight, the heading is walked back from it to the
    scenario's in :data:`HEADING_STEPS`, each step warm-started from the last: that tries
    the zones on the sides the free answer passed them, which the planner's guess may not.
    """
    wall0 = time.perf_counter()
    zn = zp.build(zp.episode_problem(ep, nodes))
    o, how = _continued(zn, 0.0)
    row: dict[str, Any] = {}
    if not o.success:
        zn.guess = zn.initial.copy()
        of, _ = _continued(zn, None)
        row |= _answer("free", zn, of, check)
        if of.success:
            h_free = of.heading
            for lam in HEADING_STEPS:
                o = zp.solve(zn, zp.ZoneSettings(scale=1.0, heading=(1.0 - lam) * h_free))
                if not o.success:
                    break
            how = "from the free heading" if o.success else "-"
    else:
        row["free"] = True
    row = {"how": how, **_answer("pinned", zn, o, check), **row}
    row["solve_s"] = time.perf_counter() - wall0
    return row


def reach_table(episodes: int, seed: int = 0, scenario: str = "NFZ-2", nodes: int = 40,
                check: bool = True, first: int = 0) -> pd.DataFrame:
    """The questions for test episodes ``first .. first + episodes - 1`` of ``scenario``."""
    s = get_scenario(scenario)
    if not s.route.zone_count and not s.route.zones_deg:
        raise ValueError(f"scenario {scenario!r} has no no-fly zones")
    rows = []
    for e in range(first, first + episodes):
        sd = episode_seed(s, e, seed)
        rng, _ = seeding.np_random(sd)
        ep = sample_episode(rng, s)
        x0 = ep.state0
        row: dict[str, Any] = {
            "episode": e, "seed": sd,
            "range_km": float(haversine(x0[1], x0[2], ep.target_lon, ep.target_lat,
                                        s.earth.radius_m)) / 1e3,
            **geometry(ep, s.earth.radius_m), **ask(ep, nodes, check)}
        rows.append(row)
        print(f"episode {e}: pinned {row['pinned']} ({row['how']}), free {row['free']}, "
              f"weave {row['weave']}, {row['solve_s']:.1f} s", flush=True)
    return pd.DataFrame(rows)


def _share(k: int, n: int) -> str:
    if not n:
        return "-"
    lo, hi = wilson(k, n)
    return f"{100 * k / n:.1f} % ({k} of {n}; 95 % CI [{lo:.1f}, {hi:.1f}])"


def _pct(ok: pd.Series) -> str:
    return f"{100 * ok.mean():.1f} ({int(ok.sum())} of {len(ok)})" if len(ok) else "-"


def reach_markdown(table: pd.DataFrame, flown: dict[str, pd.DataFrame], scenario: str) -> str:
    """The share flyable (all, weaving, one-sided) and each flown controller's success
    without a zone entry on the flyable episodes and on the others."""
    lines = [f"{scenario}: {len(table)} test episodes, nominal vehicle from each episode's start.",
             "", "| routes | flyable from the scenario's heading | flyable with the heading free |",
             "|---|---|---|"]
    for name, d in (("all", table), ("weaving (zones on both sides)", table[table["weave"]]),
                    ("one-sided", table[~table["weave"]])):
        lines.append(f"| {name} | {_share(int(d['pinned'].sum()), len(d))} | "
                     f"{_share(int(d['free'].sum()), len(d))} |")
    if flown:
        lines += ["", "| controller | episodes | success without a zone entry, flyable % | "
                  "the same, not flyable % |", "|---|---|---|---|"]
    for name, df in flown.items():
        m = df[df["scenario"] == scenario].merge(table[["episode", "pinned"]], on="episode")
        ok = m["success"].astype(bool) & ~m["zone_entry"].astype(bool)
        lines.append(f"| {name} | {len(m)} | {_pct(ok[m['pinned']])} | "
                     f"{_pct(ok[~m['pinned']])} |")
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    """Ask every episode, join the flown results, write the files."""
    ap = argparse.ArgumentParser(prog="python -m hgg.experiments.zone_reach",
                                 description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default="results/zone_reach")
    ap.add_argument("--scenario", default="NFZ-2", help="a scenario with no-fly zones")
    ap.add_argument("--episodes", type=int, default=300)
    ap.add_argument("--first", type=int, default=0, help="first episode index")
    ap.add_argument("--seed", type=int, default=0, help="user seed of the test episodes")
    ap.add_argument("--nodes", type=int, default=40, help="collocation intervals per phase")
    ap.add_argument("--no-check", action="store_true", help="skip the open-loop flights")
    ap.add_argument("--flown", action="append", default=[],
                    help="a controller's results folder with an episodes.csv (repeatable)")
    args = ap.parse_args(argv)
    if args.episodes < 1:
        ap.error(f"--episodes must be >= 1, got {args.episodes}")
    if args.nodes < 10:
        ap.error(f"--nodes must be >= 10, got {args.nodes}")
    try:
        flown = read_flown(args.flown)
    except FileNotFoundError as exc:
        ap.error(str(exc))
    try:
        get_scenario(args.scenario)
    except KeyError as exc:
        ap.error(str(exc))
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    try:
        table = reach_table(args.episodes, args.seed, args.scenario, args.nodes,
                            not args.no_check, args.first)
    except ValueError as exc:
        ap.error(str(exc))
    table.to_csv(out / "reach.csv", index=False, float_format="%.6g")
    md = reach_markdown(table, flown, args.scenario)
    (out / "reach.md").write_text(md + "\n")
    write_provenance(out, provenance(label="zone-reach", scenario=args.scenario,
                                     episodes=args.episodes, first=args.first, seed=args.seed,
                                     nodes=args.nodes, flown=list(args.flown),
                                     wall_time_s=round(time.perf_counter() - t0, 3)))
    print(md)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
