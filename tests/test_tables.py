"""Aggregation into Tables 7/8 (10/11) on synthetic per-episode frames, writers, the page."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from hgg.cli import main as cli_main
from hgg.common.atomic import atomic_path, atomic_write_text
from hgg.evaluation import EPISODE_COLUMNS
from hgg.results import page, paper, summary, tables


def synthetic_episodes(scenarios, n, seed=0, steps=None):
    """A per-episode frame with every engine column and known per-step path values.

    Returns the frame and, per scenario, the per-step (heating, dyn pressure, load) arrays
    the sums were made from.
    """
    rng = np.random.default_rng(seed)
    rows, raw = [], {}
    for s in scenarios:
        raw[s] = {"heating": [], "dyn_pressure": [], "load": []}
        for j in range(n):
            k = int(steps) if steps else int(rng.integers(50, 120))
            vals = {"heating": rng.uniform(1e5, 2.9e6, k), "dyn_pressure": rng.uniform(0, 4e4, k),
                    "load": rng.uniform(0, 60, k)}
            r = {c: 0.0 for c in EPISODE_COLUMNS}
            r.update(scenario=s, episode=j, seed=j, controller="synthetic",
                     miss_m=rng.uniform(0, 200), alt_err_m=rng.normal(0, 100),
                     speed_err_mps=rng.normal(0, 50), end_reason="passed_target",
                     miss_north_m=rng.normal(0, 50), miss_east_m=rng.normal(0, 50),
                     path_count=k, episode_steps=k)
            for c, v in vals.items():
                raw[s][c].append(v)
                r[f"{c}_sum"], r[f"{c}_sumsq"] = float(v.sum()), float((v * v).sum())
            r["peak_heating_w_m2"] = float(vals["heating"].max() * 1.01)
            r["peak_dyn_pressure_pa"] = float(vals["dyn_pressure"].max() * 1.01)
            r["peak_load_mps2"] = float(vals["load"].max() * 1.01)
            r["viol_heating"] = r["peak_heating_w_m2"] > 3.0e6
            r["viol_dyn_pressure"] = False
            r["viol_load"] = False
            r["violation"] = r["viol_heating"]
            r["success"] = r["miss_m"] < 1000 and abs(r["alt_err_m"]) < 1000
            rows.append(r)
    return pd.DataFrame(rows, columns=list(EPISODE_COLUMNS)), raw


def test_accuracy_statistics_known_values():
    df = pd.DataFrame({
        "scenario": ["B"] * 4 + ["A"] * 2,
        "miss_m": [10.0, 20.0, 30.0, 40.0, 5.0, 5.0],
        "alt_err_m": [-5.0, 5.0, -15.0, 15.0, 1.0, 1.0],
        "speed_err_mps": [1.0, -1.0, 3.0, -3.0, 2.0, 2.0],
        "success": [True, True, False, True, True, True],
        "violation": [False, False, False, True, False, False],
    })
    acc = summary.accuracy_stats(df)
    assert list(acc.index) == ["B", "A"]  # order of first appearance
    b = acc.loc["B"]
    assert b.miss_mean == 25 and b.miss_max == 40
    assert b.miss_sd == pytest.approx(math.sqrt(125.0))  # population sd
    assert (b.alt_mean, b.alt_sd, b.alt_max) == (10, 5, 15)
    assert (b.speed_mean, b.speed_sd, b.speed_max) == (2, 1, 3)
    assert b.alt_signed_mean == 0 and b.speed_signed_mean == 0
    assert (b.success_pct, b.violation_pct, b.episodes) == (75, 25, 4)
    a = acc.loc["A"]
    assert a.miss_sd == 0 and a.alt_sd == 0 and a.success_pct == 100


def test_constraint_statistics_pool_all_time_steps():
    df, raw = synthetic_episodes(["Optim", "PV=10"], 7, seed=3)
    con = summary.constraint_stats(df, "Optim")
    assert list(con.index) == ["heating", "load", "dyn_pressure"]
    for c, scale in (("heating", 1e-3), ("load", 1.0), ("dyn_pressure", 1.0)):
        allv = np.concatenate(raw["Optim"][c]) * scale
        assert con.at[c, "mean"] == pytest.approx(allv.mean(), rel=1e-9)
        assert con.at[c, "sd"] == pytest.approx(allv.std(), rel=1e-7)
        peaks = np.array([v.max() * 1.01 for v in raw["Optim"][c]]) * scale
        assert con.at[c, "max"] == pytest.approx(peaks.max())
        assert con.at[c, "peak_mean"] == pytest.approx(peaks.mean())
        assert con.at[c, "peak_sd"] == pytest.approx(peaks.std())
        assert con.at[c, "steps"] == sum(len(v) for v in raw["Optim"][c])
    assert con.at["heating", "limit"] == 3000 and con.at["load", "limit"] == pytest.approx(68.67)
    assert con.at["heating", "over_limit_pct"] == pytest.approx(
        100 * df[df.scenario == "Optim"].viol_heating.mean())
    with pytest.raises(ValueError, match="no episodes"):
        summary.constraint_stats(df, "Ideal")


def test_compare_and_shortfalls():
    ours = paper.accuracy_frame(paper.TABLE7).loc[["Optim", "PV=10"]].copy()
    ours.loc["PV=10", "success_pct"] = 97.5
    ours.loc["Optim", "miss_mean"] = 40.0  # better than the paper
    ours.loc["Extra"] = ours.loc["Optim"]
    cmp = summary.compare({"hgg": ours, "paper": paper.accuracy_frame(paper.TABLE7)},
                         order=list(ours.index))
    assert cmp.index.tolist() == [("Optim", "hgg"), ("Optim", "paper"), ("PV=10", "hgg"),
                                  ("PV=10", "paper"), ("Extra", "hgg")]
    sf = summary.shortfalls(ours, paper.accuracy_frame(paper.TABLE7))
    assert sf[["scenario", "metric"]].values.tolist() == [["PV=10", "success_pct"]]
    assert sf.difference.iloc[0] == pytest.approx(97.5 - 99.9)


def test_paper_tables_as_printed():
    t7 = paper.accuracy_frame(paper.TABLE7)
    assert list(t7.index) == ["Ideal", "ICV", "Optim", "Divert=1.0-480", "Divert=1.0-720",
                              "PV=5", "PV=10", "Short", "SN=1", "MV/SV=10%"]
    assert t7.at["PV=10", "miss_max"] == 3891 and t7.at["Divert=1.0-480", "success_pct"] == 99.88
    assert paper.accuracy_frame(paper.TABLE10).at["PV=5-E", "miss_max"] == 232920
    assert paper.constraint_frame(paper.TABLE8).at["dyn_pressure", "max"] == 42635
    assert paper.constraint_frame(paper.TABLE11).at["load", "max"] == 110.9


def test_writers_markdown_csv_latex(tmp_path):
    df, _ = synthetic_episodes(["Optim", "MV/SV=10%"], 5)
    paths = tables.write_run_tables(df, tmp_path, "policy")
    names = {p.name for p in paths}
    for stem in ("table7", "table8", "table8_peaks"):
        assert {f"{stem}.md", f"{stem}.csv", f"{stem}.tex"} <= names
    md = (tmp_path / "table7.md").read_text().splitlines()
    # every Markdown row has the same number of (unescaped) cell separators
    counts = {line.replace("\\|", "").count("|") for line in md}
    assert len(counts) == 1
    assert any("MV/SV=10%" in line and "hgg" in line for line in md)
    csv = pd.read_csv(tmp_path / "table7.csv")
    ours = summary.accuracy_stats(df)
    got = csv[(csv.scenario == "Optim") & (csv.source == "hgg")].iloc[0]
    assert got.miss_mean == pytest.approx(ours.at["Optim", "miss_mean"], rel=1e-12)
    paper_row = csv[(csv.scenario == "Optim") & (csv.source == "paper")].iloc[0]
    assert paper_row.miss_max == 135
    tex = (tmp_path / "table7.tex").read_text()
    assert "\\begin{tabular}" in tex and "MV/SV=10\\%" in tex and "\\multicolumn{3}" in tex
    t8 = (tmp_path / "table8.md").read_text()
    assert "Heating rate" in t8 and "paper" in t8 and "2575" in t8 and "68.7" in t8


def test_lqr_tables_beside_paper_and_policy(tmp_path):
    pol, _ = synthetic_episodes(["Optim", "Optim-E", "ICV-E"], 4, seed=1)
    lqr, _ = synthetic_episodes(["Ideal-E", "ICV-E", "Optim-E", "PV=5-E", "SN=1-E"], 4, seed=2)
    for label, df in (("policy", pol), ("lqr", lqr)):
        (tmp_path / label).mkdir()
        df.to_csv(tmp_path / label / "episodes.csv", index=False)
    got = tables.build_tables(tmp_path)
    t10 = got["table10"]
    assert ("Optim-E", "hgg meta-RL") in t10.index and ("Optim-E", "paper LQR") in t10.index
    assert ("SN=1-E", "hgg LQR") in t10.index and ("SN=1-E", "paper LQR") not in t10.index
    assert ("Ideal-E", "paper LQR") in t10.index  # the paper's "Ideal" row
    assert (tmp_path / "tables" / "table11.md").exists()
    assert "hgg meta-RL" in (tmp_path / "tables" / "table11.md").read_text()


def test_atomic_write_keeps_old_file_on_failure(tmp_path):
    f = tmp_path / "t.md"
    atomic_write_text(f, "old\n")
    with pytest.raises(RuntimeError), atomic_path(f) as tmp:
        tmp.write_text("half a tab")
        raise RuntimeError("killed")
    assert f.read_text() == "old\n"
    assert [p.name for p in tmp_path.iterdir()] == ["t.md"]


def test_page_and_cli(tmp_path):
    pol, _ = synthetic_episodes(["Optim", "PV=10", "Optim-E"], 3)
    (tmp_path / "res" / "policy").mkdir(parents=True)
    pol.to_csv(tmp_path / "res" / "policy" / "episodes.csv", index=False)
    figs = tmp_path / "res" / "figures"
    figs.mkdir()
    (figs / "fig6_accuracy.png").write_bytes(b"\x89PNG fake")
    page = tmp_path / "docs" / "results.md"
    rc = cli_main(["tables", "--results", str(tmp_path / "res"), "--page", str(page)])
    assert rc == 0
    text = page.read_text()
    assert "## Table 7" in text and "## Table 8" in text and "falls short" in text
    assert "| Optim" in text and "| paper" in text
    assert "![Fig. 6" in text and (page.parent / "figures" / "fig6_accuracy.png").exists()
    assert "No LQR results" in text
    assert "Optim-E" in text  # the policy's extra rows are listed
    assert cli_main(["tables", "--results", str(tmp_path / "empty")]) == 2


def test_accuracy_intervals_and_cep():
    from hgg.results.stats import mean_ci, wilson

    df, _ = synthetic_episodes(["Optim"], 40, seed=5)
    df.loc[:9, "success"] = False  # 30 of 40
    df.loc[:3, "violation"] = True
    acc = summary.accuracy_stats(df).loc["Optim"]
    k_s, k_v = int(df.success.sum()), int(df.violation.sum())
    assert (acc.success_lo95, acc.success_hi95) == pytest.approx(wilson(k_s, 40))
    assert (acc.violation_lo95, acc.violation_hi95) == pytest.approx(wilson(k_v, 40))
    assert acc.success_lo95 < acc.success_pct < acc.success_hi95
    assert (acc.miss_mean_lo95, acc.miss_mean_hi95) == pytest.approx(mean_ci(df.miss_m))
    r = np.hypot(df.miss_north_m, df.miss_east_m)
    assert acc.cep50_m == pytest.approx(np.median(r))
    assert acc.cep90_m == pytest.approx(np.quantile(r, 0.9))
    # an older frame without the North-East offsets: CEP from the miss distance
    old = df.drop(columns=["miss_north_m", "miss_east_m"])
    assert summary.accuracy_stats(old).loc["Optim"].cep50_m == pytest.approx(df.miss_m.median())


def test_shortfall_only_where_the_paper_lies_outside_our_interval():
    ours = paper.accuracy_frame(paper.TABLE7).loc[["PV=10", "Optim"]].copy()
    ours["success_pct"] = [99.22, 100.0]
    ours["success_lo95"], ours["success_hi95"] = [98.95, 99.92], [99.43, 100.0]
    ours["miss_mean_lo95"], ours["miss_mean_hi95"] = [60.0, 46.0], [80.0, 49.0]
    ours.loc["PV=10", "miss_mean"], ours.loc["Optim", "miss_mean"] = 70.0, 47.5
    sf = summary.shortfalls(ours, paper.accuracy_frame(paper.TABLE7),
                           columns=("success_pct", "miss_mean"))
    # PV=10: paper 99.90 % above our [98.95, 99.43]: a gap; its miss 74 lies inside [60, 80]
    # Optim: 47.5 m vs 47 would be "worse" as printed, but 47 lies inside [46, 49]
    assert sf[["scenario", "metric"]].values.tolist() == [["PV=10", "success_pct"]]
    assert sf.ours_hi95.iloc[0] == 99.43
    lines = page._shortfall_lines(sf)
    assert "99.22 [98.95, 99.43] vs 99.90" in lines[0]


def test_tables_print_n_intervals_and_cep(tmp_path):
    df, _ = synthetic_episodes(["Optim", "PV=10"], 6)
    tables.write_run_tables(df, tmp_path, "policy")
    md = (tmp_path / "table7.md").read_text()
    for head in ("| n", "Success 95 % CI", "Violation 95 % CI", "CEP50 (m)", "CEP90 (m)",
                 "Alt err μ signed (m)", "V err μ signed (m/s)"):
        assert head in md, head
    acc = summary.accuracy_stats(df)
    lo, hi = acc.at["Optim", "success_lo95"], acc.at["Optim", "success_hi95"]
    assert f"[{lo:.2f}, {hi:.2f}]" in md
    csv = pd.read_csv(tmp_path / "table7.csv")
    assert {"success_lo95", "success_hi95", "cep90_m", "episodes"} <= set(csv.columns)
    assert "CEP" in (tmp_path / "table7.tex").read_text()


def _page_tables(text, heading):
    """The Markdown tables of one ``## heading`` section: (header cells, rows, in details)."""
    section = text.split(f"## {heading}", 1)[1].split("\n## ", 1)[0]
    found, inside, current = [], False, None
    for line in section.splitlines():
        if line.startswith("<details>"):
            inside = True
        elif line.startswith("</details>"):
            inside = False
        if line.startswith("|") and not line.startswith("|:"):
            cells = [c.strip() for c in line.replace("\\|", "¦").strip("|").split("|")]
            if current is None:
                current = (cells, [], inside)
                found.append(current)
            else:
                current[1].append(cells)
        elif not line.startswith("|"):
            current = None
    return found


def test_page_leads_with_the_papers_columns_and_details_hold_the_rest(tmp_path):
    from hgg.results.display import ACC_MD, CON_MD, display_columns

    pol, _ = synthetic_episodes(["Optim", "PV=10", "Extra"], 4, seed=7)
    npc, _ = synthetic_episodes(["Optim"], 3, seed=8)
    lqr, _ = synthetic_episodes(["Ideal-E", "Optim-E"], 3, seed=9)
    res = tmp_path / "res"
    for label, df in (("policy", pol), ("npc", npc), ("lqr", lqr)):
        (res / label).mkdir(parents=True)
        df.to_csv(res / label / "episodes.csv", index=False)
    text = page.render_page(res, tmp_path / "results.md").read_text()

    def head(c):
        return ACC_MD[c].replace("\\|", "¦")

    lead = ["Case", "Source", *[head(c) for c in paper.ACCURACY_COLUMNS], "n",
            "Success 95 % CI"]
    rest = ["Case", "Source", "Violation 95 % CI", "CEP50 (m)", "CEP90 (m)",
            "Alt err μ signed (m)", "V err μ signed (m/s)"]
    for heading in ("Table 7", "Table 10"):
        (h1, rows1, in1), (h2, rows2, in2) = _page_tables(text, heading)[:2]
        assert (h1, in1) == (lead, False), heading
        assert (h2, in2) == (rest, True), heading
        assert any(r[1].startswith("paper") for r in rows1)
        # the paper's rows have none of the further columns: they stay out of the details
        assert rows2 and not any(r[1].startswith("paper") for r in rows2)
        assert rows2[0][1] in ("hgg", "hgg LQR")
    # every column of the CSV table is on the page, in the table or in its details block
    csv = pd.read_csv(res / "tables" / "table7.csv")
    shown = {head(c) for c in display_columns(list(csv.columns[2:]))}
    assert shown == set(lead[2:]) | set(rest[2:])
    assert "hgg NPC" in {r[1] for r in _page_tables(text, "Table 7")[1][1]}
    # the policy's scenarios without a paper row: the same split, no Source column
    other = _page_tables(text, "Table 7")[2:]
    assert [t[0][0] for t in other] == ["Case", "Case"] and other[0][1][0][0] == "Extra"
    assert other[0][0] == ["Case", *lead[2:]] and other[1][2]
    # constraint tables: the paper's columns and n; the per-episode peaks in details
    for heading in ("Table 8", "Table 11"):
        (h1, _, in1), (h2, _, in2) = _page_tables(text, heading)
        assert (h1, in1) == (["Constraint", "Source", "μ", "σ", "Max", "Limit", "n"], False)
        assert in2 and h2[:4] == ["Constraint", CON_MD["peak_mean"], CON_MD["peak_sd"],
                                  CON_MD["peak_max"]]
    assert text.count("<details>") == text.count("</details>") == 5


def test_page_layout_leaves_the_table_files_whole(tmp_path):
    """Only the page is split: the tables' own files keep every column."""
    pol, _ = synthetic_episodes(["Optim"], 3)
    (tmp_path / "policy").mkdir()
    pol.to_csv(tmp_path / "policy" / "episodes.csv", index=False)
    page.render_page(tmp_path, tmp_path / "results.md")
    csv = pd.read_csv(tmp_path / "tables" / "table7.csv")
    assert list(csv.columns) == ["scenario", "source", *tables.ACC_COLUMNS]
    md = (tmp_path / "tables" / "table7.md").read_text()
    assert "CEP50 (m)" in md and "Violation 95 % CI" in md and "<details>" not in md


def test_results_code_imports_no_command_line_nor_higher_layer():
    import ast
    from pathlib import Path

    import hgg.results

    banned = ("hgg.cli", "hgg.envs", "hgg.learn", "hgg.evaluation", "hgg.baselines",
              "hgg.experiments", "callbacks")
    for f in sorted(Path(hgg.results.__file__).parent.glob("*.py")):
        for node in ast.walk(ast.parse(f.read_text())):
            names = ([a.name for a in node.names] if isinstance(node, ast.Import)
                     else [node.module or ""] if isinstance(node, ast.ImportFrom) else [])
            for n in names:
                assert not n.startswith(banned), f"{f.name} imports {n}"
