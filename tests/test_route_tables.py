"""The route results' tables, on hand-made episode frames."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from hgg.results.routes import table7_beside, table7_markdown


def _frame(scenario: str, success: list[bool], miss: list[float]) -> pd.DataFrame:
    n = len(success)
    return pd.DataFrame({
        "scenario": scenario, "episode": np.arange(n), "miss_m": miss,
        "miss_north_m": miss, "miss_east_m": 0.0, "alt_err_m": 0.0,
        "speed_err_mps": [10.0 * (k + 1) for k in range(n)], "success": success,
        "violation": False, "viol_heating": False, "viol_dyn_pressure": False,
        "viol_load": False,
    })


def test_table7_beside_compares_on_the_common_episodes():
    # a 5-episode run and a 2-episode run: only episodes 0 and 1 of the first count
    long = pd.concat([_frame("Optim", [True, True, False, False, False], [10, 30, 5e3, 6e3, 7e3]),
                      _frame("Short", [True] * 5, [1.0] * 5)])
    short = _frame("Optim", [True, False], [20, 4e3])
    t = table7_beside({"a": long, "b": short}, ["Optim", "Short", "PV=5"], episodes=2)
    assert list(zip(t.scenario, t.controller, strict=True)) == [
        ("Optim", "a"), ("Optim", "b"), ("Short", "a")]
    a, b = t.iloc[0], t.iloc[1]
    assert a.episodes == 2 and a.success_pct == 100.0 and a.miss_mean_m == 20.0
    assert a.miss_max_m == 30.0 and a.speed_mean_mps == pytest.approx(15.0)
    assert b.success_pct == 50.0 and b.miss_max_m == 4e3
    md = table7_markdown(t)
    assert "Mean |V err| m/s" in md and md.count("\n") == 4  # header, rule, three rows
    # all episodes when no count is given
    assert table7_beside({"a": long}, ["Optim"]).episodes.tolist() == [5]


def test_the_shipped_route_policy_is_built_for_the_route_rows():
    from hgg.common.shipped import route_policy
    from hgg.evaluation.factory import ControllerSpec
    from hgg.experiments.routes import route_controllers

    assert route_policy() is not None  # models/ppo_lstm_routes/policy.pt
    flown = route_controllers(object(), ControllerSpec("policy", None), 10, paper_table7=True)
    assert [(f.label, f.table7) for f in flown] == [("paper policy", True), ("route policy", True)]
    routed = flown[1].controller
    assert routed.observation["velocity_error_frame"] == "track"
    assert routed.observation["rotation_inputs"] is True
