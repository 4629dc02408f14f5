"""Training throughput of the recurrent learner: stock sb3-contrib policy versus ours.

Both learners run RecurrentPPO with the main config's algorithm settings (64 envs x 256
steps, 4 minibatches, 10 epochs, VecNormalize) on the batched "Optim" env, in this one
process with one torch thread. The network is the same for both: Table 5's 90-unit tanh
layer, LSTM 42 and a 20 / 5 unit head; the stock policy cannot narrow the critic's recurrent
layer, so both use 42 there, and a third row adds ours with Table 5's 21-unit critic. A
fourth row trains that network on sequences of at most 16 steps (truncated BPTT,
as ``zoo_configs/ppo_lstm_optim.yml`` does).

Reported per row: env steps per second of wall time (``steps_per_s``) and of this
process's CPU time (``cpu_steps_per_s``; less sensitive to other load on a shared machine).
"""

from __future__ import annotations

import time
from typing import Any

__all__ = ["run"]


def _policy_kwargs(critic_hidden: int | None) -> dict[str, Any]:
    from torch import nn

    from hgg.learn.policies import TanhMlpFeatures

    kw: dict[str, Any] = {
        "features_extractor_class": TanhMlpFeatures,
        "features_extractor_kwargs": {"features_dim": 90},
        "share_features_extractor": False,
        "lstm_hidden_size": 42,
        "net_arch": {"pi": [20], "vf": [5]},
        "activation_fn": nn.Tanh,
    }
    if critic_hidden is not None:
        kw["critic_hidden_size"] = critic_hidden
    return kw


def _one(name: str, policy: Any, kwargs: dict[str, Any], n_envs: int, steps: int,
         max_length: int | None = None) -> dict[str, Any]:
    from sb3_contrib import RecurrentPPO
    from stable_baselines3.common.vec_env import VecNormalize

    from hgg.envs.vec import GlideVecEnv

    n_steps = 256
    env = VecNormalize(GlideVecEnv(n_envs, "Optim", seed=0), gamma=0.99)
    model = RecurrentPPO(
        policy, env, n_steps=n_steps, batch_size=n_envs * n_steps // 4, n_epochs=10,
        learning_rate=1e-3, policy_kwargs=kwargs, seed=0, verbose=0,
    )
    rollout = n_envs * n_steps

    def callback() -> Any:
        if max_length is None:
            return None
        from callbacks.truncated_bptt import TruncatedBPTTCallback

        return TruncatedBPTTCallback(max_length)

    model.learn(rollout, callback=callback())  # warm-up: compilation, first allocations
    todo = max(rollout, -(-steps // rollout) * rollout)
    t_wall, t_cpu = time.perf_counter(), time.process_time()
    model.learn(todo, reset_num_timesteps=False, callback=callback())
    wall, cpu = time.perf_counter() - t_wall, time.process_time() - t_cpu
    env.close()
    return {
        "learner": name,
        "policy": policy if isinstance(policy, str) else f"{policy.__module__}.{policy.__name__}",
        "n_envs": n_envs,
        "steps": todo,
        "wall_s": round(wall, 3),
        "cpu_s": round(cpu, 3),
        "steps_per_s": round(todo / wall, 1),
        "cpu_steps_per_s": round(todo / cpu, 1),
    }


def run(n_envs: int = 64, steps: int = 3 * 16384, table5: bool = True) -> list[dict[str, Any]]:
    """Measure training env-steps/s of stock RecurrentPPO and of the fused policy.

    Args:
        n_envs: parallel envs.
        steps: env steps timed per learner (rounded up to whole rollouts), after one
            warm-up rollout.
        table5: add rows for the exact Table 5 network (21-unit critic recurrent layer),
            with whole sequences and with truncated BPTT (``callbacks.truncated_bptt``).

    Returns:
        One dict per learner: ``learner``, ``policy``, ``n_envs``, ``steps``, ``wall_s``,
        ``cpu_s``, ``steps_per_s``, ``cpu_steps_per_s``; the fused rows also carry
        ``speedup`` (wall-time ratio to stock) and ``cpu_speedup``.
    """
    import torch as th

    import hgg  # noqa: F401
    from hgg.learn.policies import FusedLstmPolicy

    th.set_num_threads(1)
    rows = [
        _one("stock", "MlpLstmPolicy", _policy_kwargs(None), n_envs, steps),
        _one("fused", FusedLstmPolicy, _policy_kwargs(None), n_envs, steps),
    ]
    if table5:
        rows.append(_one("fused-table5", FusedLstmPolicy, _policy_kwargs(21), n_envs, steps))
        rows.append(_one("fused-table5, sequences <= 16 (truncated BPTT)", FusedLstmPolicy,
                         _policy_kwargs(21), n_envs, steps, max_length=16))
    base = rows[0]
    for r in rows[1:]:
        r["speedup"] = round(r["steps_per_s"] / base["steps_per_s"], 2)
        r["cpu_speedup"] = round(r["cpu_steps_per_s"] / base["cpu_steps_per_s"], 2)
    return rows


if __name__ == "__main__":  # pragma: no cover
    import argparse

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n-envs", type=int, default=64)
    ap.add_argument("--steps", type=int, default=3 * 16384)
    a = ap.parse_args()
    for row in run(a.n_envs, a.steps):
        print(row)
