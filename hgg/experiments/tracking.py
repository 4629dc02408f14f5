"""Reference profiles for the adaptive tracking controller of the paper's Sec. V.C.

The paper tests whether the guidance law matters by training the same meta-RL set-up with the
reference velocity field taken from a fixed trajectory (the guidance policy's own flight in
"Ideal") instead of Eqs. 15-18. A profile tabulates, against range to go ``d``, that flight's
speed, flight-path angle and heading offset from the great circle to the target; the kernel
interpolates it (``Mission.vref_profile``), so the policy then tracks a static trajectory.

A profile file is an ``.npz`` with 1-D arrays ``range_m`` (strictly ascending), ``speed_mps``,
``fpa_rad`` and ``heading_offset_rad`` of one length M >= 2.

``python -m hgg.experiments.tracking --out models/tracking/ideal_profile.npz`` records one from the shipped
policy (or ``--model PATH``).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from hgg.model.vref_profile import PROFILE_KEYS as _KEYS
from hgg.model.vref_profile import load_profile

__all__ = ["load_profile", "record_profile", "save_profile"]


def save_profile(path: str | Path, range_m: np.ndarray, speed_mps: np.ndarray,
                 fpa_rad: np.ndarray, heading_offset_rad: np.ndarray) -> Path:
    """Sort by range, drop repeated ranges, check, and write a profile file."""
    order = np.argsort(range_m, kind="stable")
    d = np.asarray(range_m, dtype=np.float64)[order]
    keep = np.concatenate([[True], np.diff(d) > 0])
    arrays = {
        k: np.asarray(v, dtype=np.float64)[order][keep]
        for k, v in zip(_KEYS, (range_m, speed_mps, fpa_rad, heading_offset_rad), strict=True)
    }
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + ".tmp.npz")
    np.savez(tmp, **arrays)
    load_profile(tmp)
    tmp.replace(out)
    return out


def record_profile(controller: object, scenario: str = "Ideal") -> dict[str, np.ndarray]:
    """Fly one episode of ``scenario`` with ``controller`` and tabulate its velocity field.

    Args:
        controller: an :class:`hgg.envs.controller.Controller`.
        scenario: the scenario flown (the paper uses "Ideal").

    Returns:
        The four profile columns, one entry per guidance step (the initial state included).
    """
    from hgg.core.geometry import haversine, reference_heading, wrap_angle
    from hgg.envs.vec import GlideVecEnv
    from hgg.model.kernel import S_GAMMA, S_PHI, S_PSI, S_THETA, S_V

    env = GlideVecEnv(1, scenario, enforce_constraints=False, seed=0)
    obs = env.reset()
    controller.reset(1)  # type: ignore[attr-defined]
    start = np.ones(1, dtype=bool)
    rows = []
    while True:
        x, st = env.sim.X[0], env.sim.state_info(0)
        lon, lat, tlon, tlat = x[S_THETA], x[S_PHI], st["target_theta"], st["target_phi"]
        d = haversine(lon, lat, tlon, tlat, env.scenario.earth.radius_m)
        offset = wrap_angle(x[S_PSI] - reference_heading(lon, lat, tlon, tlat))
        rows.append((d, x[S_V], x[S_GAMMA], offset))
        act = controller.act(obs, env, start)  # type: ignore[attr-defined]
        start[:] = False
        obs, _r, done, infos = env.step(act)
        if done[0]:
            break
    a = np.asarray(rows)
    return dict(zip(_KEYS, a.T, strict=True))


def main(argv: list[str] | None = None) -> int:
    """Record a profile from a policy's flight."""
    parser = argparse.ArgumentParser(prog="python -m hgg.experiments.tracking", description=__doc__)
    parser.add_argument("--model", default=None, help="policy (default: the shipped one)")
    parser.add_argument("--scenario", default="Ideal")
    parser.add_argument("--out", default="models/tracking/ideal_profile.npz")
    args = parser.parse_args(argv)
    from hgg.learn.policy_io import load_policy

    cols = record_profile(load_policy(args.model), args.scenario)
    out = save_profile(args.out, *(cols[k] for k in _KEYS))
    print(f"wrote {out} ({len(cols['range_m'])} points)")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
