"""The named test scenarios of the paper's Table 6, and the LQR benchmark's "-E" variants.

Each scenario is a frozen :class:`~hgg.model.params.Scenario`. ``get_scenario("Optim")`` returns the
training conditions; ``get_scenario("PV=5", overrides={"lag_s": 2.0})`` one with a change.

=============== ==========================================================================
Name            Conditions
=============== ==========================================================================
Ideal           nominal model, no failure or noise, fixed initial state (lon 25, lat 0,
                target lat 0, 100 km, 7450 m/s, fpa -0.5 deg, no heading error)
ICV             Ideal, but the initial state varies as in Table 1
Optim           ICV plus 3 % lift/drag/density variation, actuator failure and noise
                (the training conditions)
Divert=1.0-480  Optim, target shifted by U(-1, 1) deg in lon and lat at t = 480 s
Divert=1.0-720  the same at t = 720 s
PV=5, PV=10     Optim with 5 % or 10 % lift/drag/density variation
Short           Optim with an initial range of 6500 km
SN=1            Optim with 1 % sensor scale-factor noise
MV/SV=10%       Optim with mass and reference area varied by +-10 %
Optim-noAF      Optim without actuator failure
Ideal-E         Ideal without actuator lag (the LQR's "Ideal" row)
ICV-E           ICV without initial altitude/speed variation, failure or lag
Optim-E         Optim likewise
PV=5-E          PV=5 likewise
SN=1-E          SN=1 likewise
=============== ==========================================================================

Validation conditions (:data:`VALIDATION_SCENARIOS`) are hgg's own, for choosing checkpoints
and recipes without looking at Table 6: each moves the "Optim" conditions along one axis that
Table 7 tests, to a value no Table 6 row uses. They are flown on their own seeds
(:data:`VALIDATION_SEED`, below the evaluation seeds of ``hgg eval``).

=================== ======================================================================
Val-Range7000       Optim with an initial range of 7000 km (Short tests 6500 km)
Val-PV7             Optim with 7 % lift/drag/density variation (PV=5 and PV=10 test 5, 10)
Val-Divert0.7-600   Optim, target shifted by U(-0.7, 0.7) deg at t = 600 s (tests: 1.0 deg
                    at 480 s and 720 s)
Val-Range6750       Optim with an initial range of 6750 km: added after the first study,
                    in which 7000 km stayed near 100 % while Short (6500 km) fell to 78-99 %
Val-Range6750-PV7   Val-Range6750 with Val-PV7's 7 % lift/drag/density variation: added in
                    round 26, when the four above no longer told the leading recipes apart
                    (docs/rounds/round26.md); studies before it have no rows of it
=================== ======================================================================

Beyond the paper's protocol, one training scenario (no test, no validation condition):

==================== =====================================================================
Train-Range6000-9500 Optim with the initial range drawn per episode from 6000-9500 km
==================== =====================================================================

Beyond the paper: routes (:data:`ROUTE_SCENARIOS`, test rows; docs/routes.md), each on Optim's
conditions. Offsets are fractions of the initial range, on a side drawn per episode.

=================== ======================================================================
Lateral-10%         one waypoint at mid-route, 10 % of the range off the great circle
Lateral-25%         the same at 25 % (about 2000 km on 8000 km)
Lateral-S           two waypoints, at 1/3 and 2/3 of the way, 15 % off on opposite sides
NFZ-1               one no-fly zone of radius 200-400 km, centre within 150 km of the great
                    circle, between 30 % and 70 % of the way; the planner routes around it
NFZ-2               two such zones, one in each half of that window
Global              start anywhere within +-70 deg latitude, target at a random bearing,
                    range 6000-9500 km (great circles within 10 deg of a pole redrawn)
Val-Lateral-18%     validation: one waypoint at 40 % of the way, 18 % off
Val-Lateral-2same   validation: waypoints at 30 % and 70 %, 12 % off on the same side
Val-NFZ             validation: two zones of 150-350 km, within 100 km, 35-65 % of the way
Val-Global          validation: +-65 deg, 6200-9000 km
Train-Routes        training: the Global envelope and, per episode, a great circle (1/5),
                    0-3 lateral waypoints at 1/3, 1/2, 2/3 of up to 28 % each (2/5), or 0-2
                    zones (2/5)
Val-Lateral-6%      validation: one waypoint at 45 % of the way, 6 % off (within the
                    reachable 9.7 %; added after the reachability study)
Train-Routes-8%     training: Train-Routes with lateral offsets of up to 8 %
=================== ======================================================================
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from hgg.model.params import (
    Actuator,
    Mission,
    ParameterError,
    Randomisation,
    Scenario,
    apply_overrides,
    observation_settings,
)

__all__ = [
    "LQR_SCENARIOS",
    "ROUTE_SCENARIOS",
    "ROUTE_VALIDATION_SCENARIOS",
    "SCENARIOS",
    "TEST_SCENARIOS",
    "VALIDATION_SCENARIOS",
    "VALIDATION_SEED",
    "UnknownScenarioError",
    "get_scenario",
    "scenario_for",
]


class UnknownScenarioError(ParameterError, KeyError):
    """The scenario name is not one of :data:`SCENARIOS`."""

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0])


_IDEAL_MISSION = Mission(
    alt_init_m=(100.0e3, 100.0e3),
    speed_init_mps=(7450.0, 7450.0),
    lon_init_deg=(25.0, 25.0),
    lat_init_deg=(0.0, 0.0),
    fpa_init_deg=(-0.5, -0.5),
    heading_err_init_deg=(0.0, 0.0),
    target_lat_deg=(0.0, 0.0),
)
_QUIET = Actuator(noise_sd_deg_s=0.0, fail_prob=0.0)
_PV3 = Randomisation(lift_var=0.03, drag_var=0.03, density_var=0.03)


def _pv(pct: float) -> Randomisation:
    v = pct / 100.0
    return Randomisation(lift_var=v, drag_var=v, density_var=v)


def _easy(s: Scenario, name: str) -> Scenario:
    """The LQR benchmark's "-E" variant: no initial altitude/speed spread, failure or lag."""
    return apply_overrides(
        s,
        {
            "name": name,
            "alt_init_m": 100.0e3,
            "speed_init_mps": 7450.0,
            "fail_prob": 0.0,
            "lag_s": 0.0,
        },
    )


def _build() -> dict[str, Scenario]:
    ideal = Scenario(name="Ideal", mission=_IDEAL_MISSION, actuator=_QUIET)
    icv = Scenario(name="ICV", actuator=_QUIET)
    optim = Scenario(name="Optim", randomisation=_PV3)
    out = {
        "Ideal": ideal,
        "ICV": icv,
        "Optim": optim,
        "Divert=1.0-480": apply_overrides(
            optim, {"name": "Divert=1.0-480", "divert_deg": 1.0, "divert_time_s": 480.0}
        ),
        "Divert=1.0-720": apply_overrides(
            optim, {"name": "Divert=1.0-720", "divert_deg": 1.0, "divert_time_s": 720.0}
        ),
        "PV=5": Scenario(name="PV=5", randomisation=_pv(5)),
        "PV=10": Scenario(name="PV=10", randomisation=_pv(10)),
        "Short": apply_overrides(optim, {"name": "Short", "range_m": 6500.0e3}),
        "SN=1": apply_overrides(optim, {"name": "SN=1", "obs_noise": 0.01}),
        "MV/SV=10%": apply_overrides(
            optim, {"name": "MV/SV=10%", "mass_var": 0.10, "area_var": 0.10}
        ),
        "Optim-noAF": apply_overrides(optim, {"name": "Optim-noAF", "fail_prob": 0.0}),
    }
    out["Ideal-E"] = apply_overrides(ideal, {"name": "Ideal-E", "lag_s": 0.0})
    for base in ("ICV", "Optim", "PV=5", "SN=1"):
        out[f"{base}-E"] = _easy(out[base], f"{base}-E")
    # Validation conditions last, so that the seed blocks of the scenarios above (indexed by
    # position, hgg.evaluation.episode_seed) do not move.
    out["Val-Range7000"] = apply_overrides(optim, {"name": "Val-Range7000", "range_m": 7000.0e3})
    out["Val-PV7"] = Scenario(name="Val-PV7", randomisation=_pv(7))
    out["Val-Divert0.7-600"] = apply_overrides(
        optim, {"name": "Val-Divert0.7-600", "divert_deg": 0.7, "divert_time_s": 600.0}
    )
    # Added later, and so last: its seed block is new and no earlier block moves.
    out["Val-Range6750"] = apply_overrides(optim, {"name": "Val-Range6750", "range_m": 6750.0e3})
    # A training scenario beyond the paper's protocol (for the wide-range policy; not a test).
    out["Train-Range6000-9500"] = apply_overrides(optim, {
        "name": "Train-Range6000-9500", "range_m": 7750.0e3,
        "range_spread_m": (-1750.0e3, 1750.0e3)})
    # Added in round 26, last again so that no earlier seed block moves: two of Optim's axes
    # moved at once, the range to 6750 km and the lift/drag/density spread to 7 %.
    out["Val-Range6750-PV7"] = apply_overrides(
        out["Val-PV7"], {"name": "Val-Range6750-PV7", "range_m": 6750.0e3})
    out.update(_routes(optim))
    return out


def _routes(optim: Scenario) -> dict[str, Scenario]:
    """Beyond the paper: the route scenarios (Sec. IV.A's waypoints, no-fly zones, the globe).

    Appended after every earlier scenario so that no earlier seed block moves. Each test row
    has a validation condition beside it that moves its route along another axis (offset,
    waypoint place, zone sizes and window, latitude band and range), on its own seeds.
    """
    glob = {"lon_init_deg": (-180.0, 180.0), "lat_init_deg": (-70.0, 70.0),
            "target_by_bearing": True, "target_bearing_deg": (0.0, 360.0),
            "range_m": 7750.0e3, "range_spread_m": (-1750.0e3, 1750.0e3)}
    specs: dict[str, dict[str, Any]] = {
        # test rows
        "Lateral-10%": {"lateral_at": (0.5,), "lateral_offset": (0.10, 0.10)},
        "Lateral-25%": {"lateral_at": (0.5,), "lateral_offset": (0.25, 0.25)},
        "Lateral-S": {"lateral_at": (1.0 / 3.0, 2.0 / 3.0), "lateral_offset": (0.15, 0.15),
                      "lateral_sides": "alternate"},
        "NFZ-1": {"zone_count": 1},
        "NFZ-2": {"zone_count": 2},
        "Global": glob,
        # validation conditions
        "Val-Lateral-18%": {"lateral_at": (0.4,), "lateral_offset": (0.18, 0.18)},
        "Val-Lateral-2same": {"lateral_at": (0.3, 0.7), "lateral_offset": (0.12, 0.12)},
        "Val-NFZ": {"zone_count": 2, "zone_radius_m": (150.0e3, 350.0e3),
                    "zone_at": (0.35, 0.65), "zone_offset_m": (0.0, 100.0e3)},
        "Val-Global": glob | {"lat_init_deg": (-65.0, 65.0), "range_m": 7600.0e3,
                              "range_spread_m": (-1400.0e3, 1400.0e3)},
        # the training distribution of the route policy: the globe, and per episode a great
        # circle, up to three lateral waypoints or up to two zones
        "Train-Routes": glob | {"lateral_at": (1.0 / 3.0, 0.5, 2.0 / 3.0),
                                "lateral_offset": (0.0, 0.28), "lateral_sides": "independent",
                                "drop_prob": 0.5, "zone_count": 2,
                                "kind_weights": (1.0, 2.0, 2.0)},
        # Added once the reachability study (docs/routes.md) showed that from the route's own
        # start no flight passes a mid-route waypoint more than 9.7 % of the range off: a
        # validation condition inside that bound, and Train-Routes with its lateral offsets
        # kept within it (its 28 % draws were mostly unflyable, so they taught nothing)
        "Val-Lateral-6%": {"lateral_at": (0.45,), "lateral_offset": (0.06, 0.06)},
        "Train-Routes-8%": glob | {"lateral_at": (1.0 / 3.0, 0.5, 2.0 / 3.0),
                                   "lateral_offset": (0.0, 0.08), "lateral_sides": "independent",
                                   "drop_prob": 0.5, "zone_count": 2,
                                   "kind_weights": (1.0, 2.0, 2.0)},
    }
    return {name: apply_overrides(optim, {"name": name} | spec) for name, spec in specs.items()}


SCENARIOS: dict[str, Scenario] = _build()
"""Every named scenario, by name."""

TEST_SCENARIOS: tuple[str, ...] = (
    "Ideal",
    "ICV",
    "Optim",
    "Divert=1.0-480",
    "Divert=1.0-720",
    "PV=5",
    "PV=10",
    "Short",
    "SN=1",
    "MV/SV=10%",
)
"""The rows of the paper's Table 7, in its order."""

LQR_SCENARIOS: tuple[str, ...] = ("Ideal-E", "ICV-E", "Optim-E", "PV=5-E", "SN=1-E")
"""The rows of the paper's Table 10 (plus SN=1-E, which the paper left out)."""

VALIDATION_SCENARIOS: tuple[str, ...] = (
    "Val-Range7000", "Val-PV7", "Val-Divert0.7-600", "Val-Range6750", "Val-Range6750-PV7",
)
"""hgg's own validation conditions (none is a Table 6 row), for checkpoint and recipe choice."""

ROUTE_SCENARIOS: tuple[str, ...] = (
    "Lateral-10%", "Lateral-25%", "Lateral-S", "NFZ-1", "NFZ-2", "Global",
)
"""Beyond the paper: the test rows of routes, no-fly zones and the globe (:func:`_routes`)."""

ROUTE_VALIDATION_SCENARIOS: tuple[str, ...] = (
    "Val-Lateral-18%", "Val-Lateral-2same", "Val-NFZ", "Val-Global", "Val-Lateral-6%",
)
"""hgg's validation conditions for route policies (none is a route test row). The first two
lie beyond what the vehicle can fly through (docs/routes.md, reachability); checks choose by
the others."""

VALIDATION_SEED: int = 5_000_000
"""First env seed of validation episodes during training: above the training seeds (below
1,000,000), the checks' (1,000,000 and up) and the monitors' (2,000,000 and up), and below
every test seed (``hgg eval``: 10^9 and up; the 2000-episode policy test: 10,000,000 and up)."""


def get_scenario(
    name: str | Scenario = "Optim",
    overrides: Mapping[str, Any] | None = None,
    enforce_constraints: bool | None = None,
) -> Scenario:
    """Look up a named scenario and apply overrides.

    Args:
        name: a key of :data:`SCENARIOS`, or a :class:`Scenario` to use as is.
        overrides: field overrides, see :func:`hgg.model.params.apply_overrides`.
        enforce_constraints: if not None, replaces the scenario's
            ``simulation.enforce_constraints`` (the envs' argument of that name).

    Raises:
        UnknownScenarioError: ``name`` is not a known scenario (the message lists them).
        ParameterError: an override is invalid.
    """
    if isinstance(name, Scenario):
        base = name
    else:
        if name not in SCENARIOS:
            raise UnknownScenarioError(
                f"unknown scenario {name!r}; valid scenarios: {', '.join(SCENARIOS)}"
            )
        base = SCENARIOS[name]
    s = apply_overrides(base, overrides)
    if enforce_constraints is not None:
        s = s.replace(enforce_constraints=bool(enforce_constraints))
    return s


def scenario_for(controller: Any, name: str | Scenario = "Optim",
                 overrides: Mapping[str, Any] | None = None,
                 enforce_constraints: bool | None = None) -> Scenario:
    """:func:`get_scenario`, with the observation settings ``controller`` was trained with.

    A policy reads observations in the frame it learnt (``controller.observation``, e.g.
    ``{"velocity_error_frame": "track"}``); those fields are set in every scenario it flies,
    over the scenario's own values and over ``overrides``. Controllers without the attribute
    (the LQR, the predictor-corrector) fly the scenario as it is.
    """
    s = get_scenario(name, overrides, enforce_constraints)
    recorded = getattr(controller, "observation", None)
    if recorded is None:
        return s
    # a setting the policy does not record (it predates the setting) is the default
    wanted = observation_settings(Scenario()) | dict(recorded)
    if observation_settings(s) != wanted:
        s = apply_overrides(s, wanted)
    return s
