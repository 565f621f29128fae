"""The two failures a command reports in one line instead of a traceback.

They live apart from `bndsl.cli.main` so that every command module can raise them without
importing the dispatcher that imports the commands.
"""


class UsageError(Exception):
    """Bad command-line usage: reported in one line, exit status 2."""


class InputError(Exception):
    """Bad input data (not the program): reported in one line, exit status 1."""
