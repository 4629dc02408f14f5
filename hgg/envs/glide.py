"""The Gymnasium environment ``hgg/HypersonicGlide-v0``."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from hgg.model.params import ParameterError, Scenario
from hgg.model.randomisation import Episode, nominal_episode, randomisers
from hgg.model.scenarios import get_scenario
from hgg.model.sim import BatchSim, check_actions

__all__ = ["GlideEnv"]


class GlideEnv(gym.Env[np.ndarray, np.ndarray]):
    """Approach-phase guidance of a hypersonic glider (Gaudet et al., 2020).

    A 3-DOF point-mass glider (shuttle-like, mass and area scaled down 100x) flies over a
    rotating spherical Earth from about 100 km altitude and 7450 m/s towards a ground target
    8000 km away, which it should reach at 25 km altitude and 1500 m/s without exceeding the
    heating-rate, dynamic-pressure and load limits. The agent commands bank-angle and
    angle-of-attack *rates* every 5 s.

    This class is the deterministic base env: it always starts at the nominal episode (the
    centre of every range of the paper's Table 1, nominal model). ``gymnasium.make`` wraps it
    in the randomisation wrappers its scenario switches on (:func:`hgg.envs.make_env`).

    **Action** (``Box(-1, 1, (2,), float32)``): ``[u_bank, u_aoa]``. Each element is clipped
    to [-1, 1] and scaled by its rate limit (10 deg/s bank, 4 deg/s AoA), Eq. 3. The delivered
    rate is then biased by a failed actuator's gain and Gaussian noise (Eq. 4) and passed
    through a first-order lag (Eq. 5, tau = 1 s). While V >= 4570 m/s the angle of attack is
    held at 40 deg and AoA commands are ignored. Bank saturates at +-150 deg, AoA at
    [0, 40] deg. NaN or infinite actions raise ``ValueError``.

    **Observation** (``Box(-inf, inf, (9,), float32)``, Eq. 19; ``(12,)`` with
    ``rotation_inputs``), each element multiplied by
    (1 + U(-eps_obs, eps_obs)) when sensor noise is on:

    ===  =================  =====  ==============================================
    idx  name               unit   meaning
    ===  =================  =====  ==============================================
    0    v_err_east         m/s    velocity-field error v - v_ref (Eq. 18d), east
    1    v_err_north        m/s    ... north
    2    v_err_up           m/s    ... up (local ENU frame at the vehicle)
    3    d                  m      Haversine ground range to the target
    4    V                  m/s    speed
    5    psi_err            rad    heading error psi - psi_ref, in [-pi, pi)
    6    h_err              m      altitude minus target altitude
    7    alpha              rad    angle of attack
    8    sigma              rad    bank angle
    9    omega_east         -      with ``rotation_inputs`` only: the Earth's angular
    10   omega_north        -      velocity as a unit vector, (0, cos lat, sin lat), in
    11   omega_up           -      the frame of elements 0-2 (not in the paper)
    ===  =================  =====  ==============================================

    v_ref has magnitude V_ref = V_targ + (V_init - V_targ)(1 - exp(-d / 2000 km)) and points
    along the great circle to the target (psi_ref, Eqs. 15-16) at the line-of-sight
    flight-path angle gamma_ref = -atan2(h_err, d) (Eq. 17 as the reading notes give it). The
    paper writes v_err in Earth-centred Cartesian components; the local ENU frame used here is
    also Cartesian and has the same norm (so the same reward), but does not depend on where on
    Earth the flight happens. With the override ``velocity_error_frame="track"`` elements 0-1
    are instead the error along the reference track (psi_ref) and to its left, so that it
    does not depend on which way the flight points either; the norm, and so the reward, are
    the same. A trained policy carries its frame (``policy.json``), and evaluation sets it in
    every scenario the policy flies. With the override ``vref_through_start=True`` V_init is
    chosen per episode so that V_ref starts at the initial speed (the main recipe's setting
    since round 29), and ``vref_decay_s=T`` returns it to the initial speed itself with time
    constant T [s]; both are carried like the frame.

    With the override ``mirror_frame=True`` an episode whose track to the target is centred
    south of the equator (sin(lat0) + sin(lat_target) < 0, decided at the start) is observed
    as its mirror image about the equatorial plane (the state's latitude, heading and bank
    negated, and the target's latitude), and its bank command ``u_bank`` is negated before
    use. The flight is physical in ``info``. The dynamics are symmetric under that mirror, so a
    policy trained so flies an episode and its mirror image as mirror images of each other
    (``tests/test_mirror_frame.py``); a policy carries the setting like the frame.

    **Dynamics**: Eq. 1 with g = mu / R^2, exponential atmosphere, drag polar (Eqs. 6-7), RK4
    with a 1 s step, reduced 20x within 10 km (ground range) of the target; one env step is one
    5 s guidance period. Termination is checked after every integration step.

    **Reward** (Eq. 20): ``exp(-|v_err|^2 / (0.1 V)^2) - 0.1 |u_clipped| + 20 * bonus``, where
    the bonus is paid when the episode terminates (not by a constraint violation) with miss
    < 1 km and |altitude error| < 1 km. These are the defaults of
    :class:`~hgg.model.params.Reward` (the scenario's ``reward`` section), which can also add
    graded terminal terms on a hit, ``speed_bonus * exp(-(V - V_targ)^2 / speed_sigma_mps^2)``,
    ``miss_bonus * exp(-miss^2 / miss_sigma_m^2)`` and
    ``alt_bonus * exp(-h_err^2 / alt_sigma_m^2)`` (not in the paper; weights 0 unless set,
    e.g. ``overrides={"speed_bonus": 10.0, "miss_bonus": 10.0}``).

    **Episode end**: *terminated* when altitude < 10 km, |heading error| > 90 deg (the vehicle
    has passed the target), or, with ``enforce_constraints``, when the heating rate exceeds
    3.0e6 W/m^2, dynamic pressure 50 kPa or load 7 g (68.67 m/s^2); *truncated* at the
    scenario's maximum flight time (4000 s by default).

    **Info**: ``info["state"]`` at reset and every step: ``R, theta, phi, V, gamma, psi,
    alpha, sigma`` [m, rad, rad, m/s, rad, rad, rad, rad] (psi = 0 east, pi/2 north),
    ``target_theta, target_phi`` [rad] (the target in force, after any divert) and ``t`` [s].
    ``info["path"]``: ``heating_w_m2, dyn_pressure_pa, load_mps2`` at the current state. When
    an episode ends, also:

    * ``miss_m``: Haversine distance between the vehicle's and the target's ground points,
      measured on the sphere of radius R_E = 6378 km, at the final state.
    * ``miss_closest_m``: closest approach of the ground track to the target within the final
      integration step (not quantised by the step: 0.05 s at 1500 m/s is 75 m).
    * ``miss_north_m``, ``miss_east_m``: final ground point in the target's tangent plane.
    * ``alt_err_m`` (h - h_targ), ``speed_err_mps`` (V - V_targ), ``flight_time_s``,
      ``end_reason``: ``altitude_floor``, ``heading_error`` (|heading error| > 90 deg: normally
      the vehicle has just flown past the target), ``constraint_violation`` or ``time_limit``.
    * ``success``: miss < 1 km and |altitude error| < 1 km.
    * ``violation``: any path constraint exceeded at any integration step; ``violations``
      says which (``heating``, ``dyn_pressure``, ``load``).
    * ``peak_heating_w_m2``, ``peak_dyn_pressure_pa``, ``peak_load_mps2``: episode maxima
      over all integration steps.
    * ``path_sums``: count and (sum, sum of squares) of each path quantity over the guidance
      steps, so statistics over all time steps of many episodes can be pooled exactly.
    * ``episode_return``, ``episode_steps``.

    Args:
        scenario: name of a scenario in :data:`hgg.model.scenarios.SCENARIOS` (default "Optim") or a
            :class:`~hgg.model.params.Scenario`.
        overrides: parameter overrides applied to the scenario, ``{name: value}`` with any
            field name of :mod:`hgg.model.params` (e.g. ``{"lift_var": 0.07, "drag_var": 0.07,
            "lag_s": 2.0}``); unknown names raise an error listing the valid ones.
        enforce_constraints: overrides the scenario's flag: True (training) ends the episode at
            a path-constraint violation; False (testing) only records it. None keeps the
            scenario's setting (True for every named scenario).
    """

    metadata = {"render_modes": []}

    def __init__(
        self,
        scenario: str | Scenario = "Optim",
        overrides: Mapping[str, Any] | None = None,
        enforce_constraints: bool | None = None,
    ) -> None:
        s = get_scenario(scenario, overrides, enforce_constraints)
        self.scenario: Scenario = s
        #: the arguments the scenario was made with (what a mixed scenario is made with too)
        self.overrides = dict(overrides or {})
        self.enforce_constraints = enforce_constraints
        self._sim = BatchSim(s, 1)
        self._nominal = nominal_episode(s)
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=(self._sim.n_obs,),
                                            dtype=np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        self._done = True

    @property
    def episode(self) -> Episode:
        """The episode being flown (set by :meth:`reset` and the randomisation wrappers)."""
        ep = self._sim.episodes[0]
        assert ep is not None, "call reset() first"
        return ep

    def set_episode(self, ep: Episode) -> tuple[np.ndarray, dict[str, Any]]:
        """Restart the current flight as ``ep``; returns the new (observation, info)."""
        self._sim.load(0, ep)
        self._sim.observe(np.zeros(1, dtype=np.int64))
        self._done = False
        return self._sim.OBS[0].copy(), self._info()

    def draw_from(self, scenario: Scenario) -> None:
        """Draw the episodes from ``scenario`` from the next reset on (a mixed batch's env).

        The randomisation wrappers around this env (:func:`hgg.envs.make_env`) were chosen
        for the first scenario and read :attr:`scenario` at each reset, so ``scenario`` must
        switch on the same randomisers, and share the kernel (:func:`hgg.envs.mix.draw_scenarios`
        checks that).

        Raises:
            ParameterError: ``scenario`` draws with other randomisers.
        """
        names = [[f.__name__ for f in randomisers(x)] for x in (self.scenario, scenario)]
        if names[0] != names[1]:
            raise ParameterError(
                f"{scenario.name} is randomised by {names[1]} where this env's wrappers draw "
                f"{names[0]}: a Gymnasium env can only take a mixed scenario with the same "
                "randomisers (hgg.envs.GlideVecEnv takes any)")
        self.scenario = scenario
        self._nominal = nominal_episode(scenario)

    def _info(self) -> dict[str, Any]:
        return {"state": self._sim.state_info(0), "path": self._sim.path_info(0)}

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        return self.set_episode(self._nominal)

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        if self._done:
            raise RuntimeError("step() called on an ended episode; call reset() first")
        a = check_actions(action, 1)
        sim = self._sim
        sim.step(a)
        term, trunc = bool(sim.TERM[0]), bool(sim.TRUNC[0])
        info = self._info()
        if term or trunc:
            self._done = True
            info.update(sim.end_info(0))
        return sim.OBS[0].copy(), float(sim.REW[0]), term, trunc, info
