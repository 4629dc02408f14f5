"""``hgg study``: train a recipe on several seeds, pick each run's policy honestly, test it.

A recipe is a zoo-style training config. For each (config, seed) job the study

1. trains one run (``hgg train``'s :func:`hgg.learn.train.train`) into
   ``RUNS/<config stem>/seed_<S>/``, continuing it if a previous study was stopped;
2. takes the policy its periodic check chose, ``best/``: the check ranks policies by the
   training scenario and hgg's validation conditions only
   (:func:`callbacks.evaluation.selection_key`), never by a Table 6 row;
3. only then flies that policy on every Table 7 row and on the validation conditions, with
   the evaluation seeds of ``make eval-all`` (user seed 0 by default), ``--episodes`` each;
4. writes its rows to ``RUNS/<stem>/seed_<S>/result.csv``.

The study folder ``OUT`` gets ``study.csv`` (one row per config, seed and scenario; columns
:data:`STUDY_COLUMNS`) and ``README.md`` (per-seed rows, the mean and the worst seed per
scenario beside the paper, and the targets of the main recipe), both rewritten after each job,
so a study that is stopped shows what it has. Run again with the same arguments, a study skips
the jobs it finished (in ``study.csv`` or a job's ``result.csv``) and continues the rest.

Jobs run one per worker process (``--jobs``, default: the machine's cores, one torch thread
each), or on a Ray cluster (``--backend ray``).

A page may set recipes of several rounds side by side: ``--rows-from DIR`` (repeatable) takes
the finished jobs of another runs folder instead of running them, and ``--report`` runs
nothing at all and writes the page from the finished jobs, naming those that are missing.
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import csv
import math
import multiprocessing as mp
import os
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from hgg.common.atomic import read_jsonl
from hgg.common.interrupts import signals_deferred

__all__ = ["STUDY_COLUMNS", "TARGETS", "add_arguments", "parse_seeds", "render_page", "run",
           "run_job", "study"]

STUDY_COLUMNS: tuple[str, ...] = (
    "config", "seed", "scenario", "episodes", "success_pct", "violation_pct",
    "miss_mean_m", "miss_max_m", "alt_err_mean_m", "speed_err_mean_mps",
    "train_steps", "train_wall_s",
    # beyond the list: the signed speed error, how the policy was chosen, the run
    "speed_err_signed_mps", "success_lo95", "success_hi95",
    "bar_steps", "bar_wall_s", "run_steps", "run_wall_s",
    "violation_lo95", "violation_hi95", "cep50_m", "cep90_m", "alt_err_signed_m",
    "check_speed_err_mps",
)
"""Columns of ``study.csv``. ``train_steps`` and ``train_wall_s``: env steps and training
wall time (checks excluded) up to the chosen policy; ``bar_*``: the same up to the first check
that cleared the Optim bar (:data:`callbacks.evaluation.OPTIM_BAR`; empty if none did);
``run_*``: the whole run. ``success_lo95``/``hi95``, ``violation_lo95``/``hi95``: Wilson
95 % intervals [%]; ``cep50_m``/``cep90_m``: radii holding 50 % and 90 % of the impacts in the
target-centred North-East plane; ``*_signed_*``: signed mean errors (the bias);
``check_speed_err_mps``: mean |V err| of the chosen policy's own Optim check (check seeds,
not the test's), which the rule's speed tier reads (empty in studies before round 7)."""

TARGETS: dict[str, str] = {
    "Optim": "success >= 99.9 %, no violations, miss mean <= 47 m and max <= 135 m, "
             "mean |V err| <= 44 m/s",
    "others": "success at or above the paper's, violations at or below it",
    "time": "Optim bar reached within 5 min of training on one core",
}
"""The main recipe's targets (issue 12), met by the worst seed."""


class JobsFailed(RuntimeError):
    """Some jobs of a study failed; the others finished and were written."""

    def __init__(self, failures: list[str]) -> None:
        super().__init__(f"{len(failures)} job(s) failed: " + "; ".join(failures))
        self.failures = failures


class NothingToReport(ValueError):
    """``--report`` found no finished job to write a page from."""


@dataclass(frozen=True)
class Job:
    """One training run of a study: a config and a seed."""

    config: str
    seed: int

    @property
    def name(self) -> str:
        """The config's file stem, the study's name for the recipe."""
        return Path(self.config).stem


def parse_seeds(text: str) -> list[int]:
    """``"0,1,2"`` or ``"0-4"`` (or a mix) -> sorted distinct seeds.

    Raises:
        ValueError: empty, malformed, or outside [0, 900) (``hgg train``'s seed range).
    """
    seeds: set[int] = set()
    for part in str(text).split(","):
        part = part.strip()
        if not part:
            continue
        try:
            if "-" in part[1:]:
                a, b = part.split("-", 1)
                lo, hi = int(a), int(b)
                if hi < lo:
                    raise ValueError
                seeds.update(range(lo, hi + 1))
            else:
                seeds.add(int(part))
        except ValueError:
            raise ValueError(f"--seeds: {part!r} is not a seed or a range A-B") from None
    if not seeds:
        raise ValueError(f"--seeds: no seeds in {text!r}; give e.g. 0,1,2 or 0-4")
    bad = [s for s in seeds if not 0 <= s < 900]
    if bad:
        raise ValueError(f"--seeds: {bad} outside [0, 900), the training seed range")
    return sorted(seeds)


# -- one job -----------------------------------------------------------------------------------
def job_dir(runs_dir: str | Path, job: Job) -> Path:
    """The folder holding a job's run folder and result."""
    return Path(runs_dir) / job.name / f"seed_{job.seed}"


def _run_folder(jdir: Path) -> Path | None:
    runs = sorted(p for p in jdir.glob("*/") if (p / "meta.json").is_file())
    return runs[-1] if runs else None


def _finished(run: Path, total: int) -> bool:
    import json

    meta = json.loads((run / "meta.json").read_text())
    segs = meta.get("segments", [])
    return bool(segs) and not segs[-1].get("interrupted", True) \
        and int(segs[-1].get("end_timesteps", 0)) >= total


def _train(job: Job, jdir: Path, n_timesteps: int | None) -> Path:
    """Train or continue the job's run; returns its folder."""
    from hgg.learn.config import load_config
    from hgg.learn.train import train

    total = int(n_timesteps) if n_timesteps is not None else load_config(job.config).n_timesteps
    run = _run_folder(jdir)
    argv = ["hgg", "study", "--config", job.config, "--seeds", str(job.seed)]
    if run is not None and _finished(run, total):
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
    import json

    from hgg import evaluation as ev
    from hgg.common.atomic import atomic_path
    from hgg.model.scenarios import TEST_SCENARIOS, VALIDATION_SCENARIOS
    from hgg.results.tables import accuracy_stats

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
        })
    with atomic_path(jdir / "result.csv") as tmp:
        pd.DataFrame(rows, columns=list(STUDY_COLUMNS)).to_csv(tmp, index=False)
    return rows


def _watch_parent() -> None:
    """Stop this worker (as a Ctrl-C: the run saves a checkpoint) once its parent has died."""
    import signal
    import threading

    parent = os.getppid()

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(1.0)
        os.kill(os.getpid(), signal.SIGTERM)

    threading.Thread(target=watch, daemon=True, name="hgg-parent-watch").start()


def _stop_file(runs_dir: str, owner: int) -> Path:
    """The flag a stopping study raises for its own queued jobs.

    It names the study process (``owner``, its pid): two studies may share a runs folder,
    and stopping one must not stop the other.
    """
    return Path(runs_dir) / f".study-stop-{owner}"


def _job_entry(job: Job, runs_dir: str, episodes: int, eval_seed: int,
               n_timesteps: int | None, chunk_size: int | None,
               stop_flag: str | None = None) -> list[dict[str, Any]]:
    """Worker-process entry: one torch thread; stops cleanly if the study process dies.

    ``stop_flag``: a file whose presence means the study is stopping (start nothing new).
    """
    if stop_flag is not None and Path(stop_flag).exists():
        raise KeyboardInterrupt
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    _watch_parent()
    import torch

    torch.set_num_threads(1)
    return run_job(job, runs_dir, episodes, eval_seed, n_timesteps, chunk_size)


# -- the study ---------------------------------------------------------------------------------
def _progress_of(runs_dir: str, job: Job) -> int:
    """Env steps a job's run has logged so far (its progress.csv), 0 if none."""
    run = _run_folder(job_dir(runs_dir, job))
    if run is None or not (run / "progress.csv").is_file():
        return 0
    try:
        with open(run / "progress.csv") as f:
            rows = list(csv.DictReader(f))
        return int(float(rows[-1]["timesteps"])) if rows else 0
    except (OSError, ValueError, KeyError, TypeError):
        return 0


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
    return df[df["episodes"] >= episodes] if len(df) else df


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
        # the page holds the finished jobs asked for, whole: no other seeds, no partial rows
        ok = {(j.name, j.seed) for j in all_jobs if j not in todo}
        if todo:
            print("hgg study: not finished, left off the page: "
                  + ", ".join(f"{j.name} seed {j.seed}" for j in todo), file=sys.stderr)
        if not ok:
            raise NothingToReport("--report: none of the jobs has finished; nothing to write")
        rows = rows[[(c, int(sd)) in ok for c, sd in zip(rows["config"], rows["seed"], strict=True)]]
        _write(out, rows, names, note)
        return rows.reindex(columns=list(STUDY_COLUMNS))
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
            _run_ray(todo, args, n_workers, ray_address, finished, totals, progress)
        else:
            _run_pool(todo, args, n_workers, finished, totals, progress)
    df = pd.concat(frames, ignore_index=True) if frames else pd.DataFrame(columns=list(STUDY_COLUMNS))
    _write(out, df, names, note)
    return df


class _Display:
    """Seeds and steps of the running jobs: a rich display on a terminal, else a line a minute."""

    def __init__(self, jobs: Sequence[Job], totals: dict[Job, int], runs: str, on: bool) -> None:
        self.jobs, self.totals, self.runs = list(jobs), totals, runs
        self.tty = on and sys.stderr.isatty()
        self.on = on
        self._last = 0.0
        self._bar: Any = None
        if self.tty:
            from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn

            self._bar = Progress(TextColumn("{task.description}"), BarColumn(),
                                 MofNCompleteColumn(), transient=False)
            self._tasks = {j: self._bar.add_task(f"{j.name} seed {j.seed}", total=totals[j])
                           for j in self.jobs}
            self._bar.start()

    def update(self, state: dict[Job, str]) -> None:
        if not self.on:
            return
        steps = {j: _progress_of(self.runs, j) for j in self.jobs}
        if self._bar is not None:
            for j in self.jobs:
                desc = f"{j.name} seed {j.seed} [{state.get(j, 'queued')}]"
                self._bar.update(self._tasks[j], completed=min(steps[j], self.totals[j]),
                                 description=desc)
        elif time.monotonic() - self._last >= 60:
            self._last = time.monotonic()
            parts = [f"{j.name}/{j.seed}: {state.get(j, 'queued')} {steps[j] / 1e6:.2f}M"
                     for j in self.jobs if state.get(j) != "done"]
            if parts:
                print("hgg study: " + " | ".join(parts), flush=True)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.stop()


def _run_pool(todo: list[Job], args: tuple, n_workers: int, finished: Any,
              totals: dict[Job, int], progress: bool) -> None:
    display = _Display(todo, totals, args[0], progress)
    state: dict[Job, str] = {}
    stop = _stop_file(args[0], os.getpid())
    stop.unlink(missing_ok=True)
    failed: list[str] = []
    pool = cf.ProcessPoolExecutor(n_workers, mp_context=mp.get_context("spawn"))
    try:
        # Signals are acted on between waits, never inside one (see hgg.common.interrupts).
        with signals_deferred() as check:
            job_args: tuple[Any, ...] = (*args, str(stop))
            futs = {pool.submit(_job_entry, j, *job_args): j for j in todo}
            pending = set(futs)
            shown = -math.inf
            while pending:
                check()
                if time.monotonic() - shown >= 2.0:  # the display reads each run's files
                    shown = time.monotonic()
                    for f, j in futs.items():
                        if f.running():
                            state.setdefault(j, "training")
                    display.update(state)
                done, pending = cf.wait(pending, timeout=0.5, return_when=cf.FIRST_COMPLETED)
                for f in done:
                    job = futs[f]
                    exc = f.exception()
                    if isinstance(exc, KeyboardInterrupt):
                        raise exc
                    if exc is not None:
                        # One job's failure must not lose the others: report it, go on.
                        state[job] = "failed"
                        failed.append(f"{job.name} seed {job.seed}: {type(exc).__name__}: {exc}")
                        print(f"hgg study: {failed[-1]}", file=sys.stderr, flush=True)
                        continue
                    state[job] = "done"
                    finished(job, f.result())
    except BaseException:
        # Jobs already queued to a worker must not start (the flag), and the running ones
        # stop as on Ctrl-C, each saving a checkpoint; then wait for them.
        import signal

        stop.parent.mkdir(parents=True, exist_ok=True)
        stop.touch()
        for proc in list(getattr(pool, "_processes", {}).values()):
            try:
                os.kill(proc.pid, signal.SIGTERM)
            except (ProcessLookupError, OSError):
                pass
        pool.shutdown(wait=True, cancel_futures=True)
        stop.unlink(missing_ok=True)  # every worker has ended: the flag has done its work
        raise
    finally:
        display.close()
    pool.shutdown(wait=True)
    stop.unlink(missing_ok=True)
    if failed:
        raise JobsFailed(failed)


def _run_ray(todo: list[Job], args: tuple, n_workers: int, address: str | None, finished: Any,
             totals: dict[Job, int], progress: bool) -> None:
    try:
        import ray
    except ImportError as exc:
        raise ImportError("--backend ray needs Ray: pip install 'hgg[ray]'") from exc
    if not ray.is_initialized():
        ray.init(address=address or os.environ.get("RAY_ADDRESS"), num_cpus=None if address
                 else n_workers, include_dashboard=False, log_to_driver=False)
    remote = ray.remote(num_cpus=1)(_job_entry)
    refs = {remote.remote(j, *args): j for j in todo}
    display = _Display(todo, totals, args[0], progress)
    state = {j: "training" for j in todo}
    try:
        pending = list(refs)
        while pending:
            display.update(state)
            ready, pending = ray.wait(pending, num_returns=1, timeout=2.0)
            for r in ready:
                state[refs[r]] = "done"
                finished(refs[r], ray.get(r))
    finally:
        display.close()


# -- the page ----------------------------------------------------------------------------------
def _fmt(x: Any, nd: int = 0) -> str:
    try:
        v = float(x)
    except (TypeError, ValueError):
        return ""
    if math.isnan(v):
        return ""
    if abs(v) >= 1e5:
        return f"{v:.2g}"
    return f"{v:,.{nd}f}"


def _target_lines(df: pd.DataFrame) -> list[str]:
    """The main recipe's targets against the worst seed, and by how much each misses."""
    from hgg.model.scenarios import TEST_SCENARIOS
    from hgg.results.paper import TABLE7

    lines = []

    def check(label: str, values: pd.Series, ok: Any, unit: str, goal: str,
              higher: bool = False) -> None:
        """One row: met, or which seeds miss and their values (NaN: never reached)."""
        bad = values[~values.map(ok)]
        if len(bad):
            detail = ", ".join(
                f"seed {s}: " + ("never reached" if v != v else f"{_fmt(v, 2)}{unit}")
                for s, v in bad.items())
            lines.append(f"| {label} | {goal} | **not met** on {len(bad)} of {len(values)} "
                         f"seeds ({detail}) |")
        else:
            worst = values.min() if higher else values.max()
            lines.append(f"| {label} | {goal} | met (worst seed {_fmt(worst, 2)}{unit}) |")

    by = {s: g.set_index("seed") for s, g in df.groupby("scenario")}
    if "Optim" in by:
        o = by["Optim"]
        check("Optim success", o["success_pct"], lambda v: v >= 99.9, " %", ">= 99.9 %", True)
        check("Optim violations", o["violation_pct"], lambda v: v <= 0.0, " %", "0 %")
        check("Optim miss mean", o["miss_mean_m"], lambda v: v <= 47.0, " m", "<= 47 m")
        check("Optim miss max", o["miss_max_m"], lambda v: v <= 135.0, " m", "<= 135 m")
        check("Optim mean abs(V err)", o["speed_err_mean_mps"], lambda v: v <= 44.0, " m/s",
              "<= 44 m/s")
        bar = o["bar_wall_s"].astype(float)
        check("time to the Optim bar", bar, lambda v: v == v and v <= 300.0, " s",
              "<= 300 s of training")
    for scen in TEST_SCENARIOS:
        if scen == "Optim" or scen not in by:
            continue
        paper = TABLE7[scen]
        g = by[scen]
        check(f"{scen} success", g["success_pct"], lambda v, p=paper[9]: v >= p, " %",
              f">= {paper[9]:g} %", True)
        check(f"{scen} violations", g["violation_pct"], lambda v, p=paper[10]: v <= p, " %",
              f"<= {paper[10]:g} %")
    return lines


def comparison_lines(df: pd.DataFrame, order: Sequence[str]) -> list[str]:
    """Recipe x seed table: the Optim test, validation, generalisation rows, speed, time.

    Recipes are compared here by their validation columns; the Table 7 columns beside them
    were measured after each run's policy was chosen and are there to report, not to choose.
    """
    from hgg.model.scenarios import VALIDATION_SCENARIOS

    def cell(g: pd.DataFrame, scen: str, col: str = "success_pct", nd: int = 1) -> str:
        r = g[g["scenario"] == scen]
        return _fmt(r[col].iloc[0], nd) if len(r) else ""

    lines = ["| recipe | seed | Optim success / viol. | Optim miss mean / max | worst validation "
             "success | Short | PV=10 | Divert=1.0-480 | Divert=1.0-720 | Optim abs(V err) "
             "(signed) | time to the Optim bar | policy chosen at |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for cfg in order:
        d = df[df["config"] == cfg]
        for seed in sorted(int(x) for x in d["seed"].unique()):
            g = d[d["seed"] == seed]
            o = g[g["scenario"] == "Optim"]
            if not len(o):
                continue
            o = o.iloc[0]
            val = g[g["scenario"].isin(VALIDATION_SCENARIOS)]["success_pct"]
            bar = o["bar_wall_s"]
            bar_txt = "never" if bar != bar or bar is None else \
                f"{_fmt(bar)} s ({float(o['bar_steps']) / 1e6:.2f}M)"
            lines.append(
                f"| {cfg} | {seed} | {o['success_pct']:.2f} / {o['violation_pct']:.2f} | "
                f"{_fmt(o['miss_mean_m'])} / {_fmt(o['miss_max_m'])} | "
                f"{_fmt(val.min(), 2) if len(val) else ''} | {cell(g, 'Short')} | "
                f"{cell(g, 'PV=10', nd=2)} | {cell(g, 'Divert=1.0-480', nd=2)} | "
                f"{cell(g, 'Divert=1.0-720', nd=2)} | {_fmt(o['speed_err_mean_mps'])} "
                f"({_fmt(o['speed_err_signed_mps'])}) | {bar_txt} | "
                f"{float(o['train_steps']) / 1e6:.2f}M |")
    return lines


def recipe_choice(df: pd.DataFrame, order: Sequence[str]) -> pd.DataFrame:
    """Rank recipes by the training scenario's checks and the validation conditions only.

    Per recipe: the share of seeds whose run reached the Optim bar at a check (the selection
    rule then keeps a check at the bar, :func:`callbacks.evaluation.selection_key`); from
    round 7 on (rows with ``check_speed_err_mps``), then the share of seeds whose kept check
    is also within the paper's 44 m/s mean terminal speed error on its own Optim check seeds;
    then the worst seed's worst validation success, then the mean validation success. No
    Table 6 row enters (the Optim rows give only the check figures, ``bar_steps`` and
    ``check_speed_err_mps``, which come from the training checks). Returns one row per
    recipe, best first.
    """
    from callbacks.evaluation import PAPER_SPEED_ERR_MPS
    from hgg.model.scenarios import VALIDATION_SCENARIOS

    rows = []
    for cfg in order:
        d = df[df["config"] == cfg]
        o = d[d["scenario"] == "Optim"]
        v = d[d["scenario"].isin(VALIDATION_SCENARIOS)]
        if not len(o) or not len(v):
            continue
        worst = v.groupby("seed")["success_pct"].min()
        speed = pd.to_numeric(o.get("check_speed_err_mps", pd.Series(dtype=float)),
                              errors="coerce")
        at_speed = o["bar_steps"].notna() & (speed <= PAPER_SPEED_ERR_MPS)
        rows.append({
            "recipe": cfg, "seeds": int(o["seed"].nunique()),
            "seeds_at_bar": int(o["bar_steps"].notna().sum()),
            "seeds_at_speed": int(at_speed.sum()),
            "worst_validation_pct": float(worst.min()),
            "mean_validation_pct": float(v["success_pct"].mean()),
        })
    out = pd.DataFrame(rows)
    if not len(out):
        return out
    out["share_at_bar"] = out["seeds_at_bar"] / out["seeds"]
    out["share_at_speed"] = out["seeds_at_speed"] / out["seeds"]
    return out.sort_values(["share_at_bar", "share_at_speed", "worst_validation_pct",
                            "mean_validation_pct"],
                           ascending=False, kind="stable").reset_index(drop=True)


def render_page(df: pd.DataFrame, configs: Sequence[str] | None = None,
                note: str | None = None) -> str:
    """The study's Markdown page: per config, mean and worst seed per scenario, targets, rows.

    Args:
        df: the ``study.csv`` frame.
        configs: recipe order (default: order of appearance).
        note: a paragraph placed under the introduction (e.g. where the runs came from).
    """
    from hgg.model.scenarios import TEST_SCENARIOS, VALIDATION_SCENARIOS
    from hgg.results.paper import TABLE7

    lines = ["# Recipe study", "",
             "Made by `hgg study` (`hgg/experiments/study.py`). Each seed's policy is the one its run's "
             "checks chose, by the training scenario and hgg's validation conditions only "
             "(`callbacks.evaluation.selection_key`); the Table 7 rows were flown after that "
             "choice, on the evaluation seeds of `make eval-all`. Success and violation in %, "
             "miss in m, |V err| in m/s (mean over episodes); `[lo, hi]` is the Wilson 95 % "
             "interval of the success rate.", ""]
    if note:
        lines += [note.strip(), ""]
    order = [c for c in (configs or []) if c in set(df["config"])] or \
        list(dict.fromkeys(df["config"]))
    scen_order = list(TEST_SCENARIOS) + list(VALIDATION_SCENARIOS)
    if len(order) > 1:
        lines += ["## Recipes side by side", "",
                  "One row per recipe and seed (success in %, miss in m, speed in m/s; the "
                  "time to the Optim bar is training time, checks excluded). Recipes are "
                  "chosen between by the validation column; the Table 7 columns were flown "
                  "afterwards and only report.", ""]
        lines += comparison_lines(df, order) + [""]
        choice = recipe_choice(df, order)
        if len(choice):
            speed_rule = "check_speed_err_mps" in df and df["check_speed_err_mps"].notna().any()
            lines += ["### Recipe choice, by the checks and the validation conditions only", "",
                      "| rank | recipe | seeds whose run reached the Optim bar | "
                      + ("seeds kept at the bar within 44 m/s on their check | " if speed_rule
                         else "")
                      + "worst seed's worst validation success | mean validation success |",
                      "|---|---|---|---|---|" + ("---|" if speed_rule else "")]
            for k, r in choice.iterrows():
                lines.append(f"| {k + 1} | {r['recipe']} | {r['seeds_at_bar']} of {r['seeds']} "
                             + (f"| {r['seeds_at_speed']} of {r['seeds']} " if speed_rule
                                else "")
                             + f"| {r['worst_validation_pct']:.2f} % | "
                             f"{r['mean_validation_pct']:.2f} % |")
            lines.append("")
    for cfg in order:
        d = df[df["config"] == cfg]
        seeds = sorted(int(s) for s in d["seed"].unique())
        lines += [f"## {cfg}", "", f"Seeds {', '.join(map(str, seeds))}; "
                  f"{int(d['episodes'].min()) if len(d) else 0} episodes per scenario and seed.", ""]
        lines += ["| scenario | paper success / viol. | mean success / viol. | worst seed: "
                  "success [95 % CI], viol. [95 % CI] | mean miss mean / max | worst miss max "
                  "| worst CEP50 / CEP90 | mean abs(V err) (signed) |",
                  "|---|---|---|---|---|---|---|---|"]
        for scen in scen_order:
            g = d[d["scenario"] == scen]
            if not len(g):
                continue
            w = g.sort_values(["success_pct", "violation_pct"], ascending=[True, False]).iloc[0]
            paper = TABLE7.get(scen)
            ptxt = f"{paper[9]:g} / {paper[10]:g}" if paper else "(validation)"
            lines.append(
                f"| {scen} | {ptxt} | {g['success_pct'].mean():.2f} / "
                f"{g['violation_pct'].mean():.2f} | seed {int(w['seed'])}: "
                f"{w['success_pct']:.2f} [{w['success_lo95']:.2f}, {w['success_hi95']:.2f}], "
                f"{w['violation_pct']:.2f} [{_fmt(w['violation_lo95'], 2)}, "
                f"{_fmt(w['violation_hi95'], 2)}] | {_fmt(g['miss_mean_m'].mean())} / "
                f"{_fmt(g['miss_max_m'].mean())} | {_fmt(g['miss_max_m'].max())} | "
                f"{_fmt(g['cep50_m'].max())} / {_fmt(g['cep90_m'].max())} | "
                f"{_fmt(g['speed_err_mean_mps'].mean())} "
                f"({_fmt(g['speed_err_signed_mps'].mean())}) |")
        lines += ["", "Targets (issue 12), against the worst seed:", "",
                  "| target | goal | result |", "|---|---|---|"]
        lines += _target_lines(d)
        lines += ["", "Per seed (success % / violations % / miss mean m / miss max m):", ""]
        head = "| scenario | " + " | ".join(f"seed {s}" for s in seeds) + " |"
        lines += [head, "|---|" + "---|" * len(seeds)]
        for scen in scen_order:
            g = d[d["scenario"] == scen].set_index("seed")
            if not len(g):
                continue
            cells = []
            for s in seeds:
                if s in g.index:
                    r = g.loc[s]
                    cells.append(f"{r['success_pct']:.2f} / {r['violation_pct']:.2f} / "
                                 f"{_fmt(r['miss_mean_m'])} / {_fmt(r['miss_max_m'])}")
                else:
                    cells.append("")
            lines.append(f"| {scen} | " + " | ".join(cells) + " |")
        o = d[d["scenario"] == "Optim"].set_index("seed")
        if len(o):
            lines += ["", "Training (env steps and training wall time, checks excluded):", "",
                      "| seed | chosen policy | first check at the Optim bar | whole run |",
                      "|---|---|---|---|"]
            for s in seeds:
                if s not in o.index:
                    continue
                r = o.loc[s]
                bar = ("never" if r["bar_steps"] != r["bar_steps"] or r["bar_steps"] is None
                       else f"{float(r['bar_steps']) / 1e6:.2f}M, {_fmt(r['bar_wall_s'])} s")
                lines.append(f"| {s} | {float(r['train_steps']) / 1e6:.2f}M, "
                             f"{_fmt(r['train_wall_s'])} s | {bar} | "
                             f"{float(r['run_steps']) / 1e6:.2f}M, {_fmt(r['run_wall_s'])} s |")
        lines.append("")
    return "\n".join(lines) + "\n"


# -- command line ------------------------------------------------------------------------------
def add_arguments(p: argparse.ArgumentParser) -> None:
    """Arguments of ``hgg study``."""
    p.add_argument("--config", action="append", required=True,
                   help="training config (repeat for several recipes)")
    p.add_argument("--seeds", default="0,1,2,3,4", help="training seeds: 0,1,2 or 0-4")
    p.add_argument("--episodes", type=int, default=2000, help="test episodes per scenario")
    p.add_argument("--out", required=True, help="study folder (study.csv, README.md)")
    p.add_argument("--runs-dir", default=None, help="where runs go (default OUT/runs)")
    p.add_argument("--jobs", type=int, default=None, help="parallel jobs (default: cores)")
    p.add_argument("--backend", choices=("process", "ray"), default="process")
    p.add_argument("--ray-address", default=None, help="Ray cluster address (backend ray)")
    p.add_argument("--eval-seed", type=int, default=0,
                   help="user seed of the test episodes (default 0, as make eval-all)")
    p.add_argument("--n-timesteps", type=float, default=None, help="override n_timesteps")
    p.add_argument("--chunk-size", type=int, default=None, help="episodes per batched env")
    p.add_argument("--no-progress", action="store_true", help="no progress display")
    p.add_argument("--note", default=None, help="a paragraph for the page (provenance, etc.)")
    p.add_argument("--rows-from", action="append", default=[], metavar="RUNS_DIR",
                   help="another runs folder whose finished jobs are taken, not run again "
                        "(repeatable)")
    p.add_argument("--report", action="store_true",
                   help="train and test nothing: write the page from the finished jobs")


def run(args: argparse.Namespace) -> int:
    """Run ``hgg study``."""
    from hgg.learn.config import ConfigError, load_config

    try:
        seeds = parse_seeds(args.seeds)
        if args.episodes < 1:
            raise ValueError(f"--episodes must be >= 1, got {args.episodes}")
        if args.jobs is not None and args.jobs < 1:
            raise ValueError(f"--jobs must be >= 1, got {args.jobs}")
        if args.eval_seed < 0:
            raise ValueError(f"--eval-seed must be >= 0, got {args.eval_seed}")
        for c in args.config:
            load_config(c)
        stems = [Path(c).stem for c in args.config]
        if len(set(stems)) != len(stems):
            raise ValueError(f"--config: two configs share a file stem ({stems}); rename one")
        out = Path(args.out)
        if out.exists() and not out.is_dir():
            raise ValueError(f"--out {out}: exists and is not a folder")
        for d in args.rows_from:
            if not Path(d).is_dir():
                raise ValueError(f"--rows-from {d}: no such folder")
    except (ConfigError, ValueError, FileNotFoundError) as exc:
        print(f"hgg study: error: {exc}", file=sys.stderr)
        return 2
    import signal

    def stop(signum: int, frame: Any) -> None:
        raise KeyboardInterrupt

    # SIGTERM, and SIGINT where a background shell ignores it, stop the study as Ctrl-C does.
    signal.signal(signal.SIGTERM, stop)
    if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
        signal.signal(signal.SIGINT, stop)
    try:
        study(args.config, seeds, args.episodes, out, args.runs_dir, args.jobs, args.backend,
              args.eval_seed, None if args.n_timesteps is None else int(args.n_timesteps),
              progress=not args.no_progress, chunk_size=args.chunk_size,
              ray_address=args.ray_address, note=args.note, rows_from=args.rows_from,
              report=args.report)
    except NothingToReport as exc:
        print(f"hgg study: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("hgg study: interrupted; run the same command again to continue", file=sys.stderr)
        return 130
    except JobsFailed as exc:
        print(f"hgg study: error: {exc}; the other jobs are in {out / 'study.csv'}",
              file=sys.stderr)
        return 1
    print(f"hgg study: wrote {out / 'study.csv'} and {out / 'README.md'}")
    return 0
