"""Parameter sets and the scenario table (paper Tables 1-4 and 6, the LQR "-E" cases)."""

from __future__ import annotations

import dataclasses
import math

import gymnasium as gym
import numpy as np
import pytest

import hgg
from hgg.model.params import (
    Actuator,
    Earth,
    Mission,
    ParameterError,
    Randomisation,
    Reward,
    Scenario,
    Simulation,
    Vehicle,
    apply_overrides,
    parameter_names,
)
from hgg.model.scenarios import SCENARIOS, UnknownScenarioError, get_scenario

TABLE6 = ["Ideal", "ICV", "Optim", "Divert=1.0-480", "Divert=1.0-720", "PV=5", "PV=10", "Short",
          "SN=1", "MV/SV=10%", "Optim-noAF"]
E_ROWS = ["ICV-E", "Optim-E", "PV=5-E"]

TABLE1 = dict(
    range_m=8000e3, alt_init_m=(99.8e3, 100.2e3), speed_init_mps=(7430.0, 7470.0),
    lon_init_deg=(0.0, 50.0), lat_init_deg=(-30.0, 30.0), fpa_init_deg=(-0.55, -0.45),
    heading_err_init_deg=(-0.1, 0.1), target_lat_deg=(-30.0, 30.0),
)


def _pv(s: Scenario) -> tuple[float, float, float]:
    r = s.randomisation
    return r.lift_var, r.drag_var, r.density_var


def _assert_mission(s: Scenario, **expected):
    for k, v in expected.items():
        assert getattr(s.mission, k) == pytest.approx(v), k


# -- fixed tables --------------------------------------------------------------------------------
def test_table3_vehicle_and_actuator_defaults():
    v, a = Vehicle(), Actuator()
    assert (v.mass_kg, v.area_m2) == (1043.05, 3.9122)
    assert v.lift_coeffs == (-0.041065, 0.016292, 0.0002602)
    assert v.drag_coeffs == (0.080505, -0.03026, 0.86495)
    assert v.bank_limits_deg == (-150.0, 150.0)
    assert v.aoa_limits_deg == (0.0, 40.0)
    assert (v.aoa_hold_deg, v.aoa_hold_speed_mps) == (40.0, 4570.0)
    assert (a.bank_rate_max_deg_s, a.aoa_rate_max_deg_s, a.lag_s) == (10.0, 4.0, 1.0)
    assert a.noise_sd_deg_s == pytest.approx(0.05 * 4.0)
    assert (a.fail_prob, a.fail_bias) == (0.5, (-0.3, 0.0))


def test_earth_and_simulation_defaults():
    e, sim, m = Earth(), Simulation(), Mission()
    assert (e.radius_m, e.mu_m3_s2, e.rho0_kg_m3, e.scale_height_m) == (
        6378e3, 3.986004418e14, 1.225, 7018.00344)
    assert e.omega_rad_s == pytest.approx(7.2921e-5, rel=1e-3)
    assert (sim.dt_s, sim.fine_factor, sim.fine_radius_m, sim.guidance_period_s) == (
        1.0, 20, 10e3, 5.0)
    assert (sim.alt_floor_m, sim.heading_err_max_deg) == (10e3, 90.0)
    assert (sim.heating_max_w_m2, sim.dyn_pressure_max_pa) == (3.0e6, 5.0e4)
    assert sim.load_max_mps2 == pytest.approx(68.67)
    assert sim.heating_coeff == 1.65e-4
    assert (m.target_alt_m, m.target_speed_mps, m.vref_tau_m) == (25e3, 1500.0, 2000e3)
    _assert_mission(Scenario(), **TABLE1)


# -- Table 6 -------------------------------------------------------------------------------------
def test_every_table6_and_lqr_row_exists():
    for name in TABLE6 + E_ROWS:
        s = get_scenario(name)
        assert s.name == name
        assert s is SCENARIOS[name]
        assert s.simulation.enforce_constraints is True


def test_ideal():
    s = get_scenario("Ideal")
    assert _pv(s) == (0.0, 0.0, 0.0)
    assert (s.randomisation.mass_var, s.randomisation.area_var, s.randomisation.obs_noise) == (
        0.0, 0.0, 0.0)
    assert (s.actuator.fail_prob, s.actuator.noise_sd_deg_s) == (0.0, 0.0)
    assert s.randomisation.divert_deg == 0.0
    for f in ("alt_init_m", "speed_init_mps", "lon_init_deg", "lat_init_deg", "fpa_init_deg",
              "heading_err_init_deg", "target_lat_deg"):
        lo, hi = getattr(s.mission, f)
        assert lo == hi, f
    assert s.mission.range_m == 8000e3
    assert s.actuator.lag_s == 1.0


def test_icv():
    s = get_scenario("ICV")
    _assert_mission(s, **TABLE1)
    assert _pv(s) == (0.0, 0.0, 0.0)
    assert (s.actuator.fail_prob, s.actuator.noise_sd_deg_s) == (0.0, 0.0)


def _assert_optim_like(s: Scenario, pv: float = 0.03, fail: float = 0.5):
    _assert_mission(s, **{k: v for k, v in TABLE1.items() if k != "range_m"})
    assert _pv(s) == pytest.approx((pv, pv, pv))
    assert s.actuator.fail_prob == fail
    assert s.actuator.fail_bias == (-0.3, 0.0)
    assert s.actuator.noise_sd_deg_s == pytest.approx(0.2)
    assert s.actuator.lag_s == 1.0
    assert Vehicle() == s.vehicle


@pytest.mark.parametrize(
    "name, pv, fail, extra",
    [
        ("Optim", 0.03, 0.5, {}),
        ("Divert=1.0-480", 0.03, 0.5, {"divert_deg": 1.0, "divert_time_s": 480.0}),
        ("Divert=1.0-720", 0.03, 0.5, {"divert_deg": 1.0, "divert_time_s": 720.0}),
        ("PV=5", 0.05, 0.5, {}),
        ("PV=10", 0.10, 0.5, {}),
        ("SN=1", 0.03, 0.5, {"obs_noise": 0.01}),
        ("MV/SV=10%", 0.03, 0.5, {"mass_var": 0.10, "area_var": 0.10}),
        ("Optim-noAF", 0.03, 0.0, {}),
        ("Short", 0.03, 0.5, {}),
    ],
)
def test_optim_family(name, pv, fail, extra):
    s = get_scenario(name)
    _assert_optim_like(s, pv, fail)
    base = dict(mass_var=0.0, area_var=0.0, obs_noise=0.0, divert_deg=0.0)
    base.update(extra)
    for k, v in base.items():
        assert getattr(s.randomisation, k) == pytest.approx(v), k
    assert s.mission.range_m == (6500e3 if name == "Short" else 8000e3)


@pytest.mark.parametrize("name", E_ROWS)
def test_lqr_easy_rows(name):
    base = get_scenario(name[:-2])
    s = get_scenario(name)
    assert s.mission.alt_init_m[0] == s.mission.alt_init_m[1] == 100e3
    assert s.mission.speed_init_mps[0] == s.mission.speed_init_mps[1] == 7450.0
    assert s.actuator.fail_prob == 0.0
    assert s.actuator.lag_s == 0.0
    # everything else as the base row
    assert s.randomisation == base.randomisation
    assert s.vehicle == base.vehicle
    for f in ("lon_init_deg", "lat_init_deg", "fpa_init_deg", "heading_err_init_deg",
              "target_lat_deg", "range_m"):
        assert getattr(s.mission, f) == getattr(base.mission, f)
    assert s.actuator.noise_sd_deg_s == base.actuator.noise_sd_deg_s


def test_scenarios_are_frozen():
    s = get_scenario("Optim")
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.name = "x"  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.actuator.lag_s = 2.0  # type: ignore[misc]


# -- overrides ----------------------------------------------------------------------------------
def test_override_plain_and_dotted_names():
    a = get_scenario("Optim", {"lag_s": 2.0, "lift_var": 0.07, "drag_var": 0.07})
    b = get_scenario("Optim", {"actuator.lag_s": 2.0, "randomisation.lift_var": 0.07,
                               "randomisation.drag_var": 0.07})
    assert a == b
    assert a.actuator.lag_s == 2.0
    assert _pv(a) == (0.07, 0.07, 0.03)
    # the named scenario is untouched
    assert get_scenario("Optim").actuator.lag_s == 1.0
    assert get_scenario("Optim").randomisation.lift_var == 0.03
    assert a.name == "Optim"
    assert get_scenario("Optim", {"name": "mine"}).name == "mine"


def test_override_ranges_and_types():
    s = get_scenario("Optim", {"alt_init_m": 100e3, "lat_init_deg": [-10, 10],
                               "fine_factor": 10, "mass_kg": 1000})
    assert s.mission.alt_init_m == (100e3, 100e3)
    assert s.mission.lat_init_deg == (-10.0, 10.0)
    assert s.simulation.fine_factor == 10
    assert s.vehicle.mass_kg == 1000.0 and isinstance(s.vehicle.mass_kg, float)
    assert Scenario().replace(enforce_constraints=False).simulation.enforce_constraints is False


def test_override_reaches_the_env():
    env = gym.make(hgg.ENV_ID, scenario="PV=5", overrides={"lag_s": 2.0, "lift_var": 0.07})
    s = env.unwrapped.scenario
    assert (s.actuator.lag_s, s.randomisation.lift_var, s.randomisation.drag_var) == (
        2.0, 0.07, 0.05)
    env.close()


def test_parameter_names_are_unique_and_complete():
    names = parameter_names()
    for section, cls in [("earth", Earth), ("vehicle", Vehicle), ("actuator", Actuator),
                         ("mission", Mission), ("randomisation", Randomisation),
                         ("simulation", Simulation), ("reward", Reward)]:
        for f in dataclasses.fields(cls):
            assert names[f.name] == section


# -- errors ------------------------------------------------------------------------------------------
@pytest.mark.parametrize(("name", "value"), [("speed_sigma_mps", 0.0), ("speed_bonus", -1.0),
                                             ("ctrl_weight", 0.1), ("bonus_miss_m", -5.0),
                                             ("miss_bonus", -2.0), ("miss_sigma_m", 0.0),
                                             ("alt_bonus", -1.0), ("alt_sigma_m", -3.0)])
def test_bad_reward_settings_are_named(name, value):
    with pytest.raises(ParameterError, match=f"Reward.{name}"):
        apply_overrides(Scenario(), {name: value})


def test_default_reward_is_the_papers_eq_20():
    r = Scenario().reward
    assert (r.ctrl_weight, r.bonus, r.bonus_miss_m, r.bonus_alt_m, r.speed_bonus, r.miss_bonus,
            r.alt_bonus) == (-0.1, 20.0, 1000.0, 1000.0, 0.0, 0.0, 0.0)
    assert isinstance(get_scenario("Optim").reward, Reward)


def test_unknown_scenario_lists_valid_names():
    with pytest.raises(UnknownScenarioError) as exc:
        get_scenario("Optimal")
    msg = str(exc.value)
    assert "Optimal" in msg
    for name in TABLE6 + E_ROWS:
        assert name in msg
    assert isinstance(exc.value, ParameterError) and isinstance(exc.value, KeyError)


def test_unknown_scenario_through_gym_make():
    with pytest.raises(UnknownScenarioError, match="valid scenarios"):
        gym.make(hgg.ENV_ID, scenario="nope")


@pytest.mark.parametrize("key", ["lagg_s", "actuator.mass_kg", "engine.lag_s", "vehicle."])
def test_unknown_parameter_lists_valid_names(key):
    with pytest.raises(ParameterError) as exc:
        get_scenario("Optim", {key: 1.0})
    msg = str(exc.value)
    assert repr(key) in msg
    for name in ("lag_s", "drag_var", "mass_kg", "range_m", "enforce_constraints"):
        assert name in msg


def test_unknown_parameter_through_env():
    with pytest.raises(ParameterError, match="valid names"):
        hgg.envs.GlideEnv("Optim", {"liftvar": 0.1})


@pytest.mark.parametrize(
    "overrides",
    [
        {"lag_s": "fast"},
        {"lag_s": None},
        {"lag_s": True},
        {"fine_factor": 2.5},
        {"enforce_constraints": 1},
        {"alt_init_m": (1.0, 2.0, 3.0)},
        {"alt_init_m": ("a", "b")},
        {"lift_coeffs": (1.0, 2.0)},
    ],
)
def test_wrong_types_refused(overrides):
    with pytest.raises(ParameterError):
        get_scenario("Optim", overrides)


def test_overrides_must_be_a_mapping():
    with pytest.raises(ParameterError):
        apply_overrides(Scenario(), [("lag_s", 2.0)])  # type: ignore[arg-type]


@pytest.mark.parametrize(
    "overrides, field",
    [
        ({"mass_kg": -1.0}, "mass_kg"),
        ({"mass_kg": 0.0}, "mass_kg"),
        ({"mass_kg": math.nan}, "mass_kg"),
        ({"area_m2": -3.0}, "area_m2"),
        ({"fail_prob": 2.0}, "fail_prob"),
        ({"fail_prob": -0.1}, "fail_prob"),
        ({"fail_bias": (0.1, -0.1)}, "fail_bias"),
        ({"lag_s": -1.0}, "lag_s"),
        ({"noise_sd_deg_s": -0.2}, "noise_sd_deg_s"),
        ({"lift_var": 1.5}, "lift_var"),
        ({"density_var": -0.01}, "density_var"),
        ({"obs_noise": 1.0}, "obs_noise"),
        ({"divert_deg": -1.0}, "divert_deg"),
        ({"range_m": 0.0}, "range_m"),
        ({"alt_init_m": (100e3, 99e3)}, "alt_init_m"),
        ({"lat_init_deg": (-95.0, 0.0)}, "lat_init_deg"),
        ({"max_time_s": math.inf}, "max_time_s"),
        ({"guidance_period_s": 2.5}, "guidance_period_s"),
        ({"dt_s": 0.0}, "dt_s"),
        ({"aoa_hold_deg": 45.0}, "aoa_hold_deg"),
        ({"radius_m": -1.0}, "radius_m"),
    ],
)
def test_invalid_values_refused(overrides, field):
    with pytest.raises(ParameterError, match=field):
        get_scenario("Optim", overrides)


def test_invalid_values_refused_at_construction():
    with pytest.raises(ParameterError, match="mass_kg"):
        Vehicle(mass_kg=-1043.05)
    with pytest.raises(ParameterError, match="fail_prob"):
        Actuator(fail_prob=2.0)
    with pytest.raises(ParameterError, match="vehicle"):
        Scenario(vehicle=Actuator())  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="mass_kg"):
        hgg.envs.GlideEnv("Optim", {"mass_kg": -5.0})
    with pytest.raises(ParameterError, match="fail_prob"):
        gym.make(hgg.ENV_ID, scenario="Optim", overrides={"fail_prob": 2.0})


@pytest.mark.parametrize("field", ["mass_kg", "area_m2"])
def test_infinite_vehicle_values_refused(field):
    # params._finite's docstring promises to refuse infinite numbers; a glider of infinite
    # mass or area cannot be simulated (D/m = nan, inf) either
    with pytest.raises(ParameterError, match=field):
        Vehicle(**{field: math.inf})


# -- range spread (the wide-range training scenario) ------------------------------------------
def _initial_range(ep, s) -> float:
    from hgg.core.geometry import haversine

    x = ep.state0
    return float(haversine(x[1], x[2], ep.target_lon, ep.target_lat, s.earth.radius_m))


def test_fixed_range_spread_flies_the_shifted_range_with_the_same_draws():
    from hgg.model.randomisation import sample_episode

    short = get_scenario("Short")
    shifted = get_scenario("Optim", {"range_spread_m": (-1500.0e3, -1500.0e3)})
    for seed in range(5):
        a = sample_episode(np.random.default_rng(seed), short)
        b = sample_episode(np.random.default_rng(seed), shifted)
        assert a.state0 == b.state0 and a.target_lon == b.target_lon


def test_wide_range_training_scenario_spans_6000_to_9500_km():
    from hgg.model.randomisation import sample_episode

    s = get_scenario("Train-Range6000-9500")
    d = [_initial_range(sample_episode(np.random.default_rng(i), s), s) for i in range(300)]
    assert 6000.0e3 - 1.0 <= min(d) < 6200.0e3 and 9300.0e3 < max(d) <= 9500.0e3 + 1.0
    with pytest.raises(ParameterError, match="shortest range"):
        get_scenario("Optim", {"range_spread_m": (-8000.0e3, 0.0)})


# -- one public home for the parameter classes ---------------------------------------------------
OLD_PUBLIC_NAMES = (
    "Earth", "Vehicle", "Actuator", "Mission", "Randomisation", "Simulation", "Reward",
    "Scenario", "ParameterError", "apply_overrides", "parameter_names", "observation_settings",
    "observation_size", "observation_size_of", "OBSERVATION_FIELDS", "VELOCITY_ERROR_FRAMES",
)


def test_params_keeps_its_public_names_and_module():
    """The sections are defined in params_flight / params_episode, but hgg.model.params (and
    the old path hgg.params) still hands out every name, and each class says it lives there:
    configs, pickles and error types name that path."""
    import importlib

    from hgg.model import params

    old = importlib.import_module("hgg.params")
    for name in OLD_PUBLIC_NAMES:
        assert name in params.__all__
        assert getattr(old, name) is getattr(params, name)
    for cls in (Earth, Vehicle, Actuator, Mission, Randomisation, Simulation, Reward, Scenario,
                ParameterError):
        assert cls.__module__ == "hgg.model.params"
        assert getattr(params, cls.__qualname__) is cls


def test_scenario_pickle_names_only_the_public_module():
    import pickle

    s = get_scenario("MV/SV=10%")
    blob = pickle.dumps(s)
    assert b"params_flight" not in blob and b"params_episode" not in blob
    back = pickle.loads(blob)
    assert back == s and type(back.simulation) is Simulation
    err = pickle.loads(pickle.dumps(ParameterError("bad field")))
    assert isinstance(err, ParameterError) and str(err) == "bad field"


def test_path_limits_are_one_fact():
    """Eq. 8's limits are defined once and are Simulation's defaults, in SI units."""
    from hgg.model.params import DYN_PRESSURE_MAX_PA, HEATING_MAX_W_M2, LOAD_MAX_MPS2

    assert (HEATING_MAX_W_M2, DYN_PRESSURE_MAX_PA) == (3.0e6, 5.0e4)
    assert LOAD_MAX_MPS2 == 7 * 9.81
    sim = Simulation()
    assert (sim.heating_max_w_m2, sim.dyn_pressure_max_pa, sim.load_max_mps2) == (
        HEATING_MAX_W_M2, DYN_PRESSURE_MAX_PA, LOAD_MAX_MPS2)


def test_observation_size_is_the_kernel_layout():
    from hgg.model import kernel_layout
    from hgg.model.params import observation_size

    assert observation_size(Scenario()) == kernel_layout.NOBS == 9
    rot = Scenario().replace(rotation_inputs=True)
    assert observation_size(rot) == kernel_layout.NOBS + kernel_layout.NROT == 12
