"""Where the members run: in this process, a local process pool, or dask.distributed."""

from __future__ import annotations

import contextlib
import functools
import multiprocessing
import os
import signal
import sys
import threading
from collections.abc import Callable, Iterator
from concurrent.futures import ProcessPoolExecutor, as_completed

from clawlike.api import configure
from clawlike.errors import ClawlikeInputError
from clawlike.studies.sweep.members import lost_record, run_member
from clawlike.studies.sweep.plan import SweepPlan

__all__ = ["CHUNK_SECONDS", "DASK_HINT", "MAX_CHUNK", "dask", "executor", "guided_chunks",
           "largest_chunk", "run_chunk"]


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


#: Largest number of members a pool worker runs per task (see :func:`guided_chunks`).
MAX_CHUNK = 8

#: Run time [s] a task may hold at most, judged by the first member's: the members a
#: task has finished reach the parent (and the member files) only with the whole task.
CHUNK_SECONDS = 0.05


def guided_chunks(count: int, workers: int, largest: int = MAX_CHUNK) -> list[int]:
    """Sizes of the consecutive tasks ``count`` members are cut into for ``workers`` workers.

    Guided scheduling: each task takes a third of a worker's share of what is left
    (at most ``largest`` members, at least one), so the first tasks are large and
    the last ones single members. A task's members cross the process boundary
    together, which spares each member a round trip of the pool's queues (about
    0.3-0.6 ms a member of about 8 ms in the 200-member sweep of issue #11), and
    the single members at the end keep the workers finishing together.

    Examples
    --------
    >>> guided_chunks(20, 2)
    [3, 2, 2, 2, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1]
    >>> sum(guided_chunks(199, 2)), max(guided_chunks(199, 2)), guided_chunks(199, 2)[-4:]
    (199, 8, [1, 1, 1, 1])
    """
    sizes = []
    while count > 0:
        size = max(1, min(largest, count // (3 * workers)))
        sizes.append(size)
        count -= size
    return sizes


def largest_chunk(first: dict) -> int:
    """How many members a task may hold, from the first member's record.

    As many as run in :data:`CHUNK_SECONDS` by the first member's run time (its
    ``wall_time_s``, without the compile or cache load), at most :data:`MAX_CHUNK`;
    one when that is unknown (a failed first member). An interrupted sweep then
    loses at most about that much finished work a worker, and the progress bar
    moves at least as often.

    >>> largest_chunk({"summary": {"wall_time_s": 0.008}}), largest_chunk({"summary": {}})
    (6, 1)
    """
    seconds = first.get("summary", {}).get("wall_time_s")
    if not seconds or not seconds > 0.0:
        return 1
    return max(1, min(MAX_CHUNK, int(CHUNK_SECONDS / seconds)))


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
    """Run the first member here, then the others in a pool forked from this process.

    The first member loads (or compiles) every kernel the members use, so workers
    forked afterwards inherit them and none pays the cache load (0.3-0.5 s) itself.
    The others go to the workers in tasks of :func:`guided_chunks` sizes (at most
    :func:`largest_chunk` members), in ``tasks``' order.
    """
    first, rest = tasks[0], tasks[1:]
    record = job(first[1])
    yield first[0], record
    with _process_pool(workers, (problem, first[1])) as pool:
        futures, start = {}, 0
        for size in guided_chunks(len(rest), workers, largest_chunk(record)):
            chunk = rest[start:start + size]
            start += size
            futures[pool.submit(run_chunk, job, [values for _, values in chunk])] = chunk
        for future in as_completed(futures):
            chunk = futures[future]
            try:
                records = future.result()
            except Exception as exc:  # noqa: BLE001 -- BrokenProcessPool and the like
                records = [lost_record(values, exc) for _, values in chunk]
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
    """Likely longest members first (fewer idle workers at the end).

    The cost is not known before a run; the order is by cells (more cells,
    longer run), then last member first: sweeps usually list values ascending,
    and larger values (taller columns, longer channels) usually run longer.
    """
    def cells(values: dict) -> int:
        try:
            problem, settings = configure(plan.problem, values)
            return problem.grid(settings.nx, settings.dx).num_cells
        except Exception:  # noqa: BLE001 -- the member will report it
            return 0

    return sorted(tasks, key=lambda task: (-cells(task[1]), -task[0]))


def executor(
    plan: SweepPlan, tasks: list[tuple[int, dict]], workers: int, scheduler: str | None
) -> Iterator[tuple[int, dict]]:
    job = functools.partial(run_member, plan.problem, fields=plan.fields)  # picklable
    if scheduler:
        return _run_dask(job, _cost_order(plan, tasks), workers, scheduler)
    if workers == 1 or len(tasks) <= 1:
        return _run_serial(job, tasks)
    return _run_pool(job, _cost_order(plan, tasks), min(workers, len(tasks)), plan.problem)
