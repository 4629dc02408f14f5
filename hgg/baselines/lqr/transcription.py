"""The reference problem transcribed into a nonlinear program (CasADi SX), ready for IPOPT.

Hermite-Simpson collocation in compressed form: the states at the nodes, the controls at the
nodes and interval midpoints, the midpoint states from the cubic Hermite interpolant, ``N``
intervals per phase. Every variable is scaled to order one (physical x = x_off + x_sc * z,
:data:`X_SCALE`; phase durations in units of :data:`T_SCALE`), and the objective's quadrature
is Simpson's rule. :func:`transcribe` builds the whole program; the steps it takes, in order,
are the functions below it: the symbols of a phase (:func:`collocate`), its constraints
(:func:`add_dynamics`, :func:`add_path_limits`), its bounds (:func:`state_bounds`,
:func:`rate_bounds`), its first guess (:func:`initial_guess`) and its share of the objective
(:func:`phase_cost`).

The order in which variables and constraints are appended is the layout of IPOPT's vectors,
and the expressions are built in a fixed order; both are part of the solution a cached
reference records, so they do not change.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np

from hgg.baselines.lqr.model import NU, NX, casadi_dynamics, mission_scenario
from hgg.baselines.lqr.warm_start import resample, warm_start_flight
from hgg.model import kernel as kn
from hgg.model.params import Scenario
from hgg.model.randomisation import Episode, nominal_episode

__all__ = ["X_SCALE", "T_SCALE", "Problem", "Nlp", "Phase", "WarmStart", "setup", "transcribe"]

D2R = math.pi / 180.0

X_SCALE = np.array([1.0e5, 1.0, 0.1, 5.0e3, 0.1, 1.0, 0.5, 1.0])
"""NLP scaling of the state, simulator order (R, theta, phi, V, gamma, psi, alpha, sigma);
with the Earth radius as the offset of R, z[0] is altitude / 100 km."""
T_SCALE = 1000.0
"""Unit of the phase durations in the NLP [s]."""


@dataclass(frozen=True)
class Problem:
    """The fixed numbers of one mission's program (SI units, radians).

    Attributes:
        scenario: the mission's scenario (:func:`~hgg.baselines.lqr.model.mission_scenario`).
        episode: its nominal episode (start state, target).
        c: the kernel's constant vector of the scenario.
        f: the dynamics ``f(x, u) -> xdot`` on CasADi symbols (simulator order).
        g: the path quantities of Eq. 8, ``g(x) -> (Qdot, q, n)``.
        re: Earth radius [m].
        x_off: (8,) state offset of the scaling (the radius for R, else 0).
        x_sc: (8,) state scale, :data:`X_SCALE`.
        u_sc: (2,) control scale: the bank and AoA rate limits [rad/s].
        g_sc: (3,) path-quantity scale: the Eq. 8 limits.
        x0: (8,) initial state.
        v_hold: end of the AoA hold, V = 4570 m/s [m/s].
        N: collocation intervals per phase.
    """

    scenario: Scenario
    episode: Episode
    c: np.ndarray
    f: ca.Function
    g: ca.Function
    re: Any
    x_off: np.ndarray
    x_sc: np.ndarray
    u_sc: np.ndarray
    g_sc: np.ndarray
    x0: np.ndarray
    v_hold: Any
    N: int

    def zs(self, j: int, val: float) -> float:
        """Physical value of state j -> scaled."""
        return float((val - self.x_off[j]) / self.x_sc[j])


def setup(mission: str, nodes: int, overrides: dict[str, Any] | None) -> Problem:
    """The :class:`Problem` of a mission (see :func:`~hgg.baselines.lqr.model.mission_scenario`)."""
    s = mission_scenario(mission, overrides)
    ep = nominal_episode(s)
    c = kn.scenario_constants(s)
    f, g = casadi_dynamics(s)
    re = c[kn.C_RE]
    return Problem(
        scenario=s, episode=ep, c=c, f=f, g=g, re=re,
        x_off=np.array([re, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]),
        x_sc=X_SCALE,
        u_sc=np.array([c[kn.C_BANK_RATE], c[kn.C_AOA_RATE]]),
        g_sc=np.array([c[kn.C_QDOT_MAX], c[kn.C_Q_MAX], c[kn.C_N_MAX]]),
        x0=np.array(ep.state0, dtype=float),
        v_hold=c[kn.C_VHOLD],
        N=int(nodes),
    )


def scaled_model(P: Problem) -> tuple[ca.Function, ca.Function]:
    """The dynamics ``fz(z, w)`` and path quantities ``gz(z)`` in scaled variables."""
    z = ca.SX.sym("z", NX)
    w = ca.SX.sym("w", NU)
    zdot = P.f(P.x_off + P.x_sc * z, P.u_sc * w) / P.x_sc
    fz = ca.Function("fz", [z, w], [zdot])
    gz = ca.Function("gz", [z], [P.g(P.x_off + P.x_sc * z) / P.g_sc])
    return fz, gz


@dataclass(frozen=True)
class WarmStart:
    """The simulated flight of :func:`~hgg.baselines.lqr.warm_start.warm_start_flight`, split
    at V = 4570 m/s: times ``t`` (K,) [s], states ``x`` (K, 8), phase durations ``t1``, ``t2``
    (each at least 100 s) [s]."""

    t: np.ndarray
    x: np.ndarray
    t1: Any
    t2: Any


def warm_start(P: Problem) -> WarmStart:
    """Fly the warm-start law and split the flight where the AoA hold ends."""
    tw, xw = warm_start_flight(P.scenario, P.episode)
    k_sw = int(np.argmax(xw[:, kn.S_V] < P.v_hold)) or len(tw) // 2
    t1w = max(tw[k_sw], 100.0)
    t2w = max(tw[-1] - t1w, 100.0)
    return WarmStart(t=tw, x=xw, t1=t1w, t2=t2w)


@dataclass
class Nlp:
    """The program as it is built: variables with bounds and guesses, constraints with bounds,
    the objective and the symbols of each phase (in the order appended)."""

    xs: list[Any] = field(default_factory=list)
    lbx: list[np.ndarray] = field(default_factory=list)
    ubx: list[np.ndarray] = field(default_factory=list)
    x_init: list[np.ndarray] = field(default_factory=list)
    gs: list[Any] = field(default_factory=list)
    lbg: list[np.ndarray] = field(default_factory=list)
    ubg: list[np.ndarray] = field(default_factory=list)
    cost: Any = 0
    phases: list[Phase] = field(default_factory=list)

    def variable(self, var: Any, lo: Any, hi: Any, guess: Any) -> None:
        """Append a matrix of decision variables, column-major like ``ca.vec``."""
        self.xs.append(ca.vec(var))
        self.lbx.append(np.asarray(lo).ravel(order="F"))
        self.ubx.append(np.asarray(hi).ravel(order="F"))
        self.x_init.append(np.asarray(guess).ravel(order="F"))

    def constraint(self, expr: Any, lo: np.ndarray, hi: np.ndarray) -> None:
        """Append constraints lo <= expr <= hi."""
        self.gs.append(expr)
        self.lbg.append(lo)
        self.ubg.append(hi)


@dataclass(frozen=True)
class Phase:
    """The symbols of one phase: node states ``Z`` (8, N+1), node and midpoint controls ``W``
    (2, N+1) and ``Wm`` (2, N), scaled duration ``T``, interval length ``h`` [s], and the
    expressions of the midpoint states ``Zm`` and of the scaled derivatives ``F``, ``Fm``."""

    Z: Any
    W: Any
    Wm: Any
    T: Any
    h: Any
    Zm: Any
    F: Any
    Fm: Any


def collocate(ph: int, N: int, fz: ca.Function) -> Phase:
    """A phase's symbols, and its midpoint states from the cubic Hermite interpolant."""
    Z = ca.SX.sym(f"Z{ph}", NX, N + 1)
    W = ca.SX.sym(f"W{ph}", NU, N + 1)
    Wm = ca.SX.sym(f"Wm{ph}", NU, N)
    T = ca.SX.sym(f"T{ph}")
    h = T * T_SCALE / N
    F = fz.map(N + 1)(Z, W)
    Zm = 0.5 * (Z[:, :-1] + Z[:, 1:]) + h / 8 * (F[:, :-1] - F[:, 1:])
    Fm = fz.map(N)(Zm, Wm)
    return Phase(Z=Z, W=W, Wm=Wm, T=T, h=h, Zm=Zm, F=F, Fm=Fm)


def add_dynamics(nlp: Nlp, p: Phase, N: int) -> None:
    """The Hermite-Simpson defects of a phase, each held at zero."""
    defect = p.Z[:, 1:] - p.Z[:, :-1] - p.h / 6 * (p.F[:, :-1] + 4 * p.Fm + p.F[:, 1:])
    nlp.constraint(ca.vec(defect), np.zeros(NX * N), np.zeros(NX * N))


def add_path_limits(nlp: Nlp, p: Phase, gz: ca.Function, N: int, margin: float) -> None:
    """Eq. 8 at the nodes and midpoints: each scaled path quantity at most ``margin``."""
    for Zp, n in ((p.Z, N + 1), (p.Zm, N)):
        nlp.constraint(ca.vec(gz.map(n)(Zp)), np.full(3 * n, -np.inf), np.full(3 * n, margin))


def state_bounds(P: Problem, ph: int) -> tuple[np.ndarray, np.ndarray]:
    """Scaled bounds (8, N+1) on a phase's node states: the flight envelope and attitude
    limits, the AoA hold and the V = 4570 m/s event of phase 0 with the initial state, the
    terminal conditions of phase 1 (25 km over the target at 1500 m/s)."""
    c, re, inf, N = P.c, P.re, np.inf, P.N
    lo = np.array([re + 15.0e3, -inf, -inf, 1000.0, -45.0 * D2R, -inf,
                   c[kn.C_AOA_MIN], c[kn.C_BANK_MIN]])
    hi = np.array([re + 200.0e3, inf, inf, 8000.0, 45.0 * D2R, inf,
                   c[kn.C_AOA_MAX], c[kn.C_BANK_MAX]])
    if ph == 0:  # AoA held at 40 deg while V >= 4570 m/s (Sec. II.C)
        lo[kn.S_ALPHA] = hi[kn.S_ALPHA] = c[kn.C_AOA_MAX]
        lo[kn.S_V] = P.v_hold
    else:
        hi[kn.S_V] = P.v_hold
    zlo = np.tile(((lo - P.x_off) / P.x_sc)[:, None], (1, N + 1))
    zhi = np.tile(((hi - P.x_off) / P.x_sc)[:, None], (1, N + 1))
    if ph == 0:  # initial state and the V = 4570 m/s event
        zlo[:, 0] = zhi[:, 0] = (P.x0 - P.x_off) / P.x_sc
        zlo[kn.S_V, -1] = zhi[kn.S_V, -1] = P.zs(kn.S_V, P.v_hold)
    else:  # terminal conditions: 25 km over the target at 1500 m/s
        ep = P.episode
        for j, val in ((kn.S_R, re + c[kn.C_HTARG]), (kn.S_THETA, ep.target_lon),
                       (kn.S_PHI, ep.target_lat), (kn.S_V, c[kn.C_VTARG])):
            zlo[j, -1] = zhi[j, -1] = P.zs(j, val)
    return zlo, zhi


def rate_bounds(ph: int, rate_margin: float) -> tuple[np.ndarray, np.ndarray]:
    """Scaled bounds (2,) on the bank and AoA rates; no AoA rate during the hold."""
    ulo = np.array([-rate_margin, -rate_margin if ph else 0.0])
    return ulo, -ulo


def initial_guess(P: Problem, ph: int, warm: WarmStart, zlo: np.ndarray, zhi: np.ndarray,
                  ulo: np.ndarray, uhi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A phase's first guess from the simulated flight: scaled node states (8, N+1) within
    their bounds, and scaled node rates (2, N+1) within 90 % of theirs."""
    c, N = P.c, P.N
    tq = (np.linspace(0.0, warm.t1, N + 1) if ph == 0
          else np.linspace(warm.t1, warm.t1 + warm.t2, N + 1))
    xq = resample(warm.t, warm.x, tq)
    if ph == 0:
        xq[:, kn.S_ALPHA] = c[kn.C_AOA_MAX]
    zq = np.clip(((xq - P.x_off) / P.x_sc).T, zlo, zhi)
    dq = np.gradient(xq[:, [kn.S_SIGMA, kn.S_ALPHA]], tq, axis=0) / P.u_sc
    dq = np.clip(dq, 0.9 * ulo, 0.9 * uhi).T
    return zq, dq


def add_variables(nlp: Nlp, P: Problem, p: Phase, ph: int, warm: WarmStart,
                  rate_margin: float) -> None:
    """A phase's decision variables (Z, W, Wm, T, in that order) with bounds and guesses."""
    N = P.N
    zlo, zhi = state_bounds(P, ph)
    ulo, uhi = rate_bounds(ph, rate_margin)
    zq, dq = initial_guess(P, ph, warm, zlo, zhi, ulo, uhi)
    t_lo, t_hi = 50.0 / T_SCALE, (3000.0 if ph == 0 else 4000.0) / T_SCALE
    nlp.variable(p.Z, zlo, zhi, zq)
    nlp.variable(p.W, np.tile(ulo[:, None], (1, N + 1)), np.tile(uhi[:, None], (1, N + 1)), dq)
    nlp.variable(p.Wm, np.tile(ulo[:, None], (1, N)), np.tile(uhi[:, None], (1, N)),
                 0.5 * (dq[:, :-1] + dq[:, 1:]))
    nlp.variable(p.T, np.array([t_lo]), np.array([t_hi]),
                 np.array([(warm.t1, warm.t2)[ph] / T_SCALE]))


def _crossrange(Z: Any, x_off: np.ndarray, x_sc: np.ndarray, x0: np.ndarray, ep: Episode,
                re: float) -> Any:
    """Distance from the start-target great circle, in units of 100 km (row vector)."""
    th = x_off[kn.S_THETA] + x_sc[kn.S_THETA] * Z[kn.S_THETA, :]
    ph = x_off[kn.S_PHI] + x_sc[kn.S_PHI] * Z[kn.S_PHI, :]
    a = np.array([math.cos(x0[kn.S_PHI]) * math.cos(x0[kn.S_THETA]),
                  math.cos(x0[kn.S_PHI]) * math.sin(x0[kn.S_THETA]), math.sin(x0[kn.S_PHI])])
    b = np.array([math.cos(ep.target_lat) * math.cos(ep.target_lon),
                  math.cos(ep.target_lat) * math.sin(ep.target_lon), math.sin(ep.target_lat)])
    nrm = np.cross(a, b)
    nrm /= np.linalg.norm(nrm)
    return re * (nrm[0] * ca.cos(ph) * ca.cos(th) + nrm[1] * ca.cos(ph) * ca.sin(th)
                 + nrm[2] * ca.sin(ph)) / 1.0e5


def phase_cost(P: Problem, p: Phase, crossrange_weight: float) -> Any:
    """A phase's share of the objective: the control effort (plus the optional crossrange
    term) integrated by Simpson's rule, in units of 1000 s."""
    L, Lm = ca.sum1(p.W**2), ca.sum1(p.Wm**2)
    if crossrange_weight > 0.0:
        L = L + crossrange_weight * _crossrange(p.Z, P.x_off, P.x_sc, P.x0, P.episode, P.re) ** 2
        Lm = Lm + crossrange_weight * _crossrange(p.Zm, P.x_off, P.x_sc, P.x0, P.episode,
                                                  P.re) ** 2
    return p.h / 6 * ca.sum2(L[:, :-1] + 4 * Lm + L[:, 1:]) / T_SCALE


def transcribe(P: Problem, constraint_margin: float, rate_margin: float,
               crossrange_weight: float) -> Nlp:
    """The whole program: two phases (hold, free) and the linkage between them.

    Args:
        P: the mission's numbers (:func:`setup`).
        constraint_margin: the Eq. 8 limits are multiplied by this.
        rate_margin: the bank and AoA rate limits are multiplied by this.
        crossrange_weight: weight of the optional crossrange term (0: none).
    """
    fz, gz = scaled_model(P)
    warm = warm_start(P)
    nlp = Nlp()
    for ph in range(2):
        p = collocate(ph, P.N, fz)
        add_dynamics(nlp, p, P.N)
        add_path_limits(nlp, p, gz, P.N, constraint_margin)
        add_variables(nlp, P, p, ph, warm, rate_margin)
        nlp.cost = nlp.cost + phase_cost(P, p, crossrange_weight)
        nlp.phases.append(p)
    # Phase linkage: the free phase starts where the hold ends (all eight states).
    nlp.constraint(nlp.phases[1].Z[:, 0] - nlp.phases[0].Z[:, -1], np.zeros(NX), np.zeros(NX))
    return nlp
