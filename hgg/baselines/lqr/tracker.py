"""Time-varying LQR tracking of the optimal reference (paper Sec. V.B, Eqs. 21-26, Table 9).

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

**Other start points.** The reference is one flight (start at lon 25 deg, lat 0 for "lat0").
An episode that starts and ends elsewhere (the "ICV" cases, with the same 8000 km range) is
mapped onto it by the rotation of the Earth-centred frame that takes the episode's start and
target points onto the reference's: the tracker rotates the measured position and heading
into that frame (radius, speed, flight-path angle, bank and AoA are unchanged) and feeds the
same gains. The rotation ignores that Earth's spin axis does not rotate with it, so the
Coriolis and centrifugal terms the rotated flight meets differ from the reference's; this is
the model error the paper points to (its LQR did much better without the Coriolis force). On a
non-rotating Earth the mapping is exact: a reference solved with ``omega_rad_s = 0`` is then
tracked to the same 40 m from any start, and all of 100 "ICV-E" episodes succeed.
:class:`NearestReferenceLQR` flies, per episode, whichever cached reference the rotation
disturbs least.

**Sensor noise.** With a scenario's ``obs_noise`` eps > 0, the measured altitude h = R - R_E
(not R, as in the paper), theta, phi, V, gamma, psi, sigma and alpha are each multiplied by
(1 + e), e ~ U(-eps, eps), using the env's own per-step draws (``env.sim.ONOISE``, columns
0-7), so that a given env seed gives the same noise whoever flies it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import casadi as ca
import numpy as np
from scipy.integrate import solve_ivp

from hgg.baselines.lqr.reference import (
    MISSIONS,
    Reference,
    casadi_dynamics,
    load_reference,
    reference_scenario,
)
from hgg.common.errors import ModelRefusedError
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
    "LQRController",
    "NearestReferenceLQR",
    "make_lqr_controller",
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
    from scipy.linalg import expm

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
    tau_nodes = ref.t / ts
    Rinv = 1.0 / Rd
    Qm = np.diag(Qd)

    def ab(tau: float) -> tuple[np.ndarray, np.ndarray]:
        k = int(np.clip(np.searchsorted(tau_nodes, tau) - 1, 0, len(tau_nodes) - 2))
        w = (tau - tau_nodes[k]) / (tau_nodes[k + 1] - tau_nodes[k])
        w = min(1.0, max(0.0, w))
        return (1 - w) * As[k] + w * As[k + 1], (1 - w) * Bs[k] + w * Bs[k + 1]

    tf = ref.t_final
    dt = guidance_period_s if method == "discrete" else _GRID_S
    grid = np.arange(0.0, tf + 1e-9, dt)
    if grid[-1] < tf - 1e-9:
        grid = np.append(grid, grid[-1] + dt)
    K = np.empty((len(grid), 2, 8))
    if method == "discrete":
        h = dt / ts
        P = np.diag(Pfd)
        K[-1] = 0.0
        big = np.zeros((10, 10))
        for k in range(len(grid) - 1, -1, -1):
            Am, Bm = ab((grid[k] + 0.5 * dt) / ts)
            big[:8, :8], big[:8, 8:] = Am * h, Bm * h
            E = expm(big)
            Phi, Gam = E[:8, :8], E[:8, 8:]
            # Riccati recursion of J = sum (x'Q x + u'R u) h + x_N' P(t_f) x_N, the sampled
            # form of Eqs. 21 and 24; the gain is the sampled Eq. 25.
            S = np.diag(Rd * h) + Gam.T @ P @ Gam
            Ks = np.linalg.solve(S, Gam.T @ P @ Phi)
            P = Qm * h + Phi.T @ P @ (Phi - Gam @ Ks)
            P = 0.5 * (P + P.T)
            K[k] = su[:, None] * Ks / sx[None, :]  # back to SI: du = -K dx
    elif method == "continuous":

        def rhs(tau: float, p: np.ndarray) -> np.ndarray:
            Pm = p.reshape(8, 8)
            Am, Bm = ab(tau)
            PB = Pm @ Bm
            # Eq. 24: -dP/dt = A'P + PA - P B R^-1 B'P + Q.
            return (-(Am.T @ Pm + Pm @ Am - (PB * Rinv) @ PB.T + Qm)).ravel()

        t_eval = np.minimum(grid, tf)[::-1] / ts
        sol = solve_ivp(rhs, (tf / ts, 0.0), np.diag(Pfd).ravel(), method="LSODA",
                        t_eval=t_eval, rtol=1e-6, atol=1e-9)
        if not sol.success:  # pragma: no cover - a numerical failure, reported as such
            raise RuntimeError(f"Riccati integration failed: {sol.message}")
        Ps = sol.y.T[::-1].reshape(-1, 8, 8)
        for k, t in enumerate(grid):
            _, Bm = ab(min(t, tf) / ts)
            Ks = (Bm.T @ (0.5 * (Ps[k] + Ps[k].T))) * Rinv[:, None]  # Eq. 25, R^-1 B'P
            K[k] = su[:, None] * Ks / sx[None, :]
    else:
        raise ValueError(f"unknown method {method!r}; valid: discrete, continuous")
    xg = ref.state_at(grid)
    x_ref = xg[:, PAPER_ORDER]
    xn = ref.state_at(grid + guidance_period_s)
    u_ff = np.stack(
        [(xn[:, kn.S_SIGMA] - xg[:, kn.S_SIGMA]), (xn[:, kn.S_ALPHA] - xg[:, kn.S_ALPHA])],
        axis=1,
    ) / guidance_period_s
    return TrackerGains(t=grid, K=K, x_ref=x_ref, u_ff=u_ff, t_switch=ref.t_switch, dt=dt,
                        method=method)


# --------------------------------------------------------------------------------------------
# Frame rotation for episodes that start elsewhere
# --------------------------------------------------------------------------------------------
def _unit(lon: np.ndarray, lat: np.ndarray) -> np.ndarray:
    cl = np.cos(lat)
    return np.stack([cl * np.cos(lon), cl * np.sin(lon), np.sin(lat)], axis=-1)


def _frame(start: np.ndarray, target: np.ndarray) -> np.ndarray:
    """(..., 3, 3) orthonormal frames, columns: start, in-plane normal towards target, pole."""
    e3 = np.cross(start, target)
    e3 /= np.linalg.norm(e3, axis=-1, keepdims=True)
    e2 = np.cross(e3, start)
    return np.stack([start, e2, e3], axis=-1)


def mission_rotation(
    lon0: np.ndarray, lat0: np.ndarray, tlon: np.ndarray, tlat: np.ndarray,
    ref_start: tuple[float, float], ref_target: tuple[float, float],
) -> np.ndarray:
    """Rotations (N, 3, 3) taking each episode's start and target onto the reference's."""
    f_ep = _frame(_unit(lon0, lat0), _unit(tlon, tlat))
    f_ref = _frame(_unit(np.array(ref_start[0]), np.array(ref_start[1])),
                   _unit(np.array(ref_target[0]), np.array(ref_target[1])))
    return np.einsum("ij,nkj->nik", f_ref, f_ep)


def rotate_states(M: np.ndarray, theta: np.ndarray, phi: np.ndarray, psi: np.ndarray) -> tuple[
        np.ndarray, np.ndarray, np.ndarray]:
    """Longitude, latitude and heading [rad] seen in the rotated frames M (N, 3, 3)."""
    st, ct, sf, cf = np.sin(theta), np.cos(theta), np.sin(phi), np.cos(phi)
    r = np.stack([cf * ct, cf * st, sf], axis=-1)
    east = np.stack([-st, ct, np.zeros_like(st)], axis=-1)
    north = np.stack([-sf * ct, -sf * st, cf], axis=-1)
    d = np.cos(psi)[:, None] * east + np.sin(psi)[:, None] * north
    r2 = np.einsum("nij,nj->ni", M, r)
    d2 = np.einsum("nij,nj->ni", M, d)
    th2 = np.arctan2(r2[:, 1], r2[:, 0])
    ph2 = np.arcsin(np.clip(r2[:, 2], -1.0, 1.0))
    st2, ct2, sf2, cf2 = np.sin(th2), np.cos(th2), np.sin(ph2), np.cos(ph2)
    e_c = -st2 * d2[:, 0] + ct2 * d2[:, 1]
    n_c = -sf2 * ct2 * d2[:, 0] - sf2 * st2 * d2[:, 1] + cf2 * d2[:, 2]
    return th2, ph2, np.arctan2(n_c, e_c)


def _wrap(a: np.ndarray) -> np.ndarray:
    return (a + np.pi) % (2.0 * np.pi) - np.pi


# --------------------------------------------------------------------------------------------
# The controller
# --------------------------------------------------------------------------------------------
class LQRController:
    """Time-varying LQR tracker of a reference, for any batch size (the Controller protocol).

    Args:
        ref: the reference trajectory.
        gains: precomputed gains (default: :func:`compute_gains` with Table 9's weights).
        name: label in result tables.
    """

    def __init__(self, ref: Reference, gains: TrackerGains | None = None,
                 name: str | None = None) -> None:
        self.ref = ref
        self.gains = gains if gains is not None else compute_gains(ref)
        self.name = name or f"LQR ({ref.mission})"
        s = reference_scenario(ref)
        self._c = kn.scenario_constants(s)
        self._re = float(self._c[kn.C_RE])
        x0 = ref.state0
        self._ref_start = (float(x0[kn.S_THETA]), float(x0[kn.S_PHI]))
        self._M: np.ndarray | None = None

    def reset(self, num_envs: int) -> None:
        """Forget the episodes' frames; the next :meth:`act` starts ``num_envs`` episodes."""
        self._M = np.tile(np.eye(3), (num_envs, 1, 1))
        self._started = np.zeros(num_envs, dtype=bool)

    def _update_frames(self, env: Any, rows: np.ndarray) -> None:
        sim = env.sim
        x, p = sim.X[rows], sim.P[rows]
        # An episode's start point: its state at time 0 (act is first called at reset).
        assert self._M is not None
        self._M[rows] = mission_rotation(
            x[:, kn.S_THETA], x[:, kn.S_PHI], p[:, kn.P_TLON], p[:, kn.P_TLAT],
            self._ref_start, self.ref.target,
        )
        self._started[rows] = True

    def measure(self, env: Any) -> np.ndarray:
        """The navigation state (N, 8), paper order, with the scenario's sensor noise."""
        sim = env.sim
        x = sim.X[:, PAPER_ORDER].copy()
        r = env.scenario.randomisation
        if r.obs_noise > 0 or r.obs_bias > 0:  # ONOISE holds both (hgg.model.randomisation)
            k = np.minimum(sim.K, sim.ONOISE.shape[1] - 1)
            e = sim.ONOISE[np.arange(sim.n), k, :8]
            x[:, 0] = self._re + (x[:, 0] - self._re) * (1.0 + e[:, 0])  # altitude, not R
            x[:, 1:] *= 1.0 + e[:, 1:]
        return x

    def act(self, obs: np.ndarray, env: Any, episode_start: np.ndarray) -> np.ndarray:
        """Rate commands (N, 2) in [-1, 1] (Eq. 26: u_ref + du, normalised by the limits)."""
        sim = env.sim
        n = sim.n
        if env.scenario.simulation.mirror_frame:
            raise ModelRefusedError(
                f"scenario {env.scenario.name!r} sets mirror_frame, which negates the bank "
                "command of episodes flown in the mirror image; the LQR commands the physical "
                "bank: drop the mirror_frame override")
        if self._M is None or self._M.shape[0] != n:
            self.reset(n)
        new = np.flatnonzero(np.asarray(episode_start, dtype=bool) | ~self._started | (sim.T == 0))
        if new.size:
            self._update_frames(env, new)
        x = self.measure(env)
        assert self._M is not None
        th, ph, ps = rotate_states(self._M, x[:, 1], x[:, 2], x[:, 5])
        x[:, 1], x[:, 2], x[:, 5] = th, ph, ps
        g = self.gains
        t = sim.T * sim.dt_fine
        # Linear interpolation on the uniform gain grid, clamped at t_final.
        pos = np.clip(t / g.dt, 0.0, len(g.t) - 1.0)
        k0 = np.minimum(pos.astype(np.int64), len(g.t) - 2)
        w = (pos - k0)[:, None]
        x_ref = (1 - w) * g.x_ref[k0] + w * g.x_ref[k0 + 1]
        K = (1 - w[:, :, None]) * g.K[k0] + w[:, :, None] * g.K[k0 + 1]
        u_ff = (1 - w) * g.u_ff[k0] + w * g.u_ff[k0 + 1]
        u_ff[t >= g.t[-1]] = 0.0
        dx = x - x_ref
        for j in (1, 5, 6):  # longitude, heading, bank: wrap the difference
            dx[:, j] = _wrap(dx[:, j])
        du = -np.einsum("nij,nj->ni", K, dx)  # Eq. 23
        u = u_ff + du  # Eq. 26
        a = np.empty((n, 2))
        a[:, 0] = u[:, 0] / self._c[kn.C_BANK_RATE]
        a[:, 1] = u[:, 1] / self._c[kn.C_AOA_RATE]
        return np.clip(a, -1.0, 1.0)


class NearestReferenceLQR:
    """Several LQR trackers; each episode flies the one whose reference suits it best.

    "Best" is the smallest angle between Earth's spin axis and its image under the episode's
    frame rotation (:func:`mission_rotation`): the reference whose flight sees the episode's
    Coriolis and centrifugal terms least changed. This goes beyond the paper, which flew the
    latitude-0 reference alone (Table 10); it shows how much of the LQR's loss in the "ICV"
    cases is the single reference.

    Args:
        controllers: one :class:`LQRController` per reference.
    """

    def __init__(self, controllers: list[LQRController]) -> None:
        self.controllers = controllers
        self.name = "LQR (nearest of " + ", ".join(c.ref.mission for c in controllers) + ")"
        self.choice: np.ndarray = np.zeros(0, dtype=np.int64)

    def reset(self, num_envs: int) -> None:
        """Forget every episode; the next :meth:`act` starts ``num_envs`` episodes."""
        for c in self.controllers:
            c.reset(num_envs)
        self.choice = np.zeros(num_envs, dtype=np.int64)

    def act(self, obs: np.ndarray, env: Any, episode_start: np.ndarray) -> np.ndarray:
        """Each sub-controller acts on the whole batch; each env takes its chosen one's."""
        acts = [c.act(obs, env, episode_start) for c in self.controllers]
        n = acts[0].shape[0]
        if self.choice.shape[0] != n:
            self.choice = np.zeros(n, dtype=np.int64)
        new = np.flatnonzero(np.asarray(episode_start, dtype=bool) | (env.sim.T == 0))
        if new.size:
            z = np.array([0.0, 0.0, 1.0])
            tilt = np.stack([np.arccos(np.clip(c._M[new] @ z @ z, -1.0, 1.0))  # type: ignore[index]
                             for c in self.controllers])
            self.choice[new] = np.argmin(tilt, axis=0)
        return np.stack(acts)[self.choice, np.arange(n)]


@lru_cache(maxsize=8)
def _cached_controller_parts(reference: str, scaling: str, method: str) -> tuple[
        Reference, TrackerGains]:
    ref = load_reference(reference)
    return ref, compute_gains(ref, scaling=scaling, method=method)


def make_lqr_controller(
    reference: str | None = None, scaling: str = "altitude", method: str = "continuous"
) -> LQRController | NearestReferenceLQR:
    """The LQR tracker of a cached reference, ready for :func:`hgg.evaluation` style loops.

    Args:
        reference: mission name (``"lat0"``, the default as in the paper's Table 10, or
            ``"lat30"``), path of a reference ``.npz``, or ``"nearest"``: both cached
            references, each episode flying the better suited (:class:`NearestReferenceLQR`).
        scaling: one of :data:`SCALINGS` (how Table 9's weights are read).
        method: ``"discrete"`` or ``"continuous"`` Riccati solution, see
            :func:`compute_gains`.

    Returns:
        A fresh :class:`LQRController` (gains are computed once per reference and reused).
    """
    if reference == "nearest":
        return NearestReferenceLQR(
            [LQRController(*_cached_controller_parts(m, scaling, method)) for m in MISSIONS]
        )
    ref, gains = _cached_controller_parts(reference or "lat0", scaling, method)
    return LQRController(ref, gains)
