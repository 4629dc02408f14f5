"""The Earth-rotation inputs of the observation (Simulation.rotation_inputs).

With the setting, observation elements 9-11 are the unit vector of the Earth's angular
velocity in the frame of elements 0-2: (0, cos lat, sin lat) in east/north/up, turned by the
reference heading in the track frame. Hand-derived cases, the flight's indifference to the
inputs, sensor noise on them, and a 12-input policy through export, load and evaluation.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from hgg.envs import GlideEnv, GlideVecEnv
from hgg.model.params import ParameterError, Scenario, observation_size
from hgg.model.scenarios import get_scenario, scenario_for

RE = 6378.0e3
D2R = math.pi / 180.0
ROT = {"rotation_inputs": True}


def _obs(overrides: dict, lat_deg: float, track_deg: float) -> np.ndarray:
    """Observation of level flight at 40 km and latitude ``lat_deg``, flying straight at a
    target 500 km away on a great circle leaving at ``track_deg`` from east (0 or 90)."""
    env = GlideEnv("Ideal", overrides=overrides, enforce_constraints=False)
    env.reset(seed=0)
    lon0, lat0, ang = 0.3, lat_deg * D2R, 500e3 / RE
    if track_deg == 90:  # due north along the meridian
        tlon, tlat = lon0, lat0 + ang
    else:  # due east: a target on the equator only keeps the track east there
        assert lat_deg == 0.0
        tlon, tlat = lon0 + ang, 0.0
    psi = track_deg * D2R
    ep = env.episode.replace(
        state0=(RE + 40e3, lon0, lat0, 5000.0, 0.0, psi, 10 * D2R, 0.0),
        target_lon=tlon, target_lat=tlat, divert_lon=tlon, divert_lat=tlat, v_init=7000.0)
    obs, _ = env.set_episode(ep)
    return obs.astype(float)


@pytest.mark.parametrize("lat", [0.0, 20.0, -35.0])
def test_rotation_inputs_by_hand_flying_north(lat):
    """At latitude phi, Omega / |Omega| is (0, cos phi, sin phi) in east/north/up; on a track
    due north the along-track component is the northern one, so the track frame reads
    (cos phi, 0, sin phi)."""
    c, s = math.cos(lat * D2R), math.sin(lat * D2R)
    enu = _obs(ROT, lat, 90)
    track = _obs(ROT | {"velocity_error_frame": "track"}, lat, 90)
    assert enu.shape == (12,) and track.shape == (12,)
    np.testing.assert_allclose(enu[9:], [0.0, c, s], atol=1e-6)
    np.testing.assert_allclose(track[9:], [c, 0.0, s], atol=1e-6)
    # the first nine elements are those of the plain observation
    np.testing.assert_array_equal(enu[:9], _obs({}, lat, 90))


def test_rotation_inputs_by_hand_flying_east_on_the_equator():
    """On the equator flying east, the rotation points north (to the left of the track)."""
    track = _obs(ROT | {"velocity_error_frame": "track"}, 0.0, 0)
    np.testing.assert_allclose(track[9:], [0.0, 1.0, 0.0], atol=1e-6)


def test_the_inputs_change_neither_the_flight_nor_the_reward():
    envs = [GlideVecEnv(4, "Optim", ov, seed=5) for ov in ({}, ROT)]
    obs = [e.reset() for e in envs]
    assert obs[0].shape == (4, 9) and obs[1].shape == (4, 12)
    assert envs[1].observation_space.shape == (12,)
    rng = np.random.default_rng(1)
    for _ in range(30):
        a = rng.uniform(-1, 1, size=(4, 2)).astype(np.float32)
        (o0, r0, d0, _), (o1, r1, d1, _) = (e.step(a) for e in envs)
        np.testing.assert_array_equal(r0, r1)
        np.testing.assert_array_equal(d0, d1)
        np.testing.assert_array_equal(o0, o1[:, :9])
        # a unit vector (no sensor noise on Optim)
        np.testing.assert_allclose(np.linalg.norm(o1[:, 9:], axis=1), 1.0, atol=1e-6)


def test_sensor_noise_reaches_the_rotation_inputs():
    """SN=1 multiplies every element by (1 + U(-0.01, 0.01)): the extra three too."""
    env = GlideVecEnv(64, "SN=1", ROT, seed=3)
    o = env.reset()
    norm = np.linalg.norm(o[:, 9:], axis=1)
    assert np.all(np.abs(norm - 1.0) <= 0.0101) and np.any(np.abs(norm - 1.0) > 1e-4)


def test_the_setting_is_checked_and_sized():
    assert observation_size(Scenario()) == 9
    assert observation_size(get_scenario("Short", ROT)) == 12
    with pytest.raises(ParameterError, match="rotation_inputs"):
        get_scenario("Optim", {"rotation_inputs": "yes"})


def _tiny_model(overrides: dict):
    from sb3_contrib import RecurrentPPO

    from hgg.learn.policies import FusedLstmPolicy

    env = GlideVecEnv(2, "Optim", overrides, seed=0)
    return RecurrentPPO(FusedLstmPolicy, env, n_steps=8, batch_size=16,
                        policy_kwargs={"lstm_hidden_size": 4, "net_arch": {"pi": [4], "vf": [4]}},
                        seed=0, device="cpu")


def test_a_12_input_policy_exports_loads_and_flies(tmp_path):
    from hgg.evaluation import fly_episodes
    from hgg.evaluation.factory import ModelMismatchError, check_controller
    from hgg.learn.policy_io import PolicyLoadError, export_policy, load_policy

    over = ROT | {"velocity_error_frame": "track"}
    out = export_policy(_tiny_model(over), None, tmp_path / "p")
    meta = json.loads((out / "policy.json").read_text())
    assert meta["obs_dim"] == 12 and meta["observation"] == over | {"mirror_frame": False,
                                                                 "vref_through_start": False,
                                                                 "vref_decay_s": 0.0}
    pol = load_policy(out)
    assert pol.obs_dim == 12
    check_controller(pol)
    # every scenario it flies gets its inputs
    assert scenario_for(pol, "PV=10").simulation.rotation_inputs
    res = fly_episodes(pol, 3, "Short", seed=2)
    assert len(res) == 3
    with pytest.raises(ValueError, match=r"shape \(N, 12\)"):
        pol.act(np.zeros((2, 9)), None, np.ones(2, dtype=bool))
    # a 12-input network whose settings say nothing about the rotation is refused on load
    meta["observation"] = {"velocity_error_frame": "track"}
    (out / "policy.json").write_text(json.dumps(meta))
    with pytest.raises(PolicyLoadError, match="observation size 12.*has 9"):
        load_policy(out)
    # and a controller declaring 12 inputs without the setting is refused by the evaluation

    class Wrong:
        name, obs_dim = "wrong", 12

        def reset(self, n):
            pass

        def act(self, obs, env, starts):
            return np.zeros((len(obs), 2))

    with pytest.raises(ModelMismatchError, match="size 12.*produces 9"):
        check_controller(Wrong())


def test_a_policy_that_records_nothing_flies_the_defaults():
    """A policy's settings fill in the defaults for what it does not record: one exported
    before rotation inputs existed flies without them, whatever the scenario says."""

    class Old:
        observation = {"velocity_error_frame": "track"}

    class Plain:
        observation: dict = {}

    s = scenario_for(Old(), "Short", ROT)
    assert not s.simulation.rotation_inputs and s.simulation.velocity_error_frame == "track"
    s = scenario_for(Plain(), "Short", ROT | {"velocity_error_frame": "track"})
    assert not s.simulation.rotation_inputs and s.simulation.velocity_error_frame == "enu"
    # a default policy flying a default scenario gets it unchanged (same name, same object)
    assert scenario_for(Plain(), "Short") == get_scenario("Short")
