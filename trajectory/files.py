"""``traj.json`` and ``traj.csv``: the room's output formats, and loading them back.

The trajectory part of ``traj.json`` (``format``, ``order``, ``segment_times_s``,
``duration_s``, ``coefficients`` in ascending powers of local time, ``control_points``) is
the shared schema of :mod:`uavbench.core.trajfile`, which also reads it back for the
control room. This room adds its own fields (``status``, the validation results, its
parameters and provenance), listed in ``docs/trajectory.md``. For ``solver-failure`` the
coefficient lists are empty and :func:`load_trajectory` refuses the file.

``traj.csv`` columns: ``t`` then, for derivative ``k = 0..4``, ``x, y, z, yaw`` with suffix
``_d{k}`` for ``k >= 1`` (``x, y, z, yaw, x_d1, y_d1, z_d1, yaw_d1, ..., yaw_d4``).
"""

from __future__ import annotations

import csv
import os
from pathlib import Path
from typing import Any

import numpy as np

from ..core.trajfile import (
    AXES,
    FORMAT,
    read_trajectory,
    trajectory_coefficients,
    trajectory_fields,
    trajectory_from_dict,
)
from .polynomial import Trajectory
from .qp import boundary_order_for

__all__ = [
    "AXES",
    "FORMAT",
    "MAX_SAMPLE_ROWS",
    "SampleStepError",
    "csv_header",
    "load_trajectory",
    "result_to_dict",
    "sample_count",
    "trajectory_coefficients",
    "write_samples_csv",
]


def load_trajectory(source: str | os.PathLike | dict[str, Any]) -> Trajectory:
    """Rebuild a :class:`Trajectory` from ``traj.json`` (a path or the parsed dict).

    Raises
    ------
    ValueError
        Missing or inconsistent fields, or a file without a trajectory (``solver-failure``);
        the message names the field (:func:`uavbench.core.trajfile.trajectory_from_dict`).
    """
    if isinstance(source, dict):
        return trajectory_from_dict(source)
    return read_trajectory(source)


def csv_header(order: int = 4) -> list[str]:
    cols = ["t"]
    for k in range(order + 1):
        suffix = "" if k == 0 else f"_d{k}"
        cols += [f"{ax}{suffix}" for ax in AXES]
    return cols


#: Largest ``traj.csv`` the room writes, rows. A row holds 21 numbers printed with full
#: precision (about 430 bytes), so this is about 4.3 GB; a smaller ``--sample-dt`` is
#: refused (:func:`sample_count`) instead of filling a disk.
MAX_SAMPLE_ROWS = 10_000_000
#: Rows sampled and written at a time (bounds the memory of a large CSV to ~50 MB).
CSV_CHUNK_ROWS = 100_000


class SampleStepError(ValueError):
    """A sample step that would produce more than :data:`MAX_SAMPLE_ROWS` rows."""


def sample_count(duration_s: float, dt_s: float, *, at_least: bool = False) -> int:
    """Rows of ``traj.csv`` for a trajectory of ``duration_s`` sampled every ``dt_s``.

    ``at_least``: ``duration_s`` is only a lower bound of the duration (before solving);
    the message says so.

    Raises
    ------
    SampleStepError
        ``dt_s`` not positive, or more than :data:`MAX_SAMPLE_ROWS` rows.
    """
    if not dt_s > 0:
        raise SampleStepError(f"sample step: must be > 0, got {dt_s}")
    n = duration_s / dt_s
    if not n < MAX_SAMPLE_ROWS:  # also inf and nan
        raise SampleStepError(
            f"--sample-dt {dt_s:g}: {'at least ' if at_least else ''}{n:.3g} samples for "
            f"a trajectory of {'at least ' if at_least else ''}{duration_s:.4g} s, "
            f"above the limit of {MAX_SAMPLE_ROWS:,} rows (about 4.3 GB of CSV); "
            f"use a step of at least {duration_s / MAX_SAMPLE_ROWS:.3g} s"
        )
    steps = int(np.floor(n + 1e-9))
    return steps + 1 + int(steps * dt_s < duration_s)  # the end, when the grid misses it


def write_samples_csv(
    traj: Trajectory, path: str | os.PathLike, dt_s: float = 0.01, order: int = 4
) -> int:
    """Write samples every ``dt_s`` seconds (and at the end) to ``path``; returns the row count.

    Raises
    ------
    SampleStepError
        Before anything is written, when the step would give more than
        :data:`MAX_SAMPLE_ROWS` rows.
    """
    sample_count(traj.duration, dt_s)
    steps = int(np.floor(traj.duration / dt_s + 1e-9))
    ts = np.arange(steps + 1) * dt_s
    if ts[-1] < traj.duration:
        ts = np.append(ts, traj.duration)
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    tmp = p.with_name(f".{p.name}.tmp")
    try:
        with tmp.open("w", newline="", encoding="utf-8") as fh:
            w = csv.writer(fh)
            w.writerow(csv_header(order))
            for lo in range(0, len(ts), CSV_CHUNK_ROWS):
                chunk = ts[lo : lo + CSV_CHUNK_ROWS]
                P, Y = traj.sample(chunk, order)
                for i, t in enumerate(chunk):
                    row = [repr(float(t))]
                    for k in range(order + 1):
                        row += [repr(float(v)) for v in P[i, k]] + [repr(float(Y[i, k]))]
                    w.writerow(row)
        os.replace(tmp, p)
    finally:
        tmp.unlink(missing_ok=True)
    return len(ts)


def result_to_dict(result: Any, config: Any, **extra: Any) -> dict[str, Any]:
    """The ``traj.json`` content for a :class:`~uavbench.trajectory.generate.TrajectoryResult`.

    ``extra`` entries (e.g. the path and world labels) are added as they are.
    """
    traj = result.trajectory
    rep = result.report
    fields = trajectory_fields(traj, config.qp.order, result.control_points.as_array())
    data: dict[str, Any] = {
        "format": fields["format"],
        "status": result.status.value,
        "error": result.error,
        "order": fields["order"],
        "segment_times_s": fields["segment_times_s"],
        "duration_s": fields["duration_s"],
        "coefficients": fields["coefficients"],
        "control_points": fields["control_points"],
        "control_point_kinds": list(result.control_points.kinds),
        "solver": config.solver,
        "solve_time_s": result.solve_time_s,
        "total_time_s": result.total_time_s,
        "timing": config.timing_mode,
        "speed_mps": config.timing.speed_mps,
        "accel_mps2": config.timing.accel_mps2,
        "lambda_snap": config.qp.lambda_snap,
        "lambda_jerk": config.qp.lambda_jerk,
        "continuity_order": config.qp.continuity_order,
        "boundary_order": boundary_order_for(config.qp, len(result.control_points) - 1),
        "boundary_order_requested": (
            "auto" if config.qp.boundary_order is None else config.qp.boundary_order
        ),
        "constraints": config.constraints,
        "corridor_rows": result.corridor_rows,
        "corridor_solve": (
            dict(result.qp.details)
            if config.constraints == "corridor" and result.qp is not None
            else None
        ),
        "resolve_rounds": result.rounds,
        "points_inserted_or_moved": result.inserted,
        "limits": dict(config.limits.__dict__),
        "violations": [] if rep is None else list(rep.violations),
    }
    keys = (
        "min_clearance_m",
        "min_clearance_lower_bound_m",
        "required_clearance_m",
        "max_speed_mps",
        "max_acceleration_mps2",
        "max_jerk_mps3",
        "max_snap_mps4",
        "max_thrust_n",
        "min_thrust_n",
        "max_tilt_rad",
    )
    summary = rep.summary() if rep is not None else {}
    for k in keys:
        data[k] = summary.get(k)
    if rep is not None:
        data["max_abs_per_axis"] = {
            name: rep.maxima["axis"][k].tolist()
            for k, name in (
                (1, "velocity_mps"),
                (2, "acceleration_mps2"),
                (3, "jerk_mps3"),
                (4, "snap_mps4"),
            )
        }
    if result.timing is not None and result.timing.details:
        data["timing_details"] = dict(result.timing.details)
    data.update({k: v for k, v in result.extra.items()})
    data.update(extra)
    return data
