"""Errors the library raises on bad user input.

The CLI turns any :class:`FwlandError` into one line on stderr and exit code 2 (DESIGN rule 8).
Messages say what is wrong, where, and how to fix it (rule 9).
"""


class FwlandError(Exception):
    """Base class of all user-facing errors (bad input, bad parameters, bad files)."""


class ParamError(FwlandError):
    """Unknown parameter name or value outside PX4's range."""


class InputFileError(FwlandError):
    """A file that cannot be read or does not have the expected content."""
