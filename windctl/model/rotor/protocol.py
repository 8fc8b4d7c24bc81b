"""The rotor-performance surface protocol.

A rotor surface is what the turbine block, the steady state, the
linearisation, the tuning and the fast engine need to know about the
rotor's aerodynamics: the power coefficient Cp(λ, β), its gradient and
the range of (λ, β) over which it is defined.  Two implementations:

* :class:`windctl.model.rotor.AnalyticSurface` — the paper's analytic Cp;
* :class:`windctl.model.rotor.TableSurface` — a tabulated Cp (ROSCO's
  ``Cp_Ct_Cq`` text files), with a bicubic spline.

Conventions: λ = R ω / V is dimensionless, the pitch β is in **degrees**
and so is the pitch derivative (∂Cp/∂β per degree).  Outside the
surface's range, :meth:`RotorSurface.cp` and :meth:`RotorSurface.gradient`
raise :class:`windctl.ModelDomainError` (never a silent extrapolation).
"""

from typing import Protocol, runtime_checkable

__all__ = ["RotorSurface", "is_rotor_surface"]


@runtime_checkable
class RotorSurface(Protocol):
    """What windctl asks of a rotor-performance surface.

    Attributes
    ----------
    lambda_range : tuple of float
        (λ_min, λ_max) over which the surface is defined (may be
        ``(0, inf)`` for an analytic surface: the bounds are then open).
    beta_range : tuple of float
        (β_min, β_max) in degrees, likewise.

    Methods
    -------
    cp(lam, beta)
        Power coefficient, numpy-broadcast over `lam` and `beta`; a float
        for scalar inputs.
    gradient(lam, beta)
        (∂Cp/∂λ, ∂Cp/∂β) with the pitch derivative per degree, broadcast
        like :meth:`cp`.

    Surfaces may also offer ``ct(lam, beta)`` and ``cq(lam, beta)``
    (thrust and torque coefficients); test with ``hasattr``.
    """

    lambda_range: tuple
    beta_range: tuple

    def cp(self, lam, beta):
        """Power coefficient Cp(λ, β)."""

    def gradient(self, lam, beta):
        """(∂Cp/∂λ, ∂Cp/∂β per degree)."""


def is_rotor_surface(obj):
    """True if `obj` offers the :class:`RotorSurface` protocol.

    Examples
    --------
    >>> from windctl.model.rotor import AnalyticSurface
    >>> is_rotor_surface(AnalyticSurface()), is_rotor_surface(1.0)
    (True, False)
    """
    return isinstance(obj, RotorSurface)
