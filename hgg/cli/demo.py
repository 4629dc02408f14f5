"""``hgg demo``: fly the shipped policy on a few "Optim" episodes and print how they end."""

from __future__ import annotations

import argparse
from pathlib import Path

from hgg.common.errors import ModelRefusedError

__all__ = ["add_arguments", "run"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``hgg demo``."""
    parser.add_argument("--episodes", type=int, default=5, help="number of episodes (default 5)")
    parser.add_argument("--scenario", default="Optim", help="scenario (default Optim)")
    parser.add_argument("--seed", type=int, default=20_000_000, help="seed of the first episode")
    parser.add_argument("--policy", default=None, help="policy folder or .zip (default: shipped)")


def run(args: argparse.Namespace) -> int:
    """Entry point of ``hgg demo``: check the arguments, then :func:`hgg.experiments.demo.demo`."""
    from hgg.cli import args as checks

    checks.int_range("--episodes", args.episodes, 1, 100_000)
    checks.scenario_name("--scenario", args.scenario)
    checks.int_range("--seed", args.seed, 0, 2**63 - 1 - args.episodes)
    if args.policy is not None and not Path(args.policy).exists():
        raise ModelRefusedError(f"{args.policy}: no such policy file or folder")
    from hgg.experiments.demo import demo

    demo(args.policy, args.episodes, args.scenario, args.seed)
    return 0
