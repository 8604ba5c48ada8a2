"""Randomized Gradient Descent (RGD) of P-RRT* (Qureshi & Ayaz 2016; ``docs/planners.md``).

A sample ``z`` is moved toward an attractor in steps of ``lambda``::

    repeat up to k times:
        if |z - attractor| <= stop_radius: stop                      ("goal")
        d = clearance(z)   # distance to the nearest inflated obstacle surface
        if d <= d_obs: stop                                          ("obstacle")
        z <- z + lambda * F / |F|

``F`` is the unit attractive force toward the attractor plus, when ``k_rep > 0`` and
``d < d0``, the repulsive term ``k_rep (1/d - 1/d0) / d^2`` along the gradient of the
clearance (estimated by central differences, since OMPL's ``clearance`` is a scalar).

Decisions where the sources are silent:

- A step is never longer than the distance to the attractor (no overshoot).
- A step that could reach an obstacle (``lambda >= d``, possible only if
  ``d_obs < lambda``) is not taken ("unsafe"): clearance is 1-Lipschitz, so a step
  shorter than ``d`` cannot enter an inflated obstacle, and RGD never moves a valid
  sample into collision.
- A step leaving the bounds is not taken ("bounds"); with no repulsion it cannot happen
  (a step toward an attractor inside a convex box stays inside).

Without repulsion the direction is constant (straight toward the attractor), so the
walk is evaluated in jumps: clearance is 1-Lipschitz, so after a clearance ``d`` the next
``m`` steps with ``d - m lambda > d_obs`` cannot trigger the obstacle stop and are taken
at once. Final point, step count and stop reason equal the step-by-step walk's (up to
floating-point rounding of the sum of equal steps); only the clearance calls are saved.

The clearance may be ``inf`` (a world without obstacles) or any large finite value: the
jump is then bounded by the steps left and the distance to the attractor before it is
rounded to an integer, so it never overflows. A ``nan`` clearance stops RGD as an
obstacle would (nothing is known about the surroundings).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

__all__ = ["STOP_REASONS", "rgd", "rgd_line"]

#: Why RGD stopped.
STOP_REASONS = ("goal", "obstacle", "max_steps", "unsafe", "bounds")

#: Margin (in steps) of the jump rule against floating-point rounding of the clearance.
_JUMP_EPS = 1e-9
#: A step must be this much shorter than the clearance (m): rounding never decides a contact.
_UNSAFE_MARGIN_M = 1e-9
#: Central-difference step (m) for the clearance gradient used by the repulsive term.
_GRAD_H = 1e-4


def rgd(
    z: Sequence[float],
    attractor: Sequence[float],
    clearance: Callable[[Sequence[float]], float],
    *,
    step: float,
    max_steps: int,
    d_obs: float,
    stop_radius: float,
    k_rep: float = 0.0,
    d0: float = 0.0,
    low: Sequence[float] | None = None,
    high: Sequence[float] | None = None,
) -> tuple[list[float], int, str]:
    """Move ``z`` by RGD; return ``(z, steps taken, stop reason)``.

    Parameters
    ----------
    z, attractor : sequence of float, length dim
    clearance : callable
        ``clearance(p) -> float``: distance to the nearest inflated obstacle, metres
        (negative inside one).
    step : float
        lambda, metres.
    max_steps : int
        k.
    d_obs : float
        Stop when the clearance is at most this, metres.
    stop_radius : float
        Stop when within this distance of the attractor, metres.
    k_rep, d0 : float
        Repulsion gain (m^3) and influence distance (m); ``k_rep = 0`` disables it.
    low, high : sequence of float, optional
        Bounds; a step leaving them stops RGD.
    """
    z = [float(v) for v in z]
    a = [float(v) for v in attractor]
    if k_rep <= 0.0:
        return rgd_line(z, a, clearance, step, max_steps, d_obs, stop_radius)
    return _rgd_steps(z, a, clearance, step, max_steps, d_obs, stop_radius, k_rep, d0, low, high)


def _rgd_steps(
    z: list[float],
    a: list[float],
    clearance: Callable[[Sequence[float]], float],
    step: float,
    max_steps: int,
    d_obs: float,
    stop_radius: float,
    k_rep: float,
    d0: float,
    low: Sequence[float] | None,
    high: Sequence[float] | None,
) -> tuple[list[float], int, str]:
    """RGD step by step (the definition; used with repulsion, and as the tests' reference)."""
    dim = len(z)
    steps = 0
    reason = "max_steps"
    for _ in range(max_steps):
        diff = [ai - zi for ai, zi in zip(a, z, strict=True)]
        dist = math.sqrt(sum(v * v for v in diff))
        if dist <= stop_radius:
            reason = "goal"
            break
        d = clearance(z)
        if not d > d_obs:  # also stops on nan
            reason = "obstacle"
            break
        length = step if step < dist else dist
        if length >= d - _UNSAFE_MARGIN_M:
            reason = "unsafe"
            break
        force = [v / dist for v in diff]
        if k_rep > 0.0 and d < d0:
            grad = []
            for i in range(dim):
                zp = list(z)
                zm = list(z)
                zp[i] += _GRAD_H
                zm[i] -= _GRAD_H
                grad.append((clearance(zp) - clearance(zm)) / (2.0 * _GRAD_H))
            mag = k_rep * (1.0 / d - 1.0 / d0) / (d * d)
            force = [f + mag * g for f, g in zip(force, grad, strict=True)]
        norm = math.sqrt(sum(f * f for f in force))
        if norm == 0.0:
            break
        nz = [zi + length * f / norm for zi, f in zip(z, force, strict=True)]
        if low is not None and high is not None:
            if any(v < lo or v > hi for v, lo, hi in zip(nz, low, high, strict=True)):
                reason = "bounds"
                break
        z = nz
        steps += 1
    return z, steps, reason


def rgd_line(
    z: list[float],
    a: Sequence[float],
    clearance: Callable[[Sequence[float]], float],
    step: float,
    max_steps: int,
    d_obs: float,
    stop_radius: float,
) -> tuple[list[float], int, str]:
    """RGD without repulsion: the walk along the line to ``a`` in jumps (module docstring)."""
    if len(z) == 3:  # the hot case, in scalars
        z0, z1, z2 = z
        u0 = a[0] - z0
        u1 = a[1] - z1
        u2 = a[2] - z2
        dist0 = math.sqrt(u0 * u0 + u1 * u1 + u2 * u2)
        if dist0 > 0.0:
            u0 /= dist0
            u1 /= dist0
            u2 /= dist0

        def at(t: float) -> list[float]:
            return list(a) if t >= dist0 else [z0 + t * u0, z1 + t * u1, z2 + t * u2]

    else:
        diff = [ai - zi for ai, zi in zip(a, z, strict=True)]
        dist0 = math.sqrt(sum(v * v for v in diff))
        u = [v / dist0 for v in diff] if dist0 > 0.0 else diff

        def at(t: float) -> list[float]:
            return list(a) if t >= dist0 else [zi + t * ui for zi, ui in zip(z, u, strict=True)]

    if dist0 <= stop_radius:
        return z, 0, "goal"
    thr = d_obs if d_obs > step else step
    ceil = math.ceil
    s = 0  # steps taken
    while s < max_steps:
        dist = dist0 - s * step
        p = at(s * step)
        if dist <= stop_radius:
            return p, s, "goal"
        d = clearance(p)
        if not d > d_obs:  # also stops on nan
            return p, s, "obstacle"
        if (step if step < dist else dist) >= d - _UNSAFE_MARGIN_M:
            return p, s, "unsafe"
        # the next m - 1 intermediate states can trigger no rule (_JUMP_EPS: rounding margin);
        # m is capped in floating point first: d may be inf or so large that m overflows
        left = max_steps - s
        to_goal = (dist - stop_radius) / step
        cap = left if to_goal >= left else ceil(to_goal)
        jump = (d - thr) / step - _JUMP_EPS
        m = cap if jump >= cap else ceil(jump)
        s += m if m > 1 else 1
    return at(s * step), s, "max_steps"
