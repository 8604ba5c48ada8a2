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
- **Every status value has a label**: OMPL 2.0.1 writes "Unknown status" for ``ABORT``
  (8, a Python planner interrupted) and ``INFEASIBLE`` (9); they get the names of the
  binding's enum members, in OMPL's style ("Abort", "Infeasible").
"""

from __future__ import annotations

import sqlite3

import pandas as pd

__all__ = [
    "OMPL_EXPERIMENT_COLUMNS",
    "PARAMETERS_TABLE",
    "experiment_parameters",
    "finish_database",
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
