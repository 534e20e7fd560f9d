"""Where the tasks of a big study run: on this machine's cores, or on a Dask cluster.

A sweep is split into chunks of design points, a verification into chunks of samples; each
chunk is a task, a plain function of picklable arguments that gives the same answer wherever
it runs (each Monte Carlo chunk carries its own seed). :meth:`Executor.map` runs the tasks and
yields their results in the order of the tasks, keeping at most one task per worker in flight,
so that memory stays bounded however many tasks there are.

``local``
    ``workers`` processes on this machine (default: every core); one worker runs in-process.
``dask``
    A Dask ``distributed`` cluster: the scheduler at ``address`` (``tcp://host:8786``), or a
    ``LocalCluster`` started for the run when none is given. Dask is an optional extra:
    ``pip install 'gfimu_design[dask]'``.
"""

from __future__ import annotations

import collections
import contextlib
import itertools
import os
import re
import signal
import threading
import time

from ..errors import ExecutorError, GfimuError, InputError

EXECUTORS = ("local", "dask")
CONNECT_TIMEOUT = "20s"  # to reach a scheduler given by address
CLUSTER_START_TIMEOUT = "120s"
"""How long a LocalCluster's workers may take to come up (Dask's own 30 s default is too short
for a loaded 2-core machine, where a worker process imports numpy, pandas and this package)."""
MAX_WORKERS = 64
"""The most workers one run may ask for (processes here, or LocalCluster workers)."""
SCHEDULER_ADDRESS = re.compile(r"^(tcp|tls)://[A-Za-z0-9_.\-\[\]:]+:\d{1,5}$")
PARENT_POLL_S = 0.5  # how often a worker looks whether its parent still runs


class Executor:
    """Runs tasks and yields their results in task order (see the module docstring)."""

    def map(self, func, items, window: int | None = None):
        """``func(item)`` of each item, in order, at most ``window`` tasks in flight (default:
        one per worker, so that memory grows with the workers, not with the tasks)."""
        raise NotImplementedError

    def describe(self) -> dict:
        """What ran the tasks, for a manifest: ``executor`` and ``workers`` (and the Dask
        ``scheduler``)."""
        raise NotImplementedError

    def close(self):
        """Release workers or the cluster connection."""

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class LocalExecutor(Executor):
    """``workers`` processes here (1: in this process)."""

    def __init__(self, workers: int | None = None):
        # imported here: it imports multiprocessing, which start-up does without
        from concurrent.futures import ProcessPoolExecutor

        self.workers = check_workers(workers) or os.cpu_count() or 1
        self._pool = ProcessPoolExecutor(self.workers, initializer=_worker_start,
                                         initargs=(os.getpid(),)) if self.workers > 1 else None

    def describe(self) -> dict:
        return {"executor": "local", "workers": self.workers}

    def map(self, func, items, window: int | None = None):
        if self._pool is None:
            yield from (func(item) for item in items)
            return
        from concurrent.futures.process import BrokenProcessPool

        try:
            yield from _windowed(self._pool.submit, lambda future: future.result(), func,
                                 items, window or self.workers)
        except BrokenProcessPool:
            raise GfimuError("a worker process ended abruptly (killed, or out of memory); "
                             "nothing was written") from None

    def close(self):
        """Cancel the tasks not started and let the workers finish the ones they run (at
        most a chunk each: killing a worker mid-task can leave its result pipe half-written
        and the pool's shutdown waiting on it forever)."""
        if self._pool is not None:
            self._pool.shutdown(cancel_futures=True)


def _worker_start(parent: int) -> None:
    """In each worker process: one BLAS thread (a worker is one core's work: OpenBLAS's own
    threads, one per core in every worker, spin-waited and took 28 % of a 2-worker joint
    sweep's wall time, benchmarks/run.py), leave Ctrl-C to the parent (which ends the
    workers), and exit by itself when the parent is gone (killed), instead of waiting
    forever for tasks."""
    from threadpoolctl import threadpool_limits

    threadpool_limits(1)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)  # not the parent's clean-up handler

    def watch():
        while os.getppid() == parent:
            time.sleep(PARENT_POLL_S)
        os._exit(1)

    threading.Thread(target=watch, daemon=True, name="gfimu-parent-watch").start()


class DaskExecutor(Executor):
    """A Dask distributed client: to ``address``, or to a LocalCluster of this machine."""

    def __init__(self, address: str | None = None, workers: int | None = None):
        try:
            from distributed import Client, LocalCluster
        except ImportError:
            raise InputError("executor", "dask installed (pip install 'gfimu_design[dask]')",
                             "dask") from None
        self._cluster = None
        if address is not None and workers is not None:
            raise InputError("workers", "no worker count with a scheduler address (a running "
                                        "cluster has its own workers)", workers)
        self._quiet = _quiet_here()
        try:
            self._connect(Client, LocalCluster, address, workers)
        except BaseException:
            self._quiet.close()
            raise

    def _connect(self, client_class, cluster_class, address, workers) -> None:
        """The client, to ``address`` or to a LocalCluster of ``workers`` started for it."""
        if address is None:
            cluster = _local_cluster(cluster_class, workers or os.cpu_count() or 1)
            self._cluster, address = cluster, cluster.scheduler_address
        try:
            self._client = client_class(address, timeout=CONNECT_TIMEOUT)
        except (OSError, ValueError, TypeError) as err:
            if self._cluster is not None:
                self._cluster.close()
            raise InputError("scheduler", "the address of a reachable Dask scheduler", address,
                             note=str(err)) from None

    def describe(self) -> dict:
        return {"executor": "dask", "scheduler": self._client.scheduler.address,
                "workers": sum(self._client.nthreads().values()),
                "cluster": "a LocalCluster of this run" if self._cluster else "given"}

    def map(self, func, items, window: int | None = None):
        submit = lambda function, item: self._client.submit(function, item, pure=False)  # noqa
        workers = sum(self._client.nthreads().values()) or 1
        yield from _windowed(submit, lambda future: future.result(), func, items,
                             window or workers)

    def close(self):
        try:
            self._client.close()
            if self._cluster is not None:
                self._cluster.close()
        finally:
            self._quiet.close()


QUIET_LOGGERS = ("distributed", "tornado", "asyncio")
"""The loggers held at critical in this process while a Dask client runs: Dask's own, and
those of the event loop it runs on. A Ctrl-C on a loaded machine can reach distributed's
``sync`` before its future is set; the callback that cancels it then fails (a NameError in
distributed 2026.11.0), and tornado logs that, traceback and all, as an application error."""


def _quiet_here() -> contextlib.ExitStack:
    """QUIET_LOGGERS of this process (the client's, and the LocalCluster's scheduler and
    nannies, which run here, and their event loop's) at critical only until the stack is
    closed, as the workers' are (QUIET_WORKERS)."""
    import logging

    stack = contextlib.ExitStack()
    known = list(logging.root.manager.loggerDict)
    for name in {*QUIET_LOGGERS, *(child for child in known  # Dask's config sets some children
                                   if child.startswith(tuple(f"{n}." for n in QUIET_LOGGERS)))}:
        logger = logging.getLogger(name)  # (tornado.application: error) a level of their own
        stack.callback(logger.setLevel, logger.level)
        logger.setLevel(logging.CRITICAL)
    return stack


QUIET_WORKERS = {"DASK_LOGGING__DISTRIBUTED": "critical", "PYTHONWARNINGS": "ignore"}
"""The environment the cluster's worker processes start with: Dask's own logging at critical
only (read when a worker imports distributed, before any setting could reach it), and no
library's warning printed (the CLI holds them in its own process too, cli.main). A task's
error reaches this process as its exception, and the run says it in one line; what a worker
logs as an error when its scheduler goes away (a Ctrl-C on a loaded machine: pages of
"Failed to communicate with scheduler during heartbeat") is no news to the user."""


@contextlib.contextmanager
def _quiet_workers():
    """SIGINT ignored and QUIET_WORKERS set while the cluster's worker processes are started:
    they inherit both (an ignored signal stays ignored across exec), so a Ctrl-C reaches this
    process alone, which ends the run with one line, and no worker prints a traceback or a
    warning about the tasks it drops."""
    saved = {name: os.environ.get(name) for name in QUIET_WORKERS}
    os.environ.update(QUIET_WORKERS)
    main = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN) if main else None
    try:
        yield
    finally:
        if main:
            signal.signal(signal.SIGINT, previous)
        for name, value in saved.items():
            if value is None:
                os.environ.pop(name, None)
            else:
                os.environ[name] = value


def _local_cluster(cluster_class, workers: int):
    """A LocalCluster of ``workers`` single-threaded processes, given CLUSTER_START_TIMEOUT to
    come up; ExecutorError (exit status 7) with Dask's reason where it does not."""
    import dask

    settings = {"distributed.comm.timeouts.connect": CLUSTER_START_TIMEOUT,
                "distributed.deploy.lost-worker-timeout": CLUSTER_START_TIMEOUT,
                "distributed.scheduler.http.routes": []}  # no page served at all
    try:
        with dask.config.set(settings), _quiet_workers():
            # no dashboard, and the scheduler's HTTP server (Dask starts one whatever
            # dashboard says, on 8787 by default) on a free port of the loopback
            return cluster_class(n_workers=workers, threads_per_worker=1, processes=True,
                                 dashboard_address=None, death_timeout=CLUSTER_START_TIMEOUT,
                                 scheduler_kwargs={"dashboard": False,
                                                   "dashboard_address": "127.0.0.1:0"})
    except (RuntimeError, TimeoutError, OSError) as err:
        cause = err.__cause__ or err
        raise ExecutorError(f"the Dask LocalCluster of {workers} workers could not start "
                            f"({err}{f': {cause}' if cause is not err else ''}); try again, "
                            "or use --executor local") from None


def _windowed(submit, result, func, items, window: int):
    """Submit ``func(item)`` for each item, at most ``window`` ahead; yield results in order.
    The next task is submitted before a result is handed on, so that no worker waits while
    the caller uses it (writes it, say)."""
    items = iter(items)
    pending = collections.deque(submit(func, item) for item in itertools.islice(items, window))
    while pending:
        done = result(pending.popleft())
        pending.extend(submit(func, item) for item in itertools.islice(items, 1))
        yield done


def check_workers(workers):
    """``workers`` if it is None or a whole number from 1 to MAX_WORKERS, else InputError."""
    if workers is None:
        return None
    if not isinstance(workers, int) or isinstance(workers, bool) or \
            not 1 <= workers <= MAX_WORKERS:
        raise InputError("workers", f"a whole number from 1 to {MAX_WORKERS}", workers)
    return workers


def check_scheduler(address):
    """``address`` if it is None or of the form ``tcp://HOST:PORT``, else InputError."""
    if address is not None and not (isinstance(address, str)
                                    and SCHEDULER_ADDRESS.match(address)):
        raise InputError("scheduler", "a scheduler address such as tcp://HOST:8786", address)
    return address


def executor(name: str = "local", address: str | None = None,
             workers: int | None = None) -> Executor:
    """An executor by name: ``local`` (default) or ``dask``."""
    check_workers(workers)
    check_scheduler(address)
    if name == "local":
        if address is not None:
            raise InputError("scheduler", "no scheduler address for the local executor",
                             address)
        return LocalExecutor(workers)
    if name == "dask":
        return DaskExecutor(address, workers)
    raise InputError("executor", f"one of {', '.join(EXECUTORS)}", name)
