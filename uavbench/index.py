"""``DIR/index.md`` and ``DIR/index.html`` of ``uavbench run``, read back from its files.

Every number here is read from ``pipeline.json``, ``bench/benchmark.db``,
``bench/config.json``, ``path.json``, ``trajectory/traj.json`` and
``tracking/*/metrics.json``; nothing is carried over in memory from the run.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .benchmark.document import Report
from .benchmark.results import (
    at_effort,
    default_effort,
    has_effort_progress,
    load_progress,
    load_runs,
    planner_order,
)
from .benchmark.tables import (
    ENDINGS_HEADER,
    ENDINGS_NOTE,
    SUMMARY_HEADER,
    comparison_table,
    endings_rows,
    fmt_number,
    methods_paragraph,
    summary_rows,
)

__all__ = ["PAPER", "write_index"]

#: The paper's reported numbers (Zhu et al. 2025, Tables 1–3).
PAPER = {
    "table1_2d": {
        "PRRTstar": (25.385, 0.925),
        "PRRTstar+greedy": (24.773, 0.631),
        "BDIPRRTstar": (24.943, 0.410),
        "BDIPRRTstar+greedy": (24.588, 0.308),
    },
    "table2_best_3d": {"PRRTstar+greedy": (99.296, 0.133), "BDIPRRTstar+greedy": (96.596, 0.049)},
    "table3_mean_3d": {
        "PRRTstar+greedy": (101.696, 3.256, 0.575, 0.393),
        "BDIPRRTstar+greedy": (98.202, 1.370, 0.124, 0.063),
    },
}


def _load(p: Path) -> Any:
    return json.loads(p.read_text()) if p.exists() else None


def _g(x: Any, digits: int = 3) -> str:
    """Numbers as in the benchmark report (:func:`fmt_number`); None, bools and text too."""
    if x is None:
        return "–"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, int | float):
        return fmt_number(float(x), digits)
    return str(x)


def _equal_effort_table(doc, db: Path, runs, planners: list[str]) -> None:
    """For a time-limited sweep, the summary again at equal effort (collision checks)."""
    if "budget_checks" in runs and runs["budget_checks"].notna().any():
        return  # the sweep's own tables are already at (at most) equal effort
    progress = load_progress(db)
    if not has_effort_progress(progress):
        return
    effort = default_effort(runs)
    if effort is None:
        return
    doc.h(f"At equal effort: every run after {effort} collision checks", 3)
    doc.p(
        "The table above compares runs at their time limit, where a C++ planner makes many "
        "more checks than a Python one. Here each run stands as it was after "
        f"{effort} checks (the smallest median effort of the planners that ran to their "
        "time limit): solved by then, and its best length by then."
    )
    doc.table(SUMMARY_HEADER, summary_rows(at_effort(runs, progress, effort), planners))


def _report_links(md: Path) -> str:
    """Markdown links to a report and its HTML twin (relative to the index)."""
    return f"[{md.as_posix()}]({md.as_posix()}) ([HTML]({md.with_suffix('.html').as_posix()}))"


def _solved(runs, planner: str, col: str) -> np.ndarray:
    r = runs[(runs["planner"] == planner) & runs["ok"]]
    return r[col].to_numpy(float)


def _ratio_ci(x: np.ndarray, y: np.ndarray, stat=np.mean, n_boot: int = 2000):
    """stat(x) / stat(y) with a percentile-bootstrap 95 % interval (fixed seed)."""
    if x.size == 0 or y.size == 0:
        return math.nan, math.nan, math.nan
    rng = np.random.default_rng(0)
    bx = rng.choice(x, size=(n_boot, x.size)).astype(float)
    by = rng.choice(y, size=(n_boot, y.size)).astype(float)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratios = stat(bx, axis=1) / stat(by, axis=1)
    ratios = ratios[np.isfinite(ratios)]
    if ratios.size == 0:
        return float(stat(x) / stat(y)), math.nan, math.nan
    lo, hi = np.percentile(ratios, [2.5, 97.5])
    return float(stat(x) / stat(y)), float(lo), float(hi)


def _p(x: np.ndarray, y: np.ndarray) -> str:
    from scipy.stats import mannwhitneyu

    if x.size < 2 or y.size < 2:
        return "–"
    return f"{mannwhitneyu(x, y, alternative='two-sided').pvalue:.2g}"


@dataclass(frozen=True)
class Ratio:
    """One of our ratios beside the paper's value, with its bootstrap interval."""

    label: str
    paper: float
    value: float
    low: float
    high: float
    p: str
    digits: int = 3

    def cells(self) -> list[str]:
        d = self.digits
        ours = (
            f"{_g(self.value, d)} [{_g(self.low, d)}–{_g(self.high, d)}]"
            if math.isfinite(self.value)
            else "–"
        )
        return [self.label, _g(self.paper, d), ours, self.p]


def _ratio_row(label: str, paper: float, x, y, stat=np.mean, digits: int = 3) -> Ratio:
    v, lo, hi = _ratio_ci(x, y, stat)
    return Ratio(label, paper, v, lo, hi, _p(x, y), digits)


def _cells(rows: list) -> list[list[str]]:
    return [r.cells() if isinstance(r, Ratio) else r for r in rows]


def _differences(compared: list[Ratio], runs, traj: dict | None, tracking: list[dict]) -> list[str]:
    """Plain statements of where our results differ from the paper's, from the data."""
    out = []
    for r in compared:
        if not math.isfinite(r.value):
            continue
        label, paper, v, lo, hi = r.label, r.paper, r.value, r.low, r.high
        if math.isfinite(lo) and lo <= paper <= hi:
            out.append(
                f"{label}: ours {_g(v)} [{_g(lo)}–{_g(hi)}] is consistent with the "
                f"paper's {_g(paper)}."
            )
        else:
            out.append(
                f"{label}: ours {_g(v)} [{_g(lo)}–{_g(hi)}] differs from the paper's {_g(paper)}."
            )
    if runs is not None:
        med = runs[runs["ok"]].groupby("planner")["length"].median()
        ours = [p for p in ("BDIPRRTstar+greedy",) if p in med]
        cpp = runs[~runs["language"].str.contains("Python")]
        cmed = cpp[cpp["ok"]].groupby("planner")["length"].median()
        if ours and len(cmed):
            best = cmed.idxmin()
            out.append(
                f"The paper compares BDIP-RRT* only with P-RRT*. OMPL's {best}, given the same "
                f"{_g(float(runs['timelimit'].iloc[0]))} s, returns a median path of "
                f"{_g(float(cmed[best]), 4)} m against BDIP+greedy's first solution of "
                f"{_g(float(med[ours[0]]), 4)} m: BDIP-RRT* is a fast first-solution planner, "
                "not a path-quality leader against anytime optimal planners."
            )
        if "PRRTstar+greedy" in med:
            out.append(
                "Our P-RRT* uses the same efficient RRT* extend as our BDIP-RRT* (OMPL-style: "
                "one segment check decides a failed extension), so its first solutions come "
                "faster than a straightforward implementation's; the time ratio is therefore "
                "a conservative measure of BDIP-RRT*'s advantage."
            )
    if traj:
        j, sn = traj.get("max_jerk_mps3"), traj.get("max_snap_mps4")
        if j is not None and sn is not None:
            within = j <= 1.0 and sn <= 1.0
            out.append(
                f"Paper Fig. 12 shows jerk and snap within ±1; our trajectory's maxima are "
                f"{_g(j)} m/s³ and {_g(sn)} m/s⁴ ({'within' if within else 'not within'} ±1)."
            )
    for m in tracking:
        if m.get("controller") != "prescribed" or not m.get("disturbance"):
            continue
        label = _disturbance_label(m)
        persistent = (m.get("disturbance_params") or {}).get("duration_s") is None
        after = _g(m.get("max_position_error_after_recovery_m"))
        if m.get("limits_name", "none") != "none":
            if not persistent:
                out.append(
                    f"The paper states no actuator limits. Under {m['limits_name']} limits "
                    f"the {label} ends our prescribed-time flight '{m.get('status')}'"
                    + (f" ({m['reason']})" if m.get("reason") else "")
                    + f"; from pulse end + T to the end its largest error is {after} m."
                )
            continue
        if persistent:
            out.append(
                "Read as persistent (our stress test), the paper's disturbance (10 N on a "
                f"1.12 kg vehicle) ends our prescribed-time flight '{m.get('status')}'"
                + (f": {m['reason']}" if m.get("reason") else "")
                + ". It needs tilts near 80° and, where its vertical part nearly cancels the "
                "weight (t ≈ 15.7 s), a downward push; the paper's wording ('instantaneous', "
                "'converge after the disturbance') describes a disturbance that ends."
            )
        elif m.get("status") == "completed":
            peak = _g(m.get("max_position_error_during_disturbance_m"))
            out.append(
                f"With the paper's disturbance read as a {label}, our prescribed-time flight "
                f"completes: its error peaks at {peak} m, and from pulse end + T to the end "
                f"its largest error is {after} m, as the paper reports ('both errors rapidly "
                "converge after the disturbance')."
            )
        else:
            out.append(
                f"With the paper's disturbance read as a {label}, our prescribed-time flight ends "
                f"'{m.get('status')}': {m.get('reason') or m.get('message')}. The paper "
                "reports rapid convergence after the disturbance."
            )
    return out


def _disturbance_label(m: dict) -> str:
    """A flight's disturbance as the tracking table names it."""
    if not m.get("disturbance"):
        return "off"
    return m.get("disturbance_label") or (m.get("disturbance_params") or {}).get("label") or "on"


def _flight_order(m: dict) -> tuple:
    """Tracking rows: prescribed first; off, pulse, persistent; limits none first."""
    params = m.get("disturbance_params") or {}
    kind = 0 if not m.get("disturbance") else (2 if params.get("duration_s") is None else 1)
    return (m.get("controller") != "prescribed", str(m.get("controller")), kind,
            m.get("limits_name", "none") != "none")  # fmt: skip


def paper_rows_3d(runs) -> list:
    """Our 3-D results beside the paper's Tables 2 and 3, as ratios to P-RRT*+greedy."""
    a, b = "BDIPRRTstar+greedy", "PRRTstar+greedy"
    if not ((runs["planner"] == a).any() and (runs["planner"] == b).any()):
        return []
    t3, t2 = PAPER["table3_mean_3d"], PAPER["table2_best_3d"]
    la, lb = _solved(runs, a, "length"), _solved(runs, b, "length")
    ta, tb = _solved(runs, a, "t_first"), _solved(runs, b, "t_first")
    rows = [
        _ratio_row(
            "Table 3: mean length, BDIP+greedy / P-RRT*+greedy",
            t3[a][0] / t3[b][0],
            la,
            lb,
            digits=4,
        ),
        _ratio_row("Table 3: mean time, BDIP+greedy / P-RRT*+greedy", t3[a][2] / t3[b][2], ta, tb),
        _ratio_row(
            "Table 3: length sd, BDIP+greedy / P-RRT*+greedy",
            t3[a][1] / t3[b][1],
            la,
            lb,
            stat=lambda v, axis=None: np.std(v, axis=axis),
        ),
        _ratio_row(
            "Table 2: best length, BDIP+greedy / P-RRT*+greedy",
            t2[a][0] / t2[b][0],
            la,
            lb,
            stat=np.min,
            digits=4,
        ),
    ]
    straight = float(runs["straight_line"].iloc[0]) if "straight_line" in runs else math.nan
    if la.size:
        rows.append(
            [
                "BDIP+greedy mean length / straight line",
                "– (not given)",
                _g(float(la.mean()) / straight, 4),
                "–",
            ]
        )
    return rows


def paper_rows_2d(runs) -> list[Ratio]:
    """Our 2-D results beside the paper's Table 1, relative to P-RRT*."""
    base = "PRRTstar"
    if not (runs["planner"] == base).any():
        return []
    t1 = PAPER["table1_2d"]
    lb, tb = _solved(runs, base, "length"), _solved(runs, base, "t_first")
    rows = []
    for name in ("PRRTstar+greedy", "BDIPRRTstar", "BDIPRRTstar+greedy"):
        if not (runs["planner"] == name).any():
            continue
        rows.append(
            _ratio_row(
                f"Table 1: mean length, {name} / P-RRT*",
                t1[name][0] / t1[base][0],
                _solved(runs, name, "length"),
                lb,
                digits=4,
            )
        )
        rows.append(
            _ratio_row(
                f"Table 1: mean time, {name} / P-RRT*",
                t1[name][1] / t1[base][1],
                _solved(runs, name, "t_first"),
                tb,
            )
        )
    return rows


PAPER_HEADER = ["quantity", "paper", "ours [bootstrap 95 % CI]", "Mann–Whitney p"]


def _illustrations(doc, folder: Path) -> None:
    for png in sorted(folder.glob("*.png")) if folder.exists() else []:
        meta = _load(png.with_suffix(".json")) or {}
        name = str(meta.get("planner", png.stem))
        what = "paths (raw and greedy-shortened)" if "+greedy" in name else "path"
        nodes = meta.get("plot_tree_nodes")
        if nodes is None:  # written before the figure recorded its trees
            trees = f"its search trees and its {what}"
        elif nodes:
            trees = (
                f"its {len(nodes)} search tree{'s' if len(nodes) > 1 else ''} "
                f"({' and '.join(str(n) for n in nodes)} nodes) and its {what}"
            )
        else:
            trees = f"its {what} (the planner exposes no tree data)"
        stopped = {
            "budget": "the check budget",
            "time": "the time limit",
            "first_solution": "its first solution",
        }.get(meta.get("stopped_by"), meta.get("stopped_by", "?"))
        first = meta.get("first_solution_time_s")
        timing = (
            f"first solution at {_g(first)} s, final path at {_g(meta.get('planning_time_s'))} s "
            f"(stopped by {stopped})"
            if meta.get("solved")
            else "no exact solution"
        )
        doc.image(
            png,
            f"One illustrative run of {name} on {meta.get('world_name', '?')} (planner "
            f"seed {meta.get('planner_seed')}), not a statistic: {trees}; {timing}; "
            f"{_g(meta.get('length_m'), 5)} m",
        )


def _extra_section(doc, out: Path, name: str, info: dict) -> list[Ratio]:
    """The section of one extra sweep; returns the ratios it put beside the paper's."""
    if not info.get("db"):
        return []
    db = out / info["db"]  # relative to out (an absolute path stays absolute)
    if not db.exists():
        return []
    ratios: list[Ratio] = []
    runs = load_runs(db)
    doc.h(info.get("title", name))
    rel = Path(info["report"])
    doc.p(f"Full statistical report: {_report_links(rel)}; database `{db.relative_to(out)}`.")
    planners = planner_order(runs)
    experiments = list(dict.fromkeys(runs["experiment"]))
    if name == "paper_2d":
        doc.table(SUMMARY_HEADER, summary_rows(runs, planners))
        ratios = paper_rows_2d(runs)
        if ratios:
            doc.table(PAPER_HEADER, _cells(ratios))
        _illustrations(doc, db.parent / "illustrate")
    elif len(experiments) > 1 and "cylinders" in runs:
        header = [
            "planner",
            "cylinders",
            "worlds",
            "success",
            "median length / best known",
            "median t first (s)",
        ]
        rows = []
        for (planner, n), r in runs.groupby(["planner", "cylinders"], sort=True):
            rows.append(
                [
                    planner,
                    int(n),
                    r["experiment"].nunique(),
                    f"{r['ok'].mean():.0%}",
                    _g(float(np.median(r["rel_best"])), 4),
                    _g(float(np.median(r["t_first"]))),
                ]
            )
        doc.table(header, rows)
    else:
        doc.table(SUMMARY_HEADER, summary_rows(runs, planners))
    slug = (
        "pooled"
        if len(experiments) > 1
        else "".join(ch if ch.isalnum() else "_" for ch in experiments[0])
    )
    for fig, caption in (("length", "Final path length"), ("time", "Time to first solution")):
        png = db.parent / "report" / f"{fig}_{slug}.png"
        if png.exists():
            doc.image(png, f"{info.get('title', name)}: {caption.lower()}")
    return ratios


def _stages_section(doc, stages: list[dict]) -> None:
    doc.h("What ran")
    doc.table(
        ["stage", "status", "seconds", "note"],
        [[s["name"], s["status"], f"{s['seconds']:.1f}", s["message"] or ""] for s in stages],
    )
    incomplete = [s["name"] for s in stages if not s["status"].startswith("ok")]
    if incomplete:
        doc.p(
            "**Incomplete run.** These stages did not complete: "
            + ", ".join(incomplete)
            + ". Everything below comes from the stages that did."
        )


def _benchmark_section(doc, out: Path, bench: Path, status: dict, config) -> tuple:
    """The main sweep's section: (its runs or None, the ratios put beside the paper's)."""
    db = bench / "benchmark.db"
    compared: list[Ratio] = []
    main_runs = None
    if not db.exists():
        return None, compared
    runs = load_runs(db)
    experiment = status.get("experiment") or runs["experiment"].iloc[0]
    r = main_runs = runs[runs["experiment"] == experiment]
    planners = planner_order(r)
    doc.h(f"Benchmark on {experiment}")
    doc.p(methods_paragraph(config, r))
    row = r.iloc[0]
    doc.p(
        f"Straight line {float(row.get('straight_line', math.nan)):.2f} m; best path any "
        f"planner found {float(row['best_known']):.2f} m. Full statistical report: "
        f"{_report_links((bench / 'report' / 'report.md').relative_to(out))}, "
        f"database `{db.relative_to(out)}` (opens in Planner Arena)."
    )
    doc.table(SUMMARY_HEADER, summary_rows(r, planners))
    doc.p(ENDINGS_NOTE)
    doc.table(ENDINGS_HEADER, endings_rows(r, planners))
    _equal_effort_table(doc, db, r, planners)
    slug = "".join(ch if ch.isalnum() else "_" for ch in experiment)
    for name, caption in (
        ("success", "Success rate with Wilson 95 % intervals"),
        ("time", "Time to first solution (failed runs censored at the limit)"),
        ("length", "Final path length"),
        ("cost", "Median best cost over time (95 % band) and fraction solved"),
        ("cost_effort", "Median best cost against collision checks (95 % band)"),
        ("effort", "Hardware-independent effort per run"),
        ("sampling", "Samples, tree nodes and path points (paper Fig. 9)"),
    ):
        png = bench / "report" / f"{name}_{slug}.png"
        if png.exists():
            doc.image(png, caption)
    doc.h("Pairwise comparisons: final length", 3)
    doc.table(["planner"] + planners, comparison_table(r, planners, "length"))
    ratios = paper_rows_3d(r)
    compared += [x for x in ratios if isinstance(x, Ratio)]
    if ratios:
        doc.h("Beside the paper (3-D, Tables 2 and 3)", 3)
        doc.p(
            "Ratios only: the paper's map, start and goal are not ours and its code ran "
            "in MATLAB on unknown hardware. Our times are Python planners' wall times."
        )
        doc.table(PAPER_HEADER, _cells(ratios))
    return main_runs, compared


def _winner_section(doc, out: Path) -> None:
    path = _load(out / "path.json")
    if path:
        doc.h("Winner")
        w = path["winner"]
        doc.p(
            f"Rule: {path['rule']}. Winner: **{path['planner']}** (success "
            f"{w['success']:.0%}, median length {_g(w['median_length_m'], 5)} m, median time "
            f"to first solution {_g(w['median_time_s'])} s"
            + ("" if w["qualified"] else "; no planner reached the success threshold")
            + "). "
            f"Its median-length run (run {path['run_index']}, {_g(path['length_m'], 5)} m, "
            f"{len(path['waypoints'])} waypoints) is the path the trajectory below follows; the "
            "figures here are single illustrative runs with their trees."
        )
        _illustrations(doc, out / "illustrate")


def _trajectory_section(doc, out: Path) -> dict | None:
    traj = _load(out / "trajectory" / "traj.json")
    if traj:
        doc.h("Trajectory")
        doc.p(
            "Adaptive distance interpolation (d_fix 4 m, seg_min 6 m, seg_max 12 m) and the "
            "hybrid λ1·∫snap² + λ2·∫jerk² QP, average speed 2 m/s (paper §3.2, §4)."
        )
        keys = [
            ("status", "status"),
            ("duration_s", "duration (s)"),
            ("min_clearance_m", "min clearance to cylinders (m)"),
            ("max_deviation_m", "max deviation from the path (m)"),
            ("max_speed_mps", "max speed (m/s)"),
            ("max_acceleration_mps2", "max accel (m/s²)"),
            ("max_jerk_mps3", "max jerk (m/s³)"),
            ("max_snap_mps4", "max snap (m/s⁴)"),
            ("max_thrust_n", "max thrust (N)"),
            ("max_tilt_rad", "max tilt (rad)"),
            ("solver", "solver"),
            ("solve_time_s", "solve time (s)"),
        ]
        dur = traj.get("duration_s")
        if dur is None and traj.get("segment_times_s"):
            traj = {**traj, "duration_s": float(np.sum(traj["segment_times_s"]))}
        doc.table(
            ["quantity", "value"], [[lab, _g(traj.get(k), 4)] for k, lab in keys if k in traj]
        )
        png = out / "trajectory" / "trajectory.png"
        if png.exists():
            doc.image(
                png,
                "Trajectory: positions and yaw with control points, the 3-D view, "
                "and the derivatives (paper Figs. 10–12)",
            )
    return traj


def _tracking_section(doc, out: Path) -> list[dict]:
    """The flights' table and figures; returns every flight's metrics."""
    tdir = out / "tracking"
    tracking: list[dict] = []  # every flight's metrics, also for the differences below
    if tdir.exists():
        flights = []
        for d in sorted(p for p in tdir.iterdir() if p.is_dir()):
            m = _load(d / "metrics.json")
            if m:
                flights.append((_flight_order(m), d, m))
        rows, images = [], []
        for _, d, m in sorted(flights, key=lambda f: f[0]):
            tracking.append(m)
            rows.append(
                [
                    m.get("controller"),
                    _disturbance_label(m),
                    m.get("limits_name", "none"),
                    m.get("status"),
                    m.get("reason") or m.get("message") or "",
                    _g(m.get("rmse_position_m")),
                    _g(m.get("max_position_error_after_T_m")),
                    _g(m.get("max_position_error_during_disturbance_m")),
                    _g(m.get("max_position_error_after_recovery_m")),
                    _g(m.get("max_tilt_deg")),
                    _g(m.get("max_thrust_n")),
                ]
            )
            if (d / "tracking.png").exists():
                images.append(
                    (
                        d / "tracking.png",
                        f"Tracking: {m.get('controller')}, {_disturbance_label(m)}, "
                        f"limits {m.get('limits_name', 'none')}",
                    )
                )
        if rows:
            doc.h("Tracking")
            doc.p(
                "Quadrotor m = 1.12 kg, I = diag(0.01, 0.0082, 0.0148) kg·m², prescribed-time "
                "position and attitude laws (ρ1 = 1, ρ1p = 40, ρ2 = 1, ρ2a = 30, T = 5 s, the "
                "paper's model-only feed-forward) and a geometric baseline, RK4 at 1 kHz. The "
                "paper's disturbances start at t = 10 s; the paper calls them instantaneous, "
                "so the main reading is a pulse (its window is in the disturbance column), "
                "and the persistent reading is a stress test. Limits: none is the paper's "
                "model; realistic is thrust-to-weight 2 and tilt 45°."
            )
            doc.p(
                "Every column means the same for every row, and the windows are those of "
                "the pulse also for flights without it (t0 + T = 5 s; pulse [10, 11) s): "
                "**after T** is the largest position error from t0 + T to the end; "
                "**during** over the disturbance window (persistent: from 10 s to the end); "
                "**from pulse end + T** from the pulse's end plus T (16 s) to the end, where "
                "the error must be back at its undisturbed level (– for the persistent case, "
                "which has no end, and for a flight that stopped earlier). **reason** says, "
                "for a diverged flight, which bound it crossed and when, and for a saturated "
                "one, which limits clipped it and on how many steps."
            )
            doc.table(
                [
                    "controller",
                    "disturbance",
                    "limits",
                    "status",
                    "reason",
                    "RMSE pos (m)",
                    "max pos after T (m)",
                    "max pos during (m)",
                    "max pos from pulse end + T (m)",
                    "max tilt (°)",
                    "max thrust (N)",
                ],
                rows,
            )
            for png, cap in images:
                doc.image(png, cap)
    return tracking


def write_index(out: str | Path, *, embed_images: bool = True) -> Path:
    """Compose the index from the files of a ``uavbench run`` output folder.

    ``embed_images``: ``index.html`` carries every figure inline (one file to send), or
    links the PNGs in the folder (small; the folder moves as a whole).
    """
    out = Path(out).resolve()
    status = _load(out / "pipeline.json") or {}
    bench = out / (status.get("bench_out") or "bench")  # relative to out (absolute kept)
    config = _load(bench / "config.json")
    doc = Report("uavbench: dense-cylinder UAV planning, trajectory and tracking")
    _stages_section(doc, status.get("stages", []))
    main_runs, compared = _benchmark_section(doc, out, bench, status, config)
    _winner_section(doc, out)
    traj = _trajectory_section(doc, out)
    tracking = _tracking_section(doc, out)
    for name, info in (status.get("extras") or {}).items():
        if info:
            compared += _extra_section(doc, out, name, info)
    diffs = _differences(compared, main_runs, traj, tracking)
    if diffs:
        doc.h("Where our results differ from the paper's")
        doc.p(
            "Each ratio is compared with the paper's value: consistent when the paper's "
            "value lies inside our bootstrap 95 % interval."
        )
        doc.ul(diffs)

    md = out / "index.md"
    md.write_text(doc.markdown(out))
    (out / "index.html").write_text(doc.html(embed=embed_images, base=out))
    return md
