"""A recurrent rollout buffer whose training sequences are at most a given length.

See :mod:`callbacks.truncated_bptt` for why and how it is switched on.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch as th
from sb3_contrib.common.recurrent.buffers import RecurrentRolloutBuffer
from sb3_contrib.common.recurrent.type_aliases import RecurrentRolloutBufferSamples, RNNStates

__all__ = ["ChunkedRecurrentRolloutBuffer"]


class ChunkedRecurrentRolloutBuffer(RecurrentRolloutBuffer):
    """sb3-contrib's :class:`RecurrentRolloutBuffer`, with sequences cut every ``max_length``
    steps of each env as well as where an episode starts.

    A cut that is not an episode start keeps the recurrent state stored for that step (its
    ``episode_starts`` entry stays 0), so the policy resumes from where the rollout was.

    Args:
        *args: as :class:`RecurrentRolloutBuffer`.
        max_length: longest sequence [steps].
        **kwargs: as :class:`RecurrentRolloutBuffer`.
    """

    def __init__(self, *args: Any, max_length: int = 32, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        if max_length < 1:
            raise ValueError(f"max_length must be at least 1, got {max_length}")
        self.max_length = int(max_length)
        # Flattened env-major like the buffer's own arrays: index env * buffer_size + step.
        step = np.arange(self.buffer_size)
        self._cuts = np.tile((step % self.max_length == 0).astype(np.float32), self.n_envs)

    @classmethod
    def like(cls, buf: RecurrentRolloutBuffer, max_length: int) -> ChunkedRecurrentRolloutBuffer:
        """A new, empty buffer with the settings of ``buf`` and sequences cut at ``max_length``."""
        return cls(
            buf.buffer_size, buf.observation_space, buf.action_space, buf.hidden_state_shape,
            buf.device, gae_lambda=buf.gae_lambda, gamma=buf.gamma, n_envs=buf.n_envs,
            max_length=max_length,
        )

    def _get_samples(  # type: ignore[override]
        self, batch_inds: np.ndarray, env_change: np.ndarray, env: Any = None
    ) -> RecurrentRolloutBufferSamples:
        """The parent's minibatch, with the extra cuts, padded with array indexing.

        Same tensors as :meth:`RecurrentRolloutBuffer._get_samples` (tested), but the
        sequences are gathered by one index array instead of a Python loop over sequences,
        which would cost more than the update itself with hundreds of short sequences.
        """
        cuts = self._cuts.reshape(env_change.shape)  # SB3 flattens env_change to (N, 1)
        first = np.logical_or(
            self.episode_starts[batch_inds].ravel() > 0, np.maximum(env_change, cuts)[batch_inds].ravel() > 0
        )
        first[0] = True
        seq_start = np.flatnonzero(first)
        lengths = np.diff(np.append(seq_start, batch_inds.shape[0]))
        n_seq, max_len = seq_start.shape[0], int(lengths.max())
        t = np.arange(max_len)
        valid = t[None, :] < lengths[:, None]  # (n_seq, max_len)
        rows = batch_inds[np.where(valid, seq_start[:, None] + t[None, :], 0)]
        # kept for code that reads them after a call, as the parent's
        self.seq_start_indices = seq_start  # type: ignore[assignment]

        def padded(arr: np.ndarray) -> th.Tensor:
            out = arr[rows]
            out[~valid] = 0
            return self.to_torch(out.reshape((n_seq * max_len, *arr.shape[1:])))

        def flat(arr: np.ndarray) -> th.Tensor:
            return padded(arr.reshape(arr.shape[0])).flatten()

        starts = batch_inds[seq_start]

        def state(arr: np.ndarray) -> th.Tensor:
            # (N, layers, width) -> (layers, n_seq, width)
            return self.to_torch(arr[starts].swapaxes(0, 1)).contiguous()

        return RecurrentRolloutBufferSamples(
            observations=padded(self.observations),
            actions=padded(self.actions),
            old_values=flat(self.values),
            old_log_prob=flat(self.log_probs),
            advantages=flat(self.advantages),
            returns=flat(self.returns),
            lstm_states=RNNStates(
                (state(self.hidden_states_pi), state(self.cell_states_pi)),
                (state(self.hidden_states_vf), state(self.cell_states_vf)),
            ),
            episode_starts=flat(self.episode_starts),
            mask=self.to_torch(valid.astype(np.float32).ravel()),
        )
