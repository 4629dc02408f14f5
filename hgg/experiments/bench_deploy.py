"""Latency of one guidance step of the exported policy: torch, ONNX Runtime, NumPy (float32
exports, and float64 ones: ``hgg export --dtype float64``).

One observation per call, one thread, the recurrent state carried from call to call, as a
flight computer runs the policy. The observations are those of real flights (the shipped
policy flying Optim episodes), replayed several times. Each figure is the time of one call:
``PolicyController.act`` (torch, the evaluation's controller), ``session.run`` on
``policy.onnx`` (ONNX Runtime) and :func:`hgg.learn.export.numpy_forward.step` (NumPy).
Part of ``make bench`` (:mod:`hgg.experiments.bench`); a measurement, it asserts nothing.
"""

from __future__ import annotations

import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["TARGET_P99_MS", "flight_observations", "run"]

TARGET_P99_MS = 0.1
"""The issue's target for ONNX Runtime and NumPy: p99 of one guidance step [ms]."""

Caller = Callable[[np.ndarray, bool], Any]
"""One guidance step of one vehicle: (obs (1, obs_dim), episode start) -> action."""


def flight_observations(ctrl: Any, episodes: int = 4) -> tuple[np.ndarray, np.ndarray]:
    """Raw observations (T, obs_dim), float64 as the graph takes them, and episode starts
    (T,) of ``episodes`` flights."""
    from hgg.envs.vec import GlideVecEnv
    from hgg.model.scenarios import scenario_for

    env = GlideVecEnv(1, scenario_for(ctrl, "Optim"), seed=10_000_000)
    obs: Any = env.reset()
    starts, out_o, out_s = np.ones(1, bool), [], []
    ctrl.reset(1)
    done = 0
    while done < episodes:
        out_o.append(obs[0].copy())
        out_s.append(bool(starts[0]))
        obs, _r, dones, _i = env.step(ctrl.act(obs, env, starts))
        starts = dones
        done += int(dones[0])
    env.close()
    return np.array(out_o, np.float64), np.array(out_s)


def _time_calls(call: Caller, obs: np.ndarray, starts: np.ndarray,
                repeats: int) -> np.ndarray:
    """Seconds of each call over ``repeats`` replays (after one untimed warm-up replay)."""
    times = []
    for r in range(repeats + 1):
        for o, s in zip(obs, starts, strict=True):
            t = time.perf_counter_ns()
            call(o[None], s)
            if r:
                times.append(time.perf_counter_ns() - t)
    return np.array(times) * 1e-9


def _export_callers(folder: Path, label: str = "") -> dict[str, tuple[Caller, Path]]:
    """ONNX Runtime and NumPy one-step functions of the export in ``folder`` (state in its
    dtype, kept between calls), with the model file each reads."""
    from hgg.learn.export.numpy_forward import load_npz, step
    from hgg.learn.export.onnx_controller import ort_session

    npol = load_npz(folder / "policy.npz")
    sess = ort_session(folder / "policy.onnx")
    layers, hidden = npol.state_shape
    zero = np.zeros((layers, 1, hidden), npol.dtype)
    st: dict[str, Any] = {"ort": (zero, zero), "np": (zero, zero)}

    def ort_call(o: np.ndarray, s: bool) -> Any:
        h, c = (zero, zero) if s else st["ort"]
        a, _r, h, c = sess.run(None, {"obs": o, "h_in": h, "c_in": c})
        st["ort"] = (h, c)
        return a

    def np_call(o: np.ndarray, s: bool) -> Any:
        h, c = (zero, zero) if s else st["np"]
        a, _r, h, c = step(npol, o, h, c)
        st["np"] = (h, c)
        return a

    return {f"ONNX Runtime{label} (policy.onnx)": (ort_call, folder / "policy.onnx"),
            f"NumPy{label} (policy.npz)": (np_call, folder / "policy.npz")}


def _callers(folder: Path, ctrl: Any) -> dict[str, tuple[Caller, Path]]:
    """Every timed one-step function: torch, then the float32 export in ``folder``, then the
    float64 one in ``folder/float64``."""

    def torch_call(o: np.ndarray, s: bool) -> Any:
        return ctrl.act(o, None, np.array([s]))

    return {"torch (PolicyController.act)": (torch_call, folder / "policy.pt"),
            **_export_callers(folder), **_export_callers(folder / "float64", " float64")}


def run(model: str | Path | None = None, repeats: int = 10) -> list[dict[str, Any]]:
    """Rows: runtime, calls, p50/p99/max [ms], model file and its size [bytes]."""
    import shutil

    import torch as th

    from hgg.learn.export.write import export_for_flight
    from hgg.learn.policy_io import SHIPPED_MODEL_DIR, load_policy

    th.set_num_threads(1)
    src = Path(model) if model is not None else SHIPPED_MODEL_DIR
    ctrl = load_policy(src)
    obs, starts = flight_observations(ctrl)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        export_for_flight(src, folder)
        export_for_flight(src, folder / "float64", "float64")
        if (src / "policy.pt").is_file():
            shutil.copy(src / "policy.pt", folder / "policy.pt")
        for name, (call, path) in _callers(folder, ctrl).items():
            ctrl.reset(1)
            t = _time_calls(call, obs, starts, repeats) * 1e3
            rows.append({"runtime": name, "calls": int(t.size),
                         "p50_ms": float(np.percentile(t, 50)),
                         "p99_ms": float(np.percentile(t, 99)), "max_ms": float(t.max()),
                         "model_file": path.relative_to(folder).as_posix(),
                         "model_bytes": path.stat().st_size if path.is_file() else None})
    return rows


def markdown(rows: list[dict[str, Any]]) -> str:
    """The latency table, and the target's verdict for ONNX Runtime and NumPy."""
    out = ("| runtime | calls | p50 (ms) | p99 (ms) | max (ms) | model file | bytes |\n"
           "|---|---|---|---|---|---|---|\n")
    for r in rows:
        out += (f"| {r['runtime']} | {r['calls']} | {r['p50_ms']:.4f} | {r['p99_ms']:.4f} | "
                f"{r['max_ms']:.3f} | {r['model_file']} | {r['model_bytes']} |\n")
    verdict = ", ".join(
        f"{r['runtime'].split(' (')[0]} {'met' if r['p99_ms'] <= TARGET_P99_MS else 'not met'}"
        for r in rows if not r["runtime"].startswith("torch"))
    return out + f"\nTarget p99 <= {TARGET_P99_MS} ms per guidance step: {verdict}.\n"
