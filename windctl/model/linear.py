"""Linearisation of the turbine at a steady operating point.

Around an :class:`~windctl.model.steady.OperatingPoint` the one-mass model
J_t ω̇ = T_t(ω, V, β) − K_t ω − T_g becomes, in deviations,

    J_t δω̇ = −B δω − δT_g + (∂T_t/∂β) δβ + (∂T_t/∂V) δV,
    B = K_t − ∂T_t/∂ω,

a first-order plant with pole −B/J_t.  The partial derivatives of
T_t = ½ ρ π R³ V² Cp(λ, β)/λ, λ = R ω/V, are written out in closed form
(:func:`torque_sensitivities`) from the analytic Cp surface of
:mod:`windctl.model.aero`; :func:`linearize_turbine` linearises the nonlinear
block with :func:`control.linearize` instead, and the tests check one
against the other and both against finite differences.

The pitch derivative is **per degree**, as β enters the Cp formula.
"""

import dataclasses
from dataclasses import dataclass

import numpy as np
import control as ct

from .._checks import check_choice, check_finite
from .steady import OperatingPoint, operating_point
from .turbine import load_turbine, steady_structure_state
from .turbine import turbine_system
from .structure import STRUCTURES

__all__ = ["TorqueSensitivities", "torque_sensitivities",
           "linearize_turbine", "plant_transfer_function", "LinearPoint",
           "linear_schedule", "system_name", "plant_damping", "LOOPS",
           "Mode", "modes", "linearize_structure"]

#: The single-loop plants: (input, output) of each loop.
LOOPS = {"torque-speed": ("Tg", "omega"),
         "pitch-speed": ("beta", "omega"),
         "torque-power": ("Tg", "Pe")}


@dataclass(frozen=True)
class TorqueSensitivities:
    """Partial derivatives of the aerodynamic torque at a point.

    Attributes
    ----------
    dcp_dlam : float
        ∂Cp/∂λ (dimensionless).
    dcp_dbeta : float
        ∂Cp/∂β (1/deg).
    dTt_domega : float
        ∂T_t/∂ω (N·m·s/rad); negative on the stable side of the Cp curve.
    dTt_dbeta : float
        ∂T_t/∂β (N·m/deg); negative on the feathering branch.
    dTt_dv : float
        ∂T_t/∂V (N·m·s/m).
    """

    dcp_dlam: float
    dcp_dbeta: float
    dTt_domega: float
    dTt_dbeta: float
    dTt_dv: float


def _check_point(op):
    if not isinstance(op, OperatingPoint):
        raise TypeError("op must be an OperatingPoint (windctl."
                        f"operating_point), got {type(op).__name__}")
    return op


def torque_sensitivities(op, turbine=None):
    """Closed-form ∂T_t/∂ω, ∂T_t/∂β and ∂T_t/∂V at an operating point.

    With k = ½ ρ π R³, T_t = k V² Cp/λ and λ = R ω/V:

    * ∂T_t/∂ω = k V R (λ ∂Cp/∂λ − Cp)/λ²
    * ∂T_t/∂β = k V² (∂Cp/∂β)/λ          (per degree)
    * ∂T_t/∂V = k V (3 Cp − λ ∂Cp/∂λ)/λ

    Parameters
    ----------
    op : OperatingPoint
        The point (from :func:`windctl.operating_point`).
    turbine : TurbineParams, optional
        Turbine; default the paper's.  Must be the one `op` was computed
        for.

    Returns
    -------
    sens : TorqueSensitivities

    Examples
    --------
    >>> op = windctl.operating_point(8.0)
    >>> s = windctl.model.linear.torque_sensitivities(op)
    >>> abs(s.dcp_dlam) < 1e-9          # λ_opt: Cp is flat in λ
    True
    >>> round(s.dTt_domega)             # N·m·s/rad
    -24191
    """
    p = load_turbine(turbine)
    op = _check_point(op)
    lam, beta, v = op.lam, op.beta, op.v
    dcl, dcb = p.surface.gradient(lam, beta)
    k = 0.5 * p.rho * np.pi * p.radius ** 3
    return TorqueSensitivities(
        dcp_dlam=float(dcl), dcp_dbeta=float(dcb),
        dTt_domega=float(k * v * p.radius * (lam * dcl - op.cp) / lam ** 2),
        dTt_dbeta=float(k * v ** 2 * dcb / lam),
        dTt_dv=float(k * v * (3 * op.cp - lam * dcl) / lam))


def linearize_turbine(op, turbine=None):
    """The turbine block linearised at an operating point.

    :func:`control.linearize` (forward differences, ``copy_names=True``)
    of :func:`windctl.turbine_system` at x = ω₀, u = (V₀, T_g0, β₀).

    Parameters
    ----------
    op : OperatingPoint
        The point.
    turbine : TurbineParams, optional
        Turbine; default the paper's.

    Returns
    -------
    sys : control.StateSpace
        Inputs ``v``, ``Tg``, ``beta``; state ``omega``; outputs ``omega``,
        ``Pe``, ``Pt``, ``Tt``, ``lambda`` (deviations, SI units, pitch in
        degrees).

    Examples
    --------
    >>> lin = windctl.model.linear.linearize_turbine(windctl.operating_point(8.0))
    >>> lin.input_labels, lin.state_labels
    (['v', 'Tg', 'beta'], ['omega'])
    """
    p = load_turbine(turbine)
    op = _check_point(op)
    return ct.linearize(turbine_system(p), [op.omega], [op.v, op.Tg, op.beta],
                        copy_names=True)


def plant_damping(op, turbine=None, sens=None):
    """B = K_t − ∂T_t/∂ω (N·m·s/rad): the speed loop's plant is
    1/(J s + B), its pole A = −B/J.

    Examples
    --------
    >>> round(plant_damping(windctl.operating_point(8.0)))
    24591
    """
    p = load_turbine(turbine)
    sens = torque_sensitivities(op, p) if sens is None else sens
    return p.damping - sens.dTt_domega


def plant_transfer_function(loop, op, turbine=None):
    """Transfer function of one single-loop plant at an operating point.

    =================  ============  =====================================
    loop               unit          transfer function
    =================  ============  =====================================
    ``torque-speed``   rad/s / N·m   T_g → ω: −1/(J s + B)
    ``pitch-speed``    rad/s / deg   β → ω: (∂T_t/∂β)/(J s + B)
    ``torque-power``   W / N·m       T_g → P_e: η (ω₀ − T_g0/(J s + B))
    =================  ============  =====================================

    with B = K_t − ∂T_t/∂ω (closed form, :func:`torque_sensitivities`)
    and η the generator efficiency; the last one linearises
    P_e = η T_g ω.  The other inputs are held at
    the point (no pitch loop in ``torque-power``).

    Parameters
    ----------
    loop : str
        One of :data:`LOOPS`.
    op : OperatingPoint
        The point.
    turbine : TurbineParams, optional
        Turbine; default the paper's.

    Returns
    -------
    G : control.TransferFunction
        SISO, with the loop's input and output names.

    Raises
    ------
    ValueError
        If `loop` is unknown (the message lists the allowed loops).

    Examples
    --------
    >>> op = windctl.operating_point(8.0)
    >>> G = windctl.model.linear.plant_transfer_function("torque-speed", op)
    >>> G.input_labels, G.output_labels
    (['Tg'], ['omega'])
    >>> float(G.poles()[0].real) < 0
    True
    """
    check_choice("loop", loop, tuple(LOOPS))
    p = load_turbine(turbine)
    op = _check_point(op)
    sens = torque_sensitivities(op, p)
    J, B = p.inertia, plant_damping(op, p, sens)
    if loop == "torque-speed":
        num, den = [-1.0], [J, B]
    elif loop == "pitch-speed":
        num, den = [sens.dTt_dbeta], [J, B]
    else:
        eta = p.generator_efficiency
        num, den = [eta * op.omega * J, eta * (op.omega * B - op.Tg)], [J, B]
    u, y = LOOPS[loop]
    return ct.tf(num, den, inputs=u, outputs=y, name=system_name(loop, op.v))


def system_name(loop, v):
    """A python-control system name for a loop at a wind speed.

    python-control refuses '.' in names, so the decimal point of the wind
    speed is written ``p``.

    Examples
    --------
    >>> windctl.model.linear.system_name("torque-speed", 8.5)
    'torque-speed@8p5'
    """
    return f"{loop}@{float(v):g}".replace(".", "p")


@dataclass(frozen=True)
class LinearPoint:
    """The first-order linear model at one wind speed (gain scheduling).

    δω̇ = A δω + b_torque δT_g + b_pitch δβ + b_wind δV.

    Attributes
    ----------
    v : float
        Wind speed (m/s).
    op : OperatingPoint
        The steady point.
    sens : TorqueSensitivities
        ∂T_t/∂ω, ∂T_t/∂β, ∂T_t/∂V there.
    damping : float
        B = K_t − ∂T_t/∂ω (N·m·s/rad).
    A : float
        Pole −B/J_t (1/s).
    b_torque : float
        −1/J_t (rad/s² per N·m).
    b_pitch : float
        (∂T_t/∂β)/J_t (rad/s² per deg).
    b_wind : float
        (∂T_t/∂V)/J_t (rad/s² per m/s).
    dc_torque : float
        DC gain of T_g → ω, −1/B (rad/s per N·m).
    dc_pitch : float
        DC gain of β → ω, (∂T_t/∂β)/B (rad/s per deg).
    dc_power : float
        DC gain of T_g → P_e, η (ω₀ − T_g0/B) (W per N·m), η the
        generator efficiency (P_e = η T_g ω).
    """

    v: float
    op: OperatingPoint
    sens: TorqueSensitivities
    damping: float
    A: float
    b_torque: float
    b_pitch: float
    b_wind: float
    dc_torque: float
    dc_pitch: float
    dc_power: float


def linear_schedule(speeds, turbine=None, omega_ref=None):
    """The linear model over a range of wind speeds.

    Parameters
    ----------
    speeds : array_like
        Wind speeds (m/s), each > 0.
    turbine : TurbineParams, optional
        Turbine; default the paper's.
    omega_ref : float, optional
        Speed held above rated (rad/s), as :func:`windctl.operating_point`.

    Returns
    -------
    rows : list of LinearPoint
        One per wind speed, in the order given.

    Raises
    ------
    ValueError
        If a speed is not a valid wind speed (as
        :func:`windctl.operating_point`).

    Examples
    --------
    >>> rows = windctl.model.linear.linear_schedule([8.0, 16.0])
    >>> [r.op.region for r in rows]
    ['2', '3']
    >>> all(r.A < 0 for r in rows)          # stable open loop
    True
    """
    p = load_turbine(turbine)
    rows = []
    for v in np.atleast_1d(check_finite("speeds", speeds)):
        op = operating_point(float(v), p, omega_ref)
        sens = torque_sensitivities(op, p)
        B, J = plant_damping(op, p, sens), p.inertia
        rows.append(LinearPoint(
            v=float(v), op=op, sens=sens, damping=B, A=-B / J,
            b_torque=-1.0 / J, b_pitch=sens.dTt_dbeta / J,
            b_wind=sens.dTt_dv / J, dc_torque=-1.0 / B,
            dc_pitch=sens.dTt_dbeta / B,
            dc_power=p.generator_efficiency * (op.omega - op.Tg / B)))
    return rows


@dataclass(frozen=True)
class Mode:
    """One mode of the linearised turbine.

    Attributes
    ----------
    name : str
        ``"drivetrain"``, ``"tower"`` or ``"pitch actuator"`` (an
        oscillatory mode, named after the closed-form frequency it is
        nearest to), ``"rotor"`` (the real pole of the rotor speed, the
        rigid model's −B/J).
    frequency : float
        Undamped natural frequency |s|/2π (Hz) (of a real pole: its |s|/2π).
    damping_ratio : float
        ζ = −Re(s)/|s| (1 for a stable real pole).
    pole : complex
        The pole s (rad/s; the one with Im s ≥ 0 of a pair).
    """

    name: str
    frequency: float
    damping_ratio: float
    pole: complex


def linearize_structure(v, turbine, structure=None):
    """The continuous turbine block linearised at its steady point at wind
    `v` (:func:`control.linearize` of :func:`windctl.turbine_system` at
    the steady state :func:`~windctl.model.turbine.steady_structure_state`,
    inputs (V, T_g, β) held; with the second-order pitch actuator β is its
    command, and the actuator's mode has exactly its ω_n and ζ: it drives
    the rotor and is not driven by it).

    Parameters
    ----------
    v : float
        Wind speed (m/s) in the turbine's envelope.
    turbine : TurbineParams or str
    structure : str, optional
        Overrides ``turbine.structure`` (:data:`~windctl.model.structure.STRUCTURES`).

    Returns
    -------
    sys : control.StateSpace
        States :func:`~windctl.model.structure.structure_states`.
    """
    p = load_turbine(turbine)
    if structure is not None and structure != p.structure:
        check_choice("structure", structure, STRUCTURES)
        p = dataclasses.replace(p, structure=structure)
    op = operating_point(v, p)
    x0 = steady_structure_state(p, op.omega, op.v, op.Tg, op.beta)
    return ct.linearize(turbine_system(p), x0, [op.v, op.Tg, op.beta],
                        copy_names=True)


def modes(v, turbine, structure=None):
    """The named modes of the structured turbine at its steady point at
    wind `v`: the poles of :func:`linearize_structure` by
    :func:`control.damp`.

    Each complex pair is named after the nearest (in log frequency)
    closed-form structural frequency
    (:meth:`~windctl.model.turbine.TurbineParams.structural_frequencies`);
    real poles are ``"rotor"``.  The linearised frequencies carry the
    aerodynamic stiffness and damping (∂T_t/∂ω, ∂F/∂V) the closed forms
    leave out.

    Parameters
    ----------
    v, turbine, structure
        As :func:`linearize_structure`.

    Returns
    -------
    modes : list of Mode
        Oscillatory modes by increasing frequency, then the real poles.

    Examples
    --------
    >>> for m in modes(12.0, "nrel-5mw", "full"):
    ...     print(m.name, round(m.frequency, 3), round(m.damping_ratio, 3))
    tower 0.324 0.054
    drivetrain 2.223 0.05
    rotor 0.008 1.0
    """
    lin = linearize_structure(v, turbine, structure)
    p = load_turbine(turbine)
    if structure is not None:
        p = dataclasses.replace(p, structure=structure)
    closed = p.structural_frequencies()
    wn, zeta, poles = ct.damp(lin, doprint=False)
    out, real = [], []
    for w, z, s in zip(wn, zeta, poles):
        if abs(s.imag) > 0:
            if s.imag < 0:
                continue
            f = float(w) / (2 * np.pi)
            name = min(closed, key=lambda n: abs(np.log(f / closed[n])))
            out.append(Mode(name, f, float(z), complex(s)))
        else:
            real.append(Mode("rotor", float(w) / (2 * np.pi), float(z),
                             complex(s)))
    return sorted(out, key=lambda m: m.frequency) + real
