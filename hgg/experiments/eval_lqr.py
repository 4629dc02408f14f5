"""``hgg eval-lqr``: the LQR tracker on the "-E" scenarios, Tables 10 and 11.

The LQR (:func:`hgg.baselines.lqr.tracker.make_lqr_controller`) flies
:data:`hgg.model.scenarios.LQR_SCENARIOS` through the same engine as the policy
(:func:`hgg.evaluation.engine.evaluate`), into ``OUT/lqr``. Tables 10 and 11 then show each of
our rows beside the paper's and beside the meta-RL policy flown on the same cases, when the
policy's results on them exist (``OUT/policy`` from ``hgg eval-all``, or ``OUT/policy_e``,
which ``--with-policy`` fills when ``OUT/policy`` lacks them). ``OUT/lqr`` and
``OUT/policy_e`` are each written as a unit; the rest of ``OUT`` is left as it is.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

import pandas as pd

from hgg.cli import args as checks
from hgg.cli import eval as evcli
from hgg.common.errors import UsageError
from hgg.evaluation.factory import ControllerSpec, check_controller_choice
from hgg.evaluation.writers import evaluate_to_dir
from hgg.model.scenarios import LQR_SCENARIOS

__all__ = ["lqr_available", "run_lqr", "run_policy_on_easy", "add_arguments", "run"]


def lqr_available() -> str | None:
    """None when the LQR controller can be imported, else the reason it cannot."""
    try:
        from hgg.baselines.lqr.tracker import make_lqr_controller  # noqa: F401
    except ImportError as exc:
        return str(exc)
    return None


def run_lqr(out: str | Path, episodes: int, seed: int = 0, reference: str | None = None,
            **kw: Any) -> pd.DataFrame:
    """Evaluate the LQR on every LQR scenario into ``out/lqr``; returns the episodes.

    Args:
        out: results folder.
        episodes: episodes per scenario.
        seed: user seed.
        reference: the LQR's reference trajectory (None: its default).
        **kw: further :func:`hgg.evaluation.writers.evaluate_to_dir` options (workers,
            backend...).
    """
    spec = ControllerSpec("lqr", reference)
    ctrl = evcli.build_checked(spec)
    return evaluate_to_dir(ctrl, spec, list(LQR_SCENARIOS), episodes, seed,
                           Path(out) / "lqr", trajectory="Optim-E", label="lqr", **kw)


def policy_has_easy_cases(out: str | Path) -> bool:
    """Whether ``out/policy`` already holds the policy's episodes of every LQR scenario."""
    have = Path(out) / "policy" / "episodes.csv"
    if not have.exists():
        return False
    try:
        names = set(pd.read_csv(have, usecols=["scenario"])["scenario"])
    except (ValueError, OSError, pd.errors.ParserError):
        return False
    return set(LQR_SCENARIOS) <= names


def run_policy_on_easy(out: str | Path, episodes: int, seed: int = 0,
                       model: str | None = None, **kw: Any) -> pd.DataFrame | None:
    """Fly the policy on the LQR scenarios into ``out/policy_e`` unless ``out/policy`` has
    them already; returns the new episodes, or None when nothing was needed."""
    if policy_has_easy_cases(out):
        return None
    spec = ControllerSpec("policy", model)
    ctrl = evcli.build_checked(spec)
    return evaluate_to_dir(ctrl, spec, list(LQR_SCENARIOS), episodes, seed,
                           Path(out) / "policy_e", trajectory=None, label="policy", **kw)


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Arguments of ``hgg eval-lqr``."""
    evcli.add_common_arguments(p, 5000)
    p.add_argument("--reference", default=None, help="LQR reference trajectory file")
    p.add_argument("--out", default="results", help="results folder")
    p.add_argument("--with-policy", action="store_true",
                   help="also fly the policy on the -E cases when OUT/policy lacks them")
    p.add_argument("--model", default=None, help="policy for --with-policy (default shipped)")
    p.add_argument("--page", default=None, help="also rewrite this results page")


def run(args: argparse.Namespace) -> int:
    """Run ``hgg eval-lqr``."""
    evcli.check_common(args)
    out = checks.output_folder("--out", args.out)
    if args.page:
        checks.output_file("--page", args.page)
    why = lqr_available()
    if why is not None:
        raise UsageError(f"the LQR controller is not available ({why}); install casadi")
    spec = check_controller_choice("lqr", args.reference)
    want_policy = args.with_policy and not policy_has_easy_cases(out)
    pol_spec = check_controller_choice("policy", args.model) if want_policy else None
    lqr_ctrl = evcli.build_checked(spec)
    pol_ctrl = None
    if pol_spec is not None:
        try:
            pol_ctrl = evcli.build_checked(pol_spec)
        except Exception as exc:  # the LQR's own tables do not need it
            print(f"hgg eval-lqr: no policy to compare with ({exc})", file=sys.stderr)
    kw = evcli.eval_kwargs(args)
    evaluate_to_dir(lqr_ctrl, spec, list(LQR_SCENARIOS), args.episodes, args.seed,
                    out / "lqr", trajectory="Optim-E", label="lqr", **kw)
    if pol_ctrl is not None:
        evaluate_to_dir(pol_ctrl, pol_spec, list(LQR_SCENARIOS), args.episodes, args.seed,
                        out / "policy_e", trajectory=None, label="policy", **kw)
    from hgg.results import page as tables  # build_tables, render_page, _md, ACC_MD

    got = tables.build_tables(out)
    print(tables._md(got["table10"], tables.ACC_MD, ("Case", "Source")))
    if args.page:
        print(f"wrote {tables.render_page(out, args.page, got=got)}")
    return 0
