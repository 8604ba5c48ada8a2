"""The summary figure: no text of one panel overlaps a text of another."""

from __future__ import annotations

import itertools

import numpy as np

from uavbench.trajectory.generate import solve_trajectory
from uavbench.trajectory.interpolation import adaptive_control_points
from uavbench.trajectory.plots import plot_summary
from uavbench.trajectory.timing import allocate_times


def test_summary_figure_labels_do_not_overlap(tmp_path):
    # a route across a dense250-sized box, climbing 20 m (the layout of the example report)
    rng = np.random.default_rng(8)
    path = np.linspace([10.0, 10.0, 5.0], [75.0, 75.0, 25.0], 8)
    path[1:-1] += rng.uniform(-3.0, 3.0, size=(6, 3))
    cps = adaptive_control_points(path)
    traj, _, _ = solve_trajectory(cps, allocate_times(cps).segment_times_s)
    cyl = np.array([[30.0, 20.0, 1.5, 0.0, 30.0], [50.0, 60.0, 2.0, 0.0, 30.0]])
    out = tmp_path / "summary.png"
    fig = plot_summary(traj, out, cylinders=cyl, path=path, title="layout")
    assert out.stat().st_size > 10_000
    fig.canvas.draw()  # label positions of a 3-D axes exist only after a draw
    renderer = fig.canvas.get_renderer()
    texts = []  # (axes, text): axis labels and tick labels of every axes
    for i, ax in enumerate(fig.axes):
        axes = [ax.xaxis, ax.yaxis] + ([ax.zaxis] if hasattr(ax, "zaxis") else [])
        for axis in axes:
            lo, hi = sorted(axis.get_view_interval())
            ticks = [  # drawn ones: matplotlib keeps labels for ticks outside the view
                t.label1 for t in axis.get_major_ticks() if lo <= t.get_loc() <= hi
            ]
            texts += [(i, axis.label)] + [(i, t) for t in ticks]
    texts = [(i, t) for i, t in texts if t.get_text() and t.get_visible()]
    assert {"z (m)", "acceleration (m/s²)"} <= {t.get_text() for _, t in texts}
    boxes = [(i, t.get_text(), t.get_window_extent(renderer)) for i, t in texts]
    for (i, name_a, a), (j, name_b, b) in itertools.combinations(boxes, 2):
        if i != j:  # texts of different axes
            assert not a.overlaps(b), f"{name_a!r} overlaps {name_b!r}"
