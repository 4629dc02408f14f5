"""Both study backends report a failed job the same way: one line, the other jobs go on, and
the study ends with JobsFailed (``hgg study``: exit 1, the other jobs' rows written).

The jobs here do not train: the worker entry is replaced by :func:`fake_entry`, a function of
this module that the workers (spawned processes, Ray workers) import by name.
"""

from __future__ import annotations

import os
from pathlib import Path

import pandas as pd
import pytest
from test_study import _tiny_config

from hgg.cli import main
from hgg.experiments.study import STUDY_COLUMNS, Job, JobsFailed, study
from hgg.experiments.study.jobs import failure_line
from hgg.experiments.study.ray_backend import task_error

TESTS_DIR = str(Path(__file__).resolve().parent)
FAILING_SEED = 1


def fake_entry(job: Job, runs_dir: str, episodes: int, *_rest: object) -> list[dict]:
    """A job that fails at once for :data:`FAILING_SEED` and otherwise returns made-up rows."""
    if job.seed == FAILING_SEED:
        raise ValueError(f"no luck for seed {job.seed}\nsecond line of the message")
    return [{c: 1.0 for c in STUDY_COLUMNS} | {"config": job.name, "seed": job.seed,
                                               "scenario": "Optim", "episodes": episodes}]


@pytest.fixture
def fake_jobs(monkeypatch):
    """Every backend runs :func:`fake_entry` instead of training."""
    from hgg.experiments.study import pool, ray_backend

    monkeypatch.setattr(pool, "job_entry", fake_entry)
    monkeypatch.setattr(ray_backend, "job_entry", fake_entry)


@pytest.fixture(scope="module")
def local_ray():
    """A local Ray of two CPUs whose workers import this worktree and these tests."""
    ray = pytest.importorskip("ray")
    if not ray.is_initialized():
        ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False,
                 runtime_env={"env_vars": {"PYTHONPATH": os.pathsep.join(
                     [TESTS_DIR, str(Path(TESTS_DIR).parent)])}})
    yield ray
    ray.shutdown()


def _study_lines(err: str, out: Path) -> list[str]:
    """The lines on the failed job, with the study folder's name taken out."""
    return [ln.replace(str(out), "OUT") for ln in err.splitlines()
            if ln.startswith("hgg study: ") and "seed 1" in ln]


def _run_both(tmp_path: Path, backend: str, capsys) -> tuple[int, list[str], pd.DataFrame]:
    cfg = _tiny_config(tmp_path / "tiny.yml")
    out = tmp_path / f"study_{backend}"
    rc = main(["study", "--config", str(cfg), "--seeds", "0-2", "--episodes", "2",
               "--out", str(out), "--jobs", "2", "--backend", backend, "--no-progress"])
    err = capsys.readouterr().err
    return rc, _study_lines(err, out), pd.read_csv(out / "study.csv")


@pytest.mark.slow  # a local Ray's start and its workers' imports: about a minute here
def test_a_failed_job_reads_the_same_on_both_backends(tmp_path, capsys, fake_jobs, local_ray):
    got = {b: _run_both(tmp_path, b, capsys) for b in ("process", "ray")}
    for backend, (rc, _lines, df) in got.items():
        assert rc == 1, backend
        # the other jobs went on and were written
        assert sorted(df["seed"]) == [0, 2], backend
    # the failure as the job raised it: its own exception type, not Ray's wrapper
    report = "tiny seed 1: ValueError: no luck for seed 1"
    proc, ray_ = got["process"][1], got["ray"][1]
    assert proc == ray_, (proc, ray_)
    assert any(ln.startswith(f"hgg study: {report}") for ln in proc)
    final = [ln for ln in proc if ln.startswith("hgg study: error: 1 job(s) failed: ")]
    assert len(final) == 1 and final[0].endswith("; the other jobs are in OUT/study.csv")
    assert "Traceback" not in "\n".join(ray_) and "RayTaskError" not in "\n".join(ray_)


@pytest.mark.slow
def test_ray_study_raises_jobs_failed_after_the_other_jobs(tmp_path, fake_jobs, local_ray):
    cfg = _tiny_config(tmp_path / "tiny.yml")
    with pytest.raises(JobsFailed) as info:
        study([str(cfg)], [0, 1], episodes=2, out=tmp_path / "s", jobs=2, backend="ray",
              n_timesteps=1024, progress=False)
    assert info.value.failures == [failure_line(Job(str(cfg), 1), ValueError(
        "no luck for seed 1\nsecond line of the message"))]
    df = pd.read_csv(tmp_path / "s" / "study.csv")
    assert list(df["seed"]) == [0]


class _FakeRayTaskError(Exception):
    """Shaped as ray.exceptions.RayTaskError: the remote traceback as text, the cause kept."""

    def __init__(self, cause: BaseException | None) -> None:
        super().__init__("ray::job_entry() (pid=1)\n  File ...\nValueError: boom")
        self.cause = cause


def test_task_error_unwraps_the_jobs_own_exception():
    cause = FileNotFoundError("tiny.yml")
    assert task_error(_FakeRayTaskError(cause)) is cause
    lost = task_error(_FakeRayTaskError(None))  # no cause: the first line only
    assert "\n" not in str(lost) and "_FakeRayTaskError: ray::job_entry()" in str(lost)
    plain = RuntimeError("worker died")
    assert task_error(plain) is plain
