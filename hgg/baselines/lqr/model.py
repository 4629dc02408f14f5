"""The reference missions of the LQR benchmark and their model on CasADi symbols.

Two 8000 km missions (Sec. V.B), each the "Ideal-E" scenario moved to one latitude, and the
nominal equations of motion and path quantities of that scenario as CasADi functions, built
from the simulator's own physics so that the optimiser, the tracker and the simulator share
one model.
"""

from __future__ import annotations

import warnings
from typing import Any

import casadi as ca

from hgg.core.aerodynamics import coefficients, lift_drag
from hgg.core.atmosphere import density
from hgg.core.constraints import dynamic_pressure, heating_rate, load
from hgg.core.eom import state_rates
from hgg.model import kernel as kn
from hgg.model.params import Scenario
from hgg.model.scenarios import get_scenario

__all__ = ["MISSIONS", "NU", "NX", "casadi_dynamics", "mission_scenario"]

MISSIONS: dict[str, float] = {"lat0": 0.0, "lat30": 30.0}
"""The two 8000 km missions of Sec. V.B: start and target latitude [deg], by name."""

NX, NU = 8, 2
"""Sizes of the reference's state (the simulator's first eight columns) and control."""


def mission_scenario(mission: str = "lat0", overrides: dict[str, Any] | None = None) -> Scenario:
    """The scenario of one reference mission: "Ideal-E" moved to the mission's latitude.

    Args:
        mission: a key of :data:`MISSIONS`.
        overrides: further parameter overrides (e.g. ``{"omega_rad_s": 0.0}`` for a
            non-rotating Earth); a reference solved with overrides records them in
            ``info["overrides"]`` and the tracker linearises the same model.

    Returns:
        "Ideal-E" (nominal model, no noise, failure or lag, start at lon 25 deg, 100 km,
        7450 m/s, fpa -0.5 deg, no heading error) with start and target latitude set, and
        constraints recorded rather than enforced.
    """
    if mission not in MISSIONS:
        raise KeyError(f"unknown mission {mission!r}; valid missions: {', '.join(MISSIONS)}")
    lat = MISSIONS[mission]
    return get_scenario(
        "Ideal-E",
        {"lat_init_deg": lat, "target_lat_deg": lat, "enforce_constraints": False,
         **(overrides or {})},
    )


def _py(f: Any) -> Any:
    """The plain-Python original of a numba-compiled physics function (itself if plain)."""
    return getattr(f, "py_func", f)


def casadi_dynamics(s: Scenario) -> tuple[ca.Function, ca.Function]:
    """The nominal equations of motion and path quantities as CasADi functions.

    Built by calling the plain-Python originals of :mod:`hgg.core` (``f.py_func``) on SX
    symbols: NumPy's ``np.sin`` etc. dispatch to CasADi's own methods on SX objects, so no
    equation is written twice. The bank and AoA limits and the AoA hold are not in ``f``; the
    optimiser imposes them as bounds, the tracker as phases.

    Args:
        s: scenario whose Earth, vehicle and constraint constants are used (nominal mass,
            area, aerodynamics and density; no per-episode variation).

    Returns:
        ``f(x[8], u[2]) -> xdot[8]`` (simulator state order, u = bank and AoA rates [rad/s])
        and ``g(x[8]) -> [Qdot W/m^2, q Pa, n m/s^2]`` (Eq. 8).
    """
    c = kn.scenario_constants(s)
    v = s.vehicle
    x = ca.SX.sym("x", NX)
    u = ca.SX.sym("u", NU)
    R, phi, V, gamma, psi = x[kn.S_R], x[kn.S_PHI], x[kn.S_V], x[kn.S_GAMMA], x[kn.S_PSI]
    alpha, sigma = x[kn.S_ALPHA], x[kn.S_SIGMA]
    with warnings.catch_warnings():
        # CasADi notes once that a NumPy function met a CasADi value; that is the intent here.
        warnings.simplefilter("ignore", FutureWarning)
        rho = _py(density)(R - c[kn.C_RE], c[kn.C_RHO0], c[kn.C_HS], 1.0)
        cl, cd = _py(coefficients)(
            alpha, c[kn.C_CL0], c[kn.C_CL1], c[kn.C_CL2], c[kn.C_CD0], c[kn.C_CD1], c[kn.C_CD2]
        )
        lift, drag = _py(lift_drag)(rho, V, v.area_m2, cl, cd)
        rates = _py(state_rates)(
            R, phi, V, gamma, psi, sigma, lift, drag, v.mass_kg, c[kn.C_MU], c[kn.C_OMEGA]
        )
        qdot = _py(heating_rate)(rho, V, c[kn.C_KHEAT])
        q = _py(dynamic_pressure)(rho, V)
        n = _py(load)(lift, drag, v.mass_kg)
    xdot = ca.SX.zeros(NX)
    for j, r in zip((kn.S_R, kn.S_THETA, kn.S_PHI, kn.S_V, kn.S_GAMMA, kn.S_PSI), rates, strict=True):
        xdot[j] = r
    xdot[kn.S_ALPHA] = u[1]  # Eq. 1g
    xdot[kn.S_SIGMA] = u[0]  # Eq. 1h
    f = ca.Function("f", [x, u], [xdot], ["x", "u"], ["xdot"])
    g = ca.Function("g", [x], [ca.vertcat(qdot, q, n)], ["x"], ["path"])
    return f, g
