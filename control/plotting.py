"""Figures of a tracking run (paper Figure 13). Functions return the figure; none shows it."""

from __future__ import annotations

import os

import numpy as np

from .simulate import TrackingResult

__all__ = ["plot_tracking"]


def plot_tracking(result: TrackingResult, path: str | os.PathLike | None = None):
    """Position loop (a) and attitude loop (b): reference vs actual, and the errors.

    Parameters
    ----------
    result : TrackingResult
    path : path-like, optional
        Save the figure there (PNG) as well.

    Returns
    -------
    matplotlib.figure.Figure
        The caller closes it (``plt.close(fig)``).
    """
    from matplotlib.figure import Figure

    fig = Figure(figsize=(12, 10), layout="constrained")
    axes = fig.subplots(4, 2, sharex=True)
    t = result.t
    ref_pos = result.flat[:, 0, :3]
    pos = result.state[:, :3]
    att = result.state[:, 6:9]
    att_d = result.attitude_d.copy()
    # show ψ_d on the branch of the measured ψ
    att_d[:, 2] = att[:, 2] - result.attitude_error[:, 2]
    for i, name in enumerate(("x", "y", "z")):
        ax = axes[i, 0]
        ax.plot(t, ref_pos[:, i], "--", color="tab:red", lw=1.2, label=f"{name}_d")
        ax.plot(t, pos[:, i], color="tab:blue", lw=1.0, label=name)
        ax.set_ylabel(f"{name} (m)")
        ax.legend(loc="upper right", fontsize=8)
    for i, name in enumerate(("φ", "θ", "ψ")):
        ax = axes[i, 1]
        ax.plot(t, att_d[:, i], "--", color="tab:red", lw=1.2, label=f"{name}_d")
        ax.plot(t, att[:, i], color="tab:blue", lw=1.0, label=name)
        ax.set_ylabel(f"{name} (rad)")
        ax.legend(loc="upper right", fontsize=8)
    ep, ea = result.position_error, result.attitude_error
    for i, name in enumerate(("x", "y", "z")):
        axes[3, 0].plot(t, ep[:, i], lw=1.0, label=f"e_{name}")
    for i, name in enumerate(("φ", "θ", "ψ")):
        axes[3, 1].plot(t, ea[:, i], lw=1.0, label=f"e_{name}")
    axes[3, 0].set_ylabel("position error (m)")
    axes[3, 1].set_ylabel("attitude error (rad)")
    for ax in axes[3]:
        ax.set_xlabel("t (s)")
        ax.legend(loc="upper right", fontsize=8, ncol=3)
    t0, t_end = result.settle_window_s
    marks = [(t_end, "t0+T", "0.5")]
    if result.disturbance is not None:
        marks.append((result.disturbance["start_s"], "disturbance", "tab:orange"))
    for ax in axes.ravel():
        ax.grid(True, lw=0.3)
        for x, _, colour in marks:
            if t.size and t[0] <= x <= t[-1]:
                ax.axvline(x, color=colour, lw=0.8, ls=":")
    axes[0, 0].set_title("(a) position loop")
    axes[0, 1].set_title("(b) attitude loop")
    m = result.metrics()
    fig.suptitle(
        f"{result.controller}: {m['status']}, RMSE {m['rmse_position_m']:.3g} m / "
        f"{m['rmse_attitude_rad']:.3g} rad"
        + (", disturbance on" if result.disturbance is not None else "")
    )
    if np.any(result.saturated):
        fig.text(0.01, 0.005, f"{int(result.saturated.sum())} saturated steps", fontsize=8)
    if path is not None:
        fig.savefig(path, dpi=110)
    return fig
