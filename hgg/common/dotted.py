"""Resolve ``package.module.Name`` strings, for configs and policy files.

It sits below :mod:`hgg.learn.config` and :mod:`hgg.learn.policies` so that both can use it without
importing each other.
"""

from __future__ import annotations

import importlib
from typing import Any

__all__ = ["import_dotted"]


def import_dotted(name: str) -> Any:
    """The object a dotted path ``package.module.Name`` names.

    Raises:
        ImportError: when the module or the attribute does not exist.
    """
    module_name, _, attr = name.rpartition(".")
    if not module_name:
        raise ImportError(f"{name!r} is not a dotted path (package.module.Name)")
    module = importlib.import_module(module_name)
    try:
        return getattr(module, attr)
    except AttributeError as exc:
        raise ImportError(f"module {module_name!r} has no attribute {attr!r}") from exc
