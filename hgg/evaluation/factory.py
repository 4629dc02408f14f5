"""Building controllers by kind, sending them to workers, and refusing ones that do not fit."""

from __future__ import annotations

import contextlib
import dataclasses
import importlib
from pathlib import Path
from typing import Any

from hgg.common.errors import ModelRefusedError, UsageError
from hgg.common.provenance import file_digest
from hgg.model.params import ParameterError, Scenario, observation_size, observation_size_of

__all__ = ["OBS_DIM", "BENCH_KIND", "EXPORT_KINDS", "ControllerSpec", "ModelMismatchError", "build_checked", "build_controller",
           "check_controller", "check_controller_choice", "load_errors",
           "controller_provenance"]

OBS_DIM = observation_size(Scenario())
"""Observation size of the env with the default settings (Eq. 19: 9 elements)."""
BENCH_KIND = "hgg.evaluation.benchmark:BenchPolicy"
"""The factory behind ``--controller bench``."""
LQR_MISSIONS = ("lat0", "lat30", "nearest")
"""Reference names :func:`hgg.baselines.lqr.tracker.make_lqr_controller` takes besides a file."""
NPC_VARIANTS = ("filters", "no-filters")
"""``--model`` values of the NPC (:func:`hgg.baselines.npc.make_npc_controller`)."""
EXPORT_KINDS = ("onnx", "numpy")  # their files: hgg.learn.export.onnx_controller.EXPORT_SUFFIX
"""Kinds that fly an ``hgg export`` file (:func:`hgg.learn.export.onnx_controller.load_export`),
with the file's suffix."""


class ModelMismatchError(ValueError):
    """The controller was built for a different observation or action layout."""


@dataclasses.dataclass(frozen=True)
class ControllerSpec:
    """A recipe for a controller that each worker process can follow on its own.

    Attributes:
        kind: ``"policy"`` (:func:`hgg.learn.policy_io.load_policy`), ``"lqr"``
            (:func:`hgg.baselines.lqr.tracker.make_lqr_controller`), ``"npc"``
            (:func:`hgg.baselines.npc.make_npc_controller`, ``path`` its variant), ``"onnx"`` /
            ``"numpy"`` (an ``hgg export`` file: ``policy.onnx`` with ONNX Runtime,
            ``policy.npz`` with the NumPy forward pass) or ``"module:callable"``, a
            factory called with ``path`` (or no argument when ``path`` is None).
        path: the model file for a policy, the reference for the LQR, the factory's argument.
        precision: for ``"policy"``, ``"float64"`` flies the network with its parameters cast
            to float64 (:meth:`hgg.learn.policy_io.PolicyController.with_precision`: the
            reference of a float64 export); for ``"onnx"`` / ``"numpy"``, the dtype the file
            must have. None: float32 for a policy, the file's own for an export.
    """

    kind: str = "policy"
    path: str | None = None
    precision: str | None = None

    def build(self) -> Any:
        """Build the controller (imports its module on demand)."""
        return build_controller(self.kind, self.path, self.precision)


def build_controller(kind: str = "policy", path: str | None = None,
                     precision: str | None = None) -> Any:
    """Build a controller by kind; see :class:`ControllerSpec`.

    Raises:
        ValueError: unknown kind, or a precision for a kind that has none.
        ImportError: the controller's module is not available.
    """
    if precision is not None and kind not in ("policy", *EXPORT_KINDS):
        raise ValueError(f"controller kind {kind!r} takes no precision (only 'policy', "
                         "'onnx' and 'numpy' do)")
    if kind == "policy":
        from hgg.learn.policy_io import load_policy

        ctrl = load_policy(path)
        return ctrl if precision is None else ctrl.with_precision(precision)
    if kind == "lqr":
        from hgg.baselines.lqr.tracker import make_lqr_controller

        return make_lqr_controller(path)
    if kind == "npc":
        from hgg.baselines.npc import make_npc_controller

        return make_npc_controller(path)
    if kind in EXPORT_KINDS:
        # torch-free: the export's own loader (NumPy, and ONNX Runtime for "onnx")
        from hgg.learn.export.onnx_controller import load_export

        return load_export(kind, path, precision)
    if ":" in kind:
        mod_name, _, attr = kind.partition(":")
        factory = getattr(importlib.import_module(mod_name), attr)
        return factory() if path is None else factory(path)
    raise ValueError(f"unknown controller kind {kind!r}; use 'policy', 'lqr', 'npc', 'onnx', "
                     "'numpy' or 'module:factory'")


def check_controller_choice(kind: str, path: str | None) -> ControllerSpec:
    """Check a ``--controller`` / ``--model`` pair without building anything heavy.

    ``bench`` becomes :data:`BENCH_KIND`. A ``module:factory`` is imported (so a typo is
    caught before any episode), a policy or LQR model file must exist.

    Returns:
        The spec to build.

    Raises:
        UsageError: an unknown kind or a factory that cannot be imported.
        ModelRefusedError: a model path that cannot be the model of that kind.
    """
    if kind == "bench":
        kind = BENCH_KIND
    if kind == "policy":
        if path is not None and not Path(path).exists():
            raise ModelRefusedError(f"{path}: no such policy file or folder")
        return ControllerSpec(kind, path)
    if kind == "lqr":
        if path is not None and path not in LQR_MISSIONS:
            p = Path(path)
            if p.is_dir():
                raise ModelRefusedError(
                    f"{path} is a folder (a policy?); the LQR takes a reference .npz written "
                    f"by `hgg reference` or one of {', '.join(LQR_MISSIONS)}")
            if not p.is_file():
                raise ModelRefusedError(
                    f"{path}: no such LQR reference; give a reference .npz written by "
                    f"`hgg reference` or one of {', '.join(LQR_MISSIONS)}")
        return ControllerSpec(kind, path)
    if kind == "npc":
        if path is not None and path not in NPC_VARIANTS:
            raise ModelRefusedError(f"--model {path}: the NPC takes no model file; give one of "
                                    f"{', '.join(NPC_VARIANTS)} or nothing")
        return ControllerSpec(kind, path)
    if kind in EXPORT_KINDS:
        _check_export_file(kind, path)
        return ControllerSpec(kind, path)
    mod_name, sep, attr = kind.partition(":")
    if not sep or not mod_name or not attr:
        raise UsageError(f"unknown controller {kind!r}; valid: policy, lqr, bench, npc, onnx, "
                         "numpy or module:factory")
    try:
        module = importlib.import_module(mod_name)
    except ImportError as exc:
        raise UsageError(f"controller {kind!r}: cannot import module {mod_name!r} ({exc})"
                         ) from exc
    if not callable(getattr(module, attr, None)):
        raise UsageError(f"controller {kind!r}: module {mod_name!r} has no callable {attr!r}")
    return ControllerSpec(kind, path)


def _check_export_file(kind: str, path: str | None) -> None:
    """Refuse a ``--model`` that cannot be the export file of ``kind`` (before any flight).

    Raises:
        ModelRefusedError: no path, no such file, or a file of the other kind.
    """
    from hgg.learn.export.onnx_controller import EXPORT_SUFFIX, ExportLoadError, export_path

    try:
        p = export_path(kind, path)
    except ExportLoadError as exc:
        raise ModelRefusedError(str(exc)) from None
    suffix = EXPORT_SUFFIX[kind]
    if p.suffix != suffix:
        raise ModelRefusedError(f"{p}: --controller {kind} flies a {suffix} file written by "
                                "`hgg export`")


def build_checked(spec: ControllerSpec) -> Any:
    """Build a controller and check that it fits the env.

    Args:
        spec: what to build (kind and model path).

    Returns:
        The controller.

    Raises:
        ModelRefusedError: the model cannot be loaded, does not fit the env, or a file it
            needs (e.g. the LQR's reference cache) is missing.
    """
    try:
        ctrl = spec.build()
        check_controller(ctrl)
    except load_errors() as exc:
        raise ModelRefusedError(str(exc)) from exc
    except FileNotFoundError as exc:  # e.g. the LQR's reference cache
        raise ModelRefusedError(str(exc)) from exc
    return ctrl


def check_controller(controller: Any) -> None:
    """Refuse a controller whose declared observation or action size differs from the env's.

    A controller may declare ``obs_dim`` and ``act_dim``; a learned policy loader should
    also refuse a mismatched normalisation itself. Controllers that declare nothing pass.

    Raises:
        ModelMismatchError: with both sizes in the message.
        TypeError: the object lacks ``reset`` or ``act``.
    """
    for member in ("reset", "act"):
        if not callable(getattr(controller, member, None)):
            raise TypeError(f"{controller!r} is not a Controller: it has no {member}() method")
    obs_dim = getattr(controller, "obs_dim", None)
    # the env gives 9 elements, 12 with the rotation inputs a policy may carry in its
    # observation settings (hgg.model.scenarios.scenario_for sets them in what it flies)
    try:
        want = observation_size_of(getattr(controller, "observation", None) or {})
    except (ParameterError, TypeError):
        want = OBS_DIM
    if obs_dim is not None and int(obs_dim) != want:
        raise ModelMismatchError(
            f"controller {getattr(controller, 'name', controller)!r} expects observations of "
            f"size {obs_dim}, but the glide env produces {want} (Eq. 19: v_err[3], d, V, "
            "psi_err, h_err, alpha, sigma"
            + (", and the Earth's rotation" if want > OBS_DIM else "")
            + "); it was trained for a different env, refusing to evaluate it"
        )
    act_dim = getattr(controller, "act_dim", None)
    if act_dim is not None and int(act_dim) != 2:
        raise ModelMismatchError(
            f"controller {getattr(controller, 'name', controller)!r} outputs {act_dim} "
            "actions, the glide env takes 2 (bank rate, AoA rate); refusing to evaluate it"
        )


def load_errors() -> tuple[type[BaseException], ...]:
    """Exceptions that mean "this model does not fit the env or cannot be loaded"."""
    errs: list[type[BaseException]] = [ModelMismatchError, ModelRefusedError]
    with contextlib.suppress(ImportError):
        from hgg.learn.export.onnx_controller import ExportLoadError

        errs.append(ExportLoadError)
    with contextlib.suppress(ImportError):
        from hgg.learn.policy_io import PolicyLoadError

        errs.append(PolicyLoadError)
    return tuple(errs)


def controller_provenance(controller: Any, spec: ControllerSpec | None) -> dict[str, Any]:
    """What identifies a controller: kind, name, model path and its SHA-256."""
    path = getattr(controller, "path", None) or getattr(controller, "model_path", None) \
        or (spec.path if spec else None)
    if path is None and spec is not None and spec.kind == "policy":
        with contextlib.suppress(ImportError, AttributeError):
            from hgg.learn.policy_io import SHIPPED_MODEL_DIR

            path = SHIPPED_MODEL_DIR
    if spec is not None and spec.kind == "lqr" and not (path and Path(path).exists()):
        with contextlib.suppress(Exception):  # the LQR's reference cache file
            from hgg.baselines.lqr.reference import reference_path

            path = reference_path(str(path or "lat0"))
    return {
        "controller_kind": spec.kind if spec else type(controller).__name__,
        "controller_name": getattr(controller, "name", None),
        "model_path": str(path) if path else None,
        "model_sha256": file_digest(path) if path else None,
        # the observation settings set in every scenario flown (hgg.model.scenarios.scenario_for)
        "observation": dict(getattr(controller, "observation", None) or {}),
    }
