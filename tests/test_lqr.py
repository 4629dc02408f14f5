"""The LQR benchmark: optimal reference (CasADi/IPOPT), linearisation, tracker (Sec. V.B)."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest

from hgg.baselines.lqr import load_reference, make_lqr_controller, solve_reference
from hgg.baselines.lqr.reference import (
    casadi_dynamics,
    mission_scenario,
    save_reference,
)
from hgg.baselines.lqr.reference import load_reference as load_ref_path
from hgg.baselines.lqr.tracker import PAPER_ORDER, linearise, mission_rotation, rotate_states
from hgg.core.geometry import haversine, reference_heading, target_longitude
from hgg.envs.controller import Controller
from hgg.envs.vec import GlideVecEnv
from hgg.model import kernel as kn

D2R = math.pi / 180.0


@pytest.fixture(scope="module")
def coarse_ref():
    """The latitude-0 mission on a coarse mesh (25 intervals per phase)."""
    return solve_reference("lat0", nodes=25)


@pytest.fixture(scope="module")
def nominal_pc():
    """Kernel parameter row and constants of the reference mission (nominal model, no lag)."""
    s = mission_scenario("lat0")
    p = np.zeros(kn.NP)
    p[kn.P_MASS], p[kn.P_AREA] = s.vehicle.mass_kg, s.vehicle.area_m2
    p[kn.P_CL_SCALE] = p[kn.P_CD_SCALE] = p[kn.P_RHO_SCALE] = 1.0
    p[kn.P_GAIN_BANK] = p[kn.P_GAIN_AOA] = 1.0
    p[kn.P_DIV_TIME] = math.inf
    return p, kn.scenario_constants(s)


def _kernel_rates(x8: np.ndarray, u: np.ndarray, p: np.ndarray, c: np.ndarray) -> np.ndarray:
    """The simulator's derivative with the rates applied directly (no lag: x[8:] = u)."""
    x = np.zeros(kn.NX)
    x[:8] = x8
    x[kn.S_DSIGMA], x[kn.S_DALPHA] = u
    return kn.derivatives(x, p, c, u[0], u[1])[:8]


def test_casadi_model_is_the_simulator_model(nominal_pc) -> None:
    """The CasADi dynamics built from the core's py_func equal the compiled kernel's."""
    p, c = nominal_pc
    f, g = casadi_dynamics(mission_scenario("lat0"))
    rng = np.random.default_rng(0)
    for _ in range(20):
        x = np.array([
            6378e3 + rng.uniform(25e3, 100e3), rng.uniform(0, 2), rng.uniform(-0.5, 0.5),
            rng.uniform(1500, 4500), rng.uniform(-0.1, 0.1), rng.uniform(-1, 1),
            rng.uniform(1, 39) * D2R, rng.uniform(-140, 140) * D2R,
        ])
        u = rng.uniform(-0.1, 0.1, 2)
        np.testing.assert_allclose(np.asarray(f(x, u)).ravel(), _kernel_rates(x, u, p, c),
                                   rtol=1e-9, atol=1e-12)
        xs = np.zeros(kn.NX)
        xs[:8] = x
        np.testing.assert_allclose(np.asarray(g(x)).ravel(), kn.path_quantities(xs, p, c),
                                   rtol=1e-9)


def test_solver_coarse_mesh_meets_constraints_and_terminal_conditions(coarse_ref) -> None:
    ref = coarse_ref
    s = mission_scenario("lat0")
    c = kn.scenario_constants(s)
    info = ref.info
    assert info["status"] in ("Solve_Succeeded", "Solved_To_Acceptable_Level")
    assert info["max_constraint_violation"] < 1e-6
    x, u = ref.x, ref.u
    # Initial state is the nominal mission's; terminal conditions of Sec. V.B.
    np.testing.assert_allclose(x[0], ref.state0, atol=1e-6)
    assert abs(x[-1, kn.S_R] - c[kn.C_RE] - 25e3) < 1.0
    assert haversine(x[-1, kn.S_THETA], x[-1, kn.S_PHI], *ref.target, c[kn.C_RE]) < 1.0
    assert abs(x[-1, kn.S_V] - 1500.0) < 0.01
    # Eq. 8 at every node and midpoint.
    assert max(info["max_path_ratio"]) <= 1.0 + 1e-6
    # Angle and rate limits.
    assert np.all(np.abs(x[:, kn.S_SIGMA]) <= 150 * D2R + 1e-8)
    assert np.all((x[:, kn.S_ALPHA] >= -1e-8) & (x[:, kn.S_ALPHA] <= 40 * D2R + 1e-8))
    assert np.all(np.abs(u[:, 0]) <= 10 * D2R + 1e-8)
    assert np.all(np.abs(u[:, 1]) <= 4 * D2R + 1e-8)
    # Phase 1: AoA held at 40 deg, V >= 4570 m/s; the phase ends at V = 4570 m/s.
    hold = ref.t <= ref.t_switch
    np.testing.assert_allclose(x[hold, kn.S_ALPHA], 40 * D2R, atol=1e-8)
    assert np.all(x[hold, kn.S_V] >= 4570.0 - 1e-4)
    assert np.all(x[~hold, kn.S_V] <= 4570.0 + 1e-4)
    k = int(np.argmin(np.abs(ref.t - ref.t_switch)))
    assert abs(x[k, kn.S_V] - 4570.0) < 1e-3
    assert 1000.0 < ref.t_final < 2500.0
    # Hermite-Simpson: the stored derivatives are the model's at the stored points.
    f, _g = casadi_dynamics(s)
    for j in (0, len(ref.t) // 3, len(ref.t) - 1):
        np.testing.assert_allclose(np.asarray(f(x[j], u[j])).ravel(), ref.xdot[j],
                                   rtol=1e-6, atol=1e-9)


def test_reference_cache_round_trip(coarse_ref, tmp_path) -> None:
    path = save_reference(coarse_ref, tmp_path / "ref.npz")
    back = load_ref_path(path)
    np.testing.assert_array_equal(back.x, coarse_ref.x)
    np.testing.assert_array_equal(back.t, coarse_ref.t)
    assert back.t_switch == coarse_ref.t_switch
    assert back.info["iterations"] == coarse_ref.info["iterations"]


def test_linearisation_matches_finite_differences(nominal_pc) -> None:
    """CasADi Jacobians along the cached reference vs central differences of the kernel."""
    p, c = nominal_pc
    ref = load_reference("lat0")
    idx = np.linspace(0, len(ref.t) - 1, 9).astype(int)
    pts = copy.copy(ref)
    pts.t, pts.x, pts.u = ref.t[idx], ref.x[idx].copy(), ref.u[idx].copy()
    # Keep the angles off their limits, where the kernel's saturation cuts the rate, and the
    # hold-phase points inside the hold.
    pts.x[:, kn.S_ALPHA] = np.minimum(pts.x[:, kn.S_ALPHA], 39.9 * D2R)
    hold = pts.t < ref.t_switch
    pts.x[hold, kn.S_V] = np.maximum(pts.x[hold, kn.S_V], 4571.0)
    pts.x[~hold, kn.S_V] = np.minimum(pts.x[~hold, kn.S_V], 4569.0)
    A, B = linearise(pts)
    step = np.array([1.0, 1e-6, 1e-6, 1e-3, 1e-6, 1e-6, 1e-6, 1e-6])  # per simulator state
    for j in range(len(idx)):
        x0, u0 = pts.x[j], pts.u[j]
        A_fd = np.zeros((8, 8))
        for col in range(8):
            e = np.zeros(8)
            e[col] = step[col]
            A_fd[:, col] = (_kernel_rates(x0 + e, u0, p, c) - _kernel_rates(x0 - e, u0, p, c)) / (
                2 * step[col])
        B_fd = np.zeros((8, 2))
        for col in range(2):
            e = np.zeros(2)
            e[col] = 1e-4
            B_fd[:, col] = (_kernel_rates(x0, u0 + e, p, c) - _kernel_rates(x0, u0 - e, p, c)) / 2e-4
        A_fd, B_fd = A_fd[PAPER_ORDER][:, PAPER_ORDER], B_fd[PAPER_ORDER]
        scale = np.abs(A_fd).max(axis=1, keepdims=True) + 1e-30  # row-relative comparison
        np.testing.assert_allclose(A[j] / scale, A_fd / scale, atol=1e-5)
        np.testing.assert_allclose(B[j], B_fd, atol=1e-9)


def test_rotation_maps_start_and_target() -> None:
    """The frame rotation takes an episode's start/target to the reference's, heading too."""
    ref_start, ref_target = (0.436, 0.0), (1.69, 0.0)
    dist = haversine(*ref_start, *ref_target, 6378e3)
    lon0, lat0, tlat = 0.3, -0.4, 0.35
    tlon = float(target_longitude(lon0, lat0, tlat, dist, 6378e3))
    M = mission_rotation(np.array([lon0]), np.array([lat0]), np.array([tlon]), np.array([tlat]),
                         ref_start, ref_target)
    np.testing.assert_allclose(M[0] @ M[0].T, np.eye(3), atol=1e-12)
    psi0 = reference_heading(lon0, lat0, tlon, tlat)
    th, ph, ps = rotate_states(M, np.array([lon0]), np.array([lat0]), np.array([psi0]))
    np.testing.assert_allclose([th[0], ph[0]], ref_start, atol=1e-12)
    # Flying along the great circle to the target is flying east along the equator.
    assert abs(ps[0] - reference_heading(*ref_start, *ref_target)) < 1e-6
    th, ph, _ = rotate_states(M, np.array([tlon]), np.array([tlat]), np.array([0.0]))
    np.testing.assert_allclose([th[0], ph[0]], ref_target, atol=1e-9)


def _fly(ctl, scenario: str, n: int, seed: int = 0):
    env = GlideVecEnv(n, scenario, enforce_constraints=False, seed=seed)
    obs = env.reset()
    ctl.reset(n)
    start = np.ones(n, dtype=bool)
    out: list = [None] * n
    traj = []
    while any(o is None for o in out):
        a = ctl.act(obs, env, start)
        assert a.shape == (n, 2) and np.all(np.isfinite(a)) and np.all(np.abs(a) <= 1.0)
        obs, _r, done, infos = env.step(a)
        start = done
        traj.append((env.sim.T.copy() * env.sim.dt_fine, env.sim.X.copy(), done.copy()))
        for i in np.flatnonzero(done):
            if out[i] is None:
                out[i] = infos[i]
    return out, traj


def test_tracker_holds_the_reference_in_ideal() -> None:
    """Ideal-E: within 250 m of altitude, 1 km of ground track and 15 m/s of speed all the
    way, and at the target within 200 m, 100 m of altitude and 2 m/s, no violation."""
    ctl = make_lqr_controller()
    assert isinstance(ctl, Controller)
    ref = ctl.ref
    (info,), traj = _fly(ctl, "Ideal-E", 1)
    for t, X, _done in traj[:-1]:
        xr = ref.state_at(t[0])
        x = X[0]
        assert abs(x[kn.S_R] - xr[kn.S_R]) < 250.0
        assert haversine(x[kn.S_THETA], x[kn.S_PHI], xr[kn.S_THETA], xr[kn.S_PHI], 6378e3) < 1e3
        assert abs(x[kn.S_V] - xr[kn.S_V]) < 15.0
    assert info["miss_m"] < 200.0
    assert abs(info["alt_err_m"]) < 100.0
    assert abs(info["speed_err_mps"]) < 2.0
    assert not info["violation"]
    assert info["success"]


def test_tracker_runs_any_batch_and_resets() -> None:
    """Batched ICV-E flights: valid actions for every env, episodes that reset mid-batch."""
    ctl = make_lqr_controller("lat30")
    out, _ = _fly(ctl, "ICV-E", 3, seed=5)
    assert all(np.isfinite(o["miss_m"]) for o in out)


def test_transcription_sizes_bounds_and_guess() -> None:
    """The program on a tiny mesh, without solving it: the number of variables and
    constraints of two Hermite-Simpson phases plus the linkage, the first guess within the
    bounds, the initial state and the terminal conditions fixed by the bounds."""
    from hgg.baselines.lqr.transcription import setup, transcribe

    N = 6
    P = setup("lat0", N, None)
    nlp = transcribe(P, 1.0, 1.0, 0.0)
    per_phase_x = 8 * (N + 1) + 2 * (N + 1) + 2 * N + 1  # Z, W, Wm, T
    assert sum(int(v.numel()) for v in nlp.xs) == 2 * per_phase_x
    per_phase_g = 8 * N + 3 * (N + 1) + 3 * N  # defects, path limits at nodes and midpoints
    assert sum(int(g.numel()) for g in nlp.gs) == 2 * per_phase_g + 8
    lbx, ubx, x0 = (np.concatenate(a) for a in (nlp.lbx, nlp.ubx, nlp.x_init))
    assert lbx.shape == ubx.shape == x0.shape == (2 * per_phase_x,)
    assert np.all(lbx <= x0) and np.all(x0 <= ubx)
    lbg, ubg = np.concatenate(nlp.lbg), np.concatenate(nlp.ubg)
    assert lbg.shape == ubg.shape == (2 * per_phase_g + 8,) and np.all(lbg <= ubg)
    # Z is stored column-major: the first eight numbers are the initial state, fixed.
    np.testing.assert_array_equal(lbx[:8], ubx[:8])
    np.testing.assert_allclose(P.x_off + P.x_sc * lbx[:8], P.x0)
    # Phase 1's last node: altitude, position and speed fixed at the target's.
    z_end = slice(per_phase_x + 8 * N, per_phase_x + 8 * (N + 1))
    fixed = lbx[z_end] == ubx[z_end]
    assert fixed[[kn.S_R, kn.S_THETA, kn.S_PHI, kn.S_V]].all()
    assert not fixed[[kn.S_GAMMA, kn.S_PSI]].any()
    # The hold phase has no AoA rate (W rows 1 bounded to zero).
    w0 = slice(8 * (N + 1), 8 * (N + 1) + 2 * (N + 1))
    assert np.all(lbx[w0][1::2] == 0.0) and np.all(ubx[w0][1::2] == 0.0)


def test_reference_and_tracker_keep_their_names() -> None:
    """The names split off into model, solution, replay and gains are still reached by the
    old paths (hgg.baselines.lqr.reference / .tracker, and hgg.lqr.* through compat)."""
    import importlib

    from hgg.baselines.lqr import gains, model, reference, replay, solution, tracker

    homes = {n: m for m in (model, solution, replay) for n in m.__all__}
    for name in reference.__all__:
        obj = getattr(reference, name)
        if name in homes:
            assert obj is getattr(homes[name], name)
    for name in gains.__all__:
        assert getattr(tracker, name) is getattr(gains, name)
    old = importlib.import_module("hgg.lqr.reference")
    assert old.solve_reference is reference.solve_reference
    with pytest.raises(ValueError, match="unknown method 'x'"):
        tracker.compute_gains(load_reference("lat0"), method="x")
