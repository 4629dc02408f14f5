"""Warm start: a new run whose network and observation statistics begin as an exported policy's.

rl-baselines3-zoo continues a saved agent with ``--trained-agent``; ``hgg train --init-from``
does the same from hgg's exported policy folder (``models/...``, ``RUN/best``): the new run
builds its model from its own config, then takes the folder's weights (actor and critic, and
the action noise's log-std, unless the config sets ``log_std_init``: :data:`NOISE`) and its
observation statistics. The optimizer, the step counter, the schedules and the reward
statistics start afresh, as in any new run.

The statistics are held fixed for the whole run (:class:`FixedStatistics`): the network's
weights were learnt on inputs scaled by them, and a warm-up that moved them would change what
every weight means. The reward statistics are learnt as the config says (and frozen with the
observation ones by ``FreezeNormalizationCallback``).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch as th
from stable_baselines3.common.running_mean_std import RunningMeanStd

from hgg.common.provenance import file_digest
from hgg.learn.config import ConfigError
from hgg.model.params import observation_settings

__all__ = ["NOISE", "FixedStatistics", "WarmStart", "read_warm_start"]

NOISE = "log_std_init"
"""The one network setting a warm start may change: with it in the config's
``policy_kwargs``, the action noise's log-std starts there instead of at the policy's own (a
converged policy's noise is too small to explore anything new)."""


class FixedStatistics(RunningMeanStd):
    """Running statistics that do not move: ``update`` is a no-op (saved and loaded as usual)."""

    def update(self, arr: np.ndarray) -> None:  # noqa: ARG002  (the point is to ignore it)
        return None


@dataclass(frozen=True)
class WarmStart:
    """An exported policy checked against a run's config, ready to load into its model.

    Attributes:
        state: the network's ``state_dict`` (actor, critic, log-std).
        norm: ``normalization.json`` (``{"norm_obs": False}`` where the folder has none).
        record: what ``meta.json`` keeps: the folder, the SHA-256 of its ``policy.pt`` and the
            steps the policy had been trained for.
    """

    state: dict[str, Any]
    norm: dict[str, Any]
    record: dict[str, Any]

    def apply(self, model: Any) -> None:
        """Give ``model`` (freshly built from the checked config) the policy's weights and,
        fixed, its observation statistics."""
        model.policy.load_state_dict(self.state)
        vn = model.get_vec_normalize_env()
        if vn is None or not self.norm.get("norm_obs"):
            return
        stats = FixedStatistics(shape=vn.observation_space.shape)
        stats.mean = np.asarray(self.norm["mean"], dtype=np.float64)
        stats.var = np.asarray(self.norm["var"], dtype=np.float64)
        stats.count = float(self.norm.get("count", 1.0))
        vn.obs_rms = stats
        vn.clip_obs = float(self.norm.get("clip_obs", vn.clip_obs))
        vn.epsilon = float(self.norm.get("epsilon", vn.epsilon))


def read_warm_start(cfg: Any, scenario: Any, path: str | Path) -> WarmStart:
    """Read the exported policy folder ``path`` and check it fits the run.

    Args:
        cfg: the run's checked config (its ``policy_name``, ``policy_kwargs`` and
            ``normalize``).
        scenario: the training envs' scenario (its observation settings must be the policy's).
        path: the exported policy folder.

    Raises:
        ConfigError: the folder is not a policy, or its network, observation settings or
            normalisation differ from the config's (each named).
    """
    from hgg.learn.policy_io.controller import PolicyLoadError
    from hgg.learn.policy_io.folder import load_folder, read_metadata

    src = Path(path)
    where = f"--init-from {src}"
    try:
        ctrl = load_folder(src)
        meta, norm = read_metadata(src)
    except PolicyLoadError as exc:
        raise ConfigError(f"{where}: {exc}") from None
    if meta.get("policy_class") != cfg.policy_name:
        raise ConfigError(f"{where}: policy class {meta.get('policy_class')} differs from the "
                          f"config's {cfg.policy_name}")
    theirs = {k: v for k, v in (meta.get("policy_kwargs") or {}).items() if k != NOISE}
    ours = {k: v for k, v in cfg.policy_kwargs.items() if k != NOISE}
    if theirs != ours:
        raise ConfigError(f"{where}: policy_kwargs {theirs} differ from the config's {ours} "
                          f"({NOISE} aside)")
    want = observation_settings(scenario)
    if ctrl.observation != want:
        diff = {k: (ctrl.observation.get(k), v) for k, v in want.items()
                if ctrl.observation.get(k) != v}
        raise ConfigError(f"{where}: observation settings differ from the training envs' "
                          f"(policy, envs): {diff}")
    normalises = bool(cfg.normalize and cfg.normalize.get("norm_obs", True))
    if bool(norm.get("norm_obs")) != normalises:
        raise ConfigError(f"{where}: the policy was trained with norm_obs "
                          f"{bool(norm.get('norm_obs'))}, the config has {normalises}")
    state = ctrl.policy.state_dict()
    record = {"path": str(src), "policy_sha256": file_digest(src / "policy.pt"),
              "num_timesteps": meta.get("num_timesteps")}
    if NOISE in cfg.policy_kwargs:  # the config reopens the exploration noise
        state["log_std"] = th.full_like(state["log_std"], float(cfg.policy_kwargs[NOISE]))
        record[NOISE] = float(cfg.policy_kwargs[NOISE])
    return WarmStart(state, norm, record)
