"""Figures for ``uavbench plan --plot``: world, planner trees, raw and shortened paths.

Like the paper's Figures 6 (2-D) and 7 (3-D): the obstacles, the start tree and the goal
tree, the path the planner found, and for ``X+greedy`` planners the greedy-shortened
path. A 3-D world gets two panels, a 3-D view and the view from above.
"""

from __future__ import annotations

import os

import numpy as np

from .benchmark.plot_world import draw_world
from .planners import HasRawPoints, HasTrees, planner_data_trees

__all__ = ["plan_figure", "plot_plan"]

_TREE_COLOURS = ("#7b3fa0", "#2b7bba", "#4d9221", "#b35806")  # T_a purple, T_b blue (paper Fig. 5)


def _segments(points: np.ndarray, parent: np.ndarray) -> np.ndarray:
    """Tree edges as an array of segments ``(m, 2, dim)``."""
    child = np.flatnonzero(parent >= 0)
    return np.stack([points[parent[child]], points[child]], axis=1)


def _paths(result, planner) -> tuple[np.ndarray | None, np.ndarray | None]:
    """(raw path, greedy path); the greedy one is None for planners without a shortcut."""
    final = np.asarray(result.waypoints, dtype=float) if result.waypoints else None
    raw = planner.raw_points() if isinstance(planner, HasRawPoints) else None
    if raw is None:
        return final, None
    return raw, final


def _trees(planner) -> list[tuple[np.ndarray, np.ndarray]]:
    """The planner's search trees: ``trees()`` for ours, ``PlannerData`` for OMPL's."""
    if isinstance(planner, HasTrees):
        return list(planner.trees())

    try:
        return planner_data_trees(planner)
    except Exception:  # a planner without usable planner data: draw no trees
        return []


#: How ``stopped_by`` reads in a figure title.
_STOPPED = {
    "budget": "check budget reached",
    "time": "time limit reached",
    "first_solution": "the planner stops at its first solution",
    "returned": "the planner returned",
    "crash": "crashed",
}


def _title(result) -> str:
    """What the figure shows: the run's first-solution and final times, what stopped it."""
    head = f"{result.planner} on {result.world_name}, one run: "
    if not result.solved:
        why = _STOPPED.get(result.stopped_by, result.stopped_by)
        return head + f"no exact solution in {result.planning_time_s:.3f} s ({why})"
    first = result.first_solution_time_s
    first_txt = f"first solution at {first:.3f} s, " if first is not None else ""
    why = _STOPPED.get(result.stopped_by, result.stopped_by)
    return head + f"{first_txt}final path at {result.planning_time_s:.3f} s ({why})"


def plan_figure(world, result, planner, trees=None):
    """The figure (not saved, not shown) for one planning result."""
    import matplotlib

    if matplotlib.get_backend().lower() not in ("agg", "pdf", "svg", "cairo"):
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection

    trees = _trees(planner) if trees is None else trees
    raw, short = _paths(result, planner)
    if world.dim == 3:
        fig = plt.figure(figsize=(13, 6))
        axes = [fig.add_subplot(1, 2, 1, projection="3d"), fig.add_subplot(1, 2, 2)]
    else:
        fig, ax = plt.subplots(figsize=(7, 7))
        axes = [ax]
    for ax in axes:
        is3d = getattr(ax, "name", "") == "3d"
        draw_world(ax, world, label=ax is axes[0])
        for k, (pts, par) in enumerate(trees):
            if len(pts) < 2:
                continue
            seg = _segments(np.asarray(pts), np.asarray(par))
            colour = _TREE_COLOURS[k % len(_TREE_COLOURS)]
            label = f"tree {'ab'[k] if k < 2 else k} ({len(pts)} nodes)" if ax is axes[0] else None
            if is3d:
                from mpl_toolkits.mplot3d.art3d import Line3DCollection

                ax.add_collection3d(
                    Line3DCollection(seg, colors=colour, linewidths=0.5, label=label)
                )
            else:
                ax.add_collection(
                    LineCollection(seg[:, :, :2], colors=colour, linewidths=0.5, label=label)
                )
        for pts, colour, name, lw in (
            (raw, "tab:green", "path", 1.6),
            (short, "tab:red", "greedy path", 2.2),
        ):
            if pts is None or len(pts) == 0:
                continue
            label = f"{name} ({_length(pts):.2f} m, {len(pts)} points)" if ax is axes[0] else None
            if is3d:
                ax.plot(
                    pts[:, 0], pts[:, 1], pts[:, 2], "-o", color=colour, lw=lw, ms=2, label=label
                )
            else:
                ax.plot(
                    pts[:, 0], pts[:, 1], "-o", color=colour, lw=lw, ms=2, label=label, zorder=4
                )
    if not any(len(pts) >= 2 for pts, _ in trees):
        note = axes[0].text2D if world.dim == 3 else axes[0].text
        note(0.02, 0.02, "no tree data from this planner", transform=axes[0].transAxes, fontsize=8)
    fig.suptitle(_title(result))
    axes[0].legend(loc="upper left", fontsize=8)
    if world.dim == 3:
        axes[1].set_title("seen from above")
    fig.tight_layout()
    return fig


def _length(pts: np.ndarray) -> float:
    return float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum()) if len(pts) > 1 else 0.0


def plot_plan(world, result, planner, png_path: str | os.PathLike) -> list[int]:
    """Draw world, trees and paths of one planning result into ``png_path``.

    Returns the node count of each tree drawn (empty: the planner exposes none).
    """
    import matplotlib.pyplot as plt

    trees = _trees(planner)
    fig = plan_figure(world, result, planner, trees)
    try:
        fig.savefig(png_path, dpi=120)
    finally:
        plt.close(fig)
    return [len(pts) for pts, _ in trees if len(pts) >= 2]
