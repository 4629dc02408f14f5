"""Navigation filter for the NPC under sensor noise: range to go, altitude and speed.

The noise model (:func:`hgg.model.randomisation.sample_sensor_noise`): every guidance step
each observation element o_j is multiplied by (1 + u_j), u_j ~ U(-eps, eps), drawn afresh
per step and per element, independent of everything else. So the noise is

* **zero-mean and white** in time (nothing to learn from its past), with variance
  eps^2 o_j^2 / 3 (a uniform of half-width eps |o_j|), bounded by eps |o_j|;
* **proportional to the quantity**: large far from the target (1 % of 2000 km to go is up to
  20 km), small near it (1 % of 10 km is 100 m).

The entries that hurt the NPC are the large ones: range to go d (sets where the plan must
end), speed V (sets the energy, and its 5 s difference is the drag measurement of
:mod:`hgg.baselines.npc.filters`: 1 % of 6 km/s is up to 60 m/s, against a drag of
2-10 m/s^2 x 5 s) and altitude error h (sets the density; 1 % of 30 km is 300 m). The others
are small already: the heading error and the vertical velocity error are errors, so their
noise is a fraction of a small number, and the bank and AoA are off by a few tenths of a
degree.

The filter therefore runs on d, h and V, each a scalar Kalman filter with the measurement
variance taken from the noise model of this very step (eps^2 z^2 / 3):

* **d and h** are propagated over the period by kinematics, which hold exactly: dR/dt =
  V sin(gamma) (Eq. 1a) and dd/dt = -V cos(gamma) cos(psi_err) R_E / R (d is measured on
  the Earth's surface), each integrated by the trapezoidal rule between the previous and the
  present step. The process noise is what the speed's and flight-path angle's errors make of
  the integral, plus a small floor for what the trapezoid misses.
* **V** has no exact kinematics (its rate is the drag, which the lift/drag filters
  estimate from this very speed), so it is a two-state constant-rate (alpha-beta) Kalman
  filter on (V, dV/dt) with a random-walk rate: it follows a steady deceleration without
  lag bias and needs no aerodynamic model, so the drag filter's measurements stay
  independent of its own estimate.

Because the measurement variance scales with the quantity, the gain rises towards 1 as the
target nears: far out the filter averages many steps, at the end it trusts the (then
accurate) measurement. A measurement beyond what the noise bound and the filter's own
uncertainty allow (a divert moves the target, a new episode starts) restarts that channel
from the measurement. With ``obs_noise == 0`` the controller never builds this filter.
"""

from __future__ import annotations

import numpy as np

from hgg.baselines.npc import predictor as pr
from hgg.core._jit import jit
from hgg.core.eom import state_rates

__all__ = ["NavFilter", "Q_D_FLOOR_M", "Q_H_FLOOR_M", "Q_VDOT", "SIGMA_GAMMA", "VDOT0_SD"]

#: White-noise density of the speed rate's model error b (a random walk) [m^2/s^5]: the
#: drag model with the filtered drag ratio is off by a few percent of a few m/s^2, and
#: that error changes slowly (the ratio converges, the density error varies with altitude).
Q_VDOT = 2e-4
#: Prior standard deviation of b at the first step [m/s^2].
VDOT0_SD = 0.5
#: Per-step process floor of the range-to-go and altitude propagation [m] (what the
#: trapezoid misses, and the speed's filtered error the variance does not see: a bias).
Q_D_FLOOR_M = 100.0
Q_H_FLOOR_M = 15.0
#: Standard deviation of the flight-path angle rebuilt from the observation [rad].
SIGMA_GAMMA = 3e-4
#: Innovations beyond this many standard deviations of the prediction, on top of the noise
#: bound, restart a channel (a divert, or anything the propagation cannot know).
GATE_SIGMAS = 6.0


class NavFilter:
    """Per-episode Kalman filters on range to go, altitude error and speed.

    Args:
        n: episodes in the batch.
        eps: the scenario's sensor noise half-width ``obs_noise`` [-].
        radius: Earth radius R_E [m] (ranges are on this sphere).
        h_targ: target altitude [m] (the observed altitude error is h - h_targ).

    Attributes:
        d, h, V: filtered range to go [m], altitude error [m] and speed [m/s], (N,).
        B: the estimated error of the speed's model rate [m/s^2], (N,).
        pd, ph: the variances of d and h [m^2]; pv (N, 3) the (V, B) covariance (VV, VB, BB).
        x: (N, 8) the filtered navigation state of the last step (:meth:`remember`).
        resets: how many channel restarts the gate made (all episodes, all channels).
    """

    def __init__(self, n: int, eps: float, radius: float, h_targ: float) -> None:
        self.eps = float(eps)
        self.radius = float(radius)
        self.h_targ = float(h_targ)
        self.d = np.zeros(n)
        self.h = np.zeros(n)
        self.V = np.zeros(n)
        self.B = np.zeros(n)
        self.x = np.zeros((n, 8))
        self.pd = np.zeros(n)
        self.ph = np.zeros(n)
        self.pv = np.zeros((n, 3))
        self.t = np.full(n, -1.0)
        self.vz = np.zeros(n)  # vertical speed at the last step [m/s]
        self.gs = np.zeros(n)  # range rate at the last step [m/s], positive closing
        self.tgt = np.full((n, 2), np.nan)
        self.resets = 0

    def begin(self, idx: np.ndarray) -> None:
        """Forget episodes ``idx``: their next :meth:`update` starts from the measurement."""
        self.t[idx] = -1.0
        self.tgt[idx] = np.nan

    def _noise_var(self, z: np.ndarray) -> np.ndarray:
        """Variance of one step's noise on a value near z: eps^2 z^2 / 3, the variance of
        U(-eps |z|, eps |z|). The filters evaluate it at the prediction, not at the
        measurement: a variance taken from the noisy value itself would weigh the
        measurements that read low more than those that read high, a bias of the order of
        the noise variance over the value."""
        return self.eps * self.eps * z * z / 3.0

    def update(self, d: np.ndarray, h: np.ndarray, V: np.ndarray, gamma: np.ndarray,
               psi_err: np.ndarray, t: np.ndarray, tgt: np.ndarray, x: np.ndarray,
               kD: np.ndarray, pc: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """One guidance step: propagate the estimates to time t and fuse the measurements.

        Args:
            d, h, V: measured range to go [m], altitude error [m] and speed [m/s], (N,).
            gamma, psi_err: flight-path angle and heading error [rad] from the same
                observation (used as measured, for the kinematics).
            t: flight time [s], (N,).
            tgt: target in force (N, 2) [rad]; a change restarts the range channel.
            x: (N, 8) the state rebuilt from this observation unfiltered (its AoA, bank,
                latitude and heading give the speed's model rate at the period's end).
            kD: drag ratio estimates (N,), pc: predictor constants (the drag model).

        Returns:
            The filtered (d, h, V), (N,) each (copies).
        """
        dt = t - self.t
        new = (self.t < 0.0) | ~(dt > 0.0)
        moved = ~new & np.any(tgt != self.tgt, axis=1)
        dt = np.where(new, 0.0, dt)
        self._speed(V, dt, new, x, kD, pc)
        R = self.radius + self.h_targ + h
        vz = self.V * np.sin(gamma)
        gs = self.V * np.cos(gamma) * np.cos(psi_err) * self.radius / R
        # the kinematics over the period; their errors: the speed's, the angle's, a floor
        cg = np.abs(np.cos(gamma))
        qh = dt * dt * (np.sin(gamma) ** 2 * self.pv[:, 0] + (V * SIGMA_GAMMA) ** 2)
        qd = dt * dt * (cg * cg * self.pv[:, 0] + (V * SIGMA_GAMMA * np.sin(psi_err)) ** 2)
        h_pred = self.h + 0.5 * dt * (self.vz + vz)
        d_pred = self.d - 0.5 * dt * (self.gs + gs)
        self.h, self.ph = self._fuse(h_pred, self.ph + qh + Q_H_FLOOR_M ** 2, h, new)
        self.d, self.pd = self._fuse(d_pred, self.pd + qd + Q_D_FLOOR_M ** 2, d, new | moved)
        self.vz, self.gs = vz, gs
        self.t = np.asarray(t, dtype=np.float64).copy()
        self.tgt[:] = tgt
        return self.d.copy(), self.h.copy(), self.V.copy()

    def remember(self, x: np.ndarray) -> None:
        """Keep the filtered navigation state (N, 8) of this step: the speed's model rate at
        the start of the next period is evaluated there."""
        self.x[:] = x

    def _gate(self, pred: np.ndarray, p: np.ndarray, z: np.ndarray) -> np.ndarray:
        """Where a measurement lies beyond the noise bound plus GATE_SIGMAS of the
        prediction's spread (the prediction cannot be right there)."""
        return np.abs(z - pred) > self.eps * np.abs(z) + GATE_SIGMAS * np.sqrt(p)

    def _fuse(self, pred: np.ndarray, p: np.ndarray, z: np.ndarray,
              restart: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Scalar Kalman update of a prediction (variance p) with measurement z; restarted
        channels take the measurement and its variance."""
        r = self._noise_var(pred)
        restart = restart | self._gate(pred, p, z)
        self.resets += int(np.count_nonzero(restart & (self.t >= 0.0)))
        k = p / np.maximum(p + r, 1e-300)
        x = np.where(restart, z, pred + k * (z - pred))
        return x, np.where(restart, self._noise_var(z), (1.0 - k) * p)

    def _speed(self, z: np.ndarray, dt: np.ndarray, new: np.ndarray, x: np.ndarray,
               kD: np.ndarray, pc: np.ndarray) -> None:
        """The (V, b) filter: the speed propagated by the drag model with the drag ratio
        estimate plus the rest of Eq. 1d (trapezoid over the period), b the model's error
        as a random walk (Q_VDOT)."""
        vv, vb, bb = self.pv[:, 0], self.pv[:, 1], self.pv[:, 2]
        a0 = np.zeros(z.shape[0])
        a1 = np.zeros(z.shape[0])
        _speed_rates(self.x, kD, ~new, pc, a0)
        end = x.copy()  # the period's end: this observation's angles, the speed predicted
        end[:, 3] = self.V + dt * (a0 + self.B)
        _speed_rates(end, kD, ~new, pc, a1)
        v = self.V + dt * (0.5 * (a0 + a1) + self.B)
        # F = [[1, dt], [0, 1]], Q = q [[dt^3/3, dt^2/2], [dt^2/2, dt]]
        pvv = vv + 2.0 * dt * vb + dt * dt * bb + Q_VDOT * dt ** 3 / 3.0
        pvb = vb + dt * bb + Q_VDOT * dt * dt / 2.0
        pbb = bb + Q_VDOT * dt
        r = self._noise_var(v)
        restart = new | self._gate(v, pvv, z)
        self.resets += int(np.count_nonzero(restart & ~new))
        s = np.maximum(pvv + r, 1e-300)
        kv, kb = pvv / s, pvb / s
        inn = z - v
        self.V = np.where(restart, z, v + kv * inn)
        self.B = np.where(restart, 0.0, self.B + kb * inn)
        self.pv[:, 0] = np.where(restart, self._noise_var(z), (1.0 - kv) * pvv)
        self.pv[:, 1] = np.where(restart, 0.0, (1.0 - kv) * pvb)
        self.pv[:, 2] = np.where(restart, VDOT0_SD ** 2, pbb - kb * pvb)


@jit
def _speed_rates(X, KD, VALID, pc, OUT):  # type: ignore[no-untyped-def]
    """dV/dt (Eq. 1d) of the nominal model with drag ratio KD at states X (N, 8) in
    predictor order, for the VALID rows, into OUT [m/s^2]."""
    m, mu, om = pc[pr.Q_MASS], pc[pr.Q_MU], pc[pr.Q_OMEGA]
    for i in range(X.shape[0]):
        if not VALID[i]:
            continue
        x = X[i]
        lift, drag, _rho = pr._aero(x[0], x[3], x[7], 1.0, KD[i], pc)
        OUT[i] = state_rates(x[0], x[2], x[3], x[4], x[5], x[6], lift, drag, m, mu, om)[3]
