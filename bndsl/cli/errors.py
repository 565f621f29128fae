"""The two failures a command reports in one line instead of a traceback.

They live apart from `bndsl.cli.main` so that every command module can raise them without
importing the dispatcher that imports the commands.
"""


class UsageError(Exception):
    """Bad command-line usage: reported in one line, exit status 2."""


class InputError(Exception):
    """Bad input data (not the program): reported in one line, exit status 1."""


class Terminated(KeyboardInterrupt):
    """SIGTERM (or SIGHUP), raised where SIGINT raises KeyboardInterrupt so that every
    command cleans up the same way on either; the exit status is 128 + the signal."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum


def interrupt_status(exc: KeyboardInterrupt) -> int:
    """The exit status for an interrupt: 130 for Ctrl-C, 128 + N for signal N."""
    return 128 + exc.signum if isinstance(exc, Terminated) else 130
