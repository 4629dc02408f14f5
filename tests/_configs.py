"""Training configs for tests: the main recipe shrunk so that a run takes seconds."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

ROOT = Path(__file__).resolve().parent.parent
ENV = "hgg/HypersonicGlide-v0"


def small_main_config(path: Path, callbacks: list[Any], **changes: Any) -> Path:
    """Write the main config (zoo_configs/ppo_lstm_optim.yml) to ``path`` shrunk to 8 envs x
    64 steps (512 steps per rollout), 2 epochs and 2048 steps in all, with ``callbacks`` as
    its callback list and ``changes`` over the block; returns ``path``. A mixed batch
    (``ScenarioMix``) keeps its share of the envs (16 of 64 becomes 2 of 8)."""
    data = yaml.safe_load((ROOT / "zoo_configs" / "ppo_lstm_optim.yml").read_text())
    block = data[ENV]
    shrink = 8 / block["n_envs"]
    block.update(n_envs=8, n_steps=64, batch_size=256, n_epochs=2, n_timesteps=2048)
    for wrapper in block.get("vec_env_wrapper") or []:
        for entry in (wrapper.get("hgg.envs.mix.ScenarioMix") or {}).get("mix", []):
            entry["envs"] = max(1, round(entry["envs"] * shrink))
    block["callback"] = callbacks
    block.update(changes)
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path
