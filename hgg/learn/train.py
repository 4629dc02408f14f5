"""``hgg train``: RecurrentPPO on the batched glide env, from a zoo-style YAML config.

Each run gets its own folder ``runs/<env>_<config>_<seed>_<time>/`` holding:

* ``config.yml`` (the settings block used, plus the source file's text), ``command.txt``,
  ``meta.json`` (seed, env seeds, package versions, host, start time, git commit and dirty
  flag, resume history; paths inside the repository are written relative to its root);
* ``tb/`` TensorBoard logs, ``progress.csv`` one row per rollout; at the end of each segment
  the run's recipe settings and its best check's metrics go to TensorBoard's HParams plugin
  (``hparams/*`` tags), so the runs of a study compare side by side in ``make tensorboard``;
* ``checkpoints/step_<n>.zip`` + ``_vecnormalize.pkl`` (model, optimizer state and
  normalisation statistics), ``best/`` and ``best_model.zip`` from the periodic evaluation,
  ``final/`` (exported policy) and ``final_model.zip`` at the end.

``hgg train --resume RUN`` reloads the newest checkpoint of RUN and continues with the same
step counter, optimizer state, schedules (including the KL servo's factors) and normalisation
statistics, logging into the same TensorBoard run. With ``--config C`` the learning rate and
clip range of C replace the run's, and the servo's factors carry over onto them when C also
uses the servo. Ctrl-C saves a checkpoint first.

Seeds: the training envs of a run with seed S use env seeds S*1000 + i (i < n_envs), and a
resumed segment k adds 100 x k, so every training episode comes from a seed below 1,000,000;
evaluation uses 1,000,000 and up, the final tests 10,000,000 and up.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import inspect
import json
import os
import platform
import re
import shlex
import sys
import time
from pathlib import Path
from typing import Any

from hgg.common.interrupts import stop_then_save

__all__ = [
    "add_arguments",
    "best_check_metrics",
    "build_model",
    "make_run_dir",
    "plot_learning_curves",
    "recipe_hparams",
    "run",
    "train",
]

RUNS_DIR = Path("runs")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``hgg train``."""
    parser.add_argument(
        "--config", default=None,
        help="zoo-style YAML file (default zoo_configs/ppo_lstm_optim.yml); with --resume: "
        "continue the run with this file's algorithm settings and callbacks",
    )
    parser.add_argument("--seed", type=int, default=0, help="run seed (torch, numpy, env seeds)")
    parser.add_argument("--n-timesteps", type=float, default=None, help="override n_timesteps")
    parser.add_argument("--resume", metavar="RUN", default=None, help="continue the run in folder RUN")
    parser.add_argument(
        "--checkpoint", default=None,
        help="with --resume: continue from this checkpoint .zip of the run (default: newest)",
    )
    parser.add_argument("--runs-dir", default=str(RUNS_DIR), help="parent folder of run folders")
    parser.add_argument("--env-id", default=None, help="config block to use (default: hgg/HypersonicGlide-v0)")
    parser.add_argument("--threads", type=int, default=1, help="torch CPU threads (default 1)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def _versions() -> dict[str, str]:
    import importlib.metadata as md

    out = {"python": sys.version.split()[0]}
    for pkg in ("hgg", "torch", "stable_baselines3", "sb3_contrib", "gymnasium", "numpy", "numba"):
        try:
            out[pkg] = md.version(pkg.replace("_", "-"))
        except md.PackageNotFoundError:
            out[pkg] = "not installed"
    return out


def make_run_dir(runs_dir: str | Path, env_id: str, config_path: str, seed: int) -> Path:
    """A new run folder ``<runs_dir>/<env>_<config>_<seed>_<YYYYmmdd-HHMMSS>``."""
    env = re.sub(r"[^A-Za-z0-9.-]+", "-", env_id).strip("-")
    stem = Path(config_path).stem
    stamp = _dt.datetime.now().strftime("%Y%m%d-%H%M%S")
    base = Path(runs_dir) / f"{env}_{stem}_{seed}_{stamp}"
    path, k = base, 1
    while path.exists():
        path, k = Path(f"{base}-{k}"), k + 1
    path.mkdir(parents=True)
    return path


def _make_env(cfg: Any, env_seed: int, vecnorm_path: Path | None = None) -> Any:
    from stable_baselines3.common.vec_env import VecNormalize

    from hgg.envs.vec import GlideVecEnv

    env: Any = GlideVecEnv(cfg.n_envs, seed=env_seed, **cfg.env_kwargs)
    if vecnorm_path is not None:
        env = VecNormalize.load(str(vecnorm_path), env)
        env.training = True
    elif cfg.normalize is not None:
        kw = dict(cfg.normalize)
        kw.setdefault("gamma", cfg.algo_kwargs.get("gamma", 0.99))
        env = VecNormalize(env, **kw)
    return env


def _write_config(path: Path, cfg: Any, source: str | Path) -> None:
    """Save the settings block used (loadable) followed by the source file as comments."""
    import yaml

    src_text = Path(source).read_text()
    path.write_text(
        f"# hgg train run config (block used, from {source})\n"
        + yaml.safe_dump({cfg.env_id: cfg.block}, sort_keys=False)
        + "\n# --- source file ---\n"
        + "".join(f"# {line}\n" for line in src_text.splitlines())
    )


def build_model(cfg: Any, env: Any, seed: int, tensorboard_log: str | None) -> Any:
    """A fresh ``RecurrentPPO`` for a checked config."""
    from sb3_contrib import RecurrentPPO

    kwargs = dict(cfg.algo_kwargs)
    kwargs.setdefault("verbose", 0)
    policy_kwargs = dict(cfg.policy_kwargs)
    return RecurrentPPO(
        cfg.policy, env, seed=seed, tensorboard_log=tensorboard_log,
        policy_kwargs=policy_kwargs or None, **kwargs,
    )


def _instantiate_callbacks(cfg: Any, run_dir: Path | None) -> list[Any]:
    out = []
    for _name, cls, kwargs in cfg.callbacks:
        kw = dict(kwargs)
        params = inspect.signature(cls.__init__).parameters
        if run_dir is not None:
            if "save_path" in params and kw.get("save_path") is None:
                kw["save_path"] = str(run_dir)
            if "csv_path" in params and kw.get("csv_path") is None:
                kw["csv_path"] = str(run_dir / "progress.csv")
        out.append(cls(**kw))
    return out


def _write_json(path: Path, obj: Any) -> None:
    """Write JSON whole (temp file + rename): a study reading meta.json never sees half."""
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(json.dumps(obj, indent=2) + "\n")
    os.replace(tmp, path)


def _git() -> dict[str, Any]:
    """``git_commit`` and ``git_dirty`` of the source tree (None each outside a checkout)."""
    from hgg.common.repo import git_state

    state = git_state()
    return {"git_commit": state["commit"], "git_dirty": state["dirty"]}


def _uses_servo(cfg: Any) -> bool:
    from callbacks.kl_servo import KLServoCallback

    return any(isinstance(cls, type) and issubclass(cls, KLServoCallback)
               for _name, cls, _kw in cfg.callbacks)


def _apply_schedules(model: Any, schedules: dict[str, Any], keep_servo: bool) -> None:
    """Set a loaded model's learning rate and clip range to a new config's values.

    ``RecurrentPPO.load(..., learning_rate=x)`` would overwrite the saved servo schedules
    with plain values, and the servo callback would then start again from factor 1. Here the
    new value becomes the base of a :class:`~callbacks.kl_servo.ServoSchedule` that keeps the
    saved factor, when ``keep_servo`` (the new config runs the servo too).
    """
    from stable_baselines3.common.utils import FloatSchedule

    from callbacks.kl_servo import ServoSchedule, _find_servo

    if "learning_rate" in schedules:
        new = schedules["learning_rate"]
        old = _find_servo(model.learning_rate, model.lr_schedule) if keep_servo else None
        model.learning_rate = new if old is None else ServoSchedule(FloatSchedule(new), old.factor)
        model._setup_lr_schedule()
    if "clip_range" in schedules:
        new = schedules["clip_range"]
        old = _find_servo(model.clip_range) if keep_servo else None
        model.clip_range = FloatSchedule(
            new if old is None else ServoSchedule(FloatSchedule(new), old.factor)
        )


def _flatten(prefix: str, value: Any, out: dict[str, Any]) -> None:
    """Nested settings as ``a/b/c`` keys with bool, int, float or str values."""
    if isinstance(value, dict):
        for k, v in value.items():
            _flatten(f"{prefix}/{k}" if prefix else str(k), v, out)
    elif isinstance(value, bool | int | float | str):
        out[prefix] = value
    elif isinstance(value, list) and all(isinstance(v, bool | int | float | str) for v in value):
        out[prefix] = str(value)
    elif value is None:
        out[prefix] = "None"
    elif isinstance(value, list):  # e.g. the callback list: names, then each one's settings
        names = []
        for item in value:
            if isinstance(item, dict):
                for name, kw in item.items():
                    short = str(name).rsplit(".", 1)[-1]
                    names.append(short)
                    _flatten(f"{prefix}/{short}", kw, out)
            else:
                names.append(str(item).rsplit(".", 1)[-1])
        out[prefix] = ",".join(names)
    else:
        out[prefix] = str(value)


def recipe_hparams(cfg: Any, seed: int, n_timesteps: int, config_path: str) -> dict[str, Any]:
    """A run's recipe as flat HParams: the config block's settings, seed and step budget.

    Args:
        cfg: the checked config (its raw ``block`` is flattened: ``n_envs``, ``n_steps``,
            ``learning_rate``, ``ent_coef``, ``policy``, ``policy_kwargs/lstm_hidden_size``,
            ``callback/KLServoCallback/kl_target``, ...).
        seed: run seed.
        n_timesteps: the step budget of the run.
        config_path: the config file (its stem names the recipe).
    """
    out: dict[str, Any] = {"config": Path(config_path).stem, "seed": int(seed)}
    _flatten("", dict(cfg.block), out)
    out["n_timesteps"] = int(n_timesteps)
    return out


def best_check_metrics(run_dir: Path) -> dict[str, float]:
    """Metrics of a run's best deterministic check (from ``evaluations.jsonl``), as
    ``hparams/*`` tags; empty when the run has no check.

    The best check is the last one marked ``best`` (selection by
    :class:`callbacks.evaluation.DeterministicEvalCallback`'s rule, over all segments).
    """
    from hgg.common.io_utils import read_jsonl

    best = None
    for e in read_jsonl(run_dir / "evaluations.jsonl"):
        if e.get("best"):
            best = e
    if best is None:
        return {}
    out = {}
    for k in ("success_rate", "violation_rate", "miss_mean_m", "miss_max_m",
              "speed_err_mean_mps", "timesteps", "train_wall_s"):
        if isinstance(best.get(k), int | float):
            out[f"hparams/best_{k}"] = float(best[k])
    for name, v in (best.get("validation") or {}).items():
        if isinstance(v, dict) and isinstance(v.get("success_rate"), int | float):
            out[f"hparams/best_val/{name}/success_rate"] = float(v["success_rate"])
    return out


def _log_hparams(model: Any, hparams: dict[str, Any], run_dir: Path, wall_s: float) -> None:
    """Write the recipe and the best check's metrics to the run's TensorBoard HParams tab.

    SB3's TensorBoard writer turns an ``HParam`` into the plugin's summaries; the metric
    values themselves are ordinary scalars under the same tags.
    """
    from stable_baselines3.common.logger import HParam

    metrics = best_check_metrics(run_dir)
    metrics["hparams/end_timesteps"] = float(model.num_timesteps)
    metrics["hparams/segment_wall_s"] = float(wall_s)
    only_tb = ("stdout", "log", "json", "csv")
    logger = model.logger
    for tag, value in metrics.items():
        logger.record(tag, value, exclude=only_tb)
    logger.record("hparams", HParam(hparams, metrics), exclude=only_tb)
    logger.dump(model.num_timesteps)


def _latest_checkpoint(run_dir: Path) -> Path:
    zips = sorted((run_dir / "checkpoints").glob("*.zip"), key=lambda p: p.stat().st_mtime)
    if not zips:
        raise FileNotFoundError(f"{run_dir}: no checkpoints to resume from")
    return zips[-1]


def train(
    config: str | Path | None,
    seed: int = 0,
    n_timesteps: int | None = None,
    resume: str | Path | None = None,
    runs_dir: str | Path = RUNS_DIR,
    env_id: str | None = None,
    progress: bool = True,
    threads: int = 1,
    argv: list[str] | None = None,
    checkpoint_freq: int | None = None,
    extra_callbacks: list[Any] | None = None,
    checkpoint: str | Path | None = None,
) -> dict[str, Any]:
    """Train (or resume) one run; returns a small summary (run dir, steps, wall time).

    Args:
        config: the YAML config; on resume, None keeps the run's settings and a file continues
            the run with its algorithm settings and callbacks (network and envs must match).
        seed: run seed (ignored on resume).
        n_timesteps: total env steps (overrides the config's ``n_timesteps``).
        resume: run folder to continue.
        runs_dir: where new run folders go.
        env_id: config block to use.
        progress: show a progress bar.
        threads: torch threads.
        argv: the command line to record.
        checkpoint_freq: env steps between checkpoints (default: max(n_timesteps/20, 10 x
            rollout), at least one rollout).
        extra_callbacks: more SB3 callbacks to run (after the configured ones).
        checkpoint: on resume, the checkpoint to continue from (default: the newest one);
            e.g. ``best_model.zip`` to branch from the best evaluated policy.
    """
    import torch as th
    from sb3_contrib import RecurrentPPO
    from stable_baselines3.common.callbacks import CallbackList

    import hgg  # noqa: F401  (registers the env id)
    from callbacks.checkpoint import RunCheckpointCallback
    from callbacks.progress import ProgressCallback
    from hgg.learn.config import DEFAULT_ENV_ID, load_config
    from hgg.learn.policy_io import export_policy

    th.set_num_threads(max(1, int(threads)))
    argv = list(sys.argv if argv is None else argv)
    env_id = env_id or DEFAULT_ENV_ID

    if resume is not None:
        run_dir = Path(resume)
        meta_path = run_dir / "meta.json"
        if not meta_path.is_file():
            raise FileNotFoundError(f"{run_dir}: not a run folder (no meta.json)")
        meta = json.loads(meta_path.read_text())
        run_cfg = run_dir / meta.get("config_file", "config.yml")
        cfg = load_config(run_cfg, env_id=meta.get("env_id", env_id))
        seed = int(meta["seed"])
        ckpt = Path(checkpoint) if checkpoint is not None else _latest_checkpoint(run_dir)
        if not ckpt.is_file():
            raise FileNotFoundError(f"{ckpt}: no such checkpoint")
        segment = len(meta.get("segments", []))
        load_kwargs: dict[str, Any] = {}
        schedules: dict[str, Any] = {}
        if config is not None:
            # Continue with changed settings (e.g. a fine-tuning phase): the network, envs
            # and rollout size must stay; algorithm settings and callbacks come from the
            # new file, which is saved with the run.
            new = load_config(config, env_id=cfg.env_id)
            for key in ("n_envs", "policy_name", "policy_kwargs", "normalize", "env_kwargs"):
                if getattr(new, key) != getattr(cfg, key):
                    raise ValueError(f"{config}: key {key} differs from the run's; cannot resume")
            if new.algo_kwargs.get("n_steps") != cfg.algo_kwargs.get("n_steps"):
                raise ValueError(f"{config}: key n_steps differs from the run's; cannot resume")
            load_kwargs = {k: v for k, v in new.algo_kwargs.items() if k not in ("n_steps", "device")}
            # Set after loading, so the servo's saved factors are kept (_apply_schedules).
            schedules = {k: load_kwargs.pop(k) for k in ("learning_rate", "clip_range")
                         if k in load_kwargs}
            name = f"config_segment{segment}.yml"
            _write_config(run_dir / name, new, config)
            meta["config_file"] = name
            cfg = new
        vn_path = Path(str(ckpt.with_suffix("")) + "_vecnormalize.pkl")
        env_seed = seed * 1000 + 100 * segment
        env = _make_env(cfg, env_seed, vn_path if vn_path.is_file() else None)
        model = RecurrentPPO.load(ckpt, env=env, device="cpu", **load_kwargs)
        if schedules:
            _apply_schedules(model, schedules, keep_servo=_uses_servo(cfg))
        model.set_random_seed(seed + segment)
        config_path = str(config if config is not None else meta.get("config_source", run_cfg))
        total = int(n_timesteps) if n_timesteps is not None else int(meta["n_timesteps"])
    else:
        if config is None:
            raise ValueError("a config file is needed to start a run")
        cfg = load_config(config, env_id=env_id)
        if seed < 0 or seed >= 900:
            raise ValueError("seed must be in [0, 900) (training env seeds stay below 1,000,000)")
        total = int(n_timesteps) if n_timesteps is not None else cfg.n_timesteps
        run_dir = make_run_dir(runs_dir, cfg.env_id, str(config), seed)
        _write_config(run_dir / "config.yml", cfg, config)
        segment, env_seed = 0, seed * 1000
        from hgg.common.repo import repo_relative

        config_path = str(config)
        meta = {
            "env_id": cfg.env_id,
            "config_source": repo_relative(config),
            "seed": seed,
            "n_timesteps": total,
            "created": _dt.datetime.now().isoformat(timespec="seconds"),
            "host": platform.node(),
            "machine": f"{platform.machine()} {platform.processor()}".strip(),
            "versions": _versions(),
            "torch_threads": threads,
            **_git(),
            "segments": [],
        }
        env = _make_env(cfg, env_seed)
        model = build_model(cfg, env, seed, str(run_dir / "tb"))

    meta.setdefault("segments", []).append(
        {
            "segment": segment,
            "command": shlex.join(argv),
            "started": _dt.datetime.now().isoformat(timespec="seconds"),
            "env_seed": env_seed,
            "config": meta.get("config_file", "config.yml"),
            "start_timesteps": int(model.num_timesteps),
            "from_checkpoint": None if resume is None else str(ckpt),
            # a resumed segment may run other code than the first: each records its own
            **_git(),
        }
    )
    with open(run_dir / "command.txt", "a") as f:
        f.write(shlex.join(argv) + "\n")
    _write_json(run_dir / "meta.json", meta)

    rollout = cfg.n_envs * int(cfg.algo_kwargs.get("n_steps", 128))
    freq = checkpoint_freq or max(total // 20, 10 * rollout)
    ckpt_cb = RunCheckpointCallback(save_freq=max(freq, rollout), save_path=str(run_dir / "checkpoints"))
    cbs = _instantiate_callbacks(cfg, run_dir) + list(extra_callbacks or [])
    from callbacks.dashboard import DashboardCallback

    # After the others, so it sees each check once done (its Fig. 6 image, miss margins).
    cbs += [DashboardCallback(list(cbs)), ckpt_cb]
    if progress:
        cbs.append(ProgressCallback(total_timesteps=-(-total // rollout) * rollout))
    remaining = max(0, total - int(model.num_timesteps))
    t0 = time.perf_counter()
    interrupted = False
    # Ctrl-C or SIGTERM (e.g. `kill`, or a study stopping its workers) stops the learning; a
    # second one, while the run saves its checkpoint and meta.json, waits until they are saved.
    with stop_then_save() as stops:
        try:
            model.learn(
                remaining,
                callback=CallbackList(cbs),
                tb_log_name="RecurrentPPO",
                reset_num_timesteps=resume is None,
                progress_bar=False,
            )
        except KeyboardInterrupt:
            interrupted = True
        stops.saving(stopped=interrupted)
        if interrupted:
            print("\ninterrupted: saving a checkpoint", file=sys.stderr)
        wall = time.perf_counter() - t0
        last = ckpt_cb.save_now()
        vn = model.get_vec_normalize_env()
        if not interrupted:
            model.save(run_dir / "final_model.zip")
            if vn is not None:
                vn.save(str(run_dir / "final_model_vecnormalize.pkl"))
            export_policy(model, vn, run_dir / "final")
        try:
            _log_hparams(model, recipe_hparams(cfg, seed, total, config_path), run_dir, wall)
        except Exception as exc:  # a TensorBoard problem must not cost the run its meta.json
            print(f"hgg train: HParams not written: {exc}", file=sys.stderr)
        seg = meta["segments"][-1]
        seg.update(
            ended=_dt.datetime.now().isoformat(timespec="seconds"),
            end_timesteps=int(model.num_timesteps),
            wall_s=round(wall, 1),
            interrupted=interrupted,
            last_checkpoint=str(last),
        )
        _write_json(run_dir / "meta.json", meta)
        env.close()
    return {
        "run_dir": str(run_dir),
        "timesteps": int(model.num_timesteps),
        "wall_s": wall,
        "interrupted": interrupted,
        "model": model,
    }


def run(args: argparse.Namespace) -> int:
    """Entry point of ``hgg train``."""
    from hgg.learn.config import ConfigError

    try:
        config = args.config
        if config is None and args.resume is None:
            config = "zoo_configs/ppo_lstm_optim.yml"
        out = train(
            config,
            seed=args.seed,
            n_timesteps=None if args.n_timesteps is None else int(args.n_timesteps),
            resume=args.resume,
            runs_dir=args.runs_dir,
            env_id=args.env_id,
            progress=not args.no_progress,
            threads=args.threads,
            argv=["hgg", "train", *sys.argv[2:]] if sys.argv[1:2] == ["train"] else None,
            checkpoint=args.checkpoint,
        )
    except (ConfigError, FileNotFoundError, ValueError) as exc:
        print(f"hgg train: {exc}", file=sys.stderr)
        return 2
    print(f"run: {out['run_dir']}  steps: {out['timesteps']:,}  wall: {out['wall_s']:.0f} s")
    return 130 if out["interrupted"] else 0


def plot_learning_curves(
    run_dir: str | Path, out_png: str | Path, mark_timesteps: int | None = None
) -> Path:
    """Reward and terminal miss per rollout of a run, as the paper's Figs. 4 and 5.

    Reads ``progress.csv`` (training episodes, stochastic policy) and, when present,
    ``evaluations.jsonl`` (deterministic checks); marks where each resumed segment began.

    Args:
        run_dir: the run folder.
        out_png: image to write.
        mark_timesteps: draw a marker line at this step count (e.g. the shipped policy).
    """
    import csv

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from hgg.common.io_utils import read_jsonl

    run = Path(run_dir)
    rows = list(csv.DictReader(open(run / "progress.csv")))

    def split(items: list[dict], clock: str) -> list[list[dict]]:
        """Cut a log into its resumed segments (each segment's clock restarts)."""
        parts: list[list[dict]] = []
        last = float("inf")
        for it in items:
            t = float(it[clock])
            if t < last and (not parts or parts[-1]):
                parts.append([])
            parts[-1].append(it)
            last = t
        return parts

    def num(v: Any) -> float:
        try:
            return float(v)
        except (TypeError, ValueError):
            return float("nan")

    segs = split(rows, "wall_s")
    meta_file = run / "meta.json"
    seg_meta = json.loads(meta_file.read_text()).get("segments", []) if meta_file.is_file() else []
    ev_file = run / "evaluations.jsonl"
    evs = read_jsonl(ev_file)
    ev_segs = split(evs, "train_wall_s") if evs else []

    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(7.5, 6.5), sharex=True)
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for k, seg in enumerate(segs):
        x = np.array([num(r["timesteps"]) for r in seg]) / 1e6
        label = f"segment {k}"
        if k < len(seg_meta) and seg_meta[k].get("config"):
            label += f" ({seg_meta[k]['config']})"
        col = colors[k % len(colors)]
        ax1.plot(x, [num(r["return_mean"]) for r in seg], lw=1, color=col, label=label)
        ax2.semilogy(x, [num(r["miss_m_mean"]) for r in seg], lw=1, color=col)
        ax2.semilogy(x, [num(r["miss_m_median"]) for r in seg], lw=0.8, ls="--", color=col)
        if k < len(ev_segs):
            ev = ev_segs[k]
            ax2.semilogy([e["timesteps"] / 1e6 for e in ev], [e["miss_mean_m"] for e in ev], "o",
                         ms=3.5, color=col)
    ax1.set_ylabel("mean episode return")
    ax1.set_title("Training rollouts, Optim scenario")
    ax1.legend(fontsize=7)
    ax2.plot([], [], "k-", lw=1, label="mean miss, training rollout")
    ax2.plot([], [], "k--", lw=0.8, label="median miss, training rollout")
    ax2.plot([], [], "ko", ms=3.5, label="mean miss, deterministic check (500 episodes)")
    if mark_timesteps is not None:
        for ax in (ax1, ax2):
            ax.axvline(mark_timesteps / 1e6, color="k", lw=0.8, ls="-.")
        ax2.plot([], [], "k-.", lw=0.8, label=f"policy kept ({mark_timesteps / 1e6:.2f}M steps)")
    ax2.axhline(1000, color="k", lw=0.6, ls=":")
    ax2.set_ylabel("terminal miss (m)")
    ax2.set_xlabel("env steps (millions)")
    ax2.legend(fontsize=8)
    for ax in (ax1, ax2):
        ax.grid(alpha=0.3)
    fig.tight_layout()
    out = Path(out_png)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out
