"""The one exception type that ``analysis`` raises for input it cannot evaluate.

It subclasses :class:`ValueError` so that library users can catch it naturally; the
command line maps it to one clear line and exit code 2.
"""

__all__ = ["AnalysisInputError"]


class AnalysisInputError(ValueError):
    """The data or parameters cannot be evaluated; the message says why and what to do."""
