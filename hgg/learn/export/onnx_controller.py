"""Flying ``policy.onnx`` with ONNX Runtime (one thread), and loading either export file.

No torch here. :func:`load_export` is what ``--controller onnx`` / ``--controller numpy``
build: it checks the manifest's digest, the graph's inputs and the observation size.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from hgg.learn.export.manifest import ManifestError, check_file
from hgg.learn.export.numpy_forward import NumpyController, RecurrentFlight, load_npz

__all__ = ["ExportLoadError", "OnnxController", "load_export", "ort_session"]

REQUIRED_INPUTS = ("obs", "h_in", "c_in")
REQUIRED_OUTPUTS = ("action", "h_out", "c_out")
STATE_TYPES: dict[str, np.dtype] = {"tensor(float)": np.dtype(np.float32),
                                    "tensor(double)": np.dtype(np.float64)}
"""ONNX Runtime's name of the state inputs' type -> the dtype fed (the network's)."""


class ExportLoadError(RuntimeError):
    """An export file that cannot be flown (named what is wrong)."""


def ort_session(path: str | Path) -> Any:
    """An ONNX Runtime session on one thread (as on a flight computer's single core)."""
    import onnxruntime as ort

    opts = ort.SessionOptions()
    opts.intra_op_num_threads = 1
    opts.inter_op_num_threads = 1
    opts.execution_mode = ort.ExecutionMode.ORT_SEQUENTIAL
    return ort.InferenceSession(str(path), sess_options=opts, providers=["CPUExecutionProvider"])


class OnnxController(RecurrentFlight):
    """``policy.onnx`` flying a batch of envs (a :class:`hgg.envs.controller.Controller`).

    Args:
        path: the ``.onnx`` file.
        name: label used in reports.
        observation: observation settings the policy was trained with (from the manifest).

    Raises:
        ExportLoadError: not an ONNX model, or one lacking an input or output (named), or
            with an observation input that is not (N, obs_dim), or a state that is neither
            float32 nor float64.
    """

    def __init__(self, path: Path, name: str = "meta-RL (onnx)",
                 observation: dict[str, Any] | None = None) -> None:
        super().__init__()
        try:
            self.session = ort_session(path)
        except Exception as exc:  # onnxruntime raises its own exception kinds
            raise ExportLoadError(f"{path}: not a loadable ONNX model ({exc})") from None
        inputs = {i.name: i for i in self.session.get_inputs()}
        outputs = {o.name for o in self.session.get_outputs()}
        for kind, want, have in (("input", REQUIRED_INPUTS, inputs),
                                 ("output", REQUIRED_OUTPUTS, outputs)):
            missing = [n for n in want if n not in have]
            if missing:
                raise ExportLoadError(f"{path}: the graph has no {kind} {', '.join(missing)} "
                                      f"(an hgg export has inputs {', '.join(REQUIRED_INPUTS)})")
        shape = inputs["obs"].shape
        if len(shape) != 2 or not isinstance(shape[1], int):
            raise ExportLoadError(f"{path}: input obs has shape {shape}, not (N, obs_dim)")
        self.obs_dim = int(shape[1])
        hshape = inputs["h_in"].shape
        self.state_shape = (int(hshape[0]), int(hshape[2]))
        htype = inputs["h_in"].type
        if htype not in STATE_TYPES:
            raise ExportLoadError(f"{path}: input h_in is a {htype}, not float32 or float64")
        #: the graph's state dtype, fed as h_in and c_in (float32 or float64 exports)
        self.state_dtype = STATE_TYPES[htype]
        self.name, self.path = name, path
        self.observation = dict(observation or {})

    def _forward(self, obs: np.ndarray, h: np.ndarray,
                 c: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        feed = {"obs": np.asarray(obs, np.float64), "h_in": h, "c_in": c}
        action, h_out, c_out = self.session.run(["action", "h_out", "c_out"], feed)
        return np.asarray(action), h_out, c_out


EXPORT_SUFFIX: dict[str, str] = {"onnx": ".onnx", "numpy": ".npz"}
"""Controller kind -> the export file it flies (``policy<suffix>``)."""


def export_path(kind: str, path: str | Path | None) -> Path:
    """The export file of ``kind`` that ``--model`` names: the file, or ``policy<suffix>``
    inside a folder.

    Raises:
        ExportLoadError: no path, or no such file.
    """
    suffix = EXPORT_SUFFIX[kind]
    if path is None:
        raise ExportLoadError(f"--controller {kind} needs --model DIR/policy{suffix} "
                              "(written by `hgg export`)")
    p = Path(path)
    if p.is_dir():
        p = p / f"policy{suffix}"
    if not p.is_file():
        raise ExportLoadError(f"{p}: no such file (write it with `hgg export --model ... "
                              "--out DIR`)")
    return p


def load_export(kind: str, path: str | Path | None, precision: str | None = None) -> Any:
    """The controller of an export file: ``kind`` ``"onnx"`` (policy.onnx) or ``"numpy"``
    (policy.npz). The manifest beside it, when there is one, must list the file with the same
    sha256; its observation settings are those flown.

    Args:
        kind: ``"onnx"`` or ``"numpy"``.
        path: the file, or the export folder holding it.
        precision: ``"float32"`` or ``"float64"`` to require the file's network to compute in
            that dtype; None flies it in whatever dtype it was written.

    Raises:
        ExportLoadError: no such file, a digest mismatch, a file that cannot be flown, or one
            of another precision than asked.
    """
    p = export_path(kind, path)
    try:
        manifest = check_file(p)
    except ManifestError as exc:
        raise ExportLoadError(str(exc)) from None
    observation = (manifest or {}).get("observation", {}).get("settings", {})
    source = (manifest or {}).get("source", {}).get("name", p.parent.name)
    ctrl: RecurrentFlight
    if kind == "onnx":
        ctrl = OnnxController(p, f"{source} (onnx)", observation)
    else:
        try:
            policy = load_npz(p)
        except ValueError as exc:
            raise ExportLoadError(str(exc)) from None
        ctrl = NumpyController(policy, f"{source} (numpy)", observation, p)
    if precision is not None and ctrl.state_dtype.name != precision:
        raise ExportLoadError(f"{p}: a {ctrl.state_dtype.name} export, not {precision} (write "
                              f"one with `hgg export --dtype {precision}`)")
    return ctrl
