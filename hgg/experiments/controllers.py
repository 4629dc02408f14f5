"""Building a chosen controller for an experiment, with a refusal the CLI reports as one line."""

from __future__ import annotations

from typing import Any

from hgg.common.errors import ModelRefusedError
from hgg.evaluation.factory import ControllerSpec, check_controller, load_errors

__all__ = ["build_checked"]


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
