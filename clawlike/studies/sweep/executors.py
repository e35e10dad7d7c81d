"""Where the members run: in this process, a local process pool, or dask.distributed."""

from __future__ import annotations

import collections
import contextlib
import functools
import multiprocessing
import os
import signal
import statistics
import sys
import threading
from collections.abc import Callable, Iterator
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

from clawlike.api import configure
from clawlike.errors import ClawlikeInputError
from clawlike.studies.sweep.members import lost_record, run_member
from clawlike.studies.sweep.plan import SweepPlan

__all__ = ["CHUNK_SECONDS", "DASK_HINT", "MAX_CHUNK", "QUEUED_PER_WORKER", "chunk_size", "dask",
           "executor", "run_chunk"]


DASK_HINT = 'the dask scheduler needs dask.distributed: pip install "clawlike[dask]"'


def _init_worker(problem: str | None = None, values: dict | None = None) -> None:
    """Pool workers leave Ctrl-C to the parent, which stops them; a spawned worker
    (nothing inherited) loads the members' kernels once, here, not in its first member."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    if problem is not None:
        with contextlib.suppress(Exception):  # a failure is the member's to report
            run_member(problem, values or {})


def _pool_context():
    """fork where it is safe (POSIX, no other thread yet) so workers inherit loaded kernels."""
    methods = multiprocessing.get_all_start_methods()
    if "fork" in methods and sys.platform != "darwin" and threading.active_count() == 1:
        return multiprocessing.get_context("fork")
    return multiprocessing.get_context("spawn")


def _run_serial(job: Callable, tasks: list[tuple[int, dict]]) -> Iterator[tuple[int, dict]]:
    for flat, values in tasks:
        yield flat, job(values)


@contextlib.contextmanager
def _process_pool(workers: int, spawn_warm_up: tuple[str, dict]):
    context = _pool_context()
    initargs = () if context.get_start_method() == "fork" else spawn_warm_up
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=context,
                               initializer=_init_worker, initargs=initargs)
    try:
        yield pool
    except BaseException:
        _stop_pool(pool)
        raise
    else:
        pool.shutdown(wait=True)


def _stop_pool(pool: ProcessPoolExecutor) -> None:
    """Cancel what is queued and end the running workers (interrupt or error)."""
    processes = list(getattr(pool, "_processes", {}).values())  # no public handle before 3.14
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        with contextlib.suppress(Exception):
            process.terminate()


#: Largest number of members a pool worker runs per task (see :func:`chunk_size`).
MAX_CHUNK = 8

#: Run time [s] a task may hold at most: the members a task has finished reach the
#: parent (and the member files) only with the whole task.
CHUNK_SECONDS = 0.05

#: Tasks kept queued per worker, so that no worker waits for the parent between tasks.
QUEUED_PER_WORKER = 2


def chunk_size(remaining: int, workers: int, member_seconds: float | None) -> int:
    """How many of the ``remaining`` members the next pool task takes.

    Guided scheduling: a third of a worker's share of what is left, so that the last
    tasks are single members and the workers finish together; at most as many as run
    in :data:`CHUNK_SECONDS` at ``member_seconds`` each (a typical member's run time,
    None while unknown: one member), and at most :data:`MAX_CHUNK`. A task's members
    cross the process boundary together, which spares each a round trip of the pool's
    queues (about 0.3-0.6 ms a member of about 8 ms in the 200-member sweep of issue
    #11); the bound keeps what an interrupted sweep loses to about 50 ms a worker.

    Examples
    --------
    >>> chunk_size(199, 2, 0.008), chunk_size(199, 2, None), chunk_size(5, 2, 0.008)
    (6, 1, 1)
    >>> chunk_size(199, 2, 1e-4), chunk_size(30, 2, 1e-4), chunk_size(199, 2, 2.0)
    (8, 5, 1)
    """
    if member_seconds is None or not member_seconds > 0.0:
        largest = 1
    else:
        largest = max(1, min(MAX_CHUNK, int(CHUNK_SECONDS / member_seconds)))
    return max(1, min(largest, remaining // (3 * workers)))


def run_chunk(job: Callable, chunk: list[dict]) -> list[dict]:
    """The records of ``job`` run on each of ``chunk``'s member values, in order.

    An exception that escapes a member (``job`` records those of the run itself) is
    that member's, as a lost record: the chunk's other members keep their records.
    """
    records = []
    for values in chunk:
        try:
            records.append(job(values))
        except Exception as exc:  # noqa: BLE001 -- e.g. MemoryError while building the record
            records.append(lost_record(values, exc))
    return records


def _run_pool(
    job: Callable,
    tasks: list[tuple[int, dict]],
    workers: int,
    problem: str,
) -> Iterator[tuple[int, dict]]:
    """Run one member here, then the others in a pool forked from this process.

    That member loads (or compiles) every kernel the members use, so workers forked
    afterwards inherit them and none pays the cache load (0.3-0.5 s) itself. It is
    the last of ``tasks`` (by :func:`_cost_order`, likely the cheapest member that
    builds: the workers wait for it). The others go to the workers in ``tasks``'
    order, in tasks of :func:`chunk_size` members, sized by the median run time of
    the members the workers have returned; a few tasks are kept queued per worker.
    """
    first, rest = tasks[-1], tasks[:-1]
    yield first[0], job(first[1])
    pending = collections.deque(rest)
    seconds: list[float] = []
    with _process_pool(workers, (problem, first[1])) as pool:
        queued: dict = {}

        def submit() -> None:
            size = chunk_size(len(pending), workers,
                              statistics.median(seconds) if seconds else None)
            chunk = [pending.popleft() for _ in range(min(size, len(pending)))]
            queued[pool.submit(run_chunk, job, [values for _, values in chunk])] = chunk

        while pending and len(queued) < QUEUED_PER_WORKER * workers:
            submit()
        while queued:
            finished, _ = wait(queued, return_when=FIRST_COMPLETED)
            for future in finished:
                chunk = queued.pop(future)
                try:
                    records = future.result()
                except Exception as exc:  # noqa: BLE001 -- BrokenProcessPool and the like
                    records = [lost_record(values, exc) for _, values in chunk]
                seconds += [r["summary"]["wall_time_s"] for r in records
                            if isinstance(r.get("summary", {}).get("wall_time_s"), float)]
                if pending:
                    submit()
                for (flat, _), record in zip(chunk, records, strict=True):
                    yield flat, record


def dask():
    try:
        from dask import distributed
    except ImportError:
        raise ClawlikeInputError(DASK_HINT) from None
    return distributed


@contextlib.contextmanager
def _dask_client(scheduler: str, workers: int):
    distributed = dask()
    import logging

    cluster = None
    try:
        if scheduler == "local":
            cluster = distributed.LocalCluster(
                n_workers=workers,
                threads_per_worker=1,
                processes=True,
                dashboard_address=":0",
                silence_logs=logging.ERROR,
            )
            client = distributed.Client(cluster)
        else:
            client = distributed.Client(scheduler, timeout="10s")
    except (OSError, TimeoutError, ValueError) as exc:
        raise ClawlikeInputError(f"cannot reach the dask scheduler {scheduler!r}: {exc}") from None
    try:
        yield distributed, client
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def _run_dask(
    job: Callable,
    tasks: list[tuple[int, dict]],
    workers: int,
    scheduler: str,
) -> Iterator[tuple[int, dict]]:
    with _dask_client(scheduler, workers) as (distributed, client):
        token = os.urandom(4).hex()
        futures = {}
        for rank, (flat, values) in enumerate(tasks):
            future = client.submit(
                job,
                values,
                pure=False,
                key=f"clawlike-member-{token}-{flat}",
                priority=len(tasks) - rank,
            )
            futures[future] = (flat, values)
        try:
            for future in distributed.as_completed(list(futures)):
                flat, values = futures[future]
                try:
                    yield flat, future.result()
                except Exception as exc:  # noqa: BLE001 -- KilledWorker and the like
                    yield flat, lost_record(values, exc)
        except BaseException:
            client.cancel(list(futures))
            raise


def _cost_order(plan: SweepPlan, tasks: list[tuple[int, dict]]) -> list[tuple[int, dict]]:
    """Members that cannot be built first (they fail at once, and report early), then
    likely longest members first (fewer idle workers at the end): the last is the
    cheapest member that builds, the one :func:`_run_pool` runs before the fork.

    The cost is not known before a run; the order is by cells (more cells,
    longer run), then last member first: sweeps usually list values ascending,
    and larger values (taller columns, longer channels) usually run longer.
    """
    def cost(task: tuple[int, dict]) -> tuple[int, int, int]:
        try:
            problem, settings = configure(plan.problem, task[1])
            cells = problem.grid(settings.nx, settings.dx).num_cells
        except Exception:  # noqa: BLE001 -- the member will report it
            return (0, 0, -task[0])
        return (1, -cells, -task[0])

    return sorted(tasks, key=cost)


def executor(
    plan: SweepPlan, tasks: list[tuple[int, dict]], workers: int, scheduler: str | None
) -> Iterator[tuple[int, dict]]:
    job = functools.partial(run_member, plan.problem, fields=plan.fields)  # picklable
    if scheduler:
        return _run_dask(job, _cost_order(plan, tasks), workers, scheduler)
    if workers == 1 or len(tasks) <= 1:
        return _run_serial(job, tasks)
    return _run_pool(job, _cost_order(plan, tasks), min(workers, len(tasks)), plan.problem)
