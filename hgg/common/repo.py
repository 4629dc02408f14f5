"""Where the source tree is, which commit it holds, and paths written relative to it.

Records that may be committed (results provenance, run ``meta.json``) must identify the code
that made them and must not name folders of the machine that made them. This module gives
both: :func:`git_state` (commit and whether tracked files have uncommitted changes) and
:func:`repo_relative` (a path inside the repository written relative to its root).

When hgg is installed from a wheel there is no source tree: :data:`REPO_ROOT` is None, the
git state is unknown and paths are left as they are.
"""

from __future__ import annotations

import os
import subprocess
from pathlib import Path
from typing import Any

__all__ = ["REPO_ROOT", "git_state", "relativise", "repo_relative"]


def _find_root() -> Path | None:
    root = Path(__file__).resolve().parents[2]
    # Both markers: a wheel installed into a venv that sits inside some git checkout must not
    # report that checkout's commit as its own.
    if (root / "pyproject.toml").is_file() and (root / ".git").exists():
        return root
    return None


#: the repository root of an editable / source checkout, else None
REPO_ROOT: Path | None = _find_root()


def git_state(root: Path | None = None) -> dict[str, Any]:
    """The commit checked out in the source tree and whether it has uncommitted changes.

    Only tracked files count towards ``dirty``: untracked files (new results, runs) do not
    change the code that ran. Read-only git queries; no lock is taken.

    Args:
        root: repository root (default :data:`REPO_ROOT`).

    Returns:
        ``{"commit": sha or None, "dirty": bool or None}``; both None outside a git checkout
        or without git.
    """
    root = root or REPO_ROOT
    if root is None:
        return {"commit": None, "dirty": None}
    env = {**os.environ, "GIT_OPTIONAL_LOCKS": "0"}  # status must not write the index
    try:
        sha = subprocess.run(
            ["git", "-C", str(root), "rev-parse", "HEAD"],
            capture_output=True, text=True, timeout=10, check=True, env=env,
        ).stdout.strip()
        status = subprocess.run(
            ["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no"],
            capture_output=True, text=True, timeout=10, check=True, env=env,
        ).stdout
    except (OSError, subprocess.SubprocessError):
        return {"commit": None, "dirty": None}
    return {"commit": sha or None, "dirty": bool(status.strip())}


def repo_relative(path: str | os.PathLike[str], root: Path | None = None) -> str:
    """``path`` relative to the repository root when it lies inside it, else unchanged.

    Relative paths are returned as given (they are already free of this machine's layout).

    Args:
        path: a file or folder path.
        root: repository root (default :data:`REPO_ROOT`).
    """
    root = root or REPO_ROOT
    text = os.fspath(path)
    if root is None or not os.path.isabs(text):
        return text
    try:
        rel = Path(text).resolve().relative_to(root)
    except (ValueError, OSError):
        return text
    return rel.as_posix() or "."


def relativise(value: Any, root: Path | None = None) -> Any:
    """A copy of a JSON-like value with absolute paths inside the repository made relative.

    Strings that are absolute paths, and ``--option=/abs/path`` command-line words, are
    rewritten; dicts, lists and tuples are walked; everything else is returned as is.
    """
    if isinstance(value, dict):
        return {k: relativise(v, root) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [relativise(v, root) for v in value]
    if isinstance(value, os.PathLike):
        return repo_relative(value, root)
    if isinstance(value, str) and value:
        if os.path.isabs(value):
            return repo_relative(value, root)
        head, sep, tail = value.partition("=")
        if sep and head.startswith("-") and os.path.isabs(tail):
            return f"{head}={repo_relative(tail, root)}"
    return value
