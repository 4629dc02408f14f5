"""The NPC's terminal law (hgg.baselines.npc.corrector.terminal_newton): it nulls the
predicted cross-range at the pass on a hand-built state, and the NPC flies short episode
sets to metres at closest approach without a path-limit violation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hgg.baselines.npc import NPCConfig, NPCController
from hgg.baselines.npc import corrector as co
from hgg.baselines.npc import predictor as pr
from hgg.baselines.npc.config import EVERY_CYCLE, predictor_constants
from hgg.evaluation.chunk import run_chunk
from hgg.model.scenarios import get_scenario

D2R = math.pi / 180.0

# A state 73 s from the target on the Ideal flight (the first terminal cycle of the earlier
# reversal law): 34 km high, 2030 m/s, banked 50 deg to the right of a path whose held bank
# would pass the target 21 km to the side. R, theta, phi, V, gamma, psi, sigma, alpha.
STATE = np.array([6412431.567635456, 1.6718799526901211, 0.0009496816792686633,
                  2029.7259143457704, -0.05358281023279405, -0.005047055754351647,
                  0.8787111678569305, 0.18362720205604985])
TARGET = (1.6906440094551518, 0.0)
SIGN, SIGMA0, ALPHA_F = 1.0, 0.8787421599063, 0.07796245259816702


def _terminal_pc(cfg: NPCConfig) -> np.ndarray:
    """Predictor constants as the controller sets them for the terminal phase."""
    s = get_scenario("Ideal")
    pc = predictor_constants(s, cfg)
    pc[pr.Q_DT] = cfg.dt_terminal_s
    pc[pr.Q_PERIOD] = s.simulation.guidance_period_s
    pc[pr.Q_TO_PASS] = 1.0
    return pc


def _pass(pc: np.ndarray, sign: float, sigma0: float, alpha_f: float) -> tuple[float, float]:
    out = np.zeros(pr.NO)
    pr.predict_one(STATE, TARGET[0], TARGET[1], sign, sigma0, alpha_f, 1.0, 1.0, pc, out, True)
    assert out[pr.O_OK] == 1.0  # the prediction reaches the pass
    return out[pr.O_XR], out[pr.O_HX] - pc[pr.Q_HTARG]


def _solve(cfg: NPCConfig, pc: np.ndarray, cycles: int) -> tuple[np.ndarray, ...]:
    """``cycles`` calls of the terminal law from the same state (a guidance cycle's
    iteration, repeated as if the state had not moved)."""
    sign, sig0, af = np.array([SIGN]), np.array([SIGMA0]), np.array([ALPHA_F])
    res = np.zeros((1, 4))
    for _ in range(cycles):
        co.terminal_newton(STATE[None, :], np.array([TARGET]), sign, sig0, af, np.ones(1),
                           np.ones(1), np.ones(1, dtype=bool), pc, cfg.terminal_params(), res)
    return sign, sig0, af, res


def test_terminal_law_nulls_the_predicted_cross_range() -> None:
    """From 21 km of predicted cross-range the Newton law finds, within a few guidance
    cycles, a bank (here on the other side: a reversal) and alpha_f whose prediction passes
    the target within metres at the target altitude; one cycle already removes most of it.
    The earlier law, which can only reverse the held bank, is left kilometres off."""
    cfg = NPCConfig()
    pc = _terminal_pc(cfg)
    xr0, _h0 = _pass(pc, SIGN, SIGMA0, ALPHA_F)
    assert abs(xr0) > 10e3
    _s, _b, _a, res1 = _solve(cfg, pc, 1)
    assert abs(res1[0, 0]) < 0.5 * abs(xr0)
    sign, sig0, af, res = _solve(cfg, pc, 6)
    xr, h = _pass(pc, sign[0], sig0[0], af[0])  # the law's answer, predicted again
    assert (xr, h) == pytest.approx((res[0, 0], res[0, 1]))
    assert abs(xr) < 5.0 and abs(h) < 50.0, (xr, h)
    assert sign[0] == -SIGN and 0.0 < sig0[0] <= pc[pr.Q_SIGMAX]
    lo, hi = pc[pr.Q_AF_MIN], pc[pr.Q_AF_MAX]
    assert lo <= af[0] <= hi
    assert 1 <= res[0, 2] <= 3 + 3 * cfg.terminal_iters  # predictions of the last cycle
    reversed_xr = min(abs(_pass(pc, s, SIGMA0, ALPHA_F)[0]) for s in (SIGN, -SIGN))
    assert reversed_xr > 1e3


def test_terminal_law_setting_is_checked() -> None:
    with pytest.raises(ValueError, match="terminal_law"):
        NPCConfig(terminal_law="bogus")


def test_npc_flies_a_short_icv_set_to_metres() -> None:
    """Four ICV episodes (dispersed starts and targets): all succeed, no violation, the
    closest approach within 20 m (the reversal law's mean there is about 115 m)."""
    rows = run_chunk(NPCController(), "ICV", 0, 4)
    assert all(r["success"] and not r["violation"] for r in rows)
    closest = [r["miss_closest_m"] for r in rows]
    assert max(closest) < 20.0, closest


def test_newton_law_beats_the_reversal_law_on_ideal() -> None:
    """On Ideal the reversal law (reachable by config, with the every-cycle corrector it
    was flown with) misses by about 107 m at closest approach; the Newton law by under 5 m,
    with the altitude within 20 m."""
    old = NPCConfig(terminal_law="reversal", cycle_in_terminal=False, predict_to_pass=False,
                    dt_terminal_s=2.0, **EVERY_CYCLE)
    r_old = run_chunk(NPCController(old), "Ideal", 0, 1)[0]
    r_new = run_chunk(NPCController(), "Ideal", 0, 1)[0]
    assert r_old["miss_closest_m"] > 50.0
    assert r_new["success"] and not r_new["violation"]
    assert r_new["miss_closest_m"] < 5.0 and abs(r_new["alt_err_m"]) < 20.0
