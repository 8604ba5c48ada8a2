"""Statistical report from a benchmark database: Markdown + self-contained HTML + PNGs.

Reads the OMPL benchmark database through :mod:`.results`; the tables come from
:mod:`.tables`, the figures from :mod:`.figures`, the document model from
:mod:`.document`. Every number in the report is computed from the database (and
``config.json`` for the methods paragraph).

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

import json
import math
import os
from pathlib import Path

import pandas as pd

from .document import Report, compact_png
from .figures import fig_box, fig_cost_time, fig_ecdf, fig_effort, fig_sampling, fig_success
from .results import (
    at_effort,
    has_effort_progress,
    load_progress,
    load_runs,
    planner_order,
    resolve_effort,
)
from .sensitivity import sensitivity_figures
from .tables import (
    ENDINGS_HEADER,
    ENDINGS_NOTE,
    SUMMARY_HEADER,
    comparison_table,
    crash_messages,
    endings_rows,
    methods_paragraph,
    summary_rows,
)

__all__ = ["Report", "compact_png", "load_progress", "load_runs", "write_report"]


def _experiment_section(
    rep: Report,
    out: Path,
    name: str,
    r: pd.DataFrame,
    tables: pd.DataFrame,
    planners: list[str],
    progress: pd.DataFrame,
    effort_n: int | None,
) -> None:
    """One experiment's (or the pooled) section: tables, figures, pairwise comparisons.

    ``r`` holds the runs as they ended (figures); ``tables`` the runs the tables compare
    (the same, or at equal effort).
    """
    effort_axis = has_effort_progress(progress)
    slug = "".join(ch if ch.isalnum() else "_" for ch in name)
    rt = tables if name == "pooled" else tables[tables["experiment"] == name]
    plist = [p for p in planners if (r["planner"] == p).any()]
    rep.h(f"Experiment: {name}" if name != "pooled" else "All experiments pooled")
    if name != "pooled":
        row = r.iloc[0]
        straight = row.get("straight_line", math.nan)
        budget = row.get("budget_checks", math.nan)
        limit = (
            f"a budget of {int(budget)} collision checks per run (time cap "
            f"{float(row['timelimit']):g} s)"
            if pd.notna(budget)
            else f"{float(row['timelimit']):g} s per run"
        )
        rep.p(
            f"{len(plist)} planners, {len(r) // max(len(plist), 1)} runs each, "
            f"{limit}. Straight line {straight:.2f} m; "
            f"best path found by any planner {float(row['best_known']):.2f} m."
        )
    else:
        rep.p("Lengths pooled relative to each world's best known path.")
    if effort_n is not None:
        rep.p(f"Table at equal effort: every run as it stood after {effort_n} checks.")
    rep.table(SUMMARY_HEADER, summary_rows(rt, plist))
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
    if effort_axis:
        rep.image(
            fig_cost_time(
                r,
                progress,
                plist,
                out / f"cost_effort_{slug}.png",
                f"{name}: median best cost against collision checks (95 % band)",
                relative=name == "pooled",
                axis="checks",
            ),
            "Median best cost against effort (collision checks) and fraction solved",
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
    at = f" (at {effort_n} checks)" if effort_n is not None else ""
    rep.h(f"Pairwise comparisons: time to first solution{at}", 3)
    rep.p("Row vs column; failures count as +inf.")
    rep.table(["planner"] + plist, comparison_table(rt, plist, "t_first"))
    rep.h(f"Pairwise comparisons: final length{at}", 3)
    rep.table(
        ["planner"] + plist,
        comparison_table(rt, plist, "rel_best" if name == "pooled" else "length"),
    )


def write_report(
    db: str | os.PathLike,
    out_dir: str | os.PathLike,
    *,
    config: str | os.PathLike | dict | None = None,
    failures: list[tuple[str, str, str]] | None = None,
    title: str = "uavbench benchmark report",
    effort: int | str | None = None,
    embed_images: bool = True,
) -> Path:
    """Write ``report.md``, ``report.html`` and PNG figures into ``out_dir``.

    Parameters
    ----------
    effort : None, "auto" or int
        None: the tables compare runs as they ended (time limit, budget or first
        solution). An int N, or ``"auto"`` (:func:`.results.default_effort`): the tables
        compare every run as it stood after N collision checks (equal effort). The
        methods paragraph says which one was used; the figures show both axes.
    embed_images : bool
        True: ``report.html`` carries its figures inline (one self-contained file);
        False: it links the PNGs beside it.
    """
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
    effort_n = resolve_effort(effort, runs, progress)
    tables = at_effort(runs, progress, effort_n) if effort_n is not None else runs
    planners = planner_order(runs)
    experiments = list(dict.fromkeys(runs["experiment"]))
    rep = Report(title)
    rep.h("Methods")
    rep.p(methods_paragraph(cfg, runs, effort=effort_n))
    if failures:
        rep.h("Incomplete")
        rep.p(
            "These shards did not complete (their worker died); their experiments are "
            "missing from the database and the tables below:"
        )
        rep.table(["experiment", "planner", "reason"], [list(f) for f in failures])
    rep.h("How the runs ended")
    rep.p(ENDINGS_NOTE)
    rep.table(ENDINGS_HEADER, endings_rows(runs, planners))
    errors = crash_messages(runs)
    if errors:
        rep.p("Crash messages (planner: count × message):")
        rep.ul(errors)

    scopes = [(e, runs[runs["experiment"] == e]) for e in experiments]
    if len(experiments) > 1:
        scopes.append(("pooled", runs))
    for name, r in scopes:
        _experiment_section(rep, out, name, r, tables, planners, progress, effort_n)
    sweeps = sensitivity_figures(runs, out)
    if sweeps:
        rep.h("Sensitivity to swept parameters")
        rep.p(
            "Each figure shows one planner parameter swept over the variants of this "
            "sweep (the other parameters fixed): success with its Wilson 95 % interval, "
            "and the median time to first solution, final length and checks with "
            "order-statistic 95 % intervals, against the parameter's value, one line per world."
        )
        for png in sweeps:
            rep.image(png, f"Sensitivity: {png.stem.removeprefix('sensitivity_')}")
    for kind, val in rep.blocks:
        if kind == "img":
            compact_png(val[0])
    md = out / "report.md"
    md.write_text(rep.markdown(out))
    (out / "report.html").write_text(rep.html(embed=embed_images, base=out))
    return md
