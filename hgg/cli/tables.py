"""``hgg tables``: rebuild the tables and the results page from a saved results folder.

No episode is flown: the tables are made from the folder's ``episodes.csv`` files
(:func:`hgg.results.tables.build_tables`), the page by :func:`hgg.results.page.render_page`.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from hgg.cli import args as checks
from hgg.common.errors import UsageError

__all__ = ["add_arguments", "run"]


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Arguments of ``hgg tables``."""
    p.add_argument("--results", default="results", help="results folder")
    p.add_argument("--page", default=None, help="also write this results page (Markdown)")
    p.add_argument("--figures", default=None, help="figures folder (default RESULTS/figures)")


def run(args: argparse.Namespace) -> int:
    """Run ``hgg tables``: check the folders, write the tables, then the page if asked."""
    from hgg.results.page import render_page
    from hgg.results.tables import build_tables

    checks.input_folder("--results", args.results, "run `hgg eval-all` to make one")
    if args.page:
        checks.output_file("--page", args.page)
    if args.figures:
        checks.input_folder("--figures", args.figures)
    try:
        got = build_tables(args.results)
    except FileNotFoundError as exc:
        raise UsageError(str(exc)) from None
    print(f"wrote tables under {Path(args.results) / 'tables'}: "
          + ", ".join(k for k in ("table7", "table8", "table10", "table11") if k in got))
    if args.page:
        print(f"wrote {render_page(args.results, args.page, args.figures)}")
    return 0
