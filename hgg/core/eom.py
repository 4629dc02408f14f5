"""Three-degree-of-freedom point-mass equations of motion over a rotating spherical Earth.

Paper Eq. 1 (after Vinh, Busemann and Culp). Position (R, theta, phi) = (radius, longitude,
latitude); velocity (V, gamma, psi) relative to the rotating Earth, with flight-path angle gamma
positive upwards and heading psi measured from east (psi = 0) towards north (psi = 90 deg).

Departure from the printed text: the centrifugal term of Eq. 1f is printed with a plus sign;
projecting the centrifugal acceleration Omega^2 R cos(phi) (cos(phi) Up - sin(phi) North) onto
the heading direction (-sin(psi) East + cos(psi) North) gives
-Omega^2 R sin(phi) cos(phi) cos(psi) / cos(gamma), which is what is coded (the printed sign is
what one gets from converting a north-referenced, clockwise heading without flipping it). The
test suite checks this against the inertial-frame angular momentum of a ballistic flight.
"""

from __future__ import annotations

from hgg.core._jit import jit_inline
from hgg.core.vmath import cos, sin


@jit_inline
def state_rates(R, phi, V, gamma, psi, sigma, lift, drag, mass, mu, omega):  # type: ignore[no-untyped-def]
    """Time derivatives of the position and velocity states (Eq. 1a-1f).

    Args:
        R: radius from Earth's centre [m].
        phi: latitude [rad].
        V: speed relative to the rotating Earth [m/s].
        gamma: flight-path angle [rad].
        psi: heading from east, positive towards north [rad].
        sigma: bank angle [rad]; positive bank turns towards increasing psi.
        lift, drag: aerodynamic forces [N].
        mass: vehicle mass [kg].
        mu: gravitational parameter; g = mu / R^2 [m^3/s^2].
        omega: Earth rotation rate [rad/s].

    Returns:
        (dR/dt [m/s], dtheta/dt [rad/s], dphi/dt [rad/s], dV/dt [m/s^2],
        dgamma/dt [rad/s], dpsi/dt [rad/s]).
    """
    g = mu / (R * R)
    sg, cg = sin(gamma), cos(gamma)
    sp, cp = sin(psi), cos(psi)
    sf, cf = sin(phi), cos(phi)
    ss, cs = sin(sigma), cos(sigma)
    w2r = omega * omega * R
    dR = V * sg
    dtheta = V * cg * cp / (R * cf)
    dphi = V * cg * sp / R
    dV = -drag / mass - g * sg + w2r * cf * (sg * cf - cg * sf * sp)
    dgamma = (
        lift * cs / mass
        - g * cg
        + V * V / R * cg
        + 2.0 * omega * V * cf * cp
        + w2r * cf * (cg * cf + sg * sf * sp)
    ) / V
    dpsi = (
        lift * ss / (mass * cg)
        - V * V / R * cg * cp * sf / cf
        + 2.0 * omega * V * (sg / cg * cf * sp - sf)
        - w2r * sf * cf * cp / cg
    ) / V
    return dR, dtheta, dphi, dV, dgamma, dpsi
