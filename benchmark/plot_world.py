"""Drawing a :class:`~uavbench.benchmark.world.CylinderWorld` on a matplotlib axes.

:func:`draw_world` draws obstacles, bounds, start and goal on a 2-D axes (circles; a 3-D
world is then seen from above) or on a 3-D axes (cylinders as low-resolution surfaces).
It returns the axes and never shows or saves a figure: callers (``uavbench plan --plot``,
reports) own the figure. All obstacles go into one collection per layer, so drawing
stays a matter of seconds for worlds of ten thousand cylinders (one artist per cylinder
took minutes).
"""

from __future__ import annotations

import numpy as np

__all__ = ["draw_world"]

#: Facets around a cylinder in 3-D (enough to read, cheap for 250 cylinders).
_FACETS = 16
_OBSTACLE = "#8c8c8c"
_INFLATION = "#d9d9d9"


def draw_world(ax, world, *, inflation: bool = True, label: bool = True):
    """Draw ``world`` on ``ax`` (a 2-D or a 3-D matplotlib axes); return ``ax``.

    Parameters
    ----------
    ax : matplotlib.axes.Axes or mpl_toolkits.mplot3d.axes3d.Axes3D
    world : CylinderWorld
    inflation : bool
        Also draw each obstacle's inflated footprint (``radius + uav_radius +
        safety_margin``) in light grey (2-D axes only).
    label : bool
        Label start and goal for a legend.
    """
    is3d = getattr(ax, "name", "") == "3d"
    if is3d and world.dim != 3:
        raise ValueError("draw_world: a 3-D axes needs a 3-D world")
    if is3d:
        _draw_3d(ax, world)
    else:
        _draw_2d(ax, world, inflation)
    s, g = world.start, world.goal
    kw_s = {"label": "start"} if label else {}
    kw_g = {"label": "goal"} if label else {}
    if is3d:
        ax.scatter(*s[:3], color="tab:green", s=40, depthshade=False, zorder=5, **kw_s)
        ax.scatter(*g[:3], color="tab:red", s=40, depthshade=False, zorder=5, **kw_g)
    else:
        ax.plot(s[0], s[1], "o", color="tab:green", ms=7, zorder=5, **kw_s)
        ax.plot(g[0], g[1], "*", color="tab:red", ms=11, zorder=5, **kw_g)
    return ax


def _draw_2d(ax, world, inflation: bool) -> None:
    from matplotlib.collections import PatchCollection
    from matplotlib.patches import Circle, Rectangle

    lo, hi = world.low, world.high
    rows = world.cylinder_rows
    layers = [(world.inflation, _INFLATION, 0)] if inflation else []
    layers.append((0.0, _OBSTACLE, 1))
    for extra, colour, z in layers:
        circles = [Circle((x, y), r + extra) for x, y, r in rows[:, :3].tolist()]
        ax.add_collection(PatchCollection(circles, facecolor=colour, linewidth=0, zorder=z))
    ax.add_patch(
        Rectangle((lo[0], lo[1]), hi[0] - lo[0], hi[1] - lo[1], fill=False, color="k", lw=0.8)
    )
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def _draw_3d(ax, world) -> None:
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    lo, hi = world.low, world.high
    rows = world.cylinder_rows
    theta = np.linspace(0.0, 2.0 * np.pi, _FACETS + 1)
    ct, st = np.cos(theta), np.sin(theta)
    if len(rows):
        # one quad per facet and cylinder: corners (k, k+1) at the bottom, then the top
        x = rows[:, None, 0] + rows[:, None, 2] * ct[None, :]
        y = rows[:, None, 1] + rows[:, None, 2] * st[None, :]
        z0 = np.maximum(rows[:, 3], lo[2])[:, None].repeat(_FACETS, axis=1)
        z1 = np.minimum(rows[:, 4], hi[2])[:, None].repeat(_FACETS, axis=1)
        quads = np.stack(
            [
                np.stack([x[:, :-1], y[:, :-1], z0], axis=-1),
                np.stack([x[:, 1:], y[:, 1:], z0], axis=-1),
                np.stack([x[:, 1:], y[:, 1:], z1], axis=-1),
                np.stack([x[:, :-1], y[:, :-1], z1], axis=-1),
            ],
            axis=2,
        ).reshape(-1, 4, 3)
        ax.add_collection3d(
            Poly3DCollection(quads, facecolors=_OBSTACLE, alpha=0.35, linewidth=0, shade=True)
        )
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_zlim(lo[2], hi[2])
    ax.set_box_aspect((hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]))
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
