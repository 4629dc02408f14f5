"""Where the data shipped with hgg lives: the default policy and the LQR references.

In a source checkout (the editable install of ``make install``) they are read from
``models/`` at the repository root, where ``hgg train`` users also export new policies. A
wheel carries copies as package data under ``hgg/_shipped/`` (copied from ``models/`` at
build time by ``setup.py``) and they are found with :mod:`importlib.resources`, so an
installed hgg flies ``hgg demo`` and ``hgg eval`` from any folder.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

__all__ = ["PACKAGE_DATA", "ROUTE_POLICY", "SHIPPED", "route_policy", "shipped_path"]

#: what the build copies from ``models/`` into the package: folder name -> file patterns
SHIPPED: dict[str, tuple[str, ...]] = {
    "ppo_lstm_optim": ("*",),
    "ppo_lstm_wide": ("*",),  # beyond the paper's protocol: ranges of 6000-9500 km
    "ppo_lstm_routes": ("*",),  # beyond the paper: routes, zones and the globe
    "lqr": ("*.npz",),
}

#: the package-data folder inside ``hgg`` that a wheel holds
PACKAGE_DATA = "_shipped"


def shipped_path(name: str) -> Path:
    """The folder of the shipped data ``name`` (a key of :data:`SHIPPED`).

    Package data (an installed wheel) comes first; else the source tree's ``models/NAME``.
    The folder is returned even if it does not exist, so that error messages name it.
    """
    try:
        packaged = resources.files("hgg").joinpath(PACKAGE_DATA, name)
    except (ModuleNotFoundError, TypeError):  # pragma: no cover - hgg is always importable
        packaged = None
    # Only a plain folder will do: torch and numpy read the files by name.
    if isinstance(packaged, Path) and packaged.is_dir():
        return packaged
    return Path(__file__).resolve().parents[2] / "models" / name


ROUTE_POLICY = "ppo_lstm_routes"
"""The shipped folder of the route policy (docs/routes.md)."""


def route_policy() -> Path | None:
    """The route policy's ``policy.pt``, or None while no route policy is shipped."""
    path = shipped_path(ROUTE_POLICY) / "policy.pt"
    return path if path.is_file() else None
