"""What lies beside an SB3 checkpoint ``.zip``: its ``VecNormalize`` statistics and the
training settings that say whether it needs them and what its observation means.

Statistics are looked for as ``<name>_vecnormalize.pkl``, in an rl_zoo3 run's ``<env>/``
folder (:mod:`hgg.learn.policy_io.zoo`), as SB3's checkpoint callback names them, and as
``vecnormalize.pkl`` in the checkpoint's folder or the one above. Settings are a zoo run's
``config.yml`` or the config an hgg run names in its ``meta.json``.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from hgg.learn.policy_io.controller import check_observation
from hgg.learn.policy_io.zoo import zoo_yaml
from hgg.model.params import OBSERVATION_FIELDS

__all__ = ["settings_beside", "trained_with_normalisation", "vecnormalize_beside",
           "zip_observation"]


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


def settings_beside(zip_path: Path, zoo: Path | None) -> tuple[Any, Path | None]:
    """The training settings saved beside a checkpoint, and the file they came from.

    A zoo model: its ``config.yml`` as a dict. An hgg run (``<run>/final_model.zip``,
    ``<run>/best_model.zip``, ``<run>/checkpoints/step_<n>.zip``): the settings block of the
    config named in its ``meta.json``. ``(None, None)`` when there are none; an unreadable
    file raises (each caller decides what that means).
    """
    if zoo is not None:
        cfg_file = zoo / "config.yml"
        return zoo_yaml(cfg_file), cfg_file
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


def trained_with_normalisation(zip_path: Path, zoo: Path | None) -> tuple[bool, str]:
    """Whether the settings saved beside a checkpoint say observations were normalised.

    Returns ``(normalised, where)``: ``where`` names the settings file read ('' if none).
    Unreadable zoo settings count as normalised: then statistics must be found, never
    guessed away.
    """
    try:
        block, cfg_file = settings_beside(zip_path, zoo)
    except Exception:  # any YAML or I/O failure
        if zoo is not None:  # cannot tell, so require the statistics
            return True, str(zoo / "config.yml")
        return False, ""  # hgg saves statistics beside every checkpoint anyway
    if cfg_file is None:
        return False, ""
    if not isinstance(block, dict):
        return zoo is not None, str(cfg_file)
    return _normalises(block.get("normalize", False)), str(cfg_file)


def vecnormalize_beside(zip_path: Path, zoo: Path | None = None) -> Path | None:
    """The ``VecNormalize`` file of a checkpoint (first found of the module's list), else None."""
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


def zip_observation(zip_path: Path, zoo: Path | None) -> dict[str, Any]:
    """Observation settings from the env overrides of the config saved beside a checkpoint."""
    try:
        block, _ = settings_beside(zip_path, zoo)
        kwargs = block.get("env_kwargs") if isinstance(block, dict) else None
        if isinstance(kwargs, str):  # the zoo may store env_kwargs as text
            import ast

            kwargs = ast.literal_eval(kwargs)
    except Exception:  # no readable settings: the defaults, as for any plain checkpoint
        return {}
    over = (kwargs or {}).get("overrides") or {} if isinstance(kwargs, dict) else {}
    found = {k.rsplit(".", 1)[-1]: v for k, v in over.items()
             if isinstance(k, str) and k.rsplit(".", 1)[-1] in OBSERVATION_FIELDS}
    return check_observation(found, zip_path)
