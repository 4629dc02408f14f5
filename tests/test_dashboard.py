"""The TensorBoard mission dashboard: its layout names tags that are logged, and the launcher
puts the Custom Scalars tab first. (A training run writing it: tests/test_train.py.)"""

from __future__ import annotations

import re

from callbacks import dashboard
from callbacks.episode_stats import FIELDS

# Tags hgg's callbacks and SB3's RecurrentPPO log (a monitored scenario and a validation
# condition stand for their families).
LOGGED = (
    {f"episode/{f}" for f in FIELDS if f not in ("timesteps", "wall_s", "learning_rate",
                                                 "clip_range", "approx_kl")}
    | {f"eval/{k}" for k in ("success_rate", "violation_rate", "miss_mean_m", "miss_max_m",
                             "alt_err_mean_m", "speed_err_mean_mps", "miss_lo_m", "miss_hi_m")}
    | {f"val/Val-PV7/{k}" for k in ("success_rate", "violation_rate", "miss_mean_m",
                                    "miss_max_m")}
    | {f"monitor/Short/{k}" for k in ("success_rate", "violation_rate", "miss_mean_m",
                                      "miss_max_m", "speed_err_mean_mps")}
    | {"episode/miss_m_lo", "episode/miss_m_hi", "servo/kl_target", "servo/lr_factor"}
    | set(dashboard.LIMIT_TAGS.values())
    | {f"train/{k}" for k in ("approx_kl", "learning_rate", "clip_range", "clip_fraction",
                              "std", "explained_variance", "loss", "policy_gradient_loss",
                              "value_loss")}
)


def test_every_chart_draws_logged_tags():
    lay = dashboard.layout()
    assert list(lay) == ["Mission", "Optimisation"]
    for cat, charts in lay.items():
        for title, (kind, tags) in charts.items():
            if kind == "Margin":
                assert len(tags) == 3 and set(tags) <= LOGGED, (cat, title)
            else:
                assert kind == "Multiline"
                for pat in tags:
                    assert any(re.search(pat, t) for t in LOGGED), (cat, title, pat)


def test_mission_view_has_what_the_issue_lists():
    m = " | ".join(dashboard.layout()["Mission"])
    for words in ("Success and violation", "Miss (training episodes): mean +- sd",
                  "median", "altitude error", "speed error", "vs limit", "Monitored",
                  "Fig. 4"):
        assert words in m, words
    o = " | ".join(dashboard.layout()["Optimisation"])
    for words in ("KL vs target", "Learning rate", "Clip range", "Action std",
                  "Explained variance"):
        assert words in o, words


def test_launcher_opens_on_custom_scalars():
    from tensorboard.plugins.custom_scalar.custom_scalars_plugin import CustomScalarsPlugin

    order = dashboard.plugin_order()
    assert order[1] is CustomScalarsPlugin and order.count(CustomScalarsPlugin) == 1
    assert type(order[0]).__name__ == "CorePluginLoader"


class _Model:
    """What DashboardCallback reads of a model: its logger and step count (an env without a
    scenario, so the limits are Eq. 8's)."""

    def __init__(self) -> None:
        from stable_baselines3.common.logger import Logger

        self.logger = Logger(None, [])
        self.num_timesteps = 2048

    def get_env(self):
        return object()


def test_the_dashboard_logs_the_checks_it_is_handed_and_draws_them():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from callbacks.check_flight import Check

    drawn = []

    def figure(df, scenario, title):
        drawn.append((list(df.columns), len(df), scenario, title))
        return plt.figure(figsize=(2, 1))

    dash = dashboard.DashboardCallback(kl_target=0.02, figure=figure)
    model = _Model()
    dash.init_callback(model)
    assert dash.on_step()  # takes the model's step count
    episode = {"miss_north_m": 1.0, "miss_east_m": -2.0, "alt_err_m": 3.0, "speed_err_mps": 4.0}
    dash.add_check(Check({"miss_mean_m": 30.0, "miss_std_m": 5.0}, [episode] * 3, "Optim"))
    dash._on_rollout_end()
    vals = model.logger.name_to_value
    assert vals["servo/kl_target"] == 0.02
    assert (vals["eval/miss_lo_m"], vals["eval/miss_hi_m"]) == (25.0, 35.0)
    assert drawn == [(["miss_north_m", "miss_east_m", "alt_err_m", "speed_err_mps", "scenario"],
                      3, "Optim", "Check at 2,048 steps:")]
    assert dash.images == 1
    # a check is logged once: the next rollout end has none
    model.logger.name_to_value.clear()
    dash._on_rollout_end()
    assert "eval/miss_lo_m" not in model.logger.name_to_value and dash.images == 1
    # without a servo, no KL target; without a drawing, no image
    plain = dashboard.DashboardCallback()
    plain.init_callback(model)
    plain.add_check(Check({"miss_mean_m": 30.0, "miss_std_m": 5.0}, [episode], "Optim"))
    model.logger.name_to_value.clear()
    plain._on_rollout_end()
    assert "servo/kl_target" not in model.logger.name_to_value
    assert model.logger.name_to_value["eval/miss_lo_m"] == 25.0 and plain.images == 0


def test_a_check_reaches_the_functions_listening_to_its_callback(tmp_path):
    """DeterministicEvalCallback hands each check to its listeners (the dashboard's in a run),
    with the episodes it flew and the scenario's name."""
    import numpy as np

    from callbacks.evaluation import DeterministicEvalCallback

    cb = DeterministicEvalCallback(eval_freq=1, n_episodes=2, scenario="Optim", verbose=0)
    got = []
    cb.check_listeners.append(got.append)
    summary = {"success_rate": 1.0, "violation_rate": 0.0, "miss_mean_m": 10.0,
               "miss_max_m": 12.0, "alt_err_mean_m": 1.0, "speed_err_mean_mps": 2.0,
               "timesteps": 64, "train_wall_s": 1.5}
    cb.evaluate = lambda: dict(summary, bar_met=True)  # no flight: the hand-over is tested
    cb.last_infos = [{"miss_north_m": np.float64(1.0)}]
    cb.model = _Model()
    cb._check(cb.model)
    (check,) = got
    assert check.summary is cb.history[-1] and check.summary["best"] is True
    assert check.infos is cb.last_infos and check.scenario == "Optim"
