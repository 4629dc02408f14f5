"""``hgg demo``: fly the shipped policy on a few "Optim" episodes and print how they end."""

from __future__ import annotations

import argparse

__all__ = ["add_arguments", "run"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``hgg demo``."""
    parser.add_argument("--episodes", type=int, default=5, help="number of episodes (default 5)")
    parser.add_argument("--scenario", default="Optim", help="scenario (default Optim)")
    parser.add_argument("--seed", type=int, default=20_000_000, help="seed of the first episode")
    parser.add_argument("--policy", default=None, help="policy folder or .zip (default: shipped)")


def run(args: argparse.Namespace) -> int:
    """Entry point of ``hgg demo``."""
    import torch as th

    from hgg.policy_io import PolicyLoadError, fly_episodes, load_policy, summarise_episodes

    th.set_num_threads(1)
    try:
        ctrl = load_policy(args.policy)
    except PolicyLoadError as exc:
        print(f"hgg demo: {exc}")
        return 2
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
