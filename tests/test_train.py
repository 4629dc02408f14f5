"""``hgg train``: smoke run, run folder contents, KL servo, resume, Ctrl-C, rl_zoo3."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.logger import Logger

from callbacks.kl_servo import KLServoCallback, ServoSchedule, _find_servo

ROOT = Path(__file__).resolve().parent.parent
ENV = "hgg/HypersonicGlide-v0"


def _small_config(tmp_path: Path, **changes) -> Path:
    """The main config shrunk to 8 envs x 64 steps (512 steps per rollout)."""
    data = yaml.safe_load((ROOT / "zoo_configs" / "ppo_lstm_optim.yml").read_text())
    block = data[ENV]
    block.update(n_envs=8, n_steps=64, batch_size=256, n_epochs=2, n_timesteps=2048)
    block["callback"] = [
        "callbacks.episode_stats.EpisodeStatsCallback",
        {"callbacks.kl_servo.KLServoCallback": {"kl_target": 0.001}},
        {"callbacks.evaluation.DeterministicEvalCallback":
            {"eval_freq": 1024, "n_episodes": 4, "seed": 1_000_000, "verbose": 0}},
    ]
    block.update(changes)
    p = tmp_path / "small.yml"
    p.write_text(yaml.safe_dump(data, sort_keys=False))
    return p


@pytest.fixture(scope="module")
def smoke_run(tmp_path_factory):
    from hgg.train import train

    tmp = tmp_path_factory.mktemp("runs")
    cfg = _small_config(tmp)
    out = train(cfg, seed=3, runs_dir=tmp, progress=False, argv=["hgg", "train", "--config", str(cfg)])
    return out


def test_smoke_run_writes_its_provenance(smoke_run) -> None:
    run = Path(smoke_run["run_dir"])
    assert run.name.startswith("hgg-HypersonicGlide-v0_small_3_")
    assert smoke_run["timesteps"] == 2048
    meta = json.loads((run / "meta.json").read_text())
    assert meta["seed"] == 3 and meta["versions"]["torch"] and meta["segments"][0]["env_seed"] == 3000
    assert "hgg train --config" in (run / "command.txt").read_text()
    assert yaml.safe_load((run / "config.yml").read_text())[ENV]["n_envs"] == 8
    assert list((run / "checkpoints").glob("step_*.zip"))
    assert list((run / "checkpoints").glob("step_*_vecnormalize.pkl"))
    assert (run / "final" / "policy.pt").is_file() and (run / "best" / "normalization.json").is_file()
    assert list((run / "tb").rglob("events.out.tfevents.*"))
    evals = [json.loads(x) for x in (run / "evaluations.jsonl").read_text().splitlines()]
    assert [e["timesteps"] for e in evals] == [1024, 2048]
    rows = (run / "progress.csv").read_text().splitlines()
    assert len(rows) == 1 + 4 and "miss_m_mean" in rows[0]


def test_tensorboard_has_the_episode_and_servo_scalars(smoke_run) -> None:
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    ev = next(Path(smoke_run["run_dir"], "tb").rglob("events.out.tfevents.*"))
    acc = EventAccumulator(str(ev))
    acc.Reload()
    tags = set(acc.Tags()["scalars"])
    for tag in ("episode/miss_m_mean", "episode/miss_m_max", "episode/alt_err_m_std",
                "episode/speed_err_mps_mean", "episode/success_rate", "episode/violation_load_rate",
                "episode/peak_heating_w_m2_max", "episode/length_mean", "optim/learning_rate",
                "optim/clip_range", "optim/approx_kl", "eval/success_rate"):
        assert tag in tags, tag


def test_kl_servo_moves_the_learning_rate_sb3_applies(smoke_run) -> None:
    model = smoke_run["model"]
    assert isinstance(model.lr_schedule, ServoSchedule)
    p = model._current_progress_remaining
    # the servo moved off the configured values (lr 1e-3, clip 0.2) ...
    assert model.clip_range(p) != pytest.approx(0.2)
    assert model.lr_schedule(p) != pytest.approx(1e-3)
    # ... and the rate SB3 wrote into the optimizer at the last update is the servoed one
    assert model.policy.optimizer.param_groups[0]["lr"] == pytest.approx(model.lr_schedule(p))
    assert model.policy.optimizer.param_groups[0]["lr"] != pytest.approx(1e-3)


def test_kl_servo_rule() -> None:
    from sb3_contrib import RecurrentPPO

    from hgg.envs.vec import GlideVecEnv

    model = RecurrentPPO("MlpLstmPolicy", GlideVecEnv(2, seed=0), n_steps=8, batch_size=16,
                         learning_rate=1e-3, clip_range=0.2, policy_kwargs={"lstm_hidden_size": 4})
    model.set_logger(Logger(None, []))
    servo = KLServoCallback(kl_target=0.001)
    servo.init_callback(model)
    for _ in range(20):  # KL far too high: clip range to its floor, then the rate falls
        servo.update(0.1)
    assert model.clip_range(1.0) == pytest.approx(0.01)
    assert model.lr_schedule(1.0) == pytest.approx(1e-4)
    model._update_learning_rate(model.policy.optimizer)
    assert model.policy.optimizer.param_groups[0]["lr"] == pytest.approx(1e-4)
    for _ in range(40):  # KL far too low: clip range up to its cap, then the rate rises
        servo.update(0.0)
    assert model.clip_range(1.0) == pytest.approx(0.5)
    assert model.lr_schedule(1.0) == pytest.approx(1e-2)
    servo.update(0.001)  # on target: nothing moves
    assert model.lr_schedule(1.0) == pytest.approx(1e-2)


def test_resume_continues_steps_and_optimizer(smoke_run, tmp_path) -> None:
    from sb3_contrib import RecurrentPPO

    from hgg.train import train

    run = Path(smoke_run["run_dir"])
    last = sorted((run / "checkpoints").glob("*.zip"), key=lambda p: p.stat().st_mtime)[-1]
    saved = RecurrentPPO.load(last, device="cpu")
    assert saved.num_timesteps == 2048
    steps_before = saved.policy.optimizer.state_dict()["state"][0]["step"]
    saved_servo = _find_servo(saved.learning_rate, saved.lr_schedule)
    assert saved_servo is not None and saved_servo.factor != 1.0
    out = train(None, resume=run, n_timesteps=3072, progress=False, argv=["hgg", "train", "--resume"])
    m = out["model"]
    assert m.num_timesteps == 3072
    # Adam's step count went on from the saved one: 2 rollouts x 2 epochs x 2 minibatches
    assert m.policy.optimizer.state_dict()["state"][0]["step"] == steps_before + 8
    assert isinstance(m.lr_schedule, ServoSchedule)
    meta = json.loads((run / "meta.json").read_text())
    assert [s["segment"] for s in meta["segments"]] == [0, 1]
    assert meta["segments"][1]["start_timesteps"] == 2048
    assert meta["segments"][1]["env_seed"] == 3100
    evals = [json.loads(x)["timesteps"] for x in (run / "evaluations.jsonl").read_text().splitlines()]
    assert evals == [1024, 2048, 3072]


class _InterruptAt(BaseCallback):
    def __init__(self, at: int) -> None:
        super().__init__()
        self.at = at

    def _on_step(self) -> bool:
        if self.num_timesteps >= self.at:
            raise KeyboardInterrupt
        return True


def test_ctrl_c_saves_a_checkpoint(tmp_path) -> None:
    from hgg.train import train

    cfg = _small_config(tmp_path, callback=None)
    out = train(cfg, seed=4, runs_dir=tmp_path, progress=False, extra_callbacks=[_InterruptAt(700)])
    assert out["interrupted"]
    run = Path(out["run_dir"])
    zips = list((run / "checkpoints").glob("step_*.zip"))
    assert zips and not (run / "final_model.zip").exists()
    meta = json.loads((run / "meta.json").read_text())
    assert meta["segments"][0]["interrupted"] is True


def test_cli_reports_bad_config(tmp_path, capsys) -> None:
    from hgg.cli import main

    cfg = _small_config(tmp_path, n_stepz=5)
    assert main(["train", "--config", str(cfg), "--runs-dir", str(tmp_path)]) == 2
    assert "n_stepz" in capsys.readouterr().err


@pytest.mark.parametrize("name", ["ppo_lstm_optim.yml", "ppo_lstm_optim_fullseq.yml"])
def test_rl_zoo3_accepts_the_config(tmp_path, name) -> None:
    cmd = [
        sys.executable, "-m", "rl_zoo3.train", "--algo", "ppo_lstm", "--env", ENV,
        "--gym-packages", "hgg", "--conf-file", str(ROOT / "zoo_configs" / name),
        "-n", "128", "--eval-freq", "-1", "--log-folder", str(tmp_path), "--seed", "1",
        "-params", "n_envs:2", "n_steps:64", "batch_size:64", "n_epochs:1",
    ]
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert res.returncode == 0, res.stderr[-3000:]
    assert list(tmp_path.rglob("hgg-HypersonicGlide-v0.zip"))


def test_resume_with_new_settings_and_chosen_checkpoint(tmp_path) -> None:
    from hgg.train import train

    cfg = _small_config(tmp_path, callback=None, n_timesteps=1024)
    out = train(cfg, seed=5, runs_dir=tmp_path, progress=False)
    run = Path(out["run_dir"])
    first = sorted((run / "checkpoints").glob("step_*.zip"))[0]
    # a fine-tuning phase: other learning rate and callbacks, same network and envs
    (tmp_path / "tune").mkdir()
    tune = _small_config(tmp_path / "tune", learning_rate=3.0e-4,
                         callback=["callbacks.episode_stats.EpisodeStatsCallback"])
    out2 = train(tune, resume=run, checkpoint=first, n_timesteps=2048, progress=False)
    assert out2["model"].learning_rate == pytest.approx(3e-4)
    assert out2["model"].num_timesteps == 2048
    meta = json.loads((run / "meta.json").read_text())
    assert meta["segments"][1]["config"] == "config_segment1.yml"
    assert meta["segments"][1]["from_checkpoint"] == str(first)
    assert (run / "config_segment1.yml").is_file()
    # the network or the envs cannot change on resume
    (tmp_path / "bad").mkdir()
    bad = _small_config(tmp_path / "bad", n_envs=4, batch_size=64)
    with pytest.raises(ValueError, match="n_envs"):
        train(bad, resume=run, progress=False)
