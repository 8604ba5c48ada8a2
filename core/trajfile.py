"""``traj.json``: the trajectory file the trajectory room writes and the control room reads.

One schema, written and validated here and nowhere else. The trajectory part of the file:

``format``
    ``"uavbench-trajectory/1"`` (optional when reading; another value is refused).
``order``
    Polynomial order ``n`` of every segment (optional when reading: then ``n + 1`` is the
    number of coefficients per segment).
``segment_times_s``
    Segment durations ``T_i``, s; segment ``i`` starts at ``sum_{j<i} T_j`` and the
    trajectory at ``t = 0``. Empty for a file without a trajectory (a solver failure).
``duration_s``
    ``sum T_i`` (written for readers; not needed to read the file back).
``coefficients``
    ``{"x": [[c_0, ..., c_n] per segment], "y": ..., "z": ..., "yaw": ...}`` in **ascending
    powers of the segment's local time** ``tau`` in ``[0, T_i]``, un-normalised (units
    m/s^k and rad/s^k), every axis with ``n + 1`` coefficients per segment.
``control_points``
    ``[[x, y, z, yaw], ...]``, one more than segments (optional when reading).

Everything else in the file (validation results, parameters, provenance) belongs to the
trajectory room and is ignored by :func:`trajectory_from_dict`. Every refusal is a
``ValueError`` whose message starts with the offending field.
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .polynomial import PiecewisePolynomial, Trajectory

__all__ = [
    "AXES",
    "FORMAT",
    "read_trajectory",
    "trajectory_coefficients",
    "trajectory_fields",
    "trajectory_from_dict",
]

#: Value of ``format`` in traj.json.
FORMAT = "uavbench-trajectory/1"
#: Keys of ``coefficients``, in the order of the flat outputs.
AXES = ("x", "y", "z", "yaw")


def trajectory_coefficients(traj: Trajectory) -> dict[str, list[list[float]]]:
    """Un-normalised coefficients per axis and segment (ascending powers of local time)."""
    c = traj.position.local_coefficients()
    y = traj.yaw.local_coefficients()
    out = {ax: c[:, :, d].tolist() for d, ax in enumerate(AXES[:3])}
    out["yaw"] = y[:, :, 0].tolist()
    return out


def trajectory_fields(
    traj: Trajectory | None, order: int, control_points: np.ndarray | None = None
) -> dict[str, Any]:
    """The schema's fields for ``traj`` (empty lists for ``None``: no trajectory).

    Parameters
    ----------
    traj : Trajectory or None
    order : int
        Polynomial order ``n`` (written even without a trajectory: it was requested).
    control_points : ndarray, shape (m+1, 4), optional
        ``[x, y, z, yaw]`` rows; default: those of ``traj``.
    """
    if control_points is None and traj is not None:
        control_points = traj.control_points
    return {
        "format": FORMAT,
        "order": int(order),
        "segment_times_s": [] if traj is None else traj.segment_times.tolist(),
        "duration_s": None if traj is None else traj.duration,
        "coefficients": {ax: [] for ax in AXES} if traj is None else trajectory_coefficients(traj),
        "control_points": None
        if control_points is None
        else np.asarray(control_points, dtype=float).tolist(),
    }


def _segment_times(data: Mapping[str, Any]) -> np.ndarray:
    times = data["segment_times_s"]
    if isinstance(times, str | bytes) or not isinstance(times, Sequence | np.ndarray):
        raise ValueError("segment_times_s: expected a list of seconds")
    try:
        t = np.array([float(v) for v in times], dtype=float)
    except (TypeError, ValueError):
        raise ValueError("segment_times_s: expected numbers") from None
    if t.size == 0:
        raise ValueError(
            f"segment_times_s: no trajectory in this file (status {data.get('status')!r}: "
            f"{data.get('error')})"
        )
    if not (np.all(np.isfinite(t)) and np.all(t > 0)):
        raise ValueError("segment_times_s: every segment time must be positive and finite")
    return t


def _order(data: Mapping[str, Any]) -> int | None:
    if "order" not in data:
        return None
    order = data["order"]
    if not isinstance(order, int) or isinstance(order, bool) or order < 0:
        raise ValueError(f"order: expected a non-negative integer, got {order!r}")
    return order


def _coefficients(data: Mapping[str, Any], m: int, order: int | None) -> dict[str, np.ndarray]:
    coeffs = data["coefficients"]
    if not isinstance(coeffs, Mapping):
        raise ValueError("coefficients: expected an object with keys x, y, z, yaw")
    arrays: dict[str, np.ndarray] = {}
    for ax in AXES:
        if ax not in coeffs:
            raise ValueError(f"coefficients: missing key {ax!r}")
        try:
            a = np.asarray(coeffs[ax], dtype=float)
        except (TypeError, ValueError):
            raise ValueError(
                f"coefficients.{ax}: expected a list of equal-length number lists"
            ) from None
        if a.ndim != 2 or a.shape[0] != m or a.shape[1] < 1:
            raise ValueError(
                f"coefficients.{ax}: expected {m} segments of coefficients, got shape {a.shape}"
            )
        if order is not None and a.shape[1] != order + 1:
            raise ValueError(
                f"order: {order} needs {order + 1} coefficients per segment, but "
                f"coefficients.{ax} has shape {a.shape}"
            )
        if arrays and a.shape[1] != arrays["x"].shape[1]:
            raise ValueError(
                f"coefficients.{ax}: shape {a.shape}, but coefficients.x has "
                f"{arrays['x'].shape[1]} coefficients per segment"
            )
        if not np.all(np.isfinite(a)):
            raise ValueError(f"coefficients.{ax}: non-finite coefficient")
        arrays[ax] = a
    return arrays


def _control_points(data: Mapping[str, Any], m: int) -> np.ndarray | None:
    cp = data.get("control_points")
    if cp is None:
        return None
    try:
        a = np.asarray(cp, dtype=float)
    except (TypeError, ValueError):
        raise ValueError("control_points: expected a list of [x, y, z, yaw] numbers") from None
    if a.shape != (m + 1, 4) or not np.all(np.isfinite(a)):
        raise ValueError(
            f"control_points: expected {m + 1} finite rows [x, y, z, yaw], got shape {a.shape}"
        )
    return a


def trajectory_from_dict(data: Mapping[str, Any]) -> Trajectory:
    """Validate a parsed ``traj.json`` and rebuild its :class:`Trajectory`.

    Parameters
    ----------
    data : mapping
        The parsed file; keys outside the schema (module docstring) are ignored.

    Raises
    ------
    ValueError
        Naming the offending field: a missing key, a wrong shape or type, non-positive
        segment times, non-finite coefficients, an unknown ``format``, or a file without a
        trajectory (empty ``segment_times_s``, written for a solver failure).
    """
    if not isinstance(data, Mapping):
        raise ValueError("traj.json: expected a JSON object")
    fmt = data.get("format", FORMAT)
    if fmt != FORMAT:
        raise ValueError(f"format: {fmt!r} is not {FORMAT!r}")
    for key in ("segment_times_s", "coefficients"):
        if key not in data:
            raise ValueError(f"traj.json: missing key {key!r}")
    order = _order(data)
    times = _segment_times(data)
    arrays = _coefficients(data, times.size, order)
    pos = np.stack([arrays["x"], arrays["y"], arrays["z"]], axis=2)
    return Trajectory(
        PiecewisePolynomial.from_local(pos, times),
        PiecewisePolynomial.from_local(arrays["yaw"], times),
        control_points=_control_points(data, times.size),
    )


def read_trajectory(path: str | os.PathLike) -> Trajectory:
    """Read and validate ``traj.json`` at ``path``.

    Raises
    ------
    OSError
        The file cannot be read.
    ValueError
        Not JSON (``json.JSONDecodeError`` is a ``ValueError``) or not a valid trajectory.
    """
    return trajectory_from_dict(json.loads(Path(path).read_text(encoding="utf-8")))
