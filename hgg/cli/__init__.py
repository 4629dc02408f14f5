"""The ``hgg`` command line. Each subcommand lives in its own module, loaded on demand.

A module named in :data:`COMMANDS` provides ``add_arguments(parser)`` and ``run(args) -> int``.

:func:`main` is the one error boundary of every command. A mistake in the input (a bad
argument, a missing input file: :class:`~hgg.common.errors.UsageError`,
:class:`~hgg.model.params.ParameterError`, :class:`~hgg.learn.config.ConfigError`) is printed as one
line, ``hgg <command>: error: <message>``, with exit status 2; a model that cannot be used
gives ``hgg <command>: refusing the model: <message>`` and exit status 3; a command whose
work partly failed (:class:`CommandFailed`, e.g. some jobs of a study) gives
``hgg <command>: error: <message>`` and its own exit status (1); Ctrl-C gives
``hgg <command>: interrupted; <what now>`` and exit status 130, where a command module may
say what now in ``ON_INTERRUPT``. Anything else is a bug and keeps its traceback. ``--debug`` (anywhere on the line) or ``HGG_DEBUG=1`` shows the traceback of
every error.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import os
import signal
import sys
from collections.abc import Iterator
from typing import Any, NoReturn

from hgg.common.errors import (
    EXIT_INTERRUPT,
    EXIT_MODEL,
    EXIT_USAGE,
    ModelRefusedError,
    Terminated,
    UsageError,
)

COMMANDS: dict[str, tuple[str, str]] = {
    "demo": ("hgg.cli.demo", "fly the shipped policy on a few episodes and print the metrics"),
    "train": ("hgg.cli.train", "train RecurrentPPO from a zoo-style YAML config"),
    "eval": ("hgg.cli.eval", "evaluate a policy or the LQR on chosen scenarios"),
    "eval-all": ("hgg.cli.eval_all", "every Table 6 scenario: Tables 7, 8, 10, 11 and figures"),
    "eval-lqr": ("hgg.cli.eval_lqr", "the LQR benchmark: Tables 10 and 11"),
    "sweep": ("hgg.cli.sweep", "robustness curves: success and CEP against one parameter"),
    "study": ("hgg.cli.study", "train a recipe on several seeds, choose honestly, test every row"),
    "reference": ("hgg.cli.reference", "solve the optimal reference trajectories"),
    "figures": ("hgg.cli.figures", "regenerate figures from saved results"),
    "tables": ("hgg.cli.tables", "regenerate tables and the results page from saved results"),
    "export": ("hgg.cli.export", "write a policy as policy.onnx, policy.npz and manifest.json"),
}


class CommandFailed(Exception):
    """A command ran and part of its work failed (each failure was reported as it happened).

    Attributes:
        status: the command's exit status.
    """

    def __init__(self, message: str, status: int = 1) -> None:
        super().__init__(message)
        self.status = status


INTERRUPTED = "nothing was written for the unfinished work"
"""What follows "interrupted" or "terminated" unless the command module says otherwise
(its ``ON_INTERRUPT``)."""


class _OneLineParser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line (argparse adds the usage text)."""

    def error(self, message: str) -> NoReturn:
        raise UsageError(f"{message} (see {self.prog} --help)")


def _usage_errors() -> tuple[type[BaseException], ...]:
    """Exception types that mean "the input is wrong", imported only if already loaded."""
    from hgg.model.params import ParameterError

    errs: list[type[BaseException]] = [UsageError, ParameterError]
    config = sys.modules.get("hgg.learn.config")
    if config is not None:
        errs.append(config.ConfigError)
    return tuple(errs)


def _model_errors() -> tuple[type[BaseException], ...]:
    """Exception types that mean "this model cannot be used" (only modules already loaded,
    so that the boundary never imports torch itself)."""
    errs: list[type[BaseException]] = [ModelRefusedError]
    for mod, name in (("hgg.learn.policy_io", "PolicyLoadError"),
                      ("hgg.evaluation.factory", "ModelMismatchError")):
        m = sys.modules.get(mod)
        if m is not None and hasattr(m, name):
            errs.append(getattr(m, name))
    return tuple(errs)


def _one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split()) or type(exc).__name__
    return text


@contextlib.contextmanager
def _sigterm_unwinds() -> Iterator[None]:
    """Turn SIGTERM into an exception while a command runs, so its clean-up code runs."""
    def handler(signum: int, _frame: Any) -> None:
        raise Terminated(signum)

    try:
        previous = signal.signal(signal.SIGTERM, handler)
    except ValueError:  # not the main thread: leave signals alone
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``hgg`` console script (and of ``python -m hgg``)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    debug = os.environ.get("HGG_DEBUG", "").strip() not in ("", "0")
    if "--debug" in argv:
        debug = True
        argv = [a for a in argv if a != "--debug"]
    parser = argparse.ArgumentParser(prog="hgg", description=__doc__.splitlines()[0],
                                     epilog="--debug (or HGG_DEBUG=1): show tracebacks")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, (_mod, help_text) in COMMANDS.items():
        sub.add_parser(name, help=help_text, add_help=False)
    if not argv or argv[0] in ("-h", "--help") or argv[0] not in COMMANDS:
        if argv and argv[0] not in ("-h", "--help"):
            print(f"hgg: error: unknown command {argv[0]!r}; valid: {', '.join(COMMANDS)} "
                  "(see hgg --help)", file=sys.stderr)
            return EXIT_USAGE
        parser.print_help()
        return 0
    name = argv[0]
    prog = f"hgg {name}"
    module: Any = None
    try:
        with _sigterm_unwinds():
            module = importlib.import_module(COMMANDS[name][0])
            # no prefix matching: "--scenario X" would otherwise be taken as "--scenarios X",
            # and a second one would silently replace the first
            cmd_parser = _OneLineParser(prog=prog, description=COMMANDS[name][1],
                                        allow_abbrev=False)
            module.add_arguments(cmd_parser)
            args = cmd_parser.parse_args(argv[1:])
            return int(module.run(args) or 0)
    except KeyboardInterrupt:
        if debug:
            raise
        print(f"{prog}: interrupted; {getattr(module, 'ON_INTERRUPT', INTERRUPTED)}",
              file=sys.stderr)
        return EXIT_INTERRUPT
    except Terminated as exc:
        if debug:
            raise
        print(f"{prog}: terminated; {getattr(module, 'ON_INTERRUPT', INTERRUPTED)}",
              file=sys.stderr)
        return 128 + exc.signum
    except Exception as exc:
        if debug:
            raise
        return _report(prog, exc)


def _report(prog: str, exc: Exception) -> int:
    """Print an expected error as one line and return its exit status; raise a bug."""
    if isinstance(exc, _model_errors()):
        print(f"{prog}: refusing the model: {_one_line(exc)}", file=sys.stderr)
        return EXIT_MODEL
    if isinstance(exc, _usage_errors()):
        print(f"{prog}: error: {_one_line(exc)}", file=sys.stderr)
        return EXIT_USAGE
    if isinstance(exc, CommandFailed):
        print(f"{prog}: error: {_one_line(exc)}", file=sys.stderr)
        return exc.status
    raise exc


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
