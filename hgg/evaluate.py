"""The evaluation engine and the ``hgg eval`` command, gathered under one name.

The code lives in :mod:`hgg.evaluation` (the seed scheme, determinism and workers are
described there), one module per job; this module re-exports their public names so that
``from hgg import evaluate as ev; ev.evaluate(...)`` keeps working.
"""

from __future__ import annotations

from hgg.evaluation.benchmark import BenchPolicy, benchmark
from hgg.evaluation.chunk import DEFAULT_CHUNK, EPISODE_COLUMNS, EvalVecEnv, run_chunk
from hgg.evaluation.cli import add_arguments, add_common_arguments, parse_overrides, run
from hgg.evaluation.controllers import (
    OBS_DIM,
    ControllerSpec,
    ModelMismatchError,
    build_controller,
    check_controller,
    controller_provenance,
    load_errors,
)
from hgg.evaluation.engine import evaluate
from hgg.evaluation.seeds import (
    EVAL_SEED_BASE,
    MAX_USER_SEED,
    SCENARIO_SEED_STRIDE,
    episode_seed,
)
from hgg.evaluation.trajectory import TRAJECTORY_OBS, record_trajectory
from hgg.evaluation.writers import evaluate_to_dir, write_csv, write_episodes
from hgg.scenarios import LQR_SCENARIOS, SCENARIOS, TEST_SCENARIOS

__all__ = [
    "EVAL_SEED_BASE",
    "SCENARIO_SEED_STRIDE",
    "MAX_USER_SEED",
    "DEFAULT_CHUNK",
    "EPISODE_COLUMNS",
    "OBS_DIM",
    "TRAJECTORY_OBS",
    "LQR_SCENARIOS",
    "SCENARIOS",
    "TEST_SCENARIOS",
    "BenchPolicy",
    "ControllerSpec",
    "EvalVecEnv",
    "ModelMismatchError",
    "add_arguments",
    "add_common_arguments",
    "benchmark",
    "build_controller",
    "check_controller",
    "controller_provenance",
    "episode_seed",
    "evaluate",
    "evaluate_to_dir",
    "load_errors",
    "parse_overrides",
    "record_trajectory",
    "run",
    "run_chunk",
    "write_csv",
    "write_episodes",
]
