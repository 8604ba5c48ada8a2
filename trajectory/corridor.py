"""Corridor and dynamic-limit inequalities, solved by lazy row generation (``--constraints``).

The paper keeps the trajectory clear of obstacles only through the planner's safety margin
and inserted points; the corridor guarantees clearance at sample points by construction.

**The rows (the full, "dense" formulation).** Every segment ``i`` gets ``n_i`` interior
sample times ``s_k = k / (n_i + 1)`` (``n_i = max(min_samples, ceil(d_i / sample_spacing_m))``)
plus its start ``s = 0``, and the last segment its end. An interior sample has a
*reference point* ``r``: the point of the planned path at the arc length interpolated
between the segment's control points (the planned path is collision-free with the
planner's inflation, so ``r`` has room to spare). For every cylinder ``C`` within
``near_m`` of ``r`` or of the unconstrained trajectory's sample, with ``q`` the point of
``C`` nearest to ``r`` and ``n = (r - q) / |r - q|``, the half-space

    n . (p(s_k) - q) >= uav_radius + margin

holds for ``r`` itself, and every point in it is at least ``uav_radius + margin`` from
``C`` (``C`` is convex and lies in ``n . (x - q) <= 0``). So each row is satisfiable
around the reference while every sample keeps its distance, whatever the time-to-path
mapping. Cylinders closer to ``r`` than the requirement (a path that is not
collision-free) get no row at that sample; they are counted in ``skipped``. At a joint the
trajectory passes through the control point itself, so there the reference is the control
point and the requirement the UAV radius alone: these rows are constant in the unknowns,
never bind a feasible problem, and make a control point inside an obstacle an infeasible
QP (the solver's certificate) rather than a trajectory that cannot exist.

Speed and acceleration bounds are per-axis boxes ``|v_d| <= v_max / sqrt(3)`` at the
interior samples and at segment starts, so the Euclidean limit of ``VehicleLimits``
holds at those points (a box is linear; the norm is checked exactly afterwards).

**Lazy row generation (how it is solved).** The dense formulation has thousands of rows
(23,871 for 120 segments on the benchmark) of which a few percent are ever active.
:func:`solve_corridor` starts from the unconstrained (equality-only, direct KKT) optimum,
keeps every row it violates or nearly meets (slack below ``keep_band_m`` for half-planes,
below ``keep_band_rel`` of the bound for speed and acceleration), solves the QP with the
kept rows only, evaluates *all* rows at the answer (one sparse product), keeps the new
violated or nearly-met ones, and solves again, until no row is violated. The kept rows are
a subset of the dense ones, so:

- the final answer satisfies every row and is optimal over the kept ones, hence optimal for
  the dense problem (the tests compare it with an independent dense solve);
- a kept subset that is infeasible proves the dense problem infeasible: the status is
  ``INFEASIBLE`` (with the backend's certificate), found in the round it appears.

Then the whole trajectory is checked exactly by validation (certified clearance by branch
and bound, exact speed and acceleration maxima by root finding, :mod:`.validation`). A
segment that dips below the UAV radius between samples, or exceeds the speed or
acceleration limit between them, gets twice as many samples (:func:`refine_samples`; new
rows, again generated lazily) and the pipeline solves again (:mod:`.generate`).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from .constants import INEQUALITY_VIOLATION_TOL
from .interpolation import ControlPoints, Polyline
from .obstacles import Environment
from .polynomial import PiecewisePolynomial, falling_factorial
from .qp import HybridQP, LinearInequalities, QPBackend, QPResult, QPStatus

__all__ = [
    "KINDS",
    "Corridor",
    "CorridorParams",
    "CorridorSolve",
    "build_corridor",
    "flatten_samples",
    "interior_samples",
    "projected_references",
    "reference_points",
    "refine_samples",
    "solve_corridor",
]

#: The values of ``Corridor.inequalities.kinds``, in the order rows are stacked:
#: half-planes at interior samples, at the control points, then the speed and
#: acceleration boxes.
KINDS = ("corridor", "control-point", "speed", "accel")


@dataclass(frozen=True)
class CorridorParams:
    """Corridor construction and lazy-solve parameters (our choices; the paper has none).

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
    keep_band_m : float
        A half-plane whose slack is below this is kept (violated or nearly active), m.
        Measured on the benchmark: 5 cm keeps the rows the next solve would otherwise
        violate, so most instances converge in two or three rounds.
    keep_band_rel : float
        The same for speed and acceleration rows, as a fraction of their bound.
    max_rounds : int
        Bound on the solves of one lazy generation (each adds at least one row); reaching
        it is a ``FAILED`` solve, never a silent answer.
    """

    sample_spacing_m: float = 0.5
    min_samples: int = 3
    near_m: float = 4.0
    margin_m: float = 0.05
    bound_dynamics: bool = True
    keep_band_m: float = 0.05
    keep_band_rel: float = 0.05
    max_rounds: int = 30

    def __post_init__(self) -> None:
        if not (self.sample_spacing_m > 0 and math.isfinite(self.sample_spacing_m)):
            raise ValueError(f"sample_spacing_m: must be > 0, got {self.sample_spacing_m!r}")
        if not (isinstance(self.min_samples, int) and self.min_samples >= 1):
            raise ValueError(f"min_samples: must be an integer >= 1, got {self.min_samples!r}")
        if not (self.near_m > 0 and self.margin_m >= 0):
            raise ValueError("near_m must be > 0 and margin_m >= 0")
        if not (self.keep_band_m >= 0 and self.keep_band_rel >= 0):
            raise ValueError("keep_band_m and keep_band_rel: must be >= 0")
        if not (isinstance(self.max_rounds, int) and self.max_rounds >= 1):
            raise ValueError(f"max_rounds: must be an integer >= 1, got {self.max_rounds!r}")


@dataclass
class Corridor:
    """The dense formulation's rows and what went into them.

    Attributes
    ----------
    inequalities : LinearInequalities
        Every row (corridor half-planes first, then speed, then acceleration).
    band : ndarray, shape (k,)
        Per row: a slack below this keeps the row (``keep_band_m`` or a fraction of the
        bound).
    sample_segments, sample_s : ndarray, shape (c,)
        Segment and normalised time of each corridor row (the first ``c`` rows).
    normals : ndarray, shape (c, 3)
    offsets : ndarray, shape (c,)
        ``n . q + required`` in unshifted coordinates: the row reads ``n . p >= offset``.
    skipped : int
        (sample, cylinder) pairs without a row: the reference itself is too close.
    samples : dict
        ``{segment: sorted interior sample times}`` (for refinement).
    """

    inequalities: LinearInequalities
    band: np.ndarray
    sample_segments: np.ndarray
    sample_s: np.ndarray
    normals: np.ndarray
    offsets: np.ndarray
    skipped: int
    samples: dict[int, np.ndarray] = field(default_factory=dict)

    @property
    def n_rows(self) -> int:
        return self.inequalities.n_rows


@dataclass
class CorridorSolve:
    """What :func:`solve_corridor` returns.

    Attributes
    ----------
    result : QPResult
        The final position QP (``X``: one column per axis), its status and the summed
        backend time; ``details`` repeats the counters below.
    corridor : Corridor
        The dense rows.
    kept : ndarray of bool, shape (k,)
        Rows in the last QP solved.
    rounds : int
        Backend solves.
    """

    result: QPResult
    corridor: Corridor
    kept: np.ndarray
    rounds: int


def interior_samples(cps: ControlPoints, params: CorridorParams) -> dict[int, np.ndarray]:
    """``{segment: normalised interior sample times}`` of the corridor (module docstring)."""
    out = {}
    for i, d in enumerate(cps.chord_lengths()):
        n = max(params.min_samples, math.ceil(d / params.sample_spacing_m))
        out[i] = np.arange(1, n + 1) / (n + 1)
    return out


def flatten_samples(samples: dict[int, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """Segment index and normalised time of every sample, in segment order."""
    segs = [np.full(len(v), i, dtype=int) for i, v in samples.items()]
    if not segs:
        return np.zeros(0, dtype=int), np.zeros(0)
    return np.concatenate(segs), np.concatenate(list(samples.values()))


def _basis(qp: HybridQP, seg: np.ndarray, s: np.ndarray, k: int) -> np.ndarray:
    """``d^k/dt^k`` of each coefficient at ``(seg, s)``, shape ``(len(s), n+1)``."""
    j = np.arange(qp.n_coeffs)
    ff = np.array([falling_factorial(int(v), k) for v in j])  # 0 for j < k
    return ff * s[:, None] ** np.maximum(j - k, 0) / qp.times[seg][:, None] ** k


def _rows(
    qp: HybridQP, seg: np.ndarray, values: np.ndarray, weights: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """COO entries of rows ``sum_d weights[r, d] * values[r] . a(seg[r], :, d)``."""
    R, n1 = values.shape
    d = weights.shape[1]
    cols = (
        np.arange(d)[None, :, None] * qp.n_vars
        + seg[:, None, None] * n1
        + np.arange(n1)[None, None, :]
    )
    vals = weights[:, :, None] * values[:, None, :]
    rows = np.broadcast_to(np.arange(R)[:, None, None], vals.shape)
    keep = vals != 0.0
    return rows[keep], cols[keep], vals[keep]


def reference_points(
    cps: ControlPoints, path: Polyline, seg: np.ndarray, s: np.ndarray
) -> np.ndarray:
    """Planned-path points of samples ``(seg, s)``: arc length interpolated between the
    segment's control points, shape ``(len(s), 3)``."""
    sigma = cps.s[seg] + s * (cps.s[seg + 1] - cps.s[seg])
    sigma = np.clip(sigma, 0.0, path.length_m)
    return np.column_stack([np.interp(sigma, path.s, path.points[:, d]) for d in range(3)])


def projected_references(
    cps: ControlPoints, path: Polyline, seg: np.ndarray, q: np.ndarray
) -> np.ndarray:
    """References where the unconstrained trajectory is: its samples projected on the path.

    ``q``: the trajectory at the samples ``seg`` (their segments), shape ``(k, 3)``. Each is
    projected onto the part of the planned path
    between the segment's control points (one path segment more on each side), so the
    reference follows the trajectory's own progress (module docstring). Shape
    ``(len(s), 3)``.
    """
    last_segment = len(path.points) - 2
    first = np.array([max(path.segment_of(v) - 1, 0) for v in cps.s[:-1]])
    last = np.array([min(path.segment_of(v) + 1, last_segment) for v in cps.s[1:]])
    width = int(np.max(last - first)) + 1
    # candidate path segments of every sample: its window, padded with the window's last
    idx = np.minimum(first[seg][:, None] + np.arange(width)[None, :], last[seg][:, None])
    a = path.points[idx]
    d = path.points[idx + 1] - a
    w = q[:, None, :] - a
    u = np.clip(np.sum(w * d, axis=2) / np.maximum(np.sum(d * d, axis=2), 1e-300), 0.0, 1.0)
    foot = a + u[:, :, None] * d
    best = np.argmin(np.sum((q[:, None, :] - foot) ** 2, axis=2), axis=1)
    return foot[np.arange(len(q)), best]


def _near_pairs(
    env: Environment, refs: np.ndarray, extra: np.ndarray | None, near_m: float, chunk: int = 128
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(sample, cylinder, distance from the reference) of every pair within ``near_m``.

    Samples come in path order, so a chunk of consecutive ones is spatially compact: only
    cylinders whose axis passes within ``near_m`` + radius of the chunk's horizontal
    bounding box are measured (a cylinder farther than that is farther than ``near_m``
    from every point in the box).
    """
    cyl = env.cylinders
    pts = refs if extra is None else np.concatenate([refs, extra], axis=1)
    ks, cs, ds = [], [], []
    for lo in range(0, len(refs), chunk):
        block = pts[lo : lo + chunk].reshape(-1, 3)
        box_lo, box_hi = block[:, :2].min(axis=0), block[:, :2].max(axis=0)
        gap = np.maximum(np.maximum(box_lo - cyl.data[:, :2], cyl.data[:, :2] - box_hi), 0.0)
        cand = np.flatnonzero(np.hypot(gap[:, 0], gap[:, 1]) - cyl.radius < near_m)
        if cand.size == 0:
            continue
        d = cyl.distances(refs[lo : lo + chunk], cand)
        near = d < near_m
        if extra is not None:
            near |= cyl.distances(extra[lo : lo + chunk], cand) < near_m
        k, c = np.nonzero(near)
        ks.append(k + lo)
        cs.append(cand[c])
        ds.append(d[k, c])
    if not ks:
        return np.zeros(0, dtype=int), np.zeros(0, dtype=int), np.zeros(0)
    return np.concatenate(ks), np.concatenate(cs), np.concatenate(ds)


def _empty_block() -> tuple[tuple[np.ndarray, np.ndarray, np.ndarray], dict[str, np.ndarray]]:
    meta = {"seg": np.zeros(0, int), "s": np.zeros(0), "normals": np.zeros((0, 3))}
    meta |= {"offsets": np.zeros(0), "lower": np.zeros(0)}
    return (np.zeros(0, int), np.zeros(0, int), np.zeros(0)), meta


def _half_planes(
    qp: HybridQP,
    seg: np.ndarray,
    s: np.ndarray,
    nvec: np.ndarray,
    q: np.ndarray,
    required: float,
) -> tuple[tuple[np.ndarray, np.ndarray, np.ndarray], dict[str, np.ndarray]]:
    """Rows ``n . (p(seg, s) - q) >= required`` (one per entry)."""
    coo = _rows(qp, seg, _basis(qp, seg, s, 0), nvec)
    offsets = np.einsum("kd,kd->k", nvec, q) + required
    meta = {"seg": seg, "s": s, "normals": nvec, "offsets": offsets}
    meta["lower"] = offsets - nvec @ qp.offset
    return coo, meta


def _corridor_block(
    qp: HybridQP,
    seg: np.ndarray,
    s: np.ndarray,
    refs: np.ndarray,
    required: float,
    env: Environment,
    extra: np.ndarray | None,
    near_m: float,
) -> tuple[tuple[np.ndarray, np.ndarray, np.ndarray], dict[str, np.ndarray], int]:
    """Half-plane rows for the interior samples ``(seg, s)`` with references ``refs``
    (``extra``: the unconstrained trajectory at the samples, widening the near set)."""
    if len(env.cylinders) == 0 or len(seg) == 0:
        return (*_empty_block(), 0)
    k, c, dist = _near_pairs(env, refs, extra, near_m)
    ok = dist >= required
    skipped = int(np.sum(~ok))
    k, c = k[ok], c[ok]
    q = env.cylinders.nearest_points(refs[k], c)
    nvec = refs[k] - q
    nvec /= np.linalg.norm(nvec, axis=1)[:, None]
    return (*_half_planes(qp, seg[k], s[k], nvec, q, required), skipped)


def _joint_block(
    qp: HybridQP, cps: ControlPoints, env: Environment, near_m: float
) -> tuple[tuple[np.ndarray, np.ndarray, np.ndarray], dict[str, np.ndarray]]:
    """Rows at the control points: the reference is the point itself, the need the radius.

    The trajectory passes through every control point, so each row reads
    ``dist(P, C) >= uav_radius`` in effect: satisfied with room to spare by a clear
    control point, violated (and the QP infeasible) by one that is not. A point inside a
    cylinder takes the outward horizontal direction from the axis as its normal.
    """
    m = qp.n_segments
    if len(env.cylinders) == 0:
        return _empty_block()
    pts = cps.points
    k, c, _ = _near_pairs(env, pts, None, near_m)
    q = env.cylinders.nearest_points(pts[k], c)
    nvec = pts[k] - q
    norm = np.linalg.norm(nvec, axis=1)
    inside = norm <= 0.0
    if np.any(inside):
        cyl = env.cylinders.data[c[inside]]
        radial = np.zeros((int(inside.sum()), 3))
        radial[:, :2] = pts[k[inside], :2] - cyl[:, :2]
        rn = np.linalg.norm(radial, axis=1)
        radial[rn == 0.0, 0], rn[rn == 0.0] = 1.0, 1.0  # on the axis: any direction
        radial /= rn[:, None]
        nvec[inside] = radial
        q[inside] = pts[k[inside]] + radial * (cyl[:, 2] - rn)[:, None]  # on the surface
        norm[inside] = 1.0
    nvec /= norm[:, None]
    seg = np.minimum(k, m - 1)  # the goal is the end of the last segment
    s = np.where(k == m, 1.0, 0.0)
    return _half_planes(qp, seg, s, nvec, q, env.uav_radius_m)


def _dynamic_block(
    qp: HybridQP, seg: np.ndarray, s: np.ndarray, vb: float, ab: float
) -> list[tuple[tuple[np.ndarray, np.ndarray, np.ndarray], float, str]]:
    out = []
    d, n1 = qp.dim, qp.n_coeffs
    for order, bound, kind in ((1, vb, "speed"), (2, ab, "accel")):
        if not math.isfinite(bound) or len(seg) == 0:
            continue
        values = _basis(qp, seg, s, order)[:, order:]  # the lower powers vanish
        j = np.arange(order, n1)
        # one row per (sample, axis), rows ordered by sample then axis
        shape = (len(seg), d, j.size)
        rows = np.broadcast_to(
            (d * np.arange(len(seg)))[:, None, None] + np.arange(d)[None, :, None], shape
        )
        cols = np.arange(d)[None, :, None] * qp.n_vars + seg[:, None, None] * n1 + j[None, None, :]
        vals = np.broadcast_to(values[:, None, :], shape)
        out.append(((rows.ravel(), cols.ravel(), vals.ravel()), bound, kind))
    return out


def _assemble(
    qp: HybridQP,
    blocks: list[tuple[tuple[np.ndarray, np.ndarray, np.ndarray], np.ndarray, np.ndarray, str]],
    params: CorridorParams,
) -> tuple[LinearInequalities, np.ndarray]:
    rows, cols, vals, lower, upper, kinds, band = [], [], [], [], [], [], []
    r0 = 0
    for (r, c, v), lo, hi, kind in blocks:
        rows.append(r + r0)
        cols.append(c)
        vals.append(v)
        lower.append(lo)
        upper.append(hi)
        kinds += [kind] * len(lo)
        if kind in ("corridor", "control-point"):
            band.append(np.full(len(lo), params.keep_band_m))
        else:
            band.append(params.keep_band_rel * (hi - lo) / 2.0)
        r0 += len(lo)
    # every block lists its entries row by row, columns ascending: CSR directly, no sort
    counts = np.bincount(np.concatenate(rows), minlength=r0)
    indptr = np.concatenate([[0], np.cumsum(counts)])
    G = sp.csr_matrix(
        (np.concatenate(vals), np.concatenate(cols), indptr), shape=(r0, qp.dim * qp.n_vars)
    )
    ineq = LinearInequalities(G, np.concatenate(lower), np.concatenate(upper), tuple(kinds))
    return ineq, np.concatenate(band)


def build_corridor(
    qp: HybridQP,
    cps: ControlPoints,
    path: Polyline,
    env: Environment,
    reference: PiecewisePolynomial | None,
    params: CorridorParams,
    max_speed_mps: float,
    max_accel_mps2: float,
    *,
    samples: dict[int, np.ndarray] | None = None,
) -> Corridor:
    """The dense corridor (and optional dynamic-bound) rows for the stacked 3-axis QP.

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
    samples : dict, optional
        ``{segment: interior sample times}``; default from ``sample_spacing_m`` and
        ``min_samples`` (:func:`interior_samples`).
    """
    if samples is None:
        samples = interior_samples(cps, params)
    seg, s = flatten_samples(samples)
    if reference is None:
        refs, q = reference_points(cps, path, seg, s), None
    else:
        q = reference.sample(reference.breaks[seg] + s * reference.T[seg], 0)[:, 0, :]
        refs = projected_references(cps, path, seg, q)
    coo, meta, skipped = _corridor_block(
        qp, seg, s, refs, env.uav_radius_m + params.margin_m, env, q, params.near_m
    )
    parts = [(coo, meta, "corridor"), (*_joint_block(qp, cps, env, params.near_m), "control-point")]
    blocks = []
    for coo_c, meta_c, kind in parts:
        n_c = len(meta_c["lower"])
        blocks.append((coo_c, meta_c["lower"], np.full(n_c, np.inf), kind))
    meta = {key: np.concatenate([part[1][key] for part in parts]) for key in meta}
    if params.bound_dynamics:
        dseg = np.concatenate([seg, np.arange(qp.n_segments)])
        ds = np.concatenate([s, np.zeros(qp.n_segments)])
        vb = max_speed_mps / math.sqrt(3.0)
        ab = max_accel_mps2 / math.sqrt(3.0)
        for coo_d, bound, kind in _dynamic_block(qp, dseg, ds, vb, ab):
            n_d = 3 * len(dseg)
            blocks.append((coo_d, np.full(n_d, -bound), np.full(n_d, bound), kind))
    ineq, band = _assemble(qp, blocks, params)
    return Corridor(
        ineq, band, meta["seg"], meta["s"], meta["normals"], meta["offsets"], skipped, samples
    )


def _blocked_control_point(
    corridor: Corridor, slack: np.ndarray, radius_m: float, backend: str
) -> QPResult | None:
    """``INFEASIBLE`` if a control point itself violates its row, else None.

    A control-point row is constant over the equality constraints (the trajectory passes
    through the point), so its slack at the unconstrained optimum is its slack everywhere:
    violated there, the QP is infeasible, whatever the solver (no solve needed).
    """
    kinds = np.asarray(corridor.inequalities.kinds)
    bad = np.flatnonzero((kinds == "control-point") & (slack < -INEQUALITY_VIOLATION_TOL))
    if bad.size == 0:
        return None
    r = int(bad[np.argmin(slack[bad])])  # half-plane rows come first: r indexes the metadata
    point = int(corridor.sample_segments[r] + (corridor.sample_s[r] == 1.0))
    msg = (
        f"control point {point} has clearance {slack[r] + radius_m:.3f} m to an obstacle "
        f"(needs {radius_m:g} m): no trajectory through it keeps the clearance"
    )
    return QPResult(None, QPStatus.INFEASIBLE, backend, 0.0, message=msg)


def refine_samples(
    samples: dict[int, np.ndarray], segments: Iterable[int]
) -> dict[int, np.ndarray]:
    """Twice the samples on ``segments``: the midpoints between consecutive ones are added.

    Used when the exact checks of validation find a segment that dips below the UAV radius,
    or exceeds the speed or acceleration limit, between its samples.
    """
    out = dict(samples)
    for i in segments:
        edges = np.concatenate([[0.0], np.sort(samples[int(i)]), [1.0]])
        out[int(i)] = np.union1d(samples[int(i)], 0.5 * (edges[:-1] + edges[1:]))
    return out


def solve_corridor(
    qp: HybridQP,
    cps: ControlPoints,
    path: Polyline,
    env: Environment,
    backend: QPBackend,
    x0: np.ndarray,
    params: CorridorParams,
    max_speed_mps: float,
    max_accel_mps2: float,
    *,
    samples: dict[int, np.ndarray] | None = None,
) -> CorridorSolve:
    """Solve the corridor QP by lazy row generation (module docstring).

    Parameters
    ----------
    qp : HybridQP
        The position QP (3 axes).
    cps, path, env, params, max_speed_mps, max_accel_mps2, samples
        As for :func:`build_corridor`.
    backend : QPBackend
        Solves the QP with the kept rows (``supports_inequalities``).
    x0 : ndarray, shape (N, 3)
        The unconstrained optimum (direct KKT solve of ``qp``).

    Returns
    -------
    CorridorSolve
        ``result.status`` is ``SOLVED`` (every row holds; optimal over the dense rows),
        ``INFEASIBLE`` (a kept subset is infeasible, hence the dense problem), or the
        backend's failure; ``result.details`` has ``candidate_rows``, ``kept_rows``,
        ``rounds`` and ``skipped_pairs``.
    """
    if not backend.supports_inequalities:
        raise ValueError(f"solver: {backend.name} cannot take corridor rows")
    reference = PiecewisePolynomial(qp.coefficients(x0), qp.times)
    corridor = build_corridor(
        qp,
        cps,
        path,
        env,
        reference,
        params,
        max_speed_mps,
        max_accel_mps2,
        samples=samples,
    )
    ineq = corridor.inequalities
    x = np.asarray(x0, dtype=float).T.ravel()
    kept = np.zeros(corridor.n_rows, dtype=bool)
    result = _blocked_control_point(corridor, ineq.slack(x), env.uav_radius_m, backend.name)
    rounds, total, iters = 0, 0.0, 0
    while result is None or result.status is QPStatus.SOLVED:
        slack = ineq.slack(x)
        violated = slack < -INEQUALITY_VIOLATION_TOL
        if not np.any(violated & ~kept):
            break  # every row holds: optimal over the kept rows, hence over all of them
        if rounds == params.max_rounds:
            msg = f"{int(np.sum(violated))} rows still violated after {rounds} solves"
            result = QPResult(None, QPStatus.FAILED, backend.name, total, message=msg)
            break
        kept = kept | (slack < corridor.band)
        result = backend.solve(qp, ineq.subset(kept), x.reshape(qp.dim, -1).T)
        rounds += 1
        total += result.solve_time_s
        iters += result.iterations
        if result.status is QPStatus.SOLVED and result.X is not None:
            x = result.X.T.ravel()
        elif result.status is QPStatus.SOLVED:
            result.status = QPStatus.FAILED
    X = x.reshape(qp.dim, -1).T.copy()
    if result is None:  # the unconstrained optimum already satisfies every row
        result = QPResult(X, QPStatus.SOLVED, backend.name, 0.0, qp.equality_residual(X))
    if result.status is QPStatus.SOLVED:
        result.inequality_violation = ineq.violation(x)
    result.solve_time_s = total
    result.iterations = iters
    details = {
        "candidate_rows": corridor.n_rows,
        "kept_rows": int(kept.sum()),
        "rounds": rounds,
        "skipped_pairs": corridor.skipped,
    }
    msg = f"lazy corridor: {details['kept_rows']} of {corridor.n_rows} rows kept, {rounds} solves"
    result.message = f"{result.message}; {msg}" if result.message else msg
    result.details = {**result.details, **details}
    return CorridorSolve(result, corridor, kept, rounds)
