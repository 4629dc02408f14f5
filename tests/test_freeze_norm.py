"""FreezeNormalizationCallback: the statistics stop changing after the warm-up, not before."""

from __future__ import annotations

import numpy as np
import pytest
from stable_baselines3.common.callbacks import BaseCallback

from callbacks.freeze_norm import FreezeNormalizationCallback


class _Counts(BaseCallback):
    """Records the observation statistics' count at the end of every rollout."""

    def __init__(self) -> None:
        super().__init__()
        self.counts: list[tuple[int, float]] = []

    def _on_rollout_end(self) -> None:
        vn = self.model.get_vec_normalize_env()
        self.counts.append((self.model.num_timesteps, float(vn.obs_rms.count)))

    def _on_step(self) -> bool:
        return True


def test_statistics_freeze_after_the_warm_up() -> None:
    from sb3_contrib import RecurrentPPO
    from stable_baselines3.common.vec_env import VecNormalize

    from hgg.envs.vec import GlideVecEnv

    env = VecNormalize(GlideVecEnv(4, "Optim", seed=0))
    model = RecurrentPPO("MlpLstmPolicy", env, n_steps=32, batch_size=64, n_epochs=1, seed=0,
                         policy_kwargs={"lstm_hidden_size": 8, "net_arch": [8]})
    counts = _Counts()
    freeze = FreezeNormalizationCallback(after_steps=256)
    model.learn(640, callback=[freeze, counts])
    c = dict(counts.counts)
    assert c[128] > 0  # counted from the first rollout
    assert c[256] > c[128]  # still learning the statistics before the warm-up ends
    assert c[384] == c[256] and c[640] == c[256]  # frozen from 256 steps on
    assert freeze.frozen and env.training is False
    assert np.isfinite(env.obs_rms.var).all()


def test_negative_warm_up_is_refused() -> None:
    with pytest.raises(ValueError, match="after_steps"):
        FreezeNormalizationCallback(after_steps=-1)
