"""Gain schedule of the baseline's pitch PI: pole placement per point.

At each region-3 operating point of :func:`windctl.model.steady.operating_point`
the rotor speed, linearised on the rotor shaft, is

    J Δω̇ = (∂T_t/∂ω − K_t − ∂T_g/∂ω) Δω + (∂T_t/∂β) Δβ,
    Δω̇ = A Δω + B Δβ,

with J = J_r + N² J_g, ∂T_g/∂ω = −P_rated/(η ω²) for the constant-power
torque law T_g = P_rated/(η ω) and 0 for constant torque, so

    A = (∂T_t/∂ω − K_t + P_rated/(η ω_rated²))/J    (constant power)
    B = (∂T_t/∂β)/J                                 (per degree, < 0).

ROSCO's ``second_order_PI`` (error e = r − y) places the closed-loop
poles at s² + 2ζω_n s + ω_n²: Kp = (2ζω_n + A)/B, Ki = ω_n²/B
(:func:`windctl.design.tuning.pole_placement_pi`).  windctl's PI block uses
**e = y − y*** (``windctl.control.pi``): its gains are the negatives,
positive here (more pitch slows the rotor).  In ROSCO's DISCON units
(rad of pitch per rad/s of generator speed, e = r − y) they are
−Kp π/(180 N), −Ki π/(180 N): :meth:`PitchSchedule.rosco_gains`.

Differences from ROSCO's toolbox (``Controller.tune_controller``), all
deliberate: the operating pitch is the steady state of the torque law
(P_e = P_rated), not ROSCO's constant aerodynamic power; ∂Cp/∂β is the
spline's exact derivative, not 1-degree finite differences of the grid;
the constant-power term carries η (the linearisation of the torque law
used here; ROSCO omits it); and A, B are exact at each point
(``fit="linear"`` reproduces ROSCO's straight-line fit over wind speed).
For the NREL 5MW on ROSCO's winds with ``fit="linear"`` the gains are
within 2.5 % of its DISCON table (``tests/test_schedule.py``).
"""

from dataclasses import dataclass

import numpy as np

from .._checks import check_finite, check_positive, check_choice
from ..model.linear import plant_damping, torque_sensitivities
from ..model.steady import operating_point, rated_wind_speed
from ..model.turbine import load_turbine
from .tuning import check_zeta, pole_placement_pi

__all__ = ["PitchSchedule", "pitch_gain_schedule", "TORQUE_LAWS", "FITS"]

TORQUE_LAWS = ("constant-power", "constant-torque")
FITS = ("none", "linear")


@dataclass(frozen=True, eq=False)
class PitchSchedule:
    """A pitch-PI gain schedule over region-3 operating points.

    Arrays (one entry per wind speed); gains of windctl's PI block
    (e = ω − ω_ref on the rotor shaft, pitch in degrees).

    Attributes
    ----------
    turbine : str
        Turbine name.
    v : ndarray
        Wind speeds (m/s).
    beta : ndarray
        Steady pitch (deg), the scheduling variable.
    omega : ndarray
        Rotor speed (rad/s), ω_rated.
    A : ndarray
        Linearised rotor pole (1/s).
    B : ndarray
        Pitch input gain (rad/s² per degree).
    Kp : ndarray
        Proportional gain, deg per rad/s.
    Ki : ndarray
        Integral gain, deg per rad.
    zeta, omega_n : float
        Requested damping ratio and natural frequency (rad/s).
    torque_law, fit : str
        As passed to :func:`pitch_gain_schedule`.
    gearbox_ratio : float
        N, for :meth:`rosco_gains`.
    """

    turbine: str
    v: np.ndarray
    beta: np.ndarray
    omega: np.ndarray
    A: np.ndarray
    B: np.ndarray
    Kp: np.ndarray
    Ki: np.ndarray
    zeta: float
    omega_n: float
    torque_law: str
    fit: str
    gearbox_ratio: float

    def rosco_gains(self):
        """(Kp, Ki) in ROSCO's DISCON units and sign: rad of pitch per
        rad/s of generator speed (Kp, s) and per rad (Ki), e = r − y,
        negative (``PC_GS_KP``, ``PC_GS_KI``)."""
        scale = -np.pi / 180.0 / self.gearbox_ratio
        return self.Kp * scale, self.Ki * scale

    def gains_at(self, beta):
        """(Kp, Ki) at pitch `beta` (deg), linear in β between the points
        (the schedule as a controller looks it up).

        Raises
        ------
        ValueError
            If `beta` is outside the schedule's pitch range.
        """
        beta = check_finite("beta", beta)
        if np.any(beta < self.beta[0]) or np.any(beta > self.beta[-1]):
            raise ValueError(f"beta = {beta!r} deg is outside the "
                             f"schedule's [{self.beta[0]:g}, "
                             f"{self.beta[-1]:g}] deg")
        return (np.interp(beta, self.beta, self.Kp),
                np.interp(beta, self.beta, self.Ki))

    def rows(self):
        """One dict per point (SI; ``Kp_rosco``, ``Ki_rosco`` in DISCON
        units), for JSON, CSV or pandas."""
        kpr, kir = self.rosco_gains()
        return [dict(v=float(self.v[i]), beta=float(self.beta[i]),
                     omega=float(self.omega[i]), A=float(self.A[i]),
                     B=float(self.B[i]), Kp=float(self.Kp[i]),
                     Ki=float(self.Ki[i]), Kp_rosco=float(kpr[i]),
                     Ki_rosco=float(kir[i]))
                for i in range(self.v.size)]


def pitch_gain_schedule(turbine="nrel-5mw", v=None, zeta=0.7, omega_n=0.6,
                        torque_law="constant-power", fit="none", step=1.0):
    """Pole-placement gains of the pitch PI at region-3 operating points.

    Parameters
    ----------
    turbine : TurbineParams or str
        A turbine or a name/path for :func:`windctl.model.turbines.load_turbine`.
    v : array_like, optional
        Wind speeds (m/s), each in region 3; default the multiples of
        `step` above the rated wind speed, up to cut-out.
    zeta : float
        Closed-loop damping ratio, default 0.7 (ROSCO's NREL 5MW tuning).
    omega_n : float
        Closed-loop natural frequency (rad/s), default 0.6.
    torque_law : {"constant-power", "constant-torque"}
        Region-3 torque law; constant power adds P_rated/(η ω² J) to A.
    fit : {"none", "linear"}
        ``"linear"`` replaces A and B by straight lines fitted over `v`
        (ROSCO's ``linearize=True``) before the gains are computed.
    step : float
        Default wind-speed grid step (m/s), default 1.

    Returns
    -------
    schedule : PitchSchedule
        Sorted by wind speed (so by pitch).

    Raises
    ------
    ValueError
        If a wind speed is not in region 3, zeta or omega_n ≤ 0, a
        choice is unknown, or fewer than two points are given with
        ``fit="linear"``.

    Examples
    --------
    >>> s = pitch_gain_schedule("nrel-5mw", v=[12.0, 18.0, 24.0])
    >>> [round(float(b), 2) for b in s.beta]
    [3.64, 14.8, 21.94]
    >>> [round(float(k), 1) for k in s.Kp]            # deg per rad/s (rotor)
    [153.8, 32.9, 13.8]
    """
    t = load_turbine(turbine)
    zeta = check_zeta(zeta)
    omega_n = check_positive("omega_n", omega_n)
    check_choice("torque_law", torque_law, TORQUE_LAWS)
    check_choice("fit", fit, FITS)
    if v is None:
        step = check_positive("step", step)
        v_r = rated_wind_speed(t)
        first = np.floor(v_r / step + 1e-9) * step + step
        v = np.arange(first, t.v_cut_out + 1e-9 * step, step)
        if v.size == 0:
            raise ValueError(
                f"step = {step:g} m/s leaves no wind speed to schedule "
                f"between rated {v_r:.4g} m/s and cut-out "
                f"{t.v_cut_out:g} m/s (the first would be {first:g} m/s): "
                "a smaller step")
    v = np.sort(np.atleast_1d(check_finite("v", v)).astype(float))
    if v.size == 0:
        raise ValueError("no wind speed above rated to schedule")
    ops = [operating_point(float(x), t) for x in v]
    below = [op for op in ops if op.region != "3"]
    if below:
        raise ValueError(f"V = {below[0].v:g} m/s is in region "
                         f"{below[0].region}, not 3 (rated wind speed "
                         f"{rated_wind_speed(t):.4g} m/s): the pitch "
                         "schedule is for region 3")
    j = t.inertia
    A = np.empty(v.size)
    B = np.empty(v.size)
    for i, op in enumerate(ops):
        s = torque_sensitivities(op, t)
        extra = (t.power_rated / (t.generator_efficiency * op.omega ** 2)
                 if torque_law == "constant-power" else 0.0)
        A[i] = (extra - plant_damping(op, t, s)) / j
        B[i] = s.dTt_dbeta / j
    if fit == "linear":
        if v.size < 2:
            raise ValueError("fit='linear' needs at least two wind speeds")
        A = np.polyval(np.polyfit(v, A, 1), v)
        B = np.polyval(np.polyfit(v, B, 1), v)
    kp = np.empty(v.size)
    ki = np.empty(v.size)
    for i in range(v.size):
        g = pole_placement_pi(A[i], B[i], zeta, omega_n)   # e = r - y
        kp[i], ki[i] = -g.Kp, -g.Ki                          # e = y - r
    return PitchSchedule(
        turbine=t.name, v=v, beta=np.array([op.beta for op in ops]),
        omega=np.array([op.omega for op in ops]), A=A, B=B, Kp=kp, Ki=ki,
        zeta=zeta, omega_n=omega_n, torque_law=torque_law, fit=fit,
        gearbox_ratio=t.gearbox_ratio)
