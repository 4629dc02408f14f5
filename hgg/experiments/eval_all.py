"""Every Table 6 scenario with the policy (and the LQR and the NPC), then tables and figures.

1. The policy on every row of Table 7 (:data:`hgg.model.scenarios.TEST_SCENARIOS`) and on
   the LQR benchmark's "-E" cases into ``OUT/policy`` (``episodes.csv``, the "Optim"
   trajectory, ``provenance.json``).
2. The LQR, when given, on :data:`hgg.model.scenarios.LQR_SCENARIOS` into ``OUT/lqr``.
3. The numerical predictor-corrector (:mod:`hgg.baselines.npc`), when given, on the same
   scenarios as the policy into ``OUT/npc`` (comparison tables: ``docs/npc.md``).
4. Beyond the paper, the route rows (:mod:`hgg.experiments.routes`) into ``OUT/routes``: the
   paper policy as shipped, once shipped the route policy, and the NPC when given.
5. Tables 7, 8 (10, 11) into ``OUT/tables`` and figures into ``OUT/figures``.

``OUT`` is built as a unit beside its final place (:class:`hgg.common.results_folder.ResultsFolder`),
so an interrupted run leaves the previous results whole. ``hgg eval-all``
(:mod:`hgg.cli.eval_all`) checks the arguments and builds the controllers first.
"""

from __future__ import annotations

import os
import time
from pathlib import Path
from typing import Any, NamedTuple

from hgg.common.provenance import provenance
from hgg.common.results_folder import ResultsFolder
from hgg.evaluation.factory import ControllerSpec
from hgg.evaluation.writers import evaluate_to_dir
from hgg.experiments.routes import fly_routes, route_controllers
from hgg.model.scenarios import LQR_SCENARIOS, TEST_SCENARIOS

__all__ = ["Flown", "POLICY_SCENARIOS", "evaluate_all"]

POLICY_SCENARIOS: tuple[str, ...] = tuple(
    list(TEST_SCENARIOS) + [s for s in LQR_SCENARIOS if s not in TEST_SCENARIOS])
"""What the policy (and the NPC) fly: every Table 7 row, then the LQR's "-E" cases."""


class Flown(NamedTuple):
    """A built controller and the spec it was built from (workers rebuild it from the spec)."""

    controller: Any
    spec: ControllerSpec


def evaluate_all(out: str | os.PathLike[str], policy: Flown, lqr: Flown | None,
                 npc: Flown | None, episodes: int, npc_episodes: int, seed: int,
                 logdir: str | None, routes: bool = True, route_episodes: int = 2000,
                 **engine: Any) -> dict[str, Any]:
    """Fly every controller, write the tables and figures, commit ``out`` as one folder.

    Args:
        out: the results folder (replaced as a whole when everything is written).
        policy: the policy.
        lqr: the LQR, or None to skip Tables 10-11.
        npc: the NPC, or None to skip it.
        episodes: episodes per scenario of the policy and the LQR.
        npc_episodes: episodes per scenario of the NPC.
        seed: the user seed S of :mod:`hgg.evaluation`.
        logdir: learning curves for Figs. 4-5 (a CSV or a TensorBoard run), or None to
            leave those figures out.
        routes: also fly the route rows (:mod:`hgg.experiments.routes`) into ``out/routes``
            (the NPC too, ``npc_episodes`` each, when it is given).
        route_episodes: episodes per route row for the policies (2000: the route targets'
            protocol); the NPC flies ``min(npc_episodes, route_episodes)``.
        **engine: :func:`hgg.evaluation.engine.evaluate` options (workers, backend,
            progress, chunk_size, ray_address).

    Returns:
        The tables (:func:`hgg.results.tables.build_tables`).
    """
    from hgg.results import figures, tables

    t0 = time.perf_counter()
    # built (and so checked) before any flight: a bad route policy fails first, not last
    flyers = route_controllers(
        policy.controller, policy.spec, route_episodes,
        None if npc is None else (npc.controller, npc.spec),
        min(npc_episodes, route_episodes)) if routes else []
    with ResultsFolder(Path(out)) as folder:
        flown = evaluate_to_dir(policy.controller, policy.spec, list(POLICY_SCENARIOS),
                                episodes, seed, folder.path / "policy", trajectory="Optim",
                                label="policy", staged=False, **engine)
        if lqr is not None:
            evaluate_to_dir(lqr.controller, lqr.spec, list(LQR_SCENARIOS), episodes, seed,
                            folder.path / "lqr", trajectory="Optim-E", label="lqr",
                            staged=False, **engine)
        if npc is not None:
            evaluate_to_dir(npc.controller, npc.spec, list(POLICY_SCENARIOS), npc_episodes,
                            seed, folder.path / "npc", trajectory=None, label="npc",
                            staged=False, **engine)
        if routes:
            fly_routes(folder.path / "routes", flyers, seed,
                       beside={"paper policy": flown}, **engine)
        got = tables.build_tables(folder.path)
        figures.make_figures(folder.path, logdir=logdir, learning_curves=logdir is not None)
        folder.commit(provenance(label="eval-all", episodes_per_scenario=episodes,
                                 seed=seed, logdir=logdir,
                                 wall_time_s=round(time.perf_counter() - t0, 3)))
    return got
