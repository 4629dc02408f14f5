"""Build step that pyproject.toml cannot express: ship models/ as package data.

The shipped policy (``models/ppo_lstm_optim/``) and the LQR references (``models/lqr/*.npz``)
stay in ``models/`` in the repository, where new policies are exported too. A wheel (and so
a non-editable install) gets copies under ``hgg/_shipped/``, which :mod:`hgg.common.shipped` finds
with ``importlib.resources``. Whatever those folders hold at build time is copied. An
editable install copies nothing: the source tree's ``models/`` is read in place.
"""

from __future__ import annotations

import shutil
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

ROOT = Path(__file__).resolve().parent
# Kept in step with hgg.common.shipped.SHIPPED (not imported: the build must not import hgg).
SHIPPED = {"ppo_lstm_optim": ("*",), "ppo_lstm_wide": ("*",), "ppo_lstm_routes": ("*",),
           "lqr": ("*.npz",)}


class BuildPyWithModels(build_py):
    """``build_py`` that also copies the shipped models into ``hgg/_shipped/``."""

    def run(self) -> None:
        super().run()
        if getattr(self, "editable_mode", False):
            return
        for name, patterns in SHIPPED.items():
            src = ROOT / "models" / name
            files = sorted({f for pat in patterns for f in src.glob(pat) if f.is_file()})
            if not files:
                raise SystemExit(f"setup.py: models/{name} holds no {', '.join(patterns)}")
            dest = Path(self.build_lib) / "hgg" / "_shipped" / name
            if dest.exists():  # a stale copy from an earlier build must not linger
                shutil.rmtree(dest)
            dest.mkdir(parents=True)
            for f in files:
                shutil.copy2(f, dest / f.name)


setup(cmdclass={"build_py": BuildPyWithModels})
