"""The batched env: parity with N Gymnasium envs, SB3 VecEnv semantics, errors, determinism."""

from __future__ import annotations

import math

import numpy as np
import pytest
from stable_baselines3.common.vec_env import VecEnv, VecMonitor, VecNormalize

from hgg.envs import GlideVecEnv, make_env

META_KEYS = {"terminal_observation", "TimeLimit.truncated", "episode"}
ALL_ON = {"obs_noise": 0.01, "mass_var": 0.1, "area_var": 0.1, "divert_deg": 1.0,
          "divert_time_s": 300.0}


def _actions(rng, n):
    """Random actions, partly outside [-1, 1], biased to bank so some flights reach the target."""
    a = rng.uniform(-1.3, 1.3, size=(n, 2))
    a[:, 0] *= 0.4
    return a


PER_STEP_KEYS = {"state", "path"}  # the scalar env's per-step entries; the VecEnv omits them


# "Same trajectories to round-off": float32 observations and rewards within a few ulp, float64
# metrics within 1e-9 relative. (Today both envs run the same compiled code and agree exactly.)
OBS_RTOL, INFO_RTOL = 1e-6, 1e-9


def _same(a, b, rtol, what):
    np.testing.assert_allclose(np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64),
                               rtol=rtol, atol=rtol * 1e-3, err_msg=what)


def _compare_info(vi: dict, si: dict):
    """End-of-episode info: same keys, same values to round-off."""
    assert set(vi) - META_KEYS == set(si) - PER_STEP_KEYS
    for k in set(si) - PER_STEP_KEYS:
        v, ref = vi[k], si[k]
        if isinstance(ref, float):
            _same(v, ref, INFO_RTOL, k)
        elif isinstance(ref, dict) and k == "path_sums":
            assert set(v) == set(ref)
            for kk in ref:
                _same(v[kk], ref[kk], INFO_RTOL, f"{k}.{kk}")
        else:
            assert v == ref, k


@pytest.mark.parametrize(
    "scenario, overrides, enforce, n_envs, steps",
    [
        ("Optim", None, None, 4, 500),
        ("Optim", ALL_ON, False, 3, 700),
        ("Ideal", None, None, 2, 450),
        ("Optim", {"max_time_s": 200.0}, None, 3, 150),
    ],
)
def test_parity_with_gymnasium_envs(scenario, overrides, enforce, n_envs, steps):
    seed = 17
    venv = GlideVecEnv(n_envs, scenario, overrides, enforce, seed=seed)
    envs = [make_env(scenario, overrides, enforce) for _ in range(n_envs)]
    obs_v = venv.reset()
    resets = [e.reset(seed=seed + i) for i, e in enumerate(envs)]
    obs_s = np.stack([o for o, _ in resets])
    _same(obs_v, obs_s, OBS_RTOL, "reset observation")
    for i in range(n_envs):
        st_v, st_s = venv.reset_infos[i]["state"], resets[i][1]["state"]
        assert set(st_v) == set(st_s)
        _same([st_v[k] for k in st_s], list(st_s.values()), INFO_RTOL, "reset state")
    rng = np.random.default_rng(0)
    ended = np.zeros(n_envs, int)
    reasons = set()
    for _ in range(steps):
        a = _actions(rng, n_envs)
        obs_v, rew_v, done_v, info_v = venv.step(a)
        for i, env in enumerate(envs):
            o, r, term, trunc, info = env.step(a[i])
            _same(rew_v[i], r, OBS_RTOL, "reward")
            assert done_v[i] == (term or trunc)
            if term or trunc:
                ended[i] += 1
                reasons.add(info["end_reason"])
                vi = info_v[i]
                _same(vi["terminal_observation"], o, OBS_RTOL, "terminal_observation")
                assert vi["TimeLimit.truncated"] == (trunc and not term)
                _compare_info(vi, info)
                assert vi["episode"]["l"] == info["episode_steps"]
                assert vi["episode"]["r"] == pytest.approx(info["episode_return"])
                o, _ = env.reset()  # auto-reset: the env's generator continues
            else:
                assert info_v[i] == {}
            _same(obs_v[i], o, OBS_RTOL, "observation")
    assert ended.min() >= 2, ended  # several auto-resets in every env
    if overrides and "max_time_s" in overrides:
        assert reasons == {"time_limit"}


def test_sb3_semantics():
    venv = GlideVecEnv(3, "Optim", {"max_time_s": 30.0}, seed=0)
    assert isinstance(venv, VecEnv)
    assert venv.num_envs == 3
    assert venv.observation_space.shape == (9,) and venv.action_space.shape == (2,)
    obs = venv.reset()
    assert obs.shape == (3, 9) and obs.dtype == np.float32
    returns = np.zeros(3)
    for _ in range(6):
        obs, rew, done, infos = venv.step(np.zeros((3, 2)))
        assert rew.shape == (3,) and done.shape == (3,) and done.dtype == bool
        returns += rew
    assert done.all()
    for i, info in enumerate(infos):
        assert info["TimeLimit.truncated"] is True
        assert info["end_reason"] == "time_limit"
        assert info["terminal_observation"].shape == (9,)
        # the returned observation is already the next episode's first one
        assert not np.array_equal(info["terminal_observation"], obs[i])
        ep = info["episode"]
        assert set(ep) >= {"r", "l", "t"}
        assert ep["l"] == 6
        assert ep["r"] == pytest.approx(returns[i], rel=1e-6)
        assert isinstance(ep["t"], float) and ep["t"] >= 0
    # a terminated (not truncated) end
    venv = GlideVecEnv(2, "Ideal", seed=0)
    venv.reset()
    for _ in range(200):
        _, _, done, infos = venv.step(np.array([[1.0, 0.0], [1.0, 0.0]]))
        if done.any():
            break
    assert done.all()
    assert all(info["TimeLimit.truncated"] is False for info in infos)
    assert all(info["end_reason"] == "constraint_violation" for info in infos)


def test_works_under_sb3_wrappers():
    venv = VecNormalize(VecMonitor(GlideVecEnv(2, "Optim", {"max_time_s": 20.0}, seed=1)))
    venv.reset()
    for _ in range(4):
        obs, rew, done, infos = venv.step(np.zeros((2, 2)))
        assert np.isfinite(obs).all() and np.isfinite(rew).all()
    assert done.all() and all("episode" in i for i in infos)


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_action_raises(bad):
    venv = GlideVecEnv(3, "Optim", seed=0)
    venv.reset()
    a = np.zeros((3, 2))
    a[2, 1] = bad
    with pytest.raises(ValueError, match="env 2.*not finite"):
        venv.step(a)


def test_wrong_shape_and_misuse():
    venv = GlideVecEnv(2, "Optim", seed=0)
    with pytest.raises(RuntimeError, match="reset"):
        venv.step(np.zeros((2, 2)))
    venv.reset()
    with pytest.raises(ValueError):
        venv.step(np.zeros((3, 2)))
    with pytest.raises(ValueError):
        GlideVecEnv(0)
    with pytest.raises(AttributeError):
        venv.set_attr("scenario", None)
    assert venv.env_is_wrapped(object) == [False, False]  # type: ignore[arg-type]
    assert venv.get_attr("scenario")[0].name == "Optim"
    states = venv.env_method("state_info")
    assert len(states) == 2 and {"R", "psi", "target_theta"} <= set(states[0])


def _trace(seed, steps=120, n=4, scenario="Optim", overrides=None):
    venv = GlideVecEnv(n, scenario, overrides, seed=seed)
    chunks = [venv.reset().tobytes()]
    rng = np.random.default_rng(3)
    for _ in range(steps):
        obs, rew, done, infos = venv.step(_actions(rng, n))
        chunks += [obs.tobytes(), rew.tobytes(), done.tobytes()]
        for info in infos:
            if info:
                chunks.append(info["terminal_observation"].tobytes())
                chunks.append(np.float64(info["miss_m"]).tobytes())
    return b"".join(chunks)


def test_determinism():
    a = _trace(5, overrides=ALL_ON)
    assert a == _trace(5, overrides=ALL_ON)
    assert a != _trace(6, overrides=ALL_ON)


def test_seed_method_and_unseeded_reset_follow_gymnasium():
    venv = GlideVecEnv(2, "Optim")
    venv.seed(30)
    first = venv.reset()
    second = venv.reset()  # no new seed: generators continue
    envs = [make_env("Optim") for _ in range(2)]
    np.testing.assert_array_equal(first, np.stack([e.reset(seed=30 + i)[0]
                                                   for i, e in enumerate(envs)]))
    np.testing.assert_array_equal(second, np.stack([e.reset()[0] for e in envs]))
    assert not np.array_equal(first, second)
    np.testing.assert_array_equal(GlideVecEnv(2, "Optim", seed=30).reset(), first)


def test_parallel_kernel_gives_the_same_numbers():
    def trace(parallel):
        venv = GlideVecEnv(5, "Optim", ALL_ON, seed=8, parallel=parallel)
        out = [venv.reset().tobytes()]
        rng = np.random.default_rng(1)
        for _ in range(80):
            obs, rew, done, _ = venv.step(_actions(rng, 5))
            out += [obs.tobytes(), rew.tobytes(), done.tobytes()]
        return b"".join(out)

    assert trace("always") == trace(False)


def _slowed(monkeypatch, delay: dict) -> None:
    """Stand-ins for both kernels: the serial kernel's numbers, each after the delay (s) that
    ``delay`` gives it, so that the choice's timing has a known answer."""
    import time

    import hgg.model.kernel as kn
    from hgg.envs import vec

    serial = kn.step_batch

    def kernel(name):
        def run(*args):
            if delay[name]:
                time.sleep(delay[name])
            serial(*args)
        return run

    monkeypatch.setattr(kn, "step_batch", kernel("serial"))
    monkeypatch.setattr(kn, "step_batch_parallel", kernel("threads"))
    monkeypatch.setattr(vec, "free_cores", lambda: 2.0)  # the load-average pre-check passes
    monkeypatch.setattr(vec, "usable_cores", lambda: 2)


def test_parallel_true_uses_threads_only_where_they_pay(monkeypatch):
    delay = {"serial": 0.0, "threads": 0.005}
    _slowed(monkeypatch, delay)
    rng = np.random.default_rng(3)
    acts = [_actions(rng, 64) for _ in range(40)]
    ref = GlideVecEnv(64, "Optim", ALL_ON, seed=2)
    ref.reset()
    ref_obs = [ref.step(a)[0] for a in acts]

    # threads slower: the trial keeps the serial kernel
    env = GlideVecEnv(64, "Optim", ALL_ON, seed=2, parallel=True)
    env.reset()
    for a, want in zip(acts[:10], ref_obs, strict=False):
        np.testing.assert_array_equal(env.step(a)[0], want)
    assert env.threads.enabled and not env.threads.threads
    assert env.threads.decisions[0][1:] == (False, "trial: threads over 4x slower")

    # threads faster: chosen; then they turn slow (the other core got busy): back to serial
    delay.update(serial=0.005, threads=0.0)
    env = GlideVecEnv(64, "Optim", ALL_ON, seed=2, parallel=True)
    env.reset()
    for a, want in zip(acts[:20], ref_obs, strict=False):
        np.testing.assert_array_equal(env.step(a)[0], want)
    assert env.threads.threads and env.threads.decisions[-1][1:] == (True, "trial: threads faster")
    delay["threads"] = 0.02
    for a, want in zip(acts[20:], ref_obs[20:], strict=True):
        np.testing.assert_array_equal(env.step(a)[0], want)  # same numbers on either kernel
    assert not env.threads.threads
    assert env.threads.decisions[-1][1:] == (False, "threaded steps slower than serial")


def test_parallel_true_stays_serial_for_small_batches_or_one_core(monkeypatch):
    from hgg.envs import vec

    assert not GlideVecEnv(8, parallel=True).threads.enabled
    monkeypatch.setattr(vec, "usable_cores", lambda: 1)
    assert not GlideVecEnv(64, parallel=True).threads.enabled
    monkeypatch.setattr(vec, "usable_cores", lambda: 2)
    monkeypatch.setattr(vec, "free_cores", lambda: 0.0)  # the other core is busy
    env = GlideVecEnv(64, parallel=True)
    env.reset()
    env.step(np.zeros((64, 2)))
    assert env.threads.decisions == [(1, False, "no free core (load average)")]
    with pytest.raises(ValueError, match="parallel"):
        GlideVecEnv(64, parallel="yes")


def test_an_episode_does_not_depend_on_its_lane_or_neighbours():
    """Episode 9 of 11 (second block, second lane) equals the same episode flown alone, bit
    for bit, including the fine steps near the target, which its neighbours do not take."""
    from hgg.learn.policy_io import load_policy

    ctrl = load_policy()
    big = GlideVecEnv(11, "Optim", ALL_ON, False, seed=40)
    obs = big.reset()
    ctrl.reset(11)
    starts = np.ones(11, bool)
    acts, trace_big, end_big = [], [], None
    for _ in range(600):
        a = ctrl.act(obs, big, starts)
        acts.append(a[9].copy())
        obs, rew, done, info = big.step(a)
        trace_big.append((obs[9].tobytes(), rew[9].tobytes()))
        starts = done
        if done[9]:
            end_big = info[9]
            break
    assert end_big is not None and end_big["miss_m"] < 1000.0  # it came down near the target
    alone = GlideVecEnv(1, "Optim", ALL_ON, False, seed=49)
    alone.reset()
    for k, a in enumerate(acts):
        obs, rew, done, info = alone.step(a[None])
        assert (obs[0].tobytes(), rew[0].tobytes()) == trace_big[k], k
    assert done[0]
    assert info[0]["miss_closest_m"] == end_big["miss_closest_m"]
    assert info[0]["path_sums"] == end_big["path_sums"]
