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

The package, one module per job: :mod:`~hgg.experiments.study.jobs` (the job model, its
folder and outcome), :mod:`~hgg.experiments.study.runner` (one job: train, select, test),
:mod:`~hgg.experiments.study.worker` (a worker process around its job),
:mod:`~hgg.experiments.study.scheduler` (:func:`study`: what to run, the study folder),
:mod:`~hgg.experiments.study.pool` and :mod:`~hgg.experiments.study.ray_backend` (the two
backends), :mod:`~hgg.experiments.study.progress` (the display) and
:mod:`~hgg.experiments.study.page` (``README.md``). The command line is
:mod:`hgg.cli.study`.
"""

from __future__ import annotations

from hgg.experiments.study.jobs import (
    STUDY_COLUMNS,
    TARGETS,
    Job,
    JobsFailed,
    NothingToReport,
    job_dir,
    parse_seeds,
)
from hgg.experiments.study.page import comparison_lines, recipe_choice, render_page
from hgg.experiments.study.runner import run_job
from hgg.experiments.study.scheduler import study

__all__ = ["STUDY_COLUMNS", "TARGETS", "Job", "JobsFailed", "NothingToReport", "comparison_lines",
           "job_dir", "parse_seeds", "recipe_choice", "render_page", "run_job", "study"]
