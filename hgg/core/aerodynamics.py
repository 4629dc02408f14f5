"""Drag-polar aerodynamics (paper Eqs. 2, 6, 7; coefficients in Table 3)."""

from __future__ import annotations

import numpy as np

from hgg.core._jit import jit_inline

_RAD2DEG = 180.0 / np.pi


@jit_inline
def coefficients(alpha_rad, cl0, cl1, cl2, cd0, cd1, cd2):  # type: ignore[no-untyped-def]
    """Lift and drag coefficients of the drag polar.

    C_L = C_L0 + C_L1 a + C_L2 a^2 with a the angle of attack in degrees (Eq. 6), and
    C_D = C_D0 + C_D1 C_L + C_D2 C_L^2 (Eq. 7).

    Args:
        alpha_rad: angle of attack [rad].
        cl0, cl1, cl2: lift polynomial in degrees of AoA.
        cd0, cd1, cd2: drag polynomial in C_L.

    Returns:
        (C_L, C_D), dimensionless.
    """
    a = alpha_rad * _RAD2DEG
    cl = cl0 + cl1 * a + cl2 * a * a
    cd = cd0 + cd1 * cl + cd2 * cl * cl
    return cl, cd


@jit_inline
def lift_drag(rho, speed, area_m2, cl, cd):  # type: ignore[no-untyped-def]
    """Lift and drag forces, L = q S C_L and D = q S C_D with q = rho V^2 / 2 (Eq. 2).

    Args:
        rho: density [kg/m^3].
        speed: airspeed V [m/s].
        area_m2: reference area [m^2].
        cl, cd: lift and drag coefficients [-].

    Returns:
        (L, D) [N].
    """
    qs = 0.5 * rho * speed * speed * area_m2
    return qs * cl, qs * cd
