"""``hgg eval``: fly a controller on chosen scenarios into a results folder.

Every argument is checked before the first episode is flown (:func:`check_common`,
:func:`hgg.evaluation.factory.check_controller_choice`); errors are raised as
:class:`hgg.common.errors.UsageError` / :class:`hgg.common.errors.ModelRefusedError` and reported by
:func:`hgg.cli.main`.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from hgg.cli import args as checks
from hgg.cli.options import add_common_arguments, check_common, eval_kwargs
from hgg.common.atomic import atomic_write_json
from hgg.common.errors import UsageError
from hgg.common.provenance import provenance
from hgg.evaluation.benchmark import benchmark
from hgg.evaluation.factory import BENCH_KIND, build_checked, check_controller_choice
from hgg.evaluation.writers import evaluate_to_dir
from hgg.model.scenarios import TEST_SCENARIOS

__all__ = ["add_common_arguments", "add_arguments", "check_common", "build_checked",
           "eval_kwargs", "parse_overrides", "run"]

parse_overrides = checks.parse_overrides


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Arguments of ``hgg eval``."""
    p.add_argument("--scenarios", default=",".join(TEST_SCENARIOS),
                   help="comma-separated scenario names (default: all Table 7 rows)")
    add_common_arguments(p, 1000)
    p.add_argument("--controller", default="policy",
                   help="policy, lqr, npc, onnx or numpy (an `hgg export` file as --model), "
                   "module:factory, or bench (a timing stand-in for --benchmark)")
    p.add_argument("--model", default=None,
                   help="policy file (default: the shipped policy); the LQR's reference")
    p.add_argument("--out", default=None, help="results folder (episodes.csv, tables)")
    p.add_argument("--trajectory", default="auto",
                   help="scenario whose episode 0 is recorded for Figs. 7-8, or 'none'")
    p.add_argument("--benchmark", action="store_true",
                   help="time the evaluation and report episodes/s (writes bench.json)")
    p.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                   help="override a scenario parameter for every scenario flown (repeatable; "
                   "VALUE is read as YAML, e.g. --set lag_s=2.0 --set "
                   "vref_profile=models/tracking/ideal_profile.npz); seeds stay those of the "
                   "named scenario")


def run(args: argparse.Namespace) -> int:
    """Run ``hgg eval``: check everything, then fly and write the results folder."""
    # the names are looked up here, once; the engine gets the Scenario objects
    named = checks.scenario_list("--scenarios", args.scenarios)
    check_common(args)
    # Scenario objects; benchmark() annotates names only but passes them on to evaluate()
    scenarios: list[Any] = checks.scenarios_with(named, checks.parse_overrides(args.set))
    trajectory: str | None = args.trajectory
    if trajectory is not None and trajectory.lower() == "none":
        trajectory = None
    elif trajectory != "auto":
        checks.scenario_name("--trajectory", str(trajectory))
    if args.out is not None:
        checks.output_folder("--out", args.out)
    elif not args.benchmark:
        raise UsageError("--out DIR is required (the results folder to write)")
    spec = check_controller_choice(args.controller, args.model)
    if args.benchmark:
        res = benchmark(spec if spec.kind != BENCH_KIND else None, scenarios,
                        args.episodes, args.workers, args.backend)
        print(f"{int(res['episodes'])} episodes ({len(scenarios)} scenarios) in "
              f"{res['wall_s']:.1f} s wall, {res['cpu_s']:.1f} s CPU: "
              f"{res['episodes_per_s']:.0f} episodes/s, {res['mean_episode_steps']:.0f} steps "
              f"per episode, {res['us_per_env_step']:.2f} us wall per env step, "
              f"workers={args.workers}")
        if args.out:
            atomic_write_json(Path(args.out) / "bench.json", provenance(**res))
        return 0
    controller = build_checked(spec)
    label = spec.kind if spec.kind in ("lqr", "npc") else "policy"
    df = evaluate_to_dir(
        controller, spec, scenarios, args.episodes, args.seed, args.out,
        trajectory=trajectory, label=label, tables=True, **eval_kwargs(args),
    )
    from hgg.results import tables

    print(tables.accuracy_markdown(df))
    print(f"wrote {Path(args.out) / 'episodes.csv'}, the tables and provenance.json")
    return 0
