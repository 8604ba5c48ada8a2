"""The main job, ``uavbench run``: benchmark → winner → trajectory → tracking → one report.

Stages (each records its status in ``DIR/pipeline.json``; a failing stage stops the chain
and the report says what completed):

1. **bench**: the preset's sweep through OMPL's Benchmark (``DIR/bench``: logs,
   ``benchmark.db``, ``config.json``, the statistical report);
2. **select**: the winner by :data:`uavbench.benchmark.select.WINNER_RULE` on the main
   world, and its median-length run's path (``DIR/path.json``);
3. **illustrate**: one illustrative planning run of the winner and of the paper's baseline
   with their trees (paper Figs. 6–7), clearly labelled as single runs (non-blocking);
4. **trajectory**: the hybrid jerk/snap trajectory of the winner's path with the paper's
   parameters, validated (``DIR/trajectory``);
5. **track**: the prescribed-time controller and the baseline, without and with the
   paper's disturbance read as a 1 s pulse (no limits, as the paper), with it under
   realistic limits, and with it persistent as a stress test
   (``DIR/tracking/<controller>_<nominal|disturbed|disturbed_realistic|persistent>``);
6. the preset's further sweeps (``DIR/<name>``), which do not depend on the chain;
7. **index**: ``DIR/index.md`` and a self-contained ``DIR/index.html``; every number in
   them is read back from the files above.

Every stage is a function of a typed :class:`Context`; presets are injectable
(``prepare(..., presets={...})``), so a caller can run the chain on its own sweeps.
"""

from __future__ import annotations

import logging
import math
import os
import time
import traceback
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

__all__ = ["PRESETS", "Context", "Extra", "Preset", "Stage", "execute", "prepare", "run_pipeline"]

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class Extra:
    """A further sweep of a preset, run after the chain into ``DIR/<name>``."""

    name: str
    title: str
    config: Any  # BenchConfig
    illustrate: bool = False  # also draw single runs of ILLUSTRATE on its first world


@dataclass(frozen=True)
class Preset:
    main: Any  # BenchConfig: the chain's sweep (its first world is flown)
    extras: tuple[Extra, ...] = ()


#: The quick preset's collision-check budget per run, and its time cap (s). The budget
#: makes the main job reproducible on any machine; the cap is generous so that it never
#: binds first (docs/reproducibility.md has the measurement behind both numbers).
QUICK_BUDGET_CHECKS = 50_000
QUICK_TIME_CAP_S = 10.0


def _quick() -> Preset:
    from .benchmark.config import DEFAULT_PLANNERS, BenchConfig, WorldSpec

    return Preset(
        BenchConfig(
            planners=DEFAULT_PLANNERS,
            runs=20,
            time=QUICK_TIME_CAP_S,
            budget_checks=QUICK_BUDGET_CHECKS,
            workers=2,
            worlds=(WorldSpec("builtin", "dense250"),),
        )
    )


#: The paper's four algorithm combinations (Tables 1-3) and the built-ins beside them.
PAPER_PLANNERS = (
    "PRRTstar",
    "PRRTstar+greedy",
    "BDIPRRTstar",
    "BDIPRRTstar+greedy",
    "RRTConnect",
    "RRTstar",
    "InformedRRTstar",
    "AORRTC",
    "BITstar",
    "BiTRRT",
)


def _paper() -> Preset:
    from .benchmark.config import BenchConfig, WorldSpec

    main = BenchConfig(
        planners=PAPER_PLANNERS,
        runs=50,
        time=1.0,
        workers=2,
        worlds=(WorldSpec("builtin", "dense250"),),
    )
    two_d = replace(main, worlds=(WorldSpec("builtin", "dense2d"),))
    variants = (
        [f"BDIPRRTstar+greedy[k_e={k}]" for k in (1.1, 1.3, 1.5, 2.0)]
        + [f"BDIPRRTstar+greedy[shell_p={p}]" for p in (0.55, 0.9)]
        + [f"BDIPRRTstar+greedy[rgd_step={s}]" for s in (0.15, 0.6)]
        + ["BDIPRRTstar+greedy[attractor=goal,connect=newest]", "PRRTstar+greedy"]
    )
    sensitivity = BenchConfig(
        planners=tuple(variants),
        runs=30,
        time=1.0,
        workers=2,
        worlds=(WorldSpec("builtin", "dense250"),),
    )
    worlds = tuple(WorldSpec("seed", s, n, 3) for n in (150, 250, 350) for s in range(5))
    densities = BenchConfig(
        planners=("PRRTstar+greedy", "BDIPRRTstar+greedy", "InformedRRTstar"),
        runs=20,
        time=1.0,
        workers=2,
        worlds=worlds,
    )
    return Preset(
        main,
        (
            Extra("paper_2d", "The 2-D world (paper Table 1, Fig. 6)", two_d, illustrate=True),
            Extra(
                "sensitivity",
                "Sensitivity of BDIP-RRT*+greedy to k_e, p and the RGD step, and the literal "
                "reading of Algorithm 1 (attractor toward the goal, newest-to-newest "
                "connection)",
                sensitivity,
            ),
            Extra("densities", "Five world seeds at 150, 250 and 350 cylinders", densities),
        ),
    )


#: Preset name -> factory of its sweeps (the ``--preset`` choices).
PRESETS: Mapping[str, Callable[[], Preset]] = {"quick": _quick, "paper": _paper}

#: Planners drawn in the illustration stage beside the winner (the paper's Figs. 6-7).
ILLUSTRATE = ("PRRTstar+greedy", "BDIPRRTstar+greedy")
ILLUSTRATE_SEED = 1


def illustrate(
    world_file: Path, names, time_s: float, dest: Path, *, budget_checks: int | None = None
) -> dict[str, str]:
    """One illustrative ``uavbench plan --plot`` per planner on a world file.

    Separate processes: OMPL takes one seed per process, and these are exactly the
    commands a reader can rerun. Unknown names (a custom config's) are skipped.
    """
    import subprocess
    import sys

    from .planners import registry

    dest.mkdir(parents=True, exist_ok=True)
    outputs = {}
    for name in dict.fromkeys(names):
        try:
            registry.resolve(name)
        except ValueError:
            continue
        slug = "".join(c if c.isalnum() else "_" for c in name)
        cmd = [
            sys.executable,
            "-P",  # see engines.run_block: the installed package, not a checkout in cwd
            "-m",
            "uavbench",
            "plan",
            "--world",
            str(world_file),
            "--planner",
            name,
            "--time",
            str(time_s),
            "--planner-seed",
            str(ILLUSTRATE_SEED),
            *(["--budget-checks", str(budget_checks)] if budget_checks else []),
            "--out",
            str(dest / f"{slug}.json"),
            "--plot",
            str(dest / f"{slug}.png"),
        ]
        proc = subprocess.run(cmd, capture_output=True, text=True)
        if proc.returncode not in (0, 1):
            raise StageError(f"plan {name}: {proc.stderr.strip().splitlines()[-1:]}")
        outputs[name] = str(dest / f"{slug}.png")
    return outputs


@dataclass
class Stage:
    name: str
    status: str = "pending"  # ok | failed | failed (non-blocking) | skipped | pending
    message: str = ""
    seconds: float = 0.0
    outputs: dict[str, str] = field(default_factory=dict)


class StageError(RuntimeError):
    """A stage could not complete; the message says why."""


@dataclass
class Context:
    """A validated run and what its stages have produced so far.

    ``prepare`` fills the inputs; each stage reads what earlier stages set and sets its
    own results (``sweep`` by bench; ``winner``, ``experiment``, ``world`` and ``path`` by
    select).
    """

    out: Path
    preset: str
    cfg: Any  # BenchConfig: the chain's sweep (its first world is flown)
    worlds: list
    extras: list[Extra]
    extra_worlds: list
    argv: list[str] = field(default_factory=list)
    sweep: Any = None  # SweepResult
    winner: Any = None  # select.Winner
    experiment: str | None = None
    world: Any = None  # CylinderWorld
    path: list[list[float]] | None = None


def prepare(
    out: str | Path,
    preset: str = "quick",
    config_file: str | None = None,
    *,
    presets: Mapping[str, Callable[[], Preset]] | None = None,
) -> Context:
    """Validate everything before anything is written (bad input raises ``ValueError``).

    A ``config_file`` replaces the preset's main sweep and drops its further sweeps.
    """
    from .benchmark.config import load_config
    from .benchmark.runner import validate_sweep

    presets = PRESETS if presets is None else presets
    if preset not in presets:
        raise ValueError(f"preset: unknown {preset!r} (known: {', '.join(presets)})")
    out = Path(out)
    chosen = presets[preset]()
    cfg = load_config(config_file) if config_file is not None else chosen.main
    cfg = replace(cfg, out=str(out / "bench"))
    extras = (
        []
        if config_file is not None
        else [replace(e, config=replace(e.config, out=str(out / e.name))) for e in chosen.extras]
    )
    return Context(
        out, preset, cfg, validate_sweep(cfg), extras, [validate_sweep(e.config) for e in extras]
    )


def run_pipeline(
    out: str | Path,
    *,
    preset: str = "quick",
    config_file: str | None = None,
    argv: list[str] | None = None,
    presets: Mapping[str, Callable[[], Preset]] | None = None,
) -> int:
    """Validate, then run every stage into ``out``; 0 if all completed, 1 otherwise."""
    return execute(prepare(out, preset, config_file, presets=presets), argv=argv)


# ---------------------------------------------------------------------------- stages


def stage_bench(ctx: Context) -> dict[str, str]:
    from . import flows

    res = flows.bench(ctx.cfg, worlds=ctx.worlds, argv=ctx.argv)
    ctx.sweep = res
    if res.db is None:
        raise StageError(
            "no experiment completed: "
            + "; ".join(f"{s.planner}: {s.message}" for s in res.failed_shards)
        )
    res.write_report()
    if res.failed_shards:
        raise StageError(f"{len(res.failed_shards)} shard(s) failed (see the bench report)")
    return {"db": str(res.db), "report": str(res.out / "report" / "report.md")}


def stage_select(ctx: Context) -> dict[str, str]:
    from .benchmark.results import load_runs
    from .benchmark.select import median_run, pick_winner, run_path
    from .benchmark.world import save_world
    from .commands._common import write_json

    runs = load_runs(ctx.sweep.db)
    experiment = ctx.worlds[0][0]
    r = runs[runs["experiment"] == experiment]
    w = pick_winner(r)
    idx, row = median_run(r, w.planner)
    path = run_path(ctx.cfg.out, experiment, w.planner, idx)
    world = ctx.worlds[0][1]
    save_world(world, ctx.out / "world.json")  # the flown world, for every later stage
    ctx.winner, ctx.experiment, ctx.world, ctx.path = w, experiment, world, path
    data = {
        "planner": w.planner,
        "world": experiment,
        "world_name": world.name,
        "run_index": idx,
        "run_id": int(row["id"]),
        "waypoints": path,
        "length_m": float(row["solution_length"]),
        "solved": True,
        "rule": w.rule,
        "winner": {
            "success": w.success,
            "median_length_m": w.median_length,
            "median_time_s": w.median_time,
            "qualified": w.qualified,
        },
    }
    write_json(ctx.out / "path.json", data)
    if not w.qualified:
        log.info("[select] note: no planner reached 95 %% success; %s is the best", w.planner)
    return {"path": str(ctx.out / "path.json")}


def stage_illustrate(ctx: Context) -> dict[str, str]:
    names = [ctx.winner.planner, *ILLUSTRATE]
    return illustrate(
        ctx.out / "world.json",
        names,
        ctx.cfg.time,
        ctx.out / "illustrate",
        budget_checks=ctx.cfg.budget_checks,
    )


def stage_trajectory(ctx: Context) -> dict[str, str]:
    from . import flows

    tdir = ctx.out / "trajectory"
    tdir.mkdir(exist_ok=True)
    result = flows.make_trajectory(ctx.path, ctx.world)
    flows.save_trajectory(
        result,
        ctx.world,
        ctx.path,
        tdir / "traj.json",
        samples=tdir / "traj.csv",
        plot=tdir / "trajectory.png",
        path_file="../path.json",
        planner=ctx.winner.planner,
    )
    if result.status.value != "feasible":
        raise StageError(f"trajectory is {result.status.value}: {result.error or ''}")
    return {"traj": str(tdir / "traj.json"), "plot": str(tdir / "trajectory.png")}


#: The main job's flights: (folder suffix, disturbance on, its duration s or None for the
#: default pulse, limits). The paper's case (pulse, no limits), undisturbed, the pulse
#: under realistic limits, and the persistent stress test.
FLIGHTS = (
    ("nominal", False, None, "none"),
    ("disturbed", True, None, "none"),
    ("disturbed_realistic", True, None, "realistic"),
    ("persistent", True, math.inf, "none"),
)
#: The controllers flown, each on every flight.
CONTROLLERS = ("prescribed", "baseline")


def _fly(traj: Path, controller: str, flight: tuple, folder: Path) -> str:
    """One flight of the main job, flown and saved (a process of its own in stage_track)."""
    from . import flows

    name, dist, dist_s, limits = flight
    params = flows.TrackParams(
        controller=controller, disturbance=dist, disturbance_duration_s=dist_s, limits=limits
    )
    # a saturated or diverged flight is a result, reported as such
    result, metrics = flows.track(traj, params)
    return str(flows.save_tracking(result, metrics, folder, trajectory_file=traj))


def stage_track(ctx: Context) -> dict[str, str]:
    """Every controller on every flight; the flights are independent, so they run side by
    side on the sweep's local workers (each is single-threaded: 8 flights took 49 s one
    after another on 2 cores, each ~3 s of simulation and ~3 s of CSV and figure)."""
    from concurrent.futures import ProcessPoolExecutor
    from multiprocessing import get_context

    traj = ctx.out / "trajectory" / "traj.json"
    jobs = {}
    for controller in CONTROLLERS:
        for flight in FLIGHTS:
            name = f"{controller}_{flight[0]}"
            jobs[name] = (traj, controller, flight, ctx.out / "tracking" / name)
    workers = min(len(jobs), ctx.cfg.workers or os.cpu_count() or 1)
    if workers <= 1:
        return {name: _fly(*job) for name, job in jobs.items()}
    # spawn: a fresh interpreter, not a fork of one that holds OMPL and Dask threads
    with ProcessPoolExecutor(workers, mp_context=get_context("spawn")) as pool:
        futures = {name: pool.submit(_fly, *job) for name, job in jobs.items()}
        return {name: f.result() for name, f in futures.items()}


def run_extra(ctx: Context, extra: Extra, worlds: list) -> dict[str, str]:
    """One further sweep of the preset, with its report (and illustrations if asked)."""
    from . import flows
    from .benchmark.world import save_world

    res = flows.bench(extra.config, worlds=worlds, argv=ctx.argv)
    if res.db is None:
        raise StageError("no experiment completed")
    if extra.illustrate:  # e.g. the paper's Fig. 6 in the 2-D world
        world_file = res.out / "world.json"
        save_world(worlds[0][1], world_file)
        illustrate(
            world_file,
            ILLUSTRATE,
            extra.config.time,
            res.out / "illustrate",
            budget_checks=extra.config.budget_checks,
        )
    res.write_report(title=f"uavbench: {extra.title}")
    return {
        "db": str(res.db),
        "report": str(res.out / "report" / "report.md"),
        "title": extra.title,
    }


#: The chain: (name, stage, blocking). A failed blocking stage skips the rest of the chain;
#: a failed non-blocking one is reported and the chain goes on.
CHAIN: tuple[tuple[str, Callable[[Context], dict[str, str]], bool], ...] = (
    ("bench", stage_bench, True),
    ("select", stage_select, True),
    ("illustrate", stage_illustrate, False),
    ("trajectory", stage_trajectory, True),
    ("track", stage_track, True),
)


def _run_stage(st: Stage, fn: Callable[[], dict[str, str] | None], out: Path) -> None:
    t0 = time.perf_counter()
    try:
        st.outputs = fn() or {}
        st.status = "ok"
    except StageError as exc:
        st.status, st.message = "failed", str(exc)
    except Exception as exc:  # any other failure stops the chain, visibly
        st.status = "failed"
        st.message = f"{type(exc).__name__}: {exc}"
        (out / f"{st.name.replace(':', '_')}.error.txt").write_text(traceback.format_exc())
    st.seconds = time.perf_counter() - t0
    log.info(
        "[%s] %s%s (%.1f s)",
        st.name,
        st.status,
        f": {st.message}" if st.message else "",
        st.seconds,
    )


def execute(ctx: Context, argv: list[str] | None = None) -> int:
    """Run every stage of a prepared context; returns 0 if all completed, 1 otherwise."""
    from .benchmark.document import compact_png
    from .index import write_index

    if argv is not None:
        ctx.argv = list(argv)
    out = ctx.out
    out.mkdir(parents=True, exist_ok=True)
    names = [n for n, _, _ in CHAIN] + [f"extra:{e.name}" for e in ctx.extras] + ["index"]
    stages = {n: Stage(n) for n in names}
    stopped = False
    for name, fn, blocking in CHAIN:
        st = stages[name]
        if stopped:
            st.status, st.message = "skipped", "an earlier stage failed"
            continue
        _run_stage(st, lambda fn=fn: fn(ctx), out)
        if st.status == "failed":
            if blocking:
                stopped = True
            else:
                st.status = "failed (non-blocking)"
    for extra, worlds in zip(ctx.extras, ctx.extra_worlds, strict=True):
        # extras do not depend on the chain: run them even if it stopped
        _run_stage(
            stages[f"extra:{extra.name}"],
            lambda extra=extra, worlds=worlds: run_extra(ctx, extra, worlds),
            out,
        )
    for png in out.rglob("*.png"):  # the rooms' figures, made small for the index
        compact_png(png)
    stages["index"].status = "ok"  # the page being written reports itself as written
    stages["index"].outputs = {"md": str(out / "index.md"), "html": str(out / "index.html")}
    _write_status(out, stages, ctx)
    try:
        md = write_index(out)
        log.info("[index] ok -> %s", md)
    except Exception as exc:
        stages["index"].status = "failed"
        stages["index"].message = f"{type(exc).__name__}: {exc}"
        (out / "index.error.txt").write_text(traceback.format_exc())
        log.info("[index] failed: %s", stages["index"].message)
    _write_status(out, stages, ctx)
    return 0 if all(s.status.startswith("ok") for s in stages.values()) else 1


def _relative(value: Any, out: Path) -> Any:
    """Paths inside ``out`` as paths relative to it (the folder can be moved or committed)."""
    if isinstance(value, dict):
        return {k: _relative(v, out) for k, v in value.items()}
    if isinstance(value, str) and value.startswith(("/", ".")) or isinstance(value, Path):
        try:
            return str(Path(value).resolve().relative_to(out.resolve()))
        except ValueError:
            return str(value)
    return value


def _write_status(out: Path, stages: dict[str, Stage], ctx: Context) -> None:
    from .commands._common import write_json

    data = {
        "preset": ctx.preset,
        "stages": [{**s.__dict__, "outputs": _relative(s.outputs, out)} for s in stages.values()],
        "extras": {
            n.split(":", 1)[1]: _relative(s.outputs, out)
            for n, s in stages.items()
            if n.startswith("extra:")
        },
        "bench_out": _relative(str(Path(ctx.cfg.out).resolve()), out),
        "experiment": ctx.experiment,
        "winner": ctx.winner.__dict__ if ctx.winner is not None else None,
    }
    write_json(out / "pipeline.json", data)
