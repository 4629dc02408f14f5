"""An exponential moving average of a policy's weights, for the checks to fly instead of the
last iterate.

Why: late in a run the checks of one seed still move by a few episodes in a thousand from one
check to the next (docs/rounds/round16.md): each PPO update leaves the weights somewhere
along a noisy path. Averaging the weights over the last few hundred thousand steps, as
Polyak averaging and stochastic weight averaging do for supervised nets, smooths that path.
The average is a different policy from any iterate, so it is flown and chosen by the run's
rule like any other check (:class:`callbacks.evaluation.DeterministicEvalCallback`, its
``average`` argument); training itself goes on with the raw weights.

The average starts at ``after_steps``, which should come after the observation statistics are
frozen (:class:`callbacks.freeze_norm.FreezeNormalizationCallback`): weights learnt under
different input scalings do not average into anything meaningful.
"""

from __future__ import annotations

import contextlib
import pickle
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import torch

__all__ = ["PolicyAverage"]


class PolicyAverage:
    """Exponential moving average of a torch module's floating-point state.

    After each update ``avg = decay * avg + (1 - decay) * w``; the first update at or after
    ``after_steps`` env steps starts the average at the weights of the time. Integer buffers
    are not averaged (none in hgg's policies; they would be copied).

    Args:
        decay: weight kept per update (one update per rollout), in (0, 1). With 16,384 env
            steps per rollout, 0.95 gives a half-life of about 13.5 rollouts (221k steps).
        after_steps: env steps before the average starts.
    """

    def __init__(self, decay: float = 0.95, after_steps: int = 1_000_000) -> None:
        if not 0.0 < float(decay) < 1.0:
            raise ValueError(f"average decay must lie in (0, 1), got {decay!r}")
        if int(after_steps) < 0:
            raise ValueError(f"average after_steps must be >= 0, got {after_steps!r}")
        self.decay = float(decay)
        self.after_steps = int(after_steps)
        self.state: dict[str, torch.Tensor] | None = None
        self.updates = 0
        self.timesteps = -1  # env steps at the last update

    @property
    def active(self) -> bool:
        """Whether the average has started."""
        return self.state is not None

    def update(self, module: torch.nn.Module, timesteps: int) -> None:
        """Fold the module's current weights into the average (no-op before ``after_steps``)."""
        if int(timesteps) < self.after_steps:
            return
        with torch.no_grad():
            now = module.state_dict()
            if self.state is None:
                self.state = {k: v.detach().clone() for k, v in now.items()}
            else:
                for k, v in now.items():
                    a = self.state[k]
                    if a.is_floating_point():
                        a.mul_(self.decay).add_(v.detach(), alpha=1.0 - self.decay)
                    else:
                        a.copy_(v)
        self.updates += 1
        self.timesteps = int(timesteps)

    @contextlib.contextmanager
    def swapped_in(self, module: torch.nn.Module) -> Iterator[bool]:
        """Load the averaged weights into ``module`` for the ``with`` block, then restore.

        Yields True when the average was swapped in, False when it has not started (the
        module then keeps its own weights).
        """
        if self.state is None:
            yield False
            return
        with torch.no_grad():
            own = {k: v.detach().clone() for k, v in module.state_dict().items()}
            module.load_state_dict(self.state)
        try:
            yield True
        finally:
            with torch.no_grad():
                module.load_state_dict(own)

    def save(self, path: str | Path) -> None:
        """Write the average to ``path`` (atomically: a kill leaves the old file or the new)."""
        from hgg.common.atomic import atomic_path

        with atomic_path(path) as tmp:
            torch.save({"decay": self.decay, "after_steps": self.after_steps,
                        "updates": self.updates, "timesteps": self.timesteps,
                        "state": self.state}, tmp)

    def restore(self, path: str | Path, timesteps: int, rollout: int) -> str:
        """Take up the average saved at ``path`` by an earlier segment of the same run.

        The file is written at every rollout's end, after folding in the weights and before
        PPO's update, so a model resumed from a checkpoint at ``timesteps`` continues the
        average saved at the last rollout end at or before it: ``timesteps - rollout < saved <= timesteps``. A file from later
        (a kill after the last checkpoint) or much earlier belongs to another training
        history; the average then starts again, and the returned message says so.

        Returns:
            What was done, in words (for the run's log).
        """
        path = Path(path)
        if not path.is_file():
            return "no saved weight average; it starts afresh"
        try:
            data: dict[str, Any] = torch.load(path, map_location="cpu", weights_only=True)
            saved = int(data["timesteps"])
            same = float(data["decay"]) == self.decay and int(data["after_steps"]) == self.after_steps
        except (OSError, RuntimeError, ValueError, KeyError, TypeError, EOFError,
                pickle.UnpicklingError) as e:
            return f"{path}: unreadable ({e}); the weight average starts afresh"
        if not same:
            return f"{path}: saved with other settings; the weight average starts afresh"
        if data["state"] is None:
            return "the saved weight average had not started; it starts when due"
        if not timesteps - rollout < saved <= timesteps:
            return (f"{path}: saved at {saved:,} steps, the run resumes at {timesteps:,}; "
                    "the weight average starts afresh")
        self.state = data["state"]
        self.updates = int(data["updates"])
        self.timesteps = saved
        return f"weight average resumed ({self.updates} updates, saved at {saved:,} steps)"
