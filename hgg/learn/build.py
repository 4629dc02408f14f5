"""What a training segment runs: its envs, its model (new or loaded), and its callbacks.

It also refuses, before anything is trained, what could not work: a resume whose new config
changes the network or the envs, and a config whose periodic checks would never come
(:func:`check_a_best_can_be_kept`).
"""

from __future__ import annotations

import inspect
from pathlib import Path
from typing import Any

from hgg.learn.config import ConfigError

__all__ = ["apply_schedules", "build_model", "check_a_best_can_be_kept", "continued_settings",
           "dashboard_for", "instantiate_callbacks", "make_env", "rollout_size", "uses_servo"]


def rollout_size(cfg: Any) -> int:
    """Env steps per rollout (``n_envs x n_steps``): SB3 trains in whole rollouts."""
    return int(cfg.n_envs * int(cfg.algo_kwargs.get("n_steps", 128)))


def make_env(cfg: Any, env_seed: int, vecnorm_path: Path | None = None) -> Any:
    """The training envs of a config, wrapped and normalised as it says (or with saved
    statistics); the wrappers go inside the normalisation, as the zoo puts them."""
    from stable_baselines3.common.vec_env import VecNormalize

    from hgg.envs.vec import GlideVecEnv

    env: Any = GlideVecEnv(cfg.n_envs, seed=env_seed, **cfg.env_kwargs)
    for i, (name, cls, kwargs) in enumerate(cfg.vec_env_wrappers):
        try:
            env = cls(env, **kwargs)
        except ValueError as exc:  # ParameterError too: a bad mix, a bad teacher setting
            raise ConfigError(f"{cfg.source}: key vec_env_wrapper[{i}] ({name}): {exc}") from None
    if vecnorm_path is not None:
        env = VecNormalize.load(str(vecnorm_path), env)
        env.training = True
    elif cfg.normalize is not None:
        kw = dict(cfg.normalize)
        kw.setdefault("gamma", cfg.algo_kwargs.get("gamma", 0.99))
        env = VecNormalize(env, **kw)
    return env


def build_model(cfg: Any, env: Any, seed: int, tensorboard_log: str | None) -> Any:
    """A fresh ``RecurrentPPO`` for a checked config."""
    from sb3_contrib import RecurrentPPO

    kwargs = dict(cfg.algo_kwargs)
    kwargs.setdefault("verbose", 0)
    policy_kwargs = dict(cfg.policy_kwargs)
    return RecurrentPPO(
        cfg.policy, env, seed=seed, tensorboard_log=tensorboard_log,
        policy_kwargs=policy_kwargs or None, **kwargs,
    )


def continued_settings(run_cfg: Any, new: Any, config: str | Path
                       ) -> tuple[dict[str, Any], dict[str, Any]]:
    """The settings a resumed run takes from a new config (e.g. a fine-tuning phase).

    The network, envs and rollout size must stay; the algorithm settings come from the new
    config.

    Returns:
        The keyword arguments for ``RecurrentPPO.load``, and the learning rate and clip range
        to set after loading (:func:`apply_schedules`, so the servo's factors are kept).

    Raises:
        ConfigError: a key that may not change differs from the run's.
    """
    for key in ("n_envs", "policy_name", "policy_kwargs", "normalize", "env_kwargs",
                "vec_env_wrappers"):
        if getattr(new, key) != getattr(run_cfg, key):
            raise ConfigError(f"{config}: key {key} differs from the run's; cannot resume")
    if new.algo_kwargs.get("n_steps") != run_cfg.algo_kwargs.get("n_steps"):
        raise ConfigError(f"{config}: key n_steps differs from the run's; cannot resume")
    load_kwargs = {k: v for k, v in new.algo_kwargs.items() if k not in ("n_steps", "device")}
    schedules = {k: load_kwargs.pop(k) for k in ("learning_rate", "clip_range")
                 if k in load_kwargs}
    return load_kwargs, schedules


def uses_servo(cfg: Any) -> bool:
    """Whether a config runs the KL servo."""
    from callbacks.kl_servo import KLServoCallback

    return any(isinstance(cls, type) and issubclass(cls, KLServoCallback)
               for _name, cls, _kw in cfg.callbacks)


def apply_schedules(model: Any, schedules: dict[str, Any], keep_servo: bool) -> None:
    """Set a loaded model's learning rate and clip range to a new config's values.

    ``RecurrentPPO.load(..., learning_rate=x)`` would overwrite the saved servo schedules
    with plain values, and the servo callback would then start again from factor 1. Here the
    new value becomes the base of a :class:`~callbacks.kl_servo.ServoSchedule` that keeps the
    saved factor, when ``keep_servo`` (the new config runs the servo too).
    """
    from stable_baselines3.common.utils import FloatSchedule

    from callbacks.kl_servo import ServoSchedule, _find_servo

    if "learning_rate" in schedules:
        new = schedules["learning_rate"]
        old = _find_servo(model.learning_rate, model.lr_schedule) if keep_servo else None
        model.learning_rate = new if old is None else ServoSchedule(FloatSchedule(new), old.factor)
        model._setup_lr_schedule()
    if "clip_range" in schedules:
        new = schedules["clip_range"]
        old = _find_servo(model.clip_range) if keep_servo else None
        model.clip_range = FloatSchedule(
            new if old is None else ServoSchedule(FloatSchedule(new), old.factor)
        )


def _eval_freq(cls: type, kwargs: dict[str, Any]) -> int:
    """A check callback's ``eval_freq``: as configured, else its constructor's default."""
    if "eval_freq" in kwargs:
        return int(kwargs["eval_freq"])
    return int(inspect.signature(cls).parameters["eval_freq"].default)


def check_a_best_can_be_kept(cfg: Any, n_timesteps: int, config: str | Path) -> None:
    """Refuse a config whose checks would all come after the end of training.

    A :class:`~callbacks.evaluation.DeterministicEvalCallback` flies its first check at the
    first rollout end at or past ``eval_freq`` env steps; training ends at the first rollout
    end at or past ``n_timesteps``. When no check callback's first check comes by then, the
    run would train to the end and keep no ``best/`` policy. A config without a check
    callback passes (a plain ``hgg train`` needs none).

    Raises:
        ConfigError: every check callback's first check comes after the last rollout.
    """
    from callbacks.evaluation import DeterministicEvalCallback

    freqs = [_eval_freq(cls, kw) for _name, cls, kw in cfg.callbacks
             if isinstance(cls, type) and issubclass(cls, DeterministicEvalCallback)]
    if not freqs:
        return
    rollout = rollout_size(cfg)
    end = -(-int(n_timesteps) // rollout) * rollout  # the last rollout end
    first = min(freqs)
    if first > end:
        raise ConfigError(
            f"{config}: n_timesteps {int(n_timesteps)} is below the first check at {first} "
            f"steps (DeterministicEvalCallback eval_freq {first}; training ends at {end} "
            "steps, after whole rollouts): no best/ policy would be kept; lower eval_freq "
            "or raise n_timesteps"
        )


def instantiate_callbacks(cfg: Any, run_dir: Path | None) -> list[Any]:
    """The config's callbacks, built; files they write default to the run folder.

    Raises:
        ConfigError: a callback refuses its settings (the message names the config, the
            callback's key and then gives the callback's own).
    """
    out = []
    for i, (name, cls, kwargs) in enumerate(cfg.callbacks):
        kw = dict(kwargs)
        params = inspect.signature(cls.__init__).parameters
        if run_dir is not None:
            if "save_path" in params and kw.get("save_path") is None:
                kw["save_path"] = str(run_dir)
            if "csv_path" in params and kw.get("csv_path") is None:
                kw["csv_path"] = str(run_dir / "progress.csv")
        try:
            out.append(cls(**kw))
        except ValueError as exc:  # as make_env does for a wrapper
            raise ConfigError(f"{cfg.source}: key callback[{i}] ({name}): {exc}") from None
    return out


def _fig6(episodes: Any, scenario: str, title: str) -> Any:
    """The paper's Fig. 6 of a check's episodes (matplotlib is imported at the first check)."""
    from hgg.results.figures import fig6_figure

    return fig6_figure(episodes, scenario, title)


def dashboard_for(callbacks: list[Any]) -> Any:
    """The run's :class:`~callbacks.dashboard.DashboardCallback`, wired to the others.

    It gets the first KL servo's target and the Fig. 6 drawing, and every check of the
    run's :class:`~callbacks.evaluation.DeterministicEvalCallback` s. Place it after them in
    the callback list, so it logs each check at the end of the rollout that flew it.
    """
    from callbacks.dashboard import DashboardCallback
    from callbacks.evaluation import DeterministicEvalCallback
    from callbacks.kl_servo import KLServoCallback

    kl_target = next((c.kl_target for c in callbacks if isinstance(c, KLServoCallback)), None)
    dash = DashboardCallback(kl_target=kl_target, figure=_fig6)
    for cb in callbacks:
        if isinstance(cb, DeterministicEvalCallback):
            cb.check_listeners.append(dash.add_check)
    return dash
