"""The demo: fly a policy on a few episodes and print how each ends (``hgg demo``,
:mod:`hgg.cli.demo`)."""

from __future__ import annotations

__all__ = ["demo"]


def demo(policy: str | None, episodes: int, scenario: str, seed: int) -> None:
    """Fly ``episodes`` episodes of ``scenario`` and print one line per episode and a summary.

    Args:
        policy: policy folder or ``.zip``; None flies the shipped policy.
        episodes: number of episodes.
        scenario: scenario name.
        seed: reset seed of the first episode (the others follow it).

    Raises:
        PolicyLoadError: the policy cannot be loaded (``hgg.cli`` reports it, exit 3).
    """
    import torch as th

    from hgg.evaluation import fly_episodes
    from hgg.learn.policy_io import load_policy
    from hgg.model.episode_summary import summarise_episodes

    th.set_num_threads(1)
    ctrl = load_policy(policy)  # a refusal is reported by hgg.cli (exit 3)
    infos = fly_episodes(ctrl, episodes, scenario, seed=seed)
    print(f"{ctrl.name} on {scenario}, {len(infos)} episodes (seeds {seed}..)")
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
