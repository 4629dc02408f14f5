"""A mixed batch (``GlideVecEnv(mix=...)``, ``ScenarioMix``): which env draws from which
scenario, the same in hgg's batch and a zoo batch, and errors."""

from __future__ import annotations

import numpy as np
import pytest

from hgg.envs import GlideVecEnv
from hgg.envs.mix import ScenarioMix, draw_scenarios
from hgg.model.params import ParameterError
from hgg.model.scenarios import get_scenario

# the route recipe's observation settings, shared by both scenarios of the mix
OBS = {"velocity_error_frame": "track", "rotation_inputs": True}
OPTIM = {"scenario": "Optim", "envs": 2, "overrides": {"range_spread_m": [-1.0e6, 1.0e6]}}


def _run(env: GlideVecEnv, steps: int, seed: int = 3) -> tuple[np.ndarray, np.ndarray]:
    """Observations and rewards of ``steps`` steps under random bank-heavy actions."""
    rng = np.random.default_rng(seed)
    obs, rew = [env.reset()], []
    for _ in range(steps):
        a = rng.uniform(-1.0, 1.0, size=(env.num_envs, 2))
        a[:, 0] *= 0.4
        o, r, _, _ = env.step(a.astype(np.float32))
        obs.append(o)
        rew.append(r)
    return np.stack(obs), np.stack(rew)


def test_each_env_flies_the_episodes_of_its_own_scenario():
    """The last envs fly what a batch of the mixed scenario flies there; the rest are untouched.

    The run is long enough (400 steps with early ends from the random actions) for ended
    episodes to be redrawn, so the redraws come from the env's own scenario too.
    """
    n, steps = 5, 400
    mixed = GlideVecEnv(n, "NFZ-1", overrides=OBS, seed=11, mix=[OPTIM])
    alone = GlideVecEnv(n, "NFZ-1", overrides=OBS, seed=11)
    other = GlideVecEnv(n, "Optim", overrides=OBS | OPTIM["overrides"], seed=11)
    (om, rm), (oa, ra), (oo, ro) = (_run(e, steps) for e in (mixed, alone, other))
    assert mixed.scenario.name == "NFZ-1"
    assert [d.name for d in mixed.draws] == ["NFZ-1"] * 3 + ["Optim"] * 2
    np.testing.assert_array_equal(om[:, :3], oa[:, :3])
    np.testing.assert_array_equal(rm[:, :3], ra[:, :3])
    np.testing.assert_array_equal(om[:, 3:], oo[:, 3:])
    np.testing.assert_array_equal(rm[:, 3:], ro[:, 3:])
    # the zones are the route scenario's alone: its envs carry one, Optim's none
    assert all(len(mixed.sim.episodes[i].zones) == 1 for i in range(3))
    assert all(not mixed.sim.episodes[i].zones for i in range(3, n))


def test_no_mix_is_the_plain_batch():
    for mix in (None, []):
        a = GlideVecEnv(3, "Optim", seed=4, mix=mix)
        b = GlideVecEnv(3, "Optim", seed=4)
        for (x, rx), (y, ry) in [(_run(a, 30), _run(b, 30))]:
            np.testing.assert_array_equal(x, y)
            np.testing.assert_array_equal(rx, ry)


def test_entries_take_the_last_envs_in_the_order_given():
    main = get_scenario("Optim")
    draws = draw_scenarios(main, 6, [{"scenario": "ICV", "envs": 2},
                                     {"scenario": "Short", "envs": 1}])
    assert [d.name for d in draws] == ["Optim"] * 3 + ["ICV", "ICV", "Short"]


@pytest.mark.parametrize("mix, match", [
    ({"scenario": "Optim", "envs": 2}, "expected a list"),
    ([{"scenario": "Optim", "envs": 2, "weight": 1}], r"mix\[0\].*expected keys"),
    ([{"scenario": "Optim", "envs": 0}], r"mix\[0\]\.envs = 0"),
    ([{"scenario": "Optim", "envs": 1.5}], r"mix\[0\]\.envs = 1\.5"),
    ([{"scenario": "Optim", "envs": True}], r"mix\[0\]\.envs = True"),
    ([{"envs": 1}], r"mix\[0\]\.scenario = None"),
    ([{"scenario": "Optim", "envs": 1, "overrides": [1]}], r"mix\[0\]\.overrides"),
    ([{"scenario": "Nowhere", "envs": 1}], r"mix\[0\] \(Nowhere\): unknown scenario"),
    ([{"scenario": "Optim", "envs": 1, "overrides": {"lift_var": -1.0}}], r"mix\[0\] \(Optim\)"),
    ([{"scenario": "Optim", "envs": 2}, {"scenario": "ICV", "envs": 2}],
     "mix takes 4 of the 4 envs; at least one must draw from NFZ-1"),
    # what the batch shares: the reward, the observation, the episode length
    ([{"scenario": "Optim", "envs": 1, "overrides": {"speed_bonus": 5.0}}], "kernel constants"),
    ([{"scenario": "Optim", "envs": 1, "overrides": {"rotation_inputs": False}}],
     "observation size"),
    ([{"scenario": "Optim", "envs": 1, "overrides": {"mirror_frame": True}}], "mirror frame"),
])
def test_a_bad_mix_is_refused_before_any_episode(mix, match):
    with pytest.raises(ParameterError, match=match):
        GlideVecEnv(4, "NFZ-1", overrides=OBS, mix=mix)


def _starts(venv, n: int) -> list[tuple[float, ...]]:
    """Each env's first episode, as (initial state, lift, drag, density, actuator gains)."""
    venv.reset()
    eps = venv.get_attr("episode") if not hasattr(venv, "sim") else venv.sim.episodes
    return [tuple(e.state0) + (e.lift_scale, e.drag_scale, e.density_scale, e.gain_bank,
                               e.gain_aoa) for e in eps[:n]]


def test_a_zoo_batch_and_hggs_batch_draw_the_same_mixed_episodes():
    """``ScenarioMix`` on a DummyVecEnv of ``hgg/HypersonicGlide-v0`` (what rl_zoo3 builds)
    gives env i the episodes GlideVecEnv(mix=...) gives it, for the same seed."""
    from stable_baselines3.common.env_util import make_vec_env

    import hgg  # noqa: F401  (registers the env id)
    from hgg.envs import ENV_ID

    harsh = [{"scenario": "Optim", "envs": 2,
              "overrides": {"fail_prob": 1.0, "fail_bias": [-0.4, 0.0], "lift_var": 0.05}}]
    n = 4
    batch = GlideVecEnv(n, "Optim", seed=21, mix=harsh)
    wrapped = ScenarioMix(GlideVecEnv(n, "Optim", seed=21), harsh)
    zoo = ScenarioMix(make_vec_env(ENV_ID, n_envs=n, seed=21,
                                   env_kwargs={"scenario": "Optim"}), harsh)
    assert [d.name for d in zoo.draws] == ["Optim"] * n
    assert [d.actuator.fail_prob for d in zoo.draws] == [0.5, 0.5, 1.0, 1.0]
    want = _starts(batch, n)
    assert _starts(wrapped.venv, n) == want
    assert _starts(zoo.venv, n) == want
    # the harsh envs fail both actuators in every episode; the others keep Optim's draws
    assert all(max(w[-2:]) < 1.0 for w in want[2:])


def test_a_gymnasium_env_refuses_a_mixed_scenario_with_other_randomisers():
    from stable_baselines3.common.env_util import make_vec_env

    import hgg  # noqa: F401
    from hgg.envs import ENV_ID

    venv = make_vec_env(ENV_ID, n_envs=2, seed=1, env_kwargs={"scenario": "Optim"})
    with pytest.raises(ParameterError, match="same randomisers"):
        ScenarioMix(venv, [{"scenario": "Optim", "envs": 1, "overrides": {"obs_noise": 0.05}}])
