"""
Where a campaign's trials run: a local process pool or a Dask distributed cluster.

Both are a :class:`concurrent.futures.Executor` (Dask's through ``Client.get_executor``), so
the campaign code is one: users of dask-jobqueue start a ``SLURMCluster`` or ``PBSCluster``,
and pass its scheduler address. Workers of a cluster need this workspace installed (the
same packages the local run imports); each trial is one task, so results do not depend on
which worker runs what.
"""

from __future__ import annotations

from collections.abc import Iterator
from concurrent.futures import Executor, ProcessPoolExecutor
from contextlib import contextmanager

from larc_common.errors import UserError

CONNECT_TIMEOUT_S = 10.0
"""How long to try to reach a Dask scheduler [s] (one answers in milliseconds)."""


class ExecutorError(UserError, RuntimeError):
    """The chosen executor cannot run the campaign; the message says why and what to do."""


@contextmanager
def campaign_executor(workers: int, scheduler: str | None = None
                      ) -> Iterator[tuple[Executor, str]]:
    """
    Yield an executor and a line describing it; shut it down on exit.

    ``scheduler`` (``tcp://host:8786``) selects a Dask cluster and ignores ``workers``;
    None, a pool of ``workers`` local processes.

    Raises
    ------
    ExecutorError
        If ``workers`` < 1, Dask is not installed, or the scheduler cannot be reached.

    """
    if scheduler is None:
        if workers < 1:
            raise ExecutorError(f'--workers must be at least 1, got {workers}')
        with ProcessPoolExecutor(max_workers=workers) as pool:
            yield pool, f'a local pool of {workers} worker processes'
        return
    try:
        from distributed import Client
    except ImportError as exc:
        raise ExecutorError('--scheduler needs Dask distributed, which is not installed: '
                            "pip install 'distributed==2026.11.0' (scripts/setup.sh does)") \
            from exc
    try:
        client = Client(scheduler, timeout=CONNECT_TIMEOUT_S)  # type: ignore[no-untyped-call]
    except (OSError, TimeoutError, ValueError) as exc:
        raise ExecutorError(f'cannot reach the Dask scheduler at {scheduler} ({exc}); start '
                            'one (dask scheduler) or check the address') from exc
    try:
        count = len(client.scheduler_info().get('workers', {}))
        executor: Executor = client.get_executor(pure=False)  # type: ignore[no-untyped-call]
        yield executor, f'the Dask cluster at {scheduler} ({count} workers)'
    finally:
        client.close()  # type: ignore[no-untyped-call]
