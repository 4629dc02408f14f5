"""Periodic deterministic evaluation on fresh episodes; keeps the best policy of a run.

Which check is "best" is the run's selection rule, and it may use only the training scenario
and hgg's own validation conditions (:data:`hgg.model.scenarios.VALIDATION_SCENARIOS`), never a
Table 6 test row: see :func:`selection_key`.
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

from stable_baselines3.common.callbacks import BaseCallback

from callbacks._every import Every
from callbacks.weight_average import PolicyAverage

__all__ = ["DeterministicEvalCallback", "OPTIM_BAR", "PAPER_SPEED_ERR_MPS", "meets_bar",
           "apply_rule", "reselect", "selection_key"]

OPTIM_BAR: dict[str, float] = {
    "success_rate": 0.999, "violation_rate": 0.0, "miss_mean_m": 47.0, "miss_max_m": 135.0,
}
"""The "Optim bar": the paper's Optim row (Table 7) as a pass mark for a check."""

PAPER_SPEED_ERR_MPS = 44.0
"""Mean |V - V_targ| of the paper's Optim row (Table 7) [m/s]: the speed tier of the rule
from round 7 on (``speed_bar_mps`` of :func:`selection_key`)."""


def meets_bar(summary: dict[str, Any], bar: dict[str, float] = OPTIM_BAR) -> bool:
    """Whether a check's summary clears the Optim bar (success and violations, miss mean/max)."""
    return (
        summary["success_rate"] >= bar["success_rate"]
        and summary["violation_rate"] <= bar["violation_rate"]
        and summary["miss_mean_m"] <= bar["miss_mean_m"]
        and summary["miss_max_m"] <= bar["miss_max_m"]
    )


def selection_key(summary: dict[str, Any], success_bar: float = 0.998,
                  speed_bar_mps: float | None = None) -> tuple[float, ...]:
    """The key that ranks checks (higher is better).

    Without validation results: success on the check, then the lower mean miss. With them
    (``summary["validation"]``, name -> summary), in order:

    1. whether the check clears the Optim bar (:data:`OPTIM_BAR`: the paper's accuracy on
       the training conditions);
    1b. only when ``speed_bar_mps`` is given (the rule from round 7 on): whether the check
       clears the bar *and* its mean terminal speed error ``speed_err_mean_mps`` is at most
       ``speed_bar_mps`` (the paper's 44 m/s, :data:`PAPER_SPEED_ERR_MPS`). A check at the
       bar still beats one that is fast enough but misses the bar;
    2. whether its success rate reaches ``success_bar``;
    3. the worst success rate over the check and the validation conditions;
    4. the check's success rate, then the lower mean miss.

    So a policy must first fly the training mission as well as the paper's; among those that
    do, the one that holds up best off the training conditions is kept. Optim checks alone
    cannot see generalisation fade while they improve (models/README.md).
    """
    miss = float(summary["miss_mean_m"])
    if miss != miss:  # NaN sorts last
        miss = float("inf")
    val = summary.get("validation") or {}
    if not val:
        return (float(summary["success_rate"]), -miss)
    worst = min([float(summary["success_rate"])] + [float(v["success_rate"]) for v in val.values()])
    bar = float(meets_bar(summary))
    tiers: tuple[float, ...] = (bar,)
    if speed_bar_mps is not None:
        speed = float(summary.get("speed_err_mean_mps", float("nan")))
        tiers += (float(bar > 0 and speed <= float(speed_bar_mps)),)  # NaN fails
    return tiers + (float(summary["success_rate"] >= success_bar), worst,
                    float(summary["success_rate"]), -miss)


def reselect(run: str | Path, success_bar: float = 0.998,
             speed_bar_mps: float | None = None) -> dict[str, Any]:
    """The check a rule would have kept, from a finished run's ``evaluations.jsonl``.

    The callback keeps the first check whose :func:`selection_key` beats every earlier one;
    this replays that over the logged checks, so with the run's own rule it returns the
    check marked ``best``. With another rule it says what that rule would have kept from the
    same training, without training again: the checks do not depend on the rule.

    Args:
        run: the run folder (holding ``evaluations.jsonl``).
        success_bar, speed_bar_mps: the rule (:func:`selection_key`).

    Returns:
        The chosen check's summary.

    Raises:
        FileNotFoundError: the run has no logged checks.
    """
    from hgg.common.io_utils import read_jsonl

    checks = read_jsonl(Path(run) / "evaluations.jsonl")
    if not checks:
        raise FileNotFoundError(f"{run}: no checks in evaluations.jsonl")
    # max() returns the first of equal keys, as the callback keeps the earlier check
    return max(checks, key=lambda c: selection_key(c, success_bar, speed_bar_mps))


def apply_rule(run: str | Path, dest: str | Path, success_bar: float = 0.998,
               speed_bar_mps: float | None = None) -> dict[str, Any]:
    """Copy a finished run to ``dest`` with ``best/`` set to the check another rule keeps.

    The run must have kept its checks (``keep_checks``). ``dest`` gets the whole run folder
    (checkpoints, logs, checks), ``best/`` replaced by a copy of ``checks/step_<n>/`` for the
    check :func:`reselect` chooses, and ``rule.json`` saying where it came from and which
    rule chose. The run's own ``best/`` moves to ``best.own-rule/`` beside it. ``hgg study``
    then takes the copy as a finished run and tests its ``best/``.

    Returns:
        The chosen check's summary.

    Raises:
        FileNotFoundError: no checks, or the chosen check's policy was not kept.
        FileExistsError: ``dest`` exists already.
    """
    import shutil

    run, dest = Path(run), Path(dest)
    chosen = reselect(run, success_bar, speed_bar_mps)
    src = run / "checks" / f"step_{int(chosen['timesteps'])}"
    if not (src / "policy.json").is_file():
        raise FileNotFoundError(f"{src}: the chosen check's policy was not kept (keep_checks)")
    if dest.exists():
        raise FileExistsError(f"{dest} exists; not overwritten")
    shutil.copytree(run, dest)
    if (dest / "best").exists():
        (dest / "best").rename(dest / "best.own-rule")
    shutil.copytree(src, dest / "best")
    (dest / "rule.json").write_text(json.dumps({
        "source_run": str(run), "success_bar": success_bar, "speed_bar_mps": speed_bar_mps,
        "chosen_timesteps": int(chosen["timesteps"]),
    }, indent=1) + "\n")
    return chosen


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
        from hgg.model.scenarios import TEST_SCENARIOS, VALIDATION_SEED, get_scenario

        if isinstance(validation, str):
            raise ValueError(f"validation must be a list of scenario names, got {validation!r}")
        for name in validation or []:
            get_scenario(name)  # unknown names fail here, listing the valid ones
            if name in TEST_SCENARIOS:
                raise ValueError(
                    f"validation condition {name!r} is a Table 6 test row; checkpoint "
                    "selection may not use test scenarios (use hgg.model.scenarios.VALIDATION_SCENARIOS)"
                )
        if int(n_episodes) < 1 or int(val_episodes) < 1 or int(eval_freq) < 1:
            raise ValueError("eval_freq, n_episodes and val_episodes must be positive")
        self.validation = list(validation or [])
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
        self.best_key: tuple[float, ...] | None = None
        self.bar_met_at: dict[str, Any] | None = None
        self._every = Every(self.eval_freq)
        self._stop = False
        self._restart_best = False  # a resumed run lost its best/ and cannot restore it
        self._t0 = time.perf_counter()
        self._eval_wall = 0.0
        self._wall_offset = 0.0  # training time of a resumed run's earlier segments [s]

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
                eval_wall = 0.0
                for e in self._drop_lost_future(log):
                    eval_wall += float(e.get("eval_wall_s", 0.0))
                    key = selection_key(e, self.success_bar, self.speed_bar_mps)
                    if self.best_key is None or key > self.best_key:
                        self.best_key = key
                    if self.bar_met_at is None and e.get("bar_met"):
                        self.bar_met_at = {k: e[k] for k in ("timesteps", "train_wall_s")}
                if self._restart_best:
                    self.best_key = None
                self._wall_offset = self._earlier_training_wall(eval_wall)
            if self.average is not None:
                m: Any = self.model
                msg = self.average.restore(self._average_file(), int(m.num_timesteps),
                                           int(m.n_steps) * int(m.n_envs))
                if self.verbose and m.num_timesteps > 0:
                    print(msg, flush=True)

    def _average_file(self) -> Path:
        assert self.save_path is not None
        return self.save_path / "weight_average.pt"

    def _drop_lost_future(self, log: Path) -> list[dict[str, Any]]:
        """The checks of ``log`` up to the resumed model's step; later ones are set aside.

        A run killed hard (``kill -9``, a lost machine) resumes from its last checkpoint, which
        may be older than its last check. Checks flown after that checkpoint belong to a
        training history that no longer exists, and the resumed run will fly them again. They
        move to ``evaluations.lost.jsonl`` (nothing is deleted), and a ``best/`` exported by one
        of them moves to ``best.lost-<steps>/``; ``best/`` is then restored from the kept best
        check's folder under ``checks/`` when the run keeps its checks. Without that folder the
        next check is kept as the best, so the run still ends with a ``best/``.
        """
        from hgg.common.io_utils import atomic_write_text

        assert self.save_path is not None
        now = int(self.model.num_timesteps)  # type: ignore[union-attr]
        kept: list[dict[str, Any]] = []
        kept_lines, lost_lines = [], []
        for line in log.read_text().splitlines():
            if not line.strip():
                continue
            try:
                e = json.loads(line)
            except ValueError:  # a line cut by the kill
                lost_lines.append(line)
                continue
            if int(e.get("timesteps", 0)) <= now:
                kept.append(e)
                kept_lines.append(line)
            else:
                lost_lines.append(line)
        if lost_lines:
            with open(self.save_path / "evaluations.lost.jsonl", "a") as f:
                f.writelines(x + "\n" for x in lost_lines)
            atomic_write_text(log, "".join(x + "\n" for x in kept_lines))
        best = self.save_path / "best"
        try:
            best_steps = int(json.loads((best / "policy.json").read_text())
                             ["evaluation"]["timesteps"])
        except (OSError, ValueError, KeyError, TypeError):
            best_steps = -1
        if best_steps > now:
            import shutil

            best.rename(self.save_path / f"best.lost-{best_steps}")
            for name in ("best_model.zip", "best_model_vecnormalize.pkl"):
                if (self.save_path / name).is_file():
                    (self.save_path / name).rename(self.save_path / f"{name}.lost-{best_steps}")
            marked = [e for e in kept if e.get("best")]
            src = (self.save_path / "checks" / f"step_{marked[-1]['timesteps']}") if marked else None
            if src is not None and (src / "policy.json").is_file():
                shutil.copytree(src, best)
            else:
                self._restart_best = True
        return kept

    def _earlier_training_wall(self, eval_wall: float) -> float:
        """Training time of a resumed run's earlier segments [s], checks excluded.

        ``hgg train`` records each segment's wall time in the run's ``meta.json``; the checks
        flown in those segments (``eval_wall``) are taken off, so that ``train_wall_s`` keeps
        counting training time across a resume instead of starting again from zero.
        """
        meta = self.save_path / "meta.json" if self.save_path else None
        if meta is None or not meta.is_file():
            return 0.0
        try:
            segs = json.loads(meta.read_text()).get("segments", [])
        except ValueError:
            return 0.0
        done = sum(float(s["wall_s"]) for s in segs if s.get("wall_s") is not None)
        return max(0.0, done - eval_wall)

    def evaluate(self) -> dict[str, Any]:
        """Evaluate the current policy now; returns the summary (see ``summarise_episodes``)."""
        from hgg.evaluation import fly_episodes
        from hgg.learn.policy_io import controller_for_model
        from hgg.model.episode_summary import summarise_episodes

        m: Any = self.model
        ctrl = controller_for_model(m)
        t = time.perf_counter()
        infos = fly_episodes(ctrl, self.n_episodes, self.scenario, seed=self.seed)
        self.last_infos = infos  # the check's episodes, for callbacks that draw them
        summary: dict[str, Any] = summarise_episodes(infos)
        if self.validation:
            summary["validation"] = {
                name: summarise_episodes(
                    fly_episodes(ctrl, self.val_episodes, name, seed=self.val_seed)
                )
                for name in self.validation
            }
        summary["eval_wall_s"] = time.perf_counter() - t
        summary["timesteps"] = int(m.num_timesteps)
        # Training time only: the checks' own time is not counted.
        self._eval_wall += summary["eval_wall_s"]
        summary["train_wall_s"] = (self._wall_offset + time.perf_counter() - self._t0
                                   - self._eval_wall)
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
        for k in ("success_rate", "violation_rate", "miss_mean_m", "miss_max_m",
                  "alt_err_mean_m", "speed_err_mean_mps"):
            self.logger.record(f"eval/{k}", s[k])
        for name, v in s.get("validation", {}).items():
            for k in ("success_rate", "violation_rate", "miss_mean_m", "miss_max_m"):
                self.logger.record(f"val/{name}/{k}", v[k])
        if s["bar_met"] and self.bar_met_at is None:
            self.bar_met_at = {"timesteps": s["timesteps"], "train_wall_s": s["train_wall_s"]}
        key = selection_key(s, self.success_bar, self.speed_bar_mps)
        improved = self.best_key is None or key > self.best_key
        if improved:
            self.best_key = key
        s["best"] = improved
        if self.verbose:
            print(
                f"eval @ {s['timesteps']:,} steps: success {s['success_rate']:.1%}, "
                f"violations {s['violation_rate']:.1%}, miss mean {s['miss_mean_m']:.0f} m "
                f"max {s['miss_max_m']:.0f} m"
                + "".join(f"; {n} {v['success_rate']:.1%}" for n, v in s.get("validation", {}).items())
                + (" (best)" if improved else ""),
                flush=True,
            )
        if self.save_path:
            with open(self.save_path / "evaluations.jsonl", "a") as f:
                f.write(json.dumps(s) + "\n")
            from hgg.learn.policy_io import export_policy

            vn = m.get_vec_normalize_env()
            if self.keep_checks:
                export_policy(m, vn, self.save_path / "checks" / f"step_{s['timesteps']}",
                              extra={"evaluation": s})
            if improved:
                export_policy(m, vn, self.save_path / "best", extra={"evaluation": s})
                m.save(self.save_path / "best_model.zip")
                if vn is not None:
                    vn.save(str(self.save_path / "best_model_vecnormalize.pkl"))
        if self.stop_at_success is not None and s["success_rate"] >= self.stop_at_success:
            self._stop = True
