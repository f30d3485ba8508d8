"""SIGTERM (and SIGHUP) handled like Ctrl-C, so a killed run keeps its rows.

The simulation loop and the sweep already turn ``KeyboardInterrupt`` into a run with
status ``interrupted`` (rows kept, folder written) and a resumable sweep; raising it from
these signals gives ``kill PID``, a batch scheduler's time-out and a closed terminal the
same outcome as Ctrl-C.

Only the first signal raises: later ones are recorded and otherwise ignored, so the
cleanup the first one started (sealing a run folder, stopping a sweep's workers) is not cut
short, and a second signal never falls through to the default action (death by the signal
instead of exit status 130). Inside :func:`deferred` even the first one only records, and
is raised when the block ends (a file half written is never left by a signal).
"""

from __future__ import annotations

import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from types import FrameType

__all__ = [
    "HANDLED_SIGNALS",
    "TERMINATING_SIGNALS",
    "deferred",
    "received",
    "signal_text",
    "terminate_as_interrupt",
]

TERMINATING_SIGNALS = (signal.SIGTERM, signal.SIGHUP)
"""Signals turned into ``KeyboardInterrupt`` in the main thread (besides SIGINT)."""
HANDLED_SIGNALS = (signal.SIGINT, *TERMINATING_SIGNALS)
"""Every signal :func:`terminate_as_interrupt` handles."""

_received: list[int] = []
_deferring = [0]


def received() -> str | None:
    """The name of the first signal received in this :func:`terminate_as_interrupt` block
    (``"SIGTERM"``), or None."""
    return signal.Signals(_received[0]).name if _received else None


def signal_text(name: str | None) -> str:
    """A signal's name as a reason says it: ``SIGINT (Ctrl-C)``, ``SIGTERM``."""
    if name is None or name == "SIGINT":
        return "SIGINT (Ctrl-C)"
    return name


def _interrupt(signum: int, frame: FrameType | None) -> None:
    first = not _received
    _received.append(signum)
    if first and not _deferring[0]:
        raise KeyboardInterrupt(f"signal {signal.Signals(signum).name}")


@contextmanager
def deferred() -> Iterator[None]:
    """While the block runs a signal is only recorded; ``KeyboardInterrupt`` is raised
    when it ends if one came (and none was raised before)."""
    pending = bool(_received)
    _deferring[0] += 1
    try:
        yield
    finally:
        _deferring[0] -= 1
    if not pending and _received and not _deferring[0]:
        raise KeyboardInterrupt(f"signal {signal.Signals(_received[0]).name}")


@contextmanager
def terminate_as_interrupt() -> Iterator[None]:
    """While the block runs, SIGINT and :data:`TERMINATING_SIGNALS` raise
    ``KeyboardInterrupt`` in the main thread (the first one only, see the module
    docstring). Afterwards the previous handlers are restored, unless a signal came: then
    later ones are ignored until the process exits (workers are being joined, files
    closed). Off the main thread (where Python cannot install handlers) the
    block runs unchanged.

    After a signal the handlers left are ``SIG_IGN``, which the interpreter keeps while it
    shuts down (it puts back the default action of every other handler first, and a
    second signal then would kill the process instead of letting it exit with 130)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    _received.clear()
    _deferring[0] = 0
    previous = {s: signal.signal(s, _interrupt) for s in HANDLED_SIGNALS}
    try:
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, signal.SIG_IGN if _received else handler)
