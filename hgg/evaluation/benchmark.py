"""Timing a full evaluation, and the stand-in controller it uses by default."""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from hgg.evaluation.engine import evaluate
from hgg.evaluation.factory import BENCH_KIND, OBS_DIM, ControllerSpec
from hgg.model.scenarios import TEST_SCENARIOS

__all__ = ["benchmark", "BenchPolicy"]

def benchmark(
    controller: Any = None,
    scenarios: Sequence[str] = TEST_SCENARIOS,
    episodes: int = 5000,
    workers: int = 2,
    backend: str = "process",
) -> dict[str, float]:
    """Time a full evaluation (not a test): the issue's target is 10 x 5000 in <= 300 s.

    Args:
        controller: controller or spec; None uses :class:`BenchPolicy`, a stand-in with the
            paper's network size (Table 5) whose cost per step matches a real policy's.
        scenarios, episodes, workers, backend: as for :func:`evaluate`.

    Returns:
        ``wall_s``, ``cpu_s`` (CPU time of this process and its workers: on a shared
        machine, wall time over CPU time shows how much of the machine the run got),
        ``mean_episode_steps``, ``episodes``, ``env_steps`` (guidance steps of counted
        episodes), ``episodes_per_s``, ``us_per_env_step`` and ``success_pct``.
    """
    import resource

    def cpu() -> float:
        own, kids = resource.getrusage(resource.RUSAGE_SELF), \
            resource.getrusage(resource.RUSAGE_CHILDREN)
        return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime

    if controller is None:
        controller = ControllerSpec(BENCH_KIND)
    t0, c0 = time.perf_counter(), cpu()
    df = evaluate(controller, scenarios, episodes, 0, workers=workers, backend=backend,
                  progress=False)
    wall, cpu_s = time.perf_counter() - t0, cpu() - c0  # pool workers are reaped by now
    steps = int(df.episode_steps.sum())
    return {
        "wall_s": wall,
        "cpu_s": cpu_s,
        "mean_episode_steps": steps / len(df),
        "episodes": float(len(df)),
        "env_steps": float(steps),
        "episodes_per_s": len(df) / wall,
        "us_per_env_step": wall / steps * 1e6,
        "success_pct": float(df.success.mean() * 100.0),
    }


class BenchPolicy:
    """Benchmark stand-in: a Table 5-sized recurrent network whose output is ignored.

    The actions come from a simple proportional law (bank against heading error, angle of
    attack against the vertical velocity-field error), so episodes have realistic lengths,
    while each call also runs a batched GRU network of the paper's size (90-42-20, tanh),
    so the timing includes a realistic inference cost. Not a guidance law to study.
    """

    name = "bench-standin"
    obs_dim = OBS_DIM

    def __init__(self) -> None:
        import torch

        g = torch.Generator().manual_seed(0)
        self._torch = torch
        self._l1 = torch.nn.Linear(9, 90)
        self._gru = torch.nn.GRUCell(90, 42)
        self._l3 = torch.nn.Linear(42, 20)
        self._out = torch.nn.Linear(20, 2)
        for m in (self._l1, self._gru, self._l3, self._out):
            for p in m.parameters():
                with torch.no_grad():
                    p.copy_(torch.randn(p.shape, generator=g) * 0.1)
        self._h: Any = None

    def reset(self, num_envs: int) -> None:
        self._h = self._torch.zeros(num_envs, 42)

    def act(self, obs: np.ndarray, env: Any, episode_start: np.ndarray) -> np.ndarray:
        torch = self._torch
        with torch.no_grad():
            x = torch.as_tensor(obs / np.array([1e3, 1e3, 1e3, 1e6, 1e3, 1, 1e4, 1, 1],
                                               dtype=np.float32))
            mask = torch.as_tensor(~episode_start, dtype=torch.float32).unsqueeze(1)
            self._h = self._gru(torch.tanh(self._l1(x)), self._h * mask)
            _ = self._out(torch.tanh(self._l3(torch.tanh(self._h))))
        a = np.zeros((obs.shape[0], 2))
        a[:, 0] = np.clip(-2.0 * obs[:, 5], -1, 1)
        a[:, 1] = np.clip(obs[:, 2] / 200.0, -1, 1)
        return a
