"""The solved reference trajectory, and its cache files.

A :class:`Reference` is what :func:`hgg.baselines.lqr.reference.solve_reference` returns and
what the tracker flies; :func:`save_reference` and :func:`load_reference` keep it as a small
``.npz`` under :data:`MODELS_DIR`.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from hgg.baselines.lqr.model import MISSIONS, NU, mission_scenario
from hgg.common.shipped import shipped_path
from hgg.model.params import Scenario

__all__ = ["MODELS_DIR", "Reference", "load_reference", "reference_path", "reference_scenario",
           "save_reference"]

MODELS_DIR = shipped_path("lqr")
"""Where the cached references live (``reference_<mission>.npz``): ``models/lqr`` in a source
checkout, package data in an installed wheel (:mod:`hgg.common.shipped`)."""


@dataclass
class Reference:
    """One optimal reference trajectory (SI units, radians).

    Attributes:
        mission: name of the mission (a key of :data:`MISSIONS`).
        t: (M,) times of the collocation nodes and midpoints of both phases, strictly
            increasing (the duplicate phase-junction point is kept once) [s].
        x: (M, 8) states there, simulator order (R, theta, phi, V, gamma, psi, alpha, sigma).
        u: (M, 2) controls there: bank rate, AoA rate [rad/s].
        xdot: (M, 8) state derivatives there (for cubic Hermite interpolation).
        t_switch: end of the AoA hold, V = 4570 m/s [s].
        target: (lon, lat) of the target [rad].
        state0: the initial state (8,).
        info: solver statistics and checks (JSON-serialisable).
    """

    mission: str
    t: np.ndarray
    x: np.ndarray
    u: np.ndarray
    xdot: np.ndarray
    t_switch: float
    target: tuple[float, float]
    state0: np.ndarray
    info: dict[str, Any] = field(default_factory=dict)

    @property
    def t_final(self) -> float:
        """Final time of the reference [s]."""
        return float(self.t[-1])

    def state_at(self, t: np.ndarray | float) -> np.ndarray:
        """States at times ``t`` by cubic Hermite interpolation, clamped to [0, t_final]."""
        from scipy.interpolate import CubicHermiteSpline

        tt = np.clip(np.asarray(t, dtype=float), self.t[0], self.t[-1])
        return CubicHermiteSpline(self.t, self.x, self.xdot, axis=0)(tt)

    def control_at(self, t: np.ndarray | float) -> np.ndarray:
        """Controls at times ``t`` by linear interpolation, clamped to [0, t_final]."""
        tt = np.clip(np.asarray(t, dtype=float), self.t[0], self.t[-1])
        return np.stack([np.interp(tt, self.t, self.u[:, j]) for j in range(NU)], axis=-1)


def reference_path(mission: str, directory: Path | str | None = None) -> Path:
    """The cache file of a mission's reference, ``<directory>/reference_<mission>.npz``."""
    return Path(directory or MODELS_DIR) / f"reference_{mission}.npz"


def save_reference(ref: Reference, path: Path | str) -> Path:
    """Write a reference as a small ``.npz`` (arrays plus a JSON ``meta`` string)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    meta = {"mission": ref.mission, "t_switch": ref.t_switch, "target": list(ref.target),
            "info": ref.info}
    np.savez_compressed(
        path, t=ref.t, x=ref.x, u=ref.u, xdot=ref.xdot, state0=ref.state0,
        meta=np.array(json.dumps(meta)),
    )
    return path


def load_reference(name_or_path: str | Path | None = None) -> Reference:
    """Load a cached reference.

    Args:
        name_or_path: a mission name (``"lat0"``, the default, or ``"lat30"``), looked up
            under :data:`MODELS_DIR`, or the path of an ``.npz`` written by
            :func:`save_reference`.

    Raises:
        FileNotFoundError: no cache file; ``hgg reference`` (``make reference``) writes it.
    """
    name = "lat0" if name_or_path is None else str(name_or_path)
    path = reference_path(name) if name in MISSIONS else Path(name)
    if not path.exists():
        raise FileNotFoundError(
            f"no cached LQR reference at {path}; run `hgg reference` (make reference) first"
        )
    with np.load(path, allow_pickle=False) as z:
        meta = json.loads(str(z["meta"]))
        return Reference(
            mission=meta["mission"], t=z["t"], x=z["x"], u=z["u"], xdot=z["xdot"],
            t_switch=float(meta["t_switch"]), target=tuple(meta["target"]),  # type: ignore[arg-type]
            state0=z["state0"], info=meta["info"],
        )


def reference_scenario(ref: Reference) -> Scenario:
    """The scenario (model) a reference was solved with."""
    return mission_scenario(ref.mission, ref.info.get("overrides"))
