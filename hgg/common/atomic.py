"""Atomic file writes: a file is either the old one or the whole new one, never half.

Every writer in :mod:`hgg.evaluation`, :mod:`hgg.results.tables`, :mod:`hgg.results.figures`
and the training run goes through :func:`atomic_path`: the content is written to a temporary
file in the destination folder and moved over the destination with :func:`os.replace`, which
is atomic on POSIX and Windows. A run killed half-way therefore leaves either the previous
file or the new one, never a truncated table. :func:`read_jsonl` is the reading side for
append-only logs, whose last line a kill may cut.
"""

from __future__ import annotations

import contextlib
import glob
import json
import os
import tempfile
import threading
from collections.abc import Iterator
from pathlib import Path
from typing import Any

__all__ = [
    "atomic_path",
    "atomic_write_json",
    "atomic_write_text",
    "current_umask",
    "follow_umask",
    "pid_alive",
    "read_jsonl",
    "tag_pid",
    "TMP_TAG",
]


TMP_TAG = ".hgg-tmp-"
"""Marks hgg's temporary files and folders: ``.<name>.hgg-tmp-<pid>-<random>``."""
_UMASK_LOCK = threading.Lock()


def current_umask() -> int:
    """The process umask (read by setting and restoring it, under a lock)."""
    with _UMASK_LOCK:
        mask = os.umask(0o022)
        os.umask(mask)
    return mask


def follow_umask(path: str | os.PathLike[str], mode: int = 0o666) -> None:
    """Give ``path`` the permissions a plain ``open``/``mkdir`` would have given it.

    :func:`tempfile.mkstemp` and :func:`tempfile.mkdtemp` create 0600 / 0700 entries
    whatever the umask; results should be as readable as any other file the user writes.
    """
    os.chmod(path, mode & ~current_umask())


def pid_alive(pid: int) -> bool:
    """Whether a process of this id exists (a pid of another user counts as alive)."""
    if pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def tag_pid(name: str, tag: str) -> int | None:
    """The pid in a temporary entry's name ``.<dest>.hgg-tmp-<pid>-<random>...``, or None."""
    _, sep, rest = name.partition(tag)
    if not sep:
        return None
    digits = rest.split("-", 1)[0]
    return int(digits) if digits.isdigit() else None


def _clean_stale_files(folder: Path, dest_name: str) -> None:
    """Remove temporary files of ``dest_name`` left in ``folder`` by a process that died."""
    with contextlib.suppress(OSError):
        for p in folder.glob(f".{glob.escape(dest_name)}{TMP_TAG}*"):
            pid = tag_pid(p.name, TMP_TAG)
            if pid is not None and not pid_alive(pid) and p.is_file():
                with contextlib.suppress(OSError):
                    p.unlink()


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on success move it over ``path``.

    The caller writes the whole file to the yielded path (any writer that takes a file
    name will do: ``DataFrame.to_csv``, ``Figure.savefig``...). If the block raises, the
    temporary file is removed and ``path`` is left untouched. The file gets the permissions
    the umask gives new files. A temporary file left by a process that was killed (so
    could not clean up) is removed by the next write of the same destination.

    Args:
        path: the destination file; its parent folders are created.

    Yields:
        The temporary file's path (same folder, same suffix, so format-by-suffix writers
        such as matplotlib still pick the right format).
    """
    dest = Path(path)
    dest.parent.mkdir(parents=True, exist_ok=True)
    _clean_stale_files(dest.parent, dest.name)
    fd, tmp = tempfile.mkstemp(prefix=f".{dest.name}{TMP_TAG}{os.getpid()}-",
                               suffix=f".tmp{dest.suffix}", dir=dest.parent)
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        yield tmp_path
        follow_umask(tmp_path)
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


def atomic_write_json(path: str | os.PathLike[str], obj: Any, *, sort_keys: bool = True) -> Path:
    """Write ``obj`` as indented JSON to ``path`` atomically.

    Args:
        path: the destination file.
        obj: a JSON-serialisable value (other values are written as their ``str``).
        sort_keys: sort mapping keys (results records); False keeps the mapping's own order
            (a run's ``meta.json``, which reads as the run was set up).
    """
    return atomic_write_text(
        path, json.dumps(obj, indent=2, sort_keys=sort_keys, default=str) + "\n")


def read_jsonl(path: str | os.PathLike[str]) -> list[dict[str, Any]]:
    """The records of a JSON-lines log (``evaluations.jsonl``, ``monitor.jsonl``), in order.

    A missing file gives ``[]``. Blank lines and a line that does not parse (the last one,
    cut by a kill while it was written) are skipped, so a log stays readable after any stop.
    """
    p = Path(path)
    if not p.is_file():
        return []
    out = []
    for line in p.read_text().splitlines():
        if not line.strip():
            continue
        try:
            rec = json.loads(line)
        except ValueError:
            continue
        if isinstance(rec, dict):
            out.append(rec)
    return out
