"""The velocity-error frame of the observation (Simulation.velocity_error_frame).

"enu" gives elements 0-2 as east, north, up; "track" rotates east/north onto the reference
track (along, to its left). Hand-derived cases on the equator, a rotation invariant, the
reward's indifference to the frame, and a policy carrying its frame to every scenario.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from hgg.envs import GlideEnv, GlideVecEnv
from hgg.model.params import ParameterError, Scenario, observation_settings
from hgg.model.scenarios import get_scenario, scenario_for

RE = 6378.0e3
D2R = math.pi / 180.0
TRACK = {"velocity_error_frame": "track"}


def _obs(frame: str, heading: str, delta: float, speed: float = 5000.0, dist_m: float = 900e3):
    """Observation of level flight at 40 km on the equator, target ``dist_m`` due east or due
    north, heading ``delta`` rad left of the great circle to it."""
    env = GlideEnv("Ideal", overrides={"velocity_error_frame": frame}, enforce_constraints=False)
    env.reset(seed=0)
    lon0 = 0.3
    if heading == "east":
        tlon, tlat, psi = lon0 + dist_m / RE, 0.0, delta
    else:
        tlon, tlat, psi = lon0, dist_m / RE, 0.5 * math.pi + delta
    ep = env.episode.replace(
        state0=(RE + 40e3, lon0, 0.0, speed, 0.0, psi, 10 * D2R, 0.0),
        target_lon=tlon, target_lat=tlat, divert_lon=tlon, divert_lat=tlat, v_init=7000.0)
    obs, _ = env.set_episode(ep)
    return obs.astype(float)


def _v_ref(dist_m: float = 900e3, h_err: float = 15e3) -> tuple[float, float]:
    """Reference speed and flight-path angle by hand (Eqs. 17-18a, Ideal: target 1500 m/s)."""
    v = 1500.0 + (7000.0 - 1500.0) * (1.0 - math.exp(-dist_m / 2000e3))
    return v, -math.atan2(h_err, dist_m)


@pytest.mark.parametrize("delta", [0.0, 0.1, -0.25])
def test_track_frame_by_hand_flying_north(delta):
    """Due north, psi_ref = 90 deg: along = V cos(delta) - V_ref cos(gamma_ref), left =
    V sin(delta); in ENU the same error is (-V sin(delta), V cos(delta) - ..., up)."""
    (vr, gr), speed = _v_ref(), 5000.0
    up = -vr * math.sin(gr)
    track = _obs("track", "north", delta)
    enu = _obs("enu", "north", delta)
    # float32 observations of numbers near 1e3 m/s: about 1e-4 m/s apart
    np.testing.assert_allclose(track[:3], [speed * math.cos(delta) - vr * math.cos(gr),
                                           speed * math.sin(delta), up], atol=2e-3)
    np.testing.assert_allclose(enu[:3], [-speed * math.sin(delta),
                                         speed * math.cos(delta) - vr * math.cos(gr), up],
                               atol=2e-3)
    np.testing.assert_array_equal(track[3:], enu[3:])  # only elements 0-1 change


@pytest.mark.parametrize("delta", [0.0, 0.1, -0.25])
def test_track_frame_is_the_same_whichever_way_the_flight_points(delta):
    """An eastward flight along the equator and a northward one along a meridian are the same
    geometry turned on the sphere: in the track frame they observe the same; in ENU they do
    not (unless the error happens to have no horizontal part)."""
    east, north = _obs("track", "east", delta), _obs("track", "north", delta)
    np.testing.assert_allclose(north, east, rtol=1e-6, atol=2e-3)
    enu_e, enu_n = _obs("enu", "east", delta), _obs("enu", "north", delta)
    np.testing.assert_allclose(enu_e, east, atol=2e-3)  # on an eastward track the frames agree
    assert abs(enu_n[0] - enu_e[0]) > 100.0


def test_the_frame_changes_neither_the_flight_nor_the_reward():
    """A rotation keeps |v_err|, so the same actions give the same flight and rewards."""
    envs = [GlideVecEnv(4, "Optim", {"velocity_error_frame": f}, seed=7) for f in ("enu", "track")]
    obs = [e.reset() for e in envs]
    rng = np.random.default_rng(0)
    for _ in range(40):
        a = rng.uniform(-1, 1, size=(4, 2)).astype(np.float32)
        out = [e.step(a) for e in envs]
        (o0, r0, d0, _), (o1, r1, d1, _) = out
        np.testing.assert_array_equal(r0, r1)
        np.testing.assert_array_equal(d0, d1)
        np.testing.assert_array_equal(o0[:, 2:], o1[:, 2:])
        np.testing.assert_allclose(np.hypot(o0[:, 0], o0[:, 1]), np.hypot(o1[:, 0], o1[:, 1]),
                                   rtol=1e-5, atol=1e-2)
        obs = [o0, o1]
    assert not np.allclose(obs[0][:, :2], obs[1][:, :2])


def test_unknown_frame_is_refused_by_name():
    with pytest.raises(ParameterError, match="velocity_error_frame must be one of enu, track"):
        get_scenario("Optim", {"velocity_error_frame": "ned"})


class _Stub:
    """A controller that records its first observations and flies straight."""

    def __init__(self, observation=None):
        if observation is not None:
            self.observation = observation
        self.first = None
        self.name = "stub"

    def reset(self, n):
        self.first = None

    def act(self, obs, env, starts):
        if self.first is None:
            self.first = np.array(obs, dtype=float)
        return np.zeros((len(obs), 2), dtype=np.float32)


def test_scenario_for_gives_a_policy_its_own_frame():
    assert scenario_for(_Stub(TRACK), "Short").simulation.velocity_error_frame == "track"
    # over the scenario's own value and over explicit overrides
    s = scenario_for(_Stub(TRACK), "Short", {"velocity_error_frame": "enu", "lag_s": 2.0})
    assert s.simulation.velocity_error_frame == "track" and s.actuator.lag_s == 2.0
    assert scenario_for(_Stub(), "Short") == get_scenario("Short")  # LQR, NPC: as it is
    assert observation_settings(Scenario()) == {"velocity_error_frame": "enu",
                                                "rotation_inputs": False, "mirror_frame": False,
                                                "vref_through_start": False, "vref_decay_s": 0.0}


def test_fly_episodes_and_eval_chunks_use_the_controllers_frame():
    from hgg.evaluation import fly_episodes
    from hgg.evaluation.chunk import run_chunk

    want = GlideVecEnv(3, "Short", TRACK, enforce_constraints=False, seed=11).reset()
    enu = GlideVecEnv(3, "Short", None, enforce_constraints=False, seed=11).reset()
    c = _Stub(TRACK)
    fly_episodes(c, 3, "Short", seed=11)
    np.testing.assert_array_equal(c.first, want)
    assert not np.allclose(c.first[:, :2], enu[:, :2])
    c2 = _Stub(TRACK)
    run_chunk(c2, "Short", 0, 3, 0)
    plain = _Stub()
    run_chunk(plain, "Short", 0, 3, 0)
    np.testing.assert_array_equal(c2.first[:, 2:], plain.first[:, 2:])
    assert not np.allclose(c2.first[:, :2], plain.first[:, :2])


def _tiny_model(frame: str):
    from sb3_contrib import RecurrentPPO

    from hgg.learn.policies import FusedLstmPolicy

    env = GlideVecEnv(2, "Optim", {"velocity_error_frame": frame}, seed=0)
    return RecurrentPPO(FusedLstmPolicy, env, n_steps=8, batch_size=16,
                        policy_kwargs={"lstm_hidden_size": 4, "net_arch": {"pi": [4], "vf": [4]}},
                        seed=0, device="cpu")


def test_an_exported_policy_keeps_its_frame(tmp_path):
    from hgg.learn.policy_io import (
        PolicyLoadError,
        controller_for_model,
        export_policy,
        load_policy,
    )

    model = _tiny_model("track")
    full = TRACK | {"rotation_inputs": False, "mirror_frame": False,
                    "vref_through_start": False, "vref_decay_s": 0.0}
    assert controller_for_model(model).observation == full
    out = export_policy(model, None, tmp_path / "p")
    meta = json.loads((out / "policy.json").read_text())
    assert meta["observation"] == full
    assert load_policy(out).observation == full
    # a policy exported before the setting existed reads the default frame
    del meta["observation"]
    (out / "policy.json").write_text(json.dumps(meta))
    assert load_policy(out).observation == {}
    # a damaged setting is refused, naming what is wrong
    meta["observation"] = {"velocity_error_frame": "sideways"}
    (out / "policy.json").write_text(json.dumps(meta))
    with pytest.raises(PolicyLoadError, match="velocity_error_frame must be one of"):
        load_policy(out)
    meta["observation"] = {"frame": "track"}
    (out / "policy.json").write_text(json.dumps(meta))
    with pytest.raises(PolicyLoadError, match="observation settings must map"):
        load_policy(out)


def test_a_checkpoint_of_an_hgg_run_reads_its_frame_from_the_runs_config(tmp_path):
    import yaml

    from hgg.learn.policy_io import load_policy

    run = tmp_path / "run"
    run.mkdir()
    _tiny_model("track").save(run / "final_model.zip")
    (run / "meta.json").write_text(json.dumps({"config_file": "config.yml"}))
    block = {"env_kwargs": {"scenario": "Optim", "overrides": {"velocity_error_frame": "track"}}}
    (run / "config.yml").write_text(yaml.safe_dump({"hgg/HypersonicGlide-v0": block}))
    assert load_policy(run / "final_model.zip").observation == TRACK
    block["env_kwargs"]["overrides"] = {"lag_s": 2.0}
    (run / "config.yml").write_text(yaml.safe_dump({"hgg/HypersonicGlide-v0": block}))
    assert load_policy(run / "final_model.zip").observation == {}
