"""B against A: did a change to a planner help, on which worlds, by how much, how surely?

Two OMPL benchmark databases (``A``, the baseline, and ``B``, the candidate) are matched
experiment by experiment and planner by planner, and for every matched pair four metrics of
B are tested against A:

``success``
    fraction of runs with an exact solution (higher is better); Fisher's exact test;
``first_solution_time``
    seconds to the first exact solution; failures censored as +inf (lower is better);
``final_length``
    length of the final path in world units (metres); failures censored as +inf (lower
    is better);
``checks``
    collision checks per run (``checks``, or ``state_checks + segment_checks``): effort
    that does not depend on the machine (lower is better); only when both databases
    record it.

Rank metrics use the two-sided Mann–Whitney U test. Every test of one comparison forms a
single family, Holm-corrected. A row's verdict is ``better`` or ``worse`` when its
Holm-adjusted p is below :data:`ALPHA` and the oriented Vargha–Delaney A (probability that a
run of B is better than a run of A, ties counted half) says which way; otherwise ``same``
(no detectable difference). The difference (B − A) of medians, or of success rates, comes
with a seeded percentile-bootstrap interval.

Databases written by plain OMPL (``ompl.tools.Benchmark`` and ``readBenchmarkLog``) work
too: they lack our columns, so time to first solution falls back to OMPL's own ``time``
(or the first progress row with a finite cost) and ``checks`` is left out. See
``docs/compare.md`` for every decision and its reason.
"""

from __future__ import annotations

import json
import math
import os
import re
import sqlite3
import urllib.parse
import zlib
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ..core.jsontext import strict_json
from . import stats
from .config import ConfigError, split_variant
from .database import OMPL_EXPERIMENT_COLUMNS, run_text
from .results import settings_dict

__all__ = [
    "ALPHA",
    "METRICS",
    "CompareError",
    "CompareResult",
    "Database",
    "Row",
    "check_out_dir",
    "compare_databases",
    "experiment_parameters",
    "open_database",
    "parse_mapping",
    "write_compare",
]

#: Family-wise error rate of one comparison (Holm step-down over every test in it).
ALPHA = stats.ALPHA
#: Confidence level of every interval.
CONFIDENCE = stats.CONFIDENCE
#: Bootstrap replicates per difference; 2000 puts the Monte Carlo error of a 95 % percentile
#: bound well below the spread of 20-50 runs.
N_BOOT = 2000

#: The metrics, in table order, with their unit and direction.
METRICS = ("success", "first_solution_time", "final_length", "checks")
HIGHER_IS_BETTER = {
    "success": True,
    "first_solution_time": False,
    "final_length": False,
    "checks": False,
}
UNITS = {"success": "", "first_solution_time": "s", "final_length": "m", "checks": "count"}
LABELS = {
    "success": "success",
    "first_solution_time": "time to first solution",
    "final_length": "final length",
    "checks": "collision checks",
}

#: Experiment parameters that describe how runs were stopped, not the world: they are
#: compared (a warning when they differ) but never used to match experiments.
RUN_SETTING_PARAMETERS = frozenset(("budget_checks",))
#: Relative tolerance for equal REAL world parameters (values are written with repr, so
#: equal worlds agree to the last digit; this only absorbs text round trips).
PARAMETER_RTOL = 1e-9
#: A run whose solve time reaches this fraction of the time limit was stopped by the clock
#: (when the database has no ``stopped_by`` column saying so).
CLOCK_STOP_FRACTION = 0.95
#: The note on checks of runs that mostly ran until the time limit.
CLOCK_CHECKS_FLAG = (
    "most runs stopped at the time limit: their checks count the work done in that time "
    "(machine speed), not the effort to a result"
)
BUDGET_CHECKS_FLAG = (
    "most runs stopped at the check budget: their checks count the budget (and one "
    "iteration past it), not the effort to a result"
)
#: Planner settings that differ between any two runs of the same configuration.
VOLATILE_SETTINGS = ("seed", "projection.")


class CompareError(ValueError):
    """A database that cannot be compared, or a bad ``--map`` pair (names the input)."""


# ---------------------------------------------------------------------------- loading


@dataclass
class Database:
    """One benchmark database, read for comparison.

    Attributes
    ----------
    path : Path
    runs : DataFrame
        One row per run: ``runid``, ``experimentid``, ``planner`` (label without OMPL's
        ``geometric_`` prefix), ``plannerid``, ``ok`` (exact solution), and the metric
        columns ``first_solution_time`` (s, +inf if failed), ``final_length`` (m, +inf if
        failed), ``checks`` (NaN when not recorded).
    experiments : DataFrame
        ``id``, ``name``, ``timelimit`` (s), ``version``, ``cpu`` (CPU model), ``params``
        (dict of experiment parameters).
    progress : DataFrame
        ``runid``, ``time`` (s), ``best_cost`` and, when recorded, ``checks`` (cumulative).
    settings : dict
        ``(experimentid, planner) -> {setting: value}`` from ``plannerConfigs``.
    config : dict or None
        ``config.json`` beside the database, when there is one.
    notes : list of str
        What was missing and how it was worked around.
    """

    path: Path
    runs: pd.DataFrame
    experiments: pd.DataFrame
    progress: pd.DataFrame
    settings: dict[tuple[int, str], dict[str, str]]
    config: dict[str, Any] | None
    has_checks: bool
    notes: list[str] = field(default_factory=list)
    cache: dict[str, Any] = field(default_factory=dict, repr=False)

    def experiment(self, eid: int) -> pd.Series:
        return self.experiments.loc[self.experiments["id"] == eid].iloc[0]


def _number(value: Any) -> Any:
    """A parameter value as int/float when it reads as one (side tables may hold text)."""
    if isinstance(value, bool | int | float) or value is None:
        return value
    text = str(value).strip()
    for conv in (int, float):
        try:
            return conv(text)
        except ValueError:
            pass
    return text


def _tables(conn: sqlite3.Connection) -> dict[str, list[str]]:
    names = [r[0] for r in conn.execute("SELECT name FROM sqlite_master WHERE type='table'")]
    return {n: [r[1] for r in conn.execute(f'PRAGMA table_info("{n}")')] for n in names}


def _side_parameter_table(tables: dict[str, list[str]]) -> str | None:
    for name in tables:
        if name.lower().replace("_", "") in ("experimentparameters", "experimentparams"):
            return name
    return None


def experiment_parameters(conn: sqlite3.Connection) -> dict[int, dict[str, Any]]:
    """Every experiment's parameters, wherever the database keeps them.

    Parameters are read from the ``experiments`` columns beyond OMPL's own
    (:data:`OMPL_EXPERIMENT_COLUMNS`) and from a side table named like
    ``experimentParameters`` / ``experiment_parameters``, in either layout: long (an
    experiment id column, a ``name``/``parameter``/``key`` column and a ``value`` column) or
    wide (an experiment id column and one column per parameter). A side-table value wins
    over an ``experiments`` column of the same name.

    Parameters
    ----------
    conn : sqlite3.Connection
        An open OMPL benchmark database.

    Returns
    -------
    dict
        ``experiment id -> {parameter: value}``; values are int, float or str.
    """
    tables = _tables(conn)
    out: dict[int, dict[str, Any]] = {}
    cols = [c for c in tables.get("experiments", []) if c not in OMPL_EXPERIMENT_COLUMNS]
    if "experiments" in tables:
        select = ", ".join(["id"] + [f'"{c}"' for c in cols])
        for row in conn.execute(f"SELECT {select} FROM experiments"):
            out[int(row[0])] = {
                c: _number(v) for c, v in zip(cols, row[1:], strict=True) if v is not None
            }
    side = _side_parameter_table(tables)
    if side is None:
        return out
    scols = tables[side]
    lower = {c.lower(): c for c in scols}
    id_col = next(
        (lower[k] for k in ("experimentid", "experiment_id", "experiment") if k in lower),
        None,
    )
    if id_col is None:
        id_col = lower.get("id")
    if id_col is None:
        return out
    key_col = next((lower[k] for k in ("name", "parameter", "key") if k in lower), None)
    if key_col is not None and "value" in lower:
        q = f'SELECT "{id_col}", "{key_col}", "{lower["value"]}" FROM "{side}"'
        for eid, key, value in conn.execute(q):
            if value is not None:
                out.setdefault(int(eid), {})[str(key)] = _number(value)
        return out
    wide = [c for c in scols if c != id_col and c.lower() not in ("id", "type")]
    q = "SELECT " + ", ".join(f'"{c}"' for c in [id_col, *wide]) + f' FROM "{side}"'
    for row in conn.execute(q):
        d = out.setdefault(int(row[0]), {})
        d.update({c: _number(v) for c, v in zip(wide, row[1:], strict=True) if v is not None})
    return out


def cpu_model(cpuinfo: str | None) -> str:
    """The CPU model line of OMPL's ``cpuinfo`` text (``lscpu`` or ``sysctl`` output).

    Frequencies and BogoMIPS change from run to run; the model names the hardware.
    """
    if not cpuinfo:
        return ""
    for line in cpuinfo.splitlines():
        key, sep, value = line.partition(":")
        if sep and key.strip().lower() in ("model name", "machdep.cpu.brand_string"):
            return value.strip()
    kept = [ln.strip() for ln in cpuinfo.splitlines() if "mhz" not in ln.lower()]
    return " ".join(ln for ln in kept if ln and "bogomips" not in ln.lower())[:200]


def _read_config(db: Path) -> tuple[dict[str, Any] | None, str | None]:
    p = db.parent / "config.json"
    if not p.is_file():
        return None, None
    try:
        data = json.loads(p.read_text())
    except (OSError, ValueError) as exc:
        return None, f"{p}: unreadable, ignored ({exc})"
    return (data if isinstance(data, dict) else None), None


def _progress(conn: sqlite3.Connection, cols: list[str]) -> pd.DataFrame:
    """Progress rows with a cumulative ``checks`` column when the database records one."""
    if "best_cost" not in cols or "time" not in cols:
        return pd.DataFrame(columns=["runid", "time", "best_cost"])
    effort: list[str] = []
    if "checks" in cols:
        effort = ["checks"]
    elif "state_checks" in cols and "segment_checks" in cols:
        effort = ["state_checks", "segment_checks"]
    else:
        effort = [c for c in cols if "check" in c.lower()][:1]
    select = ", ".join(["runid", "time", "best_cost", *effort])
    prog = pd.read_sql(f"SELECT {select} FROM progress", conn)
    if effort:
        prog["checks"] = prog[effort].astype(float).sum(axis=1, min_count=len(effort))
        prog = prog.drop(columns=[c for c in effort if c != "checks"])
        if prog["checks"].isna().all():
            prog = prog.drop(columns=["checks"])
    return prog


def open_database(path: str | os.PathLike) -> Database:
    """Read an OMPL benchmark database for comparison (ours or plain OMPL's).

    Raises
    ------
    CompareError
        The file is missing, not SQLite, not an OMPL benchmark database, or has no runs.
    """
    db = Path(path)
    if not db.is_file():
        raise CompareError(f"{db}: no such database file")
    try:
        # read-only: comparing must never touch the databases (quoted: '?', '#' in names)
        conn = sqlite3.connect(f"file:{urllib.parse.quote(str(db.absolute()))}?mode=ro", uri=True)
    except sqlite3.Error as exc:
        raise CompareError(f"{db}: cannot open ({exc})") from None
    try:
        try:
            tables = _tables(conn)
        except sqlite3.DatabaseError as exc:
            raise CompareError(f"{db}: not an SQLite database ({exc})") from None
        missing = {"runs", "experiments", "plannerConfigs"} - set(tables)
        if missing:
            raise CompareError(
                f"{db}: not an OMPL benchmark database (missing table {sorted(missing)[0]})"
            )
        return _load(conn, db, tables)
    except sqlite3.DatabaseError as exc:
        raise CompareError(f"{db}: unreadable database ({exc})") from None
    finally:
        conn.close()


def _load(conn: sqlite3.Connection, db: Path, tables: dict[str, list[str]]) -> Database:
    notes: list[str] = []
    rcols = tables["runs"]
    want = [
        c
        for c in (
            "solved",
            "status",
            "time",
            "first_solution_time",
            "solution_length",
            "checks",
            "state_checks",
            "segment_checks",
        )
        if c in rcols
    ]
    runs = pd.read_sql(
        "SELECT " + ", ".join(["id AS runid", "experimentid", "plannerid", *want]) + " FROM runs",
        conn,
    )
    if runs.empty:
        raise CompareError(f"{db}: the database holds no runs")
    # what ended each run, by name (our codes and side table, or text, or nothing)
    runs["stopped_by"] = runs["runid"].map(run_text(conn).set_index("runid")["stopped_by"])
    cfgs = pd.read_sql("SELECT id, name, settings FROM plannerConfigs", conn)
    cfgs["planner"] = cfgs["name"].str.replace(r"^(geometric_|control_)", "", regex=True)
    runs = runs.merge(cfgs[["id", "planner", "settings"]], left_on="plannerid", right_on="id").drop(
        columns=["id"]
    )
    settings = {
        (int(e), str(p)): settings_dict(s)
        for (e, p), s in runs.groupby(["experimentid", "planner"])["settings"].first().items()
    }
    runs = runs.drop(columns=["settings"])

    if "solved" in runs:
        ok = runs["solved"].fillna(0).astype(int).astype(bool)
    elif "status" in runs:
        exact = 6  # OMPL's PlannerStatus::EXACT_SOLUTION
        if "enums" in tables:
            hit = conn.execute(
                "SELECT value FROM enums WHERE name='status' AND description='Exact solution'"
            ).fetchone()
            exact = int(hit[0]) if hit else exact
        ok = runs["status"] == exact
        notes.append("no `solved` column: success read from `status`")
    else:
        raise CompareError(f"{db}: runs have neither `solved` nor `status`")
    runs["ok"] = ok.to_numpy(bool)

    prog = _progress(conn, tables.get("progress", []))
    t = runs["time"].astype(float) if "time" in runs else pd.Series(np.nan, index=runs.index)
    if len(prog):
        solved_at = prog[prog["best_cost"].notna()].groupby("runid")["time"].min()
        t = np.fmin(t, runs["runid"].map(solved_at).astype(float))
    if "first_solution_time" in runs:
        fst = runs["first_solution_time"].astype(float)
        t = fst.where(fst.notna(), t)
    else:
        notes.append(
            "no `first_solution_time`: OMPL's `time` (or the first progress row with a "
            "cost, when earlier) stands for it"
        )
    runs["first_solution_time"] = np.where(runs["ok"], t, np.inf)
    length = (
        runs["solution_length"].astype(float)
        if "solution_length" in runs
        else pd.Series(np.nan, index=runs.index)
    )
    runs["final_length"] = np.where(runs["ok"], length, np.inf)

    has_checks = False
    if "checks" in runs and runs["checks"].notna().any():
        runs["checks"] = runs["checks"].astype(float)
        has_checks = True
    elif {"state_checks", "segment_checks"} <= set(runs) and runs["state_checks"].notna().any():
        runs["checks"] = runs["state_checks"].astype(float) + runs["segment_checks"].astype(float)
        has_checks = True
    else:
        runs["checks"] = np.nan
    runs["solve_time"] = runs["time"].astype(float) if "time" in runs else np.nan
    keep = ["runid", "experimentid", "plannerid", "planner", "ok", *METRICS[1:]]
    runs = runs[[*keep, "solve_time", "stopped_by"]]

    ecols = tables["experiments"]
    sel = [c for c in ("id", "name", "timelimit", "version", "cpuinfo") if c in ecols]
    exps = pd.read_sql("SELECT " + ", ".join(sel) + " FROM experiments", conn)
    for c in ("timelimit", "version", "cpuinfo"):
        if c not in exps:
            exps[c] = None
    exps["cpu"] = [cpu_model(c) for c in exps["cpuinfo"]]
    params = experiment_parameters(conn)
    exps["params"] = [params.get(int(i), {}) for i in exps["id"]]
    exps = exps.drop(columns=["cpuinfo"])
    exps = exps[exps["id"].isin(runs["experimentid"])].reset_index(drop=True)

    config, cfg_note = _read_config(db)
    if cfg_note:
        notes.append(cfg_note)
    return Database(db, runs, exps, prog, settings, config, has_checks, notes)


# ---------------------------------------------------------------------------- matching


def canonical_label(label: str) -> str:
    """A planner label with its variant parameters sorted and numbers normalised.

    ``X[b=2,a=1.50]`` and ``X[a=1.5,b=2.0]`` name the same configuration.
    """
    try:
        base, params = split_variant(label)
    except ConfigError:
        return label
    if not params:
        return base

    def norm(v: str) -> str:
        n = _number(v)
        return repr(float(n)) if isinstance(n, int | float) else str(n).lower()

    return base + "[" + ",".join(f"{k}={norm(v)}" for k, v in sorted(params.items())) + "]"


def parse_mapping(items: Iterable[str] | None) -> dict[str, str]:
    """``["OLD=NEW", ...]`` (``--map``) → ``{OLD: NEW}``; OLD names A's planner, NEW B's.

    The split is at the first ``=`` outside brackets, so variant labels work on both sides
    (``X[k=1]=X[k=2]``).
    """
    out: dict[str, str] = {}
    for item in items or []:
        depth, cut = 0, -1
        for i, ch in enumerate(item):
            depth += ch == "["
            depth -= ch == "]"
            if ch == "=" and depth == 0:
                cut = i
                break
        old, new = (item[:cut].strip(), item[cut + 1 :].strip()) if cut > 0 else ("", "")
        if not old or not new:
            raise CompareError(f"--map {item!r}: expected OLD=NEW (A's planner=B's planner)")
        if old in out:
            raise CompareError(f"--map {item!r}: {old} is mapped twice")
        out[old] = new
    return out


def _same_value(x: Any, y: Any) -> bool:
    if isinstance(x, int | float) and isinstance(y, int | float):
        return math.isclose(float(x), float(y), rel_tol=PARAMETER_RTOL, abs_tol=0.0)
    return str(x) == str(y)


@dataclass
class ExperimentPair:
    """A matched experiment: A's and B's ids, and the planners matched inside it."""

    name: str
    a_id: int
    b_id: int
    name_b: str
    planners: list[tuple[str, str]]  # (A label, B label)
    only_a: list[str]
    only_b: list[str]


@dataclass
class Matching:
    pairs: list[ExperimentPair]
    only_a: list[str]  # experiments of A without a match (with the reason)
    only_b: list[str]
    mapping: dict[str, str]


def match(a: Database, b: Database, mapping: dict[str, str] | None = None) -> Matching:
    """Pair experiments (same name, equal world parameters) and planners (same label).

    World parameters are every experiment parameter except
    :data:`RUN_SETTING_PARAMETERS`; a parameter recorded by only one database is not
    compared (older databases may lack newer parameters). ``mapping`` pairs renamed
    planners: ``{A label: B label}``.

    Raises
    ------
    CompareError
        A ``mapping`` label that names no planner of its database.
    """
    mapping = dict(mapping or {})
    a_labels = set(a.runs["planner"])
    b_labels = set(b.runs["planner"])
    for old, new in mapping.items():
        if old not in a_labels:
            raise CompareError(
                f"--map {old}={new}: no planner {old!r} in {a.path.name} "
                f"(it has: {', '.join(sorted(a_labels))})"
            )
        if new not in b_labels:
            raise CompareError(
                f"--map {old}={new}: no planner {new!r} in {b.path.name} "
                f"(it has: {', '.join(sorted(b_labels))})"
            )
    targets = set(mapping.values())
    used_b: set[int] = set()
    pairs, only_a = [], []
    for _, ea in a.experiments.iterrows():
        cands = b.experiments[
            (b.experiments["name"] == ea["name"]) & ~b.experiments["id"].isin(used_b)
        ]
        why = "no experiment of that name in B"
        hit = None
        for _, eb in cands.iterrows():
            pa = {k: v for k, v in ea["params"].items() if k not in RUN_SETTING_PARAMETERS}
            pb = {k: v for k, v in eb["params"].items() if k not in RUN_SETTING_PARAMETERS}
            diff = [k for k in sorted(set(pa) & set(pb)) if not _same_value(pa[k], pb[k])]
            if diff:
                k = diff[0]
                why = f"world parameters differ ({k}: A {pa[k]}, B {pb[k]})"
                continue
            hit = eb
            break
        if hit is None:
            only_a.append(f"{ea['name']} ({why})")
            continue
        used_b.add(int(hit["id"]))
        pa_labels = list(dict.fromkeys(a.runs.loc[a.runs["experimentid"] == ea["id"], "planner"]))
        pb_labels = list(dict.fromkeys(b.runs.loc[b.runs["experimentid"] == hit["id"], "planner"]))
        b_by_canon = {canonical_label(p): p for p in pb_labels if p not in targets}
        planners, seen_b = [], set()
        for pa_label in pa_labels:
            if pa_label in mapping:
                pb_label = mapping[pa_label] if mapping[pa_label] in pb_labels else None
            else:
                pb_label = b_by_canon.get(canonical_label(pa_label))
            if pb_label is not None:
                planners.append((pa_label, pb_label))
                seen_b.add(pb_label)
        pairs.append(
            ExperimentPair(
                name=str(ea["name"]),
                a_id=int(ea["id"]),
                b_id=int(hit["id"]),
                name_b=str(hit["name"]),
                planners=planners,
                only_a=[p for p in pa_labels if p not in {x for x, _ in planners}],
                only_b=[p for p in pb_labels if p not in seen_b],
            )
        )
    only_b = [str(e["name"]) for _, e in b.experiments.iterrows() if int(e["id"]) not in used_b]
    return Matching(pairs, only_a, only_b, mapping)


# ---------------------------------------------------------------------------- environment


def _cfg(db: Database, *keys: str) -> Any:
    node: Any = db.config
    for k in keys:
        if not isinstance(node, dict):
            return None
        node = node.get(k)
    return node


def _or_none(v: Any) -> str:
    return "none" if v is None else str(v)


def _budget(db: Database, eid: int) -> Any:
    v = db.experiment(eid)["params"].get("budget_checks")
    return v if v is not None else _cfg(db, "bench", "budget_checks")


@dataclass(frozen=True)
class Difference:
    """A and B differ in something other than the planners (one warning line)."""

    kind: str  # "uavbench" | "ompl" | "cpu" | "timelimit" | "budget"
    text: str
    experiments: tuple[str, ...] = ()  # empty: the whole databases


#: Differences that can move each metric's comparison, besides the planners.
FLAGGED_BY = {
    "first_solution_time": ("uavbench", "ompl", "cpu", "timelimit", "budget"),
    "success": ("timelimit", "budget"),
    "final_length": ("timelimit", "budget"),
    "checks": ("budget",),
}
#: Differences in the machine or the libraries: they move wall times, and also success and
#: length of runs stopped by the clock (not of runs stopped by a common check budget).
MACHINE = ("uavbench", "ompl", "cpu")


def _clock_stopped(runs: pd.DataFrame, timelimit: Any) -> float:
    """Fraction of ``runs`` ended by the time limit (``stopped_by``, else their solve time)."""
    if runs["stopped_by"].notna().any():
        return float(runs["stopped_by"].astype(str).str.lower().str.startswith("time").mean())
    if timelimit is None or runs["solve_time"].isna().all():
        return 0.0
    return float((runs["solve_time"] >= CLOCK_STOP_FRACTION * float(timelimit)).mean())


def _budget_stopped(runs: pd.DataFrame) -> float:
    """Fraction of ``runs`` ended by their collision-check budget (``stopped_by``)."""
    if not runs["stopped_by"].notna().any():
        return 0.0
    return float((runs["stopped_by"].astype(str) == "budget").mean())


def _flags(metric: str, experiment: str, diffs: list[Difference], budgeted: bool) -> list[str]:
    kinds = set(FLAGGED_BY[metric])
    if metric in ("success", "final_length") and not budgeted:
        kinds |= set(MACHINE)
    return [
        d.text
        for d in diffs
        if d.kind in kinds and (not d.experiments or experiment in d.experiments)
    ]


def _environment(a: Database, b: Database, m: Matching) -> list[Difference]:
    """Every way A and B were run differently, one :class:`Difference` per kind and values."""
    per_pair: dict[tuple[str, str], list[str]] = {}  # (kind, "A …, B …") -> experiments

    def note(kind: str, values: str, experiment: str) -> None:
        per_pair.setdefault((kind, values), []).append(experiment)

    for pair in m.pairs:
        xa, xb = a.experiment(pair.a_id), b.experiment(pair.b_id)
        va, vb = xa["version"], xb["version"]
        if isinstance(va, str) and isinstance(vb, str) and va and vb and va != vb:
            note("ompl", f"A {va}, B {vb}", pair.name)
        if xa["cpu"] and xb["cpu"] and xa["cpu"] != xb["cpu"]:
            note("cpu", f"A {xa['cpu']}; B {xb['cpu']}", pair.name)
        ta, tb = _float(xa["timelimit"]), _float(xb["timelimit"])
        if not (math.isnan(ta) or math.isnan(tb) or _same_value(ta, tb)):
            note("timelimit", f"A {ta:g} s, B {tb:g} s", pair.name)
        ba, bb = _budget(a, pair.a_id), _budget(b, pair.b_id)
        if (ba is None) != (bb is None) or (ba is not None and not _same_value(ba, bb)):
            note("budget", f"A {_or_none(ba)}, B {_or_none(bb)}", pair.name)
    everywhere = tuple(p.name for p in m.pairs)
    for kind, keys in (("ompl", ("versions", "ompl")), ("cpu", ("cpu", "model"))):
        ca, cb = _cfg(a, *keys), _cfg(b, *keys)
        if ca and cb and ca != cb and not any(k == kind for k, _ in per_pair):
            # config.json knows what the log does not say (older logs, other tools)
            sep = "; " if kind == "cpu" else ", "
            per_pair[(kind, f"A {ca}{sep}B {cb}")] = list(everywhere)
    out: list[Difference] = []
    ua, ub = _cfg(a, "versions", "uavbench"), _cfg(b, "versions", "uavbench")
    if ua and ub and ua != ub:
        out.append(Difference("uavbench", f"uavbench version differs: A {ua}, B {ub}"))
    what = {
        "ompl": "OMPL version differs",
        "cpu": "CPU differs",
        "timelimit": "time limit differs",
        "budget": "check budget differs",
    }
    for (kind, values), names in per_pair.items():
        where = "" if tuple(names) == everywhere else f" (on {', '.join(names)})"
        out.append(Difference(kind, f"{what[kind]}: {values}{where}", tuple(names)))
    return out


def _float(x: Any) -> float:
    try:
        return float(x)
    except (TypeError, ValueError):
        return math.nan


# ---------------------------------------------------------------------------- statistics


def _quartiles(v: np.ndarray) -> tuple[float, float, float]:
    """25th, 50th, 75th percentiles; with censored (+inf) values, nearest-rank ones."""
    if v.size == 0:
        return math.nan, math.nan, math.nan
    if np.isfinite(v).all():
        q = np.percentile(v, [25, 50, 75])
        return float(q[0]), float(q[1]), float(q[2])
    s = np.sort(v)
    q = [float(s[min(s.size - 1, int(round(p * (s.size - 1))))]) for p in (0.25, 0.5, 0.75)]
    return q[0], float(np.median(s)), q[2]


def summary(metric: str, v: np.ndarray) -> dict[str, Any]:
    """Median [IQR] (with the count of censored failures), or successes with a Wilson CI."""
    if metric == "success":
        k, n = int(v.sum()), int(v.size)
        lo, hi = stats.wilson_interval(k, n)
        return {"n": n, "successes": k, "rate": k / n if n else math.nan, "ci": [lo, hi]}
    q1, med, q3 = _quartiles(v)
    return {
        "n": int(v.size),
        "median": med,
        "q1": q1,
        "q3": q3,
        "failed": int(np.isinf(v).sum()),
    }


def _quantile_ci(v: np.ndarray, confidence: float) -> list[float] | None:
    if v.size == 0 or np.isnan(v).any():
        return None  # undefined in some replicate (both medians censored)
    a = (1 - confidence) / 2
    lo, hi = np.quantile(v, [a, 1 - a], method="inverted_cdf")
    return [float(lo), float(hi)]


def bootstrap_difference(
    a: np.ndarray,
    b: np.ndarray,
    statistic: str,
    rng: np.random.Generator,
    n_boot: int = N_BOOT,
    confidence: float = CONFIDENCE,
) -> dict[str, Any]:
    """``stat(b) - stat(a)`` and ``stat(b) / stat(a)`` with percentile-bootstrap intervals.

    Parameters
    ----------
    a, b : ndarray
        The samples (may hold +inf for censored failures).
    statistic : {"median", "mean"}
        Median for rank metrics, mean of 0/1 outcomes for success.
    rng : numpy.random.Generator
        Source of the resamples (A and B are resampled independently).
    n_boot : int
        Replicates.
    confidence : float
        Two-sided level of both intervals.

    Returns
    -------
    dict
        ``diff``, ``diff_ci``, ``ratio``, ``ratio_ci``; an interval is None where some
        replicate is undefined (e.g. more than half the runs failed on both sides), a value
        None where the point estimate is.
    """
    stat = np.median if statistic == "median" else np.mean
    if a.size == 0 or b.size == 0:
        return {"diff": None, "diff_ci": None, "ratio": None, "ratio_ci": None}
    ra = stat(a[rng.integers(0, a.size, size=(n_boot, a.size))], axis=1)
    rb = stat(b[rng.integers(0, b.size, size=(n_boot, b.size))], axis=1)
    sa, sb = float(stat(a)), float(stat(b))
    with np.errstate(invalid="ignore", divide="ignore"):
        d = rb - ra
        r = rb / ra
        diff = sb - sa
        ratio = sb / sa if sa != 0 else math.nan

    def val(x: float) -> float | None:
        return None if math.isnan(x) else x

    return {
        "diff": val(diff),
        "diff_ci": _quantile_ci(d, confidence),
        "ratio": val(ratio),
        "ratio_ci": _quantile_ci(r, confidence),
    }


def _rank_test(a: np.ndarray, b: np.ndarray) -> tuple[float, float]:
    """(two-sided Mann–Whitney p, raw A12 of B against A: P(B > A) + P(B = A) / 2)."""
    comps = stats.compare_all({"B": b, "A": a})
    c = next(c for c in comps if c.a == "B")
    return c.p_value, c.a12


def _fisher(a: np.ndarray, b: np.ndarray) -> float:
    from scipy.stats import fisher_exact

    ka, kb = int(a.sum()), int(b.sum())
    table = [[kb, b.size - kb], [ka, a.size - ka]]
    return float(fisher_exact(table, alternative="two-sided").pvalue)


@dataclass
class Row:
    """One metric of one matched (experiment, planner): B against A.

    ``a12`` is oriented: the probability that a run of B is better than a run of A (ties
    count half), so 0.5 means no effect and values above 0.5 favour B for every metric.
    """

    experiment: str
    planner: str
    metric: str
    a: dict[str, Any]
    b: dict[str, Any]
    diff: float | None
    diff_ci: list[float] | None
    ratio: float | None
    ratio_ci: list[float] | None
    test: str  # "fisher" | "mann-whitney" | "none" (no variation at all: nothing to test)
    p: float
    a12: float
    experiment_b: str
    planner_b: str
    p_holm: float = 1.0
    verdict: str = "same"
    flags: list[str] = field(default_factory=list)

    def to_json(self) -> dict[str, Any]:
        return {
            "experiment": self.experiment,
            "planner": self.planner,
            "metric": self.metric,
            "a": self.a,
            "b": self.b,
            "p_holm": self.p_holm,
            "a12": self.a12,
            "verdict": self.verdict,
            "diff": self.diff,
            "diff_ci": self.diff_ci,
            "ratio": self.ratio,
            "ratio_ci": self.ratio_ci,
            "p": self.p,
            "test": self.test,
            "flags": self.flags,
            "experiment_b": self.experiment_b,
            "planner_b": self.planner_b,
        }


def _row(
    pair: ExperimentPair,
    pa: str,
    pb: str,
    metric: str,
    a: np.ndarray,
    b: np.ndarray,
    seed: int,
    n_boot: int,
    confidence: float,
) -> Row:
    key = f"{pair.name}\x00{pa}\x00{metric}".encode()
    rng = np.random.default_rng([seed, zlib.crc32(key)])
    boot = bootstrap_difference(
        a.astype(float),
        b.astype(float),
        "mean" if metric == "success" else "median",
        rng,
        n_boot,
        confidence,
    )
    if metric == "success":
        boot["ratio"] = boot["ratio_ci"] = None
    pooled = np.concatenate([a, b]).astype(float)
    if a.size == 0 or b.size == 0 or np.all(pooled == pooled[0]):
        test, p, raw = "none", 1.0, 0.5
    elif metric == "success":
        test, p, raw = "fisher", _fisher(a, b), stats.a12(b.astype(float), a.astype(float))
    else:
        test = "mann-whitney"
        p, raw = _rank_test(a.astype(float), b.astype(float))
    oriented = raw if HIGHER_IS_BETTER[metric] else 1.0 - raw
    return Row(
        experiment=pair.name,
        planner=pa,
        metric=metric,
        a=summary(metric, a),
        b=summary(metric, b),
        test=test,
        p=float(p),
        a12=float(oriented),
        experiment_b=pair.name_b,
        planner_b=pb,
        **boot,
    )


def verdict(p_holm: float, a12: float, alpha: float = ALPHA) -> str:
    """``better``/``worse`` when Holm-significant, by the oriented A12; else ``same``."""
    if not p_holm < alpha or a12 == 0.5:
        return "same"
    return "better" if a12 > 0.5 else "worse"


@dataclass
class CompareResult:
    """Everything ``uavbench compare`` writes: rows, matching, warnings, settings."""

    a: Database
    b: Database
    matching: Matching
    rows: list[Row]
    differences: list[Difference]
    metrics: list[str]
    seed: int
    n_boot: int
    confidence: float
    notes: list[str] = field(default_factory=list)

    @property
    def warnings(self) -> list[str]:
        return [d.text for d in self.differences]

    def to_json(self) -> dict[str, Any]:
        return {
            "a": str(self.a.path),
            "b": str(self.b.path),
            "alpha": ALPHA,
            "confidence": self.confidence,
            "bootstrap": {"replicates": self.n_boot, "seed": self.seed},
            "a12": "P(a run of B is better than a run of A) + P(tie)/2; > 0.5 favours B",
            "diff": "B - A: difference of medians (success: of rates), percentile bootstrap",
            "metrics": {
                m: {"unit": UNITS[m], "higher_is_better": HIGHER_IS_BETTER[m]} for m in self.metrics
            },
            "warnings": self.warnings,
            "notes": self.notes,
            "matched": [
                {
                    "experiment": p.name,
                    "experiment_b": p.name_b,
                    "planners": [list(x) for x in p.planners],
                    "only_a": p.only_a,
                    "only_b": p.only_b,
                }
                for p in self.matching.pairs
            ],
            "experiments_only_a": self.matching.only_a,
            "experiments_only_b": self.matching.only_b,
            "mapping": self.matching.mapping,
            "rows": [r.to_json() for r in self.rows],
        }


def compare_databases(
    a: str | os.PathLike | Database,
    b: str | os.PathLike | Database,
    *,
    mapping: dict[str, str] | None = None,
    seed: int = 0,
    n_boot: int = N_BOOT,
    confidence: float = CONFIDENCE,
) -> CompareResult:
    """Compare database ``b`` against ``a`` (see the module docstring).

    Parameters
    ----------
    a, b : path or Database
        Baseline and candidate.
    mapping : dict, optional
        ``{A planner label: B planner label}`` for renamed planners.
    seed : int
        Seed of the bootstrap (each row draws from its own stream derived from it and the
        row's experiment, planner and metric, so rows do not depend on each other).
    n_boot : int
        Bootstrap replicates per row.
    confidence : float
        Level of the bootstrap and Wilson intervals.

    Raises
    ------
    CompareError
        Unreadable databases, a bad mapping, or no matched (experiment, planner) pair.
    """
    da = a if isinstance(a, Database) else open_database(a)
    db = b if isinstance(b, Database) else open_database(b)
    m = match(da, db, mapping)
    if not any(p.planners for p in m.pairs):
        why = (
            "no experiment matches by name and world parameters"
            if not m.pairs
            else "no planner matches by name (use --map OLD=NEW for renamed planners)"
        )
        raise CompareError(f"nothing to compare between {da.path} and {db.path}: {why}")
    metrics = [x for x in METRICS if x != "checks" or (da.has_checks and db.has_checks)]
    notes = [f"A: {n}" for n in da.notes] + [f"B: {n}" for n in db.notes]
    if "checks" not in metrics:
        side = " and ".join(s for s, d in (("A", da), ("B", db)) if not d.has_checks)
        notes.append(f"collision checks are not recorded in {side}: effort is not compared")
    differences = _environment(da, db, m)
    budgeted = {
        p.name
        for p in m.pairs
        if _budget(da, p.a_id) is not None and _budget(db, p.b_id) is not None
    }
    rows: list[Row] = []
    ga = {k: g for k, g in da.runs.groupby(["experimentid", "planner"])}
    gb = {k: g for k, g in db.runs.groupby(["experimentid", "planner"])}
    for pair in m.pairs:
        for pa, pb in pair.planners:
            ra, rb = ga[(pair.a_id, pa)], gb[(pair.b_id, pb)]
            for metric in metrics:
                if metric == "success":
                    va, vb = ra["ok"].to_numpy(bool), rb["ok"].to_numpy(bool)
                else:
                    va = ra[metric].to_numpy(float)
                    vb = rb[metric].to_numpy(float)
                    va, vb = va[~np.isnan(va)], vb[~np.isnan(vb)]
                row = _row(pair, pa, pb, metric, va, vb, seed, n_boot, confidence)
                row.flags = _flags(metric, pair.name, differences, pair.name in budgeted)
                if metric == "checks" and (
                    _clock_stopped(ra, da.experiment(pair.a_id)["timelimit"]) > 0.5
                    or _clock_stopped(rb, db.experiment(pair.b_id)["timelimit"]) > 0.5
                ):
                    row.flags.append(CLOCK_CHECKS_FLAG)
                if metric == "checks" and (_budget_stopped(ra) > 0.5 or _budget_stopped(rb) > 0.5):
                    row.flags.append(BUDGET_CHECKS_FLAG)
                rows.append(row)
    tested = [r for r in rows if r.test != "none"]
    for r, q in zip(tested, stats.holm([r.p for r in tested]), strict=True):
        r.p_holm = float(q)
    for r in rows:
        r.verdict = verdict(r.p_holm, r.a12)
    return CompareResult(da, db, m, rows, differences, metrics, seed, n_boot, confidence, notes)


# ---------------------------------------------------------------------------- output


def check_out_dir(path: str | os.PathLike) -> Path:
    """Validate that ``path`` is, or can be created as, a writable folder (before any work).

    Raises
    ------
    CompareError
        ``path`` exists as a file, or its nearest existing ancestor is not a writable folder.
    """
    p = Path(path)
    if p.exists():
        if not p.is_dir():
            raise CompareError(f"--out {p}: exists and is not a directory")
        if not os.access(p, os.W_OK | os.X_OK):
            raise CompareError(f"--out {p}: not writable")
        return p
    parent = p.absolute().parent
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir() or not os.access(parent, os.W_OK | os.X_OK):
        raise CompareError(f"--out {p}: cannot create it ({parent} is not a writable directory)")
    return p


def _f(x: Any, digits: int = 3) -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "–"
    x = float(x)
    if math.isinf(x):
        return "∞" if x > 0 else "−∞"
    return f"{x:.{digits}g}" if abs(x) < 10**digits else f"{x:.0f}"


def _cell_summary(metric: str, s: dict[str, Any]) -> str:
    if metric == "success":
        lo, hi = s["ci"]
        if not s["n"]:
            return "–"
        return f"{s['successes']}/{s['n']} ({s['rate']:.0%} [{lo:.0%}–{hi:.0%}])"
    txt = f"{_f(s['median'], 4)} [{_f(s['q1'], 4)}–{_f(s['q3'], 4)}]"
    return txt + (f", {s['failed']} failed" if s.get("failed") else "")


def _cell_diff(r: Row) -> str:
    if r.diff is None:
        return "–"
    ci = r.diff_ci
    if r.metric == "success":
        d = f"{100 * r.diff:+.0f} pp"
        return d + (f" [{100 * ci[0]:+.0f}, {100 * ci[1]:+.0f}]" if ci else "")
    d = f"{_f(r.diff, 3)}" if r.diff <= 0 else f"+{_f(r.diff, 3)}"
    d += f" [{_f(ci[0], 3)}, {_f(ci[1], 3)}]" if ci else ""
    if r.ratio is not None and math.isfinite(r.ratio):
        d += f" ({100 * (r.ratio - 1):+.1f} %)"
    return d


def _plural(n: int, word: str) -> str:
    return f"{n} {word}" + ("" if n == 1 else "s")


def _count(db: Database) -> str:
    return ", ".join(
        (
            _plural(len(db.experiments), "experiment"),
            _plural(db.runs["planner"].nunique(), "planner"),
            _plural(len(db.runs), "run"),
        )
    )


def _verdict_cell(r: Row) -> str:
    mark = {"better": "**better**", "worse": "**worse**", "same": "same"}[r.verdict]
    return mark + (" †" if r.flags else "")


def _method_text(res: CompareResult) -> str:
    return (
        "Each row tests B against A for one planner on one world. Success: Fisher's exact "
        "test on exact solutions. Time to first solution, final length and collision "
        "checks: two-sided Mann–Whitney U test, with a failed run's time and length "
        "counted as +inf (censored: worse than any solved run, never dropped). All "
        f"{sum(r.test != 'none' for r in res.rows)} tests of this comparison are one "
        f"family, Holm-corrected (family-wise α = {ALPHA}). Verdict: **better** or "
        "**worse** when the Holm-adjusted p is below α, in the direction of A12; **same** "
        "otherwise — no difference this many runs can detect, not proof of equality. A12 "
        "is the probability that a run of B is better than a run of A (ties half): 0.5 no "
        "effect, above 0.5 in favour of B. Lower is better for time, length and checks. "
        f"Differences are B − A of medians (success: of rates) with {res.n_boot}-replicate "
        f"percentile-bootstrap {res.confidence:.0%} intervals (seed {res.seed}); medians "
        "with more than half the runs failed are ∞. † marks a row whose comparison is "
        "affected by a difference listed under Warnings."
    )


def write_compare(res: CompareResult, out_dir: str | os.PathLike, *, dpi: int = 90) -> Path:
    """Write ``compare.md``, ``compare.html`` (figures inline), ``compare.json`` and PNGs.

    Returns the path of ``compare.md``.
    """
    from .report import Report

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    rep = Report("uavbench compare: B against A")
    ra, rb = res.a, res.b
    rep.p(
        f"**A** (baseline): `{ra.path}` — {_count(ra)}. "
        f"**B** (candidate): `{rb.path}` — {_count(rb)}."
    )
    if res.warnings:
        rep.h("Warnings")
        rep.p(
            "A and B were not run under the same conditions. Rows marked † compare "
            "measurements that these differences can move (times always; success and "
            "length when runs stop at a time limit); collision checks stay comparable "
            "across machines."
        )
        rep.ul(res.warnings)
    by_key: dict[tuple[str, str], dict[str, Row]] = {}
    for r in res.rows:
        by_key.setdefault((r.experiment, r.planner), {})[r.metric] = r
    rep.h("Verdicts")
    counts = {
        m: {v: sum(r.verdict == v for r in res.rows if r.metric == m) for v in ("better", "worse")}
        for m in res.metrics
    }
    rep.p(
        "; ".join(
            f"{LABELS[m]}: {c['better']} better, {c['worse']} worse" for m, c in counts.items()
        )
        + f" (of {len(by_key)} matched planner-world pairs)."
    )
    header = ["experiment", "planner"] + [LABELS[m] for m in res.metrics]
    glance = []
    for (e, p), rows in by_key.items():
        cells = []
        for m in res.metrics:
            r = rows.get(m)
            cells.append("–" if r is None else f"{_verdict_cell(r)} {_cell_diff(r)}")
        pl = p if rows[res.metrics[0]].planner_b == p else f"{p} → {rows[res.metrics[0]].planner_b}"
        glance.append([e, pl, *cells])
    rep.table(header, glance)
    rep.h("Method")
    rep.p(_method_text(res))
    if res.notes:
        rep.ul(res.notes)
    rep.h("Matching")
    items = []
    for pair in res.matching.pairs:
        xa, xb = ra.experiment(pair.a_id), rb.experiment(pair.b_id)
        txt = (
            f"`{pair.name}`: {_plural(len(pair.planners), 'planner')} matched; time limit A "
            f"{_f(xa['timelimit'])} s, B {_f(xb['timelimit'])} s"
        )
        if pair.only_a:
            txt += f"; only in A: {', '.join(pair.only_a)}"
        if pair.only_b:
            txt += f"; only in B: {', '.join(pair.only_b)}"
        items.append(txt)
    items += [f"only in A: `{e}`" for e in res.matching.only_a]
    items += [f"only in B: `{e}`" for e in res.matching.only_b]
    items += [f"renamed (--map): `{o}` in A is `{n}` in B" for o, n in res.matching.mapping.items()]
    items += _settings_changes(res)
    rep.ul(items)
    th = ["planner", "metric", "A", "B", "B − A [95 % CI]", "p", "p (Holm)", "A12", "verdict"]
    for pair in res.matching.pairs:
        if not pair.planners:
            continue
        rep.h(f"Experiment: {pair.name}")
        rows = [r for r in res.rows if r.experiment == pair.name]
        rep.table(
            th,
            [
                [
                    r.planner,
                    LABELS[r.metric] + (f" ({UNITS[r.metric]})" if UNITS[r.metric] else ""),
                    _cell_summary(r.metric, r.a),
                    _cell_summary(r.metric, r.b),
                    _cell_diff(r),
                    _f(r.p, 2) if r.test != "none" else "–",
                    _f(r.p_holm, 2) if r.test != "none" else "–",
                    f"{r.a12:.2f}",
                    _verdict_cell(r),
                ]
                for r in rows
            ],
        )
        for path, caption in pair_figures(res, pair, out, dpi=dpi):
            rep.image(path, caption)
    md = out / "compare.md"
    tmp = out / ".compare.md.tmp"
    tmp.write_text(rep.markdown(out), encoding="utf-8")
    html_tmp = out / ".compare.html.tmp"
    html_tmp.write_text(rep.html(), encoding="utf-8")
    json_tmp = out / ".compare.json.tmp"
    json_tmp.write_text(strict_json(res.to_json()), encoding="utf-8")
    os.replace(json_tmp, out / "compare.json")
    os.replace(html_tmp, out / "compare.html")
    os.replace(tmp, md)
    return md


def _settings_changes(res: CompareResult) -> list[str]:
    """Planner settings that differ between A and B for a matched planner (seeds ignored)."""
    out = []
    seen: set[tuple[str, str]] = set()
    for pair in res.matching.pairs:
        for pa, pb in pair.planners:
            if (pa, pb) in seen:
                continue
            seen.add((pa, pb))
            sa = res.a.settings.get((pair.a_id, pa), {})
            sb = res.b.settings.get((pair.b_id, pb), {})
            changed = [
                f"{k} {sa.get(k, '–')} → {sb.get(k, '–')}"
                for k in sorted(set(sa) | set(sb))
                if sa.get(k) != sb.get(k) and not k.startswith(VOLATILE_SETTINGS)
            ]
            if changed:
                out.append(f"settings of `{pa}` changed: {', '.join(changed)}")
    return out


# ---------------------------------------------------------------------------- figures

#: Colour cycle: tab10 up to 10 planners, tab20 beyond (still distinguishable side by side).
_SMALL_PALETTE = 10
_VERDICT_COLOURS = {"better": "tab:green", "worse": "tab:red", "same": "0.55"}


def _save(fig, path: Path, dpi: int) -> Path:
    import matplotlib.pyplot as plt

    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path


def _colours(labels: Sequence[str]) -> dict[str, Any]:
    import matplotlib

    cmap = matplotlib.colormaps["tab10" if len(labels) <= _SMALL_PALETTE else "tab20"]
    return {p: cmap(i % cmap.N) for i, p in enumerate(labels)}


def _side_runs(db: Database, eid: int, planner: str) -> pd.DataFrame:
    return db.runs[(db.runs["experimentid"] == eid) & (db.runs["planner"] == planner)]


def _progress_by_run(db: Database, x: str) -> dict[int, tuple[np.ndarray, np.ndarray]]:
    """runid -> (x values, best cost so far) sorted by x; cached per database and axis."""
    key = f"progress:{x}"
    if key not in db.cache:
        prog = db.progress
        out: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        if len(prog) and x in prog:
            p = prog[prog[x].notna()].sort_values(["runid", x], kind="stable")
            rid = p["runid"].to_numpy()
            xs = p[x].to_numpy(float)
            cs = p["best_cost"].to_numpy(float)
            cs = np.where(np.isnan(cs), np.inf, cs)
            # numpy slices per run: a pandas groupby here cost more than the statistics
            cuts = np.flatnonzero(np.diff(rid)) + 1
            for lo, hi in zip(np.r_[0, cuts], np.r_[cuts, rid.size], strict=True):
                out[int(rid[lo])] = (xs[lo:hi], np.minimum.accumulate(cs[lo:hi]))
        db.cache[key] = out
    return db.cache[key]


def cost_curves(runs: pd.DataFrame, db: Database, x: str, grid: np.ndarray) -> np.ndarray:
    """Best cost of each run (rows) at each grid value of ``x`` (columns); inf before a solution.

    ``x`` is ``"time"`` (s) or ``"checks"`` (cumulative collision checks). After its last
    progress row a run keeps its cost. A solved run without progress rows (plain OMPL
    records none for first-solution planners) is a step to its final length at its first
    solution time (or total checks).
    """
    by_run = _progress_by_run(db, x)
    out = np.full((len(runs), grid.size), np.inf)
    xs = runs["first_solution_time" if x == "time" else "checks"].to_numpy(float)
    for i, (rid, ok, length) in enumerate(
        zip(runs["runid"], runs["ok"], runs["final_length"], strict=True)
    ):
        hit = by_run.get(int(rid))
        if hit is None:
            if ok and math.isfinite(xs[i]):
                out[i, grid >= xs[i]] = length
            continue
        t, c = hit
        idx = np.searchsorted(t, grid, side="right") - 1
        valid = idx >= 0
        out[i, valid] = c[idx[valid]]
    return out


def median_band(curves: np.ndarray, confidence: float = CONFIDENCE) -> tuple[np.ndarray, ...]:
    """Column-wise median with the order-statistic interval of :func:`stats.median_ci`.

    The interval's ranks depend only on the number of runs, so they are found once (from
    ``median_ci`` applied to the ranks themselves) and applied to every column.
    """
    n = curves.shape[0]
    _, lo, hi = stats.median_ci(np.arange(n, dtype=float), confidence)
    s = np.sort(curves, axis=0)
    return np.median(curves, axis=0), s[int(lo)], s[int(hi)]


#: Planners per legend row under the side-by-side figures.
LEGEND_COLUMNS = 5


def _legend_height(n: int) -> float:
    """Inches taken by a legend of ``n`` entries under the panels."""
    return 0.05 + 0.2 * math.ceil(n / LEGEND_COLUMNS) if n else 0.0


def _legend_below(fig, handles, labels) -> float:
    """A legend under the panels; returns the height it takes (inches)."""
    if not handles:
        return 0.0
    ncol = min(LEGEND_COLUMNS, len(labels))
    fig.legend(
        handles,
        labels,
        loc="lower center",
        bbox_to_anchor=(0.5, 0.0),
        ncol=ncol,
        fontsize=8,
        frameon=False,
    )
    return _legend_height(len(labels))


def _margins(
    fig, *, left_in: float, bottom_in: float, top_in: float, wspace: float, hspace: float = 0.1
) -> None:
    """Fixed margins in inches (``tight_layout`` on log axes costs more than drawing)."""
    w, h = fig.get_size_inches()
    fig.subplots_adjust(
        left=min(0.45, left_in / w),
        right=1 - 0.2 / w,
        bottom=min(0.6, bottom_in / h),
        top=1 - top_in / h,
        wspace=wspace,
        hspace=hspace,
    )


#: Log axes spanning more than this factor get ticks at decades only, else at 1-2-5.
DECADES_ONLY_SPAN = 100.0


def log_axis(axis, lo: float | None = None, hi: float | None = None) -> None:
    """Readable, cheap log ticks: 1-2-5 with plain labels on short ranges, decades on long.

    No minor ticks: on log axes they are most of a figure's drawing time (measured) and
    their labels overlap on short ranges.
    """
    from matplotlib.ticker import LogLocator, NullFormatter, NullLocator, ScalarFormatter

    if lo is None or hi is None:
        lo, hi = axis.get_view_interval()
    short = lo > 0 and hi / lo <= DECADES_ONLY_SPAN
    axis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0) if short else (1.0,)))
    if short:
        fmt = ScalarFormatter()
        fmt.set_scientific(False)
        axis.set_major_formatter(fmt)
    axis.set_minor_locator(NullLocator())
    axis.set_minor_formatter(NullFormatter())


#: Ratio panels span more than this factor (largest / smallest value drawn) go log-scale.
LOG_RATIO_SPREAD = 4.0


def _ratio_range(rows: Sequence[Row], metric: str) -> tuple[float, float]:
    vals = [1.0]
    for r in rows:
        if r.metric == metric:
            vals += [v for v in (r.ratio, *(r.ratio_ci or ())) if v and 0 < v < math.inf]
    return min(vals), max(vals)


def _spread(rows: Sequence[Row], metric: str) -> float:
    lo, hi = _ratio_range(rows, metric)
    return hi / lo


def fig_forest(res: CompareResult, pair: ExperimentPair, path: Path, *, dpi: int = 90) -> Path:
    """B against A per planner: success difference and median ratios with their intervals."""
    import matplotlib.pyplot as plt

    rows = [r for r in res.rows if r.experiment == pair.name]
    planners = list(dict.fromkeys(r.planner for r in rows))
    metrics = res.metrics
    fig, axes = plt.subplots(
        1,
        len(metrics),
        figsize=(3.0 * len(metrics) + 1.6, max(2.4, 1.3 + 0.36 * len(planners))),
        sharey=True,
        squeeze=False,
    )
    y = {p: len(planners) - 1 - i for i, p in enumerate(planners)}
    for ax, m in zip(axes[0], metrics, strict=True):
        ref = 0.0 if m == "success" else 1.0
        ax.axvline(ref, color="0.3", lw=0.8)
        for r in (r for r in rows if r.metric == m):
            if m == "success":
                v, ci = r.diff, r.diff_ci
                scale = 100.0
            else:
                v, ci = r.ratio, r.ratio_ci
                scale = 1.0
            col = _VERDICT_COLOURS[r.verdict]
            face = "white" if r.flags else col
            yy = y[r.planner]
            if v is not None and v == math.inf:  # B's median is censored: off the scale
                edge = ax.get_yaxis_transform()
                ax.plot([0.97], [yy], ">", color=col, mfc=face, ms=7, transform=edge)
                ax.annotate("∞", (0.9, yy), xycoords=edge, fontsize=8, color=col, va="center")
                if ci is not None and math.isfinite(ci[0]) and ci[0] > 0:
                    ax.plot([scale * ci[0]], [yy], "|", color=col, ms=8)
                continue
            if v is None or not math.isfinite(v) or (m != "success" and v <= 0):
                ax.annotate("n/a", (ref, yy), fontsize=7, color="0.4", va="center")
                continue
            if ci is not None and all(math.isfinite(c) and (m == "success" or c > 0) for c in ci):
                ax.hlines(yy, scale * ci[0], scale * ci[1], color=col, lw=2)
            elif ci is not None and math.isfinite(ci[0]) and ci[0] > 0 and ci[1] == math.inf:
                ax.annotate(  # open-ended: some resamples had more than half the runs failed
                    "",
                    xy=(0.99, yy),
                    xycoords=("axes fraction", "data"),
                    xytext=(scale * ci[0], yy),
                    arrowprops={"arrowstyle": "->", "color": col, "lw": 1.5},
                )
            ax.plot(scale * v, yy, "o", color=col, mfc=face, ms=6, zorder=3)
        if m == "success":
            ax.set_xlabel("B − A (percentage points)", fontsize=8)
        else:
            if _spread(rows, m) > LOG_RATIO_SPREAD:
                ax.set_xscale("log")
                log_axis(ax.xaxis, *_ratio_range(rows, m))
            ax.set_xlabel("median B / median A", fontsize=8)
        ax.set_title(LABELS[m], fontsize=9)
        ax.tick_params(labelsize=8)
        ax.grid(axis="x", color="0.9")
    axes[0][0].set_yticks(list(y.values()), list(y.keys()), fontsize=8)
    axes[0][0].set_ylim(-0.7, len(planners) - 0.3)
    handles = [
        plt.Line2D([], [], marker="o", ls="", color=c, label=v) for v, c in _VERDICT_COLOURS.items()
    ]
    fig.legend(handles=handles, loc="upper right", fontsize=8, frameon=False, ncol=3)
    fig.suptitle(
        f"{pair.name}: B against A (95 % bootstrap intervals)", fontsize=10, x=0.01, ha="left"
    )
    longest = max((len(p) for p in planners), default=4)
    _margins(fig, left_in=0.25 + 0.062 * longest, bottom_in=0.5, top_in=0.55, wspace=0.08)
    return _save(fig, path, dpi)


def _time_range(res: CompareResult, pair: ExperimentPair) -> tuple[float, float]:
    xa, xb = res.a.experiment(pair.a_id), res.b.experiment(pair.b_id)
    limits = [float(t) for t in (xa["timelimit"], xb["timelimit"]) if t is not None]
    times = []
    for db, eid, idx in ((res.a, pair.a_id, 0), (res.b, pair.b_id, 1)):
        for labels in pair.planners:
            v = _side_runs(db, eid, labels[idx])["first_solution_time"].to_numpy(float)
            times.extend(v[np.isfinite(v) & (v > 0)])
    lo = 0.5 * min(times) if times else 1e-3
    hi = max(limits + times) if (limits or times) else 1.0
    return max(lo, 1e-6), hi * 1.05


def fig_ecdf_pair(res: CompareResult, pair: ExperimentPair, path: Path, *, dpi: int = 90) -> Path:
    """Side by side: fraction of runs solved against time, A left and B right."""
    import matplotlib.pyplot as plt

    labels = [pa for pa, _ in pair.planners]
    col = _colours(labels)
    lo, hi = _time_range(res, pair)
    height = 3.0 + 1.05 + _legend_height(len(labels))  # panels, labels and title, legend
    fig, axes = plt.subplots(1, 2, figsize=(11, height), sharex=True, sharey=True)
    for ax, (side, db, eid, idx) in zip(
        axes, (("A", res.a, pair.a_id, 0), ("B", res.b, pair.b_id, 1)), strict=True
    ):
        for pa, pb in pair.planners:
            v = np.sort(_side_runs(db, eid, (pa, pb)[idx])["first_solution_time"].to_numpy(float))
            fin = v[np.isfinite(v)]
            xs = np.concatenate([[lo], fin, [hi]])
            ys = np.concatenate(
                [[0.0], np.arange(1, fin.size + 1) / max(v.size, 1), [fin.size / max(v.size, 1)]]
            )
            ax.step(xs, ys, where="post", color=col[pa], label=pa, lw=1.5)
        tl = db.experiment(eid)["timelimit"]
        if tl is not None:
            ax.axvline(float(tl), color="0.4", ls=":", lw=0.8)
        ax.set_xscale("log")
        ax.set_xlim(lo, hi)
        log_axis(ax.xaxis, lo, hi)
        ax.set_ylim(0, 1.02)
        ax.set_title(f"{side}: {db.path.parent.name}/{db.path.name}", fontsize=9)
        ax.set_xlabel("time to first solution (s)", fontsize=9)
        ax.grid(color="0.92")
        ax.tick_params(labelsize=8)
    axes[0].set_ylabel("fraction of runs solved", fontsize=9)
    h, lab = axes[0].get_legend_handles_labels()
    bottom = _legend_below(fig, h, lab)
    fig.suptitle(f"{pair.name}: ECDF of time to first solution (dotted: time limit)", fontsize=10)
    _margins(fig, left_in=0.7, bottom_in=0.5 + bottom, top_in=0.55, wspace=0.06)
    return _save(fig, path, dpi)


def fig_cost_pair(
    res: CompareResult, pair: ExperimentPair, path: Path, x: str, *, dpi: int = 90
) -> Path | None:
    """Side by side: median best cost (95 % band) against time or checks; solved below."""
    import matplotlib.pyplot as plt

    sides = (("A", res.a, pair.a_id, 0), ("B", res.b, pair.b_id, 1))
    if x == "time":
        lo, hi = _time_range(res, pair)
        xlabel = "time (s)"
    else:
        if not all("checks" in db.progress for _, db, _, _ in sides):
            return None
        vals = []
        for _, db, eid, idx in sides:
            for labels in pair.planners:
                v = _side_runs(db, eid, labels[idx])["checks"].to_numpy(float)
                vals.extend(v[np.isfinite(v) & (v > 0)])
        if not vals:
            return None
        lo, hi = max(1.0, 0.5 * min(vals)), 1.05 * max(vals)
        xlabel = "collision checks (cumulative)"
    grid = np.geomspace(lo, hi, 120)
    labels = [pa for pa, _ in pair.planners]
    col = _colours(labels)
    height = 4.6 + 1.05 + _legend_height(len(labels))
    fig, axes = plt.subplots(
        2,
        2,
        figsize=(11, height),
        sharex=True,
        sharey="row",
        gridspec_kw={"height_ratios": [3, 1]},
    )
    for j, (side, db, eid, idx) in enumerate(sides):
        ax, ax2 = axes[0][j], axes[1][j]
        for pa, pb in pair.planners:
            runs = _side_runs(db, eid, (pa, pb)[idx])
            curves = cost_curves(runs, db, x, grid)
            med, blo, bhi = median_band(curves, res.confidence)
            fin = np.isfinite(med)
            ax.plot(grid[fin], med[fin], color=col[pa], label=pa, lw=1.5)
            band = np.isfinite(blo) & np.isfinite(bhi)
            ax.fill_between(grid[band], blo[band], bhi[band], color=col[pa], alpha=0.13, lw=0)
            ax2.plot(grid, np.isfinite(curves).mean(axis=0), color=col[pa], lw=1.2)
        ax.set_xscale("log")
        ax.set_xlim(lo, hi)
        log_axis(ax.xaxis, lo, hi)
        ax.set_title(f"{side}: {db.path.parent.name}/{db.path.name}", fontsize=9)
        ax.grid(color="0.92")
        ax2.grid(color="0.92")
        ax2.set_ylim(0, 1.05)
        ax2.set_xlabel(xlabel, fontsize=9)
        for a_ in (ax, ax2):
            a_.tick_params(labelsize=8)
    axes[0][0].set_ylabel("best cost (m)", fontsize=9)
    axes[1][0].set_ylabel("solved", fontsize=9)
    h, lab = axes[0][0].get_legend_handles_labels()
    bottom = _legend_below(fig, h, lab)
    what = "time" if x == "time" else "collision checks"
    fig.suptitle(f"{pair.name}: median best cost against {what} (95 % band)", fontsize=10)
    _margins(fig, left_in=0.7, bottom_in=0.5 + bottom, top_in=0.55, wspace=0.06)
    return _save(fig, path, dpi)


def pair_figures(
    res: CompareResult, pair: ExperimentPair, out: Path, *, dpi: int = 90
) -> list[tuple[Path, str]]:
    """Every figure of one matched experiment, as (path, caption)."""
    import matplotlib

    matplotlib.use("Agg")
    s = slug(pair.name)
    figs = [
        (
            fig_forest(res, pair, out / f"forest_{s}.png", dpi=dpi),
            "B against A per planner: success difference and ratios of medians with 95 % "
            "bootstrap intervals (colour: verdict; hollow: affected by a warning)",
        ),
        (
            fig_ecdf_pair(res, pair, out / f"ecdf_{s}.png", dpi=dpi),
            "Fraction of runs solved against time, A beside B (failures never arrive)",
        ),
    ]
    has_cost = len(res.a.progress) or len(res.b.progress)
    if has_cost:
        p = fig_cost_pair(res, pair, out / f"cost_time_{s}.png", "time", dpi=dpi)
        if p:
            figs.append((p, "Median best cost against time, A beside B, and fraction solved"))
    p = fig_cost_pair(res, pair, out / f"cost_checks_{s}.png", "checks", dpi=dpi)
    if p:
        figs.append((p, "Median best cost against collision checks (machine-independent effort)"))
    return figs


_SLUG = re.compile(r"[^A-Za-z0-9]+")


def slug(text: str) -> str:
    """A file-name-safe form of an experiment name."""
    return _SLUG.sub("_", text).strip("_") or "x"
