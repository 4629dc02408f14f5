"""The "every N env steps" schedule the periodic callbacks share."""

from __future__ import annotations


class Every:
    """Due once per ``period`` env steps, at the first check at or past each multiple.

    SB3 counts env steps in whole rollouts, so a check lands on the first rollout boundary at
    or after the multiple; the next one is the multiple after that boundary.
    """

    def __init__(self, period: int) -> None:
        self.period = int(period)
        self.next: int | None = None

    def start(self, num_timesteps: int) -> None:
        """Arm the schedule at the run's current step count (a resumed run starts mid-way)."""
        self.next = (num_timesteps // self.period + 1) * self.period

    def due(self, num_timesteps: int) -> bool:
        """True (and re-armed) when ``num_timesteps`` has reached the next multiple."""
        if self.next is None or num_timesteps < self.next:
            return False
        self.start(num_timesteps)
        return True
