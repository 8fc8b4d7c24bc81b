"""Actuator and fatigue cost of a run: travel, duty cycle, DEL, energy.

* **Travel** Σ|Δu| (:func:`windctl.analysis.metrics.travel`) and the **travel rate**
  Σ|Δu| / T, the actuator "duty cycle" as NREL's ROSCO/WEIS toolchain
  reports it for the pitch (``avg_pitch_travel`` = ∫|u̇| dt / T, deg/s,
  computed by pCrunch from the OpenFAST outputs).
* **Direction changes** per second, the other duty-cycle reading of WEIS
  (``pitch_duty_cycle`` = number of sign changes of u̇ / T).
* **Damage-equivalent load** (DEL): the range of the constant-amplitude
  load that, applied N_eq times, does the same Palmgren–Miner damage as the
  signal's rainflow cycles::

      DEL = (Σ_i n_i S_i^m / N_eq)^(1/m)

  with S_i the rainflow ranges, n_i their counts (1 for a full cycle, 0.5
  for a half cycle of the residue, ASTM E1049-85), m the Wöhler (S–N
  curve) exponent — 4 for steel shafts (the default), 10 for composite
  blades and blade-related signals (pitch) — and N_eq the equivalent number
  of cycles, by default 1 Hz × the signal's duration (the 1-Hz DEL of
  wind-energy practice, as in MLife/pCrunch).  Rainflow counting is done by
  the `rainflow <https://pypi.org/project/rainflow/>`_ package (a core
  dependency, small and pure Python): it counts the exact reversals of the
  signal (ASTM E1049-85 §5.4.4) with no binning of the load into classes,
  has no dependencies, and is imported only when a DEL is asked for.
* **Time at limits** and **energy captured** ∫P dt.

Every function is a pure function of arrays.
"""

import warnings

import numpy as np

from .._checks import check_finite, check_positive, check_time_grid
from .metrics import saturation_fraction, travel, window_mask

__all__ = ["WOHLER_EXPONENTS", "EQUIVALENT_FREQUENCY", "travel_rate",
           "direction_changes_rate", "rainflow_cycles",
           "damage_equivalent_load", "time_at_limits", "energy",
           "cost_metrics", "COST_UNITS", "run_cost_metrics",
           "RUN_COST_UNITS", "RUN_COST_NAMES", "STRUCTURAL_LOADS",
           "STRUCTURAL_LOAD_UNITS", "STRUCTURAL_LOAD_NAMES",
           "structural_load_metrics"]

#: Wöhler exponents m: steel (low-speed shaft, drivetrain) and composite
#: (blades, and the pitch signal as a proxy of blade loads).
WOHLER_EXPONENTS = {"steel": 4.0, "composite": 10.0}

#: Frequency (Hz) of the equivalent cycles of a DEL: N_eq = 1 Hz × duration.
EQUIVALENT_FREQUENCY = 1.0

#: Units of the keys of :func:`cost_metrics` (signals in SI, pitch in deg).
COST_UNITS = {
    "Tg_travel_rate": "N*m/s", "beta_travel_rate": "deg/s",
    "Tg_direction_changes": "1/s", "beta_direction_changes": "1/s",
    "Tg_del": "N*m", "beta_del": "deg",
    "Tg_time_at_limits": "s", "beta_time_at_limits": "s",
    "energy": "J",
}


def _signal(t, u, name="u"):
    t = check_time_grid(t)
    u = check_finite(name, u)
    if u.shape != t.shape:
        raise ValueError(f"{name} must have the shape of t {t.shape}, got "
                         f"{u.shape}")
    return t, u


def travel_rate(t, u):
    """Mean actuator travel rate Σ|Δu| / (t[-1] − t[0]) (units of u per s).

    The "actuator duty cycle" as ROSCO/WEIS report it for the pitch
    (``avg_pitch_travel``).

    Examples
    --------
    >>> travel_rate([0.0, 1.0, 2.0, 4.0], [0.0, 2.0, 1.0, 1.0])
    0.75
    """
    t, u = _signal(t, u)
    return float(travel(u) / (t[-1] - t[0]))


def direction_changes_rate(t, u):
    """Number of reversals of the actuator motion per second (1/s).

    Counts the sign changes of Δu, ignoring samples where u holds still.

    Examples
    --------
    >>> direction_changes_rate([0, 1, 2, 3, 4], [0.0, 1.0, 1.0, 0.0, 1.0])
    0.5
    """
    t, u = _signal(t, u)
    step = np.sign(np.diff(u))
    step = step[step != 0]
    return float(np.count_nonzero(np.diff(step)) / (t[-1] - t[0]))


def require_rainflow():
    """The package ``rainflow`` (for the DELs), a core dependency of
    windctl.

    Raises
    ------
    ImportError
        If it is not installed (a broken install; the message says how to
        mend it).
    """
    try:
        import rainflow
    except ImportError as err:
        raise ImportError(
            "damage-equivalent loads need the package 'rainflow', a "
            "dependency of windctl: pip install rainflow") from err
    return rainflow


def rainflow_cycles(y):
    """Rainflow ranges and counts of the signal `y` (ASTM E1049-85).

    Parameters
    ----------
    y : array_like
        Load signal, 1-D, finite, at least 2 samples.

    Returns
    -------
    ranges, counts : ndarray
        Cycle ranges (units of y) and counts (1.0 full, 0.5 half cycles).

    Raises
    ------
    ValueError
        If `y` is not a finite 1-D signal of at least 2 samples.
    ImportError
        If the optional package ``rainflow`` is missing.

    Examples
    --------
    >>> rainflow_cycles([0.0, 2.0, -2.0, 2.0])
    (array([2., 4., 4.]), array([0.5, 0.5, 0.5]))
    """
    y = check_finite("y", y)
    if y.ndim != 1 or y.size < 2:
        raise ValueError(f"y must be a 1-D signal of at least 2 samples, got "
                         f"shape {y.shape}")
    cycles = [(rng, count) for rng, _, count, _, _ in
              require_rainflow().extract_cycles(y)]
    if not cycles:
        return np.zeros(0), np.zeros(0)
    ranges, counts = np.array(cycles).T
    return ranges, counts


def damage_equivalent_load(t, y, m=WOHLER_EXPONENTS["steel"], n_eq=None):
    """Damage-equivalent load (range) of the signal `y` (units of y).

    Parameters
    ----------
    t : array_like
        Time grid (s).
    y : array_like
        Load signal on `t` (e.g. a torque in N·m, pitch in deg).
    m : float, optional
        Wöhler exponent, > 0.  Default 4 (steel shafts); use 10 for
        composite (blade-related) signals, see :data:`WOHLER_EXPONENTS`.
    n_eq : float, optional
        Equivalent number of cycles, > 0.  Default 1 Hz × (t[-1] − t[0]).

    Returns
    -------
    DEL : float
        (Σ n_i S_i^m / n_eq)^(1/m); 0 for a signal without cycles.

    Raises
    ------
    ValueError
        If `t` is not a time grid, `y` is not finite or has another shape,
        or `m` or `n_eq` is not a finite positive number.
    ImportError
        If the optional package ``rainflow`` is missing.

    Examples
    --------
    >>> t = np.linspace(0.0, 10.0, 401)
    >>> y = 3 * np.cos(2 * np.pi * t)         # 10 cycles of range 6
    >>> round(damage_equivalent_load(t, y, n_eq=10), 12)
    6.0
    """
    t, y = _signal(t, y, "y")
    m = check_positive("m", m)
    if n_eq is None:
        n_eq = EQUIVALENT_FREQUENCY * (t[-1] - t[0])
    n_eq = check_positive("n_eq", n_eq)
    ranges, counts = rainflow_cycles(y)
    scale = ranges.max() if ranges.size else 0.0
    if scale == 0.0:
        return 0.0          # factored out: no overflow at m = 10
    return float(scale * (np.sum(counts * (ranges / scale) ** m) / n_eq)
                 ** (1.0 / m))


def time_at_limits(t, u, lower, upper, rtol=1e-6):
    """Time (s) the actuator spends at a limit, on a uniform grid.

    Each sample is held until the next one (the zero-order hold of a
    sampled command), so the last sample does not count; a sample is at a
    limit within `rtol` of the range, as
    :func:`windctl.analysis.metrics.saturation_fraction`.

    Raises
    ------
    ValueError
        If `t` is not a uniform time grid or `u` does not match it.

    Examples
    --------
    >>> time_at_limits([0.0, 1.0, 2.0, 3.0], [0.0, 5.0, 10.0, 10.0], 0, 10)
    2.0
    """
    t, u = _signal(t, u)
    steps = np.diff(t)
    if np.ptp(steps) > 1e-9 * max(abs(t[-1]), 1.0):
        raise ValueError("time_at_limits needs a uniform time grid")
    return float(saturation_fraction(u[:-1], lower, upper, rtol)
                 * (t[-1] - t[0]))


def energy(t, p):
    """Energy ∫P dt (J) of the power `p` (W), trapezoidal rule.

    Examples
    --------
    >>> energy([0.0, 10.0, 20.0], [0.0, 1e3, 1e3])
    15000.0
    """
    from scipy.integrate import trapezoid
    t, p = _signal(t, p, "p")
    return float(trapezoid(p, t))


def cost_metrics(t, Tg, beta, Pe, torque_limits, pitch_limits,
                 m_shaft=WOHLER_EXPONENTS["steel"],
                 m_blade=WOHLER_EXPONENTS["composite"], n_eq=None,
                 dels=True):
    """Actuator and fatigue cost of one run (see :data:`COST_UNITS`).

    Parameters
    ----------
    t : array_like
        Uniform time grid (s).
    Tg : array_like
        Generator torque on the low-speed shaft (N·m): the shaft load of a
        one-mass model.
    beta : array_like
        Pitch angle (deg).
    Pe : array_like
        Electrical power (W).
    torque_limits, pitch_limits : (float, float)
        Actuator limits (N·m; deg).
    m_shaft, m_blade : float, optional
        Wöhler exponents of the torque DEL (default 4) and the pitch DEL
        (default 10).
    n_eq : float, optional
        Equivalent number of cycles of both DELs (default 1 Hz × duration).
    dels : bool, optional
        Compute the DELs (default True; False leaves out ``Tg_del`` and
        ``beta_del`` and does not need ``rainflow``).

    Returns
    -------
    metrics : dict
        The keys of :data:`COST_UNITS`.

    Examples
    --------
    >>> t = np.arange(0.0, 10.0, 0.5)
    >>> m = cost_metrics(t, 1e5 + 0 * t, 2 + 0 * t, 6e5 + 0 * t,
    ...                  (0, 162e3), (0, 45))
    >>> m["energy"], m["Tg_del"], m["beta_travel_rate"]
    (5700000.0, 0.0, 0.0)
    """
    out = {
        "Tg_travel_rate": travel_rate(t, Tg),
        "beta_travel_rate": travel_rate(t, beta),
        "Tg_direction_changes": direction_changes_rate(t, Tg),
        "beta_direction_changes": direction_changes_rate(t, beta),
        "Tg_time_at_limits": time_at_limits(t, Tg, *torque_limits),
        "beta_time_at_limits": time_at_limits(t, beta, *pitch_limits),
        "energy": energy(t, Pe),
    }
    if dels:
        out["Tg_del"] = damage_equivalent_load(t, Tg, m_shaft, n_eq)
        out["beta_del"] = damage_equivalent_load(t, beta, m_blade, n_eq)
    return out


#: Units of the cost metrics of every scenario run
#: (:func:`run_cost_metrics`; kN·m and kWh like the paper's tables).
RUN_COST_UNITS = {
    "tg_travel_rate_knm_s": "kN*m/s", "beta_travel_rate_deg_s": "deg/s",
    "tg_direction_changes": "1/s", "beta_direction_changes": "1/s",
    "tg_del_knm": "kN*m", "beta_del_deg": "deg",
    "tg_time_at_limits_s": "s", "beta_time_at_limits_s": "s",
    "energy_kwh": "kWh",
}

#: Short description of each cost metric (without its unit).
RUN_COST_NAMES = {
    "tg_travel_rate_knm_s": "T_g travel rate (duty cycle)",
    "beta_travel_rate_deg_s": "β travel rate (duty cycle)",
    "tg_direction_changes": "T_g reversals",
    "beta_direction_changes": "β reversals",
    "tg_del_knm": "T_g DEL, generator-torque command (m = 4, 1 Hz)",
    "beta_del_deg": "β actuator-travel DEL (m = 10, 1 Hz; not a blade load)",
    "tg_time_at_limits_s": "T_g at a limit",
    "beta_time_at_limits_s": "β at a limit",
    "energy_kwh": "energy captured (P_e)",
}

_KEYS = {"Tg_travel_rate": ("tg_travel_rate_knm_s", 1e-3),
         "beta_travel_rate": ("beta_travel_rate_deg_s", 1.0),
         "Tg_direction_changes": ("tg_direction_changes", 1.0),
         "beta_direction_changes": ("beta_direction_changes", 1.0),
         "Tg_del": ("tg_del_knm", 1e-3), "beta_del": ("beta_del_deg", 1.0),
         "Tg_time_at_limits": ("tg_time_at_limits_s", 1.0),
         "beta_time_at_limits": ("beta_time_at_limits_s", 1.0),
         "energy": ("energy_kwh", 1.0 / 3.6e6)}

_warned = []


def _rainflow_available():
    try:
        require_rainflow()
    except ImportError as err:
        if not _warned:
            warnings.warn(f"{err}; the runs' metrics leave out tg_del_knm "
                          "and beta_del_deg", RuntimeWarning, stacklevel=3)
            _warned.append(True)
        return False
    return True


def run_cost_metrics(t, Tg, beta, Pe, torque_limits, pitch_limits,
                     window=None):
    """The cost metrics of a scenario run, in the units of
    :data:`RUN_COST_UNITS`, over the metric window.

    :func:`cost_metrics` (default Wöhler exponents: 4 for the
    generator-torque command, as for a steel shaft, 10 for the pitch, as for
    composite blades; the one-mass turbine has no shaft and no blade, so the
    DELs measure how the commands vary, not loads; 1-Hz equivalent cycles
    over the
    window) on the samples of `window`, renamed and converted to kN·m and
    kWh.  Without the optional package ``rainflow`` the two DELs are left
    out, with one RuntimeWarning that names the extra to install.

    Parameters
    ----------
    t, Tg, beta, Pe, torque_limits, pitch_limits
        As :func:`cost_metrics`.
    window : (float, float), optional
        Evaluation window (s); default the whole run.

    Returns
    -------
    metrics : dict

    Examples
    --------
    >>> t = np.arange(0.0, 20.0, 0.5)
    >>> m = run_cost_metrics(t, 1e5 + 0 * t, np.where(t < 5, 0.0, 2.0),
    ...                      3.6e5 + 0 * t, (0, 162e3), (0, 45), (10, 19.5))
    >>> m["energy_kwh"], m["beta_time_at_limits_s"], m["beta_del_deg"]
    (0.95, 0.0, 0.0)
    """
    t = check_time_grid(t)
    mask = np.ones(t.shape, bool) if window is None else window_mask(t,
                                                                     window)
    if np.count_nonzero(mask) < 2:
        raise ValueError(f"the window {window} holds fewer than 2 samples")
    tw = t[mask]
    sig = {name: np.asarray(x, dtype=float)[mask]
           for name, x in (("Tg", Tg), ("beta", beta), ("Pe", Pe))}
    with_del = _rainflow_available()
    out = {}
    for key, value in cost_metrics(tw, sig["Tg"], sig["beta"], sig["Pe"],
                                   torque_limits, pitch_limits,
                                   dels=with_del).items():
        name, scale = _KEYS[key]
        out[name] = value * scale
    return out



#: The structural loads of a run whose turbine has a structure
#: (:attr:`windctl.model.turbine.TurbineParams.structure`): metric name →
#: (signal, Wöhler exponent, scale from the signal's SI unit).  Both are
#: steel (the low-speed shaft, the tower), m = 4; 1-Hz equivalent cycles
#: over the window (:data:`EQUIVALENT_FREQUENCY`).
STRUCTURAL_LOADS = {
    "T_lss_del_knm": ("T_lss", WOHLER_EXPONENTS["steel"], 1e-3),
    "M_tower_base_del_mnm": ("M_tower_base", WOHLER_EXPONENTS["steel"],
                             1e-6),
}

#: Units of the :data:`STRUCTURAL_LOADS` metrics.
STRUCTURAL_LOAD_UNITS = {"T_lss_del_knm": "kN*m",
                         "M_tower_base_del_mnm": "MN*m"}

#: Short description of each :data:`STRUCTURAL_LOADS` metric.
STRUCTURAL_LOAD_NAMES = {
    "T_lss_del_knm": "low-speed-shaft torque DEL (m = 4, 1 Hz)",
    "M_tower_base_del_mnm": "tower-base fore-aft moment DEL (m = 4, 1 Hz)",
}


def structural_load_metrics(t, signals, window=None):
    """The DELs of the structural loads in `signals` that exist
    (:data:`STRUCTURAL_LOADS`), over the window.

    Parameters
    ----------
    t : array_like
        Time grid (s).
    signals : mapping
        Signals by name; those of :data:`STRUCTURAL_LOADS` that are absent
        (a rigid turbine's run) are left out.
    window : (float, float), optional
        Evaluation window (s); default the whole run.

    Returns
    -------
    metrics : dict
        In the units of :data:`STRUCTURAL_LOAD_UNITS`; empty without
        ``rainflow`` (warned once, as :func:`run_cost_metrics`).

    Examples
    --------
    >>> t = np.linspace(0.0, 100.0, 10001)
    >>> y = 4e6 + 5e4 * np.cos(2 * np.pi * 0.2 * t)   # 20 cycles, 100 kN*m
    >>> m = structural_load_metrics(t, {"T_lss": y})
    >>> round(m["T_lss_del_knm"], 3)      # 100 (20 / 100)^(1/4)
    66.874
    """
    t = check_time_grid(t)
    present = {k: v for k, v in STRUCTURAL_LOADS.items() if v[0] in signals}
    if not present or not _rainflow_available():
        return {}
    mask = np.ones(t.shape, bool) if window is None else window_mask(t,
                                                                     window)
    if np.count_nonzero(mask) < 2:
        raise ValueError(f"the window {window} holds fewer than 2 samples")
    return {key: damage_equivalent_load(
        t[mask], np.asarray(signals[signal], dtype=float)[mask], m) * scale
        for key, (signal, m, scale) in present.items()}
