"""Flying one deterministic check: the same fresh episodes each time, plus validation.

:class:`CheckFlight` flies a model's policy on the check's episodes (env seeds ``seed,
seed + 1, ...``) and on each validation condition's, and sums them up;
:class:`TrainingClock` keeps the training time the checks report, their own time left out.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

__all__ = ["Check", "CheckFlight", "TrainingClock", "check_validation", "training_scenario"]


@dataclass
class Check:
    """One finished check, as it is handed to the callbacks that draw it.

    Attributes:
        summary: the check's metrics (``summarise_episodes`` plus ``timesteps``,
            ``train_wall_s``, ``best``...), as logged to ``evaluations.jsonl``.
        infos: the final info of each episode the check flew (the validation ones excluded).
        scenario: the name of the scenario the check flew.
    """

    summary: dict[str, Any]
    infos: list[dict[str, Any]] = field(default_factory=list)
    scenario: str = ""


def check_validation(validation: list[str] | None) -> list[str]:
    """The validation conditions of a check, refused when unknown or a Table 6 test row.

    Raises:
        ValueError: a name that is not a list, unknown, or a test row (the selection may not
            look at the test scenarios).
    """
    from hgg.model.scenarios import TEST_SCENARIOS, get_scenario

    if isinstance(validation, str):
        raise ValueError(f"validation must be a list of scenario names, got {validation!r}")
    for name in validation or []:
        get_scenario(name)  # unknown names fail here, listing the valid ones
        if name in TEST_SCENARIOS:
            raise ValueError(
                f"validation condition {name!r} is a Table 6 test row; checkpoint "
                "selection may not use test scenarios (use hgg.model.scenarios.VALIDATION_SCENARIOS)"
            )
    return list(validation or [])


def training_scenario(training_env: Any) -> Any:
    """The training env's own scenario (overrides included), or ``"Optim"`` when the env has
    none that can be flown."""
    try:
        scenario = training_env.get_attr("scenario")[0]
    except (AttributeError, IndexError):
        return "Optim"
    if not hasattr(scenario, "mission"):  # not a Scenario object
        return "Optim"
    return scenario


class TrainingClock:
    """Training time of a run [s], the checks' own time taken off.

    Started when the callback is built; ``offset`` is the training time of a resumed run's
    earlier segments, so the clock goes on across a resume instead of starting again.
    """

    def __init__(self) -> None:
        self.t0 = time.perf_counter()
        self.eval_wall = 0.0
        self.offset = 0.0

    def stamp(self, summary: dict[str, Any]) -> None:
        """Add a check's ``eval_wall_s`` to the time left out; set its ``train_wall_s``."""
        self.eval_wall += summary["eval_wall_s"]
        summary["train_wall_s"] = self.offset + time.perf_counter() - self.t0 - self.eval_wall


class CheckFlight:
    """The episodes of a check: ``n_episodes`` on ``scenario``, ``val_episodes`` on each
    validation condition, flown deterministically by the model's policy.

    Args:
        n_episodes: episodes on the check's scenario.
        seed: env seed of the first of them.
        validation: validation condition names (checked by :func:`check_validation`).
        val_episodes: episodes per validation condition.
        val_seed: env seed of the first validation episode of each condition.
    """

    def __init__(self, n_episodes: int, seed: int, validation: list[str], val_episodes: int,
                 val_seed: int) -> None:
        self.n_episodes = int(n_episodes)
        self.seed = int(seed)
        self.validation = list(validation)
        self.val_episodes = int(val_episodes)
        self.val_seed = int(val_seed)

    def fly(self, model: Any, scenario: Any) -> tuple[dict[str, Any], list[dict[str, Any]]]:
        """Fly the check now; returns its summary (with ``eval_wall_s`` [s] and ``timesteps``)
        and the final infos of the scenario's episodes."""
        from hgg.evaluation import fly_episodes
        from hgg.learn.policy_io import controller_for_model
        from hgg.model.episode_summary import summarise_episodes

        ctrl = controller_for_model(model)
        t = time.perf_counter()
        infos = fly_episodes(ctrl, self.n_episodes, scenario, seed=self.seed)
        summary: dict[str, Any] = summarise_episodes(infos)
        if self.validation:
            summary["validation"] = {
                name: summarise_episodes(
                    fly_episodes(ctrl, self.val_episodes, name, seed=self.val_seed)
                )
                for name in self.validation
            }
        summary["eval_wall_s"] = time.perf_counter() - t
        summary["timesteps"] = int(model.num_timesteps)
        return summary, infos
