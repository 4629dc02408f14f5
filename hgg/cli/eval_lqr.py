"""``hgg eval-lqr``: the LQR tracker on the "-E" scenarios, Tables 10 and 11.

What is flown and compared: :mod:`hgg.experiments.eval_lqr`. Here the arguments and both
models are checked before the first episode; a policy that cannot be loaded for
``--with-policy`` only leaves the comparison out (a warning), since the LQR's own tables do
not need it.
"""

from __future__ import annotations

import argparse
import sys

from hgg.cli import args as checks
from hgg.cli.options import add_common_arguments, check_common, eval_kwargs
from hgg.common.errors import UsageError
from hgg.evaluation.factory import build_checked, check_controller_choice
from hgg.evaluation.writers import evaluate_to_dir
from hgg.experiments.eval_lqr import lqr_available, policy_has_easy_cases
from hgg.model.scenarios import LQR_SCENARIOS

__all__ = ["add_arguments", "run"]


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Arguments of ``hgg eval-lqr``."""
    add_common_arguments(p, 5000)
    p.add_argument("--reference", default=None, help="LQR reference trajectory file")
    p.add_argument("--out", default="results", help="results folder")
    p.add_argument("--with-policy", action="store_true",
                   help="also fly the policy on the -E cases when OUT/policy lacks them")
    p.add_argument("--model", default=None, help="policy for --with-policy (default shipped)")
    p.add_argument("--page", default=None, help="also rewrite this results page")


def run(args: argparse.Namespace) -> int:
    """Run ``hgg eval-lqr``."""
    check_common(args)
    out = checks.output_folder("--out", args.out)
    if args.page:
        checks.output_file("--page", args.page)
    why = lqr_available()
    if why is not None:
        raise UsageError(f"the LQR controller is not available ({why}); install casadi")
    spec = check_controller_choice("lqr", args.reference)
    want_policy = args.with_policy and not policy_has_easy_cases(out)
    pol_spec = check_controller_choice("policy", args.model) if want_policy else None
    lqr_ctrl = build_checked(spec)
    pol_ctrl = None
    if pol_spec is not None:
        try:
            pol_ctrl = build_checked(pol_spec)
        except Exception as exc:  # the LQR's own tables do not need it
            print(f"hgg eval-lqr: no policy to compare with ({exc})", file=sys.stderr)
    kw = eval_kwargs(args)
    evaluate_to_dir(lqr_ctrl, spec, list(LQR_SCENARIOS), args.episodes, args.seed,
                    out / "lqr", trajectory="Optim-E", label="lqr", **kw)
    if pol_ctrl is not None:
        evaluate_to_dir(pol_ctrl, pol_spec, list(LQR_SCENARIOS), args.episodes, args.seed,
                        out / "policy_e", trajectory=None, label="policy", **kw)
    from hgg.results import page, tables
    from hgg.results.display import ACC_MD

    got = tables.build_tables(out)
    print(page.markdown(got["table10"], ACC_MD, ("Case", "Source")))
    if args.page:
        print(f"wrote {page.render_page(out, args.page, got=got)}")
    return 0
