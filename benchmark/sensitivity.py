"""Sensitivity of a planner to one parameter: metric against value, with intervals.

A sweep is a set of variants of one base planner that differ in exactly one parameter
(``BDIPRRTstar+greedy[k_e=1.1]``, ``BDIPRRTstar+greedy[k_e=1.5]``, …; the other bracketed
parameters, if any, equal). :func:`find_sweeps` finds them among a database's planner labels,
:func:`sensitivity_table` computes, per world and value, the success rate with its Wilson
interval and the medians of time to first solution, final length and collision checks
with distribution-free order-statistic intervals (failures censored as +inf, as in the
report), and :func:`sensitivity_figures` draws one figure per swept parameter.

Order-statistic intervals rather than a bootstrap: they need no random draws, are exact
for any continuous distribution, and stay correct when some runs are censored (a bound is
then ∞ when that many runs failed).
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from . import stats
from .compare import log_axis
from .config import ConfigError, split_variant

__all__ = ["Sweep", "find_sweeps", "fig_sensitivity", "sensitivity_figures", "sensitivity_table"]

#: (runs column, panel title, unit) of the rank metrics drawn; ``checks`` only if recorded.
RANK_METRICS = (
    ("t_first", "time to first solution", "s"),
    ("length", "final length", "m"),
    ("checks", "collision checks", ""),
)
#: Series drawn side by side at one value are shifted by this fraction of the x range so
#: their intervals do not hide each other.
DODGE_FRACTION = 0.012


@dataclass(frozen=True)
class Sweep:
    """Variants of ``base`` that differ only in ``parameter``.

    Attributes
    ----------
    base : str
        The registry name the variants share (``BDIPRRTstar+greedy``).
    parameter : str
        The swept parameter (``k_e``).
    fixed : tuple of (str, str)
        The other bracketed parameters, equal in every variant of the sweep.
    values : tuple of str
        The swept values, in plotting order (numeric order when all are numbers).
    labels : tuple of str
        The planner label of each value.
    numeric : bool
        Whether every value is a number (then the x axis is numeric).
    """

    base: str
    parameter: str
    fixed: tuple[tuple[str, str], ...]
    values: tuple[str, ...]
    labels: tuple[str, ...]
    numeric: bool

    @property
    def title(self) -> str:
        extra = ",".join(f"{k}={v}" for k, v in self.fixed)
        return f"{self.base}[{extra}]" if extra else self.base

    def x(self) -> np.ndarray:
        """Positions on the x axis: the values, or 0, 1, … for categorical ones."""
        if self.numeric:
            return np.array([float(v) for v in self.values])
        return np.arange(len(self.values), dtype=float)


def _is_number(text: str) -> bool:
    try:
        return math.isfinite(float(text))
    except ValueError:
        return False


def find_sweeps(labels: Iterable[str], min_values: int = 2) -> list[Sweep]:
    """Every one-parameter sweep among planner labels.

    Parameters
    ----------
    labels : iterable of str
        Planner labels as in the database (``Name`` or ``Name[k=v,...]``).
    min_values : int
        Fewest distinct values that make a sweep.

    Returns
    -------
    list of Sweep
        In order of first appearance; a grid over two parameters gives one sweep per
        parameter and value of the other.
    """
    parsed: list[tuple[str, str, dict[str, str]]] = []
    for label in dict.fromkeys(labels):
        try:
            base, params = split_variant(label)
        except ConfigError:
            continue
        if params:
            parsed.append((label, base, params))
    groups: dict[tuple[str, str, tuple[tuple[str, str], ...]], dict[str, str]] = {}
    for label, base, params in parsed:
        for p, v in params.items():
            fixed = tuple(sorted((k, x) for k, x in params.items() if k != p))
            groups.setdefault((base, p, fixed), {}).setdefault(v, label)
    out = []
    for (base, p, fixed), by_value in groups.items():
        if len(by_value) < min_values:
            continue
        numeric = all(_is_number(v) for v in by_value)
        values = sorted(by_value, key=float) if numeric else list(by_value)
        out.append(
            Sweep(base, p, fixed, tuple(values), tuple(by_value[v] for v in values), numeric)
        )
    return out


def _checks(runs: pd.DataFrame) -> pd.Series | None:
    if "checks" in runs and runs["checks"].notna().any():
        return runs["checks"].astype(float)
    if {"state_checks", "segment_checks"} <= set(runs) and runs["state_checks"].notna().any():
        return runs["state_checks"].astype(float) + runs["segment_checks"].astype(float)
    return None


def sensitivity_table(
    runs: pd.DataFrame, sweep: Sweep, confidence: float = stats.CONFIDENCE
) -> pd.DataFrame:
    """Per world and value: success with a Wilson interval, medians with 95 % intervals.

    Parameters
    ----------
    runs : DataFrame
        As :func:`uavbench.benchmark.report.load_runs` returns it (``experiment``,
        ``planner``, ``ok``, ``t_first`` in s, ``length`` in m, optionally ``checks`` or
        ``state_checks``/``segment_checks``).
    sweep : Sweep
    confidence : float
        Level of every interval.

    Returns
    -------
    DataFrame
        Columns ``experiment``, ``value``, ``x``, ``label``, ``n``, ``successes``,
        ``success``, ``success_lo``, ``success_hi`` and, per rank metric ``m`` in
        ``t_first``, ``length`` (and ``checks`` when recorded), ``m``, ``m_lo``, ``m_hi``
        (median and its order-statistic interval; inf when that many runs failed).
    """
    checks = _checks(runs)
    if checks is not None:
        runs = runs.assign(checks=checks)
    rows = []
    xs = sweep.x()
    for exp in dict.fromkeys(runs["experiment"]):
        r_exp = runs[runs["experiment"] == exp]
        for value, x, label in zip(sweep.values, xs, sweep.labels, strict=True):
            r = r_exp[r_exp["planner"] == label]
            if r.empty:
                continue
            k, n = int(r["ok"].sum()), len(r)
            lo, hi = stats.wilson_interval(k, n, confidence)
            row: dict[str, Any] = {
                "experiment": exp,
                "value": value,
                "x": float(x),
                "label": label,
                "n": n,
                "successes": k,
                "success": k / n,
                "success_lo": lo,
                "success_hi": hi,
            }
            for col, _, _ in RANK_METRICS:
                if col not in r:
                    continue
                v = r[col].to_numpy(float)
                v = v[~np.isnan(v)]
                row[col], row[f"{col}_lo"], row[f"{col}_hi"] = stats.median_ci(v, confidence)
            rows.append(row)
    return pd.DataFrame(rows)


def _draw(ax, x: np.ndarray, mid: np.ndarray, lo: np.ndarray, hi: np.ndarray, colour) -> None:
    """Median with its interval; an infinite upper bound reaches the top (arrow)."""
    fin = np.isfinite(mid)
    ax.plot(x[fin], mid[fin], "o-", color=colour, ms=4, lw=1.2)
    for xi, m, a, b in zip(x, mid, lo, hi, strict=True):
        if not np.isfinite(a):
            continue
        top = b if np.isfinite(b) else None
        if top is None:
            ax.annotate(
                "",
                xy=(xi, 1.0),
                xycoords=("data", "axes fraction"),
                xytext=(xi, a),
                textcoords="data",
                arrowprops={"arrowstyle": "->", "color": colour, "lw": 1.0},
            )
        else:
            ax.vlines(xi, a, top, color=colour, lw=1.0)
        if not np.isfinite(m):
            ax.plot(
                [xi], [1.0], "^", color=colour, transform=ax.get_xaxis_transform(), clip_on=False
            )


def fig_sensitivity(
    table: pd.DataFrame, sweep: Sweep, path: str | os.PathLike, *, dpi: int = 90
) -> Path:
    """One figure for one sweep: success, then each recorded rank metric, against the value.

    One line per world; bars are 95 % intervals (Wilson for success, order-statistic for
    medians); a triangle at the top marks a median that is ∞ (more than half the runs
    failed).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    metrics = [(c, t, u) for c, t, u in RANK_METRICS if c in table and table[c].notna().any()]
    fig, axes = plt.subplots(
        1, 1 + len(metrics), figsize=(3.4 * (1 + len(metrics)), 3.3), squeeze=False
    )
    axes = axes[0]
    exps = list(dict.fromkeys(table["experiment"]))
    cmap = matplotlib.colormaps["tab10"]
    xs = sweep.x()
    span = float(xs.max() - xs.min()) if xs.size > 1 else 1.0
    for i, exp in enumerate(exps):
        t = table[table["experiment"] == exp]
        dx = (i - (len(exps) - 1) / 2) * DODGE_FRACTION * span
        x = t["x"].to_numpy(float) + dx
        col = cmap(i % cmap.N)
        p = t["success"].to_numpy(float)
        axes[0].errorbar(
            x,
            p,
            # clipped: Wilson bounds equal the rate to rounding at 0 % and 100 %
            yerr=np.maximum(
                0.0, [p - t["success_lo"].to_numpy(float), t["success_hi"].to_numpy(float) - p]
            ),
            fmt="o-",
            color=col,
            ms=4,
            lw=1.2,
            capsize=3,
            label=exp,
        )
        for ax, (c, _, _) in zip(axes[1:], metrics, strict=True):
            _draw(
                ax,
                x,
                t[c].to_numpy(float),
                t[f"{c}_lo"].to_numpy(float),
                t[f"{c}_hi"].to_numpy(float),
                col,
            )
    axes[0].set_ylim(-0.02, 1.05)
    axes[0].set_title("success (Wilson 95 %)", fontsize=9)
    for ax, (c, title, unit) in zip(axes[1:], metrics, strict=True):
        ax.set_title(f"{title}: median (95 %)", fontsize=9)
        if unit:
            ax.set_ylabel(unit, fontsize=8)
        if c in ("t_first", "checks"):
            ax.set_yscale("log")
            log_axis(ax.yaxis)
    for ax in axes:
        ax.set_xlabel(sweep.parameter, fontsize=9)
        ax.tick_params(labelsize=8)
        ax.grid(color="0.92")
        if not sweep.numeric:
            ax.set_xticks(xs, sweep.values, rotation=20, fontsize=8)
    if len(exps) > 1:
        axes[0].legend(fontsize=7, loc="lower left")
    fig.suptitle(f"{sweep.title}: sensitivity to {sweep.parameter}", fontsize=10)
    fig.tight_layout()
    out = Path(path)
    fig.savefig(out, dpi=dpi)
    plt.close(fig)
    return out


_SLUG = re.compile(r"[^A-Za-z0-9]+")


def _slug(text: str) -> str:
    return _SLUG.sub("_", text).strip("_") or "x"


def sensitivity_figures(
    runs: pd.DataFrame,
    out_dir: str | os.PathLike,
    *,
    experiments: Sequence[str] | None = None,
    confidence: float = stats.CONFIDENCE,
    dpi: int = 90,
) -> list[Path]:
    """Draw one sensitivity figure per swept parameter found among ``runs``' planners.

    Parameters
    ----------
    runs : DataFrame
        As :func:`uavbench.benchmark.report.load_runs` returns it.
    out_dir : path
        Folder for the PNGs (created if missing): ``sensitivity_<planner>_<parameter>.png``.
    experiments : sequence of str, optional
        Only these worlds (default: all, one line each).
    confidence : float
        Level of every interval.
    dpi : int
        Figure resolution.

    Returns
    -------
    list of Path
        The figures written, in the order of :func:`find_sweeps`; empty when no planner
        label is part of a sweep.
    """
    out = Path(out_dir)
    if experiments is not None:
        runs = runs[runs["experiment"].isin(list(experiments))]
    sweeps = find_sweeps(runs["planner"])
    if not sweeps:
        return []
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for sw in sweeps:
        table = sensitivity_table(runs, sw, confidence)
        if table.empty:
            continue
        name = f"sensitivity_{_slug(sw.title)}_{_slug(sw.parameter)}.png"
        paths.append(fig_sensitivity(table, sw, out / name, dpi=dpi))
    return paths
