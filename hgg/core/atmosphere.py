"""Exponential atmosphere (paper Eq. 2 text)."""

from __future__ import annotations

from hgg.core._jit import jit_inline
from hgg.core.vmath import exp


@jit_inline
def density(alt_m, rho0_kg_m3, scale_height_m, scale=1.0):  # type: ignore[no-untyped-def]
    """Air density of an exponential atmosphere.

    rho = scale * rho0 * exp(-h / h_s).

    Args:
        alt_m: altitude above the reference sphere, h = R - R_E [m].
        rho0_kg_m3: sea-level density [kg/m^3].
        scale_height_m: scale height h_s [m].
        scale: per-episode density factor (1 + variation) [-].

    Returns:
        Density [kg/m^3], same shape as ``alt_m``.
    """
    return scale * rho0_kg_m3 * exp(-alt_m / scale_height_m)
