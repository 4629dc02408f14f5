"""``make bench``: throughput of the Gymnasium env, the batched env and the learners.

Measures, in one run on this machine: env-steps per second of ``hgg/HypersonicGlide-v0``
through ``gymnasium.make`` (one episode at a time, as a user would step it) and of
:class:`~hgg.envs.GlideVecEnv` at N = 1, 64 and 256: the serial kernel, ``parallel=True``
(threads only where a timed trial finds they pay, :class:`hgg.envs.vec.ThreadChoice`) and
``parallel="always"`` (the threaded kernel at every step), the last three also with the other
cores kept busy by spinning processes that the benchmark starts and stops, which is where
unconditional threads fall far behind; then training steps per second of stock sb3-contrib RecurrentPPO and hgg's fused learner
(:mod:`hgg.experiments.bench_learner`); then the latency of one guidance step of the
exported policy in torch, ONNX Runtime and NumPy (:mod:`hgg.experiments.bench_deploy`); then the
NPC baseline's cost (CPU milliseconds per episode and per guidance call, predictions per
episode) on a batch of Optim episodes.
Each figure is the best of several repeats, which filters out interference from other processes; the load average at the start is printed beside it.
Writes ``bench.md`` and ``bench.json`` to ``--out``.

This is a measurement, not a test: it asserts nothing.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import platform
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np


def _policy_actions(n: int, steps: int, seed: int = 0) -> np.ndarray:
    """Small, smooth actions around zero: episodes of about 200-260 steps, close to a trained
    policy's 300, so resets weigh in the figures about as much as in training."""
    rng = np.random.default_rng(seed)
    base = rng.uniform(-0.05, 0.05, size=(n, 2))
    t = np.arange(steps)[:, None, None] / 40.0
    return np.clip(base[None] * np.cos(t + base[None]), -1, 1).astype(np.float32)


def bench_gym(steps: int = 400, repeats: int = 5) -> float:
    """Best env-steps/s of the Gymnasium env made by ``gymnasium.make`` on "Optim"."""
    import gymnasium as gym

    import hgg  # registers the env

    env = gym.make(hgg.ENV_ID, scenario="Optim")
    acts = _policy_actions(1, steps)[:, 0]
    env.reset(seed=0)
    best = 0.0
    for _ in range(repeats):
        t = time.perf_counter()
        for k in range(steps):
            _, _, term, trunc, _ = env.step(acts[k])
            if term or trunc:
                env.reset()
        best = max(best, steps / (time.perf_counter() - t))
    env.close()
    return best


def bench_vec(
    n: int, steps: int = 100, repeats: int = 5, parallel: bool | str = False,
    info: dict[str, Any] | None = None,
) -> float:
    """Best env-steps/s of :class:`GlideVecEnv` with ``n`` episodes (through ``step``).

    Args:
        n, steps, repeats: batch size, steps per repeat, repeats.
        parallel: as for :class:`GlideVecEnv`.
        info: if given, receives ``kernel``: the kernel ``parallel=True`` chose last, and why.
    """
    from hgg.envs import GlideVecEnv

    env = GlideVecEnv(n, "Optim", seed=0, parallel=parallel)
    env.reset()
    acts = _policy_actions(n, steps)
    env.step(acts[0])  # compile / warm
    best = 0.0
    for _ in range(repeats):
        t = time.perf_counter()
        for k in range(steps):
            env.step(acts[k])
        best = max(best, n * steps / (time.perf_counter() - t))
    if info is not None:
        if parallel == "always":
            info["kernel"] = "threads (always)"
        elif not env.threads.enabled:
            info["kernel"] = "serial"
        elif env.threads.decisions:
            _step, threads, why = env.threads.decisions[-1]
            info["kernel"] = f"{'threads' if threads else 'serial'} ({why})"
    return best


@contextlib.contextmanager
def busy_cores(k: int) -> Iterator[None]:
    """Keep ``k`` other cores busy with spinning Python processes for the block's duration."""
    procs = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(k)]
    try:
        time.sleep(0.5)  # let them get scheduled
        yield
    finally:
        for pr in procs:
            pr.kill()
            pr.wait()


def run_env_bench(quick: bool = False) -> list[dict[str, Any]]:
    """Rows of the env table: name, N, steps/s, microseconds per env-step, ratio to gym."""
    reps = 3 if quick else 7
    gym_rate = bench_gym(steps=200 if quick else 400, repeats=reps)
    rows: list[dict[str, Any]] = [
        {"env": "gymnasium.make (1 episode)", "N": 1, "steps_per_s": gym_rate}
    ]
    for n in (1, 64, 256):
        steps = 400 if n == 1 else (60 if n == 256 else 100)
        rows.append(
            {"env": "GlideVecEnv serial", "N": n, "steps_per_s": bench_vec(n, steps, reps)}
        )
    from hgg.envs.vec import usable_cores

    cores = usable_cores()
    for busy in (0, max(1, cores - 1)):
        where = f"{busy} other core(s) kept busy" if busy else "as found"
        with busy_cores(busy) if busy else contextlib.nullcontext():
            for n in (64, 256):
                for label, par in (("serial", False), ("parallel=True", True),
                                   ("parallel='always'", "always")):
                    info: dict[str, Any] = {"kernel": "serial"}
                    rate = bench_vec(n, 60, reps, parallel=par, info=info)
                    rows.append({"env": f"GlideVecEnv {label}, {where}", "N": n,
                                 "steps_per_s": rate, "kernel": info["kernel"]})
    for r in rows:
        r["us_per_env_step"] = 1e6 / r["steps_per_s"]
        r["ratio_to_gym"] = r["steps_per_s"] / gym_rate
    return rows


def _targets(rows: list[dict[str, Any]]) -> str:
    """The measured serial N = 64 row against issue 2's targets (<= 1.5 µs, >= 40x)."""
    row = next(r for r in rows if r["env"] == "GlideVecEnv serial" and r["N"] == 64)
    us, ratio = row["us_per_env_step"], row["ratio_to_gym"]
    return (
        f"Targets, GlideVecEnv serial at N = 64: {us:.2f} µs per env-step (target <= 1.5: "
        f"{'met' if us <= 1.5 else 'not met'}); {ratio:.1f}x the Gymnasium env (target >= 40: "
        f"{'met' if ratio >= 40 else 'not met'}; the Gymnasium env steps the same compiled "
        "kernel, so its cost is mostly Python).\n"
    )


def _threads_note(rows: list[dict[str, Any]]) -> str:
    """``parallel=True`` against the serial kernel, in each condition measured."""
    out = []
    for r in rows:
        if "parallel=True" not in r["env"]:
            continue
        ser = next(q for q in rows if q["N"] == r["N"]
                   and q["env"] == r["env"].replace("parallel=True", "serial"))
        ratio = ser["us_per_env_step"] and r["us_per_env_step"] / ser["us_per_env_step"]
        out.append(f"{r['env'].split(', ', 1)[1]}, N = {r['N']}: {ratio:.2f}x the serial "
                   f"time per env-step ({r['kernel']})")
    return ("parallel=True against serial (target: never slower, within the ~10 % noise of "
            "this shared VM):\n\n" + "".join(f"- {x}\n" for x in out))


def _markdown(rows: list[dict[str, Any]], cols: list[str]) -> str:
    head = "| " + " | ".join(cols) + " |\n|" + "---|" * len(cols) + "\n"
    body = ""
    for r in rows:
        cells = []
        for c in cols:
            v = r.get(c, "")
            cells.append(f"{v:,.1f}" if isinstance(v, float) else str(v))
        body += "| " + " | ".join(cells) + " |\n"
    return head + body


def _deploy_part(result: dict[str, Any]) -> str:
    """The exported policy's latency table (printed; stored in ``result["deploy"]``)."""
    try:
        from hgg.experiments import bench_deploy

        rows = bench_deploy.run()
    except ImportError as exc:  # onnx / onnxruntime are the optional extra hgg[deploy]
        print(f"export latency unavailable ({exc}); pip install 'hgg[deploy]'")
        return ""
    result["deploy"] = rows
    part = ("\n## Exported policy: one guidance step (one observation per call, one thread)\n\n"
            + bench_deploy.markdown(rows))
    print(part, flush=True)
    return part


def bench_npc(episodes: int = 200, repeats: int = 2) -> dict[str, Any]:
    """The NPC baseline's cost on ``episodes`` Optim episodes flown as one batch, one process:
    CPU milliseconds per episode and per guidance call (the call that loads the compiled
    code left out), the median wall time of a call, predictions per episode; the best of
    ``repeats`` runs of the same episodes."""
    from hgg.baselines.npc import NPCController
    from hgg.evaluation.chunk import run_chunk

    best: dict[str, Any] = {}
    run_chunk(NPCController(), "Optim", 0, 1)  # load the compiled code
    for _ in range(repeats):
        ctrl = NPCController()
        run_chunk(ctrl, "Optim", 0, episodes)
        c = ctrl.cost_summary()
        calls = max(c["calls"] - 1.0, 1.0)
        row = {"controller": "NPC (default)", "episodes": episodes,
               "cpu_ms_per_episode": 1e3 * c["cpu_s"] / episodes,
               "cpu_ms_per_call": 1e3 * c["cpu_s"] / calls,
               "wall_ms_per_call_median": c["median_ms"],
               "predictions_per_episode": c["predictions"] / episodes}
        if not best or row["cpu_ms_per_episode"] < best["cpu_ms_per_episode"]:
            best = row
    return best


def _npc_part(result: dict[str, Any], quick: bool) -> str:
    """The NPC's cost table (printed; stored in ``result["npc"]``)."""
    row = bench_npc(50 if quick else 200)
    result["npc"] = [row]
    part = ("\n## NPC baseline (Optim, one batch, one process; CPU of all its threads)\n\n"
            + _markdown([row], list(row.keys())))
    print(part, flush=True)
    return part


def main(argv: list[str] | None = None) -> int:
    """Run the benchmarks and write the tables."""
    parser = argparse.ArgumentParser(prog="python -m hgg.experiments.bench", description=__doc__)
    parser.add_argument("--out", default="bench_out", help="output folder")
    parser.add_argument("--quick", action="store_true", help="fewer repeats")
    parser.add_argument("--no-learner", action="store_true", help="skip the learner benchmark")
    parser.add_argument("--no-deploy", action="store_true",
                        help="skip the exported policy's latency table")
    parser.add_argument("--no-npc", action="store_true", help="skip the NPC's cost table")
    args = parser.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    load = os.getloadavg()[0]
    header = (
        f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
        f"Python {platform.python_version()}; load average at start {load:.2f}"
    )
    print(header, flush=True)
    env_rows = run_env_bench(args.quick)
    text = "# hgg benchmark\n\n" + header + "\n\n## Environments (Optim)\n\n"
    text += _markdown(env_rows, ["env", "N", "steps_per_s", "us_per_env_step", "ratio_to_gym",
                                 "kernel"])
    text += "\n" + _targets(env_rows) + "\n" + _threads_note(env_rows)
    print(text, flush=True)
    result: dict[str, Any] = {"machine": header, "env": env_rows}
    if not args.no_learner:
        try:
            from hgg.experiments import bench_learner
        except ImportError as exc:  # pragma: no cover - the learner bench ships with hgg
            print(f"learner benchmark unavailable: {exc}")
        else:
            learn_rows = bench_learner.run()
            result["learner"] = learn_rows
            cols = list(learn_rows[0].keys()) if learn_rows else []
            part = "\n## Learners (RecurrentPPO, 64 envs, one process, one torch thread)\n\n"
            part += _markdown(learn_rows, cols)
            print(part, flush=True)
            text += part
    if not args.no_deploy:
        text += _deploy_part(result)
    if not args.no_npc:
        text += _npc_part(result, args.quick)
    (out / "bench.md").write_text(text)
    (out / "bench.json").write_text(json.dumps(result, indent=2))
    print(f"wrote {out / 'bench.md'}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
