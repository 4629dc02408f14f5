"""The seed of every evaluation episode (the scheme is in :mod:`hgg.evaluation`)."""

from __future__ import annotations

import zlib

from hgg.model.params import Scenario
from hgg.model.scenarios import SCENARIOS, get_scenario

__all__ = ["EVAL_SEED_BASE", "SCENARIO_SEED_STRIDE", "MAX_USER_SEED", "SEED_SCHEME",
           "episode_seed", "scenario_index"]

EVAL_SEED_BASE = 1_000_000_000
"""Seeds of evaluation episodes start here; training seeds stay below it."""
SCENARIO_SEED_STRIDE = 10_000_000
"""Seed block of one scenario (so at most this many episodes per scenario)."""
# The largest seed of user seed S is 1e9 * (1 + S) + 1e7 * 99 + (1e7 - 1) = 1e9 * (S + 2) - 1.
MAX_USER_SEED = 2**63 // EVAL_SEED_BASE - 2
"""Largest user seed S whose every episode seed fits the CSV's signed 64-bit ``seed``
column (``1e9 * (S + 2) - 1 < 2**63``)."""
SEED_SCHEME = "1e9*(1+seed) + 1e7*index(scenario in hgg.model.scenarios.SCENARIOS) + episode"
"""The formula, as recorded in provenance."""


def scenario_index(s: str | Scenario) -> int:
    """Position of a scenario in SCENARIOS, by name; 90-99 for a scenario of another name.

    A named scenario with overridden parameters keeps its name's seeds, so that a parameter
    study flies the same initial conditions and draws as the named scenario.
    """
    if isinstance(s, str):
        get_scenario(s)  # raises for an unknown name
        return list(SCENARIOS).index(s)
    if s.name in SCENARIOS:
        return list(SCENARIOS).index(s.name)
    return 90 + zlib.crc32(s.name.encode()) % 10


def episode_seed(scenario: str | Scenario, episode: int, seed: int = 0) -> int:
    """The reset seed of evaluation episode ``episode`` of ``scenario``.

    Args:
        scenario: scenario name or object.
        episode: 0-based episode index, below :data:`SCENARIO_SEED_STRIDE`.
        seed: the user seed S, in ``[0, MAX_USER_SEED]``.

    Raises:
        ValueError: an episode index or seed out of range.
    """
    if not 0 <= episode < SCENARIO_SEED_STRIDE:
        raise ValueError(f"episode index {episode} outside [0, {SCENARIO_SEED_STRIDE})")
    if not 0 <= seed <= MAX_USER_SEED:
        raise ValueError(f"seed must be in [0, {MAX_USER_SEED}], got {seed}")
    return EVAL_SEED_BASE * (1 + int(seed)) + SCENARIO_SEED_STRIDE * scenario_index(scenario) \
        + int(episode)
