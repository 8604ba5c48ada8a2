"""Plots of a trajectory, after the paper's Figures 10-12. Results are data; plots are separate.

Each function draws on axes it is given (or creates a figure) and returns the figure;
nothing here calls ``plt.show()``. :func:`plot_summary` puts all three on one page and
saves it. Matplotlib is imported lazily, and the Agg backend is selected when no backend
was chosen yet.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from types import ModuleType
from typing import TYPE_CHECKING, Any

import numpy as np

from .polynomial import Trajectory

if TYPE_CHECKING:  # matplotlib is imported on first use
    from matplotlib.figure import Figure

__all__ = ["plot_derivatives", "plot_positions", "plot_summary", "plot_world"]

_LABELS = ("x (m)", "y (m)", "z (m)", "ψ (rad)")
_DERIV = (
    (1, "velocity (m/s)"),
    (2, "acceleration (m/s²)"),
    (3, "jerk (m/s³)"),
    (4, "snap (m/s⁴)"),
)


def _plt() -> ModuleType:
    """``matplotlib.pyplot``, on the Agg backend unless one was chosen."""
    import matplotlib

    if "MPLBACKEND" not in os.environ:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _times(traj: Trajectory, n: int = 2000) -> np.ndarray:
    return np.linspace(0.0, traj.duration, n)


def plot_positions(traj: Trajectory, axes: Sequence[Any] | None = None) -> Figure:
    """Fig. 10: x, y, z and yaw over time, with the control points at the segment joints.

    Parameters
    ----------
    traj : Trajectory
    axes : sequence of 4 matplotlib Axes, optional
    """
    plt = _plt()
    if axes is None:
        fig, axes = plt.subplots(4, 1, sharex=True, figsize=(7, 8))
    fig = axes[0].figure
    ts = _times(traj)
    P, Y = traj.sample(ts, 0)
    series = [P[:, 0, 0], P[:, 0, 1], P[:, 0, 2], Y[:, 0]]
    cp = traj.control_points
    for k, ax in enumerate(axes):
        ax.plot(ts, series[k], "r-", lw=1.2, label="trajectory")
        if cp is not None and len(cp) == traj.position.n_segments + 1:
            ax.plot(traj.breaks, cp[:, k], "bo", ms=3, label="control points")
        ax.set_ylabel(_LABELS[k])
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("t (s)")
    axes[0].legend(loc="best", fontsize=7)
    return fig


def plot_world(
    traj: Trajectory,
    cylinders: np.ndarray | None = None,
    path: np.ndarray | None = None,
    ax: Any = None,
    margin_m: float = 4.0,
) -> Figure:
    """Fig. 11: cylinders near the route, planned path, control points and trajectory (3-D).

    Parameters
    ----------
    traj : Trajectory
    cylinders : ndarray, shape (n, 5), optional
        ``[x, y, radius, z_min, z_max]``; only those whose surface comes within ``margin_m``
        of the trajectory (horizontally) are drawn, so the route stays visible.
    path : ndarray, shape (N, 3), optional
        Planned waypoints.
    ax : a 3-D matplotlib Axes, optional
    """
    plt = _plt()
    if ax is None:
        fig = plt.figure(figsize=(7, 6))
        ax = fig.add_subplot(projection="3d")
    fig = ax.figure
    P, _ = traj.sample(_times(traj), 0)
    xyz = P[:, 0, :]
    lo, hi = xyz.min(axis=0) - margin_m, xyz.max(axis=0) + margin_m
    if cylinders is not None and len(cylinders):
        c = np.asarray(cylinders, dtype=float)
        if c.shape[1] == 3:
            c = np.column_stack([c, np.full(len(c), -np.inf), np.full(len(c), np.inf)])
        sub = xyz[:: max(1, len(xyz) // 400), :2]
        rho = np.hypot(sub[:, None, 0] - c[None, :, 0], sub[:, None, 1] - c[None, :, 1])
        sel = (rho - c[None, :, 2]).min(axis=0) < margin_m
        th = np.linspace(0, 2 * np.pi, 24)
        z_lo = max(float(lo[2]), 0.0)
        for x, y, r, z0, z1 in c[sel]:
            za = max(z0, z_lo) if np.isfinite(z0) else z_lo
            zb = min(z1, float(hi[2])) if np.isfinite(z1) else float(hi[2])
            X = x + r * np.cos(th)
            Yc = y + r * np.sin(th)
            Z = np.array([[za], [zb]])
            ax.plot_surface(
                np.vstack([X, X]),
                np.vstack([Yc, Yc]),
                Z * np.ones_like(X),
                color="0.6",
                alpha=0.35,
                linewidth=0,
            )
    if path is not None:
        p = np.asarray(path, dtype=float)
        if p.shape[1] == 2:
            p = np.column_stack([p, np.zeros(len(p))])
        ax.plot(p[:, 0], p[:, 1], p[:, 2], "k--", lw=1, label="planned path")
    if traj.control_points is not None:
        cp = traj.control_points
        ax.scatter(cp[:, 0], cp[:, 1], cp[:, 2], c="b", s=10, label="control points")
    ax.plot(xyz[:, 0], xyz[:, 1], xyz[:, 2], "r-", lw=1.5, label="trajectory")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.legend(loc="upper left", fontsize=7)
    return fig


def plot_derivatives(traj: Trajectory, axes: Sequence[Any] | None = None) -> Figure:
    """Fig. 12: velocity, acceleration, jerk and snap (x, y, z components) over time."""
    plt = _plt()
    if axes is None:
        fig, axes = plt.subplots(4, 1, sharex=True, figsize=(7, 8))
    fig = axes[0].figure
    ts = _times(traj)
    P, _ = traj.sample(ts, 4)
    for (k, label), ax in zip(_DERIV, axes, strict=True):
        for d, name in enumerate("xyz"):
            ax.plot(ts, P[:, k, d], lw=1, label=name)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].legend(loc="best", fontsize=7, ncol=3)
    axes[-1].set_xlabel("t (s)")
    return fig


def plot_summary(
    traj: Trajectory,
    out: str | os.PathLike | None = None,
    *,
    cylinders: np.ndarray | None = None,
    path: np.ndarray | None = None,
    title: str | None = None,
) -> Figure:
    """Figures 10-12 on one page; saved to ``out`` if given. Returns the figure."""
    plt = _plt()
    fig = plt.figure(figsize=(17, 8), constrained_layout=True)
    # constrained layout does not see a 3-D axes' tick and axis labels, which reach past
    # its box: an empty spacer column keeps "z (m)" clear of the derivative labels
    gs = fig.add_gridspec(4, 4, width_ratios=[1, 1.5, 0.12, 1])
    left = [fig.add_subplot(gs[i, 0]) for i in range(4)]
    right = [fig.add_subplot(gs[i, 3]) for i in range(4)]
    mid = fig.add_subplot(gs[:, 1], projection="3d")
    plot_positions(traj, left)
    plot_world(traj, cylinders, path, ax=mid)
    mid.set_box_aspect(None, zoom=0.92)
    plot_derivatives(traj, right)
    if title:
        fig.suptitle(title)
    if out is not None:
        fig.savefig(out, dpi=110)
    return fig
