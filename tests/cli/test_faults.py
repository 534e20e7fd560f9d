"""Faults survived: Ctrl-C, SIGTERM and SIGKILL during ``run`` and ``sweep --out``, two runs
racing to one folder, a full disk and a read-only folder, a Dask worker killed. In every
case nothing the user owns is lost, nothing half-written remains, and no worker outlives
its run."""

import errno
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from gfimu_design.cli import main
from gfimu_design.errors import EXIT_EXECUTOR_FAILED
from gfimu_design.execution.executors import CLUSTER_START_TIMEOUT

ROOT = Path(__file__).resolve().parents[2]
LONG_STUDY = """[study]
title = "long"
[[tables]]
name = "proof"
kind = "verification"
bounds = ["paper"]
units = 40000
states = 500
adversarial = 0
"""
LONG_SWEEP = ["sweep", "--lever-arm", "5 mm:300 mm:1000", "--omega-min", "1 rev/s:5 rev/s:1000",
              "--rate-error", "0.2 deg/s:2 deg/s:10", "--workers", "2", "--out", "out.csv"]
STARTED_S = 4.0  # long enough for the workers to be busy
ENDED_S = 60.0
CLUSTER_UP_S = float(CLUSTER_START_TIMEOUT.rstrip("s")) + 30.0  # the run's own wait, and a margin


def _start(argv, cwd):
    return subprocess.Popen([sys.executable, "-m", "gfimu_design", *argv], cwd=cwd,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)


def _finish(process, timeout=ENDED_S):
    """``process.communicate()``; a run still going after ``timeout`` fails the test, and it
    and its workers are killed first so that no test leaves processes behind."""
    try:
        return process.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        process.communicate()
        pytest.fail(f"{process.args} did not end within {timeout} s")


def _cmdline(pid: int) -> bytes:
    """The command line of process ``pid`` (empty once it has ended)."""
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes()
    except OSError:
        return b""


def _session(sid: int) -> list[int]:
    """The processes still alive in session ``sid`` (the run and its workers)."""
    found = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / "stat").read_text().rpartition(")")[2].split()
            except OSError:
                continue
            if int(fields[3]) == sid and fields[0] != "Z":
                found.append(int(entry.name))
    return found


def _no_orphans(sid: int) -> None:
    deadline = time.monotonic() + 10.0
    while _session(sid) and time.monotonic() < deadline:
        time.sleep(0.2)
    assert _session(sid) == [], "workers outlived their run"


def _snapshot(folder: Path) -> dict:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir()) if p.is_file()}


def _leftovers(folder: Path) -> list[str]:
    return [p.name for p in folder.iterdir() if ".gfimu-tmp-" in p.name]


@pytest.fixture
def project(tmp_path):
    """A project with a previous report in ``out`` and a previous sweep in ``out.csv``."""
    (tmp_path / "long.toml").write_text(LONG_STUDY, "utf-8")
    assert main(["run", str(ROOT / "studies" / "fig5_budget.toml"), "--out",
                 str(tmp_path / "out"), "--quiet"]) == 0
    assert main(["sweep", "--lever-arm", "50 mm:200 mm:3", "--out",
                 str(tmp_path / "out.csv")]) == 0  # every point feasible: exit 0
    return tmp_path


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc")
@pytest.mark.parametrize("argv, target", [(["run", "long.toml", "--out", "out", "--workers", "2"],
                                           "out"), (LONG_SWEEP, "out.csv")])
@pytest.mark.parametrize("sig, status, word", [(signal.SIGINT, 130, "interrupted"),
                                               (signal.SIGTERM, 143, "terminated")])
@pytest.mark.slow
def test_a_stopped_run_leaves_the_previous_output(project, argv, target, sig, status, word):
    before = _snapshot(project / target) if (project / target).is_dir() else \
        (project / target).read_bytes()
    process = _start(argv, project)
    time.sleep(STARTED_S)
    assert process.poll() is None, process.communicate()
    process.send_signal(sig)
    _, err = _finish(process)
    assert process.returncode == status, err
    assert err.strip().splitlines()[-1] == f"gfimu-design: {word}" and "Traceback" not in err
    after = _snapshot(project / target) if (project / target).is_dir() else \
        (project / target).read_bytes()
    assert after == before
    assert _leftovers(project) == []
    _no_orphans(process.pid)


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc")
@pytest.mark.parametrize("argv, target", [(["run", "long.toml", "--out", "out", "--workers", "2"],
                                           "out"), (LONG_SWEEP, "out.csv")])
@pytest.mark.slow
def test_a_killed_run_leaves_the_previous_output_and_no_workers(project, argv, target):
    before = _snapshot(project / target) if (project / target).is_dir() else \
        (project / target).read_bytes()
    process = _start(argv, project)
    time.sleep(STARTED_S)
    os.kill(process.pid, signal.SIGKILL)
    _finish(process)
    after = _snapshot(project / target) if (project / target).is_dir() else \
        (project / target).read_bytes()
    assert after == before
    _no_orphans(process.pid)  # the workers see their parent gone and exit
    if target == "out.csv":
        assert _leftovers(project)  # the killed run could not clean up its stream …
    rerun = (["run", str(ROOT / "studies" / "fig5_budget.toml"), "--out", "out", "--quiet"]
             if target == "out" else ["sweep", "--lever-arm", "50 mm:200 mm:3", "--out", target])
    rerun_process = _start(rerun, project)
    _finish(rerun_process)
    assert rerun_process.returncode == 0
    assert _leftovers(project) == []  # … the next run did


@pytest.mark.slow
def test_leftovers_of_ended_runs_are_removed_and_of_running_ones_kept(project):
    dead = project / ".out.gfimu-tmp-999999999-dead"
    dead.mkdir()
    (dead / "report.html").write_text("half", "utf-8")
    running = project / f".out.gfimu-tmp-{os.getppid()}-live"
    running.mkdir()
    assert main(["run", str(ROOT / "studies" / "fig5_budget.toml"), "--out",
                 str(project / "out"), "--quiet"]) == 0
    assert _leftovers(project) == [running.name]


@pytest.mark.slow
def test_two_racing_runs_leave_one_complete_report(project):
    study = str(ROOT / "studies" / "table1_fig4.toml")  # a quick study with a 125 KiB report
    for _ in range(3):
        runs = [_start(["run", study, "--out", "out", "--quiet"], project) for _ in range(2)]
        results = [_finish(run) for run in runs]
        assert [run.returncode for run in runs] == [0, 0], results
        files = _snapshot(project / "out")
        assert {"manifest.json", "report.html"} <= set(files)
        assert b"table1_fig4" in files["manifest.json"]
        assert _leftovers(project) == []


@pytest.fixture
def small_disk(tmp_path):
    """A 64 KiB tmpfs (as root), or None where one cannot be mounted."""
    disk = tmp_path / "disk"
    disk.mkdir()
    mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", str(disk)],
                             capture_output=True).returncode == 0
    yield disk if mounted else None
    if mounted:
        subprocess.run(["umount", str(disk)], check=False)


@pytest.mark.parametrize("command", ["run", "sweep"])
def test_a_full_disk_fails_cleanly(small_disk, capsys, command):
    if small_disk is None:
        pytest.skip("no tmpfs can be mounted here (the simulated case below still runs)")
    (small_disk / "keep.txt").write_text("mine", "utf-8")
    argv = (["run", str(ROOT / "studies" / "table1_fig4.toml"), "--quiet", "--out",
             str(small_disk / "out")] if command == "run" else
            ["sweep", "--lever-arm", "5 mm:300 mm:2000", "--out", str(small_disk / "out.csv")])
    status = main(argv)
    err = capsys.readouterr().err
    assert status == 6 and err.count("\n") == 1 and "No space left" in err, err
    assert sorted(p.name for p in small_disk.iterdir()) == ["keep.txt"]


@pytest.mark.parametrize("command", ["run", "sweep"])
def test_a_read_only_folder_fails_cleanly(small_disk, capsys, command):
    if small_disk is None:
        pytest.skip("no tmpfs can be mounted here (the simulated case below still runs)")
    (small_disk / "keep.txt").write_text("mine", "utf-8")
    subprocess.run(["mount", "-o", "remount,ro", str(small_disk)], check=True)
    argv = (["run", str(ROOT / "studies" / "fig5_budget.toml"), "--quiet", "--out",
             str(small_disk / "out")] if command == "run" else
            ["sweep", "--lever-arm", "50 mm:200 mm:3", "--out", str(small_disk / "out.csv")])
    status = main(argv)
    err = capsys.readouterr().err
    assert status == 6 and err.count("\n") == 1 and "Read-only" in err, err
    assert sorted(p.name for p in small_disk.iterdir()) == ["keep.txt"]


@pytest.mark.parametrize("code, words", [(errno.ENOSPC, "No space left"),
                                         (errno.EROFS, "Read-only")])
@pytest.mark.slow
def test_a_write_failure_is_one_line_and_keeps_the_previous_report(project, capsys, monkeypatch,
                                                                 code, words):
    """The same as above where no tmpfs can be had: the failure simulated at the last file."""
    before = _snapshot(project / "out")
    real = Path.write_text

    def failing(self, *args, **kwargs):
        if self.name == "manifest.json":
            raise OSError(code, os.strerror(code))
        return real(self, *args, **kwargs)

    monkeypatch.setattr(Path, "write_text", failing)
    status = main(["run", str(ROOT / "studies" / "fig5_budget.toml"), "--quiet", "--out",
                   str(project / "out")])
    err = capsys.readouterr().err
    assert status == 6 and err.count("\n") == 1 and words in err
    assert _snapshot(project / "out") == before and _leftovers(project) == []


def _dask_workers(process, count: int = 2) -> list[int]:
    """The ``count`` Dask worker processes of the run ``process``, once all are up and a
    few seconds more (a worker killed while its cluster starts is a refusal to start, not a
    fault of a running cluster), waiting as long as the run itself may; the test skipped
    where no LocalCluster can start on this machine (exit 7, a healthy refusal), failed
    where none shows up otherwise."""
    deadline = time.monotonic() + CLUSTER_UP_S
    workers: list[int] = []
    while len(workers) < count and process.poll() is None and time.monotonic() < deadline:
        time.sleep(0.5)
        workers = [pid for pid in _session(process.pid) if pid != process.pid
                   and b"spawn_main" in _cmdline(pid)]
    time.sleep(3.0)
    if len(workers) < count or process.poll() is not None:
        out, err = _finish(process, timeout=ENDED_S)
        if process.returncode == EXIT_EXECUTOR_FAILED:
            pytest.skip(f"no Dask LocalCluster could start here: {err.strip()}")
        pytest.fail(f"no Dask worker process was seen (exit {process.returncode}: {err})")
    return workers


@pytest.mark.slow
def test_a_killed_dask_worker_does_not_change_the_result(tmp_path):
    """A LocalCluster worker killed mid-run: Dask runs its tasks again elsewhere, and the
    seeded tasks give the same result as a run in one process."""
    pytest.importorskip("distributed")
    argv = ["verify", "--bounds", "tight", "--units", "60000", "--states", "500",
            "--adversarial", "0", "--format", "csv"]  # seconds of work once the cluster is up
    expected = subprocess.run([sys.executable, "-m", "gfimu_design", *argv, "--workers", "1"],
                              capture_output=True, text=True, check=True).stdout
    process = _start([*argv, "--executor", "dask", "--workers", "2"], tmp_path)
    workers = _dask_workers(process)
    os.kill(workers[-1], signal.SIGKILL)
    out, err = _finish(process, timeout=CLUSTER_UP_S + 120)
    assert process.returncode == 0, err
    assert out == expected
    _no_orphans(process.pid)


@pytest.mark.slow
def test_ctrl_c_under_the_dask_executor_is_one_line(tmp_path):
    """Ctrl-C reaches the whole foreground group, the Dask workers too: the run ends with
    exit 130 and one line, no worker's traceback (they start with SIGINT ignored)."""
    pytest.importorskip("distributed")
    argv = ["verify", "--bounds", "tight", "--units", "20000", "--states", "500",
            "--adversarial", "0", "--executor", "dask", "--workers", "2"]
    process = _start(argv, tmp_path)
    _dask_workers(process)
    time.sleep(2.0)
    os.killpg(process.pid, signal.SIGINT)
    out, err = _finish(process, timeout=ENDED_S)
    assert process.returncode == 130 and err == "gfimu-design: interrupted\n", err
    _no_orphans(process.pid)
