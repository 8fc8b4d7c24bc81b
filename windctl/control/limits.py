"""Output limits shared by the iP and PI blocks."""

import math

from .._checks import check_positive, check_real
from .. import kernels

__all__ = ["check_limits", "freeze_limits", "apply_limits"]


def check_limits(u_min, u_max, rate_limit):
    """Validate output limits; returns them as floats (rate may be None).

    Raises
    ------
    ValueError
        If a limit is NaN, if u_min >= u_max, or if rate_limit <= 0.
    """
    u_min, u_max = _limit("u_min", u_min), _limit("u_max", u_max)
    if not u_min < u_max:
        raise ValueError(f"the output limits need u_min < u_max, got "
                         f"u_min = {u_min!r} >= u_max = {u_max!r}")
    if rate_limit is not None:
        rate_limit = check_positive("rate_limit", rate_limit)
    return u_min, u_max, rate_limit


def freeze_limits(params):
    """Check and store ``u_min``, ``u_max``, ``rate_limit`` of a frozen
    parameter dataclass (from its ``__post_init__``)."""
    values = check_limits(params.u_min, params.u_max, params.rate_limit)
    for name, value in zip(("u_min", "u_max", "rate_limit"), values):
        object.__setattr__(params, name, value)


def _limit(name, value):
    """A limit is a real number or ±inf, never NaN, a string or a bool."""
    return check_real(name, value, finite=False)


def apply_limits(u, u_prev, u_min, u_max, max_step):
    """Clip `u` to [u_min, u_max] and its change from `u_prev` to
    ±max_step (None for no rate limit): :func:`windctl.kernels.limit`."""
    return kernels.limit(u, u_prev, u_min, u_max,
                         math.inf if max_step is None else max_step)
