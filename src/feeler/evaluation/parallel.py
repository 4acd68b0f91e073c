"""Where repeats and sweeps run: joblib locally, or a Dask distributed cluster.

>>> with compute_backend():          # local processes through joblib
...     pass
>>> # with compute_backend(dask="tcp://127.0.0.1:8786"): ...   # an existing cluster
>>> # with compute_backend(dask_local=2): ...                  # a LocalCluster on 127.0.0.1
"""

from __future__ import annotations

import contextlib
import logging
from collections.abc import Callable, Iterable, Iterator, Sequence
from typing import Any

import joblib

from feeler.errors import ParameterError

__all__ = ["compute_backend", "run_tasks"]

logger = logging.getLogger(__name__)


@contextlib.contextmanager
def compute_backend(
    *, dask: str | None = None, dask_local: int | None = None, n_jobs: int | None = None
) -> Iterator[dict[str, Any]]:
    """Run the joblib work inside the block on local processes or on Dask.

    Parameters
    ----------
    dask : str, optional
        Address of a running Dask scheduler (``tcp://host:port``).
    dask_local : int, optional
        Start a ``LocalCluster`` with this many single-threaded workers bound to 127.0.0.1.
    n_jobs : int, optional
        Local joblib workers when Dask is not used (default: all cores).

    Yields
    ------
    dict
        ``{"backend": "loky" | "dask", "address": ...}`` describing where work runs.
    """
    if dask is not None and dask_local is not None:
        raise ParameterError(
            "give either dask (an address) or dask_local (a worker count), not both"
        )
    if dask is None and dask_local is None:
        with joblib.parallel_config(n_jobs=-1 if n_jobs is None else n_jobs):
            yield {"backend": "loky", "address": None}
        return
    from distributed import Client, LocalCluster

    cluster = None
    if dask_local is not None:
        if int(dask_local) < 1:
            raise ParameterError(f"dask_local must be >= 1 worker, got {dask_local}")
        cluster = LocalCluster(
            n_workers=int(dask_local),
            threads_per_worker=1,
            host="127.0.0.1",
            dashboard_address=None,
            processes=True,
        )
        address = cluster.scheduler_address
    else:
        address = dask
    try:
        with Client(address, timeout="30s") as client:
            logger.info("running on Dask at %s", client.scheduler.address)
            with joblib.parallel_config(backend="dask"):
                yield {"backend": "dask", "address": address}
    finally:
        if cluster is not None:
            cluster.close()


def run_tasks(
    fn: Callable[..., Any],
    tasks: Sequence[tuple] | Iterable[tuple],
    *,
    progress: Callable[[int], None] | None = None,
) -> list[Any]:
    """Run ``fn(*task)`` for every task with the joblib backend in force, results in order.

    ``progress(1)`` is called as each result arrives (for a progress bar in the CLI).
    """
    out = []
    results = joblib.Parallel(return_as="generator")(joblib.delayed(fn)(*t) for t in tasks)
    for r in results:
        out.append(r)
        if progress is not None:
            progress(1)
    return out
