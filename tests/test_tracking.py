"""The tracking-controller mode: a tabulated reference velocity field replaces Eqs. 15-18."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hgg.core import geometry as geo
from hgg.envs import GlideEnv, GlideVecEnv
from hgg.experiments.tracking import load_profile, record_profile, save_profile
from hgg.model.params import ParameterError

RE = 6378.0e3


def _profile(tmp_path, d, v, g, off, name="p.npz"):
    return str(save_profile(tmp_path / name, np.array(d), np.array(v), np.array(g), np.array(off)))


def test_observation_tracks_the_tabulated_field(tmp_path):
    # Speed linear in range: 5000 m/s at 7000 km, 7000 m/s at 9000 km -> 6000 m/s at 8000 km.
    # Flight-path angle -1 deg and a heading offset of +2 deg everywhere.
    g, off = -math.radians(1.0), math.radians(2.0)
    path = _profile(tmp_path, [7.0e6, 9.0e6], [5000.0, 7000.0], [g, g], [off, off])
    env = GlideEnv("Ideal", overrides={"vref_profile": path})
    obs, info = env.reset(seed=0)
    s = info["state"]
    d = geo.haversine(s["theta"], s["phi"], s["target_theta"], s["target_phi"], RE)
    assert d == pytest.approx(8.0e6, abs=1.0)
    psi_gc = math.atan2(0.0, 1.0)  # Ideal: on the equator, target due east
    v_ref = 6000.0 + (d - 8.0e6) * 1e-3
    ref = np.array([v_ref * math.cos(g) * math.cos(psi_gc + off),
                    v_ref * math.cos(g) * math.sin(psi_gc + off),
                    v_ref * math.sin(g)])
    v = np.array([s["V"] * math.cos(s["gamma"]) * math.cos(s["psi"]),
                  s["V"] * math.cos(s["gamma"]) * math.sin(s["psi"]),
                  s["V"] * math.sin(s["gamma"])])
    np.testing.assert_allclose(obs[:3], v - ref, rtol=1e-5, atol=1e-2)
    assert obs[5] == pytest.approx(s["psi"] - psi_gc - off, abs=1e-6)
    # the guidance-law env sees a different error at the same state
    base, _ = GlideEnv("Ideal").reset(seed=0)
    assert abs(base[0] - obs[0]) > 100.0


def test_recorded_profile_round_trips_and_flies(tmp_path):
    class Zero:
        name = "zero"

        def reset(self, num_envs):
            pass

        def act(self, obs, env, episode_start):
            return np.zeros((obs.shape[0], 2), dtype=np.float32)

    cols = record_profile(Zero(), "Ideal")
    assert cols["range_m"][0] == pytest.approx(8.0e6, abs=1.0)
    assert cols["speed_mps"][0] == 7450.0
    path = save_profile(tmp_path / "ideal.npz", *cols.values())
    prof = load_profile(path)
    assert (np.diff(prof[:, 0]) > 0).all()
    # At the start of the same flight the tracked field equals the recorded state: the
    # velocity error is zero.
    obs, _ = GlideEnv("Ideal", overrides={"vref_profile": str(path)}).reset(seed=0)
    np.testing.assert_allclose(obs[:3], 0.0, atol=1e-2)
    venv = GlideVecEnv(4, "Optim", overrides={"vref_profile": str(path)}, seed=0)
    venv.reset()
    o, r, d, _ = venv.step(np.zeros((4, 2), dtype=np.float32))
    assert np.isfinite(o).all() and np.isfinite(r).all()


def test_bad_profiles_are_refused(tmp_path):
    with pytest.raises(ParameterError, match="does not exist"):
        GlideEnv("Ideal", overrides={"vref_profile": str(tmp_path / "nope.npz")})
    np.savez(tmp_path / "desc.npz", range_m=[2.0, 1.0], speed_mps=[1.0, 1.0],
             fpa_rad=[0.0, 0.0], heading_offset_rad=[0.0, 0.0])
    with pytest.raises(ParameterError, match="ascending"):
        load_profile(tmp_path / "desc.npz")
    np.savez(tmp_path / "short.npz", range_m=[1.0, 2.0])
    with pytest.raises(ParameterError, match="lacks"):
        load_profile(tmp_path / "short.npz")
    with pytest.raises(ParameterError, match="string"):
        GlideEnv("Ideal", overrides={"vref_profile": 3})


def test_eval_set_overrides_parse_and_keep_the_named_seeds():
    from hgg.cli.eval import parse_overrides
    from hgg.evaluation import episode_seed
    from hgg.model.scenarios import get_scenario

    assert parse_overrides(["lag_s=2.0", "lift_var=0.07", "vref_profile=a.npz"]) == {
        "lag_s": 2.0, "lift_var": 0.07, "vref_profile": "a.npz"}
    with pytest.raises(ValueError, match="NAME=VALUE"):
        parse_overrides(["lag_s"])
    changed = get_scenario("Optim", {"lag_s": 2.0})
    assert episode_seed(changed, 7) == episode_seed("Optim", 7)
    other = get_scenario("Optim", {"name": "my-study"})
    assert episode_seed(other, 7) != episode_seed("Optim", 7)


def test_training_check_flies_the_training_envs_own_scenario(tmp_path):
    # A tracking run must be checked (and its best policy chosen) in the tracking env, not
    # in the guidance-law env of the scenario's bare name.
    from callbacks.evaluation import DeterministicEvalCallback

    path = _profile(tmp_path, [0.0, 9.0e6], [1500.0, 7450.0], [0.0, 0.0], [0.0, 0.0])
    venv = GlideVecEnv(2, "Optim", overrides={"vref_profile": path}, seed=0)

    class FakeModel:
        num_timesteps = 0
        logger = None

        def get_env(self):
            return venv

    cb = DeterministicEvalCallback(n_episodes=2)
    cb.init_callback(FakeModel())
    assert cb.scenario == venv.scenario
    assert cb.scenario.mission.vref_profile == path
    named = DeterministicEvalCallback(n_episodes=2, scenario="ICV")
    named.init_callback(FakeModel())
    assert named.scenario == "ICV"
