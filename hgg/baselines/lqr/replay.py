"""Checks of a solved reference: fly it in hgg's simulator, or integrate it without the hold.

:func:`reintegrate` flies the solution's attitude profile open loop in
:class:`~hgg.model.sim.BatchSim` (the same kernel as the envs; rates held for each 5 s
guidance period, each chosen to reach the reference bank and AoA at the period's end) and
reports the terminal miss, which measures the transcription and hold-discretisation error
together. :func:`ode_check` measures the transcription alone.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from hgg.baselines.lqr.model import NX, casadi_dynamics
from hgg.baselines.lqr.solution import Reference, reference_scenario
from hgg.model import kernel as kn
from hgg.model.params import Scenario
from hgg.model.randomisation import Episode, nominal_episode
from hgg.model.sim import BatchSim

__all__ = ["reintegrate", "ode_check"]


def reintegrate(ref: Reference, scenario: Scenario | None = None,
                episode: Episode | None = None) -> dict[str, Any]:
    """Fly the reference's attitude profile open loop in hgg's simulator.

    Every guidance period [t_k, t_k + 5 s] the bank and AoA rates are held at the values that
    take the current bank and AoA to the reference's at t_k + 5 s (the simulator's
    zero-order hold of the optimal rates); no position or velocity feedback.

    Args:
        ref: the reference.
        scenario: scenario to fly in (default: the mission's own, nominal model).
        episode: the episode to start (default: the mission's nominal one), for a reference
            solved from another start, such as a zone route's
            (:mod:`hgg.baselines.lqr.zone_problem`).

    Returns:
        The simulator's terminal ``info`` (``miss_m``, ``alt_err_m``, ``speed_err_mps``, ...)
        plus ``trajectory``: (K, 9) array of t and the 8 states at each guidance step.
    """
    s = scenario or reference_scenario(ref)
    ep = episode if episode is not None else nominal_episode(reference_scenario(ref))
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
