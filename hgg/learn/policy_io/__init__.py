"""Saving and loading trained policies, and flying them as :class:`hgg.envs.controller.Controller`.

Two on-disk forms are read by :func:`load_policy` (:mod:`~hgg.learn.policy_io.load`):

* an **exported policy folder** (what ``models/`` ships, a few tens of kB;
  :mod:`~hgg.learn.policy_io.folder`), written by :func:`export_policy`
  (:mod:`~hgg.learn.policy_io.export`);
* an **SB3 checkpoint** ``.zip`` written by ``RecurrentPPO.save``
  (:mod:`~hgg.learn.policy_io.checkpoint`), with its ``VecNormalize`` statistics beside it
  (:mod:`~hgg.learn.policy_io.beside`), including a model trained by
  ``python -m rl_zoo3.train`` and its run folder (:mod:`~hgg.learn.policy_io.zoo`).

Either becomes a :class:`PolicyController` (:mod:`~hgg.learn.policy_io.controller`), as
does a model in training (:func:`controller_for_model`). Flying episodes is
:func:`hgg.evaluation.fly_episodes`; their summary :mod:`hgg.model.episode_summary`.
"""

from __future__ import annotations

from hgg.learn.policy_io.controller import PolicyController, PolicyLoadError, controller_for_model
from hgg.learn.policy_io.export import export_policy
from hgg.learn.policy_io.load import SHIPPED_MODEL_DIR, load_policy

__all__ = [
    "PolicyController",
    "PolicyLoadError",
    "SHIPPED_MODEL_DIR",
    "controller_for_model",
    "export_policy",
    "load_policy",
]
