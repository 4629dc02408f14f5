"""Exceptions that the ``hgg`` command line turns into one line for the user.

:func:`hgg.cli.main` is the one place that decides how an error is shown: a
:class:`UsageError` (or a :class:`~hgg.model.params.ParameterError`, a
:class:`~hgg.learn.config.ConfigError`, an unknown scenario) is a mistake in the input and ends the
command with ``hgg <command>: error: <message>`` and exit status 2; a
:class:`ModelRefusedError` (or the loaders' own refusals) means the model cannot be used and
gives exit status 3. Anything else is a bug and keeps its traceback.
"""

from __future__ import annotations

__all__ = ["UsageError", "ModelRefusedError", "Terminated", "EXIT_USAGE", "EXIT_MODEL",
           "EXIT_INTERRUPT"]

EXIT_USAGE = 2
"""Exit status of a command refused for its input (as argparse uses)."""
EXIT_MODEL = 3
"""Exit status of a command refused for its model."""
EXIT_INTERRUPT = 130
"""Exit status after Ctrl-C (128 + SIGINT, as shells report it)."""


class UsageError(ValueError):
    """An argument or input file the user can fix; the message says what is valid."""


class ModelRefusedError(RuntimeError):
    """A model that is missing, unreadable or made for another problem."""


class Terminated(BaseException):  # noqa: N818 - named after the signal, like KeyboardInterrupt
    """Raised by the CLI's SIGTERM handler so that clean-up code runs before the exit."""

    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        self.signum = signum
