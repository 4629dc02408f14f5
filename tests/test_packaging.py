"""The wheel: it carries the shipped policy and the LQR references, and flies from anywhere.

Builds a wheel from a copy of the source (``pip wheel --no-deps --no-build-isolation``, so
nothing is downloaded), installs it with ``pip install --no-deps --target`` into a temporary
folder and runs ``hgg eval`` and ``hgg demo`` from another folder with only that folder on
``PYTHONPATH`` (the dependencies come from the test's own environment).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from hgg.common.shipped import SHIPPED

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    tmp = tmp_path_factory.mktemp("wheel")
    src = tmp / "src"
    src.mkdir()
    # a copy, so the build writes its build/ and egg-info folders there, not in the checkout
    for name in ("pyproject.toml", "setup.py", "MANIFEST.in", "README.md"):
        shutil.copy2(ROOT / name, src / name)
    skip = shutil.ignore_patterns("__pycache__", "*.pyc", "_shipped")
    for name in ("hgg", "callbacks"):
        shutil.copytree(ROOT / name, src / name, ignore=skip)
    for name in SHIPPED:
        shutil.copytree(ROOT / "models" / name, src / "models" / name, ignore=skip)
    res = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q",
         "-w", str(tmp / "dist"), str(src)],
        capture_output=True, text=True, timeout=300,
    )
    assert res.returncode == 0, res.stderr[-3000:]
    return next((tmp / "dist").glob("hgg-*.whl"))


def test_wheel_holds_the_shipped_data_and_an_spdx_license(wheel) -> None:
    with zipfile.ZipFile(wheel) as zf:
        names = set(zf.namelist())
        meta = next(zf.read(n).decode() for n in names if n.endswith(".dist-info/METADATA"))
    for folder, patterns in SHIPPED.items():
        expected = {f.name for pat in patterns for f in (ROOT / "models" / folder).glob(pat)}
        got = {n.rsplit("/", 1)[1] for n in names if n.startswith(f"hgg/_shipped/{folder}/")}
        assert expected and got == expected, folder
    assert "License-Expression: MIT" in meta
    assert not any(n.startswith(("tests/", "runs/", "models/")) for n in names)


def test_installed_wheel_flies_hgg_eval_and_demo_from_any_folder(wheel, tmp_path) -> None:
    target = tmp_path / "site"
    res = subprocess.run(
        [sys.executable, "-m", "pip", "install", "--no-deps", "-q", "--target", str(target),
         str(wheel)],
        capture_output=True, text=True, timeout=300,
    )
    assert res.returncode == 0, res.stderr[-3000:]
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    env = {**os.environ, "PYTHONPATH": str(target)}

    def hgg(*args: str) -> subprocess.CompletedProcess:
        return subprocess.run([sys.executable, "-m", "hgg", *args], cwd=elsewhere, env=env,
                              capture_output=True, text=True, timeout=600)

    where = subprocess.run(
        [sys.executable, "-c", "import hgg.learn.policy_io as p, hgg.baselines.lqr.reference as r; "
         "print(p.__file__); print(p.SHIPPED_MODEL_DIR); print(r.reference_path('lat0'))"],
        cwd=elsewhere, env=env, capture_output=True, text=True, timeout=300,
    )
    assert where.returncode == 0, where.stderr[-3000:]
    module, policy, reference = (Path(x) for x in where.stdout.split())
    # the installed copy, not the checkout, and its data found inside the package
    assert module.is_relative_to(target) and policy.is_relative_to(target / "hgg" / "_shipped")
    assert reference.is_file() and reference.is_relative_to(target)

    out = elsewhere / "res"
    run = hgg("eval", "--scenarios", "Optim", "--episodes", "2", "--workers", "1",
              "--no-progress", "--trajectory", "none", "--out", str(out))
    assert run.returncode == 0, run.stderr[-3000:]
    assert (out / "episodes.csv").is_file() and (out / "provenance.json").is_file()
    demo = hgg("demo", "--episodes", "1")
    assert demo.returncode == 0, demo.stderr[-3000:]
