"""PI(D) tuning of the turbine's single loops: Ziegler–Nichols and others.

The three loops (:data:`windctl.model.linear.LOOPS`) are tuned on their
linearised plant G(s) (:func:`windctl.model.linear.plant_transfer_function`)
with the loop's lags (:mod:`windctl.design.lags`).

Sampled and continuous analysis
-------------------------------
Every loop windctl simulates is sampled: the controller reads the output
at t_k and holds its command over [t_k, t_k+1).  Where a sample period is
known (``lags.sample_period``), :func:`tune_loop` therefore analyses the
**sampled loop** (``analysis="sampled"``, the default): the plant and
continuous lags discretised with a zero-order hold, delays as z⁻ᵏ
(:meth:`windctl.design.lags.LoopLags.open_loop`), windctl's discrete PI
C(z) = Kp + Ki Ts z/(z − 1) (:meth:`PIDGains.sampled_transfer_function`),
Ku and Tu from its phase crossover on the unit circle, margins with
:func:`control.stability_margins` on the discrete loop, and stability as
closed-loop poles inside the unit circle.  For a first-order plant
b/(s + a) it gives Ku = a(1 + e^(−aT))/(b(1 − e^(−aT))), Tu = 2T (the
oscillation at Nyquist); the half-sample Padé model of the hold gives
π/(bT) instead, 1.57 times too high.  ``analysis="continuous"`` keeps the
Padé model for continuous controllers; with a sample period it refuses a
phase crossover at or above Nyquist π/T (there the continuous model of a
sampled loop means nothing).

Sign convention
---------------
windctl's PI block computes u = Kp e + Ki ∫e + Kd ė with the error
**e = y − y_ref** (the iP's convention).  In negative-feedback form it is
the controller C(s) = −(Kp + Ki/s + Kd s) acting on r − y.  (ROSCO writes
e = r − y, and its gains have the opposite sign.)  The textbook rules
below assume a plant with positive DC gain and return positive gains, so
:func:`tune_loop` tunes on the sign-normalised plant

    G_n = sign(G(0)) · G,                  G_n(0) > 0,

and returns the block gains σ·(rule gains), σ = −sign(G(0)).  T_g → ω and
β → ω have G(0) < 0, so their block gains are positive (N·m per rad/s,
deg per rad/s); T_g → P_e at 16 m/s has G(0) > 0, so its block gains are
negative (N·m per W).  The loop L = G_n · H · C_n is the correctly signed
loop on which margins are computed: :func:`control.stability_margins` on
a loop with negative DC gain reports a "margin" at ω = 0 that is only the
gain at which positive feedback would go unstable.

Rules
-----
* Ziegler–Nichols ultimate gain (:func:`ultimate_gain`,
  :func:`ziegler_nichols_ultimate`), and reaction curve on a first-order-
  plus-delay fit (:func:`fopdt_fit`, :func:`ziegler_nichols_step`).
* ROSCO-style pole placement on the first-order model
  (:func:`pole_placement_pi`).
* SIMC (Skogestad 2003) on the FOPDT fit (:func:`simc_pi`).
"""

import math
import warnings
from dataclasses import dataclass, replace

import numpy as np
import control as ct
from scipy.optimize import curve_fit

from .._checks import (check_bool, check_choice, check_finite, check_positive,
                       margin_shortfall, MarginWarning)
from .lags import LoopLags, parse_lags
from ..model.linear import LOOPS, linear_schedule, plant_transfer_function
from ..model.steady import rated_wind_speed, REGION_NAMES
from ..model.turbine import load_turbine
from ..model.turbine import TURBINE_OUTPUTS, turbine_system

__all__ = ["NoPhaseCrossoverError", "PIDGains", "ultimate_gain", "MAX_ZETA",
           "check_zeta",
           "loop_margins",
           "ziegler_nichols_ultimate", "ziegler_nichols_step", "fopdt_fit",
           "pole_placement_pi", "simc_pi", "TuningResult", "tune_loop",
           "METHODS", "KINDS", "DERIVATIVE_FILTER", "MIN_GAIN_MARGIN",
           "MIN_PHASE_MARGIN", "MarginWarning"]

METHODS = ("zn-ultimate", "zn-step", "pole-placement", "simc")
KINDS = ("P", "PI", "PID")

#: The usual robustness rules below which :func:`tune_loop` warns
#: (:class:`MarginWarning`): gain margin 2 (6 dB) and phase margin 30°,
#: the low ends of the ranges a textbook asks of a loop (e.g. Åström &
#: Murray, *Feedback Systems*: gain margin 2–5, phase margin 30–60°).
MIN_GAIN_MARGIN = 2.0
MIN_PHASE_MARGIN = 30.0

#: N of the derivative filter Kd s/(1 + s Td/N) in the linear loop figures.
DERIVATIVE_FILTER = 10.0

#: Largest damping ratio of a pole placement.  Beyond about 2 the pair is
#: one slow and one fast real pole and the proportional gain grows as
#: 2 zeta omega_n / b (zeta = 1e6 gave K_p = 2.1e8 deg/(rad/s)); ROSCO's
#: default is 0.7.
MAX_ZETA = 10.0


def check_zeta(zeta):
    """Return the damping ratio `zeta` (a float) after checking it is in
    (0, :data:`MAX_ZETA`].

    Raises
    ------
    ValueError
        If `zeta` is not a number, ≤ 0 or above MAX_ZETA.

    Examples
    --------
    >>> check_zeta(1e6)
    Traceback (most recent call last):
    ...
    ValueError: zeta = 1e+06 is above MAX_ZETA = 10: so damped a pole pair is one slow and one fast real pole, with a proportional gain that grows as zeta (2 zeta omega_n / b); the usual choice is 0.5-2 (ROSCO's default 0.7)
    """
    zeta = check_positive("zeta", zeta)
    if zeta > MAX_ZETA:
        raise ValueError(
            f"zeta = {zeta:g} is above MAX_ZETA = {MAX_ZETA:g}: so damped a "
            "pole pair is one slow and one fast real pole, with a "
            "proportional gain that grows as zeta (2 zeta omega_n / b); the "
            "usual choice is 0.5-2 (ROSCO's default 0.7)")
    return zeta

#: The regions (of :func:`windctl.operating_point`) where each loop acts.
_LOOP_REGIONS = {"torque-speed": ("1.5", "2"),
                 "pitch-speed": ("3",),
                 "torque-power": ("3", "2.5")}

# method -> (kinds it supports, its options with their defaults)
_METHOD_KINDS = {"zn-ultimate": KINDS, "zn-step": KINDS,
                 "pole-placement": ("PI",), "simc": ("P", "PI")}
_STEP_OPTIONS = {"model": "linear", "amplitude": None, "t_final": None}
_METHOD_OPTIONS = {
    "zn-ultimate": {},
    "zn-step": _STEP_OPTIONS,
    "simc": {**_STEP_OPTIONS, "tau_c": None},
    "pole-placement": {"zeta": 0.7, "omega_n": 0.5},
}
#: Units of the input u and the output y of each loop.
LOOP_UNITS = {"torque-speed": ("N*m", "rad/s"),
              "pitch-speed": ("deg", "rad/s"),
              "torque-power": ("N*m", "W")}


class NoPhaseCrossoverError(ValueError):
    """The loop's phase never reaches −180°: the ultimate gain does not
    exist (a first-order plant needs lags)."""


@dataclass(frozen=True)
class PIDGains:
    """Gains of u = Kp e + Ki ∫e + Kd ė (standard parallel form).

    Attributes
    ----------
    Kp : float
        Proportional gain (u per y).
    Ki : float
        Integral gain, Kp/Ti (u per y per second); 0 for P and PD.
    Kd : float
        Derivative gain, Kp·Td (u·s per y); 0 for P and PI.

    Examples
    --------
    >>> g = windctl.design.tuning.PIDGains(2.0, 0.5)
    >>> g.Ti, -g
    (4.0, PIDGains(Kp=-2.0, Ki=-0.5, Kd=0.0))
    """

    Kp: float
    Ki: float = 0.0
    Kd: float = 0.0

    def __post_init__(self):
        for name in ("Kp", "Ki", "Kd"):
            value = float(check_finite(name, getattr(self, name)))
            object.__setattr__(self, name, value + 0.0)     # no -0.0

    @property
    def Ti(self):
        """Integral time Kp/Ki (s); inf without integral action."""
        return math.inf if self.Ki == 0 else self.Kp / self.Ki

    @property
    def Td(self):
        """Derivative time Kd/Kp (s)."""
        return 0.0 if self.Kd == 0 else self.Kd / self.Kp

    def __neg__(self):
        return PIDGains(-self.Kp, -self.Ki, -self.Kd)

    def scaled(self, factor):
        """The gains times `factor` (e.g. the sign σ of a loop)."""
        return PIDGains(factor * self.Kp, factor * self.Ki,
                        factor * self.Kd)

    def transfer_function(self, derivative_filter=DERIVATIVE_FILTER):
        """C(s) = Kp + Ki/s + Kd s/(1 + s Td/N), N = `derivative_filter`.

        The filter keeps a PID loop proper; it does not change the gains.
        """
        s = ct.tf("s")
        C = ct.tf([self.Kp], [1.0])
        if self.Ki:
            C = C + self.Ki / s
        if self.Kd:
            C = C + self.Kd * s / (1 + s * self.Td / derivative_filter)
        return C

    def sampled_transfer_function(self, dt,
                                  derivative_filter=DERIVATIVE_FILTER):
        """C(z) = Kp + Ki dt z/(z − 1) + Kd (z − 1)/((T_f + dt) z − T_f).

        windctl's PI block (:mod:`windctl.control.pi`: backward-Euler
        integral I_k = I_{k−1} + Ki dt e_k) and the backward-Euler
        discretisation of the filtered derivative Kd s/(1 + T_f s),
        T_f = Td/N, N = `derivative_filter`.

        Parameters
        ----------
        dt : float
            Sample period (s), > 0.
        derivative_filter : float, optional
            N (default :data:`DERIVATIVE_FILTER`).

        Examples
        --------
        >>> g = windctl.design.tuning.PIDGains(2.0, 0.5)
        >>> C = g.sampled_transfer_function(0.1)
        >>> C.dt, round(float(C(-1.0).real), 12)     # 2 + 0.05/2 at Nyquist
        (0.1, 2.025)
        """
        dt = check_positive("dt", dt)
        z = ct.tf([1.0, 0.0], [1.0], dt)
        C = ct.tf([self.Kp], [1.0], dt)
        if self.Ki:
            C = C + self.Ki * dt * z / (z - 1)
        if self.Kd:
            tf_ = self.Td / derivative_filter
            C = C + ct.tf([self.Kd, -self.Kd], [tf_ + dt, -tf_], dt)
        return C


def _check_siso(sys, name="sys", discrete=False):
    if not isinstance(sys, ct.LTI) or sys.ninputs != 1 \
            or sys.noutputs != 1:
        raise ValueError(f"{name} must be a SISO control.LTI system")
    if not (discrete and sys.isdtime(strict=True)) and \
            sys.dt not in (0, None):
        raise ValueError(f"{name} must be continuous-time (dt = 0)")
    return sys


def _nyquist_point(L):
    """L(−1) of a discrete loop, or None if not finite.  python-control's
    margins do not look at z = −1 (ω = π/T, where a first-order plant
    with a ZOH has its phase crossover)."""
    with np.errstate(all="ignore"):
        value = complex(np.squeeze(L(-1.0, warn_infinite=False)))
    return value if np.isfinite(value) else None


def _margins(L):
    """All phase and gain crossovers of a SISO loop: (gm, wpc, pm, wgc)
    arrays, with ω in (0, π/T] for a discrete loop (z = −1 included)."""
    if not L.isdtime(strict=True):
        gm, pm, _, wpc, wgc, _ = ct.stability_margins(L, returnall=True)
        return tuple(np.asarray(x, float) for x in (gm, wpc, pm, wgc))
    # The discrete 'poly' method of python-control solves polynomial
    # equations on the unit circle; its 'best' choice falls back to a
    # coarse frequency grid whenever |L| << 1 somewhere (crude check).  The
    # roots are refined here by the definition instead: every crossing
    # returned is kept only if L there is real (phase) or of modulus 1
    # (gain) to 1e-6, and z = −1 (ω = π/T), which python-control leaves
    # out, is added.
    with warnings.catch_warnings():
        # a PI's pole at z = 1 is a root of python-control's polynomials,
        # where it evaluates L (and warns of the division by zero)
        warnings.filterwarnings("ignore", category=RuntimeWarning,
                                message="(divide by zero|invalid value)")
        gm, pm, _, wpc, wgc, _ = ct.stability_margins(L, returnall=True,
                                                      method="poly")
    gm, pm, wpc, wgc = (np.asarray(x, float) for x in (gm, pm, wpc, wgc))
    T, wn = L.dt, math.pi / L.dt
    with np.errstate(all="ignore"):
        Lp = np.atleast_1d(np.squeeze(L(np.exp(1j * wpc * T),
                                          warn_infinite=False)))
        Lg = np.atleast_1d(np.squeeze(L(np.exp(1j * wgc * T),
                                          warn_infinite=False)))
    keep = ((wpc < wn * (1 - 1e-9)) & (Lp.real < 0)
            & (np.abs(Lp.imag) <= 1e-6 * np.abs(Lp)))
    gm, wpc = gm[keep], wpc[keep]
    keep = np.abs(np.abs(Lg) - 1.0) <= 1e-6
    pm, wgc = pm[keep], wgc[keep]
    value = _nyquist_point(L)
    if value is not None and value.real < 0 and \
            abs(value.imag) <= 1e-9 * abs(value):
        gm = np.append(gm, 1.0 / abs(value))
        wpc = np.append(wpc, wn)
    return gm, wpc, pm, wgc


def ultimate_gain(loop_tf, max_frequency=None):
    """Ultimate gain Ku and period Tu from the phase crossover.

    Ku is the smallest proportional gain that puts the closed loop
    1 + Ku·L on the stability limit: 1/|L| at the phase crossover ω₁₈₀ > 0
    where arg L = −180°, found with :func:`control.stability_margins`;
    Tu = 2π/ω₁₈₀.  For a discrete-time loop (dt = T > 0) the crossover is
    sought on the unit circle z = e^(jωT), 0 < ω ≤ π/T, including z = −1
    (ω = π/T, Tu = 2T), which python-control's margins leave out.

    Parameters
    ----------
    loop_tf : control.LTI
        SISO loop (plant times lags), continuous or discrete, with
        **positive** DC gain (multiply a negative-gain plant by −1 first).
    max_frequency : float, optional
        Continuous loops only: phase crossovers at or above this frequency
        (rad/s) are not accepted — give the Nyquist frequency π/T of a
        sampled controller, above which the continuous model of its loop
        is meaningless.

    Returns
    -------
    Ku : float
        Ultimate gain (units of u per y), > 0.
    Tu : float
        Ultimate period (s).
    omega_180 : float
        Phase-crossover frequency (rad/s).

    Raises
    ------
    NoPhaseCrossoverError
        If the phase never reaches −180° (e.g. the bare first-order
        rotor), or only at or above `max_frequency`; the message says
        what to do.
    ValueError
        If the loop is not SISO or its DC gain is ≤ 0.

    Examples
    --------
    >>> G = windctl.design.lags.first_order_lag(1.0) ** 3       # 1/(s + 1)³
    >>> Ku, Tu, w180 = windctl.design.tuning.ultimate_gain(G)
    >>> round(Ku, 9), round(w180 ** 2, 9)                # 8 and 3
    (8.0, 3.0)

    A first-order plant 1/(s + 1) with a ZOH of T = 0.1 s oscillates at
    Nyquist with Ku = (1 + e^(−0.1))/(1 − e^(−0.1)):

    >>> import control
    >>> Gd = control.sample_system(windctl.design.lags.first_order_lag(1.0), 0.1)
    >>> Ku, Tu, w180 = windctl.design.tuning.ultimate_gain(Gd)
    >>> round(Ku, 9), round(Tu, 12)
    (20.01666389, 0.2)
    """
    L = _check_siso(loop_tf, "loop_tf", discrete=True)
    discrete = L.isdtime(strict=True)
    dc = float(np.real(L.dcgain()))
    if np.isfinite(dc) and dc <= 0:
        raise ValueError(
            f"the loop's DC gain is {dc:.6g} <= 0: give the sign-normalised "
            "loop (multiply a negative-gain plant by -1); the margins of a "
            "negative-gain loop are misleading (a crossover at omega = 0)")
    if max_frequency is not None:
        if discrete:
            raise ValueError("max_frequency is for continuous loops: a "
                             "discrete loop stops at its Nyquist frequency")
        max_frequency = check_positive("max_frequency", max_frequency)
    gm, wpc, _, _ = _margins(L)
    keep = (wpc > 0) & np.isfinite(gm) & (gm > 0)
    if not np.any(keep):
        raise NoPhaseCrossoverError(
            "the loop's phase never reaches -180 deg, so the ultimate gain "
            "does not exist (the bare first-order rotor never does): add a "
            "sampling/ZOH delay, an actuator lag or a pure delay "
            "(--lags default, or e.g. --lags zoh=0.05,actuator=0.02)")
    if max_frequency is not None:
        below = keep & (wpc < max_frequency)
        if not np.any(below):
            raise NoPhaseCrossoverError(
                "the continuous loop reaches -180 deg only at or above the "
                f"Nyquist frequency ({np.min(wpc[keep]):.4g} >= "
                f"{max_frequency:.4g} rad/s), where a continuous model of "
                "a sampled loop is meaningless: use the sampled analysis")
        keep = below
    i = np.argmin(np.where(keep, gm, np.inf))
    w180 = float(wpc[i])
    return float(gm[i]), 2 * math.pi / w180, w180


def loop_margins(loop_tf):
    """Gain, phase and delay margins of a SISO loop, continuous or
    discrete.

    :func:`control.stability_margins` on the loop, plus, for a discrete
    loop, the phase crossover at z = −1 that it leaves out.

    Parameters
    ----------
    loop_tf : control.LTI
        The loop L (negative feedback, 1 + L = 0 at the stability limit).

    Returns
    -------
    gain_margin : float
        Smallest gain factor at a phase crossover (inf if none).
    phase_margin : float
        Smallest phase margin (deg; inf if no gain crossover).
    delay_margin : float
        Smallest PM/ω_c (s; inf if none) — for a discrete loop the
        continuous-time delay that would reach the limit.
    crossover_frequency : float
        Gain-crossover frequency of that phase margin (rad/s; nan if
        none).

    Examples
    --------
    >>> import control
    >>> L = control.tf([2.0], [1.0, 1.0]) * windctl.design.lags.pade_delay(0.1, 8)
    >>> [round(x, 3) for x in windctl.design.tuning.loop_margins(L)]
    [8.175, 110.076, 1.109, 1.732]
    """
    L = _check_siso(loop_tf, "loop_tf", discrete=True)
    gm, wpc, pm, wgc = _margins(L)
    ok = (wpc > 0) & np.isfinite(gm) & (gm > 0)
    gain_margin = float(np.min(gm[ok])) if np.any(ok) else math.inf
    okp = wgc > 0
    if np.any(okp):
        i = np.argmin(np.where(okp, pm, np.inf))
        phase_margin, wc = float(pm[i]), float(wgc[i])
        delay_margin = float(min(np.radians(m) / w for m, w in
                                 zip(pm[okp], wgc[okp])))
    else:
        phase_margin, wc, delay_margin = math.inf, math.nan, math.inf
    return gain_margin, phase_margin, delay_margin, wc


def ziegler_nichols_ultimate(Ku, Tu, kind="PI"):
    """Ziegler–Nichols ultimate-gain (closed-loop) table.

    ====  ========  ========  ========
    kind  Kp        Ti        Td
    ====  ========  ========  ========
    P     0.5 Ku
    PI    0.45 Ku   Tu/1.2
    PID   0.6 Ku    Tu/2      Tu/8
    ====  ========  ========  ========

    Parameters
    ----------
    Ku : float
        Ultimate gain, > 0.
    Tu : float
        Ultimate period (s), > 0.
    kind : str, optional
        ``"P"``, ``"PI"`` (default) or ``"PID"``.

    Returns
    -------
    gains : PIDGains
        Ki = Kp/Ti, Kd = Kp·Td.

    Raises
    ------
    ValueError
        If Ku or Tu is not positive or `kind` is unknown.

    Examples
    --------
    >>> windctl.design.tuning.ziegler_nichols_ultimate(10.0, 2.4)
    PIDGains(Kp=4.5, Ki=2.25, Kd=0.0)
    """
    Ku, Tu = check_positive("Ku", Ku), check_positive("Tu", Tu)
    check_choice("kind", kind, KINDS)
    if kind == "P":
        return PIDGains(0.5 * Ku)
    if kind == "PI":
        kp = 0.45 * Ku
        return PIDGains(kp, kp / (Tu / 1.2))
    kp = 0.6 * Ku
    return PIDGains(kp, kp / (Tu / 2), kp * Tu / 8)


def ziegler_nichols_step(K, L, T, kind="PI"):
    """Ziegler–Nichols reaction-curve (open-loop) table, a = K L/T.

    ====  ========  ========  ========
    kind  Kp        Ti        Td
    ====  ========  ========  ========
    P     1/a
    PI    0.9/a     3.33 L
    PID   1.2/a     2 L       0.5 L
    ====  ========  ========  ========

    Parameters
    ----------
    K : float
        Static gain of the FOPDT model, > 0.
    L : float
        Apparent delay (s), > 0.
    T : float
        Time constant (s), > 0.
    kind : str, optional
        ``"P"``, ``"PI"`` (default) or ``"PID"``.

    Returns
    -------
    gains : PIDGains

    Raises
    ------
    ValueError
        If K, L or T is not positive or `kind` is unknown.

    Examples
    --------
    >>> g = windctl.design.tuning.ziegler_nichols_step(2.0, 0.5, 10.0, "PID")
    >>> round(g.Kp, 12), round(g.Ti, 12), round(g.Td, 12)
    (12.0, 1.0, 0.25)
    """
    K, L, T = (check_positive(n, x) for n, x in (("K", K), ("L", L),
                                                  ("T", T)))
    check_choice("kind", kind, KINDS)
    a = K * L / T
    if kind == "P":
        return PIDGains(1 / a)
    if kind == "PI":
        kp = 0.9 / a
        return PIDGains(kp, kp / (3.33 * L))
    kp = 1.2 / a
    return PIDGains(kp, kp / (2 * L), kp * 0.5 * L)


def simc_pi(K, L, T, tau_c=None, kind="PI"):
    """SIMC rule (Skogestad 2003) for a first-order-plus-delay plant.

    Kc = T/(K (τc + L)), Ti = min(T, 4 (τc + L)); τc = L by default
    (the "tight but robust" choice).

    Parameters
    ----------
    K, L, T : float
        FOPDT gain (> 0), delay (s, ≥ 0) and time constant (s, > 0).
    tau_c : float, optional
        Desired closed-loop time constant (s), > 0; default L.
    kind : str, optional
        ``"P"`` or ``"PI"`` (default).

    Returns
    -------
    gains : PIDGains

    Raises
    ------
    ValueError
        If an argument is out of range, `kind` is not P or PI, or L = 0
        without `tau_c`.

    Examples
    --------
    >>> windctl.design.tuning.simc_pi(2.0, 0.5, 10.0)
    PIDGains(Kp=5.0, Ki=1.25, Kd=0.0)
    """
    K, T = check_positive("K", K), check_positive("T", T)
    L = check_positive("L", L, allow_zero=True)
    check_choice("kind", kind, ("P", "PI"))
    if tau_c is None:
        if L == 0:
            raise ValueError("SIMC with L = 0 needs tau_c > 0")
        tau_c = L
    tau_c = check_positive("tau_c", tau_c)
    kc = T / (K * (tau_c + L))
    if kind == "P":
        return PIDGains(kc)
    return PIDGains(kc, kc / min(T, 4 * (tau_c + L)))


def pole_placement_pi(A, b, zeta, omega_n):
    """ROSCO-style PI by pole placement on ẋ = A x + b u.

    With u = Kp e + Ki ∫e and **e = r − x** (the textbook and ROSCO
    convention, ``second_order_PI`` of the ROSCO toolbox), the closed
    loop is s² + (b Kp − A) s + b Ki; matching s² + 2ζω_n s + ω_n² gives

        Kp = (2 ζ ω_n + A)/b,      Ki = ω_n²/b.

    Both have the sign of b: negative for the rotor (b = −1/J_t for the
    torque, (∂T_t/∂β)/J_t < 0 for the pitch), as in ROSCO's DISCON files.
    windctl's PI block uses e = x − r: its gains are the negatives
    (:func:`tune_loop` does that).

    Parameters
    ----------
    A : float
        Plant pole (1/s), −B/J_t for the rotor.
    b : float
        Input gain, ≠ 0.
    zeta : float
        Desired damping ratio, > 0.
    omega_n : float
        Desired natural frequency (rad/s), > 0.

    Returns
    -------
    gains : PIDGains
        For e = r − x.

    Raises
    ------
    ValueError
        If b = 0, zeta ≤ 0 or above :data:`MAX_ZETA`, or omega_n ≤ 0.

    Examples
    --------
    >>> windctl.design.tuning.pole_placement_pi(-1.0, 2.0, 0.5, 2.0)
    PIDGains(Kp=0.5, Ki=2.0, Kd=0.0)
    """
    A, b = float(check_finite("A", A)), float(check_finite("b", b))
    if b == 0:
        raise ValueError("b must be nonzero (the input has no effect)")
    zeta, omega_n = check_zeta(zeta), check_positive("omega_n", omega_n)
    return PIDGains((2 * zeta * omega_n + A) / b, omega_n ** 2 / b)


def _fopdt(t, K, L, T):
    return K * (1.0 - np.exp(-np.maximum(t - L, 0.0) / T))


def _step_grid(sys, n_min=5000, n_max=50000):
    """A uniform grid over 10 slowest time constants of a stable LTI
    system, with a step of 1/10 of its fastest pole or zero (within
    n_min to n_max points)."""
    poles = sys.poles()
    if np.any(poles.real >= 0):
        raise ValueError("the step response of an unstable system has no "
                         "FOPDT fit")
    roots = np.concatenate([poles, sys.zeros()])
    t_final = 10.0 / np.min(np.abs(poles.real))
    n = t_final / (0.1 / np.max(np.abs(roots)))
    return np.linspace(0.0, t_final, int(np.clip(n, n_min, n_max)) + 1)


def fopdt_fit(data, t=None, *, amplitude=1.0, y0=None):
    """First-order-plus-delay fit K e^(−L s)/(T s + 1) of a step response.

    Least squares (:func:`scipy.optimize.curve_fit`) of
    y(t) = y0 + amplitude·K (1 − e^(−(t − L)/T)) for t > L on the whole
    response, started from Smith's two-point estimate (times t₂₈ and t₆₃
    at which 28.3 % and 63.2 % of the final change are reached:
    T = 1.5 (t₆₃ − t₂₈), L = t₆₃ − T).  The step is applied at t[0].

    Parameters
    ----------
    data : control.LTI, control.TimeResponseData or (t, y)
        A stable SISO linear system (its unit step response is computed),
        a SISO step response, or arrays of time (s) and output — e.g. from
        the nonlinear turbine block.
    t : array_like, optional
        Time grid for an LTI `data` (default: one that resolves its
        fastest pole or zero and lasts 10 slowest time constants).
    amplitude : float, optional
        Size of the input step (default 1): K = Δy/amplitude.
    y0 : float, optional
        Output before the step (default y[0]).

    Returns
    -------
    K : float
        Static gain (y per u).
    L : float
        Apparent delay (s), ≥ 0.
    T : float
        Time constant (s).

    Raises
    ------
    ValueError
        If the response does not move, or the arrays do not match.

    Examples
    --------
    >>> t = np.linspace(0, 20, 2001)
    >>> y = 3.0 * (1 - np.exp(-np.maximum(t - 1.5, 0) / 2.0))
    >>> [round(x, 6) for x in windctl.design.tuning.fopdt_fit((t, y))]
    [3.0, 1.5, 2.0]
    """
    if isinstance(data, ct.LTI):
        sys = _check_siso(data, "data")
        t = _step_grid(sys) if t is None else t
        resp = ct.step_response(sys, check_finite("t", t))
        t, y = resp.time, np.squeeze(resp.outputs)
    elif isinstance(data, ct.TimeResponseData):
        t, y = data.time, np.squeeze(data.outputs)
    else:
        try:
            t, y = data
        except (TypeError, ValueError):
            raise ValueError("data must be an LTI system, a "
                             "TimeResponseData or a (t, y) pair") from None
    t, y = check_finite("t", t), check_finite("y", y)
    if t.ndim != 1 or y.shape != t.shape or t.size < 10:
        raise ValueError("t and y must be 1-D arrays of the same length "
                         f"(>= 10 points), got {t.shape} and {y.shape}")
    amplitude = float(check_finite("amplitude", amplitude))
    if amplitude == 0:
        raise ValueError("amplitude must be nonzero")
    y0 = y[0] if y0 is None else float(check_finite("y0", y0))
    tr, dy = t - t[0], (y - y0) / amplitude
    K0 = float(dy[-1])
    if K0 == 0 or not np.max(np.abs(dy)) > 0:
        raise ValueError("the step response does not move: no FOPDT fit")
    frac = dy / K0
    t28 = tr[np.argmax(frac >= 0.283)]
    t63 = tr[np.argmax(frac >= 0.632)]
    T0 = max(1.5 * (t63 - t28), tr[1] - tr[0])
    L0 = max(t63 - T0, 0.0)
    (K, L, T), _ = curve_fit(
        _fopdt, tr, dy, p0=[K0, L0, T0],
        bounds=([-np.inf, 0.0, 1e-12], [np.inf, tr[-1], np.inf]),
        xtol=1e-12, ftol=1e-12, gtol=1e-12)
    return float(K), float(L), float(T)


@dataclass(frozen=True)
class TuningResult:
    """A tuned loop, with the figures of its linear closed loop.

    Attributes
    ----------
    loop, method, kind : str
        As given to :func:`tune_loop`.
    analysis : str
        ``"sampled"`` (the discrete loop, ZOH at ``lags.sample_period``)
        or ``"continuous"`` (Padé model): where Ku, Tu, the margins and
        the stability come from.
    v : float
        Wind speed (m/s).
    op : OperatingPoint
        Where the plant was linearised.
    plant : control.TransferFunction
        Bare linearised plant G(s) (SI units, pitch in degrees).
    lags : LoopLags
        Lags H(s) of the loop.
    sign : float
        σ = −sign(G(0)): block gains = σ · gains tuned on sign(G(0))·G.
    gains : PIDGains
        Gains of windctl's PI block (e = y − y_ref), SI units of the block
        (:attr:`units`).
    Ku, Tu : float or None
        Ultimate gain (magnitude) and period (s), for ``zn-ultimate``.
    K, L, T : float or None
        FOPDT fit (K of the sign-normalised plant), for ``zn-step`` and
        ``simc``.
    gain_margin : float
        Gain margin (factor; inf if none), :func:`loop_margins`.
    phase_margin : float
        Phase margin (deg).
    delay_margin : float
        Extra delay (s) that brings the loop to the stability limit.
    crossover_frequency : float
        Gain-crossover frequency (rad/s).
    stable : bool
        All closed-loop poles inside the unit circle (sampled) or in the
        open left half-plane (continuous).
    rise_time, overshoot, settling_time : float or None
        Step response of the linear closed loop y/r (s, %, s; 10–90 %
        rise, 2 % settling, from :func:`control.step_info`); None if
        unstable.  In the sampled analysis they are read at the samples:
        a rise that :func:`control.step_info` gives as 0 (10 % and 90 %
        reached at the same sample) is the sample period, the resolution
        of the sampled response (the rise takes at most one sample).
    margin_warning : str or None
        Why the margins fall short of the rules of :func:`tune_loop`
        (``"gain margin 1.47 < 2 and phase margin 11.1 deg < 30 deg"``),
        None if they meet them.
    loop_tf : control.TransferFunction
        L = G_n H C_n, the correctly signed loop (negative feedback):
        discrete (dt = Ts) in the sampled analysis.
    """

    loop: str
    v: float
    method: str
    kind: str
    analysis: str
    op: object
    plant: object
    lags: LoopLags
    sign: float
    gains: PIDGains
    Ku: float | None
    Tu: float | None
    K: float | None
    L: float | None
    T: float | None
    gain_margin: float
    phase_margin: float
    delay_margin: float
    crossover_frequency: float
    stable: bool
    rise_time: float | None
    overshoot: float | None
    settling_time: float | None
    loop_tf: object
    margin_warning: str | None = None

    @property
    def units(self):
        """Units of the gains (``Kp``, ``Ki``, ``Kd``, also of ``Ku``) and
        of the plant (``plant``, also of ``K``), e.g. ``N*m/(rad/s)``."""
        u, y = LOOP_UNITS[self.loop]
        uu = f"({u})" if "*" in u else u
        yy = f"({y})" if "/" in y else y
        return {"Kp": f"{u}/{yy}", "Ki": f"{u}/{yy}/s", "Kd": f"{u}*s/{yy}",
                "plant": f"{yy}/{uu}"}

    def as_dict(self):
        """JSON-friendly dict (SI; inf and nan become None)."""
        def clean(x):
            if isinstance(x, float) and not math.isfinite(x):
                return None
            return x
        num, den = (np.asarray(c[0][0], float).tolist()
                    for c in (self.plant.num, self.plant.den))
        out = {"loop": self.loop, "v": self.v, "method": self.method,
               "kind": self.kind, "analysis": self.analysis,
               "sample_period": self.lags.sample_period,
               "op": self.op.as_dict(),
               "plant": {"num": num, "den": den,
                         "input": self.plant.input_labels[0],
                         "output": self.plant.output_labels[0]},
               "lags": self.lags.as_dict(), "sign": self.sign,
               "Kp": self.gains.Kp, "Ki": self.gains.Ki,
               "Kd": self.gains.Kd, "units": self.units}
        for name in ("Ku", "Tu", "K", "L", "T", "gain_margin",
                     "phase_margin", "delay_margin", "crossover_frequency",
                     "stable", "rise_time", "overshoot", "settling_time",
                     "margin_warning"):
            out[name] = clean(getattr(self, name))
        return out


def _options(method, options):
    allowed = _METHOD_OPTIONS[method]
    unknown = sorted(set(options) - set(allowed))
    if unknown:
        raise ValueError(
            f"unknown option(s) {', '.join(unknown)} for method {method!r};"
            " allowed: " + (", ".join(allowed) or "none"))
    return {**allowed, **options}


def _nonlinear_step(loop, op, p, H, amplitude, t):
    """Step of the loop's input on the nonlinear block, filtered by the
    lags H (which commute with the plant in the linear approximation)."""
    u_name, y_name = LOOPS[loop]
    du = amplitude * np.squeeze(ct.step_response(H, t).outputs)
    base = {"v": op.v, "Tg": op.Tg, "beta": op.beta}
    U = [base[n] + (du if n == u_name else 0.0 * t)
         for n in ("v", "Tg", "beta")]
    resp = ct.input_output_response(
        turbine_system(p), t, U, X0=[op.omega], solve_ivp_method="LSODA",
        solve_ivp_kwargs=dict(rtol=1e-9, atol=1e-12))
    return t, resp.outputs[TURBINE_OUTPUTS.index(y_name)]


def _fit(loop, op, p, G_n, H, sgn, opts):
    model = check_choice("model", opts["model"], ("linear", "nonlinear"))
    t = _step_grid(G_n * H)
    if opts["t_final"] is not None:
        t_final = check_positive("t_final", opts["t_final"])
        t = np.linspace(0.0, t_final, t.size)
    if model == "linear":
        return fopdt_fit(G_n * H, t)
    amp = opts["amplitude"]
    if amp is None:
        amp = 0.05 if loop == "pitch-speed" else 1e-3 * op.Tg
    amp = float(check_finite("amplitude", amp))
    t, y = _nonlinear_step(loop, op, p, H, amp, t)
    return fopdt_fit((t, y), amplitude=sgn * amp)


def tune_loop(loop, v, method="zn-ultimate", kind="PI", lags="default",
              turbine=None, omega_ref=None, analysis=None,
              min_gain_margin=MIN_GAIN_MARGIN,
              min_phase_margin=MIN_PHASE_MARGIN, warn=True,
              **method_options):
    """Tune one loop of the turbine at a wind speed.

    Parameters
    ----------
    loop : str
        ``"torque-speed"`` (T_g → ω, below rated), ``"pitch-speed"``
        (β → ω) or ``"torque-power"`` (T_g → P_e), above rated.
    v : float
        Wind speed (m/s) of the operating point.
    method : str, optional
        ``"zn-ultimate"`` (default; Ku, Tu of the loop with its lags),
        ``"zn-step"`` (reaction curve on an FOPDT fit of the step response
        of plant × lags), ``"pole-placement"`` (speed loops, PI only) or
        ``"simc"`` (P or PI, on the FOPDT fit).
    kind : str, optional
        ``"P"``, ``"PI"`` (default) or ``"PID"``.
    lags : str or LoopLags, optional
        ``"default"`` (:func:`windctl.design.lags.default_lags`), ``"none"``, a
        :func:`windctl.design.lags.parse_lags` string or a LoopLags.
    turbine : TurbineParams, optional
        Turbine; default the paper's.
    omega_ref : float, optional
        Speed held above rated (rad/s).
    analysis : str, optional
        ``"sampled"`` (default when the lags have a sample period): Ku, Tu,
        margins and stability of the discrete loop (ZOH, delays as z⁻ᵏ,
        windctl's discrete PI); ``"continuous"`` (default without a
        sample period): of G(s)H(s) with Padé delays, a crossover at or
        above Nyquist refused.  The FOPDT fit of ``zn-step``/``simc`` is
        always made on the continuous model (it needs the delay).
    min_gain_margin, min_phase_margin : float, optional
        The rules the tuned loop's margins are held to (factor and deg;
        default :data:`MIN_GAIN_MARGIN` = 2 and :data:`MIN_PHASE_MARGIN`
        = 30°): below either, ``result.margin_warning`` says so and, with
        `warn`, a :class:`MarginWarning` is issued.
    warn : bool, optional
        Issue the :class:`MarginWarning` (default True; False for a
        caller that reports the margins itself).
    **method_options
        ``zn-step``, ``simc``: ``model`` (``"linear"`` default, or
        ``"nonlinear"``: the step on the nonlinear block), ``amplitude``
        (of the nonlinear step, default 0.1 % of T_g0 or 0.05°: a 1 %
        torque step at 8 m/s already moves K by 1.5 % and, with
        L/T ≈ 0.003, halves the fitted L), ``t_final`` (s);
        ``simc``: ``tau_c`` (s, default L).  ``pole-placement``:
        ``zeta`` (default 0.7) and ``omega_n`` (default 0.5 rad/s: faster
        than the open-loop pole B/J_t ≈ 0.06–0.14 rad/s and the 0.27 rad/s
        wind harmonic, a decade below the lags).

    Returns
    -------
    result : TuningResult

    Raises
    ------
    ValueError
        For an unknown loop, method, kind, option, lag or analysis, a kind
        the method does not support, a wind speed outside the loop's
        region (torque-speed: cut-in <= V < rated; pitch-speed: above
        rated; torque-power: at or above rated) or a point outside the
        model's domain.
    NoPhaseCrossoverError
        ``zn-ultimate`` on a loop without lags, or (continuous analysis)
        whose phase crossover is at or above Nyquist.

    Warns
    -----
    MarginWarning
        If the gain or phase margin is below its rule (with `warn`).

    Examples
    --------
    >>> r = windctl.design.tuning.tune_loop("torque-speed", 8.0, warn=False)
    >>> r.analysis, r.gains.Kp > 0 and r.stable, round(r.Tu, 4)
    ('sampled', True, 0.1516)
    >>> r.margin_warning
    'gain margin 1.47 < 2 and phase margin 11.1 deg < 30 deg'
    """
    min_gm = check_positive("min_gain_margin", min_gain_margin)
    min_pm = check_positive("min_phase_margin", min_phase_margin)
    warn = check_bool("warn", warn)
    check_choice("loop", loop, tuple(LOOPS))
    check_choice("method", method, METHODS)
    check_choice("kind", kind, KINDS)
    if kind not in _METHOD_KINDS[method]:
        raise ValueError(f"method {method!r} supports kind "
                         + ", ".join(map(repr, _METHOD_KINDS[method]))
                         + f", not {kind!r}")
    opts = _options(method, method_options)
    p = load_turbine(turbine)
    if isinstance(lags, str):
        lags = parse_lags(lags, loop)
    elif not isinstance(lags, LoopLags):
        raise ValueError("lags must be 'default', 'none', a key=value "
                         f"string or a LoopLags, got {lags!r}")
    if method in ("zn-step", "simc") and lags.is_empty and (
            method == "zn-step" or opts["tau_c"] is None):
        raise ValueError(
            f"{method} needs a delay: the bare linearised plant has none "
            "(its FOPDT fit gives L = 0 and infinite gains); add a "
            "sampling/ZOH delay, an actuator lag or a pure delay (--lags "
            "default)" + (", or give tau_c" if method == "simc" else ""))
    analysis = lags.check_analysis(analysis)
    row = linear_schedule([p.check_wind(v, "V")], p, omega_ref)[0]
    op = row.op
    _check_region(loop, op, p)
    G = plant_transfer_function(loop, op, p)
    sgn = float(np.sign(np.real(G.dcgain())))
    if sgn == 0:
        raise ValueError(f"the {loop} plant has zero DC gain at V = {v:g} "
                         "m/s: its sign cannot be normalised")
    H = lags.transfer_function()
    G_n = sgn * G
    L_open = lags.open_loop(G_n, analysis)
    Ku = Tu = K = L = T = None
    if method == "zn-ultimate":
        nyquist = (math.pi / lags.sample_period if analysis == "continuous"
                   and lags.sample_period is not None else None)
        Ku, Tu, _ = ultimate_gain(L_open, max_frequency=nyquist)
        gains_n = ziegler_nichols_ultimate(Ku, Tu, kind)
    elif method in ("zn-step", "simc"):
        K, L, T = _fit(loop, op, p, G_n, H, sgn, opts)
        gains_n = (ziegler_nichols_step(K, L, T, kind) if method == "zn-step"
                   else simc_pi(K, L, T, opts["tau_c"], kind))
    else:
        if loop == "torque-power":
            raise ValueError("pole-placement is for the first-order speed "
                             "loops 'torque-speed' and 'pitch-speed', not "
                             "'torque-power'")
        b = row.b_torque if loop == "torque-speed" else row.b_pitch
        # standard gains (e = r - y) on G, so sign(G(0))* them on G_n
        gains_n = pole_placement_pi(row.A, b, opts["zeta"],
                                    opts["omega_n"]).scaled(sgn)
    res = _result(loop, row.v, method, kind, analysis, op, G, lags, -sgn,
                  gains_n, L_open, Ku, Tu, K, L, T)
    note = margin_shortfall(res.gain_margin, res.phase_margin, min_gm,
                            min_pm)
    if note is None:
        return res
    if warn:
        warnings.warn(f"the tuned {loop} loop at V = {res.v:g} m/s "
                      f"({method} {kind}) has {note}: expect a poorly "
                      "damped loop", MarginWarning, stacklevel=2)
    return replace(res, margin_warning=note)


def _check_region(loop, op, p):
    """Refuse a wind speed outside the region where the loop acts (the
    operating envelope is checked before, :meth:`TurbineParams.check_wind`;
    the rated wind speed to 4 decimals, so that a wind just below it does
    not read as equal)."""
    if op.region not in _LOOP_REGIONS[loop]:
        v_rated = rated_wind_speed(p)
        where = ("below rated wind, cut-in "
                 f"{p.v_cut_in:g} <= V < {v_rated:.4f} m/s"
                 if loop == "torque-speed" else
                 f"at or above rated wind, V >= {v_rated:.4f} m/s")
        raise ValueError(
            f"the {loop} loop acts {where}; V = {op.v:g} m/s is in region "
            f"{op.region} ({REGION_NAMES[op.region]})")


def _closed_loop_stable(cl):
    poles = cl.poles()
    if cl.isdtime(strict=True):
        return bool(np.all(np.abs(poles) < 1.0))
    return bool(np.all(poles.real < 0))


def _result(loop, v, method, kind, analysis, op, G, lags, sigma, gains_n,
            L_open, Ku, Tu, K, L, T):
    C = (gains_n.sampled_transfer_function(lags.sample_period)
         if analysis == "sampled" else gains_n.transfer_function())
    Lt = L_open * C
    gm, pm, dm, wgc = loop_margins(Lt)
    cl = ct.feedback(Lt, 1)
    stable = _closed_loop_stable(cl)
    rise = over = settle = None
    if stable:
        info = ct.step_info(cl)
        rise, over, settle = (float(info[k]) for k in
                              ("RiseTime", "Overshoot", "SettlingTime"))
        if cl.isdtime(strict=True) and rise < cl.dt:
            rise = float(cl.dt)     # within one sample: its resolution
    return TuningResult(
        loop=loop, v=v, method=method, kind=kind, analysis=analysis, op=op,
        plant=G, lags=lags,
        sign=sigma, gains=gains_n.scaled(sigma), Ku=Ku, Tu=Tu, K=K, L=L,
        T=T, gain_margin=float(gm), phase_margin=float(pm),
        delay_margin=dm, crossover_frequency=float(wgc), stable=stable,
        rise_time=rise, overshoot=over, settling_time=settle, loop_tf=Lt)
