"""Frozen parameter sets: Earth, vehicle, actuator, mission, randomisation, simulation, reward.

Every number that defines a flight lives in these classes, in the units its field name states. A
:class:`Scenario` bundles one of each; domain randomisation samples per-episode values from a
scenario (see :mod:`hgg.model.randomisation`) and a named scenario of the paper's Table 6 is just a
particular :class:`Scenario` (see :mod:`hgg.model.scenarios`).

Field names are unique across the sub-parameter classes, so an override can name a field either
plainly (``"drag_var"``) or with its section (``"randomisation.drag_var"``).

The sections are defined by job in :mod:`hgg.model.params_flight` (Earth, vehicle, actuator,
mission) and :mod:`hgg.model.params_episode` (randomisation, simulation, reward, the Eq. 8
limits); this module gathers them with :class:`Scenario`, the overrides and the observation
settings, and is their one public path: every class here names it as its module.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from typing import Any

from hgg.model.kernel_layout import NOBS, NROT
from hgg.model.params_checks import ParameterError, check
from hgg.model.params_episode import (
    DYN_PRESSURE_MAX_PA,
    HEATING_MAX_W_M2,
    LOAD_MAX_MPS2,
    VELOCITY_ERROR_FRAMES,
    Randomisation,
    Reward,
    Simulation,
)
from hgg.model.params_flight import Actuator, Earth, Mission, Vehicle
from hgg.model.params_route import VARIABLE_LENGTH_FIELDS, Route

__all__ = [
    "Earth",
    "Vehicle",
    "Actuator",
    "Mission",
    "Randomisation",
    "Simulation",
    "Reward",
    "Route",
    "Scenario",
    "ParameterError",
    "apply_overrides",
    "parameter_names",
    "observation_settings",
    "observation_size",
    "observation_size_of",
    "OBSERVATION_FIELDS",
    "VELOCITY_ERROR_FRAMES",
    "HEATING_MAX_W_M2",
    "DYN_PRESSURE_MAX_PA",
    "LOAD_MAX_MPS2",
]

OBSERVATION_FIELDS = ("velocity_error_frame", "rotation_inputs", "mirror_frame",
                      "vref_through_start", "vref_decay_s")
"""Scenario fields that change what the observation (and, for ``mirror_frame``, the bank
command) means rather than the flight: a policy must fly every scenario with the values it was
trained with."""


_SECTIONS = ("earth", "vehicle", "actuator", "mission", "randomisation", "simulation", "reward",
             "route")


@dataclass(frozen=True)
class Scenario:
    """A complete, named description of the flights an env produces.

    Attributes:
        name: label, e.g. one of the rows of the paper's Table 6.
        earth: planet and atmosphere.
        vehicle: mass, aerodynamics, attitude limits.
        actuator: rate limits, failure, noise, lag.
        mission: initial-state and target distributions.
        randomisation: per-episode model variation, sensor noise, divert.
        simulation: integrator, termination and constraint settings.
        reward: the training reward (Eq. 20).
        route: waypoints and no-fly zones (default: none, the great circle of Eq. 15).
    """

    name: str = "custom"
    earth: Earth = field(default_factory=Earth)
    vehicle: Vehicle = field(default_factory=Vehicle)
    actuator: Actuator = field(default_factory=Actuator)
    mission: Mission = field(default_factory=Mission)
    randomisation: Randomisation = field(default_factory=Randomisation)
    simulation: Simulation = field(default_factory=Simulation)
    reward: Reward = field(default_factory=Reward)
    route: Route = field(default_factory=Route)

    def __post_init__(self) -> None:
        kinds = (Earth, Vehicle, Actuator, Mission, Randomisation, Simulation, Reward, Route)
        for section, kind in zip(_SECTIONS, kinds, strict=True):
            value = getattr(self, section)
            check(
                isinstance(value, kind),
                f"Scenario.{section} must be a {kind.__name__}, got {type(value).__name__}",
            )
        steps = self.mission.max_time_s / self.simulation.guidance_period_s
        check(
            abs(steps - round(steps)) < 1e-9,
            f"Mission.max_time_s = {self.mission.max_time_s} must be a whole number of guidance "
            f"periods ({self.simulation.guidance_period_s} s): episodes are truncated at the "
            "end of a guidance step",
        )
        # A tabulated reference is one particular trajectory, not mirror-symmetric.
        check(
            not (self.simulation.mirror_frame and self.mission.vref_profile),
            "Simulation.mirror_frame cannot be combined with Mission.vref_profile: the tabulated "
            "reference is one trajectory, which has no mirror image in the table",
        )
        check(
            not (self.route.active and self.mission.vref_profile),
            "Mission.vref_profile cannot be combined with a route (Scenario.route): the "
            "tabulated reference follows the great circle",
        )

    def replace(self, **overrides: Any) -> Scenario:
        """Return a copy with fields overridden; see :func:`apply_overrides`."""
        return apply_overrides(self, overrides)


def parameter_names() -> dict[str, str]:
    """Map each overridable field name to its section (e.g. ``"drag_var" -> "randomisation"``)."""
    out: dict[str, str] = {}
    defaults = Scenario()
    for s in _SECTIONS:
        for f in fields(getattr(defaults, s)):
            out[f.name] = s
    return out


def _coerce(section: str, name: str, old: Any, new: Any) -> Any:
    """Convert an override value to the type of the field it replaces, or refuse it."""
    where = f"{section}.{name}"
    if isinstance(old, bool):
        if not isinstance(new, bool):
            raise ParameterError(f"override {where}: expected true/false, got {new!r}")
        return new
    if isinstance(old, int):
        if isinstance(new, bool) or not isinstance(new, int):
            raise ParameterError(f"override {where}: expected an integer, got {new!r}")
        return new
    if isinstance(old, float):
        if isinstance(new, bool) or not isinstance(new, (int, float)):
            raise ParameterError(f"override {where}: expected a number, got {new!r}")
        return float(new)
    if isinstance(old, str):
        if not isinstance(new, str):
            raise ParameterError(f"override {where}: expected a string, got {new!r}")
        return new
    if isinstance(old, tuple) and name in VARIABLE_LENGTH_FIELDS:
        if not isinstance(new, (list, tuple)) or any(
                isinstance(x, bool) or not isinstance(x, (int, float)) for x in new):
            raise ParameterError(f"override {where}: expected a list of numbers, got {new!r}")
        return tuple(float(x) for x in new)
    if isinstance(old, tuple):
        if isinstance(new, (int, float)) and not isinstance(new, bool):
            new = (new, new)[: len(old)] if len(old) == 2 else new
        if not isinstance(new, (list, tuple)) or len(new) != len(old):
            raise ParameterError(f"override {where}: expected {len(old)} numbers, got {new!r}")
        if any(isinstance(x, bool) or not isinstance(x, (int, float)) for x in new):
            raise ParameterError(f"override {where}: expected numbers, got {new!r}")
        return tuple(float(x) for x in new)
    raise ParameterError(f"override {where}: unsupported field type")  # pragma: no cover


def apply_overrides(scenario: Scenario, overrides: Mapping[str, Any] | None) -> Scenario:
    """Return ``scenario`` with the named fields replaced.

    Args:
        scenario: the base scenario.
        overrides: ``{name: value}``; a name is a field (``"lag_s"``) or ``"section.field"``
            (``"actuator.lag_s"``), or ``"name"`` to rename the scenario. A ``(min, max)``
            field also accepts a single number, which fixes it.

    Returns:
        A new, validated :class:`Scenario`.

    Raises:
        ParameterError: an unknown name (the message lists the valid ones), a value of the
            wrong type, or a value that fails validation.
    """
    if not overrides:
        return scenario
    if not isinstance(overrides, Mapping):
        raise ParameterError(f"overrides must be a mapping of name -> value, got {overrides!r}")
    names = parameter_names()
    per_section: dict[str, dict[str, Any]] = {}
    new_name = scenario.name
    for key, value in overrides.items():
        if key == "name":
            new_name = str(value)
            continue
        if "." in key:
            section, fname = key.split(".", 1)
            if section not in _SECTIONS or names.get(fname) != section:
                raise ParameterError(
                    f"unknown parameter {key!r}; valid names: {', '.join(sorted(names))}"
                )
        else:
            fname = key
            if fname not in names:
                raise ParameterError(
                    f"unknown parameter {key!r}; valid names: {', '.join(sorted(names))}"
                )
            section = names[fname]
        old = getattr(getattr(scenario, section), fname)
        per_section.setdefault(section, {})[fname] = _coerce(section, fname, old, value)
    parts = {
        s: dataclasses.replace(getattr(scenario, s), **kw) for s, kw in per_section.items()
    }
    return dataclasses.replace(scenario, name=new_name, **parts)


def observation_size(scenario: Scenario) -> int:
    """Number of observation elements a scenario produces: 9 (Eq. 19), 12 with
    :attr:`Simulation.rotation_inputs`."""
    return NOBS + NROT if scenario.simulation.rotation_inputs else NOBS


def observation_size_of(settings: Mapping[str, Any]) -> int:
    """:func:`observation_size` of the default scenario with these observation settings (a
    policy's, ``{field: value}`` of :data:`OBSERVATION_FIELDS`).

    Raises:
        ParameterError: a bad setting.
    """
    return observation_size(Scenario().replace(**dict(settings)))


def observation_settings(scenario: Scenario) -> dict[str, Any]:
    """The :data:`OBSERVATION_FIELDS` of a scenario, as ``{name: value}`` overrides."""
    sections = parameter_names()
    return {name: getattr(getattr(scenario, sections[name]), name) for name in OBSERVATION_FIELDS}
