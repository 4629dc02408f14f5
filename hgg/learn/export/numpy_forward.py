"""The exported actor in plain NumPy: the reference for a port to C or Ada.

No torch here: everything comes from ``policy.npz`` (:mod:`hgg.learn.export.weights` says
what it holds). One guidance step is :func:`step`; each layer is one short function below.
The normaliser computes in float64 (as in training); every layer after it computes in the
dtype of the file's weights: float32 like the trained network, or float64 for an
``hgg export --dtype float64`` file. Constants are Python floats so they never widen a
float32 computation.

A port keeps ``h`` and ``c`` (each (layers, hidden) per vehicle) between guidance steps and
sets them to zero at the start of every flight (:data:`RESET_RULE`).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["NumpyController", "NumpyPolicy", "RESET_RULE", "RecurrentFlight", "dense", "load_npz",
           "lstm_cell", "network_dtype", "normalise", "step"]

RESET_RULE = ("h and c are zero at the first guidance step of every episode (before the first "
              "call) and are carried from each call's outputs to the next call's inputs "
              "otherwise")
"""When the recurrent state starts from zero (as the trained controller does)."""

def normalise(obs: np.ndarray, mean: np.ndarray, std: np.ndarray, clip: float,
              dtype: Any = np.float32) -> np.ndarray:
    """Raw observations (N, obs_dim) [SI units] -> the network's inputs (in ``dtype``)."""
    z = (np.asarray(obs, np.float64) - mean) / std
    return np.clip(z, -clip, clip).astype(dtype)


def activation(x: np.ndarray, name: str) -> np.ndarray:
    """tanh, relu or identity."""
    if name == "tanh":
        return np.tanh(x)
    if name == "relu":
        return np.maximum(x, 0.0)
    return x


def dense(x: np.ndarray, W: np.ndarray, b: np.ndarray, act: str) -> np.ndarray:
    """One dense layer: act(x W^T + b); x (N, in), W (out, in), b (out,)."""
    return activation(x @ W.T + b, act)


def sigmoid(x: np.ndarray) -> np.ndarray:
    """The logistic function 1 / (1 + exp(-x))."""
    return 1.0 / (1.0 + np.exp(-x))


def lstm_cell(x: np.ndarray, h: np.ndarray, c: np.ndarray, W_ih: np.ndarray, W_hh: np.ndarray,
              b_ih: np.ndarray, b_hh: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """One LSTM step (PyTorch's equations and gate order i, f, g, o).

    Args:
        x: (N, in) input; h, c: (N, H) previous state.
        W_ih: (4H, in); W_hh: (4H, H); b_ih, b_hh: (4H,).

    Returns:
        The new (h, c), each (N, H).
    """
    gates = x @ W_ih.T + b_ih + h @ W_hh.T + b_hh
    i, f, g, o = np.split(gates, 4, axis=1)
    c_new = sigmoid(f) * c + sigmoid(i) * np.tanh(g)
    return sigmoid(o) * np.tanh(c_new), c_new


def network_dtype(arrays: dict[str, np.ndarray]) -> np.dtype:
    """The dtype a network computes in: that of its first layer's weights (float32 when they
    are missing, which :func:`load_npz` reports)."""
    first = json.loads(str(arrays["layout"]))[0]
    w = arrays.get(first["name"] + (".W_ih" if first["kind"] == "lstm" else ".W"))
    return np.dtype(np.float32) if w is None else np.dtype(w.dtype)


class NumpyPolicy:
    """The arrays of one ``policy.npz`` and the layer list that uses them."""

    def __init__(self, arrays: dict[str, np.ndarray]) -> None:
        self.arrays = arrays
        self.layers: list[dict[str, Any]] = json.loads(str(arrays["layout"]))
        self.mean, self.std = arrays["obs_mean"], arrays["obs_std"]
        self.clip = float(arrays["obs_clip"])
        self.rate_scale = arrays["rate_scale"]
        self.obs_dim = int(self.mean.shape[0])
        lstm = [d for d in self.layers if d["kind"] == "lstm"]
        #: the network's dtype (float32 or float64)
        self.dtype = network_dtype(arrays)
        #: recurrent state shape per vehicle: (layers, hidden)
        self.state_shape = (len(lstm), int(lstm[0]["hidden"]) if lstm else 0)


def step(p: NumpyPolicy, obs: np.ndarray, h: np.ndarray, c: np.ndarray
         ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """One guidance step for N vehicles.

    Args:
        p: the policy.
        obs: (N, obs_dim) raw observations [SI units, manifest order].
        h, c: (layers, N, hidden) recurrent state in ``p.dtype`` (zeros at an episode's
            first step).

    Returns:
        ``(action, rate_cmd, h, c)``: action (N, 2) in [-1, 1]; rate_cmd (N, 2) bank and
        angle-of-attack rate commands [rad/s]; the new state.
    """
    x = normalise(obs, p.mean, p.std, p.clip, p.dtype)
    a = p.arrays
    hs: list[np.ndarray] = []
    cs: list[np.ndarray] = []
    for layer in p.layers:
        n = layer["name"]
        if layer["kind"] == "lstm":
            k = len(hs)
            x, c_k = lstm_cell(x, h[k], c[k], a[f"{n}.W_ih"], a[f"{n}.W_hh"], a[f"{n}.b_ih"],
                               a[f"{n}.b_hh"])
            hs.append(x)
            cs.append(c_k)
        else:
            x = dense(x, a[f"{n}.W"], a[f"{n}.b"], layer["activation"])
    action = np.clip(x, -1.0, 1.0)
    return action, action * p.rate_scale.astype(p.dtype), np.stack(hs), np.stack(cs)


def load_npz(path: str | Path) -> NumpyPolicy:
    """Read ``policy.npz`` (no pickles).

    Raises:
        ValueError: not such a file, or one lacking an array (named).
    """
    try:
        with np.load(path, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
    except (OSError, ValueError) as exc:
        raise ValueError(f"{path}: not a readable policy.npz ({exc})") from None
    missing = [k for k in ("layout", "obs_mean", "obs_std", "obs_clip", "rate_scale")
               if k not in arrays]
    if missing:
        raise ValueError(f"{path}: missing array(s) {', '.join(missing)}")
    p = NumpyPolicy(arrays)
    need = [f"{d['name']}.{k}" for d in p.layers
            for k in (("W_ih", "W_hh", "b_ih", "b_hh") if d["kind"] == "lstm" else ("W", "b"))]
    missing = [k for k in need if k not in arrays]
    if missing:
        raise ValueError(f"{path}: missing array(s) {', '.join(missing)}")
    return p


class RecurrentFlight:
    """The recurrent-state bookkeeping of an exported policy flying a batch of envs.

    Both export controllers (NumPy here, ONNX Runtime in
    :mod:`hgg.learn.export.onnx_controller`) keep (h, c) between guidance steps, zero it for
    rows whose episode starts, and refit it when the batch size changes; they differ only in
    :meth:`_forward`. Subclasses set ``obs_dim``, ``state_shape`` (layers, hidden) and, for a
    float64 network, ``state_dtype``.
    """

    act_dim = 2
    obs_dim: int
    state_shape: tuple[int, int]
    #: dtype of h and c (the network's)
    state_dtype: np.dtype = np.dtype(np.float32)

    def __init__(self) -> None:
        self._h: np.ndarray = np.zeros((0, 0, 0), np.float32)
        self._c: np.ndarray = self._h

    def reset(self, num_envs: int) -> None:
        """Zero the recurrent state of ``num_envs`` new episodes."""
        layers, hidden = self.state_shape
        self._h = np.zeros((layers, num_envs, hidden), self.state_dtype)
        self._c = np.zeros_like(self._h)

    def act(self, obs: np.ndarray, env: Any, episode_start: np.ndarray) -> np.ndarray:
        """Actions (N, 2) in [-1, 1]; rows with ``episode_start`` set begin from a zero state."""
        obs = np.asarray(obs)
        if obs.ndim != 2 or obs.shape[1] != self.obs_dim:
            raise ValueError(f"expected observations of shape (N, {self.obs_dim}), got {obs.shape}")
        if self._h.ndim != 3 or self._h.shape[1] != obs.shape[0]:
            self.reset(obs.shape[0])
        dt = self.state_dtype
        keep = (1.0 - np.asarray(episode_start, dt).reshape(1, -1, 1)).astype(dt)
        action, self._h, self._c = self._forward(obs, keep * self._h, keep * self._c)
        return action

    def _forward(self, obs: np.ndarray, h: np.ndarray,
                 c: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(action, h, c) of one guidance step from the masked state."""
        raise NotImplementedError


class NumpyController(RecurrentFlight):
    """``policy.npz`` flying a batch of envs (a :class:`hgg.envs.controller.Controller`).

    Args:
        policy: the loaded arrays.
        name: label used in reports.
        observation: the observation settings the policy was trained with (from the manifest).
        path: the file flown (provenance).
    """

    def __init__(self, policy: NumpyPolicy, name: str = "meta-RL (numpy)",
                 observation: dict[str, Any] | None = None, path: Path | None = None) -> None:
        super().__init__()
        self.policy = policy
        self.obs_dim = policy.obs_dim
        self.state_shape = policy.state_shape
        self.state_dtype = policy.dtype
        self.name = name
        self.observation = dict(observation or {})
        self.path = path

    def _forward(self, obs: np.ndarray, h: np.ndarray,
                 c: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        action, _, h, c = step(self.policy, obs, h, c)
        return action, h, c
