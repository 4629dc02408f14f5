"""The paper's figures from saved results (matplotlib, Agg backend, PNG and PDF).

* Fig. 4 and Fig. 5: learning curves (Fig. 4: mean, SD and minimum reward, mean and maximum
  steps per episode; Fig. 5: terminal miss) read from a training run's TensorBoard event
  files, with the step of the policy in use marked.
* Fig. 6: terminal miss scatter in the target-centred North-East frame, with its CEP50 and
  CEP90 circles, and histograms of the signed altitude and speed errors (so a bias shows),
  one scenario ("Optim").
* Fig. 7: one trajectory: altitude, speed, heading error, flight-path-angle error,
  velocity-field error, angle of attack, bank angle and range against time, and the ground
  track.
* Fig. 8: heating rate, dynamic pressure and load against time, with their limits.

``hgg figures --results results`` (:mod:`hgg.cli.figures`) redraws them from
``results/policy/episodes.csv`` and ``results/policy/trajectory.csv`` (and the same under
``results/lqr``) without flying any episode; ``--logdir`` names the TensorBoard run
(default: the newest under ``runs/``).
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

from hgg.common.atomic import atomic_path  # noqa: E402
from hgg.model.params import (  # noqa: E402
    DYN_PRESSURE_MAX_PA,
    HEATING_MAX_W_M2,
    LOAD_MAX_MPS2,
)

__all__ = [
    "fig6_accuracy",
    "fig7_trajectory",
    "fig8_constraints",
    "fig4_fig5_learning",
    "read_scalars",
    "find_event_dirs",
    "make_figures",
]

R2D = 180.0 / math.pi
LIMITS = {"heating_kw_m2": HEATING_MAX_W_M2 / 1e3, "dyn_pressure_pa": DYN_PRESSURE_MAX_PA,
          "load_mps2": LOAD_MAX_MPS2}
"""Eq. 8's limits in the figures' units."""


def _save(fig: Any, stem: Path) -> list[Path]:
    """Save ``fig`` as ``stem.png`` (150 dpi) and ``stem.pdf`` atomically, then close it."""
    out = []
    for ext in (".png", ".pdf"):
        path = stem.with_suffix(ext)
        with atomic_path(path) as tmp:
            fig.savefig(tmp, dpi=150, bbox_inches="tight", format=ext[1:])
        out.append(path)
    plt.close(fig)
    return out


def fig6_figure(episodes: pd.DataFrame, scenario: str = "Optim", title: str = "Meta-RL"
                ) -> Any:
    """The Fig. 6 matplotlib figure (see :func:`fig6_accuracy`); the caller closes it."""
    import numpy as np

    from hgg.results.stats import cep

    d = episodes[episodes["scenario"] == scenario] if "scenario" in episodes else episodes
    if d.empty:
        d = episodes
        scenario = ", ".join(dict.fromkeys(episodes["scenario"])) if "scenario" in episodes \
            else ""
    fig, ax = plt.subplots(1, 3, figsize=(13, 4))
    ax[0].scatter(d["miss_east_m"], d["miss_north_m"], s=4, alpha=0.5)
    ax[0].plot([0], [0], "r+", ms=12, mew=2, label="target")
    ang = np.linspace(0, 2 * np.pi, 181)
    for q, ls in ((0.5, "--"), (0.9, ":")):
        r = cep(d["miss_north_m"], d["miss_east_m"], q)
        if math.isfinite(r):
            ax[0].plot(r * np.cos(ang), r * np.sin(ang), "k", ls=ls, lw=1,
                       label=f"CEP{int(q * 100)} {r:.0f} m")
    ax[0].set_xlabel("East (m)")
    ax[0].set_ylabel("North (m)")
    ax[0].set_title("Terminal miss")
    ax[0].set_aspect("equal", adjustable="datalim")
    ax[0].legend(loc="best", fontsize=8)
    ax[0].grid(alpha=0.3)
    for a, col, lab, c in ((ax[1], "alt_err_m", "altitude error (m)", "C2"),
                           (ax[2], "speed_err_mps", "speed error (m/s)", "C1")):
        v = d[col].astype(float)
        a.hist(v, bins=50, color=c)
        a.axvline(0.0, color="k", lw=1)
        a.axvline(float(v.mean()), color="r", ls="--", lw=1, label=f"mean {v.mean():.1f}")
        a.set_xlabel(f"{lab}, signed")
        a.set_ylabel("episodes")
        a.legend(fontsize=8, loc="best")
        a.grid(alpha=0.3)
    fig.suptitle(f"{title} guidance accuracy (\"{scenario}\", {len(d)} episodes)")
    fig.tight_layout()
    return fig


def fig6_accuracy(episodes: pd.DataFrame, stem: str | os.PathLike[str],
                  scenario: str = "Optim", title: str = "Meta-RL") -> list[Path]:
    """Fig. 6: miss scatter (North-East, target-centred) and signed error histograms.

    The scatter carries the CEP50 and CEP90 circles (radii about the target holding 50 % and
    90 % of the impacts, :func:`hgg.results.stats.cep`); the histograms show the signed altitude [m]
    and speed [m/s] errors with their means, so that a bias is seen.

    Args:
        episodes: per-episode frame with ``scenario, miss_north_m, miss_east_m,
            alt_err_m, speed_err_mps``.
        stem: output path without suffix.
        scenario: the scenario to plot (all rows when it is absent).
        title: controller name for the title.

    Returns:
        The PNG and PDF paths.
    """
    return _save(fig6_figure(episodes, scenario, title), Path(stem))


def fig7_trajectory(traj: pd.DataFrame, stem: str | os.PathLike[str],
                    title: str = "Meta-RL") -> list[Path]:
    """Fig. 7: one recorded trajectory (see :func:`hgg.evaluation.record_trajectory`).

    Returns:
        The PNG and PDF paths.
    """
    t = traj["t"].to_numpy()
    panels = [
        ("Altitude (km)", traj["alt_m"] / 1e3),
        ("Speed (m/s)", traj["V"]),
        ("Heading error (deg)", traj["psi_err"] * R2D),
        ("Flight-path angle error (deg)", traj["gamma_err"] * R2D),
        ("Velocity-field error (m/s)", traj["v_err_mps"]),
        ("Angle of attack (deg)", traj["alpha"] * R2D),
        ("Bank angle (deg)", traj["sigma"] * R2D),
        ("Range to target (km)", traj["range_m"] / 1e3),
    ]
    fig, axes = plt.subplots(3, 3, figsize=(13, 10))
    for a, (lab, y) in zip(axes.flat, panels, strict=False):
        a.plot(t, y, lw=1.2)
        a.set_xlabel("time (s)")
        a.set_ylabel(lab)
        a.grid(alpha=0.3)
    g = axes.flat[8]
    g.plot(traj["theta"] * R2D, traj["phi"] * R2D, lw=1.2, label="ground track")
    g.plot(traj["target_theta"].iloc[-1] * R2D, traj["target_phi"].iloc[-1] * R2D, "r*",
           ms=12, label="target")
    g.plot(traj["theta"].iloc[0] * R2D, traj["phi"].iloc[0] * R2D, "go", label="start")
    g.set_xlabel("longitude (deg)")
    g.set_ylabel("latitude (deg)")
    g.legend(fontsize=8)
    g.grid(alpha=0.3)
    scen = traj["scenario"].iloc[0] if "scenario" in traj else ""
    fig.suptitle(f"{title} guidance sample trajectory (\"{scen}\")")
    fig.tight_layout()
    return _save(fig, Path(stem))


def fig8_constraints(traj: pd.DataFrame, stem: str | os.PathLike[str],
                     limits: Mapping[str, float] | None = None,
                     title: str = "Meta-RL") -> list[Path]:
    """Fig. 8: heating rate, dynamic pressure and load along the trajectory, with limits.

    Args:
        traj: recorded trajectory with ``t, heating_w_m2, dyn_pressure_pa, load_mps2``.
        stem: output path without suffix.
        limits: ``heating_kw_m2, dyn_pressure_pa, load_mps2`` (default Eq. 8).

    Returns:
        The PNG and PDF paths.
    """
    lim = dict(LIMITS)
    lim.update(limits or {})
    t = traj["t"]
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8))
    for a, y, key, lab in (
        (axes[0], traj["heating_w_m2"] / 1e3, "heating_kw_m2", "Heating rate (kW/m$^2$)"),
        (axes[1], traj["dyn_pressure_pa"], "dyn_pressure_pa", "Dynamic pressure (Pa)"),
        (axes[2], traj["load_mps2"], "load_mps2", "Load (m/s$^2$)"),
    ):
        a.plot(t, y, lw=1.2)
        a.axhline(lim[key], color="r", ls="--", lw=1, label="limit")
        a.set_xlabel("time (s)")
        a.set_ylabel(lab)
        a.legend(fontsize=8)
        a.grid(alpha=0.3)
    scen = traj["scenario"].iloc[0] if "scenario" in traj else ""
    fig.suptitle(f"{title} guidance sample constraints (\"{scen}\")")
    fig.tight_layout()
    return _save(fig, Path(stem))


# -- learning curves ---------------------------------------------------------------------------
def find_event_dirs(root: str | os.PathLike[str]) -> list[Path]:
    """Folders under ``root`` (or ``root`` itself) holding TensorBoard event files, newest
    last (by the newest event file's modification time)."""
    root = Path(root)
    if not root.exists():
        return []
    files = list(root.rglob("events.out.tfevents.*"))
    dirs: dict[Path, float] = {}
    for f in files:
        dirs[f.parent] = max(dirs.get(f.parent, 0.0), f.stat().st_mtime)
    return sorted(dirs, key=lambda d: dirs[d])


LEARNING_CURVES = "learning_curves.csv"
"""File name of a model's learning curves, kept beside an exported policy (column ``step``,
then one column per scalar tag)."""


def read_scalars(logdir: str | os.PathLike[str]) -> dict[str, pd.Series]:
    """Every scalar series of a run: its TensorBoard event files, or a learning-curve CSV.

    Args:
        logdir: a run folder with event files, or a CSV as :func:`export_learning_curves`
            writes.

    Returns:
        tag -> Series of values indexed by step (later writes win on a repeated step).
    """
    if Path(logdir).suffix == ".csv":
        table = pd.read_csv(logdir).set_index("step")
        return {str(t): table[t].dropna().rename(str(t)) for t in table.columns}
    from tensorboard.backend.event_processing import event_accumulator

    acc = event_accumulator.EventAccumulator(str(logdir), size_guidance={"scalars": 0})
    acc.Reload()
    out = {}
    for tag in acc.Tags().get("scalars", []):
        ev = acc.Scalars(tag)
        s = pd.Series([e.value for e in ev], index=[e.step for e in ev], name=tag)
        out[tag] = s[~s.index.duplicated(keep="last")].sort_index()
    return out


def export_learning_curves(logdir: str | os.PathLike[str], out_csv: str | os.PathLike[str]
                           ) -> Path:
    """Write the episode statistics of a TensorBoard run (``episode/*`` and ``rollout/*``
    tags; ``logdir`` may be a run folder or any folder above its event files) as one CSV, small enough to keep beside the exported policy for Figs. 4-5."""
    runs = find_event_dirs(logdir)
    if not runs:
        raise ValueError(f"no TensorBoard event files under {logdir}")
    sc = {t: v for t, v in read_scalars(runs[-1]).items()
          if t.startswith(("episode/", "rollout/"))}
    if not sc:
        raise ValueError(f"no episode/* or rollout/* scalars in {logdir}")
    table = pd.DataFrame(sc).sort_index()
    table.index.name = "step"
    out = Path(out_csv)
    table.to_csv(out, float_format="%.6g")
    return out


def learning_log_for(model: str | os.PathLike[str]) -> Path | None:
    """Where a policy's own learning curves are: the model folder's ``learning_curves.csv``,
    else the nearest folder above the model that holds TensorBoard event files (a model
    saved inside its training run); ``None`` if neither exists."""
    path = Path(model).resolve()
    folder = path if path.is_dir() else path.parent
    if (folder / LEARNING_CURVES).exists():
        return folder / LEARNING_CURVES
    for parent in [folder, *folder.parents][:4]:
        runs = find_event_dirs(parent)
        if runs:
            return runs[-1]
    return None


def _pick(tags: Sequence[str], *patterns: str) -> str | None:
    """The first tag matching a regex pattern (case-insensitive), patterns tried in order;
    training-rollout tags are preferred to ``eval/`` ones."""
    ordered = [t for t in tags if not t.startswith("eval/")] + \
        [t for t in tags if t.startswith("eval/")]
    for pat in patterns:
        rx = re.compile(pat, re.I)
        for t in ordered:
            if rx.search(t):
                return t
    return None


# Tag patterns, most specific first: the hgg EpisodeStatsCallback's ``episode/*`` statistics
# (per rollout, as the paper's curves), then SB3's ``rollout/*`` running means.
_REWARD = {
    "mean": (r"^episode/return_mean$", r"return[/_]mean", r"ep_rew_mean", r"rew\w*[/_]mean"),
    "sd": (r"^episode/return_std$", r"return[/_](std|sd)", r"rew\w*[/_](std|sd)"),
    "min": (r"^episode/return_min$", r"return[/_]min", r"rew\w*[/_]min"),
}
_STEPS = {
    "mean": (r"^episode/length_mean$", r"(len|steps)\w*[/_]mean"),
    "max": (r"^episode/length_max$", r"(len|steps)\w*[/_]max"),
}
_MISS = {
    "mean": (r"^episode/miss_m_mean$", r"miss\w*[/_]mean", r"mean_?miss"),
    "sd": (r"^episode/miss_m_std$", r"miss\w*[/_](std|sd)"),
    "min": (r"^episode/miss_m_min$", r"miss\w*[/_]min"),
    "max": (r"^episode/miss_m_max$", r"miss\w*[/_]max", r"max_?miss"),
}


def _mark_step(ax: Any, step: float | None) -> None:
    if step is not None:
        ax.axvline(float(step), color="r", ls="-.", lw=1, label=f"policy in use ({step:,.0f})")


def fig4_fig5_learning(logdir: str | os.PathLike[str], out_dir: str | os.PathLike[str],
                       policy_step: float | None = None) -> list[Path]:
    """Figs. 4 and 5 from a run's scalars; tolerant of which tags exist.

    Fig. 4 draws the paper's series: mean, standard deviation and minimum episode reward
    (left axis) and mean and maximum steps per episode (right axis); Fig. 5 the mean,
    mean + sd, minimum and maximum terminal miss. Curves whose tags are absent are left out;
    a figure with no curve at all is not written. The x axis is the logged step (environment
    steps for SB3).

    Args:
        logdir: a run folder with event files, or a learning-curve CSV.
        out_dir: where to write.
        policy_step: env step of the policy in use (the checkpoint evaluated), marked by a
            vertical line on both figures; None marks nothing.

    Returns:
        Paths written.
    """
    sc = read_scalars(logdir)
    tags = sorted(sc)
    out_dir = Path(out_dir)
    written: list[Path] = []
    r = {k: _pick(tags, *v) for k, v in _REWARD.items()}
    st = {k: _pick(tags, *v) for k, v in _STEPS.items()}
    if any(r.values()) or any(st.values()):
        fig, ax = plt.subplots(figsize=(8, 4.5))
        if r["mean"]:
            ax.plot(sc[r["mean"]], label="Mean R")
        if r["sd"]:
            ax.plot(sc[r["sd"]], label="SD R")
        if r["min"]:
            ax.plot(sc[r["min"]], label="Min R")
        _mark_step(ax, policy_step)
        ax.set_xlabel("step")
        ax.set_ylabel("episode reward")
        ax.grid(alpha=0.3)
        h1, l1 = ax.get_legend_handles_labels()
        if any(st.values()):
            ax2 = ax.twinx()
            for key, lab, ls in (("mean", "Mean steps", "--"), ("max", "Max steps", ":")):
                tag = st[key]
                if tag:
                    ax2.plot(sc[tag], ls, color="k", lw=1, label=lab)
            ax2.set_ylabel("steps per episode")
            h2, l2 = ax2.get_legend_handles_labels()
            h1, l1 = h1 + h2, l1 + l2
        ax.legend(h1, l1, fontsize=8, loc="best")
        ax.set_title("Optimisation reward history")
        fig.tight_layout()
        written += _save(fig, out_dir / "fig4_reward")
    m = {k: _pick(tags, *v) for k, v in _MISS.items()}
    if any(m.values()):
        fig, ax = plt.subplots(figsize=(8, 4.5))
        if m["mean"]:
            ax.plot(sc[m["mean"]], label="Mean miss")
            if m["sd"]:
                sd = sc[m["sd"]].reindex(sc[m["mean"]].index).interpolate()
                ax.plot(sc[m["mean"]] + sd, label="Mean + sd")
        for key, lab in (("min", "Min miss"), ("max", "Max miss")):
            tag = m[key]
            if tag:
                ax.plot(sc[tag], label=lab)
        _mark_step(ax, policy_step)
        ax.set_yscale("log")
        ax.set_xlabel("step")
        ax.set_ylabel("terminal miss (m)")
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=8)
        ax.set_title("Optimisation miss history")
        fig.tight_layout()
        written += _save(fig, out_dir / "fig5_miss")
    return written


# -- everything --------------------------------------------------------------------------------
def policy_step_of(results_dir: str | os.PathLike[str]) -> float | None:
    """The env step at which the evaluated policy was saved: ``num_timesteps`` of the policy
    named by ``results_dir/policy/provenance.json`` (None when any of it is missing)."""
    import json

    prov = Path(results_dir) / "policy" / "provenance.json"
    try:
        model = json.loads(prov.read_text()).get("model_path")
    except (OSError, ValueError):
        return None
    if not model:
        return None
    from hgg.common.repo import REPO_ROOT

    p = Path(model)
    if not p.is_absolute() and not p.exists() and REPO_ROOT is not None:
        p = REPO_ROOT / p  # provenance names files inside the repository relative to it
    meta = p / "policy.json" if p.is_dir() else p.with_name("policy.json")
    try:
        steps = json.loads(meta.read_text()).get("num_timesteps")
    except (OSError, ValueError):
        return None
    return float(steps) if isinstance(steps, (int, float)) else None


def make_figures(results_dir: str | os.PathLike[str], out_dir: str | os.PathLike[str] | None = None,
                 logdir: str | os.PathLike[str] | None = None, quiet: bool = False,
                 learning_curves: bool = True, policy_step: float | None = None
                 ) -> list[Path]:
    """Draw every figure the saved results allow.

    Args:
        results_dir: results folder with ``policy/`` and/or ``lqr/`` (each with
            ``episodes.csv`` and ``trajectory.csv``).
        out_dir: where to write (default ``results_dir/figures``).
        logdir: for Figs. 4-5, a learning-curve CSV, a TensorBoard run folder, or a folder of
            runs (the newest is used); default ``runs``; the figures are skipped when none
            is found.
        quiet: do not print what was skipped.
        learning_curves: ``False`` skips Figs. 4-5 (no learning curves known for the policy).
        policy_step: env step of the evaluated policy, marked on Figs. 4-5 (default: read
            with :func:`policy_step_of`).

    Returns:
        Paths written.
    """
    results = Path(results_dir)
    out = Path(out_dir) if out_dir else results / "figures"
    written: list[Path] = []

    def note(msg: str) -> None:
        if not quiet:
            print(f"hgg figures: {msg}")

    for label, suffix, scen, title in (("policy", "", "Optim", "Meta-RL"),
                                       ("lqr", "_lqr", "Optim-E", "LQR")):
        ep = results / label / "episodes.csv"
        if ep.exists():
            written += fig6_accuracy(pd.read_csv(ep), out / f"fig6_accuracy{suffix}", scen,
                                     title)
        else:
            note(f"no {ep}, skipping Fig. 6{suffix}")
        tr = results / label / "trajectory.csv"
        if tr.exists():
            traj = pd.read_csv(tr)
            written += fig7_trajectory(traj, out / f"fig7_trajectory{suffix}", title)
            written += fig8_constraints(traj, out / f"fig8_constraints{suffix}", title=title)
        else:
            note(f"no {tr}, skipping Figs. 7-8{suffix}")
    if not learning_curves:
        note("no learning curves for this policy, skipping Figs. 4-5")
        return written
    if logdir is not None and Path(logdir).suffix == ".csv":
        runs = [Path(logdir)] if Path(logdir).exists() else []
    else:
        runs = find_event_dirs(logdir if logdir is not None else "runs")
    if runs:
        step = policy_step if policy_step is not None else policy_step_of(results)
        got = fig4_fig5_learning(runs[-1], out, step)
        if not got:
            note(f"no reward/length/miss scalars in {runs[-1]}, skipping Figs. 4-5")
        written += got
    else:
        note(f"no TensorBoard event files under {logdir or 'runs'}, skipping Figs. 4-5")
    return written
