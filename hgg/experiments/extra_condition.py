"""Would one more validation condition have kept other checks? Replaying the rule over kept checks.

The checks of a run do not depend on the rule that ranks them (:func:`callbacks.selection.
reselect`), and runs that keep every check's policy (``keep_checks``) can have any check flown
again. So a candidate validation condition can be judged on finished runs without training:
fly it on every check that could be kept (those in the run's best tier of the Optim bar and
the speed bar), add it to each check's validation results, replay the rule, and see which
check it keeps.

The candidate is a validation condition with overrides (for instance ``Val-Range6750`` with
``fail_prob: 1.0``: every actuator failed, the kind of flight that makes up most of the
validation failures of rounds 30-31, docs/rounds/round31.md), flown on the validation seeds
(:data:`hgg.model.scenarios.VALIDATION_SEED`) like every check's conditions. Nothing here
flies a test row: what the re-chosen checks do on the Table 7 rows is for ``hgg eval`` to
measure afterwards, and for a later round to confirm on runs the condition judges from the
start.

It writes into ``--out``:

* ``checks.csv``: per run and check, its step, whether it is in the run's best tier, its
  worst validation without and with the candidate, and the candidate's success;
* ``choice.csv``: per run, the check its own rule kept and the check the rule keeps with
  the candidate (and whether they differ);
* ``provenance.json``.

Run::

    python -m hgg.experiments.extra_condition --out docs/study/extra_condition \\
        --condition Val-Range6750 --set fail_prob=1.0 --name Val-Range6750-AF \\
        runs/round33/r33_gamma995/seed_*/hgg-*
"""

from __future__ import annotations

import argparse
import copy
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import pandas as pd
import yaml

from callbacks.selection import PAPER_SPEED_ERR_MPS, kept_of, selection_key
from hgg.common.atomic import read_jsonl
from hgg.common.provenance import provenance
from hgg.common.results_folder import write_provenance
from hgg.evaluation import fly_episodes
from hgg.learn.policy_io.folder import load_folder
from hgg.model.episode_summary import summarise_episodes
from hgg.model.scenarios import VALIDATION_SEED, get_scenario

__all__ = ["SPEED_BAR_MPS", "candidate_checks", "replay", "main"]

SPEED_BAR_MPS = PAPER_SPEED_ERR_MPS
"""The rule's speed tier (the main recipe's ``speed_bar_mps``: the paper's 44 m/s)."""


def candidate_checks(checks: list[dict[str, Any]]) -> list[int]:
    """Indices of the checks in the run's best tier (Optim bar, speed bar, success bar):
    only they can be kept, whatever the validation conditions say."""
    tiers = [selection_key(c, speed_bar_mps=SPEED_BAR_MPS)[:3] for c in checks]
    top = max(tiers)
    return [i for i, t in enumerate(tiers) if t == top]


def replay(checks: list[dict[str, Any]], extra: dict[int, dict[str, Any]],
           name: str) -> dict[str, Any]:
    """The check the rule keeps with ``extra[i]`` (a summary) added to check i's
    validation results; checks outside the best tier keep theirs (they cannot win)."""
    aug = []
    for i, c in enumerate(checks):
        c = copy.deepcopy(c)
        if i in extra:
            c["validation"] = {**(c.get("validation") or {}), name: extra[i]}
        aug.append(c)
    return kept_of(aug, speed_bar_mps=SPEED_BAR_MPS)


def _run_rows(run: Path, condition: str, overrides: dict[str, Any], name: str,
              episodes: int) -> tuple[list[dict[str, Any]], dict[str, Any]]:
    checks = read_jsonl(run / "evaluations.jsonl")
    if not checks:
        raise FileNotFoundError(f"{run}: no checks in evaluations.jsonl")
    own = kept_of(checks, speed_bar_mps=SPEED_BAR_MPS)
    extra: dict[int, dict[str, Any]] = {}
    rows = []
    tier = candidate_checks(checks)
    for i, c in enumerate(checks):
        row: dict[str, Any] = {"run": str(run), "timesteps": int(c["timesteps"]),
                               "in_best_tier": i in tier,
                               "worst_validation": min(float(v["success_rate"]) for v in
                                                       (c.get("validation") or {}).values())}
        if i in tier:
            folder = run / "checks" / f"step_{int(c['timesteps'])}"
            if not (folder / "policy.json").is_file():
                raise FileNotFoundError(f"{folder}: the check's policy was not kept")
            infos = fly_episodes(load_folder(folder), episodes, condition, seed=VALIDATION_SEED,
                                 overrides=overrides)
            extra[i] = summarise_episodes(infos)
            row["candidate_success"] = float(extra[i]["success_rate"])
            row["worst_with_candidate"] = min(row["worst_validation"], row["candidate_success"])
        rows.append(row)
    chosen = replay(checks, extra, name)
    choice = {"run": str(run), "own_kept": int(own["timesteps"]),
              "kept_with_candidate": int(chosen["timesteps"]),
              "changed": int(own["timesteps"]) != int(chosen["timesteps"]),
              "checks_flown": len(extra)}
    return rows, choice


def main(argv: Sequence[str] | None = None) -> int:
    """Fly the candidate on every run's best-tier checks, replay the rule, write the files."""
    ap = argparse.ArgumentParser(prog="python -m hgg.experiments.extra_condition",
                                 description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+", help="finished run folders that kept their checks")
    ap.add_argument("--out", required=True)
    ap.add_argument("--condition", required=True, help="a validation condition to start from")
    ap.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                    help="an override of the condition (VALUE read as YAML; repeatable)")
    ap.add_argument("--name", required=True, help="the candidate's name in the results")
    ap.add_argument("--episodes", type=int, default=500, help="episodes per check")
    args = ap.parse_args(argv)
    if not args.condition.startswith("Val-"):
        ap.error(f"--condition {args.condition}: not a validation condition (a Val-* name)")
    try:
        get_scenario(args.condition)
    except KeyError as exc:
        ap.error(str(exc))
    overrides: dict[str, Any] = {}
    for item in args.set:
        key, sep, value = item.partition("=")
        if not sep:
            ap.error(f"--set {item}: expected NAME=VALUE")
        overrides[key] = yaml.safe_load(value)
    if args.episodes < 1:
        ap.error(f"--episodes must be >= 1, got {args.episodes}")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    rows: list[dict[str, Any]] = []
    choices: list[dict[str, Any]] = []
    for run in args.runs:
        r, c = _run_rows(Path(run), args.condition, overrides, args.name, args.episodes)
        rows += r
        choices.append(c)
        print(f"{run}: kept {c['own_kept']:,} -> {c['kept_with_candidate']:,} "
              f"({c['checks_flown']} checks flown)", flush=True)
    pd.DataFrame(rows).to_csv(out / "checks.csv", index=False, float_format="%.6g")
    pd.DataFrame(choices).to_csv(out / "choice.csv", index=False)
    write_provenance(out, provenance(label="extra-condition", condition=args.condition,
                                     overrides=overrides, name=args.name,
                                     episodes=args.episodes, runs=list(args.runs),
                                     wall_time_s=round(time.perf_counter() - t0, 3)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
