"""The job model of a study: a (config, seed) job, its folder, its rows, and what became of it."""

from __future__ import annotations

import json
import sys
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from callbacks.selection import OPTIM_BAR, PAPER_SPEED_ERR_MPS

__all__ = ["STUDY_COLUMNS", "TARGETS", "Job", "JobsFailed", "NothingToReport", "Tally",
           "checks_at_speed_pct",
           "failure_line", "finished_run", "job_dir", "parse_seeds", "run_folder"]

STUDY_COLUMNS: tuple[str, ...] = (
    "config", "seed", "scenario", "episodes", "success_pct", "violation_pct",
    "miss_mean_m", "miss_max_m", "alt_err_mean_m", "speed_err_mean_mps",
    "train_steps", "train_wall_s",
    # beyond the list: the signed speed error, how the policy was chosen, the run
    "speed_err_signed_mps", "success_lo95", "success_hi95",
    "bar_steps", "bar_wall_s", "run_steps", "run_wall_s",
    "violation_lo95", "violation_hi95", "cep50_m", "cep90_m", "alt_err_signed_m",
    "check_speed_err_mps", "checks_at_speed_pct",
)
"""Columns of ``study.csv``. ``train_steps`` and ``train_wall_s``: env steps and training
wall time (checks excluded) up to the chosen policy; ``bar_*``: the same up to the first check
that cleared the Optim bar (:data:`callbacks.evaluation.OPTIM_BAR`; empty if none did);
``run_*``: the whole run. ``success_lo95``/``hi95``, ``violation_lo95``/``hi95``: Wilson
95 % intervals [%]; ``cep50_m``/``cep90_m``: radii holding 50 % and 90 % of the impacts in the
target-centred North-East plane; ``*_signed_*``: signed mean errors (the bias);
``check_speed_err_mps``: mean |V err| of the chosen policy's own Optim check (check seeds,
not the test's), which the rule's speed tier reads (empty in studies before round 7);
``checks_at_speed_pct``: of the run's checks from the first that cleared the Optim bar on,
the share within the paper's mean |V err| on their own check seeds [%], whether the speed
was learned or one check happened on it (:func:`checks_at_speed_pct`; from round 29)."""

TARGETS: dict[str, str] = {
    "Optim": f"success >= {OPTIM_BAR['success_rate'] * 100:g} %, no violations, miss mean <= "
             f"{OPTIM_BAR['miss_mean_m']:g} m and max <= {OPTIM_BAR['miss_max_m']:g} m, "
             f"mean |V err| <= {PAPER_SPEED_ERR_MPS:g} m/s",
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


def checks_at_speed_pct(checks: Sequence[Mapping[str, Any]]) -> float | None:
    """Of a run's checks (``evaluations.jsonl`` rows, in order) from the first that cleared
    the Optim bar on, the share whose mean |V err| is within the paper's 44 m/s [%]; None if
    no check cleared the bar. A run whose late checks all arrive within it has learned the
    speed; one whose kept check is the only one has had it selected (issue 25)."""
    first = next((k for k, c in enumerate(checks) if c.get("bar_met")), None)
    if first is None:
        return None
    late = [float(c["speed_err_mean_mps"]) for c in checks[first:]]
    return 100.0 * sum(v <= PAPER_SPEED_ERR_MPS for v in late) / len(late)


def job_dir(runs_dir: str | Path, job: Job) -> Path:
    """The folder holding a job's run folder and result."""
    return Path(runs_dir) / job.name / f"seed_{job.seed}"


def run_folder(jdir: Path) -> Path | None:
    """The job's run folder (the newest one with a ``meta.json``), or None before its first."""
    runs = sorted(p for p in jdir.glob("*/") if (p / "meta.json").is_file())
    return runs[-1] if runs else None


def finished_run(run: Path, total: int) -> bool:
    """Whether a run's last segment ended uninterrupted at ``total`` env steps or later."""
    meta = json.loads((run / "meta.json").read_text())
    segs = meta.get("segments", [])
    return bool(segs) and not segs[-1].get("interrupted", True) \
        and int(segs[-1].get("end_timesteps", 0)) >= total


def failure_line(job: Job, exc: BaseException) -> str:
    """How a failed job is reported, whichever backend ran it."""
    return f"{job.name} seed {job.seed}: {type(exc).__name__}: {exc}"


class Tally:
    """What became of each job of a backend's run: its state for the display, the rows of
    the jobs done (handed to ``finished`` at once) and the failures.

    One job's failure must not lose the others: it is reported as one line when it happens,
    and :meth:`close` raises :class:`JobsFailed` once every job has ended.
    """

    def __init__(self, finished: Callable[[Job, list[dict[str, Any]]], None]) -> None:
        self.state: dict[Job, str] = {}
        self.failures: list[str] = []
        self._finished = finished

    def done(self, job: Job, rows: list[dict[str, Any]]) -> None:
        """A job ended with its rows."""
        self.state[job] = "done"
        self._finished(job, rows)

    def failed(self, job: Job, exc: BaseException) -> None:
        """A job raised ``exc``; a Ctrl-C in a job stops the study (raised again)."""
        if isinstance(exc, KeyboardInterrupt):
            raise exc
        self.state[job] = "failed"
        self.failures.append(failure_line(job, exc))
        print(f"hgg study: {self.failures[-1]}", file=sys.stderr, flush=True)

    def close(self) -> None:
        """Raise :class:`JobsFailed` if any job failed."""
        if self.failures:
            raise JobsFailed(self.failures)
