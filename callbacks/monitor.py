"""Watch a policy on other scenarios while it trains, without letting them choose it.

Why: a policy trained on "Optim" keeps passing its "Optim" checks while it loses the shorter
range and the diverts (models/README.md: Short fell from 91 % to 30 % success between 1.6M
and 3.5M steps). :class:`ScenarioMonitorCallback` flies the current policy on named
scenarios at each check and logs the results to TensorBoard under ``monitor/<scenario>/``,
so that a run shows when that happens. It saves and selects nothing: which policy is kept
stays :class:`~callbacks.evaluation.DeterministicEvalCallback`'s job.
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

from stable_baselines3.common.callbacks import BaseCallback

from callbacks._every import Every

__all__ = ["ScenarioMonitorCallback"]

_LOGGED = ("success_rate", "violation_rate", "miss_mean_m", "miss_max_m", "speed_err_mean_mps")


class ScenarioMonitorCallback(BaseCallback):
    """Every ``eval_freq`` env steps, fly ``n_episodes`` deterministic episodes of each scenario.

    Episodes use env seeds ``seed, seed + 1, ...`` (default 2,000,000 and up): never used in
    training, and apart from the checks' (1,000,000 and up). Path constraints are monitored,
    not enforced, as in the paper's tests.

    Args:
        scenarios: scenario names, for instance ``["Short", "Divert=1.0-720"]``.
        eval_freq: env steps between looks (checked at the end of each rollout).
        n_episodes: episodes per scenario per look.
        seed: seed of the first env.
        save_path: folder for ``monitor.jsonl``, one line per scenario per look (``None``:
            TensorBoard only; ``hgg train`` fills in the run folder).
        verbose: 1 prints one line per scenario per look.
    """

    def __init__(
        self,
        scenarios: list[str],
        eval_freq: int = 500_000,
        n_episodes: int = 200,
        seed: int = 2_000_000,
        save_path: str | None = None,
        verbose: int = 1,
    ) -> None:
        super().__init__(verbose)
        from hgg.model.scenarios import get_scenario

        if isinstance(scenarios, str) or not scenarios:
            raise ValueError(f"scenarios must be a non-empty list of names, got {scenarios!r}")
        for name in scenarios:
            get_scenario(name)  # an unknown name fails here, with the valid ones listed
        if int(eval_freq) < 1 or int(n_episodes) < 1:
            raise ValueError(
                f"eval_freq and n_episodes must be positive, got {eval_freq} and {n_episodes}"
            )
        self.scenarios = list(scenarios)
        self.eval_freq = int(eval_freq)
        self.n_episodes = int(n_episodes)
        self.seed = int(seed)
        self.save_path = Path(save_path) if save_path else None
        self.history: list[dict[str, Any]] = []
        self._every = Every(self.eval_freq)

    def _init_callback(self) -> None:
        self._every.start(self.model.num_timesteps)  # type: ignore[union-attr]

    def _on_step(self) -> bool:
        return True

    def _on_rollout_end(self) -> None:
        from hgg.evaluation import fly_episodes
        from hgg.learn.policy_io import controller_for_model
        from hgg.model.episode_summary import summarise_episodes

        m: Any = self.model
        if not self._every.due(m.num_timesteps):
            return
        ctrl = controller_for_model(m)
        for name in self.scenarios:
            t = time.perf_counter()
            s: dict[str, Any] = dict(
                summarise_episodes(fly_episodes(ctrl, self.n_episodes, name, seed=self.seed))
            )
            s.update(scenario=name, timesteps=int(m.num_timesteps),
                     wall_s=time.perf_counter() - t)
            self.history.append(s)
            if self.save_path:
                self.save_path.mkdir(parents=True, exist_ok=True)
                with open(self.save_path / "monitor.jsonl", "a") as f:
                    f.write(json.dumps(s) + "\n")
            for k in _LOGGED:
                self.logger.record(f"monitor/{name}/{k}", s[k])
            if self.verbose:
                print(f"monitor @ {s['timesteps']:,} steps, {name}: success "
                      f"{s['success_rate']:.1%}, violations {s['violation_rate']:.1%}", flush=True)
