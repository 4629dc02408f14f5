"""``TeacherReward``: the bonus is weight * exp(-|a - a_teacher|^2 / width^2) on the envs it
names, and nothing else changes."""

from __future__ import annotations

import numpy as np
import pytest

from hgg.envs import GlideVecEnv
from hgg.learn.teacher import TeacherReward


def _fly(env, actions_of, steps: int):
    """Rewards, dones and infos of ``steps`` steps; ``actions_of(env)`` gives each action."""
    env.reset()
    out = []
    for _ in range(steps):
        a = actions_of(env)
        _, r, d, i = env.step(a)
        out.append((a, r, d, i))
    return out


@pytest.mark.parametrize("named, taught_envs", [
    ({"envs": 3}, [0, 1, 2]),
    ({"first": 2}, [2, 3]),  # the last envs, where a ScenarioMix puts its own
    ({"envs": 1, "first": 1}, [1]),
    ({"first": -2}, [2, 3]),  # from the end: the same envs whatever the batch size
    ({"first": -4, "envs": 1}, [0]),
])
def test_the_bonus_falls_with_the_squared_distance_on_the_named_envs(named, taught_envs):
    weight, width, delta = 0.7, 0.4, np.array([0.3, -0.2])
    taught = TeacherReward(GlideVecEnv(4, "Optim", seed=8), "npc", weight=weight, width=width,
                           **named)
    on = np.isin(np.arange(4), taught_envs)
    plain = GlideVecEnv(4, "Optim", seed=8)
    asked = []

    def off_the_teacher(e):  # the teacher's action plus a fixed offset, in the action box
        asked.append(e._target.copy())
        return np.clip(e._target + delta, -1, 1).astype(np.float32)

    run = _fly(taught, off_the_teacher, 120)
    plain.reset()
    for (a, r, _d, _i), target in zip(run, asked, strict=True):
        _, r0, _, _ = plain.step(a)
        gap = np.sum((a.astype(np.float64) - target) ** 2, axis=1)
        assert np.all(gap > 0.01)
        np.testing.assert_allclose(r[on] - r0[on], weight * np.exp(-gap[on] / width**2),
                                   atol=2e-6)
        assert np.all(r[on] - r0[on] < weight * np.exp(-0.01 / width**2) + 1e-6)
        np.testing.assert_array_equal(r[~on], r0[~on])  # the others are not taught


def test_flying_the_teacher_earns_the_whole_bonus_and_each_end_reports_the_gap():
    taught = TeacherReward(GlideVecEnv(3, "Optim", seed=2), "npc", weight=2.0)
    plain = GlideVecEnv(3, "Optim", seed=2)
    run = _fly(taught, lambda e: e._target.astype(np.float32), 400)
    plain.reset()
    ends = 0
    for a, r, d, infos in run:
        _, r0, d0, _ = plain.step(a)
        np.testing.assert_allclose(r - r0, 2.0, atol=1e-5)
        np.testing.assert_array_equal(d, d0)
        for i in np.flatnonzero(d):
            assert infos[i]["teacher_gap"] == pytest.approx(0.0, abs=1e-12)
            ends += 1
    assert ends >= 3  # every env ended at least one episode (about 300 steps each)


def test_a_policy_off_the_teacher_is_told_how_far_off():
    taught = TeacherReward(GlideVecEnv(2, "Optim", seed=3), "npc", weight=1.0)
    run = _fly(taught, lambda e: np.zeros((2, 2), np.float32), 400)
    gaps = [i["teacher_gap"] for _a, _r, d, infos in run for i in infos if "teacher_gap" in i]
    assert gaps and min(gaps) > 0.0


@pytest.mark.parametrize("kw, match", [
    ({"weight": 0.0}, "weight = 0.0"),
    ({"weight": -1.0}, "weight = -1.0"),
    ({"weight": True}, "weight = True"),
    ({"width": 0.0}, "width = 0.0"),
    ({"envs": 0}, "envs = 0"),
    ({"envs": 5}, "envs = 5"),
    ({"envs": 1.5}, "envs = 1.5"),
    ({"first": 4}, "first = 4"),
    ({"first": -5}, r"first = -5: expected an integer from -4 to 3"),
    ({"first": 3, "envs": 2}, r"envs = 2: expected an integer from 1 to 1"),
])
def test_bad_settings_are_refused(kw, match):
    with pytest.raises(ValueError, match=match):
        TeacherReward(GlideVecEnv(4, "Optim", seed=1), "npc", **kw)


def test_it_needs_hggs_batched_env():
    from stable_baselines3.common.env_util import make_vec_env

    import hgg  # noqa: F401
    from hgg.envs import ENV_ID

    with pytest.raises(ValueError, match="needs hgg's GlideVecEnv"):
        TeacherReward(make_vec_env(ENV_ID, n_envs=2, seed=1), "npc")


@pytest.mark.parametrize("wrapper, match", [
    ({"hgg.learn.teacher.TeacherReward": {"weight": 0.0}}, r"vec_env_wrapper\[0\].*weight = 0.0"),
    ({"hgg.envs.mix.ScenarioMix": {"mix": [{"scenario": "Optim", "envs": 99}]}},
     r"vec_env_wrapper\[0\].*mix takes 99 of the 8 envs"),
])
def test_hgg_train_refuses_a_bad_wrapper_before_any_run_folder(tmp_path, capsys, wrapper, match):
    import re

    from _configs import small_main_config

    from hgg.cli import main

    cfg = small_main_config(tmp_path / "bad.yml", [], vec_env_wrapper=[wrapper])
    runs = tmp_path / "runs"
    assert main(["train", "--config", str(cfg), "--runs-dir", str(runs), "--no-progress"]) == 2
    assert re.search(match, capsys.readouterr().err)
    assert not runs.exists() or not any(runs.iterdir())
