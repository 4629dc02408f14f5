"""Atomic file writes and provenance records for results folders.

Every writer in :mod:`hgg.evaluate`, :mod:`hgg.tables` and :mod:`hgg.figures` goes through
:func:`atomic_path`: the content is written to a temporary file in the destination folder
and moved over the destination with :func:`os.replace`, which is atomic on POSIX and Windows.
A run killed half-way therefore leaves either the previous file or the new one, never a
truncated table.
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import hashlib
import json
import os
import platform
import subprocess
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

__all__ = [
    "atomic_path",
    "atomic_write_text",
    "atomic_write_json",
    "provenance",
    "file_digest",
]


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on success move it over ``path``.

    The caller writes the whole file to the yielded path (any writer that takes a file
    name will do: ``DataFrame.to_csv``, ``Figure.savefig``...). If the block raises, the
    temporary file is removed and ``path`` is left untouched.

    Args:
        path: the destination file; its parent folders are created.

    Yields:
        The temporary file's path (same folder, same suffix, so format-by-suffix writers
        such as matplotlib still pick the right format).
    """
    dest = Path(path)
    dest.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{dest.name}.", suffix=f".tmp{dest.suffix}",
                               dir=dest.parent)
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        yield tmp_path
        os.replace(tmp_path, dest)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            tmp_path.unlink()
        raise


def atomic_write_text(path: str | os.PathLike[str], text: str) -> Path:
    """Write ``text`` (UTF-8, ``\\n`` line ends) to ``path`` atomically; returns the path."""
    with atomic_path(path) as tmp, open(tmp, "w", encoding="utf-8", newline="\n") as fh:
        fh.write(text)
    return Path(path)


def atomic_write_json(path: str | os.PathLike[str], obj: Any) -> Path:
    """Write ``obj`` as indented, key-sorted JSON to ``path`` atomically."""
    return atomic_write_text(path, json.dumps(obj, indent=2, sort_keys=True, default=str) + "\n")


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


def _git_commit() -> str | None:
    """The checked-out commit of the source tree (read-only query), or None."""
    root = Path(__file__).resolve().parent.parent
    try:
        out = subprocess.run(
            ["git", "-C", str(root), "rev-parse", "HEAD"],
            capture_output=True, text=True, timeout=5, check=True,
        )
        dirty = subprocess.run(
            ["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no"],
            capture_output=True, text=True, timeout=5, check=True,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip() + ("-dirty" if dirty.stdout.strip() else "")


def _versions() -> dict[str, str | None]:
    from importlib import metadata

    out: dict[str, str | None] = {"python": platform.python_version()}
    for dist in ("hgg", "numpy", "numba", "pandas", "torch", "gymnasium",
                 "stable-baselines3", "sb3-contrib", "matplotlib", "ray"):
        try:
            out[dist] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            out[dist] = None
    return out


def provenance(**extra: Any) -> dict[str, Any]:
    """What produced a results folder: command line, versions, commit, host and time.

    Args:
        **extra: further entries (model path and digest, seeds, scenarios...).

    Returns:
        A JSON-serialisable dict. It is written beside the results, never folded into the
        CSVs, so the CSVs stay byte-identical between reruns.
    """
    rec: dict[str, Any] = {
        "command": [Path(sys.argv[0]).name, *sys.argv[1:]],
        "cwd": os.getcwd(),
        "created_utc": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "host": platform.node(),
        "platform": platform.platform(),
        "git_commit": _git_commit(),
        "versions": _versions(),
    }
    rec.update(extra)
    return rec
