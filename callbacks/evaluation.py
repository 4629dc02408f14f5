"""Periodic deterministic evaluation on fresh episodes; keeps the best policy of a run.

:class:`DeterministicEvalCallback` composes one unit per job:

* flying a check (:mod:`callbacks.check_flight`),
* the selection rule and the best check so far (:mod:`callbacks.selection`, whose names this
  module re-exports: zoo configs and earlier code import them from here),
* the moving average of the weights a check may fly (:mod:`callbacks.weight_average`),
* the log of checks and its repair after a resume (:mod:`callbacks.check_log`),
* exporting the checked policy (:mod:`callbacks.check_export`).

It hands each finished check (:class:`callbacks.check_flight.Check`) to the functions in its
``check_listeners`` (``hgg train`` adds the dashboard's), so no other callback reads it.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

from stable_baselines3.common.callbacks import BaseCallback

from callbacks._every import Every
from callbacks.check_export import export_check
from callbacks.check_flight import (
    Check,
    CheckFlight,
    TrainingClock,
    check_validation,
    training_scenario,
)
from callbacks.check_log import LOG_NAME, append_check, drop_lost_future, earlier_training_wall
from callbacks.selection import (
    OPTIM_BAR,
    PAPER_SPEED_ERR_MPS,
    BestSoFar,
    apply_rule,
    meets_bar,
    reselect,
    selection_key,
)
from callbacks.weight_average import PolicyAverage

__all__ = ["DeterministicEvalCallback", "OPTIM_BAR", "PAPER_SPEED_ERR_MPS", "meets_bar",
           "apply_rule", "reselect", "selection_key"]


class DeterministicEvalCallback(BaseCallback):
    """Every ``eval_freq`` env steps, fly ``n_episodes`` fresh episodes deterministically.

    The episodes use env seeds ``seed, seed + 1, ...`` (default 1,000,000 and up), which
    training never uses (training seeds stay below 1,000,000). The same episodes are flown at
    every evaluation, so successive results compare policies, not luck. Results go to
    TensorBoard under ``eval/`` and to ``evaluations.jsonl``; the best policy so far (highest
    success rate, then lowest mean miss) is saved as ``best/`` (exported folder, see
    :func:`hgg.learn.policy_io.export_policy`) and ``best_model.zip`` with its VecNormalize.

    Args:
        eval_freq: env steps between evaluations (checked at the end of each rollout).
        n_episodes: episodes per evaluation.
        seed: seed of the first evaluation env.
        scenario: scenario name to evaluate on; ``None`` (default): the training env's own
            scenario, overrides included (e.g. a tracking profile), with constraints
            monitored rather than enforced.
        save_path: folder for ``best/`` and the log (``None``: no files).
        stop_at_success: stop training once the success rate reaches this (``None``: never).
        validation: names of validation conditions to fly at each check as well (for
            instance ``hgg.model.scenarios.VALIDATION_SCENARIOS``); they enter the choice of the
            best policy (:func:`selection_key`). Table 6 test rows are refused.
        val_episodes: episodes per validation condition per check.
        val_seed: seed of the first validation env (default
            :data:`hgg.model.scenarios.VALIDATION_SEED`).
        success_bar: check success rate a policy must reach before validation ranks it.
        speed_bar_mps: with a value, the rule's speed tier (:func:`selection_key`): among
            checks at the Optim bar, those whose mean terminal speed error is at most this
            rank first. ``None`` (default): the rule of rounds 1-6, which ignores the speed.
        keep_checks: also export every check's policy to ``checks/step_<n>/`` (about 250 kB
            each), so that a run's checks can be studied afterwards.
        average: with ``{decay: d, after_steps: n}``, fly, rank and export an exponential
            moving average of the policy's weights instead of its last iterate, once the
            average has started (:class:`callbacks.weight_average.PolicyAverage`: one update
            per rollout from ``n`` env steps on, weight ``d`` kept per update). Checks before
            that fly the iterate. Each check records which (``weights``: ``"average"`` or
            ``"iterate"``). Training uses the raw weights throughout; ``final/`` is the iterate.
            The average is saved beside the log at every rollout (``weight_average.pt``), so
            a resumed run continues it. ``None`` (default): the iterate, as before.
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
        validation: list[str] | None = None,
        val_episodes: int = 300,
        val_seed: int | None = None,
        success_bar: float = 0.998,
        speed_bar_mps: float | None = None,
        keep_checks: bool = False,
        average: dict[str, Any] | None = None,
        verbose: int = 1,
    ) -> None:
        super().__init__(verbose)
        from hgg.model.scenarios import VALIDATION_SEED

        self.validation = check_validation(validation)
        if int(n_episodes) < 1 or int(val_episodes) < 1 or int(eval_freq) < 1:
            raise ValueError("eval_freq, n_episodes and val_episodes must be positive")
        self.val_episodes = int(val_episodes)
        self.val_seed = VALIDATION_SEED if val_seed is None else int(val_seed)
        self.success_bar = float(success_bar)
        if speed_bar_mps is not None and not float(speed_bar_mps) > 0:
            raise ValueError(f"speed_bar_mps must be positive or None, got {speed_bar_mps!r}")
        self.speed_bar_mps = None if speed_bar_mps is None else float(speed_bar_mps)
        self.keep_checks = bool(keep_checks)
        self.average: PolicyAverage | None = None
        if average is not None:
            if not isinstance(average, dict) or set(average) - {"decay", "after_steps"}:
                raise ValueError("average must be a mapping with keys decay and after_steps, "
                                 f"got {average!r}")
            self.average = PolicyAverage(**average)
        self.eval_freq = int(eval_freq)
        self.n_episodes = int(n_episodes)
        self.seed = int(seed)
        self.scenario = scenario
        self.save_path = Path(save_path) if save_path else None
        self.stop_at_success = stop_at_success
        self.history: list[dict[str, Any]] = []
        self.last_infos: list[dict[str, Any]] = []
        self.check_listeners: list[Callable[[Check], None]] = []
        self.flight = CheckFlight(self.n_episodes, self.seed, self.validation,
                                  self.val_episodes, self.val_seed)
        self.best = BestSoFar(self.success_bar, self.speed_bar_mps)
        self.clock = TrainingClock()
        self._every = Every(self.eval_freq)
        self._stop = False

    @property
    def best_key(self) -> tuple[float, ...] | None:
        """The selection key of the best check so far (None before the first)."""
        return self.best.key

    @property
    def bar_met_at(self) -> dict[str, Any] | None:
        """Steps and training time of the first check at the Optim bar (None: not yet)."""
        return self.best.bar_met_at

    def _init_callback(self) -> None:
        if self.scenario is None:
            self.scenario = training_scenario(self.training_env)
        m: Any = self.model
        self._every.start(m.num_timesteps)
        if not self.save_path:
            return
        self.save_path.mkdir(parents=True, exist_ok=True)
        if (self.save_path / LOG_NAME).is_file():
            self._take_up_the_log(int(m.num_timesteps))
        if self.average is not None:
            msg = self.average.restore(self._average_file(), int(m.num_timesteps),
                                       int(m.n_steps) * int(m.n_envs))
            if self.verbose and m.num_timesteps > 0:
                print(msg, flush=True)

    def _take_up_the_log(self, now: int) -> None:
        """A resumed run: repair its log, then keep comparing against its best so far."""
        assert self.save_path is not None
        kept, lost_best = drop_lost_future(self.save_path, now)
        eval_wall = 0.0
        for e in kept:
            eval_wall += float(e.get("eval_wall_s", 0.0))
            self.best.consider(e)
        if lost_best:  # best/ is gone and cannot be restored: the next check becomes best
            self.best.key = None
        self.clock.offset = earlier_training_wall(self.save_path, eval_wall)

    def _average_file(self) -> Path:
        assert self.save_path is not None
        return self.save_path / "weight_average.pt"

    def evaluate(self) -> dict[str, Any]:
        """Evaluate the current policy now; returns the summary (see ``summarise_episodes``)."""
        summary, infos = self.flight.fly(self.model, self.scenario)
        self.last_infos = infos  # the check's episodes, for callbacks that draw them
        # Training time only: the checks' own time is not counted.
        self.clock.stamp(summary)
        summary["bar_met"] = meets_bar(summary)
        return summary

    def _on_step(self) -> bool:
        return not self._stop

    def _on_rollout_end(self) -> None:
        m: Any = self.model
        if self.average is not None:
            # the weights of the last update, before this rollout's update is applied
            self.average.update(m.policy, m.num_timesteps)
            if self.save_path and self.average.active:
                self.average.save(self._average_file())
        if not self._every.due(m.num_timesteps):
            return
        if self.average is None:
            self._check(m)
            return
        with self.average.swapped_in(m.policy) as averaged:
            self._check(m, "average" if averaged else "iterate")

    def _check(self, m: Any, weights: str | None = None) -> None:
        """Fly a check with the policy's present weights, log it, keep it if it is best."""
        s = self.evaluate()
        if weights is not None:
            s["weights"] = weights
        self.history.append(s)
        self._record(s)
        improved = self.best.consider(s)
        s["best"] = improved
        if self.verbose:
            self._print(s, improved)
        if self.save_path:
            append_check(self.save_path, s)
            export_check(m, self.save_path, s, improved, self.keep_checks)
        if self.stop_at_success is not None and s["success_rate"] >= self.stop_at_success:
            self._stop = True
        check = Check(s, self.last_infos, getattr(self.scenario, "name", str(self.scenario)))
        for listener in self.check_listeners:
            listener(check)

    def _record(self, s: dict[str, Any]) -> None:
        """The check's metrics as TensorBoard scalars (``eval/*``, ``val/<name>/*``)."""
        for k in ("success_rate", "violation_rate", "miss_mean_m", "miss_max_m",
                  "alt_err_mean_m", "speed_err_mean_mps"):
            self.logger.record(f"eval/{k}", s[k])
        for name, v in s.get("validation", {}).items():
            for k in ("success_rate", "violation_rate", "miss_mean_m", "miss_max_m"):
                self.logger.record(f"val/{name}/{k}", v[k])

    @staticmethod
    def _print(s: dict[str, Any], improved: bool) -> None:
        print(
            f"eval @ {s['timesteps']:,} steps: success {s['success_rate']:.1%}, "
            f"violations {s['violation_rate']:.1%}, miss mean {s['miss_mean_m']:.0f} m "
            f"max {s['miss_max_m']:.0f} m"
            + "".join(f"; {n} {v['success_rate']:.1%}" for n, v in s.get("validation", {}).items())
            + (" (best)" if improved else ""),
            flush=True,
        )
