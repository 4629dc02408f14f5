"""The actor of a loaded recurrent policy as plain arrays: what ``policy.npz`` holds.

The actor is, in order (what :meth:`PolicyController.act` computes for one step):

1. the frozen observation normaliser ``z = clip((obs - mean) / std, -clip, clip)`` in float64,
   then cast to the network's dtype (``std = sqrt(var + epsilon)``, as ``VecNormalize``);
2. the features extractor's dense layers (Table 5: 90 tanh units; none for SB3's default);
3. the LSTM layers (PyTorch gate order i, f, g, o);
4. the actor's dense layers after the LSTM (Table 5: 20 tanh units);
5. the action layer (the Gaussian's mean: the deterministic action), clipped to [-1, 1].

The network's dtype is float32 (as trained) or float64 (the trained float32 parameters cast
exactly: a double-precision export). Arrays of ``policy.npz`` (in that dtype unless noted):
``obs_mean``, ``obs_std`` (float64,
(obs_dim,)), ``obs_clip`` (float64, scalar), ``rate_scale`` (float64, (2,): rad/s per unit
action), ``layout`` (a JSON string: the list of layers), and per layer ``<name>.W`` /
``<name>.b`` (dense: (out, in), (out,)) or ``<name>.W_ih``, ``.W_hh``, ``.b_ih``, ``.b_hh``
(LSTM: (4H, in), (4H, H), (4H,), (4H,)).
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np
from torch import nn

from hgg.learn.policy_io.controller import PolicyController, PolicyLoadError

__all__ = ["ACTIVATIONS", "DTYPES", "actor_arrays"]

ACTIVATIONS: dict[type[nn.Module], str] = {nn.Tanh: "tanh", nn.ReLU: "relu",
                                            nn.Identity: "identity"}
"""Activation modules the export knows, by the name the layout gives them."""


DTYPES: dict[str, type[np.floating]] = {"float32": np.float32, "float64": np.float64}
"""Network dtypes an export can be written in, by name (``hgg export --dtype``)."""


def _dense_stack(module: nn.Module, prefix: str, where: str, dtype: type[np.floating],
                 numbered: bool = True) -> list[tuple[dict[str, Any], dict]]:
    """Dense layers of a Sequential-like module (Linear, activation, Flatten leaves in order),
    named ``<prefix><k>`` (``numbered``) or ``<prefix>``, their arrays in ``dtype``.

    Returns:
        ``[(layer description, arrays), ...]``; an activation attaches to the Linear before it.

    Raises:
        PolicyLoadError: a leaf module the export does not know.
    """
    layers: list[tuple[dict[str, Any], dict]] = []
    for leaf in (m for m in module.modules() if not list(m.children())):
        if isinstance(leaf, nn.Flatten):
            continue  # observations are already flat vectors
        if isinstance(leaf, nn.Linear):
            name = f"{prefix}{len(layers)}" if numbered else prefix
            arrays = {f"{name}.W": leaf.weight.detach().numpy().astype(dtype),
                      f"{name}.b": (leaf.bias.detach().numpy() if leaf.bias is not None
                                    else np.zeros(leaf.out_features)).astype(dtype)}
            layers.append(({"kind": "dense", "name": name, "activation": "identity"}, arrays))
        elif type(leaf) in ACTIVATIONS and layers:
            layers[-1][0]["activation"] = ACTIVATIONS[type(leaf)]
        elif not isinstance(leaf, nn.Identity):
            raise PolicyLoadError(f"{where}: cannot export a {type(leaf).__name__} layer "
                                  f"(known: Linear, Flatten, {', '.join(ACTIVATIONS.values())})")
    return layers


def _lstm_layers(lstm: nn.Module, where: str, dtype: type[np.floating]
                 ) -> list[tuple[dict[str, Any], dict]]:
    """The layers of the actor's ``nn.LSTM`` (one entry per stacked layer), arrays in ``dtype``."""
    if not isinstance(lstm, nn.LSTM):
        raise PolicyLoadError(f"{where}: the actor's recurrent layer is a "
                              f"{type(lstm).__name__}; the export takes an LSTM")
    if lstm.bidirectional or lstm.proj_size or lstm.batch_first or not lstm.bias:
        raise PolicyLoadError(f"{where}: cannot export an LSTM that is bidirectional, "
                              "projected, batch-first or without biases")
    out = []
    for k in range(lstm.num_layers):
        name = f"lstm{k}"
        arrays = {f"{name}.{key}": getattr(lstm, f"{attr}_l{k}").detach().numpy().astype(dtype)
                  for key, attr in (("W_ih", "weight_ih"), ("W_hh", "weight_hh"),
                                    ("b_ih", "bias_ih"), ("b_hh", "bias_hh"))}
        out.append(({"kind": "lstm", "name": name, "hidden": int(lstm.hidden_size)}, arrays))
    return out


def _normaliser(ctrl: PolicyController) -> dict[str, np.ndarray]:
    """Mean, std and clip as the controller applies them (identity when it has none)."""
    if ctrl.obs_mean is None or ctrl.obs_std is None:
        # no statistics: the controller only casts to float32; mean 0, std 1 and an
        # infinite clip do exactly that
        return {"obs_mean": np.zeros(ctrl.obs_dim), "obs_std": np.ones(ctrl.obs_dim),
                "obs_clip": np.array(np.inf)}
    return {"obs_mean": np.asarray(ctrl.obs_mean, np.float64),
            "obs_std": np.asarray(ctrl.obs_std, np.float64),
            "obs_clip": np.array(float(ctrl.clip_obs))}


def actor_arrays(ctrl: PolicyController, rate_scale: np.ndarray,
                 where: str = "policy", dtype: str = "float32") -> dict[str, np.ndarray]:
    """Every array of ``policy.npz`` for a loaded policy.

    Args:
        ctrl: the loaded policy (:func:`hgg.learn.policy_io.load_policy`).
        rate_scale: (2,) rate command per unit action [rad/s]: bank, angle of attack.
        where: the model's name, for messages.
        dtype: the network's dtype, a key of :data:`DTYPES`.

    Raises:
        PolicyLoadError: a network the export cannot represent (squashed or state-dependent
            actions, a GRU, unknown layers).
    """
    np_dtype = DTYPES[dtype]
    policy = ctrl.policy
    if getattr(policy, "squash_output", False) or getattr(policy, "use_sde", False):
        raise PolicyLoadError(f"{where}: squashed or gSDE actions are not exported")
    if not hasattr(policy, "action_net") or not hasattr(policy, "lstm_actor"):
        raise PolicyLoadError(f"{where}: not a recurrent actor-critic policy")
    layers = (_dense_stack(policy.pi_features_extractor, "feat", where, np_dtype)
              + _lstm_layers(policy.lstm_actor, where, np_dtype)
              + _dense_stack(policy.mlp_extractor.policy_net, "pi", where, np_dtype))
    action = _dense_stack(policy.action_net, "action", where, np_dtype, numbered=False)
    if len(action) != 1:
        raise PolicyLoadError(f"{where}: the action head is not one Linear layer")
    layers += action
    out: dict[str, np.ndarray] = dict(_normaliser(ctrl))
    out["rate_scale"] = np.asarray(rate_scale, np.float64).reshape(2)
    out["layout"] = np.array(json.dumps([d for d, _ in layers]))
    for _, arrays in layers:
        out.update(arrays)
    return out
