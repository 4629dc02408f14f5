"""The NPC's cheap corrector (issue 23, item 4): the fast default flies a handful of Optim
episodes as accurately as the every-cycle corrector with far fewer predictions, the old
settings stay reachable, and a solve's kept outputs are those of its best point."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hgg.baselines.npc import NPCConfig, NPCController
from hgg.baselines.npc import corrector as co
from hgg.baselines.npc import predictor as pr
from hgg.baselines.npc.config import EVERY_CYCLE, predictor_constants
from hgg.evaluation.chunk import run_chunk
from hgg.model.randomisation import nominal_episode
from hgg.model.scenarios import get_scenario

D2R = math.pi / 180.0
N = 6


def _fly(cfg: NPCConfig) -> tuple[list[dict], float]:
    """Episodes 0..N-1 of Optim flown together; the predictions per episode."""
    ctrl = NPCController(cfg)
    rows = run_chunk(ctrl, "Optim", 0, N)
    return rows, ctrl.cost_summary()["predictions"] / N


def test_fast_default_keeps_accuracy_with_fewer_predictions() -> None:
    fast, n_fast = _fly(NPCConfig())
    old, n_old = _fly(NPCConfig(**EVERY_CYCLE))
    for r in fast:
        assert r["success"] and not r["violation"]
        assert r["miss_closest_m"] < 200.0
    closest_fast = np.mean([r["miss_closest_m"] for r in fast])
    closest_old = np.mean([r["miss_closest_m"] for r in old])
    # the bound on Optim's mean closest approach (40 m); episode to episode the two
    # differ by luck (episode 1, a weak bank actuator: 75 m fast, 5 m every cycle; 20.4 and
    # 20.7 m means over 200 episodes), so the comparison is loose
    assert closest_fast < 40.0 and closest_old < 40.0, (closest_fast, closest_old)
    assert np.median([r["miss_closest_m"] for r in fast]) < 20.0
    assert n_fast < n_old / 3.0, (n_fast, n_old)
    assert n_fast < 800.0


def test_kept_outputs_are_those_of_the_best_point() -> None:
    """solve_sigma no longer predicts its answer again: ``out`` must still be, bit for bit,
    the prediction at the sigma_0 it returns (cold start: scan and regula falsi; warm)."""
    s = get_scenario("Optim")
    pc = predictor_constants(s, NPCConfig())
    ep = nominal_episode(s)
    R, th, ph, V, ga, ps, al, sg = ep.state0
    x = np.array([R, th, ph, V, ga, ps, sg, al])
    af = 10.0 * D2R
    for guess in (-1.0, 0.6, 1.2):
        out, again = np.zeros(pr.NO), np.zeros(pr.NO)
        sig, _res, _n = co.solve_sigma(x, ep.target_lon, ep.target_lat, 1.0, guess, af, 1.0,
                                       1.0, pc, out)
        pr.predict_one(x, ep.target_lon, ep.target_lat, 1.0, sig, af, 1.0, 1.0, pc, again)
        assert np.array_equal(out, again), guess


def test_cadence_settings_are_checked() -> None:
    with pytest.raises(ValueError, match="replan_every"):
        NPCConfig(replan_every=0)
    with pytest.raises(ValueError, match="alpha_every"):
        NPCConfig(alpha_every=0)


def test_bench_reports_the_npc_cost() -> None:
    from hgg.experiments import bench

    row = bench.bench_npc(episodes=3, repeats=1)
    assert row["episodes"] == 3
    assert 0.0 < row["cpu_ms_per_call"] <= row["cpu_ms_per_episode"] * 3
    assert 0.0 < row["predictions_per_episode"] < 1000.0
