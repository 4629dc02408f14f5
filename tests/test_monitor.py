"""The scenario monitor: logs other scenarios during training, selects nothing."""

from __future__ import annotations

import pytest
import torch as th
from sb3_contrib import RecurrentPPO
from stable_baselines3.common.logger import configure
from stable_baselines3.common.vec_env import VecNormalize

from callbacks.monitor import ScenarioMonitorCallback
from hgg.envs.vec import GlideVecEnv
from hgg.learn.policies import FusedLstmPolicy, table5_policy_kwargs
from hgg.model.params import ParameterError


def test_monitor_logs_each_scenario_at_each_look(tmp_path):
    th.set_num_threads(1)
    env = VecNormalize(GlideVecEnv(2, "Optim", seed=0), gamma=0.99)
    model = RecurrentPPO(FusedLstmPolicy, env, n_steps=32, batch_size=64, n_epochs=1, seed=0,
                         policy_kwargs=table5_policy_kwargs())
    model.set_logger(configure(str(tmp_path), ["csv"]))
    cb = ScenarioMonitorCallback(["Short", "Divert=1.0-720"], eval_freq=64, n_episodes=2,
                                 save_path=str(tmp_path), verbose=0)
    model.learn(128, callback=cb)
    assert [h["scenario"] for h in cb.history] == ["Short", "Divert=1.0-720"] * 2
    assert [h["timesteps"] for h in cb.history] == [64, 64, 128, 128]
    assert all(h["episodes"] == 2 for h in cb.history)
    header = (tmp_path / "progress.csv").read_text().splitlines()[0]
    assert "monitor/Short/success_rate" in header and "monitor/Divert=1.0-720/miss_mean_m" in header
    import json

    logged = [json.loads(x) for x in (tmp_path / "monitor.jsonl").read_text().splitlines()]
    assert [(e["scenario"], e["timesteps"]) for e in logged] == \
        [(h["scenario"], h["timesteps"]) for h in cb.history]


def test_bad_arguments_are_refused():
    with pytest.raises(ParameterError, match="Shrt"):
        ScenarioMonitorCallback(["Shrt"])
    with pytest.raises(ValueError, match="non-empty list"):
        ScenarioMonitorCallback("Short")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="positive"):
        ScenarioMonitorCallback(["Short"], n_episodes=0)
