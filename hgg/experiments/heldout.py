"""The held-out test of a policy: many fresh "Optim" episodes, summarised as one JSON.

``python -m hgg.experiments.heldout --episodes 2000 --seed 10000000 --out FILE`` writes
``models/ppo_lstm_optim/evaluation_2000.json``. Unlike ``hgg eval`` (seeds from 10^9 up,
:mod:`hgg.evaluation.seeds`, one ``episodes.csv`` row per episode) it flies episodes
seeded ``seed, seed + 1, ...`` as the checks during training do
(:func:`hgg.evaluation.fly_episodes`), so its numbers continue theirs, and reports only
their summary (:func:`hgg.model.episode_summary.summarise_episodes`).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

__all__ = ["add_arguments", "main", "run"]


def add_arguments(ap: argparse.ArgumentParser) -> None:
    """Arguments of the held-out test."""
    ap.add_argument("--policy", default=None, help="policy folder / .zip / run (default: shipped)")
    ap.add_argument("--episodes", type=int, default=2000)
    ap.add_argument("--scenario", default="Optim")
    ap.add_argument("--seed", type=int, default=10_000_000, help="seed of the first episode")
    ap.add_argument("--batch", type=int, default=500, help="episodes flown together")
    ap.add_argument("--out", default=None, help="also write the summary to this JSON file")


def run(a: argparse.Namespace) -> int:
    """Fly the episodes in batches, print the summary (and write it to ``--out``)."""
    import torch as th

    from hgg.evaluation import fly_episodes
    from hgg.learn.policy_io import SHIPPED_MODEL_DIR, load_policy
    from hgg.model.episode_summary import summarise_episodes

    th.set_num_threads(1)
    ctrl = load_policy(a.policy)
    infos: list[dict[str, Any]] = []
    # the numbers recorded in models/ were flown in batches of --batch episodes
    for start in range(0, a.episodes, a.batch):
        n = min(a.batch, a.episodes - start)
        infos += fly_episodes(ctrl, n, a.scenario, seed=a.seed + start)
    summary: dict[str, Any] = {
        "policy": str(a.policy or SHIPPED_MODEL_DIR),
        "scenario": a.scenario,
        "seeds": [a.seed, a.seed + a.episodes - 1],
        "enforce_constraints": False,
        **summarise_episodes(infos),
    }
    text = json.dumps(summary, indent=2)
    print(text)
    if a.out:
        Path(a.out).write_text(text + "\n")
    return 0


def main(argv: list[str] | None = None) -> int:
    """``python -m hgg.experiments.heldout``."""
    ap = argparse.ArgumentParser(description="deterministic evaluation of a trained policy")
    add_arguments(ap)
    return run(ap.parse_args(argv))


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
