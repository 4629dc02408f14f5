"""Time-varying LQR tracking of the optimal reference (paper Sec. V.B, Eqs. 21-26, Table 9).

The gains come from :mod:`hgg.baselines.lqr.gains` (linearisation, scaling and weights of
Table 9, the Riccati equation); this module flies them.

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

from functools import lru_cache
from typing import Any

import numpy as np

from hgg.baselines.lqr.gains import (
    PAPER_ORDER,
    SCALINGS,
    TABLE9_PF,
    TABLE9_Q,
    TABLE9_R,
    TrackerGains,
    compute_gains,
    linearise,
)
from hgg.baselines.lqr.model import MISSIONS
from hgg.baselines.lqr.solution import Reference, load_reference, reference_scenario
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
    "mission_rotation",
    "rotate_states",
]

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
        gains: precomputed gains (default: :func:`~hgg.baselines.lqr.gains.compute_gains` with
            Table 9's weights).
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
