"""Zoo-style YAML configs: the shipped ones load; bad keys and types are named in the error."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from hgg.learn.config import ConfigError, load_config, parse_config

ROOT = Path(__file__).resolve().parent.parent
MAIN = ROOT / "zoo_configs" / "ppo_lstm_optim.yml"
ENV = "hgg/HypersonicGlide-v0"


def _block() -> dict:
    return yaml.safe_load(MAIN.read_text())[ENV]


ABLATIONS = sorted(p.name for p in (ROOT / "zoo_configs" / "ablations").glob("*.yml"))


@pytest.mark.parametrize(
    "name", ["ppo_lstm_optim.yml", "ppo_gru_optim.yml", "ppo_lstm_optim_fullseq.yml"]
    + [f"ablations/{n}" for n in ABLATIONS])
def test_shipped_configs_load(name: str) -> None:
    cfg = load_config(ROOT / "zoo_configs" / name)
    assert cfg.n_envs == 64
    assert cfg.algo_kwargs["n_steps"] * cfg.n_envs == (8192 if "rollout128" in name else 16384)
    # the route recipe's ablations train on its own scenario (issue 22), the rest on Optim
    want = "Train-Routes-8%" if name.startswith("ablations/routes") else "Optim"
    assert cfg.env_kwargs["scenario"] == want
    assert cfg.normalize == {"norm_obs": True, "norm_reward": True}
    assert cfg.policy.__name__ in ("FusedLstmPolicy", "FusedGruPolicy")
    names = [n for n, _c, _k in cfg.callbacks]
    assert "callbacks.kl_servo.KLServoCallback" in names


def test_main_recipe_chooses_by_validation_and_trains_as_its_ablation() -> None:
    """The main config has the ablation winner's training settings and validation checks."""
    main = load_config(MAIN)
    abl = load_config(ROOT / "zoo_configs" / "ablations" / "r39_surplus_harsh.yml")
    assert {k: repr(v) for k, v in main.algo_kwargs.items()} == \
        {k: repr(v) for k, v in abl.algo_kwargs.items()}
    for key in ("n_envs", "n_timesteps", "policy_name", "policy_kwargs", "normalize", "env_kwargs",
                "vec_env_wrappers"):
        assert getattr(main, key) == getattr(abl, key), key
    assert main.vec_env_wrappers  # the harsh quarter (round 34), starting fast (round 39)
    ev = next(k for n, _c, k in main.callbacks if n.endswith("DeterministicEvalCallback"))
    assert ev["validation"] == ["Val-Range7000", "Val-PV7", "Val-Divert0.7-600", "Val-Range6750",
                                "Val-Range6750-PV7"]
    abl_ev = next(k for n, _c, k in abl.callbacks if n.endswith("DeterministicEvalCallback"))
    assert abl_ev["validation"] == ev["validation"]
    # the same rule: round 7's speed tier at the paper's 44 m/s, over the same weights average
    assert ev["speed_bar_mps"] == abl_ev["speed_bar_mps"] == 44.0
    assert ev["average"] == abl_ev["average"] == {"decay": 0.95, "after_steps": 1_000_000}
    for key in ("eval_freq", "n_episodes", "seed", "val_episodes"):
        assert ev[key] == abl_ev[key], key
    # the same training callbacks, with the same settings (the freeze above all)
    for name in ("TruncatedBPTTCallback", "KLServoCallback", "FreezeNormalizationCallback"):
        got = [k for n, _c, k in main.callbacks if n.endswith(name)]
        want = [k for n, _c, k in abl.callbacks if n.endswith(name)]
        assert got == want and len(got) == 1, name


@pytest.mark.parametrize(
    ("edit", "key"),
    [
        (lambda b: b.update(n_stepz=3), "n_stepz"),
        (lambda b: b.update(n_steps="many"), "n_steps"),
        (lambda b: b.update(learning_rate="1e-3"), "learning_rate"),
        (lambda b: b.update(n_envs=True), "n_envs"),
        (lambda b: b["policy_kwargs"].update(lstm_size=3), "policy_kwargs.lstm_size"),
        (lambda b: b["policy_kwargs"].update(lstm_hidden_size=4.5), "policy_kwargs.lstm_hidden_size"),
        (lambda b: b["policy_kwargs"].update(activation_fn="swishy"), "policy_kwargs.activation_fn"),
        (lambda b: b["env_kwargs"].update(scenery="Optim"), "env_kwargs.scenery"),
        (lambda b: b.update(normalize={"norm_ob": True}), "normalize.norm_ob"),
        (lambda b: b.update(callback=["callbacks.nope.Missing"]), "callback[0]"),
        (lambda b: b.update(callback=[{"callbacks.kl_servo.KLServoCallback": {"kl_targ": 1}}]),
         "callback[0].callbacks.kl_servo.KLServoCallback.kl_targ"),
        (lambda b: b.pop("policy"), "policy"),
        (lambda b: b.update(policy="hgg.learn.policies.NoSuchPolicy"), "policy"),
        (lambda b: b.update(batch_size=10**7), "batch_size"),
    ],
)
def test_bad_key_or_type_names_the_key(edit, key: str) -> None:
    block = _block()
    edit(block)
    with pytest.raises(ConfigError) as err:
        parse_config({ENV: block}, source="bad.yml")
    assert key in str(err.value)
    assert "bad.yml" in str(err.value)


def test_exponent_hint_for_yaml_text_numbers(tmp_path: Path) -> None:
    text = MAIN.read_text().replace("learning_rate: lin_1.5e-3", "learning_rate: 1e-3")
    assert "learning_rate: 1e-3" in text
    p = tmp_path / "c.yml"
    p.write_text(text)
    with pytest.raises(ConfigError, match=r"learning_rate.*1\.0e-3"):
        load_config(p)


def test_missing_file_invalid_yaml_and_missing_env(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="not found"):
        load_config(tmp_path / "none.yml")
    bad = tmp_path / "bad.yml"
    bad.write_text("a: [1, 2\n")
    with pytest.raises(ConfigError, match="not valid YAML"):
        load_config(bad)
    other = tmp_path / "other.yml"
    other.write_text("CartPole-v1:\n  policy: MlpLstmPolicy\n  n_timesteps: 10\n")
    with pytest.raises(ConfigError, match="no block for env id"):
        load_config(other)


def test_linear_schedule_string() -> None:
    block = _block()
    block["learning_rate"] = "lin_1.0e-3"
    cfg = parse_config({ENV: block})
    assert callable(cfg.algo_kwargs["learning_rate"])
    assert cfg.algo_kwargs["learning_rate"](1.0) == pytest.approx(1e-3)


def _build_callbacks(cfg, run_dir: Path):
    from hgg.learn.build import instantiate_callbacks

    return instantiate_callbacks(cfg, run_dir)


def _build_env(cfg, _run_dir: Path):
    from hgg.learn.build import make_env

    return make_env(cfg, env_seed=0)


@pytest.mark.parametrize(
    ("edit", "build", "key", "why"),
    [
        (lambda b: b.update(callback=[{"callbacks.evaluation.DeterministicEvalCallback":
                                       {"speed_bar_mps": 0.0}}]), _build_callbacks,
         "callback[0] (callbacks.evaluation.DeterministicEvalCallback)", "speed_bar_mps"),
        (lambda b: b.update(vec_env_wrapper=[{"hgg.envs.mix.ScenarioMix":
                                              {"mix": [{"scenario": "Optim", "envs": 0}]}}]),
         _build_env, "vec_env_wrapper[0] (hgg.envs.mix.ScenarioMix)", "mix[0].envs"),
    ],
)
def test_a_part_refusing_its_settings_is_named(tmp_path: Path, edit, build, key: str,
                                               why: str) -> None:
    # the config parses (the keys exist); the part itself refuses the value when it is built
    block = _block()
    block.update(n_envs=2, batch_size=64)
    edit(block)
    cfg = parse_config({ENV: block}, source="bad.yml")
    with pytest.raises(ConfigError) as err:
        build(cfg, tmp_path)
    assert f"bad.yml: key {key}: " in str(err.value)
    assert why in str(err.value)
