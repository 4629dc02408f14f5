"""The reference glide around no-fly zones: can the vehicle fly a zone route at all?

The LQR's reference problem (:func:`hgg.baselines.lqr.transcription.transcribe`: two
Hermite-Simpson phases, the AoA hold to V = 4570 m/s then free AoA to 25 km and 1500 m/s over
the target, the path limits of Eq. 8, the attitude and rate limits, the 4000 s limit) flown
from one route episode's own start to its own target, with one more family of path
constraints: at every collocation node and midpoint the ground point lies outside every zone,

    n(theta, phi) . c_k <= cos(r_k / R_E)

with ``n`` the ground point's unit vector, ``c_k`` the zone's centre and ``r_k`` its radius
(an arc on the sphere, as :func:`hgg.core.zones.inside` measures it). The zones are
parameters of the built program, so a continuation in their radius (``scale`` of each
radius, from 0 to 1) needs no rebuild.

**The model.** The nominal vehicle and atmosphere (``lat0``'s "Ideal-E" scenario, no
dispersion, failure, lag or noise); the start state, start heading and target are the
episode's (:func:`episode_problem`). The start heading is the route spline's tangent the
scenario sets (:func:`hgg.model.randomisation.sample_route`), or another pinned value, or
free within +-90 deg (:attr:`ZoneSettings.heading`).

**The first guess** is :func:`~hgg.baselines.lqr.warm_start.warm_start_flight` flown on the
episode with its waypoints, so it follows the planner's route around the zones: the program
starts on the planner's side of each zone, and a solution it finds passes each zone on the
side the guess does (the program is not convex; another side is another local problem).

Answers are IPOPT's local verdicts: "infeasible" means no flight was found from this guess,
not a proof that none exists.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np

from hgg.baselines.lqr.solution import Reference
from hgg.baselines.lqr.transcription import T_SCALE, Problem, setup, transcribe
from hgg.baselines.lqr.waypoint_problem import bound_start_heading, ipopt_answer
from hgg.core.geometry import unit_vector
from hgg.model import kernel as kn
from hgg.model.randomisation import Episode

__all__ = ["MAX_ZONES", "ZoneNlp", "ZoneSettings", "ZoneOutcome", "episode_problem", "build",
           "solve", "start_episode", "as_reference", "clearance_m", "zone_parameters"]

MAX_ZONES = 2
"""Zones a built program holds; an episode with fewer fills the rest with empty ones."""


def episode_problem(ep: Episode, nodes: int) -> Problem:
    """The reference problem's numbers for one episode's start and target, nominal model.

    The episode's model factors, failures and noise are reset to nominal; its start state,
    target, waypoints and zones are kept.
    """
    P = setup("lat0", nodes, None)
    v = P.scenario.vehicle
    nominal = ep.replace(lift_scale=1.0, drag_scale=1.0, density_scale=1.0, gain_bank=1.0,
                         gain_aoa=1.0, act_noise=None, obs_noise=None, mass_kg=v.mass_kg,
                         area_m2=v.area_m2, divert_time_s=math.inf,
                         divert_lon=ep.target_lon, divert_lat=ep.target_lat)
    return dataclasses.replace(P, episode=nominal, x0=np.array(nominal.state0, dtype=float))


@dataclass(frozen=True)
class ZoneSettings:
    """One question put to a built program.

    Attributes:
        scale: multiplier of every zone's radius (0: no zones; 1: the zones as drawn).
        heading: the start heading relative to the episode's [rad] (0: the scenario's own
            start); None: free within +-90 deg of it.
        margin_m: extra clearance added to every (scaled) radius [m].
    """

    scale: float = 1.0
    heading: float | None = 0.0
    margin_m: float = 0.0


@dataclass
class ZoneNlp:
    """A built program and its solver.

    Attributes:
        P: the episode's numbers. zones: (k, 4) centres (unit vectors) and radii [m] of the
        episode's zones. solver: IPOPT, parameters (4 * MAX_ZONES,): centre and cos(arc) of
        each zone. guess: the current first guess (updated on success: continuation).
        initial: the first guess from the warm-start flight, to start a question afresh.
        lbx, ubx, lbg, ubg: the program's bounds. zone_rows: the zone constraints' rows.
        phases: the phases' symbols (for the trajectory). xv: all variables.
    """

    P: Problem
    zones: np.ndarray
    solver: Any
    guess: np.ndarray
    initial: np.ndarray
    lbx: np.ndarray
    ubx: np.ndarray
    lbg: np.ndarray
    ubg: np.ndarray
    phases: list[Any]
    xv: Any


def _ground(P: Problem, Z: Any) -> Any:
    """Unit vectors (3, n) of the ground points of scaled node states ``Z`` (8, n)."""
    th = P.x_off[kn.S_THETA] + P.x_sc[kn.S_THETA] * Z[kn.S_THETA, :]
    ph = P.x_off[kn.S_PHI] + P.x_sc[kn.S_PHI] * Z[kn.S_PHI, :]
    return ca.vertcat(ca.cos(ph) * ca.cos(th), ca.cos(ph) * ca.sin(th), ca.sin(ph))


def build(P: Problem, print_level: int = 0, max_iter: int = 1000) -> ZoneNlp:
    """Transcribe the zone problem for ``P``'s episode and build its solver."""
    ep = P.episode
    if len(ep.zones) > MAX_ZONES:
        raise ValueError(f"zone_problem holds at most {MAX_ZONES} zones, the episode has "
                         f"{len(ep.zones)}")
    nlp = transcribe(P, 1.0, 1.0, 0.0)
    pz = ca.SX.sym("pz", 4 * MAX_ZONES)
    for p in nlp.phases:
        for Zp in (p.Z, p.Zm):
            n = _ground(P, Zp)
            for k in range(MAX_ZONES):
                c = pz[4 * k:4 * k + 3]
                expr = ca.mtimes(c.T, n) - pz[4 * k + 3]
                m = int(expr.shape[1])
                nlp.constraint(ca.vec(expr), np.full(m, -np.inf), np.zeros(m))
    # The mission's time limit, as the waypoint problem has it.
    nlp.constraint(sum(p.T for p in nlp.phases) * T_SCALE, np.array([0.0]),
                   np.array([P.scenario.mission.max_time_s]))
    xv, gv = ca.vertcat(*nlp.xs), ca.vertcat(*nlp.gs)
    solver = ca.nlpsol(
        "zones", "ipopt", {"x": xv, "f": nlp.cost, "g": gv, "p": pz},
        {"print_time": False, "error_on_fail": False,
         "ipopt": {"print_level": print_level, "max_iter": max_iter, "tol": 1e-8,
                   "mu_strategy": "adaptive", "sb": "yes"}})
    zones = np.array([[*unit_vector(z.lon, z.lat), z.radius] for z in ep.zones]).reshape(-1, 4)
    x_init = np.concatenate(nlp.x_init)
    return ZoneNlp(P=P, zones=zones, solver=solver, guess=x_init, initial=x_init.copy(),
                   lbx=np.concatenate(nlp.lbx), ubx=np.concatenate(nlp.ubx),
                   lbg=np.concatenate(nlp.lbg), ubg=np.concatenate(nlp.ubg),
                   phases=list(nlp.phases), xv=xv)


def zone_parameters(zn: ZoneNlp, scale: float, margin_m: float = 0.0) -> np.ndarray:
    """The solver's parameters: each zone's centre and cos(arc of its scaled radius); an
    empty slot has cos = 1.0 (no point is beyond it)."""
    re = float(zn.P.re)
    out = np.tile(np.array([1.0, 0.0, 0.0, 1.0]), MAX_ZONES)
    for k, (cx, cy, cz, r) in enumerate(zn.zones):
        arc = (scale * r + (margin_m if scale > 0 else 0.0)) / re
        out[4 * k:4 * k + 4] = (cx, cy, cz, math.cos(arc))
    return out


@dataclass
class ZoneOutcome:
    """IPOPT's answer to one :class:`ZoneSettings`.

    Attributes:
        status, success, iterations, wall_s: IPOPT's verdict, iterations and wall time [s].
        max_violation: the largest constraint violation (scaled units).
        t: (M,) times [s], x: (M, 8) states, u: (M, 2) rates of the nodes and midpoints.
        clearance_m: the smallest distance of the trajectory's points outside a zone's edge
            (negative: inside) [m]; ``inf`` without zones.
        heading: the start heading at the answer, relative to the episode's [rad].
    """

    status: str
    success: bool
    iterations: int
    wall_s: float
    max_violation: float
    t: np.ndarray
    x: np.ndarray
    u: np.ndarray
    clearance_m: float
    heading: float


def solve(zn: ZoneNlp, st: ZoneSettings, keep: bool = True) -> ZoneOutcome:
    """Put one question to the built program, warm-started from the last converged answer."""
    P = zn.P
    lbx, ubx = zn.lbx.copy(), zn.ubx.copy()
    bound_start_heading(P, lbx, ubx, st.heading)
    a = ipopt_answer(zn.solver, zn.guess, lbx, ubx, zn.lbg, zn.ubg,
                     zone_parameters(zn, st.scale, st.margin_m))
    if a.success and keep:
        zn.guess = a.xs
    t, x, u = trajectory(zn, a.xs)
    return ZoneOutcome(status=a.status, success=a.success, iterations=a.iterations,
                       wall_s=a.wall_s, max_violation=a.max_violation, t=t, x=x, u=u,
                       clearance_m=clearance_m(zn, x),
                       heading=float(x[0, kn.S_PSI] - P.x0[kn.S_PSI]))


def clearance_m(zn: ZoneNlp, x: np.ndarray) -> float:
    """Smallest distance outside a zone's edge over the points ``x`` (M, 8) [m]."""
    if not len(zn.zones):
        return math.inf
    n = np.stack(unit_vector(x[:, kn.S_THETA], x[:, kn.S_PHI]), axis=-1)
    arcs = np.arccos(np.clip(n @ zn.zones[:, :3].T, -1.0, 1.0))
    return float(np.min(arcs * float(zn.P.re) - zn.zones[:, 3]))


def trajectory(zn: ZoneNlp, xs: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The answer's nodes and midpoints on one time axis, physical units (junction once)."""
    P, N = zn.P, zn.P.N
    ts, xx, uu = [], [], []
    t0 = 0.0
    for k, p in enumerate(zn.phases):
        ev = ca.Function("ev", [zn.xv], [p.T, p.Z, p.Zm, p.W, p.Wm])
        T, Z, Zm, W, Wm = (np.asarray(v) for v in ev(xs))
        Tv = float(T.item()) * T_SCALE
        tn = t0 + np.linspace(0.0, Tv, N + 1)
        tt = np.empty(2 * N + 1)
        tt[0::2], tt[1::2] = tn, 0.5 * (tn[:-1] + tn[1:])
        z, w = np.empty((2 * N + 1, 8)), np.empty((2 * N + 1, 2))
        z[0::2], z[1::2], w[0::2], w[1::2] = Z.T, Zm.T, W.T, Wm.T
        sl = slice(0, None) if k == 0 else slice(1, None)
        ts.append(tt[sl])
        xx.append(P.x_off + z[sl] * P.x_sc)
        uu.append(w[sl] * P.u_sc)
        t0 += Tv
    return np.concatenate(ts), np.concatenate(xx), np.concatenate(uu)


def as_reference(zn: ZoneNlp, o: ZoneOutcome) -> Reference:
    """An answer as a :class:`Reference` (``xdot`` from the model at its points), to be flown
    open loop by :func:`hgg.baselines.lqr.replay.reintegrate` with :func:`start_episode`."""
    P = zn.P
    xdot = np.asarray(P.f.map(len(o.t))(o.x.T, o.u.T)).T
    ep = P.episode
    k = int(np.argmax(o.x[:, kn.S_V] < float(P.v_hold)))
    return Reference(mission="lat0", t=o.t, x=o.x, u=o.u, xdot=xdot,
                     t_switch=float(o.t[k]) if k else float(o.t[-1]),
                     target=(float(ep.target_lon), float(ep.target_lat)),
                     state0=o.x[0].copy(), info={})


def start_episode(zn: ZoneNlp, o: ZoneOutcome) -> Episode:
    """The program's episode started where the answer starts (its heading may differ from
    the episode's when it was free or moved)."""
    return zn.P.episode.replace(state0=tuple(float(v) for v in o.x[0]))
