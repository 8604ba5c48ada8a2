"""Corridor and dynamic-limit inequalities for the OSQP QP (``--constraints corridor``).

This guarantees clearance at sample points by construction, which the paper's method
does not do (it relies on the planner's safety margin and on inserting points).

For every segment ``i`` we take ``n_i`` interior sample times ``s_k = k / (n_i + 1)``
(``n_i = max(min_samples, ceil(d_i / sample_spacing_m))``). Each sample has a *reference
point* ``r``: the point of the planned path at the arc length interpolated between the
segment's control points (the planned path is collision-free with the planner's
inflation, so ``r`` has room to spare). For every cylinder ``C`` within ``near_m`` of
``r`` or of the unconstrained (KKT) trajectory's sample, with ``q`` the point of ``C``
nearest to ``r`` and ``n = (r - q) / |r - q|``, the half-space

    n . (p(s_k) - q) >= uav_radius + margin

holds for ``r`` itself, and every point in it is at least ``uav_radius + margin`` from
``C`` (``C`` is convex and lies in ``n . (x - q) <= 0``). So the QP stays feasible around
the reference while every sample keeps its distance, whatever the time-to-path mapping.
Cylinders closer to ``r`` than the requirement (a path that is not collision-free) get no
row at that sample; they are counted in ``skipped``.

Speed and acceleration bounds are per-axis boxes ``|v_d| <= v_max / sqrt(3)`` at the same
samples and at segment starts, so the Euclidean limit of :class:`VehicleLimits` holds at
those points (our decision: a box is linear; the norm is checked exactly afterwards).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from .interpolation import ControlPoints, Polyline
from .obstacles import Environment
from .polynomial import PiecewisePolynomial, falling_factorial
from .qp import HybridQP, LinearInequalities

__all__ = ["CorridorParams", "build_corridor"]


@dataclass(frozen=True)
class CorridorParams:
    """Corridor construction parameters (our choices; the paper has no corridor).

    Parameters
    ----------
    sample_spacing_m : float
        Largest chord length per sample point, m.
    min_samples : int
        Fewest interior samples per segment.
    near_m : float
        Cylinders within this distance of the reference or of the unconstrained sample get
        a half-plane, m.
    margin_m : float
        Extra distance beyond the UAV radius demanded at samples, m (covers the dip between
        samples; validation still checks the whole trajectory).
    bound_dynamics : bool
        Also add per-axis speed and acceleration bounds.
    """

    sample_spacing_m: float = 0.5
    min_samples: int = 3
    near_m: float = 4.0
    margin_m: float = 0.05
    bound_dynamics: bool = True

    def __post_init__(self) -> None:
        if not (self.sample_spacing_m > 0 and math.isfinite(self.sample_spacing_m)):
            raise ValueError(f"sample_spacing_m: must be > 0, got {self.sample_spacing_m!r}")
        if not (isinstance(self.min_samples, int) and self.min_samples >= 1):
            raise ValueError(f"min_samples: must be an integer >= 1, got {self.min_samples!r}")
        if not (self.near_m > 0 and self.margin_m >= 0):
            raise ValueError("near_m must be > 0 and margin_m >= 0")


@dataclass
class Corridor:
    """The inequalities and what went into them (for tests and reports)."""

    inequalities: LinearInequalities
    sample_segments: np.ndarray  # (k,) segment of each corridor row
    sample_s: np.ndarray  # (k,) normalised time of each corridor row
    normals: np.ndarray  # (k, 3)
    offsets: np.ndarray  # (k,) n . q + required (unshifted coordinates)
    skipped: int


def _basis_row(
    qp: HybridQP, seg: int, s: float, k: int, axis: int
) -> tuple[list[int], list[float]]:
    """Column indices and values of ``d^k p_axis / dt^k`` at ``(seg, s)`` (stacked variable)."""
    n1 = qp.n_coeffs
    T = qp.times[seg]
    cols, vals = [], []
    for j in range(k, n1):
        cols.append(qp.var_index(seg, j, axis))
        vals.append(falling_factorial(j, k) * s ** (j - k) / T**k)
    return cols, vals


def build_corridor(
    qp: HybridQP,
    cps: ControlPoints,
    path: Polyline,
    env: Environment,
    reference: PiecewisePolynomial | None,
    params: CorridorParams,
    max_speed_mps: float,
    max_accel_mps2: float,
) -> Corridor:
    """Build the corridor (and optional dynamic-bound) rows for the stacked 3-axis QP.

    Parameters
    ----------
    qp : HybridQP
        The position QP (3 axes).
    cps : ControlPoints
        Its control points (arc lengths map samples to the path).
    path : Polyline
        The planned path.
    env : Environment
    reference : PiecewisePolynomial or None
        Unconstrained solution; its samples widen the set of nearby cylinders.
    params : CorridorParams
    max_speed_mps, max_accel_mps2 : float
        Euclidean limits; the per-axis boxes are these over sqrt(3).
    """
    required = env.uav_radius_m + params.margin_m
    chords = cps.chord_lengths()
    segs, ss = [], []
    for i, d in enumerate(chords):
        n = max(params.min_samples, math.ceil(d / params.sample_spacing_m))
        segs.append(np.full(n, i))
        ss.append(np.arange(1, n + 1) / (n + 1))
    seg = np.concatenate(segs)
    s = np.concatenate(ss)
    sigma = cps.s[seg] + s * (cps.s[seg + 1] - cps.s[seg])
    refs = np.array([path.point_at(v) for v in sigma])
    cyl = env.cylinders
    rows_c: list[int] = []
    rows_v: list[float] = []
    cols_all: list[int] = []
    lower: list[float] = []
    upper: list[float] = []
    kinds: list[str] = []
    out_seg, out_s, normals, offs = [], [], [], []
    skipped = 0
    r = 0
    if len(cyl):
        dist_r = cyl.distances(refs)
        near = dist_r < params.near_m
        if reference is not None:
            t = reference.breaks[seg] + s * reference.T[seg]
            q_pts = reference.sample(t, 0)[:, 0, :]
            near |= cyl.distances(q_pts) < params.near_m
        for k, c in zip(*np.nonzero(near), strict=True):
            if dist_r[k, c] < required:
                skipped += 1
                continue
            q = cyl.nearest_points(refs[k : k + 1], np.array([c]))[0]
            nvec = refs[k] - q
            nvec = nvec / np.linalg.norm(nvec)
            for axis in range(3):
                if nvec[axis] == 0.0:
                    continue
                cols, vals = _basis_row(qp, int(seg[k]), float(s[k]), 0, axis)
                cols_all += cols
                rows_v += [nvec[axis] * v for v in vals]
                rows_c += [r] * len(cols)
            lower.append(float(nvec @ (q - qp.offset)) + required)
            upper.append(math.inf)
            kinds.append("corridor")
            out_seg.append(int(seg[k]))
            out_s.append(float(s[k]))
            normals.append(nvec)
            offs.append(float(nvec @ q) + required)
            r += 1
    if params.bound_dynamics:
        vb = max_speed_mps / math.sqrt(3.0)
        ab = max_accel_mps2 / math.sqrt(3.0)
        starts = np.arange(qp.n_segments)
        dseg = np.concatenate([seg, starts])
        ds = np.concatenate([s, np.zeros(qp.n_segments)])
        for k_order, bound, kind in ((1, vb, "speed"), (2, ab, "accel")):
            if not math.isfinite(bound):
                continue
            for i, sv in zip(dseg, ds, strict=True):
                for axis in range(3):
                    cols, vals = _basis_row(qp, int(i), float(sv), k_order, axis)
                    cols_all += cols
                    rows_v += vals
                    rows_c += [r] * len(cols)
                    lower.append(-bound)
                    upper.append(bound)
                    kinds.append(kind)
                    r += 1
    G = sp.csr_matrix((rows_v, (rows_c, cols_all)), shape=(r, 3 * qp.n_vars))
    ineq = LinearInequalities(G, np.array(lower), np.array(upper), tuple(kinds))
    return Corridor(
        ineq,
        np.array(out_seg, dtype=int),
        np.array(out_s),
        np.array(normals).reshape(-1, 3),
        np.array(offs),
        skipped,
    )
