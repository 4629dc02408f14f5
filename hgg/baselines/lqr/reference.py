"""Optimal reference trajectories for the LQR benchmark (paper Sec. V.B), with CasADi and IPOPT.

The paper tracks a GPOPS-II trajectory; this module solves the same optimal-control problem
with open tools so that anyone can reproduce (and question) the comparison.

**Problem.** The glider of the simulator (Eq. 1 with the drag polar of Eqs. 6-7 and the
exponential atmosphere, nominal parameters, no actuator lag) flies from the nominal initial
state of Table 1 (100 km, 7450 m/s, flight-path angle -0.5 deg, heading along the great circle,
bank 0, angle of attack 40 deg) to the target 8000 km away at 25 km altitude and 1500 m/s.

* State x = (R, theta, phi, V, gamma, psi, alpha, sigma) in the simulator's order; control
  u = (dsigma/dt, dalpha/dt), the bank and angle-of-attack rates [rad/s], as the policy's.
* Phase 1 ("hold"): alpha = 40 deg and dalpha/dt = 0 while V >= 4570 m/s (Sec. II.C); the phase
  ends at the event V = 4570 m/s. Phase 2 ("free"): V <= 4570 m/s, alpha free in [0, 40] deg.
  Both phase durations are free, so the final time is free.
* Path constraints of Eq. 8 at every collocation node and midpoint: heating rate <= 3000
  kW/m^2, dynamic pressure <= 50 kPa, load <= 7 g (each limit times ``constraint_margin``).
* Bank within +-150 deg, AoA within [0, 40] deg, |dsigma/dt| <= 10 deg/s, |dalpha/dt| <= 4
  deg/s (each rate limit times ``rate_margin``).
* Terminal conditions: altitude 25 km, ground point on the target, V = 1500 m/s; the final
  flight-path angle, heading and attitude are free.

**Objective.** Minimise the control effort J = int (dsigma/dt / 10 deg/s)^2 + (dalpha/dt / 4
deg/s)^2 dt. Why: the paper does not state its GPOPS-II objective, and the terminal
conditions already fix what the mission asks for (position, altitude, speed), so the objective
only has to pick one member of a family of feasible glides. A tracker flies u_ref + du with
the *same* rate limits, so the reference that needs the smallest rates leaves the most rate
authority to the feedback and has no bang-bang arcs whose switching times a linearisation
cannot represent. It also makes the problem well posed (a minimum-time or maximum-speed
objective puts the controls on their bounds, where collocation converges slowly). The price
is a curved ground track: the latitude-0 solution banks one way through the hold phase,
drifts up to 4.7 deg (520 km) north of the great circle and arrives heading almost south.
An optional crossrange penalty (``crossrange_weight``) straightens it, but measured with the
tracker it either puts the reference on the dynamic-pressure limit (weight 1: every tracked
flight then violates it) or makes the reference harder to track (weight 100), so it is off
by default.

**Transcription.** Hermite-Simpson collocation in compressed form (states at the nodes,
controls at the nodes and interval midpoints, midpoint states from the cubic Hermite
interpolant), ``nodes`` intervals per phase, every variable scaled to order one, the
quadrature of the objective by Simpson's rule (:mod:`hgg.baselines.lqr.transcription`). The
equations of motion are not re-typed here: :func:`casadi_dynamics` calls the plain-Python
originals (``.py_func``) of :mod:`hgg.core` on CasADi symbols, so the optimiser, the tracker
and the simulator share one model.

**Warm start.** A flight in hgg's own simulator under a simple feedback law (bank magnitude
from the line-of-sight flight-path error, bank reversals from the heading error, AoA from the
speed error against the reference speed profile of Eq. 18a), resampled onto the mesh
(:mod:`hgg.baselines.lqr.warm_start`).

**Check.** :func:`reintegrate` flies the solution's attitude profile open loop in
:class:`~hgg.model.sim.BatchSim` (the same kernel as the envs; rates held for each 5 s guidance
period, each chosen to reach the reference bank and AoA at the period's end) and reports the
terminal miss, which measures the transcription and hold-discretisation error together
(:mod:`hgg.baselines.lqr.replay`, with :func:`ode_check`).

**Where things are.** This module solves the program (:func:`solve_reference`: set up,
transcribe, solve, package) and keeps every public name of the reference at its old path; the
missions and the CasADi model are in :mod:`hgg.baselines.lqr.model`, the
:class:`Reference` and its cache files in :mod:`hgg.baselines.lqr.solution`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np

from hgg.baselines.lqr.model import (
    MISSIONS,
    NU,
    NX,
    casadi_dynamics,
    mission_scenario,
)
from hgg.baselines.lqr.replay import ode_check, reintegrate
from hgg.baselines.lqr.solution import (
    MODELS_DIR,
    Reference,
    load_reference,
    reference_path,
    reference_scenario,
    save_reference,
)
from hgg.baselines.lqr.transcription import T_SCALE, Nlp, Problem, setup, transcribe

__all__ = [
    "MISSIONS",
    "MODELS_DIR",
    "Reference",
    "casadi_dynamics",
    "mission_scenario",
    "reference_scenario",
    "solve_reference",
    "reintegrate",
    "ode_check",
    "save_reference",
    "load_reference",
    "reference_path",
]


def solve_reference(
    mission: str = "lat0",
    nodes: int = 100,
    constraint_margin: float = 1.0,
    rate_margin: float = 1.0,
    crossrange_weight: float = 0.0,
    print_level: int = 0,
    max_iter: int = 3000,
    ipopt_options: dict[str, Any] | None = None,
    overrides: dict[str, Any] | None = None,
) -> Reference:
    """Solve the two-phase optimal glide of one mission (see the module docstring).

    Args:
        mission: a key of :data:`MISSIONS`.
        nodes: collocation intervals per phase.
        constraint_margin: the Eq. 8 limits are multiplied by this (1 = the paper's limits).
        rate_margin: the bank and AoA rate limits are multiplied by this.
        crossrange_weight: optional extra term w * int (c / 100 km)^2 dt / 1000 s, c the
            distance from the start-target great circle (0: pure control effort).
        print_level: IPOPT's print level (0 silent, 5 the usual log).
        max_iter: IPOPT iteration limit.
        ipopt_options: further IPOPT options, passed through.
        overrides: parameter overrides of the mission's scenario (see
            :func:`mission_scenario`); default none, the paper's model.

    Returns:
        The :class:`Reference`; ``info`` holds IPOPT's status, iteration count and CPU time,
        the objective, the largest defect and the largest path/terminal violations.

    Raises:
        RuntimeError: IPOPT did not converge.
    """
    P = setup(mission, nodes, overrides)
    nlp = transcribe(P, constraint_margin, rate_margin, crossrange_weight)
    sol = _solve(nlp, mission, print_level, max_iter, ipopt_options)
    ref = _assemble(mission, P, nlp, sol)
    path = np.asarray(P.g.map(len(ref.t))(ref.x.T)).T / P.g_sc
    ref.info = {
        "status": str(sol.stats.get("return_status")),
        "overrides": dict(overrides or {}),
        "iterations": int(sol.stats.get("iter_count", -1)),
        "ipopt_time_s": float(sol.ipopt_cpu),
        "solve_wall_s": float(sol.wall),
        "setup_wall_s": float(sol.build),
        "objective": float(np.asarray(sol.res["f"]).item()),
        "nodes_per_phase": P.N,
        "constraint_margin": constraint_margin,
        "rate_margin": rate_margin,
        "crossrange_weight": crossrange_weight,
        "t_switch_s": float(ref.t_switch),
        "t_final_s": float(ref.t_final),
        "max_path_ratio": [float(v) for v in path.max(axis=0)],
        "max_constraint_violation": sol.max_violation,
    }
    return ref


@dataclass(frozen=True)
class _Solution:
    """IPOPT's answer: the raw result, its statistics, the solution vector ``xsol`` and the
    variables ``xv`` it belongs to, the largest bound or constraint violation, and the times
    spent building the solver and solving (wall clock; IPOPT's CPU time) [s]."""

    res: Any
    stats: dict[str, Any]
    xv: Any
    xsol: np.ndarray
    max_violation: float
    build: float
    ipopt_cpu: float
    wall: float

    def value(self, expr: Any) -> np.ndarray:
        """An expression of the decision variables, evaluated at the solution."""
        return np.asarray(ca.Function("ev", [self.xv], [expr])(self.xsol))


def _solve(nlp: Nlp, mission: str, print_level: int, max_iter: int,
           ipopt_options: dict[str, Any] | None) -> _Solution:
    """Build IPOPT on the program, solve it from the warm start and check that it converged."""
    xv = ca.vertcat(*nlp.xs)
    gv = ca.vertcat(*nlp.gs)
    lbx_, ubx_ = np.concatenate(nlp.lbx), np.concatenate(nlp.ubx)
    lbg_, ubg_ = np.concatenate(nlp.lbg), np.concatenate(nlp.ubg)
    build0 = time.perf_counter()
    solver = ca.nlpsol(
        "reference", "ipopt", {"x": xv, "f": nlp.cost, "g": gv},
        {"print_time": False, "error_on_fail": False,
         "ipopt": {"print_level": print_level, "max_iter": max_iter, "tol": 1e-8,
                   "mu_strategy": "adaptive", "sb": "yes", **(ipopt_options or {})}},
    )
    build = time.perf_counter() - build0
    cpu0, wall0 = time.process_time(), time.perf_counter()
    res = solver(x0=np.concatenate(nlp.x_init), lbx=lbx_, ubx=ubx_, lbg=lbg_, ubg=ubg_)
    ipopt_cpu, wall = time.process_time() - cpu0, time.perf_counter() - wall0
    stats = solver.stats()
    if not stats.get("success", False):
        raise RuntimeError(
            f"IPOPT failed on mission {mission!r} ({stats.get('return_status')}, "
            f"{stats.get('iter_count')} iterations)"
        )
    xsol = np.asarray(res["x"]).ravel()
    gsol = np.asarray(res["g"]).ravel()
    max_violation = float(max(np.max(lbg_ - gsol, initial=0.0), np.max(gsol - ubg_, initial=0.0),
                              np.max(lbx_ - xsol, initial=0.0), np.max(xsol - ubx_, initial=0.0)))
    return _Solution(res=res, stats=stats, xv=xv, xsol=xsol, max_violation=max_violation,
                     build=build, ipopt_cpu=ipopt_cpu, wall=wall)


def _assemble(mission: str, P: Problem, nlp: Nlp, sol: _Solution) -> Reference:
    """The nodes and midpoints of both phases on one time axis, in physical units.

    The phase junction appears once, with the free phase's control.
    """
    N, value = P.N, sol.value
    ts: list[np.ndarray] = []
    xs_all: list[np.ndarray] = []
    us_all: list[np.ndarray] = []
    fs_all: list[np.ndarray] = []
    t_start = 0.0
    t_switch = 0.0
    for ph, p in enumerate(nlp.phases):
        Tv = float(value(p.T).item()) * T_SCALE
        tn = t_start + np.linspace(0.0, Tv, N + 1)
        tt = np.empty(2 * N + 1)
        tt[0::2], tt[1::2] = tn, 0.5 * (tn[:-1] + tn[1:])
        zz = np.empty((2 * N + 1, NX))
        zz[0::2], zz[1::2] = value(p.Z).T, value(p.Zm).T
        ww = np.empty((2 * N + 1, NU))
        ww[0::2], ww[1::2] = value(p.W).T, value(p.Wm).T
        ff = np.empty((2 * N + 1, NX))
        ff[0::2], ff[1::2] = value(p.F).T, value(p.Fm).T
        sl = slice(0, None) if ph == 0 else slice(1, None)
        if ph == 1:  # the junction point is kept once, with the free phase's control
            us_all[-1] = ww[0] * P.u_sc
        ts.append(tt[sl])
        xs_all.append(P.x_off + zz[sl] * P.x_sc)
        us_all.extend(list(ww[sl] * P.u_sc))
        fs_all.append(ff[sl] * P.x_sc)
        if ph == 0:
            t_switch = t_start + Tv
        t_start += Tv
    ep = P.episode
    return Reference(
        mission=mission,
        t=np.concatenate(ts),
        x=np.concatenate(xs_all),
        u=np.array(us_all),
        xdot=np.concatenate(fs_all),
        t_switch=float(t_switch),
        target=(float(ep.target_lon), float(ep.target_lat)),
        state0=P.x0,
    )
