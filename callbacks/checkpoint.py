"""Periodic checkpoints of a run: the model (with optimizer state) and its VecNormalize."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from stable_baselines3.common.callbacks import BaseCallback

from callbacks._every import Every

__all__ = ["RunCheckpointCallback"]


class RunCheckpointCallback(BaseCallback):
    """Save ``step_<n>.zip`` and ``step_<n>_vecnormalize.pkl`` every ``save_freq`` env steps.

    Checkpoints are taken at the start of a rollout, i.e. right after an update, so the saved
    step counter, weights and optimizer state belong together. :meth:`save_now` is what
    ``hgg train`` calls on Ctrl-C and at the end.

    Args:
        save_freq: env steps between checkpoints.
        save_path: folder (``None``: ``./checkpoints``).
        keep: how many periodic checkpoints to keep (older ones are deleted; 0 keeps all).
        verbose: SB3 verbosity.
    """

    def __init__(
        self, save_freq: int = 1_000_000, save_path: str | None = None, keep: int = 3, verbose: int = 0
    ) -> None:
        super().__init__(verbose)
        self.save_freq = int(save_freq)
        self.save_path = Path(save_path or "checkpoints")
        self.keep = int(keep)
        self._every = Every(self.save_freq)

    def _init_callback(self) -> None:
        self.save_path.mkdir(parents=True, exist_ok=True)
        self._every.start(self.model.num_timesteps)  # type: ignore[union-attr]

    def save_now(self, tag: str | None = None) -> Path:
        """Save the model and normalisation statistics now; returns the ``.zip`` path."""
        m: Any = self.model
        self.save_path.mkdir(parents=True, exist_ok=True)
        name = tag or f"step_{m.num_timesteps:010d}"
        zip_path = self.save_path / f"{name}.zip"
        m.save(zip_path)
        vn = m.get_vec_normalize_env()
        if vn is not None:
            vn.save(str(self.save_path / f"{name}_vecnormalize.pkl"))
        if self.verbose:
            print(f"checkpoint: {zip_path}")
        return zip_path

    def _on_step(self) -> bool:
        return True

    def _on_rollout_start(self) -> None:
        m: Any = self.model
        if not self._every.due(m.num_timesteps):
            return
        self.save_now()
        if self.keep > 0:
            old = sorted(self.save_path.glob("step_*.zip"))[: -self.keep]
            for z in old:
                z.unlink(missing_ok=True)
                Path(str(z.with_suffix("")) + "_vecnormalize.pkl").unlink(missing_ok=True)
