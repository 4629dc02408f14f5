"""Array state of N episodes around the compiled kernel; shared by both envs.

:class:`BatchSim` owns the kernel's arrays for one scenario, loads :class:`Episode` objects
into rows, steps all rows with :func:`hgg.model.kernel.step_batch`, and turns a row into the
``info`` entries the envs report. It holds no random generator: randomness comes from the
envs, through :mod:`hgg.model.randomisation`.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from hgg.core.routes import waypoint_arrays, waypoint_gates
from hgg.model import kernel as kn
from hgg.model.params import Scenario, observation_size
from hgg.model.randomisation import Episode

__all__ = ["BatchSim", "check_actions"]


def check_actions(actions: Any, n: int) -> np.ndarray:
    """Validate a batch of actions and return it as a float64 (n, 2) array.

    Raises:
        ValueError: wrong shape, or any NaN or infinite element (named by env index).
    """
    a = np.asarray(actions, dtype=np.float64)
    if a.size != 2 * n:
        raise ValueError(f"expected {n} action(s) of 2 numbers each, got shape {a.shape}")
    a = a.reshape(n, 2)
    if not np.isfinite(a).all():
        bad = np.argwhere(~np.isfinite(a))
        i, j = (int(v) for v in bad[0])
        raise ValueError(
            f"action {a[i].tolist()} of env {i} is not finite (element {j}); "
            "actions must be finite numbers, they are clipped to [-1, 1]"
        )
    return a


class BatchSim:
    """Kernel arrays for ``n`` episodes of one scenario.

    Args:
        scenario: the scenario; its constants are packed once.
        n: number of episodes advanced together.
        parallel: step the episodes on numba's thread pool (``NUMBA_NUM_THREADS`` threads)
            instead of the calling thread.
    """

    def __init__(self, scenario: Scenario, n: int, parallel: bool = False) -> None:
        self.scenario = scenario
        self.n = n
        self.C = kn.scenario_constants(scenario)
        self.kmax = kn.max_guidance_steps(scenario)
        self.dt_fine = scenario.simulation.dt_s / scenario.simulation.fine_factor
        self.X = np.zeros((n, kn.NX))
        self.T = np.zeros(n, dtype=np.int64)
        self.K = np.zeros(n, dtype=np.int64)
        self.P = np.zeros((n, kn.NP))
        self.ANOISE = np.zeros((n, self.kmax, 2))
        self.n_obs = observation_size(scenario)
        self.ONOISE = np.zeros((n, self.kmax, self.n_obs))
        self.ACC = np.zeros((n, kn.NA))
        self.OBS = np.zeros((n, self.n_obs), dtype=np.float32)
        self.REW = np.zeros(n)
        self.TERM = np.zeros(n, dtype=np.bool_)
        self.TRUNC = np.zeros(n, dtype=np.bool_)
        self.MET = np.zeros((n, kn.NM))
        self.F = kn.make_workspace(n)
        self.episodes: list[Episode | None] = [None] * n
        self._step = kn.step_batch_parallel if parallel else kn.step_batch

    def load(self, i: int, ep: Episode) -> None:
        """Start episode ``ep`` in row ``i`` (time 0, accumulators cleared)."""
        self.episodes[i] = ep
        self.X[i, :8] = ep.state0
        self.X[i, 8:] = 0.0
        self.T[i] = 0
        self.K[i] = 0
        p = self.P[i]
        p[kn.P_MASS], p[kn.P_AREA] = ep.mass_kg, ep.area_m2
        p[kn.P_CL_SCALE], p[kn.P_CD_SCALE] = ep.lift_scale, ep.drag_scale
        p[kn.P_RHO_SCALE] = ep.density_scale
        p[kn.P_GAIN_BANK], p[kn.P_GAIN_AOA] = ep.gain_bank, ep.gain_aoa
        p[kn.P_TLON], p[kn.P_TLAT] = ep.target_lon, ep.target_lat
        p[kn.P_DIV_TLON], p[kn.P_DIV_TLAT] = ep.divert_lon, ep.divert_lat
        p[kn.P_DIV_TIME], p[kn.P_VINIT] = ep.divert_time_s, ep.v_init
        p[kn.P_VINIT0] = ep.state0[kn.S_V]
        # Mirror frame: tracks whose midpoint lies south of the equator are flown as their
        # mirror image; the midpoint of the great circle has z ~ sin(lat0) + sin(lat_target).
        mirrored = (self.scenario.simulation.mirror_frame
                    and math.sin(ep.state0[kn.S_PHI]) + math.sin(ep.target_lat) < 0.0)
        p[kn.P_MIRROR] = 1.0 if mirrored else 0.0
        self.ANOISE[i] = 0.0 if ep.act_noise is None else ep.act_noise
        self.ONOISE[i] = 0.0 if ep.obs_noise is None else ep.obs_noise
        self.ACC[i] = 0.0
        self.MET[i] = 0.0
        self._load_route(i, ep)

    def _load_route(self, i: int, ep: Episode) -> None:
        """Waypoints (with their gates) and zones of ``ep`` into row ``i``; counters reset."""
        p, acc = self.P[i], self.ACC[i]
        nw, nz = len(ep.waypoints), len(ep.zones)
        if nw > kn.MAX_WP or nz > kn.MAX_ZONES:
            raise ValueError(f"episode has {nw} waypoints and {nz} no-fly zones; the kernel "
                             f"carries at most {kn.MAX_WP} and {kn.MAX_ZONES}")
        p[kn.P_NWP], p[kn.P_NZONE] = nw, nz
        p[kn.P_WP0:] = 0.0
        if nw:
            wlon, wlat = waypoint_arrays(ep.waypoints)
            x0 = ep.state0
            gates = waypoint_gates(x0[kn.S_THETA], x0[kn.S_PHI], wlon, wlat, ep.target_lon,
                                   ep.target_lat)
            rows = np.column_stack([wlon, wlat, gates])
            p[kn.P_WP0:kn.P_WP0 + kn.WP_COLS * nw] = rows.ravel()
        re = self.scenario.earth.radius_m
        for z, zone in enumerate(ep.zones):
            o = kn.P_ZONE0 + kn.ZONE_COLS * z
            p[o:o + 3] = kn.unit_vector(zone.lon, zone.lat)
            p[o + 3] = zone.radius / re
        acc[kn.A_ZCLEAR] = math.inf
        acc[kn.A_XT0:kn.A_XT0 + kn.MAX_WP] = math.nan

    def observe(self, idx: np.ndarray) -> None:
        """Recompute the observations of rows ``idx`` into :attr:`OBS`."""
        kn.observe_batch(
            np.asarray(idx, dtype=np.int64), self.X, self.T, self.K, self.P, self.C,
            self.ACC, self.ONOISE, self.OBS,
        )

    def step(self, actions: np.ndarray) -> None:
        """Advance all rows by one guidance period; ``actions`` (n, 2) must be finite."""
        self._step(
            self.X, self.T, self.K, self.P, self.C, actions, self.ANOISE, self.ONOISE,
            self.ACC, self.OBS, self.REW, self.TERM, self.TRUNC, self.MET, self.F,
        )

    def time_s(self, i: int) -> float:
        """Flight time of row ``i`` [s]."""
        return float(self.T[i]) * self.dt_fine

    def state_info(self, i: int) -> dict[str, float]:
        """``info["state"]``: the vehicle state and the target in force (SI units, radians)."""
        x = self.X[i]
        p = self.P[i]
        t = self.time_s(i)
        diverted = t >= p[kn.P_DIV_TIME]
        return {
            "R": float(x[kn.S_R]),
            "theta": float(x[kn.S_THETA]),
            "phi": float(x[kn.S_PHI]),
            "V": float(x[kn.S_V]),
            "gamma": float(x[kn.S_GAMMA]),
            "psi": float(x[kn.S_PSI]),
            "alpha": float(x[kn.S_ALPHA]),
            "sigma": float(x[kn.S_SIGMA]),
            "target_theta": float(p[kn.P_DIV_TLON] if diverted else p[kn.P_TLON]),
            "target_phi": float(p[kn.P_DIV_TLAT] if diverted else p[kn.P_TLAT]),
            "t": t,
        }

    def path_info(self, i: int) -> dict[str, float]:
        """Heating rate [W/m^2], dynamic pressure [Pa] and load [m/s^2] now, in row ``i``."""
        qdot, q, n = kn.path_quantities(self.X[i], self.P[i], self.C)
        return {"heating_w_m2": float(qdot), "dyn_pressure_pa": float(q), "load_mps2": float(n)}

    def end_info(self, i: int) -> dict[str, Any]:
        """The terminal metrics of row ``i`` (call when its episode has just ended)."""
        m, a = self.MET[i], self.ACC[i]
        viol = int(a[kn.A_VIOL])
        miss, alt = float(m[kn.M_MISS]), float(m[kn.M_ALT_ERR])
        return {
            "miss_m": miss,
            "miss_closest_m": float(m[kn.M_MISS_CLOSEST]),
            "miss_north_m": float(m[kn.M_MISS_NORTH]),
            "miss_east_m": float(m[kn.M_MISS_EAST]),
            "alt_err_m": alt,
            "speed_err_mps": float(m[kn.M_SPEED_ERR]),
            "flight_time_s": float(m[kn.M_TIME]),
            "end_reason": kn.REASON_NAMES[int(m[kn.M_REASON])],
            "success": bool(miss < 1000.0 and abs(alt) < 1000.0),
            "violation": viol != 0,
            "violations": {
                "heating": bool(viol & kn.VIOL_HEATING),
                "dyn_pressure": bool(viol & kn.VIOL_DYN_PRESSURE),
                "load": bool(viol & kn.VIOL_LOAD),
                "zone": bool(viol & kn.VIOL_ZONE),
            },
            "peak_heating_w_m2": float(a[kn.A_PEAK_QDOT]),
            "peak_dyn_pressure_pa": float(a[kn.A_PEAK_Q]),
            "peak_load_mps2": float(a[kn.A_PEAK_N]),
            "path_sums": {
                "count": float(a[kn.A_COUNT]),
                "heating": (float(a[kn.A_SUM_QDOT]), float(a[kn.A_SUM2_QDOT])),
                "dyn_pressure": (float(a[kn.A_SUM_Q]), float(a[kn.A_SUM2_Q])),
                "load": (float(a[kn.A_SUM_N]), float(a[kn.A_SUM2_N])),
            },
            "episode_return": float(a[kn.A_RETURN]),
            "episode_steps": int(self.K[i]),
            "route": self.route_info(i),
        }

    def route_info(self, i: int) -> dict[str, Any]:
        """Route and control-effort figures of row ``i``: waypoints passed, the cross-track
        error at each waypoint [m], least zone clearance [m] (NaN without zones), bank
        reversals and the bank-rate RMS over guidance steps [deg/s]."""
        a, p = self.ACC[i], self.P[i]
        nw = int(p[kn.P_NWP])
        steps = max(int(self.K[i]), 1)
        return {
            "waypoints": nw,
            "waypoints_passed": int(a[kn.A_NEXT_WP]),
            "xtrack_m": [float(v) for v in a[kn.A_XT0:kn.A_XT0 + nw]],
            "zones": int(p[kn.P_NZONE]),
            "zone_clearance_m": float(a[kn.A_ZCLEAR]) if p[kn.P_NZONE] > 0 else math.nan,
            "bank_reversals": int(a[kn.A_REVERSALS]),
            "bank_rate_rms_deg_s": math.degrees(math.sqrt(a[kn.A_SUM2_BRATE] / steps)),
        }
