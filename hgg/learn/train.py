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

When a segment finishes, the run compares its kept check with the paper's Optim bar
(:mod:`hgg.learn.verdict`): the verdict goes into ``meta.json`` (``verdict``) and is the last
line ``hgg train`` prints, naming each figure that misses and by how much.

``hgg train --resume RUN`` reloads the newest checkpoint of RUN and continues with the same
step counter, optimizer state, schedules (including the KL servo's factors) and normalisation
statistics, logging into the same TensorBoard run. With ``--config C`` the learning rate and
clip range of C replace the run's, and the servo's factors carry over onto them when C also
uses the servo. Ctrl-C saves a checkpoint first.

A config whose periodic checks would all come after the end of training is refused before
anything runs (:func:`hgg.learn.build.check_a_best_can_be_kept`): it could keep no ``best/``.

Seeds: the training envs of a run with seed S use env seeds S*1000 + i (i < n_envs), and a
resumed segment k adds 100 x k, so every training episode comes from a seed below 1,000,000;
evaluation uses 1,000,000 and up, the final tests 10,000,000 and up.

This module is the order of things; each step lives with its job: the run folder and
``meta.json`` in :mod:`hgg.learn.run_folder`, envs, model and callbacks in
:mod:`hgg.learn.build`, the HParams in :mod:`hgg.learn.hparams`, the learning-curve figure in
:mod:`hgg.learn.curves`, the command line in :mod:`hgg.cli.train`.
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from hgg.common.errors import UsageError
from hgg.common.interrupts import stop_then_save
from hgg.learn.build import (
    apply_schedules,
    build_model,
    check_a_best_can_be_kept,
    continued_settings,
    dashboard_for,
    instantiate_callbacks,
    make_env,
    rollout_size,
    uses_servo,
)
from hgg.learn.curves import plot_learning_curves
from hgg.learn.hparams import best_check_metrics, log_hparams, recipe_hparams
from hgg.learn.run_folder import (
    RUNS_DIR,
    RunFolderError,
    begin_segment,
    end_segment,
    latest_checkpoint,
    make_run_dir,
    new_meta,
    read_meta,
    write_config,
    write_meta,
)
from hgg.learn.verdict import kept_check, verdict

__all__ = [
    "RUNS_DIR",
    "best_check_metrics",
    "build_model",
    "make_run_dir",
    "plot_learning_curves",
    "recipe_hparams",
    "train",
]


@dataclass
class _Segment:
    """What one segment of a run trains: the run's folder and record, config, envs, model."""

    run_dir: Path
    meta: dict[str, Any]
    cfg: Any
    seed: int
    index: int  # 0 for a new run, k for its k-th resume
    # from_checkpoint (below): the checkpoint a resumed segment starts from; None: a new run
    env_seed: int
    total: int  # the run's step budget
    config_path: str  # the config file the recipe is named after
    env: Any
    model: Any
    from_checkpoint: Path | None = None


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
    init_from: str | Path | None = None,
) -> dict[str, Any]:
    """Train (or resume) one run; returns a small summary (run dir, steps, wall time).

    A segment is set up (a new run, or a run taken up from a checkpoint), recorded in the
    run's ``meta.json``, trained with its callbacks, and saved, whether it finished or was
    stopped.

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
        init_from: for a new run, an exported policy folder whose weights and observation
            statistics the network starts from (:mod:`hgg.learn.warm_start`; recorded in
            ``meta.json`` as ``init_from``).

    Raises:
        ConfigError: the config cannot be used (or cannot continue the run, or would keep no
            ``best/`` policy).
        UsageError: no config for a new run, a seed outside [0, 900), or ``init_from``
            with ``resume``.
        RunFolderError: the run or checkpoint to resume from is missing.
    """
    import torch as th

    import hgg  # noqa: F401  (registers the env id)
    from hgg.learn.config import DEFAULT_ENV_ID

    th.set_num_threads(max(1, int(threads)))
    argv = list(sys.argv if argv is None else argv)
    env_id = env_id or DEFAULT_ENV_ID
    if resume is None:
        seg = _start(config, seed, n_timesteps, runs_dir, env_id, threads, init_from)
    elif init_from is not None:
        raise UsageError("--init-from starts a new run; a resumed run continues its own network")
    else:
        seg = _take_up(Path(resume), config, n_timesteps, env_id, checkpoint)
    begin_segment(seg.run_dir, seg.meta, seg.index, argv, seg.env_seed,
                  seg.model.num_timesteps, seg.from_checkpoint)
    ckpt_cb, callbacks = _callbacks(seg, checkpoint_freq, extra_callbacks, progress)
    interrupted, wall = _learn_and_save(seg, callbacks, ckpt_cb)
    judged = None if interrupted else _judge(seg)
    return {
        "run_dir": str(seg.run_dir),
        "timesteps": int(seg.model.num_timesteps),
        "wall_s": wall,
        "interrupted": interrupted,
        "model": seg.model,
        "verdict": judged,
    }


def _judge(seg: _Segment) -> dict[str, Any]:
    """The kept policy against the Optim bar (:mod:`hgg.learn.verdict`), also in meta.json;
    a run whose checks fly another scenario is reported without that bar."""
    judged = verdict(kept_check(seg.run_dir), seg.cfg.env_kwargs.get("scenario", "Optim"))
    seg.meta["verdict"] = judged
    write_meta(seg.run_dir, seg.meta)
    return judged


def _start(config: str | Path | None, seed: int, n_timesteps: int | None,
           runs_dir: str | Path, env_id: str, threads: int,
           init_from: str | Path | None = None) -> _Segment:
    """A new run: check the config, make the run folder, build envs and model (from an
    exported policy with ``init_from``, checked before the run folder is made)."""
    from hgg.learn.config import load_config

    if config is None:
        raise UsageError("a config file is needed to start a run")
    cfg = load_config(config, env_id=env_id)
    if seed < 0 or seed >= 900:
        raise UsageError("seed must be in [0, 900) (training env seeds stay below 1,000,000)")
    total = int(n_timesteps) if n_timesteps is not None else cfg.n_timesteps
    check_a_best_can_be_kept(cfg, total, config)
    env_seed = seed * 1000
    env = make_env(cfg, env_seed)
    start = None
    if init_from is not None:  # checked before a run folder exists
        from hgg.learn.warm_start import read_warm_start

        start = read_warm_start(cfg, env.get_attr("scenario")[0], init_from)
    run_dir = make_run_dir(runs_dir, cfg.env_id, str(config), seed)
    write_config(run_dir / "config.yml", cfg, config)
    meta = new_meta(cfg, config, seed, total, threads)
    model = build_model(cfg, env, seed, str(run_dir / "tb"))
    if start is not None:
        start.apply(model)
        meta["init_from"] = start.record
    return _Segment(run_dir, meta, cfg, seed, 0, env_seed, total, str(config), env, model)


def _take_up(run_dir: Path, config: str | Path | None, n_timesteps: int | None,
             env_id: str, checkpoint: str | Path | None) -> _Segment:
    """A resumed run: its settings (or a new config's), envs and model from a checkpoint.

    The run's own config is read to know its settings; a new ``config`` replaces its
    algorithm settings and callbacks (checked against the run's, saved with the run).
    """
    from sb3_contrib import RecurrentPPO

    from hgg.learn.config import load_config

    meta = read_meta(run_dir)
    run_cfg = run_dir / meta.get("config_file", "config.yml")
    cfg = load_config(run_cfg, env_id=meta.get("env_id", env_id))
    seed = int(meta["seed"])
    ckpt = Path(checkpoint) if checkpoint is not None else latest_checkpoint(run_dir)
    if not ckpt.is_file():
        raise RunFolderError(f"{ckpt}: no such checkpoint")
    index = len(meta.get("segments", []))
    load_kwargs: dict[str, Any] = {}
    schedules: dict[str, Any] = {}
    if config is not None:
        new = load_config(config, env_id=cfg.env_id)
        load_kwargs, schedules = continued_settings(cfg, new, config)
        name = f"config_segment{index}.yml"
        write_config(run_dir / name, new, config)
        meta["config_file"] = name
        cfg = new
    vn_path = Path(str(ckpt.with_suffix("")) + "_vecnormalize.pkl")
    env_seed = seed * 1000 + 100 * index
    env = make_env(cfg, env_seed, vn_path if vn_path.is_file() else None)
    model = RecurrentPPO.load(ckpt, env=env, device="cpu", **load_kwargs)
    if schedules:  # after loading, so that the servo's saved factors are kept
        apply_schedules(model, schedules, keep_servo=uses_servo(cfg))
    model.set_random_seed(seed + index)
    config_path = str(config if config is not None else meta.get("config_source", run_cfg))
    total = int(n_timesteps) if n_timesteps is not None else int(meta["n_timesteps"])
    return _Segment(run_dir, meta, cfg, seed, index, env_seed, total, config_path, env, model,
                    from_checkpoint=ckpt)


def _callbacks(seg: _Segment, checkpoint_freq: int | None, extra: list[Any] | None,
               progress: bool) -> tuple[Any, list[Any]]:
    """The segment's checkpoint callback, and all its callbacks in the order they run."""
    from callbacks.checkpoint import RunCheckpointCallback
    from callbacks.progress import ProgressCallback

    rollout = rollout_size(seg.cfg)
    freq = checkpoint_freq or max(seg.total // 20, 10 * rollout)
    ckpt_cb = RunCheckpointCallback(save_freq=max(freq, rollout),
                                    save_path=str(seg.run_dir / "checkpoints"))
    cbs = instantiate_callbacks(seg.cfg, seg.run_dir) + list(extra or [])
    # After the others, so it logs each check once done (its Fig. 6 image, miss margins).
    cbs += [dashboard_for(cbs), ckpt_cb]
    if progress:
        cbs.append(ProgressCallback(total_timesteps=-(-seg.total // rollout) * rollout))
    return ckpt_cb, cbs


def _learn_and_save(seg: _Segment, callbacks: list[Any], ckpt_cb: Any) -> tuple[bool, float]:
    """Train the segment to the run's budget, then save it; returns (interrupted, wall [s]).

    Ctrl-C or SIGTERM (e.g. ``kill``, or a study stopping its workers) stops the learning; a
    second one, while the run saves its checkpoint and meta.json, waits until they are saved.
    """
    from stable_baselines3.common.callbacks import CallbackList

    model = seg.model
    remaining = max(0, seg.total - int(model.num_timesteps))
    t0 = time.perf_counter()
    interrupted = False
    with stop_then_save() as stops:
        try:
            model.learn(
                remaining,
                callback=CallbackList(callbacks),
                tb_log_name="RecurrentPPO",
                reset_num_timesteps=seg.from_checkpoint is None,
                progress_bar=False,
            )
        except KeyboardInterrupt:
            interrupted = True
        stops.saving(stopped=interrupted)
        if interrupted:
            print("\ninterrupted: saving a checkpoint", file=sys.stderr)
        wall = time.perf_counter() - t0
        _save(seg, ckpt_cb, interrupted, wall)
    return interrupted, wall


def _save(seg: _Segment, ckpt_cb: Any, interrupted: bool, wall: float) -> None:
    """A checkpoint always; ``final/`` and ``final_model.zip`` when the segment finished;
    then the HParams and the segment's end in ``meta.json``."""
    from hgg.learn.policy_io import export_policy

    model, run_dir = seg.model, seg.run_dir
    last = ckpt_cb.save_now()
    vn = model.get_vec_normalize_env()
    if not interrupted:
        model.save(run_dir / "final_model.zip")
        if vn is not None:
            vn.save(str(run_dir / "final_model_vecnormalize.pkl"))
        export_policy(model, vn, run_dir / "final")
    try:
        log_hparams(model, recipe_hparams(seg.cfg, seg.seed, seg.total, seg.config_path),
                    run_dir, wall)
    except Exception as exc:  # a TensorBoard problem must not cost the run its meta.json
        print(f"hgg train: HParams not written: {exc}", file=sys.stderr)
    end_segment(run_dir, seg.meta, model.num_timesteps, wall, interrupted, last)
    seg.env.close()
