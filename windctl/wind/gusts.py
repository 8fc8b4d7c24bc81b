"""Deterministic IEC 61400-1 gusts at hub height (ed. 3 §6.3.2, ed. 4 §6.3.3).

* Extreme operating gust (EOG), for 0 <= t - t_start <= T::

      V(t) = V_hub − 0.37 V_gust sin(3π t/T) (1 − cos(2π t/T)),  T = 10.5 s
      V_gust = min(1.35 (V_e1 − V_hub), 3.3 σ₁ / (1 + 0.1 D/Λ₁))

  with σ₁ of the normal turbulence model, Λ₁ = 0.7 min(z_hub, 60 m), D the
  rotor diameter and V_e1 = 0.8 V_e50 = 0.8 × 1.4 V_ref the 1-year extreme
  wind speed of the wind class.  V = V_hub outside the gust.
* Extreme coherent gust (ECD), its speed part: a rise of V_cg = 15 m/s over
  T = 10 s, V(t) = V_hub + 0.5 V_cg (1 − cos(π t/T)) (the direction change
  of the ECD is not modelled by a hub-speed signal).
* Steps: :func:`windctl.wind.step_wind`.
"""

import numpy as np

from .._checks import check_positive, check_time_grid
from ._common import real_scalar, check_wind
from .turbulence import TurbulenceParams

__all__ = ["EOG_PERIOD", "ECD_SPEED", "ECD_RISE_TIME", "extreme_wind_speeds",
           "eog_gust_amplitude", "eog_wind", "ecd_wind"]

#: Duration T of the extreme operating gust (s).
EOG_PERIOD = 10.5

#: Speed rise V_cg of the extreme coherent gust (m/s).
ECD_SPEED = 15.0

#: Rise time T of the extreme coherent gust (s).
ECD_RISE_TIME = 10.0


def extreme_wind_speeds(wind_class="I"):
    """(V_e50, V_e1) = (1.4 V_ref, 0.8 V_e50) of a wind class (m/s).

    Examples
    --------
    >>> extreme_wind_speeds("I")
    (70.0, 56.0)
    """
    v_ref = TurbulenceParams(1.0, wind_class=wind_class).v_ref
    v_e50 = 1.4 * v_ref
    return v_e50, 0.8 * v_e50


def eog_gust_amplitude(v_hub, rotor_diameter, turbulence_class="B",
                       wind_class="I", hub_height=60.0):
    """Gust magnitude V_gust of the extreme operating gust (m/s).

    Parameters
    ----------
    v_hub : float
        Hub wind speed (m/s), > 0 and below V_e1 of the wind class.
    rotor_diameter : float
        Rotor diameter D (m), > 0.
    turbulence_class, wind_class : str, optional
        IEC classes (default 'B', 'I').
    hub_height : float, optional
        Hub height (m), default 60.

    Returns
    -------
    V_gust : float
        min(1.35 (V_e1 − V_hub), 3.3 σ₁ / (1 + 0.1 D/Λ₁)).

    Raises
    ------
    ValueError
        If an input is not finite and positive, a class is unknown, or
        ``v_hub >= V_e1``.

    Examples
    --------
    >>> round(eog_gust_amplitude(10.0, 40.0), 4)   # 3.3*1.834/(1+4/42)
    5.5259
    """
    p = TurbulenceParams(v_hub, turbulence_class, wind_class, "ntm",
                         hub_height)
    diameter = check_positive("rotor_diameter", rotor_diameter)
    _, v_e1 = extreme_wind_speeds(wind_class)
    if p.v_hub >= v_e1:
        raise ValueError(f"v_hub must be < V_e1 = {v_e1:g} m/s of wind class "
                         f"{wind_class}, got {p.v_hub:g} m/s")
    return min(1.35 * (v_e1 - p.v_hub),
               3.3 * p.sigma1 / (1.0 + 0.1 * diameter / p.scale_parameter))


def eog_wind(t, v_hub, rotor_diameter, turbulence_class="B", wind_class="I",
             hub_height=60.0, t_start=0.0, period=EOG_PERIOD):
    """Extreme operating gust V(t) on the time grid `t` (m/s).

    Parameters
    ----------
    t : array_like
        Time grid (s).
    v_hub, rotor_diameter, turbulence_class, wind_class, hub_height
        As :func:`eog_gust_amplitude`.
    t_start : float, optional
        Start of the gust (s), default 0.
    period : float, optional
        Gust duration T (s), default :data:`EOG_PERIOD` = 10.5 s.

    Returns
    -------
    V : ndarray
        V_hub outside [t_start, t_start + T]; the IEC shape inside
        (V_hub − 0.185 V_gust at T/6 and 5T/6, V_hub + 0.74 V_gust at T/2).

    Raises
    ------
    ValueError
        As :func:`eog_gust_amplitude`; if `t` is not a time grid, `period`
        is not positive, `t_start` not finite, or V <= 0 somewhere.

    Examples
    --------
    >>> V = eog_wind([0.0, 5.25, 10.5], 10.0, 40.0)
    >>> [round(float(x), 4) for x in V]   # 10 + 0.74 * 5.5261 at T/2
    [10.0, 14.0892, 10.0]
    """
    t = check_time_grid(t)
    gust = eog_gust_amplitude(v_hub, rotor_diameter, turbulence_class,
                              wind_class, hub_height)
    period = check_positive("period", period)
    tau = t - real_scalar("t_start", t_start)
    inside = (tau >= 0) & (tau <= period)
    shape = np.sin(3 * np.pi * tau / period) * (
        1 - np.cos(2 * np.pi * tau / period))
    v = float(v_hub) - 0.37 * gust * np.where(inside, shape, 0.0)
    return check_wind(t, v)


def ecd_wind(t, v_hub, t_start=0.0, v_cg=ECD_SPEED,
             rise_time=ECD_RISE_TIME):
    """Speed part of the extreme coherent gust V(t) on the grid `t` (m/s).

    Parameters
    ----------
    t : array_like
        Time grid (s).
    v_hub : float
        Hub wind speed before the gust (m/s), > 0.
    t_start : float, optional
        Start of the rise (s), default 0.
    v_cg : float, optional
        Speed rise (m/s), default :data:`ECD_SPEED` = 15.
    rise_time : float, optional
        Rise time T (s), default :data:`ECD_RISE_TIME` = 10.

    Returns
    -------
    V : ndarray
        V_hub before t_start, V_hub + 0.5 V_cg (1 − cos(π τ/T)) during the
        rise (τ = t − t_start), V_hub + V_cg after it.

    Raises
    ------
    ValueError
        If `t` is not a time grid or an input is not finite (and positive
        for `v_hub`, `v_cg`, `rise_time`).

    Examples
    --------
    >>> ecd_wind([0.0, 5.0, 10.0, 20.0], 10.0)
    array([10. , 17.5, 25. , 25. ])
    """
    t = check_time_grid(t)
    v_hub = check_positive("v_hub", v_hub)
    v_cg = check_positive("v_cg", v_cg)
    rise_time = check_positive("rise_time", rise_time)
    tau = np.clip(t - real_scalar("t_start", t_start), 0.0, rise_time)
    return check_wind(t, v_hub + 0.5 * v_cg * (1 - np.cos(np.pi * tau
                                                             / rise_time)))
