"""The CLI's error boundary: every bad input gets one line and exit 2 (3 for a model), before
any episode is flown and before any output folder is made."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from hgg import cli
from hgg.cli import main as cli_main
from hgg.common.errors import UsageError
from hgg.evaluation.seeds import MAX_USER_SEED

ROOT = Path(__file__).resolve().parent.parent
STANDIN = "test_evaluate:make_prop"  # a torch-free controller from tests/test_evaluate.py


@pytest.fixture(autouse=True)
def no_flight(monkeypatch):
    """Fail any test here that gets as far as building a batched env."""
    import hgg.evaluation.chunk as chunk

    def refuse(*_a, **_k):
        raise AssertionError("an episode was flown before the input was refused")

    monkeypatch.setattr(chunk.EvalVecEnv, "__init__", refuse)


def _one_line(capsys, prefix: str) -> str:
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith(prefix), lines[0]
    assert "Traceback" not in err
    return lines[0]


def _eval(out: Path, *extra: str) -> list[str]:
    return ["eval", "--scenarios", "Optim", "--episodes", "2", "--controller", STANDIN,
            "--out", str(out), "--no-progress", *extra]


EVAL_CASES = [
    (["--scenarios", "Nope"], "unknown scenario 'Nope'; valid: Ideal"),
    (["--scenarios", ","], "--scenarios names no scenario"),
    (["--scenarios", "Optim,Optim"], "names Optim twice"),
    (["--episodes", "0"], "--episodes must be in [1, 10000000], got 0"),
    (["--episodes", "-4"], "--episodes must be in [1"),
    (["--episodes", "10000001"], "--episodes must be in [1, 10000000]"),
    (["--episodes", "many"], "argument --episodes: invalid int value: 'many'"),
    (["--seed", "-1"], f"--seed must be in [0, {MAX_USER_SEED}], got -1"),
    (["--seed", str(10**20)], f"--seed must be in [0, {MAX_USER_SEED}]"),
    (["--seed", "1e20"], "argument --seed: invalid int value"),
    (["--workers", "0"], "--workers must be >= 1, got 0"),
    (["--workers", "-2"], "--workers must be >= 1, got -2"),
    (["--chunk-size", "0"], "--chunk-size must be >= 1, got 0"),
    (["--set", "foo=1"], "--set: unknown parameter 'foo'; valid names: alt_bonus, alt_floor_m"),
    (["--set", "lag_s=abc"], "--set: override actuator.lag_s: expected a number, got 'abc'"),
    (["--set", "lag_s=-1"], "--set: Actuator.lag_s = -1.0: must be >= 0"),
    (["--set", "lag_s"], "--set expects NAME=VALUE, got 'lag_s'"),
    (["--set", "vref_profile=missing.npz"], "--set: reference profile 'missing.npz' does not"),
    (["--trajectory", "Nope"], "--trajectory: unknown scenario 'Nope'"),
    (["--controller", "nope"], "unknown controller 'nope'; valid: policy, lqr, bench"),
    (["--controller", "no_such_module_x:make"], "cannot import module 'no_such_module_x'"),
    (["--controller", "test_evaluate:nothing_here"], "has no callable 'nothing_here'"),
    (["--bogus"], "unrecognized arguments: --bogus"),
    # not a prefix of --scenarios: a repeated one would silently keep only the last
    (["--scenario", "Optim"], "unrecognized arguments: --scenario Optim"),
    (["--backend", "mpi"], "argument --backend: invalid choice: 'mpi'"),
]


@pytest.mark.parametrize("extra,message", EVAL_CASES, ids=[" ".join(c[0]) for c in EVAL_CASES])
def test_eval_refuses_bad_arguments_in_one_line(tmp_path, capsys, extra, message):
    out = tmp_path / "out"
    argv = _eval(out)
    for i in range(0, len(extra) - 1, 2):  # replace an option already in the base line
        if extra[i] in argv and extra[i] != "--set":
            j = argv.index(extra[i])
            argv[j + 1] = extra[i + 1]
            extra = extra[:i] + ["", ""] + extra[i + 2:]
    argv += [a for a in extra if a]
    assert cli_main(argv) == 2
    line = _one_line(capsys, "hgg eval: error: ")
    assert message in line
    assert not out.exists()
    assert [p.name for p in tmp_path.iterdir()] == []


def test_eval_output_folder_checks(tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("x")
    assert cli_main(_eval(f)) == 2
    assert "exists and is not a folder" in _one_line(capsys, "hgg eval: error: --out")
    assert cli_main(_eval(f / "sub" / "out")) == 2
    assert "is a file, so no folder can be made" in _one_line(capsys, "hgg eval: error: --out")
    # /proc takes no new entries, whoever runs the test (root ignores permission bits)
    assert cli_main(_eval(Path("/proc/hgg-test-out"))) == 2
    assert "is not writable" in _one_line(capsys, "hgg eval: error: --out")
    assert cli_main(["eval", "--scenarios", "Optim", "--controller", STANDIN]) == 2
    assert "--out DIR is required" in _one_line(capsys, "hgg eval: error: ")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"]


def test_model_refusals_exit_3(tmp_path, capsys):
    policy_dir = tmp_path / "some_policy"
    policy_dir.mkdir()
    out = tmp_path / "out"
    assert cli_main(["eval", "--scenarios", "Optim-E", "--controller", "lqr", "--model",
                     str(policy_dir), "--out", str(out), "--no-progress"]) == 3
    assert "is a folder (a policy?)" in _one_line(capsys, "hgg eval: refusing the model: ")
    assert cli_main(["eval", "--scenarios", "Optim", "--model", str(tmp_path / "nope"),
                     "--out", str(out)]) == 3
    assert "no such policy file" in _one_line(capsys, "hgg eval: refusing the model: ")
    assert cli_main(["eval", "--scenarios", "Optim", "--controller", "test_evaluate:make_wrong",
                     "--out", str(out), "--no-progress"]) == 3
    assert "expects observations of size 7" in _one_line(capsys, "hgg eval: refusing")
    assert cli_main(["eval-all", "--model", str(tmp_path / "nope"), "--out", str(out),
                     "--no-lqr"]) == 3
    _one_line(capsys, "hgg eval-all: refusing the model: ")
    assert cli_main(["eval-lqr", "--reference", str(policy_dir), "--out", str(out)]) == 3
    _one_line(capsys, "hgg eval-lqr: refusing the model: ")
    assert cli_main(["demo", "--policy", str(tmp_path / "nope")]) == 3
    _one_line(capsys, "hgg demo: refusing the model: ")
    assert not out.exists()


@pytest.mark.parametrize("argv,message", [
    (["eval-all", "--episodes", "0"], "--episodes must be in [1"),
    (["eval-all", "--workers", "0"], "--workers must be >= 1"),
    (["eval-all", "--page", "{tmp}"], "--page {tmp}: is a folder"),
    (["eval-all", "--logdir", "{tmp}/no-runs"], "no such file or folder"),
    (["eval-lqr", "--chunk-size", "0"], "--chunk-size must be >= 1"),
    (["eval-lqr", "--seed", "-5"], "--seed must be in [0"),
    (["tables", "--results", "{tmp}/missing"], "--results {tmp}/missing: no such folder"),
    (["tables", "--results", "{tmp}", "--page", "{tmp}"], "is a folder; name a file"),
    (["figures", "--results", "{tmp}/missing"], "no such folder"),
    (["demo", "--episodes", "0"], "--episodes must be in [1"),
    (["demo", "--scenario", "Nope"], "unknown scenario 'Nope'"),
    (["demo", "--seed", "-1"], "--seed must be in [0"),
    (["reference", "--nodes", "0"], "--nodes must be in [10, 2000]"),
    (["reference", "--missions", "lat99"], "invalid choice: 'lat99'"),
    (["study"], "the following arguments are required"),
])
def test_other_commands_refuse_bad_arguments(tmp_path, capsys, argv, message):
    out = tmp_path / "out"
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    if argv[0] in ("eval-all", "eval-lqr", "reference") and "--out" not in argv:
        argv += ["--out", str(out)]
    assert cli_main(argv) == 2
    line = _one_line(capsys, f"hgg {argv[0]}: error: ")
    assert message.replace("{tmp}", str(tmp_path)) in line
    assert not out.exists()
    assert [p.name for p in tmp_path.iterdir()] == []


def _episodes(tmp_path: Path, n: int = 3) -> tuple[Path, pd.DataFrame]:
    from test_tables import synthetic_episodes

    pol, _ = synthetic_episodes(["Optim", "PV=10"], n)
    d = tmp_path / "res" / "policy"
    d.mkdir(parents=True)
    return d, pol


def test_tables_refuses_a_truncated_file(tmp_path, capsys):
    d, pol = _episodes(tmp_path)
    text = pol.to_csv(index=False, lineterminator="\n")
    (d / "episodes.csv").write_text(text[: len(text) - 200])  # cut inside the last row
    assert cli_main(["tables", "--results", str(tmp_path / "res")]) == 2
    line = _one_line(capsys, "hgg tables: error: ")
    assert "rows with empty cells" in line and "truncated" in line
    assert not (tmp_path / "res" / "tables").exists()


def test_tables_refuses_missing_columns(tmp_path, capsys):
    d, pol = _episodes(tmp_path)
    pol.drop(columns=["success", "miss_m"]).to_csv(d / "episodes.csv", index=False)
    assert cli_main(["tables", "--results", str(tmp_path / "res")]) == 2
    assert "missing columns miss_m, success" in _one_line(capsys, "hgg tables: error: ")


def test_tables_checks_episode_counts_against_provenance(tmp_path, capsys):
    d, pol = _episodes(tmp_path, 3)
    pol.iloc[:-1].to_csv(d / "episodes.csv", index=False)  # one PV=10 row lost
    (d / "provenance.json").write_text(json.dumps(
        {"episodes_per_scenario": 3, "scenarios": ["Optim", "PV=10"]}))
    assert cli_main(["tables", "--results", str(tmp_path / "res")]) == 2
    line = _one_line(capsys, "hgg tables: error: ")
    assert "episode counts do not match provenance.json (3 per scenario): PV=10: 2" in line
    pol.to_csv(d / "episodes.csv", index=False)
    assert cli_main(["tables", "--results", str(tmp_path / "res")]) == 0
    md = (tmp_path / "res" / "tables" / "table7.md").read_text()
    assert "| n " in md.splitlines()[0] or " n |" in md.splitlines()[0]
    assert "| 3 " in md or " 3 |" in md  # the episode count of our rows


def test_unknown_command_is_one_line(capsys):
    assert cli_main(["evaluate"]) == 2
    assert "unknown command 'evaluate'" in _one_line(capsys, "hgg: error: ")


def test_debug_shows_the_traceback(monkeypatch, capsys):
    with pytest.raises(UsageError):
        cli_main(["eval", "--scenarios", "Nope", "--debug"])
    monkeypatch.setenv("HGG_DEBUG", "1")
    with pytest.raises(UsageError):
        cli_main(["eval", "--scenarios", "Nope"])


# A command module for the next test: its run() has a bug.
def add_arguments(parser):
    parser.add_argument("--x", default=1)


def run(args):
    raise RuntimeError("a bug")


def test_a_bug_keeps_its_traceback(monkeypatch):
    monkeypatch.setitem(cli.COMMANDS, "buggy", ("test_cli_errors", "a command with a bug"))
    with pytest.raises(RuntimeError, match="a bug"):
        cli_main(["buggy"])


def test_python_dash_m_hgg(tmp_path):
    r = subprocess.run([sys.executable, "-m", "hgg", "eval", "--scenarios", "Nope", "--out",
                        str(tmp_path / "o")], capture_output=True, text=True, cwd=ROOT,
                       timeout=120)
    assert r.returncode == 2
    assert r.stderr.strip().splitlines() == [
        r.stderr.strip()] and r.stderr.startswith("hgg eval: error: --scenarios: unknown")
    r = subprocess.run([sys.executable, "-m", "hgg", "--help"], capture_output=True, text=True,
                       cwd=ROOT, timeout=120)
    assert r.returncode == 0 and "eval-all" in r.stdout
