"""One evaluation episode recorded at every guidance step (Figs. 7 and 8)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pandas as pd

from hgg.evaluation.chunk import EvalVecEnv, single_threaded_torch
from hgg.evaluation.factory import check_controller
from hgg.evaluation.seeds import episode_seed
from hgg.model.params import Scenario
from hgg.model.scenarios import scenario_for

__all__ = ["ROTATION_OBS", "TRAJECTORY_OBS", "record_trajectory"]

TRAJECTORY_OBS = ("v_err_east", "v_err_north", "v_err_up", "range_m", "V_obs", "psi_err",
                  "h_err", "alpha_obs", "sigma_obs")
#: Elements 9-11 of a policy that observes the Earth's rotation (``rotation_inputs``).
ROTATION_OBS = ("omega_east", "omega_north", "omega_up")


def record_trajectory(
    controller: Any, scenario: str | Scenario = "Optim", episode: int = 0, seed: int = 0
) -> pd.DataFrame:
    """Fly one evaluation episode and record it at every guidance step (Figs. 7 and 8).

    It is the same episode as row ``episode`` of :func:`evaluate` for this scenario and seed
    (flown alone, so a batched policy's output may differ in the last bits).

    Args:
        controller: the controller (reset for one env).
        scenario: scenario name or object.
        episode: episode index within the scenario.
        seed: the user seed S.

    Returns:
        One row per guidance step plus the terminal state: ``t`` [s], the state ``R, theta,
        phi, V, gamma, psi, alpha, sigma`` [m, rad, m/s, rad], ``target_theta,
        target_phi`` [rad], ``alt_m``, path quantities ``heating_w_m2, dyn_pressure_pa,
        load_mps2``, the observation (:data:`TRAJECTORY_OBS`, and :data:`ROTATION_OBS` for a
        policy that observes the Earth's rotation), the action taken from this
        state ``u_bank, u_aoa`` (NaN on the last row), and derived ``v_err_mps`` (norm of
        the velocity-field error), ``gamma_ref`` and ``gamma_err`` [rad]. The flown
        :class:`~hgg.model.randomisation.Episode` (with its route) is in ``attrs["episode"]``.
    """
    check_controller(controller)
    s = scenario_for(controller, scenario)  # a policy flies with its own observation frame
    env = EvalVecEnv(1, s, enforce_constraints=False, seed=episode_seed(scenario, episode, seed),
                      record=True)
    controller.reset(1)
    obs = env.reset()
    starts = np.ones(1, dtype=bool)
    rows: list[dict[str, float]] = []
    re = s.earth.radius_m

    def snap(state: dict[str, float], path: dict[str, float], o: np.ndarray,
             act: np.ndarray | None) -> None:
        r = dict(state)
        r.update(path)
        r["alt_m"] = state["R"] - re
        names = TRAJECTORY_OBS + (ROTATION_OBS if len(o) > len(TRAJECTORY_OBS) else ())
        r.update({k: float(v) for k, v in zip(names, o, strict=True)})
        r["u_bank"] = float(act[0]) if act is not None else math.nan
        r["u_aoa"] = float(act[1]) if act is not None else math.nan
        rows.append(r)

    with single_threaded_torch():
        for _ in range(env.sim.kmax + 2):
            state, path = env.sim.state_info(0), env.sim.path_info(0)
            act = np.asarray(controller.act(obs, env, starts), dtype=np.float64).reshape(1, 2)
            snap(state, path, obs[0], act[0])
            obs, _r, dones, infos = env.step(act)
            starts = dones
            if dones[0]:
                st, pa = env.terminal_states[0]
                snap(st, pa, infos[0]["terminal_observation"], None)
                break
    df = pd.DataFrame(rows)
    df["v_err_mps"] = np.sqrt(df.v_err_east ** 2 + df.v_err_north ** 2 + df.v_err_up ** 2)
    df["gamma_ref"] = -np.arctan2(df.h_err, df.range_m)  # Eq. 17b as the reading notes give it
    df["gamma_err"] = df.gamma - df.gamma_ref
    df.insert(0, "scenario", s.name)
    df.insert(1, "episode", episode)
    df.insert(2, "seed", episode_seed(scenario, episode, seed))
    df.attrs["episode"] = env.first_episodes[0]  # its route (waypoints, zones) for the figures
    return df
