"""Loading an SB3 checkpoint ``.zip`` written by ``RecurrentPPO.save`` as a controller.

Its ``VecNormalize`` statistics are found beside it (:mod:`hgg.learn.policy_io.beside`). A
checkpoint whose saved settings say it was trained with observation normalisation is
refused when its statistics are missing, never flown on unscaled observations.
"""

from __future__ import annotations

import pickle
import zipfile
from pathlib import Path
from typing import Any

import numpy as np

from hgg.learn.policy_io.beside import (
    trained_with_normalisation,
    vecnormalize_beside,
    zip_observation,
)
from hgg.learn.policy_io.controller import PolicyController, PolicyLoadError
from hgg.learn.policy_io.folder import check_sizes
from hgg.learn.policy_io.zoo import zoo_params_dir

__all__ = ["load_zip"]


def _refuse_unscaled(path: Path, zoo: Path | None) -> None:
    """Raise when the settings beside a checkpoint without statistics say it needs them."""
    normalised, where = trained_with_normalisation(path, zoo)
    if normalised:
        expected = (zoo / "vecnormalize.pkl") if zoo is not None else Path(
            f"{path.with_suffix('')}_vecnormalize.pkl")
        raise PolicyLoadError(
            f"{path}: trained with observation normalisation ({where}) but its statistics "
            f"are missing (expected {expected}); without them the policy would fly on "
            "unscaled observations"
        )


def _statistics(stats: Path | None, obs_dim: int
                ) -> tuple[Any, Any, float, float]:
    """Mean, variance, clip and epsilon of a pickled ``VecNormalize`` (None, None: unscaled)."""
    if stats is None:
        return None, None, 10.0, 1e-8
    try:
        with open(stats, "rb") as f:
            vn = pickle.load(f)
    except Exception as exc:
        raise PolicyLoadError(f"{stats}: unreadable normalisation statistics ({exc})") from None
    if not getattr(vn, "norm_obs", False):
        return None, None, 10.0, 1e-8
    if np.shape(vn.obs_rms.mean) != (obs_dim,):
        raise PolicyLoadError(f"{stats}: statistics of the wrong size")
    return vn.obs_rms.mean, vn.obs_rms.var, vn.clip_obs, vn.epsilon


def load_zip(path: Path) -> PolicyController:
    """The controller of an SB3 ``RecurrentPPO`` checkpoint and the statistics beside it.

    Raises:
        PolicyLoadError: a damaged archive, missing or unreadable statistics, or a policy
            for another env.
    """
    if not zipfile.is_zipfile(path):
        raise PolicyLoadError(f"{path}: corrupt checkpoint (not a zip archive)")
    zoo = zoo_params_dir(path)
    stats = vecnormalize_beside(path, zoo)
    if stats is None:
        _refuse_unscaled(path, zoo)
    from sb3_contrib import RecurrentPPO

    try:
        model = RecurrentPPO.load(path, device="cpu")
    except Exception as exc:  # a damaged archive fails in many places inside SB3 / torch
        raise PolicyLoadError(f"{path}: corrupt or incompatible checkpoint ({exc})") from None
    obs_dim = int(np.prod(model.observation_space.shape or ()))
    act_dim = int(np.prod(model.action_space.shape or ()))
    observation = zip_observation(path, zoo)
    check_sizes(obs_dim, act_dim, path, observation)
    mean, var, clip, eps = _statistics(stats, obs_dim)
    ctrl = PolicyController(model.policy, mean, var, clip, eps, name=f"meta-RL ({path.stem})",
                            observation=observation)
    ctrl.stats_path = stats
    return ctrl
