"""Path quantities constrained during the glide (paper Eq. 8)."""

from __future__ import annotations

import numpy as np

from hgg.core._jit import jit_inline
from hgg.core.vmath import power


@jit_inline
def heating_rate(rho, speed, coeff=1.65e-4):  # type: ignore[no-untyped-def]
    """Stagnation-point heating rate Qdot = k sqrt(rho) V^3.13 (Eq. 8a).

    Args:
        rho: density [kg/m^3].
        speed: speed [m/s].
        coeff: k; 1.65e-4 with SI inputs gives W/m^2.

    Returns:
        Heating rate [W/m^2] (the paper's limit, 3000 kW/m^2, is 3.0e6 W/m^2).
    """
    return coeff * np.sqrt(rho) * power(speed, 3.13)


@jit_inline
def dynamic_pressure(rho, speed):  # type: ignore[no-untyped-def]
    """Dynamic pressure q = rho V^2 / 2 (Eq. 8b) [Pa]."""
    return 0.5 * rho * speed * speed


@jit_inline
def load(lift, drag, mass):  # type: ignore[no-untyped-def]
    """Aerodynamic load n = sqrt(L^2 + D^2) / m (Eq. 8c) [m/s^2]."""
    return np.sqrt(lift * lift + drag * drag) / mass
