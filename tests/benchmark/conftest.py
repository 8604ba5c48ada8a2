"""Fixtures for the sweep-engine tests: small sweeps, real Dask clusters on 127.0.0.1."""

from __future__ import annotations

import json
import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

ROOT = Path(__file__).resolve().parents[2]
HERE = Path(__file__).resolve().parent
PLUGINS = ROOT / "tests" / "plugins"

#: a small world every test can afford: 60 cylinders, seed 0
SMALL = dict(seeds=[0], cylinders=60)
#: how long a test waits for a process it started, s (an upper bound, never the test)
PROCESS_WAIT_S = 180


@pytest.fixture
def plugin_env(monkeypatch):
    """Our misbehaving test planners importable here and in every worker process."""
    path = os.pathsep.join([str(ROOT), str(HERE), str(PLUGINS), os.environ.get("PYTHONPATH", "")])
    monkeypatch.setenv("PYTHONPATH", path)
    for p in (ROOT, HERE, PLUGINS):
        monkeypatch.syspath_prepend(str(p))


@pytest.fixture
def db_runs():
    """``db_runs(path)``: the runs table joined with planner names, in run order."""

    def read(path) -> pd.DataFrame:
        with sqlite3.connect(path) as conn:
            return pd.read_sql(
                "SELECT runs.*, plannerConfigs.name AS planner, experiments.name AS experiment,"
                " experiments.timelimit AS timelimit FROM runs"
                " JOIN plannerConfigs ON runs.plannerid = plannerConfigs.id"
                " JOIN experiments ON runs.experimentid = experiments.id ORDER BY runs.id",
                conn,
            )

    return read


def _dask(*args: str) -> list[str]:
    return [str(Path(sys.executable).parent / "dask"), *args]


class DaskCluster:
    """``dask scheduler`` and ``dask worker`` processes on 127.0.0.1, each in its own folder
    and process group (so a test can SIGKILL one worker with everything under it)."""

    def __init__(self, base: Path, workers: int):
        self.base = base
        self.file = base / "scheduler.json"
        self.procs: list[subprocess.Popen] = []
        sched = base / "scheduler"
        sched.mkdir(parents=True)
        self.procs.append(
            self._start(
                sched,
                "scheduler",
                "--host",
                "127.0.0.1",
                "--port",
                "0",
                "--no-dashboard",
                "--scheduler-file",
                str(self.file),
            )
        )
        deadline = time.monotonic() + PROCESS_WAIT_S
        while not self.file.exists():
            if time.monotonic() > deadline or self.procs[0].poll() is not None:
                raise RuntimeError("the test's dask scheduler did not start")
            time.sleep(0.1)
        self.workers = []
        for i in range(workers):
            d = base / f"worker{i}"
            d.mkdir()
            self.workers.append(
                self._start(
                    d,
                    "worker",
                    "--scheduler-file",
                    str(self.file),
                    "--nthreads",
                    "1",
                    "--no-dashboard",
                    "--host",
                    "127.0.0.1",
                    "--local-directory",
                    str(d),
                )
            )
        self.procs += self.workers
        from distributed import Client

        with Client(scheduler_file=str(self.file), timeout=30) as c:
            c.wait_for_workers(workers, timeout=PROCESS_WAIT_S)
            pids = c.run(os.getpid)
        # worker i's address: the one whose process is in worker i's process group
        groups = {os.getpgid(pid): addr for addr, pid in pids.items()}
        self.addresses = [groups[p.pid] for p in self.workers]

    def _start(self, cwd: Path, *args: str) -> subprocess.Popen:
        with open(cwd / "dask.log", "w") as log:  # the child keeps its own descriptor
            return subprocess.Popen(
                _dask(*args),
                cwd=cwd,
                stdout=log,
                stderr=log,
                stdin=subprocess.DEVNULL,
                start_new_session=True,
            )

    def kill_worker(self, i: int) -> None:
        os.killpg(self.workers[i].pid, signal.SIGKILL)
        self.workers[i].wait()

    def close(self) -> None:
        for p in reversed(self.procs):
            if p.poll() is None:
                try:
                    os.killpg(p.pid, signal.SIGTERM)
                    p.wait(timeout=15)
                except (ProcessLookupError, subprocess.TimeoutExpired):
                    os.killpg(p.pid, signal.SIGKILL)
                    p.wait()


@pytest.fixture
def dask_cluster(tmp_path):
    """``dask_cluster(n)``: a real scheduler with ``n`` single-threaded workers."""
    made: list[DaskCluster] = []

    def start(workers: int = 2) -> DaskCluster:
        made.append(DaskCluster(tmp_path / f"cluster{len(made)}", workers))
        return made[-1]

    yield start
    for c in made:
        c.close()


def bench_cmd(*args) -> list[str]:
    return [sys.executable, "-m", "uavbench", "bench", *map(str, args)]


@pytest.fixture
def bench():
    """``bench(*args, cwd=...)``: run ``uavbench bench`` to completion."""

    def run(*args, cwd) -> subprocess.CompletedProcess:
        return subprocess.run(
            bench_cmd(*args), capture_output=True, text=True, cwd=cwd, timeout=PROCESS_WAIT_S
        )

    return run


def wait_for(pred, what: str, timeout: float = PROCESS_WAIT_S) -> None:
    deadline = time.monotonic() + timeout
    while not pred():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.05)


def config_of(out: Path) -> dict:
    return json.loads((out / "config.json").read_text())


@pytest.fixture
def h():
    """The helpers above, for test modules (conftest is not importable as a module)."""
    import types

    return types.SimpleNamespace(
        SMALL=SMALL,
        PROCESS_WAIT_S=PROCESS_WAIT_S,
        bench_cmd=bench_cmd,
        wait_for=wait_for,
        config_of=config_of,
    )
