"""Provenance: what produced a file (command, code version, packages, host, time).

One package list (:data:`PACKAGES`) and one reading of the code's git state serve both
records hgg writes: a results folder's ``provenance.json`` (:func:`provenance`) and a training
run's ``meta.json`` (:func:`package_versions`, :func:`git_fields`, used by
:mod:`hgg.learn.run_folder`).
"""

from __future__ import annotations

import datetime as _dt
import hashlib
import os
import platform
import sys
from pathlib import Path
from typing import Any

__all__ = ["PACKAGES", "file_digest", "git_fields", "machine", "package_versions", "provenance"]

PACKAGES = ("hgg", "numpy", "numba", "pandas", "torch", "gymnasium", "stable-baselines3",
            "sb3-contrib", "matplotlib", "ray")
"""Distributions whose versions a record names (their installed version, or None)."""


def package_versions() -> dict[str, str | None]:
    """Python's version and that of each distribution in :data:`PACKAGES` (None: absent)."""
    from importlib import metadata

    out: dict[str, str | None] = {"python": platform.python_version()}
    for dist in PACKAGES:
        try:
            out[dist] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            out[dist] = None
    return out


def git_fields() -> dict[str, Any]:
    """``git_commit`` and ``git_dirty`` of the source tree (read-only queries).

    Dirty means uncommitted changes to tracked files; both are None outside a git checkout
    (e.g. an installed wheel).
    """
    from hgg.common.repo import git_state

    state = git_state()
    return {"git_commit": state["commit"], "git_dirty": state["dirty"]}


def machine() -> str:
    """The CPU architecture and processor name, e.g. ``"x86_64 x86_64"`` (floats may round
    differently on another CPU, so a training run records it)."""
    return f"{platform.machine()} {platform.processor()}".strip()


def file_digest(path: str | os.PathLike[str] | None) -> str | None:
    """SHA-256 of a file, or of every file under a folder (names and contents, sorted).

    Returns None when ``path`` is None or does not exist.
    """
    if path is None:
        return None
    p = Path(path)
    if not p.exists():
        return None
    h = hashlib.sha256()
    files = [p] if p.is_file() else sorted(q for q in p.rglob("*") if q.is_file())
    for f in files:
        if p.is_dir():
            h.update(str(f.relative_to(p)).encode())
        with open(f, "rb") as fh:
            for block in iter(lambda: fh.read(1 << 20), b""):
                h.update(block)
    return h.hexdigest()


def provenance(**extra: Any) -> dict[str, Any]:
    """What produced a results folder: command line, versions, commit, host and time.

    Args:
        **extra: further entries (model path and digest, seeds, scenarios...).

    Returns:
        A JSON-serialisable dict. It is written beside the results, never folded into the
        CSVs, so the CSVs stay byte-identical between reruns.
    """
    from hgg.common.repo import relativise

    git = git_fields()
    rec: dict[str, Any] = {
        "command": [Path(sys.argv[0]).name, *sys.argv[1:]],
        "cwd": os.getcwd(),
        "created_utc": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "host": platform.node(),
        "platform": platform.platform(),
        "git_commit": git["git_commit"],
        "git_dirty": git["git_dirty"],
        "versions": package_versions(),
    }
    rec.update(extra)
    # Paths inside the repository are written relative to its root, so a committed record
    # names no folder of the machine that made it.
    return relativise(rec)
