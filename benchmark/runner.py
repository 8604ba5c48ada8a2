"""Run a benchmark sweep: shards in worker processes → OMPL logs → SQLite database.

A sweep is one OMPL experiment per world (named after it). Each experiment is split
into shards, one per planner, each run by :mod:`uavbench.benchmark.worker` in its own
process (``--workers`` at a time; processes because our planners hold the GIL). Shard
logs are OMPL logs (``saveResultsToFile``) under ``DIR/logs/shards/``; when all shards of
an experiment are complete they are merged into ``DIR/logs/<experiment>.log`` (planner
sections concatenated; the header is the first shard's, with the planner count and the
total duration fixed). ``DIR/benchmark.db`` is built from the experiment logs with
OMPL's own ``readBenchmarkLog`` and ``computeViews``, written to a temporary file and
renamed.

Robustness: a run that raises is recorded with status CRASH by the wrapper; a worker
that dies (segfault, kill) loses only its shard (one planner on one world), which is
reported, and the sweep goes on: the experiment's log then holds the other planners and
the experiment is listed as incomplete. Rerunning with the same ``--out`` resumes: a shard
whose log exists and whose specification hash matches is kept; the rest run.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import json
import os
import platform
import queue
import re
import sqlite3
import subprocess
import sys
import threading
import time
import zlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .config import BenchConfig, ConfigError, WorldSpec, load_worlds, split_variant
from .world import CylinderWorld, WorldError, check_goal_tolerance, world_to_dict

__all__ = ["ShardResult", "SweepResult", "run_sweep", "validate_sweep"]

_SAFE = re.compile(r"[^A-Za-z0-9_.+-]")


def _safe(name: str) -> str:
    return _SAFE.sub("_", name)


@dataclass
class ShardResult:
    experiment: str
    planner: str
    log: Path
    ok: bool
    reused: bool = False
    returncode: int | None = None
    message: str = ""
    errors: list[dict[str, Any]] = field(default_factory=list)


@dataclass
class SweepResult:
    out: Path
    db: Path | None
    experiments: list[str]
    complete: list[str]
    shards: list[ShardResult]
    wall_time_s: float
    runs_done: int

    @property
    def failed_shards(self) -> list[ShardResult]:
        return [s for s in self.shards if not s.ok]

    def write_report(self, **kw) -> Path:
        """The sweep's statistical report in ``out/report`` (missing shards listed)."""
        from .report import write_report

        return write_report(
            self.db,
            self.out / "report",
            config=self.out / "config.json",
            failures=[(s.experiment, s.planner, s.message) for s in self.failed_shards],
            **kw,
        )


def _experiment_parameters(world: CylinderWorld, spec: WorldSpec) -> list[tuple[str, str, Any]]:
    params = [
        ("world_name", "VARCHAR(128)", world.name),
        ("cylinders", "INTEGER", len(world.cylinders)),
        ("dimension", "INTEGER", world.dim),
        ("uav_radius", "REAL", repr(float(world.uav_radius))),
        ("safety_margin", "REAL", repr(float(world.safety_margin))),
        ("straight_line", "REAL", repr(float(world.straight_line_m))),
    ]
    if world.seed is not None:
        params.insert(1, ("world_seed", "INTEGER", int(world.seed)))
    return params


def _shard_seed(base: int, experiment: str, planner: str) -> int:
    """Deterministic per-shard OMPL seed (> 0: OMPL ignores 0)."""
    return zlib.crc32(f"{base}:{experiment}:{planner}".encode()) % 2_000_000_000 + 1


def _shard_spec(
    cfg: BenchConfig,
    experiment: str,
    world: CylinderWorld,
    spec: WorldSpec,
    planner: str,
    log: Path,
) -> dict[str, Any]:
    s: dict[str, Any] = {
        "experiment": experiment,
        "world": world_to_dict(world),
        "world_spec": spec.to_json(),
        "planner": planner,
        "params": cfg.params.get(planner, {}),
        "runs": cfg.runs,
        "time": cfg.time,
        "budget_checks": cfg.budget_checks,
        "memory_mb": cfg.memory_mb,
        "goal_tolerance": cfg.goal_tolerance,
        "checker": cfg.checker,
        "progress_interval": cfg.progress_interval,
        "simplify": cfg.simplify,
        "ompl_seed": _shard_seed(cfg.seed, experiment, planner),
        "experiment_parameters": _experiment_parameters(world, spec)
        + ([("budget_checks", "INTEGER", cfg.budget_checks)] if cfg.budget_checks else []),
    }
    s["spec_hash"] = hashlib.sha256(json.dumps(s, sort_keys=True).encode()).hexdigest()[:16]
    s["log"] = str(log)
    return s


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
    model = platform.processor() or ""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {
        "model": model,
        "logical_cores": os.cpu_count(),
        "usable_cores": len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else None,
        "machine": platform.machine(),
        "system": platform.platform(),
        "python": sys.version.split()[0],
        "host": platform.node(),
    }


def _write_config(out: Path, cfg: BenchConfig, shards: list[dict[str, Any]], argv: list[str]):
    data = {
        "bench": cfg.to_json(),
        "shards": [
            {k: s[k] for k in ("experiment", "planner", "ompl_seed", "spec_hash", "log")}
            for s in shards
        ],
        "versions": _package_versions(),
        "git": _git_commit(),
        "cpu": cpu_info(),
        "command": argv,
        # relative: the folder can be moved (run it from inside the folder)
        "rerun": "uavbench bench --config config.json --out .",
        "written_at": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
    }
    tmp = out / ".config.json.tmp"
    tmp.write_text(json.dumps(data, indent=1) + "\n")
    os.replace(tmp, out / "config.json")


def _shard_complete(spec: dict[str, Any]) -> bool:
    log = Path(spec["log"])
    side = log.with_suffix(".json")
    if not (log.exists() and side.exists()):
        return False
    try:
        return json.loads(side.read_text()).get("spec_hash") == spec["spec_hash"]
    except (OSError, json.JSONDecodeError):
        return False


def _reader(stream, q: queue.Queue, key: int) -> None:
    for line in iter(stream.readline, ""):
        q.put((key, line))
    q.put((key, None))


def _run_shards(
    todo: list[dict[str, Any]], workers: int, progress, shard_dir: Path
) -> dict[int, tuple[int, str]]:
    """Run shard specs in worker processes; returns {index: (returncode, stderr tail)}."""
    from .worker import PROGRESS_PREFIX

    q: queue.Queue = queue.Queue()
    pending = list(range(len(todo)))
    running: dict[int, tuple[subprocess.Popen, Path, Path]] = {}
    finished: dict[int, tuple[int, str]] = {}
    env = dict(os.environ, PYTHONUNBUFFERED="1", MPLBACKEND="Agg")
    while pending or running:
        while pending and len(running) < workers:
            i = pending.pop(0)
            spec_file = shard_dir / f"{Path(todo[i]['log']).stem}.spec.json"
            spec_file.write_text(json.dumps(todo[i]))
            err_file = spec_file.with_suffix(".stderr")
            errf = err_file.open("w")
            proc = subprocess.Popen(
                # -P: a source checkout in the working directory must not shadow the
                # installed package (the worker adds the directory back, last, for plugins)
                [sys.executable, "-P", "-m", "uavbench.benchmark.worker", str(spec_file)],
                stdout=subprocess.PIPE,
                stderr=errf,
                stdin=subprocess.DEVNULL,
                text=True,
                env=env,
            )
            errf.close()
            running[i] = (proc, spec_file, err_file)
            threading.Thread(target=_reader, args=(proc.stdout, q, i), daemon=True).start()
        try:
            key, line = q.get(timeout=0.2)
        except queue.Empty:
            continue
        if line is None:
            proc, spec_file, err_file = running.pop(key)
            rc = proc.wait()
            tail = ""
            try:
                text = err_file.read_text().strip()
                tail = text.splitlines()[-1] if text else ""
                if rc == 0 and not text:
                    err_file.unlink()
            except OSError:
                pass
            if rc == 0:
                spec_file.unlink(missing_ok=True)
            finished[key] = (rc, tail)
            continue
        if line.startswith(PROGRESS_PREFIX) and progress is not None:
            progress.update(1)
    return finished


# ---------------------------------------------------------------------------- log merge


def merge_logs(shard_logs: list[Path], out: Path) -> None:
    """Merge single-planner OMPL logs of one experiment into one OMPL log."""
    headers, bodies, total = [], [], 0.0
    for p in shard_logs:
        lines = p.read_text().splitlines(keepends=True)
        k = next(i for i, ln in enumerate(lines) if re.fullmatch(r"\d+ planners\n?", ln))
        headers.append(lines[:k])
        bodies.append("".join(lines[k + 1 :]))
        for ln in lines[:k]:
            m = re.fullmatch(r"([-+0-9.eE]+) seconds spent to collect the data\n?", ln)
            if m:
                total += float(m.group(1))
    head = []
    for ln in headers[0]:
        if ln.endswith("seconds spent to collect the data\n"):
            ln = f"{total!r} seconds spent to collect the data\n"
        head.append(ln)
    text = "".join(head) + f"{len(bodies)} planners\n" + "".join(bodies)
    tmp = out.with_name(out.name + ".tmp")
    tmp.write_text(text)
    os.replace(tmp, out)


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


# ---------------------------------------------------------------------------- the sweep


def run_sweep(
    cfg: BenchConfig,
    *,
    worlds: list[tuple[str, CylinderWorld, WorldSpec]] | None = None,
    argv: list[str] | None = None,
    show_progress: bool = True,
) -> SweepResult:
    """Run (or resume) the sweep of ``cfg``; returns what completed and what failed."""
    from tqdm import tqdm

    t_start = time.perf_counter()
    worlds = worlds if worlds is not None else validate_sweep(cfg)
    out = Path(cfg.out)
    shard_dir = out / "logs" / "shards"
    shard_dir.mkdir(parents=True, exist_ok=True)
    specs: list[dict[str, Any]] = []
    by_exp: dict[str, list[int]] = {}
    for experiment, world, spec in worlds:
        for planner in cfg.planners:
            log = shard_dir / f"{_safe(experiment)}__{_safe(planner)}.log"
            by_exp.setdefault(experiment, []).append(len(specs))
            specs.append(_shard_spec(cfg, experiment, world, spec, planner, log))
    _write_config(out, cfg, specs, argv or [])
    todo_idx = [i for i, s in enumerate(specs) if not _shard_complete(s)]
    results: dict[int, ShardResult] = {}
    for i, s in enumerate(specs):
        if i not in todo_idx:
            side = json.loads(Path(s["log"]).with_suffix(".json").read_text())
            results[i] = ShardResult(
                s["experiment"],
                s["planner"],
                Path(s["log"]),
                True,
                reused=True,
                errors=side.get("errors", []),
            )
    total_runs = len(todo_idx) * cfg.runs
    bar = tqdm(
        total=total_runs,
        desc="benchmark runs",
        unit="run",
        disable=not show_progress or total_runs == 0 or None,
        file=sys.stderr,
        dynamic_ncols=True,
    )
    todo = [specs[i] for i in todo_idx]
    finished = _run_shards(todo, cfg.workers, bar, shard_dir) if todo else {}
    bar.close()
    runs_done = 0
    for k, i in enumerate(todo_idx):
        rc, tail = finished.get(k, (-1, "not run"))
        s = specs[i]
        ok = rc == 0 and _shard_complete(s)
        errors = []
        if ok:
            side = json.loads(Path(s["log"]).with_suffix(".json").read_text())
            errors = side.get("errors", [])
            runs_done += int(side.get("runs", 0))
        msg = "" if ok else (f"worker exited with code {rc}" + (f": {tail}" if tail else ""))
        results[i] = ShardResult(
            s["experiment"],
            s["planner"],
            Path(s["log"]),
            ok,
            returncode=rc,
            message=msg,
            errors=errors,
        )
    complete = []
    exp_logs = []
    for experiment, idx in by_exp.items():
        log = out / "logs" / f"{_safe(experiment)}.log"
        done = [Path(specs[i]["log"]) for i in idx if results[i].ok]
        if done:  # a dead shard loses only its planner; the rest of the world is kept
            merge_logs(done, log)
            exp_logs.append(log)
        else:
            log.unlink(missing_ok=True)
        if len(done) == len(idx):
            complete.append(experiment)
    db = out / "benchmark.db"
    if exp_logs:
        build_database(exp_logs, db)
    else:
        db.unlink(missing_ok=True)
    return SweepResult(
        out=out,
        db=db if exp_logs else None,
        experiments=list(by_exp),
        complete=complete,
        shards=[results[i] for i in range(len(specs))],
        wall_time_s=time.perf_counter() - t_start,
        runs_done=runs_done,
    )
