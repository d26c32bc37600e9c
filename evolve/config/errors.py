"""The error a user can act on: a bad config or bad command-line input (the CLI exits 2).

Each :class:`ConfigIssue` says where (the dotted path of the key, "" for the whole file) and what
is wrong or allowed; one :class:`ConfigError` gathers every issue found, so that a user fixes them
all in one go.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable
from dataclasses import dataclass

#: the exit codes of ``evolve``: success, an unexpected error, bad input, interrupted (Ctrl-C,
#: SIGTERM)
EXIT_OK, EXIT_ERROR, EXIT_USAGE, EXIT_INTERRUPTED = 0, 1, 2, 130


@dataclass(frozen=True)
class ConfigIssue:
    """One problem: where (dotted path; "" for the whole file) and what is wrong / allowed."""

    path: str
    message: str

    def __str__(self) -> str:
        return f"{self.path}: {self.message}" if self.path else self.message


class ConfigError(ValueError):
    """A bad config or bad command-line input; the CLI prints it and exits 2."""

    def __init__(self, issues: Iterable[ConfigIssue | str], source: str = "config") -> None:
        self.issues = [i if isinstance(i, ConfigIssue) else ConfigIssue("", i) for i in issues]
        self.source = source
        super().__init__(str(self))

    def __str__(self) -> str:
        n = len(self.issues)
        head = f"{self.source}: {n} error{'s' if n != 1 else ''}"
        return head + "".join(f"\n  - {issue}" for issue in self.issues)


def did_you_mean(word: str, choices: Iterable[str]) -> str:
    """ " (did you mean 'x'?)" for a close match among ``choices``, else ""."""
    close = difflib.get_close_matches(word, list(choices), n=1, cutoff=0.75)
    return f" (did you mean {close[0]!r}?)" if close else ""
