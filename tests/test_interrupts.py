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


def _start(out: Path, workers: int) -> subprocess.Popen:
    # Far more episodes than the test waits for, in small chunks, with a torch-free
    # stand-in controller, so the signal lands while chunks are being flown.
    env = dict(os.environ, PYTHONPATH=str(TESTS))
    env.pop("HGG_DEBUG", None)
    return subprocess.Popen(
        [sys.executable, "-m", "hgg", "eval", "--scenarios", "Optim", "--episodes", "50000",
         "--chunk-size", "20", "--workers", str(workers), "--controller",
         "test_evaluate:make_prop", "--out", str(out), "--no-progress", "--trajectory", "none"],
        cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        start_new_session=True)  # its own process group, as a shell job has


@pytest.fixture(scope="module", autouse=True)
def _compiled_kernel(tmp_path_factory) -> None:
    """Fly a few episodes on two workers first, so numba's cache holds the kernel before any signal is sent.

    On a fresh machine the workers would otherwise spend their first ~15 s compiling it, and
    a worker inside the compiler does not run its parent watcher until the compiler returns.
    """
    out = tmp_path_factory.mktemp("warm") / "run"
    env = dict(os.environ, PYTHONPATH=str(TESTS))
    subprocess.run(
        [sys.executable, "-m", "hgg", "eval", "--scenarios", "Optim", "--episodes", "40",
         "--chunk-size", "20", "--workers", "2", "--controller", "test_evaluate:make_prop",
         "--out", str(out), "--no-progress", "--trajectory", "none"],
        cwd=ROOT, env=env, capture_output=True, text=True, timeout=300, check=True)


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
def test_ctrl_c_ends_eval_within_2_s_with_130(tmp_path, workers):
    out = tmp_path / "run"
    p = _start(out, workers)
    try:
        kids = _wait_for_workers(p, workers) if workers > 1 else []
        time.sleep(3.0)  # well into the episodes (imports and the first chunks are done)
        assert p.poll() is None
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


def test_workers_exit_when_the_parent_is_killed(tmp_path):
    out = tmp_path / "run"
    p = _start(out, 2)
    try:
        kids = _wait_for_workers(p, 2)
        time.sleep(1.0)
        os.kill(p.pid, signal.SIGKILL)  # the parent alone: no clean-up code can run
        p.wait(timeout=10)
        # Usually well under a second. The bound allows for a worker still inside numba's
        # compiler (a cold cache under a busy test run): its watcher runs when it returns.
        assert _wait_gone(kids, 30.0) == []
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
