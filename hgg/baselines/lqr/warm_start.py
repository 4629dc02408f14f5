"""The NLP's warm start: a flight in hgg's own simulator under a simple feedback law.

IPOPT needs a first guess near a feasible glide. This one is flown, not invented: the nominal
episode of the mission in :class:`~hgg.model.sim.BatchSim` under a heuristic bank and AoA law
(:func:`warm_start_flight`), then resampled onto the collocation mesh (:func:`resample`).
"""

from __future__ import annotations

import math

import numpy as np

from hgg.baselines.lqr.model import NX
from hgg.model import kernel as kn
from hgg.model.params import Scenario
from hgg.model.randomisation import Episode
from hgg.model.sim import BatchSim

__all__ = ["warm_start_flight", "resample"]

D2R = math.pi / 180.0


def warm_start_flight(s: Scenario, ep: Episode) -> tuple[np.ndarray, np.ndarray]:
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


def resample(t: np.ndarray, x: np.ndarray, tq: np.ndarray) -> np.ndarray:
    """Each column of ``x`` (K, n), sampled at times ``t`` (K,), interpolated linearly at ``tq``."""
    return np.stack([np.interp(tq, t, x[:, j]) for j in range(x.shape[1])], axis=1)
