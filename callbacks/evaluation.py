"""Periodic deterministic evaluation on fresh episodes; keeps the best policy of a run."""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

from stable_baselines3.common.callbacks import BaseCallback

from callbacks._every import Every

__all__ = ["DeterministicEvalCallback"]


class DeterministicEvalCallback(BaseCallback):
    """Every ``eval_freq`` env steps, fly ``n_episodes`` fresh episodes deterministically.

    The episodes use env seeds ``seed, seed + 1, ...`` (default 1,000,000 and up), which
    training never uses (training seeds stay below 1,000,000). The same episodes are flown at
    every evaluation, so successive results compare policies, not luck. Results go to
    TensorBoard under ``eval/`` and to ``evaluations.jsonl``; the best policy so far (highest
    success rate, then lowest mean miss) is saved as ``best/`` (exported folder, see
    :func:`hgg.policy_io.export_policy`) and ``best_model.zip`` with its VecNormalize.

    Args:
        eval_freq: env steps between evaluations (checked at the end of each rollout).
        n_episodes: episodes per evaluation.
        seed: seed of the first evaluation env.
        scenario: scenario name to evaluate on; ``None`` (default): the training env's own
            scenario, overrides included (e.g. a tracking profile), with constraints
            monitored rather than enforced.
        save_path: folder for ``best/`` and the log (``None``: no files).
        stop_at_success: stop training once the success rate reaches this (``None``: never).
        verbose: 1 prints one line per evaluation.
    """

    def __init__(
        self,
        eval_freq: int = 500_000,
        n_episodes: int = 500,
        seed: int = 1_000_000,
        scenario: Any = None,
        save_path: str | None = None,
        stop_at_success: float | None = None,
        verbose: int = 1,
    ) -> None:
        super().__init__(verbose)
        self.eval_freq = int(eval_freq)
        self.n_episodes = int(n_episodes)
        self.seed = int(seed)
        self.scenario = scenario
        self.save_path = Path(save_path) if save_path else None
        self.stop_at_success = stop_at_success
        self.history: list[dict[str, Any]] = []
        self.best_key: tuple[float, float] | None = None
        self._every = Every(self.eval_freq)
        self._stop = False
        self._t0 = time.perf_counter()

    def _init_callback(self) -> None:
        if self.scenario is None:
            try:
                self.scenario = self.training_env.get_attr("scenario")[0]  # type: ignore[union-attr]
            except (AttributeError, IndexError):
                self.scenario = "Optim"
            if not hasattr(self.scenario, "mission"):  # not a Scenario object
                self.scenario = "Optim"
        self._every.start(self.model.num_timesteps)  # type: ignore[union-attr]
        if self.save_path:
            self.save_path.mkdir(parents=True, exist_ok=True)
            log = self.save_path / "evaluations.jsonl"
            if log.is_file():  # a resumed run: keep comparing against its best so far
                for line in log.read_text().splitlines():
                    try:
                        e = json.loads(line)
                    except ValueError:
                        continue
                    key = (e["success_rate"], -e["miss_mean_m"])
                    if self.best_key is None or key > self.best_key:
                        self.best_key = key

    def evaluate(self) -> dict[str, Any]:
        """Evaluate the current policy now; returns the summary (see ``summarise_episodes``)."""
        from hgg.policy_io import controller_for_model, fly_episodes, summarise_episodes

        m: Any = self.model
        ctrl = controller_for_model(m)
        t = time.perf_counter()
        infos = fly_episodes(ctrl, self.n_episodes, self.scenario, seed=self.seed)
        summary: dict[str, Any] = summarise_episodes(infos)
        summary["eval_wall_s"] = time.perf_counter() - t
        summary["timesteps"] = int(m.num_timesteps)
        summary["train_wall_s"] = time.perf_counter() - self._t0
        return summary

    def _on_step(self) -> bool:
        return not self._stop

    def _on_rollout_end(self) -> None:
        m: Any = self.model
        if not self._every.due(m.num_timesteps):
            return
        s = self.evaluate()
        self.history.append(s)
        for k in ("success_rate", "violation_rate", "miss_mean_m", "miss_max_m",
                  "alt_err_mean_m", "speed_err_mean_mps"):
            self.logger.record(f"eval/{k}", s[k])
        key = (s["success_rate"], -s["miss_mean_m"])
        improved = self.best_key is None or key > self.best_key
        if improved:
            self.best_key = key
        s["best"] = improved
        if self.verbose:
            print(
                f"eval @ {s['timesteps']:,} steps: success {s['success_rate']:.1%}, "
                f"violations {s['violation_rate']:.1%}, miss mean {s['miss_mean_m']:.0f} m "
                f"max {s['miss_max_m']:.0f} m{' (best)' if improved else ''}",
                flush=True,
            )
        if self.save_path:
            with open(self.save_path / "evaluations.jsonl", "a") as f:
                f.write(json.dumps(s) + "\n")
            if improved:
                from hgg.policy_io import export_policy

                vn = m.get_vec_normalize_env()
                export_policy(m, vn, self.save_path / "best", extra={"evaluation": s})
                m.save(self.save_path / "best_model.zip")
                if vn is not None:
                    vn.save(str(self.save_path / "best_model_vecnormalize.pkl"))
        if self.stop_at_success is not None and s["success_rate"] >= self.stop_at_success:
            self._stop = True
