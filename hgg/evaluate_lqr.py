"""``hgg eval-lqr``: the LQR tracker on the "-E" scenarios, Tables 10 and 11.

The LQR (:func:`hgg.lqr.tracker.make_lqr_controller`) flies
:data:`hgg.scenarios.LQR_SCENARIOS` through the same engine as the policy
(:func:`hgg.evaluate.evaluate`), into ``OUT/lqr``. Tables 10 and 11 then show each of our
rows beside the paper's and beside the meta-RL policy flown on the same cases, when the
policy's results on them exist (``OUT/policy`` from ``hgg eval-all``, or ``OUT/policy_e``,
which ``--with-policy`` fills when ``OUT/policy`` lacks them).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

import pandas as pd

from hgg import evaluate as ev
from hgg.scenarios import LQR_SCENARIOS

__all__ = ["lqr_available", "run_lqr", "run_policy_on_easy", "add_arguments", "run"]


def lqr_available() -> str | None:
    """None when the LQR controller can be imported, else the reason it cannot."""
    try:
        from hgg.lqr.tracker import make_lqr_controller  # noqa: F401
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
        **kw: further :func:`hgg.evaluate.evaluate_to_dir` options (workers, backend...).
    """
    spec = ev.ControllerSpec("lqr", reference)
    ctrl = spec.build()
    return ev.evaluate_to_dir(ctrl, spec, list(LQR_SCENARIOS), episodes, seed,
                              Path(out) / "lqr", trajectory="Optim-E", label="lqr", **kw)


def run_policy_on_easy(out: str | Path, episodes: int, seed: int = 0,
                       model: str | None = None, **kw: Any) -> pd.DataFrame | None:
    """Fly the policy on the LQR scenarios into ``out/policy_e`` unless ``out/policy`` has
    them already; returns the new episodes, or None when nothing was needed."""
    have = Path(out) / "policy" / "episodes.csv"
    if have.exists():
        names = set(pd.read_csv(have, usecols=["scenario"])["scenario"])
        if set(LQR_SCENARIOS) <= names:
            return None
    spec = ev.ControllerSpec("policy", model)
    ctrl = spec.build()
    return ev.evaluate_to_dir(ctrl, spec, list(LQR_SCENARIOS), episodes, seed,
                              Path(out) / "policy_e", trajectory=None, label="policy", **kw)


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Arguments of ``hgg eval-lqr``."""
    ev.add_common_arguments(p, 5000)
    p.add_argument("--reference", default=None, help="LQR reference trajectory file")
    p.add_argument("--out", default="results", help="results folder")
    p.add_argument("--with-policy", action="store_true",
                   help="also fly the policy on the -E cases when OUT/policy lacks them")
    p.add_argument("--model", default=None, help="policy for --with-policy (default shipped)")
    p.add_argument("--page", default=None, help="also rewrite this results page")


def _kw(args: argparse.Namespace) -> dict[str, Any]:
    return {"workers": args.workers, "backend": args.backend, "progress": not args.no_progress,
            "chunk_size": args.chunk_size, "ray_address": args.ray_address}


def run(args: argparse.Namespace) -> int:
    """Run ``hgg eval-lqr``."""
    why = lqr_available()
    if why is not None:
        print(f"hgg eval-lqr: the LQR controller is not available ({why})", file=sys.stderr)
        return 1
    run_lqr(args.out, args.episodes, args.seed, args.reference, **_kw(args))
    if args.with_policy:
        try:
            run_policy_on_easy(args.out, args.episodes, args.seed, args.model, **_kw(args))
        except (ImportError, *ev.load_errors()) as exc:  # type: ignore[misc]
            print(f"hgg eval-lqr: no policy to compare with ({exc})", file=sys.stderr)
    from hgg import tables

    got = tables.build_tables(args.out)
    print(tables._md(got["table10"], tables.ACC_MD, ("Case", "Source")))
    if args.page:
        print(f"wrote {tables.render_page(args.out, args.page)}")
    return 0
