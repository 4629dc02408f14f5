"""A mixed batch: some of a batch's envs draw their episodes from another scenario.

Two ways in, one rule (:func:`draw_scenarios`): hgg's batched env takes the mix as an argument,
``GlideVecEnv(n, scenario, mix=[...])``, and any SB3 ``VecEnv`` of hgg envs takes it as a
wrapper, :class:`ScenarioMix`. The wrapper is what a config names, under the zoo's own key::

    vec_env_wrapper:
      - hgg.envs.mix.ScenarioMix:
          mix: [{scenario: Optim, envs: 16, overrides: {fail_prob: 1.0}}]

so the same file trains with ``hgg train`` (a :class:`~hgg.envs.vec.GlideVecEnv`) and with
``python -m rl_zoo3.train`` (a ``DummyVecEnv`` or ``SubprocVecEnv`` of
``hgg/HypersonicGlide-v0``), and env ``i`` draws the same episodes in both for the same seed.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvStepReturn, VecEnvWrapper

from hgg.model import kernel as kn
from hgg.model.params import ParameterError, Scenario, observation_size
from hgg.model.scenarios import get_scenario

__all__ = ["ScenarioMix", "draw_scenarios"]


def draw_scenarios(
    main: Scenario,
    num_envs: int,
    mix: Sequence[Mapping[str, Any]] | None,
    overrides: Mapping[str, Any] | None = None,
    enforce_constraints: bool | None = None,
) -> list[Scenario]:
    """The scenario each of ``num_envs`` envs draws its episodes from.

    Without a mix every env draws from ``main``. A mix hands the last envs to other
    scenarios, in the order given (the first entry's envs follow ``main``'s): an entry
    ``{"scenario": name, "envs": k, "overrides": {...}}`` gives ``k`` envs the named scenario
    with ``overrides`` applied and then the entry's own.
    All the envs are stepped as one batch, so a mixed scenario may differ from ``main`` only
    in what is drawn per episode (mission ranges, randomisation, routes): its kernel
    constants, observation and episode length must be ``main``'s.

    Raises:
        ParameterError: a malformed entry, too many envs, or a scenario the batch cannot
            carry (the message names the entry and what differs).
    """
    out = [main] * num_envs
    if not mix:
        return out
    if isinstance(mix, (str, Mapping)) or not isinstance(mix, Sequence):
        raise ParameterError(f"mix = {mix!r}: expected a list of {{scenario, envs, overrides}}")
    c_main = kn.scenario_constants(main)
    taken: list[Scenario] = []
    for j, entry in enumerate(mix):
        where = f"mix[{j}]"
        if not isinstance(entry, Mapping) or set(entry) - {"scenario", "envs", "overrides"}:
            raise ParameterError(f"{where} = {entry!r}: expected keys scenario, envs and "
                                 "(optionally) overrides")
        k = entry.get("envs")
        if isinstance(k, bool) or not isinstance(k, int) or k < 1:
            raise ParameterError(f"{where}.envs = {k!r}: expected a positive integer")
        name = entry.get("scenario")
        if not isinstance(name, str):
            raise ParameterError(f"{where}.scenario = {name!r}: expected a scenario name")
        own = entry.get("overrides") or {}
        if not isinstance(own, Mapping):
            raise ParameterError(f"{where}.overrides = {own!r}: expected a mapping")
        try:
            s = get_scenario(name, {**(overrides or {}), **own}, enforce_constraints)
        except ParameterError as err:
            raise ParameterError(f"{where} ({name}): {err}") from err
        differs = [what for what, same in (
            ("kernel constants (vehicle, actuator, target, reward, simulation)",
             np.array_equal(kn.scenario_constants(s), c_main)),
            ("observation size", observation_size(s) == observation_size(main)),
            ("episode length", kn.max_guidance_steps(s) == kn.max_guidance_steps(main)),
            ("mirror frame", s.simulation.mirror_frame == main.simulation.mirror_frame),
        ) if not same]
        if differs:
            raise ParameterError(f"{where} ({name}) cannot share the batch with {main.name}: "
                                 f"its {', '.join(differs)} differ")
        taken += [s] * k
    if len(taken) >= num_envs:
        raise ParameterError(f"mix takes {len(taken)} of the {num_envs} envs; at least one "
                             f"must draw from {main.name}")
    out[num_envs - len(taken):] = taken
    return out


class ScenarioMix(VecEnvWrapper):
    """Hand the last envs of a batch to other scenarios, as :func:`draw_scenarios` says.

    Works on any ``VecEnv`` whose envs are hgg envs: each env is told its scenario with
    ``env_method("draw_from", scenario, indices=[i])`` (:meth:`hgg.envs.glide.GlideEnv.draw_from`,
    :meth:`hgg.envs.vec.GlideVecEnv.draw_from`), which takes effect from the env's next episode,
    so wrap before the first reset. Otherwise a pass-through.

    Args:
        venv: the envs; env 0's ``scenario``, ``overrides`` and ``enforce_constraints`` are
            the batch's (every env of a zoo batch is made with the same arguments).
        mix: ``[{scenario, envs, overrides}]``, as :func:`draw_scenarios` reads it.

    Raises:
        ParameterError: a bad mix, or an env that cannot take its scenario (the message names
            the entry).
    """

    def __init__(self, venv: VecEnv, mix: Sequence[Mapping[str, Any]]) -> None:
        super().__init__(venv)
        main, overrides, enforce = (venv.get_attr(a, [0])[0] for a in
                                    ("scenario", "overrides", "enforce_constraints"))
        self.draws: list[Scenario] = draw_scenarios(main, venv.num_envs, mix, overrides,
                                                    enforce)
        for i, s in enumerate(self.draws):
            if s is not main:
                venv.env_method("draw_from", s, indices=[i])

    def reset(self) -> Any:
        return self.venv.reset()

    def step_wait(self) -> VecEnvStepReturn:
        return self.venv.step_wait()
