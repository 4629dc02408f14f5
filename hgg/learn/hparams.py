"""A run's recipe and result in TensorBoard's HParams tab, so the runs of a study compare
side by side in ``make tensorboard``.

At the end of each segment the run's settings (the config block, flattened to ``a/b/c``
keys, with seed and step budget) and its best check's metrics go out as ``hparams/*`` tags.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

__all__ = ["best_check_metrics", "log_hparams", "recipe_hparams"]


def _flatten(prefix: str, value: Any, out: dict[str, Any]) -> None:
    """Nested settings as ``a/b/c`` keys with bool, int, float or str values."""
    if isinstance(value, dict):
        for k, v in value.items():
            _flatten(f"{prefix}/{k}" if prefix else str(k), v, out)
    elif isinstance(value, bool | int | float | str):
        out[prefix] = value
    elif isinstance(value, list) and all(isinstance(v, bool | int | float | str) for v in value):
        out[prefix] = str(value)
    elif value is None:
        out[prefix] = "None"
    elif isinstance(value, list):  # e.g. the callback list: names, then each one's settings
        names = []
        for item in value:
            if isinstance(item, dict):
                for name, kw in item.items():
                    short = str(name).rsplit(".", 1)[-1]
                    names.append(short)
                    _flatten(f"{prefix}/{short}", kw, out)
            else:
                names.append(str(item).rsplit(".", 1)[-1])
        out[prefix] = ",".join(names)
    else:
        out[prefix] = str(value)


def recipe_hparams(cfg: Any, seed: int, n_timesteps: int, config_path: str) -> dict[str, Any]:
    """A run's recipe as flat HParams: the config block's settings, seed and step budget.

    Args:
        cfg: the checked config (its raw ``block`` is flattened: ``n_envs``, ``n_steps``,
            ``learning_rate``, ``ent_coef``, ``policy``, ``policy_kwargs/lstm_hidden_size``,
            ``callback/KLServoCallback/kl_target``, ...).
        seed: run seed.
        n_timesteps: the step budget of the run.
        config_path: the config file (its stem names the recipe).
    """
    out: dict[str, Any] = {"config": Path(config_path).stem, "seed": int(seed)}
    _flatten("", dict(cfg.block), out)
    out["n_timesteps"] = int(n_timesteps)
    return out


def best_check_metrics(run_dir: Path) -> dict[str, float]:
    """Metrics of a run's best deterministic check (from ``evaluations.jsonl``), as
    ``hparams/*`` tags; empty when the run has no check.

    The best check is the last one marked ``best`` (selection by
    :class:`callbacks.evaluation.DeterministicEvalCallback`'s rule, over all segments).
    """
    from hgg.learn.verdict import kept_check

    best = kept_check(run_dir)
    if best is None:
        return {}
    out = {}
    for k in ("success_rate", "violation_rate", "miss_mean_m", "miss_max_m",
              "speed_err_mean_mps", "timesteps", "train_wall_s"):
        if isinstance(best.get(k), int | float):
            out[f"hparams/best_{k}"] = float(best[k])
    for name, v in (best.get("validation") or {}).items():
        if isinstance(v, dict) and isinstance(v.get("success_rate"), int | float):
            out[f"hparams/best_val/{name}/success_rate"] = float(v["success_rate"])
    return out


def log_hparams(model: Any, hparams: dict[str, Any], run_dir: Path, wall_s: float) -> None:
    """Write the recipe and the best check's metrics to the run's TensorBoard HParams tab.

    SB3's TensorBoard writer turns an ``HParam`` into the plugin's summaries; the metric
    values themselves are ordinary scalars under the same tags.
    """
    from stable_baselines3.common.logger import HParam

    metrics = best_check_metrics(run_dir)
    metrics["hparams/end_timesteps"] = float(model.num_timesteps)
    metrics["hparams/segment_wall_s"] = float(wall_s)
    only_tb = ("stdout", "log", "json", "csv")
    logger = model.logger
    for tag, value in metrics.items():
        logger.record(tag, value, exclude=only_tb)
    logger.record("hparams", HParam(hparams, metrics), exclude=only_tb)
    logger.dump(model.num_timesteps)
