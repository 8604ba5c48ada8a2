"""``DIR/index.md`` and ``DIR/index.html`` of ``uavbench run``, read back from its files.

Every number here is read from ``pipeline.json``, ``bench/benchmark.db``,
``bench/config.json``, ``path.json``, ``trajectory/traj.json`` and
``tracking/*/metrics.json``; nothing is carried over in memory from the run.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from .benchmark import report as rpt

__all__ = ["PAPER", "write_index"]

#: The paper's reported numbers (Zhu et al. 2025, Tables 1–3; SPEC §7).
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
    if x is None:
        return "–"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, int | float):
        x = float(x)
        if math.isnan(x):
            return "–"
        if math.isinf(x):
            return "∞"
        return f"{x:.{digits}g}" if abs(x) < 10**digits else f"{x:.0f}"
    return str(x)


def _paper_ratio_rows(runs, straight: float) -> list[list[str]]:
    """Ours vs the paper's 3-D Table 3, as ratios (our map is not theirs)."""
    rows = []
    pr = runs[runs["planner"] == "PRRTstar+greedy"]
    bd = runs[runs["planner"] == "BDIPRRTstar+greedy"]
    if pr.empty or bd.empty:
        return rows
    paper = PAPER["table3_mean_3d"]
    # the paper's straight line is unknown; its lengths are compared as BDIP/P-RRT* ratios
    ours_len = float(bd.loc[bd["ok"], "length"].mean()) / float(pr.loc[pr["ok"], "length"].mean())
    ours_t = float(bd.loc[bd["ok"], "t_first"].mean()) / float(pr.loc[pr["ok"], "t_first"].mean())
    rows.append(
        [
            "mean length, BDIP+greedy / P-RRT*+greedy",
            _g(paper["BDIPRRTstar+greedy"][0] / paper["PRRTstar+greedy"][0], 4),
            _g(ours_len, 4),
        ]
    )
    rows.append(
        [
            "mean time, BDIP+greedy / P-RRT*+greedy",
            _g(paper["BDIPRRTstar+greedy"][2] / paper["PRRTstar+greedy"][2], 3),
            _g(ours_t, 3),
        ]
    )
    rows.append(
        [
            "BDIP+greedy mean length / straight line",
            "unknown (straight line not given)",
            _g(float(bd.loc[bd["ok"], "length"].mean()) / straight, 4),
        ]
    )
    rows.append(
        [
            "BDIP+greedy length sd / mean",
            _g(paper["BDIPRRTstar+greedy"][1] / paper["BDIPRRTstar+greedy"][0], 3),
            _g(
                float(bd.loc[bd["ok"], "length"].std(ddof=1))
                / float(bd.loc[bd["ok"], "length"].mean()),
                3,
            ),
        ]
    )
    return rows


def write_index(out: str | Path) -> Path:
    """Compose the index from the files of a ``uavbench run`` output folder."""
    out = Path(out)
    status = _load(out / "pipeline.json") or {}
    stages = status.get("stages", [])
    bench = Path(status.get("bench_out") or out / "bench")
    db = bench / "benchmark.db"
    config = _load(bench / "config.json")
    doc = rpt.Report("uavbench: dense-cylinder UAV planning, trajectory and tracking")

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

    runs = None
    if db.exists():
        runs = rpt.load_runs(db)
        experiment = status.get("experiment") or runs["experiment"].iloc[0]
        r = runs[runs["experiment"] == experiment]
        planners = rpt._planner_order(r)
        doc.h(f"Benchmark on {experiment}")
        doc.p(rpt._methods(config, r))
        row = r.iloc[0]
        doc.p(
            f"Straight line {float(row.get('straight_line', math.nan)):.2f} m; best path any "
            f"planner found {float(row['best_known']):.2f} m. Full statistical report: "
            f"`{(bench / 'report' / 'report.md').relative_to(out)}` (HTML beside it), "
            f"database `{db.relative_to(out)}` (opens in Planner Arena)."
        )
        doc.table(rpt.SUMMARY_HEADER, rpt._summary_rows(r, planners))
        slug = "".join(ch if ch.isalnum() else "_" for ch in experiment)
        for name, caption in (
            ("success", "Success rate with Wilson 95 % intervals"),
            ("time", "Time to first solution (failed runs censored at the limit)"),
            ("length", "Final path length"),
            ("cost", "Median best cost over time (95 % band) and fraction solved"),
            ("effort", "Hardware-independent effort per run"),
            ("sampling", "Samples, tree nodes and path points (paper Fig. 9)"),
        ):
            png = bench / "report" / f"{name}_{slug}.png"
            if png.exists():
                doc.image(png, caption)
        doc.h("Pairwise comparisons: final length", 3)
        doc.table(["planner"] + planners, rpt._comparison_table(r, planners, "length"))
        ratios = _paper_ratio_rows(r, float(row.get("straight_line", math.nan)))
        if ratios:
            doc.h("Beside the paper (3-D, Table 3)", 3)
            doc.p(
                "Ratios only: the paper's map, start and goal are not ours and its code ran "
                "in MATLAB on unknown hardware. Our times are Python planners' wall times."
            )
            doc.table(["quantity", "paper", "ours"], ratios)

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
            f"{len(path['waypoints'])} waypoints) is the path below."
        )
        ill = out / "illustrate"
        for png in sorted(ill.glob("*.png")) if ill.exists() else []:
            meta = _load(png.with_suffix(".json")) or {}
            name = str(meta.get("planner", png.stem))
            what = "paths (raw and greedy-shortened)" if "+greedy" in name else "path"
            doc.image(
                png,
                f"Illustrative single run of {name} (planner seed {meta.get('planner_seed')}): "
                f"its trees and {what}, {_g(meta.get('length_m'), 5)} m",
            )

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

    tdir = out / "tracking"
    if tdir.exists():
        rows, images = [], []
        for d in sorted(p for p in tdir.iterdir() if p.is_dir()):
            m = _load(d / "metrics.json")
            if not m:
                continue
            rows.append(
                [
                    m.get("controller"),
                    "on" if m.get("disturbance") else "off",
                    m.get("status"),
                    _g(m.get("rmse_position_m")),
                    _g(m.get("max_position_error_m")),
                    _g(m.get("max_position_error_after_T_m")),
                    _g(m.get("rmse_attitude_rad")),
                    _g(m.get("max_thrust_n")),
                ]
            )
            if (d / "tracking.png").exists():
                images.append((d / "tracking.png", f"Tracking: {d.name.replace('_', ', ')}"))
        if rows:
            doc.h("Tracking")
            doc.p(
                "Quadrotor m = 1.12 kg, I = diag(0.01, 0.0082, 0.0148) kg·m², prescribed-time "
                "position and attitude laws (ρ1 = 1, ρ1p = 40, ρ2 = 1, ρ2a = 30, T = 5 s) and "
                "a geometric baseline, RK4 at 1 kHz; the paper's disturbances act from "
                "t = 10 s in the 'on' rows."
            )
            doc.table(
                [
                    "controller",
                    "disturbance",
                    "status",
                    "RMSE pos (m)",
                    "max pos (m)",
                    "max pos after T (m)",
                    "RMSE att (rad)",
                    "max thrust (N)",
                ],
                rows,
            )
            for png, cap in images:
                doc.image(png, cap)

    md = out / "index.md"
    md.write_text(doc.markdown(out))
    (out / "index.html").write_text(doc.html())
    return md
