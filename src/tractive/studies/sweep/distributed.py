"""Run a sweep's chunks on a Dask cluster (``dask.distributed``, the optional extra).

Each chunk is :func:`tractive.studies.sweep.grid.evaluate_chunk` — a pure function of the validated
base vehicle, the grid, one cycle and the chunk's bounds — so a worker computes exactly what the
local process would: the results are identical, bit for bit, to a single-process sweep (the same
compiled engine on the same inputs; Dask only moves them).

:func:`iter_chunks` hands the chunks back in table order while a bounded number are in flight, so
a streamed sweep (:func:`tractive.studies.sweep.run.stream_sweep`) writes them as they arrive in
bounded memory; :func:`run_chunks` gathers them all.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Iterator, Sequence
from typing import Any

import numpy as np

from ...cycles import DriveCycle
from ...errors import InputError
from ...vehicle.params import Vehicle
from .grid import evaluate_chunk

__all__ = ["check_scheduler_address", "connect", "iter_chunks", "run_chunks"]

#: Chunks in flight per worker thread of the cluster (at least 4 in all).
_IN_FLIGHT_PER_THREAD = 2

#: A scheduler address as Dask reads it: [SCHEME://]HOST:PORT, the host a name, an IPv4 address
#: or an IPv6 one in brackets (``inproc://`` addresses, of a cluster in this process, pass as is).
_ADDRESS = re.compile(r"(?:(?:tcp|tls|ws|wss|ucx)://)?(?P<host>\[[0-9A-Fa-f:.%\w]+\]|[\w.-]+)"
                      r":(?P<port>\d{1,5})")


def check_scheduler_address(address: object) -> str:
    """*address* if it has the form of a Dask scheduler's address, ``[SCHEME://]HOST:PORT`` (scheme
    tcp, tls, ws, wss or ucx; port 1 to 65535), else an :class:`InputError` naming
    ``--scheduler``. Checked before any work; whether a scheduler answers there is known only
    when the sweep connects to it."""
    text = address if isinstance(address, str) else ""
    if text.startswith("inproc://") and len(text) > len("inproc://"):
        return text
    match = _ADDRESS.fullmatch(text.strip())
    if match is None or not 1 <= int(match["port"]) <= 65535:
        raise InputError(f"--scheduler {address!r}: expected the address of a Dask scheduler, "
                         "[tcp://]HOST:PORT with a port from 1 to 65535, e.g. "
                         "tcp://127.0.0.1:8786")
    return text.strip()


def connect(address: str):
    """A ``dask.distributed.Client`` of the scheduler at *address* (checked first, see
    :func:`check_scheduler_address`), or an :class:`InputError` naming ``--scheduler``: the extra
    not installed, or no scheduler answering within 10 s."""
    address = check_scheduler_address(address)
    try:
        from dask.distributed import Client
    except ImportError:
        raise InputError(
            f"--scheduler {address}: dask.distributed is not installed; expected the extra: "
            "pip install 'tractive[distributed]' (or pip install 'dask[distributed]')"
        ) from None
    try:
        return Client(address, timeout="10s")
    except (OSError, TimeoutError) as exc:
        raise InputError(
            f"--scheduler {address}: cannot connect ({type(exc).__name__}: {exc}); expected the "
            "address of a running Dask scheduler, e.g. tcp://127.0.0.1:8786"
        ) from None


def run_chunks(
    address: str,
    structure: Vehicle,
    grid: Any,
    cycles: Sequence[DriveCycle],
    bounds: Sequence[tuple[int, int]],
    *,
    progress: Callable[[int, int], None] | None = None,
) -> dict[tuple[int, int], np.ndarray]:
    """Evaluate every (cycle, chunk) on the cluster at *address*; gather the summary blocks.

    Parameters
    ----------
    address : str
        The scheduler's address (``tcp://host:8786``).
    structure, grid, cycles, bounds
        As for :func:`tractive.studies.sweep.grid.evaluate_chunk`; *bounds* are (start, stop) grid
    indices. progress : callable, optional
        ``progress(done, total)`` in vehicle-cycles as chunks complete.

    Returns
    -------
    dict
        ``{(cycle index, chunk start): ndarray (n, N_SUMMARY)}``.
    """
    from dask.distributed import as_completed

    total = grid.size * len(cycles)
    with connect(address) as client:
        shared_structure, shared_grid = client.scatter([structure, grid], broadcast=True)
        futures = {}
        for ci, cyc in enumerate(cycles):
            shared_cycle = client.scatter(cyc, broadcast=True)
            for start, stop in bounds:
                fut = client.submit(evaluate_chunk, shared_structure, shared_grid, shared_cycle,
                                    start, stop, pure=False)
                futures[fut] = (ci, start, stop - start)
        out: dict[tuple[int, int], np.ndarray] = {}
        done = 0
        for fut in as_completed(futures):
            ci, start, count = futures[fut]
            out[ci, start] = fut.result()
            done += count
            if progress is not None:
                progress(done, total)
    return out


def iter_chunks(
    address: str,
    structure: Vehicle,
    grid: Any,
    cycles: Sequence[DriveCycle],
    bounds: Sequence[tuple[int, int]],
    *,
    in_flight: int | None = None,
) -> Iterator[tuple[int, int, int, np.ndarray]]:
    """Evaluate every (cycle, chunk) on the cluster at *address*, yielding them in order.

    Parameters
    ----------
    address, structure, grid, cycles, bounds
        As for :func:`run_chunks`.
    in_flight : int, optional
        Chunks submitted ahead of the one awaited (default: two per worker thread, at least 4):
        what the client holds at most.

    Yields
    ------
    (cycle index, start, stop, ndarray (stop − start, len(SUMMARY_KEYS) − 1))
        Cycle outermost, chunks in grid order: the order of the table.
    """
    from collections import deque

    with connect(address) as client:
        window = in_flight or max(4, _IN_FLIGHT_PER_THREAD * sum(client.nthreads().values()))
        shared_structure, shared_grid = client.scatter([structure, grid], broadcast=True)
        shared_cycles = [client.scatter(cyc, broadcast=True) for cyc in cycles]
        todo = ((ci, start, stop) for ci in range(len(cycles)) for start, stop in bounds)
        pending: deque = deque()

        def submit_next() -> None:
            for ci, start, stop in todo:
                pending.append((ci, start, stop, client.submit(
                    evaluate_chunk, shared_structure, shared_grid, shared_cycles[ci], start, stop,
                    pure=False)))
                return

        for _ in range(window):
            submit_next()
        while pending:
            ci, start, stop, fut = pending.popleft()
            submit_next()
            yield ci, start, stop, fut.result()
