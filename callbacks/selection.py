"""The selection rule: which check of a run is "best", and replaying it over a finished run.

The rule may use only the training scenario and hgg's own validation conditions
(:data:`hgg.model.scenarios.VALIDATION_SCENARIOS`), never a Table 6 test row: see
:func:`selection_key`. :class:`BestSoFar` applies it check by check during training
(:class:`callbacks.evaluation.DeterministicEvalCallback`); :func:`reselect` and
:func:`apply_rule` replay it afterwards over the logged checks.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

__all__ = ["AT_LEAST", "BestSoFar", "OPTIM_BAR", "PAPER_SPEED_ERR_MPS", "apply_rule", "kept_of",
           "meets_bar", "reselect", "selection_key", "within_bar"]

OPTIM_BAR: dict[str, float] = {
    "success_rate": 0.999, "violation_rate": 0.0, "miss_mean_m": 47.0, "miss_max_m": 135.0,
}
"""The "Optim bar": the paper's Optim row (Table 7) as a pass mark for a check."""

PAPER_SPEED_ERR_MPS = 44.0
"""Mean |V - V_targ| of the paper's Optim row (Table 7) [m/s]: the speed tier of the rule
from round 7 on (``speed_bar_mps`` of :func:`selection_key`)."""


AT_LEAST: frozenset[str] = frozenset({"success_rate"})
"""Summary keys whose bar is a floor; every other bar figure is a ceiling."""


def within_bar(key: str, value: float, limit: float) -> bool:
    """Whether one figure of a summary is on the passing side of its limit (the limit passes)."""
    return value >= limit if key in AT_LEAST else value <= limit


def meets_bar(summary: dict[str, Any], bar: dict[str, float] = OPTIM_BAR) -> bool:
    """Whether a check's summary clears the Optim bar (success and violations, miss mean/max)."""
    return all(within_bar(key, summary[key], limit) for key, limit in bar.items())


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


def kept_of(checks: list[dict[str, Any]], success_bar: float = 0.998,
            speed_bar_mps: float | None = None) -> dict[str, Any]:
    """The check a rule keeps of ``checks`` (summaries in the order they were made): the best
    :func:`selection_key`, the earlier of equal keys, as the callback keeps it."""
    return max(checks, key=lambda c: selection_key(c, success_bar, speed_bar_mps))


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
    from hgg.common.atomic import read_jsonl

    checks = read_jsonl(Path(run) / "evaluations.jsonl")
    if not checks:
        raise FileNotFoundError(f"{run}: no checks in evaluations.jsonl")
    return kept_of(checks, success_bar, speed_bar_mps)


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


class BestSoFar:
    """The best check of a run so far under one rule, and the first check at the Optim bar.

    A check is kept when its :func:`selection_key` beats every earlier one (so of equal keys
    the earlier check stays).

    Args:
        success_bar, speed_bar_mps: the rule (:func:`selection_key`).
    """

    def __init__(self, success_bar: float = 0.998, speed_bar_mps: float | None = None) -> None:
        self.success_bar = float(success_bar)
        self.speed_bar_mps = speed_bar_mps
        self.key: tuple[float, ...] | None = None
        self.bar_met_at: dict[str, Any] | None = None

    def consider(self, summary: dict[str, Any]) -> bool:
        """Rank one check; returns whether it is the new best (the key is then kept)."""
        if summary.get("bar_met") and self.bar_met_at is None:
            self.bar_met_at = {k: summary[k] for k in ("timesteps", "train_wall_s")}
        key = selection_key(summary, self.success_bar, self.speed_bar_mps)
        improved = self.key is None or key > self.key
        if improved:
            self.key = key
        return improved
