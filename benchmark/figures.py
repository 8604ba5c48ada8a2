"""Figures of a benchmark report; each takes data frames and a path and returns the path."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from . import stats
from .results import cost_curves

__all__ = [
    "DPI",
    "EFFORT_COLUMNS",
    "fig_box",
    "fig_cost_time",
    "fig_ecdf",
    "fig_effort",
    "fig_sampling",
    "fig_success",
    "planner_colors",
    "save_figure",
]

#: Figure resolution; keeps the example report small.
DPI = 90


def save_figure(fig, path: Path) -> Path:
    """Lay out, write at the report's resolution, close; returns ``path``."""
    import matplotlib.pyplot as plt

    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return path


def planner_colors(planners: list[str]) -> dict[str, Any]:
    import matplotlib

    cmap = matplotlib.colormaps["tab10"]
    return {p: cmap(i % 10) for i, p in enumerate(planners)}


def fig_success(runs: pd.DataFrame, planners: list[str], path: Path, title: str) -> Path:
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.5, 3.2))
    rates, lo, hi = [], [], []
    for p in planners:
        r = runs[runs["planner"] == p]
        k, n = int(r["ok"].sum()), len(r)
        a, b = stats.wilson_interval(k, n)
        rates.append(k / n if n else np.nan)
        lo.append(max(0.0, rates[-1] - a))
        hi.append(max(0.0, b - rates[-1]))
    col = planner_colors(planners)
    ax.bar(range(len(planners)), rates, yerr=[lo, hi], capsize=4, color=[col[p] for p in planners])
    ax.set_xticks(range(len(planners)), planners, rotation=25, ha="right", fontsize=8)
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("success rate")
    ax.set_title(f"{title}: exact solutions (Wilson 95 % intervals)", fontsize=10)
    return save_figure(fig, path)


def fig_box(
    runs: pd.DataFrame,
    planners: list[str],
    column: str,
    path: Path,
    title: str,
    ylabel: str,
    *,
    log: bool,
    censor_at: float | None,
) -> Path:
    """Box plot of solved runs; failed runs drawn as × at ``censor_at`` (or counted)."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.5, 3.4))
    data = []
    for p in planners:
        v = runs.loc[runs["planner"] == p, column].to_numpy(float)
        data.append(v[np.isfinite(v)])
    ax.boxplot([d if d.size else [np.nan] for d in data], showfliers=True)
    ymax = max((d.max() for d in data if d.size), default=1.0)
    for i, p in enumerate(planners):
        n_fail = int((~np.isfinite(runs.loc[runs["planner"] == p, column].to_numpy(float))).sum())
        if n_fail:
            y = censor_at if censor_at is not None else ymax * (1.15 if log else 1.05)
            ax.scatter([i + 1] * n_fail, [y] * n_fail, marker="x", color="crimson", zorder=3)
            ax.annotate(
                f"{n_fail} failed",
                (i + 1, y),
                textcoords="offset points",
                xytext=(0, 6),
                ha="center",
                fontsize=7,
                color="crimson",
            )
    if censor_at is not None:
        ax.axhline(censor_at, color="crimson", lw=0.6, ls=":")
    if log:
        ax.set_yscale("log")
    ax.set_xticks(range(1, len(planners) + 1), planners, rotation=25, ha="right", fontsize=8)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10)
    return save_figure(fig, path)


def fig_ecdf(runs: pd.DataFrame, planners: list[str], path: Path, title: str) -> Path:
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.5, 3.4))
    col = planner_colors(planners)
    tmax = float(runs["timelimit"].max())
    for p in planners:
        v = np.sort(runs.loc[runs["planner"] == p, "t_first"].to_numpy(float))
        n = v.size
        fin = v[np.isfinite(v)]
        xs = np.concatenate([[max(fin.min() * 0.5, 1e-4) if fin.size else 1e-4], fin, [tmax]])
        ys = np.concatenate([[0.0], np.arange(1, fin.size + 1) / n, [fin.size / n]])
        ax.step(xs, ys, where="post", label=p, color=col[p])
    ax.set_xscale("log")
    ax.set_ylim(0, 1.02)
    ax.set_xlabel("time to first solution (s)")
    ax.set_ylabel("fraction of runs solved")
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=7, loc="lower right")
    return save_figure(fig, path)


def fig_cost_time(
    runs: pd.DataFrame,
    progress: pd.DataFrame,
    planners: list[str],
    path: Path,
    title: str,
    *,
    relative: bool,
    axis: str = "time",
) -> Path:
    """Median best cost with a 95 % order-statistic band; fraction solved below.

    ``axis="time"``: against seconds since the run started; ``axis="checks"``: against
    the run's cumulative collision checks (hardware-independent effort).
    """
    import matplotlib.pyplot as plt

    if axis == "checks":
        top = float(progress["checks"].max()) if len(progress) else 1.0
        solved = progress.loc[progress["best_cost"].notna() & (progress["checks"] > 0), "checks"]
        low = 0.5 * float(solved.min()) if len(solved) else 1.0
        grid = np.geomspace(max(low, 1.0), max(top, 10.0) * 1.05, 120)
    else:
        tmax = float(runs["timelimit"].max())
        grid = np.geomspace(1e-3, tmax * 1.05, 120)
    fig, (ax, ax2) = plt.subplots(
        2, 1, figsize=(7.5, 5.0), sharex=True, gridspec_kw={"height_ratios": [3, 1]}
    )
    col = planner_colors(planners)
    for p in planners:
        r = runs[runs["planner"] == p]
        curves = cost_curves(r, progress, grid, axis=axis)
        if relative:
            curves = curves / r["best_known"].to_numpy(float)[:, None]
        med = np.empty(grid.size)
        lo = np.empty(grid.size)
        hi = np.empty(grid.size)
        for j in range(grid.size):
            med[j], lo[j], hi[j] = stats.median_ci(curves[:, j])
        fin = np.isfinite(med)
        ax.plot(grid[fin], med[fin], color=col[p], label=p)
        band = np.isfinite(lo) & np.isfinite(hi)
        ax.fill_between(grid[band], lo[band], hi[band], color=col[p], alpha=0.15, lw=0)
        ax2.plot(grid, np.isfinite(curves).mean(axis=0), color=col[p])
    ax.set_xscale("log")
    ax.set_ylabel("best cost / best known" if relative else "best cost (m)")
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=7, loc="upper right")
    ax2.set_ylabel("solved")
    ax2.set_ylim(0, 1.05)
    ax2.set_xlabel("time (s)" if axis == "time" else "collision checks (state + segment)")
    return save_figure(fig, path)


EFFORT_COLUMNS = [
    # state + segment: OMPL's RRT* family checks samples through segments only
    ("checks", "collision checks (state + segment)"),
    ("samples", "samples drawn"),
    ("graph_states", "graph states (tree nodes)"),
]


def fig_effort(runs: pd.DataFrame, planners: list[str], path: Path, title: str) -> Path | None:
    import matplotlib.pyplot as plt

    cols = [(c, lab) for c, lab in EFFORT_COLUMNS if c in runs and runs[c].notna().any()]
    if not cols:
        return None
    fig, axes = plt.subplots(1, len(cols), figsize=(3.0 * len(cols), 3.4), squeeze=False)
    for ax, (c, lab) in zip(axes[0], cols, strict=True):
        present = [p for p in planners if runs.loc[runs["planner"] == p, c].notna().any()]
        data = [runs.loc[runs["planner"] == p, c].dropna().to_numpy(float) for p in present]
        if data:
            ax.boxplot([np.maximum(d, 1) for d in data])
        ax.set_yscale("log")
        ax.set_xticks(range(1, len(present) + 1), present, rotation=40, ha="right", fontsize=7)
        ax.set_title(lab, fontsize=9)
    fig.suptitle(title, fontsize=10)
    return save_figure(fig, path)


def fig_sampling(runs: pd.DataFrame, planners: list[str], path: Path, title: str) -> Path | None:
    """Paper Fig. 9: samples, tree nodes and path points, with utilisation ratios."""
    import matplotlib.pyplot as plt

    need = ("samples", "path_points_raw", "path_points_greedy")
    if not all(c in runs for c in need):
        return None
    r = runs[runs["ok"] & runs["samples"].notna()]
    present = [p for p in planners if (r["planner"] == p).any()]
    if not present:
        return None
    tree = (r.get("nodes_a", 0).fillna(0) + r.get("nodes_b", 0).fillna(0)).where(
        lambda s: s > 0, r["graph_states"]
    )
    r = r.assign(tree=tree)
    med = r.groupby("planner")[["samples", "tree", "path_points_greedy"]].median().loc[present]
    fig, ax = plt.subplots(figsize=(7.5, 3.8))
    x = np.arange(len(present))
    w = 0.27
    ax.bar(x - w, med["samples"], w, label="total samples")
    ax.bar(x, med["tree"], w, label="tree nodes")
    ax.bar(x + w, med["path_points_greedy"], w, label="path points")
    ax.set_yscale("log")
    ax.set_xticks(x, present, rotation=20, ha="right", fontsize=8)
    ax.set_ylabel("median count")
    ax2 = ax.twinx()
    ax2.plot(
        x,
        med["path_points_greedy"] / med["samples"],
        "o-",
        color="tab:blue",
        label="path points / samples",
    )
    ax2.plot(
        x,
        med["path_points_greedy"] / med["tree"],
        "s-",
        color="tab:red",
        label="path points / tree nodes",
    )
    ax2.set_ylabel("utilisation ratio")
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = ax2.get_legend_handles_labels()
    # below the axes: inside, it covered the bars of the last planner
    ax.legend(h1 + h2, l1 + l2, fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.32), ncol=5)
    ax.set_title(title, fontsize=10)
    return save_figure(fig, path)
