"""Statistical report from a benchmark database: Markdown + self-contained HTML + PNGs.

Reads the OMPL benchmark database (``runs``, ``progress``, ``plannerConfigs``,
``experiments``) with pandas. Every number in the report is computed here from the
database (and ``config.json`` for the methods paragraph).

Honest-statistics rules:

- a failed run is never dropped: success rates carry Wilson 95 % intervals; time to first
  solution and final length of failed runs are censored (+inf: worse than any solved
  run) in medians, ECDFs and the rank tests, and drawn as censored markers in box plots;
- lengths are reported in metres and relative to the best path any planner found on the
  same world (and to the straight line);
- pairwise Mann–Whitney U tests with Holm correction and Vargha–Delaney A12 effect sizes;
- wall time is shown beside hardware-independent effort (collision checks, samples,
  nodes), with the language each planner runs in.
"""

from __future__ import annotations

import base64
import html
import json
import math
import os
import sqlite3
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from . import stats

__all__ = ["Report", "compact_png", "load_progress", "load_runs", "write_report"]

#: Figure resolution; keeps the example report small.
DPI = 90


def compact_png(path: str | os.PathLike) -> None:
    """Rewrite a plot PNG with a 256-colour palette (about 2-3x smaller, same look).

    Line plots use few colours, so an adaptive palette without dithering keeps them
    visually identical; reports that embed many figures stay small.
    """
    from PIL import Image

    p = Path(path)
    with Image.open(p) as im:
        if im.mode == "P":
            return
        q = im.convert("RGB").quantize(
            colors=256, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE
        )
    tmp = p.with_name(p.name + ".tmp")
    q.save(tmp, format="PNG", optimize=True)
    os.replace(tmp, p)


# ---------------------------------------------------------------------------- loading


def _settings_dict(settings: str) -> dict[str, str]:
    out = {}
    for part in (settings or "").split("\n;"):
        k, sep, v = part.strip().strip(";").partition(" = ")
        if sep:
            out[k.strip()] = v.strip()
    return out


def load_runs(db: str | os.PathLike) -> pd.DataFrame:
    """One row per run with experiment, planner, language and derived columns.

    Derived: ``ok`` (exact solution), ``t_first`` (time to first exact solution; inf if
    none), ``length`` (final length; inf if none), ``rel_best`` (length / best length any
    planner found on that world), ``rel_straight``.
    """
    with sqlite3.connect(db) as conn:
        runs = pd.read_sql("SELECT * FROM runs", conn)
        cfgs = pd.read_sql("SELECT id, name, settings FROM plannerConfigs", conn)
        exps = pd.read_sql("SELECT * FROM experiments", conn)
    cfgs["planner"] = cfgs["name"].str.replace(r"^(geometric_|control_)", "", regex=True)
    cfgs["language"] = [
        _settings_dict(s).get("language", "C++") for s in cfgs["settings"].fillna("")
    ]
    runs = runs.merge(
        cfgs[["id", "planner", "language"]],
        left_on="plannerid",
        right_on="id",
        suffixes=("", "_cfg"),
    )
    keep = ["id", "name", "timelimit"] + [
        c for c in ("straight_line", "world_seed", "cylinders", "dimension") if c in exps
    ]
    runs = runs.merge(
        exps[keep].rename(columns={"id": "eid", "name": "experiment"}),
        left_on="experimentid",
        right_on="eid",
    )
    ok = runs["solved"].fillna(0).astype(int).astype(bool)
    runs["ok"] = ok
    fst = runs.get("first_solution_time")
    t_first = fst.where(fst.notna(), runs["time"]) if fst is not None else runs["time"]
    runs["t_first"] = np.where(ok, t_first.astype(float), np.inf)
    runs["length"] = np.where(ok, runs["solution_length"].astype(float), np.inf)
    best = runs[ok].groupby("experiment")["length"].min()
    runs["best_known"] = runs["experiment"].map(best)
    runs["rel_best"] = runs["length"] / runs["best_known"]
    if "straight_line" in runs:
        runs["rel_straight"] = runs["length"] / runs["straight_line"].astype(float)
    return runs


def load_progress(db: str | os.PathLike) -> pd.DataFrame:
    with sqlite3.connect(db) as conn:
        cols = [r[1] for r in conn.execute("PRAGMA table_info(progress)")]
        if "best_cost" not in cols:
            return pd.DataFrame(columns=["runid", "time", "best_cost"])
        return pd.read_sql("SELECT runid, time, best_cost FROM progress", conn)


def cost_curves(runs: pd.DataFrame, progress: pd.DataFrame, grid: np.ndarray) -> np.ndarray:
    """Best cost of each run (rows) at each grid time (columns); inf before a solution.

    A run's last recorded cost holds after it stops (a first-solution planner keeps its
    path); a run with no solution stays at inf.
    """
    out = np.full((len(runs), grid.size), np.inf)
    by_run = {rid: g.sort_values("time") for rid, g in progress.groupby("runid")}
    for i, rid in enumerate(runs["id"].to_numpy()):
        g = by_run.get(rid)
        if g is None:
            continue
        t = g["time"].to_numpy(float)
        c = g["best_cost"].to_numpy(float)
        c = np.where(np.isnan(c), np.inf, c)
        c = np.minimum.accumulate(c)
        idx = np.searchsorted(t, grid, side="right") - 1
        valid = idx >= 0
        out[i, valid] = c[idx[valid]]
    return out


# ---------------------------------------------------------------------------- document


@dataclass
class Report:
    """A document as blocks, rendered to Markdown and to self-contained HTML."""

    title: str
    blocks: list[tuple[str, Any]] = field(default_factory=list)

    def h(self, text: str, level: int = 2) -> None:
        self.blocks.append(("h", (level, text)))

    def p(self, text: str) -> None:
        self.blocks.append(("p", text))

    def ul(self, items: list[str]) -> None:
        self.blocks.append(("ul", list(items)))

    def table(self, header: list[str], rows: list[list[Any]]) -> None:
        self.blocks.append(("table", (header, rows)))

    def image(self, path: Path, caption: str) -> None:
        self.blocks.append(("img", (path, caption)))

    def markdown(self, base: Path) -> str:
        out = [f"# {self.title}\n"]
        for kind, val in self.blocks:
            if kind == "h":
                out.append(f"{'#' * val[0]} {val[1]}\n")
            elif kind == "p":
                out.append(val + "\n")
            elif kind == "ul":
                out.extend(f"- {item}" for item in val)
                out.append("")
            elif kind == "table":
                header, rows = val
                out.append("| " + " | ".join(header) + " |")
                out.append("|" + "---|" * len(header))
                for r in rows:
                    out.append("| " + " | ".join(str(c) for c in r) + " |")
                out.append("")
            elif kind == "img":
                path, caption = val
                out.append(f"![{caption}]({os.path.relpath(path, base)})\n")
                out.append(f"*{caption}*\n")
        return "\n".join(out)

    def html(self) -> str:
        body = [f"<h1>{html.escape(self.title)}</h1>"]
        for kind, val in self.blocks:
            if kind == "h":
                body.append(f"<h{val[0]}>{html.escape(val[1])}</h{val[0]}>")
            elif kind == "p":
                body.append(f"<p>{_inline(val)}</p>")
            elif kind == "ul":
                body.append("<ul>" + "".join(f"<li>{_inline(i)}</li>" for i in val) + "</ul>")
            elif kind == "table":
                header, rows = val
                th = "".join(f"<th>{html.escape(str(c))}</th>" for c in header)
                trs = "".join(
                    "<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in r) + "</tr>"
                    for r in rows
                )
                body.append(f"<table><thead><tr>{th}</tr></thead><tbody>{trs}</tbody></table>")
            elif kind == "img":
                path, caption = val
                data = base64.b64encode(Path(path).read_bytes()).decode("ascii")
                body.append(
                    f'<figure><img alt="{html.escape(caption)}" '
                    f'src="data:image/png;base64,{data}"><figcaption>'
                    f"{html.escape(caption)}</figcaption></figure>"
                )
        style = (
            "body{font-family:system-ui,sans-serif;max-width:1100px;margin:2em auto;"
            "padding:0 1em;line-height:1.45;color:#222}table{border-collapse:collapse;"
            "margin:1em 0;font-size:0.9em}td,th{border:1px solid #ccc;padding:3px 7px;"
            "text-align:right}th{background:#f3f3f3}td:first-child{text-align:left}"
            "img{max-width:100%}figcaption{font-size:0.9em;color:#555}code{background:#f4f4f4}"
        )
        return (
            "<!DOCTYPE html><html><head><meta charset='utf-8'>"
            f"<title>{html.escape(self.title)}</title><style>{style}</style></head>"
            f"<body>{''.join(body)}</body></html>\n"
        )


def _inline(text: str) -> str:
    """Minimal Markdown inline rendering for paragraphs: `code` and **bold**."""
    import re

    t = html.escape(text)
    t = re.sub(r"`([^`]+)`", r"<code>\1</code>", t)
    t = re.sub(r"\*\*([^*]+)\*\*", r"<b>\1</b>", t)
    return t


# ---------------------------------------------------------------------------- formatting


def _f(x: float, digits: int = 3) -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "–"
    if math.isinf(x):
        return "∞"
    return f"{x:.{digits}g}" if abs(x) < 10**digits else f"{x:.0f}"


def _mean_sd(v: np.ndarray, digits: int = 3) -> str:
    v = v[np.isfinite(v)]
    if v.size == 0:
        return "–"
    return f"{_f(float(v.mean()), digits)} ± {_f(float(v.std(ddof=1)) if v.size > 1 else 0.0, 2)}"


def _median_iqr(v: np.ndarray, digits: int = 3) -> str:
    """Median [IQR] over all runs; failures count as +inf (censored)."""
    if v.size == 0:
        return "–"
    q = np.percentile(v, [25, 50, 75]) if np.isfinite(v).all() else _inf_percentiles(v)
    return f"{_f(q[1], digits)} [{_f(q[0], digits)}–{_f(q[2], digits)}]"


def _inf_percentiles(v: np.ndarray) -> list[float]:
    s = np.sort(v)
    return [float(s[min(len(s) - 1, int(round(p * (len(s) - 1))))]) for p in (0.25, 0.5, 0.75)]


# ---------------------------------------------------------------------------- figures


def _save(fig, path: Path) -> Path:
    """Lay out, write at the report's resolution, close; returns ``path``."""
    import matplotlib.pyplot as plt

    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return path


def _planner_order(runs: pd.DataFrame) -> list[str]:
    return list(dict.fromkeys(runs.sort_values("plannerid")["planner"]))


def _colors(planners: list[str]) -> dict[str, Any]:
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
    col = _colors(planners)
    ax.bar(range(len(planners)), rates, yerr=[lo, hi], capsize=4, color=[col[p] for p in planners])
    ax.set_xticks(range(len(planners)), planners, rotation=25, ha="right", fontsize=8)
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("success rate")
    ax.set_title(f"{title}: exact solutions (Wilson 95 % intervals)", fontsize=10)
    return _save(fig, path)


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
    return _save(fig, path)


def fig_ecdf(runs: pd.DataFrame, planners: list[str], path: Path, title: str) -> Path:
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.5, 3.4))
    col = _colors(planners)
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
    return _save(fig, path)


def fig_cost_time(
    runs: pd.DataFrame,
    progress: pd.DataFrame,
    planners: list[str],
    path: Path,
    title: str,
    *,
    relative: bool,
) -> Path:
    """Median best cost over time with a 95 % order-statistic band; fraction solved below."""
    import matplotlib.pyplot as plt

    tmax = float(runs["timelimit"].max())
    grid = np.geomspace(1e-3, tmax * 1.05, 120)
    fig, (ax, ax2) = plt.subplots(
        2, 1, figsize=(7.5, 5.0), sharex=True, gridspec_kw={"height_ratios": [3, 1]}
    )
    col = _colors(planners)
    for p in planners:
        r = runs[runs["planner"] == p]
        curves = cost_curves(r, progress, grid)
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
    ax2.set_xlabel("time (s)")
    return _save(fig, path)


EFFORT_COLUMNS = [
    ("state_checks", "state checks"),
    ("segment_checks", "segment checks"),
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
    return _save(fig, path)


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
    fig, ax = plt.subplots(figsize=(7.5, 3.4))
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
    ax.legend(h1 + h2, l1 + l2, fontsize=7, loc="upper right")
    ax.set_title(title, fontsize=10)
    return _save(fig, path)


# ---------------------------------------------------------------------------- sections


def _summary_rows(runs: pd.DataFrame, planners: list[str]) -> list[list[Any]]:
    rows = []
    for p in planners:
        r = runs[runs["planner"] == p]
        k, n = int(r["ok"].sum()), len(r)
        lo, hi = stats.wilson_interval(k, n)
        tf = r["t_first"].to_numpy(float)
        ln = r["length"].to_numpy(float)
        rel = r["rel_best"].to_numpy(float)
        rows.append(
            [
                p,
                r["language"].iloc[0] if n else "",
                f"{k}/{n}",
                f"{k / n:.0%} [{lo:.0%}–{hi:.0%}]" if n else "–",
                _mean_sd(tf),
                _median_iqr(tf),
                _mean_sd(ln, 4),
                _median_iqr(ln, 4),
                _median_iqr(rel, 4),
                _median_iqr(r["rel_straight"].to_numpy(float), 4) if "rel_straight" in r else "–",
                _median_iqr(r["state_checks"].to_numpy(float)) if "state_checks" in r else "–",
                _median_iqr(r["segment_checks"].to_numpy(float)) if "segment_checks" in r else "–",
            ]
        )
    return rows


SUMMARY_HEADER = [
    "planner",
    "code",
    "solved",
    "success [95 % CI]",
    "t first (s) mean ± sd",
    "t first (s) median [IQR]",
    "length (m) mean ± sd",
    "length (m) median [IQR]",
    "length / best known",
    "length / straight",
    "state checks",
    "segment checks",
]


def _comparison_table(runs: pd.DataFrame, planners: list[str], column: str) -> list[list[str]]:
    samples = {p: runs.loc[runs["planner"] == p, column].to_numpy(float) for p in planners}
    comps = {(c.a, c.b): c for c in stats.compare_all(samples)}
    rows = []
    for a in planners:
        row = [a]
        for b in planners:
            if a == b:
                row.append("·")
                continue
            c = comps.get((a, b))
            if c is None:
                row.append("–")
                continue
            mark = {"better": "better", "worse": "worse", "no difference": "≈"}[c.verdict]
            row.append(f"{mark} (A={c.a12:.2f}, p={c.p_holm:.2g})")
        rows.append(row)
    return rows


def _methods(config: dict[str, Any] | None, runs: pd.DataFrame) -> str:
    langs = runs.groupby("planner")["language"].first()
    py = [p for p, lang in langs.items() if "Python" in lang]
    cpp = [p for p, lang in langs.items() if "Python" not in lang]
    parts = []
    if config:
        b = config.get("bench", {})
        cpu = config.get("cpu", {})
        ver = config.get("versions", {})
        workers = b.get("workers", 1)
        usable = cpu.get("usable_cores") or cpu.get("logical_cores") or 1
        shared = (
            f"{workers} worker processes on {usable} usable cores: "
            + ("workers did not share cores" if workers <= usable else "workers shared cores")
            + " (other load on the machine is not controlled)"
        )
        engine = (config.get("engine") or {}).get("engine", "local")
        if engine != "local":
            shared = f"on a Dask cluster ({engine} {config['engine'].get('address', '')})"
        hosts, models = config.get("hosts") or [], config.get("cpu_models") or []
        if hosts:
            shared += (
                f"; the runs ran on {len(hosts)} host{'s' if len(hosts) > 1 else ''} with "
                f"{len(models)} CPU model{'s' if len(models) > 1 else ''} "
                f"({'; '.join(models)})"
                + (
                    ": wall times from different CPUs are not comparable (checks and samples are)"
                    if len(models) > 1 or len(hosts) > 1
                    else ""
                )
            )
        git = config.get("git") or {}
        parts.append(
            f"Each planner ran {b.get('runs')} times per world with a {b.get('time')} s limit "
            f"inside OMPL's own `ompl.tools.Benchmark` (ompl {ver.get('ompl', '?')}), one "
            f"fresh worker process per block of runs of one planner on one world; {shared}. "
            f"CPU: {cpu.get('model', 'unknown')}; Python {cpu.get('python', '?')}; "
            f"uavbench {ver.get('uavbench', '?')}"
            + (
                f" at git {git.get('commit', '')[:10]}{' (dirty)' if git.get('dirty') else ''}"
                if git
                else ""
            )
            + f". Collision checker: {b.get('checker', 'exact')} (exact analytic segment checks); "
            f"goal tolerance {b.get('goal_tolerance')} m; OMPL path simplification "
            f"{'on' if b.get('simplify') else 'off'}. Base seed {b.get('seed')}; each block's "
            "OMPL seed is derived from it and recorded in config.json, and "
            f"`{config.get('rerun', 'uavbench bench --config config.json')}` reruns the sweep."
        )
    parts.append(
        "Which code ran where: "
        + (f"C++ (OMPL built-ins): {', '.join(cpp)}. " if cpp else "")
        + (
            f"Python (our `ob.Planner` subclasses, incl. greedy post-processing): {', '.join(py)}. "
            if py
            else ""
        )
        + "All collision checks, for every planner, run in the same Python checker called "
        "from OMPL, so the counts of state and segment checks, samples and tree nodes are "
        "hardware-independent and directly comparable across planners; wall times are not: "
        "a Python planner pays a higher per-operation cost than a C++ one. Every planner "
        "ran inside a thin timing wrapper that stamps each new best solution to within one "
        "planner iteration (first-solution times are exact, not on OMPL's 50 ms grid)."
    )
    parts.append(
        "Statistics: success rates with Wilson 95 % intervals; a failed run counts as +inf "
        "time and length (censored, never dropped); medians with order-statistic 95 % "
        "bands; pairwise two-sided Mann–Whitney U tests with Holm correction (family-wise "
        f"α = {stats.ALPHA}) and Vargha–Delaney A12 (A < 0.5: the row planner tends to be "
        "lower, i.e. better)."
    )
    return "\n\n".join(parts)


def write_report(
    db: str | os.PathLike,
    out_dir: str | os.PathLike,
    *,
    config: str | os.PathLike | dict | None = None,
    failures: list[tuple[str, str, str]] | None = None,
    title: str = "uavbench benchmark report",
) -> Path:
    """Write ``report.md``, ``report.html`` and PNG figures into ``out_dir``."""
    import matplotlib

    matplotlib.use("Agg")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    cfg = config
    if cfg is not None and not isinstance(cfg, dict):
        p = Path(cfg)
        cfg = json.loads(p.read_text()) if p.exists() else None
    runs = load_runs(db)
    progress = load_progress(db)
    planners = _planner_order(runs)
    experiments = list(dict.fromkeys(runs["experiment"]))
    rep = Report(title)
    rep.h("Methods")
    rep.p(_methods(cfg, runs))
    if failures:
        rep.h("Incomplete")
        rep.p(
            "These shards did not complete (their worker died); their experiments are "
            "missing from the database and the tables below:"
        )
        rep.table(["experiment", "planner", "reason"], [list(f) for f in failures])
    crashed = runs[runs.get("crashed", pd.Series(0, index=runs.index)).fillna(0).astype(bool)]
    if len(crashed):
        rep.p(
            f"{len(crashed)} runs crashed inside their planner and are recorded as failures "
            "(status CRASH)."
        )

    scopes = [(e, runs[runs["experiment"] == e]) for e in experiments]
    if len(experiments) > 1:
        scopes.append(("pooled", runs))
    for name, r in scopes:
        slug = "".join(ch if ch.isalnum() else "_" for ch in name)
        plist = [p for p in planners if (r["planner"] == p).any()]
        rep.h(f"Experiment: {name}" if name != "pooled" else "All experiments pooled")
        if name != "pooled":
            row = r.iloc[0]
            straight = row.get("straight_line", math.nan)
            rep.p(
                f"{len(plist)} planners, {len(r) // max(len(plist), 1)} runs each, "
                f"{float(row['timelimit']):g} s per run. Straight line {straight:.2f} m; "
                f"best path found by any planner {float(row['best_known']):.2f} m."
            )
        else:
            rep.p("Lengths pooled relative to each world's best known path.")
        rep.table(SUMMARY_HEADER, _summary_rows(r, plist))
        rep.image(fig_success(r, plist, out / f"success_{slug}.png", name), "Success rate")
        rep.image(
            fig_box(
                r,
                plist,
                "t_first",
                out / f"time_{slug}.png",
                f"{name}: time to first solution (× = failed, censored at the limit)",
                "seconds",
                log=True,
                censor_at=float(r["timelimit"].max()),
            ),
            "Time to first solution",
        )
        col = "rel_best" if name == "pooled" else "length"
        rep.image(
            fig_box(
                r,
                plist,
                col,
                out / f"length_{slug}.png",
                f"{name}: final path length (× = failed)",
                "length / best known" if name == "pooled" else "metres",
                log=False,
                censor_at=None,
            ),
            "Final path length",
        )
        rep.image(
            fig_ecdf(r, plist, out / f"ecdf_{slug}.png", f"{name}: ECDF of time to first solution"),
            "Fraction of runs solved over time",
        )
        if len(progress):
            rep.image(
                fig_cost_time(
                    r,
                    progress,
                    plist,
                    out / f"cost_{slug}.png",
                    f"{name}: median best cost over time (95 % band)",
                    relative=name == "pooled",
                ),
                "Median best cost over time and fraction solved",
            )
        eff = fig_effort(r, plist, out / f"effort_{slug}.png", f"{name}: effort per run")
        if eff:
            rep.image(eff, "Hardware-independent effort per run")
        samp = fig_sampling(
            r,
            plist,
            out / f"sampling_{slug}.png",
            f"{name}: samples, tree nodes and path points (paper Fig. 9)",
        )
        if samp:
            rep.image(samp, "Sampling utilisation")
        rep.h("Pairwise comparisons: time to first solution", 3)
        rep.p("Row vs column; failures count as +inf.")
        rep.table(["planner"] + plist, _comparison_table(r, plist, "t_first"))
        rep.h("Pairwise comparisons: final length", 3)
        rep.table(
            ["planner"] + plist,
            _comparison_table(r, plist, "rel_best" if name == "pooled" else "length"),
        )
    for kind, val in rep.blocks:
        if kind == "img":
            compact_png(val[0])
    md = out / "report.md"
    md.write_text(rep.markdown(out))
    (out / "report.html").write_text(rep.html())
    return md
