"""``hgg train``: train RecurrentPPO from a zoo-style YAML config (:func:`hgg.learn.train.train`).

Errors are raised, not printed: a bad config (:class:`~hgg.learn.config.ConfigError`), a bad
seed (:class:`~hgg.common.errors.UsageError`) or a missing run folder to resume
(:class:`~hgg.learn.run_folder.RunFolderError`) is reported by :func:`hgg.cli.main` as one
line with exit status 2.
"""

from __future__ import annotations

import argparse
import sys

__all__ = ["DEFAULT_CONFIG", "add_arguments", "run"]

DEFAULT_CONFIG = "zoo_configs/ppo_lstm_optim.yml"
"""The recipe of the shipped policy, trained when neither --config nor --resume is given."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``hgg train``."""
    from hgg.learn.run_folder import RUNS_DIR

    parser.add_argument(
        "--config", default=None,
        help=f"zoo-style YAML file (default {DEFAULT_CONFIG}); with --resume: "
        "continue the run with this file's algorithm settings and callbacks",
    )
    parser.add_argument("--seed", type=int, default=0, help="run seed (torch, numpy, env seeds)")
    parser.add_argument("--n-timesteps", type=float, default=None, help="override n_timesteps")
    parser.add_argument("--resume", metavar="RUN", default=None, help="continue the run in folder RUN")
    parser.add_argument(
        "--checkpoint", default=None,
        help="with --resume: continue from this checkpoint .zip of the run (default: newest)",
    )
    parser.add_argument(
        "--init-from", metavar="POLICY", default=None,
        help="start a new run's network and observation statistics from this exported policy "
        "folder (e.g. models/ppo_lstm_optim); its network and observation must be the config's",
    )
    parser.add_argument("--runs-dir", default=str(RUNS_DIR), help="parent folder of run folders")
    parser.add_argument("--env-id", default=None, help="config block to use (default: hgg/HypersonicGlide-v0)")
    parser.add_argument("--threads", type=int, default=1, help="torch CPU threads (default 1)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def run(args: argparse.Namespace) -> int:
    """Entry point of ``hgg train``: 0 when the run finished, 130 when it was stopped."""
    from hgg.learn.train import train

    config = args.config
    if config is None and args.resume is None:
        config = DEFAULT_CONFIG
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
        init_from=args.init_from,
    )
    print(f"run: {out['run_dir']}  steps: {out['timesteps']:,}  wall: {out['wall_s']:.0f} s")
    if out.get("verdict") is not None:
        print(out["verdict"]["line"])
    return 130 if out["interrupted"] else 0
