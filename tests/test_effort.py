"""Control effort: the kernel's counts by hand, the episodes.csv columns, the effort table."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from test_tables import synthetic_episodes

from hgg import evaluation as ev
from hgg.model.randomisation import nominal_episode
from hgg.model.scenarios import ROUTE_SCENARIOS, get_scenario
from hgg.model.sim import BatchSim
from hgg.results import effort, page, tables

EFFORT = ("bank_reversals", "bank_rate_rms_deg_s")


def test_reversals_and_bank_rate_rms_by_hand_through_the_kernel():
    """Full-rate bank commands +, -, + (then half rate) through the 1 s lag of "Ideal".

    Each 5 s guidance step is five 1 s RK4 steps; on the lag dr/dt = (c - r) / 1 s, one RK4
    step multiplies r - c by 1 - 1 + 1/2 - 1/6 + 1/24 = 0.375 exactly. The bank angle at the
    step ends is about +40, +90, +60, +10, -40, -90, -60, -10, +40, +90, +120, +145 deg: far
    outside the 1 deg dead band, changing side twice.
    """
    s = get_scenario("Ideal").replace(enforce_constraints=False)
    assert s.actuator.lag_s == 1.0 and s.actuator.bank_rate_max_deg_s == 10.0
    sim = BatchSim(s, 1)
    sim.load(0, nominal_episode(s))
    pattern = [1.0] * 2 + [-1.0] * 4 + [1.0] * 4 + [0.5] * 2
    for u in pattern:
        sim.step(np.array([[u, 0.0]]))
    g5 = (1.0 - 1.0 + 1.0 / 2 - 1.0 / 6 + 1.0 / 24) ** 5  # one guidance step of the lag
    rate, sumsq = 0.0, 0.0
    for u in pattern:
        c = 10.0 * u  # the commanded bank rate [deg/s]
        rate = c + (rate - c) * g5  # sampled at the guidance step's end, as the kernel counts
        sumsq += rate * rate
    info = sim.route_info(0)
    assert info["bank_reversals"] == 2
    assert info["bank_rate_rms_deg_s"] == pytest.approx(math.sqrt(sumsq / len(pattern)),
                                                        rel=1e-9)


class Weave:
    """Stand-in controller: full bank rate one way for 3 guidance steps, then 6 the other..."""

    name = "weave-standin"
    obs_dim = 9

    def reset(self, num_envs: int) -> None:
        self.k = np.zeros(num_envs, dtype=int)

    def act(self, obs, env, episode_start):
        self.k[episode_start] = 0
        a = np.zeros((obs.shape[0], 2))
        a[:, 0] = np.where(((self.k + 3) // 6) % 2 == 0, 1.0, -1.0)
        self.k += 1
        return a


def test_every_evaluation_has_the_effort_columns_last():
    df = ev.evaluate(Weave(), ["Optim"], 3, progress=False)
    assert list(df.columns) == list(ev.EPISODE_COLUMNS)
    assert tuple(ev.EPISODE_COLUMNS[-2:]) == EFFORT
    assert df["bank_reversals"].dtype == np.int64
    # one reversal every 6 guidance steps, give or take the first and the last
    per = df["episode_steps"] / 6.0
    assert ((df["bank_reversals"] - per).abs() <= 2).all() and (df["bank_reversals"] > 10).all()
    assert ((df["bank_rate_rms_deg_s"] > 8.0) & (df["bank_rate_rms_deg_s"] < 11.0)).all()


def test_route_files_have_the_effort_columns_once():
    assert not set(EFFORT) & set(ev.ROUTE_COLUMNS)
    df = ev.evaluate(Weave(), [ROUTE_SCENARIOS[0]], 1, progress=False)
    assert list(df.columns) == list(ev.EPISODE_COLUMNS + ev.ROUTE_COLUMNS)
    assert df.columns.is_unique and (df["bank_reversals"] > 0).all()


def _frame():
    return pd.DataFrame({
        "scenario": ["A", "A", "A", "B"],
        "bank_reversals": [2, 4, 6, 10],
        "bank_rate_rms_deg_s": [1.0, 2.0, 3.0, 5.0],
    })


def test_effort_table_means_intervals_and_maxima_by_hand():
    t = effort.effort_table({"hgg meta-RL": _frame(), "hgg LQR": _frame().iloc[3:]})
    assert list(t.index) == [("A", "hgg meta-RL"), ("B", "hgg meta-RL"), ("B", "hgg LQR")]
    a = t.loc[("A", "hgg meta-RL")]
    half = 4.302652729749464 * 2.0 / math.sqrt(3.0)  # t(0.975, 2 dof) * sd / sqrt(n)
    assert (a.reversals_mean, a.reversals_max, a.episodes) == (4.0, 6.0, 3)
    assert (a.reversals_lo95, a.reversals_hi95) == pytest.approx((4.0 - half, 4.0 + half))
    assert a.bank_rate_rms_mean == 2.0
    assert (a.bank_rate_rms_lo95, a.bank_rate_rms_hi95) == pytest.approx(
        (2.0 - half / 2, 2.0 + half / 2))
    b = t.loc[("B", "hgg LQR")]
    assert (b.reversals_mean, b.reversals_lo95, b.reversals_hi95, b.bank_rate_rms_mean) == (
        10.0, 10.0, 10.0, 5.0)
    assert effort.effort_sentence(t) == (
        'Mean bank reversals per episode on "B": the meta-RL policy 10.0 (bank-rate RMS '
        '5.0 deg/s) and the LQR 10.0 (bank-rate RMS 5.0 deg/s).')
    # on a tie in controllers the sentence reads "Optim"
    two = _frame().replace({"scenario": {"B": "Optim"}})
    assert '"Optim": the NPC 10.0' in effort.effort_sentence(effort.effort_table({"hgg NPC": two}))


def test_an_old_frame_without_the_columns_prints_dashes():
    old = _frame().drop(columns=list(EFFORT))
    t = effort.effort_table({"hgg NPC": old, "hgg meta-RL": _frame()})
    assert t.loc[("A", "hgg NPC")].episodes == 3
    assert t.loc[("A", "hgg NPC")][["reversals_mean", "bank_rate_rms_mean"]].isna().all()
    md = page.markdown(t, effort.EFFORT_MD, ("Case", "Source"))
    npc_row = next(line for line in md.splitlines() if "hgg NPC" in line and "| A " in line)
    assert npc_row.count("–") == 5  # every statistic a dash, n still shown
    assert "the meta-RL policy 4.0" in effort.effort_sentence(t)
    assert "predate" in effort.effort_sentence(effort.effort_table({"hgg NPC": old}))


def test_results_folder_with_old_and_new_files(tmp_path):
    """An old policy file (no effort columns) beside a new NPC file: tables and page build."""
    res = tmp_path / "res"
    pol, _ = synthetic_episodes(["Optim", "PV=10"], 4)
    npc, _ = synthetic_episodes(["Optim"], 3, seed=1)
    npc["bank_reversals"] = [3, 5, 7]
    npc["bank_rate_rms_deg_s"] = [2.0, 2.5, 3.0]
    for label, df in (("policy", pol.drop(columns=list(EFFORT))), ("npc", npc)):
        (res / label).mkdir(parents=True)
        df.to_csv(res / label / "episodes.csv", index=False)
    got = tables.build_tables(res)
    csv = pd.read_csv(res / "tables" / "effort.csv")
    assert list(csv["source"]) == ["hgg meta-RL", "hgg NPC", "hgg meta-RL"]
    assert csv["reversals_mean"].isna().tolist() == [True, False, True]
    assert (res / "tables" / "effort.md").exists()
    text = page.render_page(res, tmp_path / "results.md", got=got).read_text()
    section = text.split("## Control effort")[1].split("\n## ")[0]
    assert "| Optim" in section and "| hgg NPC" in section
    assert 'on "Optim": the NPC 5.0 (bank-rate RMS 2.5 deg/s).' in section
    # nothing but the note when no file has the columns
    (res / "npc").joinpath("episodes.csv").unlink()
    text = page.render_page(res, tmp_path / "results.md").read_text()
    section = text.split("## Control effort")[1].split("\n## ")[0]
    assert "predate" in section and "| Optim" not in section
