"""``hgg study`` on a tiny budget; the selection rule; validation conditions stay off Table 6."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd
import pytest
import yaml

from callbacks.evaluation import DeterministicEvalCallback, meets_bar, selection_key
from hgg.experiments.study import STUDY_COLUMNS, parse_seeds, render_page
from hgg.model.scenarios import (
    ROUTE_SCENARIOS,
    ROUTE_VALIDATION_SCENARIOS,
    SCENARIOS,
    TEST_SCENARIOS,
    VALIDATION_SCENARIOS,
    VALIDATION_SEED,
    get_scenario,
)
from hgg.results.stats import wilson

ENV = "hgg/HypersonicGlide-v0"


def _tiny_config(path: Path) -> Path:
    block = {
        "n_envs": 4, "n_timesteps": 1024, "policy": "hgg.learn.policies.FusedLstmPolicy",
        "normalize": {"norm_obs": True, "norm_reward": True},
        "n_steps": 128, "batch_size": 256, "n_epochs": 1, "learning_rate": 1.0e-3,
        "policy_kwargs": {"lstm_hidden_size": 8, "critic_hidden_size": 4,
                          "net_arch": {"pi": [8], "vf": [4]}},
        "env_kwargs": {"scenario": "Optim"},
        "callback": [{"callbacks.evaluation.DeterministicEvalCallback": {
            "eval_freq": 512, "n_episodes": 3, "validation": list(VALIDATION_SCENARIOS),
            "val_episodes": 3, "verbose": 0}}],
    }
    path.write_text(yaml.safe_dump({ENV: block}, sort_keys=False))
    return path


# -- validation conditions ---------------------------------------------------------------------
def test_validation_conditions_are_not_table6_rows_and_keep_the_seed_blocks() -> None:
    assert not set(VALIDATION_SCENARIOS) & set(TEST_SCENARIOS)
    names = list(SCENARIOS)
    # appended after every named scenario of the paper, so the evaluation seed blocks of the
    # others stay; the wide-range training scenario came later still
    assert names.index("SN=1-E") == 15
    assert names[16:20] == list(VALIDATION_SCENARIOS[:4])
    # the wide-range training scenario came next, and round 26's condition after it
    assert names[20:22] == ["Train-Range6000-9500", "Val-Range6750-PV7"]
    # then the route scenarios (issue 22): test rows, their validation conditions, training
    assert names[22:] == [*ROUTE_SCENARIOS, *ROUTE_VALIDATION_SCENARIOS[:4], "Train-Routes",
                          "Val-Lateral-6%", "Train-Routes-8%"]
    assert not set(ROUTE_VALIDATION_SCENARIOS) & set(ROUTE_SCENARIOS)
    assert VALIDATION_SCENARIOS[4:] == ("Val-Range6750-PV7",)
    assert get_scenario("Val-Range6750").mission.range_m == 6750.0e3
    both = get_scenario("Val-Range6750-PV7")
    assert both.mission.range_m == 6750.0e3
    assert (both.randomisation.lift_var, both.randomisation.drag_var,
            both.randomisation.density_var) == pytest.approx((0.07, 0.07, 0.07))
    assert both.replace(name="Val-PV7", range_m=get_scenario("Val-PV7").mission.range_m) \
        == get_scenario("Val-PV7")
    assert get_scenario("Val-Range7000").mission.range_m == 7000.0e3
    assert get_scenario("Val-PV7").randomisation.lift_var == pytest.approx(0.07)
    d = get_scenario("Val-Divert0.7-600").randomisation
    assert (d.divert_deg, d.divert_time_s) == (0.7, 600.0)
    # seeds: above training (< 1e6), checks (1e6+) and monitors (2e6+), below the 1e7 tests
    assert 3_000_000 <= VALIDATION_SEED < 10_000_000


def test_checkpoint_selection_refuses_test_rows() -> None:
    with pytest.raises(ValueError, match="Table 6 test row"):
        DeterministicEvalCallback(validation=["Short"])
    with pytest.raises(ValueError, match="unknown scenario"):
        DeterministicEvalCallback(validation=["Val-Nope"])
    with pytest.raises(ValueError, match="list"):
        DeterministicEvalCallback(validation="Val-PV7")  # type: ignore[arg-type]


def _summary(success: float, miss: float, val: dict[str, float] | None = None) -> dict:
    s = {"success_rate": success, "violation_rate": 0.0, "miss_mean_m": miss, "miss_max_m": 2 * miss}
    if val is not None:
        s["validation"] = {k: {"success_rate": v} for k, v in val.items()}
    return s


def test_selection_key_prefers_the_policy_that_holds_up_off_nominal() -> None:
    # Without validation: success, then the smaller miss.
    assert selection_key(_summary(1.0, 40)) > selection_key(_summary(1.0, 50))
    assert selection_key(_summary(1.0, 90)) > selection_key(_summary(0.99, 30))
    # With validation: a slightly less accurate policy that keeps its validation success wins...
    a = _summary(1.0, 45, {"Val-Range7000": 0.99, "Val-PV7": 1.0})
    b = _summary(1.0, 38, {"Val-Range7000": 0.90, "Val-PV7": 1.0})
    assert selection_key(a) > selection_key(b)
    # ...but only among policies that fly the training conditions at the bar: success...
    c = _summary(0.99, 45, {"Val-Range7000": 1.0, "Val-PV7": 1.0})
    assert selection_key(b) > selection_key(c)
    # ...and the paper's accuracy (mean 47 m, max 135 m).
    d = _summary(1.0, 60, {"Val-Range7000": 1.0, "Val-PV7": 1.0})
    assert selection_key(b) > selection_key(d)
    # When no check reaches the bar, success on the training conditions comes first.
    e = _summary(1.0, 200, {"Val-Range7000": 0.95, "Val-PV7": 1.0})
    f = _summary(0.99, 200, {"Val-Range7000": 1.0, "Val-PV7": 1.0})
    assert selection_key(e) > selection_key(f)
    # a NaN miss sorts last
    assert selection_key(_summary(1.0, float("nan"))) < selection_key(_summary(1.0, 1e6))


def test_optim_bar() -> None:
    assert meets_bar(_summary(1.0, 40))
    assert not meets_bar(_summary(1.0, 48))
    assert not meets_bar(_summary(1.0, 70))  # max 140 m
    assert not meets_bar({**_summary(1.0, 40), "violation_rate": 0.002})


# -- helpers -----------------------------------------------------------------------------------
def test_parse_seeds() -> None:
    assert parse_seeds("0,1,2") == [0, 1, 2]
    assert parse_seeds("3-5,1") == [1, 3, 4, 5]
    for bad in ("", ",", "a", "5-3", "-1", "900"):
        with pytest.raises(ValueError, match="--seeds"):
            parse_seeds(bad)


def test_wilson_interval() -> None:
    lo, hi = wilson(4961, 5000)  # 99.22 %: about +-0.25 points (issue 9)
    assert lo < 99.22 < hi and 0.2 < (hi - lo) / 2 < 0.3
    lo, hi = wilson(2000, 2000)
    assert hi == pytest.approx(100.0) and 99.7 < lo < 99.9


# -- the command on a tiny budget --------------------------------------------------------------
def test_study_trains_selects_tests_and_continues(tmp_path: Path, capsys) -> None:
    from hgg.cli import main

    cfg = _tiny_config(tmp_path / "tiny.yml")
    out = tmp_path / "study"
    args = ["study", "--config", str(cfg), "--seeds", "0,1", "--episodes", "3", "--out", str(out),
            "--jobs", "2", "--no-progress"]
    assert main(args) == 0
    df = pd.read_csv(out / "study.csv")
    assert list(df.columns) == list(STUDY_COLUMNS)
    scen = list(TEST_SCENARIOS) + list(VALIDATION_SCENARIOS)
    assert len(df) == 2 * len(scen)
    assert set(df["seed"]) == {0, 1} and set(df["config"]) == {"tiny"}
    assert (df["episodes"] == 3).all()
    assert (df["run_steps"] == 1024).all() and df["train_steps"].isin([512, 1024]).all()
    page = (out / "README.md").read_text()
    assert "## tiny" in page and "worst seed" in page and "Targets" in page
    # The chosen policy is the run's best/ check, chosen with validation results.
    run = next((out / "runs" / "tiny" / "seed_0").glob("*/meta.json")).parent
    chosen = json.loads((run / "best" / "policy.json").read_text())["evaluation"]
    assert set(chosen["validation"]) == set(VALIDATION_SCENARIOS)

    # A second call with the same arguments finds everything done and trains nothing.
    capsys.readouterr()
    mtime = (run / "meta.json").stat().st_mtime
    assert main(args) == 0
    assert (run / "meta.json").stat().st_mtime == mtime
    assert "running" not in capsys.readouterr().out
    # A lost study.csv is rebuilt from the jobs' result files, byte for byte.
    before = (out / "study.csv").read_bytes()
    (out / "study.csv").unlink()
    assert main(args) == 0
    assert (out / "study.csv").read_bytes() == before


def test_study_continues_an_interrupted_run(tmp_path: Path) -> None:
    """A job whose run stopped after a checkpoint is resumed, not restarted."""
    from hgg.experiments.study import Job, job_dir, run_job
    from hgg.learn.train import train

    cfg = _tiny_config(tmp_path / "tiny.yml")
    runs = tmp_path / "runs"
    job = Job(str(cfg), 0)
    jdir = job_dir(runs, job)
    # a first segment that ends at 512 of the 1024 steps, as a stopped study leaves it
    first = train(cfg, seed=0, n_timesteps=512, runs_dir=jdir, progress=False, argv=["t"],
                  checkpoint_freq=512)
    meta = json.loads(Path(first["run_dir"], "meta.json").read_text())
    meta["segments"][-1]["interrupted"] = True
    Path(first["run_dir"], "meta.json").write_text(json.dumps(meta))
    rows = run_job(job, str(runs), episodes=2, eval_seed=0)
    meta = json.loads(Path(first["run_dir"], "meta.json").read_text())
    assert len(meta["segments"]) == 2 and meta["segments"][-1]["end_timesteps"] == 1024
    assert {r["run_steps"] for r in rows} == {1024}
    assert len(list(jdir.glob("*/meta.json"))) == 1
    # training time goes on counting across the resume (checks excluded)
    checks = [json.loads(x) for x in Path(first["run_dir"], "evaluations.jsonl").read_text().splitlines()]
    assert [c["timesteps"] for c in checks] == [512, 1024]
    assert checks[1]["train_wall_s"] > checks[0]["train_wall_s"] > 0


def test_study_refuses_bad_arguments_before_training(tmp_path: Path, capsys) -> None:
    from hgg.cli import main

    cfg = _tiny_config(tmp_path / "tiny.yml")
    out = tmp_path / "s"
    for extra, msg in ((["--seeds", "x"], "--seeds"), (["--episodes", "0"], "--episodes"),
                       (["--jobs", "0"], "--jobs")):
        assert main(["study", "--config", str(cfg), "--out", str(out), *extra]) == 2
        assert msg in capsys.readouterr().err
    assert main(["study", "--config", str(tmp_path / "none.yml"), "--out", str(out)]) == 2
    assert not out.exists()


def test_render_page_names_the_gap_and_the_seeds() -> None:
    rows = []
    for seed, short in ((0, 100.0), (1, 97.5)):
        for scen, succ in (("Optim", 100.0), ("Short", short)):
            rows.append({c: None for c in STUDY_COLUMNS} | {
                "config": "r", "seed": seed, "scenario": scen, "episodes": 2000,
                "success_pct": succ, "violation_pct": 0.0, "miss_mean_m": 40.0,
                "miss_max_m": 100.0, "alt_err_mean_m": 30.0, "speed_err_mean_mps": 50.0,
                "success_lo95": succ - 1, "success_hi95": min(100.0, succ + 1),
                "train_steps": 1e6, "train_wall_s": 100.0, "bar_steps": 1e6,
                "bar_wall_s": 90.0 if seed == 0 else float("nan"), "run_steps": 3e6,
                "run_wall_s": 300.0})
    page = render_page(pd.DataFrame(rows), ["r"])
    assert "| Short success | >= 100 % | **not met** on 1 of 2 seeds (seed 1: 97.50 %) |" in page
    assert "Optim mean abs(V err) | <= 44 m/s | **not met** on 2 of 2 seeds" in page
    assert "seed 1: never reached" in page
    assert "| Optim success | >= 99.9 % | met (worst seed 100.00 %) |" in page


def test_recipe_choice_uses_the_bar_and_validation_only() -> None:
    from hgg.experiments.study import recipe_choice

    rows = []
    # recipe a: both seeds reach the bar, worst validation 99.5; b: better validation, one
    # seed never reaches the bar; c: both at the bar, worst validation 99.0. Short (a test
    # row) is best for c and must not matter.
    spec = {"a": [(1e6, 99.5, 80.0), (1e6, 100.0, 80.0)],
            "b": [(1e6, 100.0, 90.0), (float("nan"), 100.0, 90.0)],
            "c": [(1e6, 99.0, 100.0), (2e6, 100.0, 100.0)]}
    for cfg, seeds in spec.items():
        for seed, (bar, val, short) in enumerate(seeds):
            base = {c: None for c in STUDY_COLUMNS} | {"config": cfg, "seed": seed,
                                                        "bar_steps": bar}
            rows.append(base | {"scenario": "Optim", "success_pct": 100.0})
            rows.append(base | {"scenario": "Short", "success_pct": short})
            rows.append(base | {"scenario": "Val-PV7", "success_pct": val})
            rows.append(base | {"scenario": "Val-Range7000", "success_pct": 100.0})
    got = recipe_choice(pd.DataFrame(rows), ["a", "b", "c"])
    assert got["recipe"].tolist() == ["a", "c", "b"]
    assert got.loc[0, "worst_validation_pct"] == 99.5 and got.loc[2, "seeds_at_bar"] == 1


def _check(steps: int, success: float, miss: float, speed: float, val: float) -> dict:
    s = _summary(success, miss, {"Val-PV7": val, "Val-Range6750": 1.0})
    return s | {"timesteps": steps, "speed_err_mean_mps": speed}


def test_speed_tier_ranks_within_the_bar_only() -> None:
    fast = _check(1, 1.0, 40, 30.0, 0.99)   # at the bar, within 44 m/s, weaker validation
    slow = _check(2, 1.0, 40, 60.0, 1.0)    # at the bar, too slow
    off = _check(3, 1.0, 60, 20.0, 1.0)     # fast, but misses the bar (mean 60 m)
    # the rule of rounds 1-6 ignores the speed: validation decides between fast and slow
    assert selection_key(slow) > selection_key(fast)
    # with the speed tier the fast check wins, but a check off the bar still loses to both
    assert selection_key(fast, speed_bar_mps=44.0) > selection_key(slow, speed_bar_mps=44.0)
    assert selection_key(slow, speed_bar_mps=44.0) > selection_key(off, speed_bar_mps=44.0)
    # exactly 44 m/s is within; NaN speed is not
    edge = _check(4, 1.0, 40, 44.0, 0.5)
    assert selection_key(edge, speed_bar_mps=44.0) > selection_key(slow, speed_bar_mps=44.0)
    nan = _check(5, 1.0, 40, float("nan"), 1.0)
    assert selection_key(nan, speed_bar_mps=44.0) < selection_key(edge, speed_bar_mps=44.0)
    with pytest.raises(ValueError, match="speed_bar_mps"):
        DeterministicEvalCallback(speed_bar_mps=0.0)


def _run_with_checks(root: Path, checks: list[dict]) -> Path:
    run = root / "run"
    (run / "checks").mkdir(parents=True)
    with open(run / "evaluations.jsonl", "w") as f:
        for c in checks:
            f.write(json.dumps(c) + "\n")
            d = run / "checks" / f"step_{c['timesteps']}"
            d.mkdir()
            (d / "policy.json").write_text(json.dumps({"evaluation": c}))
    (run / "best").mkdir()
    (run / "best" / "policy.json").write_text(json.dumps({"evaluation": checks[0]}))
    return run


def test_reselect_and_apply_rule(tmp_path: Path) -> None:
    from callbacks.evaluation import apply_rule, reselect

    checks = [_check(100, 0.99, 90, 300.0, 0.9), _check(200, 1.0, 40, 70.0, 1.0),
              _check(300, 1.0, 38, 25.0, 0.995), _check(400, 1.0, 39, 24.0, 0.995)]
    run = _run_with_checks(tmp_path, checks)
    # the old rule keeps the check with the best validation; the speed tier the first fast
    # one (a tie with a later check keeps the earlier, as the callback does)
    assert reselect(run)["timesteps"] == 200
    assert reselect(run, speed_bar_mps=44.0)["timesteps"] == 300
    dest = tmp_path / "copy" / "run"
    got = apply_rule(run, dest, speed_bar_mps=44.0)
    assert got["timesteps"] == 300
    best = json.loads((dest / "best" / "policy.json").read_text())
    assert best["evaluation"]["timesteps"] == 300
    assert json.loads((dest / "best.own-rule" / "policy.json").read_text())["evaluation"][
        "timesteps"] == 100
    rule = json.loads((dest / "rule.json").read_text())
    assert rule["speed_bar_mps"] == 44.0 and rule["chosen_timesteps"] == 300
    assert json.loads((run / "best" / "policy.json").read_text())["evaluation"][
        "timesteps"] == 100  # the source run is left as it was
    with pytest.raises(FileExistsError):
        apply_rule(run, dest, speed_bar_mps=44.0)
    import shutil

    shutil.rmtree(run / "checks" / "step_300")
    with pytest.raises(FileNotFoundError, match="not kept"):
        apply_rule(run, tmp_path / "other", speed_bar_mps=44.0)
    (run / "evaluations.jsonl").write_text("")
    with pytest.raises(FileNotFoundError, match="no checks"):
        reselect(run)


def _speed_rows(spec, optim_extra):
    """study.csv rows: per recipe and seed, an Optim row at the bar (with ``optim_extra(x)``)
    and a Val-PV7 row, from ``spec = {recipe: [(x, validation success), ...]}``."""
    rows = []
    for cfg, seeds in spec.items():
        for seed, (x, val) in enumerate(seeds):
            base = {c: None for c in STUDY_COLUMNS} | {"config": cfg, "seed": seed,
                                                        "bar_steps": 1e6}
            rows.append(base | {"scenario": "Optim", "success_pct": 100.0} | optim_extra(x))
            rows.append(base | {"scenario": "Val-PV7", "success_pct": val})
    return rows


def test_recipe_choice_speed_tier() -> None:
    from hgg.experiments.study import recipe_choice

    # a: both seeds at the bar, one kept slow; b: both at the bar and fast, weaker validation
    spec = {"a": [(60.0, 100.0), (30.0, 100.0)], "b": [(30.0, 99.0), (40.0, 99.5)]}
    rows = _speed_rows(spec, lambda speed: {"check_speed_err_mps": speed})
    got = recipe_choice(pd.DataFrame(rows), ["a", "b"])
    assert got["recipe"].tolist() == ["b", "a"]
    assert got["seeds_at_speed"].tolist() == [2, 1]
    # without the column (studies before round 7) validation decides, as before
    old = pd.DataFrame(rows).drop(columns=["check_speed_err_mps"])
    assert recipe_choice(old, ["a", "b"])["recipe"].tolist() == ["a", "b"]


def _job_rows(config: str, seed: int, success: float) -> pd.DataFrame:
    """The result.csv of a finished job, every test row and validation condition."""
    scen = list(TEST_SCENARIOS) + list(VALIDATION_SCENARIOS)
    return pd.DataFrame([{c: None for c in STUDY_COLUMNS} | {
        "config": config, "seed": seed, "scenario": s, "episodes": 20, "success_pct": success,
        "violation_pct": 0.0, "miss_mean_m": 40.0, "miss_max_m": 90.0, "alt_err_mean_m": 20.0,
        "speed_err_mean_mps": 30.0, "train_steps": 1e6, "train_wall_s": 100.0,
        "bar_steps": 1e6, "bar_wall_s": 100.0, "run_steps": 2e6, "run_wall_s": 200.0,
    } for s in scen], columns=list(STUDY_COLUMNS))


def test_report_sets_rows_of_several_runs_folders_side_by_side_and_trains_nothing(
        tmp_path: Path, capsys) -> None:
    from hgg.cli import main

    new = _tiny_config(tmp_path / "new.yml")
    old = _tiny_config(tmp_path / "old.yml")
    here, earlier = tmp_path / "runs_now", tmp_path / "runs_then"
    for runs, name, seeds in ((here, "new", (0,)), (earlier, "old", (0, 1))):
        for seed in seeds:
            d = runs / name / f"seed_{seed}"
            d.mkdir(parents=True)
            _job_rows(name, seed, 99.0 + seed).to_csv(d / "result.csv", index=False)
    out = tmp_path / "page"
    args = ["study", "--config", str(old), "--config", str(new), "--seeds", "0,1",
            "--episodes", "20", "--out", str(out), "--runs-dir", str(here),
            "--rows-from", str(earlier), "--report"]
    assert main(args) == 0
    assert "not finished, left off the page: new seed 1" in capsys.readouterr().err
    df = pd.read_csv(out / "study.csv")
    assert sorted(set(zip(df["config"], df["seed"], strict=True))) == [("new", 0), ("old", 0), ("old", 1)]
    page = (out / "README.md").read_text()
    assert page.index("## old") < page.index("## new")  # the order of --config
    assert not (here / "new" / "seed_1").exists()  # nothing was trained
    # without --report, jobs finished in a --rows-from folder are taken, not run again
    capsys.readouterr()
    again = ["study", "--config", str(old), "--config", str(new), "--seeds", "0", "--episodes",
             "20", "--out", str(tmp_path / "p2"), "--runs-dir", str(here), "--rows-from",
             str(earlier), "--no-progress"]
    assert main(again) == 0
    assert "running" not in capsys.readouterr().out
    assert set(pd.read_csv(tmp_path / "p2" / "study.csv")["config"]) == {"old", "new"}
    # a folder that does not exist, or nothing finished, is a clear error
    assert main([*args[:-2], "--rows-from", str(tmp_path / "nowhere"), "--report"]) == 2
    assert "--rows-from" in capsys.readouterr().err
    empty = ["study", "--config", str(new), "--seeds", "3", "--out", str(tmp_path / "e"),
             "--runs-dir", str(here), "--report"]
    assert main(empty) == 2
    assert "none of the jobs has finished" in capsys.readouterr().err


def test_stopping_one_study_does_not_stop_another_in_the_same_runs_folder(tmp_path: Path) -> None:
    """The stop flag belongs to the study that raised it (its pid), not to the runs folder."""
    from hgg.experiments.study import Job, study
    from hgg.experiments.study.worker import job_entry, stop_file

    cfg = _tiny_config(tmp_path / "tiny.yml")
    runs = tmp_path / "runs"
    runs.mkdir()
    other = stop_file(str(runs), 999_999)  # another study in this folder is stopping
    other.touch()
    df = study([str(cfg)], [0], episodes=2, out=tmp_path / "s", runs_dir=runs, jobs=1,
               progress=False)
    assert set(df["seed"]) == {0} and other.exists()  # ran, and left the other's flag alone
    # a job of the study whose flag is up does not start
    mine = tmp_path / "flag"
    mine.touch()
    with pytest.raises(KeyboardInterrupt):
        job_entry(Job(str(cfg), 1), str(runs), 2, 0, None, None, stop_flag=str(mine))
    assert not (runs / "tiny" / "seed_1").exists()


def test_checks_at_speed_share_counts_from_the_first_check_at_the_bar() -> None:
    from hgg.experiments.study.jobs import checks_at_speed_pct

    def c(bar: bool, v: float) -> dict:
        return {"bar_met": bar, "speed_err_mean_mps": v}

    # before the bar nothing counts; from it on, 2 of 4 within 44 m/s (44.0 itself is within)
    checks = [c(False, 10.0), c(True, 90.0), c(False, 44.0), c(True, 30.0), c(True, 50.0)]
    assert checks_at_speed_pct(checks) == 50.0
    assert checks_at_speed_pct([c(False, 10.0)]) is None


def test_recipe_choice_late_speed_key_before_validation() -> None:
    from hgg.experiments.study import recipe_choice

    # both recipes: every seed at the bar and kept within 44 m/s; a's seed 1 had only its kept
    # check fast (25 % of its late checks), b learnt the speed (worst 90 %) with a weaker
    # validation; the late-speed key decides before validation
    spec = {"a": [(100.0, 100.0), (25.0, 100.0)], "b": [(90.0, 99.5), (100.0, 99.6)]}
    df = pd.DataFrame(_speed_rows(spec, lambda late: {"check_speed_err_mps": 40.0,
                                                      "checks_at_speed_pct": late}))
    got = recipe_choice(df, ["a", "b"])
    assert got["recipe"].tolist() == ["b", "a"]
    assert got["worst_checks_at_speed_pct"].tolist() == [90.0, 25.0]
    # a recipe lacking the figure on any seed: the key is left out for all, validation decides
    df.loc[(df.config == "b") & (df.seed == 0), "checks_at_speed_pct"] = None
    assert recipe_choice(df, ["a", "b"])["recipe"].tolist() == ["a", "b"]
    # without the column at all, validation decides as before
    assert recipe_choice(df.drop(columns=["checks_at_speed_pct"]),
                         ["a", "b"])["recipe"].tolist() == ["a", "b"]
