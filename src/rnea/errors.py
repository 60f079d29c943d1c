"""Errors that reach a user as one line.

Every problem with a user's input is raised as :class:`RneaError` (or a subclass) whose
``str()`` is the whole message: the file, the place in it (line, row, column or field) and
what was expected. The CLI prints that line and exits non-zero; the library lets it propagate.
"""

from __future__ import annotations

import re

# C0 and C1 controls, DEL, the Unicode line and paragraph separators, and the bidirectional
# controls (marks, embeddings, overrides, isolates), which reorder what follows them.
_CONTROL = re.compile(
    "[\x00-\x1f\x7f-\x9f\u2028\u2029\u200e\u200f\u061c\u202a-\u202e\u2066-\u2069]"
)


def visible(text: str) -> str:
    """``text`` with control characters escaped (\\n, \\x1b, \\u202e, ...): a name from a
    robot file shown on a terminal can neither break a line, nor send an escape sequence,
    nor turn the text after it around (a right-to-left override)."""
    return _CONTROL.sub(lambda m: m.group().encode("unicode_escape").decode("ascii"), str(text))


class RneaError(Exception):
    """A problem with the user's input, described in one line.

    ``source`` is the file (or ``<stdin>``) and ``where`` the place inside it, e.g.
    ``"links[2].M"`` or ``"row 14, column qd3"``. Both are optional.
    """

    def __init__(self, message: str, source: str | None = None, where: str | None = None):
        self.message = message
        self.source = source
        self.where = where
        super().__init__(self._format())

    def _format(self) -> str:
        place = ": ".join(p for p in (self.source, self.where) if p)
        text = f"{place}: {self.message}" if place else self.message
        # One line, whatever the inner exception said, and nothing a terminal would act on.
        return visible(" ".join(text.split()))

    def located(self, source: str | None = None, where: str | None = None) -> RneaError:
        """The same error with a source file and/or place filled in where they were missing."""
        return type(self)(self.message, self.source or source, self.where or where)


class RobotError(RneaError):
    """The robot description is malformed or not physical."""


class TrajectoryError(RneaError):
    """The trajectory table is malformed."""


class Terminated(KeyboardInterrupt):
    """SIGTERM or SIGHUP, raised in the main thread like Ctrl-C's KeyboardInterrupt, so
    that the same clean-up runs (temporary outputs and spooled inputs removed)."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum
