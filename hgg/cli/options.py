"""Options shared by the commands that fly the evaluation engine (eval, eval-all, eval-lqr,
sweep): how many episodes, which seed, where they run."""

from __future__ import annotations

import argparse
from typing import Any

from hgg.cli import args as checks
from hgg.evaluation.chunk import DEFAULT_CHUNK
from hgg.evaluation.seeds import MAX_USER_SEED, SCENARIO_SEED_STRIDE

__all__ = ["add_common_arguments", "check_common", "eval_kwargs"]


def add_common_arguments(p: argparse.ArgumentParser, episodes: int) -> None:
    """Add the engine options; ``episodes`` is the command's default episodes per scenario."""
    p.add_argument("--episodes", type=int, default=episodes,
                   help=f"episodes per scenario (1 to {SCENARIO_SEED_STRIDE})")
    p.add_argument("--seed", type=int, default=0,
                   help=f"user seed S, 0 to {MAX_USER_SEED} (see hgg.evaluation)")
    p.add_argument("--workers", type=int, default=1, help="worker processes (1: in-process)")
    p.add_argument("--backend", choices=("process", "ray"), default="process")
    p.add_argument("--ray-address", default=None, help="Ray cluster address (backend ray)")
    p.add_argument("--chunk-size", type=int, default=DEFAULT_CHUNK,
                   help="episodes per batched env")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")


def check_common(args: argparse.Namespace) -> None:
    """Check the options of :func:`add_common_arguments` (UsageError on the first bad one)."""
    checks.int_range("--episodes", args.episodes, 1, SCENARIO_SEED_STRIDE)
    checks.int_range("--seed", args.seed, 0, MAX_USER_SEED)
    checks.int_range("--workers", args.workers, 1)
    checks.int_range("--chunk-size", args.chunk_size, 1)


def eval_kwargs(args: argparse.Namespace) -> dict[str, Any]:
    """The engine options of :func:`add_common_arguments`, as keyword arguments of
    :func:`hgg.evaluation.engine.evaluate`."""
    return {"workers": args.workers, "backend": args.backend, "progress": not args.no_progress,
            "chunk_size": args.chunk_size, "ray_address": args.ray_address}
