"""Plug-ins from installed packages: the example package installed by pip, clashes, breakage.

The example package (``examples/plugin``) is copied under ``tmp_path`` (pip builds in the
source folder) and installed with ``pip install --target`` into a folder that the tests put
on ``sys.path`` or ``PYTHONPATH``: offline (``--no-index``, ``--no-build-isolation``), and
without touching the test environment itself.
"""

from __future__ import annotations

import json
import os
import shutil
import sqlite3
import subprocess
import sys
from contextlib import contextmanager
from pathlib import Path

import pytest

from uavbench.control import registry as controllers
from uavbench.planners import registry

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "plugin"
DIST = "uavbench-example-plugin"


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> Path:
    """A folder holding the installed example plug-in (its dist-info included)."""
    base = tmp_path_factory.mktemp("plugin")
    src = base / "src"
    shutil.copytree(EXAMPLE, src, ignore=shutil.ignore_patterns("build", "*.egg-info"))
    target = base / "site"
    proc = subprocess.run(
        [sys.executable, "-m", "pip", "install", "--quiet", "--no-deps", "--no-index"]
        + ["--no-build-isolation", "--target", str(target), str(src)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert (target / f"{DIST.replace('-', '_')}-0.1.0.dist-info" / "entry_points.txt").exists()
    return target


@contextmanager
def on_path(folder: Path):
    """``folder`` on ``sys.path`` for this process, with fresh plug-in discovery."""
    sys.path.insert(0, str(folder))
    registry.refresh_plugins()
    try:
        yield
    finally:
        sys.path.remove(str(folder))
        for mod in [m for m in sys.modules if m.split(".")[0] in _modules_in(folder)]:
            del sys.modules[mod]
        registry.refresh_plugins()


def _modules_in(folder: Path) -> set[str]:
    return {p.stem for p in folder.iterdir() if not p.name.endswith("-info")}


def uavbench(*args, cwd, pythonpath=None):
    env = dict(os.environ)
    if pythonpath is not None:
        env["PYTHONPATH"] = os.pathsep.join(map(str, pythonpath))
    return subprocess.run(
        [sys.executable, "-m", "uavbench", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=cwd,
        env=env,
        timeout=300,
    )


def test_example_plugin_is_listed_with_its_distribution(site, tmp_path):
    proc = uavbench("planners", "--json", cwd=tmp_path, pythonpath=[site])
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""
    rows = {d["name"]: d for d in json.loads(proc.stdout)}
    d = rows["ExampleRRT"]
    assert (d["language"], d["source"], d["distribution"], d["version"]) == (
        "Python",
        "entry-point",
        DIST,
        "0.1.0",
    )
    params = {p["name"]: p for p in d["params"]}
    assert list(params) == ["range", "goal_bias", "seed"]
    assert params["range"]["type"] == "float" and params["range"]["default"] == 3.0
    assert params["range"]["range"] == "(0.0, inf)" and params["range"]["unit"] == "m"
    assert params["goal_bias"]["range"] == "[0.0, 1.0]"
    text = uavbench("planners", "ExampleRRT+greedy", cwd=tmp_path, pythonpath=[site])
    assert (
        text.returncode == 0
        and "greedy_probe_spacing" in text.stdout
        and "goal_bias" in text.stdout
    )


def test_example_plugin_is_benchmarked_by_name_and_with_greedy(site, tmp_path):
    out = tmp_path / "bench"
    proc = uavbench(
        "bench",
        "--planners",
        "ExampleRRT,ExampleRRT+greedy,ExampleRRT[range=1.5,goal_bias=0.1]",
        "--world",
        "dense2d",
        "--runs",
        2,
        "--time",
        1.0,
        "--out",
        out,
        "--no-report",
        cwd=tmp_path,
        pythonpath=[site],
    )
    assert proc.returncode == 0, proc.stderr
    with sqlite3.connect(out / "benchmark.db") as db:
        rows = db.execute(
            "SELECT p.name, p.settings, r.solved, r.crashed, r.path_points_raw,"
            " r.path_points_greedy FROM runs r JOIN plannerConfigs p ON r.plannerid = p.id"
        ).fetchall()
    by_planner: dict[str, list] = {}
    for name, settings, solved, crashed, raw, greedy in rows:
        by_planner.setdefault(name, []).append((settings, solved, crashed, raw, greedy))
    assert set(by_planner) == {
        "geometric_ExampleRRT",
        "geometric_ExampleRRT+greedy",
        "geometric_ExampleRRT[range=1.5,goal_bias=0.1]",
    }
    for name, runs in by_planner.items():
        assert len(runs) == 2 and all(r[1] == 1 and r[2] == 0 for r in runs), name
        assert "language = Python" in runs[0][0]
    assert all(r[4] <= r[3] for r in by_planner["geometric_ExampleRRT+greedy"])
    assert "range = 1.5" in by_planner["geometric_ExampleRRT[range=1.5,goal_bias=0.1]"][0][0]


def test_example_planner_keeps_the_contract(site):
    from ompl import base as ob

    from uavbench.benchmark.ompl_setup import build_problem
    from uavbench.benchmark.world import default_world

    with on_path(site):
        entry = registry.resolve("ExampleRRT")
        assert (entry.source, entry.distribution, entry.version) == ("entry-point", DIST, "0.1.0")
        assert registry.resolve("ExampleRRT+greedy").inner is entry
        with pytest.raises(ValueError, match=r"planner ExampleRRT: param 'range': must be \(0.0"):
            registry.check_params("ExampleRRT", {"range": "-1"})
        problem = build_problem(default_world("dense2d"))
        paths = []
        try:
            for _ in range(2):  # the same seed gives the same path, in one process
                planner = registry.allocate("ExampleRRT", problem.si, {"seed": 5})
                problem.ss.setPlanner(planner)
                problem.ss.setup()
                status = problem.ss.solve(2.0)
                assert status.getStatus() == ob.PlannerStatus.EXACT_SOLUTION
                paths.append(planner.solution_points().tolist())
                st = planner.stats()
                assert st["segment_checks"] > 0 and st["graph_states"] == st["nodes_a"] > 1
                assert planner.progress()[0][1] == pytest.approx(st["first_solution_length"])
                problem.ss.clear()
        finally:
            problem.close()
        assert paths[0] == paths[1]


def test_example_controller_plugin(site):
    with on_path(site):
        ctrl = controllers.make_controller("example_stiff")
        assert "example_stiff" in controllers.known_controllers(plugins=True)
        p = ctrl.params
        hover = [0.0] * 15
        ref = [[0.0, 0.0, 0.0, 0.0]] + [[0.0] * 4 for _ in range(4)]
        cmd = ctrl(0.0, hover, ref)
        assert cmd.thrust_n == pytest.approx(p.mass_kg * p.gravity_mps2)
        # 1 m below the reference: the stiff gain asks for 4 m/s² more thrust, the baseline 2
        below = [0.0, 0.0, -1.0] + [0.0] * 12
        m, g = p.mass_kg, p.gravity_mps2
        assert ctrl(0.0, below, ref).thrust_n == pytest.approx(m * (g + 4.0))
        base = controllers.make_controller("baseline")
        assert base(0.0, below, ref).thrust_n == pytest.approx(m * (g + 2.0))
    with pytest.raises(controllers.UnknownControllerError, match="unknown controller"):
        controllers.make_controller("example_stiff")


def _fake_distribution(folder: Path, name: str, version: str, entry_points: str, **modules):
    info = folder / f"{name}-{version}.dist-info"
    info.mkdir(parents=True)
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {name}\nVersion: {version}\n")
    (info / "entry_points.txt").write_text(entry_points)
    for mod, text in modules.items():
        (folder / f"{mod}.py").write_text(text)


GOOD_PLANNER = """
from ompl import geometric as og


class Renamed(og.RRTConnect):
    '''OMPL's RRTConnect under another name.'''
"""


@pytest.fixture
def bad_plugins(tmp_path) -> Path:
    folder = tmp_path / "site"
    _fake_distribution(
        folder,
        "fakeplug",
        "1.0",
        "[uavbench.planners]\n"
        "RRTstar = fakeplug_good:Renamed\n"
        "Broken = fakeplug_broken:Planner\n"
        "NotAPlanner = fakeplug_good:og\n"
        "Shared = fakeplug_good:Renamed\n"
        "Renamed = fakeplug_good:Renamed\n"
        "[uavbench.controllers]\n"
        "baseline = fakeplug_good:Renamed\n",
        fakeplug_good=GOOD_PLANNER,
        fakeplug_broken="raise ImportError('needs a library that is not installed')\n",
    )
    _fake_distribution(
        folder, "otherplug", "2.5", "[uavbench.planners]\nShared = fakeplug_good:Renamed\n"
    )
    return folder


def test_clashing_duplicate_and_broken_plugins_are_refused_alone(bad_plugins):
    with on_path(bad_plugins):
        assert registry.resolve("RRTstar").source == "ompl"  # the built-in keeps its name
        problems = registry.plugin_problems()
        assert any(
            "plug-in 'RRTstar' of fakeplug 1.0: refused, 'RRTstar' is a built-in name" in p
            for p in problems
        )
        assert any("'Shared': refused, declared by both" in p for p in problems)
        with pytest.raises(registry.UnknownPlannerError) as info:
            registry.resolve("Broken")
        msg = str(info.value)
        assert "fakeplug 1.0" in msg and "ImportError: needs a library" in msg and "\n" not in msg
        with pytest.raises(registry.UnknownPlannerError, match="declared by both"):
            registry.resolve("Shared")
        with pytest.raises(registry.UnknownPlannerError, match="not an ompl.base.Planner"):
            registry.resolve("NotAPlanner")
        good = registry.resolve("Renamed")  # the rest of the same distribution still works
        assert (good.language, good.source, good.distribution) == ("C++", "entry-point", "fakeplug")
        assert registry.resolve("Renamed+greedy").language_text == "Python around C++"
        names = [e.name for e in registry.all_entries()]
        assert "Renamed" in names and "Broken" not in names and "RRTConnect" in names
        assert any("'Broken'" in p for p in registry.plugin_problems())
        with pytest.raises(controllers.UnknownControllerError, match="unknown controller 'nope'"):
            controllers.make_controller("nope")
        assert controllers.make_controller("baseline").name == "baseline"
        assert any("'baseline'" in p for p in controllers._plugins().problems)


def test_cli_reports_broken_plugins_on_one_line_each(bad_plugins, tmp_path):
    proc = uavbench("planners", cwd=tmp_path, pythonpath=[bad_plugins])
    assert proc.returncode == 0
    warnings = proc.stderr.strip().splitlines()
    assert all(w.startswith("uavbench planners: warning: plug-in ") for w in warnings)
    assert {w.split("'")[1] for w in warnings} == {"RRTstar", "Shared", "Broken", "NotAPlanner"}
    assert "Renamed  [C++; plug-in from fakeplug 1.0]" in proc.stdout
    bench = uavbench(
        "bench",
        "--planners",
        "RRTConnect,Broken",
        "--out",
        tmp_path / "b",
        cwd=tmp_path,
        pythonpath=[bad_plugins],
    )
    assert bench.returncode == 2
    lines = bench.stderr.strip().splitlines()
    assert len(lines) == 1 and "fakeplug 1.0" in lines[0] and "ImportError" in lines[0]
    assert not (tmp_path / "b").exists()
