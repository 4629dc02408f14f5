"""Provenance that identifies the code: git commit, dirty flag, repository-relative paths."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

from hgg.common.provenance import provenance
from hgg.common.repo import REPO_ROOT, git_state, relativise, repo_relative

ROOT = Path(__file__).resolve().parent.parent


def test_paths_inside_the_repository_are_written_relative(tmp_path) -> None:
    root = tmp_path / "repo"
    (root / "models").mkdir(parents=True)
    inside = str(root / "models" / "p")
    assert repo_relative(inside, root) == "models/p"
    assert repo_relative(root, root) == "."
    assert repo_relative("/elsewhere/x", root) == "/elsewhere/x"
    assert repo_relative("already/relative", root) == "already/relative"
    rec = {"cmd": ["hgg", "eval", "--out", str(root / "r"), f"--model={inside}"],
           "model_path": inside, "n": 3, "nested": {"p": Path(inside)}}
    assert relativise(rec, root) == {
        "cmd": ["hgg", "eval", "--out", "r", "--model=models/p"],
        "model_path": "models/p", "n": 3, "nested": {"p": "models/p"},
    }


@pytest.mark.skipif(REPO_ROOT is None or shutil.which("git") is None, reason="not a git checkout")
def test_results_provenance_has_commit_dirty_flag_and_relative_paths() -> None:
    rec = provenance(model_path=str(ROOT / "models" / "ppo_lstm_optim"))
    head = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "HEAD"], capture_output=True,
                          text=True, check=True).stdout.strip()
    assert rec["git_commit"] == head and isinstance(rec["git_dirty"], bool)
    assert rec["model_path"] == "models/ppo_lstm_optim"


def test_dirty_flag_follows_tracked_files_only(tmp_path) -> None:
    if shutil.which("git") is None:
        pytest.skip("no git")
    repo = tmp_path / "r"
    repo.mkdir()

    def git(*args: str) -> None:
        subprocess.run(["git", "-C", str(repo), *args], check=True, capture_output=True)

    git("init", "-q")
    (repo / "a.txt").write_text("1\n")
    git("add", "a.txt")
    git("-c", "user.name=t", "-c", "user.email=t@t", "commit", "-q", "-m", "one")
    clean = git_state(repo)
    assert len(clean["commit"]) == 40 and clean["dirty"] is False
    (repo / "new_result.csv").write_text("x\n")  # untracked output: still clean
    assert git_state(repo)["dirty"] is False
    (repo / "a.txt").write_text("2\n")
    assert git_state(repo) == {"commit": clean["commit"], "dirty": True}
    assert git_state(tmp_path / "nowhere") == {"commit": None, "dirty": None}
