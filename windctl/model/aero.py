"""Aerodynamics of the rotor: the Cp(λ, β) surface, torque and power.

The power coefficient is the analytic surface of Section II of Lafont et al.
(Table II coefficients)::

    Cp(λ, β) = c1 (c2/λi − c3 β − c4) exp(−c5/λi) + c6 λ
    1/λi     = 1/(λ + 0.08 β) − 0.035/(β³ + 1)

with the pitch angle β in **degrees** (as the formula uses it) and the
tip-speed ratio λ = R ω / V.  The formula is singular at β = −1° and at
λ + 0.08 β = 0, and the torque Cp/λ is singular at λ = 0.

The pitch domain
----------------
Just above the singular −1° the surface is not physical: the pitch term
x2/(β³ + 1) of 1/λi grows without bound, and with it |Cp|
(Cp(8, −0.999) ≈ −1e108, Cp(8, −0.95) ≈ −90).  Over λ ∈ [0.5, 20] the
minimum of Cp falls below −1 (a power coefficient larger in size than
the rotor's whole available power) at β ≈ −0.58°; at β = −0.5° the pitch
term is 0.040 (0.035 at β = 0), Cp stays within [−0.77, 0.502] (at β = 0:
[−0.55, 0.493]) and below Betz's 16/27.  The model's pitch domain is
therefore β ≥ :data:`BETA_MIN` = −0.5°: every function here rejects
λ ≤ 0 and β < −0.5° with a :class:`~windctl.ModelDomainError`
(a :class:`ValueError`), as do :class:`~windctl.TurbineParams` (pitch
limits) and the simulations (the pitch input).

The formula itself is :func:`windctl.kernels.cp_analytic` (shared with the
simulation engines).  All functions are vectorised (numpy broadcasting)
and pure.  The aerodynamic torque and power of a turbine,
:func:`~windctl.model.turbine.aero_power` and :func:`~windctl.model.turbine.aero_torque`,
live in :mod:`windctl.model.turbine` (they need its radius and air density).
"""

from dataclasses import dataclass

import numpy as np

from .._checks import check_finite, check_positive, ModelDomainError
from .. import kernels

__all__ = ["CpCoefficients", "cp", "tip_speed_ratio", "BETA_SINGULAR",
           "BETA_MIN"]

#: Pitch angle (deg) at which the Cp formula is singular (β³ + 1 = 0).
BETA_SINGULAR = -1.0

#: Lowest pitch angle (deg) of the model's domain (see the module
#: docstring: below it the surface is not physical).
BETA_MIN = -0.5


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
        arr = np.array([self.c1, self.c2, self.c3, self.c4, self.c5,
                        self.c6, self.x1, self.x2], dtype=float)
        arr.flags.writeable = False
        object.__setattr__(self, "_array", arr)

    def as_array(self):
        """The coefficients ``[c1..c6, x1, x2]`` as the (read-only) float
        array of :func:`windctl.kernels.cp_analytic`."""
        return self._array


_DEFAULT = CpCoefficients()


def _check_domain(lam, beta, coeffs):
    lam = check_finite("lam", lam)
    beta = check_finite("beta", beta)
    if np.any(lam <= 0):
        raise ModelDomainError(
            "lambda", float(np.min(lam)), "the tip-speed ratio must be > 0 "
            "(omega > 0 and V > 0)")
    if np.any(beta < BETA_MIN):
        raise ModelDomainError(
            "beta", float(np.min(beta)), f"the pitch must be >= {BETA_MIN} "
            "deg (below it the Cp surface is not physical; it is singular "
            "at -1 deg)")
    if np.any(lam + coeffs.x1 * beta <= 0):
        raise ModelDomainError(
            "lambda + x1*beta", float(np.min(lam + coeffs.x1 * beta)),
            "must be > 0 (the Cp formula is singular there)")
    return lam, beta


def _cp(lam, beta, c):
    """Cp without domain checks: :func:`windctl.kernels.cp_analytic`,
    broadcast over arrays."""
    if np.ndim(lam) == 0 and np.ndim(beta) == 0:
        return kernels.cp_analytic(float(lam), float(beta), c.as_array())
    return _CP_VECTORISED(lam, beta, c.as_array())


_CP_VECTORISED = np.vectorize(kernels.cp_analytic, otypes=[float],
                              excluded={2})


def cp(lam, beta, coeffs=None, physical=True):
    """Power coefficient Cp(λ, β) of the analytic surface.

    Parameters
    ----------
    lam : array_like
        Tip-speed ratio λ = R ω / V (dimensionless), > 0.
    beta : array_like
        Pitch angle β in degrees, >= :data:`BETA_MIN` (−0.5).
    coeffs : CpCoefficients, optional
        Surface coefficients; default the paper's Table II.
    physical : bool, optional
        Refuse a Cp below −1 (default True): a power larger in size than
        the wind's whole power through the rotor, where the formula is no
        longer a rotor (e.g. β = 90° at λ = 8 gives −3.19).  The rotor
        surface (:class:`~windctl.model.rotor.AnalyticSurface`), searched
        by the steady-state solvers, passes False.

    Returns
    -------
    cp : ndarray or float
        Power coefficient (dimensionless), broadcast over `lam` and `beta`.

    Raises
    ------
    ValueError
        If an input is not finite, λ ≤ 0, β < −0.5° or λ + 0.08 β ≤ 0, or
        (with `physical`) a Cp is below −1.

    Examples
    --------
    >>> round(float(windctl.cp(8.0, 0.0)), 4)
    0.4888
    """
    c = _DEFAULT if coeffs is None else coeffs
    lam, beta = _check_domain(lam, beta, c)
    out = _cp(lam, beta, c)
    if physical and np.any(out < -1.0):
        k = np.unravel_index(int(np.argmin(out)), np.shape(out))
        lam_k = float(np.broadcast_to(lam, np.shape(out))[k])
        beta_k = float(np.broadcast_to(beta, np.shape(out))[k])
        raise ModelDomainError(
            "Cp", round(float(np.min(out)), 4),
            f"at lambda = {lam_k:g}, beta = {beta_k:g} deg it is below -1 "
            "(more power, in size, than the wind brings through the rotor): "
            "the analytic surface is not physical there")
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

