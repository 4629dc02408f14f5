"""The verdict a training run ends with: the kept check against the paper's Optim bar."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from hgg.learn.verdict import kept_check, verdict

# a check as callbacks.evaluation.DeterministicEvalCallback logs it (Optim, check seeds)
GOOD = {"timesteps": 3_260_416, "episodes": 500.0, "success_rate": 1.0, "violation_rate": 0.0,
        "miss_mean_m": 41.0, "miss_max_m": 98.0, "speed_err_mean_mps": 19.6}


def test_a_check_within_every_figure_meets_the_bar():
    v = verdict(GOOD)
    assert v["meets_bar"] is True and v["misses"] == []
    assert v["line"].startswith("verdict: the kept check (500 Optim episodes on check seeds, "
                                "step 3,260,416) meets")


def test_each_figure_that_misses_is_named_with_its_gap():
    # the Xeon run of issue 25: 94 m/s; and, say, two failures in 500 and one violation
    slow = GOOD | {"speed_err_mean_mps": 94.0, "success_rate": 0.996, "violation_rate": 0.002}
    v = verdict(slow)
    assert v["meets_bar"] is False
    by = {m["figure"]: m for m in v["misses"]}
    assert set(by) == {"success", "violations", "mean abs(V err)"}
    assert by["mean abs(V err)"]["by"] == pytest.approx(50.0)  # 94 - 44 m/s
    assert by["success"]["value"] == pytest.approx(99.6) and by["success"]["bar"] == 99.9
    assert by["success"]["by"] == pytest.approx(0.3)
    assert by["violations"]["by"] == pytest.approx(0.2)  # per cent above 0
    assert "mean abs(V err) 94 m/s (bar 44 m/s, off by 50 m/s)" in v["line"]
    assert "make train SEED=" in v["line"] and "make study" in v["line"]
    assert "r39_surplus_harsh" in v["line"]  # the speed misses: what the study found
    wide = verdict(GOOD | {"miss_max_m": 150.0})  # the speed is fine: no speed advice
    assert wide["meets_bar"] is False and "r39_surplus_harsh" not in wide["line"]
    # the limits themselves pass: >= for success, <= for the rest
    edge = GOOD | {"success_rate": 0.999, "miss_mean_m": 47.0, "miss_max_m": 135.0,
                   "speed_err_mean_mps": 44.0}
    assert verdict(edge)["meets_bar"] is True
    assert [m["figure"] for m in verdict(edge | {"miss_max_m": 135.5})["misses"]] == ["max miss"]


def test_no_check_gives_no_verdict_on_the_bar():
    v = verdict(None)
    assert v["meets_bar"] is None and "no check" in v["line"]


def test_a_run_checked_on_another_scenario_is_not_judged_against_the_optim_bar():
    slow = GOOD | {"success_rate": 0.352, "speed_err_mean_mps": 300.0}
    v = verdict(slow, "Train-Routes-8%")
    assert v["meets_bar"] is None and v["misses"] == []
    assert "500 Train-Routes-8% episodes" in v["line"] and "35.2 %" in v["line"]
    assert "not judged" in v["line"] and "Optim episodes" not in v["line"]
    assert v["check"]["scenario"] == "Train-Routes-8%"


def test_the_kept_check_is_the_last_one_marked_best(tmp_path: Path):
    assert kept_check(tmp_path) is None
    rows = [GOOD | {"timesteps": 1, "best": True}, GOOD | {"timesteps": 2, "best": False},
            GOOD | {"timesteps": 3, "best": True}, GOOD | {"timesteps": 4}]
    (tmp_path / "evaluations.jsonl").write_text("".join(json.dumps(r) + "\n" for r in rows))
    assert kept_check(tmp_path)["timesteps"] == 3


def test_a_finished_run_writes_its_verdict_and_prints_it_last(tmp_path, capsys):
    from _configs import small_main_config

    from hgg.cli import main

    cfg = small_main_config(tmp_path / "small.yml", [
        {"callbacks.evaluation.DeterministicEvalCallback":
            {"eval_freq": 1024, "n_episodes": 2, "seed": 1_000_000, "verbose": 0}}],
        n_timesteps=1024)
    assert main(["train", "--config", str(cfg), "--runs-dir", str(tmp_path / "runs"),
                 "--no-progress", "--seed", "1"]) == 0
    last = capsys.readouterr().out.strip().splitlines()[-1]
    (run,) = (tmp_path / "runs").iterdir()
    meta = json.loads((run / "meta.json").read_text())
    # 1024 steps of training cannot reach the bar: the verdict says so, figure by figure
    assert meta["verdict"]["meets_bar"] is False and meta["verdict"]["misses"]
    assert last == meta["verdict"]["line"] and last.startswith("verdict: the kept check (2 ")
