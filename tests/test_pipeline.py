"""``uavbench run`` end to end on a small world: files, numbers read back, HTML with images."""

import json
import re
import sqlite3

import numpy as np
import pytest

from uavbench.benchmark.report import load_runs
from uavbench.benchmark.select import pick_winner
from uavbench.benchmark.world import Cylinder, CylinderWorld, save_world
from uavbench.pipeline import run_pipeline


def small_world() -> CylinderWorld:
    rng = np.random.default_rng(4)
    cyl = []
    while len(cyl) < 25:
        x, y, r = rng.uniform(0, 40), rng.uniform(0, 40), rng.uniform(0.8, 1.5)
        if min(np.hypot(x - 4, y - 4), np.hypot(x - 34, y - 34)) > r + 3:
            cyl.append(Cylinder(float(x), float(y), float(r), 0.0, 15.0))
    return CylinderWorld((0, 0, 0), (40, 40, 15), tuple(cyl), (4, 4, 3), (34, 34, 10), name="small")


#: the tiny preset's budget per run (checks) and its generous time cap (s)
BUDGET, CAP_S = 20_000, 30.0


def tiny_presets(world_file):
    """A tiny preset: the chain on a small world, plus a 2-D and a densities sweep."""
    from uavbench.benchmark.config import BenchConfig, WorldSpec
    from uavbench.pipeline import Extra, Preset

    common = dict(runs=2, time=CAP_S, budget_checks=BUDGET, workers=2)
    main = BenchConfig(
        planners=("RRTConnect+greedy", "BDIPRRTstar+greedy"),
        worlds=(WorldSpec("file", str(world_file)),),
        **common,
    )
    two_d = BenchConfig(
        planners=("PRRTstar", "BDIPRRTstar+greedy"),
        worlds=(WorldSpec("seed", 0, 30, 2),),
        **common,
    )
    dens = BenchConfig(
        planners=("BDIPRRTstar+greedy", "RRTConnect"),
        worlds=tuple(WorldSpec("seed", s, n, 3) for n in (60, 100) for s in (0, 1)),
        **common,
    )
    return {
        "tiny": lambda: Preset(
            main, (Extra("paper_2d", "2-D", two_d), Extra("densities", "Densities", dens))
        )
    }


@pytest.fixture(scope="module")
def world_file(tmp_path_factory):
    wf = tmp_path_factory.mktemp("world") / "small.json"
    save_world(small_world(), wf)
    return wf


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory, world_file):
    out = tmp_path_factory.mktemp("run") / "out"
    code = run_pipeline(out, preset="tiny", presets=tiny_presets(world_file))
    return out, code


@pytest.fixture(scope="module")
def second_run_dir(tmp_path_factory, world_file):
    out = tmp_path_factory.mktemp("again") / "out"
    code = run_pipeline(out, preset="tiny", presets=tiny_presets(world_file))
    return out, code


#: a number followed by a time unit ("0.31 s", "12 s)")
_SECONDS = re.compile(r"[-+]?\d[\d.]*(?:e[-+]?\d+)?\s?s\b")
#: a column or row label that names a time (its numbers may differ between runs)
_TIME_LABEL = re.compile(r"\(s\)|\btime\b|seconds|wall|\bt first\b", re.IGNORECASE)


def _comparable(md: str) -> list[str]:
    """The index with every time masked: what must be identical between two runs."""
    lines, header = [], None
    for line in md.splitlines():
        if not line.startswith("|"):
            header = None
            if re.search(r"\btimes?\b", line) and not line.startswith(("#", "!", "*")):
                # a statement on times: its numbers and its verdict may differ
                line = re.sub(r"\d[\d.]*(?:e[-+]?\d+)?", "<n>", line)
                line = re.sub(r"differs from|is consistent with", "<verdict>", line)
            lines.append(_SECONDS.sub("<s>", line))
            continue
        cells = [c.strip() for c in line.strip("|").split("|")]
        if header is None:
            header = cells
            lines.append(line)
            continue
        if set(line) <= set("|-"):
            lines.append(line)
            continue
        if _TIME_LABEL.search(cells[0]):  # a row that is a time (e.g. "solve time (s)")
            continue
        keep = [c for h, c in zip(header, cells, strict=False) if not _TIME_LABEL.search(h)]
        lines.append("| " + " | ".join(_SECONDS.sub("<s>", c) for c in keep) + " |")
    return lines


def test_two_runs_give_the_same_index_apart_from_times(run_dir, second_run_dir):
    (a, code_a), (b, code_b) = run_dir, second_run_dir
    assert code_a == code_b == 0
    la = _comparable((a / "index.md").read_text())
    lb = _comparable((b / "index.md").read_text())
    numbers = [ln for ln in la if re.search(r"\d\.\d", ln)]
    assert len(numbers) > 30  # lengths, clearances, tracking errors survive the masking
    assert la == lb, [(x, y) for x, y in zip(la, lb, strict=False) if x != y][:5]
    for f in ("path.json", "trajectory/traj.json"):
        ja, jb = json.loads((a / f).read_text()), json.loads((b / f).read_text())
        ja.pop("solve_time_s", None), jb.pop("solve_time_s", None)
        assert ja.get("waypoints") == jb.get("waypoints")
    assert (a / "tracking" / "prescribed_nominal" / "track.csv").read_bytes() == (
        b / "tracking" / "prescribed_nominal" / "track.csv"
    ).read_bytes()


def test_every_output_exists(run_dir):
    out, code = run_dir
    status = json.loads((out / "pipeline.json").read_text())
    assert code == 0, status
    for rel in (
        "index.md",
        "index.html",
        "path.json",
        "bench/benchmark.db",
        "bench/config.json",
        "bench/logs/small.log",
        "bench/report/report.md",
        "trajectory/traj.json",
        "trajectory/traj.csv",
        "trajectory/trajectory.png",
    ):
        assert (out / rel).is_file(), rel
    for d in (
        "prescribed_disturbed",
        "prescribed_nominal",
        "baseline_disturbed",
        "baseline_nominal",
    ):
        for f in ("track.csv", "metrics.json", "tracking.png"):
            assert (out / "tracking" / d / f).is_file(), (d, f)
    assert [s["status"] for s in status["stages"]] == ["ok"] * 8
    for extra in ("paper_2d", "densities"):
        assert (out / extra / "benchmark.db").is_file()
        assert (out / extra / "report" / "report.md").is_file()


def test_numbers_in_the_index_come_from_the_files(run_dir):
    out, _ = run_dir
    md = (out / "index.md").read_text()
    runs = load_runs(out / "bench" / "benchmark.db")
    w = pick_winner(runs)
    path = json.loads((out / "path.json").read_text())
    assert path["planner"] == w.planner and f"**{w.planner}**" in md
    for planner, r in runs.groupby("planner"):
        assert f"| {planner} |" in md
        assert f"| {int(r['ok'].sum())}/{len(r)} |" in md
    with sqlite3.connect(out / "bench" / "benchmark.db") as conn:
        ids = [r[0] for r in conn.execute("SELECT id FROM runs")]
    assert path["run_id"] in ids
    assert "Table 1: mean length, BDIPRRTstar+greedy / P-RRT*" in md  # the 2-D table
    assert "| BDIPRRTstar+greedy | 60 | 2 |" in md  # the densities table
    traj = json.loads((out / "trajectory" / "traj.json").read_text())
    assert f"| status | {traj['status']} |" in md
    assert f"| max speed (m/s) | {traj['max_speed_mps']:.4g} |" in md
    for d in (out / "tracking").iterdir():
        m = json.loads((d / "metrics.json").read_text())
        dist = re.escape(m["disturbance_label"])
        lead = rf"\| {m['controller']} \| {dist} \| {m['limits_name']} \|"
        row = re.search(lead + r" (\w+) \| ([^|]*) \| ([^|]+) \|", md)
        assert row, d.name
        assert row.group(1) == m["status"]
        assert row.group(2).strip() == m["reason"]
        assert row.group(3).strip() == f"{m['rmse_position_m']:.3g}"


def test_html_is_self_contained_with_every_image(run_dir):
    out, _ = run_dir
    md = (out / "index.md").read_text()
    images = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", md)
    assert len(images) >= 6
    for rel in images:
        assert (out / rel).is_file(), rel
    html = (out / "index.html").read_text()
    assert html.count("<img ") == len(images)
    assert html.count('src="data:image/png;base64,') == len(images)
    assert "<table>" in html and "</html>" in html


def test_a_moved_run_folder_still_reads(run_dir, tmp_path):
    """No file of a run names the folder's absolute path; a moved copy still resolves."""
    import shutil

    out, _ = run_dir
    moved = tmp_path / "elsewhere" / "run"
    shutil.copytree(out, moved)
    old = str(out.resolve())
    texts = [p for p in moved.rglob("*") if p.suffix in (".json", ".md", ".html", ".log", ".txt")]
    assert len(texts) > 20
    for p in texts:
        assert old not in p.read_text(errors="replace"), p.relative_to(moved)
    md = (moved / "index.md").read_text()
    for rel in re.findall(r"\]\(([^)]+)\)", md):  # images and links
        assert (moved / rel).exists(), rel
    status = json.loads((moved / "pipeline.json").read_text())
    assert (moved / status["bench_out"] / "benchmark.db").is_file()
    traj = json.loads((moved / "trajectory" / "traj.json").read_text())
    assert (moved / "trajectory" / traj["path_file"]).is_file()
    for m in (moved / "tracking").glob("*/metrics.json"):
        assert (m.parent / json.loads(m.read_text())["trajectory"]).is_file()
    from uavbench.index import write_index

    write_index(moved)  # the index rebuilds from the moved files alone
    assert (moved / "index.md").read_text().count("|") > 100
