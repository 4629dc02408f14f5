"""Training configs: rl-baselines3-zoo style YAML, loaded and checked before anything runs.

A config file maps an env id to one flat block of settings::

    hgg/HypersonicGlide-v0:
      n_envs: 64
      n_timesteps: 6.0e6
      policy: hgg.learn.policies.FusedLstmPolicy
      normalize: {norm_obs: true, norm_reward: true}
      learning_rate: 1.0e-3
      ...
      policy_kwargs: {lstm_hidden_size: 42, activation_fn: tanh, ...}
      env_kwargs: {scenario: Optim}
      callback:
        - callbacks.episode_stats.EpisodeStatsCallback
        - callbacks.kl_servo.KLServoCallback: {kl_target: 0.001}

Keys: the zoo's own (``n_envs``, ``n_timesteps``, ``normalize``, ``policy``,
``policy_kwargs``, ``env_kwargs``, ``callback``, ``vec_env_wrapper``) and RecurrentPPO's
keyword arguments. Every setting hgg adds lives in a callback's, a wrapper's or the policy's
keyword arguments, so the same file is accepted by ``python -m rl_zoo3.train --algo
ppo_lstm``. ``vec_env_wrapper`` wraps the training envs before normalisation, as the zoo
does; a mixed batch (:class:`hgg.envs.mix.ScenarioMix`) is made that way. A wrapper that
needs hgg's batched env (:class:`hgg.learn.teacher.TeacherReward`, whose teacher reads its
navigation state) trains with ``hgg train`` only, and says so when the zoo builds it.
``policy_kwargs`` is plain data (no Python to evaluate): class-valued entries are dotted
paths or activation names that :mod:`hgg.learn.policies` resolves.

An unknown key or a value of the wrong type raises :class:`ConfigError` naming the key.
"""

from __future__ import annotations

import difflib
import inspect
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from hgg.common.dotted import import_dotted
from hgg.envs.registration import ENV_ID

__all__ = ["ConfigError", "TrainConfig", "import_dotted", "load_config", "parse_config"]

DEFAULT_ENV_ID = ENV_ID  # the registered env (hgg.envs.registration)

_NUM = (int, float)
_NONE = type(None)

#: zoo keys handled by the trainer (not passed to the algorithm)
ZOO_KEYS: dict[str, tuple[type, ...]] = {
    "n_envs": (int,),
    "n_timesteps": _NUM,
    "normalize": (bool, dict),
    "policy": (str,),
    "policy_kwargs": (dict,),
    "env_kwargs": (dict, _NONE),
    "callback": (str, list, dict, _NONE),
    "vec_env_wrapper": (str, list, dict, _NONE),
}

#: RecurrentPPO keyword arguments a config may set, and their accepted YAML types
ALGO_KEYS: dict[str, tuple[type, ...]] = {
    "learning_rate": (*_NUM, str),
    "n_steps": (int,),
    "batch_size": (int,),
    "n_epochs": (int,),
    "gamma": _NUM,
    "gae_lambda": _NUM,
    "clip_range": (*_NUM, str),
    "clip_range_vf": (*_NUM, _NONE),
    "normalize_advantage": (bool,),
    "ent_coef": _NUM,
    "vf_coef": _NUM,
    "max_grad_norm": _NUM,
    "use_sde": (bool,),
    "sde_sample_freq": (int,),
    "target_kl": (*_NUM, _NONE),
    "stats_window_size": (int,),
    "verbose": (int,),
    "device": (str,),
}

NORMALIZE_KEYS: dict[str, tuple[type, ...]] = {
    "norm_obs": (bool,),
    "norm_reward": (bool,),
    "clip_obs": _NUM,
    "clip_reward": _NUM,
    "epsilon": _NUM,
    "gamma": _NUM,
}

ENV_KEYS: dict[str, tuple[type, ...]] = {
    "scenario": (str,),
    "overrides": (dict, _NONE),
    "enforce_constraints": (bool, _NONE),
}

POLICY_KEYS: dict[str, tuple[type, ...]] = {
    "net_arch": (list, dict, _NONE),
    "activation_fn": (str,),
    "ortho_init": (bool,),
    "log_std_init": _NUM,
    "full_std": (bool,),
    "use_expln": (bool,),
    "squash_output": (bool,),
    "features_extractor_class": (str,),
    "features_extractor_kwargs": (dict, _NONE),
    "share_features_extractor": (bool,),
    "normalize_images": (bool,),
    "optimizer_kwargs": (dict, _NONE),
    "lstm_hidden_size": (int,),
    "n_lstm_layers": (int,),
    "shared_lstm": (bool,),
    "enable_critic_lstm": (bool,),
    "lstm_kwargs": (dict, _NONE),
    "critic_hidden_size": (int, _NONE),
}

_POSITIVE_INT = {"n_envs", "n_steps", "batch_size", "n_epochs", "lstm_hidden_size"}


class ConfigError(ValueError):
    """A config file that cannot be used; the message names the file and the key."""


@dataclass
class TrainConfig:
    """A checked training config.

    Attributes:
        env_id: the Gymnasium id the block belongs to.
        n_envs: number of parallel episodes.
        n_timesteps: total env steps to train for.
        policy: policy class (or an sb3-contrib alias such as ``"MlpLstmPolicy"``).
        policy_name: the ``policy`` string as written.
        policy_kwargs: the policy's keyword arguments (plain data as written).
        algo_kwargs: keyword arguments for ``RecurrentPPO`` (schedule strings resolved).
        normalize: ``VecNormalize`` keyword arguments, or ``None`` for no normalisation.
        env_kwargs: keyword arguments of the env (``scenario``, ``overrides``, ...).
        callbacks: ``(dotted name, class, kwargs)`` per configured callback, in order.
        vec_env_wrappers: ``(dotted name, class, kwargs)`` per ``VecEnvWrapper`` around the
            training envs, innermost first.
        block: the raw settings block (for saving with a run).
        source: the file it came from, if any.
    """

    env_id: str
    n_envs: int
    n_timesteps: int
    policy: Any
    policy_name: str
    policy_kwargs: dict[str, Any]
    algo_kwargs: dict[str, Any]
    normalize: dict[str, Any] | None
    env_kwargs: dict[str, Any]
    callbacks: list[tuple[str, type, dict[str, Any]]] = field(default_factory=list)
    vec_env_wrappers: list[tuple[str, type, dict[str, Any]]] = field(default_factory=list)
    block: dict[str, Any] = field(default_factory=dict)
    source: str | None = None


def _type_names(types: tuple[type, ...]) -> str:
    names = {int: "int", float: "float", str: "str", bool: "bool", dict: "mapping", list: "list"}
    return " or ".join(names.get(t, "null" if t is _NONE else t.__name__) for t in types)


def _check_block(
    where: str, block: dict[str, Any], schema: dict[str, tuple[type, ...]], src: str
) -> None:
    for key, value in block.items():
        if not isinstance(key, str) or key not in schema:
            near = difflib.get_close_matches(str(key), list(schema), n=1)
            hint = f" (did you mean {near[0]!r}?)" if near else ""
            raise ConfigError(f"{src}: unknown key {where}{key!s}{hint}")
        types = schema[key]
        ok = isinstance(value, types)
        if isinstance(value, bool) and bool not in types:
            ok = False  # YAML true/false is not a number here
        if not ok:
            extra = ""
            if isinstance(value, str) and float in types:
                extra = " (YAML reads 1e-3 as text: write 1.0e-3 or 1.0e+6)"
            raise ConfigError(
                f"{src}: key {where}{key} must be {_type_names(types)}, "
                f"got {type(value).__name__} {value!r}{extra}"
            )
        if key in _POSITIVE_INT and value is not None and value < 1:
            raise ConfigError(f"{src}: key {where}{key} must be positive, got {value!r}")


def _schedule(name: str, value: Any, src: str) -> Any:
    """Numbers pass through; ``"lin_<x>"`` (the zoo's linear schedule) becomes a callable."""
    if not isinstance(value, str):
        return float(value)
    if value.startswith("lin_"):
        try:
            start = float(value[4:])
        except ValueError:
            raise ConfigError(f"{src}: key {name}: bad linear schedule {value!r}") from None
        from stable_baselines3.common.utils import LinearSchedule

        return LinearSchedule(start, 0.0, 1.0)
    raise ConfigError(
        f"{src}: key {name} must be a number or 'lin_<start>', got {value!r}"
        " (YAML reads 1e-3 as text: write 1.0e-3 or 1.0e+6)"
    )


def _dotted_entries(value: Any, key: str, base: type, src: str
                    ) -> list[tuple[str, type, dict[str, Any]]]:
    """A zoo list of classes (``callback``, ``vec_env_wrapper``): each entry a dotted name or
    a one-key mapping ``{name: {kwargs}}``; every class a ``base``, every keyword its own."""
    if value is None:
        return []
    entries = value if isinstance(value, list) else [value]
    out = []
    for i, entry in enumerate(entries):
        where = f"{key}[{i}]"
        if isinstance(entry, str):
            name, kwargs = entry, dict[str, Any]()
        elif isinstance(entry, dict) and len(entry) == 1:
            name, kwargs = next(iter(entry.items()))
            kwargs = {} if kwargs is None else kwargs
            if not isinstance(name, str) or not isinstance(kwargs, dict):
                raise ConfigError(f"{src}: key {where} must map a dotted name to a mapping")
        else:
            raise ConfigError(
                f"{src}: key {where} must be a dotted class name or a one-key mapping "
                "{name: {kwargs}}"
            )
        try:
            cls = import_dotted(name)
        except ImportError as exc:
            raise ConfigError(f"{src}: key {where}: cannot import {name!r}: {exc}") from None
        if not (inspect.isclass(cls) and issubclass(cls, base)):
            raise ConfigError(f"{src}: key {where}: {name!r} is not an SB3 {base.__name__}")
        params = inspect.signature(cls.__init__).parameters
        if not any(p.kind is p.VAR_KEYWORD for p in params.values()):
            for key in kwargs:
                if key not in params or key == "self":
                    raise ConfigError(f"{src}: unknown key {where}.{name}.{key}")
        out.append((name, cls, dict(kwargs)))
    return out


def _settings_block(data: Any, env_id: str, src: str) -> dict[str, Any]:
    """The block of ``env_id`` (or ``default``), its keys checked, its must-haves present."""
    if not isinstance(data, dict):
        raise ConfigError(f"{src}: top level must be a mapping from env id to settings")
    if env_id in data:
        block = data[env_id]
    elif "default" in data:
        block = data["default"]
    else:
        raise ConfigError(f"{src}: no block for env id {env_id!r} (keys: {sorted(data)})")
    if not isinstance(block, dict):
        raise ConfigError(f"{src}: key {env_id} must be a mapping of settings")
    _check_block("", block, {**ZOO_KEYS, **ALGO_KEYS}, src)
    for key in ("n_timesteps", "policy"):
        if key not in block:
            raise ConfigError(f"{src}: missing key {key}")
    n_timesteps = block["n_timesteps"]
    if n_timesteps <= 0 or float(n_timesteps) != int(n_timesteps):
        raise ConfigError(f"{src}: key n_timesteps must be a positive whole number")
    return block


def _normalize(block: dict[str, Any], src: str) -> dict[str, Any] | None:
    """``VecNormalize`` keyword arguments (``{}`` for ``true``), or None for no normalisation."""
    normalize_raw = block.get("normalize", False)
    if normalize_raw is True:
        return {}
    if normalize_raw is False:
        return None
    _check_block("normalize.", normalize_raw, NORMALIZE_KEYS, src)
    return dict(normalize_raw)


def _policy(block: dict[str, Any], src: str) -> tuple[Any, dict[str, Any]]:
    """The policy (class, or sb3-contrib's alias) and its checked keyword arguments."""
    policy_name = block["policy"]
    policy: Any = policy_name
    if "." in policy_name:
        try:
            policy = import_dotted(policy_name)
        except ImportError as exc:
            raise ConfigError(f"{src}: key policy: cannot import {policy_name!r}: {exc}") from None
    elif policy_name not in ("MlpLstmPolicy",):
        raise ConfigError(
            f"{src}: key policy must be a dotted class path or 'MlpLstmPolicy', got {policy_name!r}"
        )
    policy_kwargs = dict(block.get("policy_kwargs") or {})
    _check_block("policy_kwargs.", policy_kwargs, POLICY_KEYS, src)
    if "critic_hidden_size" in policy_kwargs and not hasattr(policy, "critic_hidden_size_ok"):
        raise ConfigError(
            f"{src}: key policy_kwargs.critic_hidden_size needs an hgg.learn.policies policy"
        )
    if isinstance(policy, str) and any(
        isinstance(policy_kwargs.get(k), str)
        for k in ("activation_fn", "features_extractor_class")
    ):
        raise ConfigError(
            f"{src}: key policy_kwargs.activation_fn: names are resolved by hgg.learn.policies "
            "policies only; use one of them as policy"
        )
    if isinstance(policy, type):
        try:
            from hgg.learn.policies import resolve_policy_kwargs

            resolve_policy_kwargs(policy_kwargs)
        except (ValueError, ImportError) as exc:
            raise ConfigError(f"{src}: {exc}") from None
    return policy, policy_kwargs


def _algo_kwargs(block: dict[str, Any], n_envs: int, src: str) -> dict[str, Any]:
    """RecurrentPPO's keyword arguments, schedules resolved, the minibatch checked."""
    algo_kwargs = {k: v for k, v in block.items() if k in ALGO_KEYS}
    for key in ("learning_rate", "clip_range"):
        if key in algo_kwargs:
            algo_kwargs[key] = _schedule(key, algo_kwargs[key], src)
    n_steps = int(algo_kwargs.get("n_steps", 128))
    batch = algo_kwargs.get("batch_size")
    if batch is not None and batch > n_envs * n_steps:
        raise ConfigError(
            f"{src}: key batch_size ({batch}) exceeds n_envs x n_steps ({n_envs * n_steps})"
        )
    return algo_kwargs


def parse_config(
    data: Any, env_id: str = DEFAULT_ENV_ID, source: str = "<config>"
) -> TrainConfig:
    """Check a loaded YAML document and build a :class:`TrainConfig`.

    Args:
        data: the parsed YAML (a mapping from env id to settings).
        env_id: which block to use (falls back to a ``default`` block).
        source: file name for messages.

    Raises:
        ConfigError: on anything unusable; the message names the offending key.
    """
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.vec_env import VecEnvWrapper

    src = source
    block = _settings_block(data, env_id, src)
    normalize = _normalize(block, src)
    env_kwargs = dict(block.get("env_kwargs") or {})
    _check_block("env_kwargs.", env_kwargs, ENV_KEYS, src)
    policy, policy_kwargs = _policy(block, src)
    n_envs = int(block.get("n_envs", 1))
    algo_kwargs = _algo_kwargs(block, n_envs, src)
    return TrainConfig(
        env_id=env_id,
        n_envs=n_envs,
        n_timesteps=int(block["n_timesteps"]),
        policy=policy,
        policy_name=block["policy"],
        policy_kwargs=policy_kwargs,
        algo_kwargs=algo_kwargs,
        normalize=normalize,
        env_kwargs=env_kwargs,
        callbacks=_dotted_entries(block.get("callback"), "callback", BaseCallback, src),
        vec_env_wrappers=_dotted_entries(block.get("vec_env_wrapper"), "vec_env_wrapper",
                                         VecEnvWrapper, src),
        block=dict(block),
        source=source,
    )


def load_config(path: str | Path, env_id: str = DEFAULT_ENV_ID) -> TrainConfig:
    """Read and check a zoo-style YAML config file.

    Args:
        path: the YAML file.
        env_id: the env id block to use.

    Raises:
        ConfigError: missing file, invalid YAML, unknown key or wrong type.
    """
    p = Path(path)
    if not p.is_file():
        raise ConfigError(f"{p}: config file not found")
    try:
        data = yaml.safe_load(p.read_text())
    except yaml.YAMLError as exc:
        raise ConfigError(f"{p}: not valid YAML: {exc}") from None
    return parse_config(data, env_id=env_id, source=str(p))
