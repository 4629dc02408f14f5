"""``hgg eval-all``: every Table 6 scenario with the policy (and the LQR), tables, figures.

What is flown and written: :mod:`hgg.experiments.eval_all`. Here every argument, output
place and model is checked (and each controller built) before the first episode, and the
results are summed up on the terminal.

The policy is the shipped one, or ``--model``; 5000 episodes each by default. The LQR runs
when its controller is importable and ``--no-lqr`` is not given; the NPC unless ``--no-npc``
is given, ``--npc-episodes`` each (default 1000). The route rows beyond the paper fly
``--route-episodes`` each (default 2000, the route targets' protocol; the NPC at most its own
count) unless ``--no-routes`` is given. ``--page`` also writes the results page.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from hgg.cli import args as checks
from hgg.cli.options import add_common_arguments, check_common, eval_kwargs
from hgg.common.errors import UsageError
from hgg.evaluation.factory import build_checked, check_controller_choice
from hgg.experiments.eval_all import Flown, evaluate_all

__all__ = ["add_arguments", "run"]


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Arguments of ``hgg eval-all``."""
    add_common_arguments(p, 5000)
    p.add_argument("--model", default=None, help="policy file (default: the shipped policy)")
    p.add_argument("--out", default="results", help="results folder")
    p.add_argument("--page", default=None, help="write the results page here (docs/results.md)")
    p.add_argument("--no-lqr", action="store_true", help="skip the LQR benchmark")
    p.add_argument("--reference", default=None, help="LQR reference trajectory file")
    p.add_argument("--no-npc", action="store_true", help="skip the NPC baseline (hgg.baselines.npc)")
    p.add_argument("--no-routes", action="store_true",
                   help="skip the route rows beyond the paper (hgg.experiments.routes)")
    p.add_argument("--npc-episodes", type=int, default=1000,
                   help="episodes per scenario for the NPC (at most --episodes)")
    p.add_argument("--route-episodes", type=int, default=2000,
                   help="episodes per route row for the policies (at most --episodes; 2000, "
                        "the protocol of the route targets); the NPC flies "
                        "min(--npc-episodes, this)")
    p.add_argument("--logdir", default=None,
                   help="learning curves for Figs. 4-5: a CSV or TensorBoard run (default: the "
                        "model's own, see hgg.results.figures.learning_log_for); 'none' skips them")


def _learning_log(args: argparse.Namespace) -> str | None:
    """The learning curves of Figs. 4-5: ``--logdir``, else the evaluated policy's own."""
    if args.logdir is None:
        # Figs. 4-5 show how the evaluated policy itself was trained, not the newest run.
        from hgg.learn.policy_io import SHIPPED_MODEL_DIR
        from hgg.results import figures

        found = figures.learning_log_for(args.model or SHIPPED_MODEL_DIR)
        return str(found) if found else None
    if args.logdir.lower() == "none":
        return None
    return str(args.logdir)


def run(args: argparse.Namespace) -> int:
    """Run ``hgg eval-all``: check, build every controller, fly, print the Table 7 summary."""
    check_common(args)
    out = checks.output_folder("--out", args.out)
    if args.page:
        checks.output_file("--page", args.page)
    if args.logdir is not None and args.logdir.lower() != "none" \
            and not Path(args.logdir).exists():
        raise UsageError(f"--logdir {args.logdir}: no such file or folder (a learning-curve "
                         "CSV or a TensorBoard run; 'none' skips Figs. 4-5)")
    from hgg.experiments import eval_lqr as evaluate_lqr
    from hgg.results import page
    from hgg.results.display import ACC_MD

    spec = check_controller_choice("policy", args.model)
    lqr_spec = None
    why = None if args.no_lqr else evaluate_lqr.lqr_available()
    if not args.no_lqr and why is None:
        lqr_spec = check_controller_choice("lqr", args.reference)
    npc_spec = None if args.no_npc else check_controller_choice("npc", None)
    if npc_spec is not None:
        checks.int_range("--npc-episodes", args.npc_episodes, 1)
    if not args.no_routes:
        checks.int_range("--route-episodes", args.route_episodes, 1)
    policy = Flown(build_checked(spec), spec)
    lqr = Flown(build_checked(lqr_spec), lqr_spec) if lqr_spec is not None else None
    npc = Flown(build_checked(npc_spec), npc_spec) if npc_spec is not None else None
    if why is not None:
        print(f"hgg eval-all: LQR not available ({why}); Tables 10-11 skipped", file=sys.stderr)

    logdir = _learning_log(args)
    t0 = time.perf_counter()
    got = evaluate_all(out, policy, lqr, npc, args.episodes,
                       min(args.npc_episodes, args.episodes), args.seed, logdir,
                       routes=not args.no_routes,
                       route_episodes=min(args.route_episodes, args.episodes),
                       **eval_kwargs(args))
    if args.page:
        page.render_page(out, args.page, got=got)
    print(page.markdown(got["table7"], ACC_MD, ("Case", "Source")))
    print(f"hgg eval-all: done in {time.perf_counter() - t0:.0f} s; results in {args.out}"
          + (f", page {args.page}" if args.page else ""))
    return 0
