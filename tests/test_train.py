"""``hgg train``: smoke run, run folder contents, KL servo, resume, Ctrl-C, rl_zoo3."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from _configs import small_main_config
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.logger import Logger

from callbacks.kl_servo import KLServoCallback, ServoSchedule, _find_servo

ROOT = Path(__file__).resolve().parent.parent
ENV = "hgg/HypersonicGlide-v0"


def _small_config(tmp_path: Path, kl_target: float = 0.001, **changes) -> Path:
    """The main config shrunk to 8 envs x 64 steps (512 steps per rollout)."""
    return small_main_config(tmp_path / "small.yml", [
        "callbacks.episode_stats.EpisodeStatsCallback",
        {"callbacks.kl_servo.KLServoCallback": {"kl_target": kl_target}},
        {"callbacks.evaluation.DeterministicEvalCallback":
            {"eval_freq": 1024, "n_episodes": 4, "seed": 1_000_000, "verbose": 0}},
    ], **changes)


@pytest.fixture(scope="module")
def smoke_run(tmp_path_factory):
    from hgg.learn.train import train

    tmp = tmp_path_factory.mktemp("runs")
    # A constant rate and a KL target far above any update's KL: the servo then raises the
    # clip range and the rate by a known amount after every update (see the servo test).
    cfg = _small_config(tmp, kl_target=1.0, learning_rate=1.0e-3)
    out = train(cfg, seed=3, runs_dir=tmp, progress=False, argv=["hgg", "train", "--config", str(cfg)])
    return out


def test_smoke_run_writes_its_provenance(smoke_run) -> None:
    run = Path(smoke_run["run_dir"])
    assert run.name.startswith("hgg-HypersonicGlide-v0_small_3_")
    assert smoke_run["timesteps"] == 2048
    meta = json.loads((run / "meta.json").read_text())
    assert meta["seed"] == 3 and meta["versions"]["torch"] and meta["segments"][0]["env_seed"] == 3000
    # one package list for a run's meta.json and a results folder's provenance.json
    from hgg.common.provenance import PACKAGES, provenance

    assert set(meta["versions"]) == {"python", *PACKAGES} == set(provenance()["versions"])
    # the code that ran: commit and dirty flag, for the run and for each segment
    assert len(meta["git_commit"]) == 40 and isinstance(meta["git_dirty"], bool)
    assert meta["segments"][0]["git_commit"] == meta["git_commit"]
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
                "episode/peak_heating_w_m2_max", "episode/length_mean", "train/learning_rate",
                "train/clip_range", "train/approx_kl", "eval/success_rate"):
        assert tag in tags, tag


def test_kl_servo_moves_the_learning_rate_sb3_applies(smoke_run) -> None:
    model = smoke_run["model"]
    assert isinstance(model.lr_schedule, ServoSchedule)
    p = model._current_progress_remaining
    # The smoke run has a constant rate 1e-3, clip 0.2 and KL target 1.0, far above any
    # update's KL: after each update but the last (4 updates) the clip range goes x1.5
    # (0.2 -> 0.3 -> 0.45 -> 0.5, its cap) and, being above half the cap, the rate factor too.
    assert model.clip_range(p) == pytest.approx(0.5)
    assert model.lr_schedule(p) == pytest.approx(1e-3 * 1.5**3)
    # the rate SB3 wrote into the optimizer for the last update is the servoed one, not the
    # configured 1e-3 that a run without the servo would keep
    assert model.policy.optimizer.param_groups[0]["lr"] == pytest.approx(1e-3 * 1.5**3)


def test_run_writes_hparams_for_tensorboard(smoke_run) -> None:
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator
    from tensorboard.plugins.hparams import plugin_data_pb2

    ev = next(Path(smoke_run["run_dir"], "tb").rglob("events.out.tfevents.*"))
    acc = EventAccumulator(str(ev))
    acc.Reload()
    content = acc.PluginTagToContent("hparams")
    start = plugin_data_pb2.HParamsPluginData.FromString(content["_hparams_/session_start_info"])
    hp = start.session_start_info.hparams
    assert hp["n_envs"].number_value == 8 and hp["n_steps"].number_value == 64
    assert hp["learning_rate"].number_value == pytest.approx(1e-3)
    assert hp["policy"].string_value == "hgg.learn.policies.FusedLstmPolicy"
    assert hp["callback/KLServoCallback/kl_target"].number_value == 1.0
    assert hp["seed"].number_value == 3 and hp["config"].string_value == "small"
    exp = plugin_data_pb2.HParamsPluginData.FromString(content["_hparams_/experiment"]).experiment
    metrics = {m.name.tag for m in exp.metric_infos}
    for tag in ("hparams/best_success_rate", "hparams/best_miss_mean_m", "hparams/best_miss_max_m",
                "hparams/best_speed_err_mean_mps", "hparams/end_timesteps"):
        assert tag in metrics, tag
        assert tag in acc.Tags()["scalars"], tag  # the value the HParams table shows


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

    from hgg.learn.train import train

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


class _ServoProbe(BaseCallback):
    """Records the servo's factors once the callbacks are set up, before any update."""

    def _on_training_start(self) -> None:
        m = self.model
        self.lr_factor = _find_servo(m.learning_rate, m.lr_schedule).factor
        self.clip_factor = _find_servo(m.clip_range).factor
        self.lr = m.lr_schedule(1.0)
        self.clip = m.clip_range(1.0)

    def _on_step(self) -> bool:
        return True


def test_resume_with_a_config_keeps_the_servo_factors(tmp_path) -> None:
    from sb3_contrib import RecurrentPPO

    from hgg.learn.train import train

    # KL target far above the KL: one servo step after the first update (2 updates in all)
    cfg = _small_config(tmp_path, kl_target=1.0, learning_rate=1.0e-3, n_timesteps=1024,
                        callback=None)
    data = yaml.safe_load(cfg.read_text())
    data[ENV]["callback"] = [{"callbacks.kl_servo.KLServoCallback": {"kl_target": 1.0}}]
    cfg.write_text(yaml.safe_dump(data, sort_keys=False))
    run = Path(train(cfg, seed=6, runs_dir=tmp_path, progress=False)["run_dir"])
    last = sorted((run / "checkpoints").glob("step_*.zip"))[-1]
    saved = RecurrentPPO.load(last, device="cpu")
    lr_f = _find_servo(saved.learning_rate, saved.lr_schedule).factor
    clip_f = _find_servo(saved.clip_range).factor
    assert lr_f == pytest.approx(1.5) and clip_f == pytest.approx(1.5)
    # continue with another rate and clip range, the servo still on
    (tmp_path / "tune").mkdir()
    data[ENV].update(learning_rate=5.0e-4, clip_range=0.1)
    tune = tmp_path / "tune" / "tune.yml"
    tune.write_text(yaml.safe_dump(data, sort_keys=False))
    probe = _ServoProbe()
    train(tune, resume=run, n_timesteps=1536, progress=False, extra_callbacks=[probe])
    assert probe.lr_factor == pytest.approx(lr_f) and probe.clip_factor == pytest.approx(clip_f)
    # the new config's values, scaled by the factors the run had reached
    assert probe.lr == pytest.approx(5e-4 * lr_f) and probe.clip == pytest.approx(0.1 * clip_f)


class _InterruptAt(BaseCallback):
    def __init__(self, at: int) -> None:
        super().__init__()
        self.at = at

    def _on_step(self) -> bool:
        if self.num_timesteps >= self.at:
            raise KeyboardInterrupt
        return True


def test_ctrl_c_saves_a_checkpoint(tmp_path) -> None:
    from hgg.learn.train import train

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
        # 17 envs: the main config's mix hands the last 16 to its harsh draws (ScenarioMix)
        "-params", "n_envs:17", "n_steps:8", "batch_size:68", "n_epochs:1",
    ]
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert res.returncode == 0, res.stderr[-3000:]
    model_zip = next(tmp_path.rglob("hgg-HypersonicGlide-v0.zip"))
    # hgg.load_policy finds rl_zoo3's statistics in <env>_<n>/<env>/vecnormalize.pkl ...
    import pickle

    from hgg.learn.policy_io import PolicyLoadError, load_policy

    stats = model_zip.parent / model_zip.stem / "vecnormalize.pkl"
    ctrl = load_policy(model_zip)
    assert ctrl.stats_path == stats
    with open(stats, "rb") as f:
        assert ctrl.obs_mean.tolist() == pytest.approx(pickle.load(f).obs_rms.mean.tolist())
    # ... and refuses the model, rather than fly it unscaled, when they are gone
    stats.unlink()
    with pytest.raises(PolicyLoadError, match="vecnormalize.pkl"):
        load_policy(model_zip)


def test_resume_with_new_settings_and_chosen_checkpoint(tmp_path) -> None:
    from hgg.learn.train import train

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


def test_run_writes_the_mission_dashboard(smoke_run) -> None:
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator
    from tensorboard.plugins.custom_scalar import layout_pb2, metadata

    from callbacks.dashboard import layout

    files = sorted(Path(smoke_run["run_dir"], "tb").rglob("events.out.tfevents.*"))
    acc = EventAccumulator(str(files[0].parent), size_guidance={"images": 0, "tensors": 0})
    acc.Reload()
    raw = acc.PluginTagToContent(metadata.PLUGIN_NAME)
    lay = layout_pb2.Layout()
    lay.ParseFromString(acc.Tensors(next(iter(raw)))[0].tensor_proto.string_val[0])
    assert [c.title for c in lay.category] == ["Mission", "Optimisation"]
    assert {ch.title for ch in lay.category[0].chart} == set(layout()["Mission"])
    tags = set(acc.Tags()["scalars"])
    # what the margin and limit charts need is logged; the duplicate KL/clip/rate tags are gone
    for tag in ("episode/miss_m_lo", "episode/miss_m_hi", "eval/miss_lo_m", "eval/miss_hi_m",
                "limit/heating_w_m2", "servo/kl_target", "episode/return_std",
                "episode/return_min", "episode/length_max", "train/explained_variance"):
        assert tag in tags, tag
    for dup in ("optim/approx_kl", "servo/kl", "optim/clip_range", "servo/clip_range",
                "optim/learning_rate", "servo/learning_rate"):
        assert dup not in tags, dup
    # a Fig. 6 image at each check (at 1024 and 2048 steps; a test resuming the run adds more)
    assert {1024, 2048} <= {e.step for e in acc.Images("eval/fig6_accuracy")}


def test_same_seed_same_policy_and_checks_do_not_perturb_training(tmp_path: Path) -> None:
    """Two runs of one seed give the same weights, bit for bit; so does a run whose checks
    also fly validation conditions (a check must not move training's random streams)."""
    import torch as th

    from hgg.learn.train import train

    def run(name: str, validation: list[str] | None) -> tuple[dict, list[dict]]:
        d = tmp_path / name
        d.mkdir()
        ev = {"eval_freq": 1024, "n_episodes": 3, "seed": 1_000_000, "verbose": 0}
        if validation:
            ev.update(validation=validation, val_episodes=3)
        cfg = _small_config(d, learning_rate=1.0e-3)
        data = yaml.safe_load(cfg.read_text())
        data[ENV]["callback"][2] = {"callbacks.evaluation.DeterministicEvalCallback": ev}
        cfg.write_text(yaml.safe_dump(data, sort_keys=False))
        out = train(cfg, seed=5, runs_dir=d, progress=False, argv=["hgg", "train"])
        rd = Path(out["run_dir"])
        checks = [{k: v for k, v in e.items() if "wall" not in k and k != "validation"}
                  for e in (json.loads(x) for x in (rd / "evaluations.jsonl").read_text().splitlines())]
        return th.load(rd / "final" / "policy.pt", weights_only=True), checks

    a, ca = run("a", None)
    b, cb = run("b", None)
    c, cc = run("c", ["Val-Range6750", "Val-PV7"])
    for k in a:
        assert th.equal(a[k], b[k]) and th.equal(a[k], c[k]), k
    assert ca == cb == cc


@pytest.fixture
def sigterm_in_the_save(monkeypatch):
    """Send SIGTERM from inside the run's save (as it writes the HParams, before meta.json)."""
    import signal

    import hgg.learn.train as tr

    real = tr.log_hparams

    def log_then_sigterm(*args, **kwargs):
        signal.raise_signal(signal.SIGTERM)
        return real(*args, **kwargs)

    monkeypatch.setattr(tr, "log_hparams", log_then_sigterm)


def test_a_second_stop_while_the_run_saves_does_not_cut_the_save_short(tmp_path,
                                                                       sigterm_in_the_save):
    """A study's Ctrl-C reaches a worker twice: from the terminal, then as the study's SIGTERM.
    The second one, arriving while the run saves, must wait until meta.json is written."""
    from hgg.learn.train import train

    cfg = _small_config(tmp_path, callback=None)
    out = train(cfg, seed=4, runs_dir=tmp_path, progress=False,
                extra_callbacks=[_InterruptAt(700)])
    assert out["interrupted"]
    meta = json.loads((Path(out["run_dir"]) / "meta.json").read_text())
    assert meta["segments"][0]["interrupted"] is True
    assert (Path(out["run_dir"]) / "tb").is_dir()


def test_a_stop_while_a_finished_run_saves_comes_after_its_final_model(tmp_path,
                                                                       sigterm_in_the_save):
    import signal

    from hgg.learn.train import train

    class Stop(Exception):
        pass

    def stop(signum, frame):
        raise Stop

    old = signal.signal(signal.SIGTERM, stop)
    try:
        cfg = _small_config(tmp_path, callback=None, n_timesteps=1024)
        with pytest.raises(Stop):
            train(cfg, seed=4, runs_dir=tmp_path, progress=False)
    finally:
        signal.signal(signal.SIGTERM, old)
    (run,) = [p for p in tmp_path.glob("*/") if (p / "meta.json").is_file()]
    meta = json.loads((run / "meta.json").read_text())
    assert meta["segments"][0]["interrupted"] is False  # finished, and said so
    assert (run / "final_model.zip").is_file()


# -- refused before training -------------------------------------------------------------------
def _with_check(tmp_path: Path, n_timesteps: int, **check) -> Path:
    return small_main_config(tmp_path / "late.yml", [
        {"callbacks.evaluation.DeterministicEvalCallback": {"n_episodes": 2, "verbose": 0,
                                                            **check}}],
        n_timesteps=n_timesteps)


def test_a_config_whose_first_check_comes_after_training_is_refused(tmp_path) -> None:
    from hgg.learn.config import ConfigError
    from hgg.learn.train import train

    # 1000 steps are two rollouts of 512: training ends at 1024, the first check is at 2048
    cfg = _with_check(tmp_path, 1000, eval_freq=2048)
    with pytest.raises(ConfigError, match=r"n_timesteps 1000 is below the first check at 2048 "
                                          r"steps \(DeterministicEvalCallback eval_freq 2048"):
        train(cfg, seed=0, runs_dir=tmp_path / "runs", progress=False)
    assert not (tmp_path / "runs").exists()  # refused before the run folder was made
    # --n-timesteps counts, and so does the callback's default eval_freq (500,000)
    with pytest.raises(ConfigError, match="first check at 500000 steps"):
        train(_with_check(tmp_path, 2048), seed=0, n_timesteps=400_000,
              runs_dir=tmp_path / "runs", progress=False)


def test_a_check_at_the_last_rollout_is_enough(tmp_path) -> None:
    from hgg.learn.build import check_a_best_can_be_kept
    from hgg.learn.config import load_config

    # training runs whole rollouts: 1000 steps end at 1024, where a 1024-step check is due
    check_a_best_can_be_kept(load_config(_with_check(tmp_path, 1000, eval_freq=1024)), 1000, "c")
    check_a_best_can_be_kept(load_config(_small_config(tmp_path, callback=None)), 10, "c")


def test_cli_reports_a_config_that_keeps_no_best_policy(tmp_path, capsys) -> None:
    from hgg.cli import main

    cfg = _with_check(tmp_path, 1000, eval_freq=2048)
    assert main(["train", "--config", str(cfg), "--runs-dir", str(tmp_path / "runs"),
                 "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("hgg train: error: ") and "no best/ policy would be kept" in err
    assert len(err.strip().splitlines()) == 1


@pytest.mark.parametrize("args, words", [
    (["--resume", "nowhere"], "not a run folder"),
    (["--seed", "900"], "seed must be in [0, 900)"),
])
def test_cli_reports_a_bad_run_or_seed_in_one_line(tmp_path, capsys, args, words) -> None:
    from hgg.cli import main

    cfg = _small_config(tmp_path, callback=None)
    argv = ["train", "--runs-dir", str(tmp_path / "runs"), "--no-progress", *args]
    if "--resume" not in args:
        argv += ["--config", str(cfg)]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("hgg train: error: ") and words in err, err


def test_a_resumed_run_without_checkpoints_is_refused(tmp_path) -> None:
    from hgg.learn.run_folder import RunFolderError
    from hgg.learn.train import train

    run = tmp_path / "run"
    run.mkdir()
    (run / "meta.json").write_text(json.dumps({"seed": 0, "n_timesteps": 1024, "segments": []}))
    (run / "config.yml").write_text(_small_config(tmp_path, callback=None).read_text())
    with pytest.raises(FileNotFoundError, match="no checkpoints to resume from") as err:
        train(None, resume=run, progress=False)
    assert isinstance(err.value, RunFolderError)  # a usage error for hgg.cli.main
