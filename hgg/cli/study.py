"""``hgg study``: train a recipe on several seeds, pick each run's policy honestly, test it.

What a study does: :mod:`hgg.experiments.study`. Here the arguments are checked before any
job starts, SIGTERM (and SIGINT where a background shell ignores it) stops the study as
Ctrl-C does, and the outcomes are raised for :func:`hgg.cli.main` to report: a bad argument
or ``--report`` with nothing finished (exit 2), failed jobs (exit 1, the others written),
a stop (exit 130; running the command again continues it).
"""

from __future__ import annotations

import argparse
import signal
from pathlib import Path
from typing import Any

from hgg.cli import CommandFailed
from hgg.common.errors import UsageError

__all__ = ["ON_INTERRUPT", "add_arguments", "run"]

ON_INTERRUPT = "run the same command again to continue"
"""What :func:`hgg.cli.main` tells the user after a stopped study (a study continues)."""


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Arguments of ``hgg study``."""
    p.add_argument("--config", action="append", required=True,
                   help="training config (repeat for several recipes)")
    p.add_argument("--seeds", default="0,1,2,3,4", help="training seeds: 0,1,2 or 0-4")
    p.add_argument("--episodes", type=int, default=2000, help="test episodes per scenario")
    p.add_argument("--out", required=True, help="study folder (study.csv, README.md)")
    p.add_argument("--runs-dir", default=None, help="where runs go (default OUT/runs)")
    p.add_argument("--jobs", type=int, default=None, help="parallel jobs (default: cores)")
    p.add_argument("--backend", choices=("process", "ray"), default="process")
    p.add_argument("--ray-address", default=None, help="Ray cluster address (backend ray)")
    p.add_argument("--eval-seed", type=int, default=0,
                   help="user seed of the test episodes (default 0, as make eval-all)")
    p.add_argument("--n-timesteps", type=float, default=None, help="override n_timesteps")
    p.add_argument("--chunk-size", type=int, default=None, help="episodes per batched env")
    p.add_argument("--no-progress", action="store_true", help="no progress display")
    p.add_argument("--note", default=None, help="a paragraph for the page (provenance, etc.)")
    p.add_argument("--rows-from", action="append", default=[], metavar="RUNS_DIR",
                   help="another runs folder whose finished jobs are taken, not run again "
                        "(repeatable)")
    p.add_argument("--report", action="store_true",
                   help="train and test nothing: write the page from the finished jobs")


def _checked_seeds(args: argparse.Namespace) -> list[int]:
    """Check every argument before any job starts; returns the seeds.

    Raises:
        UsageError: the first bad argument, or a config that does not load.
    """
    from hgg.experiments.study import parse_seeds
    from hgg.learn.config import ConfigError, load_config

    try:
        seeds = parse_seeds(args.seeds)
        if args.episodes < 1:
            raise ValueError(f"--episodes must be >= 1, got {args.episodes}")
        if args.jobs is not None and args.jobs < 1:
            raise ValueError(f"--jobs must be >= 1, got {args.jobs}")
        if args.eval_seed < 0:
            raise ValueError(f"--eval-seed must be >= 0, got {args.eval_seed}")
        for c in args.config:
            load_config(c)
        stems = [Path(c).stem for c in args.config]
        if len(set(stems)) != len(stems):
            raise ValueError(f"--config: two configs share a file stem ({stems}); rename one")
        out = Path(args.out)
        if out.exists() and not out.is_dir():
            raise ValueError(f"--out {out}: exists and is not a folder")
        for d in args.rows_from:
            if not Path(d).is_dir():
                raise ValueError(f"--rows-from {d}: no such folder")
    except (ConfigError, ValueError, FileNotFoundError) as exc:
        raise UsageError(str(exc)) from exc
    return seeds


def _stop_on_signals() -> None:
    """SIGTERM, and SIGINT where a background shell ignores it, stop the study as Ctrl-C
    does (exit 130: the runs keep a checkpoint and the study continues when run again)."""
    def stop(signum: int, frame: Any) -> None:
        raise KeyboardInterrupt

    signal.signal(signal.SIGTERM, stop)
    if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
        signal.signal(signal.SIGINT, stop)


def run(args: argparse.Namespace) -> int:
    """Run ``hgg study``."""
    from hgg.experiments.study import JobsFailed, NothingToReport, study

    seeds = _checked_seeds(args)
    out = Path(args.out)
    _stop_on_signals()
    try:
        study(args.config, seeds, args.episodes, out, args.runs_dir, args.jobs, args.backend,
              args.eval_seed, None if args.n_timesteps is None else int(args.n_timesteps),
              progress=not args.no_progress, chunk_size=args.chunk_size,
              ray_address=args.ray_address, note=args.note, rows_from=args.rows_from,
              report=args.report)
    except NothingToReport as exc:
        raise UsageError(str(exc)) from exc
    except JobsFailed as exc:
        raise CommandFailed(f"{exc}; the other jobs are in {out / 'study.csv'}") from exc
    print(f"hgg study: wrote {out / 'study.csv'} and {out / 'README.md'}")
    return 0
