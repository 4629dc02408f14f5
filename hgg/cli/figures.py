"""``hgg figures``: redraw the paper's figures from a saved results folder.

No episode is flown: :func:`hgg.results.figures.make_figures` draws Figs. 6-8 from the
folder's ``episodes.csv`` and ``trajectory.csv`` files, Figs. 4-5 from a training run's
learning curves.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from hgg.cli import args as checks
from hgg.common.errors import UsageError

__all__ = ["add_arguments", "run"]


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Arguments of ``hgg figures``."""
    p.add_argument("--results", default="results", help="results folder")
    p.add_argument("--out", default=None, help="figure folder (default RESULTS/figures)")
    p.add_argument("--logdir", default=None,
                   help="TensorBoard run (or folder of runs) for Figs. 4-5 (default runs/); "
                        "'none' skips them")


def run(args: argparse.Namespace) -> int:
    """Run ``hgg figures``; exit status 1 when no figure could be drawn."""
    from hgg.results.figures import make_figures  # matplotlib loads only for this command

    checks.input_folder("--results", args.results, "run `hgg eval-all` to make one")
    if args.out is not None:
        checks.output_folder("--out", args.out)
    curves = not (args.logdir is not None and args.logdir.lower() == "none")
    if curves and args.logdir is not None and not Path(args.logdir).exists():
        raise UsageError(f"--logdir {args.logdir}: no such file or folder ('none' skips "
                         "Figs. 4-5)")
    written = make_figures(args.results, args.out, args.logdir if curves else None,
                           learning_curves=curves)
    for p in written:
        if p.suffix == ".png":
            print(f"wrote {p} (+ .pdf)")
    return 0 if written else 1
