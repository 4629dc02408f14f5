"""``hgg eval-lqr``: the LQR tracker on the "-E" scenarios, Tables 10 and 11.

The LQR (:func:`hgg.baselines.lqr.tracker.make_lqr_controller`) flies
:data:`hgg.model.scenarios.LQR_SCENARIOS` through the same engine as the policy
(:func:`hgg.evaluation.engine.evaluate`), into ``OUT/lqr``. Tables 10 and 11 then show each of
our rows beside the paper's and beside the meta-RL policy flown on the same cases, when the
policy's results on them exist (``OUT/policy`` from ``hgg eval-all``, or ``OUT/policy_e``,
which ``--with-policy`` fills when ``OUT/policy`` lacks them). ``OUT/lqr`` and
``OUT/policy_e`` are each written as a unit; the rest of ``OUT`` is left as it is.
``hgg eval-lqr`` is :mod:`hgg.cli.eval_lqr`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pandas as pd

from hgg.evaluation.factory import ControllerSpec, build_checked
from hgg.evaluation.writers import evaluate_to_dir
from hgg.model.scenarios import LQR_SCENARIOS

__all__ = ["lqr_available", "run_lqr", "policy_has_easy_cases", "run_policy_on_easy"]


def lqr_available() -> str | None:
    """None when the LQR controller can be imported, else the reason it cannot."""
    try:
        from hgg.baselines.lqr.tracker import make_lqr_controller  # noqa: F401
    except ImportError as exc:
        return str(exc)
    return None


def run_lqr(out: str | Path, episodes: int, seed: int = 0, reference: str | None = None,
            **kw: Any) -> pd.DataFrame:
    """Evaluate the LQR on every LQR scenario into ``out/lqr``; returns the episodes.

    Args:
        out: results folder.
        episodes: episodes per scenario.
        seed: user seed.
        reference: the LQR's reference trajectory (None: its default).
        **kw: further :func:`hgg.evaluation.writers.evaluate_to_dir` options (workers,
            backend...).
    """
    spec = ControllerSpec("lqr", reference)
    ctrl = build_checked(spec)
    return evaluate_to_dir(ctrl, spec, list(LQR_SCENARIOS), episodes, seed,
                           Path(out) / "lqr", trajectory="Optim-E", label="lqr", **kw)


def policy_has_easy_cases(out: str | Path) -> bool:
    """Whether ``out/policy`` already holds the policy's episodes of every LQR scenario."""
    have = Path(out) / "policy" / "episodes.csv"
    if not have.exists():
        return False
    try:
        names = set(pd.read_csv(have, usecols=["scenario"])["scenario"])
    except (ValueError, OSError, pd.errors.ParserError):
        return False
    return set(LQR_SCENARIOS) <= names


def run_policy_on_easy(out: str | Path, episodes: int, seed: int = 0,
                       model: str | None = None, **kw: Any) -> pd.DataFrame | None:
    """Fly the policy on the LQR scenarios into ``out/policy_e`` unless ``out/policy`` has
    them already; returns the new episodes, or None when nothing was needed."""
    if policy_has_easy_cases(out):
        return None
    spec = ControllerSpec("policy", model)
    ctrl = build_checked(spec)
    return evaluate_to_dir(ctrl, spec, list(LQR_SCENARIOS), episodes, seed,
                           Path(out) / "policy_e", trajectory=None, label="policy", **kw)
