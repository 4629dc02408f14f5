"""Beyond the paper: routes, no-fly zones and the globe, flown by every controller.

Each controller flies the route test rows (:data:`hgg.model.scenarios.ROUTE_SCENARIOS`) into
``OUT/<label>/episodes.csv``; a controller marked ``table7`` flies Table 7's rows as well (the
route policy, whose Table 7 figures stand beside the paper policy's). Then the route table
(:func:`hgg.results.routes.route_table`) goes to ``OUT/routes.csv`` and ``OUT/routes.md``, and
episode 0 of each route row is recorded per controller for the ground-track figure
``OUT/ground_tracks.png``. Table 7's rows of the controllers that flew them, and of those
given as ``beside`` (eval-all's paper policy, flown already), go side by side on their
common episodes to ``OUT/table7.csv`` and ``OUT/table7.md``. ``hgg eval-all`` runs it into
``results/routes``; alone::

    python -m hgg.experiments.routes --out results/routes --episodes 2000
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, NamedTuple

import pandas as pd

from hgg.common.atomic import atomic_write_json
from hgg.common.provenance import provenance
from hgg.common.shipped import route_policy
from hgg.evaluation.factory import ControllerSpec, build_checked
from hgg.evaluation.trajectory import record_trajectory
from hgg.evaluation.writers import evaluate_to_dir
from hgg.model.scenarios import ROUTE_SCENARIOS, TEST_SCENARIOS
from hgg.results.route_figure import ground_tracks
from hgg.results.routes import route_markdown, route_table, table7_beside, table7_markdown

__all__ = ["RouteFlown", "fly_routes", "main", "route_controllers"]


class RouteFlown(NamedTuple):
    """A controller to fly on the routes: its label, the built controller, its spec, the
    episodes per scenario and whether it also flies Table 7's rows."""

    label: str
    controller: Any
    spec: ControllerSpec
    episodes: int
    table7: bool = False


def fly_routes(out: str | Path, flown: Sequence[RouteFlown], seed: int = 0,
               beside: Mapping[str, pd.DataFrame] | None = None, **engine: Any) -> pd.DataFrame:
    """Fly every controller on the route rows, write the table and the figure into ``out``.

    Args:
        out: the folder (created; written straight into, the caller stages it).
        flown: the controllers.
        seed: the user seed S of :mod:`hgg.evaluation`.
        beside: label -> ``episodes.csv`` frame of Table 7's rows flown elsewhere with the
            same seed (shown beside the ``table7`` controllers' on their common episodes).
        **engine: :func:`hgg.evaluation.engine.evaluate` options.

    Returns:
        The route table.
    """
    out = Path(out)
    frames: dict[str, pd.DataFrame] = {}
    tracks: dict[str, list[pd.DataFrame]] = {name: [] for name in ROUTE_SCENARIOS}
    t0 = time.perf_counter()
    for f in flown:
        scen = list(ROUTE_SCENARIOS) + (list(TEST_SCENARIOS) if f.table7 else [])
        frames[f.label] = evaluate_to_dir(f.controller, f.spec, scen, f.episodes, seed,
                                          out / f.label, trajectory=None, staged=False,
                                          **engine)
        for name in ROUTE_SCENARIOS:
            tr = record_trajectory(f.controller, name, 0, seed)
            tr.insert(0, "controller", f.label)
            tracks[name].append(tr)
    table = route_table(frames, list(ROUTE_SCENARIOS))  # the route rows, not Table 7's
    table.to_csv(out / "routes.csv", index=False)
    (out / "routes.md").write_text(route_markdown(table) + "\n")
    pd.concat([t for runs in tracks.values() for t in runs]).to_csv(out / "tracks.csv",
                                                                     index=False)
    ground_tracks(tracks, out / "ground_tracks.png")
    sided = [f for f in flown if f.table7]
    if sided:
        t7 = dict(beside or {}) | {f.label: frames[f.label] for f in sided}
        side = table7_beside(t7, list(TEST_SCENARIOS), min(f.episodes for f in sided))
        side.to_csv(out / "table7.csv", index=False)
        (out / "table7.md").write_text(table7_markdown(side) + "\n")
    atomic_write_json(out / "provenance.json", provenance(
        label="routes", seed=seed, controllers={f.label: f.spec.kind for f in flown},
        episodes={f.label: f.episodes for f in flown},
        wall_time_s=round(time.perf_counter() - t0, 3)))
    return table


def route_controllers(paper: Any, paper_spec: ControllerSpec, episodes: int,
                      npc: tuple[Any, ControllerSpec] | None = None,
                      npc_episodes: int = 0, paper_table7: bool = False) -> list[RouteFlown]:
    """The controllers that fly the route rows: the paper policy (built already; Table 7's
    rows too with ``paper_table7`` while a route policy is shipped), the route policy once
    one is shipped (it flies Table 7's rows too), ``episodes`` per scenario each; and the
    NPC (built, with its spec) when given, ``npc_episodes`` per scenario."""
    routed = route_policy()
    flown = [RouteFlown("paper policy", paper, paper_spec, episodes,
                        table7=paper_table7 and routed is not None)]
    if routed is not None:
        flown.append(RouteFlown("route policy", *_built("policy", str(routed.parent)), episodes,
                                table7=True))
    if npc is not None and npc_episodes > 0:
        flown.append(RouteFlown("NPC", *npc, npc_episodes))
    return flown


def main(argv: Sequence[str] | None = None) -> int:
    """Fly the paper policy, the route policy (when shipped) and the NPC on the route rows."""
    ap = argparse.ArgumentParser(prog="python -m hgg.experiments.routes", description=__doc__)
    ap.add_argument("--out", default="results/routes")
    ap.add_argument("--episodes", type=int, default=2000, help="episodes per scenario (policies)")
    ap.add_argument("--npc-episodes", type=int, default=200, help="episodes per scenario (NPC; 0: skip)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args(argv)
    npc = _built("npc", None) if args.npc_episodes > 0 else None
    flown = route_controllers(*_built("policy", None), args.episodes, npc, args.npc_episodes,
                              paper_table7=True)
    table = fly_routes(args.out, flown, args.seed, workers=args.workers, progress=False)
    print(route_markdown(table))
    return 0


def _built(kind: str, path: str | None) -> tuple[Any, ControllerSpec]:
    spec = ControllerSpec(kind, path)
    return build_checked(spec), spec


if __name__ == "__main__":
    raise SystemExit(main())
