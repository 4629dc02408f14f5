"""Replaying the selection rule with one more validation condition (hgg.experiments.extra_condition)."""

from __future__ import annotations

from typing import Any

from hgg.experiments.extra_condition import candidate_checks, replay


def _check(step: int, success: float, speed: float, val: float, miss: float = 40.0) -> dict[str, Any]:
    return {"timesteps": step, "success_rate": success, "violation_rate": 0.0,
            "miss_mean_m": miss, "miss_max_m": 100.0, "speed_err_mean_mps": speed,
            "validation": {"Val-Range7000": {"success_rate": val}}}


def test_only_the_best_tier_can_be_kept() -> None:
    checks = [_check(1, 0.990, 30.0, 1.0),   # below the Optim bar
              _check(2, 1.000, 60.0, 1.0),   # at the bar, too fast
              _check(3, 1.000, 30.0, 0.998),
              _check(4, 1.000, 30.0, 1.0)]
    assert candidate_checks(checks) == [2, 3]


def test_the_candidate_moves_the_choice_within_the_tier() -> None:
    checks = [_check(1, 0.990, 30.0, 1.0), _check(2, 1.000, 30.0, 1.0),
              _check(3, 1.000, 30.0, 0.999)]
    assert replay(checks, {}, "X")["timesteps"] == 2  # the rule as it was
    # the candidate fails 1 % of check 2's flights and none of check 3's
    extra = {1: {"success_rate": 0.99}, 2: {"success_rate": 1.0}}
    kept = replay(checks, extra, "X")
    assert kept["timesteps"] == 3 and set(kept["validation"]) == {"Val-Range7000", "X"}
    assert "X" not in checks[2]["validation"]  # the logged checks are not changed
    # equal keys keep the earlier check, as the callback does
    assert replay(checks, {1: {"success_rate": 1.0}, 2: {"success_rate": 1.0}}, "X")["timesteps"] == 2
