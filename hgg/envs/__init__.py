"""Environments: the Gymnasium env, its randomisation wrappers, and the batched VecEnv.

* :mod:`~hgg.envs.glide`: :class:`GlideEnv`, the Gymnasium env ``hgg/HypersonicGlide-v0``;
* :mod:`~hgg.envs.wrappers`: domain randomisation, one wrapper per job;
* :mod:`~hgg.envs.vec`: :class:`GlideVecEnv`, the batched SB3 ``VecEnv`` for training and
  evaluation (the same kernel as the Gymnasium env);
* :mod:`~hgg.envs.registration`: the env id and :func:`make_env`, the registry's factory;
* :mod:`~hgg.envs.controller`: the :class:`~hgg.envs.controller.Controller` protocol.

The env classes load on first use, so that ``import hgg`` (which registers the env) and
code that only needs the protocol do not load the compiled kernel.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from hgg.envs.registration import ENV_ID, make_env

if TYPE_CHECKING:
    from hgg.envs.glide import GlideEnv
    from hgg.envs.vec import GlideVecEnv

__all__ = ["GlideEnv", "GlideVecEnv", "make_env", "ENV_ID"]

_HOME = {"GlideEnv": "hgg.envs.glide", "GlideVecEnv": "hgg.envs.vec"}


def __getattr__(name: str) -> Any:
    home = _HOME.get(name)
    if home is None:
        raise AttributeError(f"module 'hgg.envs' has no attribute {name!r}")
    return getattr(importlib.import_module(home), name)
