"""``hgg eval-all``: every Table 6 scenario with the policy (and the LQR), tables, figures.

1. The policy (the shipped one, or ``--model``) on every row of Table 7
   (:data:`hgg.model.scenarios.TEST_SCENARIOS`) and on the LQR benchmark's "-E" cases, 5000
   episodes each by default, into ``OUT/policy`` (``episodes.csv``, the "Optim" trajectory,
   ``provenance.json``).
2. When the LQR controller is importable (and ``--no-lqr`` is not given), the LQR on
   :data:`hgg.model.scenarios.LQR_SCENARIOS` into ``OUT/lqr``.
3. Unless ``--no-npc`` is given, the numerical predictor-corrector (:mod:`hgg.baselines.npc`) on the
   same scenarios as the policy, ``--npc-episodes`` each (default 1000: the NPC costs about
   0.1 s of CPU per episode), into ``OUT/npc`` (comparison tables: ``docs/npc.md``).
4. Tables 7, 8 (10, 11) into ``OUT/tables``, figures into ``OUT/figures``, and the results
   page when ``--page`` is given.

Everything is checked first (arguments, output places, both models), and ``OUT`` is built
as a unit beside its final place (:class:`hgg.common.io_utils.ResultsFolder`), so an interrupted
run leaves the previous results whole.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from hgg.cli import args as checks
from hgg.cli import eval as evcli
from hgg.common.errors import UsageError
from hgg.common.provenance import provenance
from hgg.common.results_folder import ResultsFolder
from hgg.evaluation.factory import check_controller_choice
from hgg.evaluation.writers import evaluate_to_dir
from hgg.model.scenarios import LQR_SCENARIOS, TEST_SCENARIOS

__all__ = ["add_arguments", "run"]


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Arguments of ``hgg eval-all``."""
    evcli.add_common_arguments(p, 5000)
    p.add_argument("--model", default=None, help="policy file (default: the shipped policy)")
    p.add_argument("--out", default="results", help="results folder")
    p.add_argument("--page", default=None, help="write the results page here (docs/results.md)")
    p.add_argument("--no-lqr", action="store_true", help="skip the LQR benchmark")
    p.add_argument("--reference", default=None, help="LQR reference trajectory file")
    p.add_argument("--no-npc", action="store_true", help="skip the NPC baseline (hgg.baselines.npc)")
    p.add_argument("--npc-episodes", type=int, default=1000,
                   help="episodes per scenario for the NPC (at most --episodes)")
    p.add_argument("--logdir", default=None,
                   help="learning curves for Figs. 4-5: a CSV or TensorBoard run (default: the "
                        "model's own, see hgg.results.figures.learning_log_for); 'none' skips them")


def run(args: argparse.Namespace) -> int:
    """Run ``hgg eval-all``."""
    evcli.check_common(args)
    out = checks.output_folder("--out", args.out)
    if args.page:
        checks.output_file("--page", args.page)
    if args.logdir is not None and args.logdir.lower() != "none" \
            and not Path(args.logdir).exists():
        raise UsageError(f"--logdir {args.logdir}: no such file or folder (a learning-curve "
                         "CSV or a TensorBoard run; 'none' skips Figs. 4-5)")
    from hgg.experiments import eval_lqr as evaluate_lqr
    from hgg.results import figures, tables

    spec = check_controller_choice("policy", args.model)
    lqr_spec = None
    why = None if args.no_lqr else evaluate_lqr.lqr_available()
    if not args.no_lqr and why is None:
        lqr_spec = check_controller_choice("lqr", args.reference)
    npc_spec = None if args.no_npc else check_controller_choice("npc", None)
    npc_n = min(args.npc_episodes, args.episodes)
    if npc_spec is not None:
        checks.int_range("--npc-episodes", args.npc_episodes, 1)
    ctrl = evcli.build_checked(spec)
    lqr_ctrl = evcli.build_checked(lqr_spec) if lqr_spec is not None else None
    npc_ctrl = evcli.build_checked(npc_spec) if npc_spec is not None else None
    if why is not None:
        print(f"hgg eval-all: LQR not available ({why}); Tables 10-11 skipped", file=sys.stderr)

    logdir = args.logdir
    if logdir is None:
        # Figs. 4-5 show how the evaluated policy itself was trained, not the newest run.
        from hgg.learn.policy_io import SHIPPED_MODEL_DIR

        found = figures.learning_log_for(args.model or SHIPPED_MODEL_DIR)
        logdir = str(found) if found else None
    elif logdir.lower() == "none":
        logdir = None

    kw = evcli.eval_kwargs(args)
    t0 = time.perf_counter()
    scen = list(TEST_SCENARIOS) + [s for s in LQR_SCENARIOS if s not in TEST_SCENARIOS]
    with ResultsFolder(out) as folder:
        evaluate_to_dir(ctrl, spec, scen, args.episodes, args.seed, folder.path / "policy",
                        trajectory="Optim", label="policy", staged=False, **kw)
        if lqr_ctrl is not None:
            evaluate_to_dir(lqr_ctrl, lqr_spec, list(LQR_SCENARIOS), args.episodes, args.seed,
                            folder.path / "lqr", trajectory="Optim-E", label="lqr",
                            staged=False, **kw)
        if npc_ctrl is not None:
            evaluate_to_dir(npc_ctrl, npc_spec, scen, npc_n, args.seed, folder.path / "npc",
                            trajectory=None, label="npc", staged=False, **kw)
        got = tables.build_tables(folder.path)
        figures.make_figures(folder.path, logdir=logdir, learning_curves=logdir is not None)
        folder.commit(provenance(label="eval-all", episodes_per_scenario=args.episodes,
                                 seed=args.seed, logdir=logdir,
                                 wall_time_s=round(time.perf_counter() - t0, 3)))
    if args.page:
        tables.render_page(out, args.page, got=got)
    print(tables._md(got["table7"], tables.ACC_MD, ("Case", "Source")))
    print(f"hgg eval-all: done in {time.perf_counter() - t0:.0f} s; results in {args.out}"
          + (f", page {args.page}" if args.page else ""))
    return 0
