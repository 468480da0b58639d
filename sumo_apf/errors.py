"""Errors the command line maps to exit codes."""


class InputError(ValueError):
    """Bad input (a file, a key, a value): exit code 2, one line naming what is wrong."""
