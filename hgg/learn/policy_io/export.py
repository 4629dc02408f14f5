"""Writing a trained model as an exported policy folder (``policy.pt``, ``policy.json``,
``normalization.json``); :mod:`hgg.learn.policy_io.folder` reads it back."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import torch as th

from hgg.learn.policy_io.controller import training_observation

__all__ = ["FORMAT", "export_policy"]

#: the ``format`` field of ``policy.json``
FORMAT = "hgg-policy-1"


def _plain(value: Any) -> Any:
    """A JSON-able form of policy keyword arguments (classes become dotted paths)."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, type):
        return f"{value.__module__}.{value.__qualname__}"
    return value


def _normalisation(vec_normalize: Any) -> dict[str, Any]:
    """The ``normalization.json`` content of a ``VecNormalize`` (or of none)."""
    if vec_normalize is None or not getattr(vec_normalize, "norm_obs", False):
        return {"norm_obs": False}
    rms = vec_normalize.obs_rms
    return {
        "norm_obs": True,
        "mean": np.asarray(rms.mean, dtype=float).tolist(),
        "var": np.asarray(rms.var, dtype=float).tolist(),
        "count": float(rms.count),
        "clip_obs": float(vec_normalize.clip_obs),
        "epsilon": float(vec_normalize.epsilon),
    }


def export_policy(model: Any, vec_normalize: Any, out_dir: str | Path, extra: dict | None = None) -> Path:
    """Write a model's policy and observation statistics as an exported policy folder.

    Args:
        model: a trained ``RecurrentPPO``.
        vec_normalize: its ``VecNormalize`` (or ``None`` when observations were not scaled).
        out_dir: folder to write (created).
        extra: more JSON-able facts to store in ``policy.json`` (e.g. training steps).

    Returns:
        The folder.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    policy = model.policy
    th.save({k: v.detach().cpu() for k, v in policy.state_dict().items()}, out / "policy.pt")
    cls = type(policy)
    meta = {
        "format": FORMAT,
        "policy_class": f"{cls.__module__}.{cls.__qualname__}",
        "policy_kwargs": _plain(dict(model.policy_kwargs)),
        "obs_dim": int(np.prod(model.observation_space.shape)),
        "act_dim": int(np.prod(model.action_space.shape)),
        "num_timesteps": int(model.num_timesteps),
        # what the observation means (the frame of its velocity error); loaders fly every
        # scenario with these settings
        "observation": training_observation(model),
        **(extra or {}),
    }
    (out / "policy.json").write_text(json.dumps(meta, indent=2) + "\n")
    (out / "normalization.json").write_text(json.dumps(_normalisation(vec_normalize), indent=2) + "\n")
    return out
