"""The main job, ``uavbench run``: benchmark → winner → trajectory → tracking → one report.

Stages (each records its status in ``DIR/pipeline.json``; a failing stage stops the chain
and the report says what completed):

1. **bench**: the preset's sweep through OMPL's Benchmark (``DIR/bench``: logs,
   ``benchmark.db``, ``config.json``, the statistical report);
2. **select**: the winner by :data:`uavbench.benchmark.select.WINNER_RULE` on the main
   world, and its median-length run's path (``DIR/path.json``);
3. **illustrate**: one illustrative planning run of the winner and of the paper's baseline
   with their trees (paper Figs. 6–7), clearly labelled as single runs;
4. **trajectory**: the hybrid jerk/snap trajectory of the winner's path with the paper's
   parameters, validated (``DIR/trajectory``);
5. **track**: the prescribed-time controller and the baseline, with and without the
   paper's disturbance (``DIR/tracking/<controller>_<disturbance>``);
6. **index**: ``DIR/index.md`` and a self-contained ``DIR/index.html``; every number in
   them is read back from the files above.
"""

from __future__ import annotations

import argparse
import json
import time
import traceback
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

__all__ = ["PRESETS", "Stage", "run_pipeline"]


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


def _quick() -> Preset:
    from .benchmark.config import DEFAULT_PLANNERS, BenchConfig, WorldSpec

    return Preset(
        BenchConfig(
            planners=DEFAULT_PLANNERS,
            runs=20,
            time=1.0,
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


PRESETS = {"quick": _quick, "paper": _paper}

#: Planners drawn in the illustration stage beside the winner (the paper's Figs. 6-7).
ILLUSTRATE = ("PRRTstar+greedy", "BDIPRRTstar+greedy")
ILLUSTRATE_SEED = 1


def illustrate(world_file: Path, names, time_s: float, dest: Path) -> dict[str, str]:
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
    status: str = "pending"  # ok | failed | skipped | pending
    message: str = ""
    seconds: float = 0.0
    outputs: dict[str, str] = field(default_factory=dict)


class StageError(RuntimeError):
    """A stage could not complete; the message says why."""


def bench_config(preset: str, config_file: str | None, out: Path):
    """The chain's sweep: the preset's, or the one in ``config_file`` (which replaces it)."""
    from .benchmark.config import load_config

    cfg = load_config(config_file) if config_file is not None else PRESETS[preset]().main
    return replace(cfg, out=str(out / "bench"))


def extra_configs(preset: str, config_file: str | None, out: Path) -> list[Extra]:
    """The preset's further sweeps (none when a config file replaces the sweep)."""
    if config_file is not None:
        return []
    return [
        replace(e, config=replace(e.config, out=str(out / e.name)))
        for e in PRESETS[preset]().extras
    ]


@dataclass(frozen=True)
class Plan:
    """A validated run: the chain's sweep and worlds, and the extra sweeps with theirs."""

    out: Path
    preset: str
    cfg: Any  # BenchConfig
    worlds: list
    extras: list[Extra]
    extra_worlds: list


def prepare(out: str | Path, preset: str = "quick", config_file: str | None = None) -> Plan:
    """Validate everything before anything is written (bad input raises ``ValueError``)."""
    from .benchmark.runner import validate_sweep

    out = Path(out)
    cfg = bench_config(preset, config_file, out)
    extras = extra_configs(preset, config_file, out)
    return Plan(
        out, preset, cfg, validate_sweep(cfg), extras, [validate_sweep(e.config) for e in extras]
    )


def run_pipeline(
    out: str | Path,
    *,
    preset: str = "quick",
    config_file: str | None = None,
    argv: list[str] | None = None,
) -> int:
    """Validate, then run every stage into ``out``; 0 if all completed, 1 otherwise."""
    return execute(prepare(out, preset, config_file), argv=argv)


def execute(plan: Plan, argv: list[str] | None = None) -> int:
    """Run every stage of a prepared plan; returns 0 if all completed, 1 otherwise."""
    from .benchmark.runner import run_sweep
    from .benchmark.world import save_world

    out, preset, cfg, worlds = plan.out, plan.preset, plan.cfg, plan.worlds
    extras, extra_worlds = plan.extras, plan.extra_worlds
    out.mkdir(parents=True, exist_ok=True)
    names = ["bench", "select", "illustrate", "trajectory", "track"]
    names += [f"extra:{e.name}" for e in extras] + ["index"]
    stages = {n: Stage(n) for n in names}
    ctx: dict[str, Any] = {"cfg": cfg, "worlds": worlds, "out": out, "preset": preset}

    def stage(name, fn) -> bool:
        st = stages[name]
        if any(s.status == "failed" for s in stages.values()):
            st.status, st.message = "skipped", "an earlier stage failed"
            return False
        t0 = time.perf_counter()
        try:
            st.outputs = fn(ctx) or {}
            st.status = "ok"
        except StageError as exc:
            st.status, st.message = "failed", str(exc)
        except Exception as exc:  # any other failure stops the chain, visibly
            st.status = "failed"
            st.message = f"{type(exc).__name__}: {exc}"
            (out / f"{name}.error.txt").write_text(traceback.format_exc())
        st.seconds = time.perf_counter() - t0
        print(
            f"[{name}] {st.status}"
            + (f": {st.message}" if st.message else "")
            + f" ({st.seconds:.1f} s)",
            flush=True,
        )
        return st.status == "ok"

    def do_bench(ctx):
        res = run_sweep(ctx["cfg"], worlds=ctx["worlds"], argv=argv)
        ctx["sweep"] = res
        if res.db is None:
            raise StageError(
                "no experiment completed: "
                + "; ".join(f"{s.planner}: {s.message}" for s in res.failed_shards)
            )

        res.write_report()
        if res.failed_shards:
            raise StageError(f"{len(res.failed_shards)} shard(s) failed (see the bench report)")
        return {"db": str(res.db), "report": str(res.out / "report" / "report.md")}

    def do_select(ctx):
        from .benchmark.report import load_runs
        from .benchmark.select import median_run, pick_winner, run_path

        runs = load_runs(ctx["sweep"].db)
        experiment = ctx["worlds"][0][0]
        r = runs[runs["experiment"] == experiment]
        w = pick_winner(r)
        idx, row = median_run(r, w.planner)
        path = run_path(ctx["cfg"].out, experiment, w.planner, idx)
        world = ctx["worlds"][0][1]
        save_world(world, out / "world.json")  # the flown world, for every later stage
        ctx.update(winner=w, experiment=experiment, world=world, path=path)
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
        from .commands._common import write_json

        write_json(out / "path.json", data)
        if not w.qualified:
            print(f"[select] note: no planner reached 95 % success; {w.planner} is the best")
        return {"path": str(out / "path.json")}

    def do_illustrate(ctx):
        names = [ctx["winner"].planner, *ILLUSTRATE]
        return illustrate(out / "world.json", names, ctx["cfg"].time, out / "illustrate")

    def do_trajectory(ctx):
        from .commands import trajectory as cmd

        tdir = out / "trajectory"
        tdir.mkdir(exist_ok=True)
        world_file = out / "world.json"
        args = argparse.Namespace(
            path=str(out / "path.json"),
            world=str(world_file),
            seed=None,
            cylinders=None,
            dim=ctx["world"].dim,
            out=str(tdir / "traj.json"),
            samples=str(tdir / "traj.csv"),
            sample_dt=0.01,
            plot=str(tdir / "trajectory.png"),
            lambda_snap=1.0,
            lambda_jerk=1.0,
            speed=2.0,
            accel=1.0,
            timing="average",
            solver=None,
            constraints="none",
            order=7,
            max_resolve=10,
        )
        code = cmd.run(args)
        data = json.loads((tdir / "traj.json").read_text())
        if code != 0:
            raise StageError(f"trajectory is {data.get('status')}: {data.get('error') or ''}")
        return {"traj": str(tdir / "traj.json"), "plot": str(tdir / "trajectory.png")}

    def do_track(ctx):
        from .commands import track as cmd

        outputs = {}
        for controller in ("prescribed", "baseline"):
            for dist in (True, False):
                d = out / "tracking" / f"{controller}_{'disturbed' if dist else 'nominal'}"
                args = argparse.Namespace(
                    trajectory=str(out / "trajectory" / "traj.json"),
                    out=str(d),
                    controller=controller,
                    disturbance=dist,
                    duration=None,
                    rate=1000.0,
                )
                cmd.run(args)  # a saturated or diverged flight is a result, reported as such
                if not (d / "metrics.json").exists():
                    raise StageError(f"tracking {controller} wrote no metrics")
                outputs[d.name] = str(d / "metrics.json")
        return outputs

    ok = stage("bench", do_bench)
    ok = ok and stage("select", do_select)
    if ok:
        stage("illustrate", do_illustrate)
        if stages["illustrate"].status == "failed":  # illustration is not part of the chain
            stages["illustrate"].status = "failed (non-blocking)"
    stage("trajectory", do_trajectory)
    stage("track", do_track)
    for extra, ew in zip(extras, extra_worlds, strict=True):

        def do_extra(ctx, extra=extra, ew=ew):

            res = run_sweep(extra.config, worlds=ew, argv=argv)
            if res.db is None:
                raise StageError("no experiment completed")
            if extra.illustrate:  # e.g. the paper's Fig. 6 in the 2-D world
                world_file = res.out / "world.json"
                save_world(ew[0][1], world_file)
                illustrate(world_file, ILLUSTRATE, extra.config.time, res.out / "illustrate")
            res.write_report(title=f"uavbench: {extra.title}")
            return {
                "db": str(res.db),
                "report": str(res.out / "report" / "report.md"),
                "title": extra.title,
            }

        # extras do not depend on the chain: run them even if it stopped
        st = stages[f"extra:{extra.name}"]
        t0 = time.perf_counter()
        try:
            st.outputs = do_extra(ctx)
            st.status = "ok"
        except Exception as exc:
            st.status, st.message = "failed", f"{type(exc).__name__}: {exc}"
        st.seconds = time.perf_counter() - t0
        print(f"[extra:{extra.name}] {st.status} ({st.seconds:.1f} s)", flush=True)
    from .benchmark.report import compact_png
    from .index import write_index

    for png in out.rglob("*.png"):  # the rooms' figures, made small for the index
        compact_png(png)
    stages["index"].status = "ok"  # the page being written reports itself as written
    stages["index"].outputs = {"md": str(out / "index.md"), "html": str(out / "index.html")}
    _write_status(out, stages, ctx)
    try:
        md = write_index(out)
        print(f"[index] ok -> {md}")
    except Exception as exc:
        stages["index"].status = "failed"
        stages["index"].message = f"{type(exc).__name__}: {exc}"
        (out / "index.error.txt").write_text(traceback.format_exc())
        print(f"[index] failed: {stages['index'].message}")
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


def _write_status(out: Path, stages: dict[str, Stage], ctx: dict[str, Any]) -> None:
    from .commands._common import write_json

    data = {
        "preset": ctx.get("preset"),
        "stages": [{**s.__dict__, "outputs": _relative(s.outputs, out)} for s in stages.values()],
        "extras": {
            n.split(":", 1)[1]: _relative(s.outputs, out)
            for n, s in stages.items()
            if n.startswith("extra:")
        },
        "bench_out": _relative(str(Path(ctx["cfg"].out).resolve()), out),
        "experiment": ctx.get("experiment"),
        "winner": ctx["winner"].__dict__ if "winner" in ctx else None,
    }
    write_json(out / "pipeline.json", data)
