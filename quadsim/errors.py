"""The error hierarchy. User mistakes are :class:`ConfigError` (exit status 2, no traceback).

Every message is one paragraph naming the file, the key path, the bad value and what was
expected, with a "did you mean" where a name looks like a typo.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable

__all__ = [
    "ConfigError",
    "NotScorableError",
    "QuadsimError",
    "damaged_folder",
    "did_you_mean",
    "printable",
]


class QuadsimError(Exception):
    """Base class of every error quadsim raises on purpose."""


class ConfigError(QuadsimError):
    """Bad user input: a scenario file, an override, a CLI argument, a parameter set.

    Parameters
    ----------
    message:
        What is wrong and what is expected.
    source:
        The file (or ``"--set"``, ``"command line"``) the input came from.
    key:
        Dotted key path inside the source, e.g. ``"vehicle.thrust_to_weight"``.
    """

    exit_code = 2

    def __init__(self, message: str, *, source: str | None = None, key: str | None = None):
        self.source = source
        self.key = key
        self.detail = message
        where = []
        if source:
            where.append(printable(str(source)))
        if key:
            where.append(f"key '{printable(key)}'")
        prefix = (", ".join(where) + ": ") if where else ""
        super().__init__(prefix + printable(" ".join(message.splitlines()), limit=None))


class NotScorableError(QuadsimError):
    """A run too short to score: fewer than two telemetry rows (it failed in its first
    control period). Its outputs record the message instead of the metrics, and the run's
    own status (not ok) sets the exit status."""


def damaged_folder(kind: str, folder: object, why: str, remedy: str) -> ConfigError:
    """The error of an output folder (``kind``: run, sweep) a command cannot use."""
    return ConfigError(
        f"this {kind} folder is damaged or incomplete: {why}; {remedy}", source=str(folder)
    )


MAX_SHOWN = 200
"""Characters of a user-given name or key quoted in a message (the rest is elided)."""


def printable(text: str, limit: int | None = MAX_SHOWN) -> str:
    """``text`` on one line: control characters escaped (``\\n``), cut to ``limit``
    characters with ``...`` (a user's 100k-character key must not flood the terminal)."""
    if not text.isprintable():
        text = "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)
    return text if limit is None or len(text) <= limit else text[: limit - 3] + "..."


def did_you_mean(name: str, choices: Iterable[str]) -> str:
    """Return ``" (did you mean 'x'?)"`` for the closest choice, or ``""`` if none is close.

    Case is ignored (``rk4`` -> ``RK4``), and a name that starts exactly one choice
    (``rbf`` -> ``rbf-adrc``) suggests it.
    """
    options = [str(c) for c in choices]
    folded = {c.casefold(): c for c in options}
    text = str(name).casefold()
    if text in folded:
        return f" (did you mean '{folded[text]}'?)"
    starts = [c for c in options if text and c.casefold().startswith(text)]
    if len(starts) == 1:
        return f" (did you mean '{starts[0]}'?)"
    close = difflib.get_close_matches(text, list(folded), n=1, cutoff=0.6)
    return f" (did you mean '{folded[close[0]]}'?)" if close else ""
