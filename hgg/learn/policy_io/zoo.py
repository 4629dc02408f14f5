"""The folder layout of an rl_zoo3 training run, and which of its models to fly.

``python -m rl_zoo3.train`` writes ``<log>/<algo>/<env>_<n>/``: the final model
``<env>.zip``, ``best_model.zip`` when an evaluation callback ran, checkpoints
``rl_model_<steps>_steps.zip``, and a ``<env>/`` folder with its settings (``args.yml``,
``config.yml``) and ``VecNormalize`` statistics (``vecnormalize.pkl``).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

__all__ = ["zoo_params_dir", "zoo_run_model", "zoo_yaml"]


def _params_dirs(folder: Path) -> list[Path]:
    """The ``<env>/`` settings folders in a zoo experiment folder (sorted)."""
    return sorted(a.parent for a in folder.glob("*/args.yml") if (a.parent / "config.yml").is_file())


def zoo_params_dir(zip_path: Path) -> Path | None:
    """The rl_zoo3 ``<log>/<algo>/<env>_<n>/<env>/`` folder of a zoo model, else None."""
    own = zip_path.parent / zip_path.stem
    if (own / "args.yml").is_file():
        return own
    found = _params_dirs(zip_path.parent)
    return found[0] if found else None


def _step_count(checkpoint: Path) -> int:
    """Steps of an ``rl_model_<steps>_steps.zip`` (-1 when the name has none)."""
    part = checkpoint.stem.split("_")[-2]
    return int(part) if part.isdigit() else -1


def zoo_run_model(folder: Path) -> tuple[Path, str] | None:
    """The model to fly from an rl_zoo3 experiment folder, and what it is.

    The best model (``best_model.zip``) when the run's evaluation callback saved one, else
    the last model (``<env>.zip``, what ``rl_zoo3.enjoy`` loads by default), else the
    checkpoint with the most steps (``enjoy --load-last-checkpoint``).

    Returns:
        ``(zip, description)`` (e.g. ``"best model"``), or None when ``folder`` is not a zoo
        experiment folder or holds no model.
    """
    params = _params_dirs(folder)
    if not params:
        return None
    best = folder / "best_model.zip"
    if best.is_file():
        return best, "best model"
    for p in params:
        last = folder / f"{p.name}.zip"
        if last.is_file():
            return last, "last model"
    checkpoints = sorted(folder.glob("rl_model_*_steps.zip"), key=_step_count)
    if checkpoints:
        return checkpoints[-1], f"checkpoint at {_step_count(checkpoints[-1])} steps"
    return None


def zoo_yaml(path: Path) -> Any:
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
