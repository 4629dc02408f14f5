"""The evaluation engine: rows, seeds, determinism, workers, Ray, refusal, the CLI."""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from hgg import evaluation as ev
from hgg.cli import main as cli_main
from hgg.model.scenarios import SCENARIOS

TESTS_DIR = str(Path(__file__).resolve().parent)


class PropController:
    """Stand-in guidance: bank against heading error, AoA against the vertical v_err."""

    name = "prop-standin"
    obs_dim = 9

    def reset(self, num_envs: int) -> None:
        self.n = num_envs

    def act(self, obs, env, episode_start):
        a = np.zeros((obs.shape[0], 2))
        a[:, 0] = np.clip(-2.0 * obs[:, 5], -1.0, 1.0)
        a[:, 1] = np.clip(obs[:, 2] / 200.0, -1.0, 1.0)
        return a


class WrongObsController(PropController):
    """A controller trained for a 7-number observation."""

    name = "wrong-obs"
    obs_dim = 7


def make_prop(_path=None):
    return PropController()


class MarkedPropController(PropController):
    """The stand-in, which also touches ``$HGG_TEST_FLYING/<pid>`` once it has flown a step.

    Its second ``act`` comes after the first kernel step, so by then this process has the
    kernel compiled: a test can send its signal while episodes are being flown, whatever
    the machine's load or the state of numba's cache.
    """

    calls = 0

    def act(self, obs, env, episode_start):
        self.calls += 1
        if self.calls == 2 and os.environ.get("HGG_TEST_FLYING"):
            Path(os.environ["HGG_TEST_FLYING"], str(os.getpid())).touch()
        return super().act(obs, env, episode_start)


def make_marked_prop(_path=None):
    return MarkedPropController()


def make_wrong(_path=None):
    return WrongObsController()


def _csv_bytes(df: pd.DataFrame, tmp_path: Path, name: str) -> bytes:
    return ev.write_episodes(df, tmp_path / name).read_bytes()


def test_seed_scheme_is_disjoint_and_above_training_seeds():
    seeds = {ev.episode_seed(s, j, S) for s in ("Ideal", "Optim", "PV=10", "SN=1-E")
             for j in (0, 1, 4999) for S in (0, 1)}
    assert len(seeds) == 4 * 3 * 2
    assert min(seeds) >= ev.EVAL_SEED_BASE
    assert ev.episode_seed("Optim", 0, 0) == 10**9 + 10**7 * list(SCENARIOS).index("Optim")
    with pytest.raises(ValueError):
        ev.episode_seed("Optim", ev.SCENARIO_SEED_STRIDE)


def test_rows_columns_and_seeds():
    df = ev.evaluate(PropController(), ["Ideal", "Optim"], 5, seed=0, progress=False,
                     chunk_size=3)
    assert list(df.columns) == list(ev.EPISODE_COLUMNS)
    assert len(df) == 10
    assert df.scenario.tolist() == ["Ideal"] * 5 + ["Optim"] * 5
    assert df.episode.tolist() == list(range(5)) * 2
    assert df.seed.tolist() == [ev.episode_seed(s, j) for s in ("Ideal", "Optim")
                                for j in range(5)]
    # Ideal has no randomness: every episode is the same flight.
    ideal = df[df.scenario == "Ideal"]
    assert ideal.miss_m.nunique() == 1 and ideal.episode_steps.nunique() == 1
    assert df[df.scenario == "Optim"].miss_m.nunique() == 5
    assert df.success.dtype == bool and df.violation.dtype == bool
    assert (df.path_count == df.episode_steps).all()
    assert (df.violation == (df.viol_heating | df.viol_dyn_pressure | df.viol_load)).all()


def test_results_do_not_depend_on_chunking_for_a_rowwise_controller(tmp_path):
    a = ev.evaluate(PropController(), ["Optim"], 6, seed=3, progress=False, chunk_size=6)
    b = ev.evaluate(PropController(), ["Optim"], 6, seed=3, progress=False, chunk_size=4)
    assert _csv_bytes(a, tmp_path, "a") == _csv_bytes(b, tmp_path, "b")


def test_same_inputs_give_byte_identical_csv(tmp_path):
    runs = [ev.evaluate(PropController(), ["PV=10", "SN=1"], 4, seed=1, progress=False)
            for _ in range(2)]
    assert _csv_bytes(runs[0], tmp_path, "r0") == _csv_bytes(runs[1], tmp_path, "r1")
    other = ev.evaluate(PropController(), ["PV=10", "SN=1"], 4, seed=2, progress=False)
    assert not other.miss_m.equals(runs[0].miss_m)


def test_process_workers_give_the_same_csv(tmp_path):
    one = ev.evaluate(PropController(), ["Optim", "ICV"], 4, progress=False, chunk_size=2)
    # Each spawned worker builds its own controller from the spec.
    two = ev.evaluate(ev.ControllerSpec("test_evaluate:make_prop"), ["Optim", "ICV"], 4,
                      progress=False, chunk_size=2, workers=2)
    assert _csv_bytes(two, tmp_path, "two") == _csv_bytes(one, tmp_path, "one")


def test_ray_backend_on_a_local_instance(tmp_path):
    ray = pytest.importorskip("ray")
    if not ray.is_initialized():
        ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False,
                 runtime_env={"env_vars": {"PYTHONPATH": os.pathsep.join(
                     [TESTS_DIR, str(Path(TESTS_DIR).parent)])}})
    try:
        # The controller instance is pickled and sent to the Ray workers.
        df = ev.evaluate(PropController(), ["Optim", "Short"], 3, progress=False,
                         chunk_size=2, backend="ray", workers=2)
    finally:
        ray.shutdown()
    ref = ev.evaluate(PropController(), ["Optim", "Short"], 3, progress=False, chunk_size=2)
    assert _csv_bytes(df, tmp_path, "ray") == _csv_bytes(ref, tmp_path, "ref")


def test_mismatched_model_is_refused(tmp_path):
    with pytest.raises(ev.ModelMismatchError, match="size 7.*produces 9"):
        ev.evaluate(WrongObsController(), ["Optim"], 2, progress=False)
    rc = cli_main(["eval", "--scenarios", "Optim", "--episodes", "2", "--controller",
                   "test_evaluate:make_wrong", "--out", str(tmp_path / "x"), "--no-progress"])
    assert rc == 3
    assert not (tmp_path / "x" / "episodes.csv").exists()


def test_trajectory_is_episode_zero():
    df = ev.evaluate(PropController(), ["Optim"], 2, seed=5, progress=False)
    tr = ev.record_trajectory(PropController(), "Optim", 0, seed=5)
    row = df.iloc[0]
    assert tr.t.iloc[-1] == pytest.approx(row.flight_time_s)
    assert tr.h_err.iloc[-1] == pytest.approx(row.alt_err_m, abs=0.05)  # float32 observation
    assert tr.V.iloc[-1] - 1500.0 == pytest.approx(row.speed_err_mps, abs=1e-6)
    assert len(tr) == row.episode_steps + 1
    assert np.isnan(tr.u_bank.iloc[-1]) and np.isfinite(tr.u_bank.iloc[:-1]).all()
    for col in ("heating_w_m2", "dyn_pressure_pa", "load_mps2", "gamma_err", "v_err_mps"):
        assert np.isfinite(tr[col]).all()


class RotationPropController(PropController):
    """The stand-in, for a policy that also observes the Earth's rotation (12 numbers)."""

    name = "prop-rotation"
    obs_dim = 12
    observation = {"rotation_inputs": True}


def test_trajectory_records_rotation_inputs():
    tr = ev.record_trajectory(RotationPropController(), "Optim", 0, seed=5)
    for col in ev.ROTATION_OBS:
        assert np.isfinite(tr[col]).all()
    # the unit vector (0, cos lat, sin lat) of the Earth's rotation in the local ENU frame
    assert tr.omega_east.abs().max() < 1e-6
    assert np.allclose(tr.omega_north, np.cos(tr.phi), atol=1e-6)
    assert np.allclose(tr.omega_up, np.sin(tr.phi), atol=1e-6)


def test_cli_eval_writes_results_folder(tmp_path):
    out = tmp_path / "run"
    rc = cli_main(["eval", "--scenarios", "Optim,PV=10", "--episodes", "3", "--seed", "7",
                   "--controller", "test_evaluate:make_prop", "--out", str(out),
                   "--no-progress"])
    assert rc == 0
    df = pd.read_csv(out / "episodes.csv")
    for c in ("scenario", "seed", "miss_m", "alt_err_m", "speed_err_mps", "success",
              "violation", "viol_heating", "peak_load_mps2"):
        assert c in df.columns
    assert len(df) == 6 and set(df.scenario) == {"Optim", "PV=10"}
    for f in ("table7.md", "table7.csv", "table7.tex", "table8.md", "trajectory.csv"):
        assert (out / f).exists(), f
    prov = json.loads((out / "provenance.json").read_text())
    assert prov["seed"] == 7 and prov["episodes_per_scenario"] == 3
    assert prov["first_seeds"]["Optim"] == ev.episode_seed("Optim", 0, 7)
    assert "numpy" in prov["versions"] and prov["command"][0]


def test_eval_all_and_eval_lqr_end_to_end(tmp_path, monkeypatch):
    """eval-all with stand-ins for the policy and the LQR: results, tables, figures, page."""
    built = []

    def fake_build(kind="policy", path=None, precision=None):
        built.append(kind)
        c = PropController()
        c.name = f"{kind}-standin"
        return c

    import hgg.evaluation.factory as ctl

    monkeypatch.setattr(ctl, "build_controller", fake_build)
    import hgg.results.figures

    drawn = []  # drawing is tested in test_figures; here only that eval-all asks for it
    monkeypatch.setattr(hgg.results.figures, "make_figures", lambda res, **kw: drawn.append(res) or [])
    out, page = tmp_path / "results", tmp_path / "docs" / "results.md"
    rc = cli_main(["eval-all", "--episodes", "2", "--out", str(out), "--page", str(page),
                   "--no-progress", "--logdir", "none"])
    # the route policy (models/ppo_lstm_routes) is built last, for the route rows
    assert rc == 0 and built == ["policy", "lqr", "npc", "policy"]
    pol = pd.read_csv(out / "policy" / "episodes.csv")
    assert set(pd.read_csv(out / "npc" / "episodes.csv").scenario) == set(pol.scenario)
    assert list(dict.fromkeys(pol.scenario))[:10] == list(ev.TEST_SCENARIOS)
    assert {"Optim-E", "SN=1-E"} <= set(pol.scenario)
    lqr = pd.read_csv(out / "lqr" / "episodes.csv")
    assert set(lqr.scenario) == {"Ideal-E", "ICV-E", "Optim-E", "PV=5-E", "SN=1-E"}
    for f in ("table7.md", "table8.tex", "table10.csv", "table11.md"):
        assert (out / "tables" / f).exists(), f
    # figures are drawn into the staging folder, which then becomes OUT
    assert len(drawn) == 1 and Path(drawn[0]).parent == out.parent
    assert not Path(drawn[0]).exists()
    for label in ("policy", "lqr"):
        assert (out / label / "trajectory.csv").exists()
    # beyond the paper: the route rows, flown by the paper policy, the route policy and the
    # NPC; the route policy flies Table 7's rows too, shown beside the paper policy's
    for label in ("paper policy", "route policy", "NPC"):
        routed = pd.read_csv(out / "routes" / label / "episodes.csv")
        extra = set(ev.TEST_SCENARIOS) if label == "route policy" else set()
        assert set(routed.scenario) == set(ev.ROUTE_SCENARIOS) | extra
    side = pd.read_csv(out / "routes" / "table7.csv")
    assert list(dict.fromkeys(side.scenario)) == list(ev.TEST_SCENARIOS)
    assert set(side.controller) == {"paper policy", "route policy"}
    assert (side.episodes == 2).all()
    prov = json.loads((out / "provenance.json").read_text())
    assert "policy/episodes.csv" in prov["files"] and "tables/table7.md" in prov["files"]
    text = page.read_text()
    assert "## Table 7" in text and "## Table 10" in text and "hgg meta-RL" in text
    assert "Table 7's rows flown by the route policy" in text
    # eval-lqr alone, reusing the policy's -E rows for the comparison
    rc = cli_main(["eval-lqr", "--episodes", "2", "--out", str(out), "--no-progress"])
    assert rc == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["docs", "results"]  # no temp left


def test_shipped_policy_if_present():
    policy_io = pytest.importorskip("hgg.learn.policy_io")
    try:
        ctrl = policy_io.load_policy(None)
    except (FileNotFoundError, OSError, policy_io.PolicyLoadError) as exc:
        pytest.skip(f"no shipped policy: {exc}")
    df = ev.evaluate(ctrl, ["Optim"], 2, progress=False)
    assert len(df) == 2 and np.isfinite(df.miss_m).all()


if __name__ == "__main__":  # pragma: no cover
    sys.exit(pytest.main([__file__, "-q"]))
