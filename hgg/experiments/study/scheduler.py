"""The scheduler of a study: which jobs are finished (here or in other runs folders), which
to run, on which backend, and the study folder (``study.csv``, ``README.md``) rewritten
after each job."""

from __future__ import annotations

import os
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from hgg.common.atomic import read_jsonl
from hgg.experiments.study.jobs import (
    STUDY_COLUMNS,
    Job,
    NothingToReport,
    checks_at_speed_pct,
    job_dir,
    run_folder,
)
from hgg.experiments.study.page import render_page
from hgg.experiments.study.pool import run_pool

__all__ = ["study"]


def _done_jobs(out: Path, runs_dirs: Sequence[str | Path], jobs: Sequence[Job],
               episodes: int) -> pd.DataFrame:
    """Rows of jobs already finished, from study.csv and the jobs' result.csv files.

    ``runs_dirs`` are searched in order and a later folder's rows replace an earlier one's for
    the same (config, seed, scenario); the study's own runs folder comes last.
    """
    frames = []
    if (out / "study.csv").is_file():
        frames.append(pd.read_csv(out / "study.csv"))
    for runs_dir in runs_dirs:
        for job in jobs:
            res = job_dir(runs_dir, job) / "result.csv"
            if res.is_file():
                frames.append(pd.read_csv(res))
    if not frames:
        return pd.DataFrame(columns=list(STUDY_COLUMNS))
    df = pd.concat(frames, ignore_index=True)
    df = df.drop_duplicates(subset=["config", "seed", "scenario"], keep="last")
    df = _backfill_checks(df, runs_dirs, jobs)
    return df[df["episodes"] >= episodes] if len(df) else df


def _backfill_checks(df: pd.DataFrame, runs_dirs: Sequence[str | Path],
                     jobs: Sequence[Job]) -> pd.DataFrame:
    """Fill ``checks_at_speed_pct`` of jobs finished before it existed, from their run's
    ``evaluations.jsonl`` where a runs folder still holds it (later folders first)."""
    df = df.reindex(columns=list(dict.fromkeys([*df.columns, "checks_at_speed_pct"])))
    for job in jobs:
        rows = (df["config"] == job.name) & (df["seed"] == job.seed)
        if not rows.any() or df.loc[rows, "checks_at_speed_pct"].notna().all():
            continue
        for runs_dir in reversed(list(runs_dirs)):
            run = run_folder(job_dir(runs_dir, job))
            if run is not None and (run / "evaluations.jsonl").is_file():
                share = checks_at_speed_pct(read_jsonl(run / "evaluations.jsonl"))
                df.loc[rows, "checks_at_speed_pct"] = share
                break
    return df


def _is_done(done: pd.DataFrame, job: Job) -> bool:
    from hgg.model.scenarios import TEST_SCENARIOS

    got = done[(done["config"] == job.name) & (done["seed"] == job.seed)]
    return set(TEST_SCENARIOS) <= set(got["scenario"])


def _write(out: Path, df: pd.DataFrame, configs: Sequence[str], note: str | None = None) -> None:
    from hgg.common.atomic import atomic_path, atomic_write_text

    # rows of older studies may lack the later columns: they stay empty
    df = df.reindex(columns=list(STUDY_COLUMNS)).sort_values(["config", "seed"], kind="stable")
    with atomic_path(out / "study.csv") as tmp:
        df.to_csv(tmp, index=False, float_format="%.6g")
    atomic_write_text(out / "README.md", render_page(df, configs, note))


def study(
    configs: Sequence[str],
    seeds: Sequence[int],
    episodes: int,
    out: str | Path,
    runs_dir: str | Path | None = None,
    jobs: int | None = None,
    backend: str = "process",
    eval_seed: int = 0,
    n_timesteps: int | None = None,
    progress: bool = True,
    chunk_size: int | None = None,
    ray_address: str | None = None,
    note: str | None = None,
    rows_from: Sequence[str | Path] = (),
    report: bool = False,
) -> pd.DataFrame:
    """Run (or continue) a study; returns the ``study.csv`` frame. See the module docstring.

    Args:
        configs: config files, one recipe each.
        seeds: training seeds.
        episodes: test episodes per scenario.
        out: study folder (study.csv, README.md).
        runs_dir: where the runs go (default ``OUT/runs``).
        jobs: parallel jobs (default: the number of cores).
        backend: ``"process"`` or ``"ray"``.
        eval_seed: user seed of the test episodes (0: those of ``make eval-all``).
        n_timesteps: override each config's ``n_timesteps``.
        progress: show a progress display (a line per minute when not on a terminal).
        chunk_size: episodes per batched env in the tests (default: the evaluation's).
        ray_address: Ray cluster address (backend ray).
        note: a paragraph for the page (``--note``).
        rows_from: further runs folders holding finished jobs (``--rows-from``): a job
            finished in one of them is taken from there and not run again, as when a round
            sets a recipe of an earlier round beside its new ones.
        report: train and test nothing (``--report``): write the page from the finished
            jobs alone, and name the jobs that are missing.

    Raises:
        NothingToReport: with ``report``, when none of the jobs has finished.
    """
    out = Path(out)
    runs = str(Path(runs_dir) if runs_dir is not None else out / "runs")
    all_jobs = [Job(str(c), int(s)) for c in configs for s in seeds]
    done = _done_jobs(out, [*rows_from, runs], all_jobs, episodes)
    todo = [j for j in all_jobs if not _is_done(done, j)]
    names = [Path(c).stem for c in configs]
    rows = done[done["config"].isin(names)] if len(done) else done
    if report:
        return _report(out, rows, all_jobs, todo, names, note)
    if todo:
        print(f"hgg study: {len(all_jobs) - len(todo)} of {len(all_jobs)} jobs done; "
              f"running {len(todo)}", flush=True)
    n_workers = max(1, min(len(todo) or 1, jobs or os.cpu_count() or 1))
    from hgg.learn.config import load_config

    totals = {j: int(n_timesteps) if n_timesteps is not None else load_config(j.config).n_timesteps
              for j in todo}
    args = (runs, episodes, eval_seed, n_timesteps, chunk_size)
    frames = [rows] if len(rows) else []

    def finished(job: Job, res: list[dict[str, Any]]) -> None:
        frames.append(pd.DataFrame(res, columns=list(STUDY_COLUMNS)))
        _write(out, pd.concat(frames, ignore_index=True), names, note)
        print(f"hgg study: {job.name} seed {job.seed} done", flush=True)

    if todo:
        if backend == "ray":
            from hgg.experiments.study.ray_backend import run_ray

            run_ray(todo, args, n_workers, ray_address, finished, totals, progress)
        else:
            run_pool(todo, args, n_workers, finished, totals, progress)
    df = pd.concat(frames, ignore_index=True) if frames else pd.DataFrame(columns=list(STUDY_COLUMNS))
    _write(out, df, names, note)
    return df


def _report(out: Path, rows: pd.DataFrame, all_jobs: Sequence[Job], todo: Sequence[Job],
            names: Sequence[str], note: str | None) -> pd.DataFrame:
    """``--report``: write the page from the finished jobs asked for, naming the others.

    The page holds those jobs whole: no other seeds, no partial rows.

    Raises:
        NothingToReport: none of the jobs has finished.
    """
    ok = {(j.name, j.seed) for j in all_jobs if j not in todo}
    if todo:
        print("hgg study: not finished, left off the page: "
              + ", ".join(f"{j.name} seed {j.seed}" for j in todo), file=sys.stderr)
    if not ok:
        raise NothingToReport("--report: none of the jobs has finished; nothing to write")
    rows = rows[[(c, int(sd)) in ok for c, sd in zip(rows["config"], rows["seed"], strict=True)]]
    _write(out, rows, names, note)
    return rows.reindex(columns=list(STUDY_COLUMNS))
