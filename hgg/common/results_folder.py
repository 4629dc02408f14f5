"""Results folders written as a unit: built in a staging sibling, swapped in by one rename.

A folder ends with ``provenance.json`` (:func:`write_provenance`), whose ``files`` entry lists
what hgg wrote there; a later run in the same place replaces those files and keeps the
user's own (:class:`ResultsFolder`).
"""

from __future__ import annotations

import contextlib
import fnmatch
import glob
import json
import os
import shutil
import sys
import tempfile
from pathlib import Path
from typing import Any

from hgg.common.atomic import TMP_TAG, atomic_write_json, follow_umask, pid_alive, tag_pid

__all__ = ["MANIFEST_KEY", "PROVENANCE_NAME", "ResultsFolder", "clean_stale_results",
           "hgg_files", "list_files", "write_provenance"]

_OLD_TAG = ".hgg-old-"
"""Marks a results folder's previous contents while a new one takes its place."""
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

    With a manifest at the top (``folder/provenance.json``) they are the files it names: what
    the run that made the folder wrote. Another command's results kept inside it (``hgg sweep``
    into ``results/robustness`` beside ``make eval-all``'s ``results/``) carry manifests of
    their own that the top one does not name, and are not the folder's to replace. Without a
    top manifest, the files named by the manifests in the tree count; a folder with none was
    written by an older hgg (or by hand): then files with the names hgg writes count as
    hgg's, or every file with ``all_if_unmarked`` (a staging folder, which only hgg writes
    into).
    """
    root = Path(folder)
    owned: set[str] = set()
    top: set[str] | None = None
    for prov in root.rglob(PROVENANCE_NAME):
        try:
            rec = json.loads(prov.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            continue
        files = rec.get(MANIFEST_KEY) if isinstance(rec, dict) else None
        if not isinstance(files, list):
            continue
        base = prov.parent.relative_to(root)
        named = {(base / f).as_posix() for f in files if _safe_relative(f)}
        if prov.parent == root:
            top = named
        owned.update(named)
    present = set(list_files(root))
    if top is not None:
        return top & present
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
            tag = TMP_TAG if TMP_TAG in entry.name else _OLD_TAG
            pid = tag_pid(entry.name, tag)
            if pid is None or pid_alive(pid):
                continue
            if entry.is_dir() and not entry.is_symlink():
                _retire(entry, d, all_if_unmarked=tag == TMP_TAG)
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
            prefix=f".{self.dest.name}{TMP_TAG}{os.getpid()}-", dir=self.dest.parent))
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
