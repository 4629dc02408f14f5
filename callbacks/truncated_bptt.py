"""Truncated backpropagation through time for RecurrentPPO: shorter training sequences.

sb3-contrib trains its recurrent policy on whole sequences: each env's part of the rollout,
cut only where an episode starts, so with 256-step rollouts and 300-step episodes the LSTM
is unrolled over up to 256 steps, one after the other. On a CPU that serial recurrence is
most of the update's cost. :class:`TruncatedBPTTCallback` cuts the sequences further, into
pieces of at most ``max_length`` steps. Each piece starts from the recurrent state the
policy had at that step while collecting the rollout, which the rollout buffer stores for
every step anyway; gradients then flow back at most ``max_length`` steps (the standard
truncated-BPTT trade, also made by RLlib's ``max_seq_len`` and R2D2's stored states).
Forward values at the first update epoch are unchanged; later epochs start each piece from
the rollout's (slightly older) state rather than recomputing it.

The callback fills one hook, ``_on_training_start``: it replaces the model's rollout buffer
by a :class:`hgg.learn.buffers.ChunkedRecurrentRolloutBuffer` with the same settings.
"""

from __future__ import annotations

from stable_baselines3.common.callbacks import BaseCallback

__all__ = ["TruncatedBPTTCallback"]


class TruncatedBPTTCallback(BaseCallback):
    """Train the recurrent policy on sequences of at most ``max_length`` steps.

    Args:
        max_length: longest training sequence [guidance steps]; at least 1.
        verbose: 1 prints the change once.
    """

    def __init__(self, max_length: int = 32, verbose: int = 0) -> None:
        super().__init__(verbose)
        if not isinstance(max_length, int) or isinstance(max_length, bool) or max_length < 1:
            raise ValueError(f"max_length must be a positive integer, got {max_length!r}")
        self.max_length = max_length

    def _on_training_start(self) -> None:
        from hgg.learn.buffers import ChunkedRecurrentRolloutBuffer

        buf = getattr(self.model, "rollout_buffer", None)
        if buf is None or not hasattr(buf, "hidden_state_shape"):
            raise TypeError(
                "TruncatedBPTTCallback needs a recurrent algorithm (sb3-contrib RecurrentPPO); "
                f"{type(self.model).__name__} has no recurrent rollout buffer"
            )
        if isinstance(buf, ChunkedRecurrentRolloutBuffer) and buf.max_length == self.max_length:
            return
        self.model.rollout_buffer = ChunkedRecurrentRolloutBuffer.like(  # type: ignore[attr-defined]
            buf, self.max_length
        )
        if self.verbose:
            print(f"TruncatedBPTTCallback: training sequences of at most {self.max_length} steps")

    def _on_step(self) -> bool:
        return True
