"""``hgg reference``: re-solve and cache the LQR benchmark's optimal reference trajectories
(the work and what it prints: :mod:`hgg.experiments.reference`)."""

from __future__ import annotations

import argparse
from pathlib import Path

from hgg.baselines.lqr.reference import MISSIONS, MODELS_DIR

__all__ = ["add_arguments", "run"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``hgg reference``."""
    parser.add_argument(
        "--missions", nargs="+", choices=sorted(MISSIONS), default=list(MISSIONS),
        help="missions to solve (default: all)",
    )
    parser.add_argument("--nodes", type=int, default=100, help="collocation intervals per phase")
    parser.add_argument("--out", type=Path, default=MODELS_DIR, help="cache directory")
    parser.add_argument("--print-level", type=int, default=0, help="IPOPT print level (0-12)")
    parser.add_argument(
        "--no-lqr", action="store_true", help="skip the closed-loop check with the LQR tracker"
    )


def run(args: argparse.Namespace) -> int:
    """Solve, check and cache each requested mission; 0 on success, 1 if IPOPT failed."""
    from hgg.cli import args as checks

    checks.int_range("--nodes", args.nodes, 10, 2000)
    checks.int_range("--print-level", args.print_level, 0, 12)
    checks.output_folder("--out", args.out)
    from hgg.experiments.reference import solve_missions

    return solve_missions(args.missions, args.nodes, args.out, args.print_level,
                          closed_loop=not args.no_lqr)
