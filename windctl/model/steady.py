"""The steady state of any turbine, cut-in to cut-out.

At a steady point (signals on the rotor shaft, pitch in degrees)

    T_t(ω, V, β) = K_t ω + T_g,      P_e = η T_g ω,

with T_t = ½ ρ π R³ V² Cp(λ, β)/λ and λ = R ω / V.  The regions
(:data:`REGIONS`), with β_f = ``pitch_min`` the fine pitch, λ_opt and
Cp_max of :func:`optimal_tip_speed_ratio` at β_f and
ω_s = clip(λ_opt V / R, ω_min, ω_rated):

``"1.5"``  ω = ω_min > λ_opt V / R, β = β_f (minimum speed);
``"2"``    ω = λ_opt V / R, β = β_f: Cp = Cp_max (below rated);
``"2.5"``  the transition to rated, β = β_f: either ω = ω_rated with
           P_e < P_rated (rated speed reached first, NREL 5MW), or ω
           between λ_opt V / R and ω_rated with P_e = P_rated (rated power
           reached first, the paper's turbine);
``"3"``    ω = ω_rated, T_g = P_rated / (η ω_rated), β on the feathering
           branch (above the pitch of largest power).

The roots are found with :func:`scipy.optimize.brentq` on bracketed
intervals: Cp(λ, β) is not monotonic in β (on the paper's surface the
maximum over β at λ_opt = 8.524 is at β = 0, the global peak is
Cp = 0.4995 at β ≈ 1.51°, λ ≈ 11.04: :func:`max_power_coefficient`), so a
bracket is what picks the feathering root.  The aerodynamics are those of
the simulations (:func:`windctl.model.turbine.aero_state`, the kernels);
outside a rotor table's λ or β range a
:class:`windctl.ModelDomainError` propagates.  The operating points are
checked against :func:`control.find_operating_point` in the tests.
"""

import functools
import math
from dataclasses import dataclass, asdict, replace

import numpy as np
from scipy.optimize import brentq, minimize, minimize_scalar

from .._checks import (check_finite, check_positive, check_real,
                       InputTypeError, ModelDomainError)
from .rotor import AnalyticSurface, TableSurface
from .turbine import aero_state, load_turbine

__all__ = ["REGIONS", "REGION_NAMES", "MAX_WIND_SPEED", "GRID_PITCH_TOLERANCE",
           "optimal_tip_speed_ratio", "surface_maximum", "surface_optimum",
           "grid_optimum", "max_power_coefficient", "region2_gain",
           "rated_wind_speed", "region2_speed", "OperatingPoint",
           "operating_point",
           "operating_points"]

#: Region labels of :class:`OperatingPoint`, from cut-in to cut-out.
REGIONS = ("1.5", "2", "2.5", "3")
#: What each region is.
REGION_NAMES = {"1.5": "minimum speed", "2": "below rated",
                "2.5": "transition to rated", "3": "above rated"}

#: Strongest wind (m/s) of an operating point: beyond any turbine's
#: operating range (cut-out is ≈ 25 m/s); the paper's turbine runs out of
#: pitch near 40 m/s already, and a wind of 1e200 would overflow P_t ∝ V³.
MAX_WIND_SPEED = 100.0
_XTOL = 1e-12
#: A pitch (deg) within this of a pitch of a rotor table's grid is that
#: grid pitch for :func:`grid_optimum` and :func:`surface_optimum`: a fine
#: pitch given in radians in another file (BAR_10's −0.01745 rad is
#: −0.99981°) must not move λ_opt off the grid's optimum.
GRID_PITCH_TOLERANCE = 1e-3
_LAMBDA_SEARCH = (0.1, 30.0)     # for surfaces with an open λ range
_EDGE = 1e-6                     # a search's optimum this close to its bound


def _lambda_bounds(surface, beta):
    lo, hi = surface.lambda_range
    if math.isinf(hi):           # an analytic surface: open range
        lo = max(_LAMBDA_SEARCH[0], lo)
        coeffs = getattr(surface, "coeffs", None)
        if coeffs is not None:   # the analytic Cp is singular at λ = −x1 β
            lo = max(lo, -coeffs.x1 * beta + 0.1)
        hi = _LAMBDA_SEARCH[1]
    return lo, hi


def surface_maximum(surface, beta=0.0):
    """Tip-speed ratio of largest Cp of a surface at a fixed pitch: the
    continuous maximum.

    On an open λ range (the analytic surface) a bounded
    :func:`scipy.optimize.minimize_scalar` over λ in (0.1, 30); on a
    table's closed range a grid of 2001 points brackets the maximum
    first.  xatol 1e-10.

    Parameters
    ----------
    surface : RotorSurface
    beta : float
        Pitch (deg), default 0.

    Returns
    -------
    lambda_opt, cp_max : float

    Raises
    ------
    ModelDomainError
        If `beta` is outside the surface's range, or, on an open λ range,
        the surface has no maximum over λ at that pitch (the largest Cp of
        the search lies on its bound: the paper's analytic surface beyond
        ≈ 53.5°, where Cp falls with λ from λ = 0.1 on).

    Examples
    --------
    >>> lam, cpm = surface_maximum(windctl.model.turbine.load_turbine(
    ...     "nrel-5mw").surface)
    >>> round(lam, 3), round(cpm, 5)     # the spline's maximum
    (7.643, 0.46603)
    >>> surface_maximum(windctl.model.turbine.load_turbine(
    ...     "paper-600kw").surface, 60.0)
    Traceback (most recent call last):
    ...
    windctl._checks.ModelDomainError: beta = 60.0 is outside the model's domain: the Cp surface has no maximum over λ in (0.1, 30) at this pitch (its largest Cp in that range, -0.0273, is at the bound λ = 0.1)
    """
    beta = float(check_finite("beta", beta))
    if isinstance(surface, (AnalyticSurface, TableSurface)):
        return _remembered_maximum(surface, beta)
    return _surface_maximum(surface, beta)      # a user's surface


def _surface_maximum(surface, beta):
    """:func:`surface_maximum` of a checked pitch."""
    lo, hi = _lambda_bounds(surface, beta)
    if not math.isinf(surface.lambda_range[1]):
        grid = np.linspace(lo, hi, 2001)
        k = int(np.argmax(surface.cp(grid, beta)))
        lo, hi = grid[max(k - 1, 0)], grid[min(k + 1, grid.size - 1)]
    res = minimize_scalar(lambda lam: -surface.cp(lam, beta),
                          bounds=(lo, hi), method="bounded",
                          options={"xatol": 1e-10})
    lam, cp = float(res.x), float(-res.fun)
    if math.isinf(surface.lambda_range[1]) and not (
            lo + _EDGE < lam < hi - _EDGE):
        raise ModelDomainError(
            "beta", beta, f"the Cp surface has no maximum over λ in "
            f"({lo:g}, {hi:g}) at this pitch (its largest Cp in that range, "
            f"{cp:.3g}, is at the bound λ = {lam:.3g})")
    return lam, cp


#: :func:`_surface_maximum` remembered per surface and pitch, for windctl's
#: own surfaces, which are immutable (an analytic one is keyed by its
#: coefficients, a table, with read-only arrays, by the object).
_remembered_maximum = functools.lru_cache(maxsize=1024)(_surface_maximum)


def grid_optimum(table, beta=0.0):
    """Brute force: the largest tabulated Cp in the column of pitch `beta`.

    Parameters
    ----------
    table : RotorTable
    beta : float
        A pitch of the table's grid (deg), to within
        :data:`GRID_PITCH_TOLERANCE`.

    Returns
    -------
    lambda_opt, cp_max : float
        The grid λ and Cp of the largest value in that column.

    Raises
    ------
    ValueError
        If `beta` is not one of the table's pitch angles.

    Examples
    --------
    >>> from windctl.model.rotor import read_rotor_table
    >>> from windctl.model.turbines import data_file
    >>> table = read_rotor_table(data_file("Cp_Ct_Cq.NREL5MW.txt"))
    >>> grid_optimum(table, 0.0)
    (7.5, 0.465861)
    >>> grid_optimum(table, -0.99981)     # BAR_10's -0.01745 rad: -1 deg
    (7.0, 0.464498)
    """
    j = _grid_column(table, beta)
    if j is None:
        raise ValueError(f"beta = {beta!r} deg is not a pitch of the table "
                         f"grid ({table.pitch[0]:g} ... {table.pitch[-1]:g}) "
                         f"to within {GRID_PITCH_TOLERANCE:g} deg")
    col = table.cp[:, j]
    i = int(np.argmax(col))
    return float(table.tsr[i]), float(col[i])


def _grid_column(table, beta):
    """Index of the grid pitch nearest `beta` if it is within
    :data:`GRID_PITCH_TOLERANCE`, else None."""
    j = int(np.argmin(np.abs(table.pitch - beta)))
    return j if abs(table.pitch[j] - beta) <= GRID_PITCH_TOLERANCE else None


def surface_optimum(surface, beta):
    """(λ_opt, Cp_max) of a surface at pitch `beta`: the table's grid
    optimum (:func:`grid_optimum`) if `beta` is a pitch of its grid (to
    within :data:`GRID_PITCH_TOLERANCE`), as
    ROSCO's tuning does (``Cp.TSR_opt``, ``Cp.max``), else the continuous
    maximum (:func:`surface_maximum`).

    The spline goes through the grid, so the steady state then sits on a
    table node and K = ½ρπR⁵Cp_max/λ_opt³ is NREL's (2.31055
    N·m/(rad/s)² on the NREL 5MW's generator shaft).  The spline's own
    maximum lies between nodes (λ 7.643, Cp 0.46603 for the NREL 5MW:
    0.04 % more power, K 5.5 % lower).

    Examples
    --------
    >>> surface_optimum(windctl.model.turbine.load_turbine(
    ...     "nrel-5mw").surface, 0.0)
    (7.5, 0.465861)
    """
    table = getattr(surface, "table", None)
    if table is not None and _grid_column(table, beta) is not None:
        return grid_optimum(table, beta)
    return surface_maximum(surface, beta)


def optimal_tip_speed_ratio(beta=None, turbine=None):
    """Tip-speed ratio that maximises Cp at a fixed pitch.

    Parameters
    ----------
    beta : float, optional
        Pitch angle (deg); default the turbine's fine pitch ``pitch_min``
        (0° for the paper's turbine).
    turbine : TurbineParams or str, optional
        Turbine (its Cp surface); default the paper's.

    Returns
    -------
    lambda_opt : float
        Optimal tip-speed ratio (:func:`surface_optimum`: a table's grid
        optimum at a grid pitch, else the continuous maximum).
    cp_max : float
        Cp at (lambda_opt, beta).

    Raises
    ------
    ValueError
        If beta is not finite, or ≤ −1° on the analytic surface (singular
        there).
    ModelDomainError
        If beta is outside a rotor table's pitch range.

    Examples
    --------
    >>> lam, cpm = windctl.optimal_tip_speed_ratio()
    >>> round(lam, 3), round(cpm, 4)
    (8.524, 0.4935)
    >>> windctl.optimal_tip_speed_ratio(turbine="nrel-5mw")
    (7.5, 0.465861)
    """
    p = load_turbine(turbine)
    beta = p.pitch_min if beta is None else check_real("beta", beta)
    if beta <= -1 and p.rotor is None:
        raise ValueError(f"beta must be > -1 deg on the analytic Cp "
                         f"surface (singular at -1 deg), got {beta}")
    return surface_optimum(p.surface, beta)


def max_power_coefficient(turbine=None):
    """Maximum of Cp(λ, β) over λ and β in the turbine's pitch range.

    Returns
    -------
    lambda_opt, beta_opt, cp_max : float
        Tip-speed ratio, pitch (deg) and Cp at the maximum.
    """
    p = load_turbine(turbine)
    surface = p.surface
    found = []
    for b in np.linspace(p.pitch_min, p.pitch_max, 91):
        try:
            lam, cp = surface_maximum(surface, b)
        except ModelDomainError:        # no maximum over λ at this pitch
            continue
        found.append((cp, lam, b))
    best = max(found)
    lam_lo, lam_hi = surface.lambda_range
    res = minimize(lambda z: -surface.cp(z[0], z[1]), x0=[best[1], best[2]],
                   bounds=[(max(0.5, lam_lo), min(30.0, lam_hi)),
                           (p.pitch_min, p.pitch_max)],
                   method="L-BFGS-B", options={"ftol": 1e-15, "gtol": 1e-12})
    return float(res.x[0]), float(res.x[1]), float(-res.fun)


def region2_gain(turbine=None, shaft="rotor"):
    """Region-2 torque gain K of T_g = K ω², K = ½ ρ π R⁵ Cp_max/λ_opt³.

    With λ_opt, Cp_max of :func:`optimal_tip_speed_ratio` at the fine
    pitch.  On the generator shaft K_g = K / N³ (T_g/N = K_g (N ω)²).  No
    efficiency: T_g is the mechanical torque that balances the aerodynamic
    one (ROSCO's ``vs_rgn2K`` with a 100 % gearbox efficiency).

    Parameters
    ----------
    turbine : TurbineParams or str, optional
        A turbine or a name/path for
        :func:`windctl.model.turbine.load_turbine`.
    shaft : {"rotor", "generator"}
        Rotor shaft (N·m/(rad/s)², default) or generator shaft.

    Returns
    -------
    K : float

    Examples
    --------
    >>> round(region2_gain("nrel-5mw", "generator"), 5)    # DISCON: 2.31055
    2.31055
    """
    t = load_turbine(turbine)
    if shaft not in ("rotor", "generator"):
        raise ValueError(f"shaft must be 'rotor' or 'generator', got "
                         f"{shaft!r}")
    lam, cpm = optimal_tip_speed_ratio(None, t)
    k = 0.5 * t.rho * np.pi * t.radius ** 5 * cpm / lam ** 3
    return k if shaft == "rotor" else k / t.gearbox_ratio ** 3


def _pe(t, omega, v, beta):
    """Electrical power η (T_t − K_t ω) ω at a steady point (W)."""
    _, tt, _ = aero_state(omega, v, beta, t)
    return t.generator_efficiency * (tt - t.damping * omega) * omega


def region2_speed(v, turbine=None, clip=True, lam_opt=None):
    """The region-2 speed λ_opt V / R (rad/s), by default clipped to
    [ω_min, ω_rated]: the steady speed of regions 1.5 to 2.5.

    Parameters
    ----------
    v : float or array_like
        Wind speed (m/s).
    turbine : TurbineParams or str, optional
    clip : bool
        Clip to [ω_min, ω_rated] (default True); False: the paper's
        reference λ_opt V / R itself.
    lam_opt : float, optional
        λ_opt if known (default :func:`optimal_tip_speed_ratio` at the
        fine pitch).

    Examples
    --------
    >>> round(region2_speed(8.0), 4), round(region2_speed(14.0), 4)
    (3.1496, 4.6)
    """
    t = load_turbine(turbine)
    lam = optimal_tip_speed_ratio(None, t)[0] if lam_opt is None else lam_opt
    w = lam * np.asarray(v, dtype=float) / t.radius
    if clip:
        w = np.clip(w, t.omega_min, t.omega_rated)
    return float(w) if np.ndim(w) == 0 else w


def rated_wind_speed(turbine=None):
    """Lowest wind speed at which the turbine reaches P_rated.

    The root of P_e(ω_s(V), V, β_f) = P_rated with ω_s the region-2 speed
    clipped to [ω_min, ω_rated] (P_e grows with V along it), searched from
    the wind at which the region-2 speed leaves ω_min (or cut-in) to
    cut-out.

    Returns
    -------
    v_rated : float
        m/s; 10.9 for the paper's turbine.

    Raises
    ------
    ValueError
        If P_rated is not reached between cut-in and cut-out.

    Examples
    --------
    >>> round(rated_wind_speed(), 2), round(rated_wind_speed("nrel-5mw"), 2)
    (10.9, 11.45)
    """
    t = load_turbine(turbine)
    lam, _ = optimal_tip_speed_ratio(None, t)

    def f(v):
        return _pe(t, region2_speed(v, t, lam_opt=lam), v, t.pitch_min) - t.power_rated
    # below the wind at which λ_opt V / R = ω_min the power is lower still
    lo = max(t.v_cut_in, t.omega_min * t.radius / lam)
    hi = t.v_cut_out
    if lo >= hi or f(lo) >= 0 or f(hi) < 0:
        raise ValueError(f"turbine {t.name!r} does not reach P_rated = "
                         f"{t.power_rated:g} W between cut-in "
                         f"{t.v_cut_in:g} m/s and cut-out {hi:g} m/s at the "
                         "fine pitch")
    return float(brentq(f, lo, hi, xtol=_XTOL))


@dataclass(frozen=True)
class OperatingPoint:
    """A steady operating point (rotor shaft, SI units, pitch in degrees).

    Attributes
    ----------
    v : float
        Wind speed (m/s).
    lam : float
        Tip-speed ratio.
    beta : float
        Pitch (deg).
    omega : float
        Rotor speed (rad/s).
    Tg : float
        Generator torque on the rotor shaft (N·m).
    Pe : float
        Electrical power η T_g ω (W).
    Pt : float
        Aerodynamic power (W).
    Tt : float
        Aerodynamic torque (N·m).
    cp : float
        Power coefficient.
    region : str
        One of :data:`REGIONS`.
    """

    v: float
    lam: float
    beta: float
    omega: float
    Tg: float
    Pe: float
    Pt: float
    Tt: float
    cp: float
    region: str

    def as_dict(self):
        """The point as a plain dict (for JSON or pandas)."""
        return asdict(self)


def _point(t, v, omega, beta, region):
    lam, tt, pt = aero_state(omega, v, beta, t)
    tg = tt - t.damping * omega
    return OperatingPoint(v=float(v), lam=float(lam), beta=float(beta),
                          omega=float(omega), Tg=float(tg),
                          Pe=float(t.generator_efficiency * tg * omega),
                          Pt=float(pt), Tt=float(tt),
                          cp=float(t.surface.cp(lam, beta)), region=region)


def _feathering_pitch(t, omega, v):
    """Pitch on the feathering branch where P_e = P_rated at `omega`, or
    None if no pitch of the range supplies P_rated there."""
    def f(b):
        return _pe(t, omega, v, b) - t.power_rated
    grid = np.linspace(t.pitch_min, t.pitch_max, 361)
    vals = _pe(t, np.full_like(grid, omega), np.full_like(grid, v),
               grid) - t.power_rated
    above = np.flatnonzero(vals >= 0)
    if above.size == 0:
        return None
    after = np.flatnonzero(vals[above[0]:] < 0)
    if after.size == 0:
        raise ValueError(
            f"at V = {v:g} m/s holding P_rated at omega = {omega:g} rad/s "
            f"needs more pitch than pitch_max = {t.pitch_max:g} deg")
    j = above[0] + after[0]
    if vals[j - 1] == 0:
        return float(grid[j - 1])
    return float(brentq(f, grid[j - 1], grid[j], xtol=_XTOL))


def operating_point(v, turbine=None, omega_ref=None, envelope=True):
    """The steady operating point at wind speed `v` (regions 1.5 to 3).

    Parameters
    ----------
    v : float
        Wind speed (m/s), > 0.
    turbine : TurbineParams or str, optional
        Turbine or a name/path for :func:`windctl.model.turbine.load_turbine`;
        default the paper's.
    omega_ref : float, optional
        Speed held above rated wind (rad/s); default
        ``turbine.omega_rated`` (4.6 rad/s for the paper's turbine).
    envelope : bool, optional
        Refuse a `v` outside the turbine's operating envelope [cut-in,
        cut-out] (:meth:`TurbineParams.check_wind`; default True); False
        for a sample of a simulated wind (a run's initial point).

    Returns
    -------
    op : OperatingPoint
        At the point dω/dt = 0, i.e. T_t = K_t ω + T_g.

    Raises
    ------
    ValueError
        If v ≤ 0 or v > :data:`MAX_WIND_SPEED`, if `v` is outside the
        operating envelope (with `envelope`), if holding P_rated needs
        more pitch than ``turbine.pitch_max`` or more torque than
        ``turbine.torque_max``.
    ModelDomainError
        If the point leaves the rotor surface's λ or β range.

    Examples
    --------
    >>> op = windctl.operating_point(16.0)
    >>> op.region, round(op.beta, 1), round(op.Tg / 1e3, 1)
    ('3', 21.3, 130.4)
    >>> op = windctl.operating_point(18.0, "nrel-5mw")
    >>> op.region, round(op.beta, 2), round(op.Pe / 1e6, 3)
    ('3', 14.8, 5.0)
    """
    t = load_turbine(turbine)
    v = check_positive("v", v)
    if v > MAX_WIND_SPEED:
        raise ValueError(f"v = {v:g} m/s is above MAX_WIND_SPEED = "
                         f"{MAX_WIND_SPEED:g} m/s (beyond any turbine's "
                         "operating range)")
    if envelope:
        t.check_wind(v, "v")
    if omega_ref is not None:
        w_ref = check_positive("omega_ref", omega_ref)
        if w_ref != t.omega_rated:
            t = replace(t, omega_rated=w_ref)
    lam_opt, _ = optimal_tip_speed_ratio(None, t)
    w_free = lam_opt * v / t.radius
    w_s = region2_speed(v, t, lam_opt=lam_opt)
    if _pe(t, w_s, v, t.pitch_min) < t.power_rated:
        region = ("1.5" if w_free < t.omega_min else
                  "2" if w_free <= t.omega_rated else "2.5")
        op = _point(t, v, w_s, t.pitch_min, region)
    else:
        beta = _feathering_pitch(t, t.omega_rated, v)
        if beta is not None:
            op = _point(t, v, t.omega_rated, beta, "3")
        else:
            def f(w):
                return _pe(t, w, v, t.pitch_min) - t.power_rated
            lo, hi = sorted((w_s, t.omega_rated))
            if abs(f(w_s)) <= 1e-9 * t.power_rated:
                # at the rated wind speed itself (to round-off): the
                # region-2 point already gives P_rated
                op = _point(t, v, w_s, t.pitch_min, "2.5")
            elif f(lo) * f(hi) > 0:
                raise ValueError(
                    f"no operating point at V = {v:g} m/s with omega_ref = "
                    f"{t.omega_rated:g} rad/s: P_rated is not reachable "
                    f"between {lo:.4g} and {hi:.4g} rad/s at the fine pitch")
            else:
                w = brentq(f, lo, hi, xtol=_XTOL)
                op = _point(t, v, w, t.pitch_min, "2.5")
    if op.Tg > t.torque_max * (1 + 1e-12):
        raise ValueError(
            f"the operating point at V = {v:g} m/s needs Tg = {op.Tg:.6g} "
            f"N*m > torque_max = {t.torque_max:.6g} N*m")
    return op


def operating_points(v=None, turbine=None, omega_ref=None, step=1.0):
    """:func:`operating_point` at each wind speed of `v` (list).

    Parameters
    ----------
    v : float or array_like, optional
        Wind speeds (m/s); default cut-in to cut-out by `step`.
    turbine, omega_ref
        As :func:`operating_point`.
    step : float
        Step of the default grid (m/s), default 1.

    Raises
    ------
    ValueError
        As :func:`operating_point`, or if `v` is not a number or a 1-D
        sequence of numbers (strings are refused).
    """
    t = load_turbine(turbine)
    if v is None:
        step = check_positive("step", step)
        n = int(np.floor((t.v_cut_out - t.v_cut_in) / step + 1e-9)) + 1
        v = t.v_cut_in + step * np.arange(n)
    arr = np.asarray(v)
    if arr.dtype.kind not in "iuf" or arr.ndim > 1:
        got = f"shape {arr.shape}" if arr.ndim > 1 else repr(v)
        raise InputTypeError(
            f"v must be a wind speed or a 1-D sequence of them (m/s), got "
            f"{got}")
    return [operating_point(float(x), t, omega_ref)
            for x in np.atleast_1d(check_finite("v", arr))]
