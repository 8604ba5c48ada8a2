r"""Prescribed-time position and attitude control (paper §3.3, eqs. 21-30), derived in full.

The extracted paper lost most operators in its formulas. The law below is rebuilt from
Lemma 1 (Song, Wang, Holloway, Krstic, Automatica 2017) and the proof of Theorem 1; every
restored symbol is checked against a relation the paper does print.

Error systems (eqs. 21-22)
--------------------------
With x_p1 = X - X_d, x_p2 = Ẋ - Ẋ_d and x_a1 = Θ - Θ_d, x_a2 = Θ̇ - Θ̇_d::

    ẋ_p1 = x_p2,   ẋ_p2 = u/m + f_p,        f_p = -g z_I - Ẍ_d
    ẋ_a1 = x_a2,   ẋ_a2 = J⁻¹ τ + f_a,      f_a = -J⁻¹ C Θ̇ - Θ̈_d

(disturbances d_p/m and J⁻¹ d_a enter the second rows and are unknown to the controller).
Each is a vector of decoupled double integrators, the normal form of Lemma 1 with n = 2.

Time scaling
------------
κ = (μ1 χ1)^(h+2) (see :mod:`uavbench.control.timescale`); κ ≥ 1 and κ is known with its
derivatives in closed form.

Position law (eq. 25)
---------------------
The paper sets ω = κ x_p (it is κ x_p1: only this reproduces the printed ε's) and
z = ω̇ + ρ1p ω. Then, per axis, exactly::

    z = κ x_p2 + (κ̇ + ρ1p κ) x_p1
    ż = κ (ẋ_p2 + ε1 + ε2),   ε1 = (2 κ̇ x_p2 + κ̈ x_p1) / κ,
                              ε2 = ρ1p κ̇ x_p1 / κ + ρ1p x_p2,

which matches the paper's ε1, ε2 and its "V̇ = κ zᵀ(u/m + f_p + (ε1 + ε2))" for V = ½ zᵀz.
Choosing (eq. 25, signs restored)::

    u = m (g z_I + Ẍ_d - (ε1 + ε2) - ρ1 z)

gives ż = -ρ1 κ z, hence V̇ = -2 ρ1 κ V and z(t) = z(t0) exp(-ρ1 ∫_{t0}^t κ). The cascade
ω̇ = -ρ1p ω + z is a stable filter, and x_p1 = ω / κ. Theorem 1's own check: for χ1 ≡ 1,
κ̇/κ = (h+2) μ1 / T and z = κ [(h+2) μ1/T + ρ1p, 1] x_p, the paper's "z = μ A x_p".

Attitude law (eq. 30)
---------------------
The same construction on (22) with ρ2, ρ2a in place of ρ1, ρ1p::

    τ = J (J⁻¹ C Θ̇ + Θ̈_d - (ε1a + ε2a) - ρ2 z_a) = C Θ̇ + J (Θ̈_d - (ε1a + ε2a) - ρ2 z_a)

so that the attitude error obeys exactly the designed dynamics ż_a = -ρ2 κ z_a. The ψ error is
wrapped to (-π, π].

Both laws are a time-varying PD with model feedforward: the commanded error acceleration is
ë = a(t) e + b(t) ė with a = -(ρ κ̇ + ρ ρ_p κ + ρ_p κ̇/κ + κ̈/κ) and
b = -(ρ κ + ρ_p + 2 κ̇/κ) (:func:`~uavbench.control.timescale.gain_schedule`).

What "convergence within T" means here
--------------------------------------
Lemma 1 and Theorem 1 use the unbounded scaling μ = μ1^(h+2): ∫μ = T/(h+1)(μ1^(h+1) - 1)
→ ∞ as t → t0 + T, so ‖z‖ ≤ ζ^ρ1 ‖z(t0)‖ with ζ = exp(T/(h+1)(1 - μ1^(h+1))) → 0 and the
error reaches zero at t0 + T, with gains that blow up (Remark 1's "singularity-like issue").
The paper's remedy, the tangent segment χ1 ≤ 1, keeps κ bounded (κ ≤ C^(h+2) = 9.28 for the
paper's values), so the proof's step "κ ≥ μ" no longer holds and the exact statement is the
bound above: ‖z(t0 + T)‖ = ‖z(t0)‖ exp(-ρ1 ∫κ) = ‖z(t0)‖ · 4.9e-8 for the paper's values
(∫₀⁵ κ = 16.84), and x_p1 inherits it through the ρ1p-filter divided by κ. That is
prescribed-time convergence to a stated level instead of to zero; after t0 + T the law is a
constant-gain PD with poles -ρ1 C^(h+2) and -ρ1p. The tests verify numerically that the
position error drops below 1e-3 m by t0 + T from perturbed initial states.

Θ̇_d, Θ̈_d (decision)
--------------------
Θ_d = (φ_d, θ_d, ψ_d) comes from u and ψ_d through eqs. (19-20). Its derivatives are computed
analytically (no finite differences, no filter) by differentiating the position law along the
measured state::

    ë_p   = (F/m) R(Θ)e3 - g z_I - Ẍ_d + f_ext           (F = m‖u_a‖, Θ measured)
    u̇_a  = X_d⁽³⁾ + ȧ e + (a + ḃ) ė + b ë_p
    e_p⁽³⁾ = (d‖u_a‖/dt) R e3 + ‖u_a‖ (∂(R e3)/∂Θ) Θ̇ - X_d⁽³⁾
    ü_a  = X_d⁽⁴⁾ + ä e + (2ȧ + b̈) ė + (a + 2ḃ) ë_p + b e_p⁽³⁾

then through (19-20) by the chain rule (:func:`~uavbench.control.flatness.desired_roll_pitch`).
f_ext is the measured non-thrust specific force (``state[12:15]``, m/s²: what an accelerometer
reads minus the commanded thrust's share, i.e. d_p/m; the simulator supplies it). Without a
disturbance these are the exact derivatives of Θ_d(t) along the closed loop, which is what
makes the attitude error obey its designed dynamics; with one they miss only ḋ_p/m in e_p⁽³⁾.
Strategies (``feedforward``):

- ``"model"`` (default): f_ext = 0, the undisturbed model: the paper's law, which states no
  other. Exact without disturbance. Under a disturbance Θ̇_d picks up a bias b·d_p/m
  (|b| ≈ 49 s⁻¹ after T, |d_p|/m up to 12.6 m/s²), so the attitude lags its reference while
  the disturbance acts; the position error stays bounded and both recover when it ends.
  Measured on the default world's trajectory under the default 1 s pulse: completed, peak
  position error 0.054 m, back to the undisturbed 2e-7 m by pulse end + T. It stops coping
  when the disturbance lasts: a 2.5 s pulse saturates, 3 s and the persistent case diverge.
- ``"measured"`` (ours): f_ext as above, an accelerometer's reading. Peak error 0.040 m under
  the same pulse; it flies pulses up to 3 s and the persistent case (saturated only near
  t = 15.7 s, where the vertical disturbance nearly cancels the weight). Kept for comparison
  and for long disturbances. The measurements are in ``docs/control.md``.
- Feeding forward only the reference's derivatives (X_d⁽³⁾, X_d⁽⁴⁾) diverges even without
  disturbance with the paper's gains: the position loop's fast pole (ρ1p = 40) is faster than
  the attitude loop's (ρ2a = 30), so the attitude loop must be told how Θ_d moves. Not offered.

The thrust is F = m‖u_a‖ (the force magnitude u asks for; R(Θ_d) U = u exactly). The control
law u itself does not use f_ext: disturbance rejection is the law's own.

Limits (``params``; none by default, as in the paper). A finite ``max_tilt_rad`` scales the
horizontal part of u_a into the tilt cone before (19-20), with the derivatives of the scaled
vector (:func:`~uavbench.control.flatness.limit_tilt`), and flags ``limit="tilt"``. A finite
``max_thrust_n`` is clipped by the plant; the chain above then uses the thrust the plant
applies (F = max_thrust_n, constant while clipped) rather than the one asked for.

Infeasible demands. Eqs. (19-20) need u_a3 > 0 (a quadrotor cannot push downwards). When the
law asks for less than :data:`~uavbench.control.params.MIN_VERTICAL_ACCEL_MPS2` the vertical
component is clamped and the command is flagged ``saturated`` (``limit="vertical_accel"``).
With the paper's gains the position loop starts as a PD with stiffness a(t0) ≈ -73.6 s⁻²
(ρ1p = 40), so an initial vertical offset above g/73.6 = 0.13 m already asks for this; the
paper notes that its initial errors are small. The perturbed-start test (offsets up to 1 m)
therefore runs this law with ρ1p = 4 (initial stiffness 8.8 s⁻²) inside a thrust-to-weight
2.5 limit, and the paper's gains from offsets up to 0.1 m.

Other notes. κ̇ jumps at t0 + t1 (χ1 is piecewise), so u jumps there by an amount
proportional to the error at that time. The controller runs at the simulator's rate with its
command held over each step, so the "exact" derivatives hold at the sampling instants.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field

from .base import LIMIT_TILT, LIMIT_VERTICAL_ACCEL, Command
from .dynamics import scalar_inertia_coriolis
from .flatness import desired_roll_pitch, limit_tilt
from .params import MIN_VERTICAL_ACCEL_MPS2, PAPER_QUADROTOR, QuadrotorParams
from .timescale import PrescribedTimeScale, gain_schedule

__all__ = ["FEEDFORWARD_LAWS", "PrescribedTimeController", "PrescribedTimeGains"]

#: The feed-forward laws of the Θ̇_d, Θ̈_d chain (module docstring), as metrics.json names them.
FEEDFORWARD_LAWS = {
    "model": "the paper's: derivatives of the attitude reference along the undisturbed model "
    "(default; it flies the pulse disturbance, see docs/control.md)",
    "measured": "ours: the same with the measured non-thrust specific force (accelerometer) "
    "added; kept for comparison and for persistent disturbances",
}

_TWO_PI = 2.0 * math.pi
_ZERO3 = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class PrescribedTimeGains:
    """Gains and time-scale parameters (paper §4 unless noted).

    Attributes
    ----------
    rho1, rho1p : float
        Position law ρ1 (1/s) and ρ1p (1/s) (paper: 1, 40).
    rho2, rho2a : float
        Attitude law ρ2, ρ2a (1/s) (paper: 1, 30).
    T_s : float
        Prescribed time T, s (paper: 5).
    h : int
        Exponent (paper: 2).
    t1_s : float
        Start of the tangent segment, s (paper: 0.5).
    t0_s : float
        Start of the prescribed-time interval, s (ours: 0).
    C : float or None
        μ1 after t0 + T (None: the continuity value, ours).
    """

    rho1: float = 1.0
    rho1p: float = 40.0
    rho2: float = 1.0
    rho2a: float = 30.0
    T_s: float = 5.0
    h: int = 2
    t1_s: float = 0.5
    t0_s: float = 0.0
    C: float | None = None

    def __post_init__(self) -> None:
        for name in ("rho1", "rho1p", "rho2", "rho2a"):
            v = getattr(self, name)
            if not (v > 0 and math.isfinite(v)):
                raise ValueError(f"{name} must be positive and finite, got {v}")
        _ = self.time_scale  # validates T_s, h, t1_s, t0_s, C

    @property
    def time_scale(self) -> PrescribedTimeScale:
        return PrescribedTimeScale(self.T_s, self.h, self.t1_s, self.t0_s, self.C)


@dataclass(frozen=True)
class PrescribedTimeController:
    """The paper's prescribed-time position (eq. 25) and attitude (eq. 30) controllers.

    Parameters
    ----------
    params : QuadrotorParams
        Model used for feedforward (m, g, I).
    gains : PrescribedTimeGains

    Notes
    -----
    Call as ``controller(t, state, reference) -> Command`` (see :mod:`.base`). The derivation
    and every choice where the paper is silent are in this module's docstring.
    """

    params: QuadrotorParams = PAPER_QUADROTOR
    gains: PrescribedTimeGains = field(default_factory=PrescribedTimeGains)
    name: str = "prescribed"
    feedforward: str = "model"
    _scale: PrescribedTimeScale = field(init=False, repr=False, compare=False)
    _gains_before: tuple = field(init=False, repr=False, compare=False)
    _gains_after: tuple = field(init=False, repr=False, compare=False)
    _tilt_limited: bool = field(init=False, repr=False, compare=False)
    _max_specific_thrust: float = field(init=False, repr=False, compare=False)

    FEEDFORWARD = ("model", "measured")

    def __post_init__(self) -> None:
        if self.feedforward not in self.FEEDFORWARD:
            raise ValueError(
                f"feedforward must be one of {self.FEEDFORWARD}, got {self.feedforward!r}"
            )
        scale = self.gains.time_scale
        object.__setattr__(self, "_scale", scale)
        object.__setattr__(self, "_tilt_limited", math.isfinite(self.params.max_tilt_rad))
        object.__setattr__(
            self, "_max_specific_thrust", self.params.max_thrust_n / self.params.mass_kg
        )
        # outside [t0, t0 + T) κ is constant: its gains are computed once
        gn = self.gains
        for attr, kap in (
            ("_gains_before", [1.0, 0.0, 0.0, 0.0, 0.0]),
            ("_gains_after", [scale.kappa_max, 0.0, 0.0, 0.0, 0.0]),
        ):
            pos = gain_schedule(kap, gn.rho1, gn.rho1p)
            att = gain_schedule(kap[:3], gn.rho2, gn.rho2a)
            object.__setattr__(self, attr, (pos, att))

    @property
    def settle_window_s(self) -> tuple[float, float]:
        """(t0, t0 + T), s."""
        return self.gains.t0_s, self.gains.t0_s + self.gains.T_s

    def describe(self) -> dict:
        """What ``metrics.json`` records of this controller: its law, feed-forward, gains."""
        return {
            "law": "prescribed-time position and attitude laws (paper eqs. 25, 30)",
            "feedforward": self.feedforward,
            "feedforward_law": FEEDFORWARD_LAWS[self.feedforward],
            "gains": asdict(self.gains),
        }

    def __call__(
        self, t: float, state: Sequence[float], reference: Sequence[Sequence[float]]
    ) -> Command:
        p, gn = self.params, self.gains
        m, g = p.mass_kg, p.gravity_mps2
        i1, i2, i3 = p.inertia_kgm2
        r0, r1, r2, r3, r4 = reference[0], reference[1], reference[2], reference[3], reference[4]
        x = state
        s = t - gn.t0_s
        if s >= gn.T_s:
            (a, ad, add), (b, bd, bdd) = self._gains_after[0]
            (aa,), (ba,) = self._gains_after[1]
        elif s < 0.0:
            (a, ad, add), (b, bd, bdd) = self._gains_before[0]
            (aa,), (ba,) = self._gains_before[1]
        else:
            k0, k1, k2, k3, k4 = kap = self._scale.kappa(t, 4)
            (a, ad, add), (b, bd, bdd) = gain_schedule(kap, gn.rho1, gn.rho1p)
            q0, w0 = k1 / k0, k2 / k0  # gain_schedule(kap[:3], ρ2, ρ2a), inlined
            aa = -(gn.rho2 * k1 + gn.rho2 * gn.rho2a * k0 + gn.rho2a * q0 + w0)
            ba = -(gn.rho2 * k0 + gn.rho2a + 2.0 * q0)

        # position law: u_a = u/m = g z_I + Ẍ_d + a e + b ė
        e = (x[0] - r0[0], x[1] - r0[1], x[2] - r0[2])
        ed = (x[3] - r1[0], x[4] - r1[1], x[5] - r1[2])
        ua = [r2[0] + a * e[0] + b * ed[0], r2[1] + a * e[1] + b * ed[1], 0.0]
        ua[2] = r2[2] + a * e[2] + b * ed[2] + g
        limit = ""  # the controller's own limits that clamped this step (Command.limit)
        if ua[2] < MIN_VERTICAL_ACCEL_MPS2:
            ua[2] = MIN_VERTICAL_ACCEL_MPS2
            limit = LIMIT_VERTICAL_ACCEL
        ua_cmd = ua
        tilt_limited = False
        if self._tilt_limited:
            ua_cmd, _, _, tilt_limited = limit_tilt(ua, _ZERO3, _ZERO3, p.max_tilt_rad)
            if tilt_limited:
                limit = f"{limit}+{LIMIT_TILT}" if limit else LIMIT_TILT
        nrm = math.sqrt(ua_cmd[0] * ua_cmd[0] + ua_cmd[1] * ua_cmd[1] + ua_cmd[2] * ua_cmd[2])
        # the specific thrust the plant applies (it clips F at max_thrust_n)
        thrust_capped = nrm > self._max_specific_thrust
        nrm_applied = self._max_specific_thrust if thrust_capped else nrm

        # measured body z axis and its rate
        phi, theta, psi = x[6], x[7], x[8]
        dphi, dtheta, dpsi = x[9], x[10], x[11]
        sf, cf = math.sin(phi), math.cos(phi)
        st, ct = math.sin(theta), math.cos(theta)
        sp, cp = math.sin(psi), math.cos(psi)
        b3 = (cp * st * cf + sp * sf, sp * st * cf - cp * sf, ct * cf)
        b3d = (
            (-cp * st * sf + sp * cf) * dphi
            + cp * ct * cf * dtheta
            + (-sp * st * cf + cp * sf) * dpsi,
            (-sp * st * sf - cp * cf) * dphi
            + sp * ct * cf * dtheta
            + (cp * st * cf + sp * sf) * dpsi,
            -ct * sf * dphi - st * cf * dtheta,
        )
        # derivatives of u_a along the measured state (module docstring)
        if len(x) >= 15 and self.feedforward == "measured":
            fe = (x[12], x[13], x[14] - g)
        else:
            fe = (0.0, 0.0, -g)
        edd = [nrm_applied * b3[i] - r2[i] + fe[i] for i in range(3)]
        ua_d = [r3[i] + ad * e[i] + (a + bd) * ed[i] + b * edd[i] for i in range(3)]
        if tilt_limited:  # the applied vector's rate: first order of the cone map
            ua_cmd_d = limit_tilt(ua, ua_d, _ZERO3, p.max_tilt_rad)[1]
        else:
            ua_cmd_d = ua_d
        if thrust_capped:
            nrm_d = 0.0
        else:
            nrm_d = (
                ua_cmd[0] * ua_cmd_d[0] + ua_cmd[1] * ua_cmd_d[1] + ua_cmd[2] * ua_cmd_d[2]
            ) / nrm
        eddd = [nrm_d * b3[i] + nrm_applied * b3d[i] - r3[i] for i in range(3)]
        c1, c2 = 2.0 * ad + bdd, a + 2.0 * bd
        ua_dd = [r4[i] + add * e[i] + c1 * ed[i] + c2 * edd[i] + b * eddd[i] for i in range(3)]
        if tilt_limited:
            ua_cmd, ua_cmd_d, ua_dd, _ = limit_tilt(ua, ua_d, ua_dd, p.max_tilt_rad)
        phi_d, theta_d, phi_dd1, theta_dd1, phi_dd2, theta_dd2 = desired_roll_pitch(
            ua_cmd, ua_cmd_d, ua_dd, r0[3], r1[3], r2[3]
        )

        # attitude law: Θ̈_cmd = Θ̈_d + a_a e_a + b_a ė_a, τ = J Θ̈_cmd + C Θ̇
        ea0, ea1 = phi - phi_d, theta - theta_d
        ea2 = math.remainder(psi - r0[3], _TWO_PI)
        q0 = phi_dd2 + aa * ea0 + ba * (dphi - phi_dd1)
        q1 = theta_dd2 + aa * ea1 + ba * (dtheta - theta_dd1)
        q2 = r2[3] + aa * ea2 + ba * (dpsi - r1[3])
        j13, j22, j23, j33, cq0, cq1, cq2 = scalar_inertia_coriolis(
            sf, cf, st, ct, dphi, dtheta, dpsi, i1, i2, i3
        )
        tau = (
            i1 * q0 + j13 * q2 + cq0,
            j22 * q1 + j23 * q2 + cq1,
            j13 * q0 + j23 * q1 + j33 * q2 + cq2,
        )
        return Command(m * nrm, tau, (phi_d, theta_d, r0[3]), bool(limit), limit)
