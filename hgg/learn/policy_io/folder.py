"""Loading an exported policy folder (what ``models/`` ships, a few tens of kB).

The folder holds ``policy.pt`` (the network's ``state_dict``, read with
``weights_only=True``), ``policy.json`` (policy class as a dotted path, its keyword
arguments as plain data, observation and action sizes, observation settings) and
``normalization.json`` (running mean and variance of the observations, clip and epsilon, as
``VecNormalize`` applies them), as :func:`hgg.learn.policy_io.export.export_policy` writes.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import torch as th

from hgg.learn.policy_io.controller import PolicyController, PolicyLoadError, check_observation
from hgg.model.params import observation_size_of

__all__ = ["ACT_DIM", "build_policy", "check_sizes", "load_folder", "read_metadata"]

ACT_DIM = 2
"""Actions the glide env takes (bank-angle rate and angle-of-attack rate)."""


def build_policy(cls_path: str, kwargs: dict[str, Any], obs_dim: int, act_dim: int) -> Any:
    """An untrained network of a policy class (dotted path) for these sizes.

    Raises:
        PolicyLoadError: the class cannot be imported or built with these arguments.
    """
    from gymnasium import spaces

    from hgg.learn.config import import_dotted

    try:
        cls = import_dotted(cls_path)
    except ImportError as exc:
        raise PolicyLoadError(f"policy class {cls_path!r} cannot be imported: {exc}") from None
    obs_space = spaces.Box(-np.inf, np.inf, shape=(obs_dim,), dtype=np.float32)
    act_space = spaces.Box(-1.0, 1.0, shape=(act_dim,), dtype=np.float32)
    try:
        return cls(obs_space, act_space, lambda _: 0.0, **kwargs)
    except (TypeError, ValueError, ImportError) as exc:
        raise PolicyLoadError(f"cannot build the policy network described ({exc})") from None


def check_sizes(obs_dim: int, act_dim: int, where: Path,
                observation: dict[str, Any] | None = None) -> None:
    """Refuse sizes that differ from what the env gives with the policy's observation
    settings (:func:`hgg.model.params.observation_size`) and takes (:data:`ACT_DIM`)."""
    want = observation_size_of(observation or {})
    if obs_dim != want or act_dim != ACT_DIM:
        extra = f" with {observation}" if observation else ""
        raise PolicyLoadError(
            f"{where}: policy was saved for observation size {obs_dim} and action size "
            f"{act_dim}; hgg-HypersonicGlide-v0 has {want}{extra} and {ACT_DIM}"
        )


def read_metadata(path: Path) -> tuple[dict[str, Any], dict[str, Any]]:
    """``policy.json`` and ``normalization.json`` (no statistics when it is absent)."""
    try:
        meta = json.loads((path / "policy.json").read_text())
        norm_file = path / "normalization.json"
        norm = json.loads(norm_file.read_text()) if norm_file.is_file() else {"norm_obs": False}
    except (OSError, ValueError) as exc:
        raise PolicyLoadError(f"{path}: unreadable policy metadata: {exc}") from None
    return meta, norm


def _statistics(norm: dict[str, Any], obs_dim: int, path: Path
                ) -> tuple[np.ndarray | None, np.ndarray | None, float, float]:
    """Mean, variance, clip and epsilon of ``normalization.json`` (None, None: unscaled)."""
    if not norm.get("norm_obs"):
        return None, None, 10.0, 1e-8
    mean, var = np.asarray(norm["mean"], float), np.asarray(norm["var"], float)
    clip, eps = float(norm.get("clip_obs", 10.0)), float(norm.get("epsilon", 1e-8))
    if mean.shape != (obs_dim,) or var.shape != (obs_dim,):
        raise PolicyLoadError(f"{path}/normalization.json: statistics of the wrong size")
    return mean, var, clip, eps


def load_folder(path: Path) -> PolicyController:
    """The controller of an exported policy folder.

    Raises:
        PolicyLoadError: missing or corrupt files, or a policy for another env.
    """
    missing = [n for n in ("policy.pt", "policy.json") if not (path / n).is_file()]
    if missing:
        raise PolicyLoadError(f"{path}: not a policy folder (missing {', '.join(missing)})")
    meta, norm = read_metadata(path)
    try:
        obs_dim, act_dim = int(meta["obs_dim"]), int(meta["act_dim"])
        cls_path, kwargs = meta["policy_class"], dict(meta.get("policy_kwargs") or {})
    except (KeyError, TypeError, ValueError) as exc:
        raise PolicyLoadError(f"{path}/policy.json: missing or bad field {exc}") from None
    # Policies exported before the setting existed read the default frame.
    observation = check_observation(meta.get("observation") or {}, path / "policy.json")
    check_sizes(obs_dim, act_dim, path, observation)
    try:
        state = th.load(path / "policy.pt", map_location="cpu", weights_only=True)
    except Exception as exc:  # torch raises many kinds for a damaged file
        raise PolicyLoadError(f"{path}/policy.pt: corrupt or not a torch state dict ({exc})") from None
    policy = build_policy(cls_path, kwargs, obs_dim, act_dim)
    try:
        policy.load_state_dict(state)
    except (RuntimeError, TypeError, AttributeError) as exc:
        raise PolicyLoadError(
            f"{path}/policy.pt does not match the network described in policy.json: {exc}"
        ) from None
    mean, var, clip, eps = _statistics(norm, obs_dim, path)
    return PolicyController(policy, mean, var, clip, eps, name=f"meta-RL ({path.name})",
                            observation=observation)
