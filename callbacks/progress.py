"""A progress bar for training: steps, elapsed and remaining time, current success rate."""

from __future__ import annotations

from collections import deque
from typing import Any

from stable_baselines3.common.callbacks import BaseCallback

__all__ = ["ProgressCallback"]


class ProgressCallback(BaseCallback):
    """tqdm bar over the run's env steps, with the success rate of the last ``window`` episodes.

    Args:
        total_timesteps: the run's total (the bar's end); ``None``: read from the model.
        window: episodes in the success-rate window.
        verbose: SB3 verbosity.
    """

    def __init__(self, total_timesteps: int | None = None, window: int = 200, verbose: int = 0) -> None:
        super().__init__(verbose)
        self.total = total_timesteps
        self._succ: deque[bool] = deque(maxlen=window)
        self._bar: Any = None

    def _on_training_start(self) -> None:
        from tqdm.auto import tqdm

        m: Any = self.model
        total = self.total or m._total_timesteps
        self._bar = tqdm(
            total=total, initial=m.num_timesteps, unit="step", unit_scale=True, dynamic_ncols=True,
            bar_format="{l_bar}{bar}| {n_fmt}/{total_fmt} [{elapsed}<{remaining}, {rate_fmt}{postfix}]",
        )

    def _on_step(self) -> bool:
        for info in self.locals.get("infos", ()):
            if "success" in info and "episode_return" in info:
                self._succ.append(bool(info["success"]))
        if self._bar is not None:
            self._bar.update(self.model.num_timesteps - self._bar.n)  # type: ignore[union-attr]
            if self._succ and self.n_calls % 64 == 0:
                self._bar.set_postfix_str(f"success {sum(self._succ) / len(self._succ):.1%}")
        return True

    def _on_training_end(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None
