"""The reference glide with a mid-route waypoint: can the vehicle reach a lateral divert at all?

The LQR's reference problem (:mod:`hgg.baselines.lqr.transcription`) with one more event: at a
free time the ground point must lie on the **gate** of a waypoint placed like the route
scenarios' (:func:`hgg.model.route_draw.offset_point`): the point a fraction ``frac`` along the
start-target great circle, moved across it by ``offset`` times the initial range. The gate is
the great circle through that point perpendicular to the track, so passing it means "half the
downrange covered"; on it the vehicle must be the offset away from the track. Both together
put the ground point on the waypoint. After it the vehicle must still reach the target (25 km,
1500 m/s, on the target's ground point), within the path limits, the rate and attitude limits,
the AoA hold while V >= 4570 m/s and the mission's 4000 s.

**Phases.** Three, each a Hermite-Simpson phase of the existing transcription (its
:func:`~hgg.baselines.lqr.transcription.collocate`, defects and scaling): with the gate
during the hold (:data:`GATE_IN_HOLD`): hold -> gate, hold -> V = 4570 m/s, free -> target;
with the gate after it (:data:`GATE_AFTER_HOLD`): hold -> V = 4570 m/s, free -> gate, free ->
target. Consecutive phases are linked in all eight states.

**Offset as a variable.** The offset (signed, a fraction of the range, positive left of the
direction of travel) is a decision variable ``D``, and the objective is ``w`` times the control
effort of the reference problem minus ``p * D``, with parameters ``p`` and ``w``. With D's
bounds pinned, p = 0 and w = 1 the program asks "is this offset flyable?"; with D free,
p = +-1 and w = :data:`EXTREME_EFFORT` (small: the effort only regularises the controls, it
must not trade against the offset) it finds the largest or the smallest offset at which the
flight can cross the gate: the window of reachable offsets. The path-limit margins, the rate margin and the AoA hold are bounds, so
one built solver answers every question of a sweep (:class:`WaypointNlp`).

**Start heading.** The mission's start heads along the great circle to the target. A route
scenario's start does not: it heads along the route spline's tangent
(:func:`hgg.model.randomisation.sample_route`, :func:`hgg.core.routes.route_heading`), which
for a lateral waypoint points well off the great circle (16 deg for 10 % at mid-route,
:func:`scenario_heading`). The start heading is therefore a bound too
(:attr:`Settings.heading`): pinned to any value, or free (the best start for the question).

The existing functions are called, never changed: the LQR's reference is built exactly as
before.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np

from hgg.baselines.lqr.model import NU, NX
from hgg.baselines.lqr.solution import Reference
from hgg.baselines.lqr.transcription import (
    T_SCALE,
    Nlp,
    Phase,
    Problem,
    collocate,
    phase_cost,
    rate_bounds,
    scaled_model,
    state_bounds,
)
from hgg.baselines.lqr.warm_start import resample
from hgg.core.geometry import unit_vector
from hgg.core.routes import route_heading, waypoint_arrays
from hgg.model import kernel as kn
from hgg.model.route_draw import offset_point

__all__ = ["EXTREME_EFFORT", "GATE_IN_HOLD", "GATE_AFTER_HOLD", "Gate", "IpoptAnswer", "Settings",
           "WaypointNlp", "bound_start_heading", "gate_of", "ipopt_answer", "scenario_heading",
           "Outcome", "build", "solve"]

EXTREME_EFFORT = 1e-4
"""Weight of the control effort (up to a few units) against the offset (a fraction of the
range) when the offset is maximised or minimised: the extreme is then found to ~1e-4."""

GATE_IN_HOLD = ("gate", "vhold", "target")
"""Phase ends when the waypoint is passed during the AoA hold."""
GATE_AFTER_HOLD = ("vhold", "gate", "target")
"""Phase ends when the waypoint is passed after the AoA hold."""


@dataclass(frozen=True)
class Gate:
    """A waypoint's gate, Earth-centred unit vectors: the great-circle point ``g`` at the
    fraction along, the track's normal ``left`` (left of travel) and its direction ``fwd`` at
    ``g``; the initial great-circle range ``range_m`` [m] and the Earth radius ``re`` [m]."""

    g: np.ndarray
    left: np.ndarray
    fwd: np.ndarray
    range_m: float
    re: float

    def offset_rad(self, frac_of_range: float) -> float:
        """An offset given as a fraction of the range, as an arc [rad]."""
        return frac_of_range * self.range_m / self.re

    def cross(self, lon: np.ndarray, lat: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Along-gate coordinate ``n . fwd`` (0 on the gate) and the cross-track distance
        ``re * asin(n . left)`` [m] of ground points (lon, lat) [rad]."""
        n = np.stack(unit_vector(np.asarray(lon), np.asarray(lat)), axis=-1)
        return n @ self.fwd, self.re * np.arcsin(np.clip(n @ self.left, -1.0, 1.0))


def gate_of(P: Problem, frac: float) -> Gate:
    """The gate of a waypoint at fraction ``frac`` along the mission's great circle."""
    x0, ep = P.x0, P.episode
    s = np.array(unit_vector(x0[kn.S_THETA], x0[kn.S_PHI]))
    t = np.array(unit_vector(ep.target_lon, ep.target_lat))
    left = np.cross(s, t)
    arc = math.atan2(float(np.linalg.norm(left)), float(np.dot(s, t)))
    left /= np.linalg.norm(left)
    fwd0 = np.cross(left, s)
    g = math.cos(frac * arc) * s + math.sin(frac * arc) * fwd0
    return Gate(g=g, left=left, fwd=np.cross(left, g), range_m=float(arc * P.re), re=float(P.re))


def scenario_heading(P: Problem, frac: float, offset: float) -> float:
    """The start heading a route scenario sets for one lateral waypoint, relative to the
    great-circle heading to the target [rad] (positive: turned left).

    The waypoint is placed as the scenarios place it (:func:`~hgg.model.route_draw.offset_point`,
    ``offset`` a signed fraction of the initial range) and the heading is the route spline's
    tangent at the start (:func:`~hgg.core.routes.route_heading`), as
    :func:`hgg.model.randomisation.sample_route` sets it (Table 1's heading error at its
    nominal zero).
    """
    lon, lat, ep = float(P.x0[kn.S_THETA]), float(P.x0[kn.S_PHI]), P.episode
    arc = gate_of(P, frac).range_m
    wlon, wlat = waypoint_arrays([offset_point(lon, lat, ep.target_lon, ep.target_lat, frac,
                                               offset * arc, P.re)])
    psi = float(route_heading(lon, lat, wlon, wlat, ep.target_lon, ep.target_lat))
    return float(math.remainder(psi - P.x0[kn.S_PSI], 2.0 * math.pi))


@dataclass(frozen=True)
class Settings:
    """The bounds of one question put to a built program.

    Attributes:
        offset: the offset, a fraction of the range (signed, left positive); None: free.
        side: with a free offset, +1 maximises it (the farthest left), -1 minimises it (the
            farthest right, or with a start heading turned left the nearest left).
        margins: (3,) multipliers of the heating, dynamic-pressure and load limits
            (``inf``: that limit removed).
        rate_margin: multiplier of the bank and AoA rate limits.
        hold: the AoA hold at 40 deg while V >= 4570 m/s (False: AoA free throughout).
        terminal: the terminal conditions (False: the flight need only pass the waypoint,
            which shows how much reaching the target afterwards costs).
        heading: the start heading relative to the great-circle heading to the target [rad]
            (positive: turned left; 0: the mission's own start); None: free within +-90 deg.
    """

    offset: float | None = 0.05
    side: float = 1.0
    margins: tuple[float, float, float] = (1.0, 1.0, 1.0)
    rate_margin: float = 1.0
    hold: bool = True
    terminal: bool = True
    heading: float | None = 0.0


@dataclass
class WaypointNlp:
    """A built three-phase program and its IPOPT solver.

    Attributes:
        P: the mission's numbers. gate: the waypoint's gate. order: the phase ends.
        frac: the waypoint's fraction along the great circle.
        mission, overrides: the mission's name and model overrides (for re-integration).
        nlp: the program (variables, constraints, phases). D: the offset variable.
        solver: IPOPT on the program, objective ``w * effort - p * D``.
        guess: the current first guess (updated by :func:`solve`: continuation).
        path_rows: (start, count) of each path-limit block in the constraint vector.
        hold_alpha: indices (into the variable vector) of the AoA node states and the AoA
            rates of the hold phases, whose bounds :attr:`Settings.hold` releases.
        rate_rows: indices of every rate variable, scaled by :attr:`Settings.rate_margin`.
        final_node: indices of the last node's states, whose terminal bounds
            :attr:`Settings.terminal` releases to the envelope.
    """

    P: Problem
    gate: Gate
    order: tuple[str, str, str]
    nlp: Nlp
    D: Any
    solver: Any
    guess: np.ndarray
    frac: float = 0.5
    mission: str = "lat0"
    overrides: dict[str, Any] = field(default_factory=dict)
    path_rows: list[tuple[int, int]] = field(default_factory=list)
    hold_alpha: tuple[np.ndarray, np.ndarray] = (np.zeros(0, int), np.zeros(0, int))
    rate_rows: np.ndarray = field(default_factory=lambda: np.zeros(0, int))
    final_node: np.ndarray = field(default_factory=lambda: np.zeros(0, int))


def _phase_bounds(P: Problem, k: int, end: str, hold: bool) -> tuple[np.ndarray, np.ndarray]:
    """Scaled node-state bounds (8, N+1) of phase k: the envelope of the existing problem's
    hold or free phase, the initial state only in phase 0, the V = 4570 m/s event or the
    terminal conditions only where this phase ends with them."""
    zlo, zhi = state_bounds(P, 0 if hold else 1)
    free_lo, free_hi = zlo[:, 1].copy(), zhi[:, 1].copy()  # interior: envelope alone
    if k > 0:
        zlo[:, 0], zhi[:, 0] = free_lo, free_hi
    if (hold and end != "vhold") or (not hold and end != "target"):
        zlo[:, -1], zhi[:, -1] = free_lo, free_hi
    return zlo, zhi


def _guess(P: Problem, ref: Reference, gate: Gate, order: tuple[str, str, str]) -> list[Any]:
    """First guesses (scaled node states, node rates, phase duration) of the three phases,
    from a solved reference split at its gate crossing and its end of hold."""
    along, _ = gate.cross(ref.x[:, kn.S_THETA], ref.x[:, kn.S_PHI])
    k = int(np.argmax(along > 0.0))
    t_gate = float(np.interp(0.0, along[k - 1:k + 1], ref.t[k - 1:k + 1])) if k else 0.5 * ref.t_final
    ends = {"gate": t_gate, "vhold": ref.t_switch, "target": ref.t_final}
    t_ends = sorted(ends[e] for e in order)  # the reference's own order, whatever ``order``
    out, t0 = [], 0.0
    for t1 in t_ends:
        tq = np.linspace(t0, max(t1, t0 + 1.0), P.N + 1)
        xq = resample(ref.t, ref.x, tq)
        uq = resample(ref.t, ref.u, tq) / P.u_sc
        out.append(((xq - P.x_off) / P.x_sc, uq, (tq[-1] - tq[0]) / T_SCALE))
        t0 = t1
    return out


def _gate_constraint(nlp: Nlp, p: Phase, D: Any, gate: Gate, P: Problem) -> None:
    """The phase's last node on the gate (n . fwd = 0) and ``D`` of the range across it
    (n . left = sin(D * range / re))."""
    th = P.x_off[kn.S_THETA] + P.x_sc[kn.S_THETA] * p.Z[kn.S_THETA, -1]
    ph = P.x_off[kn.S_PHI] + P.x_sc[kn.S_PHI] * p.Z[kn.S_PHI, -1]
    n = ca.vertcat(ca.cos(ph) * ca.cos(th), ca.cos(ph) * ca.sin(th), ca.sin(ph))
    nlp.constraint(ca.vertcat(ca.dot(ca.DM(gate.fwd), n),
                              ca.dot(ca.DM(gate.left), n) - ca.sin(D * gate.range_m / gate.re)),
                   np.zeros(2), np.zeros(2))


def build(P: Problem, ref: Reference, frac: float = 0.5,
          order: tuple[str, str, str] = GATE_IN_HOLD, print_level: int = 0,
          max_iter: int = 1500) -> WaypointNlp:
    """Transcribe the waypoint problem and build its IPOPT solver (see the module docstring).

    Args:
        P: the mission's numbers (:func:`~hgg.baselines.lqr.transcription.setup`).
        ref: a solved great-circle reference of the same mission, the first guess.
        frac: the waypoint's fraction along the great circle.
        order: the phase ends, :data:`GATE_IN_HOLD` or :data:`GATE_AFTER_HOLD`.
        print_level: IPOPT's print level. max_iter: IPOPT's iteration limit.
    """
    fz, gz = scaled_model(P)
    gate = gate_of(P, frac)
    nlp = Nlp()
    D = ca.SX.sym("D")
    pw = ca.SX.sym("p", 2)  # (weight of D, weight of the effort)
    rows: list[tuple[int, int]] = []
    rates: list[np.ndarray] = []
    alpha_z: list[np.ndarray] = []
    alpha_u: list[np.ndarray] = []
    n_g = 0
    guesses = _guess(P, ref, gate, order)
    for k, end in enumerate(order):
        hold = k == 0 or (k == 1 and order[0] == "gate")
        p = collocate(k, P.N, fz)
        defect = p.Z[:, 1:] - p.Z[:, :-1] - p.h / 6 * (p.F[:, :-1] + 4 * p.Fm + p.F[:, 1:])
        nlp.constraint(ca.vec(defect), np.zeros(NX * P.N), np.zeros(NX * P.N))
        n_g += NX * P.N
        for Zp, n in ((p.Z, P.N + 1), (p.Zm, P.N)):
            nlp.constraint(ca.vec(gz.map(n)(Zp)), np.full(3 * n, -np.inf), np.ones(3 * n))
            rows.append((n_g, 3 * n))
            n_g += 3 * n
        zlo, zhi = _phase_bounds(P, k, end, hold)
        ulo, uhi = rate_bounds(1 if not hold else 0, 1.0)
        zq, uq, tq = guesses[k]
        off = sum(len(b) for b in nlp.lbx)
        nz, nw = NX * (P.N + 1), NU * (P.N + 1)
        rates.append(np.arange(off + nz, off + nz + nw + NU * P.N))
        final = off + nz - NX + np.arange(NX)
        if hold:
            alpha_z.append(off + kn.S_ALPHA + NX * np.arange(P.N + 1))
            alpha_u.append(off + nz + 1 + NU * np.arange(2 * P.N + 1))
        nlp.variable(p.Z, zlo, zhi, np.clip(zq.T, zlo, zhi))
        uq = np.clip(uq.T, 0.9 * ulo[:, None], 0.9 * uhi[:, None])
        nlp.variable(p.W, np.tile(ulo[:, None], (1, P.N + 1)), np.tile(uhi[:, None], (1, P.N + 1)), uq)
        nlp.variable(p.Wm, np.tile(ulo[:, None], (1, P.N)), np.tile(uhi[:, None], (1, P.N)),
                     0.5 * (uq[:, :-1] + uq[:, 1:]))
        nlp.variable(p.T, np.array([1.0 / T_SCALE]), np.array([4000.0 / T_SCALE]), np.array([tq]))
        nlp.cost = nlp.cost + phase_cost(P, p, 0.0)
        if end == "gate":
            _gate_constraint(nlp, p, D, gate, P)
            n_g += 2
        nlp.phases.append(p)
    for a, b in zip(nlp.phases, nlp.phases[1:], strict=False):
        nlp.constraint(b.Z[:, 0] - a.Z[:, -1], np.zeros(NX), np.zeros(NX))
    # The mission's time limit (the simulator truncates a flight at 4000 s).
    nlp.constraint(sum(p.T for p in nlp.phases) * T_SCALE, np.array([0.0]),
                   np.array([P.scenario.mission.max_time_s]))
    nlp.variable(D, np.array([-0.5]), np.array([0.5]), np.array([0.0]))
    xv, gv = ca.vertcat(*nlp.xs), ca.vertcat(*nlp.gs)
    solver = ca.nlpsol(
        "waypoint", "ipopt", {"x": xv, "f": pw[1] * nlp.cost - pw[0] * D, "g": gv, "p": pw},
        {"print_time": False, "error_on_fail": False,
         "ipopt": {"print_level": print_level, "max_iter": max_iter, "tol": 1e-8,
                   "mu_strategy": "adaptive", "sb": "yes"}})
    return WaypointNlp(P=P, gate=gate, order=order, nlp=nlp, D=D, solver=solver, frac=frac,
                       mission=ref.mission, overrides=dict(ref.info.get("overrides") or {}),
                       guess=np.concatenate(nlp.x_init), path_rows=rows,
                       hold_alpha=(np.concatenate(alpha_z), np.concatenate(alpha_u)),
                       rate_rows=np.concatenate(rates), final_node=final)


@dataclass
class Outcome:
    """IPOPT's answer to one :class:`Settings`.

    Attributes:
        status: IPOPT's return status. success: it converged (to tolerance or acceptably).
        offset: the offset at the answer, a fraction of the range (signed).
        iterations: IPOPT's iterations. wall_s: the solve's wall time [s].
        max_violation: the largest bound or constraint violation (scaled units).
        ref: the trajectory as a :class:`Reference` (nodes and midpoints of the three phases
            on one time axis; ``t_switch`` the end of the hold).
        t_gate: time of the waypoint passage [s].
        heading: the start heading at the answer, relative to the great circle's [rad].
    """

    status: str
    success: bool
    offset: float
    iterations: int
    wall_s: float
    max_violation: float
    ref: Reference
    t_gate: float
    heading: float = 0.0


def bound_start_heading(P: Problem, lbx: np.ndarray, ubx: np.ndarray,
                        heading: float | None) -> None:
    """Pin the start heading at ``heading`` [rad] from the mission's, or free it within
    +-90 deg (None), in the bounds of a program whose phase 0 comes first (state-major)."""
    psi0 = float(P.x0[kn.S_PSI])
    if heading is None:
        lbx[kn.S_PSI] = P.zs(kn.S_PSI, psi0 - 0.5 * math.pi)
        ubx[kn.S_PSI] = P.zs(kn.S_PSI, psi0 + 0.5 * math.pi)
    else:
        lbx[kn.S_PSI] = ubx[kn.S_PSI] = P.zs(kn.S_PSI, psi0 + heading)


@dataclass(frozen=True)
class IpoptAnswer:
    """One solver call: the answer ``xs``, IPOPT's ``status``, whether it converged
    (``success``: to tolerance or acceptably), its ``iterations``, the wall time ``wall_s``
    [s] and the largest constraint violation (scaled units)."""

    xs: np.ndarray
    status: str
    success: bool
    iterations: int
    wall_s: float
    max_violation: float


def ipopt_answer(solver: Any, x0: np.ndarray, lbx: np.ndarray, ubx: np.ndarray,
                 lbg: np.ndarray, ubg: np.ndarray, p: Any) -> IpoptAnswer:
    """Call a built IPOPT solver (guess clipped to the bounds) and read its verdict."""
    import time

    wall0 = time.perf_counter()
    res = solver(x0=np.clip(x0, lbx, ubx), lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg, p=p)
    wall = time.perf_counter() - wall0
    stats = solver.stats()
    status = str(stats.get("return_status"))
    ok = bool(stats.get("success", False)) or status == "Solved_To_Acceptable_Level"
    xs, gs = np.asarray(res["x"]).ravel(), np.asarray(res["g"]).ravel()
    viol = float(max(np.max(lbg - gs, initial=0.0), np.max(gs - ubg, initial=0.0)))
    return IpoptAnswer(xs=xs, status=status, success=ok,
                       iterations=int(stats.get("iter_count", -1)), wall_s=wall,
                       max_violation=viol)


def _bounds(wn: WaypointNlp, st: Settings) -> tuple[np.ndarray, ...]:
    """Variable and constraint bounds of one question (see :class:`Settings`)."""
    P, nlp = wn.P, wn.nlp
    lbx, ubx = np.concatenate(nlp.lbx), np.concatenate(nlp.ubx)
    lbg, ubg = np.concatenate(nlp.lbg), np.concatenate(nlp.ubg)
    lbx[wn.rate_rows] *= st.rate_margin
    ubx[wn.rate_rows] *= st.rate_margin
    if not st.hold:
        lbx[wn.hold_alpha[0]] = P.zs(kn.S_ALPHA, P.c[kn.C_AOA_MIN])
        ubx[wn.hold_alpha[0]] = P.zs(kn.S_ALPHA, P.c[kn.C_AOA_MAX])
        lbx[wn.hold_alpha[1]], ubx[wn.hold_alpha[1]] = -st.rate_margin, st.rate_margin
    if not st.terminal:
        zlo, zhi = _phase_bounds(P, 1, "gate", False)  # a free phase's interior envelope
        lbx[wn.final_node], ubx[wn.final_node] = zlo[:, 1], zhi[:, 1]
    bound_start_heading(P, lbx, ubx, st.heading)
    for start, count in wn.path_rows:  # blocks of (Qdot, q, n) per point, column-major
        ubg[start:start + count] = np.tile(np.asarray(st.margins, dtype=float), count // 3)
    if st.offset is None:
        lbx[-1], ubx[-1] = -0.5, 0.5
    else:
        lbx[-1] = ubx[-1] = st.offset
    return lbx, ubx, lbg, ubg


def solve(wn: WaypointNlp, st: Settings, guess: np.ndarray | None = None,
          keep: bool = True) -> Outcome:
    """Put one question to the built program.

    Args:
        wn: the program (:func:`build`).
        st: the question.
        guess: first guess (default: ``wn.guess``, the last converged answer).
        keep: on success, make the answer the next first guess (continuation).
    """
    lbx, ubx, lbg, ubg = _bounds(wn, st)
    a = ipopt_answer(wn.solver, wn.guess if guess is None else guess, lbx, ubx, lbg, ubg,
                     [st.side, EXTREME_EFFORT] if st.offset is None else [0.0, 1.0])
    if a.success and keep:
        wn.guess = a.xs
    ref, t_gate = _trajectory(wn, a.xs)
    return Outcome(status=a.status, success=a.success, offset=float(a.xs[-1]),
                   iterations=a.iterations, wall_s=a.wall_s,
                   max_violation=a.max_violation, ref=ref, t_gate=t_gate,
                   heading=float(ref.x[0, kn.S_PSI] - wn.P.x0[kn.S_PSI]))


def _trajectory(wn: WaypointNlp, xs: np.ndarray) -> tuple[Reference, float]:
    """The answer's nodes and midpoints on one time axis, physical units (junctions once)."""
    P, N = wn.P, wn.P.N
    xv = ca.vertcat(*wn.nlp.xs)
    ts: list[np.ndarray] = []
    xx: list[np.ndarray] = []
    uu: list[np.ndarray] = []
    ff: list[np.ndarray] = []
    t0, t_switch, t_gate = 0.0, 0.0, 0.0
    for k, p in enumerate(wn.nlp.phases):
        ev = ca.Function("ev", [xv], [p.T, p.Z, p.Zm, p.W, p.Wm, p.F, p.Fm])
        T, Z, Zm, W, Wm, F, Fm = (np.asarray(v) for v in ev(xs))
        Tv = float(T.item()) * T_SCALE
        tn = t0 + np.linspace(0.0, Tv, N + 1)
        tt = np.empty(2 * N + 1)
        tt[0::2], tt[1::2] = tn, 0.5 * (tn[:-1] + tn[1:])
        z, w, f = (np.empty((2 * N + 1, m)) for m in (NX, NU, NX))
        z[0::2], z[1::2], w[0::2], w[1::2], f[0::2], f[1::2] = Z.T, Zm.T, W.T, Wm.T, F.T, Fm.T
        sl = slice(0, None) if k == 0 else slice(1, None)
        if k > 0:  # the junction keeps the later phase's control
            uu[-1][-1] = w[0] * P.u_sc
        ts.append(tt[sl])
        xx.append(P.x_off + z[sl] * P.x_sc)
        uu.append(w[sl] * P.u_sc)
        ff.append(f[sl] * P.x_sc)
        t0 += Tv
        if wn.order[k] == "vhold":
            t_switch = t0
        if wn.order[k] == "gate":
            t_gate = t0
    ep, x = P.episode, np.concatenate(xx)
    # The start heading as the mission's heading error, so that the reference's scenario
    # (:func:`~hgg.baselines.lqr.solution.reference_scenario`) starts where the answer does.
    herr = math.degrees(float(x[0, kn.S_PSI] - P.x0[kn.S_PSI]))
    ref = Reference(mission=wn.mission, t=np.concatenate(ts), x=x,
                    u=np.concatenate(uu), xdot=np.concatenate(ff), t_switch=t_switch,
                    target=(float(ep.target_lon), float(ep.target_lat)), state0=x[0].copy(),
                    info={"overrides": {**wn.overrides, "heading_err_init_deg": herr}})
    return ref, t_gate
