"""Performance metrics of a run, as in the paper's Tables VI and IX.

Over t ∈ [t_start, t_end] (the paper: [60, 600] s, "where the steady
state is established"):

* ``mae`` = mean |e| and ``std`` = standard deviation of the *signed*
  error e (the ratio std/MAE ≈ 1.15–1.3 of every row of the paper's tables
  fits this reading, not the standard deviation of |e|), and ``rms``;
* ω: e = ω − ω* (rad/s); P_e: e = P_e − P_rated (reported in kW);
* the low-wind objective: the mean aerodynamic power P_t (kW) — what the
  paper's Table VI calls "P_t MAE";
* time in saturation of each actuator, and actuator travel Σ|Δu|;
* overspeed as a safety event (:func:`overspeed_metrics`, over the whole
  run): upward crossings of the overspeed limit, the time above it and the
  peak ω / ω_rated;
* what the actuators did: the range of the torque command and of the
  applied torque (they differ under an actuator fault), the mean command
  and pitch, and the RMS rates of ω and P_e (the size of dy/dt that the
  iP's α is chosen against).

All functions are pure functions of arrays.
"""

import numpy as np

from .._checks import check_finite, check_positive, check_real, check_time_grid

__all__ = ["error_stats", "saturation_fraction", "travel", "window_mask",
           "rate_rms", "run_metrics", "METRIC_WINDOW", "actuator_metrics",
           "RATE_LIMITED_MAX", "RATE_TOLERANCE", "overspeed_metrics",
           "OVERSPEED_METRICS"]

#: The paper's evaluation window (s).
METRIC_WINDOW = (60.0, 600.0)

#: Largest fraction of the metric window an actuator may spend at its rate
#: limit in a run called realisable (:func:`actuator_metrics`): 10 %.  A
#: pitch system rides its rate limit in gusts and in the transients of a
#: step; a controller that keeps it there for more than a tenth of the
#: time asks for a faster actuator than the turbine has, and its tracking
#: is the rate limit's, not the controller's.
RATE_LIMITED_MAX = 0.10

#: Relative tolerance of "at the rate limit": a sample's rate |Δu|/dt
#: counts as limited when it is at least (1 − RATE_TOLERANCE) × the limit.
RATE_TOLERANCE = 1e-6
#: The metrics of :func:`overspeed_metrics` and their units.
OVERSPEED_METRICS = {"overspeed_events": "count",
                     "overspeed_time_s": "s",
                     "omega_max_ratio": "-"}


def error_stats(e):
    """(MAE, standard deviation of the signed error, RMS) of `e`.

    Examples
    --------
    >>> windctl.analysis.metrics.error_stats([1.0, -1.0, 3.0])
    (1.6666666666666667, 1.632993161855452, 1.9148542155126762)
    """
    e = check_finite("e", e)
    if e.size == 0:
        raise ValueError("no samples in the metric window")
    return (float(np.mean(np.abs(e))), float(np.std(e)),
            float(np.sqrt(np.mean(e ** 2))))


def saturation_fraction(u, u_min, u_max, rtol=1e-6):
    """Fraction of samples at (within rtol of the range of) a limit."""
    u = check_finite("u", u)
    tol = rtol * (u_max - u_min) if np.isfinite(u_max - u_min) else 0.0
    return float(np.mean((u <= u_min + tol) | (u >= u_max - tol)))


def travel(u):
    """Total variation Σ |u_k − u_{k−1}| (units of u)."""
    return float(np.sum(np.abs(np.diff(check_finite("u", u)))))


def window_mask(t, window, what="t"):
    """Boolean mask of the samples of `t` in [t_start, t_end].

    Raises
    ------
    ValueError
        If t_start >= t_end, or no sample of `t` falls in the window
        (`what` names the samples in the message).

    Examples
    --------
    >>> windctl.analysis.metrics.window_mask(np.arange(5.0), (1, 3)).tolist()
    [False, True, True, True, False]
    """
    lo, hi = window
    if not lo < hi:
        raise ValueError(f"the window needs t_start < t_end, got "
                         f"{(lo, hi)}")
    m = (t >= lo) & (t <= hi)
    if not m.any():
        raise ValueError(f"no samples of {what} in the window {(lo, hi)}")
    return m


def rate_rms(t, y):
    """RMS of the backward-difference rate Δy/Δt of samples `y` on `t`.

    Examples
    --------
    >>> windctl.analysis.metrics.rate_rms(np.arange(4.0), [0.0, 2.0, 0.0, 2.0])
    2.0
    """
    t, y = np.asarray(t, dtype=float), check_finite("y", y)
    if y.size < 2:
        raise ValueError("a rate needs at least 2 samples in the window")
    return float(np.sqrt(np.mean((np.diff(y) / np.diff(t)) ** 2)))


def run_metrics(t, signals, omega_ref, power_ref=None, torque_max=162e3,
                pitch_limits=(0.0, 45.0), window=METRIC_WINDOW):
    """The metrics of one run over a time window.

    Parameters
    ----------
    t : array_like
        Time grid (s).
    signals : dict of array_like
        At least ``omega`` (rad/s), ``Pt``, ``Pe`` (W), ``Tg_cmd`` (N·m)
        and ``beta`` (deg) on `t`; optionally ``Tg``, the applied torque
        (N·m), for its range.
    omega_ref : array_like
        Speed reference the error is taken against (rad/s).
    power_ref : float, optional
        Rated power (W): adds the P_e error metrics (high wind).
    torque_max : float
        Torque limit (N·m) for the saturation fraction.
    pitch_limits : (float, float)
        Pitch limits (deg).
    window : (float, float)
        Evaluation window [t_start, t_end] (s).

    Returns
    -------
    metrics : dict
        ``omega_mae``, ``omega_std``, ``omega_rms``, ``omega_mean``
        (rad/s);
        ``pt_mean_kw``, ``pe_mean_kw``; with `power_ref` also
        ``pe_mae_kw``, ``pe_std_kw``, ``pe_rms_kw``; ``tg_saturation``
        (fraction of time the torque *command* is at 0 or `torque_max`)
        and ``beta_saturation`` (fractions); ``tg_travel_knm`` (kN·m) and
        ``beta_travel_deg``; ``tg_cmd_min_knm``, ``tg_cmd_max_knm``,
        ``tg_cmd_mean_knm`` (the command) and, with ``Tg``,
        ``tg_min_knm``, ``tg_max_knm`` (the applied torque);
        ``beta_mean_deg``; ``omega_rate_rms`` (rad/s²) and
        ``pe_rate_rms_kw`` (kW/s), RMS of Δy/Δt.

    Raises
    ------
    ValueError
        If the window holds no sample, or a signal is not finite.
    """
    m = window_mask(check_time_grid(t), window)

    def sig(name):
        return np.asarray(signals[name], dtype=float)[m]

    e = sig("omega") - np.asarray(omega_ref, dtype=float)[m]
    out = dict(zip(("omega_mae", "omega_std", "omega_rms"), error_stats(e)))
    out["omega_mean"] = float(np.mean(sig("omega")))
    out["pt_mean_kw"] = float(np.mean(sig("Pt"))) / 1e3
    out["pe_mean_kw"] = float(np.mean(sig("Pe"))) / 1e3
    if power_ref is not None:
        stats = error_stats((sig("Pe") - power_ref) / 1e3)
        out.update(zip(("pe_mae_kw", "pe_std_kw", "pe_rms_kw"), stats))
    out["tg_saturation"] = saturation_fraction(sig("Tg_cmd"), 0.0,
                                               torque_max)
    out["beta_saturation"] = saturation_fraction(sig("beta"), *pitch_limits)
    out["tg_travel_knm"] = travel(sig("Tg_cmd")) / 1e3
    out["beta_travel_deg"] = travel(sig("beta"))
    cmd = sig("Tg_cmd") / 1e3
    out.update(tg_cmd_min_knm=float(cmd.min()),
               tg_cmd_max_knm=float(cmd.max()),
               tg_cmd_mean_knm=float(cmd.mean()))
    if "Tg" in signals:
        tg = sig("Tg") / 1e3
        out.update(tg_min_knm=float(tg.min()), tg_max_knm=float(tg.max()))
    out["beta_mean_deg"] = float(np.mean(sig("beta")))
    tw = np.asarray(t, dtype=float)[m]
    out["omega_rate_rms"] = rate_rms(tw, sig("omega"))
    out["pe_rate_rms_kw"] = rate_rms(tw, sig("Pe")) / 1e3
    return out


def actuator_metrics(t, pitch, torque, pitch_rate_max, torque_rate_max,
                     window=METRIC_WINDOW, rate_limited_max=None):
    """What a run asks of its actuators, against what they can do.

    The demanded rate of an actuator is the backward-difference rate
    |Δu|/Δt of its command over the window: the pitch command β (deg) and
    the generator-torque command T_g,cmd (N·m).  An unlimited controller
    (the paper's reading) may demand more than the limit; a rate-limited
    one demands at most the limit, and its fraction of time *at* the limit
    says how often the limit decides instead of the controller.

    Parameters
    ----------
    t : array_like
        Time grid (s).
    pitch, torque : array_like
        Pitch command (deg) and torque command (N·m) on `t`.
    pitch_rate_max, torque_rate_max : float
        The turbine's limits (deg/s, N·m/s), > 0; inf: none (never
        exceeded, never at the limit).
    window : (float, float)
        Evaluation window (s); the rates are those of the samples in it
        (the first sample's rate from the sample before it, if any).
    rate_limited_max : float or None
        Largest fraction of time at a limit of a realisable run, in
        [0, 1]; default None: :data:`RATE_LIMITED_MAX` (0.10).

    Returns
    -------
    metrics : dict
        ``pitch_rate_demand_max`` (deg/s) and ``torque_rate_demand_max_knm``
        (kN·m/s), the largest demanded rates; ``pitch_rate_limited`` and
        ``torque_rate_limited``, the fractions of the window's samples
        whose rate is at or above the limit (within
        :data:`RATE_TOLERANCE`); ``actuators_realisable``, 1.0 when, for
        both actuators, the largest demand is within the limit (to
        :data:`RATE_TOLERANCE`) and the fraction at the limit is at most
        `rate_limited_max`, else 0.0.

    Raises
    ------
    ValueError
        If a limit is not > 0 (or NaN), `rate_limited_max` is outside
        [0, 1], a signal is not finite, or the window holds fewer than 2
        samples.
    TypeError
        If a limit or `rate_limited_max` is not a real number
        (:class:`windctl._checks.InputTypeError`, also a ValueError).

    Examples
    --------
    A pitch that steps by 4 deg in one sample of 0.05 s demands 80 deg/s:

    >>> t = np.arange(0.0, 1.0, 0.05)
    >>> beta = np.where(t < 0.5, 0.0, 4.0)
    >>> m = actuator_metrics(t, beta, np.zeros_like(t), 10.0, 1e5,
    ...                      window=(0.0, 1.0))
    >>> round(m["pitch_rate_demand_max"], 6), m["actuators_realisable"]
    (80.0, 0.0)
    """
    t = check_time_grid(t)
    limits = {}
    for name, value in (("pitch_rate_max", pitch_rate_max),
                        ("torque_rate_max", torque_rate_max)):
        value = check_real(name, value, finite=False)
        if not value > 0:
            raise ValueError(f"{name} must be > 0 (inf: no limit), got "
                             f"{value!r}")
        limits[name] = value
    frac = RATE_LIMITED_MAX if rate_limited_max is None \
        else check_real("rate_limited_max", rate_limited_max)
    if not 0.0 <= frac <= 1.0:
        raise ValueError(f"rate_limited_max must be in [0, 1], got "
                         f"{rate_limited_max!r}")
    m = window_mask(t, window)
    first = int(np.argmax(m))
    m[max(first - 1, 0)] = True           # the rate of the first sample
    if m.sum() < 2:
        raise ValueError(f"actuator rates need at least 2 samples in the "
                         f"window {tuple(window)}")
    tw = t[m]
    out, ok = {}, True
    for key, u, limit, scale in (
            ("pitch", pitch, limits["pitch_rate_max"], 1.0),
            ("torque", torque, limits["torque_rate_max"], 1e3)):
        u = check_finite(key, u)[m]
        rate = np.abs(np.diff(u)) / np.diff(tw)
        demand = float(rate.max())
        at_limit = float(np.mean(rate >= (1 - RATE_TOLERANCE) * limit))
        name = "pitch_rate_demand_max" if key == "pitch" \
            else "torque_rate_demand_max_knm"
        out[name] = demand / scale
        out[f"{key}_rate_limited"] = at_limit
        ok = ok and demand <= (1 + RATE_TOLERANCE) * limit \
            and at_limit <= frac
    out["actuators_realisable"] = 1.0 if ok else 0.0
    return out


def overspeed_metrics(t, omega, omega_limit, omega_rated):
    """Overspeed as a safety event: crossings of the overspeed limit.

    Parameters
    ----------
    t : array_like
        Time grid (s), increasing.
    omega : array_like
        Rotor speed (rad/s) on `t`.
    omega_limit : float
        The overspeed safety limit (rad/s), e.g.
        :attr:`windctl.TurbineParams.omega_overspeed`.
    omega_rated : float
        Rated rotor speed (rad/s), the ratio's denominator.

    Returns
    -------
    metrics : dict
        ``overspeed_events``: upward crossings of the limit (a sample
        above it after one at or below it; a run that starts above it
        counts one), the number of times a protection system that trips
        on the raw speed would act (float, for the tables);
        ``overspeed_time_s``: the time (s) above the limit, each sample
        above it held until the next; ``omega_max_ratio``: max ω /
        `omega_rated`.

    Raises
    ------
    ValueError
        If `omega` is not finite or its length differs from `t`'s, or a
        limit is not finite and positive.

    Examples
    --------
    >>> m = windctl.analysis.metrics.overspeed_metrics(
    ...     [0.0, 1.0, 2.0, 3.0, 4.0], [1.0, 1.3, 1.1, 1.25, 1.0], 1.2, 1.0)
    >>> m["overspeed_events"], m["overspeed_time_s"], m["omega_max_ratio"]
    (2.0, 2.0, 1.3)
    """
    t = np.asarray(t, dtype=float)
    w = check_finite("omega", omega)
    if w.shape != t.shape or w.ndim != 1 or w.size < 1:
        raise ValueError(f"omega has shape {w.shape}; t has {t.shape}")
    lim = check_positive("omega_limit", omega_limit)
    rated = check_positive("omega_rated", omega_rated)
    above = w > lim
    events = int(above[0]) + int(np.sum(above[1:] & ~above[:-1]))
    held = np.diff(t)[above[:-1]]
    return {"overspeed_events": float(events),
            "overspeed_time_s": float(np.sum(held)),
            "omega_max_ratio": float(np.max(w) / rated)}
