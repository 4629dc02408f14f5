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
interpolant), ``nodes`` intervals per phase, every variable scaled to order one (see
:data:`_X_OFF`, :data:`_X_SCALE`), the quadrature of the objective by Simpson's rule. The
equations of motion are not re-typed here: :func:`casadi_dynamics` calls the plain-Python
originals (``.py_func``) of :mod:`hgg.core` on CasADi symbols, so the optimiser, the tracker
and the simulator share one model.

**Warm start.** A flight in hgg's own simulator under a simple feedback law (bank magnitude
from the line-of-sight flight-path error, bank reversals from the heading error, AoA from the
speed error against the reference speed profile of Eq. 18a), resampled onto the mesh.

**Check.** :func:`reintegrate` flies the solution's attitude profile open loop in
:class:`~hgg.model.sim.BatchSim` (the same kernel as the envs; rates held for each 5 s guidance
period, each chosen to reach the reference bank and AoA at the period's end) and reports the
terminal miss, which measures the transcription and hold-discretisation error together.
"""

from __future__ import annotations

import json
import math
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import casadi as ca
import numpy as np

from hgg.common.shipped import shipped_path
from hgg.core.aerodynamics import coefficients, lift_drag
from hgg.core.atmosphere import density
from hgg.core.constraints import dynamic_pressure, heating_rate, load
from hgg.core.eom import state_rates
from hgg.model import kernel as kn
from hgg.model.params import Scenario
from hgg.model.randomisation import Episode, nominal_episode
from hgg.model.scenarios import get_scenario
from hgg.model.sim import BatchSim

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

D2R = math.pi / 180.0

MISSIONS: dict[str, float] = {"lat0": 0.0, "lat30": 30.0}
"""The two 8000 km missions of Sec. V.B: start and target latitude [deg], by name."""

MODELS_DIR = shipped_path("lqr")
"""Where the cached references live (``reference_<mission>.npz``): ``models/lqr`` in a source
checkout, package data in an installed wheel (:mod:`hgg.common.shipped`)."""

NX, NU = 8, 2
# NLP scaling: physical x = _X_OFF + _X_SCALE * z (simulator order R, theta, phi, V, gamma,
# psi, alpha, sigma); the offset of R is the Earth radius, so z[0] is altitude / 100 km.
_X_SCALE = np.array([1.0e5, 1.0, 0.1, 5.0e3, 0.1, 1.0, 0.5, 1.0])
_T_SCALE = 1000.0  # phase durations in units of 1000 s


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


def reference_scenario(ref: Reference) -> Scenario:
    """The scenario (model) a reference was solved with."""
    return mission_scenario(ref.mission, ref.info.get("overrides"))


# --------------------------------------------------------------------------------------------
# The model on CasADi symbols
# --------------------------------------------------------------------------------------------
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


# --------------------------------------------------------------------------------------------
# The solution
# --------------------------------------------------------------------------------------------
@dataclass
class Reference:
    """One optimal reference trajectory (SI units, radians).

    Attributes:
        mission: name of the mission (a key of :data:`MISSIONS`).
        t: (M,) times of the collocation nodes and midpoints of both phases, strictly
            increasing (the duplicate phase-junction point is kept once) [s].
        x: (M, 8) states there, simulator order (R, theta, phi, V, gamma, psi, alpha, sigma).
        u: (M, 2) controls there: bank rate, AoA rate [rad/s].
        xdot: (M, 8) state derivatives there (for cubic Hermite interpolation).
        t_switch: end of the AoA hold, V = 4570 m/s [s].
        target: (lon, lat) of the target [rad].
        state0: the initial state (8,).
        info: solver statistics and checks (JSON-serialisable).
    """

    mission: str
    t: np.ndarray
    x: np.ndarray
    u: np.ndarray
    xdot: np.ndarray
    t_switch: float
    target: tuple[float, float]
    state0: np.ndarray
    info: dict[str, Any] = field(default_factory=dict)

    @property
    def t_final(self) -> float:
        """Final time of the reference [s]."""
        return float(self.t[-1])

    def state_at(self, t: np.ndarray | float) -> np.ndarray:
        """States at times ``t`` by cubic Hermite interpolation, clamped to [0, t_final]."""
        from scipy.interpolate import CubicHermiteSpline

        tt = np.clip(np.asarray(t, dtype=float), self.t[0], self.t[-1])
        return CubicHermiteSpline(self.t, self.x, self.xdot, axis=0)(tt)

    def control_at(self, t: np.ndarray | float) -> np.ndarray:
        """Controls at times ``t`` by linear interpolation, clamped to [0, t_final]."""
        tt = np.clip(np.asarray(t, dtype=float), self.t[0], self.t[-1])
        return np.stack([np.interp(tt, self.t, self.u[:, j]) for j in range(NU)], axis=-1)


def reference_path(mission: str, directory: Path | str | None = None) -> Path:
    """The cache file of a mission's reference, ``<directory>/reference_<mission>.npz``."""
    return Path(directory or MODELS_DIR) / f"reference_{mission}.npz"


def save_reference(ref: Reference, path: Path | str) -> Path:
    """Write a reference as a small ``.npz`` (arrays plus a JSON ``meta`` string)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    meta = {"mission": ref.mission, "t_switch": ref.t_switch, "target": list(ref.target),
            "info": ref.info}
    np.savez_compressed(
        path, t=ref.t, x=ref.x, u=ref.u, xdot=ref.xdot, state0=ref.state0,
        meta=np.array(json.dumps(meta)),
    )
    return path


def load_reference(name_or_path: str | Path | None = None) -> Reference:
    """Load a cached reference.

    Args:
        name_or_path: a mission name (``"lat0"``, the default, or ``"lat30"``), looked up
            under :data:`MODELS_DIR`, or the path of an ``.npz`` written by
            :func:`save_reference`.

    Raises:
        FileNotFoundError: no cache file; ``hgg reference`` (``make reference``) writes it.
    """
    name = "lat0" if name_or_path is None else str(name_or_path)
    path = reference_path(name) if name in MISSIONS else Path(name)
    if not path.exists():
        raise FileNotFoundError(
            f"no cached LQR reference at {path}; run `hgg reference` (make reference) first"
        )
    with np.load(path, allow_pickle=False) as z:
        meta = json.loads(str(z["meta"]))
        return Reference(
            mission=meta["mission"], t=z["t"], x=z["x"], u=z["u"], xdot=z["xdot"],
            t_switch=float(meta["t_switch"]), target=tuple(meta["target"]),  # type: ignore[arg-type]
            state0=z["state0"], info=meta["info"],
        )


# --------------------------------------------------------------------------------------------
# Warm start: a flight in the simulator under a simple feedback law
# --------------------------------------------------------------------------------------------
def _warm_start_flight(s: Scenario, ep: Episode) -> tuple[np.ndarray, np.ndarray]:
    """Fly a heuristic feedback law in hgg's simulator; return times (K,) and states (K, 8).

    Bank: cos(sigma) = 0.3 + 20 (gamma_ref - gamma) with gamma_ref the line of sight to the
    target at 25 km (Eq. 17), its sign flipped whenever the heading error leaves a 1 deg
    deadband. AoA (after the hold): 17 deg (about the maximum L/D) plus 0.02 deg per m/s of
    speed above the reference profile of Eq. 18a, within [5, 40] deg. It needs only to come
    near the target; IPOPT does the rest.
    """
    sim = BatchSim(s, 1)
    sim.load(0, ep)
    sim.observe(np.zeros(1, dtype=np.int64))
    c = sim.C
    tg = s.simulation.guidance_period_s
    m = s.mission
    sign = 1.0
    ts, xs = [0.0], [sim.X[0, :NX].copy()]
    act = np.zeros((1, 2))
    for _ in range(kn.max_guidance_steps(s)):
        x = sim.X[0]
        obs = sim.OBS[0].astype(float)
        d, psi_err, h_err = obs[3], obs[5], obs[6]
        gamma_ref = -math.atan2(h_err, d)
        cos_s = min(1.0, max(-1.0, 0.3 + 20.0 * (gamma_ref - x[kn.S_GAMMA])))
        if psi_err > 1.0 * D2R:
            sign = -1.0
        elif psi_err < -1.0 * D2R:
            sign = 1.0
        sig_des = sign * min(math.acos(cos_s), 150.0 * D2R)
        v_ref = m.target_speed_mps + (ep.v_init - m.target_speed_mps) * (
            1.0 - math.exp(-d / m.vref_tau_m)
        )
        a_des = min(40.0, max(5.0, 17.0 + 0.02 * (x[kn.S_V] - v_ref))) * D2R
        act[0, 0] = (sig_des - x[kn.S_SIGMA]) / (tg * c[kn.C_BANK_RATE])
        act[0, 1] = (a_des - x[kn.S_ALPHA]) / (tg * c[kn.C_AOA_RATE])
        sim.step(np.clip(act, -1.0, 1.0))
        ts.append(sim.time_s(0))
        xs.append(sim.X[0, :NX].copy())
        if sim.TERM[0] or sim.TRUNC[0] or x[kn.S_V] < m.target_speed_mps:
            break
    return np.array(ts), np.array(xs)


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


def _resample(t: np.ndarray, x: np.ndarray, tq: np.ndarray) -> np.ndarray:
    return np.stack([np.interp(tq, t, x[:, j]) for j in range(x.shape[1])], axis=1)


# --------------------------------------------------------------------------------------------
# The NLP
# --------------------------------------------------------------------------------------------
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
    s = mission_scenario(mission, overrides)
    ep = nominal_episode(s)
    c = kn.scenario_constants(s)
    f, g = casadi_dynamics(s)
    re = c[kn.C_RE]
    x_off = np.array([re, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    x_sc = _X_SCALE
    u_sc = np.array([c[kn.C_BANK_RATE], c[kn.C_AOA_RATE]])
    g_sc = np.array([c[kn.C_QDOT_MAX], c[kn.C_Q_MAX], c[kn.C_N_MAX]])
    x0 = np.array(ep.state0, dtype=float)
    v_hold = c[kn.C_VHOLD]
    N = int(nodes)
    inf = np.inf

    def zs(j: int, val: float) -> float:
        """Physical value of state j -> scaled."""
        return float((val - x_off[j]) / x_sc[j])

    # Scaled dynamics and path quantities, mapped over a phase's columns.
    z = ca.SX.sym("z", NX)
    w = ca.SX.sym("w", NU)
    zdot = f(x_off + x_sc * z, u_sc * w) / x_sc
    fz = ca.Function("fz", [z, w], [zdot])
    gz = ca.Function("gz", [z], [g(x_off + x_sc * z) / g_sc])

    # Warm start: the simulated flight, split at V = 4570 m/s.
    tw, xw = _warm_start_flight(s, ep)
    k_sw = int(np.argmax(xw[:, kn.S_V] < v_hold)) or len(tw) // 2
    t1w = max(tw[k_sw], 100.0)
    t2w = max(tw[-1] - t1w, 100.0)

    # Decision variables, their bounds and initial guesses; constraints g with bounds.
    xs_, lbx, ubx, x_init = [], [], [], []
    gs_, lbg, ubg = [], [], []
    cost: Any = 0
    phases = []
    for ph in range(2):
        Z = ca.SX.sym(f"Z{ph}", NX, N + 1)
        W = ca.SX.sym(f"W{ph}", NU, N + 1)
        Wm = ca.SX.sym(f"Wm{ph}", NU, N)
        T = ca.SX.sym(f"T{ph}")
        h = T * _T_SCALE / N
        F = fz.map(N + 1)(Z, W)
        Zm = 0.5 * (Z[:, :-1] + Z[:, 1:]) + h / 8 * (F[:, :-1] - F[:, 1:])
        Fm = fz.map(N)(Zm, Wm)
        # Hermite-Simpson defects.
        defect = Z[:, 1:] - Z[:, :-1] - h / 6 * (F[:, :-1] + 4 * Fm + F[:, 1:])
        gs_.append(ca.vec(defect))
        lbg.append(np.zeros(NX * N))
        ubg.append(np.zeros(NX * N))
        # Eq. 8 path constraints at nodes and midpoints.
        for Zp, n in ((Z, N + 1), (Zm, N)):
            gs_.append(ca.vec(gz.map(n)(Zp)))
            lbg.append(np.full(3 * n, -inf))
            ubg.append(np.full(3 * n, constraint_margin))
        # State bounds (simple bounds on the node variables).
        lo = np.array([re + 15.0e3, -inf, -inf, 1000.0, -45.0 * D2R, -inf,
                       c[kn.C_AOA_MIN], c[kn.C_BANK_MIN]])
        hi = np.array([re + 200.0e3, inf, inf, 8000.0, 45.0 * D2R, inf,
                       c[kn.C_AOA_MAX], c[kn.C_BANK_MAX]])
        if ph == 0:  # AoA held at 40 deg while V >= 4570 m/s (Sec. II.C)
            lo[kn.S_ALPHA] = hi[kn.S_ALPHA] = c[kn.C_AOA_MAX]
            lo[kn.S_V] = v_hold
        else:
            hi[kn.S_V] = v_hold
        zlo = np.tile(((lo - x_off) / x_sc)[:, None], (1, N + 1))
        zhi = np.tile(((hi - x_off) / x_sc)[:, None], (1, N + 1))
        if ph == 0:  # initial state and the V = 4570 m/s event
            zlo[:, 0] = zhi[:, 0] = (x0 - x_off) / x_sc
            zlo[kn.S_V, -1] = zhi[kn.S_V, -1] = zs(kn.S_V, v_hold)
        else:  # terminal conditions: 25 km over the target at 1500 m/s
            for j, val in ((kn.S_R, re + c[kn.C_HTARG]), (kn.S_THETA, ep.target_lon),
                           (kn.S_PHI, ep.target_lat), (kn.S_V, c[kn.C_VTARG])):
                zlo[j, -1] = zhi[j, -1] = zs(j, val)
        # Rate bounds; no AoA rate during the hold.
        ulo = np.array([-rate_margin, -rate_margin if ph else 0.0])
        uhi = -ulo
        # Warm start from the simulated flight.
        tq = np.linspace(0.0, t1w, N + 1) if ph == 0 else np.linspace(t1w, t1w + t2w, N + 1)
        xq = _resample(tw, xw, tq)
        if ph == 0:
            xq[:, kn.S_ALPHA] = c[kn.C_AOA_MAX]
        zq = np.clip(((xq - x_off) / x_sc).T, zlo, zhi)
        dq = np.gradient(xq[:, [kn.S_SIGMA, kn.S_ALPHA]], tq, axis=0) / u_sc
        dq = np.clip(dq, 0.9 * ulo, 0.9 * uhi).T
        t_lo, t_hi = 50.0 / _T_SCALE, (3000.0 if ph == 0 else 4000.0) / _T_SCALE
        for var, lo_b, hi_b, guess in (
            (Z, zlo, zhi, zq),
            (W, np.tile(ulo[:, None], (1, N + 1)), np.tile(uhi[:, None], (1, N + 1)), dq),
            (Wm, np.tile(ulo[:, None], (1, N)), np.tile(uhi[:, None], (1, N)),
             0.5 * (dq[:, :-1] + dq[:, 1:])),
            (T, np.array([t_lo]), np.array([t_hi]), np.array([(t1w, t2w)[ph] / _T_SCALE])),
        ):
            xs_.append(ca.vec(var))
            lbx.append(np.asarray(lo_b).ravel(order="F"))
            ubx.append(np.asarray(hi_b).ravel(order="F"))
            x_init.append(np.asarray(guess).ravel(order="F"))
        # Objective: control effort by Simpson's rule (module docstring).
        L, Lm = ca.sum1(W**2), ca.sum1(Wm**2)
        if crossrange_weight > 0.0:
            L = L + crossrange_weight * _crossrange(Z, x_off, x_sc, x0, ep, re) ** 2
            Lm = Lm + crossrange_weight * _crossrange(Zm, x_off, x_sc, x0, ep, re) ** 2
        cost = cost + h / 6 * ca.sum2(L[:, :-1] + 4 * Lm + L[:, 1:]) / _T_SCALE
        phases.append((Z, W, Wm, T, Zm, F, Fm))
    # Phase linkage: the free phase starts where the hold ends (all eight states).
    gs_.append(phases[1][0][:, 0] - phases[0][0][:, -1])
    lbg.append(np.zeros(NX))
    ubg.append(np.zeros(NX))

    xv = ca.vertcat(*xs_)
    gv = ca.vertcat(*gs_)
    lbx_, ubx_ = np.concatenate(lbx), np.concatenate(ubx)
    lbg_, ubg_ = np.concatenate(lbg), np.concatenate(ubg)
    build0 = time.perf_counter()
    solver = ca.nlpsol(
        "reference", "ipopt", {"x": xv, "f": cost, "g": gv},
        {"print_time": False, "error_on_fail": False,
         "ipopt": {"print_level": print_level, "max_iter": max_iter, "tol": 1e-8,
                   "mu_strategy": "adaptive", "sb": "yes", **(ipopt_options or {})}},
    )
    build = time.perf_counter() - build0
    cpu0, wall0 = time.process_time(), time.perf_counter()
    res = solver(x0=np.concatenate(x_init), lbx=lbx_, ubx=ubx_, lbg=lbg_, ubg=ubg_)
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

    def value(expr: Any) -> np.ndarray:
        return np.asarray(ca.Function("ev", [xv], [expr])(xsol))

    # Assemble nodes and midpoints of both phases on one time axis.
    ts: list[np.ndarray] = []
    xs_all: list[np.ndarray] = []
    us_all: list[np.ndarray] = []
    fs_all: list[np.ndarray] = []
    t_start = 0.0
    t_switch = 0.0
    for ph, (Z, W, Wm, T, Zm, F, Fm) in enumerate(phases):
        Tv = float(value(T).item()) * _T_SCALE
        tn = t_start + np.linspace(0.0, Tv, N + 1)
        tt = np.empty(2 * N + 1)
        tt[0::2], tt[1::2] = tn, 0.5 * (tn[:-1] + tn[1:])
        zz = np.empty((2 * N + 1, NX))
        zz[0::2], zz[1::2] = value(Z).T, value(Zm).T
        ww = np.empty((2 * N + 1, NU))
        ww[0::2], ww[1::2] = value(W).T, value(Wm).T
        ff = np.empty((2 * N + 1, NX))
        ff[0::2], ff[1::2] = value(F).T, value(Fm).T
        sl = slice(0, None) if ph == 0 else slice(1, None)
        if ph == 1:  # the junction point is kept once, with the free phase's control
            us_all[-1] = ww[0] * u_sc
        ts.append(tt[sl])
        xs_all.append(x_off + zz[sl] * x_sc)
        us_all.extend(list(ww[sl] * u_sc))
        fs_all.append(ff[sl] * x_sc)
        if ph == 0:
            t_switch = t_start + Tv
        t_start += Tv
    ref = Reference(
        mission=mission,
        t=np.concatenate(ts),
        x=np.concatenate(xs_all),
        u=np.array(us_all),
        xdot=np.concatenate(fs_all),
        t_switch=float(t_switch),
        target=(float(ep.target_lon), float(ep.target_lat)),
        state0=x0,
    )
    path = np.asarray(g.map(len(ref.t))(ref.x.T)).T / g_sc
    ref.info = {
        "status": str(stats.get("return_status")),
        "overrides": dict(overrides or {}),
        "iterations": int(stats.get("iter_count", -1)),
        "ipopt_time_s": float(ipopt_cpu),
        "solve_wall_s": float(wall),
        "setup_wall_s": float(build),
        "objective": float(np.asarray(res["f"]).item()),
        "nodes_per_phase": N,
        "constraint_margin": constraint_margin,
        "rate_margin": rate_margin,
        "crossrange_weight": crossrange_weight,
        "t_switch_s": float(t_switch),
        "t_final_s": float(ref.t_final),
        "max_path_ratio": [float(v) for v in path.max(axis=0)],
        "max_constraint_violation": max_violation,
    }
    return ref


# --------------------------------------------------------------------------------------------
# Re-integration in hgg's simulator
# --------------------------------------------------------------------------------------------
def reintegrate(ref: Reference, scenario: Scenario | None = None) -> dict[str, Any]:
    """Fly the reference's attitude profile open loop in hgg's simulator.

    Every guidance period [t_k, t_k + 5 s] the bank and AoA rates are held at the values that
    take the current bank and AoA to the reference's at t_k + 5 s (the simulator's
    zero-order hold of the optimal rates); no position or velocity feedback.

    Args:
        ref: the reference.
        scenario: scenario to fly in (default: the mission's own, nominal model).

    Returns:
        The simulator's terminal ``info`` (``miss_m``, ``alt_err_m``, ``speed_err_mps``, ...)
        plus ``trajectory``: (K, 9) array of t and the 8 states at each guidance step.
    """
    s = scenario or reference_scenario(ref)
    ep = nominal_episode(reference_scenario(ref))
    sim = BatchSim(s, 1)
    sim.load(0, ep)
    c = sim.C
    tg = s.simulation.guidance_period_s
    act = np.zeros((1, 2))
    log = [np.r_[0.0, sim.X[0, :NX]]]
    info: dict[str, Any] = {}
    for _ in range(kn.max_guidance_steps(s)):
        t = sim.time_s(0)
        xr = ref.state_at(t + tg)
        act[0, 0] = (xr[kn.S_SIGMA] - sim.X[0, kn.S_SIGMA]) / (tg * c[kn.C_BANK_RATE])
        act[0, 1] = (xr[kn.S_ALPHA] - sim.X[0, kn.S_ALPHA]) / (tg * c[kn.C_AOA_RATE])
        sim.step(np.clip(act, -1.0, 1.0))
        log.append(np.r_[sim.time_s(0), sim.X[0, :NX]])
        if sim.TERM[0] or sim.TRUNC[0]:
            info = sim.end_info(0)
            break
    info["trajectory"] = np.array(log)
    return info


def ode_check(ref: Reference) -> dict[str, float]:
    """Integrate the nominal model under the reference's continuous controls (no hold).

    The controls are interpolated piecewise quadratically through each collocation interval
    (node, midpoint, node: Hermite-Simpson's own control representation), the ODE solved by
    scipy's DOP853 at tight tolerances. The terminal error measures the transcription alone.

    Returns:
        ``miss_m`` (ground distance to the target at t_final), ``alt_err_m``,
        ``speed_err_mps`` at t_final.
    """
    from scipy.integrate import solve_ivp

    from hgg.core.geometry import haversine

    s = reference_scenario(ref)
    f = casadi_dynamics(s)[0]
    c = kn.scenario_constants(s)
    t, u = ref.t, ref.u
    # Intervals: consecutive triples (node, midpoint, node); the junction node is shared.
    nodes = np.arange(0, len(t), 2)

    def control(tq: float) -> np.ndarray:
        k = int(np.clip(np.searchsorted(t[nodes], tq) - 1, 0, len(nodes) - 2))
        i0 = nodes[k]
        t0, t1, t2 = t[i0], t[i0 + 1], t[i0 + 2]
        l0 = (tq - t1) * (tq - t2) / ((t0 - t1) * (t0 - t2))
        l1 = (tq - t0) * (tq - t2) / ((t1 - t0) * (t1 - t2))
        l2 = (tq - t0) * (tq - t1) / ((t2 - t0) * (t2 - t1))
        return l0 * u[i0] + l1 * u[i0 + 1] + l2 * u[i0 + 2]

    def rhs(tq: float, x: np.ndarray) -> np.ndarray:
        return np.asarray(f(x, control(tq))).ravel()

    sol = solve_ivp(rhs, (t[0], t[-1]), ref.state0, method="DOP853", rtol=1e-10, atol=1e-8)
    xf = sol.y[:, -1]
    return {
        "miss_m": float(haversine(xf[kn.S_THETA], xf[kn.S_PHI], ref.target[0], ref.target[1],
                                  c[kn.C_RE])),
        "alt_err_m": float(xf[kn.S_R] - c[kn.C_RE] - c[kn.C_HTARG]),
        "speed_err_mps": float(xf[kn.S_V] - c[kn.C_VTARG]),
    }
