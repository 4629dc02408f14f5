"""Ctrl-C and a killed parent, with real signals on a real ``python -m hgg eval``."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
TESTS = Path(__file__).resolve().parent

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"),
                                reason="reads /proc to find the worker processes")


def _hgg(args: list[str], **env_extra: str) -> subprocess.Popen:
    """``python -m hgg ARGS`` as a command typed at a terminal: its own process group, as a
    shell job has, SIGINT at its default, no tracebacks."""
    env = dict(os.environ, **env_extra)
    env.pop("HGG_DEBUG", None)
    return subprocess.Popen(
        [sys.executable, "-m", "hgg", *args], cwd=ROOT, env=env, stdout=subprocess.PIPE,
        stderr=subprocess.PIPE, text=True, start_new_session=True,
        preexec_fn=_as_from_a_terminal)


def _start(out: Path, workers: int, flying: Path) -> subprocess.Popen:
    # Far more episodes than the test waits for, in small chunks, with a torch-free
    # stand-in controller, so the signal lands while chunks are being flown. The stand-in
    # touches flying/<pid> in each process that flies once its kernel is compiled.
    return _hgg(["eval", "--scenarios", "Optim", "--episodes", "50000", "--chunk-size", "20",
                 "--workers", str(workers), "--controller", "test_evaluate:make_marked_prop",
                 "--out", str(out), "--no-progress", "--trajectory", "none"],
                PYTHONPATH=str(TESTS), HGG_TEST_FLYING=str(flying))


def _as_from_a_terminal() -> None:
    """In the child before exec: SIGINT handled by default and not blocked, as a terminal job has.

    A child inherits an ignored or blocked SIGINT from its parent, and Python then installs
    no Ctrl-C handler (a background job of a shell is meant to ignore Ctrl-C). Some tests of
    the suite run in processes whose SIGINT state is not the default; the runs here model a
    command typed at a terminal.
    """
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})


def _sigint_masks(pid: int) -> dict[str, int]:
    """The SigBlk and SigIgn masks of /proc/<pid>/status (bit value 2 is SIGINT)."""
    fields = (ln.split() for ln in Path(f"/proc/{pid}/status").read_text().splitlines())
    return {f[0].rstrip(":"): int(f[1], 16) for f in fields if f and f[0] in ("SigBlk:", "SigIgn:")}


def _wait_flying(p: subprocess.Popen, flying: Path, n: int, timeout: float = 240.0) -> None:
    """Wait until ``n`` processes fly episodes: past imports and numba's compiler.

    A process inside the compiler runs no Python until the compiler returns, so it can act
    on no signal; on a fresh machine under load that can take tens of seconds. The tests
    time the signal, not the compiler.
    """
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        assert p.poll() is None, p.communicate()
        if len(list(flying.iterdir())) >= n:
            return
        time.sleep(0.1)
    raise AssertionError(f"fewer than {n} processes were flying after {timeout} s")


def _stat(pid: int) -> list[str] | None:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return None


def _children(pid: int) -> list[int]:
    out = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            st = _stat(int(d.name))
            if st is not None and int(st[1]) == pid:
                out.append(int(d.name))
    return out


def _running(pid: int) -> bool:
    st = _stat(pid)
    return st is not None and st[0] != "Z"  # a zombie has ended; only its entry remains


def _wait_for_workers(p: subprocess.Popen, n: int, timeout: float = 90.0) -> list[int]:
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        assert p.poll() is None, p.communicate()
        kids = _children(p.pid)
        if len(kids) >= n:
            return kids
        time.sleep(0.1)
    raise AssertionError("the workers did not start")


def _wait_gone(pids: list[int], timeout: float) -> list[int]:
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        alive = [q for q in pids if _running(q)]
        if not alive:
            return []
        time.sleep(0.1)
    return [q for q in pids if _running(q)]


@pytest.mark.parametrize("workers", [1, 2])
def test_ctrl_c_ends_eval_within_2_s_with_130(tmp_path, tmp_path_factory, workers):
    out, flying = tmp_path / "run", tmp_path_factory.mktemp("flying")
    p = _start(out, workers, flying)
    try:
        kids = _wait_for_workers(p, workers) if workers > 1 else []
        _wait_flying(p, flying, workers)  # in the parent (1) or in every worker (2)
        time.sleep(0.5)
        assert p.poll() is None
        # SIGINT neither blocked nor ignored in the run
        masks = _sigint_masks(p.pid)
        assert len(masks) == 2 and all(m & 2 == 0 for m in masks.values()), \
            (masks, "pytest:", _sigint_masks(os.getpid()))
        t0 = time.monotonic()
        os.killpg(p.pid, signal.SIGINT)  # what a terminal's Ctrl-C does
        _, err = p.communicate(timeout=30)
        took = time.monotonic() - t0
    finally:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
            p.communicate()
    assert p.returncode == 130, err
    assert err.strip().splitlines() == ["hgg eval: interrupted; nothing was written for the "
                                        "unfinished work"], err
    assert took < 2.0, took
    assert not out.exists()
    assert list(tmp_path.iterdir()) == []  # no staging folder left either
    assert _wait_gone(kids, 2.0) == []


def test_workers_exit_when_the_parent_is_killed(tmp_path, tmp_path_factory):
    out, flying = tmp_path / "run", tmp_path_factory.mktemp("flying")
    p = _start(out, 2, flying)
    try:
        kids = _wait_for_workers(p, 2)
        _wait_flying(p, flying, 2)
        os.kill(p.pid, signal.SIGKILL)  # the parent alone: no clean-up code can run
        p.wait(timeout=10)
        assert _wait_gone(kids, 5.0) == []
    finally:
        if p.poll() is None:
            p.kill()
        p.communicate()
    # The killed run left its staging folder; the next run in the same place removes it.
    assert not out.exists()
    stale = [q.name for q in tmp_path.iterdir()]
    assert len(stale) == 1 and stale[0].startswith(".run.hgg-tmp-")
    from hgg.cli import main as cli_main

    assert cli_main(["eval", "--scenarios", "Ideal", "--episodes", "1", "--controller",
                     "test_evaluate:make_prop", "--out", str(out), "--no-progress"]) == 0
    assert [q.name for q in tmp_path.iterdir()] == ["run"]


def test_ctrl_c_stops_a_study_with_130_and_the_run_keeps_a_checkpoint(tmp_path):
    """Ctrl-C to a study's process group while a job trains: exit 130, and the job's run
    saves a checkpoint and marks its segment interrupted, so the same command continues."""
    import json

    import yaml
    from test_study import _tiny_config

    cfg = _tiny_config(tmp_path / "tiny.yml")
    data = yaml.safe_load(cfg.read_text())
    block = next(iter(data.values()))
    block["n_timesteps"] = 2_000_000  # far more than the test waits for
    cfg.write_text(yaml.safe_dump(data, sort_keys=False))
    out, runs = tmp_path / "study", tmp_path / "runs"
    p = _hgg(["study", "--config", str(cfg), "--seeds", "0", "--episodes", "2", "--out",
              str(out), "--runs-dir", str(runs), "--jobs", "1", "--no-progress"])
    try:
        t0 = time.monotonic()
        while not list(runs.glob("*/seed_0/*/evaluations.jsonl")):  # a check done: training
            assert p.poll() is None, p.communicate()
            # a guard against a hang, not a timing claim: wide, because two cores shared with
            # other work slowed the first check past 240 s once
            assert time.monotonic() - t0 < 600, "the study's job did not start training"
            time.sleep(0.2)
        os.killpg(p.pid, signal.SIGINT)
        _, err = p.communicate(timeout=120)
    finally:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
            p.communicate()
    assert p.returncode == 130, err
    assert "hgg study: interrupted; run the same command again to continue" in err
    (run,) = runs.glob("*/seed_0/*/")
    meta = json.loads((run / "meta.json").read_text())
    assert meta["segments"][-1]["interrupted"] is True
    assert list((run / "checkpoints").glob("*.zip"))
    assert not (run.parent / "result.csv").exists()  # the unfinished job left no result
