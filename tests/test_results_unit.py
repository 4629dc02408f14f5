"""Results folders are written as a unit: staged beside, swapped in, hgg's own files only."""

from __future__ import annotations

import json
import os
import stat
import subprocess
import sys

import pandas as pd
import pytest

from hgg.cli import main as cli_main
from hgg.common import results_folder as io_utils
from hgg.common.atomic import atomic_write_text
from hgg.common.results_folder import ResultsFolder


def _eval(out, *extra):
    return cli_main(["eval", "--scenarios", "Ideal,Optim", "--episodes", "2", "--controller",
                     "test_evaluate:make_prop", "--out", str(out), "--no-progress", *extra])


def _dead_pid() -> int:
    p = subprocess.Popen([sys.executable, "-c", "pass"])
    p.wait()
    return p.pid


def test_rerun_replaces_hgg_files_and_keeps_the_users(tmp_path):
    out = tmp_path / "run"
    assert _eval(out) == 0
    assert (out / "trajectory.csv").exists()
    (out / "notes.txt").write_text("mine")
    (out / "sub").mkdir()
    (out / "sub" / "more.txt").write_text("mine too")
    assert _eval(out, "--trajectory", "none") == 0
    assert not (out / "trajectory.csv").exists()  # the older run's file is gone
    assert (out / "notes.txt").read_text() == "mine"
    assert (out / "sub" / "more.txt").read_text() == "mine too"
    prov = json.loads((out / "provenance.json").read_text())
    assert "notes.txt" not in prov["files"] and "episodes.csv" in prov["files"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]


def test_files_follow_the_umask(tmp_path):
    old = os.umask(0o027)
    try:
        assert _eval(tmp_path / "run") == 0
        atomic_write_text(tmp_path / "page.md", "x\n")
    finally:
        os.umask(old)
    for f in ("run/episodes.csv", "run/provenance.json", "run/table7.md", "page.md"):
        assert stat.S_IMODE((tmp_path / f).stat().st_mode) == 0o640, f
    assert stat.S_IMODE((tmp_path / "run").stat().st_mode) == 0o750


def test_a_failed_run_leaves_the_previous_results(tmp_path, monkeypatch):
    out = tmp_path / "run"
    assert _eval(out) == 0
    before = (out / "episodes.csv").read_bytes()
    import hgg.evaluation.writers as writers

    def interrupted(*_a, **_k):
        raise KeyboardInterrupt

    monkeypatch.setattr(writers, "record_trajectory", interrupted)
    assert _eval(out, "--seed", "3") == 130
    assert (out / "episodes.csv").read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]


def test_leftovers_of_a_killed_run_are_cleaned(tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    (out / "keep.txt").write_text("user")
    pid = _dead_pid()
    stage = tmp_path / f".run.hgg-tmp-{pid}-abc"
    stage.mkdir()
    (stage / "episodes.csv").write_text("half")
    # the old contents of a swap that was killed before they were retired
    old = tmp_path / f".run.hgg-old-{pid}-def"
    old.mkdir()
    (old / "episodes.csv").write_text("old")
    (old / "user.txt").write_text("user's")
    (old / "provenance.json").write_text(json.dumps({"files": ["episodes.csv",
                                                                "provenance.json"]}))
    tmp_file = tmp_path / f".page.md.hgg-tmp-{pid}-x.tmp.md"
    tmp_file.write_text("")
    alive = tmp_path / f".run.hgg-tmp-{os.getpid()}-live"  # another run still writing
    alive.mkdir()
    with ResultsFolder(out) as f:
        (f.path / "episodes.csv").write_text("new")
        f.commit({"label": "test"})
    atomic_write_text(tmp_path / "page.md", "x\n")
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == [alive.name, "page.md", "run"]
    assert (out / "user.txt").read_text() == "user's"
    assert (out / "keep.txt").read_text() == "user"
    assert (out / "episodes.csv").read_text() == "new"


def test_a_legacy_folder_without_manifest(tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    for name in ("episodes.csv", "trajectory.csv", "table7.md", "provenance.json", "mine.csv"):
        (out / name).write_text("old")
    with ResultsFolder(out) as f:
        (f.path / "episodes.csv").write_text("new")
        f.commit({})
    assert sorted(p.name for p in out.iterdir()) == ["episodes.csv", "mine.csv",
                                                     "provenance.json"]


def test_a_user_file_in_hggs_way_is_kept_aside(tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    (out / "episodes.csv").write_text("old")
    (out / "provenance.json").write_text(json.dumps({"files": ["provenance.json"]}))
    with ResultsFolder(out) as f:
        (f.path / "episodes.csv").write_text("new")
        f.commit({})
    assert (out / "episodes.csv").read_text() == "new"
    assert (out / "episodes.csv.orig").read_text() == "old"


def test_another_commands_results_inside_are_kept(tmp_path):
    """``make robustness`` writes results/robustness (its own manifest) inside the folder
    ``make eval-all`` replaces as a whole; a new eval-all replaces its own files only."""
    out = tmp_path / "results"
    with ResultsFolder(out) as f:
        (f.path / "tables").mkdir()
        (f.path / "tables" / "table7.md").write_text("old")
        f.commit({})
    with ResultsFolder(out / "robustness") as f:  # the sweep's folder, its own run
        (f.path / "curves.csv").write_text("sweep")
        f.commit({})
    with ResultsFolder(out) as f:
        (f.path / "tables").mkdir()
        (f.path / "tables" / "table7.md").write_text("new")
        f.commit({})
    assert (out / "tables" / "table7.md").read_text() == "new"
    assert (out / "robustness" / "curves.csv").read_text() == "sweep"
    assert json.loads((out / "robustness" / "provenance.json").read_text())["files"] == \
        ["curves.csv", "provenance.json"]


@pytest.mark.parametrize("exchange", [True, False])
def test_both_swap_methods(tmp_path, monkeypatch, exchange):
    if not exchange:
        monkeypatch.setattr(io_utils, "_exchange", lambda a, b: False)
    out = tmp_path / "run"
    for k in range(2):
        with ResultsFolder(out) as f:
            pd.DataFrame({"k": [k]}).to_csv(f.path / "episodes.csv", index=False)
            f.commit({})
    assert pd.read_csv(out / "episodes.csv").k.tolist() == [1]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]
