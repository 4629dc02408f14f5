"""The ``hgg`` command line. Each subcommand lives in its own module, loaded on demand.

A module named in :data:`COMMANDS` provides ``add_arguments(parser)`` and ``run(args) -> int``.
"""

from __future__ import annotations

import argparse
import importlib
import sys

COMMANDS: dict[str, tuple[str, str]] = {
    "demo": ("hgg.demo", "fly the shipped policy on a few episodes and print the metrics"),
    "train": ("hgg.train", "train RecurrentPPO from a zoo-style YAML config"),
    "eval": ("hgg.evaluate", "evaluate a policy or the LQR on chosen scenarios"),
    "eval-all": ("hgg.evaluate_all", "every Table 6 scenario: Tables 7, 8, 10, 11 and figures"),
    "eval-lqr": ("hgg.evaluate_lqr", "the LQR benchmark: Tables 10 and 11"),
    "study": ("hgg.study", "train a recipe on several seeds, choose honestly, test every row"),
    "reference": ("hgg.lqr.cli", "solve the optimal reference trajectories"),
    "figures": ("hgg.figures", "regenerate figures from saved results"),
    "tables": ("hgg.tables", "regenerate tables and the results page from saved results"),
}


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``hgg`` console script."""
    argv = sys.argv[1:] if argv is None else argv
    parser = argparse.ArgumentParser(prog="hgg", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, (_mod, help_text) in COMMANDS.items():
        sub.add_parser(name, help=help_text, add_help=False)
    if not argv or argv[0] in ("-h", "--help") or argv[0] not in COMMANDS:
        parser.print_help()
        if argv and argv[0] not in ("-h", "--help"):
            print(f"\nhgg: unknown command {argv[0]!r}", file=sys.stderr)
            return 2
        return 0
    name = argv[0]
    module = importlib.import_module(COMMANDS[name][0])
    cmd_parser = argparse.ArgumentParser(prog=f"hgg {name}", description=COMMANDS[name][1])
    module.add_arguments(cmd_parser)
    args = cmd_parser.parse_args(argv[1:])
    return int(module.run(args) or 0)


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
