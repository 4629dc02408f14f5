"""Exporting a check's policy: every check under ``checks/step_<n>/`` (when kept), the best
one as ``best/`` and ``best_model.zip`` with its VecNormalize statistics.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

__all__ = ["export_check"]


def export_check(model: Any, save_path: Path, summary: dict[str, Any], best: bool,
                 keep_checks: bool) -> None:
    """Write the policy the check flew (the model's present weights) where it belongs.

    Args:
        model: the RecurrentPPO model being trained.
        save_path: the run folder.
        summary: the check's summary, saved in the exported folder's ``policy.json``.
        best: the check is the run's new best.
        keep_checks: export every check to ``checks/step_<n>/``.
    """
    from hgg.learn.policy_io import export_policy

    vn = model.get_vec_normalize_env()
    if keep_checks:
        export_policy(model, vn, save_path / "checks" / f"step_{summary['timesteps']}",
                      extra={"evaluation": summary})
    if best:
        export_policy(model, vn, save_path / "best", extra={"evaluation": summary})
        model.save(save_path / "best_model.zip")
        if vn is not None:
            vn.save(str(save_path / "best_model_vecnormalize.pkl"))
