"""``hgg train --init-from``: a new run that starts from an exported policy's weights and
observation statistics, with the statistics held fixed; mismatches refused before any run."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np
import pytest
import torch as th
from _configs import ROOT, small_main_config

from hgg.common.errors import UsageError
from hgg.learn.config import ConfigError, load_config

SHIPPED = ROOT / "models" / "ppo_lstm_optim"


def _config(tmp_path: Path, **changes) -> Path:
    """The main recipe shrunk (its network and observation are the shipped policy's)."""
    return small_main_config(tmp_path / "small.yml", [
        {"callbacks.evaluation.DeterministicEvalCallback":
            {"eval_freq": 1024, "n_episodes": 2, "seed": 1_000_000, "verbose": 0}},
    ], **changes)


def test_a_warm_start_takes_the_weights_and_holds_the_statistics(tmp_path):
    from hgg.learn.build import build_model, make_env
    from hgg.learn.warm_start import read_warm_start

    cfg = load_config(_config(tmp_path))
    env = make_env(cfg, 0)
    model = build_model(cfg, env, 0, None)
    start = read_warm_start(cfg, env.get_attr("scenario")[0], SHIPPED)
    start.apply(model)
    shipped = th.load(SHIPPED / "policy.pt", map_location="cpu", weights_only=True)
    for k, v in model.policy.state_dict().items():
        assert th.equal(v, shipped[k]), k
    norm = json.loads((SHIPPED / "normalization.json").read_text())
    vn = model.get_vec_normalize_env()
    np.testing.assert_array_equal(vn.obs_rms.mean, norm["mean"])
    # stepping in training mode moves the reward statistics but not the observation ones
    vn.reset()
    for _ in range(5):
        vn.step(np.zeros((cfg.n_envs, 2), dtype=np.float32))
    np.testing.assert_array_equal(vn.obs_rms.mean, norm["mean"])
    np.testing.assert_array_equal(vn.obs_rms.var, norm["var"])
    assert vn.ret_rms.count > 1.0
    digest = hashlib.sha256((SHIPPED / "policy.pt").read_bytes()).hexdigest()
    assert start.record == {"path": str(SHIPPED), "policy_sha256": digest,
                            "num_timesteps": json.loads((SHIPPED / "policy.json")
                                                        .read_text())["num_timesteps"]}


def test_a_warm_started_run_records_its_start_and_keeps_the_statistics(tmp_path):
    from hgg.learn.train import train

    out = train(_config(tmp_path), seed=2, runs_dir=tmp_path / "runs", progress=False,
                init_from=SHIPPED)
    run = Path(out["run_dir"])
    meta = json.loads((run / "meta.json").read_text())
    assert meta["init_from"]["policy_sha256"] == hashlib.sha256(
        (SHIPPED / "policy.pt").read_bytes()).hexdigest()
    want = json.loads((SHIPPED / "normalization.json").read_text())
    for folder in ("final", "best"):
        got = json.loads((run / folder / "normalization.json").read_text())
        assert got["mean"] == want["mean"] and got["var"] == want["var"], folder
    # it trained: the weights moved away from the start
    final = th.load(run / "final" / "policy.pt", map_location="cpu", weights_only=True)
    shipped = th.load(SHIPPED / "policy.pt", map_location="cpu", weights_only=True)
    assert any(not th.equal(final[k], shipped[k]) for k in shipped)


def test_a_config_may_reopen_the_exploration_noise(tmp_path):
    from hgg.learn.build import build_model, make_env
    from hgg.learn.warm_start import read_warm_start

    kwargs = load_config(_config(tmp_path)).policy_kwargs | {"log_std_init": -1.0}
    cfg = load_config(_config(tmp_path, policy_kwargs=kwargs))
    env = make_env(cfg, 0)
    model = build_model(cfg, env, 0, None)
    start = read_warm_start(cfg, env.get_attr("scenario")[0], SHIPPED)
    start.apply(model)
    shipped = th.load(SHIPPED / "policy.pt", map_location="cpu", weights_only=True)
    state = model.policy.state_dict()
    assert th.equal(state["log_std"], th.full((2,), -1.0))
    assert all(th.equal(v, shipped[k]) for k, v in state.items() if k != "log_std")
    assert start.record["log_std_init"] == -1.0


@pytest.mark.parametrize("changes, match", [
    ({"policy_kwargs": {"lstm_hidden_size": 8, "critic_hidden_size": 4,
                        "net_arch": {"pi": [8], "vf": [4]}}}, "policy_kwargs"),
    ({"env_kwargs": {"scenario": "Optim", "overrides": {"velocity_error_frame": "track",
                                                         "vref_through_start": True,
                                                         "vref_decay_s": 200.0}}},
     r"observation settings differ.*velocity_error_frame.*enu.*track"),
    ({"normalize": {"norm_obs": False, "norm_reward": True}}, "norm_obs"),
])
def test_a_policy_that_does_not_fit_the_config_is_refused_before_a_run(tmp_path, changes,
                                                                        match):
    from hgg.learn.train import train

    runs = tmp_path / "runs"
    with pytest.raises(ConfigError, match=match):
        train(_config(tmp_path, **changes), runs_dir=runs, progress=False, init_from=SHIPPED)
    assert not runs.exists()


def test_not_a_policy_folder_or_a_resume_is_refused(tmp_path):
    from hgg.learn.train import train

    with pytest.raises(ConfigError, match=r"--init-from .*not a policy folder"):
        train(_config(tmp_path), runs_dir=tmp_path / "runs", progress=False,
              init_from=tmp_path)
    with pytest.raises(UsageError, match="starts a new run"):
        train(None, resume=tmp_path, progress=False, init_from=SHIPPED)
