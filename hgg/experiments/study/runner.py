"""Running one job of a study: train (or continue) its run, take the policy its checks
chose, test that policy on every Table 7 row and validation condition, write its rows."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pandas as pd

from hgg.common.atomic import read_jsonl
from hgg.experiments.study.jobs import (
    STUDY_COLUMNS,
    Job,
    checks_at_speed_pct,
    finished_run,
    job_dir,
    run_folder,
)

__all__ = ["run_job"]


def _train(job: Job, jdir: Path, n_timesteps: int | None) -> Path:
    """Train or continue the job's run; returns its folder."""
    from hgg.learn.config import load_config
    from hgg.learn.train import train

    total = int(n_timesteps) if n_timesteps is not None else load_config(job.config).n_timesteps
    run = run_folder(jdir)
    argv = ["hgg", "study", "--config", job.config, "--seeds", str(job.seed)]
    if run is not None and finished_run(run, total):
        return run
    if run is not None and any((run / "checkpoints").glob("*.zip")):
        out = train(None, resume=run, n_timesteps=total, progress=False, argv=argv)
    else:
        if run is not None:  # killed before its first checkpoint: start again
            import shutil

            shutil.rmtree(run)
        out = train(job.config, seed=job.seed, n_timesteps=total, runs_dir=jdir,
                    progress=False, argv=argv)
    if out["interrupted"]:
        raise KeyboardInterrupt
    return Path(out["run_dir"])


def run_job(job: Job, runs_dir: str, episodes: int, eval_seed: int,
            n_timesteps: int | None = None, chunk_size: int | None = None) -> list[dict[str, Any]]:
    """Train, select and test one job; returns its ``study.csv`` rows (also in result.csv).

    Raises:
        FileNotFoundError: the run has no chosen policy (its config has no periodic check).
    """
    from hgg import evaluation as ev
    from hgg.common.atomic import atomic_path
    from hgg.model.scenarios import TEST_SCENARIOS, VALIDATION_SCENARIOS
    from hgg.results.summary import accuracy_stats

    jdir = job_dir(runs_dir, job)
    jdir.mkdir(parents=True, exist_ok=True)
    run = _train(job, jdir, n_timesteps)
    best = run / "best"
    if not (best / "policy.json").is_file():
        raise FileNotFoundError(
            f"{run}: no best/ policy; the config needs a "
            "callbacks.evaluation.DeterministicEvalCallback to choose one"
        )
    chosen = json.loads((best / "policy.json").read_text()).get("evaluation", {})
    checks = read_jsonl(run / "evaluations.jsonl")
    bar = next((c for c in checks if c.get("bar_met")), None)
    meta = json.loads((run / "meta.json").read_text())
    run_wall = sum(float(s.get("wall_s", 0.0)) for s in meta.get("segments", []))
    run_steps = int(meta["segments"][-1].get("end_timesteps", 0))

    scenarios = list(TEST_SCENARIOS) + list(VALIDATION_SCENARIOS)
    df = ev.evaluate(ev.ControllerSpec("policy", str(best)), scenarios, episodes,
                     seed=eval_seed, workers=1, progress=False,
                     chunk_size=ev.DEFAULT_CHUNK if chunk_size is None else chunk_size)
    stats = accuracy_stats(df)
    rows = []
    for scen, r in stats.iterrows():
        n = int(r["episodes"])
        rows.append({
            "config": job.name, "seed": job.seed, "scenario": scen, "episodes": n,
            "success_pct": r["success_pct"], "violation_pct": r["violation_pct"],
            "miss_mean_m": r["miss_mean"], "miss_max_m": r["miss_max"],
            "alt_err_mean_m": r["alt_mean"], "speed_err_mean_mps": r["speed_mean"],
            "train_steps": chosen.get("timesteps"), "train_wall_s": chosen.get("train_wall_s"),
            "speed_err_signed_mps": r["speed_signed_mean"],
            "success_lo95": r["success_lo95"], "success_hi95": r["success_hi95"],
            "bar_steps": None if bar is None else bar["timesteps"],
            "bar_wall_s": None if bar is None else bar["train_wall_s"],
            "run_steps": run_steps, "run_wall_s": run_wall,
            "violation_lo95": r["violation_lo95"], "violation_hi95": r["violation_hi95"],
            "cep50_m": r["cep50_m"], "cep90_m": r["cep90_m"],
            "alt_err_signed_m": r["alt_signed_mean"],
            "check_speed_err_mps": chosen.get("speed_err_mean_mps"),
            "checks_at_speed_pct": checks_at_speed_pct(checks),
        })
    with atomic_path(jdir / "result.csv") as tmp:
        pd.DataFrame(rows, columns=list(STUDY_COLUMNS)).to_csv(tmp, index=False)
    return rows
