"""Figures of a tracking run (paper Figure 13). Functions return the figure; none shows it."""

from __future__ import annotations

import math
import os
import textwrap
from typing import TYPE_CHECKING, Literal, TypedDict

import numpy as np

from .simulate import TrackingResult

if TYPE_CHECKING:  # matplotlib is imported on first use
    from matplotlib.figure import Figure

__all__ = ["plot_tracking"]

#: Smallest error drawn on the log-scale panels (the nominal error is ~1e-7 m; exact zeros
#: at t = 0 would otherwise vanish from a log axis).
_LOG_FLOOR = 1e-9


class _LineStyle(TypedDict, total=False):
    """Keyword arguments of ``Axes.plot`` and ``Line2D`` for one drawn line."""

    ls: Literal["-", "--", ":"]
    color: str
    lw: float


_REF_STYLE: _LineStyle = {"ls": "--", "color": "tab:red", "lw": 1.3}
_FLOWN_STYLE: _LineStyle = {"color": "tab:blue", "lw": 1.0}
_DIST_COLOUR = "tab:orange"


def plot_tracking(result: TrackingResult, path: str | os.PathLike | None = None) -> Figure:
    """Position loop (a) and attitude loop (b): reference against flown, and the errors.

    Rows: the three positions and angles (reference dashed, flown solid), the per-axis
    errors, and the error norms on a log scale (where convergence shows). The disturbance
    window is shaded; dotted lines mark t0 + T and, after a pulse, pulse end + T (from where
    ``max_position_error_after_recovery_m`` is measured).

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
    from matplotlib.artist import Artist
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    fig = Figure(figsize=(13, 13.5), layout="constrained")
    axes = fig.subplots(5, 2, sharex=True)
    t = result.t
    ref_pos = result.flat[:, 0, :3]
    pos = result.state[:, :3]
    att = result.state[:, 6:9]
    att_d = result.attitude_d.copy()
    # show ψ_d on the branch of the measured ψ
    att_d[:, 2] = att[:, 2] - result.attitude_error[:, 2]
    for i, name in enumerate(("x", "y", "z")):
        ax = axes[i, 0]
        ax.plot(t, ref_pos[:, i], **_REF_STYLE)
        ax.plot(t, pos[:, i], **_FLOWN_STYLE)
        ax.set_ylabel(f"{name} (m)")
    for i, name in enumerate(("roll φ", "pitch θ", "yaw ψ")):
        ax = axes[i, 1]
        ax.plot(t, att_d[:, i], **_REF_STYLE)
        ax.plot(t, att[:, i], **_FLOWN_STYLE)
        ax.set_ylabel(f"{name} (rad)")
    ep, ea = result.position_error, result.attitude_error
    for i, name in enumerate(("x", "y", "z")):
        axes[3, 0].plot(t, ep[:, i], lw=1.0, label=f"e_{name}")
    for i, name in enumerate(("φ", "θ", "ψ")):
        axes[3, 1].plot(t, ea[:, i], lw=1.0, label=f"e_{name}")
    axes[3, 0].set_ylabel("position error (m)")
    axes[3, 1].set_ylabel("attitude error (rad)")
    for ax in axes[3]:
        ax.legend(loc="best", fontsize=9, ncol=3)
    for ax, err, label in (
        (axes[4, 0], ep, "‖position error‖ (m)"),
        (axes[4, 1], ea, "‖attitude error‖ (rad)"),
    ):
        ax.semilogy(t, np.maximum(np.linalg.norm(err, axis=1), _LOG_FLOOR), color="k", lw=1.0)
        ax.set_ylabel(label)
        ax.set_xlabel("t (s)")

    t0, t_end = result.settle_window_s
    T = t_end - t0
    marks = [(t_end, "0.35", "t0 + T")]
    handles: list[Artist] = [
        Line2D([], [], **_REF_STYLE, label="reference"),
        Line2D([], [], **_FLOWN_STYLE, label="flown"),
    ]
    window = result.disturbance_window_s if result.disturbance is not None else None
    if window is not None:
        d0, d1 = window
        d1_drawn = min(d1, float(t[-1])) if t.size else d1
        for ax in axes.ravel():
            ax.axvspan(d0, d1_drawn, color=_DIST_COLOUR, alpha=0.18, lw=0)
        handles.append(Patch(color=_DIST_COLOUR, alpha=0.35, label=_window_label(result)))
        if math.isfinite(d1):
            marks.append((d1 + T, "tab:green", "pulse end + T"))
    for ax in axes.ravel():
        ax.grid(True, lw=0.3)
        ax.tick_params(labelsize=10)
        ax.yaxis.label.set_size(11)
        for x, colour, _ in marks:
            if t.size and t[0] <= x <= t[-1]:
                ax.axvline(x, color=colour, lw=1.0, ls=":")
    handles += [Line2D([], [], color=c, lw=1.0, ls=":", label=lab) for _, c, lab in marks]
    axes[0, 0].set_title("(a) position loop", fontsize=12)
    axes[0, 1].set_title("(b) attitude loop", fontsize=12)
    fig.legend(handles=handles, loc="outside lower center", ncol=len(handles), fontsize=10)
    m = result.metrics()
    title = (
        f"{result.controller}: {m['status']}, RMSE {m['rmse_position_m']:.3g} m / "
        f"{m['rmse_attitude_rad']:.3g} rad; "
        + (_window_label(result) if result.disturbance is not None else "no disturbance")
        + f"; limits: {_limits_label(m['limits'])}"
    )
    if result.reason:
        title += "\n" + textwrap.fill(result.reason, 150)
    fig.suptitle(title, fontsize=12)
    if path is not None:
        fig.savefig(path, dpi=110)
    return fig


def _window_label(result: TrackingResult) -> str:
    d = result.disturbance or {}
    label = d.get("label")
    if label:
        return f"disturbance: {label}"
    return "disturbance on"


def _limits_label(limits: dict) -> str:
    parts = []
    if limits.get("thrust_to_weight") is not None:
        parts.append(f"thrust-to-weight {limits['thrust_to_weight']:.3g}")
    if limits.get("max_tilt_deg") is not None:
        parts.append(f"tilt {limits['max_tilt_deg']:.3g} deg")
    if limits.get("max_torque_nm") is not None:
        parts.append(f"torque {limits['max_torque_nm']:.3g} N·m")
    return ", ".join(parts) if parts else "none"
