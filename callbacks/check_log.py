"""A run's log of checks (``evaluations.jsonl``): appending a check, and repairing the log
when a run resumes from a checkpoint older than its last check.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path
from typing import Any

__all__ = ["LOG_NAME", "append_check", "drop_lost_future", "earlier_training_wall"]

LOG_NAME = "evaluations.jsonl"
"""The checks of a run, one JSON object a line, in the order they were flown."""


def append_check(save_path: Path, summary: dict[str, Any]) -> None:
    """Add one check's summary as the last line of the run's log."""
    with open(save_path / LOG_NAME, "a") as f:
        f.write(json.dumps(summary) + "\n")


def _split_log(log: Path, now: int) -> tuple[list[dict[str, Any]], list[str], list[str]]:
    """The checks flown up to step ``now`` (parsed, and their lines) and the other lines."""
    kept: list[dict[str, Any]] = []
    kept_lines, lost_lines = [], []
    for line in log.read_text().splitlines():
        if not line.strip():
            continue
        try:
            e = json.loads(line)
        except ValueError:  # a line cut by the kill
            lost_lines.append(line)
            continue
        if int(e.get("timesteps", 0)) <= now:
            kept.append(e)
            kept_lines.append(line)
        else:
            lost_lines.append(line)
    return kept, kept_lines, lost_lines


def _set_aside_lost_best(save_path: Path, kept: list[dict[str, Any]], now: int) -> bool:
    """Move a ``best/`` exported after step ``now`` aside and restore the kept best check's.

    Returns:
        True when ``best/`` was set aside and no kept check's folder could replace it (the
        run must then take its next check as the best).
    """
    best = save_path / "best"
    try:
        best_steps = int(json.loads((best / "policy.json").read_text())
                         ["evaluation"]["timesteps"])
    except (OSError, ValueError, KeyError, TypeError):
        best_steps = -1
    if best_steps <= now:
        return False
    best.rename(save_path / f"best.lost-{best_steps}")
    for name in ("best_model.zip", "best_model_vecnormalize.pkl"):
        if (save_path / name).is_file():
            (save_path / name).rename(save_path / f"{name}.lost-{best_steps}")
    marked = [e for e in kept if e.get("best")]
    src = (save_path / "checks" / f"step_{marked[-1]['timesteps']}") if marked else None
    if src is not None and (src / "policy.json").is_file():
        shutil.copytree(src, best)
        return False
    return True


def drop_lost_future(save_path: Path, now: int) -> tuple[list[dict[str, Any]], bool]:
    """The checks of the run's log up to the resumed model's step; later ones are set aside.

    A run killed hard (``kill -9``, a lost machine) resumes from its last checkpoint, which
    may be older than its last check. Checks flown after that checkpoint belong to a
    training history that no longer exists, and the resumed run will fly them again. They
    move to ``evaluations.lost.jsonl`` (nothing is deleted), and a ``best/`` exported by one
    of them moves to ``best.lost-<steps>/``; ``best/`` is then restored from the kept best
    check's folder under ``checks/`` when the run keeps its checks.

    Args:
        save_path: the run folder.
        now: the resumed model's step count.

    Returns:
        The kept checks, and whether the run lost its ``best/`` for good (then its next
        check is to be kept as the best, so that the run still ends with a ``best/``).
    """
    from hgg.common.atomic import atomic_write_text

    log = save_path / LOG_NAME
    kept, kept_lines, lost_lines = _split_log(log, now)
    if lost_lines:
        with open(save_path / "evaluations.lost.jsonl", "a") as f:
            f.writelines(x + "\n" for x in lost_lines)
        atomic_write_text(log, "".join(x + "\n" for x in kept_lines))
    return kept, _set_aside_lost_best(save_path, kept, now)


def earlier_training_wall(save_path: Path, eval_wall: float) -> float:
    """Training time of a resumed run's earlier segments [s], checks excluded.

    ``hgg train`` records each segment's wall time in the run's ``meta.json``; the checks
    flown in those segments (``eval_wall`` [s]) are taken off, so that ``train_wall_s`` keeps
    counting training time across a resume instead of starting again from zero.
    """
    meta = save_path / "meta.json"
    if not meta.is_file():
        return 0.0
    try:
        segs = json.loads(meta.read_text()).get("segments", [])
    except ValueError:
        return 0.0
    done = sum(float(s["wall_s"]) for s in segs if s.get("wall_s") is not None)
    return max(0.0, done - eval_wall)
