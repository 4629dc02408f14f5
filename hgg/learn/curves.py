"""A run's learning curves, as the paper's Figs. 4 and 5: reward and terminal miss per
rollout, with the deterministic checks and the start of each resumed segment."""

from __future__ import annotations

import csv
import json
from pathlib import Path
from typing import Any

__all__ = ["plot_learning_curves", "split_segments"]


def split_segments(items: list[dict[str, Any]], clock: str) -> list[list[dict[str, Any]]]:
    """Cut a log into its resumed segments: each segment's ``clock`` column starts again."""
    parts: list[list[dict[str, Any]]] = []
    last = float("inf")
    for it in items:
        t = float(it[clock])
        if t < last and (not parts or parts[-1]):
            parts.append([])
        parts[-1].append(it)
        last = t
    return parts


def _num(v: Any) -> float:
    try:
        return float(v)
    except (TypeError, ValueError):
        return float("nan")


def _read_run(run: Path) -> tuple[list[list[dict]], list[dict], list[list[dict]]]:
    """The rollouts per segment, the segments' records and the checks per segment."""
    from hgg.common.atomic import read_jsonl

    with open(run / "progress.csv") as f:
        rows = list(csv.DictReader(f))
    meta_file = run / "meta.json"
    seg_meta = json.loads(meta_file.read_text()).get("segments", []) if meta_file.is_file() else []
    evs = read_jsonl(run / "evaluations.jsonl")
    return split_segments(rows, "wall_s"), seg_meta, split_segments(evs, "train_wall_s") if evs else []


def _draw_segments(ax1: Any, ax2: Any, segs: list[list[dict]], seg_meta: list[dict],
                   ev_segs: list[list[dict]], colors: list[str]) -> None:
    """One colour per segment: its mean return (top), mean and median miss and checks."""
    import numpy as np

    for k, seg in enumerate(segs):
        x = np.array([_num(r["timesteps"]) for r in seg]) / 1e6
        label = f"segment {k}"
        if k < len(seg_meta) and seg_meta[k].get("config"):
            label += f" ({seg_meta[k]['config']})"
        col = colors[k % len(colors)]
        ax1.plot(x, [_num(r["return_mean"]) for r in seg], lw=1, color=col, label=label)
        ax2.semilogy(x, [_num(r["miss_m_mean"]) for r in seg], lw=1, color=col)
        ax2.semilogy(x, [_num(r["miss_m_median"]) for r in seg], lw=0.8, ls="--", color=col)
        if k < len(ev_segs):
            ev = ev_segs[k]
            ax2.semilogy([e["timesteps"] / 1e6 for e in ev], [e["miss_mean_m"] for e in ev], "o",
                         ms=3.5, color=col)


def _label_axes(ax1: Any, ax2: Any, mark_timesteps: int | None) -> None:
    """Titles, legends, the 1 km line and the marker of the kept policy."""
    ax1.set_ylabel("mean episode return")
    ax1.set_title("Training rollouts, Optim scenario")
    ax1.legend(fontsize=7)
    ax2.plot([], [], "k-", lw=1, label="mean miss, training rollout")
    ax2.plot([], [], "k--", lw=0.8, label="median miss, training rollout")
    ax2.plot([], [], "ko", ms=3.5, label="mean miss, deterministic check (500 episodes)")
    if mark_timesteps is not None:
        for ax in (ax1, ax2):
            ax.axvline(mark_timesteps / 1e6, color="k", lw=0.8, ls="-.")
        ax2.plot([], [], "k-.", lw=0.8, label=f"policy kept ({mark_timesteps / 1e6:.2f}M steps)")
    ax2.axhline(1000, color="k", lw=0.6, ls=":")
    ax2.set_ylabel("terminal miss (m)")
    ax2.set_xlabel("env steps (millions)")
    ax2.legend(fontsize=8)
    for ax in (ax1, ax2):
        ax.grid(alpha=0.3)


def plot_learning_curves(
    run_dir: str | Path, out_png: str | Path, mark_timesteps: int | None = None
) -> Path:
    """Reward and terminal miss per rollout of a run, as the paper's Figs. 4 and 5.

    Reads ``progress.csv`` (training episodes, stochastic policy) and, when present,
    ``evaluations.jsonl`` (deterministic checks); marks where each resumed segment began.

    Args:
        run_dir: the run folder.
        out_png: image to write.
        mark_timesteps: draw a marker line at this step count (e.g. the shipped policy).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    segs, seg_meta, ev_segs = _read_run(Path(run_dir))
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(7.5, 6.5), sharex=True)
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    _draw_segments(ax1, ax2, segs, seg_meta, ev_segs, colors)
    _label_axes(ax1, ax2, mark_timesteps)
    fig.tight_layout()
    out = Path(out_png)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out
