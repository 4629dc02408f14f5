"""Domain randomisation as Gymnasium wrappers, one per job.

Each wrapper redraws one aspect of the episode at reset, from the env's own seeded generator
(``self.np_random``), with the sampling function of :mod:`hgg.model.randomisation` that the batched
env also uses. Apply them in the order of :func:`hgg.model.randomisation.randomisers` (as
:func:`hgg.envs.make_env` does) to get the same episodes as the batched env for the same seed.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from hgg.envs.glide import GlideEnv
from hgg.model import randomisation as rnd

__all__ = [
    "EpisodeRandomiser",
    "InitialConditionVariation",
    "AeroDensityVariation",
    "MassAreaVariation",
    "ActuatorFailure",
    "ActuatorNoise",
    "SensorNoise",
    "Divert",
    "SensorBias",
    "WRAPPER_FOR",
]


class EpisodeRandomiser(gym.Wrapper[np.ndarray, np.ndarray, np.ndarray, np.ndarray]):
    """Base: after the inner reset, redraw part of the episode and restart the flight."""

    sample: rnd.Randomiser

    def __init__(self, env: gym.Env[np.ndarray, np.ndarray]) -> None:
        super().__init__(env)
        if not isinstance(env.unwrapped, GlideEnv):
            raise TypeError(f"{type(self).__name__} wraps a GlideEnv, got {env.unwrapped!r}")

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        self.env.reset(seed=seed, options=options)
        base: GlideEnv = self.env.unwrapped  # type: ignore[assignment]
        ep = type(self).sample(self.np_random, base.scenario, base.episode)
        return base.set_episode(ep)


class InitialConditionVariation(EpisodeRandomiser):
    """ICV: initial altitude, speed, position, flight-path angle, heading error and target
    latitude drawn uniformly from the scenario's mission ranges (paper Tables 1-2)."""

    sample = staticmethod(rnd.sample_initial_conditions)


class AeroDensityVariation(EpisodeRandomiser):
    """Lift, drag and density each scaled by 1 + U(-v, v) per episode (paper Table 4)."""

    sample = staticmethod(rnd.sample_aero_density)


class MassAreaVariation(EpisodeRandomiser):
    """Mass and reference area each scaled by 1 + U(-v, v) per episode (MV/SV)."""

    sample = staticmethod(rnd.sample_mass_area)


class ActuatorFailure(EpisodeRandomiser):
    """Each actuator fails with probability p_fail; a failed one delivers (1 + b) times its
    command, b ~ U(-0.3, 0) per episode (paper Eq. 4)."""

    sample = staticmethod(rnd.sample_actuator_failure)


class ActuatorNoise(EpisodeRandomiser):
    """Gaussian noise on each delivered rate, drawn every guidance step (paper Eq. 4)."""

    sample = staticmethod(rnd.sample_actuator_noise)


class SensorNoise(EpisodeRandomiser):
    """Sensor scale-factor error: o (1 + U(-eps, eps)) every step (paper Sec. II.C)."""

    sample = staticmethod(rnd.sample_sensor_noise)


class Divert(EpisodeRandomiser):
    """Target moved by U(-D, D) deg in longitude and latitude T s into the flight (Table 6)."""

    sample = staticmethod(rnd.sample_divert)


class SensorBias(EpisodeRandomiser):
    """Sensor scale-factor bias: o (1 + b), one b ~ U(-b_max, b_max) per element per episode."""

    sample = staticmethod(rnd.sample_sensor_bias)


class RouteDraw(EpisodeRandomiser):
    """The episode's route for its start and target: waypoints, zones, the planner's detours
    (Sec. IV.A; :func:`hgg.model.randomisation.sample_route`)."""

    sample = staticmethod(rnd.sample_route)


WRAPPER_FOR: dict[Any, type[EpisodeRandomiser]] = {
    rnd.sample_initial_conditions: InitialConditionVariation,
    rnd.sample_aero_density: AeroDensityVariation,
    rnd.sample_mass_area: MassAreaVariation,
    rnd.sample_actuator_failure: ActuatorFailure,
    rnd.sample_actuator_noise: ActuatorNoise,
    rnd.sample_sensor_noise: SensorNoise,
    rnd.sample_divert: Divert,
    rnd.sample_sensor_bias: SensorBias,
    rnd.sample_route: RouteDraw,
}
"""The wrapper class of each sampling function."""
