"""The paper's KL servo: learning rate and clip range steered to a KL-divergence target.

SB3 sets the optimizer's learning rate from ``model.lr_schedule`` and reads the clip range
from ``model.clip_range`` at the start of every update, so writing the optimizer's rate from
a callback would be undone. :class:`KLServoCallback` instead replaces both schedules by
:class:`ServoSchedule` objects (the original schedule times a factor) and changes the factors
once per update. The schedules are saved with the model, so a resumed run keeps its factors.

Rule (from the first author's public PPO code, see docs/READING-NOTES): after each update,
with KL the update's approximate KL divergence (SB3's ``train/approx_kl``),

* KL < target / 2: clip range x 1.5 (at most ``clip_max``); once the clip range is above
  half of ``clip_max``, learning-rate factor x 1.5 (at most ``lr_factor_max``);
* KL > 2 target: clip range / 1.5 (at least ``clip_min``); once it is at most twice
  ``clip_min``, learning-rate factor / 1.5 (at least ``lr_factor_min``).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from stable_baselines3.common.callbacks import BaseCallback

__all__ = ["KLServoCallback", "ServoSchedule"]


class ServoSchedule:
    """A schedule scaled by a factor that a servo changes: ``value(p) = factor * base(p)``.

    Args:
        base: the original schedule (progress remaining in [0, 1] -> value).
        factor: initial factor.
    """

    def __init__(self, base: Callable[[float], float], factor: float = 1.0) -> None:
        self.base = base
        self.factor = float(factor)

    def __call__(self, progress_remaining: float) -> float:
        return float(self.base(progress_remaining)) * self.factor

    def __repr__(self) -> str:
        return f"ServoSchedule({self.base!r}, factor={self.factor:.4g})"


def _find_servo(*candidates: Any) -> ServoSchedule | None:
    """The :class:`ServoSchedule` among the candidates or inside SB3 ``FloatSchedule`` wrappers."""
    for c in candidates:
        while c is not None:
            if isinstance(c, ServoSchedule):
                return c
            c = getattr(c, "value_schedule", None)
    return None


class KLServoCallback(BaseCallback):
    """Servo the learning rate and clip range to a KL target, once per update.

    Args:
        kl_target: target approximate KL divergence per update (paper: 0.001).
        clip_min: floor of the clip range.
        clip_max: cap of the clip range.
        lr_factor_min: floor of the learning-rate factor.
        lr_factor_max: cap of the learning-rate factor.
        step: multiplicative step of each change.
        early_stop: if set, stop an update's epochs when a minibatch KL exceeds
            ``early_stop x kl_target`` (sets SB3's ``target_kl``).
        verbose: SB3 verbosity.
    """

    def __init__(
        self,
        kl_target: float = 0.001,
        clip_min: float = 0.01,
        clip_max: float = 0.5,
        lr_factor_min: float = 0.1,
        lr_factor_max: float = 10.0,
        step: float = 1.5,
        early_stop: float | None = None,
        verbose: int = 0,
    ) -> None:
        super().__init__(verbose)
        if kl_target <= 0 or step <= 1:
            raise ValueError("kl_target must be > 0 and step > 1")
        self.kl_target = float(kl_target)
        self.clip_min, self.clip_max = float(clip_min), float(clip_max)
        self.lr_min, self.lr_max = float(lr_factor_min), float(lr_factor_max)
        self.step = float(step)
        self.early_stop = early_stop
        self._seen_updates = -1

    def _init_callback(self) -> None:
        m: Any = self.model
        # The servo schedule is also stored as ``learning_rate``: SB3 rebuilds
        # ``lr_schedule`` from it when a saved model is loaded, so the factor survives a resume.
        lr = _find_servo(m.learning_rate, m.lr_schedule) or ServoSchedule(m.lr_schedule)
        m.learning_rate = m.lr_schedule = lr
        m.clip_range = _find_servo(m.clip_range) or ServoSchedule(m.clip_range)
        if self.early_stop is not None:
            # SB3 stops when a minibatch KL exceeds 1.5 x target_kl.
            m.target_kl = self.early_stop * self.kl_target / 1.5
        self._seen_updates = m._n_updates

    @property
    def lr_schedule(self) -> ServoSchedule:
        return self.model.lr_schedule  # type: ignore[union-attr,return-value,attr-defined]

    @property
    def clip_schedule(self) -> ServoSchedule:
        return self.model.clip_range  # type: ignore[union-attr,return-value,attr-defined]

    def update(self, kl: float, progress_remaining: float = 1.0) -> None:
        """Apply the servo rule once for an update whose approximate KL was ``kl``."""
        lr_s, clip_s = self.lr_schedule, self.clip_schedule
        base_clip = max(float(clip_s.base(progress_remaining)), 1e-12)
        clip = clip_s(progress_remaining)
        if kl < self.kl_target / 2:
            clip = min(clip * self.step, self.clip_max)
            if clip > self.clip_max / 2:
                lr_s.factor = min(lr_s.factor * self.step, self.lr_max)
        elif kl > 2 * self.kl_target:
            clip = max(clip / self.step, self.clip_min)
            if clip <= 2 * self.clip_min:
                lr_s.factor = max(lr_s.factor / self.step, self.lr_min)
        clip_s.factor = clip / base_clip

    def _on_step(self) -> bool:
        return True

    def _on_rollout_start(self) -> None:
        # Called after each update (train) and before the next rollout.
        m: Any = self.model
        if m._n_updates == self._seen_updates:
            return
        self._seen_updates = m._n_updates
        kl = self.logger.name_to_value.get("train/approx_kl")
        if kl is None:
            return
        self.update(float(kl), m._current_progress_remaining)
        # Only what SB3 does not log already: the KL, rate and clip range in force are its
        # train/approx_kl, train/learning_rate and train/clip_range.
        self.logger.record("servo/lr_factor", self.lr_schedule.factor)
        self.logger.record("servo/clip_factor", self.clip_schedule.factor)
        self.logger.record("servo/kl_target", self.kl_target)
