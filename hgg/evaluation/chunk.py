"""Flying a batch of episodes of one scenario together in a batched env.

:func:`fly_first_episodes` is the one flight loop: it flies a controller until every row of
a batched env has ended its first episode. :func:`run_chunk` (the evaluation's chunks, one
``episodes.csv`` row per episode) and :func:`fly_episodes` (the checks during training,
``hgg demo``; end-of-episode infos) both fly through it.
"""

from __future__ import annotations

import contextlib
import sys
from collections.abc import Callable, Iterator
from typing import Any

import numpy as np

from hgg.envs.vec import GlideVecEnv
from hgg.evaluation.seeds import episode_seed
from hgg.model.kernel_layout import MAX_WP
from hgg.model.params import Scenario
from hgg.model.scenarios import scenario_for

__all__ = ["DEFAULT_CHUNK", "EPISODE_COLUMNS", "ROUTE_COLUMNS", "EvalVecEnv", "columns_for",
           "fly_episodes", "fly_first_episodes", "run_chunk", "single_threaded_torch"]

DEFAULT_CHUNK = 1000
"""Episodes per batched env; part of what fixes the results (see :mod:`hgg.evaluation`)."""


EPISODE_COLUMNS: tuple[str, ...] = (
    "scenario", "episode", "seed", "controller",
    "miss_m", "miss_closest_m", "miss_north_m", "miss_east_m",
    "alt_err_m", "speed_err_mps", "flight_time_s", "end_reason",
    "success", "violation", "viol_heating", "viol_dyn_pressure", "viol_load",
    "peak_heating_w_m2", "peak_dyn_pressure_pa", "peak_load_mps2",
    "path_count", "heating_sum", "heating_sumsq", "dyn_pressure_sum", "dyn_pressure_sumsq",
    "load_sum", "load_sumsq",
    "episode_return", "episode_steps",
    "mass_kg", "area_m2", "lift_scale", "drag_scale", "density_scale",
    "gain_bank", "gain_aoa",
    "bank_reversals", "bank_rate_rms_deg_s",
)
"""Columns of ``episodes.csv``, in order. Units are in the names (W/m^2, Pa, m/s^2, m, s).

``path_count`` and the ``*_sum``/``*_sumsq`` columns are sums over the episode's guidance
steps of the heating rate [W/m^2], dynamic pressure [Pa] and load [m/s^2] and of their
squares, from which :mod:`hgg.results.tables` pools Table 8's all-time-steps statistics exactly.
``gain_*`` below 1 mark a failed actuator. The control effort comes last (files written
before it was added end at ``gain_aoa``, and every earlier column is unchanged):
``bank_reversals`` counts the sign changes of the bank angle, at the ends of guidance steps,
beyond a 1 deg dead band, and ``bank_rate_rms_deg_s`` is the RMS of the bank rate sampled
at the end of each guidance step [deg/s] (:func:`hgg.model.kernel_route.count_effort`).
"""


MAX_WAYPOINT_COLUMNS = MAX_WP
"""Waypoints with a cross-track column in ``episodes.csv``: as many as an episode can carry."""

ROUTE_COLUMNS: tuple[str, ...] = (
    "waypoints", "waypoints_passed",
    *(f"xtrack_wp{k + 1}_m" for k in range(MAX_WAYPOINT_COLUMNS)),
    "zones", "zone_entry", "zone_clearance_m",
)
"""Columns added to ``episodes.csv`` when a scenario flown has a route (waypoints or zones):
the waypoints and how many were passed; the cross-track error at each waypoint's gate [m],
positive left of the route (empty past the episode's waypoints or where one was not
reached); the zones, whether any was entered (``zone_entry``, also counted in ``violation``),
and the least clearance from any zone [m] (negative inside). The control effort is in
:data:`EPISODE_COLUMNS`, for every evaluation. Evaluations without routes keep
:data:`EPISODE_COLUMNS` alone."""


def columns_for(scenarios: Any) -> tuple[str, ...]:
    """The ``episodes.csv`` columns of an evaluation of these scenario objects."""
    routed = any(s.route.active for s in scenarios)
    return EPISODE_COLUMNS + (ROUTE_COLUMNS if routed else ())


class EvalVecEnv(GlideVecEnv):
    """A GlideVecEnv that draws a random episode only at the first reset.

    Rows whose first episode has ended are restarted on the nominal episode, which needs no
    random draws (the draws cost about 0.4 ms per episode, as much as a hundred env steps);
    the evaluation ignores those rows from then on. When ``record`` is set, the state of a
    row just before such a restart (its terminal state) is kept in ``terminal_states``.
    """

    def __init__(self, *args: Any, record: bool = False, **kw: Any) -> None:
        self._resetting = False
        self._record = record
        self.terminal_states: dict[int, tuple[dict[str, float], dict[str, float]]] = {}
        super().__init__(*args, **kw)

    def reset(self):  # type: ignore[no-untyped-def]
        self._resetting = True
        try:
            out = super().reset()
        finally:
            self._resetting = False
        self.first_episodes = list(self.sim.episodes)
        return out

    def _new_episode(self, i: int) -> None:
        if self._resetting:
            super()._new_episode(i)
            return
        if self._record and i not in self.terminal_states:
            self.terminal_states[i] = (self.sim.state_info(i), self.sim.path_info(i))
        self.sim.load(i, self._draw[i][0])  # its nominal episode


def _row(info: dict[str, Any], ep: Any) -> dict[str, Any]:
    v = info["violations"]
    ps = info["path_sums"]
    return {
        "miss_m": info["miss_m"],
        "miss_closest_m": info["miss_closest_m"],
        "miss_north_m": info["miss_north_m"],
        "miss_east_m": info["miss_east_m"],
        "alt_err_m": info["alt_err_m"],
        "speed_err_mps": info["speed_err_mps"],
        "flight_time_s": info["flight_time_s"],
        "end_reason": info["end_reason"],
        "success": bool(info["success"]),
        "violation": bool(info["violation"]),
        "viol_heating": bool(v["heating"]),
        "viol_dyn_pressure": bool(v["dyn_pressure"]),
        "viol_load": bool(v["load"]),
        "peak_heating_w_m2": info["peak_heating_w_m2"],
        "peak_dyn_pressure_pa": info["peak_dyn_pressure_pa"],
        "peak_load_mps2": info["peak_load_mps2"],
        "path_count": int(ps["count"]),
        "heating_sum": ps["heating"][0],
        "heating_sumsq": ps["heating"][1],
        "dyn_pressure_sum": ps["dyn_pressure"][0],
        "dyn_pressure_sumsq": ps["dyn_pressure"][1],
        "load_sum": ps["load"][0],
        "load_sumsq": ps["load"][1],
        "episode_return": info["episode_return"],
        "episode_steps": int(info["episode_steps"]),
        "mass_kg": float(ep.mass_kg),
        "area_m2": float(ep.area_m2),
        "lift_scale": float(ep.lift_scale),
        "drag_scale": float(ep.drag_scale),
        "density_scale": float(ep.density_scale),
        "gain_bank": float(ep.gain_bank),
        "gain_aoa": float(ep.gain_aoa),
        "bank_reversals": int(info["route"]["bank_reversals"]),
        "bank_rate_rms_deg_s": info["route"]["bank_rate_rms_deg_s"],
        **_route_row(info["route"], bool(v["zone"])),
    }


def _route_row(r: dict[str, Any], entered: bool) -> dict[str, Any]:
    xt = list(r["xtrack_m"]) + [float("nan")] * (MAX_WAYPOINT_COLUMNS - len(r["xtrack_m"]))
    return {
        "waypoints": int(r["waypoints"]),
        "waypoints_passed": int(r["waypoints_passed"]),
        **{f"xtrack_wp{k + 1}_m": xt[k] for k in range(MAX_WAYPOINT_COLUMNS)},
        "zones": int(r["zones"]),
        "zone_entry": entered,
        "zone_clearance_m": r["zone_clearance_m"],
    }


@contextlib.contextmanager
def single_threaded_torch() -> Iterator[None]:
    """Run torch with one intra-op thread (bitwise-stable inference), restoring afterwards."""
    torch = sys.modules.get("torch")
    if torch is None:
        yield
        return
    n = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        yield
    finally:
        torch.set_num_threads(n)


def fly_first_episodes(
    controller: Any,
    env: GlideVecEnv,
    obs: Any,
    on_episode: Callable[[int], None] | None = None,
) -> list[dict[str, Any]]:
    """Fly a controller until every row of ``env`` has ended its first episode.

    Rows that end early go on flying whatever episode the env starts next (its outcome is
    not kept), so the controller always gets the whole batch: its actions for a row never
    depend on which other rows are still in their first episode.

    Args:
        controller: a :class:`hgg.envs.controller.Controller`, already reset for the batch.
        env: the batched env, just reset.
        obs: the observations ``env.reset()`` returned (N, obs_dim).
        on_episode: called with the number of first episodes that ended, at each guidance
            step where some did.

    Returns:
        The info each row's env gave at the end of its first episode, in row order.

    Raises:
        RuntimeError: some row did not end within the scenario's step limit.
    """
    n = env.num_envs
    starts = np.ones(n, dtype=bool)
    ended = np.zeros(n, dtype=bool)
    ends: list[dict[str, Any]] = [{}] * n
    limit = env.sim.kmax + 2
    for _ in range(limit):
        actions = controller.act(obs, env, starts)
        obs, _rew, dones, infos = env.step(actions)
        new = np.flatnonzero(dones & ~ended)
        for e in new:
            ends[e] = infos[e]
        ended |= dones
        starts = dones
        if on_episode is not None and new.size:
            on_episode(int(new.size))
        if ended.all():
            return ends
    # not reached: the env truncates every episode at the scenario's max flight time
    raise RuntimeError(f"{n} episodes of {env.scenario.name} did not end within {limit} steps")


def fly_episodes(
    controller: Any,
    n_episodes: int,
    scenario: str | Scenario = "Optim",
    seed: int = 10_000_000,
    overrides: dict | None = None,
    enforce_constraints: bool | None = False,
) -> list[dict[str, Any]]:
    """Fly exactly one episode in each of ``n_episodes`` envs and return their end infos.

    Env ``i`` is seeded ``seed + i``; training runs use seeds below 1,000,000, so the
    default (10,000,000 and up) gives episodes never seen in training.

    Args:
        controller: a :class:`hgg.envs.controller.Controller`.
        n_episodes: number of episodes (one per env).
        scenario: scenario name or object.
        seed: seed of the first env.
        overrides: scenario parameter overrides.
        enforce_constraints: False (default, as the paper's tests): path constraints are
            monitored, not enforced; ``None``: the scenario's setting (True: training).

    Returns:
        One info dict per episode (``miss_m``, ``success``, ``violation``, ...; without
        ``terminal_observation``), in env order; :func:`hgg.model.episode_summary.summarise_episodes`
        summarises them.
    """
    s = scenario_for(controller, scenario, overrides, enforce_constraints)
    # a plain GlideVecEnv: rows that end draw their next episode as in training
    env = GlideVecEnv(n_episodes, s, seed=seed)
    try:
        obs = env.reset()
        controller.reset(n_episodes)
        ends = fly_first_episodes(controller, env, obs)
    finally:
        env.close()
    out = []
    for info in ends:
        info = dict(info)
        info.pop("terminal_observation", None)
        out.append(info)
    return out


def run_chunk(
    controller: Any,
    scenario: str | Scenario,
    first_episode: int,
    n: int,
    seed: int = 0,
    on_episode: Callable[[int], None] | None = None,
) -> list[dict[str, Any]]:
    """Fly episodes ``first_episode .. first_episode + n - 1`` of one scenario together.

    Args:
        controller: the controller; it is reset for ``n`` envs.
        scenario: scenario name or object.
        first_episode: index of the chunk's first episode within the scenario.
        n: number of episodes (env rows).
        seed: the user seed S.
        on_episode: called with the number of episodes that ended at each guidance step.

    Returns:
        One dict per episode, in episode order, with the :data:`EPISODE_COLUMNS`.
    """
    s = scenario_for(controller, scenario)  # a policy flies with its own observation frame
    seed0 = episode_seed(scenario, first_episode, seed)
    env = EvalVecEnv(n, s, enforce_constraints=False, seed=seed0)
    controller.reset(n)
    try:
        obs = env.reset()
    except Exception as exc:
        raise type(exc)(
            f"{s.name}: drawing episodes {first_episode}..{first_episode + n - 1} (reset seeds "
            f"{seed0}..{seed0 + n - 1}) failed: {exc}") from exc
    first = env.first_episodes
    ends = fly_first_episodes(controller, env, obs, on_episode)
    rows = [_row(info, ep) for info, ep in zip(ends, first, strict=True)]
    name = getattr(controller, "name", type(controller).__name__)
    out: list[dict[str, Any]] = []
    for i, r in enumerate(rows):
        j = first_episode + i
        out.append({"scenario": s.name, "episode": j, "seed": seed0 + i, "controller": name,
                    **r})
    return out
