"""The one-mass turbine model of Section II as a python-control block.

    J_t dω/dt = T_t(ω, V, β) − K_t ω − T_g

with T_t the aerodynamic torque of :mod:`windctl.aero`, T_g the generator
torque referred to the low-speed (rotor) shaft, and the gearbox folded into
J_t and K_t (see ``shared/notes/model-notes.md``).

:func:`turbine_system` returns a :class:`control.NonlinearIOSystem` with

========  =======  ==================================================
signal    unit     meaning
========  =======  ==================================================
``v``     m/s      wind speed (input)
``Tg``    N·m      generator torque applied on the rotor shaft (input)
``beta``  deg      blade pitch angle (input)
``omega`` rad/s    rotor speed (state and output)
``Pe``    W        electrical power T_g ω (output)
``Pt``    W        aerodynamic power (output)
``Tt``    N·m      aerodynamic torque (output)
``lambda`` –       tip-speed ratio R ω / V (output)
========  =======  ==================================================

The block math lives in the pure functions :func:`turbine_rhs`,
:func:`turbine_outputs` and :func:`turbine_step` (signature
``(t, x, u, turbine)``), so that another engine can reuse it.  The
parameters are bound to the block when it is built: python-control's
``params`` dictionary is not used, so that blocks never share parameters
through :func:`control.interconnect` (which merges every block's params).
"""

from dataclasses import dataclass, field

import numpy as np
import control as ct

from ._checks import check_finite, check_positive, ModelDomainError
from .aero import CpCoefficients, _cp, BETA_SINGULAR

__all__ = ["TurbineParams", "resolve_params", "turbine_system", "turbine_rhs",
           "turbine_outputs", "turbine_step", "TURBINE_INPUTS",
           "TURBINE_OUTPUTS"]

TURBINE_INPUTS = ("v", "Tg", "beta")
TURBINE_OUTPUTS = ("omega", "Pe", "Pt", "Tt", "lambda")


@dataclass(frozen=True)
class TurbineParams:
    """Parameters of the one-mass turbine (SI units, pitch in degrees).

    Defaults are the paper's 600 kW turbine (Table I).

    Parameters
    ----------
    inertia : float
        Combined inertia J_t on the rotor shaft (kg·m²), default 3.89e5.
    damping : float
        Damping K_t (N·m·s/rad), default 400.
    rho : float
        Air density (kg/m³), default 1.29.
    radius : float
        Blade radius R (m), default 21.65.
    torque_max : float
        Maximum generator torque (N·m), default 162e3.
    power_rated : float
        Rated electrical power P_rated (W), default 600e3.
    omega_rated : float
        Rated rotor speed (rad/s), the speed reference above rated wind.
        The paper does not state it; the default 4.6 rad/s is the value
        that its text fits (β ≈ 21° at 16 m/s, ≈ 29° at 20 m/s,
        T_g ≈ 130 kN·m).
    pitch_min, pitch_max : float
        Pitch range (deg), default 0 and 45; pitch_min > −1.
    cp : CpCoefficients
        The Cp(λ, β) surface (Table II).

    Raises
    ------
    ValueError
        If a parameter is not finite and positive, or the pitch range is
        empty or reaches the singular −1°.

    Examples
    --------
    >>> p = windctl.TurbineParams(inertia=4e5)
    >>> p.radius
    21.65
    """

    inertia: float = 3.89e5
    damping: float = 400.0
    rho: float = 1.29
    radius: float = 21.65
    torque_max: float = 162e3
    power_rated: float = 600e3
    omega_rated: float = 4.6
    pitch_min: float = 0.0
    pitch_max: float = 45.0
    cp: CpCoefficients = field(default_factory=CpCoefficients)

    def __post_init__(self):
        for name in ("inertia", "rho", "radius", "torque_max",
                     "power_rated", "omega_rated"):
            object.__setattr__(self, name,
                               check_positive(name, getattr(self, name)))
        object.__setattr__(self, "damping", check_positive(
            "damping", self.damping, allow_zero=True))
        for name in ("pitch_min", "pitch_max"):
            value = float(check_finite(name, getattr(self, name)))
            if value <= BETA_SINGULAR:
                raise ValueError(f"{name} must be > -1 deg (the Cp formula "
                                 f"is singular at -1 deg), got {value!r}")
            object.__setattr__(self, name, value)
        if self.pitch_min >= self.pitch_max:
            raise ValueError(
                f"pitch_min ({self.pitch_min}) must be < pitch_max "
                f"({self.pitch_max})")
        if not isinstance(self.cp, CpCoefficients):
            raise TypeError("cp must be a CpCoefficients")

    @property
    def swept_area(self):
        """Rotor swept area π R² (m²)."""
        return np.pi * self.radius ** 2


def resolve_params(turbine=None):
    """`turbine`, or the paper's :class:`TurbineParams` when it is None.

    Raises
    ------
    TypeError
        If `turbine` is neither None nor a :class:`TurbineParams`.
    """
    if turbine is None:
        return TurbineParams()
    if not isinstance(turbine, TurbineParams):
        raise TypeError(
            f"turbine must be a TurbineParams, got {type(turbine).__name__}")
    return turbine


def _check_signals(t, omega, v, tg, beta):
    """Domain checks for one evaluation inside a simulation (floats)."""
    if not omega > 0:          # also catches NaN
        raise ModelDomainError("omega", float(omega),
                               "the rotor speed must be > 0 rad/s", t)
    if not v > 0:
        raise ModelDomainError("v", float(v),
                               "the wind speed must be > 0 m/s", t)
    if not beta > BETA_SINGULAR:
        raise ModelDomainError("beta", float(beta),
                               "the pitch must be > -1 deg", t)
    if not np.isfinite(tg):
        raise ModelDomainError("Tg", float(tg),
                               "the generator torque must be finite", t)


def _aero(omega, v, beta, p):
    """(λ, T_t, P_t) without checks."""
    lam = p.radius * omega / v
    c = _cp(lam, beta, p.cp)
    pt = 0.5 * p.rho * np.pi * p.radius ** 2 * c * v ** 3
    return lam, pt / omega, pt


def turbine_rhs(t, x, u, turbine):
    """dω/dt of the one-mass model (pure block function).

    Parameters
    ----------
    t : float
        Time (s), used only in error messages.
    x : array_like
        State ``[omega]`` (rad/s).
    u : array_like
        Inputs ``[v, Tg, beta]`` (m/s, N·m, deg).
    turbine : TurbineParams
        Turbine parameters.

    Returns
    -------
    xdot : ndarray
        ``[domega/dt]`` in rad/s².

    Raises
    ------
    ModelDomainError
        If ω ≤ 0, V ≤ 0, β ≤ −1° or T_g is not finite (names t and the
        signal).
    """
    omega, (v, tg, beta) = x[0], u
    _check_signals(t, omega, v, tg, beta)
    _, tt, _ = _aero(omega, v, beta, turbine)
    return np.array([(tt - turbine.damping * omega - tg) / turbine.inertia])


def turbine_outputs(t, x, u, turbine):
    """Outputs ``[omega, Pe, Pt, Tt, lambda]`` (pure block function).

    Same arguments and errors as :func:`turbine_rhs`.
    """
    omega, (v, tg, beta) = x[0], u
    _check_signals(t, omega, v, tg, beta)
    lam, tt, pt = _aero(omega, v, beta, turbine)
    return np.array([omega, tg * omega, pt, tt, lam])


def turbine_step(t, x, u, turbine, dt, substeps=1):
    """State after one sample period with the inputs held (zero-order hold).

    Integrates the ODE over ``dt`` with ``substeps`` steps of the classical
    4th-order Runge–Kutta method: the global error is O((dt/substeps)⁴).
    At dt = 0.05 s one step is within 1e-9 rad/s of a tight-tolerance
    solver over 600 s of the paper's winds (``tests/test_turbine.py``).

    Parameters
    ----------
    t : float
        Time at the start of the sample (s).
    x, u, turbine
        As :func:`turbine_rhs`.
    dt : float
        Sample period (s).
    substeps : int
        Number of RK4 steps per sample.

    Returns
    -------
    x_next : ndarray
        ``[omega]`` at t + dt.
    """
    h = dt / substeps
    y = np.asarray(x, dtype=float)
    for i in range(substeps):
        ti = t + i * h
        k1 = turbine_rhs(ti, y, u, turbine)
        k2 = turbine_rhs(ti + h / 2, y + h / 2 * k1, u, turbine)
        k3 = turbine_rhs(ti + h / 2, y + h / 2 * k2, u, turbine)
        k4 = turbine_rhs(ti + h, y + h * k3, u, turbine)
        y = y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return y


def turbine_system(turbine=None, dt=0, substeps=1, name="turbine"):
    """The one-mass turbine as a :class:`control.NonlinearIOSystem`.

    Parameters
    ----------
    turbine : TurbineParams, optional
        Turbine parameters; default the paper's 600 kW turbine.
    dt : float, optional
        0 (default) for the continuous-time block; Ts > 0 for a sampled
        block whose update integrates the ODE over one sample with the
        inputs held (RK4, see :func:`turbine_step`).  Use the sampled
        block in loops with discrete-time controllers (python-control
        cannot mix the two time bases in one interconnection).
    substeps : int, optional
        RK4 steps per sample of the sampled block (default 1).
    name : str, optional
        System name (default ``"turbine"``).

    Returns
    -------
    sys : control.NonlinearIOSystem
        Inputs ``v`` (m/s), ``Tg`` (N·m), ``beta`` (deg); state ``omega``
        (rad/s); outputs ``omega`` (rad/s), ``Pe`` (W), ``Pt`` (W),
        ``Tt`` (N·m), ``lambda``.

    Raises
    ------
    ValueError
        If dt < 0 or substeps is not a positive integer.

    Examples
    --------
    >>> import control as ct, numpy as np
    >>> sys = windctl.turbine_system()
    >>> T = np.linspace(0, 10, 101)
    >>> U = [np.full_like(T, 8.0), np.full_like(T, 50e3), np.zeros_like(T)]
    >>> resp = ct.input_output_response(sys, T, U, X0=[3.0])
    >>> float(resp.outputs[0, -1]) > 3.0     # 50 kN·m is below T_t
    True
    """
    p = resolve_params(turbine)
    dt = check_positive("dt", dt, allow_zero=True)
    if isinstance(substeps, bool) or not isinstance(substeps, int) \
            or substeps < 1:
        raise ValueError(
            f"substeps must be a positive integer, got {substeps!r}")

    def outfcn(t, x, u, params):
        return turbine_outputs(t, x, u, p)

    if dt == 0:
        def updfcn(t, x, u, params):
            return turbine_rhs(t, x, u, p)
    else:
        def updfcn(t, x, u, params):
            return turbine_step(t, x, u, p, dt, substeps)

    return ct.nlsys(updfcn, outfcn, inputs=list(TURBINE_INPUTS),
                    states=["omega"], outputs=list(TURBINE_OUTPUTS),
                    dt=dt, name=name)
