"""The NPC's navigation filter under sensor noise (hgg.baselines.npc.navigation)."""

from __future__ import annotations

import numpy as np

from hgg.baselines.npc import NPCConfig, NPCController
from hgg.baselines.npc import navigation as nv
from hgg.baselines.npc.config import predictor_constants
from hgg.core.geometry import haversine
from hgg.evaluation.chunk import run_chunk
from hgg.model.params import apply_overrides
from hgg.model.scenarios import get_scenario

S = get_scenario("Optim")
RE = S.earth.radius_m
HT = S.mission.target_alt_m
PC = predictor_constants(S, NPCConfig())
DT = 5.0


def _state(n: int, h: float, V: float) -> np.ndarray:
    """Level flight on the equator heading east: no gravity or Earth-rate term in dV/dt."""
    x = np.zeros((n, 8))
    x[:, 0] = RE + HT + h
    x[:, 3] = V
    x[:, 7] = 0.3
    return x


def _fly(f: nv.NavFilter, steps: int, truth, eps: float, rng: np.random.Generator,
         V: float = 1000.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Feed ``steps`` noisy measurements of truth(k) -> (d, h, V) arrays; kD = 0 (no drag
    in the speed model). Returns the last filtered (d, h, V)."""
    n = f.d.shape[0]
    tgt = np.zeros((n, 2))
    zero = np.zeros(n)
    out = (zero, zero, zero)
    for k in range(steps):
        d, h, v = truth(k)
        u = rng.uniform(-eps, eps, size=(3, n))
        x = _state(n, h, V)
        out = f.update(d * (1 + u[0]), h * (1 + u[1]), v * (1 + u[2]), zero, zero,
                       np.full(n, k * DT), tgt, x, zero, PC)
        f.remember(x)
    return out


def _riccati(q: float, r: float, steps: int) -> tuple[float, float]:
    """A scalar random-walk Kalman filter after ``steps`` measurements of a constant:
    (the variance it reports, the variance of its error). The constant has no process
    noise, so the error is the measurement noise weighted by the gains k_j alone:
    var <- (1 - k)^2 var + k^2 r."""
    p = var = r
    for _ in range(steps - 1):
        p_pred = p + q
        k = p_pred / (p_pred + r)
        p = (1.0 - k) * p_pred
        var = (1.0 - k) ** 2 * var + k * k * r
    return p, var


def test_constant_altitude_variance_drops_as_the_kalman_recursion_says() -> None:
    n, eps, h0, steps = 20000, 0.01, 20e3, 60
    f = nv.NavFilter(n, eps, RE, HT)
    _, h, _ = _fly(f, steps, lambda k: (1e6, h0, 1000.0), eps, np.random.default_rng(1))
    r = eps ** 2 * h0 ** 2 / 3.0  # variance of U(-eps h0, eps h0)
    q = nv.Q_H_FLOOR_M ** 2 + DT ** 2 * (1000.0 * nv.SIGMA_GAMMA) ** 2
    p, expect = _riccati(q, r, steps)
    var = np.var(h - h0)
    assert expect < 0.1 * r  # the filter is worth having: a tenth of the variance or less
    assert abs(var / expect - 1.0) < 0.1
    assert abs(np.mean(h - h0)) < 4.0 * np.sqrt(expect / n)
    assert abs(np.mean(f.ph) / p - 1.0) < 0.05  # it reports the recursion's variance
    assert p > var  # and that is on the safe side (it allows for a moving altitude)


def test_range_ramp_is_tracked_without_lag() -> None:
    # closing at V R_E / R, the kinematics the range channel propagates with
    n, eps, V, steps = 5000, 0.02, 1000.0, 80
    rate = V * RE / (RE + HT + 20e3)
    f = nv.NavFilter(n, eps, RE, HT)
    d, _, _ = _fly(f, steps, lambda k: (2e6 - rate * DT * k, 20e3, V), eps,
                   np.random.default_rng(2))
    d_true = 2e6 - rate * DT * (steps - 1)
    err = d - d_true
    r = eps ** 2 * d_true ** 2 / 3.0
    assert np.var(err) < 0.05 * r
    assert abs(err.mean()) < 4.0 * err.std() / np.sqrt(n)


def test_speed_ramp_the_model_does_not_know_is_learnt_without_lag_bias() -> None:
    # the speed model says dV/dt = 0 (no drag, level, equator); the truth decelerates at
    # 2 m/s^2: the random-walk error b must take it up, and then the estimate has no lag
    n, eps, steps, acc = 5000, 0.01, 150, -2.0
    f = nv.NavFilter(n, eps, RE, HT)
    _, _, v = _fly(f, steps, lambda k: (1e6, 20e3, 6000.0 + acc * DT * k), eps,
                   np.random.default_rng(3), V=6000.0)
    v_true = 6000.0 + acc * DT * (steps - 1)
    err = v - v_true
    assert abs(f.B.mean() - acc) < 0.05
    assert abs(err.mean()) < 4.0 * err.std() / np.sqrt(n) + 0.5
    assert np.var(err) < 0.2 * eps ** 2 * v_true ** 2 / 3.0


def test_a_moved_target_restarts_the_range_channel() -> None:
    n, eps = 4, 0.01
    f = nv.NavFilter(n, eps, RE, HT)
    _fly(f, 20, lambda k: (1e6, 20e3, 1000.0), eps, np.random.default_rng(4))
    tgt = np.zeros((n, 2))
    tgt[0, 0] = 0.01  # a divert of episode 0
    zero = np.zeros(n)
    x = _state(n, 20e3, 1000.0)
    z = np.full(n, 1e6 - 100.0)
    z[2] = 1.3e6  # a jump far beyond the noise bound: the gate restarts the channel
    d, _, _ = f.update(z, np.full(n, 20e3), np.full(n, 1000.0), zero, zero,
                       np.full(n, 20 * DT), tgt, x, zero, PC)
    assert d[0] == z[0] and d[2] == z[2]  # restarted: the measurement
    assert d[1] != z[1] and d[3] != z[3]  # filtered
    r = eps ** 2 * z ** 2 / 3.0
    assert np.allclose(f.pd[[0, 2]], r[[0, 2]], rtol=1e-12) and f.pd[1] < r[1]
    f.begin(np.array([1]))
    assert f.t[1] < 0.0


def test_noise_free_flights_never_build_the_filter() -> None:
    ctrl = NPCController()
    a = run_chunk(ctrl, "Optim", 0, 2)
    assert ctrl.nav is None
    b = run_chunk(NPCController(nav_filter=False), "Optim", 0, 2)
    assert repr(a) == repr(b)  # repr: NaN fields compare equal


def test_filtered_navigation_beats_the_raw_observation_in_flight() -> None:
    s = apply_overrides(S, {"obs_noise": 0.02})
    err: dict[str, list[np.ndarray]] = {"raw": [], "flt": []}

    class Probe(NPCController):
        def _from_observation(self, o, x, tgt, P, t):  # type: ignore[no-untyped-def]
            out = super()._from_observation(o, x, tgt, P, t)
            m = self.flying
            err["raw"].append(np.abs(o[m, 4] - x[m, 3]))
            err["flt"].append(np.abs(out[m, 3] - x[m, 3]))
            d_f = haversine(out[m, 1], out[m, 2], tgt[m, 0], tgt[m, 1], RE)
            d_t = haversine(x[m, 1], x[m, 2], tgt[m, 0], tgt[m, 1], RE)
            err.setdefault("draw", []).append(np.abs(o[m, 3] - d_t))
            err.setdefault("dflt", []).append(np.abs(d_f - d_t))
            return out

    ctrl = Probe()  # x, the controller's copy of env.sim.X, is the truth
    ends = run_chunk(ctrl, s, 0, 4)
    assert ctrl.nav is not None
    mean = {k: float(np.mean(np.concatenate(v))) for k, v in err.items()}
    assert mean["flt"] < 0.5 * mean["raw"]
    assert mean["dflt"] < 0.5 * mean["draw"]
    assert all(e["success"] for e in ends)
