"""hgg: adaptive hypersonic glide guidance by reinforcement meta-learning.

Importing the package registers the Gymnasium env ``hgg/HypersonicGlide-v0``::

    import gymnasium as gym
    import hgg

    env = gym.make("hgg/HypersonicGlide-v0", scenario="Optim")

and ``hgg.load_policy()`` loads the shipped policy as a batched controller.
"""

from __future__ import annotations

from typing import Any

from hgg.common import compat
from hgg.envs.registration import ENV_ID, register
from hgg.model.params import ParameterError, Scenario
from hgg.model.scenarios import SCENARIOS, UnknownScenarioError, get_scenario

__version__ = "0.1.0"

compat.install()  # old module paths (hgg.policies, ...) still import: saved zips name them

register()


def __getattr__(name: str) -> Any:
    # load_policy pulls in torch and SB3; import it only when asked for.
    if name == "load_policy":
        from hgg.learn.policy_io import load_policy

        return load_policy
    raise AttributeError(f"module 'hgg' has no attribute {name!r}")


__all__ = [
    "ENV_ID",
    "load_policy",
    "SCENARIOS",
    "ParameterError",
    "Scenario",
    "UnknownScenarioError",
    "get_scenario",
    "__version__",
]
