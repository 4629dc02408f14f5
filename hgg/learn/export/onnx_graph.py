"""``policy.onnx``: the arrays of ``policy.npz`` as one ONNX graph, built node by node.

The graph is written with :mod:`onnx.helper` from the same arrays as the NumPy reference
(:mod:`hgg.learn.export.numpy_forward`), op for op: the normaliser in float64 (Sub, Div,
Max, Min, Cast), dense layers as Gemm plus activation, and the LSTM cell spelled out
(Gemm, Add, Split, Sigmoid, Tanh, Mul) in PyTorch's gate order, so no gate reordering can go
wrong and any runtime with these basic ops runs it. The batch axis is free (``N``).

Inputs: ``obs`` (N, obs_dim) float64 raw observations; ``h_in``, ``c_in`` (layers, N, hidden)
in the network's dtype. Outputs: ``action`` (N, 2) in [-1, 1]; ``rate_cmd`` (N, 2) [rad/s];
``h_out``, ``c_out`` like the inputs; all in the network's dtype, which is that of the arrays'
weights: float32 as trained, or float64 (``hgg export --dtype float64``).
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper

from hgg.learn.export.numpy_forward import network_dtype

__all__ = ["INPUTS", "IR_VERSION", "OPSET", "OUTPUTS", "TENSOR_TYPES", "build_model"]

OPSET = 17
"""ONNX opset of the graph (default domain)."""
IR_VERSION = 8
"""ONNX IR version written (read by ONNX Runtime 1.10 and later)."""
INPUTS = ("obs", "h_in", "c_in")
OUTPUTS = ("action", "rate_cmd", "h_out", "c_out")
TENSOR_TYPES: dict[np.dtype, int] = {np.dtype(np.float32): TensorProto.FLOAT,
                                     np.dtype(np.float64): TensorProto.DOUBLE}
"""ONNX element type of each network dtype."""


class _Graph:
    """Nodes and constants being collected, with unique names."""

    def __init__(self, dtype: np.dtype) -> None:
        self.nodes: list[onnx.NodeProto] = []
        self.inits: list[onnx.TensorProto] = []
        #: the network's dtype: that of constants given no other
        self.dtype = dtype

    def const(self, name: str, value: Any, dtype: Any = None) -> str:
        dtype = self.dtype if dtype is None else dtype
        self.inits.append(numpy_helper.from_array(np.asarray(value, dtype), name))
        return name

    def op(self, op: str, inputs: list[str], out: str, **attrs: Any) -> str:
        self.nodes.append(helper.make_node(op, inputs, [out], name=out, **attrs))
        return out

    def ops(self, op: str, inputs: list[str], outs: list[str], **attrs: Any) -> list[str]:
        self.nodes.append(helper.make_node(op, inputs, outs, name=outs[0], **attrs))
        return outs


def _normaliser(g: _Graph, a: dict[str, np.ndarray]) -> str:
    """clip((obs - mean) / std) in float64, then the network's dtype (as the trained
    controller; in float64 the Cast is a no-op)."""
    clip = float(a["obs_clip"])
    centred = g.op("Sub", ["obs", g.const("obs_mean", a["obs_mean"], np.float64)], "centred")
    z = g.op("Div", [centred, g.const("obs_std", a["obs_std"], np.float64)], "z_raw")
    z = g.op("Max", [z, g.const("neg_clip", -clip, np.float64)], "z_low")
    z = g.op("Min", [z, g.const("pos_clip", clip, np.float64)], "z_clipped")
    return g.op("Cast", [z], "x0", to=TENSOR_TYPES[g.dtype])


def _dense(g: _Graph, x: str, layer: dict[str, Any], a: dict[str, np.ndarray]) -> str:
    n = layer["name"]
    y = g.op("Gemm", [x, g.const(f"{n}.W", a[f"{n}.W"]), g.const(f"{n}.b", a[f"{n}.b"])],
             f"{n}.pre", transB=1)
    act = layer["activation"]
    if act == "identity":
        return y
    return g.op({"tanh": "Tanh", "relu": "Relu"}[act], [y], f"{n}.out")


def _lstm(g: _Graph, x: str, k: int, layer: dict[str, Any], a: dict[str, np.ndarray]
          ) -> tuple[str, str]:
    """One LSTM step of stacked layer ``k``; returns its new (h, c) names, each (N, H)."""
    n, hidden = layer["name"], int(layer["hidden"])
    idx = g.const(f"{n}.k", [k], np.int64)
    h = g.op("Squeeze", [g.op("Gather", ["h_in", idx], f"{n}.h3", axis=0),
                         g.const(f"{n}.ax0", [0], np.int64)], f"{n}.h")
    c = g.op("Squeeze", [g.op("Gather", ["c_in", idx], f"{n}.c3", axis=0), f"{n}.ax0"],
             f"{n}.c")
    gx = g.op("Gemm", [x, g.const(f"{n}.W_ih", a[f"{n}.W_ih"]),
                       g.const(f"{n}.b_ih", a[f"{n}.b_ih"])], f"{n}.gx", transB=1)
    gh = g.op("Gemm", [h, g.const(f"{n}.W_hh", a[f"{n}.W_hh"]),
                       g.const(f"{n}.b_hh", a[f"{n}.b_hh"])], f"{n}.gh", transB=1)
    gates = g.op("Add", [gx, gh], f"{n}.gates")
    i, f, gg, o = g.ops("Split", [gates, g.const(f"{n}.split", [hidden] * 4, np.int64)],
                        [f"{n}.{s}" for s in "ifgo"], axis=1)
    fc = g.op("Mul", [g.op("Sigmoid", [f], f"{n}.sf"), c], f"{n}.fc")
    ig = g.op("Mul", [g.op("Sigmoid", [i], f"{n}.si"), g.op("Tanh", [gg], f"{n}.tg")], f"{n}.ig")
    c_new = g.op("Add", [fc, ig], f"{n}.c_new")
    h_new = g.op("Mul", [g.op("Sigmoid", [o], f"{n}.so"), g.op("Tanh", [c_new], f"{n}.tc")],
                 f"{n}.h_new")
    return h_new, c_new


def _stack(g: _Graph, names: list[str], out: str) -> str:
    """(N, H) per layer -> (layers, N, H)."""
    ax = g.const(f"{out}.ax0", [0], np.int64)
    parts = [g.op("Unsqueeze", [s, ax], f"{s}.3") for s in names]
    return g.op("Concat", parts, out, axis=0)


def build_model(a: dict[str, np.ndarray], doc: str = "") -> onnx.ModelProto:
    """The ONNX model of one policy's arrays (:func:`hgg.learn.export.weights.actor_arrays`).

    Raises:
        onnx.checker.ValidationError: a malformed graph (a bug).
    """
    layers = json.loads(str(a["layout"]))
    obs_dim = int(a["obs_mean"].shape[0])
    lstm = [d for d in layers if d["kind"] == "lstm"]
    n_layers, hidden = len(lstm), int(lstm[0]["hidden"])
    dtype = network_dtype(a)
    elem = TENSOR_TYPES[dtype]
    g = _Graph(dtype)
    x = _normaliser(g, a)
    hs: list[str] = []
    cs: list[str] = []
    for layer in layers:
        if layer["kind"] == "lstm":
            x, c = _lstm(g, x, len(hs), layer, a)
            hs.append(x)
            cs.append(c)
        else:
            x = _dense(g, x, layer, a)
    lo, hi = g.const("act_low", -1.0), g.const("act_high", 1.0)
    action = g.op("Min", [g.op("Max", [x, lo], "action_low"), hi], "action")
    g.op("Mul", [action, g.const("rate_scale", a["rate_scale"])], "rate_cmd")
    _stack(g, hs, "h_out")
    _stack(g, cs, "c_out")
    state: list[int | str] = [n_layers, "N", hidden]
    inputs = [helper.make_tensor_value_info("obs", TensorProto.DOUBLE, ["N", obs_dim]),
              helper.make_tensor_value_info("h_in", elem, state),
              helper.make_tensor_value_info("c_in", elem, state)]
    outputs = [helper.make_tensor_value_info("action", elem, ["N", 2]),
               helper.make_tensor_value_info("rate_cmd", elem, ["N", 2]),
               helper.make_tensor_value_info("h_out", elem, state),
               helper.make_tensor_value_info("c_out", elem, state)]
    graph = helper.make_graph(g.nodes, "hgg_actor", inputs, outputs, g.inits)
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", OPSET)],
                              producer_name="hgg export", doc_string=doc)
    model.ir_version = IR_VERSION
    onnx.checker.check_model(model)
    return model
