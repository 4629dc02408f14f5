"""The NPC controller: navigation, filters, corrector, lateral logic and actuator commands.

Each guidance cycle (one env step, 5 s), for every episode of the batch:

1. **Navigation.** The state (R, theta, phi, V, gamma, psi, sigma, alpha) comes from the
   env's navigation state ``env.sim.X`` and the target in force from ``env.sim.P`` at the
   flight time ``env.sim.T`` (what ``info["state"]`` reports). With sensor noise the state
   is rebuilt from the noisy observation the env returned (range to go, speed, heading
   error, altitude error, vertical velocity, AoA, bank; Eq. 19) and the great circle through
   the target, so the NPC sees the same noise the policy sees; range to go, altitude and
   speed are filtered first (:class:`hgg.baselines.npc.navigation.NavFilter`). On a route,
   while waypoints remain, the target is replaced by the steering point on the spline's
   heading at the spline's length (:func:`hgg.baselines.npc.route.steering_targets`). The
   steering point moves as the vehicle flies, but a plan stays a plan for the same target
   and next waypoint, so the re-planning cadence of step 4 holds on routes too; passing a
   waypoint, like a divert, re-plans at once.
2. **Filters** (:mod:`hgg.baselines.npc.filters`) update the lift and drag ratio estimates from the
   change of state over the last period.
3. **Lateral logic.** The bank sign reverses when the heading error leaves the corridor
   (:func:`hgg.baselines.npc.predictor.corridor`), which narrows with speed.
4. **Corrector** (:func:`hgg.baselines.npc.corrector.correct_batch`): sigma_0 for zero range
   to go at the target energy, and one secant step on alpha_f for the target altitude there.
   In the terminal phase (predicted time to go below ``terminal_time_s``) the terminal law
   instead: by default the signed bank and alpha_f for zero cross-range and the target
   altitude where the vehicle passes the target
   (:func:`hgg.baselines.npc.corrector.terminal_newton`). Far from the target
   (``NPCConfig.replan_far_s``) an episode is corrected only every ``replan_every``-th
   cycle and flies its last plan in between (``docs/npc.md`` section 7).
5. **Commands.** Bank sign x min(sigma_0, bank limit), AoA from the schedule within the load
   limit, both turned into the rate commands that reach them at the end of the period
   through the env's first-order actuator lag, clipped to the rate limits ([-1, 1]).
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

from hgg.baselines.npc import corrector as co
from hgg.baselines.npc import predictor as pr
from hgg.baselines.npc.config import NPCConfig, predictor_constants
from hgg.baselines.npc.filters import update_filters
from hgg.baselines.npc.navigation import NavFilter
from hgg.baselines.npc.route import avoid_zones, steering_targets
from hgg.common.errors import ModelRefusedError
from hgg.core._jit import jit
from hgg.core.geometry import destination, reference_speed
from hgg.model import kernel as kn
from hgg.model.params import Scenario

__all__ = ["NPCController", "NPCRefusedError", "check_scenario"]

D2R = math.pi / 180.0


class NPCRefusedError(ModelRefusedError):
    """The NPC cannot fly this scenario (the message says why)."""


def check_scenario(s: Scenario) -> None:
    """Refuse a scenario outside what the NPC is built for.

    Raises:
        NPCRefusedError: a tabulated reference profile (tracking mode) replaces the
            observation's guidance field, the guidance period is not a multiple of the
            integration step the filters assume, or the target energy is not below the
            energy of the initial state (nothing to dissipate: no glide to plan), the
            mirror frame is on (it negates the bank command of half the episodes), or a route
            is flown with sensor noise (the state is rebuilt about the great circle).
    """
    if s.mission.vref_profile:
        raise NPCRefusedError(
            f"scenario {s.name!r} uses a tabulated reference profile "
            f"({s.mission.vref_profile}); the NPC plans its own trajectory and needs the "
            "plain guidance observation (Eqs. 15-18): drop the vref_profile override")
    if s.route.active and s.randomisation.obs_noise > 0:
        raise NPCRefusedError(
            f"scenario {s.name!r} flies a route with sensor noise: the NPC rebuilds its state "
            "from the noisy observation about the great circle to the target, and on a route "
            "the observation refers to the route spline; drop the noise or the route")
    if s.simulation.mirror_frame:
        raise NPCRefusedError(
            f"scenario {s.name!r} sets mirror_frame: the NPC commands the physical bank and "
            "reads the physical observation; drop the mirror_frame override")
    e = s.earth
    mu = e.mu_m3_s2
    r0 = e.radius_m + s.mission.alt_init_m[1]
    e0 = mu / r0 - 0.5 * s.mission.speed_init_mps[0] ** 2
    rf = e.radius_m + s.mission.target_alt_m
    ef = mu / rf - 0.5 * s.mission.target_speed_mps ** 2
    if not e0 < ef:
        raise NPCRefusedError(
            f"scenario {s.name!r}: the target (altitude {s.mission.target_alt_m:.0f} m, speed "
            f"{s.mission.target_speed_mps:.0f} m/s) has no less energy than the start; the "
            "NPC plans energy-dissipating glides only")
    if s.vehicle.aoa_hold_speed_mps <= s.mission.target_speed_mps:
        raise NPCRefusedError(
            f"scenario {s.name!r}: the AoA hold lasts below the target speed "
            f"({s.vehicle.aoa_hold_speed_mps:.0f} <= {s.mission.target_speed_mps:.0f} m/s); "
            "the NPC's AoA schedule needs an interval after the hold")


class NPCController:
    """Numerical predictor-corrector guidance (FNPEG-style) for a batch of episodes.

    Args:
        config: the settings (default :class:`NPCConfig()`).
        name: label in result tables.
        nav_filter: under sensor noise, filter range to go, altitude and speed before the
            state is rebuilt (False: from each observation alone, as before issue 23 item 3).

    Attributes:
        call_ms: wall time of every :meth:`act` call [ms].
        call_cpu_ms: CPU time of this process (all its threads) over every :meth:`act`
            call [ms].
        predictions: predictions made at every call (summed over the batch).
        kL, kD: current lift and drag ratio estimates, (N,).
        last: (N, NO) the final prediction of each episode at the last call.
        history: when ``record`` is set, one dict per call per episode 0 (for tests).
    """

    def __init__(self, config: NPCConfig | None = None, name: str | None = None,
                 nav_filter: bool = True) -> None:
        self.cfg = config or NPCConfig()
        self.nav_filter = nav_filter  # filter range, altitude and speed under sensor noise
        self.nav: NavFilter | None = None
        self.name = name or ("NPC" if self.cfg.filters else "NPC (no filters)")
        self.call_ms: list[float] = []
        self.call_cpu_ms: list[float] = []
        self.predictions: list[int] = []
        self.record = False
        self.history: list[dict[str, Any]] = []
        self.freeze = False  # hold sigma_0 and alpha_f (tests: fly the first plan open loop)
        self._scenario: Scenario | None = None
        self._n = 0

    # -- state ---------------------------------------------------------------------------
    def reset(self, num_envs: int) -> None:
        """Forget all episodes; the next :meth:`act` starts ``num_envs`` new ones."""
        n = int(num_envs)
        self._n = n
        self.sign = np.ones(n)
        self.sigma0 = np.full(n, -1.0)
        self.alpha_f = np.full(n, self.cfg.alpha_f_init_deg * D2R)
        self.kL = np.ones(n)
        self.kD = np.ones(n)
        self.x_prev = np.zeros((n, 8))
        self.t_prev = np.full(n, -1.0)
        self.t_rev = np.full(n, -1e9)
        self.e_plan = np.zeros(n)
        self.started = np.zeros(n, dtype=bool)
        self.flying = np.ones(n, dtype=bool)
        self.last = np.zeros((n, pr.NO))
        self.npred = np.zeros(n, dtype=np.int64)
        self.nav = None  # built by the first noisy navigate()
        self.slope = np.zeros(n)
        self.dhda = np.zeros(n)
        self.ncorr = np.zeros(n, dtype=np.int64)
        self.since = np.zeros(n, dtype=np.int64)
        self.avoiding = np.zeros((n, 2))  # zone avoided (-1: none) and the sign held
        self.avoiding[:, 0] = -1.0
        self.t_plan = np.zeros(n)
        self.tgt_plan = np.zeros((n, 3))  # target in force and next waypoint at the plan
        self.steps = 0

    def _setup(self, env: Any) -> None:
        s = env.scenario
        if self._scenario is not s:
            check_scenario(s)
            self._scenario = s
            self.pc = predictor_constants(s, self.cfg)
            # terminal predictions are short: a finer step times the crossing of the target
            self.pc_term = self.pc.copy()
            self.pc_term[pr.Q_DT] = self.cfg.dt_terminal_s
            self.pc_term[pr.Q_PERIOD] = (s.simulation.guidance_period_s
                                         if self.cfg.cycle_in_terminal else 0.0)
            self.pc_term[pr.Q_TO_PASS] = 1.0 if self.cfg.predict_to_pass else 0.0
            self._tprm = self.cfg.terminal_params()
            self._cprm = self.cfg.corrector_params()
            self._c = env.sim.C
            self._lag = s.actuator.lag_s
            self._period = s.simulation.guidance_period_s
            noisy = s.randomisation.obs_noise > 0
            self._noisy = noisy
            self._beta = self.cfg.beta_noisy if noisy else self.cfg.beta

    # -- navigation ----------------------------------------------------------------------
    def navigate(self, obs: np.ndarray, env: Any) -> tuple[np.ndarray, np.ndarray]:
        """Navigation states (N, 8) in predictor order and targets in force (N, 2) [rad]."""
        sim = env.sim
        X, P = sim.X, sim.P
        t = sim.T * sim.dt_fine
        div = t >= P[:, kn.P_DIV_TIME]
        tgt = np.empty((sim.n, 2))
        tgt[:, 0] = np.where(div, P[:, kn.P_DIV_TLON], P[:, kn.P_TLON])
        tgt[:, 1] = np.where(div, P[:, kn.P_DIV_TLAT], P[:, kn.P_TLAT])
        x = np.empty((sim.n, 8))
        cols = [kn.S_R, kn.S_THETA, kn.S_PHI, kn.S_V, kn.S_GAMMA, kn.S_PSI, kn.S_SIGMA,
                kn.S_ALPHA]
        x[:] = X[:, cols]
        if self._noisy:
            x = self._from_observation(np.asarray(obs, dtype=np.float64), x, tgt, P, t)
        return x, tgt

    def _from_observation(self, o: np.ndarray, x: np.ndarray, tgt: np.ndarray,
                          P: np.ndarray, t: np.ndarray) -> np.ndarray:
        """Rebuild the navigation state from the (noisy) observation of Eq. 19.

        The position is put on the great circle through the target and the vehicle, at the
        range to go; the heading is the great-circle heading there plus the observed heading
        error; the flight-path angle comes from the observed vertical velocity error plus the
        reference field's vertical velocity (Eq. 17-18). With ``nav_filter`` the range to
        go, altitude error and speed are first filtered (:class:`NavFilter`), the rest is
        rebuilt from the filtered values.
        """
        d, V, h_err = o[:, 3], o[:, 4], o[:, 6]
        if self.nav_filter:
            c = self._c
            eps = self._scenario.randomisation.obs_noise if self._scenario else 0.0
            if self.nav is None or self.nav.d.shape[0] != x.shape[0] or self.nav.eps != eps:
                self.nav = NavFilter(x.shape[0], eps, c[kn.C_RE], c[kn.C_HTARG])
            raw = self._rebuild(o, x, tgt, P, d, V, h_err)
            d, h_err, V = self.nav.update(d, h_err, V, raw[:, 4], o[:, 5], t, tgt, raw,
                                          self.kD, self.pc)
            out = self._rebuild(o, x, tgt, P, d, V, h_err)
            self.nav.remember(out)
            return out
        return self._rebuild(o, x, tgt, P, d, V, h_err)

    def _gamma(self, o: np.ndarray, d: np.ndarray, V: np.ndarray, h_err: np.ndarray,
               P: np.ndarray) -> np.ndarray:
        """Flight-path angle [rad] from the observed vertical velocity error and the
        reference field's vertical velocity at range d and altitude error h_err (Eq. 17-18)."""
        c = self._c
        gamma_ref = -np.arctan2(h_err, d)
        v_ref = reference_speed(d, P[:, kn.P_VINIT], c[kn.C_VTARG], c[kn.C_VTAU])
        v_up = o[:, 2] + v_ref * np.sin(gamma_ref)
        return np.arcsin(np.clip(v_up / V, -1.0, 1.0))

    def _rebuild(self, o: np.ndarray, x: np.ndarray, tgt: np.ndarray, P: np.ndarray,
                 d: np.ndarray, V: np.ndarray, h_err: np.ndarray) -> np.ndarray:
        """The navigation state (N, 8) from range to go d [m], speed V [m/s], altitude error
        h_err [m] and the observation's other entries (see :meth:`_from_observation`)."""
        c = self._c
        re = c[kn.C_RE]
        psi_err = o[:, 5]
        # bearing from the target to the vehicle, then walk d along it
        tlon, tlat = tgt[:, 0], tgt[:, 1]
        brg = _bearing(tlon, tlat, x[:, 1], x[:, 2])
        lon, lat = destination(tlon, tlat, brg, d / re)
        out = x.copy()
        out[:, 0] = re + c[kn.C_HTARG] + h_err
        out[:, 1], out[:, 2] = lon, lat
        out[:, 3] = V
        out[:, 4] = self._gamma(o, d, V, h_err, P)
        out[:, 5] = _bearing(lon, lat, tlon, tlat) + psi_err
        out[:, 6] = o[:, 8]
        out[:, 7] = o[:, 7]
        return out

    # -- the guidance cycle --------------------------------------------------------------
    def act(self, obs: np.ndarray, env: Any, episode_start: np.ndarray) -> np.ndarray:
        """Rate commands (N, 2) in [-1, 1] for the batch (see the module docstring)."""
        t0, c0 = time.perf_counter(), time.process_time()
        sim = env.sim
        n = sim.n
        if self._n != n:
            self.reset(n)
        self._setup(env)
        starts = np.asarray(episode_start, dtype=bool)
        if self.steps > 0 and self.cfg.skip_restarted and hasattr(env, "first_episodes"):
            # an evaluation env restarts ended rows on the nominal episode and ignores them
            self.flying &= ~starts
        new = np.flatnonzero(starts | ~self.started)
        if new.size:
            self._begin(new)
        x, tgt = self.navigate(obs, env)
        # what a plan is made for: the target in force and, on a route, the next waypoint
        self._plan_for = np.column_stack([tgt, sim.ACC[:, kn.A_NEXT_WP]])
        tgt = steering_targets(x, tgt, sim)  # on a route, the spline's heading and length
        t = sim.T * sim.dt_fine
        fly = self.flying
        self._filter(x, t, fly)
        psi_err, cor, terminal, frozen = self._lateral(x, tgt, fly)
        if self.cfg.zone_lookahead_m > 0.0:
            self.sign = avoid_zones(x, sim, self.sign, fly & ~terminal,
                                    self.cfg.zone_lookahead_m, self.cfg.zone_buffer_m,
                                    self.avoiding)
        npred = self._correct(x, tgt, t, fly, terminal, frozen)
        # 5. commands
        self._rates = sim.X[:, [kn.S_DSIGMA, kn.S_DALPHA]]
        a = self._commands(x, fly)
        self.steps += 1
        self.call_ms.append(1e3 * (time.perf_counter() - t0))
        self.call_cpu_ms.append(1e3 * (time.process_time() - c0))
        self.predictions.append(int(npred.sum()))
        if self.record:
            self._record(t, x, tgt, psi_err, cor, npred)
        return a

    def _filter(self, x: np.ndarray, t: np.ndarray, fly: np.ndarray) -> None:
        """Step 2: the lift and drag ratio estimates, from the change of state over the last
        period; then remember this state and time for the next one."""
        if self.cfg.filters:
            dt = np.where(self.t_prev >= 0.0, t - self.t_prev, 0.0)
            update_filters(self.x_prev, x, dt, self.kL, self.kD, fly & (self.t_prev >= 0.0),
                           self._beta, self.cfg.min_drag_acc,
                           self.cfg.max_bank_change_deg * D2R, self.pc)
        self.x_prev[:] = x
        self.t_prev[:] = t

    def _lateral(self, x: np.ndarray, tgt: np.ndarray, fly: np.ndarray) -> tuple[
            np.ndarray, np.ndarray, np.ndarray, bool]:
        """Step 3: the bank sign reverses when the heading error leaves the corridor (outside
        the terminal phase, whose episodes keep theirs).

        Returns:
            The heading error and corridor half-width [rad], which episodes are in the
            terminal phase, and whether the guidance is frozen.
        """
        psi_err = _wrap(x[:, 5] - _bearing(x[:, 1], x[:, 2], tgt[:, 0], tgt[:, 1]))
        cor = _corridor(x[:, 3], self.pc)
        t_go = self.last[:, pr.O_T]
        frozen = self.freeze and self.steps > 0
        terminal = fly & (self.npred > 0) & (t_go < self.cfg.terminal_time_s) & (not frozen)
        sign = np.where(psi_err > cor, -1.0, np.where(psi_err < -cor, 1.0, self.sign))
        # a new episode banks first towards the side that reduces its heading error
        sign = np.where(sign == 0.0, np.where(psi_err > 0.0, -1.0, 1.0), sign)
        self.sign = np.where(terminal, self.sign, sign)
        return psi_err, cor, terminal, frozen

    def _correct(self, x: np.ndarray, tgt: np.ndarray, t: np.ndarray, fly: np.ndarray,
                 terminal: np.ndarray, frozen: bool) -> np.ndarray:
        """Step 4: the corrector for the episodes still flying the profile, the terminal
        phase's sign and AoA logic for the others.

        Returns:
            The predictions made for each episode this cycle (N,) int64.
        """
        n = x.shape[0]
        cfg = self.cfg
        hold = terminal
        active = fly & ~hold & (not frozen) & self._due(t, fly)
        full = active & cfg.correct_alpha
        npred = np.zeros(n, dtype=np.int64)
        if active.any():
            self._warm_start(x, active)
            side = self.ncorr % cfg.alpha_every == 0
            corr = co.correct_batch_parallel if cfg.parallel else co.correct_batch
            corr(x, tgt, self.sign, self.sigma0, self.alpha_f, self.kL, self.kD, active, full,
                 self.pc, self.last, npred, self.slope, self.dhda, side, self._cprm)
            self.ncorr += active
            self.since[active] = 0
            self.t_plan = np.where(active, t, self.t_plan)
            self.tgt_plan[active] = self._plan_for[active]
        if terminal.any() and not frozen:
            if self.cfg.terminal_law == "newton":
                npred += self._terminal_newton(x, tgt, terminal)
            else:
                self._terminal_reversal(x, tgt, t, terminal)
        self.npred += npred
        self.e_plan = np.where(active, pr.energy(x[:, 0], x[:, 3], self.pc[pr.Q_MU]),
                               self.e_plan)
        self._terminal = terminal
        return npred

    def _due(self, t: np.ndarray, fly: np.ndarray) -> np.ndarray:
        """Which episodes re-plan this cycle: all but those whose plan predicted more than
        ``replan_far_s`` to go (counting the time flown since), which re-plan every
        ``replan_every``-th cycle (new episodes, with no plan yet, and those whose target
        or next waypoint changed since their plan, a divert or a waypoint passed, always)."""
        self.since += fly
        k = self.cfg.replan_every
        if k <= 1:
            return np.ones(fly.shape[0], dtype=bool)
        t_go = self.last[:, pr.O_T] - (t - self.t_plan)
        far = (self.npred > 0) & (t_go > self.cfg.replan_far_s)
        moved = np.any(self._plan_for != self.tgt_plan, axis=1)
        return ~far | (self.since >= k) | moved

    def _warm_start(self, x: np.ndarray, active: np.ndarray) -> None:
        """The sigma_0 solve of an episode that skipped cycles starts from its profile's bank
        now (what it flies), not from the sigma_0 planned at ``e_plan``."""
        late = active & (self.since > 1) & (self.sigma0 >= 0.0) & (self.npred > 0)
        if not late.any():
            return
        pc = self.pc
        e_now = pr.energy(x[:, 0], x[:, 3], pc[pr.Q_MU])
        den = np.maximum(pc[pr.Q_EF] - self.e_plan, 1e-9)
        mag = self.sigma0 + (pc[pr.Q_SIGF] - self.sigma0) * (e_now - self.e_plan) / den
        self.sigma0 = np.where(late, np.clip(mag, 0.0, pc[pr.Q_SIGMAX]), self.sigma0)

    def _terminal_newton(self, x: np.ndarray, tgt: np.ndarray,
                         terminal: np.ndarray) -> np.ndarray:
        """Terminal law ``"newton"``: the signed bank and alpha_f held to the end, re-solved
        for zero predicted cross-range and the target altitude at the pass.

        Returns:
            The predictions made for each episode (N,) int64.
        """
        res = np.zeros((x.shape[0], 4))
        co.terminal_newton(x, tgt, self.sign, self.sigma0, self.alpha_f, self.kL, self.kD,
                           terminal, self.pc_term, self._tprm, res)
        self._xr = res[:, 0]
        return res[:, 2].astype(np.int64)

    def _terminal_reversal(self, x: np.ndarray, tgt: np.ndarray, t: np.ndarray,
                           terminal: np.ndarray) -> None:
        """Terminal law ``"reversal"``: reverse when the bank held to the end would miss by
        more than the dead band and reversing now would miss by less (a dwell time between
        reversals, which cost vertical lift, keeps them from chattering); alpha_f steers
        the altitude at the pass."""
        n = x.shape[0]
        xr = np.zeros((n, 2))
        co.terminal_signs(x, tgt, self.sign, self.sigma0, self.alpha_f, self.kL, self.kD,
                          terminal, self.pc_term, xr)
        rev = (terminal & (np.abs(xr[:, 0]) > self.cfg.xr_deadband_m)
               & (np.abs(xr[:, 1]) < np.abs(xr[:, 0])) & (t - self.t_rev >= self.cfg.dwell_s))
        self.sign = np.where(rev, -self.sign, self.sign)
        self.t_rev = np.where(rev, t, self.t_rev)
        self._xr = xr[:, 0]
        if self.cfg.terminal_alpha:
            hx = np.zeros(n)
            co.terminal_alpha(x, tgt, self.sign, self.sigma0, self.alpha_f, self.kL, self.kD,
                              terminal, self.pc_term, hx)

    def _record(self, t: np.ndarray, x: np.ndarray, tgt: np.ndarray, psi_err: np.ndarray,
                cor: np.ndarray, npred: np.ndarray) -> None:
        """Append episode 0's guidance state to :attr:`history` (``record=True``)."""
        self.history.append({
            "t": float(t[0]), "x": x[0].copy(), "psi_err": float(psi_err[0]),
            "corridor": float(cor[0]), "sign": float(self.sign[0]),
            "sigma0": float(self.sigma0[0]), "alpha_f": float(self.alpha_f[0]),
            "kL": float(self.kL[0]), "kD": float(self.kD[0]),
            "pred": self.last[0].copy(), "npred": int(npred[0]),
            "target": tgt[0].copy(),
            "xr": float(getattr(self, "_xr", np.zeros(1))[0])})

    def _begin(self, idx: np.ndarray) -> None:
        """Initial internal state of new episodes."""
        cfg = self.cfg
        self.sigma0[idx] = -1.0  # first solve: scan for a bracket
        self.alpha_f[idx] = cfg.alpha_f_init_deg * D2R
        self.kL[idx] = 1.0
        self.kD[idx] = 1.0
        self.t_prev[idx] = -1.0
        self.t_rev[idx] = -1e9
        self.last[idx] = 0.0
        self.npred[idx] = 0
        self.slope[idx] = 0.0
        self.dhda[idx] = 0.0
        self.ncorr[idx] = 0
        self.since[idx] = 0
        self.sign[idx] = 0.0  # set from the heading error below
        self.started[idx] = True
        self.avoiding[idx, 0], self.avoiding[idx, 1] = -1.0, 0.0
        if self.nav is not None:
            self.nav.begin(idx)

    _rates: np.ndarray

    def _commands(self, x: np.ndarray, fly: np.ndarray) -> np.ndarray:
        """Bank and AoA commands turned into normalised rate commands."""
        pc = self.pc
        n = x.shape[0]
        sig_cmd = np.empty(n)
        a_cmd = np.empty(n)
        # bank magnitude now: the energy profile planned at e_plan, evaluated at the current
        # energy (sigma_0 itself right after a correction; held in the terminal phase)
        e_now = pr.energy(x[:, 0], x[:, 3], pc[pr.Q_MU])
        den = np.maximum(pc[pr.Q_EF] - self.e_plan, 1e-9)
        mag = self.sigma0 + (pc[pr.Q_SIGF] - self.sigma0) * (e_now - self.e_plan) / den
        mag = np.where(self._terminal, self.sigma0, np.clip(mag, 0.0, pc[pr.Q_SIGMAX]))
        _command_batch(x, self.sign, mag, self.alpha_f, self.kL, self.kD, pc, sig_cmd, a_cmd)
        u = np.zeros((n, 2))
        T = self._period
        lag = self._lag
        # first-order lag (Eq. 5): with the delivered rate r0 now and a rate u held for T,
        # the angle moves by u T + (r0 - u) lag (1 - exp(-T / lag)); solve for u
        sim_rates = self._rates  # delivered (lagged) bank and AoA rates now [rad/s]
        if lag > 0.0:
            f = lag * (1.0 - math.exp(-T / lag))
            du = (sig_cmd - x[:, 6] - sim_rates[:, 0] * f) / (T - f)
            da = (a_cmd - x[:, 7] - sim_rates[:, 1] * f) / (T - f)
        else:
            du = (sig_cmd - x[:, 6]) / T
            da = (a_cmd - x[:, 7]) / T
        u[:, 0] = du / self._c[kn.C_BANK_RATE]
        u[:, 1] = np.where(x[:, 3] >= self._c[kn.C_VHOLD], 0.0, da / self._c[kn.C_AOA_RATE])
        u[~fly] = 0.0
        return np.clip(u, -1.0, 1.0)

    def cost_summary(self) -> dict[str, float]:
        """Median and max wall time per guidance call [ms] (the max leaves out the first
        call, which also loads or compiles the numba code: ``first_ms``), total controller
        time [s] and the predictions made; ``cpu_s``: the CPU time of the calls after the
        first [s] (all threads; ``first_cpu_ms`` the first's)."""
        ms = np.asarray(self.call_ms) if self.call_ms else np.zeros(1)
        rest = ms[1:] if ms.size > 1 else ms  # the first call also loads the compiled code
        cpu = np.asarray(self.call_cpu_ms) if self.call_cpu_ms else np.zeros(1)
        return {"calls": float(len(self.call_ms)), "median_ms": float(np.median(ms)),
                "max_ms": float(rest.max()), "first_ms": float(ms[0]),
                "total_s": float(ms.sum() / 1e3), "predictions": float(sum(self.predictions)),
                "cpu_s": float(cpu[1:].sum() / 1e3), "first_cpu_ms": float(cpu[0])}


def _wrap(a: np.ndarray) -> np.ndarray:
    return (a + np.pi) % (2.0 * np.pi) - np.pi


def _bearing(lon: np.ndarray, lat: np.ndarray, tlon: np.ndarray, tlat: np.ndarray) -> np.ndarray:
    """Great-circle heading from (lon, lat) towards (tlon, tlat) [rad], 0 east, pi/2 north."""
    dl = tlon - lon
    a = np.cos(tlat) * np.sin(dl)
    b = np.cos(lat) * np.sin(tlat) - np.sin(lat) * np.cos(tlat) * np.cos(dl)
    return np.arctan2(b, a)


def _corridor(V: np.ndarray, pc: np.ndarray) -> np.ndarray:
    vt, v0 = pc[pr.Q_VTARG], pc[pr.Q_COR_V0]
    w = np.clip((V - vt) / (v0 - vt), 0.0, 1.0)
    return pc[pr.Q_COR1] + (pc[pr.Q_COR0] - pc[pr.Q_COR1]) * w


@jit
def _command_batch(X, SIGN, SIG0, AF, KL, KD, pc, SIG_CMD, A_CMD):  # type: ignore[no-untyped-def]
    """Bank and AoA commands of every episode now, within the path-constraint limits."""
    for i in range(X.shape[0]):
        x = X[i]
        lift, drag, rho = pr._aero(x[0], x[3], x[7], KL[i], KD[i], pc)
        m = pc[pr.Q_MASS]
        mag = min(SIG0[i], pr.bank_limit(x[0], x[3], x[4], lift / m, drag / m, pc))
        SIG_CMD[i] = SIGN[i] * mag
        a = pr.aoa_schedule(x[3], AF[i], pc)
        q = 0.5 * rho * x[3] * x[3]
        A_CMD[i] = min(a, pr.aoa_limit(q, KL[i], KD[i], pc))
