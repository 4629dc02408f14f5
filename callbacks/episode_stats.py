"""TensorBoard statistics of the episodes that ended during each rollout."""

from __future__ import annotations

import csv
import time
from pathlib import Path
from typing import Any

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

__all__ = ["EpisodeStatsCallback"]

_CONSTRAINTS = ("heating", "dyn_pressure", "load")
_PEAKS = ("peak_heating_w_m2", "peak_dyn_pressure_pa", "peak_load_mps2")

#: CSV columns, in order
FIELDS = (
    ["timesteps", "wall_s", "episodes"]
    + [f"{n}_{s}" for n in ("miss_m", "alt_err_m", "speed_err_mps") for s in ("mean", "std", "max")]
    + ["miss_m_median", "success_rate", "violation_rate"]
    + [f"violation_{c}_rate" for c in _CONSTRAINTS]
    + [f"{p}_{s}" for p in _PEAKS for s in ("mean", "max")]
    + ["length_mean", "return_mean", "learning_rate", "clip_range", "approx_kl"]
    + ["return_std", "return_min", "length_max"]
)


class EpisodeStatsCallback(BaseCallback):
    """Log, once per rollout, the end-of-episode statistics of the episodes that ended in it.

    Written under ``episode/``: terminal miss (mean, std, max, median; m), absolute altitude
    error (m) and speed error (m/s), success rate, violation rate (any, and per constraint),
    peak heating rate (W/m^2), dynamic pressure (Pa) and load (m/s^2), episode length (mean
    and max, steps) and return (mean, standard deviation and minimum: the series of the
    paper's Fig. 4). Optionally appends the same numbers, with the learning rate, clip range
    and approximate KL in force, to a CSV file (one row per rollout), which ``hgg.learn.train``
    uses for learning-curve plots; those three are not logged to TensorBoard again, where
    SB3's ``train/learning_rate``, ``train/clip_range`` and ``train/approx_kl`` hold them.

    Args:
        csv_path: CSV file to append rows to (``None``: no file).
        verbose: SB3 verbosity.
    """

    def __init__(self, csv_path: str | None = None, verbose: int = 0) -> None:
        super().__init__(verbose)
        self.csv_path = csv_path
        self._infos: list[dict[str, Any]] = []
        self._t0 = time.perf_counter()
        self.last: dict[str, float] = {}

    def _on_step(self) -> bool:
        for info in self.locals.get("infos", ()):
            if "miss_m" in info and "episode_return" in info:
                self._infos.append(info)
        return True

    def _on_rollout_end(self) -> None:
        m: Any = self.model
        row: dict[str, float] = {
            "timesteps": float(m.num_timesteps),
            "wall_s": time.perf_counter() - self._t0,
            "episodes": float(len(self._infos)),
        }
        if self._infos:
            inf = self._infos
            miss = np.array([i["miss_m"] for i in inf], float)
            alt = np.abs(np.array([i["alt_err_m"] for i in inf], float))
            spd = np.abs(np.array([i["speed_err_mps"] for i in inf], float))
            for name, v in (("miss_m", miss), ("alt_err_m", alt), ("speed_err_mps", spd)):
                row[f"{name}_mean"] = float(v.mean())
                row[f"{name}_std"] = float(v.std())
                row[f"{name}_max"] = float(v.max())
            row["miss_m_median"] = float(np.median(miss))
            row["success_rate"] = float(np.mean([bool(i["success"]) for i in inf]))
            row["violation_rate"] = float(np.mean([bool(i["violation"]) for i in inf]))
            for c in _CONSTRAINTS:
                row[f"violation_{c}_rate"] = float(
                    np.mean([bool(i.get("violations", {}).get(c, False)) for i in inf])
                )
            for key in _PEAKS:
                v = np.array([i[key] for i in inf], float)
                row[f"{key}_mean"] = float(v.mean())
                row[f"{key}_max"] = float(v.max())
            steps = np.array([i["episode_steps"] for i in inf], float)
            ret = np.array([i["episode_return"] for i in inf], float)
            row["length_mean"] = float(steps.mean())
            row["length_max"] = float(steps.max())
            row["return_mean"] = float(ret.mean())
            row["return_std"] = float(ret.std())
            row["return_min"] = float(ret.min())
            for k, v in row.items():
                if k not in ("timesteps", "wall_s"):
                    self.logger.record(f"episode/{k}", v)
        p = m._current_progress_remaining
        row["learning_rate"] = float(m.lr_schedule(p))
        row["clip_range"] = float(m.clip_range(p))
        kl = self.logger.name_to_value.get("train/approx_kl")
        row["approx_kl"] = float("nan") if kl is None else float(kl)
        self.last = row
        self._infos = []
        if self.csv_path:
            path = Path(self.csv_path)
            new = not path.exists()
            with open(path, "a", newline="") as f:
                w = csv.DictWriter(f, fieldnames=FIELDS, restval="nan", extrasaction="ignore")
                if new:
                    w.writeheader()
                w.writerow(row)
