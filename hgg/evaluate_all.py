"""``hgg eval-all``: every Table 6 scenario with the policy (and the LQR), tables, figures.

1. The policy (the shipped one, or ``--model``) on every row of Table 7
   (:data:`hgg.scenarios.TEST_SCENARIOS`) and on the LQR benchmark's "-E" cases, 5000
   episodes each by default, into ``OUT/policy`` (``episodes.csv``, the "Optim" trajectory,
   ``provenance.json``).
2. When the LQR controller is importable (and ``--no-lqr`` is not given), the LQR on
   :data:`hgg.scenarios.LQR_SCENARIOS` into ``OUT/lqr``.
3. Tables 7, 8 (10, 11) into ``OUT/tables``, figures into ``OUT/figures``, and the results
   page when ``--page`` is given.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from hgg import evaluate as ev
from hgg.scenarios import LQR_SCENARIOS, TEST_SCENARIOS

__all__ = ["add_arguments", "run"]


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Arguments of ``hgg eval-all``."""
    ev.add_common_arguments(p, 5000)
    p.add_argument("--model", default=None, help="policy file (default: the shipped policy)")
    p.add_argument("--out", default="results", help="results folder")
    p.add_argument("--page", default=None, help="write the results page here (docs/results.md)")
    p.add_argument("--no-lqr", action="store_true", help="skip the LQR benchmark")
    p.add_argument("--reference", default=None, help="LQR reference trajectory file")
    p.add_argument("--logdir", default=None,
                   help="learning curves for Figs. 4-5: a CSV or TensorBoard run (default: the "
                        "model's own, see hgg.figures.learning_log_for)")


def run(args: argparse.Namespace) -> int:
    """Run ``hgg eval-all``."""
    from hgg import evaluate_lqr, figures, tables

    kw = {"workers": args.workers, "backend": args.backend, "progress": not args.no_progress,
          "chunk_size": args.chunk_size, "ray_address": args.ray_address}
    t0 = time.perf_counter()
    spec = ev.ControllerSpec("policy", args.model)
    try:
        ctrl = spec.build()
        ev.check_controller(ctrl)
    except ev.load_errors() as exc:
        print(f"hgg eval-all: refusing the model: {exc}", file=sys.stderr)
        return 3
    scen = list(TEST_SCENARIOS) + [s for s in LQR_SCENARIOS if s not in TEST_SCENARIOS]
    ev.evaluate_to_dir(ctrl, spec, scen, args.episodes, args.seed, Path(args.out) / "policy",
                       trajectory="Optim", label="policy", **kw)
    if not args.no_lqr:
        why = evaluate_lqr.lqr_available()
        if why is None:
            evaluate_lqr.run_lqr(args.out, args.episodes, args.seed, args.reference, **kw)
        else:
            print(f"hgg eval-all: LQR not available ({why}); Tables 10-11 skipped",
                  file=sys.stderr)
    got = tables.build_tables(args.out)
    logdir = args.logdir
    if logdir is None:
        # Figs. 4-5 show how the evaluated policy itself was trained, not the newest run.
        from hgg.policy_io import SHIPPED_MODEL_DIR

        found = figures.learning_log_for(args.model or SHIPPED_MODEL_DIR)
        logdir = str(found) if found else None
    figures.make_figures(args.out, logdir=logdir, learning_curves=logdir is not None)
    if args.page:
        tables.render_page(args.out, args.page)
    print(tables._md(got["table7"], tables.ACC_MD, ("Case", "Source")))
    print(f"hgg eval-all: done in {time.perf_counter() - t0:.0f} s; results in {args.out}"
          + (f", page {args.page}" if args.page else ""))
    return 0
