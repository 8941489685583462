"""The one exception type for user errors (bad config, bad input, unreadable files)."""

from __future__ import annotations


class ConfigError(ValueError):
    """A user-facing error that names the offending field and the problem.

    The command line prints ``str(err)`` as one line and exits with code 2; it never shows a
    traceback for this type.
    """

    def __init__(self, field: str, problem: str) -> None:
        self.field = field
        self.problem = problem
        super().__init__(f"{field}: {problem}")

    def __reduce__(self) -> tuple[type[ConfigError], tuple[str, str]]:
        """Picklable with its two fields (errors cross process pools: sweeps, experiments)."""
        return (type(self), (self.field, self.problem))
