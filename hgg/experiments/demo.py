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
    """Entry point of ``hgg demo``."""
    from hgg.cli import args as checks

    checks.int_range("--episodes", args.episodes, 1, 100_000)
    checks.scenario_name("--scenario", args.scenario)
    checks.int_range("--seed", args.seed, 0, 2**63 - 1 - args.episodes)
    if args.policy is not None and not Path(args.policy).exists():
        raise ModelRefusedError(f"{args.policy}: no such policy file or folder")

    import torch as th

    from hgg.evaluation import fly_episodes
    from hgg.learn.policy_io import load_policy
    from hgg.model.episode_summary import summarise_episodes

    th.set_num_threads(1)
    ctrl = load_policy(args.policy)  # a refusal is reported by hgg.cli (exit 3)
    infos = fly_episodes(ctrl, args.episodes, args.scenario, seed=args.seed)
    print(f"{ctrl.name} on {args.scenario}, {len(infos)} episodes (seeds {args.seed}..)")
    print(f"{'ep':>3} {'miss m':>9} {'alt err m':>10} {'speed err m/s':>14} {'time s':>7}  result")
    for k, i in enumerate(infos):
        result = "success" if i["success"] else f"failure ({i['end_reason']})"
        if i["violation"]:
            bad = [c for c, v in i.get("violations", {}).items() if v]
            result += f", constraint exceeded: {', '.join(bad)}"
        print(
            f"{k:>3} {i['miss_m']:>9.1f} {i['alt_err_m']:>10.1f} {i['speed_err_mps']:>14.1f}"
            f" {i['flight_time_s']:>7.0f}  {result}"
        )
    s = summarise_episodes(infos)
    print(
        f"success {s['success_rate']:.0%}, violations {s['violation_rate']:.0%}, "
        f"miss mean {s['miss_mean_m']:.1f} m, max {s['miss_max_m']:.1f} m"
    )
    return 0
