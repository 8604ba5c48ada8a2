"""Run a benchmark sweep: run blocks on Dask → OMPL logs → SQLite database.

A sweep is one OMPL experiment per world (named after it). Each (world, planner) pair is
split into *blocks* of ``runs_per_shard`` runs (:mod:`uavbench.benchmark.blocks`); each
block is one Dask task that runs it in a fresh worker process
(:mod:`uavbench.benchmark.engines`) and sends back the OMPL log and side data as bytes.
This process is the only writer of the output folder, and it holds the folder's lock
(:mod:`uavbench.benchmark.lock`) for the whole sweep:

- ``DIR/logs/shards/<world>__<planner>__b<k>.log`` and ``.json``: each finished block,
  checked (:func:`~uavbench.benchmark.blocks.check_block`) and written atomically;
- ``DIR/logs/<world>.log``: each experiment merged from its blocks in a fixed order
  (planners as configured, blocks in run order), whatever order they finished in;
- ``DIR/benchmark.db``: OMPL's ``readBenchmarkLog`` and ``computeViews`` over those logs,
  written to a temporary file and renamed;
- ``DIR/config.json``: written last, it describes exactly what the database holds: the
  configuration, every block (seed, spec hash, status, attempts, host, CPU, Dask worker,
  start and end), the hosts and CPU models that ran them, versions and the command.

The database is always built from every complete block on disk that matches the current
configuration, so it never lacks one, and never mixes in blocks of other settings.

Failures: a run that raises is recorded with status CRASH by the wrapper. A block whose
process crashes (segfault, kill), times out (:func:`~uavbench.benchmark.blocks.
block_timeout`) or returns a damaged log is retried once, then recorded as failed with its
status, signal and stderr tail, and the sweep goes on. A block whose Dask worker dies is
rerun elsewhere by the scheduler (``allowed-failures``); after that it is recorded as
failed (``KilledWorker``). Ctrl-C or SIGTERM cancels what is pending, stops the workers,
keeps every finished block (the database and config.json are written from them) and raises
:class:`SweepInterrupted`. Rerunning with the same ``--out`` resumes: blocks whose files
carry the current spec hash and pass the checks are kept; missing, stale or damaged ones
run (damaged ones are reported).
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import signal
import sqlite3
import subprocess
import sys
import threading
import time
import uuid
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..core.atomic import write_bytes_atomic
from .blocks import (
    LogError,
    OmplLog,
    block_spec,
    check_block,
    load_block,
    merge_experiment,
    plan_blocks,
    safe_name,
    write_block,
)
from .config import BenchConfig, ConfigError, WorldSpec, load_worlds, split_variant
from .engines import Engine, host_info, open_engine, run_block
from .lock import check_unlocked, output_lock
from .world import CylinderWorld, WorldError, check_goal_tolerance, world_to_dict

__all__ = [
    "ShardResult",
    "Sweep",
    "SweepError",
    "SweepInterrupted",
    "SweepResult",
    "build_database",
    "cpu_info",
    "open_sweep",
    "plan_sweep",
    "run_sweep",
    "validate_sweep",
]

_safe = safe_name  # the file-name form of experiment and planner names

#: block outcomes worth one more try (a crash, a timeout, damaged or missing output)
RETRYABLE = frozenset({"crashed", "timeout", "no-output", "damaged", "error"})
#: tries of a block before it is recorded as failed
MAX_ATTEMPTS = 2


class SweepError(RuntimeError):
    """The sweep could not write its results (one line for the user)."""


@dataclass
class ShardResult:
    """The outcome of one block (a shard of ``runs`` runs of a planner on a world)."""

    experiment: str
    planner: str
    log: Path
    ok: bool
    reused: bool = False
    returncode: int | None = None
    message: str = ""
    errors: list[dict[str, Any]] = field(default_factory=list)
    block: int = 0
    first_run: int = 0
    runs: int = 0
    status: str = "not-run"
    signal: int | None = None
    stderr: str = ""
    attempts: int = 0
    provenance: dict[str, Any] = field(default_factory=dict)

    @property
    def run_range(self) -> str:
        return f"runs {self.first_run}-{self.first_run + self.runs - 1}"

    @property
    def label(self) -> str:
        return f"{self.experiment} / {self.planner} {self.run_range}"


@dataclass
class SweepResult:
    out: Path
    db: Path | None
    experiments: list[str]
    complete: list[str]
    shards: list[ShardResult]
    wall_time_s: float
    runs_done: int
    interrupted: bool = False
    hosts: list[str] = field(default_factory=list)
    cpu_models: list[str] = field(default_factory=list)

    @property
    def failed_shards(self) -> list[ShardResult]:
        return [s for s in self.shards if not s.ok]

    def write_report(self, **kw) -> Path:
        """The sweep's statistical report in ``out/report`` (missing blocks listed)."""
        from .report import write_report

        return write_report(
            self.db,
            self.out / "report",
            config=self.out / "config.json",
            failures=[
                (
                    s.experiment,
                    s.planner,
                    f"runs {s.first_run}-{s.first_run + s.runs - 1}: " + s.message,
                )
                for s in self.failed_shards
            ],  # fmt: skip
            **kw,
        )


class SweepInterrupted(KeyboardInterrupt):
    """Ctrl-C or SIGTERM stopped the sweep; ``result`` holds what was kept."""

    def __init__(self, result: SweepResult | None = None, signame: str = "SIGINT"):
        super().__init__(signame)
        self.result = result
        self.signame = signame


#: the experiment parameters of a world: (column, SQL type, key of ``CylinderWorld.describe``)
_WORLD_PARAMETERS = (
    ("world_name", "VARCHAR(128)", "name"),
    ("world_seed", "INTEGER", "seed"),
    ("cylinders", "INTEGER", "cylinders"),
    ("dimension", "INTEGER", "dim"),
    ("uav_radius", "REAL", "uav_radius_m"),
    ("safety_margin", "REAL", "safety_margin_m"),
    ("straight_line", "REAL", "straight_line_m"),
)


def _experiment_parameters(world: CylinderWorld, cfg: BenchConfig) -> list[tuple[str, str, Any]]:
    """The experiment's parameters: the world's description, and the sweep's budget."""
    d = world.describe()
    params = [
        (col, typ, repr(float(d[key])) if typ == "REAL" else d[key])
        for col, typ, key in _WORLD_PARAMETERS
        if d[key] is not None
    ]
    if cfg.budget_checks is not None:
        params.append(("budget_checks", "INTEGER", cfg.budget_checks))
    return params


def validate_sweep(cfg: BenchConfig) -> list[tuple[str, CylinderWorld, WorldSpec]]:
    """Everything that can fail before any run: worlds, planner names, parameters."""
    from ompl import base as ob

    from ..planners import registry
    from .ompl_setup import build_problem, quiet_ompl

    quiet_ompl("error")
    worlds = load_worlds(cfg)
    for _, world, _ in worlds:  # every world, not only the first, before any work
        try:
            check_goal_tolerance(world, cfg.goal_tolerance)
        except WorldError as exc:
            raise ConfigError(str(exc)) from None
    variants = {name: split_variant(name) for name in cfg.planners}
    for base, _ in variants.values():
        registry.resolve(base)
    # parameters are checked against their declarations without allocating (a C++
    # AORRTC dropped before setup() crashes the process); only planners that declare
    # nothing are allocated once to try them
    configured = [n for n, (_, vp) in variants.items() if vp or cfg.params.get(n)]
    undeclared = []
    for name in configured:
        base, vparams = variants[name]
        params = {**vparams, **cfg.params.get(name, {})}
        try:
            if registry.check_params(base, params) is None:
                undeclared.append((name, base, params))
        except ValueError as exc:
            raise ConfigError(f"params of {name}: {exc}") from None
    if undeclared:
        problem = build_problem(worlds[0][1], goal_tolerance=cfg.goal_tolerance)
        try:
            for name, base, params in undeclared:
                try:
                    planner = registry.resolve(base).allocate(problem.si)
                except Exception:  # the planner itself fails: its runs record the crash
                    continue
                try:
                    registry.apply_params(planner, params)
                except ValueError as exc:
                    raise ConfigError(f"params of {name}: {exc}") from None
                assert isinstance(planner, ob.Planner)
                del planner
        finally:
            problem.close()
    return worlds


def _package_versions() -> dict[str, str]:
    from importlib import metadata

    out = {}
    for pkg in (
        "uavbench",
        "ompl",
        "numpy",
        "scipy",
        "python-fcl",
        "toppra",
        "osqp",
        "pandas",
        "matplotlib",
    ):
        try:
            out[pkg] = metadata.version(pkg)
        except metadata.PackageNotFoundError:
            out[pkg] = "not installed"
    return out


def _git_commit() -> dict[str, Any] | None:
    here = Path(__file__).resolve().parent
    try:
        sha = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=here, capture_output=True, text=True, timeout=5
        )
        if sha.returncode != 0:
            return None
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"],
            cwd=here,
            capture_output=True,
            text=True,
            timeout=5,
        )
        return {"commit": sha.stdout.strip(), "dirty": bool(dirty.stdout.strip())}
    except (OSError, subprocess.SubprocessError):
        return None


def cpu_info() -> dict[str, Any]:
    """The client machine (host, CPU model, cores, platform, Python)."""
    return host_info()


# ---------------------------------------------------------------------------- the database


def build_database(logs: list[Path], db: Path) -> None:
    """OMPL's log reader + views + :func:`~.database.finish_database`, renamed over ``db``."""
    from ompl.tools import computeViews, readBenchmarkLog

    from .database import finish_database

    tmp = db.with_name(db.name + ".tmp")
    tmp.unlink(missing_ok=True)
    with contextlib.redirect_stdout(io.StringIO()):  # the reader prints every file it parses
        readBenchmarkLog(str(tmp), [str(p) for p in logs], False)
        computeViews(str(tmp), False)
    with sqlite3.connect(tmp) as conn:
        finish_database(conn)  # what Planner Arena needs (docs/planner-arena.md)
        conn.execute("SELECT COUNT(*) FROM runs").fetchone()  # sanity: a readable database
    os.replace(tmp, db)


def _remove_temporaries(out: Path) -> None:
    """Temporary files a killed writer left behind (we hold the lock: none is live)."""
    for folder in (out, out / "logs", out / "logs" / "shards"):
        if folder.is_dir():
            for p in folder.glob("*.tmp"):
                p.unlink(missing_ok=True)
            for p in folder.glob(".*.tmp"):
                p.unlink(missing_ok=True)


def _build(logs: list[Path], db: Path) -> None:
    try:
        build_database(logs, db)
    except Exception as exc:
        raise SweepError(f"could not build {db}: {type(exc).__name__}: {exc}") from exc
    finally:
        db.with_name(db.name + ".tmp").unlink(missing_ok=True)


class _Progress:
    """The bar of runs: per-run events from workers, reconciled when a block returns.

    Events of an attempt that was given up, or that arrive after their block returned,
    are ignored; a retried block starts again from zero.
    """

    def __init__(self, bar):
        self.bar = bar
        self.lock = threading.Lock()
        self.shown: dict[str, int] = {}
        self.attempt: dict[str, int] = {}
        self.closed: set[str] = set()

    def _show(self, name: str, n: int) -> None:
        self.bar.update(n - self.shown.get(name, 0))
        self.shown[name] = n

    def event(self, event) -> None:
        try:
            name, attempt, j = event[1]
        except (TypeError, ValueError):
            return
        with self.lock:
            if (
                name not in self.closed
                and self.attempt.get(name, 1) == attempt
                and j > self.shown.get(name, 0)
            ):
                self._show(name, j)

    def retry(self, name: str, attempt: int) -> None:
        with self.lock:
            self.attempt[name] = attempt
            self._show(name, 0)

    def done(self, name: str, runs: int) -> None:
        with self.lock:
            self.closed.add(name)
            self._show(name, runs)

    def failed(self, name: str) -> None:
        with self.lock:
            self.closed.add(name)
            self._show(name, 0)


@contextlib.contextmanager
def _signals_interrupt() -> Iterator[None]:
    """SIGTERM (as SIGINT already does) raises KeyboardInterrupt in the main thread."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum, _frame):
        raise SweepInterrupted(signame=signal.Signals(signum).name)

    old = {s: signal.signal(s, handler) for s in (signal.SIGTERM, signal.SIGINT)}
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)


def plan_sweep(
    cfg: BenchConfig, worlds: list[tuple[str, CylinderWorld, WorldSpec]]
) -> list[dict[str, Any]]:
    """Every block spec of the sweep, in the fixed order of the merged logs.

    Worlds as given, then planners as configured, then blocks in run order.
    """
    specs = []
    for experiment, world, wspec in worlds:
        wd, ws = world_to_dict(world), wspec.to_json()
        params = _experiment_parameters(world, cfg)
        for planner in cfg.planners:
            for k, (first, n) in enumerate(plan_blocks(cfg.runs, cfg.runs_per_shard)):
                specs.append(block_spec(cfg, experiment, wd, ws, planner, k, first, n, params))
    return specs


class Sweep:
    """A planned sweep with its engine and the output folder's lock (see :func:`open_sweep`)."""

    def __init__(
        self,
        cfg: BenchConfig,
        worlds: list[tuple[str, CylinderWorld, WorldSpec]],
        engine: Engine,
        argv: list[str],
        notify: Callable[[str], None],
    ):
        self.cfg, self.engine, self.argv, self.notify = cfg, engine, argv, notify
        self.out = Path(cfg.out)
        self.shard_dir = self.out / "logs" / "shards"
        self.specs = plan_sweep(cfg, worlds)
        self.experiments = list(dict.fromkeys(e for e, _, _ in worlds))

    # -- running

    def run(self, *, show_progress: bool = True) -> SweepResult:
        """Run every block not already on disk; merge, build the database, write config.json.

        Raises
        ------
        SweepInterrupted
            On Ctrl-C or SIGTERM, after the finished blocks were merged and written.
        SweepError
            When the database cannot be written.
        """
        t0 = time.perf_counter()
        self.shard_dir.mkdir(parents=True, exist_ok=True)
        _remove_temporaries(self.out)
        results: dict[str, ShardResult] = {}
        parsed: dict[str, tuple[OmplLog, dict]] = {}
        todo = []
        for spec in self.specs:
            got = load_block(self.shard_dir, spec)
            if isinstance(got, tuple):
                parsed[spec["name"]] = got
                results[spec["name"]] = self._result(spec, "reused", side=got[1])
            else:
                if got not in ("missing", "stale"):
                    self.notify(f"block {spec['name']}: {got}; running it again")
                todo.append(spec)
        runs_done, interrupted = 0, None
        if todo:
            try:
                runs_done = self._execute(todo, results, parsed, show_progress)
            except KeyboardInterrupt as exc:
                interrupted = exc if isinstance(exc, SweepInterrupted) else SweepInterrupted()
        for spec in todo:
            results.setdefault(
                spec["name"], self._result(spec, "not-run", message="interrupted before it ran")
            )
        res = self._finalize(results, parsed, runs_done, t0, interrupted is not None)
        if interrupted is not None:
            interrupted.result = res
            raise interrupted
        return res

    def _result(self, spec, status, *, side=None, outcome=None, message="", attempts=0):
        o = outcome or {}
        side = side or {}
        ok = status in ("complete", "reused")
        return ShardResult(
            experiment=spec["experiment"],
            planner=spec["planner"],
            log=self.shard_dir / f"{spec['name']}.log",
            ok=ok,
            reused=status == "reused",
            returncode=o.get("returncode"),
            message=message,
            errors=[
                {**e, "run": spec["first_run"] + e.get("run", 0)} for e in side.get("errors", [])
            ],
            block=spec["block"],
            first_run=spec["first_run"],
            runs=spec["runs"],
            status=status,
            signal=o.get("signal"),
            stderr=o.get("stderr", ""),
            attempts=attempts or side.get("attempts", 0),
            provenance=o.get("provenance") or side.get("provenance") or {},
        )

    def _execute(self, todo, results, parsed, show_progress) -> int:
        from distributed import Event, as_completed
        from tqdm import tqdm

        client = self.engine.client
        token = uuid.uuid4().hex[:10]
        topic, stop = f"uavbench-progress-{token}", f"uavbench-stop-{token}"
        bar = tqdm(
            total=sum(s["runs"] for s in todo),
            desc="benchmark runs",
            unit="run",
            disable=not show_progress or None,
            file=sys.stderr,
            dynamic_ncols=True,
        )
        progress = _Progress(bar)
        client.subscribe_topic(topic, progress.event)
        pending: dict[str, tuple[dict, int, Any]] = {}  # key -> (spec, attempt, future)

        def submit(spec, attempt):
            fut = client.submit(
                run_block,
                spec,
                attempt,
                topic,
                stop,
                key=f"uavbench-{token}-{spec['name']}-{attempt}",
                pure=False,
            )
            pending[fut.key] = (spec, attempt, fut)
            return fut

        runs_done = 0
        try:
            futures = as_completed([submit(s, 1) for s in todo])
            for fut in futures:
                spec, attempt, _ = pending.pop(fut.key)
                outcome, checked = _outcome(fut, spec)
                if checked is not None:
                    log, side = checked
                    side = {**side, "provenance": outcome["provenance"], "attempts": attempt}
                    write_block(self.shard_dir, spec, outcome["log"], side)
                    parsed[spec["name"]] = (log, side)
                    results[spec["name"]] = self._result(
                        spec, "complete", side=side, outcome=outcome, attempts=attempt
                    )
                    runs_done += spec["runs"]
                    progress.done(spec["name"], spec["runs"])
                    continue
                message = _describe(outcome)
                if outcome["status"] in RETRYABLE and attempt < MAX_ATTEMPTS:
                    self.notify(f"block {spec['name']}: {message}; trying it once more")
                    progress.retry(spec["name"], attempt + 1)
                    futures.add(submit(spec, attempt + 1))
                    continue
                progress.failed(spec["name"])
                results[spec["name"]] = self._result(
                    spec,
                    outcome["status"],
                    outcome=outcome,
                    message=message + (f" (after {attempt} tries)" if attempt > 1 else ""),
                    attempts=attempt,
                )
        except KeyboardInterrupt:
            # stop remote subprocesses, drop what is queued, then end the local cluster
            with contextlib.suppress(Exception):
                Event(stop, client=client).set()
            with contextlib.suppress(Exception):
                client.cancel([f for _, _, f in pending.values()], force=True)
            bar.close()
            self.engine.close()
            raise
        finally:
            with contextlib.suppress(Exception):
                client.unsubscribe_topic(topic)
            bar.close()
        return runs_done

    # -- writing

    def _finalize(self, results, parsed, runs_done, t0, interrupted) -> SweepResult:
        logs_dir = self.out / "logs"
        exp_logs, complete = [], []
        for experiment in self.experiments:
            specs = [s for s in self.specs if s["experiment"] == experiment]
            groups = [
                [parsed[s["name"]][0] for s in specs if s["planner"] == p and s["name"] in parsed]
                for p in self.cfg.planners
            ]
            log = logs_dir / f"{_safe(experiment)}.log"
            if any(groups):  # a failed block loses only its runs; the rest is kept
                merge_experiment(groups, log)
                exp_logs.append(log)
            else:
                log.unlink(missing_ok=True)
            if all(s["name"] in parsed for s in specs):
                complete.append(experiment)
        for p in logs_dir.glob("*.log"):  # experiments of an earlier, other sweep here
            if p not in exp_logs:
                p.unlink()
        db = self.out / "benchmark.db"
        if exp_logs:
            _build(exp_logs, db)
        else:
            db.unlink(missing_ok=True)
        shards = [results[s["name"]] for s in self.specs]
        used = [r for r in shards if r.ok]
        hosts = sorted({r.provenance.get("host", "?") for r in used})
        models = sorted({r.provenance.get("cpu_model", "?") for r in used})
        self._write_config(shards, db if exp_logs else None, hosts, models, interrupted)
        return SweepResult(
            out=self.out,
            db=db if exp_logs else None,
            experiments=self.experiments,
            complete=complete,
            shards=shards,
            wall_time_s=time.perf_counter() - t0,
            runs_done=runs_done,
            interrupted=interrupted,
            hosts=hosts,
            cpu_models=models,
        )

    def _write_config(self, shards, db, hosts, models, interrupted) -> None:
        blocks = []
        for spec, r in zip(self.specs, shards, strict=True):
            entry = {
                "experiment": spec["experiment"],
                "planner": spec["planner"],
                "block": spec["block"],
                "first_run": spec["first_run"],
                "runs": spec["runs"],
                "ompl_seed": spec["ompl_seed"],
                "spec_hash": spec["spec_hash"],
                "log": str(r.log.relative_to(self.out)),
                "status": r.status,
                "in_database": r.ok,
                "attempts": r.attempts,
                "provenance": r.provenance,
            }
            if not r.ok:
                entry.update(message=r.message, signal=r.signal, stderr=r.stderr)
            blocks.append(entry)
        # paths relative to the folder: config.json can be moved with it
        bench = {**self.cfg.to_json(), "out": "."}
        data = {
            "bench": bench,
            "engine": self.engine.description,
            "database": {
                "path": db.name if db else None,
                "runs": sum(r.runs for r in shards if r.ok),
                "blocks": sum(r.ok for r in shards),
                "complete": not any(not r.ok for r in shards),
                "interrupted": interrupted,
            },
            "hosts": hosts,
            "cpu_models": models,
            "blocks": blocks,
            "versions": _package_versions(),
            "git": _git_commit(),
            "cpu": cpu_info(),
            "command": self.argv,
            # relative: the folder can be moved (run it from inside the folder)
            "rerun": "uavbench bench --config config.json --out .",
            "written_at": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        }
        write_bytes_atomic(self.out / "config.json", (json.dumps(data, indent=1) + "\n").encode())


def _outcome(fut, spec: dict[str, Any]) -> tuple[dict[str, Any], tuple[OmplLog, dict] | None]:
    """A finished future as an outcome dict, and the checked log and side data if ok."""
    from distributed import KilledWorker
    from distributed.client import FutureCancelledError

    try:
        outcome = fut.result()
    except KilledWorker:
        return {
            "status": "worker-lost",
            "message": "its Dask worker died under it on every try",
        }, None
    except FutureCancelledError:
        return {"status": "cancelled", "message": "cancelled by the scheduler"}, None
    except Exception as exc:  # the task itself failed on the worker (e.g. no scratch space)
        return {"status": "error", "message": f"{type(exc).__name__}: {exc}"}, None
    if outcome["status"] != "ok":
        return outcome, None
    try:
        return outcome, check_block(spec, outcome["log"], outcome["side"])
    except LogError as exc:
        return {**outcome, "status": "damaged", "message": str(exc)}, None


def _describe(outcome: dict[str, Any]) -> str:
    """One line: what happened to a block."""
    status = outcome["status"]
    if status == "crashed":
        sig = outcome.get("signal")
        what = (
            f"its process was killed by {signal.Signals(sig).name}"
            if sig and sig in signal.Signals._value2member_map_
            else f"its process exited with code {outcome.get('returncode')}"
        )
    elif status == "timeout":
        what = "its process timed out" + (
            f" ({outcome['message']})" if outcome.get("message") else ""
        )
    elif status == "no-output":
        what = "its process wrote no log"
    else:
        what = outcome.get("message") or status
    tail = (outcome.get("stderr") or "").strip().splitlines()
    return f"{status}: {what}" + (f": {tail[-1]}" if tail and status != "damaged" else "")


def _stderr_notify(msg: str) -> None:
    print(f"uavbench: {msg}", file=sys.stderr, flush=True)


@contextlib.contextmanager
def open_sweep(
    cfg: BenchConfig,
    *,
    worlds: list[tuple[str, CylinderWorld, WorldSpec]] | None = None,
    argv: list[str] | None = None,
    wait: bool = False,
    notify: Callable[[str], None] | None = None,
) -> Iterator[Sweep]:
    """Plan the sweep, reach its cluster and lock its output folder, in that order.

    Everything that can fail here fails before anything is written to ``cfg.out``:
    ``ConfigError`` (bad worlds or planners), ``EngineError`` (scheduler unreachable),
    ``OutputLocked`` (another writer holds the folder; ``wait=True`` waits instead) and
    ``OSError`` (the folder cannot be created) are all ``ValueError``/``OSError``.
    """
    worlds = worlds if worlds is not None else validate_sweep(cfg)
    notify = notify or _stderr_notify
    check_unlocked(cfg.out, wait=wait, on_wait=notify)  # fail or wait before starting a cluster
    with _signals_interrupt():  # from here on a SIGTERM ends the cluster too
        engine = open_engine(cfg)
        try:
            with output_lock(cfg.out, wait=wait, command=argv, on_wait=notify):  # held to the end
                yield Sweep(cfg, worlds, engine, list(argv or []), notify)
        finally:
            engine.close()


def run_sweep(
    cfg: BenchConfig,
    *,
    worlds: list[tuple[str, CylinderWorld, WorldSpec]] | None = None,
    argv: list[str] | None = None,
    show_progress: bool = True,
    wait: bool = False,
    notify: Callable[[str], None] | None = None,
) -> SweepResult:
    """Run (or resume) the sweep of ``cfg``; returns what completed and what failed.

    See :func:`open_sweep` for what is raised before any work and :meth:`Sweep.run` for
    what is raised after.
    """
    with open_sweep(cfg, worlds=worlds, argv=argv, wait=wait, notify=notify) as sweep:
        return sweep.run(show_progress=show_progress)
