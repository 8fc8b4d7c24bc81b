"""The paper's winds and simple deterministic winds on a time grid.

The paper's wind (Section II.B of Lafont et al., Table III) is a sum of
harmonics around a mean speed::

    V(t) = V_moy [1 + sum_k A_k sin(omega_k t)]

with ``omega_k = 0.1047, 0.2674, 1.309, 3.696`` rad/s and amplitudes A_k
that depend on the mean speed V_moy (Table III).  The paper switches the
mean speed during a run (7 -> 8 -> 9 m/s at 200 and 400 s in low wind,
16 -> 20 m/s at 300 s in high wind) and the amplitudes switch with it, so
V jumps at the switch times.

Every function returns a 1-D float array of wind speeds (m/s) on the user's
time grid `t` (s), ready to be passed as an input to
:func:`control.input_output_response`.  Note that python-control
interpolates inputs linearly between the points of `t`, so a jump becomes
a ramp over one grid step.  Every result is checked to be > 0 everywhere:
the turbine model is undefined at V <= 0.
"""

import numpy as np

from .._checks import check_finite, check_positive, check_time_grid
from ._common import real_scalar, real_vector, check_wind

__all__ = ["PAPER_FREQUENCIES", "TABLE_III", "LOW_WIND_SCHEDULE",
           "HIGH_WIND_SCHEDULE", "table_iii_amplitudes", "harmonic_wind",
           "scheduled_wind", "paper_low_wind", "paper_high_wind",
           "constant_wind", "step_wind", "ramp_wind", "series_wind"]

#: Angular frequencies (rad/s) of the paper's four wind harmonics.
PAPER_FREQUENCIES = (0.1047, 0.2674, 1.309, 3.696)

#: Table III: mean wind speed (m/s) -> harmonic amplitudes (A_1, ..., A_4).
TABLE_III = {
    7.0: (0.029, 0.286, 0.143, 0.029),
    8.0: (0.025, 0.25, 0.125, 0.025),
    9.0: (0.022, 0.222, 0.111, 0.022),
    16.0: (0.0125, 0.125, 0.0625, 0.0125),
    20.0: (0.01, 0.1, 0.05, 0.01),
}

#: Low-wind scenario of the paper: (t_start in s, mean speed in m/s).
LOW_WIND_SCHEDULE = ((0.0, 7.0), (200.0, 8.0), (400.0, 9.0))

#: High-wind scenario of the paper: (t_start in s, mean speed in m/s).
HIGH_WIND_SCHEDULE = ((0.0, 16.0), (300.0, 20.0))

_TOL = 1e-9    # tolerance when looking up a mean speed in a table


def _lookup(table, v_mean, what):
    """Value of `table` whose key is within _TOL of `v_mean`."""
    for key, value in table.items():
        if abs(float(key) - v_mean) <= _TOL:
            return value
    keys = ", ".join(f"{float(k):g}" for k in table)
    raise ValueError(f"no {what} for v_mean = {v_mean:g} m/s; "
                     f"tabulated mean speeds: {keys} m/s")


def _harmonics(amplitudes, frequencies):
    """Validated (amplitudes, frequencies) arrays of the same length."""
    amps = real_vector("amplitudes", amplitudes)
    freqs = real_vector("frequencies", frequencies)
    if amps.size != freqs.size:
        raise ValueError(
            f"amplitudes and frequencies must have the same length, got "
            f"{amps.size} amplitudes and {freqs.size} frequencies")
    return amps, freqs


def _sum_of_sines(t, amps, freqs):
    return np.sin(np.outer(t, freqs)) @ amps


def table_iii_amplitudes(v_mean):
    """Harmonic amplitudes of Table III for a tabulated mean wind speed.

    Parameters
    ----------
    v_mean : float
        Mean wind speed (m/s): one of 7, 8, 9, 16, 20 (within 1e-9).

    Returns
    -------
    amplitudes : tuple of 4 floats
        Relative amplitudes (A_1, A_2, A_3, A_4) of the harmonics at
        :data:`PAPER_FREQUENCIES`.

    Raises
    ------
    ValueError
        If `v_mean` is not finite or is not a tabulated mean speed (the
        message lists the tabulated speeds).

    Examples
    --------
    >>> table_iii_amplitudes(8.0)
    (0.025, 0.25, 0.125, 0.025)
    """
    return tuple(_lookup(TABLE_III, real_scalar("v_mean", v_mean),
                         "Table III amplitudes"))


def harmonic_wind(t, v_mean, amplitudes=None, frequencies=PAPER_FREQUENCIES):
    """Harmonic wind V = v_mean [1 + sum_k A_k sin(omega_k t)].

    Parameters
    ----------
    t : array_like
        Time grid (s): 1-D, finite, strictly increasing, >= 2 points.
    v_mean : float
        Mean wind speed (m/s), > 0.
    amplitudes : sequence of float, optional
        Relative amplitudes A_k (dimensionless).  Default: Table III for
        `v_mean` (then `v_mean` must be tabulated).
    frequencies : sequence of float, optional
        Angular frequencies omega_k (rad/s), same length as `amplitudes`.
        Default: :data:`PAPER_FREQUENCIES`.

    Returns
    -------
    V : ndarray
        Wind speed (m/s) at each time of `t`.

    Raises
    ------
    ValueError
        If `t` is not a valid time grid, `v_mean` is not positive,
        `amplitudes` or `frequencies` are not finite 1-D sequences of the
        same length, the default amplitudes are requested for an
        untabulated `v_mean`, or V <= 0 somewhere (the message names the
        first such time).

    Examples
    --------
    >>> t = np.linspace(0.0, 600.0, 6001)
    >>> V = harmonic_wind(t, 7.0)
    >>> float(V[0])
    7.0
    """
    t = check_time_grid(t)
    v_mean = check_positive("v_mean", v_mean)
    if amplitudes is None:
        amplitudes = table_iii_amplitudes(v_mean)
    amps, freqs = _harmonics(amplitudes, frequencies)
    return check_wind(t, v_mean * (1.0 + _sum_of_sines(t, amps, freqs)))


def scheduled_wind(t, schedule, amplitudes=None,
                   frequencies=PAPER_FREQUENCIES):
    """Harmonic wind whose mean speed (and amplitudes) switch over time.

    Parameters
    ----------
    t : array_like
        Time grid (s): 1-D, finite, strictly increasing, >= 2 points.
    schedule : sequence of (float, float)
        Pairs ``(t_start, v_mean)`` (s, m/s) with strictly increasing
        `t_start`, the first at or before ``t[0]``.  At each time the
        segment with the largest ``t_start <= t`` applies: at exactly
        ``t = t_start`` the new mean already applies.
    amplitudes : dict, optional
        ``{v_mean: amplitudes}`` giving the harmonic amplitudes of each mean
        speed of the schedule (keys matched within 1e-9).  Default: Table
        III of each mean speed.
    frequencies : sequence of float, optional
        Angular frequencies (rad/s).  Default: :data:`PAPER_FREQUENCIES`.

    Returns
    -------
    V : ndarray
        Wind speed (m/s) at each time of `t`.  The sines use the global time
        `t` (not the time since the switch), so V jumps at the switch times.

    Raises
    ------
    ValueError
        If `t` is not a valid time grid, `schedule` is malformed, not
        strictly increasing or starts after ``t[0]``, a mean speed is not
        positive or has no amplitudes, or V <= 0 somewhere.

    Examples
    --------
    >>> flat = {7.0: (0.0, 0.0, 0.0, 0.0), 8.0: (0.0, 0.0, 0.0, 0.0)}
    >>> scheduled_wind([0.0, 199.0, 200.0], ((0.0, 7.0), (200.0, 8.0)), flat)
    array([7., 7., 8.])
    """
    t = check_time_grid(t)
    sched = check_finite("schedule", schedule)
    if sched.ndim != 2 or sched.shape[0] < 1 or sched.shape[1] != 2:
        raise ValueError("schedule must be a non-empty sequence of "
                         f"(t_start, v_mean) pairs, got {schedule!r}")
    starts, means = sched[:, 0], sched[:, 1]
    bad = np.flatnonzero(np.diff(starts) <= 0)
    if bad.size:
        i = int(bad[0])
        raise ValueError(
            f"schedule start times must strictly increase: {starts[i]:g} s "
            f"is followed by {starts[i + 1]:g} s")
    if starts[0] > t[0]:
        raise ValueError(f"schedule starts at {starts[0]:g} s, after the "
                         f"first time of the grid t[0] = {t[0]:g} s")
    if amplitudes is not None and not isinstance(amplitudes, dict):
        raise ValueError("amplitudes must be None or a dict {v_mean: "
                         f"amplitudes}}, got {amplitudes!r}")
    segment = np.searchsorted(starts, t, side="right") - 1
    speed = np.empty_like(t)
    for k, v_mean in enumerate(means):
        v_mean = check_positive(f"schedule[{k}] v_mean", v_mean)
        if amplitudes is None:
            amps = table_iii_amplitudes(v_mean)
        else:
            amps = _lookup(amplitudes, v_mean, "amplitudes in the dict")
        amps, freqs = _harmonics(amps, frequencies)
        here = segment == k
        speed[here] = v_mean * (1.0 + _sum_of_sines(t[here], amps, freqs))
    return check_wind(t, speed)


def _paper_wind(t, schedule):
    t = check_time_grid(t)
    if t[0] < 0:
        raise ValueError(f"the paper's wind starts at t = 0 s, got "
                         f"t[0] = {t[0]:g} s")
    return scheduled_wind(t, schedule)


def paper_low_wind(t):
    """Low-wind scenario of the paper: 7, 8, 9 m/s from 0, 200, 400 s.

    Parameters
    ----------
    t : array_like
        Time grid (s) with ``t[0] >= 0``.

    Returns
    -------
    V : ndarray
        :func:`scheduled_wind` of :data:`LOW_WIND_SCHEDULE` with Table III
        amplitudes (the new mean applies at exactly 200 s and 400 s).

    Raises
    ------
    ValueError
        If `t` is not a valid time grid or ``t[0] < 0``.

    Examples
    --------
    >>> V = paper_low_wind(np.arange(0.0, 600.0, 0.01))
    """
    return _paper_wind(t, LOW_WIND_SCHEDULE)


def paper_high_wind(t):
    """High-wind scenario of the paper: 16, 20 m/s from 0, 300 s.

    Parameters
    ----------
    t : array_like
        Time grid (s) with ``t[0] >= 0``.

    Returns
    -------
    V : ndarray
        :func:`scheduled_wind` of :data:`HIGH_WIND_SCHEDULE` with Table III
        amplitudes (the new mean applies at exactly 300 s).

    Raises
    ------
    ValueError
        If `t` is not a valid time grid or ``t[0] < 0``.

    Examples
    --------
    >>> V = paper_high_wind(np.arange(0.0, 600.0, 0.01))
    """
    return _paper_wind(t, HIGH_WIND_SCHEDULE)


def constant_wind(t, v):
    """Constant wind speed `v` (m/s, > 0) on the time grid `t` (s).

    Returns
    -------
    V : ndarray
        ``v`` at each time of `t`.

    Raises
    ------
    ValueError
        If `t` is not a valid time grid or `v` is not positive.

    Examples
    --------
    >>> constant_wind([0.0, 1.0], 8.0)
    array([8., 8.])
    """
    t = check_time_grid(t)
    return check_wind(t, np.full_like(t, check_positive("v", v)))


def step_wind(t, v0, v1, t_step):
    """Wind speed stepping from `v0` to `v1` (m/s, > 0) at `t_step` (s).

    Returns
    -------
    V : ndarray
        `v0` for ``t < t_step`` and `v1` for ``t >= t_step``.

    Raises
    ------
    ValueError
        If `t` is not a valid time grid, `v0` or `v1` is not positive or
        `t_step` is not finite.

    Examples
    --------
    >>> step_wind([0.0, 1.0, 2.0], 8.0, 10.0, 1.0)
    array([ 8., 10., 10.])
    """
    t = check_time_grid(t)
    v0, v1 = check_positive("v0", v0), check_positive("v1", v1)
    return check_wind(t, np.where(t >= real_scalar("t_step", t_step), v1, v0))


def ramp_wind(t, v0, v1, t_start, t_end):
    """Wind speed ramping linearly from `v0` at `t_start` to `v1` at `t_end`.

    Parameters
    ----------
    t : array_like
        Time grid (s).
    v0, v1 : float
        Speeds (m/s, > 0) before `t_start` and after `t_end`.
    t_start, t_end : float
        Start and end of the ramp (s), ``t_end > t_start``.

    Returns
    -------
    V : ndarray
        Wind speed (m/s), constant outside [t_start, t_end].

    Raises
    ------
    ValueError
        If `t` is not a valid time grid, `v0` or `v1` is not positive or
        ``t_end <= t_start``.

    Examples
    --------
    >>> ramp_wind([0.0, 1.0, 2.0, 3.0], 8.0, 10.0, 1.0, 2.0)
    array([ 8.,  8., 10., 10.])
    """
    t = check_time_grid(t)
    v0, v1 = check_positive("v0", v0), check_positive("v1", v1)
    t_start = real_scalar("t_start", t_start)
    t_end = real_scalar("t_end", t_end)
    if t_end <= t_start:
        raise ValueError(f"t_end must be > t_start, got t_start = "
                         f"{t_start:g} s and t_end = {t_end:g} s")
    return check_wind(t, np.interp(t, [t_start, t_end], [v0, v1]))


def series_wind(t, times, speeds):
    """Wind speed interpolated linearly from a measured or generated series.

    Parameters
    ----------
    t : array_like
        Time grid (s).
    times : array_like
        Times of the series (s): finite, strictly increasing, covering
        [t[0], t[-1]] (there is no extrapolation).
    speeds : array_like
        Wind speeds of the series (m/s), same length as `times`, all > 0.

    Returns
    -------
    V : ndarray
        ``np.interp(t, times, speeds)``.

    Raises
    ------
    ValueError
        If `t` or `times` is not a valid time grid, `speeds` is not finite,
        has another length than `times` or is <= 0 somewhere, or the series
        does not cover the start or the end of `t`.

    Examples
    --------
    >>> series_wind([0.0, 0.5, 1.0], [0.0, 1.0], [8.0, 9.0])
    array([8. , 8.5, 9. ])
    """
    t = check_time_grid(t)
    times = check_time_grid(times, name="times")
    speeds = real_vector("speeds", speeds)
    if speeds.size != times.size:
        raise ValueError(f"times and speeds must have the same length, got "
                         f"{times.size} times and {speeds.size} speeds")
    check_wind(times, speeds, "speeds")
    if times[0] > t[0]:
        raise ValueError(f"the series does not cover the start of the grid: "
                         f"times[0] = {times[0]:g} s > t[0] = {t[0]:g} s")
    if times[-1] < t[-1]:
        raise ValueError(f"the series does not cover the end of the grid: "
                         f"times[-1] = {times[-1]:g} s < t[-1] = {t[-1]:g} s")
    return check_wind(t, np.interp(t, times, speeds))
