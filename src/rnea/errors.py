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
    ``"links[2].M"`` or ``"row 14, column qd3"``. Both are optional. ``params``: the
    library arguments the message (or ``where``) names, each written there in backquotes
    (```start``` 3.0 is after ```end``` 2.0), so that a caller with other names for them
    (the command line's flags) can reword the message (:meth:`reworded`).
    """

    def __init__(
        self,
        message: str,
        source: str | None = None,
        where: str | None = None,
        *,
        params: tuple[str, ...] = (),
    ):
        self.message = message
        self.source = source
        self.where = where
        self.params = tuple(params)
        super().__init__(self._format())

    def _format(self) -> str:
        place = ": ".join(p for p in (self.source, self.where) if p)
        text = f"{place}: {self.message}" if place else self.message
        # One line, whatever the inner exception said, and nothing a terminal would act on.
        return visible(" ".join(text.split()))

    def located(self, source: str | None = None, where: str | None = None) -> RneaError:
        """The same error with a source file and/or place filled in where they were missing."""
        return type(self)(
            self.message, self.source or source, self.where or where, params=self.params
        )

    def naming(self, *params: str) -> RneaError:
        """The same error, its message also naming the library arguments ``params``."""
        return type(self)(self.message, self.source, self.where, params=(*self.params, *params))

    def reworded(self, names) -> RneaError:
        """The same error with each of its ``params`` replaced by ``names(param)`` (a
        callable or a mapping; a name it does not know stays) in the message and place."""
        if not self.params:
            return self
        return type(self)(
            reword(self.message, self.params, names),
            self.source,
            reword(self.where, self.params, names) if self.where else self.where,
        )


def reword(text: str, params, names) -> str:
    """``text`` with each argument name in ``params``, written there in backquotes,
    replaced by ``names(param)`` or ``names[param]`` (left as it is when that gives None)."""
    lookup = names if callable(names) else names.get
    words = {p: lookup(p) for p in params}
    words = {p: w for p, w in words.items() if w}
    if not words:
        return text
    alternatives = "|".join(re.escape(p) for p in words)
    return re.sub(rf"`({alternatives})`", lambda m: words[m.group(1)], text)


class Worded(str):
    """A warning's or note's text that names library arguments (``params``), reworded by a
    caller with other names for them as :meth:`RneaError.reworded` does."""

    params: tuple[str, ...] = ()

    def __new__(cls, text: str, params: tuple[str, ...] = ()):
        self = super().__new__(cls, text)
        self.params = tuple(params) or getattr(text, "params", ())
        return self

    def reworded(self, names) -> str:
        return type(self)(reword(self, self.params, names), self.params)


class RneaWarning(UserWarning):
    """A warning about a user's input, said while a job goes on (angles that look like
    degrees, rows a ROS bag's reader dropped): its message is one line, ``"SOURCE: ..."``,
    a :class:`Worded` when it names library arguments. The command line prints it as
    ``rnea: warning: ...`` in its flags' words."""


def warning_line(text, names) -> str:
    """``rnea: warning: TEXT``, the library arguments ``text`` names (a :class:`Worded`'s
    ``params``) in ``names``' words (a callable or a mapping), control characters escaped."""
    params = getattr(text, "params", ())
    return f"rnea: warning: {visible(reword(str(text), params, names) if params else text)}"


def warn(text: str, params: tuple[str, ...] = (), stacklevel: int = 3):
    """Issue ``text`` (naming the library arguments ``params``) as an :class:`RneaWarning`."""
    import warnings

    warnings.warn(RneaWarning(Worded(text, params)), stacklevel=stacklevel)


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
