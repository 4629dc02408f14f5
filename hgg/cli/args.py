"""Checks of command-line arguments, run before a command does any work.

Each raises :class:`hgg.common.errors.UsageError` with a message that says what is wrong and what
would be valid; :func:`hgg.cli.main` prints it as one line and exits with status 2.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from hgg.common.errors import UsageError
from hgg.model.params import ParameterError, Scenario
from hgg.model.scenarios import SCENARIOS, get_scenario

__all__ = ["int_range", "scenario_names", "scenario_name", "scenario_list", "parse_overrides",
           "scenarios_with", "output_folder", "output_file", "input_folder"]


def int_range(option: str, value: int, low: int, high: int | None = None) -> int:
    """``value`` if ``low <= value <= high``; else a UsageError naming ``option``."""
    if value < low or (high is not None and value > high):
        valid = f">= {low}" if high is None else f"in [{low}, {high}]"
        raise UsageError(f"{option} must be {valid}, got {value}")
    return value


def scenario_name(option: str, name: str) -> str:
    """A known scenario name, or a UsageError listing the valid ones."""
    _lookup(option, name)
    return name


def _lookup(option: str, name: str) -> Scenario:
    """The scenario of a name (the one place a command line's scenario name is looked up)."""
    found = SCENARIOS.get(name)
    if found is None:
        raise UsageError(f"{option}: unknown scenario {name!r}; valid: {', '.join(SCENARIOS)}")
    return found


def scenario_list(option: str, text: str) -> list[Scenario]:
    """Split a comma-separated scenario list and look every name up (at least one, no
    repeats); the scenarios are passed on as objects, so that no later stage looks a name
    up again."""
    names = [s.strip() for s in text.split(",") if s.strip()]
    if not names:
        raise UsageError(f"{option} names no scenario; give comma-separated names from: "
                         f"{', '.join(SCENARIOS)}")
    found = [_lookup(option, n) for n in names]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise UsageError(f"{option} names {', '.join(dup)} twice")
    return found


def scenario_names(option: str, text: str) -> list[str]:
    """Split a comma-separated scenario list and check every name (at least one)."""
    return [s.name for s in scenario_list(option, text)]


def parse_overrides(items: Sequence[str]) -> dict[str, Any]:
    """``["lag_s=2.0", ...]`` -> ``{"lag_s": 2.0}``; values are parsed as YAML scalars/lists.

    Raises:
        UsageError: an item without ``=`` or with an empty name, or a value that is not YAML.
    """
    import yaml

    out: dict[str, Any] = {}
    for item in items:
        name, sep, value = item.partition("=")
        if not sep or not name.strip():
            raise UsageError(f"--set expects NAME=VALUE, got {item!r}")
        try:
            out[name.strip()] = yaml.safe_load(value)
        except yaml.YAMLError as exc:
            raise UsageError(f"--set {item!r}: the value is not a number, list or string "
                             f"({str(exc).splitlines()[0]})") from None
    return out


def scenarios_with(scenarios: Sequence[str | Scenario], overrides: dict[str, Any]
                   ) -> list[Scenario]:
    """The scenarios to fly, as objects, with ``overrides`` applied to each.

    Every override is applied and checked here, including a reference profile's file, so
    that a bad ``--set`` is refused before the first episode.

    Raises:
        UsageError: an override the parameters refuse (the message lists the valid names).
    """
    if not overrides:
        return [get_scenario(s) for s in scenarios]
    try:
        out = [get_scenario(s, overrides) for s in scenarios]
        for s in out:
            if s.mission.vref_profile:
                from hgg.model.vref_profile import load_profile

                load_profile(s.mission.vref_profile)
    except ParameterError as exc:
        raise UsageError(f"--set: {exc}") from None
    return out


def _first_existing(p: Path) -> Path:
    q = p
    while not q.exists() and q != q.parent:
        q = q.parent
    return q


def output_folder(option: str, path: str | os.PathLike[str]) -> Path:
    """Check that a results folder can be made or replaced here (nothing is created).

    Raises:
        UsageError: the path is a file, lies under a file, or is not writable.
    """
    p = Path(os.path.abspath(path))
    if p.exists() and not p.is_dir():
        raise UsageError(f"{option} {path}: exists and is not a folder; name a folder")
    base = _first_existing(p)
    if not base.is_dir():
        raise UsageError(f"{option} {path}: {base} is a file, so no folder can be made under it")
    # The folder is built beside its final place, so the parent must be writable too.
    for q in {base, _first_existing(p.parent)}:
        if not _writable(q):
            raise UsageError(f"{option} {path}: {q} is not writable")
    if p.is_dir() and not _writable(p):
        raise UsageError(f"{option} {path}: the folder is not writable")
    return p


def _writable(folder: Path) -> bool:
    """Whether entries can be made in ``folder``: permissions, then a real try, since
    permissions say nothing to root or on a read-only file system."""
    if not os.access(folder, os.W_OK | os.X_OK):
        return False
    try:
        probe = tempfile.mkdtemp(prefix=".hgg-probe-", dir=folder)
    except OSError:
        return False
    os.rmdir(probe)
    return True


def output_file(option: str, path: str | os.PathLike[str]) -> Path:
    """Check that a file can be written here (its folder made if missing).

    Raises:
        UsageError: the path is a folder, its folder lies under a file, or is not writable.
    """
    p = Path(os.path.abspath(path))
    if p.is_dir():
        raise UsageError(f"{option} {path}: is a folder; name a file")
    base = _first_existing(p.parent)
    if not base.is_dir():
        raise UsageError(f"{option} {path}: {base} is a file, so no folder can be made under it")
    if not _writable(base):
        raise UsageError(f"{option} {path}: {base} is not writable")
    if p.exists() and not os.access(p, os.W_OK):
        raise UsageError(f"{option} {path}: the file is not writable")
    return p


def input_folder(option: str, path: str | os.PathLike[str], hint: str = "") -> Path:
    """An existing folder, or a UsageError (with ``hint`` on how to make one)."""
    p = Path(path)
    if not p.exists():
        raise UsageError(f"{option} {path}: no such folder" + (f"; {hint}" if hint else ""))
    if not p.is_dir():
        raise UsageError(f"{option} {path}: is a file, not a folder")
    return p
