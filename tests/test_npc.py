"""The numerical predictor-corrector guidance (hgg.baselines.npc): predictor fidelity, corrector
convergence, lateral corridor, filters, refusals and the ``--controller npc`` registration."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hgg.baselines.npc import NPCConfig, NPCController, NPCRefusedError, make_npc_controller
from hgg.baselines.npc import corrector as co
from hgg.baselines.npc import predictor as pr
from hgg.baselines.npc.config import predictor_constants
from hgg.baselines.npc.filters import sensed_ratios
from hgg.common.errors import ModelRefusedError
from hgg.core.geometry import haversine
from hgg.envs.vec import GlideVecEnv
from hgg.evaluation.chunk import run_chunk
from hgg.evaluation.factory import check_controller_choice
from hgg.model import kernel as kn
from hgg.model.randomisation import nominal_episode, sample_initial_conditions
from hgg.model.scenarios import get_scenario

D2R = math.pi / 180.0


def _nav(ep) -> np.ndarray:  # type: ignore[no-untyped-def]
    """Predictor-order state (R, theta, phi, V, gamma, psi, sigma, alpha) of an episode start."""
    R, th, ph, V, ga, ps, al, sg = ep.state0
    return np.array([R, th, ph, V, ga, ps, sg, al])


def _flight(scenario: str, episode: int = 0, **cfg) -> tuple[NPCController, dict]:  # type: ignore[no-untyped-def]
    ctrl = NPCController(NPCConfig(**cfg))
    ctrl.record = True
    row = run_chunk(ctrl, scenario, episode, 1)[0]
    return ctrl, row


def test_first_prediction_matches_the_range_flown_on_ideal() -> None:
    """On Ideal (nominal model) the downrange the first cycle predicts to the target energy
    matches the downrange flown, to 1 km.

    Start and target lie on the equator, so the flown downrange is the initial range plus
    the east offset of the final ground point from the target (``miss_east_m``); the
    predicted one is the initial range minus the first prediction's signed range to go.
    """
    ctrl, row = _flight("Ideal", filters=False)
    s = get_scenario("Ideal")
    d0 = s.mission.range_m
    predicted = d0 - ctrl.history[0]["pred"][pr.O_S]
    flown = d0 + row["miss_east_m"]
    assert row["end_reason"] == "heading_error"
    assert abs(predicted - flown) < 1000.0, (predicted - d0, flown - d0)
    assert ctrl.history[0]["pred"][pr.O_OK] == 1.0


def test_prediction_reproduces_the_flown_trajectory() -> None:
    """The first cycle's plan flown open loop (corrector frozen) follows the prediction:
    the kernel's flight and the predictor's agree at 100 to 600 s within 150 m of altitude,
    1.5 m/s of speed and 1 km of ground position."""
    ctrl = NPCController(NPCConfig(filters=False, correct_alpha=False))
    ctrl.record = True
    ctrl.freeze = True
    run_chunk(ctrl, "Ideal", 0, 1)
    h0 = ctrl.history[0]
    pc = predictor_constants(get_scenario("Ideal"), ctrl.cfg)
    out = np.zeros(pr.NO)
    for t in (100.0, 300.0, 600.0):
        pc[pr.Q_TMAX] = t  # stop the prediction at time t
        pr.predict_one(h0["x"], h0["target"][0], h0["target"][1], h0["sign"], h0["sigma0"],
                       h0["alpha_f"], 1.0, 1.0, pc, out)
        x = next(h["x"] for h in ctrl.history if abs(h["t"] - t) < 1e-6)
        assert abs(out[pr.O_H] - (x[0] - pc[pr.Q_RE])) < 150.0
        assert abs(out[pr.O_V] - x[3]) < 1.5
        assert haversine(out[pr.O_LON], out[pr.O_LAT], x[1], x[2], pc[pr.Q_RE]) < 1000.0


def _icv_states(n: int) -> list:  # type: ignore[type-arg]
    """Initial states and targets of ICV episodes (Table 1 ranges: start anywhere in
    lon 0-50 deg, lat +-30 deg, target lat +-30 deg), drawn as the env draws them."""
    s = get_scenario("ICV")
    rng = np.random.default_rng(7)
    out = []
    for _ in range(n):
        ep = sample_initial_conditions(rng, s, nominal_episode(s))
        out.append((_nav(ep), ep.target_lon, ep.target_lat))
    return out


@pytest.mark.parametrize("case", range(10))
def test_corrector_converges_off_nominal(case: int) -> None:
    """From off-nominal initial states (six ICV draws; then the nominal start 1 km high or
    low, 40 m/s fast, and 0.1 deg steep with 1 deg of heading error: beyond Table 1) the
    corrector finds the bank that ends on the target, from a cold start (grid scan) and
    warm-started (secant)."""
    s = get_scenario("Ideal")
    cfg = NPCConfig()
    pc = predictor_constants(s, cfg)
    if case < 6:
        x, tlon, tlat = _icv_states(6)[case]
    else:
        ep = nominal_episode(s)
        x, tlon, tlat = _nav(ep), ep.target_lon, ep.target_lat
        dh, dv, dfpa, dpsi = [(1000.0, 0, 0, 0), (-1000.0, 0, 0, 0), (0, 40.0, 0, 0),
                              (0, 0, -0.1, 1.0)][case - 6]
        x[0] += dh
        x[3] += dv
        x[4] += dfpa * D2R
        x[5] += dpsi * D2R
    out = np.zeros(pr.NO)
    af = cfg.alpha_f_init_deg * D2R
    sig, res, n = co.solve_sigma(x, tlon, tlat, 1.0, -1.0, af, 1.0, 1.0, pc, out)
    # The corrector stops at tol_m (200 m) when it can; 8000 km out, the residual steps by a
    # few hundred metres where the predicted number of bank reversals changes, so the
    # bound here is 1 km (1.3e-4 of the range; re-solved every 5 s as the range shrinks).
    assert out[pr.O_OK] == 1.0
    assert abs(res) < 1000.0, f"residual {res:.0f} m after {n} predictions"
    assert 0.0 <= sig <= pc[pr.Q_SIGMAX]
    sig2, res2, n2 = co.solve_sigma(x, tlon, tlat, 1.0, sig + 0.03, af, 1.0, 1.0, pc, out)
    assert abs(res2) < 1000.0, f"warm start: residual {res2:.0f} m after {n2} predictions"


def test_reversals_keep_the_heading_error_in_the_corridor() -> None:
    """Before the terminal phase the heading error stays within the corridor, and the bank
    does reverse. The logic acts every 5 s and a reversal takes up to 10 s at 10 deg/s, so
    the heading may overshoot the corridor by what it turns in that time (up to about
    0.15 deg/s late in the flight): 2.5 deg is allowed, the time-average must stay inside."""
    ctrl, row = _flight("ICV", 3)
    assert row["success"]
    h = [r for r in ctrl.history if r["pred"][pr.O_T] >= ctrl.cfg.terminal_time_s]
    assert len(h) > 100
    excess = [abs(r["psi_err"]) - r["corridor"] for r in h]
    assert max(excess) < 2.5 * D2R, f"heading error {max(excess) / D2R:.2f} deg past the corridor"
    assert np.mean(excess) < 0.0
    signs = np.array([r["sign"] for r in h])
    assert np.count_nonzero(np.diff(signs)) >= 2
    # the corridor narrows with speed
    cor = np.array([r["corridor"] for r in h])
    v = np.array([r["x"][3] for r in h])
    assert cor[np.argmin(v)] < cor[np.argmax(v)]


def test_filters_converge_to_the_true_ratios() -> None:
    """On a PV=10 episode the estimates settle on (lift, drag) scale x density scale."""
    ctrl, row = _flight("PV=10", 5)
    true_l = row["lift_scale"] * row["density_scale"]
    true_d = row["drag_scale"] * row["density_scale"]
    assert abs(true_l - 1.0) > 0.04 and abs(true_d - 1.0) > 0.04  # a perturbed episode
    late = [r for r in ctrl.history if 600.0 <= r["t"] <= 1200.0]
    kl = np.median([r["kL"] for r in late])
    kd = np.median([r["kD"] for r in late])
    assert abs(kl - true_l) < 0.01, (kl, true_l)
    assert abs(kd - true_d) < 0.01, (kd, true_d)


def test_sensed_ratios_read_a_known_perturbation() -> None:
    """One 5 s period of the kernel with known lift and drag scales is measured back."""
    s = get_scenario("Ideal")
    pc = predictor_constants(s, NPCConfig())
    c = kn.scenario_constants(s)
    ep = nominal_episode(s)
    x = np.zeros(kn.NX)
    x[:8] = ep.state0
    x[kn.S_R] = c[kn.C_RE] + 60.0e3
    x[kn.S_SIGMA] = 50.0 * D2R
    p = np.zeros(kn.NP)
    p[kn.P_MASS], p[kn.P_AREA] = ep.mass_kg, ep.area_m2
    p[kn.P_CL_SCALE], p[kn.P_CD_SCALE], p[kn.P_RHO_SCALE] = 1.05, 0.93, 1.0
    x1 = kn.propagate(x, p, c, 1.0, 5)
    order = [kn.S_R, kn.S_THETA, kn.S_PHI, kn.S_V, kn.S_GAMMA, kn.S_PSI, kn.S_SIGMA, kn.S_ALPHA]
    kd, kl, ok_d, ok_l = sensed_ratios(x[order], x1[order], 5.0, 0.3, 0.2, pc)
    assert ok_d and ok_l
    # the trapezoidal average over the period leaves a bias of a few 1e-3
    assert abs(kd - 0.93) < 0.01 and abs(kl - 1.05) < 0.01


def test_refuses_a_scenario_it_cannot_fly() -> None:
    """A target with more energy than the start is refused with a message saying so."""
    s = get_scenario("Ideal", {"target_speed_mps": 8000.0})
    env = GlideVecEnv(1, s, seed=0)
    obs = env.reset()
    ctrl = NPCController()
    ctrl.reset(1)
    with pytest.raises(NPCRefusedError, match="energy"):
        ctrl.act(obs, env, np.ones(1, dtype=bool))
    assert issubclass(NPCRefusedError, ModelRefusedError)  # the CLI reports it as a refusal


def test_registered_as_controller_kind() -> None:
    spec = check_controller_choice("npc", None)
    assert isinstance(spec.build(), NPCController)
    assert not make_npc_controller("no-filters").cfg.filters
    assert not make_npc_controller("no-nav-filter").nav_filter and make_npc_controller().nav_filter
    with pytest.raises(ModelRefusedError, match="NPC"):
        check_controller_choice("npc", "models/ppo_lstm_optim")
    with pytest.raises(ValueError, match="variant"):
        make_npc_controller("bogus")


def test_ideal_flight_hits_the_target() -> None:
    """Closed loop on Ideal: success with no violation, near the target speed."""
    _ctrl, row = _flight("Ideal")
    assert row["success"] and not row["violation"]
    assert abs(row["speed_err_mps"]) < 100.0
