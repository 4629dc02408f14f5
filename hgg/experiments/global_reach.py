"""Which ``Global`` flights can the glider reach at all? A wings-level glide on each start's heading.

``Global`` starts anywhere within +-70 deg latitude and puts the target at a random bearing,
6000-9500 km away. The Earth's rotation makes the range a glider can fly depend on the
bearing: flying east it adds about 465 m/s at the equator to the vehicle's inertial speed,
flying west it takes as much away. For every test episode of the row (the seeds ``hgg eval``
and ``make eval-all`` fly) this experiment flies the nominal glider from the episode's own
start, on its own heading, wings level with the angle of attack at the vehicle's thermal hold
and then at the maximum lift-to-drag ratio (:func:`hgg.model.route_draw.glide_reach_m`), and
compares the ground distance it covers with the episode's range to the target. A target
beyond that reach is taken as out of reach for any guidance. It is an estimate, not a proof:
a guidance could in principle do a little better than wings level, which the comparison
with the flown results tests (no flight beyond the reach should succeed).

It writes into ``--out``:

* ``reach.csv``: per episode its seed, start latitude, heading, range and reach [km] and
  whether the target lies within reach;
* ``reach.md``: the share within reach, and, for each controller folder given with
  ``--flown`` (an ``episodes.csv`` holding ``Global`` rows, e.g. ``results/routes/NPC``), its
  success within and beyond reach;
* ``provenance.json``.

Run::

    python -m hgg.experiments.global_reach --out docs/study/global_reach \\
        --flown "results/routes/paper policy" --flown results/routes/NPC
"""

from __future__ import annotations

import argparse
import math
import time
from collections.abc import Sequence
from pathlib import Path

import pandas as pd
from gymnasium.utils import seeding

from hgg.common.provenance import provenance
from hgg.common.results_folder import write_provenance
from hgg.core.geometry import haversine
from hgg.evaluation.seeds import episode_seed
from hgg.model.randomisation import sample_episode
from hgg.model.route_draw import glide_reach_m
from hgg.model.scenarios import get_scenario
from hgg.results.stats import wilson

__all__ = ["reach_table", "read_flown", "main"]

SCENARIO = "Global"


def reach_table(episodes: int, seed: int = 0, scenario: str = SCENARIO) -> pd.DataFrame:
    """Range and wings-level reach of the first ``episodes`` test episodes of ``scenario``.

    Returns:
        One row per episode: ``episode``, ``seed``, ``lat0_deg``, ``heading_deg`` (0 = east),
        ``range_km``, ``reach_km`` and ``within`` (range below reach).
    """
    s = get_scenario(scenario)
    rows = []
    for e in range(episodes):
        sd = episode_seed(s, e, seed)
        rng, _ = seeding.np_random(sd)
        ep = sample_episode(rng, s)
        x0 = ep.state0
        rng_m = float(haversine(x0[1], x0[2], ep.target_lon, ep.target_lat, s.earth.radius_m))
        reach = glide_reach_m(s, x0, ep.mass_kg, ep.area_m2)
        rows.append({"episode": e, "seed": sd, "lat0_deg": math.degrees(x0[2]),
                     "heading_deg": math.degrees(x0[5]), "range_km": rng_m / 1e3,
                     "reach_km": reach / 1e3, "within": rng_m < reach})
    return pd.DataFrame(rows)


def reach_markdown(table: pd.DataFrame, flown: dict[str, pd.DataFrame]) -> str:
    """The share within reach and each flown controller's success within and beyond it."""
    n, k = len(table), int(table["within"].sum())
    lo, hi = wilson(k, n)
    lines = [f"{k} of {n} {SCENARIO} episodes ({100 * k / n:.1f} %, 95 % CI "
             f"[{lo:.1f}, {hi:.1f}]) have their target within the wings-level "
             "reach of their own start and heading.", "",
             "| controller | episodes | success within reach % | success beyond reach % |",
             "|---|---|---|---|"]
    for name, df in flown.items():
        m = df[df["scenario"] == SCENARIO].merge(table[["episode", "within"]], on="episode")
        inside, beyond = m[m["within"]], m[~m["within"]]

        def pct(d: pd.DataFrame) -> str:
            return f"{100 * d['success'].mean():.1f} ({int(d['success'].sum())} of {len(d)})" \
                if len(d) else "-"
        lines.append(f"| {name} | {len(m)} | {pct(inside)} | {pct(beyond)} |")
    return "\n".join(lines)


def read_flown(folders: Sequence[str]) -> dict[str, pd.DataFrame]:
    """Each controller results folder's ``episodes.csv``, by the folder's name.

    Raises:
        FileNotFoundError: a folder without an ``episodes.csv``.
    """
    flown = {}
    for folder in folders:
        path = Path(folder) / "episodes.csv"
        if not path.is_file():
            raise FileNotFoundError(f"--flown {folder}: no episodes.csv there")
        flown[Path(folder).name] = pd.read_csv(path)
    return flown


def main(argv: Sequence[str] | None = None) -> int:
    """Compute the reach table, join the flown results, write the files."""
    ap = argparse.ArgumentParser(prog="python -m hgg.experiments.global_reach",
                                 description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default="results/global_reach")
    ap.add_argument("--episodes", type=int, default=2000)
    ap.add_argument("--seed", type=int, default=0, help="user seed of the test episodes")
    ap.add_argument("--flown", action="append", default=[],
                    help="a controller's results folder with an episodes.csv (repeatable)")
    args = ap.parse_args(argv)
    if args.episodes < 1:
        ap.error(f"--episodes must be >= 1, got {args.episodes}")
    try:
        flown = read_flown(args.flown)
    except FileNotFoundError as exc:
        ap.error(str(exc))
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    table = reach_table(args.episodes, args.seed)
    table.to_csv(out / "reach.csv", index=False, float_format="%.6g")
    md = reach_markdown(table, flown)
    (out / "reach.md").write_text(md + "\n")
    write_provenance(out, provenance(label="global-reach", episodes=args.episodes,
                                     seed=args.seed, flown=list(args.flown),
                                     wall_time_s=round(time.perf_counter() - t0, 3)))
    print(md)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
