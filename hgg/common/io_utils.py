"""Atomic file writes and provenance records for results folders.

Every writer in :mod:`hgg.evaluation`, :mod:`hgg.results.tables` and :mod:`hgg.results.figures` goes through
:func:`atomic_path`: the content is written to a temporary file in the destination folder
and moved over the destination with :func:`os.replace`, which is atomic on POSIX and Windows.
A run killed half-way therefore leaves either the previous file or the new one, never a
truncated table.
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import fnmatch
import glob
import hashlib
import json
import os
import platform
import shutil
import sys
import tempfile
import threading
from collections.abc import Iterator
from pathlib import Path
from typing import Any

__all__ = [
    "atomic_path",
    "current_umask",
    "follow_umask",
    "pid_alive",
    "ResultsFolder",
    "clean_stale_results",
    "hgg_files",
    "list_files",
    "write_provenance",
    "atomic_write_text",
    "atomic_write_json",
    "read_jsonl",
    "provenance",
    "file_digest",
]


_TMP_TAG = ".hgg-tmp-"
"""Marks hgg's temporary files and folders: ``.<name>.hgg-tmp-<pid>-<random>``."""
_OLD_TAG = ".hgg-old-"
"""Marks a results folder's previous contents while a new one takes its place."""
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


def _tag_pid(name: str, tag: str) -> int | None:
    """The pid in a temporary entry's name ``.<dest>.hgg-tmp-<pid>-<random>...``, or None."""
    _, sep, rest = name.partition(tag)
    if not sep:
        return None
    digits = rest.split("-", 1)[0]
    return int(digits) if digits.isdigit() else None


def _clean_stale_files(folder: Path, dest_name: str) -> None:
    """Remove temporary files of ``dest_name`` left in ``folder`` by a process that died."""
    with contextlib.suppress(OSError):
        for p in folder.glob(f".{glob.escape(dest_name)}{_TMP_TAG}*"):
            pid = _tag_pid(p.name, _TMP_TAG)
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
    fd, tmp = tempfile.mkstemp(prefix=f".{dest.name}{_TMP_TAG}{os.getpid()}-",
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


def atomic_write_json(path: str | os.PathLike[str], obj: Any) -> Path:
    """Write ``obj`` as indented, key-sorted JSON to ``path`` atomically."""
    return atomic_write_text(path, json.dumps(obj, indent=2, sort_keys=True, default=str) + "\n")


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


def _git_commit() -> tuple[str | None, bool | None]:
    """The checked-out commit of the source tree and its dirty flag (read-only queries).

    Dirty means uncommitted changes to tracked files; both are None outside a git checkout
    (e.g. an installed wheel).
    """
    from hgg.common.repo import git_state

    state = git_state()
    return state["commit"], state["dirty"]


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
    from hgg.common.repo import relativise

    commit, dirty = _git_commit()
    rec: dict[str, Any] = {
        "command": [Path(sys.argv[0]).name, *sys.argv[1:]],
        "cwd": os.getcwd(),
        "created_utc": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "host": platform.node(),
        "platform": platform.platform(),
        "git_commit": commit,
        "git_dirty": dirty,
        "versions": _versions(),
    }
    rec.update(extra)
    # Paths inside the repository are written relative to its root, so a committed record
    # names no folder of the machine that made it.
    return relativise(rec)


# -- results folders written as a unit ----------------------------------------------------------
PROVENANCE_NAME = "provenance.json"
"""The record a results folder ends with; its ``files`` entry lists what hgg wrote there."""
MANIFEST_KEY = "files"
_LEGACY_NAMES = ("episodes.csv", "trajectory.csv", "provenance.json", "bench.json",
                 "constraints_all.csv", "table*.csv", "table*.md", "table*.tex",
                 "shortfalls_*.csv", "fig*.png", "fig*.pdf")
"""Names hgg wrote before folders carried a manifest: how an old folder's files are told
from the user's."""


def list_files(folder: str | os.PathLike[str]) -> list[str]:
    """Files under ``folder`` as sorted POSIX paths relative to it."""
    root = Path(folder)
    return sorted(p.relative_to(root).as_posix() for p in root.rglob("*")
                  if p.is_file() or p.is_symlink())


def write_provenance(folder: str | os.PathLike[str], record: dict[str, Any]) -> Path:
    """Write ``folder/provenance.json``, with the list of every file in ``folder``.

    Call it after everything else has been written: the list is what a later run in the
    same place may replace, and the file's presence marks the folder as complete.
    """
    root = Path(folder)
    files = {f for f in list_files(root) if f != PROVENANCE_NAME} | {PROVENANCE_NAME}
    rec = dict(record)
    rec[MANIFEST_KEY] = sorted(files)
    return atomic_write_json(root / PROVENANCE_NAME, rec)


def _safe_relative(name: Any) -> bool:
    if not isinstance(name, str) or not name:
        return False
    p = Path(name)
    return not p.is_absolute() and ".." not in p.parts


def hgg_files(folder: str | os.PathLike[str], *, all_if_unmarked: bool = False) -> set[str]:
    """The files under ``folder`` that hgg wrote, as paths relative to it.

    They are the files named by the manifests of the ``provenance.json`` files in the tree.
    A folder whose top level has no manifest was written by an older hgg (or by hand): then
    files with the names hgg writes count as hgg's, or every file with ``all_if_unmarked``
    (a staging folder, which only hgg writes into).
    """
    root = Path(folder)
    owned: set[str] = set()
    top = False
    for prov in root.rglob(PROVENANCE_NAME):
        try:
            rec = json.loads(prov.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            continue
        files = rec.get(MANIFEST_KEY) if isinstance(rec, dict) else None
        if not isinstance(files, list):
            continue
        top = top or prov.parent == root
        base = prov.parent.relative_to(root)
        owned.update((base / f).as_posix() for f in files if _safe_relative(f))
    present = set(list_files(root))
    if not top:
        if all_if_unmarked:
            return present
        owned.update(f for f in present
                     if any(fnmatch.fnmatch(Path(f).name, pat) for pat in _LEGACY_NAMES))
    return owned & present


def _exchange(a: Path, b: Path) -> bool:
    """Swap two directory entries atomically (Linux ``renameat2(RENAME_EXCHANGE)``).

    Returns False where the system cannot, so that the caller falls back to two renames.
    """
    if not sys.platform.startswith("linux"):
        return False
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        fn = libc.renameat2
    except (OSError, AttributeError):
        return False
    at_fdcwd, rename_exchange = -100, 2
    fn.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    rc = fn(at_fdcwd, os.fsencode(a), at_fdcwd, os.fsencode(b), rename_exchange)
    return rc == 0


def _retire(old: Path, dest: Path, *, all_if_unmarked: bool) -> None:
    """Delete hgg's files under ``old``; move every other file to the same place in ``dest``.

    A user's file whose place the new results now take is kept beside them as
    ``<name>.orig`` (or ``.orig1``...), never deleted.
    """
    owned = hgg_files(old, all_if_unmarked=all_if_unmarked)
    for rel in list_files(old):
        if rel in owned:
            continue
        target = dest / rel
        k = 0
        while target.exists() or target.is_symlink():
            target = (dest / rel).with_name(Path(rel).name + (f".orig{k}" if k else ".orig"))
            k += 1
        target.parent.mkdir(parents=True, exist_ok=True)
        os.replace(old / rel, target)
    shutil.rmtree(old, ignore_errors=True)


def clean_stale_results(dest: str | os.PathLike[str]) -> None:
    """Finish what a killed run left beside ``dest``: staging folders and old contents.

    Only entries whose owning process is gone are touched; the user's files in them are
    moved back into ``dest``.
    """
    d = Path(os.path.abspath(dest))
    with contextlib.suppress(OSError):
        for entry in d.parent.glob(f".{glob.escape(d.name)}.hgg-*"):
            tag = _TMP_TAG if _TMP_TAG in entry.name else _OLD_TAG
            pid = _tag_pid(entry.name, tag)
            if pid is None or pid_alive(pid):
                continue
            if entry.is_dir() and not entry.is_symlink():
                _retire(entry, d, all_if_unmarked=tag == _TMP_TAG)
            else:
                with contextlib.suppress(OSError):
                    entry.unlink()


class ResultsFolder:
    """A results folder built in a temporary sibling and moved into place in one rename.

    Use as a context manager: write into :attr:`path`, then call :meth:`commit`. Leaving
    the block without committing (an error, Ctrl-C) removes the staging folder, so the
    destination keeps the previous run's results untouched. Committing writes
    ``provenance.json`` (with the list of files) last and swaps the folder in; the previous
    run's files that hgg wrote go, the user's other files stay.

    Args:
        dest: the results folder (created if missing; its parent too).
    """

    def __init__(self, dest: str | os.PathLike[str]) -> None:
        self.dest = Path(os.path.realpath(dest))
        self.path = self.dest
        self.committed = False

    def __enter__(self) -> ResultsFolder:
        self.dest.parent.mkdir(parents=True, exist_ok=True)
        clean_stale_results(self.dest)
        self.path = Path(tempfile.mkdtemp(
            prefix=f".{self.dest.name}{_TMP_TAG}{os.getpid()}-", dir=self.dest.parent))
        follow_umask(self.path, 0o777)
        return self

    def commit(self, record: dict[str, Any] | None = None) -> Path:
        """Write the provenance record (when given) and move the folder into place.

        Returns:
            The destination.
        """
        if record is not None:
            write_provenance(self.path, record)
        dest, stage = self.dest, self.path
        if not (dest.exists() or dest.is_symlink()):
            os.rename(stage, dest)
        else:
            if not dest.is_dir():
                raise NotADirectoryError(f"{dest} exists and is not a folder")
            old = Path(tempfile.mkdtemp(prefix=f".{dest.name}{_OLD_TAG}{os.getpid()}-",
                                        dir=dest.parent))
            if _exchange(stage, dest):
                os.replace(stage, old)  # stage now holds the previous contents
            else:
                os.rmdir(old)
                os.rename(dest, old)
                os.rename(stage, dest)
            _retire(old, dest, all_if_unmarked=False)
        self.committed = True
        return dest

    def __exit__(self, *exc: object) -> None:
        if not self.committed:
            shutil.rmtree(self.path, ignore_errors=True)
