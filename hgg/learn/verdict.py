"""The verdict at the end of a training run: does the kept policy clear the Optim bar?

A run keeps the policy its checks chose (``best/``). Whether that policy reproduces the
paper's Optim row is known, at the end of training, only from the kept check itself: its
episodes of the training scenario on the check seeds (1,000,000 and up; never a Table 6 test
seed). The verdict compares that check with the Optim bar
(:data:`callbacks.selection.OPTIM_BAR`: success, violations, mean and maximum miss) and the
paper's mean arrival-speed error (:data:`callbacks.selection.PAPER_SPEED_ERR_MPS`), and names
every figure that misses and by how much. ``hgg train`` prints it as its last line and writes
it into ``meta.json`` (key ``verdict``), so that a user whose machine rounds differently from
the project's learns it from the run, not from a later test.

A check's episodes are fewer than a test's (500 for the main config against 2000 or 5000),
so a bar met narrowly on the check may still be missed narrowly by ``hgg eval``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from callbacks.selection import OPTIM_BAR, PAPER_SPEED_ERR_MPS, within_bar

__all__ = ["BAR_FIGURES", "Shortfall", "kept_check", "verdict"]


@dataclass(frozen=True)
class Figure:
    """One figure of the bar: a check key, its limit and how it is printed (which side of the
    limit passes is :func:`callbacks.selection.within_bar`'s)."""

    key: str
    label: str
    limit: float
    scale: float  # check value -> printed value (fractions -> per cent)
    unit: str


#: the figures of the bar, in the order they are reported
BAR_FIGURES: tuple[Figure, ...] = (
    Figure("success_rate", "success", OPTIM_BAR["success_rate"], 100.0, " %"),
    Figure("violation_rate", "violations", OPTIM_BAR["violation_rate"], 100.0, " %"),
    Figure("miss_mean_m", "mean miss", OPTIM_BAR["miss_mean_m"], 1.0, " m"),
    Figure("miss_max_m", "max miss", OPTIM_BAR["miss_max_m"], 1.0, " m"),
    Figure("speed_err_mean_mps", "mean abs(V err)", PAPER_SPEED_ERR_MPS, 1.0, " m/s"),
)

ADVICE = ("what to try: train another seed (make train SEED=N), or run the recipe on several "
          "seeds (make study) and keep the best by the validation rule; "
          "docs/training.md#how-to-reproduce-it says what to expect off the project's VM")
#: added when the arrival speed misses: the main recipe learned it on every seed of its study,
#: so a slow run is news (the old recipe, r26_v3_avg, is what did not)
SPEED_ADVICE = ("for the arrival speed: the main recipe (r39_surplus_harsh) arrived within 44 m/s on "
                "all sixteen seeds studied, its kept checks at 19-37 m/s and 78-100 % of the checks "
                "from the bar on within it (docs/rounds/round38.md), as r34_harsh_mix, "
                "r30_vref_decay and r29_vref_start did before it; a config "
                "without vref_through_start and the wide speed term (such as "
                "zoo_configs/ablations/r26_v3_avg.yml) does not learn it reliably")


@dataclass(frozen=True)
class Shortfall:
    """A figure of the kept check that misses the bar [printed units]."""

    label: str
    value: float
    limit: float
    unit: str

    @property
    def by(self) -> float:
        """How far the value is on the wrong side of the limit (positive) [printed units]."""
        return abs(self.value - self.limit)

    def text(self) -> str:
        return (f"{self.label} {self.value:.4g}{self.unit} (bar {self.limit:.4g}{self.unit}, "
                f"off by {self.by:.3g}{self.unit})")


def kept_check(run_dir: str | Path) -> dict[str, Any] | None:
    """The check whose policy the run kept: the last one marked ``best`` in
    ``evaluations.jsonl``; None when the run has no check."""
    from hgg.common.atomic import read_jsonl

    best = None
    for entry in read_jsonl(Path(run_dir) / "evaluations.jsonl"):  # a missing log reads empty
        if entry.get("best"):
            best = entry
    return best


def verdict(check: Mapping[str, Any] | None, scenario: str = "Optim") -> dict[str, Any]:
    """The verdict on a kept check, as written into ``meta.json``.

    Args:
        check: the kept check's record (see :func:`kept_check`), or None.
        scenario: the scenario the checks fly (the training scenario). The paper's bar is
            Optim's; a run whose checks fly another scenario (a route or wide-envelope
            recipe) is reported on its own terms, with no judgement against that bar.

    Returns:
        ``meets_bar`` (bool, or None when there is no check), ``misses`` (one dict per
        figure that misses: ``figure``, ``value``, ``bar``, ``by``, ``unit``), ``check``
        (its step and episode count) and ``line``, the sentence ``hgg train`` prints last.
    """
    if check is None:
        return {"meets_bar": None, "misses": [], "check": None,
                "line": "verdict: no check kept a policy, so nothing can be said about the "
                        "Optim bar"}
    if scenario != "Optim":
        where = (f"the kept check ({int(check.get('episodes', 0))} {scenario} episodes on check "
                 f"seeds, step {int(check.get('timesteps', 0)):,})")
        return {
            "meets_bar": None, "misses": [],
            "check": {"timesteps": check.get("timesteps"), "episodes": check.get("episodes"),
                      "scenario": scenario},
            "line": (f"verdict: {where} succeeds in {100.0 * float(check.get('success_rate', 0.0)):.1f} %; "
                     f"its checks fly {scenario}, not Optim, so the paper's Optim bar is not "
                     f"judged here (for Table 7: hgg eval --model RUN/best)"),
        }
    misses: list[Shortfall] = []
    for f in BAR_FIGURES:
        if f.key not in check:
            continue
        value = float(check[f.key])
        if not within_bar(f.key, value, f.limit):
            misses.append(Shortfall(f.label, value * f.scale, f.limit * f.scale, f.unit))
    where = (f"the kept check ({int(check.get('episodes', 0))} Optim episodes on check seeds, "
             f"step {int(check.get('timesteps', 0)):,})")
    if misses:
        advice = ADVICE
        if any(m.label == "mean abs(V err)" for m in misses):
            advice += f"; {SPEED_ADVICE}"
        line = (f"verdict: {where} misses the paper's Optim bar: "
                + "; ".join(m.text() for m in misses) + f". {advice}")
    else:
        line = f"verdict: {where} meets the paper's Optim bar, arrival speed included"
    return {
        "meets_bar": not misses,
        "misses": [{"figure": m.label, "value": m.value, "bar": m.limit, "by": m.by,
                    "unit": m.unit.strip()} for m in misses],
        "check": {"timesteps": check.get("timesteps"), "episodes": check.get("episodes")},
        "line": line,
    }
