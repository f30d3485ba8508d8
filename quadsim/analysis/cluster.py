"""Dask backend of ``quadsim sweep --scheduler``: run the cases on a Dask cluster.

Only the executor changes: :func:`dask_executor` yields a :class:`concurrent.futures.Executor`
(Dask's ``Client.get_executor``) that :mod:`quadsim.analysis.sweep` submits its cases to exactly as
to its local process pool; the client writes every row as its future completes, so case
generation, ``cases.jsonl``, ``results.csv`` and ``summary.json`` are the local run's.

Scheduler spellings (``--scheduler``):

``tcp://HOST:PORT`` (or any Dask address, ``tls://…``, ``ws://…``)
    Connect to a running scheduler (``dask scheduler``, dask-jobqueue, …). Its workers must
    have the same version of ``quadsim[cluster]`` installed (``docs/cluster.md``).
``local:N``
    Start a :class:`distributed.LocalCluster` of ``N`` worker processes with one thread
    each on this machine, and close it when the sweep ends.

``distributed`` is imported only here, lazily: without the ``quadsim[cluster]`` extra a
``--scheduler`` is a :class:`~quadsim.errors.ConfigError`, never an ImportError.
"""

from __future__ import annotations

import sys
from collections.abc import Iterator
from concurrent.futures import Executor
from contextlib import ExitStack, contextmanager
from types import ModuleType

from quadsim.errors import ConfigError

__all__ = [
    "CONNECT_TIMEOUT",
    "LOCAL_PREFIX",
    "check_scheduler",
    "dask_executor",
    "lost_worker_errors",
]

LOCAL_PREFIX = "local:"
"""``local:N`` starts a local cluster of N worker processes."""

CONNECT_TIMEOUT = 10.0
"""s to wait for the scheduler to answer before giving up."""

_EXPECTED = (
    "expected the address of a running Dask scheduler, e.g. tcp://HOST:8786, "
    f"or {LOCAL_PREFIX}N to start N local worker processes"
)


def _distributed() -> ModuleType:
    try:
        import distributed
    except ImportError:
        raise ConfigError(
            "running a sweep on a Dask cluster needs the 'distributed' package, which is not "
            "installed: install quadsim[cluster] (pip install 'quadsim[cluster]')",
            source="--scheduler",
        ) from None
    return distributed


def lost_worker_errors() -> tuple[type[BaseException], ...]:
    """The exceptions by which Dask reports a case whose worker died (``KilledWorker``:
    killed for memory, crashed); none while ``distributed`` is not loaded (no Dask executor
    can be running then)."""
    distributed = sys.modules.get("distributed")
    return () if distributed is None else (distributed.KilledWorker,)


def check_scheduler(scheduler: str) -> int | None:
    """Validate a ``--scheduler`` value without connecting; return N of ``local:N``, or
    ``None`` for an address. Raises ConfigError for a bad spelling, an unknown address
    scheme or a missing ``distributed``."""
    if "://" in scheduler:
        scheme, _, location = scheduler.partition("://")
        comm = _distributed().comm
        try:
            comm.registry.get_backend(scheme)
            comm.addressing.parse_host_port(location)
        except ValueError as exc:
            raise ConfigError(
                f"got {scheduler!r} ({exc}), {_EXPECTED}", source="--scheduler"
            ) from None
        return None
    if scheduler.startswith(LOCAL_PREFIX):
        count = scheduler.removeprefix(LOCAL_PREFIX)
        if count.isdigit() and int(count) >= 1:
            _distributed()
            return int(count)
    raise ConfigError(f"got {scheduler!r}, {_EXPECTED}", source="--scheduler")


@contextmanager
def dask_executor(scheduler: str, *, timeout: float = CONNECT_TIMEOUT) -> Iterator[Executor]:
    """Connect to (or start) a Dask cluster and yield an executor on it.

    Parameters
    ----------
    scheduler:
        ``tcp://HOST:PORT`` of a running scheduler, or ``local:N`` (module docstring).
    timeout:
        Seconds to wait for the scheduler; an unreachable one is a ConfigError.

    On exit (also on Ctrl-C) the client is closed, which cancels the cases not finished,
    and a cluster started here is shut down with its worker processes.
    """
    count = check_scheduler(scheduler)
    distributed = _distributed()
    with ExitStack() as stack:
        try:
            if count is None:
                target = scheduler
            else:
                target = stack.enter_context(
                    distributed.LocalCluster(
                        n_workers=count,
                        threads_per_worker=1,
                        processes=True,
                        dashboard_address=None,
                    )
                )
            client = stack.enter_context(
                distributed.Client(target, timeout=timeout, set_as_default=False)
            )
        except (OSError, TimeoutError) as exc:
            reason = " ".join(f"{type(exc).__name__}: {exc}".split())
            raise ConfigError(
                f"cannot reach a Dask scheduler at {scheduler!r} within {timeout:g} s "
                f"({reason}); {_EXPECTED}",
                source="--scheduler",
            ) from None
        yield client.get_executor(pure=False)
