"""The paper's analytic Cp(λ, β) behind the :class:`RotorSurface` protocol.

An adapter: the formula lives in :mod:`windctl.kernels`
(:func:`~windctl.kernels.cp_analytic`, called by :func:`windctl.model.aero.cp`
with its domain checks, and :func:`~windctl.kernels.cp_analytic_gradient`);
this module only calls them, so the paper's turbine gives exactly
today's numbers through the protocol.
"""

import math
from dataclasses import dataclass, field

import numpy as np

from .. import aero
from ... import kernels
from ..aero import CpCoefficients, BETA_MIN

__all__ = ["AnalyticSurface"]


@dataclass(frozen=True)
class AnalyticSurface:
    """The analytic surface of Lafont et al. (Table II) as a rotor surface.

    Parameters
    ----------
    coeffs : CpCoefficients, optional
        Coefficients of the formula; default the paper's Table II.

    Attributes
    ----------
    lambda_range : tuple
        ``(0, inf)``, open: the formula needs λ > 0.
    beta_range : tuple
        ``(-0.5, inf)``: the surface's physical pitch domain
        (:data:`windctl.model.aero.BETA_MIN`; the formula is singular at −1°).

    Examples
    --------
    >>> s = AnalyticSurface()
    >>> round(s.cp(8.0, 0.0), 4)
    0.4888
    >>> [round(float(g), 4) for g in s.gradient(8.0, 0.0)]
    [0.0183, -0.0243]
    """

    coeffs: CpCoefficients = field(default_factory=CpCoefficients)
    lambda_range = (0.0, math.inf)
    beta_range = (BETA_MIN, math.inf)

    def __post_init__(self):
        if not isinstance(self.coeffs, CpCoefficients):
            raise TypeError("coeffs must be a CpCoefficients, got "
                            f"{type(self.coeffs).__name__}")

    def cp(self, lam, beta):
        """Cp(λ, β) by :func:`windctl.model.aero.cp` (same checks and
        errors), over the formula's whole domain (``physical=False``: the
        steady-state solvers search it).

        Raises
        ------
        ModelDomainError
            If λ ≤ 0, β < −0.5° or λ + 0.08 β ≤ 0.
        """
        return aero.cp(lam, beta, self.coeffs, physical=False)

    def gradient(self, lam, beta):
        """(∂Cp/∂λ, ∂Cp/∂β per degree), the closed form of
        :func:`windctl.kernels.cp_analytic_gradient`, after the domain
        checks of :meth:`cp`."""
        self.cp(lam, beta)                      # the domain checks
        lam, beta = np.broadcast_arrays(np.asarray(lam, dtype=float),
                                        np.asarray(beta, dtype=float))
        dl, db = kernels.cp_analytic_gradient(lam, beta,
                                              self.coeffs.as_array())
        if np.ndim(dl) == 0:
            return float(dl), float(db)
        return dl, db
