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
