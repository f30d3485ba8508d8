"""The error hierarchy. User mistakes are :class:`ConfigError` (exit status 2, no traceback).

Every message is one paragraph naming the file, the key path, the bad value and what was
expected, with a "did you mean" where a name looks like a typo.
"""

from __future__ import annotations

from controllers.schema import did_you_mean, located, printable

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
        super().__init__(located(message, source, key))


class NotScorableError(QuadsimError):
    """A run too short to score: fewer than two telemetry rows (it failed in its first
    control period). Its outputs record the message instead of the metrics, and the run's
    own status (not ok) sets the exit status."""


def damaged_folder(kind: str, folder: object, why: str, remedy: str) -> ConfigError:
    """The error of an output folder (``kind``: run, sweep) a command cannot use."""
    return ConfigError(
        f"this {kind} folder is damaged or incomplete: {why}; {remedy}", source=str(folder)
    )
