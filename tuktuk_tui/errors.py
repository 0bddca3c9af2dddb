"""Errors that the command line turns into one clear line and exit code 2.

Anything the user can fix (a missing file, a port that does not exist, a malformed
parameter file, an impossible option) is raised as :class:`InputError` with a message
that says what is wrong and what to do. The CLI prints it without a traceback.
"""

__all__ = ["InputError"]


class InputError(Exception):
    """Bad input from the user: the message is shown as one line, exit code 2."""
