"""``hgg sweep`` on a tiny budget with a torch-free stand-in controller."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from hgg.cli import main as cli_main
from hgg.experiments import sweep as sw

STANDIN = "test_evaluate:make_prop"  # tests/test_evaluate.py: a proportional controller
Z95 = 1.959963984540054


def _wilson_by_hand(k: int, n: int) -> tuple[float, float]:
    p, z2 = k / n, Z95 * Z95
    half = Z95 * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n))
    return (100 * (p + z2 / (2 * n) - half) / (1 + z2 / n),
            100 * (p + z2 / (2 * n) + half) / (1 + z2 / n))


@pytest.fixture(scope="module")
def pv_sweep(tmp_path_factory):
    out = tmp_path_factory.mktemp("sweep") / "pv"
    rc = cli_main(["sweep", "--param", "pv", "--values", "0,0.05,0.1", "--controllers", STANDIN,
                   "--base", "Ideal", "--set", "fail_prob=0.5", "--episodes", "4",
                   "--out", str(out), "--no-progress"])
    assert rc == 0
    return out


def test_sweep_csv_rows_columns_and_intervals(pv_sweep):
    table = pd.read_csv(pv_sweep / "sweep.csv")
    assert list(table.columns) == list(sw.SWEEP_COLUMNS)
    assert table[["param", "value", "controller", "episodes"]].values.tolist() == [
        ["pv", 0.0, STANDIN, 4], ["pv", 0.05, STANDIN, 4], ["pv", 0.1, STANDIN, 4]]
    eps = pd.read_csv(pv_sweep / "episodes.csv.gz")
    for _, row in table.iterrows():
        d = eps[eps["value"] == row["value"]]
        assert len(d) == 4
        for key in ("success", "violation"):
            k = int(d[key].sum())
            assert row[f"{key}_pct"] == pytest.approx(100 * k / 4)
            lo, hi = _wilson_by_hand(k, 4)
            assert row[f"{key}_lo95"] == pytest.approx(lo, abs=1e-9)
            assert row[f"{key}_hi95"] == pytest.approx(hi, abs=1e-9)
        r = np.sort(np.hypot(d["miss_north_m"], d["miss_east_m"]))
        assert row["cep50_m"] == pytest.approx(np.quantile(r, 0.5))
        assert row["cep90_m"] == pytest.approx(np.quantile(r, 0.9))
        assert row["miss_max_m"] == pytest.approx(d["miss_m"].max())
        assert row["speed_err_mean_mps"] == pytest.approx(d["speed_err_mps"].abs().mean())
    assert (pv_sweep / "sweep_pv.png").stat().st_size > 1000
    assert (pv_sweep / "provenance.json").is_file()


def test_group_sets_every_member_and_points_share_seeds(pv_sweep):
    eps = pd.read_csv(pv_sweep / "episodes.csv.gz")
    z, a, b = (eps[eps["value"] == v] for v in (0.0, 0.05, 0.1))
    assert z["seed"].tolist() == a["seed"].tolist() == b["seed"].tolist()
    for col in ("lift_scale", "drag_scale", "density_scale"):
        assert (z[col] == 1.0).all()
        assert (b[col] != 1.0).all() and ((b[col] - 1.0).abs() <= 0.1).all()
        # points where the same randomisers are on draw the same numbers: U(-v, v) scales
        np.testing.assert_allclose((b[col] - 1.0).to_numpy(), 2 * (a[col] - 1.0).to_numpy())
    # the base override (--set fail_prob=0.5) holds at every point: same failures
    assert a["gain_bank"].tolist() == b["gain_bank"].tolist()
    assert (a["gain_bank"] < 1.0).any() or (a["gain_aoa"] < 1.0).any()


def _table(values, success):
    n = 1000
    rows = []
    for v, s in zip(values, success, strict=True):
        lo, hi = _wilson_by_hand(round(s * n / 100), n)
        rows.append({"param": "lag_s", "value": v, "controller": "policy", "episodes": n,
                     "success_pct": s, "success_lo95": lo, "success_hi95": hi})
    return pd.DataFrame(rows)


def test_drop_sentence_finds_the_edge():
    curve = sw.Curve("lag_s", (0.0, 1.0, 2.0, 3.0))
    text = sw.drop_sentence(_table(curve.values, [100.0, 99.5, 97.0, 80.0]), curve,
                            "policy", unit=" s")
    assert "at least 99 % success at 0 s to 1 s" in text
    assert "below it at 2 s (97.00 %" in text and "the value after 1 s" in text
    assert "every value" in sw.drop_sentence(_table(curve.values, [100.0] * 4), curve, "policy")
    low = sw.drop_sentence(_table(curve.values, [90.0, 98.0, 50.0, 10.0]), curve, "policy")
    assert "below 99 % success at every value" in low and "highest is 1 (98.00 %" in low
    # an edge on both sides (the range curve)
    both = sw.drop_sentence(_table(curve.values, [90.0, 99.9, 99.9, 95.0]), curve, "policy")
    assert "the value before 1" in both and "the value after 2" in both


def test_standard_set_with_page(tmp_path, monkeypatch):
    small = (sw.Curve("lag_s", (0.0, 2.0), "actuator lag", "lag (s)"),
             sw.Curve("divert_deg", (0.0, 1.0), "divert at 720 s", "deg",
                      fixed={"divert_time_s": 720.0}))
    monkeypatch.setattr(sw, "STANDARD", small)
    page = tmp_path / "docs" / "robustness.md"
    rc = cli_main(["sweep", "--standard", "--controllers", STANDIN, "--base", "Ideal",
                   "--episodes", "2", "--out", str(tmp_path / "rob"), "--page", str(page),
                   "--no-progress"])
    assert rc == 0
    table = pd.read_csv(tmp_path / "rob" / "sweep.csv")
    assert table["param"].tolist() == ["lag_s", "lag_s", "divert_deg", "divert_deg"]
    text = page.read_text()
    for c in small:
        assert f"(`{c.param}`)" in text and f"figures/sweep_{c.param}.png" in text
        assert (page.parent / "figures" / f"sweep_{c.param}.png").is_file()
        assert sw.drop_sentence(table, c, STANDIN, unit=sw._UNITS.get(c.param, "")) in text
    assert "held: divert_time_s = 720.0" in text


def test_standard_set_covers_the_issue_ranges():
    by = {c.param: c.values for c in sw.STANDARD}
    assert (min(by["pv"]), max(by["pv"])) == (0.0, 0.2)
    assert (min(by["lag_s"]), max(by["lag_s"])) == (0.0, 3.0)
    assert max(by["obs_noise"]) == max(by["obs_bias"]) == 0.05
    assert (min(by["range_m"]), max(by["range_m"])) == (5.0e6, 9.5e6)
    assert (min(by["divert_deg"]), max(by["divert_deg"])) == (0.0, 2.0)
    assert max(by["mv_sv"]) == 0.2 and min(by["fail_bias"]) == -0.6


@pytest.fixture
def no_flight(monkeypatch):
    import hgg.evaluation.chunk as chunk

    def refuse(*_a, **_k):
        raise AssertionError("an episode was flown before the input was refused")

    monkeypatch.setattr(chunk.EvalVecEnv, "__init__", refuse)


@pytest.mark.parametrize("extra, msg", [
    (["--param", "nope", "--values", "1"], "--param: unknown parameter 'nope'"),
    (["--param", "lag_s"], "--values V1,V2,... is required"),
    (["--param", "lag_s", "--values", "1,x"], "--values: 'x' is not a number"),
    (["--param", "lag_s", "--values", "1,1"], "--values repeats a value"),
    (["--param", "obs_noise", "--values", "0,1.5"], "obs_noise=1.5 is refused"),
    (["--param", "lag_s", "--values", "-1"], "lag_s=-1 is refused"),
    (["--standard", "--param", "lag_s"], "--standard flies the standard set"),
    ([], "give --param NAME and --values"),
    (["--param", "pv", "--values", "0.1", "--set", "drag_var=0.2"], "--set drag_var"),
    (["--param", "lag_s", "--values", "1", "--base", "Nope"], "--base: unknown scenario"),
    (["--param", "lag_s", "--values", "1", "--episodes", "0"], "--episodes must be in"),
    (["--param", "lag_s", "--values", "1", "--controllers", f"{STANDIN},{STANDIN}"],
     "names test_evaluate:make_prop twice"),
    (["--param", "lag_s", "--values", "1", "--controllers", "nosuch"], "unknown controller"),
])
def test_bad_input_is_one_line_before_any_flight(no_flight, tmp_path, capsys, extra, msg):
    argv = ["sweep", "--controllers", STANDIN, "--episodes", "2", "--out",
            str(tmp_path / "o"), "--no-progress", *extra]
    if "--controllers" in extra:
        argv = argv[:1] + argv[3:]
    assert cli_main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("hgg sweep: error: ") and msg in err[0], err
    assert not (tmp_path / "o").exists()
