"""Freeze the observation (and reward) normalisation statistics after a warm-up.

Why: ``VecNormalize`` keeps updating its running mean and variance for the whole run, so the
network's inputs drift as the flights it produces change. One lead for the fading
generalisation (docs/rounds/round1.md) is that late in training the statistics narrow onto the
nominal trajectories, so an off-nominal flight (a shorter range, larger aero errors) lands
further out in normalised units. :class:`FreezeNormalizationCallback` stops the updates once
``after_steps`` env steps have been taken; the statistics then stay as they were, and are
saved and exported with the model as usual.
"""

from __future__ import annotations

from typing import Any

from stable_baselines3.common.callbacks import BaseCallback

__all__ = ["FreezeNormalizationCallback"]


class FreezeNormalizationCallback(BaseCallback):
    """Stop ``VecNormalize`` updating its statistics after ``after_steps`` env steps.

    Args:
        after_steps: env steps of warm-up during which the statistics are updated.
        verbose: 1 prints a line when the statistics are frozen.
    """

    def __init__(self, after_steps: int = 500_000, verbose: int = 0) -> None:
        super().__init__(verbose)
        if int(after_steps) < 0:
            raise ValueError(f"after_steps must be >= 0, got {after_steps}")
        self.after_steps = int(after_steps)
        self.frozen = False

    def _vec_normalize(self) -> Any:
        return self.model.get_vec_normalize_env()  # type: ignore[union-attr]

    def _check(self) -> None:
        vn = self._vec_normalize()
        if vn is None or self.model is None or self.model.num_timesteps < self.after_steps:
            return
        # ``training = False`` stops both running statistics; normalisation itself goes on.
        vn.training = False
        if not self.frozen and self.verbose:
            print(f"normalisation statistics frozen at {self.model.num_timesteps:,} steps")
        self.frozen = True

    def _on_training_start(self) -> None:
        self._check()  # a resumed run past its warm-up stays frozen

    def _on_rollout_end(self) -> None:
        self._check()

    def _on_step(self) -> bool:
        return True
