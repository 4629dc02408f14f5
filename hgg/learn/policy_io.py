"""Saving and loading trained policies, and flying them as :class:`hgg.envs.controller.Controller`.

Two on-disk forms are read by :func:`load_policy`:

* an **exported policy folder** (what ``models/`` ships, a few tens of kB): ``policy.pt``
  (the network's ``state_dict``, read with ``weights_only=True``), ``policy.json`` (policy
  class as a dotted path, its keyword arguments as plain data, observation and action sizes)
  and ``normalization.json`` (running mean and variance of the observations, clip and
  epsilon, as ``VecNormalize`` applies them);
* an **SB3 checkpoint** ``.zip`` written by ``RecurrentPPO.save``, with its
  ``VecNormalize`` statistics beside it (``<name>_vecnormalize.pkl`` or ``vecnormalize.pkl``);
  for a model trained by ``python -m rl_zoo3.train`` (``<log>/<algo>/<env>_<n>/<env>.zip``),
  rl_zoo3's ``<env>_<n>/<env>/vecnormalize.pkl``. A checkpoint whose saved settings (zoo
  ``config.yml``, hgg run ``config.yml``) say it was trained with observation normalisation
  is refused with :class:`PolicyLoadError` when its statistics are missing, never flown
  unscaled.

:func:`export_policy` writes the first form from a model and its ``VecNormalize``.
"""

from __future__ import annotations

import json
import pickle
import zipfile
from pathlib import Path
from typing import Any

import numpy as np
import torch as th

from hgg.common.shipped import shipped_path
from hgg.envs.vec import GlideVecEnv
from hgg.model.params import observation_size_of

__all__ = [
    "PolicyController",
    "PolicyLoadError",
    "SHIPPED_MODEL_DIR",
    "controller_for_model",
    "export_policy",
    "fly_episodes",
    "load_policy",
    "summarise_episodes",
]

#: the shipped policy (exported folder form): ``models/ppo_lstm_optim`` in a source checkout,
#: package data in an installed wheel (:mod:`hgg.common.shipped`)
SHIPPED_MODEL_DIR = shipped_path("ppo_lstm_optim")

OBS_DIM = 9
ACT_DIM = 2


class PolicyLoadError(RuntimeError):
    """A policy file that is missing, unreadable or made for another problem."""


class PolicyController:
    """A recurrent SB3 policy flying a :class:`GlideVecEnv` batch, deterministically.

    Applies the saved observation normalisation, keeps the recurrent state of each of the N
    envs across calls and zeroes it where ``episode_start`` is set.

    Args:
        policy: a ``RecurrentActorCriticPolicy`` (or subclass), in eval mode on CPU.
        obs_mean: (9,) running mean of the raw observations (SI units).
        obs_var: (9,) running variance.
        clip_obs: normalised observations are clipped to +-clip_obs.
        epsilon: added to the variance before the square root.
        name: label used in reports.
        observation: the observation settings it was trained with
            (:func:`hgg.model.params.observation_settings`); every scenario it flies gets them
            (:func:`hgg.model.scenarios.scenario_for`). ``None``: the defaults.
    """

    def __init__(
        self,
        policy: Any,
        obs_mean: np.ndarray | None,
        obs_var: np.ndarray | None,
        clip_obs: float = 10.0,
        epsilon: float = 1e-8,
        name: str = "meta-RL",
        observation: dict[str, Any] | None = None,
    ) -> None:
        self.policy = policy
        self.observation = _check_observation(observation or {}, name)
        #: observation elements it reads (9, or 12 with rotation inputs)
        self.obs_dim = observation_size_of(self.observation)
        self.policy.set_training_mode(False)
        self.name = name
        self.obs_mean = None if obs_mean is None else np.asarray(obs_mean, dtype=np.float64)
        self.obs_std = None if obs_var is None else np.sqrt(np.asarray(obs_var) + epsilon)
        self.clip_obs = float(clip_obs)
        self._state: tuple[th.Tensor, th.Tensor] | None = None
        self._n = 0
        #: the VecNormalize file the statistics came from (checkpoint .zip loads), else None
        self.stats_path: Path | None = None

    def reset(self, num_envs: int) -> None:
        """Zero the recurrent state of ``num_envs`` new episodes."""
        shape = self.policy.lstm_hidden_state_shape
        zeros = th.zeros((shape[0], num_envs, shape[2]), dtype=th.float32)
        self._state = (zeros, zeros.clone())
        self._n = num_envs

    def normalise(self, obs: np.ndarray) -> np.ndarray:
        """Observations as the network saw them in training (float32)."""
        if self.obs_mean is None or self.obs_std is None:
            return np.asarray(obs, dtype=np.float32)
        z = (np.asarray(obs, dtype=np.float64) - self.obs_mean) / self.obs_std
        return np.clip(z, -self.clip_obs, self.clip_obs).astype(np.float32)

    def act(
        self, obs: np.ndarray, env: GlideVecEnv | None, episode_start: np.ndarray
    ) -> np.ndarray:
        """Deterministic actions (N, 2) in [-1, 1] for raw observations (N, obs_dim)."""
        obs = np.asarray(obs)
        if obs.ndim != 2 or obs.shape[1] != self.obs_dim:
            raise ValueError(f"expected observations of shape (N, {self.obs_dim}), got {obs.shape}")
        if self._state is None or self._n != obs.shape[0]:
            self.reset(obs.shape[0])
        assert self._state is not None
        x = th.as_tensor(self.normalise(obs))
        starts = th.as_tensor(np.asarray(episode_start, dtype=np.float32).reshape(-1))
        with th.no_grad():
            dist, self._state = self.policy.get_distribution(x, self._state, starts)
            actions = dist.get_actions(deterministic=True)
        return np.clip(actions.numpy(), -1.0, 1.0)


# -- export / load ---------------------------------------------------------------------------
def _check_observation(obs: Any, where: Any) -> dict[str, Any]:
    """Validated observation settings (``{field: value}``, fields of OBSERVATION_FIELDS)."""
    from hgg.model.params import OBSERVATION_FIELDS, ParameterError, Scenario

    if not isinstance(obs, dict) or any(k not in OBSERVATION_FIELDS for k in obs):
        raise PolicyLoadError(
            f"{where}: observation settings must map {', '.join(OBSERVATION_FIELDS)} to values, "
            f"got {obs!r}")
    try:
        Scenario().replace(**obs)
    except ParameterError as exc:
        raise PolicyLoadError(f"{where}: bad observation settings: {exc}") from None
    return dict(obs)


def _training_observation(model: Any) -> dict[str, Any]:
    """The observation settings of the env a model trains in (defaults if it has none)."""
    from hgg.model.params import Scenario, observation_settings

    env = model.get_env() if hasattr(model, "get_env") else None
    try:
        scenario = env.get_attr("scenario")[0] if env is not None else None
    except (AttributeError, IndexError):
        scenario = None
    return observation_settings(scenario) if isinstance(scenario, Scenario) else {}


def _plain(value: Any) -> Any:
    """A JSON-able form of policy keyword arguments (classes become dotted paths)."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, type):
        return f"{value.__module__}.{value.__qualname__}"
    return value


def export_policy(model: Any, vec_normalize: Any, out_dir: str | Path, extra: dict | None = None) -> Path:
    """Write a model's policy and observation statistics as an exported policy folder.

    Args:
        model: a trained ``RecurrentPPO``.
        vec_normalize: its ``VecNormalize`` (or ``None`` when observations were not scaled).
        out_dir: folder to write (created).
        extra: more JSON-able facts to store in ``policy.json`` (e.g. training steps).

    Returns:
        The folder.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    policy = model.policy
    th.save({k: v.detach().cpu() for k, v in policy.state_dict().items()}, out / "policy.pt")
    cls = type(policy)
    meta = {
        "format": "hgg-policy-1",
        "policy_class": f"{cls.__module__}.{cls.__qualname__}",
        "policy_kwargs": _plain(dict(model.policy_kwargs)),
        "obs_dim": int(np.prod(model.observation_space.shape)),
        "act_dim": int(np.prod(model.action_space.shape)),
        "num_timesteps": int(model.num_timesteps),
        # what the observation means (the frame of its velocity error); loaders fly every
        # scenario with these settings
        "observation": _training_observation(model),
        **(extra or {}),
    }
    (out / "policy.json").write_text(json.dumps(meta, indent=2) + "\n")
    norm: dict[str, Any] = {"norm_obs": False}
    if vec_normalize is not None and getattr(vec_normalize, "norm_obs", False):
        rms = vec_normalize.obs_rms
        norm = {
            "norm_obs": True,
            "mean": np.asarray(rms.mean, dtype=float).tolist(),
            "var": np.asarray(rms.var, dtype=float).tolist(),
            "count": float(rms.count),
            "clip_obs": float(vec_normalize.clip_obs),
            "epsilon": float(vec_normalize.epsilon),
        }
    (out / "normalization.json").write_text(json.dumps(norm, indent=2) + "\n")
    return out


def _build_policy(cls_path: str, kwargs: dict[str, Any], obs_dim: int, act_dim: int) -> Any:
    from gymnasium import spaces

    from hgg.learn.config import import_dotted

    try:
        cls = import_dotted(cls_path)
    except ImportError as exc:
        raise PolicyLoadError(f"policy class {cls_path!r} cannot be imported: {exc}") from None
    obs_space = spaces.Box(-np.inf, np.inf, shape=(obs_dim,), dtype=np.float32)
    act_space = spaces.Box(-1.0, 1.0, shape=(act_dim,), dtype=np.float32)
    try:
        return cls(obs_space, act_space, lambda _: 0.0, **kwargs)
    except (TypeError, ValueError, ImportError) as exc:
        raise PolicyLoadError(f"cannot build the policy network described ({exc})") from None


def _check_sizes(obs_dim: int, act_dim: int, where: Path,
                 observation: dict[str, Any] | None = None) -> None:
    """Refuse sizes that differ from what the env gives with the policy's observation
    settings (9 elements, 12 with rotation inputs) and takes (2 actions)."""
    want = observation_size_of(observation or {})
    if obs_dim != want or act_dim != ACT_DIM:
        extra = f" with {observation}" if observation else ""
        raise PolicyLoadError(
            f"{where}: policy was saved for observation size {obs_dim} and action size "
            f"{act_dim}; hgg-HypersonicGlide-v0 has {want}{extra} and {ACT_DIM}"
        )


def _load_folder(path: Path) -> PolicyController:
    missing = [n for n in ("policy.pt", "policy.json") if not (path / n).is_file()]
    if missing:
        raise PolicyLoadError(f"{path}: not a policy folder (missing {', '.join(missing)})")
    try:
        meta = json.loads((path / "policy.json").read_text())
        norm_file = path / "normalization.json"
        norm = json.loads(norm_file.read_text()) if norm_file.is_file() else {"norm_obs": False}
    except (OSError, ValueError) as exc:
        raise PolicyLoadError(f"{path}: unreadable policy metadata: {exc}") from None
    try:
        obs_dim, act_dim = int(meta["obs_dim"]), int(meta["act_dim"])
        cls_path, kwargs = meta["policy_class"], dict(meta.get("policy_kwargs") or {})
    except (KeyError, TypeError, ValueError) as exc:
        raise PolicyLoadError(f"{path}/policy.json: missing or bad field {exc}") from None
    # Policies exported before the setting existed read the default frame.
    observation = _check_observation(meta.get("observation") or {}, path / "policy.json")
    _check_sizes(obs_dim, act_dim, path, observation)
    try:
        state = th.load(path / "policy.pt", map_location="cpu", weights_only=True)
    except Exception as exc:  # torch raises many kinds for a damaged file
        raise PolicyLoadError(f"{path}/policy.pt: corrupt or not a torch state dict ({exc})") from None
    policy = _build_policy(cls_path, kwargs, obs_dim, act_dim)
    try:
        policy.load_state_dict(state)
    except (RuntimeError, TypeError, AttributeError) as exc:
        raise PolicyLoadError(
            f"{path}/policy.pt does not match the network described in policy.json: {exc}"
        ) from None
    mean = var = None
    clip, eps = 10.0, 1e-8
    if norm.get("norm_obs"):
        mean, var = np.asarray(norm["mean"], float), np.asarray(norm["var"], float)
        clip, eps = float(norm.get("clip_obs", 10.0)), float(norm.get("epsilon", 1e-8))
        if mean.shape != (obs_dim,) or var.shape != (obs_dim,):
            raise PolicyLoadError(f"{path}/normalization.json: statistics of the wrong size")
    return PolicyController(policy, mean, var, clip, eps, name=f"meta-RL ({path.name})",
                            observation=observation)


def _zoo_params_dir(zip_path: Path) -> Path | None:
    """The rl_zoo3 ``<log>/<algo>/<env>_<n>/<env>/`` folder of a zoo model, else None.

    rl_zoo3 saves the final model as ``<env>.zip``, ``best_model.zip`` and
    ``rl_model_<n>_steps.zip`` in the experiment folder, and its settings (``args.yml``,
    ``config.yml``) and ``VecNormalize`` statistics in the ``<env>/`` folder beside them.
    """
    own = zip_path.parent / zip_path.stem
    if (own / "args.yml").is_file():
        return own
    found = sorted(a.parent for a in zip_path.parent.glob("*/args.yml")
                   if (a.parent / "config.yml").is_file())
    return found[0] if found else None


def _zoo_yaml(path: Path) -> Any:
    """Read a zoo ``config.yml``: plain YAML except that it dumps an ``OrderedDict``."""
    import yaml

    class _Loader(yaml.SafeLoader):
        pass

    def ordered(loader: yaml.SafeLoader, node: yaml.Node) -> dict[Any, Any]:
        seq = loader.construct_sequence(node, deep=True)  # type: ignore[arg-type]
        pairs = seq[0] if len(seq) == 1 and isinstance(seq[0], list) else seq
        return {k: v for k, v in pairs}

    _Loader.add_constructor("tag:yaml.org,2002:python/object/apply:collections.OrderedDict",
                            ordered)
    return yaml.load(path.read_text(), Loader=_Loader)  # a SafeLoader subclass


def _normalises(setting: Any) -> bool:
    """Whether a ``normalize`` setting (zoo or hgg config) scaled the observations."""
    if isinstance(setting, str):
        text = setting.replace(" ", "").lower()
        if text in ("", "false", "none", "0"):
            return False
        return "norm_obs=false" not in text and "'norm_obs':false" not in text
    if isinstance(setting, dict):
        return bool(setting.get("norm_obs", True))
    return bool(setting)


def _settings_beside(zip_path: Path, zoo: Path | None) -> tuple[Any, Path | None]:
    """The training settings saved beside a checkpoint, and the file they came from.

    A zoo model: its ``config.yml`` as a dict. An hgg run (``<run>/final_model.zip``,
    ``<run>/best_model.zip``, ``<run>/checkpoints/step_<n>.zip``): the settings block of the
    config named in its ``meta.json``. ``(None, None)`` when there are none; an unreadable
    file raises (each caller decides what that means).
    """
    if zoo is not None:
        cfg_file = zoo / "config.yml"
        return _zoo_yaml(cfg_file), cfg_file
    for run in (zip_path.parent, zip_path.parent.parent):
        meta_file = run / "meta.json"
        if not meta_file.is_file():
            continue
        import yaml

        meta = json.loads(meta_file.read_text())
        cfg_file = run / meta.get("config_file", "config.yml")
        data = yaml.safe_load(cfg_file.read_text())
        return (next(iter(data.values())) if isinstance(data, dict) and data else {}), cfg_file
    return None, None


def _trained_with_normalisation(zip_path: Path, zoo: Path | None) -> tuple[bool, str]:
    """Whether the settings saved beside a checkpoint say observations were normalised.

    Returns ``(normalised, where)``: ``where`` names the settings file read ('' if none).
    Unreadable zoo settings count as normalised: then statistics must be found, never
    guessed away.
    """
    try:
        block, cfg_file = _settings_beside(zip_path, zoo)
    except Exception:  # any YAML or I/O failure
        if zoo is not None:  # cannot tell, so require the statistics
            return True, str(zoo / "config.yml")
        return False, ""  # hgg saves statistics beside every checkpoint anyway
    if cfg_file is None:
        return False, ""
    if not isinstance(block, dict):
        return zoo is not None, str(cfg_file)
    return _normalises(block.get("normalize", False)), str(cfg_file)


def _vecnormalize_beside(zip_path: Path, zoo: Path | None = None) -> Path | None:
    stem = zip_path.with_suffix("")
    cands = [Path(f"{stem}_vecnormalize.pkl")]
    if zoo is not None:
        cands.append(zoo / "vecnormalize.pkl")
    # SB3's CheckpointCallback(save_vecnormalize=True): rl_model_vecnormalize_<n>_steps.pkl
    name = zip_path.stem
    if name.endswith("_steps") and "_" in name[: -len("_steps")]:
        prefix, _, n = name[: -len("_steps")].rpartition("_")
        cands.append(zip_path.parent / f"{prefix}_vecnormalize_{n}_steps.pkl")
    cands += [zip_path.parent / "vecnormalize.pkl", zip_path.parent.parent / "vecnormalize.pkl"]
    for cand in cands:
        if cand.is_file():
            return cand
    return None


def _zip_observation(zip_path: Path, zoo: Path | None) -> dict[str, Any]:
    """Observation settings from the env overrides of the config saved beside a checkpoint."""
    from hgg.model.params import OBSERVATION_FIELDS

    try:
        block, _ = _settings_beside(zip_path, zoo)
        kwargs = block.get("env_kwargs") if isinstance(block, dict) else None
        if isinstance(kwargs, str):  # the zoo may store env_kwargs as text
            import ast

            kwargs = ast.literal_eval(kwargs)
    except Exception:  # no readable settings: the defaults, as for any plain checkpoint
        return {}
    over = (kwargs or {}).get("overrides") or {} if isinstance(kwargs, dict) else {}
    found = {k.rsplit(".", 1)[-1]: v for k, v in over.items()
             if isinstance(k, str) and k.rsplit(".", 1)[-1] in OBSERVATION_FIELDS}
    return _check_observation(found, zip_path)


def _load_zip(path: Path) -> PolicyController:
    if not zipfile.is_zipfile(path):
        raise PolicyLoadError(f"{path}: corrupt checkpoint (not a zip archive)")
    zoo = _zoo_params_dir(path)
    stats = _vecnormalize_beside(path, zoo)
    if stats is None:
        normalised, where = _trained_with_normalisation(path, zoo)
        if normalised:
            expected = (zoo / "vecnormalize.pkl") if zoo is not None else Path(
                f"{path.with_suffix('')}_vecnormalize.pkl")
            raise PolicyLoadError(
                f"{path}: trained with observation normalisation ({where}) but its statistics "
                f"are missing (expected {expected}); without them the policy would fly on "
                "unscaled observations"
            )
    from sb3_contrib import RecurrentPPO

    try:
        model = RecurrentPPO.load(path, device="cpu")
    except Exception as exc:  # a damaged archive fails in many places inside SB3 / torch
        raise PolicyLoadError(f"{path}: corrupt or incompatible checkpoint ({exc})") from None
    obs_dim = int(np.prod(model.observation_space.shape or ()))
    act_dim = int(np.prod(model.action_space.shape or ()))
    observation = _zip_observation(path, zoo)
    _check_sizes(obs_dim, act_dim, path, observation)
    mean = var = None
    clip, eps = 10.0, 1e-8
    if stats is not None:
        try:
            with open(stats, "rb") as f:
                vn = pickle.load(f)
        except Exception as exc:
            raise PolicyLoadError(f"{stats}: unreadable normalisation statistics ({exc})") from None
        if getattr(vn, "norm_obs", False):
            mean, var = vn.obs_rms.mean, vn.obs_rms.var
            clip, eps = vn.clip_obs, vn.epsilon
            if np.shape(mean) != (obs_dim,):
                raise PolicyLoadError(f"{stats}: statistics of the wrong size")
    ctrl = PolicyController(model.policy, mean, var, clip, eps, name=f"meta-RL ({path.stem})",
                            observation=observation)
    ctrl.stats_path = stats
    return ctrl


def controller_for_model(model: Any) -> PolicyController:
    """A deterministic controller for a model being trained: its policy, and the observation
    statistics of its VecNormalize wrapper if it normalises observations (read now, so later
    updates of the running statistics do not change this controller's view)."""
    vn = model.get_vec_normalize_env()
    obs = _training_observation(model)
    if vn is not None and vn.norm_obs:
        return PolicyController(
            model.policy, vn.obs_rms.mean.copy(), vn.obs_rms.var.copy(), vn.clip_obs, vn.epsilon,
            observation=obs,
        )
    return PolicyController(model.policy, None, None, observation=obs)


def load_policy(path: str | Path | None = None) -> PolicyController:
    """Load a trained policy as a deterministic, batched, recurrent controller.

    Args:
        path: an exported policy folder, an SB3 checkpoint ``.zip`` (its
            ``VecNormalize`` statistics beside it), or a run folder (its best or last
            policy). ``None``: the policy shipped under ``models/``.

    Returns:
        A :class:`PolicyController` (implements :class:`hgg.envs.controller.Controller`).

    Raises:
        PolicyLoadError: missing or corrupt files, or a policy for another observation size.
    """
    p = SHIPPED_MODEL_DIR if path is None else Path(path)
    if not p.exists():
        raise PolicyLoadError(f"{p}: no such policy file or folder")
    if p.is_dir():
        if (p / "policy.json").exists() or (p / "policy.pt").exists():
            return _load_folder(p)
        for sub in ("best", "final"):
            if (p / sub / "policy.json").exists():
                return _load_folder(p / sub)
        zips = sorted((p / "checkpoints").glob("*.zip")) if (p / "checkpoints").is_dir() else []
        if zips:
            return _load_zip(zips[-1])
        raise PolicyLoadError(f"{p}: no policy found (policy.json, best/, final/ or checkpoints/)")
    if p.suffix == ".zip":
        return _load_zip(p)
    raise PolicyLoadError(f"{p}: not a policy folder or an SB3 .zip checkpoint")


# -- flying episodes --------------------------------------------------------------------------
def fly_episodes(
    controller: Any,
    n_episodes: int,
    scenario: Any = "Optim",
    seed: int = 10_000_000,
    overrides: dict | None = None,
    enforce_constraints: bool | None = False,
) -> list[dict[str, Any]]:
    """Fly exactly one episode in each of ``n_episodes`` envs and return their end infos.

    Env ``i`` is seeded ``seed + i``; training runs use seeds below 1,000,000, so the
    default (10,000,000 and up) gives episodes never seen in training.

    Args:
        controller: a :class:`hgg.envs.controller.Controller`.
        n_episodes: number of episodes (one per env).
        scenario: scenario name.
        seed: seed of the first env.
        overrides: scenario parameter overrides.
        enforce_constraints: False (default, as the paper's tests): path constraints are
            monitored, not enforced; ``None``: the scenario's setting (True: training).

    Returns:
        One info dict per episode (``miss_m``, ``success``, ``violation``, ...), in env order.
    """
    from hgg.model.scenarios import scenario_for

    env = GlideVecEnv(n_episodes, scenario_for(controller, scenario, overrides, enforce_constraints),
                      seed=seed)
    try:
        obs = env.reset()
        controller.reset(n_episodes)
        starts = np.ones(n_episodes, dtype=bool)
        results: list[dict[str, Any] | None] = [None] * n_episodes
        left = n_episodes
        while left:
            actions = controller.act(obs, env, starts)
            obs, _r, dones, infos = env.step(actions)
            for i in np.flatnonzero(dones):
                if results[i] is None:
                    info = dict(infos[i])
                    info.pop("terminal_observation", None)
                    results[i] = info
                    left -= 1
            starts = dones
    finally:
        env.close()
    return [r for r in results if r is not None]


def summarise_episodes(infos: list[dict[str, Any]]) -> dict[str, float]:
    """Success, violation and error statistics of a list of end-of-episode infos.

    Returns:
        ``episodes``, ``success_rate``, ``violation_rate``, ``miss_mean_m``, ``miss_std_m``,
        ``miss_max_m``, ``alt_err_mean_m`` / ``_max_m`` (absolute), ``speed_err_mean_mps`` /
        ``_max_mps`` (absolute), ``miss_closest_mean_m`` / ``_max_m`` (closest approach,
        where the infos have it), and violation rates per constraint.
    """
    miss = np.array([i["miss_m"] for i in infos], dtype=float)
    alt = np.abs(np.array([i["alt_err_m"] for i in infos], dtype=float))
    spd = np.abs(np.array([i["speed_err_mps"] for i in infos], dtype=float))
    out = {
        "episodes": float(len(infos)),
        "success_rate": float(np.mean([bool(i["success"]) for i in infos])),
        "violation_rate": float(np.mean([bool(i["violation"]) for i in infos])),
        "miss_mean_m": float(miss.mean()),
        "miss_std_m": float(miss.std()),
        "miss_max_m": float(miss.max()),
        "alt_err_mean_m": float(alt.mean()),
        "alt_err_max_m": float(alt.max()),
        "speed_err_mean_mps": float(spd.mean()),
        "speed_err_max_mps": float(spd.max()),
    }
    if all("miss_closest_m" in i for i in infos):
        close = np.array([i["miss_closest_m"] for i in infos], dtype=float)
        out["miss_closest_mean_m"] = float(close.mean())
        out["miss_closest_max_m"] = float(close.max())
    for key in ("heating", "dyn_pressure", "load"):
        out[f"violation_{key}_rate"] = float(
            np.mean([bool(i.get("violations", {}).get(key, False)) for i in infos])
        )
    return out


def main(argv: list[str] | None = None) -> int:
    """``python -m hgg.learn.policy_io``: evaluate a policy on fresh episodes, print a JSON summary."""
    import argparse

    ap = argparse.ArgumentParser(description="deterministic evaluation of a trained policy")
    ap.add_argument("--policy", default=None, help="policy folder / .zip / run (default: shipped)")
    ap.add_argument("--episodes", type=int, default=2000)
    ap.add_argument("--scenario", default="Optim")
    ap.add_argument("--seed", type=int, default=10_000_000, help="seed of the first episode")
    ap.add_argument("--batch", type=int, default=500, help="episodes flown together")
    ap.add_argument("--out", default=None, help="also write the summary to this JSON file")
    a = ap.parse_args(argv)
    th.set_num_threads(1)
    ctrl = load_policy(a.policy)
    infos: list[dict[str, Any]] = []
    for start in range(0, a.episodes, a.batch):
        n = min(a.batch, a.episodes - start)
        infos += fly_episodes(ctrl, n, a.scenario, seed=a.seed + start)
    summary: dict[str, Any] = {
        "policy": str(a.policy or SHIPPED_MODEL_DIR),
        "scenario": a.scenario,
        "seeds": [a.seed, a.seed + a.episodes - 1],
        "enforce_constraints": False,
        **summarise_episodes(infos),
    }
    text = json.dumps(summary, indent=2)
    print(text)
    if a.out:
        Path(a.out).write_text(text + "\n")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
