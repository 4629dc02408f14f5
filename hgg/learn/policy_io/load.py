"""Finding and loading a trained policy, whatever form it was saved in."""

from __future__ import annotations

import sys
from pathlib import Path

from hgg.common.shipped import shipped_path
from hgg.learn.policy_io.checkpoint import load_zip
from hgg.learn.policy_io.controller import PolicyController, PolicyLoadError
from hgg.learn.policy_io.folder import load_folder
from hgg.learn.policy_io.zoo import zoo_run_model

__all__ = ["SHIPPED_MODEL_DIR", "load_policy"]

#: the shipped policy (exported folder form): ``models/ppo_lstm_optim`` in a source checkout,
#: package data in an installed wheel (:mod:`hgg.common.shipped`)
SHIPPED_MODEL_DIR = shipped_path("ppo_lstm_optim")


def _load_zoo_run(folder: Path, model: Path, what: str) -> PolicyController:
    """The chosen model of an rl_zoo3 experiment folder, saying which one was taken."""
    ctrl = load_zip(model)
    ctrl.name = f"meta-RL ({folder.name}/{model.stem})"
    ctrl.path = model  # provenance records the file flown (and its digest), not the folder
    stats = ctrl.stats_path if ctrl.stats_path is not None else "none"
    print(f"{folder}: rl_zoo3 run, flying its {what} {model.name} (statistics: {stats})",
          file=sys.stderr)
    return ctrl


def _load_dir(p: Path) -> PolicyController:
    """An exported folder, a run folder (best/, final/, checkpoints/) or an rl_zoo3 run."""
    if (p / "policy.json").exists() or (p / "policy.pt").exists():
        return load_folder(p)
    for sub in ("best", "final"):
        if (p / sub / "policy.json").exists():
            return load_folder(p / sub)
    zips = sorted((p / "checkpoints").glob("*.zip")) if (p / "checkpoints").is_dir() else []
    if zips:
        return load_zip(zips[-1])
    zoo = zoo_run_model(p)
    if zoo is not None:
        return _load_zoo_run(p, *zoo)
    raise PolicyLoadError(f"{p}: no policy found (policy.json, best/, final/, checkpoints/ "
                          "or an rl_zoo3 run's model)")


def load_policy(path: str | Path | None = None) -> PolicyController:
    """Load a trained policy as a deterministic, batched, recurrent controller.

    Args:
        path: an exported policy folder, an SB3 checkpoint ``.zip`` (its
            ``VecNormalize`` statistics beside it), a run folder (its best or last
            policy) or an rl_zoo3 experiment folder (``<log>/<algo>/<env>_<n>``: its best
            model, else its last; :func:`hgg.learn.policy_io.zoo.zoo_run_model`).
            ``None``: the policy shipped under ``models/``.

    Returns:
        A :class:`PolicyController` (implements :class:`hgg.envs.controller.Controller`).

    Raises:
        PolicyLoadError: missing or corrupt files, or a policy for another observation size.
    """
    p = SHIPPED_MODEL_DIR if path is None else Path(path)
    if not p.exists():
        raise PolicyLoadError(f"{p}: no such policy file or folder")
    if p.is_dir():
        return _load_dir(p)
    if p.suffix == ".zip":
        return load_zip(p)
    raise PolicyLoadError(f"{p}: not a policy folder or an SB3 .zip checkpoint")
