"""Named numerical tolerances of the trajectory room, in one place (toppra's ``constants.py``).

Each constant says what it bounds and why it has its value. Import them; never write a
bare ``1e-9`` in this room.
"""

from __future__ import annotations

#: OSQP ``eps_abs`` and ``eps_rel``: tight (1e-9), so that an OSQP answer is as accurate
#: as the direct solve's. With the per-segment time normalisation the problem is well
#: scaled enough for this to converge on equality-only problems.
OSQP_EPS = 1e-9
#: OSQP primal/dual infeasibility tolerances (certificates), looser than OSQP_EPS on purpose:
#: a certificate is a direction, not a solution.
OSQP_EPS_INFEASIBLE = 1e-7
#: OSQP iteration cap. Measured: equality-only problems of 120 segments converge in well
#: under 1000 iterations; with corridor rows and speed/acceleration boxes even 3 segments
#: took ~58 000 and 60 segments do not converge to 1e-9 within 20 000. A capped solve is
#: reported FAILED, never used.
OSQP_MAX_ITER = 200_000
#: OSQP wall-time cap, s (same consequence as the iteration cap).
OSQP_TIME_LIMIT_S = 60.0

#: Clarabel iteration cap. Measured on the corridor benchmark (10-120 segments, feasible
#: and infeasible): 8-20 iterations; the cap only stops a pathological problem, which is
#: then reported FAILED.
CLARABEL_MAX_ITER = 200
#: Clarabel wall-time cap, s (same consequence).
CLARABEL_TIME_LIMIT_S = 60.0
#: Clarabel settings changed from its defaults (everything else, tolerances included, is
#: Clarabel's own). Iterative refinement of the linear solves is off: measured on the
#: corridor benchmark, it halves the solve time (60 segments: 9.3 -> 5.2 ms CPU per solve)
#: and changes no status, no iteration count and the hybrid cost by < 1e-9 relative; the
#: equality residual stays below 1e-10 and every answer is re-checked anyway.
CLARABEL_SETTINGS: dict[str, object] = {"iterative_refinement_enable": False}

#: Relative residual ``|A x - b|_inf / max(1, |b|_inf)`` above which a KKT or OSQP solution
#: is reported ``INACCURATE`` instead of ``SOLVED``: a trajectory that misses its control
#: points by more than this fraction of the coordinates' size is not the requested one.
EQUALITY_RESIDUAL_RTOL = 1e-7
#: Allowed violation of an inequality row (corridor half-plane in metres, speed bound in
#: m/s, acceleration bound in m/s^2) by an OSQP solution reported ``SOLVED``.
INEQUALITY_VIOLATION_TOL = 1e-6

#: Two points closer than this (metres) are the same point: used to drop duplicate
#: waypoints and to decide whether a control point lies on the planned path.
SAME_POINT_M = 1e-9

#: Guaranteed accuracy of the minimum-clearance computation (metres): "exact to 1 cm" with
#: a margin of ten; the branch-and-bound of :func:`uavbench.trajectory.validation.min_clearance`
#: stops when its certified lower bound is within this of the best value found.
CLEARANCE_TOL_M = 1e-3
#: Initial time step of the clearance search is chosen so that the trajectory moves at
#: most this far (metres) between two samples; the search then refines where needed.
CLEARANCE_SAMPLE_M = 0.25

#: Roots of a derivative polynomial are accepted as real when their imaginary part is below
#: this (in normalised segment time s in [0, 1]); endpoints are always candidates too, and
#: each candidate is polished by Newton steps, so a root rejected here can only be one
#: where the function is flat, which then is within float precision of a neighbouring
#: candidate's value.
ROOT_IMAG_TOL = 1e-7
#: Relative safety factor applied to exact maxima when they are used as bounds (arc length
#: of an interval from the maximum speed): covers float rounding in the root polishing.
BOUND_SAFETY = 1e-9

#: Relative tolerance on limits in validation (thrust, tilt, speed, ...): a trajectory
#: exactly at its limit is feasible; float noise above it must not flip the status.
LIMIT_RTOL = 1e-9

#: toppra's velocity/acceleration limits hold at its grid points; between them the
#: constant-acceleration parametrisation may exceed them slightly. Tests allow this
#: relative excess (measured below 1e-6 on our paths; toppra's own tests allow ~1e-4).
TOPPRA_LIMIT_RTOL = 1e-3
