"""Prescribed-time scaling functions μ1, χ1, κ = (μ1 χ1)^(h+2) and their exact derivatives.

Paper §3.3 (eqs. 23-24, symbols restored), with s = t - t0::

    μ1(s) = T / (T - s)                          0 <= s < T
          = C                                     s >= T
    χ1(s) = 1 - tan(π/4 · (s - t1) / (T - t1))   t1 <= s < T
          = 1                                     otherwise
    κ(s)  = (μ1 χ1)^(h+2)

Reading of the lost symbol: "χ1 = 1 tan(...)" is 1 - tan(...). It is the only reading that is
continuous at s = t1 and keeps μ1 χ1 growing; then p = μ1 χ1 is bounded on [t1, T):

    1 - tan(π/4 - y) = 2 tan y / (1 + tan y),   y = a (T - s),  a = π / (4 (T - t1)),

so p = 2 a T · g(y) / (1 + tan y) with g(y) = tan(y) / y, and p → C* = π T / (2 (T - t1)) as
s → T⁻ (Remark 1: the tangent segment "restricts the excessive growth of the scaling
function"). The paper leaves C free; we take C = C* so κ is continuous at T (ours). For the
paper's T = 5 s, t1 = 0.5 s, h = 2: C* = 1.7453, κ ∈ [1, 9.279], ∫₀ᵀ κ ds = 16.84.

Derivatives are exact (no finite differences): on [0, t1) κ = T^n (T - s)^(-n), n = h + 2, in
closed form; on [t1, T) Taylor-mode (jet) arithmetic on the formula above, with g's jet from its
power series for small y (where tan(y)/y would cancel) and from tan's derivative recursion
otherwise. κ is continuous everywhere; κ̇ jumps at t1 (the paper's piecewise design) and at T.
Before t0 the scaling is inactive (κ = 1, derivatives 0).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

__all__ = ["PrescribedTimeScale", "gain_schedule"]

#: Below this y the power series of tan(y)/y is used (13 even terms: error < 1e-17).
_SERIES_Y = 0.3
_SERIES_TERMS = 13


def _tan_taylor(n_terms: int) -> list[float]:
    """Taylor coefficients a_k of tan from tan' = 1 + tan²."""
    a = [0.0] * (n_terms + 1)
    for k in range(n_terms):
        conv = sum(a[i] * a[k - i] for i in range(k + 1))
        a[k + 1] = ((1.0 if k == 0 else 0.0) + conv) / (k + 1)
    return a


# g(y) = tan(y)/y = Σ_k G[k] y^k, then the coefficient lists of its derivatives 0..4
_G = _tan_taylor(2 * _SERIES_TERMS + 1)[1:]
_G_DERIVS: list[list[float]] = []
_cur = list(_G)
for _ in range(5):
    _G_DERIVS.append(_cur)
    _cur = [k * c for k, c in enumerate(_cur)][1:]
del _cur


def _horner(coefs: list[float], y: float) -> float:
    v = 0.0
    for c in reversed(coefs):
        v = v * y + c
    return v


def _mul(f: list[float], g: list[float]) -> list[float]:
    """Leibniz rule: derivatives of f·g from derivatives of f and g (same length)."""
    n = len(f)
    if n == 5:  # the hot case, written out
        f0, f1, f2, f3, f4 = f
        g0, g1, g2, g3, g4 = g
        return [
            f0 * g0,
            f0 * g1 + f1 * g0,
            f0 * g2 + 2.0 * f1 * g1 + f2 * g0,
            f0 * g3 + 3.0 * (f1 * g2 + f2 * g1) + f3 * g0,
            f0 * g4 + 4.0 * (f1 * g3 + f3 * g1) + 6.0 * f2 * g2 + f4 * g0,
        ]
    out = []
    for k in range(n):
        acc = 0.0
        binom = 1
        for j in range(k + 1):
            acc += binom * f[j] * g[k - j]
            binom = binom * (k - j) // (j + 1)
        out.append(acc)
    return out


def _recip(f: list[float]) -> list[float]:
    """Derivatives of 1/f (f[0] != 0) from f·r = 1."""
    r = [1.0 / f[0]]
    for k in range(1, len(f)):
        acc = 0.0
        binom = 1
        for j in range(1, k + 1):
            binom = binom * (k - j + 1) // j
            acc += binom * f[j] * r[k - j]
        r.append(-acc / f[0])
    return r


def _ipow(f: list[float], n: int) -> list[float]:
    """Derivatives of f**n (n >= 1) by binary powering."""
    out: list[float] | None = None
    base = f
    while n:
        if n & 1:
            out = base if out is None else _mul(out, base)
        n >>= 1
        if n:
            base = _mul(base, base)
    if out is None:  # n was 0
        raise ValueError("n: must be an integer >= 1")
    return out


@dataclass(frozen=True)
class PrescribedTimeScale:
    """κ(t) = (μ1 χ1)^(h+2) of paper §3.3 with its derivatives.

    Parameters
    ----------
    T_s : float
        Prescribed settling time T, s (paper §4: 5).
    h : int
        Positive integer exponent (paper §4: 2).
    t1_s : float
        Start of the tangent segment, 0 < t1 < T, s (paper §4: 0.5).
    t0_s : float
        Start of the prescribed-time interval, s (ours: 0, the start of tracking).
    C : float or None
        μ1 after t0 + T. None (default): C* = πT / (2(T - t1)), which makes κ continuous.
    """

    T_s: float = 5.0
    h: int = 2
    t1_s: float = 0.5
    t0_s: float = 0.0
    C: float | None = None

    def __post_init__(self) -> None:
        if not (self.T_s > 0 and math.isfinite(self.T_s)):
            raise ValueError(f"T_s must be positive, got {self.T_s}")
        if not (isinstance(self.h, int) and self.h >= 1):
            raise ValueError(f"h must be a positive integer (Lemma 1), got {self.h}")
        if not 0 < self.t1_s < self.T_s:
            raise ValueError(f"t1_s must satisfy 0 < t1 < T, got {self.t1_s}")
        if not math.isfinite(self.t0_s):
            raise ValueError(f"t0_s must be finite, got {self.t0_s}")
        if self.C is not None and not self.C > 0:
            raise ValueError(f"C must be positive, got {self.C}")

    @property
    def C_effective(self) -> float:
        """μ1 after T (the continuity value C* unless C was given)."""
        if self.C is not None:
            return float(self.C)
        return math.pi * self.T_s / (2.0 * (self.T_s - self.t1_s))

    @property
    def kappa_max(self) -> float:
        """κ after t0 + T."""
        return self.C_effective ** (self.h + 2)

    def p(self, t: float, order: int = 4) -> list[float]:
        """μ1 χ1 and its time derivatives 0..order at time t (s)."""
        s = t - self.t0_s
        T, t1 = self.T_s, self.t1_s
        if s < 0.0:
            return [1.0] + [0.0] * order
        if s >= T:
            return [self.C_effective] + [0.0] * order
        if s < t1:
            w = 1.0 / (T - s)
            out, fact = [], 1.0
            for k in range(order + 1):
                out.append(fact * T * w ** (k + 1))
                fact *= k + 1
            return out
        a = math.pi / (4.0 * (T - t1))
        y = a * (T - s)
        tn = math.tan(y)
        d1 = 1.0 + tn * tn
        d2 = 2.0 * tn * d1
        d3 = 2.0 * (d1 * d1 + tn * d2)
        d4 = 2.0 * (3.0 * d1 * d2 + tn * d3)
        tan_jet = [tn, d1, d2, d3, d4][: order + 1]
        if y < _SERIES_Y:
            g = [_horner(_G_DERIVS[k], y) for k in range(order + 1)]
        else:
            ry, r, fact = 1.0 / y, [], 1.0
            for k in range(order + 1):
                r.append((-1.0) ** k * fact * ry ** (k + 1))
                fact *= k + 1
            g = _mul(tan_jet, r)
        den = [1.0 + tan_jet[0], *tan_jet[1:]]
        py = _mul(g, _recip(den))
        scale = 2.0 * a * T
        return [scale * py[k] * (-a) ** k for k in range(order + 1)]  # dy/ds = -a

    def kappa(self, t: float, order: int = 4) -> list[float]:
        """κ and its time derivatives 0..order at time t (s)."""
        n = self.h + 2
        s = t - self.t0_s
        if 0.0 <= s < self.t1_s:  # closed form κ = T^n (T - s)^-n
            T = self.T_s
            base = T / (T - s)
            out, c = [], base**n
            for k in range(order + 1):
                out.append(c)
                c *= (n + k) / (T - s)
            return out
        return _ipow(self.p(t, order), n)


def gain_schedule(kappa: list[float], rho: float, rho_p: float) -> tuple[list[float], list[float]]:
    """Time-varying PD gains of the prescribed-time law and their derivatives 0..2.

    With ω = κ e, z = ω̇ + ρ_p ω and ε1, ε2 of paper eq. (25), the law's commanded error
    acceleration is ë = a(t) e + b(t) ė with

        a = -(ρ κ̇ + ρ ρ_p κ + ρ_p κ̇/κ + κ̈/κ),   b = -(ρ κ + ρ_p + 2 κ̇/κ).

    Parameters
    ----------
    kappa : list of float
        κ and its derivatives 0..4 (at least 0..2 when only a, b are needed).
    rho, rho_p : float
        ρ1 and ρ1p (position) or ρ2 and ρ2a (attitude).

    Returns
    -------
    a, b : lists of float
        Values and derivatives, as many as ``kappa`` allows (len(kappa) - 2).
    """
    m = len(kappa) - 2
    if m == 3:  # the hot case, written out
        k0, k1, k2, k3, k4 = kappa
        r0 = 1.0 / k0
        r1 = -k1 * r0 * r0
        r2 = (2.0 * k1 * k1 - k0 * k2) * r0 * r0 * r0
        q: Sequence[float] = (k1 * r0, k2 * r0 + k1 * r1, k3 * r0 + 2.0 * k2 * r1 + k1 * r2)
        w: Sequence[float] = (k2 * r0, k3 * r0 + k2 * r1, k4 * r0 + 2.0 * k3 * r1 + k2 * r2)
        rr = rho * rho_p
        a = [-(rho * kappa[1 + j] + rr * kappa[j] + rho_p * q[j] + w[j]) for j in range(3)]
        b = [-(rho * k0 + rho_p + 2.0 * q[0]), -(rho * k1 + 2.0 * q[1]), -(rho * k2 + 2.0 * q[2])]
        return a, b
    r = _recip(kappa[:m])
    q = _mul(kappa[1 : m + 1], r)  # κ̇/κ
    w = _mul(kappa[2 : m + 2], r)  # κ̈/κ
    a = [-(rho * kappa[1 + j] + rho * rho_p * kappa[j] + rho_p * q[j] + w[j]) for j in range(m)]
    b = [-(rho * kappa[j] + 2.0 * q[j]) for j in range(m)]
    b[0] -= rho_p
    return a, b
