"""Physics of the glider against hand-derived cases and conservation laws (paper Sec. II).

Covers the exponential atmosphere, the drag polar (Eqs. 6-7), the equations of motion (Eq. 1,
with the reading notes' g = mu / R^2 and the documented sign of the centrifugal term in Eq. 1f),
the path quantities of Eq. 8, RK4, and the actuator model of Eqs. 3-5 with the 40 deg AoA hold
and the attitude limits.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hgg.core import aerodynamics, atmosphere, constraints, eom
from hgg.core.integrator import make_rk4_lanes
from hgg.envs import GlideEnv
from hgg.model import kernel as kn
from hgg.model.randomisation import nominal_episode

RE = 6378.0e3
MU = 3.986004418e14
HS = 7018.00344
RHO0 = 1.225
OMEGA = 7.292e-5
MASS = 1043.05
AREA = 3.9122
D2R = math.pi / 180.0
CL_COEF = (-0.041065, 0.016292, 0.0002602)  # Table 3, read as [CL0, CL1, CL2]
CD_COEF = (0.080505, -0.03026, 0.86495)  # Table 3, read as [CD0, CD1, CD2]


# -- reference formulas written out here -----------------------------------------------------
def hand_cl_cd(alpha_deg: float) -> tuple[float, float]:
    a = alpha_deg
    cl = CL_COEF[0] + CL_COEF[1] * a + CL_COEF[2] * a * a
    cd = CD_COEF[0] + CD_COEF[1] * cl + CD_COEF[2] * cl * cl
    return cl, cd


def hand_lift_drag(alt: float, V: float, alpha_deg: float, *, rho_scale=1.0, cl_scale=1.0,
                   cd_scale=1.0, area=AREA) -> tuple[float, float, float]:
    rho = rho_scale * RHO0 * math.exp(-alt / HS)
    cl, cd = hand_cl_cd(alpha_deg)
    q = 0.5 * rho * V * V
    return rho, q * area * cl * cl_scale, q * area * cd * cd_scale


def state(alt=60e3, theta=0.3, phi=0.2, V=5000.0, gamma=0.0, psi=0.4, alpha_deg=20.0,
          sigma_deg=0.0, dsigma=0.0, dalpha=0.0) -> np.ndarray:
    return np.array([RE + alt, theta, phi, V, gamma, psi, alpha_deg * D2R, sigma_deg * D2R,
                     dsigma, dalpha])


def to_inertial(x: np.ndarray, t: float, omega: float) -> tuple[np.ndarray, np.ndarray]:
    """Position and inertial velocity of a rotating-frame state at time t (frames agree at t=0)."""
    R, th, ph, V, ga, ps = x[:6]
    lam = th + omega * t  # inertial longitude
    up = np.array([math.cos(ph) * math.cos(lam), math.cos(ph) * math.sin(lam), math.sin(ph)])
    east = np.array([-math.sin(lam), math.cos(lam), 0.0])
    north = np.cross(up, east)
    v_rel = V * (math.cos(ga) * math.cos(ps) * east + math.cos(ga) * math.sin(ps) * north
                 + math.sin(ga) * up)
    r = R * up
    v_in = v_rel + np.cross([0.0, 0.0, omega], r)  # transport term Omega x r
    return r, v_in


def jacobi(x: np.ndarray, omega: float) -> float:
    R, _, ph, V = x[:4]
    return 0.5 * V * V - MU / R - 0.5 * (omega * R * math.cos(ph)) ** 2


def ang_mom(x: np.ndarray, t: float, omega: float) -> np.ndarray:
    r, v = to_inertial(x, t, omega)
    return np.cross(r, v)


def integrate(x0: np.ndarray, p, c, seconds: float, h: float = 1.0) -> np.ndarray:
    """Integrate with the kernel's own RK4 step (no attitude commands)."""
    return kn.propagate(x0.copy(), p, c, h, int(round(seconds / h)))


# -- atmosphere and aerodynamics -------------------------------------------------------------
@pytest.mark.parametrize(
    "alt, rho",
    [
        (0.0, 1.225),
        (HS, 0.4506523154350169),  # rho0 / e
        (25e3, 0.03475868318199378),  # target altitude
        (100e3, 7.940447780447599e-07),  # entry altitude: exp(-14.249066825763766)
    ],
)
def test_density_at_known_altitudes(alt, rho):
    assert atmosphere.density(alt, RHO0, HS) == pytest.approx(rho, rel=1e-12)
    assert atmosphere.density(alt, RHO0, HS, 1.03) == pytest.approx(1.03 * rho, rel=1e-12)


def test_density_vectorised_and_halves_every_hs_ln2():
    h = np.array([0.0, HS * math.log(2), 2 * HS * math.log(2)])
    np.testing.assert_allclose(atmosphere.density(h, RHO0, HS), [1.225, 0.6125, 0.30625],
                               rtol=1e-12)


def test_drag_polar_at_40_deg():
    # CL = -0.041065 + 0.016292*40 + 0.0002602*1600 = -0.041065 + 0.65168 + 0.41632
    # CD = 0.080505 - 0.03026*CL + 0.86495*CL^2
    cl, cd = aerodynamics.coefficients(40.0 * D2R, *CL_COEF, *CD_COEF)
    assert cl == pytest.approx(1.026935, abs=1e-12)
    assert cd == pytest.approx(0.9616023196299136, abs=1e-12)
    assert cl / cd == pytest.approx(1.0679414754274206, rel=1e-10)


def test_drag_polar_at_zero_and_arrays():
    cl, cd = aerodynamics.coefficients(np.array([0.0, 40.0 * D2R]), *CL_COEF, *CD_COEF)
    np.testing.assert_allclose(cl, [-0.041065, 1.026935], atol=1e-12)
    np.testing.assert_allclose(cd, [0.08320622168791375, 0.9616023196299136], atol=1e-12)


def test_lift_drag_forces():
    # q = 0.5 * 0.01 * 3000^2 = 45000 Pa; L = q S CL, D = q S CD
    lift, drag = aerodynamics.lift_drag(0.01, 3000.0, 2.0, 0.5, 0.25)
    assert lift == pytest.approx(45000.0, rel=1e-14)
    assert drag == pytest.approx(22500.0, rel=1e-14)


# -- path quantities, Eq. 8 --------------------------------------------------------------------
def test_path_formulas_by_hand():
    # Eq. 8a with rho = 0.0004, V = 6000: 1.65e-4 * 0.02 * 6000^3.13
    assert constraints.heating_rate(4e-4, 6000.0) == pytest.approx(
        1.65e-4 * 0.02 * math.exp(3.13 * math.log(6000.0)), rel=1e-12)
    assert constraints.dynamic_pressure(4e-4, 6000.0) == pytest.approx(7200.0, rel=1e-14)
    assert constraints.load(3000.0, 4000.0, 100.0) == pytest.approx(50.0, rel=1e-14)


def test_path_quantities_of_a_state_with_perturbed_model(kernel_arrays):
    params = dict(mass=1100.0, area=3.5, cl_scale=1.03, cd_scale=0.97, rho_scale=1.02)
    p, c = kernel_arrays("Ideal", params)
    x = state(alt=60e3, V=5000.0, alpha_deg=20.0)
    qdot, q, n = kn.path_quantities(x, p, c)
    rho, lift, drag = hand_lift_drag(60e3, 5000.0, 20.0, rho_scale=1.02, cl_scale=1.03,
                                     cd_scale=0.97, area=3.5)
    assert qdot == pytest.approx(1.65e-4 * math.sqrt(rho) * 5000.0**3.13, rel=1e-12)
    assert q == pytest.approx(0.5 * rho * 5000.0**2, rel=1e-12)
    assert n == pytest.approx(math.hypot(lift, drag) / 1100.0, rel=1e-12)


def test_limits_in_si_units():
    c = kn.scenario_constants(GlideEnv("Optim").scenario)
    assert c[kn.C_QDOT_MAX] == 3.0e6  # 3000 kW/m^2
    assert c[kn.C_Q_MAX] == 5.0e4  # 50 kN/m^2
    assert c[kn.C_N_MAX] == pytest.approx(68.67)  # 7 g


# -- equations of motion ------------------------------------------------------------------------
def test_circular_speed_equilibrium_non_rotating(kernel_arrays):
    p, c = kernel_arrays("Ideal", {"rho_scale": 0.0}, omega_rad_s=0.0)
    R = RE + 100e3
    vc = math.sqrt(MU / R)
    for phi, psi in [(0.0, 0.0), (0.5, 1.0), (-0.7, -2.5), (1.2, math.pi)]:
        x = state(alt=100e3, phi=phi, V=vc, gamma=0.0, psi=psi)
        dx = kn.derivatives(x, p, c, 0.0, 0.0)
        assert abs(dx[kn.S_R]) < 1e-12
        assert abs(dx[kn.S_V]) < 1e-12
        assert abs(dx[kn.S_GAMMA]) < 1e-15
        # ground speed along the great circle
        assert math.hypot(dx[kn.S_THETA] * R * math.cos(phi), dx[kn.S_PHI] * R) == \
            pytest.approx(vc, rel=1e-12)
    # heading east at latitude phi: the great circle turns away from the parallel at
    # V tan(phi) / R (geodesic curvature of the parallel)
    x = state(alt=100e3, phi=0.6, V=vc, gamma=0.0, psi=0.0)
    dx = kn.derivatives(x, p, c, 0.0, 0.0)
    assert dx[kn.S_PSI] == pytest.approx(-vc * math.tan(0.6) / R, rel=1e-12)
    assert dx[kn.S_THETA] == pytest.approx(vc / (R * math.cos(0.6)), rel=1e-12)


@pytest.mark.parametrize("psi, sign", [(0.0, -1.0), (math.pi, 1.0)])
def test_circular_orbit_in_rotating_frame(kernel_arrays, psi, sign):
    """On the equator, the inertial circular speed seen from the rotating Earth is an equilibrium."""
    p, c = kernel_arrays("Ideal", {"rho_scale": 0.0})
    R = RE + 100e3
    v_rel = math.sqrt(MU / R) + sign * OMEGA * R  # eastward orbit is slower relative to the ground
    x = state(alt=100e3, phi=0.0, V=v_rel, gamma=0.0, psi=psi)
    dx = kn.derivatives(x, p, c, 0.0, 0.0)
    assert abs(dx[kn.S_R]) < 1e-9
    assert abs(dx[kn.S_V]) < 1e-12
    assert abs(dx[kn.S_GAMMA]) < 1e-14
    assert abs(dx[kn.S_PSI]) < 1e-14


def test_lift_terms_of_eq1(kernel_arrays):
    """Eq. 1e-1f, Omega = 0, on the equator heading east: bank splits lift into gamma and psi."""
    p, c = kernel_arrays("Ideal", omega_rad_s=0.0)
    x = state(alt=50e3, phi=0.0, V=6000.0, gamma=0.0, psi=0.0, alpha_deg=30.0, sigma_deg=30.0)
    dx = kn.derivatives(x, p, c, 0.0, 0.0)
    _, lift, drag = hand_lift_drag(50e3, 6000.0, 30.0)
    R = RE + 50e3
    g = MU / R**2
    assert dx[kn.S_GAMMA] == pytest.approx(
        (lift * math.cos(30 * D2R) / MASS - g + 6000.0**2 / R) / 6000.0, rel=1e-12)
    # positive bank turns towards increasing psi (north when heading east)
    assert dx[kn.S_PSI] == pytest.approx(lift * math.sin(30 * D2R) / (MASS * 6000.0), rel=1e-12)
    assert dx[kn.S_PSI] > 0
    assert dx[kn.S_V] == pytest.approx(-drag / MASS, rel=1e-12)


def test_energy_rate_is_minus_drag_power_non_rotating(kernel_arrays):
    params = dict(mass=1100.0, area=4.0, cd_scale=1.02, cl_scale=0.99, rho_scale=0.98)
    p, c = kernel_arrays("Ideal", params, omega_rad_s=0.0)
    x = state(alt=50e3, phi=0.4, V=6000.0, gamma=-3 * D2R, psi=0.7, alpha_deg=30.0,
              sigma_deg=60.0)
    dx = kn.derivatives(x, p, c, 0.0, 0.0)
    R, V = x[kn.S_R], x[kn.S_V]
    dE = V * dx[kn.S_V] + MU / R**2 * dx[kn.S_R]
    _, _, drag = hand_lift_drag(50e3, 6000.0, 30.0, rho_scale=0.98, cd_scale=1.02, area=4.0)
    assert dE == pytest.approx(-drag * V / 1100.0, rel=1e-10)
    assert dE < 0


def test_ballistic_non_rotating_conserves_energy_and_angular_momentum(kernel_arrays):
    p, c = kernel_arrays("Ideal", {"rho_scale": 0.0}, omega_rad_s=0.0)
    x0 = state(alt=100e3, theta=0.2, phi=0.5, V=7000.0, gamma=2 * D2R, psi=0.8)
    x1 = integrate(x0, p, c, 600.0)
    # the state really moved (about 4000 km downrange)
    assert abs(x1[kn.S_THETA] - x0[kn.S_THETA]) > 0.2
    e0, e1 = jacobi(x0, 0.0), jacobi(x1, 0.0)
    assert e1 == pytest.approx(e0, rel=1e-10)
    h0, h1 = ang_mom(x0, 0.0, 0.0), ang_mom(x1, 600.0, 0.0)
    np.testing.assert_allclose(h1, h0, rtol=0, atol=1e-9 * np.linalg.norm(h0))
    # scalar form: R V cos(gamma) is the magnitude of the angular momentum
    assert x1[kn.S_R] * x1[kn.S_V] * math.cos(x1[kn.S_GAMMA]) == pytest.approx(
        np.linalg.norm(h0), rel=1e-10)


def test_ballistic_rotating_conserves_jacobi_and_inertial_angular_momentum(kernel_arrays):
    """Checks Coriolis and centrifugal terms, including the sign of the Eq. 1f centrifugal term.

    With the printed sign the inertial angular momentum drifts by ~1e-3 of its size in 10 min.
    """
    p, c = kernel_arrays("Ideal", {"rho_scale": 0.0})
    assert c[kn.C_OMEGA] == OMEGA
    x0 = state(alt=100e3, theta=0.2, phi=35 * D2R, V=7000.0, gamma=2 * D2R, psi=0.8)
    x1 = integrate(x0, p, c, 600.0)
    assert jacobi(x1, OMEGA) == pytest.approx(jacobi(x0, OMEGA), rel=1e-10)
    r0, v0 = to_inertial(x0, 0.0, OMEGA)
    r1, v1 = to_inertial(x1, 600.0, OMEGA)
    assert 0.5 * v1 @ v1 - MU / np.linalg.norm(r1) == pytest.approx(
        0.5 * v0 @ v0 - MU / np.linalg.norm(r0), rel=1e-10)
    h0, h1 = np.cross(r0, v0), np.cross(r1, v1)
    np.testing.assert_allclose(h1, h0, rtol=0, atol=1e-9 * np.linalg.norm(h0))


def _flow_derivative(fun, x, dx, omega, eps=1e-2):
    """d/dt fun(x(t), t) along the flow by a central difference."""
    return (fun(x + eps * dx, eps, omega) - fun(x - eps * dx, -eps, omega)) / (2 * eps)


def test_centrifugal_sign_instantaneous(kernel_arrays):
    """At 45 deg latitude, heading east, the inertial angular momentum must not change."""
    p, c = kernel_arrays("Ideal", {"rho_scale": 0.0})
    x = state(alt=80e3, phi=45 * D2R, V=3000.0, gamma=0.0, psi=0.0)
    dx = kn.derivatives(x, p, c, 0.0, 0.0)
    dh = _flow_derivative(ang_mom, x, dx, OMEGA)
    scale = OMEGA**2 * x[kn.S_R] ** 2  # size of the centrifugal torque terms
    assert np.linalg.norm(dh) < 1e-4 * scale


# -- property tests over the flight envelope --------------------------------------------------
envelope = dict(
    alt=st.floats(10e3, 120e3),
    theta=st.floats(-math.pi, math.pi),
    phi=st.floats(-85 * D2R, 85 * D2R),
    V=st.floats(1000.0, 8000.0),
    gamma=st.floats(-30 * D2R, 30 * D2R),
    psi=st.floats(-math.pi, math.pi),
    alpha_deg=st.floats(0.0, 40.0),
    sigma_deg=st.floats(-150.0, 150.0),
    dsigma=st.floats(-10 * D2R, 10 * D2R),
    dalpha=st.floats(-4 * D2R, 4 * D2R),
)


@settings(max_examples=200, deadline=None)
@given(**envelope, cmd_bank=st.floats(-0.2, 0.2), cmd_aoa=st.floats(-0.1, 0.1))
def test_derivatives_and_path_finite_in_envelope(kernel_arrays, cmd_bank, cmd_aoa, **kw):
    p, c = kernel_arrays("Optim")
    x = state(**kw)
    dx = kn.derivatives(x, p, c, cmd_bank, cmd_aoa)
    assert np.isfinite(dx).all(), (x, dx)
    assert np.isfinite(kn.path_quantities(x, p, c)).all()
    # numpy-array path through the core function too
    rates = eom.state_rates(np.array([x[0]]), np.array([x[2]]), np.array([x[3]]),
                            np.array([x[4]]), np.array([x[5]]), np.array([x[7]]), 1e3, 1e3,
                            MASS, MU, OMEGA)
    assert all(np.isfinite(r).all() for r in rates)


@settings(max_examples=150, deadline=None)
@given(**envelope)
def test_jacobi_rate_is_minus_drag_power(kernel_arrays, **kw):
    """Rotating Earth, full aero: d/dt (V^2/2 - mu/R - Omega^2 R^2 cos^2(phi)/2) = -D V / m."""
    p, c = kernel_arrays("Ideal")
    x = state(**kw)
    dx = kn.derivatives(x, p, c, 0.0, 0.0)
    R, phi, V = x[kn.S_R], x[kn.S_PHI], x[kn.S_V]
    dj = (V * dx[kn.S_V] + MU / R**2 * dx[kn.S_R]
          - OMEGA**2 * R * math.cos(phi) ** 2 * dx[kn.S_R]
          + OMEGA**2 * R**2 * math.cos(phi) * math.sin(phi) * dx[kn.S_PHI])
    _, _, drag = hand_lift_drag(kw["alt"], V, kw["alpha_deg"])
    scale = V * (MU / R**2 + OMEGA**2 * R + drag / MASS)
    assert dj == pytest.approx(-drag * V / MASS, abs=1e-11 * scale)


@settings(max_examples=150, deadline=None)
@given(**envelope)
def test_inertial_angular_momentum_constant_without_aero(kernel_arrays, **kw):
    p, c = kernel_arrays("Ideal", {"rho_scale": 0.0})
    x = state(**kw)
    dx = kn.derivatives(x, p, c, 0.0, 0.0)
    dh = _flow_derivative(ang_mom, x, dx, OMEGA)
    h = ang_mom(x, 0.0, OMEGA)
    # signal of a wrong Coriolis/centrifugal term ~ Omega^2 R^2 (or Omega V R); roundoff far below
    tol = 1e-5 * OMEGA**2 * x[kn.S_R] ** 2 + 1e-13 * np.linalg.norm(h) / 1e-2
    assert np.linalg.norm(dh) < tol


# -- integrator -----------------------------------------------------------------------------------
def test_rk4_step_matches_fourth_order_taylor_polynomial():
    from numba import njit

    @njit
    def decay(F, src, dst, rate):
        for lane in range(4):
            F[dst * 4 + lane] = -rate * F[src * 4 + lane]

    # one state component, 4 lanes; rows: x, k1..k4 and trial, step
    rk4 = make_rk4_lanes(decay, 1, 4, 0, 1, 6)
    F = np.zeros(7 * 4)
    F[0:4] = 1.0
    F[24:28] = [0.5, 0.25, 0.0, 1.0]  # each lane's step; 0 leaves a lane as it was
    rk4(F, 2.0)
    for lane, h in enumerate(F[24:28]):
        z = -2.0 * h  # h * lambda
        assert F[lane] == pytest.approx(1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24, rel=1e-15)
    assert F[2] == 1.0


# -- actuator model (Eqs. 3-5), AoA hold, limits ------------------------------------------------
def _env(scenario="Ideal", **overrides):
    return GlideEnv(scenario, overrides or None, enforce_constraints=False)


def _start(env, **changes):
    """Restart the base env at its nominal episode with the state changed."""
    ep = nominal_episode(env.scenario)
    s0 = list(ep.state0)
    names = ("R", "theta", "phi", "V", "gamma", "psi", "alpha", "sigma")
    for k, v in changes.pop("state", {}).items():
        s0[names.index(k)] = v
    env.reset(seed=0)
    return env.set_episode(ep.replace(state0=tuple(s0), **changes))


def _lag_rk4_reference(u: float, tau: float, steps: int, h: float = 1.0) -> float:
    """Angle after ``steps`` RK4 steps of sigma' = r, r' = (u - r) / tau from rest."""
    A = np.array([[0.0, 1.0], [0.0, -1.0 / tau]])
    b = np.array([0.0, u / tau])
    z = np.zeros(2)
    for _ in range(steps):
        k1 = A @ z + b
        k2 = A @ (z + h / 2 * k1) + b
        k3 = A @ (z + h / 2 * k2) + b
        k4 = A @ (z + h * k3) + b
        z = z + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return z[0]


@pytest.mark.parametrize("tau", [1.0, 2.0])
def test_actuator_lag_first_order_step_response(tau):
    env = _env(lag_s=tau)
    env.reset(seed=0)
    _, _, _, _, info = env.step(np.array([1.0, 0.0]))
    sigma = info["state"]["sigma"] / D2R
    # continuous solution: sigma(t) = u (t - tau (1 - exp(-t / tau))), u = 10 deg/s
    exact = 10.0 * (5.0 - tau * (1.0 - math.exp(-5.0 / tau)))
    assert sigma == pytest.approx(exact, abs=0.05)
    if tau == 1.0:
        assert sigma == pytest.approx(40.067379469990854, abs=0.05)
    # and exactly what RK4 with a 1 s step makes of that linear system
    assert sigma == pytest.approx(_lag_rk4_reference(10.0, tau, 5), rel=1e-9)
    # a second step continues from the lagged rate, not from rest
    _, _, _, _, info = env.step(np.array([1.0, 0.0]))
    exact10 = 10.0 * (10.0 - tau * (1.0 - math.exp(-10.0 / tau)))
    assert info["state"]["sigma"] / D2R == pytest.approx(exact10, abs=0.05)


def test_no_lag_applies_rate_at_once():
    env = _env(lag_s=0.0)
    env.reset(seed=0)
    _, _, _, _, info = env.step(np.array([0.5, 0.0]))
    assert info["state"]["sigma"] / D2R == pytest.approx(25.0, abs=1e-9)


def test_failure_gain_and_noise_of_eq4():
    env = _env(lag_s=0.0)
    kmax = kn.max_guidance_steps(env.scenario)
    noise = np.zeros((kmax, 2))
    noise[:, 0] = 0.1 * D2R  # +0.1 deg/s on the bank rate
    noise[:, 1] = -0.3 * D2R
    _start(env, gain_bank=0.8, act_noise=noise)
    _, _, _, _, info = env.step(np.array([1.0, -1.0]))
    # delivered bank rate = 10 * 0.8 + 0.1 deg/s for 5 s
    assert info["state"]["sigma"] / D2R == pytest.approx(40.5, abs=1e-9)
    # V > 4570 m/s: the AoA stays at 40 deg whatever the command and the noise
    assert info["state"]["alpha"] == 40 * D2R


def test_aoa_held_at_40_deg_while_fast():
    env = _env()
    _, info = env.reset(seed=0)
    assert info["state"]["alpha"] == 40 * D2R
    for _ in range(10):
        _, _, _, _, info = env.step(np.array([0.0, -1.0]))
        assert info["state"]["V"] >= 4570.0
        assert info["state"]["alpha"] == 40 * D2R


def test_aoa_responds_below_hold_speed():
    env = _env()
    _start(env, state={"R": RE + 60e3, "V": 4000.0, "gamma": 0.0})
    _, _, _, _, info = env.step(np.array([0.0, -1.0]))
    # same first-order response as the bank, 4 deg/s
    assert info["state"]["alpha"] / D2R == pytest.approx(40.0 - 4.0 * (4.0 + math.exp(-5.0)),
                                                         abs=0.02)


def test_aoa_command_ignored_just_above_hold_speed():
    env = _env()
    _start(env, state={"R": RE + 60e3, "V": 4700.0, "gamma": 0.0})
    _, _, _, _, info = env.step(np.array([0.0, -1.0]))
    assert info["state"]["V"] > 4570.0
    assert info["state"]["alpha"] == 40 * D2R


@pytest.mark.parametrize("start, action, limit", [
    (("sigma", 145.0), (1.0, 0.0), ("sigma", 150.0)),
    (("sigma", -145.0), (-1.0, 0.0), ("sigma", -150.0)),
    (("alpha", 2.0), (0.0, -1.0), ("alpha", 0.0)),
    (("alpha", 38.0), (0.0, 1.0), ("alpha", 40.0)),
])
def test_attitude_saturates_at_limits(start, action, limit):
    env = _env()
    _start(env, state={"R": RE + 60e3, "V": 4000.0, "gamma": 0.0, start[0]: start[1] * D2R})
    for _ in range(3):
        _, _, term, trunc, info = env.step(np.array(action))
        assert not (term or trunc)
        assert info["state"][limit[0]] == pytest.approx(limit[1] * D2R, abs=1e-15)


def test_bank_saturates_during_long_command():
    env = _env()
    env.reset(seed=0)
    for _ in range(20):
        _, _, _, _, info = env.step(np.array([1.0, 0.0]))
        assert info["state"]["sigma"] <= 150 * D2R
    assert info["state"]["sigma"] == pytest.approx(150 * D2R, abs=1e-15)


def test_heading_convention_of_eq1(kernel_arrays):
    """psi = 0 flies east (longitude grows), psi = 90 deg flies north (latitude grows)."""
    p, c = kernel_arrays("Ideal", {"rho_scale": 0.0})
    east = kn.derivatives(state(psi=0.0, gamma=0.0), p, c, 0.0, 0.0)
    north = kn.derivatives(state(psi=math.pi / 2, gamma=0.0), p, c, 0.0, 0.0)
    assert east[kn.S_THETA] > 0 and abs(east[kn.S_PHI]) < 1e-18
    assert north[kn.S_PHI] > 0 and abs(north[kn.S_THETA]) < 1e-18
    assert north[kn.S_PHI] == pytest.approx(5000.0 / (RE + 60e3), rel=1e-12)


def test_aoa_failure_gain_below_hold_speed():
    env = _env(lag_s=0.0)
    _start(env, state={"R": RE + 60e3, "V": 4000.0, "gamma": 0.0}, gain_aoa=0.8)
    _, _, _, _, info = env.step(np.array([0.0, -1.0]))
    # delivered AoA rate = -4 * 0.8 deg/s for 5 s
    assert info["state"]["alpha"] / D2R == pytest.approx(40.0 - 16.0, abs=1e-9)
    assert info["state"]["sigma"] == 0.0


def test_kernel_agrees_with_the_current_physics_source(kernel_arrays):
    """The compiled kernel must use today's Eq. 1, not a stale numba cache.

    numba's on-disk cache of a function is keyed on its own file only: after an edit of
    hgg/core/eom.py the cached kernel (which inlines it) can survive. The plain-Python
    originals (``py_func``) always run the current source.
    """
    params = dict(mass=1100.0, area=3.7, cl_scale=1.02, cd_scale=0.98, rho_scale=1.01)
    p, c = kernel_arrays("Ideal", params)
    for kw in (dict(), dict(phi=-0.9, psi=2.0, gamma=-0.2, sigma_deg=-70.0, alpha_deg=12.0)):
        x = state(**kw)
        rho = atmosphere.density.py_func(x[0] - RE, RHO0, HS, 1.01)
        cl, cd = aerodynamics.coefficients.py_func(x[6], *CL_COEF, *CD_COEF)
        lift, drag = aerodynamics.lift_drag.py_func(rho, x[3], 3.7, cl * 1.02, cd * 0.98)
        ref = eom.state_rates.py_func(x[0], x[2], x[3], x[4], x[5], x[7], lift, drag, 1100.0,
                                      MU, OMEGA)
        got = kn.derivatives(x, p, c, 0.0, 0.0)[:6]
        np.testing.assert_allclose(got, ref, rtol=1e-12, atol=1e-300)


# -- the kernel's array layout --------------------------------------------------------------------
def test_kernel_layout_is_the_kernels():
    """kernel.X is kernel_layout.X for every layout name, and the layout module is one of the
    files hashed into the numba cache folder's name (its numbers are compiled in)."""
    from pathlib import Path

    from hgg.model import kernel_layout as lay

    for name in lay.__all__:
        assert getattr(kn, name) is getattr(lay, name), name
    model_dir = Path(kn.__file__).parent
    assert Path(lay.__file__).resolve() in {p.resolve() for p in model_dir.glob("kernel*.py")}


def test_kernel_layout_columns_are_distinct_and_dense():
    from hgg.model import kernel_layout as lay

    def cols(prefix: str, skip: tuple[str, ...] = ()) -> list[int]:
        return sorted(getattr(lay, n) for n in lay.__all__
                      if n.startswith(prefix) and n not in skip)

    def spans(start: int, width: int) -> list[int]:
        return list(range(start, start + width))

    assert cols("S_") == list(range(lay.NX))
    # per-episode parameters: scalars, then the waypoint and zone blocks, back to back
    assert cols("P_", skip=("P_WP0", "P_ZONE0")) == list(range(lay.P_WP0))
    assert lay.P_ZONE0 == lay.P_WP0 + lay.WP_COLS * lay.MAX_WP
    assert lay.NP == lay.P_ZONE0 + lay.ZONE_COLS * lay.MAX_ZONES
    assert cols("C_") == list(range(lay.NC))
    assert cols("A_", skip=("A_XT0",)) == list(range(lay.A_XT0))
    assert lay.NA == lay.A_XT0 + lay.MAX_WP
    assert cols("M_") == list(range(lay.NM))
    # workspace rows: state blocks of NX rows, then the five lane parameters, then scalars,
    # then the zone rows
    scalars = cols("F_", skip=("F_X", "F_XPREV", "F_K", "F_PM", "F_ZONE0"))
    assert len(set(scalars)) == len(scalars) and scalars[0] == lay.F_PM + 5
    assert scalars == spans(lay.F_PM + 5, len(scalars)) and scalars[-1] == lay.F_ZONE0 - 1
    assert lay.NF == lay.F_ZONE0 + lay.ZONE_COLS * lay.MAX_ZONES
    assert (lay.F_X, lay.F_XPREV, lay.F_K, lay.F_PM) == (0, lay.NX, 2 * lay.NX, 7 * lay.NX)
    # violation bits are distinct powers of two
    bits = (lay.VIOL_HEATING, lay.VIOL_DYN_PRESSURE, lay.VIOL_LOAD)
    assert sorted(bits) == [1, 2, 4]
    assert len(lay.REASON_NAMES) == lay.REASON_TIMEOUT + 1
