"""Loading trained policies: exported folders, SB3 checkpoints, the shipped one, bad files."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest
import torch as th
from sb3_contrib import RecurrentPPO
from stable_baselines3.common.vec_env import VecNormalize

from hgg.envs.controller import Controller
from hgg.envs.vec import GlideVecEnv
from hgg.evaluation import fly_episodes
from hgg.learn.policies import FusedLstmPolicy, table5_policy_kwargs
from hgg.learn.policy_io import (
    SHIPPED_MODEL_DIR,
    PolicyLoadError,
    export_policy,
    load_policy,
)
from hgg.model.episode_summary import summarise_episodes


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    """A briefly trained model, saved both ways."""
    th.set_num_threads(1)
    tmp = tmp_path_factory.mktemp("policy")
    env = VecNormalize(GlideVecEnv(8, seed=7), gamma=0.99)
    model = RecurrentPPO(FusedLstmPolicy, env, n_steps=32, batch_size=128, n_epochs=1, seed=0,
                         policy_kwargs=table5_policy_kwargs())
    model.learn(256)
    model.save(tmp / "model.zip")
    env.save(str(tmp / "model_vecnormalize.pkl"))
    export_policy(model, env, tmp / "exported")
    return model, env, tmp


def _reference_actions(model, env, obs_seq, starts_seq):
    """Actions of SB3's own predict() on the normalised observations."""
    state = None
    out = []
    for obs, st in zip(obs_seq, starts_seq, strict=True):
        a, state = model.predict(env.normalize_obs(obs), state=state, episode_start=st, deterministic=True)
        out.append(a)
    return out


def test_exported_and_zip_give_sb3_predict_actions(trained) -> None:
    model, env, tmp = trained
    rng = np.random.default_rng(0)
    obs_seq = [env.get_original_obs() + rng.normal(size=(8, 9)).astype(np.float32) * 100 for _ in range(6)]
    starts_seq = [np.ones(8, bool)] + [rng.random(8) < 0.3 for _ in range(5)]
    ref = _reference_actions(model, env, obs_seq, starts_seq)
    for source in (tmp / "exported", tmp / "model.zip"):
        ctrl = load_policy(source)
        assert isinstance(ctrl, Controller)
        ctrl.reset(8)
        for obs, st, a_ref in zip(obs_seq, starts_seq, ref, strict=True):
            a = ctrl.act(obs, None, st)
            assert a.shape == (8, 2) and np.all(np.abs(a) <= 1)
            np.testing.assert_allclose(a, np.clip(a_ref, -1, 1), atol=1e-5)


def test_fly_episodes_one_per_env(trained) -> None:
    _model, _env, tmp = trained
    infos = fly_episodes(load_policy(tmp / "exported"), 3, "Optim", seed=10_000_000)
    assert len(infos) == 3
    s = summarise_episodes(infos)
    assert 0.0 <= s["success_rate"] <= 1.0 and s["miss_max_m"] >= s["miss_mean_m"]


def test_missing_and_corrupt_files(trained, tmp_path) -> None:
    _model, _env, tmp = trained
    with pytest.raises(PolicyLoadError, match="no such"):
        load_policy(tmp_path / "nothing")
    bad_zip = tmp_path / "bad.zip"
    bad_zip.write_bytes(b"not a zip at all")
    with pytest.raises(PolicyLoadError, match="corrupt"):
        load_policy(bad_zip)
    trunc = tmp_path / "trunc.zip"
    trunc.write_bytes((tmp / "model.zip").read_bytes()[:2000])
    with pytest.raises(PolicyLoadError, match="corrupt"):
        load_policy(trunc)
    folder = tmp_path / "exp"
    shutil.copytree(tmp / "exported", folder)
    (folder / "policy.pt").write_bytes(b"\x00garbage")
    with pytest.raises(PolicyLoadError, match="corrupt"):
        load_policy(folder)
    (folder / "policy.pt").unlink()
    with pytest.raises(PolicyLoadError, match="missing policy.pt"):
        load_policy(folder)
    with pytest.raises(PolicyLoadError, match="no policy found"):
        load_policy(tmp_path)


def test_policy_for_another_observation_size(trained, tmp_path) -> None:
    _model, _env, tmp = trained
    folder = tmp_path / "exp"
    shutil.copytree(tmp / "exported", folder)
    meta = json.loads((folder / "policy.json").read_text())
    meta["obs_dim"] = 12
    (folder / "policy.json").write_text(json.dumps(meta))
    with pytest.raises(PolicyLoadError, match="observation size 12"):
        load_policy(folder)
    # a checkpoint trained on another observation space
    import gymnasium as gym

    from hgg.learn.policies import FusedLstmPolicy as P

    other = RecurrentPPO(P, gym.make("Pendulum-v1"), n_steps=16, batch_size=16,
                         policy_kwargs={"lstm_hidden_size": 4})
    other.save(tmp_path / "pendulum.zip")
    with pytest.raises(PolicyLoadError, match="observation size 3"):
        load_policy(tmp_path / "pendulum.zip")
    # weights that do not fit the network described
    meta["obs_dim"] = 9
    meta["policy_kwargs"]["lstm_hidden_size"] = 30
    (folder / "policy.json").write_text(json.dumps(meta))
    with pytest.raises(PolicyLoadError, match="does not match"):
        load_policy(folder)
    meta["policy_kwargs"]["lstm_hidden_size"] = 7  # narrower than the critic: cannot be built
    (folder / "policy.json").write_text(json.dumps(meta))
    with pytest.raises(PolicyLoadError, match="cannot build"):
        load_policy(folder)


@pytest.mark.skipif(not (SHIPPED_MODEL_DIR / "policy.pt").exists(), reason="no shipped policy yet")
def test_shipped_policy_loads_and_flies() -> None:
    ctrl = load_policy()
    infos = fly_episodes(ctrl, 20, "Optim", seed=30_000_000)
    s = summarise_episodes(infos)
    assert s["success_rate"] >= 0.95
    import hgg

    if hasattr(hgg, "load_policy"):
        assert type(hgg.load_policy()) is type(ctrl)


def _zoo_layout(trained, tmp_path, normalize) -> tuple:
    """A fake rl_zoo3 experiment folder: <log>/ppo_lstm/<env>_1/<env>.zip, settings in <env>/."""
    import yaml

    _model, _env, tmp = trained
    env_name = "hgg-HypersonicGlide-v0"
    exp = tmp_path / "logs" / "ppo_lstm" / f"{env_name}_1"
    params = exp / env_name
    params.mkdir(parents=True)
    shutil.copy(tmp / "model.zip", exp / f"{env_name}.zip")
    # rl_zoo3 dumps its settings as an OrderedDict (a python tag, not plain YAML)
    from collections import OrderedDict

    (params / "config.yml").write_text(yaml.dump(OrderedDict([("n_envs", 8), ("normalize", normalize)])))
    (params / "args.yml").write_text(yaml.safe_dump({"env": "hgg/HypersonicGlide-v0"}))
    return exp, params


def test_zoo_model_loads_its_vecnormalize(trained, tmp_path) -> None:
    _model, env, tmp = trained
    exp, params = _zoo_layout(trained, tmp_path, "{'norm_obs': True, 'norm_reward': True}")
    shutil.copy(tmp / "model_vecnormalize.pkl", params / "vecnormalize.pkl")
    for name in ("hgg-HypersonicGlide-v0.zip", "best_model.zip"):
        if not (exp / name).exists():
            shutil.copy(exp / "hgg-HypersonicGlide-v0.zip", exp / name)
        ctrl = load_policy(exp / name)
        assert ctrl.stats_path == params / "vecnormalize.pkl"
        np.testing.assert_allclose(ctrl.obs_mean, env.obs_rms.mean)
    # without the statistics, one clear refusal instead of flying unscaled observations
    (params / "vecnormalize.pkl").unlink()
    with pytest.raises(PolicyLoadError, match=r"normalisation.*vecnormalize\.pkl"):
        load_policy(exp / "hgg-HypersonicGlide-v0.zip")


def test_zoo_model_without_normalisation_loads_unscaled(trained, tmp_path) -> None:
    exp, _params = _zoo_layout(trained, tmp_path, False)
    ctrl = load_policy(exp / "hgg-HypersonicGlide-v0.zip")
    assert ctrl.obs_mean is None and ctrl.stats_path is None


def test_hgg_checkpoint_without_its_statistics_is_refused(trained, tmp_path) -> None:
    import yaml

    _model, _env, tmp = trained
    run = tmp_path / "run"
    (run / "checkpoints").mkdir(parents=True)
    (run / "meta.json").write_text(json.dumps({"seed": 0}))
    (run / "config.yml").write_text(yaml.safe_dump({"hgg/HypersonicGlide-v0": {"normalize": True}}))
    shutil.copy(tmp / "model.zip", run / "checkpoints" / "step_0000000256.zip")
    with pytest.raises(PolicyLoadError, match="statistics are missing"):
        load_policy(run / "checkpoints" / "step_0000000256.zip")


def test_zoo_run_folder_loads_its_best_else_its_last_model(trained, tmp_path, capsys) -> None:
    """``--model logs/ppo_lstm/<env>_1``: the folder rl_zoo3 writes, as rl_zoo3.enjoy reads it."""
    from hgg.evaluation.factory import check_controller_choice, controller_provenance

    _model, env, tmp = trained
    exp, params = _zoo_layout(trained, tmp_path, "{'norm_obs': True, 'norm_reward': True}")
    shutil.copy(tmp / "model_vecnormalize.pkl", params / "vecnormalize.pkl")
    last = exp / "hgg-HypersonicGlide-v0.zip"
    ctrl = load_policy(exp)
    assert ctrl.path == last and ctrl.stats_path == params / "vecnormalize.pkl"
    np.testing.assert_allclose(ctrl.obs_mean, env.obs_rms.mean)
    err = capsys.readouterr().err
    assert "last model hgg-HypersonicGlide-v0.zip" in err and str(params / "vecnormalize.pkl") in err
    # what `hgg eval` records: the file flown and its digest, not the folder's
    prov = controller_provenance(ctrl, check_controller_choice("policy", str(exp)))
    assert prov["model_path"] == str(last) and prov["controller_name"] == ctrl.name
    from hgg.common.provenance import file_digest

    assert prov["model_sha256"] == file_digest(last)
    # an evaluation callback's best model wins; a checkpoint is the last resort
    shutil.copy(last, exp / "best_model.zip")
    assert load_policy(exp).path == exp / "best_model.zip"
    assert "best model best_model.zip" in capsys.readouterr().err
    (exp / "best_model.zip").unlink()
    last.rename(exp / "rl_model_512_steps.zip")
    shutil.copy(exp / "rl_model_512_steps.zip", exp / "rl_model_64_steps.zip")
    assert load_policy(exp).path == exp / "rl_model_512_steps.zip"
    assert "checkpoint at 512 steps" in capsys.readouterr().err
    # a zoo folder without its statistics is refused, as its zip is
    (params / "vecnormalize.pkl").unlink()
    with pytest.raises(PolicyLoadError, match=r"normalisation.*vecnormalize\.pkl"):
        load_policy(exp)
    for z in exp.glob("*.zip"):
        z.unlink()
    with pytest.raises(PolicyLoadError, match="no policy found"):
        load_policy(exp)
