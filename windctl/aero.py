"""Aerodynamics of the rotor: the Cp(λ, β) surface, torque and power.

The power coefficient is the analytic surface of Section II of Lafont et al.
(Table II coefficients)::

    Cp(λ, β) = c1 (c2/λi − c3 β − c4) exp(−c5/λi) + c6 λ
    1/λi     = 1/(λ + 0.08 β) − 0.035/(β³ + 1)

with the pitch angle β in **degrees** (as the formula uses it) and the
tip-speed ratio λ = R ω / V.  The formula is singular at β = −1° and at
λ + 0.08 β = 0, and the torque Cp/λ is singular at λ = 0: every function
here rejects λ ≤ 0 and β ≤ −1° with a :class:`ValueError`.

All functions are vectorised (numpy broadcasting) and pure.
"""

from dataclasses import dataclass

import numpy as np

from ._checks import check_finite, check_positive, ModelDomainError

__all__ = ["CpCoefficients", "cp", "tip_speed_ratio", "aero_torque",
           "aero_power", "BETA_SINGULAR"]

#: Pitch angle (deg) at which the Cp formula is singular (β³ + 1 = 0).
BETA_SINGULAR = -1.0


@dataclass(frozen=True)
class CpCoefficients:
    """Coefficients of the analytic Cp(λ, β) surface (Table II).

    Parameters
    ----------
    c1, c2, c3, c4, c5, c6 : float
        The paper's coefficients (defaults: 0.4, 116, 0.4, 5, 21, 0.02).
    x1 : float
        Pitch coupling in 1/(λ + x1 β) (default 0.08).
    x2 : float
        Pitch term in − x2/(β³ + 1) (default 0.035).
    """

    c1: float = 0.4
    c2: float = 116.0
    c3: float = 0.4
    c4: float = 5.0
    c5: float = 21.0
    c6: float = 0.02
    x1: float = 0.08
    x2: float = 0.035

    def __post_init__(self):
        for name in ("c1", "c2", "c3", "c4", "c5", "c6", "x1", "x2"):
            check_finite(name, getattr(self, name))


_DEFAULT = CpCoefficients()


def _check_domain(lam, beta, coeffs):
    lam = check_finite("lam", lam)
    beta = check_finite("beta", beta)
    if np.any(lam <= 0):
        raise ModelDomainError(
            "lambda", float(np.min(lam)), "the tip-speed ratio must be > 0 "
            "(omega > 0 and V > 0)")
    if np.any(beta <= BETA_SINGULAR):
        raise ModelDomainError(
            "beta", float(np.min(beta)), "the pitch must be > -1 deg "
            "(the Cp formula is singular at beta = -1 deg)")
    if np.any(lam + coeffs.x1 * beta <= 0):
        raise ModelDomainError(
            "lambda + x1*beta", float(np.min(lam + coeffs.x1 * beta)),
            "must be > 0 (the Cp formula is singular there)")
    return lam, beta


def _cp(lam, beta, c):
    """Cp without domain checks (the per-step hot path)."""
    inv_li = 1.0 / (lam + c.x1 * beta) - c.x2 / (beta ** 3 + 1.0)
    return (c.c1 * (c.c2 * inv_li - c.c3 * beta - c.c4)
            * np.exp(-c.c5 * inv_li) + c.c6 * lam)


def cp(lam, beta, coeffs=None):
    """Power coefficient Cp(λ, β) of the analytic surface.

    Parameters
    ----------
    lam : array_like
        Tip-speed ratio λ = R ω / V (dimensionless), > 0.
    beta : array_like
        Pitch angle β in degrees, > −1.
    coeffs : CpCoefficients, optional
        Surface coefficients; default the paper's Table II.

    Returns
    -------
    cp : ndarray or float
        Power coefficient (dimensionless), broadcast over `lam` and `beta`.

    Raises
    ------
    ValueError
        If an input is not finite, λ ≤ 0, β ≤ −1° or λ + 0.08 β ≤ 0.

    Examples
    --------
    >>> round(float(windctl.cp(8.0, 0.0)), 4)
    0.4888
    """
    c = _DEFAULT if coeffs is None else coeffs
    lam, beta = _check_domain(lam, beta, c)
    out = _cp(lam, beta, c)
    return out if out.ndim else float(out)


def tip_speed_ratio(omega, v, radius):
    """Tip-speed ratio λ = R ω / V.

    Parameters
    ----------
    omega : array_like
        Rotor speed (rad/s), > 0.
    v : array_like
        Wind speed (m/s), > 0.
    radius : float
        Rotor radius R (m), > 0.

    Returns
    -------
    lam : ndarray or float
        Tip-speed ratio (dimensionless).

    Raises
    ------
    ValueError
        If ω ≤ 0, V ≤ 0, R ≤ 0 or an input is not finite.
    """
    radius = check_positive("radius", radius)
    omega = check_finite("omega", omega)
    v = check_finite("v", v)
    if np.any(omega <= 0):
        raise ModelDomainError("omega", float(np.min(omega)),
                               "the rotor speed must be > 0 rad/s")
    if np.any(v <= 0):
        raise ModelDomainError("v", float(np.min(v)),
                               "the wind speed must be > 0 m/s")
    out = radius * omega / v
    return out if out.ndim else float(out)


def aero_power(omega, v, beta, turbine=None):
    """Aerodynamic power P_t = ½ ρ π R² Cp(λ, β) V³ (W).

    Parameters
    ----------
    omega : array_like
        Rotor speed (rad/s), > 0.
    v : array_like
        Wind speed (m/s), > 0.
    beta : array_like
        Pitch angle (deg), > −1.
    turbine : TurbineParams, optional
        Turbine parameters; default the paper's 600 kW turbine.

    Returns
    -------
    Pt : ndarray or float
        Aerodynamic power in W.

    Raises
    ------
    ValueError
        If an input is outside the model's domain or not finite.

    Examples
    --------
    >>> round(windctl.aero_power(4.0, 10.0, 0.0) / 1e3, 1)    # kW
    468.4
    """
    p = _turbine(turbine)
    lam = tip_speed_ratio(omega, v, p.radius)
    c = cp(lam, beta, p.cp)
    out = 0.5 * p.rho * np.pi * p.radius ** 2 * c * np.asarray(v) ** 3
    return out if np.ndim(out) else float(out)


def aero_torque(omega, v, beta, turbine=None):
    """Aerodynamic torque T_t = ½ ρ π R³ V² Cp(λ, β)/λ (N·m).

    Parameters and errors as :func:`aero_power`; T_t = P_t / ω.

    Returns
    -------
    Tt : ndarray or float
        Aerodynamic torque on the low-speed shaft in N·m.
    """
    p = _turbine(turbine)
    lam = tip_speed_ratio(omega, v, p.radius)
    c = cp(lam, beta, p.cp)
    out = 0.5 * p.rho * np.pi * p.radius ** 3 * np.asarray(v) ** 2 * c / lam
    return out if np.ndim(out) else float(out)


def _turbine(turbine):
    from .turbine import resolve_params    # turbine imports this module
    return resolve_params(turbine)
