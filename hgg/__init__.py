"""hgg: adaptive hypersonic glide guidance by reinforcement meta-learning.

Importing the package registers the Gymnasium env ``hgg/HypersonicGlide-v0``::

    import gymnasium as gym
    import hgg

    env = gym.make("hgg/HypersonicGlide-v0", scenario="Optim")
"""

from __future__ import annotations

import gymnasium as gym

from hgg.params import ParameterError, Scenario
from hgg.scenarios import SCENARIOS, UnknownScenarioError, get_scenario

__version__ = "0.1.0"
ENV_ID = "hgg/HypersonicGlide-v0"

if ENV_ID not in gym.registry:
    gym.register(id=ENV_ID, entry_point="hgg.envs:make_env")

__all__ = [
    "ENV_ID",
    "SCENARIOS",
    "ParameterError",
    "Scenario",
    "UnknownScenarioError",
    "get_scenario",
    "__version__",
]
