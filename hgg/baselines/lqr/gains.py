"""The LQR tracker's gains: linearisation along the reference and the Riccati equation
(paper Sec. V.B, Eqs. 21-25, Table 9).

**Model.** The tracker linearises the *nominal* equations of motion (the same CasADi model the
reference was optimised with, :func:`hgg.baselines.lqr.reference.casadi_dynamics`, built from the
simulator's own physics functions) along the reference: x = (R, theta, phi, V, gamma, psi,
sigma, alpha) in the paper's order, u = (dsigma/dt, dalpha/dt). A(t) and B(t) are CasADi
Jacobians at the reference's collocation nodes and midpoints, linearly interpolated between
them. While the reference holds the angle of attack (t < t_switch, V >= 4570 m/s) the AoA-rate
column of B is zero, as the simulator ignores AoA commands then. The controller never sees
the episode's perturbed parameters.

**Scaling and weights (Table 9).** The paper applies its weights to scaled variables
without saying which. Table 9 lists nine weights for eight states; the first eight are applied
in the paper's state order,

    Q = P(t_f) = diag(1e4, 1e6, 1e6, 1e4, 1, 1, 1, 1),   R = diag(1, 1),

and the ninth (a 1, like the four before it) has no state to weigh and is dropped. The paper
chose the weights by Bryson's rule (weight = 1 / largest allowed deviation^2), so the scaling
decides which deviations they allow. The default, ``"altitude"``, scales the radius deviation
by the initial altitude h0 = 100 km, the speed by sqrt(g0 R_E) = 7905 m/s and time by
sqrt(R_E / g0) = 806.4 s (g0 = mu / R_E^2; canonical entry-guidance units), with angles in
radians and rates in radians per unit of scaled time. Table 9 then allows 1 km of altitude
(the success threshold of Sec. V), 1e-3 rad (6.4 km) of longitude and latitude, 79 m/s of
speed, 1 rad of angle and a rate of 1 rad per 806 s. The alternatives in :data:`SCALINGS`:
``"canonical"`` scales the radius by R_E as well (1 % of R_E, 64 km of altitude allowed;
measured on 300 episodes each it tracks "Ideal" as well but succeeds in 30 % of "ICV-E"
episodes instead of 74 %), ``"canonical-state"`` keeps time in seconds and rates in rad/s (an
800 times cheaper control; its continuous-time gains, bank gain about 1/s, are unstable
through the 5 s command hold).

**Riccati equation.** Eq. 24 is integrated backwards from P(t_f) over the reference's
duration (scipy LSODA on the scaled system), and the gain K(t) = R^-1 B^T P(t) (Eq. 25 with
the sign that makes du = -K dx, Eq. 23, a negative feedback; the printed minus sign would make
it a positive one) is stored on a 1 s grid and interpolated linearly in time. Option
``method="discrete"`` instead solves the Riccati recursion of the same cost for the model
discretised exactly over each 5 s command hold (gains on the guidance grid); with the default
scaling the two perform alike (the loop is slow compared with the hold).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import casadi as ca
import numpy as np
from scipy.integrate import solve_ivp

from hgg.baselines.lqr.model import casadi_dynamics
from hgg.baselines.lqr.solution import Reference, reference_scenario
from hgg.model import kernel as kn

__all__ = [
    "TABLE9_Q",
    "TABLE9_PF",
    "TABLE9_R",
    "SCALINGS",
    "PAPER_ORDER",
    "TrackerGains",
    "linearise",
    "compute_gains",
]

TABLE9_PF = np.array([1e4, 1e6, 1e6, 1e4, 1.0, 1.0, 1.0, 1.0, 1.0])
"""Table 9, terminal weight P(t_f) (nine numbers as printed; the ninth is dropped)."""
TABLE9_Q = np.array([1e4, 1e6, 1e6, 1e4, 1.0, 1.0, 1.0, 1.0, 1.0])
"""Table 9, state weight Q (nine numbers as printed; the ninth is dropped)."""
TABLE9_R = np.array([1.0, 1.0])
"""Table 9, control weight R."""

PAPER_ORDER = np.array(
    [kn.S_R, kn.S_THETA, kn.S_PHI, kn.S_V, kn.S_GAMMA, kn.S_PSI, kn.S_SIGMA, kn.S_ALPHA]
)
"""Simulator state columns in the paper's LQR order (R, theta, phi, V, gamma, psi, sigma,
alpha)."""

SCALINGS = ("altitude", "canonical", "canonical-state")
"""``altitude`` (default): dR / h0 (h0 = initial altitude, 100 km), V / sqrt(g0 R_E), time /
sqrt(R_E / g0), rates per unit of that time. ``canonical``: dR / R_E, otherwise the same.
``canonical-state``: dR / R_E, V / sqrt(g0 R_E), time in s and rates in rad/s."""

D2R = math.pi / 180.0
_GRID_S = 1.0  # gain grid spacing [s]


def linearise(ref: Reference, f: ca.Function | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Jacobians of the nominal dynamics along the reference, in the paper's state order.

    Args:
        ref: the reference (its nodes and midpoints are the linearisation points).
        f: ``f(x, u)`` in simulator order; default the mission's nominal CasADi model.

    Returns:
        A (M, 8, 8) [1/s and mixed SI units] and B (M, 8, 2), rows and columns in the paper's
        order; during the AoA hold (t < t_switch) the AoA-rate column of B is zero.
    """
    if f is None:
        f = casadi_dynamics(reference_scenario(ref))[0]
    x = ca.SX.sym("x", 8)
    u = ca.SX.sym("u", 2)
    jac = ca.Function("linearised", [x, u], [ca.jacobian(f(x, u), x), ca.jacobian(f(x, u), u)])
    m = len(ref.t)
    A_all, B_all = jac.map(m)(ref.x.T, ref.u.T)
    A_sim = np.asarray(A_all).reshape(8, m, 8).transpose(1, 0, 2)  # [A_0 A_1 ...]
    B_sim = np.asarray(B_all).reshape(8, m, 2).transpose(1, 0, 2)
    A = A_sim[:, PAPER_ORDER][:, :, PAPER_ORDER]
    B = B_sim[:, PAPER_ORDER]
    B[ref.t < ref.t_switch - 1e-9, :, 1] = 0.0
    return A, B


def _scales(scaling: str, c: np.ndarray, h0: float = 100.0e3) -> tuple[
        np.ndarray, np.ndarray, float]:
    """State scale (8,), control scale (2,) and time scale for a scaling name."""
    re, mu = c[kn.C_RE], c[kn.C_MU]
    g0 = mu / re**2
    v_s = math.sqrt(g0 * re)
    t_s = math.sqrt(re / g0)
    sx = np.array([re, 1.0, 1.0, v_s, 1.0, 1.0, 1.0, 1.0])
    if scaling == "canonical-state":
        return sx, np.ones(2), 1.0
    if scaling == "canonical":
        return sx, np.full(2, 1.0 / t_s), t_s
    if scaling == "altitude":
        sx[0] = h0
        return sx, np.full(2, 1.0 / t_s), t_s
    raise ValueError(f"unknown scaling {scaling!r}; valid: {', '.join(SCALINGS)}")


@dataclass
class TrackerGains:
    """The tracker's lookup tables on a uniform time grid.

    Attributes:
        t: (G,) grid times, 0 to t_final [s].
        K: (G, 2, 8) feedback gains in SI units: du [rad/s] = -K dx, dx in the paper's order
            (R [m], theta, phi [rad], V [m/s], gamma, psi, sigma, alpha [rad]).
        x_ref: (G, 8) reference state on the grid, paper order.
        u_ff: (G, 2) feed-forward rates for a command held from t for one guidance period
            (mean reference rate over the period) [rad/s].
        t_switch: end of the AoA hold [s].
        dt: grid spacing [s].
        method: ``"discrete"`` or ``"continuous"`` (see :func:`compute_gains`).
    """

    t: np.ndarray
    K: np.ndarray
    x_ref: np.ndarray
    u_ff: np.ndarray
    t_switch: float
    dt: float
    method: str


def compute_gains(
    ref: Reference,
    Q: np.ndarray | None = None,
    Pf: np.ndarray | None = None,
    R: np.ndarray | None = None,
    scaling: str = "altitude",
    method: str = "continuous",
    guidance_period_s: float = 5.0,
) -> TrackerGains:
    """Solve the Riccati equation backwards (Eq. 24) and tabulate the gains (Eq. 25).

    Args:
        ref: the reference trajectory.
        Q, Pf, R: diagonal weights on the scaled variables (default Table 9; a nine-element
            Q or Pf is cut to its first eight).
        scaling: one of :data:`SCALINGS`.
        method: ``"continuous"`` (default): Eq. 24 integrated backwards as printed (scipy
            LSODA), gains on a 1 s grid. ``"discrete"``: the Riccati recursion of the same
            cost for the linearised model discretised exactly over each guidance period with
            the command held (zero-order hold), A and B frozen at the period's midpoint; gains
            on the guidance grid t_k = k * period.
        guidance_period_s: period over which a command is held [s].

    Returns:
        The :class:`TrackerGains`.
    """
    s = reference_scenario(ref)
    c = kn.scenario_constants(s)
    Qd = np.asarray(TABLE9_Q if Q is None else Q, dtype=float)[:8]
    Pfd = np.asarray(TABLE9_PF if Pf is None else Pf, dtype=float)[:8]
    Rd = np.asarray(TABLE9_R if R is None else R, dtype=float)
    sx, su, ts = _scales(scaling, c, float(ref.state0[kn.S_R] - c[kn.C_RE]))
    A, B = linearise(ref)
    # Scaled system: xs = dx / sx, us = du / su, tau = t / ts.
    As = ts * A / sx[None, :, None] * sx[None, None, :]
    Bs = ts * B / sx[None, :, None] * su[None, None, :]
    w = _Weights(Q=np.diag(Qd), Pf=np.diag(Pfd), R=Rd, Rinv=1.0 / Rd, sx=sx, su=su)
    ab = _in_time(As, Bs, ref.t / ts)
    tf = ref.t_final
    dt = guidance_period_s if method == "discrete" else _GRID_S
    grid = np.arange(0.0, tf + 1e-9, dt)
    if grid[-1] < tf - 1e-9:
        grid = np.append(grid, grid[-1] + dt)
    if method == "discrete":
        K = _discrete_gains(grid, dt, ts, ab, w)
    elif method == "continuous":
        K = _continuous_gains(grid, tf, ts, ab, w)
    else:
        raise ValueError(f"unknown method {method!r}; valid: discrete, continuous")
    x_ref, u_ff = _feed_forward(ref, grid, guidance_period_s)
    return TrackerGains(t=grid, K=K, x_ref=x_ref, u_ff=u_ff, t_switch=ref.t_switch, dt=dt,
                        method=method)


@dataclass(frozen=True)
class _Weights:
    """The Riccati problem's weights on the scaled variables: Q and P(t_f) (8, 8), R and
    R^-1 (2,), and the state and control scales (8,), (2,) that take gains back to SI."""

    Q: np.ndarray
    Pf: np.ndarray
    R: np.ndarray
    Rinv: np.ndarray
    sx: np.ndarray
    su: np.ndarray


_AB = Callable[[float], tuple[np.ndarray, np.ndarray]]


def _in_time(As: np.ndarray, Bs: np.ndarray, tau_nodes: np.ndarray) -> _AB:
    """A(tau), B(tau) of the scaled system, linear in tau between the reference's points and
    held at the end values outside them."""

    def ab(tau: float) -> tuple[np.ndarray, np.ndarray]:
        k = int(np.clip(np.searchsorted(tau_nodes, tau) - 1, 0, len(tau_nodes) - 2))
        w = (tau - tau_nodes[k]) / (tau_nodes[k + 1] - tau_nodes[k])
        w = min(1.0, max(0.0, w))
        return (1 - w) * As[k] + w * As[k + 1], (1 - w) * Bs[k] + w * Bs[k + 1]

    return ab


def _discrete_gains(grid: np.ndarray, dt: float, ts: float, ab: _AB, w: _Weights) -> np.ndarray:
    """Gains (G, 2, 8) [SI] from the Riccati recursion of the model discretised exactly over
    each hold of ``dt`` seconds (zero-order hold), A and B frozen at the hold's midpoint."""
    from scipy.linalg import expm

    su, sx = w.su, w.sx
    K = np.empty((len(grid), 2, 8))
    h = dt / ts
    P = w.Pf
    big = np.zeros((10, 10))
    for k in range(len(grid) - 1, -1, -1):
        Am, Bm = ab((grid[k] + 0.5 * dt) / ts)
        big[:8, :8], big[:8, 8:] = Am * h, Bm * h
        E = expm(big)
        Phi, Gam = E[:8, :8], E[:8, 8:]
        # Riccati recursion of J = sum (x'Q x + u'R u) h + x_N' P(t_f) x_N, the sampled
        # form of Eqs. 21 and 24; the gain is the sampled Eq. 25.
        S = np.diag(w.R * h) + Gam.T @ P @ Gam
        Ks = np.linalg.solve(S, Gam.T @ P @ Phi)
        P = w.Q * h + Phi.T @ P @ (Phi - Gam @ Ks)
        P = 0.5 * (P + P.T)
        K[k] = su[:, None] * Ks / sx[None, :]  # back to SI: du = -K dx
    return K


def _continuous_gains(grid: np.ndarray, tf: float, ts: float, ab: _AB, w: _Weights) -> np.ndarray:
    """Gains (G, 2, 8) [SI] from Eq. 24 integrated backwards from P(t_f) (scipy LSODA) and
    Eq. 25 evaluated on the grid."""
    su, sx, Qm, Rinv = w.su, w.sx, w.Q, w.Rinv

    def rhs(tau: float, p: np.ndarray) -> np.ndarray:
        Pm = p.reshape(8, 8)
        Am, Bm = ab(tau)
        PB = Pm @ Bm
        # Eq. 24: -dP/dt = A'P + PA - P B R^-1 B'P + Q.
        return (-(Am.T @ Pm + Pm @ Am - (PB * Rinv) @ PB.T + Qm)).ravel()

    t_eval = np.minimum(grid, tf)[::-1] / ts
    sol = solve_ivp(rhs, (tf / ts, 0.0), w.Pf.ravel(), method="LSODA",
                    t_eval=t_eval, rtol=1e-6, atol=1e-9)
    if not sol.success:  # pragma: no cover - a numerical failure, reported as such
        raise RuntimeError(f"Riccati integration failed: {sol.message}")
    Ps = sol.y.T[::-1].reshape(-1, 8, 8)
    K = np.empty((len(grid), 2, 8))
    for k, t in enumerate(grid):
        _, Bm = ab(min(t, tf) / ts)
        Ks = (Bm.T @ (0.5 * (Ps[k] + Ps[k].T))) * Rinv[:, None]  # Eq. 25, R^-1 B'P
        K[k] = su[:, None] * Ks / sx[None, :]
    return K


def _feed_forward(ref: Reference, grid: np.ndarray, period: float) -> tuple[
        np.ndarray, np.ndarray]:
    """The reference state on the grid (G, 8), paper order, and the feed-forward rates (G, 2)
    of a command held for one guidance period of ``period`` seconds [rad/s]."""
    xg = ref.state_at(grid)
    x_ref = xg[:, PAPER_ORDER]
    xn = ref.state_at(grid + period)
    u_ff = np.stack(
        [(xn[:, kn.S_SIGMA] - xg[:, kn.S_SIGMA]), (xn[:, kn.S_ALPHA] - xg[:, kn.S_ALPHA])],
        axis=1,
    ) / period
    return x_ref, u_ff
