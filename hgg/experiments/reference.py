"""``hgg reference``: re-solve and cache the LQR benchmark's optimal reference trajectories.

For each mission of Sec. V.B (start and target at latitude 0, and at latitude 30 deg) this
solves the two-phase optimal glide with CasADi and IPOPT, checks it three ways, writes it to
``models/lqr/reference_<mission>.npz`` and prints one line per mission:

* IPOPT's iterations and CPU time (the solver's own run, without building the NLP);
* ``ode``: the terminal error of the nominal model integrated under the continuous optimal
  controls (the transcription error);
* ``sim``: the terminal miss, altitude and speed errors when hgg's simulator flies the optimal
  attitude profile open loop with 5 s held rates;
* ``lqr``: the same with the LQR tracker closing the loop (the scenario "Ideal-E" moved to
  the mission's latitude).

``hgg reference`` (:mod:`hgg.cli.reference`) checks the options and calls
:func:`solve_missions`.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from hgg.baselines.lqr.reference import (
    ode_check,
    reference_path,
    reintegrate,
    save_reference,
    solve_reference,
)

__all__ = ["solve_missions"]


def _lqr_check(path: Path, mission: str) -> dict[str, float]:
    """Fly the LQR tracker of the freshly written reference on the mission's own conditions."""
    from hgg.baselines.lqr.reference import load_reference, mission_scenario
    from hgg.baselines.lqr.tracker import LQRController, compute_gains
    from hgg.envs.vec import GlideVecEnv

    ref = load_reference(path)
    ctl = LQRController(ref, compute_gains(ref))
    env = GlideVecEnv(1, mission_scenario(mission), enforce_constraints=False, seed=0)
    obs = np.asarray(env.reset())
    ctl.reset(1)
    start = np.ones(1, dtype=bool)
    while True:
        obs_, _r, done, infos = env.step(ctl.act(obs, env, start))
        obs = np.asarray(obs_)
        start = done
        if done[0]:
            return infos[0]  # type: ignore[no-any-return]


def solve_missions(missions: Sequence[str], nodes: int, out: Path, print_level: int = 0,
                   closed_loop: bool = True) -> int:
    """Solve, check and cache each mission, printing its lines (see the module docstring).

    Args:
        missions: keys of :data:`hgg.baselines.lqr.reference.MISSIONS`.
        nodes: collocation intervals per phase.
        out: the cache folder.
        print_level: IPOPT's print level (0-12).
        closed_loop: also fly the LQR tracker on each new reference (the ``lqr`` line).

    Returns:
        0 when every mission was solved, 1 when IPOPT failed on one (the others are still
        solved and written).
    """
    status = 0
    for mission in missions:
        try:
            ref = solve_reference(mission, nodes=nodes, print_level=print_level)
        except RuntimeError as exc:
            print(f"{mission}: {exc}", file=sys.stderr)
            status = 1
            continue
        ode = ode_check(ref)
        sim = reintegrate(ref)
        ref.info["ode_check"] = ode
        ref.info["reintegration"] = {
            k: float(sim[k]) for k in ("miss_m", "alt_err_m", "speed_err_mps", "flight_time_s")
        }
        path = save_reference(ref, reference_path(mission, out))
        i = ref.info
        print(
            f"{mission}: {i['status']}, {i['iterations']} iterations, IPOPT {i['ipopt_time_s']:.2f} s"
            f" CPU ({i['solve_wall_s']:.2f} s wall, NLP set-up {i['setup_wall_s']:.2f} s);"
            f" t_switch {i['t_switch_s']:.1f} s, t_f {i['t_final_s']:.1f} s;"
            f" peak Qdot/q/n = {', '.join(f'{v:.2f}' for v in i['max_path_ratio'])} of the limits"
        )
        print(
            f"  ode: miss {ode['miss_m']:.0f} m, alt {ode['alt_err_m']:+.0f} m, "
            f"speed {ode['speed_err_mps']:+.1f} m/s | sim (open loop, 5 s hold): miss "
            f"{sim['miss_m']:.0f} m, alt {sim['alt_err_m']:+.0f} m, "
            f"speed {sim['speed_err_mps']:+.1f} m/s"
        )
        if closed_loop:
            lqr = _lqr_check(path, mission)
            print(
                f"  lqr (closed loop): miss {lqr['miss_m']:.0f} m, alt {lqr['alt_err_m']:+.0f} m,"
                f" speed {lqr['speed_err_mps']:+.1f} m/s, violation {lqr['violation']}"
            )
        print(f"  -> {path}")
    return status
