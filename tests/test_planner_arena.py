"""Our benchmark databases in Planner Arena 1.0.1: the tables it reads, and every tab in Chromium.

One small sweep (C++ and Python planners, OMPL's path simplification on) feeds every test.
The schema test's expectations come from plannerarena's source (``database.py``,
``performance.py``, ``progress.py``, ``regression.py``, ``widgets.py``); the browser test
runs Planner Arena's own Shiny app on 127.0.0.1 and drives it with the system Chromium.
"""

from __future__ import annotations

import math
import os
import shutil
import socket
import sqlite3
import subprocess
import sys
import time
import urllib.request
from pathlib import Path
from urllib.parse import urlparse

import numpy as np
import pandas as pd
import pytest

from uavbench.benchmark.config import load_config
from uavbench.benchmark.database import (
    OMPL_EXPERIMENT_COLUMNS,
    PARAMETERS_TABLE,
    experiment_parameters,
)
from uavbench.benchmark.instrument import RunRecord
from uavbench.benchmark.report import load_runs
from uavbench.benchmark.runner import run_sweep
from uavbench.benchmark.worker import MIN_GRID_STEPS, MIN_SOLVED_TIMES, _progress_rows

PLANNERS = ["RRTConnect", "InformedRRTstar", "BDIPRRTstar+greedy"]
PYTHON_PLANNERS = ["BDIPRRTstar+greedy"]
FIRST_SOLUTION_PLANNERS = ["RRTConnect", "BDIPRRTstar+greedy"]
TIME_LIMIT = 0.3  # s
RUNS = 3
CHROMIUM = Path("/usr/bin/chromium")
#: progress times are stored rounded to 1e-9 s
TIME_TOL = 1e-6
#: how long one Planner Arena interaction may take on a loaded 2-core machine (ms): a
#: safety bound on waiting, not a measurement
UI_TIMEOUT_MS = 90_000
SERVER_START_TIMEOUT_S = 60.0
#: an interaction is over when Shiny has been idle this long (ms)
QUIET_MS = 500

#: Columns Planner Arena reads, by table, with the kind it needs ("int", "real", "num",
#: "text"), from plannerarena 1.0.1: database.py (joins runs to plannerConfigs and
#: experiments, casts experiments.version to an enum, replaces name prefixes), performance.py
#: (joins runs.status to enums.value), progress.py (joins progress.runid to runs.id).
ARENA_COLUMNS = {
    "experiments": {
        "id": "int",
        "name": "text",
        "totaltime": "real",
        "timelimit": "real",
        "memorylimit": "real",
        "runcount": "int",
        "version": "text",
        "hostname": "text",
        "cpuinfo": "text",
        "date": "text",
        "seed": "text",
        "setup": "text",
    },
    "plannerConfigs": {"id": "int", "name": "text", "settings": "text"},
    "enums": {"name": "text", "value": "int", "description": "text"},
    "runs": {"id": "int", "experimentid": "int", "plannerid": "int", "status": "int"},
    "progress": {"runid": "int", "time": "real", "best_cost": "real"},
}


@pytest.fixture(scope="module")
def bench(tmp_path_factory):
    """dense250 x (2 C++, 1 Python planner) x 3 runs x 0.3 s, with simplification."""
    out = tmp_path_factory.mktemp("arena")
    cfg = load_config(
        planners=PLANNERS,
        runs=RUNS,
        time=TIME_LIMIT,
        workers=2,
        simplify=True,
        out=str(out / "bench"),
    )
    res = run_sweep(cfg, show_progress=False)
    assert res.db is not None and not res.failed_shards
    return res


def test_every_column_planner_arena_reads_is_present_and_typed(bench):
    with sqlite3.connect(bench.db) as conn:
        for table, cols in ARENA_COLUMNS.items():
            frame = pd.read_sql(f"SELECT * FROM {table}", conn, coerce_float=False)
            assert len(frame), table
            for col, kind in cols.items():
                assert col in frame, f"{table}.{col}"
                stored = {
                    type(v).__name__
                    for (v,) in conn.execute(f'SELECT "{col}" FROM {table}')
                    if v is not None
                }
                allowed = {"int": {"int"}, "real": {"float", "int"}, "text": {"str"}}[kind]
                assert stored and stored <= allowed, (table, col, stored)
        # Planner Arena's attributes are runs.columns[3:] (after the three ids): every one
        # must be numeric, or its box plot fails
        run_cols = [r[1] for r in conn.execute("PRAGMA table_info(runs)")]
        assert run_cols[:3] == ["id", "experimentid", "plannerid"]
        for col in run_cols[3:]:
            stored = {type(v).__name__ for (v,) in conn.execute(f'SELECT "{col}" FROM runs')}
            assert stored <= {"int", "float", "NoneType"}, (col, stored)
        # progress attributes are progress.columns[2:]: the best cost and the cumulative
        # checks, both numeric (Planner Arena smooths each over time)
        assert [r[1] for r in conn.execute("PRAGMA table_info(progress)")] == [
            "runid",
            "time",
            "best_cost",
            "checks",
        ]
        # every experiment column after OMPL's twelve is a "problem parameter" whose
        # filter breaks the Progress tab: there are none
        exp_cols = [r[1] for r in conn.execute("PRAGMA table_info(experiments)")]
        assert tuple(exp_cols) == OMPL_EXPERIMENT_COLUMNS
        statuses = {v for (v,) in conn.execute("SELECT DISTINCT status FROM runs")}
        labels = dict(conn.execute("SELECT value, description FROM enums WHERE name='status'"))
    assert statuses <= set(labels)
    assert labels[8] == "Abort" and labels[9] == "Infeasible"
    assert all(d != "Unknown status" for v, d in labels.items() if v != 0)

    # and Planner Arena's own loader, the joins it makes and the names it shows
    from plannerarena.database import load_database

    data = load_database(bench.db)
    assert data["parameters"] == []
    assert len(data["runs"]) == len(PLANNERS) * RUNS  # every run joined its planner, world
    assert set(data["runs"]["planner"].cast(str)) == set(PLANNERS)
    assert data["progress"].columns == ["runid", "time", "best cost", "checks"]
    attrs = set(data["attributes"])
    for col in ("checks", "state checks", "segment checks", "exact clearance"):
        assert col in attrs
    # "include results after simplification" pairs "X" with "simplified X"
    for col in ("solution length", "exact clearance", "exactly valid"):
        assert "simplified " + col in attrs


def test_experiment_parameters_live_in_a_side_table(bench):
    with sqlite3.connect(bench.db) as conn:
        params = experiment_parameters(conn)
        sql = conn.execute(
            "SELECT e.name, p.world_name, p.cylinders FROM experiments e"
            f" JOIN {PARAMETERS_TABLE} p ON p.experimentid = e.id"
        ).fetchall()
    assert sql == [("dense250", "dense250", 250)]
    assert set(params.columns) >= {
        "experimentid",
        "world_name",
        "world_seed",
        "cylinders",
        "dimension",
        "uav_radius",
        "safety_margin",
        "straight_line",
    }
    runs = load_runs(bench.db)
    assert (runs["cylinders"] == 250).all() and (runs["dimension"] == 3).all()
    assert np.isfinite(runs["rel_straight"]).any()


def test_experiment_parameters_read_from_ompl_s_own_layout(bench, tmp_path):
    """A database built by OMPL's reader alone (parameters in ``experiments``) reads the same."""
    import contextlib
    import io

    from ompl.tools import readBenchmarkLog

    plain = tmp_path / "ompl_only.db"
    logs = sorted((Path(bench.out) / "logs").glob("*.log"))
    with contextlib.redirect_stdout(io.StringIO()):
        readBenchmarkLog(str(plain), [str(p) for p in logs], False)
    with sqlite3.connect(plain) as a, sqlite3.connect(bench.db) as b:
        ours, theirs = experiment_parameters(b), experiment_parameters(a)
    pd.testing.assert_frame_equal(ours[sorted(ours)], theirs[sorted(theirs)])


def test_checks_are_state_plus_segment_checks(bench):
    runs = load_runs(bench.db)
    assert (runs["checks"] == runs["state_checks"] + runs["segment_checks"]).all()
    # the reason for the column: OMPL's Informed RRT* tests samples through segments only
    inf = runs[runs["planner"] == "InformedRRTstar"]
    assert (inf["state_checks"] <= 1).all() and (inf["checks"] > 100).all()


def test_simplified_columns_describe_the_simplified_path(bench):
    runs = load_runs(bench.db)
    ok = runs[runs["ok"]]
    assert len(ok)
    assert (ok["simplified_solution_length"] <= ok["solution_length"] + 1e-9).all()
    assert (ok["simplified_exactly_valid"] == 1).all()
    assert (ok["simplified_exact_clearance"] >= 0).all()


def test_progress_of_first_solution_planners_reaches_the_time_limit(bench):
    runs = load_runs(bench.db)
    with sqlite3.connect(bench.db) as conn:
        progress = pd.read_sql("SELECT runid, time, best_cost FROM progress", conn)
    grids, stops = {}, []
    for _, run in runs.iterrows():
        rows = progress[progress["runid"] == run["id"]].sort_values("time")
        grids[run["id"]] = rows["time"].to_numpy()
        if run["planner"] not in FIRST_SOLUTION_PLANNERS:
            continue
        stops.append(run["time"])
        assert abs(rows["time"].max() - TIME_LIMIT) < TIME_TOL
        after = rows[rows["time"] >= run["time"] - TIME_TOL]["best_cost"]
        assert after.notna().all() and after.nunique() == 1, "best cost holds after the stop"
        assert abs(after.iloc[-1] - run["solution_length"]) < 1e-3 * run["solution_length"]
    assert min(stops) < TIME_LIMIT / 2, "first-solution planners stop early"
    # the grid every run shares: MIN_GRID_STEPS even steps to the time limit
    grid = np.linspace(0.0, TIME_LIMIT, MIN_GRID_STEPS + 1)
    for rid, times in grids.items():
        on_grid = np.isclose(times[:, None], grid[None, :], atol=TIME_TOL).any(axis=0)
        assert on_grid.all(), rid


def _rows(rec: RunRecord, interval: float, horizon: float) -> tuple[list[float], list[float]]:
    rows = _progress_rows(rec, interval=interval, horizon=horizon)
    times = [float(r["time REAL"]) for r in rows]
    costs = [float(r["best cost REAL"]) if r["best cost REAL"] else math.nan for r in rows]
    assert times == sorted(times) and times[0] == 0.0 and times[-1] == horizon
    return times, costs


def test_progress_rows_grid_and_events():
    # an early first solution (3.1 ms, off the 1.5 ms grid); 0.102 s is on it (68 steps)
    rec = RunRecord(events=[(0.0031, 20.0), (0.102, 15.0)], solve_time=0.11)
    times, costs = _rows(rec, interval=0.05, horizon=0.3)
    # the shared grid + the off-grid event + the run's end (0.11 s, its final effort)
    assert len(times) == MIN_GRID_STEPS + 1 + 1 + 1 and 0.11 in times
    assert math.isnan(costs[0]) and costs[times.index(0.0031)] == 20.0
    assert costs[times.index(0.102) - 1] == 20.0
    assert all(c == 15.0 for t, c in zip(times, costs, strict=True) if t >= 0.102)
    # a long horizon follows the interval (coarser than MIN_GRID_STEPS would be)
    times, costs = _rows(RunRecord(), interval=0.05, horizon=20.0)
    assert len(times) == 401 and all(math.isnan(c) for c in costs)


def test_progress_rows_after_a_late_first_solution():
    """A run solved late still has MIN_SOLVED_TIMES rows with a cost (smoothable alone),
    and no more than it needs: the shared grid's rows after its solution, topped up with
    evenly spaced times of its own."""
    grid = np.linspace(0.0, 1.0, MIN_GRID_STEPS + 1)
    # 0.5 and 0.75 are grid times, where an even split of the rest falls on the grid
    for first in (0.0123, 0.5, 0.75, 0.97, 0.99987):
        times, costs = _rows(RunRecord(events=[(first, 7.0)]), interval=0.05, horizon=1.0)
        solved = [t for t, c in zip(times, costs, strict=True) if c == 7.0]
        assert solved[0] == first and MIN_SOLVED_TIMES <= len(solved) <= MIN_SOLVED_TIMES + 1
        assert all(math.isnan(c) for t, c in zip(times, costs, strict=True) if t < first)
        assert np.isclose(grid[:, None], times, atol=1e-9).any(axis=1).all()  # shared grid
        own = sorted(set(solved) - {round(float(t), 9) for t in grid} - {first})
        if len(own) > 1:  # on one even split of the rest (some of it on the grid)
            rest = np.array(own) - first
            step = rest[-1] / round(rest[-1] / np.diff(rest).min())
            assert np.allclose(rest / step, np.round(rest / step), atol=0.01), first


def _loess_errors(records: list[RunRecord], horizon: float) -> list[str]:
    """Planner Arena's progress fits over one planner's runs (best cost, checks): what
    fails (plotnine's geom_smooth(method="loess", span=0.1) is scikit-misc's loess)."""
    loess = pytest.importorskip("skmisc.loess").loess
    errors = []
    for attr in ("best cost REAL", "checks INTEGER"):
        pts = [
            (float(r["time REAL"]), float(r[attr]))
            for rec in records
            for r in _progress_rows(rec, interval=0.05, horizon=horizon)
            if r[attr]
        ]
        x, y = np.array(pts).T
        try:
            fit = loess(x, y, span=0.1)
            fit.fit()
        except ValueError as exc:
            errors.append(f"{attr}: {exc}")
    return errors


def test_planner_arena_can_smooth_a_recorded_sweep_that_once_failed():
    """Three 0.3 s RRTConnect runs solved at 7, 11 and 16 ms: with 50-row minimums one run
    had an own grid, 198 rows at 101 times, and loess's k-d tree ran out of its 200 cells
    ("k-d tree limited by memory. ncmax= 200") in Planner Arena's Progress tab."""
    records = [
        RunRecord(events=[(t, c)], solve_time=t, effort=[(t, 900)])
        for t, c in [(0.011370, 101.2), (0.007173, 99.7), (0.016174, 104.9)]
    ]
    assert _loess_errors(records, 0.3) == []


def test_planner_arena_can_smooth_random_planners():
    """Seeded random planners (1 to 12 runs, first solutions early to late, unsolved runs,
    improvements): every fit Planner Arena makes succeeds. ``benchmarks/bench_planner_arena.py``
    runs a wider model of the same kind at scale."""
    rng = np.random.default_rng(7)
    failed = []
    for trial in range(40):
        runs = int(rng.choice([1, 2, 3, 5, 12]))
        horizon = float(rng.choice([0.3, 1.0, 10.0]))
        typical = math.exp(rng.uniform(math.log(1e-3), math.log(0.98)))
        records = []
        for j in range(runs):
            if j and rng.random() < 0.3:
                records.append(RunRecord(solve_time=horizon, effort=[(horizon, 5000)]))
                continue
            t0 = horizon * min(0.999, typical * rng.uniform(0.5, 1.5))
            events = [(t0, 120.0)]
            if trial % 2:  # an optimising planner: five improvements after the first
                later = np.sort(rng.uniform(t0, horizon, 5))
                events += [(float(t), 119.0 - k) for k, t in enumerate(later)]
            records.append(RunRecord(events=events, solve_time=t0, effort=[(t0, 4000)]))
        failed += [f"{trial}: {e}" for e in _loess_errors(records, horizon)]
    assert failed == []


# ---------------------------------------------------------------------------- in Chromium

#: Recorded in the page before its own scripts run: every output value and error Shiny
#: receives, every notification shown (they vanish after 5 s), busy/idle transitions.
_RECORDER = """
window.__arena = {values: {}, errors: [], notes: [], busy: false, changed: performance.now()};
window.__arenaState = () => {
  const a = window.__arena;
  return {...a, notes: a.notes.map((e) => e.textContent)};
};
new MutationObserver((muts) => {
  for (const m of muts) for (const n of m.addedNodes) {
    if (n.nodeType !== 1) continue;
    const sel = '.shiny-notification';
    // the element itself: its text is filled in after it is added, and it is removed later
    for (const e of n.matches(sel) ? [n] : n.querySelectorAll(sel)) window.__arena.notes.push(e);
  }
}).observe(document, {childList: true, subtree: true});
document.addEventListener('DOMContentLoaded', () => {
  const a = window.__arena, $ = window.jQuery;
  $(document).on('shiny:value', (e) => {
    if (e.value !== null && e.value !== undefined) a.values[e.name] = (a.values[e.name] || 0) + 1;
  });
  $(document).on('shiny:error', (e) => a.errors.push(e.name + ': ' + (e.error && e.error.message)));
  $(document).on('shiny:busy', () => { a.busy = true; a.changed = performance.now(); });
  $(document).on('shiny:idle', () => { a.busy = false; a.changed = performance.now(); });
});
"""

SINGLE_VERSION_WARNING = "Need data for more than 1 version of OMPL"


class Arena:
    """Planner Arena in one Chromium page, with the checks every step shares."""

    def __init__(self, page, server_log: Path) -> None:
        self.page = page
        self.server_log = server_log
        self.notes_checked = 0  # notifications already judged

    def _counts(self) -> dict[str, int]:
        # before the first page load there is nothing (about:blank has no recorder)
        return self.page.evaluate("() => (window.__arena ? {...window.__arena.values} : {})")

    def act(self, action, outputs: list[str], note: str | None = None) -> None:
        """Do ``action``; wait for a new value of each output (and the notification
        ``note``, the only one allowed), then for Shiny to be idle; check the page."""
        from playwright.sync_api import TimeoutError as PlaywrightTimeout

        before = self._counts()
        action()
        try:
            self.page.wait_for_function(
                """([ids, before, quiet, note, seen]) => {
                    const a = window.__arena;
                    if (!a) return false;
                    if (a.errors.length) return true;
                    const fresh = ids.every((id) => (a.values[id] || 0) > (before[id] || 0));
                    const noted =
                        !note || a.notes.slice(seen).some((n) => n.textContent.includes(note));
                    return fresh && noted && !a.busy && performance.now() - a.changed > quiet;
                }""",
                arg=[outputs, before, QUIET_MS, note, self.notes_checked],
                timeout=UI_TIMEOUT_MS,
            )
        except PlaywrightTimeout:
            self.check(note)  # an error or notification explains it best
            state = self.page.evaluate("() => window.__arenaState()")
            self.page.screenshot(path=str(self.server_log.with_name("timeout.png")))
            pytest.fail(f"waited for new {outputs} (note {note!r}); page: {state}")
        self.check(note)

    def settle(self) -> None:
        """Wait until Shiny has been idle for a while, then check the page."""
        self.page.wait_for_function(
            "([quiet]) => !window.__arena.busy"
            " && performance.now() - window.__arena.changed > quiet",
            arg=[QUIET_MS],
            timeout=UI_TIMEOUT_MS,
        )
        self.check()

    def check(self, allowed_note: str | None = None) -> None:
        state = self.page.evaluate("() => window.__arenaState()")
        dom_errors = self.page.locator(".shiny-output-error").all_inner_texts()
        notes = state["notes"][self.notes_checked :]
        self.notes_checked = len(state["notes"])
        notes = [n for n in notes if not (allowed_note and allowed_note in n)]
        problems = state["errors"] + dom_errors + notes
        if problems:
            log = self.server_log.read_text(errors="replace")[-3000:]
            pytest.fail(f"Planner Arena shows {problems}\n--- server log tail ---\n{log}")

    def tab(self, value: str, outputs: list[str], note: str | None = None) -> None:
        self.act(lambda: self.page.click(f'a.nav-link[data-value="{value}"]'), outputs, note)

    def image(self, output: str) -> str:
        """The PNG a plot output shows (fails, with the output's HTML, if there is none)."""
        img = self.page.locator(f"#{output} img")
        src = (img.get_attribute("src") or "") if img.count() else ""
        if not src.startswith("data:image/png"):
            self.page.screenshot(path=str(self.server_log.with_name("no-image.png")))
            html = self.page.locator(f"#{output}").evaluate("e => e.outerHTML")[:2000]
            pytest.fail(f"{output} shows no plot: {html}")
        return src


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def arena_server(bench, chromium, tmp_path):
    """Planner Arena's own app over the bench database, on a free 127.0.0.1 port."""
    port = _free_port()
    log = tmp_path / "shiny.log"
    env = dict(os.environ, DATABASE=str(bench.db), HOME=str(tmp_path), MPLBACKEND="Agg")
    with log.open("w") as out:
        proc = subprocess.Popen(
            [sys.executable, "-m", "shiny", "run", "--host", "127.0.0.1", "--port", str(port)]
            + ["plannerarena.app:app"],
            stdout=out,
            stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL,
            cwd=tmp_path,
            env=env,
        )
    url = f"http://127.0.0.1:{port}/"
    try:
        deadline = time.monotonic() + SERVER_START_TIMEOUT_S
        while True:
            try:
                with urllib.request.urlopen(url, timeout=2) as r:
                    if r.status == 200:
                        break
            except OSError:
                pass
            if proc.poll() is not None or time.monotonic() > deadline:
                pytest.fail(f"Planner Arena did not start:\n{log.read_text()[-3000:]}")
            time.sleep(0.2)
        yield url, log
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


@pytest.fixture
def chromium() -> Path:
    """The system Chromium, or a skip that says what is missing (shown by ``-ra``)."""
    if not CHROMIUM.exists() or shutil.which(str(CHROMIUM)) is None:
        pytest.skip(
            f"no Chromium at {CHROMIUM}: the Planner Arena browser test needs Debian's "
            "'chromium' package (.ci/run installs it with apt-get where it can)"
        )
    pytest.importorskip("playwright.sync_api", reason="playwright (the dev extra) is missing")
    return CHROMIUM


def test_every_planner_arena_tab_in_chromium(bench, chromium, arena_server, tmp_path):
    from playwright import sync_api

    url, server_log = arena_server
    blocked: list[str] = []

    def only_local(route) -> None:
        if urlparse(route.request.url).hostname == "127.0.0.1":
            route.continue_()
        else:  # the app loads outside images, fonts and analytics
            blocked.append(route.request.url)
            route.abort()

    with sync_api.sync_playwright() as pw:
        context = pw.chromium.launch_persistent_context(
            str(tmp_path / "chromium-profile"),
            executable_path=str(chromium),
            headless=True,
            args=[
                "--no-sandbox",
                "--disable-gpu",
                "--disable-background-networking",
                "--disable-component-update",
                "--disable-sync",
                "--no-first-run",
            ],
            env=dict(
                os.environ,
                HOME=str(tmp_path),
                XDG_CONFIG_HOME=str(tmp_path / "xdg-config"),
                XDG_CACHE_HOME=str(tmp_path / "xdg-cache"),
            ),
            viewport={"width": 1400, "height": 1000},
        )
        try:
            context.route("**/*", only_local)
            context.add_init_script(_RECORDER)
            page = context.pages[0] if context.pages else context.new_page()
            arena = Arena(page, server_log)
            _visit_every_tab(arena, url, bench)
        finally:
            context.close()
    assert blocked, "the app's outside requests were expected (and blocked)"


def _visit_every_tab(arena: Arena, url: str, bench) -> None:
    page = arena.page
    perf, prog = "performance", "progress"

    # Overall performance, first shown: the default attribute ("time")
    arena.act(lambda: page.goto(url), [f"{perf}-plot", f"{perf}-missing_data_table"])
    arena.image(f"{perf}-plot")
    with sqlite3.connect(bench.db) as conn:
        run_cols = [r[1] for r in conn.execute("PRAGMA table_info(runs)")][3:]
    ompl_own = {
        "approximate_solution",
        "correct_solution",
        "correct_solution_strict",
        "memory",
        "solution_clearance",
        "solution_difference",
        "solution_length",
        "solution_segments",
        "solution_smoothness",
        "solved",
        "time",
        "valid_segment_fraction",
        "simplification_time",
    }
    ours = [c.replace("_", " ") for c in run_cols if c not in ompl_own and "simplified" not in c]
    # one of each kind (every attribute is numeric: the schema test): the effort columns,
    # a harness metric, a Python planner's own statistic (empty for C++ runs), the enum
    shown = ["checks", "state checks", "first solution time", "exactly valid", "samples"]
    assert set(shown) <= set(ours)
    select = f"#{perf}-attribute"
    for attr in shown + ["status"]:
        arena.act(lambda a=attr: page.select_option(select, label=a), [f"{perf}-plot"])
        arena.image(f"{perf}-plot")

    # results after simplification, as box plots and as ECDFs
    arena.act(lambda: page.select_option(select, label="solution length"), [f"{perf}-plot"])
    page.check(f"#{perf}-advanced_options")
    plain = arena.image(f"{perf}-plot")
    arena.act(lambda: page.check(f"#{perf}-show_simplified"), [f"{perf}-plot"])
    assert arena.image(f"{perf}-plot") != plain
    arena.act(lambda: page.select_option(select, label="exact clearance"), [f"{perf}-plot"])
    arena.act(lambda: page.check(f"#{perf}-show_as_cdf"), [f"{perf}-plot"])
    arena.image(f"{perf}-plot")

    # Progress: all planners (Planner Arena selects up to four), then Python planners only
    arena.tab(prog, [f"{prog}-plot", f"{prog}-plot_num_measurements"])
    every = arena.image(f"{prog}-plot")
    boxes = page.locator(f"#{prog}-planners input[type=checkbox]")
    checked = boxes.evaluate_all("els => els.filter(e => e.checked).map(e => e.value)")
    assert sorted(checked) == sorted(PLANNERS)

    def python_only() -> None:
        for name in PLANNERS:
            if name not in PYTHON_PLANNERS:
                page.uncheck(f'#{prog}-planners input[value="{name}"]')

    arena.act(python_only, [f"{prog}-plot"])
    assert arena.image(f"{prog}-plot") != every

    # Regression: a one-version database gets Planner Arena's own warning, nothing else
    reg = "regression"
    arena.tab(reg, [f"{reg}-versions_ui", f"{reg}-planner_ui"], note=SINGLE_VERSION_WARNING)

    # Database info: the benchmark setup and the planner configurations
    info = "database_info"
    arena.tab(info, [f"{info}-benchmark_info"])
    setup = page.locator(f"#{info}-benchmark_info")
    setup.get_by_text("dense250").first.wait_for(timeout=UI_TIMEOUT_MS)
    assert "2.0.1" in setup.inner_text()
    arena.act(
        lambda: page.click('a.nav-link[data-value="Planner Configuration"]'),
        [f"{info}-planner_configs"],
    )
    configs = page.locator(f"#{info}-planner_configs")
    configs.get_by_text("language = Python").first.wait_for(timeout=UI_TIMEOUT_MS)
    assert "BDIPRRTstar+greedy" in configs.inner_text()
    arena.settle()  # nothing late (an error stays on its output, shown or hidden)
