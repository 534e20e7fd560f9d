"""Executors: the same study on both local cores, or on a Dask LocalCluster, gives results
identical to the in-process run (chunks seeded by their place, order kept)."""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from gfimu_design.cli import main
from gfimu_design.derivation.sweep import sweep_grid
from gfimu_design.errors import EXIT_EXECUTOR_FAILED, ExecutorError, GfimuError, InputError
from gfimu_design.execution import executors
from gfimu_design.execution.executors import LocalExecutor, executor
from gfimu_design.io import design_input
from gfimu_design.simulation.verification import verify_point

GRID = {"lever_arm": "5 mm:200 mm:30:log", "omega_min": "1 rev/s:5 rev/s:7", "bound": "paper",
        "rate_error": "0.5 deg/s:2 deg/s:3"}
VERIFY = dict(bounds=("paper", "tight"), units=40, states=200, adversarial=4000, seed=11)


def _serial_results():
    grid = design_input.grid(GRID, axes_allowed=True)
    return (sweep_grid(grid, chunk=120), verify_point(design_input.designs({}), **VERIFY), grid)


def test_chunked_sweep_equals_the_whole():
    table, _, grid = _serial_results()
    pd.testing.assert_frame_equal(table, sweep_grid(grid.designs()))


@pytest.mark.slow
def test_local_processes_give_identical_results():
    table, proof, grid = _serial_results()
    with LocalExecutor(2) as local:
        pd.testing.assert_frame_equal(sweep_grid(grid, chunk=120, executor=local), table)
        pd.testing.assert_frame_equal(
            verify_point(design_input.designs({}), executor=local, **VERIFY), proof)


def _dask_cluster(workers: int):
    """A Dask LocalCluster executor, or the test skipped with Dask's reason where this machine
    cannot start one (ExecutorError: a healthy refusal, tested below)."""
    pytest.importorskip("distributed")
    try:
        return executor("dask", workers=workers)
    except ExecutorError as err:
        pytest.skip(f"no Dask LocalCluster could start here: {err}")


@pytest.mark.slow
def test_dask_local_cluster_gives_identical_results():
    table, proof, grid = _serial_results()
    with _dask_cluster(2) as cluster:
        pd.testing.assert_frame_equal(sweep_grid(grid, chunk=120, executor=cluster), table)
        pd.testing.assert_frame_equal(
            verify_point(design_input.designs({}), executor=cluster, **VERIFY), proof)


def test_windowed_map_keeps_order():
    with LocalExecutor(2) as local:
        assert list(local.map(np.square, range(20), window=3)) == [i * i for i in range(20)]


def test_window_is_full_while_a_result_is_used():
    """At most ``window`` tasks are submitted and not yet handed on, and while the caller
    holds a result the next task has already been submitted (no worker waits on it)."""
    submitted = []

    def submit(func, item):
        submitted.append(item)
        return item

    handed = []
    for value in executors._windowed(submit, lambda future: future, None, range(10), 3):
        handed.append(value)
        assert len(submitted) - len(handed) == min(3, 10 - len(handed))
    assert handed == list(range(10))


@pytest.mark.parametrize("args, message", [
    (("local", "tcp://127.0.0.1:1"), "scheduler: expected no scheduler address"),
    (("threads",), "executor: expected one of local, dask"),
])
def test_bad_executor(args, message):
    with pytest.raises(InputError, match=message):
        executor(*args)


@pytest.mark.slow
def test_unreachable_scheduler_is_bad_input(capsys, monkeypatch):
    pytest.importorskip("distributed")
    monkeypatch.setattr("gfimu_design.execution.executors.CONNECT_TIMEOUT", "2s")
    status = main(["verify", "--executor", "dask", "--scheduler", "tcp://127.0.0.1:9",
                   "--units", "5", "--states", "10", "--adversarial", "10"])
    assert status == 2
    assert "--scheduler: expected the address of a reachable Dask scheduler" in \
        capsys.readouterr().err


class _NannyFails:
    """A LocalCluster whose workers never come up, as Dask reports it."""

    def __init__(self, **kwargs):
        raise RuntimeError("Nanny failed to start.") from TimeoutError("worker start timed out")


def test_a_cluster_that_cannot_start_is_exit_7_not_an_internal_error(capsys, monkeypatch):
    """Dask's "Nanny failed to start" is the machine's refusal, not a bug: one line naming
    the cluster and Dask's reason, exit status 7, nothing written."""
    pytest.importorskip("distributed")
    monkeypatch.setattr("distributed.LocalCluster", _NannyFails)
    with pytest.raises(ExecutorError, match="LocalCluster of 2 workers could not start"):
        executor("dask", workers=2)
    status = main(["verify", "--executor", "dask", "--workers", "2", "--units", "5",
                   "--states", "10", "--adversarial", "10"])
    err = capsys.readouterr().err
    assert status == EXIT_EXECUTOR_FAILED == 7
    assert err.count("\n") == 1 and "Nanny failed to start" in err and "internal" not in err


def _raise(error):
    raise error


@pytest.mark.parametrize("error", [
    InputError("omega_max", "a value >= omega_min (62.8)", 31.4),
    InputError("lever_arm", "a positive finite length", "-1 mm", "study.toml:4: design.lever_arm"),
    GfimuError("internal"),
    ExecutorError("the Dask LocalCluster of 2 workers could not start"),
])
def test_every_package_error_survives_a_process_boundary(error):
    """An error raised in a worker reaches the parent as itself, message and fields alike."""
    with LocalExecutor(2) as local, pytest.raises(type(error)) as caught:
        list(local.map(_raise, [error]))
    assert str(caught.value) == str(error)
    assert getattr(caught.value, "where", None) == getattr(error, "where", None)


def _listening_ports() -> set[int]:
    """The TCP ports this machine listens on (from /proc/net/tcp and tcp6)."""
    ports = set()
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        try:
            lines = Path(table).read_text().splitlines()[1:]
        except OSError:
            continue
        ports |= {int(f[1].rsplit(":", 1)[1], 16) for f in (line.split() for line in lines)
                  if f[3] == "0A"}  # state LISTEN
    return ports


@pytest.mark.slow
def test_a_local_cluster_serves_no_dashboard_on_8787():
    """The LocalCluster of a run: no dashboard, and Dask's HTTP server not on its default
    8787 (it starts one whatever the dashboard setting: here on a free loopback port)."""
    before = 8787 in _listening_ports()
    with _dask_cluster(1) as cluster:
        assert list(cluster.map(abs, [-1, -2])) == [1, 2]
        assert 8787 not in _listening_ports() or before


def test_a_dask_run_holds_the_event_loops_loggers_too_and_gives_them_back():
    """Under a Ctrl-C on a loaded machine, tornado logged distributed's failing cancel
    callback (a traceback of an application error) over the one line 'interrupted': while a
    client runs, tornado's and asyncio's loggers are held at critical, as Dask's are."""
    import logging

    names = ("distributed", "distributed.client", "tornado.application", "asyncio")
    logging.getLogger("tornado.application").setLevel(logging.ERROR)  # as Dask's config does
    before = [logging.getLogger(name).getEffectiveLevel() for name in names]
    quiet = executors._quiet_here()
    assert all(logging.getLogger(name).getEffectiveLevel() == logging.CRITICAL
               for name in names)
    quiet.close()
    assert [logging.getLogger(name).getEffectiveLevel() for name in names] == before
