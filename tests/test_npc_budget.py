"""hgg.experiments.npc_budget: the NPC's error budget runs, writes its tables, and a setting
changes what it measures."""

from __future__ import annotations

import re

import pandas as pd

from hgg.experiments import npc_budget as nb


def test_budget_two_settings(tmp_path):
    out = tmp_path / "budget"
    rc = nb.main(["--episodes", "1", "--only", "default", "tol 50 m", "--out", str(out)])
    assert rc == 0
    df = pd.read_csv(out / "budget.csv")
    assert list(dict.fromkeys(df["setting"])) == ["default", "tol 50 m"]
    # one Ideal and one ICV episode per setting
    assert sorted(df.groupby("setting")["scenario"].apply(list).iloc[0]) == ["ICV", "Ideal"]
    ideal = df[df["scenario"] == "Ideal"].set_index("setting")
    # the tolerance is a real setting: the Ideal flight (deterministic) ends elsewhere
    assert ideal.loc["default", "miss_closest_m"] != ideal.loc["tol 50 m", "miss_closest_m"]
    assert (ideal["predictions_per_episode"] > 0).all()
    md = (out / "budget.md").read_text()
    tables = [b for b in md.split("\n\n") if b.strip()]
    assert len(tables) == 2
    rows = [ln for ln in tables[0].splitlines() if ln.startswith("| ")]
    assert len(rows) == 1 + 2  # header, two settings
    # 13 columns: 14 unescaped bars (the header escapes those inside |x|)
    assert all(len(re.findall(r"(?<!\\)\|", r)) == 14 for r in rows)
    assert "| corrector tolerance | tol 50 m |" in md
    check = pd.read_csv(out / "predictor.csv")
    assert set(check["dt_s"]) == {10.0, 5.0, 2.0, 1.0}
    # a finer step is nearer the 0.05 s prediction over the flight
    err = check.groupby("dt_s")["d_range_m"].apply(lambda s: s.abs().mean())
    assert err[1.0] < err[10.0]


def test_settings_are_valid():
    names = [s.name for s in nb.SETTINGS]
    assert len(names) == len(set(names)) and names[0] == "default"
    for s in nb.SETTINGS:
        nb.NPCConfig().replace(**s.npc)  # raises on an unknown field
        nb._scenario("ICV", s.scenario)  # raises on an unknown override
