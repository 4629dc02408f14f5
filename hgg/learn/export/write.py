"""``hgg export``: a loaded policy -> ``policy.onnx``, ``policy.npz`` and ``manifest.json``.

After writing, the three forms (torch, ONNX Runtime, NumPy) are run side by side on a few
hundred steps of observations drawn around the normaliser's mean, and the export is refused
if any action differs by more than :data:`SELF_CHECK_TOL` (the full, flown equivalence test
is ``tests/test_export.py``). A float64 export is checked against torch in float64 (the same
policy with its parameters cast: :meth:`PolicyController.with_precision`).
"""

from __future__ import annotations

import json
import platform
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np
import torch as th

from hgg.common.provenance import file_digest
from hgg.learn.export.manifest import (
    FORMAT,
    MANIFEST,
    action_fields,
    observation_fields,
    sha256,
)
from hgg.learn.export.numpy_forward import RESET_RULE, NumpyController, NumpyPolicy
from hgg.learn.export.onnx_graph import INPUTS, IR_VERSION, OPSET, OUTPUTS, build_model
from hgg.learn.export.weights import DTYPES, actor_arrays
from hgg.learn.policy_io import PolicyController, PolicyLoadError, load_policy
from hgg.model.params import observation_settings
from hgg.model.scenarios import scenario_for

__all__ = ["SELF_CHECK_TOL", "export_for_flight", "self_check"]

SELF_CHECK_TOL = 1e-5
"""Largest action difference between torch and either export that the self-check accepts."""


def _versions() -> dict[str, str | None]:
    out: dict[str, str | None] = {"python": platform.python_version()}
    for dist in ("hgg", "numpy", "torch", "onnx", "onnxruntime", "stable_baselines3",
                 "sb3-contrib"):
        try:
            out[dist] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            out[dist] = None
    return out


def self_check(ctrl: PolicyController, onnx_path: Path, arrays: dict[str, np.ndarray],
               steps: int = 200, n: int = 4, seed: int = 0) -> float:
    """Largest |action| difference of ONNX Runtime and NumPy from torch over ``steps`` steps of
    ``n`` envs fed random observations (mean +- 2 std), with an episode start half-way."""
    from hgg.learn.export.onnx_controller import OnnxController

    rng = np.random.default_rng(seed)
    ort_c = OnnxController(onnx_path)
    np_c = NumpyController(NumpyPolicy(arrays))
    mean, std = arrays["obs_mean"], arrays["obs_std"]
    for c in (ctrl, ort_c, np_c):
        c.reset(n)
    worst = 0.0
    for t in range(steps):
        obs = mean + std * rng.uniform(-2.0, 2.0, (n, mean.shape[0]))
        starts = np.full(n, t in (0, steps // 2))
        ref = ctrl.act(obs, None, starts)
        for c in (ort_c, np_c):
            worst = max(worst, float(np.abs(c.act(obs, None, starts) - ref).max()))
    return worst


def _manifest(ctrl: PolicyController, model: Path, arrays: dict[str, np.ndarray],
              out: Path, max_diff: float, dtype: str) -> dict[str, Any]:
    s = scenario_for(ctrl, "Optim")
    layers = json.loads(str(arrays["layout"]))
    lstm = [d for d in layers if d["kind"] == "lstm"]
    source = ctrl.path if ctrl.path is not None else model
    return {
        "format": FORMAT,
        "dtype": dtype,
        "source": {"model": str(model), "flown_file": str(source), "name": ctrl.name,
                   "model_sha256": file_digest(source)},
        "files": {name: {"sha256": sha256(out / name), "bytes": (out / name).stat().st_size}
                  for name in ("policy.onnx", "policy.npz")},
        "onnx": {"opset": OPSET, "ir_version": IR_VERSION, "inputs": list(INPUTS),
                 "outputs": list(OUTPUTS), "obs_dtype": "float64", "state_dtype": dtype},
        "observation": {"settings": observation_settings(s),
                        "fields": observation_fields(s),
                        "normaliser": {"mean": arrays["obs_mean"].tolist(),
                                       "std": arrays["obs_std"].tolist(),
                                       "clip": float(arrays["obs_clip"]),
                                       "rule": "z = clip((obs - mean) / std, -clip, clip) in "
                                               f"float64, then {dtype} (inside the graph)"}},
        "action": {"fields": action_fields(s), "deterministic": True,
                   "clip": [-1.0, 1.0]},
        "guidance_period_s": s.simulation.guidance_period_s,
        "recurrent_state": {"names": ["h", "c"], "layers": len(lstm),
                            "hidden": int(lstm[0]["hidden"]), "shape": [len(lstm), "N",
                                                                        int(lstm[0]["hidden"])],
                            "initial": "zeros", "reset": RESET_RULE},
        "layers": layers,
        "self_check_max_abs_action_diff": max_diff,
        "versions": _versions(),
    }


def export_for_flight(model: str | Path | None, out: str | Path,
                      dtype: str = "float32") -> dict[str, Any]:
    """Write the three export files of a policy into ``out`` (created) and return the manifest.

    Args:
        model: anything :func:`hgg.learn.policy_io.load_policy` reads (None: the shipped one).
        out: the export folder.
        dtype: the network's dtype in both files: ``"float32"`` (as trained) or
            ``"float64"`` (the parameters cast exactly; every layer then computes in double).

    Raises:
        PolicyLoadError: the model cannot be loaded or represented, or the written export
            does not reproduce it (self-check).
        ValueError: an unknown dtype.
    """
    if dtype not in DTYPES:
        raise ValueError(f"unknown export dtype {dtype!r}; use {', '.join(DTYPES)}")
    ctrl = load_policy(model)
    from hgg.learn.policy_io import SHIPPED_MODEL_DIR

    src = Path(model) if model is not None else SHIPPED_MODEL_DIR
    s = scenario_for(ctrl, "Optim")
    scale = np.radians([s.actuator.bank_rate_max_deg_s, s.actuator.aoa_rate_max_deg_s])
    arrays = actor_arrays(ctrl, scale, str(src), dtype)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    np.savez(out / "policy.npz", **arrays)  # type: ignore[arg-type]
    proto = build_model(arrays, doc=f"hgg export of {src} (see manifest.json)")
    (out / "policy.onnx").write_bytes(proto.SerializeToString())
    with th.no_grad():
        worst = self_check(ctrl.with_precision(dtype), out / "policy.onnx", arrays)
    if not worst <= SELF_CHECK_TOL:
        for name in ("policy.npz", "policy.onnx"):
            (out / name).unlink()
        raise PolicyLoadError(f"{src}: the export differs from the torch policy by {worst:.3g} "
                              f"(> {SELF_CHECK_TOL}); not written")
    manifest = _manifest(ctrl, src, arrays, out, worst, dtype)
    (out / MANIFEST).write_text(json.dumps(manifest, indent=2) + "\n")
    return manifest
