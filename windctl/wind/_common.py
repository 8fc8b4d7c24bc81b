"""Helpers shared by the wind modules (checks of scalars, vectors and of
the sign of a wind speed)."""

import numpy as np

from .._checks import check_finite, ModelDomainError

__all__ = ["real_scalar", "real_vector", "check_wind"]


def real_scalar(name, value):
    """Return `value` as a finite real scalar."""
    arr = check_finite(name, value)
    if arr.ndim != 0:
        raise ValueError(f"{name} must be a scalar, got shape {arr.shape}")
    return float(arr)


def real_vector(name, value):
    """Return `value` as a finite 1-D float array."""
    arr = check_finite(name, value)
    if arr.ndim != 1:
        raise ValueError(f"{name} must be a 1-D sequence, got shape "
                         f"{arr.shape}")
    return arr


def check_wind(t, speed, signal="V"):
    """Return `speed` after checking it is > 0 at every time of `t`."""
    bad = np.flatnonzero(~(speed > 0))
    if bad.size:
        i = int(bad[0])
        raise ModelDomainError(
            signal, float(speed[i]), "the wind speed must be > 0 m/s (the "
            "turbine model is undefined at V <= 0)", time=float(t[i]))
    return speed
