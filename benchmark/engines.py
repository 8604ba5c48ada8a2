"""Where blocks run: Dask distributed, on this machine or on a cluster.

Every sweep submits its blocks to a ``distributed.Client``; the engine only decides which
cluster that client talks to (strategies chosen by the configuration, imported lazily):

- ``local`` (default): a ``LocalCluster(n_workers=workers, threads_per_worker=1,
  processes=True)`` on 127.0.0.1, dashboard off, its scratch space in a temporary folder
  removed at the end;
- ``scheduler``: an existing scheduler at ``tcp://HOST:PORT`` (or ``tls://``);
- ``scheduler_file``: an existing scheduler through the JSON file ``dask scheduler
  --scheduler-file`` wrote;
- ``cluster``: SLURM jobs started by ``dask_jobqueue.SLURMCluster`` from the ``[cluster]``
  table (the scheduler runs in this process).

The task is :func:`run_block`: it runs one block in a fresh ``python -P -m
uavbench.benchmark.worker`` subprocess on the Dask worker (OMPL's RNG takes one seed per
process; a segfault kills the subprocess, not the Dask worker; Dask workers are daemonic
and cannot fork multiprocessing children, but a plain subprocess is fine), under a
wall-clock timeout, in a scratch folder on the worker's local disk, and returns the log
and side data as bytes: no shared file system is assumed, and the client is the only
writer of the output folder. Per-run progress travels back as Dask events
(``Worker.log_event``), one small message per finished run.

Distributed's own logging and warnings are silenced for users (``UAVBENCH_DASK_DEBUG=1``
keeps them).
"""

from __future__ import annotations

import contextlib
import json
import logging
import os
import platform
import shutil
import socket
import subprocess
import sys
import tempfile
import threading
import time
import warnings
from pathlib import Path
from typing import Any

__all__ = [
    "CONNECT_TIMEOUT_S",
    "Engine",
    "EngineError",
    "host_info",
    "make_slurm_cluster",
    "open_engine",
    "quiet_dask",
    "run_block",
]

#: seconds to reach an existing scheduler before giving up (one line, exit 2)
CONNECT_TIMEOUT_S = 5.0
#: how often a running task looks at its stop event and timeout, s
POLL_S = 0.5
#: how many times the scheduler reruns a task whose worker died under it
ALLOWED_FAILURES = 3
#: tasks a worker holds per thread: exactly the one it runs. Dask's default (1.1, i.e. two
#: tasks for a one-thread worker) queues a second block on the worker, which gains
#: nothing for blocks of seconds or more, and a worker that dies counts against every task
#: it holds: a block that kills its worker would take an innocent queued one down with it
WORKER_SATURATION = 1.0


def _scheduler_settings() -> dict[str, Any]:
    """Dask settings of the schedulers this process starts (local cluster, SLURM)."""
    return {
        "distributed.scheduler.allowed-failures": ALLOWED_FAILURES,
        "distributed.scheduler.worker-saturation": WORKER_SATURATION,
    }


#: lines and characters of a failed block's stderr kept for the report
STDERR_LINES = 20
STDERR_CHARS = 4000


class EngineError(ValueError):
    """The cluster cannot be reached or started (one line for the user)."""


def quiet_dask() -> None:
    """Silence distributed's logging and warnings in this process (users never see them)."""
    if os.environ.get("UAVBENCH_DASK_DEBUG"):
        return
    import distributed  # noqa: F401 - its import configures its loggers: override after

    # distributed configures levels on child loggers too ("distributed.client" at warning
    # says "Couldn't gather keys, rescheduling" when a worker dies with a result): all
    prefixes = ("distributed", "dask_jobqueue", "tornado", "bokeh")
    names = [n for n in logging.root.manager.loggerDict if n.startswith(prefixes)]
    for name in {*prefixes, *names}:
        logging.getLogger(name).setLevel(logging.CRITICAL)
    warnings.filterwarnings("ignore", module=r"distributed(\..*)?$")
    warnings.filterwarnings("ignore", module=r"dask_jobqueue(\..*)?$")


def cpu_model() -> str:
    model = platform.processor() or ""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return model or platform.machine()


def host_info() -> dict[str, Any]:
    """This machine: host, CPU model, core counts, platform, Python."""
    return {
        "host": socket.gethostname(),
        "model": cpu_model(),
        "logical_cores": os.cpu_count(),
        "usable_cores": len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else None,
        "machine": platform.machine(),
        "system": platform.platform(),
        "python": sys.version.split()[0],
    }


# ---------------------------------------------------------------------------- the task


def _stamp(t: float) -> str:
    return time.strftime("%Y-%m-%dT%H:%M:%S", time.localtime(t)) + f".{int(t * 1000) % 1000:03d}"


def _tail(path: Path) -> str:
    try:
        text = path.read_text(errors="replace").strip()
    except OSError:
        return ""
    return "\n".join(text.splitlines()[-STDERR_LINES:])[-STDERR_CHARS:]


def _current_worker():
    try:
        from distributed import get_worker

        return get_worker()
    except (ImportError, ValueError):
        return None


def run_block(
    spec: dict[str, Any],
    attempt: int = 1,
    topic: str | None = None,
    stop: str | None = None,
) -> dict[str, Any]:
    """Run one block in a fresh worker subprocess; returns its outcome (bytes for files).

    Parameters
    ----------
    spec
        The block specification (:func:`uavbench.benchmark.blocks.block_spec`).
    attempt
        1 for the first try, 2 for the retry (carried in progress events).
    topic
        Dask event topic for per-run progress (``None``: no events).
    stop
        Name of a ``distributed.Event``; when it is set the subprocess is killed.

    Returns
    -------
    dict
        ``status`` (``ok``, ``crashed``, ``timeout``, ``cancelled``, ``no-output``),
        ``returncode``, ``signal`` (the number that killed the process, or None),
        ``stderr`` (tail), ``log`` and ``side`` (bytes or None) and ``provenance``
        (host, CPU model, cores, Dask worker address, start and end time).
    """
    from .worker import PROGRESS_PREFIX, READY_LINE

    worker = _current_worker()
    t0 = time.time()
    scratch = Path(
        tempfile.mkdtemp(prefix="uavbench-block-", dir=getattr(worker, "local_directory", None))
    )
    stop_event = None
    if stop is not None and worker is not None:
        from distributed import Event

        stop_event = Event(stop)
    try:
        spec = dict(spec, log=str(scratch / "block.log"), parent_pid=os.getpid())
        spec_file = scratch / "spec.json"
        spec_file.write_text(json.dumps(spec))
        err_file = scratch / "stderr.txt"
        env = dict(os.environ, PYTHONUNBUFFERED="1", MPLBACKEND="Agg")
        with open(err_file, "w") as err:
            proc = subprocess.Popen(
                # -P: a source checkout in the working directory must not shadow the
                # installed package (the worker appends the directory, for plug-ins)
                [sys.executable, "-P", "-m", "uavbench.benchmark.worker", str(spec_file)],
                stdout=subprocess.PIPE,
                stderr=err,
                stdin=subprocess.DEVNULL,
                text=True,
                env=env,
            )

        beat: list[float | None] = [None]  # when the process last said it was alive

        def forward() -> None:
            for line in proc.stdout:
                if line.startswith(READY_LINE):
                    beat[0] = time.monotonic()
                elif line.startswith(PROGRESS_PREFIX):
                    beat[0] = time.monotonic()
                    if topic is not None and worker is not None:
                        worker.log_event(topic, [spec["name"], attempt, int(line.split()[1])])

        reader = threading.Thread(target=forward, daemon=True)
        reader.start()
        started = time.monotonic()
        status, why = None, ""
        while True:
            try:
                proc.wait(timeout=POLL_S)
                break
            except subprocess.TimeoutExpired:
                pass
            now, last = time.monotonic(), beat[0]
            if now - started > float(spec["timeout_s"]):
                status, why = "timeout", f"the block exceeded {spec['timeout_s']:g} s"
            elif last is None and now - started > float(spec["start_timeout_s"]):
                status, why = "timeout", f"not started within {spec['start_timeout_s']:g} s"
            elif last is not None and now - last > float(spec["run_timeout_s"]):
                status, why = "timeout", f"a run exceeded {spec['run_timeout_s']:g} s"
            elif stop_event is not None and _is_set(stop_event):
                status = "cancelled"
            if status is not None:
                proc.kill()
                proc.wait()
                break
        reader.join(timeout=5)
        rc = proc.returncode
        log_p, side_p = Path(spec["log"]), Path(spec["log"]).with_suffix(".json")
        log = log_p.read_bytes() if rc == 0 and log_p.exists() else None
        side = side_p.read_bytes() if rc == 0 and side_p.exists() else None
        if status is None:
            status = (
                "ok"
                if log is not None and side is not None
                else ("no-output" if rc == 0 else "crashed")
            )
        t1 = time.time()
        return {
            "name": spec["name"],
            "status": status,
            "returncode": rc,
            "signal": -rc if rc is not None and rc < 0 else None,
            "message": why,
            "stderr": _tail(err_file),
            "log": log,
            "side": side,
            "provenance": {
                "host": socket.gethostname(),
                "cpu_model": cpu_model(),
                "cores": os.cpu_count(),
                "worker": getattr(worker, "address", None) or "in-process",
                "start": _stamp(t0),
                "end": _stamp(t1),
                "seconds": round(t1 - t0, 3),
                "attempt": attempt,
            },
        }
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


def _is_set(event) -> bool:
    try:
        return bool(event.is_set())
    except Exception:  # the scheduler went away: the client will see it too
        return False


# ---------------------------------------------------------------------------- engines


class Engine:
    """A ``distributed.Client`` and whatever was started for it; ``close()`` ends both.

    ``start`` (for a local cluster) defers the start to the first use of ``client``: a
    resumed sweep with nothing left to run never starts one.
    """

    def __init__(self, client=None, description=None, cleanup=(), start=None):
        self._client = client
        self._start = start
        self.description = dict(description or {})
        self._cleanup = list(cleanup)
        self._closed = False

    @property
    def client(self):
        if self._client is None:
            if self._closed:
                raise RuntimeError("the engine is closed")
            self._client, more, cleanup = self._start()
            self.description.update(more)
            self._cleanup += cleanup
        return self._client

    def close(self) -> None:
        if self._closed:
            return
        self._closed = True
        with _quiet_close():
            if self._client is not None:
                with contextlib.suppress(Exception):
                    self._client.close(timeout=10)
            for fn in self._cleanup:
                with contextlib.suppress(Exception):
                    fn()

    def __enter__(self) -> Engine:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


@contextlib.contextmanager
def _quiet_close():
    # a closing cluster reports its workers' ends on stderr at exit; users see none of it
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        yield


def _local(cfg) -> Engine:
    def start():
        import dask
        from distributed import Client, LocalCluster

        scratch = tempfile.mkdtemp(prefix="uavbench-dask-")
        quiet = logging.CRITICAL if not os.environ.get("UAVBENCH_DASK_DEBUG") else False
        settings = {
            **_scheduler_settings(),
            # the statistical profiler samples every worker thread every 10 ms: of no use
            # to a task that waits for its subprocess, and it takes CPU from the planners
            "distributed.worker.profile.enabled": False,
        }
        with dask.config.set(settings):
            cluster = LocalCluster(
                n_workers=cfg.workers,
                threads_per_worker=1,
                processes=True,
                host="127.0.0.1",
                # no dashboard; the scheduler's health endpoint on a free local port
                dashboard_address="127.0.0.1:0",
                scheduler_kwargs={"dashboard": False},
                memory_limit=0,  # the work happens in subprocesses the nanny does not see
                local_directory=scratch,
                silence_logs=quiet,
            )
            client = Client(cluster)
        cleanup = [cluster.close, lambda: shutil.rmtree(scratch, ignore_errors=True)]
        return client, {"address": cluster.scheduler_address}, cleanup

    return Engine(description={"engine": "local", "workers": cfg.workers}, start=start)


def _connect(**kw):
    from distributed import Client

    try:
        return Client(timeout=CONNECT_TIMEOUT_S, **kw)
    except (OSError, TimeoutError) as exc:
        where = kw.get("address") or kw.get("scheduler_file")
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise EngineError(
            f"scheduler {where}: not reachable within {CONNECT_TIMEOUT_S:g} s ({first})"
        ) from None


#: packages every worker must have in the client's version (the task code and the planners)
SAME_VERSIONS = ("uavbench", "ompl")


def version_mismatches(versions: dict[str, Any]) -> list[str]:
    """Workers whose uavbench/ompl differ from the client's (``Client.get_versions`` data)."""
    mine = versions["client"]["packages"]
    bad = []
    for address, info in sorted(versions.get("workers", {}).items()):
        pkgs = info.get("packages", info)
        diff = [
            f"{p} {pkgs.get(p) or 'not installed'}"
            for p in SAME_VERSIONS
            if pkgs.get(p) != mine.get(p)
        ]
        if diff:
            bad.append(f"{address} has {', '.join(diff)}")
    return bad


def _checked(client, where: str):
    """Refuse a cluster whose present workers run other versions (they would fail every
    block, or worse, compute different ones); workers that join later are not checked."""
    try:
        bad = version_mismatches(client.get_versions(packages=list(SAME_VERSIONS)))
    except Exception:  # a worker that cannot even answer fails its tasks visibly later
        bad = []
    if bad:
        mine = client.get_versions(packages=list(SAME_VERSIONS))["client"]["packages"]
        client.close()
        want = ", ".join(f"{p} {mine.get(p)}" for p in SAME_VERSIONS)
        raise EngineError(
            f"scheduler {where}: worker {bad[0]}"
            + (f" (and {len(bad) - 1} more)" if len(bad) > 1 else "")
            + f"; this machine has {want}: install the same on every node"
        )
    return client


def _scheduler(cfg) -> Engine:
    client = _checked(_connect(address=cfg.scheduler), cfg.scheduler)
    return Engine(client, {"engine": "scheduler", "address": cfg.scheduler})


def _scheduler_file(cfg) -> Engine:
    path = Path(cfg.scheduler_file)
    try:
        address = json.loads(path.read_text())["address"]
    except OSError as exc:
        raise EngineError(f"scheduler_file {path}: {exc.strerror or exc}") from None
    except (json.JSONDecodeError, KeyError, TypeError):
        raise EngineError(f"scheduler_file {path}: not a Dask scheduler file") from None
    client = _checked(_connect(scheduler_file=str(path)), str(path))
    return Engine(client, {"engine": "scheduler_file", "file": str(path), "address": address})


def make_slurm_cluster(table: dict[str, Any], **kwargs):
    """A ``dask_jobqueue.SLURMCluster`` from a validated ``[cluster]`` table (not scaled).

    Each job runs ``processes`` single-threaded Dask workers (default: one per core);
    ``partition`` is SLURM's name for ``queue``. ``kwargs`` go to SLURMCluster as they are
    (e.g. ``scheduler_options``).
    """
    try:
        from dask_jobqueue import SLURMCluster
    except ImportError:
        raise EngineError(
            "cluster: needs dask-jobqueue (pip install 'uavbench[cluster]')"
        ) from None
    opts: dict[str, Any] = {
        "cores": table["cores"],
        "processes": table.get("processes", table["cores"]),
        "memory": table["memory"],
    }
    for key in ("walltime", "account", "python", "local_directory", "log_directory", "interface"):
        if key in table:
            opts[key] = table[key]
    if "queue" in table or "partition" in table:
        opts["queue"] = table.get("queue", table.get("partition"))
    for key in ("job_extra_directives", "job_script_prologue"):
        if key in table:
            opts[key] = list(table[key])
    scheduler_options = dict(kwargs.pop("scheduler_options", {}))
    scheduler_options.setdefault("dashboard_address", "127.0.0.1:0")
    scheduler_options.setdefault("dashboard", False)
    import dask

    with dask.config.set(_scheduler_settings()):
        return SLURMCluster(
            **opts, scheduler_options=scheduler_options, silence_logs="critical", **kwargs
        )


def _cluster(cfg) -> Engine:
    from distributed import Client

    cluster = make_slurm_cluster(cfg.cluster)
    jobs = cfg.cluster.get("jobs", 1)
    cluster.scale(jobs=jobs)
    return Engine(
        Client(cluster),
        {"engine": "slurm", "jobs": jobs, "address": cluster.scheduler_address},
        cleanup=[cluster.close],
    )


_ENGINES = {
    "local": _local,
    "scheduler": _scheduler,
    "scheduler_file": _scheduler_file,
    "cluster": _cluster,
}


def open_engine(cfg) -> Engine:
    """Start or reach the cluster ``cfg`` names (see the module docstring)."""
    quiet_dask()
    return _ENGINES[cfg.engine](cfg)
