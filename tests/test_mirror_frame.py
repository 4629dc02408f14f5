"""The mirror frame (Simulation.mirror_frame) and the equatorial symmetry it rests on.

The equations of motion over a rotating sphere are unchanged by the mirror about the
equatorial plane (latitude, heading from east and bank change sign; the rotation axis is
normal to the plane). The tests check that symmetry in the simulator itself, the sign pattern
of the observation under the mirror by hand, and that with the mirror frame an episode and its
mirror image observe, and are rewarded, the same under the same policy actions.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from hgg.envs import GlideEnv, GlideVecEnv
from hgg.model import kernel as kn
from hgg.model.params import ParameterError, Scenario
from hgg.model.scenarios import get_scenario, scenario_for

RE = 6378.0e3
D2R = math.pi / 180.0
MIRROR = {"mirror_frame": True}

# state: R, theta, phi, V, gamma, psi, alpha, sigma; a start north of the equator with a
# target further north, banked, heading a little north of east
_X0 = (RE + 80.0e3, 0.2, 12.0 * D2R, 6500.0, -0.5 * D2R, 20.0 * D2R, 30.0 * D2R, 15.0 * D2R)
_TGT = (0.2 + 6.0e6 / RE, 25.0 * D2R)


def _mirror_state(x):
    """The mirror image of a state (length 8 or 10): phi, psi, sigma (and dsigma) negated."""
    m = np.array(x, dtype=float)
    for j in (kn.S_PHI, kn.S_PSI, kn.S_SIGMA):
        m[j] = -m[j]
    if m.shape[0] > kn.S_DSIGMA:
        m[kn.S_DSIGMA] = -m[kn.S_DSIGMA]
    return m


def _env(overrides=None, mirrored=False):
    """Ideal-scenario env (no randomisation, constraints recorded only) set at _X0 or its
    mirror image."""
    env = GlideEnv("Ideal", overrides=overrides, enforce_constraints=False)
    env.reset(seed=0)
    x0, (tlon, tlat) = np.array(_X0), _TGT
    if mirrored:
        x0, tlat = _mirror_state(x0), -tlat
    ep = env.episode.replace(state0=tuple(float(v) for v in x0), target_lon=tlon, target_lat=tlat,
                             divert_lon=tlon, divert_lat=tlat, v_init=7000.0)
    obs, info = env.set_episode(ep)
    return env, obs


def _state(info):
    s = info["state"]
    return np.array([s[k] for k in ("R", "theta", "phi", "V", "gamma", "psi", "alpha", "sigma")])


def _fly_pair(overrides, negate_bank_of_mirror, steps=120):
    """Fly _X0 and its mirror image side by side under one random action sequence; returns
    the per-step (obs, reward, state) of each and their end infos."""
    a_env, a_obs = _env(overrides)
    b_env, b_obs = _env(overrides, mirrored=True)
    rng = np.random.default_rng(3)
    rows = [(a_obs, b_obs, None, None, None, None)]
    ends = None
    for _ in range(steps):
        a = rng.uniform(-1, 1, size=2).astype(np.float32)
        b = a.copy()
        if negate_bank_of_mirror:
            b[0] = -b[0]
        oa, ra, ta, ua, ia = a_env.step(a)
        ob, rb, tb, ub, ib = b_env.step(b)
        assert (ta, ua) == (tb, ub)
        rows.append((oa, ob, ra, rb, _state(ia), _state(ib)))
        if ta or ua:
            ends = (ia, ib)
            break
    return rows, ends


def test_the_simulator_is_mirror_symmetric_about_the_equator():
    """Without the mirror frame: the mirror image of a state, flown with the bank commands
    negated, stays the mirror image of the original flight, step for step, to the end."""
    rows, ends = _fly_pair(None, negate_bank_of_mirror=True, steps=2000)
    assert ends is not None, "the flight should end within 2000 guidance steps"
    assert len(rows) > 100
    for _oa, _ob, ra, rb, xa, xb in rows[1:]:
        np.testing.assert_allclose(xb, _mirror_state(xa), rtol=1e-9, atol=1e-9)
        assert rb == pytest.approx(ra, rel=1e-9, abs=1e-12)
    ia, ib = ends
    assert ib["end_reason"] == ia["end_reason"]
    assert ib["miss_m"] == pytest.approx(ia["miss_m"], rel=1e-6, abs=1e-3)
    assert ib["miss_north_m"] == pytest.approx(-ia["miss_north_m"], rel=1e-6, abs=1e-3)
    assert ib["miss_east_m"] == pytest.approx(ia["miss_east_m"], rel=1e-6, abs=1e-3)


@pytest.mark.parametrize("frame", ["enu", "track"])
@pytest.mark.parametrize("rotation", [False, True])
def test_observation_signs_under_the_mirror_by_hand(frame, rotation):
    """Plain observation of the mirror image against the original, element by element: the
    velocity error's north (enu) or left-of-track (track) part, the heading error and the bank
    change sign, the rest not. The Earth's rotation (0, cos lat, sin lat) is an axial vector:
    its up part changes sign, and in the track frame its along-track part (cos lat sin psi_ref)
    too, while its left part (cos lat cos psi_ref) does not."""
    ov = {"velocity_error_frame": frame, "rotation_inputs": rotation}
    _, plain = _env(ov)
    _, mirrored = _env(ov, mirrored=True)
    signs = [1, -1, 1, 1, 1, -1, 1, 1, -1]
    if rotation:
        signs += [1, 1, -1] if frame == "enu" else [-1, 1, -1]
    np.testing.assert_allclose(mirrored, np.array(signs) * plain, rtol=1e-6, atol=1e-3)
    assert np.all(np.abs(plain[[1, 5, 8]]) > 1e-3)  # the odd elements are not trivially 0


@pytest.mark.parametrize("frame", ["enu", "track"])
def test_with_the_mirror_frame_an_episode_and_its_mirror_observe_the_same(frame):
    """The mirror image's track is centred south, so it is flown in the mirror frame: it
    observes what the original observes, the same policy actions make it fly the mirror image,
    and the rewards are the same."""
    ov = MIRROR | {"velocity_error_frame": frame, "rotation_inputs": True}
    rows, _ = _fly_pair(ov, negate_bank_of_mirror=False, steps=150)
    assert len(rows) > 100
    for oa, ob, ra, rb, xa, xb in rows:
        np.testing.assert_allclose(ob, oa, rtol=1e-6, atol=1e-3)
        if ra is not None:
            assert rb == pytest.approx(ra, rel=1e-9, abs=1e-12)
            np.testing.assert_allclose(xb, _mirror_state(xa), rtol=1e-9, atol=1e-9)
    # and the original (centred north) is flown as it is
    _, plain = _env({"velocity_error_frame": frame, "rotation_inputs": True})
    np.testing.assert_array_equal(rows[0][0], plain)


@pytest.mark.parametrize(("lat0", "tlat", "flag"), [
    (20.0, -25.0, 1.0),   # midpoint south: sin 20 + sin(-25) < 0
    (20.0, -15.0, 0.0),   # midpoint north
    (-5.0, -5.0, 1.0),
    (0.0, 0.0, 0.0),      # on the equator: flown as it is
])
def test_the_mirror_is_decided_by_the_tracks_midpoint(lat0, tlat, flag):
    env = GlideEnv("Ideal", overrides=MIRROR)
    env.reset(seed=0)
    x0 = list(_X0)
    x0[kn.S_PHI] = lat0 * D2R
    ep = env.episode.replace(state0=tuple(x0), target_lat=tlat * D2R, divert_lat=-tlat * D2R)
    env.set_episode(ep)
    assert env._sim.P[0, kn.P_MIRROR] == flag
    off = GlideEnv("Ideal")
    off.reset(seed=0)
    off.set_episode(ep)
    assert off._sim.P[0, kn.P_MIRROR] == 0.0  # never without the setting


def test_about_half_of_the_training_tracks_are_flown_mirrored():
    """Optim's starts and targets are symmetric about the equator (latitudes within +-30
    deg), so the mirror frame should take about half of them (200 draws: 0.5 +- 0.11 at
    three standard deviations)."""
    env = GlideVecEnv(200, "Optim", MIRROR, seed=0)
    env.reset()
    share = float(env.sim.P[:, kn.P_MIRROR].mean())
    assert 0.39 < share < 0.61


def test_mirror_frame_settings_are_checked_and_carried():
    with pytest.raises(ParameterError, match="mirror_frame: expected true/false"):
        get_scenario("Optim", {"mirror_frame": "yes"})
    with pytest.raises(ParameterError, match="mirror_frame cannot be combined with"):
        Scenario().replace(mirror_frame=True, vref_profile="lat0")

    class _Policy:
        observation = MIRROR

    assert scenario_for(_Policy(), "Short").simulation.mirror_frame
    assert not get_scenario("Short").simulation.mirror_frame


def test_the_lqr_and_the_npc_refuse_the_mirror_frame():
    from hgg.baselines.lqr import make_lqr_controller
    from hgg.baselines.npc import NPCRefusedError
    from hgg.baselines.npc.controller import check_scenario
    from hgg.common.errors import ModelRefusedError

    with pytest.raises(NPCRefusedError, match="mirror_frame"):
        check_scenario(get_scenario("Optim", MIRROR))
    env = GlideVecEnv(2, "Optim", MIRROR, seed=0)
    obs = env.reset()
    with pytest.raises(ModelRefusedError, match="mirror_frame"):
        make_lqr_controller().act(obs, env, np.ones(2, dtype=bool))
