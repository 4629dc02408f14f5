"""A run resumed after a hard kill forgets the checks flown after its last checkpoint."""

from __future__ import annotations

import json
from pathlib import Path

from callbacks.evaluation import DeterministicEvalCallback


def _check(steps: int, miss: float, best: bool) -> dict:
    return {"timesteps": steps, "success_rate": 1.0, "violation_rate": 0.0,
            "miss_mean_m": miss, "miss_max_m": 2 * miss, "eval_wall_s": 1.0,
            "train_wall_s": steps / 100, "bar_met": miss < 47, "best": best}


class _Model:
    logger = None

    def __init__(self, steps: int) -> None:
        self.num_timesteps = steps

    def get_env(self):
        return None


def _run_folder(tmp_path: Path, keep_checks: bool) -> Path:
    run = tmp_path / "run"
    checks = [_check(512, 300.0, True), _check(1024, 40.0, True), _check(1536, 30.0, True),
              _check(2048, 50.0, False)]
    lines = [json.dumps(c) for c in checks] + ['{"timesteps": 25']  # cut by the kill
    run.mkdir()
    (run / "evaluations.jsonl").write_text("\n".join(lines) + "\n")
    for c in checks:
        if keep_checks:
            d = run / "checks" / f"step_{c['timesteps']}"
            d.mkdir(parents=True)
            (d / "policy.json").write_text(json.dumps({"evaluation": c}))
    (run / "best").mkdir()
    (run / "best" / "policy.json").write_text(json.dumps({"evaluation": checks[2]}))
    (run / "best_model.zip").write_bytes(b"zip")
    return run


def _resume(run: Path, steps: int) -> DeterministicEvalCallback:
    cb = DeterministicEvalCallback(n_episodes=2, save_path=str(run), scenario="Optim")
    cb.init_callback(_Model(steps))
    return cb


def test_checks_after_the_checkpoint_are_set_aside_and_best_restored(tmp_path: Path) -> None:
    run = _run_folder(tmp_path, keep_checks=True)
    cb = _resume(run, 1024)  # the last checkpoint was at 1024 steps
    kept = [json.loads(x)["timesteps"] for x in (run / "evaluations.jsonl").read_text().splitlines()]
    assert kept == [512, 1024]
    lost = (run / "evaluations.lost.jsonl").read_text().splitlines()
    assert [json.loads(x)["timesteps"] for x in lost[:2]] == [1536, 2048]
    assert lost[2] == '{"timesteps": 25'  # nothing is deleted, not even the cut line
    # best/ came from the lost 1536 check: set aside, and 1024's kept policy restored
    assert json.loads((run / "best.lost-1536" / "policy.json").read_text())["evaluation"][
        "timesteps"] == 1536
    assert (run / "best_model.zip.lost-1536").read_bytes() == b"zip"
    assert json.loads((run / "best" / "policy.json").read_text())["evaluation"][
        "timesteps"] == 1024
    assert cb.best_key is not None and cb.best_key[-1] == -40.0  # compares against 1024's miss


def test_without_kept_checks_the_next_check_becomes_best(tmp_path: Path) -> None:
    run = _run_folder(tmp_path, keep_checks=False)
    cb = _resume(run, 1024)
    assert not (run / "best").exists() and (run / "best.lost-1536").is_dir()
    assert cb.best_key is None


def test_a_clean_resume_changes_nothing(tmp_path: Path) -> None:
    run = _run_folder(tmp_path, keep_checks=True)
    text = (run / "evaluations.jsonl").read_text().replace('{"timesteps": 25\n', "")
    (run / "evaluations.jsonl").write_text(text)
    (run / "best" / "policy.json").write_text(json.dumps({"evaluation": _check(1536, 30, True)}))
    _resume(run, 2048)
    assert (run / "evaluations.jsonl").read_text() == text
    assert not (run / "evaluations.lost.jsonl").exists()
    assert not list(run.glob("best.lost-*"))


def test_read_jsonl_skips_blank_and_cut_lines(tmp_path: Path) -> None:
    from hgg.common.atomic import read_jsonl

    assert read_jsonl(tmp_path / "missing.jsonl") == []
    log = tmp_path / "log.jsonl"
    log.write_text('{"a": 1}\n\n{"a": 2}\n[3]\n{"a": ')
    assert read_jsonl(log) == [{"a": 1}, {"a": 2}]
