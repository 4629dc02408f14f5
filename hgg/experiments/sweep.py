"""``hgg sweep``: robustness curves, success and miss against one parameter, per controller.

One curve moves one parameter (or a group of them) of a base scenario through a list of
values and flies every controller at each value on the evaluation engine
(:func:`hgg.evaluation.engine.evaluate`: its workers, Ray backend, deterministic seeds). Each
point keeps the base scenario's name, so every point and every controller flies the same
episode seeds. Points at which the same randomisers are on draw the same random numbers (the
same initial states and failures; a variation U(-v, v) scaled with v), so differences between
them come from the parameter, not from luck; a value of 0 switches its randomiser off, and the
draws after it then differ.

Parameters are any ``--set`` name of :mod:`hgg.model.params`, or a group (:data:`GROUPS`): ``pv``
sets ``lift_var``, ``drag_var`` and ``density_var`` together, ``mv_sv`` sets ``mass_var`` and
``area_var``. A value given to a ``(min, max)`` field fixes it (``fail_bias=-0.4`` gives every
failed actuator a bias of -0.4).

Per point (:func:`point_stats`): episodes n; success and violation rates [%] with Wilson 95 %
intervals (:func:`hgg.results.stats.wilson`); CEP50 and CEP90 [m] in the target-centred North-East
frame (:func:`hgg.results.stats.cep`); the largest miss [m]; the mean |speed error| [m/s].

``hgg sweep --standard`` flies the standard set (:data:`STANDARD`, ``make robustness``): every
point of every curve of one controller goes to the engine in one call, so worker processes
start once per controller. ``--page`` writes the robustness page (``docs/robustness.md``),
whose sentences on where success falls below 99 % are computed from the results.

``hgg sweep`` (the options and their checks) is :mod:`hgg.cli.sweep`.

Output folder (written as a unit, :class:`hgg.common.results_folder.ResultsFolder`): ``sweep.csv``
(:data:`SWEEP_COLUMNS`), ``episodes.csv.gz`` (every episode's :data:`EPISODE_KEEP` columns,
gzip-compressed: the standard set at 2000 episodes per point is a quarter of a million
episodes), one figure per curve (``sweep_<param>.png`` and ``.pdf``) and ``provenance.json``.
"""

from __future__ import annotations

import math
import os
import shutil
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from hgg.common.errors import UsageError
from hgg.model.params import ParameterError, Scenario, apply_overrides, parameter_names
from hgg.model.scenarios import get_scenario
from hgg.results.stats import cep, wilson

__all__ = ["GROUPS", "STANDARD", "SWEEP_COLUMNS", "SUCCESS_EDGE_PCT", "Curve", "point_stats",
           "curve_overrides", "EPISODE_KEEP", "sweep", "drop_sentence", "render_page",
           "known_parameter", "point_scenarios", "unit_of", "write_folder"]

GROUPS: dict[str, tuple[str, ...]] = {
    "pv": ("lift_var", "drag_var", "density_var"),
    "mv_sv": ("mass_var", "area_var"),
}
"""Parameter groups: one value sets every member."""

SWEEP_COLUMNS: tuple[str, ...] = (
    "param", "value", "controller", "episodes",
    "success_pct", "success_lo95", "success_hi95",
    "violation_pct", "violation_lo95", "violation_hi95",
    "cep50_m", "cep90_m", "miss_max_m", "speed_err_mean_mps",
)
"""Columns of ``sweep.csv``: rates and their Wilson 95 % bounds in per cent, CEPs and miss in
metres, mean |speed error| in m/s; ``value`` is in the parameter's own units."""

DISPLAY_NAMES: dict[str, str] = {"policy": "policy", "lqr": "LQR", "npc": "NPC"}
"""How the page's sentences name a controller label (others: the label itself)."""

EPISODE_KEEP: tuple[str, ...] = (
    "param", "value", "controller_label", "scenario", "episode", "seed", "miss_m",
    "miss_north_m", "miss_east_m", "alt_err_m", "speed_err_mps", "flight_time_s",
    "end_reason", "success", "violation", "peak_heating_w_m2", "peak_dyn_pressure_pa",
    "peak_load_mps2", "lift_scale", "drag_scale", "density_scale", "mass_kg", "area_m2",
    "gain_bank", "gain_aoa",
)
"""Columns of ``episodes.csv.gz`` (those of :data:`hgg.evaluation.EPISODE_COLUMNS` a
robustness question needs, after the point's ``param``, ``value`` and controller label)."""

SUCCESS_EDGE_PCT = 99.0
"""The success rate the robustness page looks for the edge of [%]."""


@dataclass(frozen=True)
class Curve:
    """One robustness curve.

    Attributes:
        param: a parameter name of :mod:`hgg.model.params` or a key of :data:`GROUPS`.
        values: the values, in the parameter's own units (fractions, s, m, deg).
        title: what the curve varies, in words.
        axis: x-axis label of the figure.
        scale: factor from the parameter's units to the axis's (100: fraction -> %).
        fixed: further overrides held at every point (e.g. the divert time).
    """

    param: str
    values: tuple[float, ...]
    title: str = ""
    axis: str = ""
    scale: float = 1.0
    fixed: Mapping[str, Any] = field(default_factory=dict)

    def label(self, v: float) -> str:
        """A value as the axis shows it (without units)."""
        x = v * self.scale
        return f"{x:g}"


def _steps(lo: float, hi: float, n: int) -> tuple[float, ...]:
    return tuple(float(round(x, 10)) for x in np.linspace(lo, hi, n))


STANDARD: tuple[Curve, ...] = (
    Curve("pv", _steps(0.0, 0.20, 9), "aero/density variation (C_L, C_D, density each "
          "x (1 + U(-v, v)))", "lift, drag and density variation v (%)", 100.0),
    Curve("lag_s", _steps(0.0, 3.0, 7), "actuator lag time constant", "actuator lag (s)"),
    Curve("obs_noise", _steps(0.0, 0.05, 6), "sensor noise, redrawn every guidance step "
          "(SN=1's kind)", "sensor scale-factor noise (%)", 100.0),
    Curve("obs_bias", _steps(0.0, 0.05, 6), "sensor scale-factor bias, one factor per "
          "observation element for the whole flight", "sensor scale-factor bias (%)", 100.0),
    Curve("range_m", _steps(5.0e6, 9.5e6, 10), "initial range to the target",
          "initial range (km)", 1e-3),
    Curve("divert_deg", _steps(0.0, 2.0, 9), "divert size at 720 s", "divert size (deg)",
          fixed={"divert_time_s": 720.0}),
    Curve("mv_sv", _steps(0.0, 0.20, 9), "mass and reference-area variation",
          "mass and area variation (%)", 100.0),
    Curve("fail_bias", _steps(0.0, -0.6, 7), "actuator failure bias (each actuator fails "
          "with the base's probability; a failed one delivers (1 + b) times its command)",
          "failure bias b"),
)
"""The standard set of ``make robustness``: the axes Table 7 tests at one or two points."""


def known_parameter(param: str) -> bool:
    """Whether ``param`` can be swept: a parameter of :mod:`hgg.model.params` or a group."""
    return param in GROUPS or param in parameter_names()


def curve_overrides(param: str, value: float, fixed: Mapping[str, Any] | None = None
                    ) -> dict[str, Any]:
    """The scenario overrides of one point: the parameter (or its group) at ``value``."""
    names = GROUPS.get(param, (param,))
    out: dict[str, Any] = dict(fixed or {})
    out.update({n: value for n in names})
    return out


def point_scenarios(base: Scenario, curve: Curve) -> list[Scenario]:
    """The scenario of each point; they keep the base's name, hence its episode seeds."""
    out = []
    for v in curve.values:
        try:
            out.append(apply_overrides(base, curve_overrides(curve.param, v, curve.fixed)))
        except ParameterError as exc:
            raise UsageError(f"--values: {curve.param}={v:g} is refused: {exc}") from None
    return out


def point_stats(df: pd.DataFrame) -> dict[str, float]:
    """The statistics of one point (see :data:`SWEEP_COLUMNS`) from its episode rows."""
    n = len(df)
    succ = int(df["success"].astype(bool).sum())
    viol = int(df["violation"].astype(bool).sum())
    s_lo, s_hi = wilson(succ, n)
    v_lo, v_hi = wilson(viol, n)
    return {
        "episodes": n,
        "success_pct": 100.0 * succ / n, "success_lo95": s_lo, "success_hi95": s_hi,
        "violation_pct": 100.0 * viol / n, "violation_lo95": v_lo, "violation_hi95": v_hi,
        "cep50_m": cep(df["miss_north_m"], df["miss_east_m"], 0.5),
        "cep90_m": cep(df["miss_north_m"], df["miss_east_m"], 0.9),
        "miss_max_m": float(df["miss_m"].max()),
        "speed_err_mean_mps": float(df["speed_err_mps"].abs().mean()),
    }


def sweep(curves: Sequence[Curve], controllers: Mapping[str, Any], base: str | Scenario,
          episodes: int, seed: int = 0, base_overrides: Mapping[str, Any] | None = None,
          **engine: Any) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Fly every point of every curve with every controller.

    Args:
        curves: the curves.
        controllers: label -> controller (or :class:`~hgg.evaluation.factory.ControllerSpec`
            for worker processes), flown in this order.
        base: base scenario name or object.
        episodes: episodes per point.
        seed: the user seed S of :mod:`hgg.evaluation`.
        base_overrides: overrides applied to the base first (``--set``).
        **engine: further :func:`hgg.evaluation.engine.evaluate` options (workers, backend,
            progress, chunk_size, ray_address).

    Returns:
        (``sweep.csv`` frame, every episode with ``param``, ``value`` and
        ``controller_label`` columns in front).
    """
    from hgg.evaluation.engine import evaluate

    b = get_scenario(base, base_overrides)
    points = [(c.param, v, s) for c in curves for v, s in zip(c.values, point_scenarios(b, c),
                                                               strict=True)]
    rows, frames = [], []
    for label, ctrl in controllers.items():
        df = evaluate(ctrl, [s for _, _, s in points], episodes, seed, **engine)
        # the engine returns the points in order, `episodes` rows each
        k = np.repeat(np.arange(len(points)), episodes)
        df.insert(0, "controller_label", label)
        df.insert(0, "value", [points[i][1] for i in k])
        df.insert(0, "param", [points[i][0] for i in k])
        frames.append(df)
        for i, (param, v, _s) in enumerate(points):
            rows.append({"param": param, "value": v, "controller": label,
                         **point_stats(df.iloc[i * episodes:(i + 1) * episodes])})
    return pd.DataFrame(rows, columns=list(SWEEP_COLUMNS)), pd.concat(frames, ignore_index=True)


# -- figures and words ---------------------------------------------------------------------------
def figure(table: pd.DataFrame, curve: Curve, stem: str | os.PathLike[str],
           base_name: str = "") -> list[Path]:
    """Success with its Wilson band (left) and CEP90 (right) against the parameter, one line
    per controller; PNG and PDF."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from hgg.results.figures import _save

    d = table[table["param"] == curve.param]
    fig, ax = plt.subplots(1, 2, figsize=(11, 4))
    for k, (label, g) in enumerate(d.groupby("controller", sort=False)):
        x = g["value"].to_numpy(float) * curve.scale
        col = f"C{k}"
        ax[0].plot(x, g["success_pct"], "o-", color=col, ms=3, label=label)
        ax[0].fill_between(x, g["success_lo95"], g["success_hi95"], color=col, alpha=0.2,
                           lw=0)
        ax[1].plot(x, g["cep90_m"], "o-", color=col, ms=3, label=label)
    ax[0].axhline(SUCCESS_EDGE_PCT, color="k", ls=":", lw=1, label=f"{SUCCESS_EDGE_PCT:g} %")
    ax[0].set_ylabel("success (%), Wilson 95 % band")
    ax[0].set_ylim(-2, 102)
    ax[1].set_yscale("log")
    ax[1].set_ylabel("CEP90 (m)")
    for a in ax:
        a.set_xlabel(curve.axis or curve.param)
        a.grid(alpha=0.3, which="both")
        a.legend(fontsize=8, loc="best")
    n = int(d["episodes"].iloc[0]) if len(d) else 0
    fig.suptitle(f"Robustness: {curve.title or curve.param}"
                 + (f" (base \"{base_name}\", {n} episodes per point)" if base_name else ""))
    fig.tight_layout()
    return _save(fig, Path(stem))


def _runs(flags: Sequence[bool]) -> list[tuple[int, int]]:
    """(first, last) indices of each run of consecutive True flags."""
    out: list[tuple[int, int]] = []
    start = None
    for i, f in enumerate([*flags, False]):
        if f and start is None:
            start = i
        elif not f and start is not None:
            out.append((start, i - 1))
            start = None
    return out


def drop_sentence(table: pd.DataFrame, curve: Curve, controller: str,
                  edge: float = SUCCESS_EDGE_PCT, unit: str = "") -> str:
    """One sentence on where a controller's success falls below ``edge`` per cent on a curve.

    Computed from the table: the values where success is at least ``edge`` (as runs of
    consecutive points), and the first point past each such run with its Wilson interval.
    """
    g = table[(table["param"] == curve.param) & (table["controller"] == controller)]
    who = DISPLAY_NAMES.get(controller, controller)
    if g.empty:
        return f"No results for the {who}."
    vals = [curve.label(v) + unit for v in g["value"]]
    succ = g["success_pct"].to_numpy(float)
    lo, hi = g["success_lo95"].to_numpy(float), g["success_hi95"].to_numpy(float)
    ok = succ >= edge

    def at(i: int) -> str:
        return f"{vals[i]} ({succ[i]:.2f} %, 95 % interval {lo[i]:.2f}-{hi[i]:.2f} %)"

    def span(a: int, b: int) -> str:
        return vals[a] if a == b else f"{vals[a]} to {vals[b]}"

    if ok.all():
        i = int(np.argmin(succ))
        return (f"The {who} stays at or above {edge:g} % success at every value "
                f"tested ({span(0, len(vals) - 1)}); its lowest is {at(i)}.")
    if not ok.any():
        i = int(np.argmax(succ))
        return (f"The {who} is below {edge:g} % success at every value tested; its "
                f"highest is {at(i)}.")
    runs = _runs(list(ok))
    passing = ", ".join(span(a, b) for a, b in runs)
    drops = []
    for a, b in runs:
        if a > 0:
            drops.append(f"at {at(a - 1)}, the value before {vals[a]}")
        if b + 1 < len(vals):
            drops.append(f"at {at(b + 1)}, the value after {vals[b]}")
    return (f"The {who} holds at least {edge:g} % success at {passing}, and falls below it "
            f"{' and '.join(drops)}.")


_UNITS = {"lag_s": " s", "range_m": " km", "divert_deg": " deg"}


def render_page(table: pd.DataFrame, curves: Sequence[Curve], page: str | os.PathLike[str],
                figures: Mapping[str, Path], record: Mapping[str, Any]) -> Path:
    """Write the robustness page: per curve its figure, a table and the computed sentences.

    The figures are copied into ``figures/`` beside the page.
    """
    from hgg.common.atomic import atomic_path, atomic_write_text

    page = Path(page)
    fig_dir = page.parent / "figures"
    fig_dir.mkdir(parents=True, exist_ok=True)
    ctrls = list(dict.fromkeys(table["controller"]))
    n = sorted(set(int(x) for x in table["episodes"]))
    L = [
        "# Robustness curves",
        "",
        "Generated by `hgg sweep --standard` (`make robustness`) from its own results; do not "
        "edit by hand.",
        "",
        f"Each curve moves one parameter of the base scenario \"{record.get('base')}\" and "
        f"flies {_listed(['the ' + DISPLAY_NAMES.get(c, c) for c in ctrls])} at every value, {', '.join(map(str, n))} episodes per "
        "point. Every point flies the same episode seeds, and points with the same "
        "randomisers on draw the same numbers (initial states, failures, a variation "
        "U(-v, v) scaled with v), so neighbouring points differ by the parameter, not by the "
        "draw (a value of 0 turns its randomiser off, which changes the draws after it). "
        f"Success (miss < 1 km, |altitude error| < 1 km) is shown with its Wilson 95 % "
        f"band; CEP90 is the radius about the target holding 90 % of the impacts, in the "
        f"target-centred North-East frame. The dotted line marks {SUCCESS_EDGE_PCT:g} % "
        "success.",
        "",
        f"- command: `{' '.join(record.get('command', []))}`",
        f"- seed {record.get('seed')}, commit `{record.get('git_commit')}`, "
        f"{record.get('created_utc')}, {record.get('wall_time_s')} s wall on "
        f"{record.get('workers')} worker(s)",
        *[f"- {k}: `{v}`" for k, v in (record.get("models") or {}).items()],
        "",
    ]
    for c in curves:
        unit = unit_of(c)
        L += [f"## {c.title[:1].upper() + c.title[1:] if c.title else c.param} (`{c.param}`)",
              ""]
        members = GROUPS.get(c.param)
        if members or c.fixed:
            what = f"`{c.param}` sets {', '.join(members)}" if members else ""
            held = ", ".join(f"{k} = {v}" for k, v in c.fixed.items())
            L += ["; ".join(x for x in (what, f"held: {held}" if held else "") if x) + ".", ""]
        L += [" ".join(drop_sentence(table, c, ctl, unit=unit) for ctl in ctrls), ""]
        src = figures.get(c.param)
        if src is not None and src.exists():
            dst = fig_dir / src.name
            with atomic_path(dst) as tmp:
                shutil.copyfile(src, tmp)
            L += [f"![{c.title}](figures/{dst.name})", ""]
        d = table[table["param"] == c.param]
        body = pd.DataFrame({
            "value": [c.label(v) + unit for v in d["value"]],
            "controller": d["controller"],
            "n": d["episodes"].astype(int),
            "success %": [f"{s:.2f} [{a:.2f}, {b:.2f}]" for s, a, b in
                          zip(d["success_pct"], d["success_lo95"], d["success_hi95"],
                              strict=True)],
            "violation %": [f"{s:.2f} [{a:.2f}, {b:.2f}]" for s, a, b in
                            zip(d["violation_pct"], d["violation_lo95"], d["violation_hi95"],
                                strict=True)],
            "CEP50 (m)": [_m(x) for x in d["cep50_m"]],
            "CEP90 (m)": [_m(x) for x in d["cep90_m"]],
            "miss max (m)": [_m(x) for x in d["miss_max_m"]],
            "\\|V err\\| μ (m/s)": [_m(x) for x in d["speed_err_mean_mps"]],
        })
        L += ["<details><summary>numbers</summary>", "",
              body.to_markdown(index=False, disable_numparse=True), "", "</details>", ""]
    return atomic_write_text(page, "\n".join(L).rstrip() + "\n")


def _listed(items: Sequence[str]) -> str:
    """``a``, ``a and b``, ``a, b and c``."""
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " and " + items[-1]


def unit_of(curve: Curve) -> str:
    """The unit a curve's values are shown in on the page and the terminal (" %", " s"...)."""
    return _UNITS.get(curve.param, " %" if curve.scale == 100.0 else "")


def write_folder(out: str | os.PathLike[str], table: pd.DataFrame, episodes: pd.DataFrame,
                 curves: Sequence[Curve], record: dict[str, Any], base_name: str
                 ) -> tuple[Path, dict[str, Path]]:
    """Write the sweep's results folder as a unit (see the module docstring).

    Args:
        out: the results folder (replaced as a whole once everything is written).
        table: the ``sweep.csv`` frame of :func:`sweep`.
        episodes: its episodes (:data:`EPISODE_KEEP` columns are kept).
        curves: the curves flown, one figure each.
        record: the provenance record (``provenance.json``).
        base_name: the base scenario's name, for the figures' titles.

    Returns:
        (the folder's final path, parameter -> its PNG figure inside that folder).
    """
    from hgg.common.atomic import atomic_path
    from hgg.common.results_folder import ResultsFolder
    from hgg.evaluation.writers import write_csv

    with ResultsFolder(out) as folder:
        write_csv(table, folder.path / "sweep.csv")
        with atomic_path(folder.path / "episodes.csv.gz") as tmp:
            episodes[list(EPISODE_KEEP)].to_csv(tmp, index=False, lineterminator="\n",
                                                compression="gzip")
        figs = {}
        for c in curves:
            figs[c.param] = figure(table, c, folder.path / f"sweep_{c.param}", base_name)[0]
        dest = folder.commit(record)
    return dest, {k: dest / p.name for k, p in figs.items()}


def _m(x: float) -> str:
    if not math.isfinite(x):
        return "–"
    return f"{x:.0f}" if abs(x) >= 10 else f"{x:.1f}"
