"""Time to accuracy: train from scratch until the deterministic policy reaches 99 % success.

``python -m hgg.experiments.bench_train --config zoo_configs/ppo_lstm_optim.yml --seed 0`` trains with
the config (one process, one torch thread) and every 0.5M env steps flies 500 fresh "Optim"
episodes deterministically (env seeds 5,000,000 and up, never used in training). It stops at
the first check with at least 99 % success and prints, and writes to
``<run>/bench_train.json``, the env steps, training episodes and wall time it took (wall time
with and without the time spent in the checks).
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import yaml

__all__ = ["main", "run"]

EVAL = "callbacks.evaluation.DeterministicEvalCallback"


def run(
    config: str = "zoo_configs/ppo_lstm_optim.yml",
    seed: int = 0,
    target: float = 0.99,
    check_every: int = 500_000,
    n_episodes: int = 500,
    max_timesteps: int | None = None,
    runs_dir: str = "runs",
) -> dict[str, Any]:
    """Train until ``target`` deterministic success; returns the measurement."""
    from callbacks.evaluation import DeterministicEvalCallback
    from hgg.learn.config import DEFAULT_ENV_ID
    from hgg.learn.train import train

    data = yaml.safe_load(Path(config).read_text())
    block = data[DEFAULT_ENV_ID]
    cbs = block.get("callback") or []
    cbs = cbs if isinstance(cbs, list) else [cbs]
    # the benchmark's own check replaces the config's periodic evaluation
    block["callback"] = [c for c in cbs if not (c == EVAL or (isinstance(c, dict) and EVAL in c))]
    if max_timesteps is not None:
        block["n_timesteps"] = int(max_timesteps)
    check = DeterministicEvalCallback(
        eval_freq=check_every, n_episodes=n_episodes, seed=5_000_000,
        stop_at_success=target, verbose=1,
    )
    counter = _EpisodeCounter()
    with tempfile.TemporaryDirectory() as tmp:
        cfg_path = Path(tmp) / f"bench_{Path(config).stem}.yml"
        cfg_path.write_text(yaml.safe_dump(data, sort_keys=False))
        t0 = time.perf_counter()
        out = train(cfg_path, seed=seed, runs_dir=runs_dir, progress=False,
                    argv=sys.argv, extra_callbacks=[check, counter])
        wall = time.perf_counter() - t0
    hit = next((h for h in check.history if h["success_rate"] >= target), None)
    # train_wall_s counts training only; the checks flown up to the hit are added back.
    eval_time = 0.0 if hit is None else sum(
        h["eval_wall_s"] for h in check.history if h["timesteps"] <= hit["timesteps"]
    )
    result = {
        "config": config,
        "seed": seed,
        "target_success": target,
        "reached": hit is not None,
        "timesteps": None if hit is None else hit["timesteps"],
        "wall_s_including_checks": None if hit is None else round(hit["train_wall_s"] + eval_time, 1),
        "wall_s_excluding_checks": None if hit is None else round(hit["train_wall_s"], 1),
        "training_episodes": counter.episodes,
        "checks": [{k: h[k] for k in ("timesteps", "success_rate", "miss_mean_m", "train_wall_s")}
                   for h in check.history],
        "total_wall_s": round(wall, 1),
        "run_dir": out["run_dir"],
    }
    Path(out["run_dir"], "bench_train.json").write_text(json.dumps(result, indent=2) + "\n")
    return result


def _make_counter() -> Any:
    from stable_baselines3.common.callbacks import BaseCallback

    class EpisodeCounter(BaseCallback):
        """Counts training episodes that ended."""

        def __init__(self) -> None:
            super().__init__()
            self.episodes = 0

        def _on_step(self) -> bool:
            self.episodes += int(sum(self.locals.get("dones", ())))
            return True

    return EpisodeCounter()


def _EpisodeCounter() -> Any:  # noqa: N802 (factory keeps the SB3 import lazy)
    return _make_counter()


def main(argv: list[str] | None = None) -> int:
    """Command line of the benchmark."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", default="zoo_configs/ppo_lstm_optim.yml")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--target", type=float, default=0.99)
    ap.add_argument("--check-every", type=int, default=500_000)
    ap.add_argument("--episodes", type=int, default=500)
    ap.add_argument("--max-timesteps", type=int, default=None)
    ap.add_argument("--runs-dir", default="runs")
    a = ap.parse_args(argv)
    r = run(a.config, a.seed, a.target, a.check_every, a.episodes, a.max_timesteps, a.runs_dir)
    if r["reached"]:
        print(
            f"{a.target:.0%} deterministic success after {r['timesteps']:,} env steps "
            f"({r['training_episodes']:,} training episodes), "
            f"{r['wall_s_including_checks']:.0f} s wall ({r['wall_s_excluding_checks']:.0f} s "
            f"without the checks); run {r['run_dir']}"
        )
        return 0
    print(f"target not reached within the run; see {r['run_dir']}")
    return 1


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
