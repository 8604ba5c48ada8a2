"""The benchmark database after OMPL's reader: what Planner Arena needs, nothing lost.

OMPL's ``readBenchmarkLog`` + ``computeViews`` write the database; :func:`finish_database`
then makes two changes so that every tab of Planner Arena 1.0.1 works on it
(``docs/planner-arena.md`` describes the whole database, column by column):

- **Experiment parameters move to a side table**, ``experimentParameters`` (one row per
  experiment: ``experimentid`` and one column per parameter, typed as in the log).
  OMPL's reader appends them as columns of ``experiments``; Planner Arena treats every
  column of ``experiments`` after OMPL's twelve as a problem parameter and, in its
  Progress tab, filters the progress rows by each of them without joining them in, so
  any parameter breaks that tab (``unable to find column "cylinders"``). The other fix,
  copying the parameters into every progress row, costs one value per parameter per
  progress row and lists them among the progress attributes, where choosing one fails
  (a text column cannot be smoothed). Planner Arena loses nothing it can use: an
  experiment is named after its world, so its problem selector already tells the worlds
  apart. :func:`experiment_parameters` reads either layout.
- **Text run columns become numbers and side tables**: Planner Arena offers every
  ``runs`` column as an attribute and box-plots it, so a text column breaks its Overall
  performance tab. ``stopped_by`` (what ended each run) stays in ``runs`` as an integer
  code, labelled in the side table ``stopReasons`` (value, name, description); the
  crash messages move to ``runErrors`` (runid, error). The logs keep the text.
- **Every status value has a label**: OMPL 2.0.1 writes "Unknown status" for ``ABORT``
  (8, a Python planner interrupted) and ``INFEASIBLE`` (9); they get the names of the
  binding's enum members, in OMPL's style ("Abort", "Infeasible").
"""

from __future__ import annotations

import sqlite3

import pandas as pd

__all__ = [
    "ERRORS_TABLE",
    "OMPL_EXPERIMENT_COLUMNS",
    "PARAMETERS_TABLE",
    "STOP_REASONS",
    "STOP_REASONS_TABLE",
    "experiment_parameters",
    "finish_database",
    "run_text",
]

#: The columns OMPL's reader creates in ``experiments``; Planner Arena takes every later
#: column for a problem parameter (``experiments.columns[12:]``).
OMPL_EXPERIMENT_COLUMNS = (
    "id",
    "name",
    "totaltime",
    "timelimit",
    "memorylimit",
    "runcount",
    "version",
    "hostname",
    "cpuinfo",
    "date",
    "seed",
    "setup",
)

#: The side table holding the experiment parameters (``addExperimentParameter``).
PARAMETERS_TABLE = "experimentParameters"

#: The side tables of the text run columns.
STOP_REASONS_TABLE = "stopReasons"
ERRORS_TABLE = "runErrors"
#: ``runs.stopped_by`` codes: (name, description), the code is the position.
STOP_REASONS = (
    ("budget", "the collision-check budget was reached"),
    ("time", "the time limit was reached (a safety cap when a budget is set)"),
    ("first_solution", "the planner returned with its first exact solution"),
    ("returned", "the planner returned without a solution before any limit"),
    ("crash", "the planner raised or returned CRASH"),
)

#: The label OMPL 2.0.1 gives every status its ``asString`` does not know.
_UNKNOWN_STATUS = "Unknown status"


def _columns(conn: sqlite3.Connection, table: str) -> list[tuple[str, str]]:
    """(name, declared type) of each column of ``table``, in order."""
    return [(r[1], r[2]) for r in conn.execute(f'PRAGMA table_info("{table}")')]


def _has_table(conn: sqlite3.Connection, table: str) -> bool:
    q = "SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = ?"
    return conn.execute(q, (table,)).fetchone() is not None


def _move_experiment_parameters(conn: sqlite3.Connection) -> None:
    params = [(n, t) for n, t in _columns(conn, "experiments") if n not in OMPL_EXPERIMENT_COLUMNS]
    cols = "".join(f', "{n}" {t or "TEXT"}' for n, t in params)
    conn.execute(
        f'CREATE TABLE "{PARAMETERS_TABLE}" (experimentid INTEGER PRIMARY KEY{cols},'
        " FOREIGN KEY (experimentid) REFERENCES experiments(id) ON DELETE CASCADE)"
    )
    names = "".join(f', "{n}"' for n, _ in params)
    conn.execute(
        f'INSERT INTO "{PARAMETERS_TABLE}" (experimentid{names}) SELECT id{names} FROM experiments'
    )
    for n, _ in params:
        conn.execute(f'ALTER TABLE experiments DROP COLUMN "{n}"')


def _move_run_text(conn: sqlite3.Connection) -> None:
    cols = dict(_columns(conn, "runs"))
    if "stopped_by" in cols and not _has_table(conn, STOP_REASONS_TABLE):
        conn.execute(
            f'CREATE TABLE "{STOP_REASONS_TABLE}" '
            "(value INTEGER PRIMARY KEY, name TEXT NOT NULL, description TEXT)"
        )
        conn.executemany(
            f'INSERT INTO "{STOP_REASONS_TABLE}" VALUES (?, ?, ?)',
            [(k, n, d) for k, (n, d) in enumerate(STOP_REASONS)],
        )
        conn.execute('ALTER TABLE runs RENAME COLUMN "stopped_by" TO "_stopped_by_text"')
        conn.execute("ALTER TABLE runs ADD COLUMN stopped_by INTEGER")
        conn.execute(
            f'UPDATE runs SET stopped_by = (SELECT value FROM "{STOP_REASONS_TABLE}" s '
            "WHERE s.name = runs._stopped_by_text)"
        )
        conn.execute('ALTER TABLE runs DROP COLUMN "_stopped_by_text"')
    if "error" in cols and not _has_table(conn, ERRORS_TABLE):
        conn.execute(
            f'CREATE TABLE "{ERRORS_TABLE}" (runid INTEGER PRIMARY KEY, error TEXT NOT NULL,'
            " FOREIGN KEY (runid) REFERENCES runs(id) ON DELETE CASCADE)"
        )
        conn.execute(
            f'INSERT INTO "{ERRORS_TABLE}" SELECT id, error FROM runs '
            "WHERE error IS NOT NULL AND error != ''"
        )
        conn.execute('ALTER TABLE runs DROP COLUMN "error"')


def run_text(conn: sqlite3.Connection) -> pd.DataFrame:
    """``runid``, ``stopped_by`` (its name) and ``error`` (None if none) for every run.

    Reads our layout (codes and side tables) or a database OMPL's own script built from
    our logs (the text columns still in ``runs``); missing columns come back as None.
    """
    cols = dict(_columns(conn, "runs"))
    if _has_table(conn, STOP_REASONS_TABLE):
        stop = f'(SELECT name FROM "{STOP_REASONS_TABLE}" s WHERE s.value = r.stopped_by)'
    else:
        stop = "r.stopped_by" if "stopped_by" in cols else "NULL"
    if _has_table(conn, ERRORS_TABLE):
        err = f'(SELECT error FROM "{ERRORS_TABLE}" e WHERE e.runid = r.id)'
    else:
        err = "NULLIF(r.error, '')" if "error" in cols else "NULL"
    return pd.read_sql(
        f"SELECT r.id AS runid, {stop} AS stopped_by, {err} AS error FROM runs r", conn
    )


def _label_statuses(conn: sqlite3.Connection) -> None:
    from ompl import base as ob

    kinds = type(ob.PlannerStatus.UNKNOWN)
    for kind in kinds:
        if kind in (kinds.UNKNOWN, kinds.TYPE_COUNT):
            continue
        label = kind.name.replace("_", " ").capitalize()
        conn.execute(
            "INSERT INTO enums (name, value, description) VALUES ('status', ?, ?)"
            " ON CONFLICT (name, value) DO UPDATE SET description = excluded.description"
            " WHERE description = ?",
            (int(kind.value), label, _UNKNOWN_STATUS),
        )


def finish_database(conn: sqlite3.Connection) -> None:
    """Post-process a database just written by OMPL's reader (see the module docstring).

    Parameters
    ----------
    conn : sqlite3.Connection
        A fresh database from ``readBenchmarkLog``/``computeViews``; changed in place and
        committed.
    """
    if not _has_table(conn, PARAMETERS_TABLE):
        _move_experiment_parameters(conn)
    _move_run_text(conn)
    _label_statuses(conn)
    conn.commit()


def experiment_parameters(conn: sqlite3.Connection) -> pd.DataFrame:
    """The experiment parameters (world name, seed, cylinders, ...), one row per experiment.

    Parameters
    ----------
    conn : sqlite3.Connection
        A benchmark database: ours (side table ``experimentParameters``) or one built by
        OMPL's own script from our logs (parameters as extra columns of ``experiments``).

    Returns
    -------
    pandas.DataFrame
        Column ``experimentid`` (``experiments.id``) and one column per parameter, with
        the database's names (``world_name``, ``world_seed``, ``cylinders``, ...).
    """
    if _has_table(conn, PARAMETERS_TABLE):
        return pd.read_sql(f'SELECT * FROM "{PARAMETERS_TABLE}"', conn)
    extra = [n for n, _ in _columns(conn, "experiments") if n not in OMPL_EXPERIMENT_COLUMNS]
    cols = "".join(f', "{n}"' for n in extra)
    return pd.read_sql(f"SELECT id AS experimentid{cols} FROM experiments", conn)
