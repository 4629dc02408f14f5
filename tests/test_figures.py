"""Figures 4-8 are drawn from saved results (PNG and PDF), and tolerate missing inputs."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from hgg.cli import main as cli_main
from hgg.results import figures


def synthetic_trajectory(n=120):
    t = np.arange(n) * 5.0
    return pd.DataFrame({
        "scenario": "Optim", "t": t, "alt_m": np.linspace(100e3, 25e3, n),
        "V": np.linspace(7450, 1500, n), "psi_err": 0.05 * np.sin(t / 100),
        "gamma_err": 0.01 * np.cos(t / 80), "v_err_mps": 100 + 10 * np.sin(t / 50),
        "alpha": np.radians(np.clip(40 - t / 20, 5, 40)), "sigma": np.radians(60 * np.sin(t / 200)),
        "range_m": np.linspace(8000e3, 0, n), "theta": np.radians(np.linspace(25, 97, n)),
        "phi": np.zeros(n), "target_theta": np.radians(97.0), "target_phi": 0.0,
        "heating_w_m2": 1e6 + 5e5 * np.sin(t / 300), "dyn_pressure_pa": np.linspace(100, 3e4, n),
        "load_mps2": np.linspace(1, 40, n),
    })


def synthetic_episodes(n=200):
    rng = np.random.default_rng(0)
    return pd.DataFrame({"scenario": "Optim", "miss_north_m": rng.normal(0, 40, n),
                         "miss_east_m": rng.normal(20, 30, n), "alt_err_m": rng.normal(0, 90, n),
                         "speed_err_mps": rng.normal(0, 40, n)})


def _written(paths, stem):
    got = {p.name for p in paths}
    assert {f"{stem}.png", f"{stem}.pdf"} <= got
    for p in paths:
        assert p.stat().st_size > 1000


def test_fig6_fig7_fig8(tmp_path):
    _written(figures.fig6_accuracy(synthetic_episodes(), tmp_path / "fig6"), "fig6")
    _written(figures.fig7_trajectory(synthetic_trajectory(), tmp_path / "fig7"), "fig7")
    _written(figures.fig8_constraints(synthetic_trajectory(), tmp_path / "fig8"), "fig8")
    assert (tmp_path / "fig6.png").read_bytes()[:4] == b"\x89PNG"
    assert (tmp_path / "fig8.pdf").read_bytes()[:4] == b"%PDF"
    assert not [p for p in tmp_path.iterdir() if ".tmp" in p.name]


def _event_file(logdir, tags):
    tb = pytest.importorskip("torch.utils.tensorboard")
    w = tb.SummaryWriter(str(logdir))
    for step in range(0, 50000, 5000):
        for tag in tags:
            w.add_scalar(tag, 100.0 + step / 1000.0, step)
    w.close()


def test_learning_curves_from_tensorboard(tmp_path):
    run = tmp_path / "runs" / "ppo_1"
    _event_file(run, ["rollout/ep_rew_mean", "rollout/ep_len_mean", "hgg/reward_min",
                      "hgg/reward_std", "hgg/ep_len_max", "hgg/miss_mean", "hgg/miss_max",
                      "train/loss"])
    sc = figures.read_scalars(run)
    assert len(sc["rollout/ep_rew_mean"]) == 10
    paths = figures.fig4_fig5_learning(run, tmp_path / "out")
    _written(paths, "fig4_reward")
    _written(paths, "fig5_miss")
    # unknown tags only: nothing drawn, no error
    other = tmp_path / "runs2" / "x"
    _event_file(other, ["train/loss"])
    assert figures.fig4_fig5_learning(other, tmp_path / "out2") == []
    assert figures.find_event_dirs(tmp_path / "runs") == [run]


def test_make_figures_from_results_folder(tmp_path):
    res = tmp_path / "results"
    (res / "policy").mkdir(parents=True)
    synthetic_episodes().to_csv(res / "policy" / "episodes.csv", index=False)
    synthetic_trajectory().to_csv(res / "policy" / "trajectory.csv", index=False)
    rc = cli_main(["figures", "--results", str(res), "--logdir", "none"])
    assert rc == 0
    names = {p.name for p in (res / "figures").iterdir()}
    assert {"fig6_accuracy.png", "fig7_trajectory.pdf", "fig8_constraints.png"} <= names
    assert cli_main(["figures", "--results", str(tmp_path / "nothing"),
                     "--logdir", "none"]) == 2  # refused in one line (test_cli_errors.py)


def test_learning_curves_round_trip_through_csv_and_are_found_beside_a_model(tmp_path):
    run = tmp_path / "runs" / "ppo_1"
    _event_file(run / "tb" / "RecurrentPPO_1", ["episode/return_mean", "episode/miss_m_mean",
                                                 "episode/length_mean", "train/loss"])
    (run / "best").mkdir()
    # a model saved inside its training run: the run's own event files are found
    assert figures.learning_log_for(run / "best") == run / "tb" / "RecurrentPPO_1"
    csv = figures.export_learning_curves(run, run / "best" / figures.LEARNING_CURVES)
    back = figures.read_scalars(csv)
    assert set(back) == {"episode/return_mean", "episode/miss_m_mean", "episode/length_mean"}
    np.testing.assert_allclose(back["episode/return_mean"].to_numpy(),
                               100.0 + np.arange(0, 50000, 5000) / 1000.0)
    # once exported, the CSV beside the model wins
    assert figures.learning_log_for(run / "best") == csv
    paths = figures.make_figures(tmp_path / "no-results", tmp_path / "out", logdir=csv)
    _written(paths, "fig4_reward")
    _written(paths, "fig5_miss")
    # a policy with no known learning curves: Figs. 4-5 are left out, not taken from elsewhere
    assert figures.make_figures(tmp_path / "no-results", tmp_path / "out3", logdir=csv,
                                learning_curves=False) == []
    with pytest.raises(ValueError, match="no TensorBoard event files"):
        figures.export_learning_curves(tmp_path / "empty", tmp_path / "x.csv")


def test_the_shipped_policy_carries_its_learning_curves():
    from hgg.learn.policy_io import SHIPPED_MODEL_DIR

    found = figures.learning_log_for(SHIPPED_MODEL_DIR)
    assert found is not None and found.name == figures.LEARNING_CURVES
    sc = figures.read_scalars(found)
    assert sc["episode/return_mean"].index.max() > 3_000_000  # the whole run, past the kept check


def _capture(monkeypatch):
    """Keep the figures that would be saved, to look at what they draw."""
    got = {}

    def keep(fig, stem):
        got[stem.name] = fig
        return [stem.with_suffix(".png")]

    monkeypatch.setattr(figures, "_save", keep)
    return got


def _labels(fig):
    out = []
    for ax in fig.axes:
        out += [line.get_label() for line in ax.get_lines()]
    return out


def test_fig4_draws_the_papers_series_and_marks_the_policy_step(tmp_path, monkeypatch):
    run = tmp_path / "runs" / "ppo_1"
    _event_file(run, ["episode/return_mean", "episode/return_std", "episode/return_min",
                      "episode/length_mean", "episode/length_max", "episode/miss_m_mean",
                      "episode/miss_m_max"])
    got = _capture(monkeypatch)
    figures.fig4_fig5_learning(run, tmp_path / "out", policy_step=15000)
    fig4 = _labels(got["fig4_reward"])
    for lab in ("Mean R", "SD R", "Min R", "Mean steps", "Max steps"):
        assert lab in fig4, fig4
    mark = "policy in use (15,000)"
    assert mark in fig4 and mark in _labels(got["fig5_miss"])
    sd_line = next(ln for ln in got["fig4_reward"].axes[0].get_lines() if ln.get_label() == "SD R")
    assert np.allclose(sd_line.get_ydata(), 100.0 + np.arange(0, 50000, 5000) / 1000.0)
    figures.fig4_fig5_learning(run, tmp_path / "out")  # no step: no mark
    assert not [s for s in _labels(got["fig4_reward"]) if s.startswith("policy in use")]


def test_fig6_histograms_are_signed_with_cep_circles(monkeypatch):
    df = synthetic_episodes()
    df["alt_err_m"] = df["alt_err_m"] - 200.0  # a bias the figure must show
    fig = figures.fig6_figure(df)
    scatter, alt, spd = fig.axes[:3]
    lo, hi = alt.get_xlim()
    assert lo < -400 and hi > 0  # negative errors are drawn as negative
    assert "signed" in alt.get_xlabel() and "signed" in spd.get_xlabel()
    assert any(s.startswith("mean -19") or s.startswith("mean -20") for s in _labels(fig))
    ceps = [s for s in _labels(fig) if s.startswith("CEP")]
    assert [s[:5] for s in ceps] == ["CEP50", "CEP90"]


def test_policy_step_read_from_the_results_provenance(tmp_path):
    import json

    model = tmp_path / "model"
    model.mkdir()
    (model / "policy.json").write_text(json.dumps({"num_timesteps": 1507328}))
    (tmp_path / "res" / "policy").mkdir(parents=True)
    (tmp_path / "res" / "policy" / "provenance.json").write_text(
        json.dumps({"model_path": str(model)}))
    assert figures.policy_step_of(tmp_path / "res") == 1507328
    assert figures.policy_step_of(tmp_path / "nothing") is None
