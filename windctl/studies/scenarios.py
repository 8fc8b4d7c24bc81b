"""The paper's scenarios, with the paper's controller gains as presets.

Scenarios (Section IV), each 600 s, run with
:func:`control.input_output_response` on the discrete-time loops of
:mod:`windctl.sim.loops`:

``low-wind``          SISO torque loop, V_moy = 7/8/9 m/s (switch at 200,
                      400 s), pitch held at 0°.
``high-wind``         2×2 MIMO loop, V_moy = 16/20 m/s (switch at 300 s),
                      initial pitch 30° (as the paper's Fig. 9).
``fault-efficiency``  high-wind loop at V_moy = 16 m/s, T_applied =
                      0.85 T_g from 300 s.
``fault-bias``        the same with T_applied = T_g − 50 kN·m from 300 s.

IEC 61400-1 load cases (beyond the paper), for any controller and turbine:

``turbulent``         IEC normal turbulence (Kaimal, :func:`windctl.wind.
                      turbulent_wind`) of mean ``wind_mean``, class
                      ``turbulence_class``, seed ``seed`` (DLC 1.2-like).
``eog``               IEC extreme operating gust (:func:`windctl.wind.
                      eog_wind`) at ``wind_mean``, centred in the metric
                      window unless ``gust_time`` is given; the IEC means
                      are :func:`eog_wind_speeds` (rated ∓ 2 m/s, cut-out).

The loop of a load case follows the paper's split: the low-wind torque loop
(ω* = λ_opt V/R, pitch at its minimum) for ``wind_mean`` below the rated
wind speed (:func:`windctl.model.steady.rated_wind_speed`, 10.9 m/s for the
paper's turbine), the high-wind MIMO loop (ω_rated, P_rated) above it.  The
paper has no switching logic, so means within :data:`RATED_BAND` of rated,
where the wind crosses rated all the time and neither loop applies, are
refused (:func:`load_case_loop`).  The run starts at the steady operating
point (:func:`windctl.model.steady.operating_point`) of its first wind sample.

The turbulent wind is rotor-effective by default (``rotor_filter=True``:
the disc average under the IEC exponential coherence, the default filter
of :mod:`windctl.wind.turbulence`): the
one-mass model has one rigid rotor, which feels the wind averaged over its
disc, not the point wind at the hub; point turbulence would drive it, its
actuators and the DELs with eddies smaller than the rotor that it does not
feel.  ``rotor_filter=False`` gives the point wind.  Speeds are kept above
:data:`MIN_WIND` (a low mean at class A can touch 0 m/s).  The seed fixes
the wind: every controller run with the same seed, mean wind, duration
and dt sees the same wind, and each mean wind has its own random stream
(the same seed at two means gives independent records).

Controllers: ``ip`` (the paper's Tables IV and VII), ``pi`` (Tables V
and VIII) and ``pi-zn`` (windctl's Ziegler–Nichols PI gains, :func:`zn_pi_params`).

Units and signs of the paper's gains, converted explicitly here
-----------------------------------------------------------------
* iP: α·u must be of the size of dy/dt.  With α = 5e−4 that holds for T_g
  in kN·m, so the paper's torque gains are per kN·m (and per degree for
  the pitch); windctl is SI: α_SI = α / 1000 per N·m.  For T_g → P_e,
  α = 1000 kW/s per kN·m is the same number in W/s per N·m.
* iP signs: the paper prints (K_P, α) = (−0.45, 5e−4) and (−4, 1) for the
  speed loops, whose plant gain is negative, and (3, 1000) for the power
  loop, whose plant gain is positive.  Taken literally (e = y − y*,
  u = T_g; option ``ip_signs="literal"``, an extra row of the
  reproduction) the speed loops stay bounded but degrade: the low-wind
  torque sits at a limit most of the time (the reproduction report gives
  the numbers); the reading that makes every row work is "α is a magnitude and K_P carries the sign
  of the plant gain", i.e. u = −T_g (or −β) and e = y* − y in the speed
  loops.  In windctl's convention (e = y − y*, K_P > 0, α signed like the
  plant gain) that is K_P = σ K_P', α = σ α' with σ the sign of the plant
  gain: (0.45, −5e−7 per N·m), (4, −1 per deg), (3, 1000).
* τ = 20: seconds or samples is not said.  Default ``"seconds"``; the
  reproduction shows ``"samples"`` (τ = 20 dt) as an extra row.
* PI gains: the errors are e = y − y* as in the iP.  Low wind K_P = 500,
  K_I = 10 read in kN·m (the unit the iP's α implies): 5e5 N·m/(rad/s),
  1e4 N·m/rad — stable; the N·m reading (500, 10) is an extra row.  High
  wind, pitch K_P = −0.006, K_I = 0.52 in deg/(rad/s) and deg/rad: the
  tiny K_P has the wrong sign but the integral dominates and the loop is
  stable; torque K_P = −3e−4, K_I = −2.6e−4 in kN·m/kW = N·m/W (signs
  right for T_g → P_e).

Sample period: ``dt = 0.05 s`` by default.  The fastest wind harmonic
(3.696 rad/s) gets 34 samples a period, the fastest loop (pitch iP,
K_P = 4 1/s) has K_P dt = 0.2, and the zero-order-hold delay dt/2 =
25 ms is small against the rotor's time constant; a 600 s run is 12,000
steps, ≈ 2–4.5 s through python-control (``benchmarks/``).  The
reproduction shows dt = 0.1 s as an extra row.
"""

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace

import numpy as np

from .._checks import (check_choice, check_positive, check_real, check_bool,
                       check_int, check_instance, check_seed, InputTypeError)
from ..analysis.loads import run_cost_metrics, structural_load_metrics
from ..analysis.metrics import (run_metrics, actuator_metrics,
                                overspeed_metrics, METRIC_WINDOW)
from ..config import ENGINES, ACTUATOR_READINGS, default
from ..control import IPParams, PIParams
from ..control.faults import efficiency_fault, bias_fault
from ..design.lags import parse_lags
from ..design.tuning import tune_loop
from ..model.steady import operating_point, rated_wind_speed, region2_speed
from ..model.turbine import TurbineParams, load_turbine
from ..sim.loops import Loop
from ..sim.result import ScenarioResult, TIMESERIES_COLUMNS
from ..sim.run import simulate
from ..wind import (paper_low_wind, paper_high_wind, harmonic_wind,
                    TurbulenceParams, turbulent_wind, eog_wind,
                    TURBULENCE_CLASSES, WIND_CLASSES, EOG_PERIOD)

__all__ = ["SCENARIOS", "CONTROLLERS", "ScenarioOptions", "ScenarioResult",
           "paper_ip_params", "paper_pi_params", "controller_params",
           "run_scenario", "register_controller", "PAPER_GAINS",
           "zn_tuning", "zn_pi_params", "ZN_TUNING_WINDS",
           "TIMESERIES_COLUMNS", "MAX_SAMPLES", "MAX_SUBSTEPS",
           "IP_SIGN_READINGS", "LOW_WIND_PITCH_MODES", "FAULT_WINDS",
           "FAULT_WIND_SPEED", "ENGINES", "LOAD_CASES", "ALL_SCENARIOS",
           "RATED_BAND", "MIN_WIND", "load_case_loop",
           "load_case_wind", "eog_wind_speeds", "loop_kind", "ZN_LOOPS",
           "LOOP_NAMES", "unregister_controller",
           "zn_loop_lags", "actuator_reading", "rate_limits"]

#: The paper's scenarios (:func:`windctl.report.reproduction.reproduce` runs them).
SCENARIOS = ("low-wind", "high-wind", "fault-efficiency", "fault-bias")

#: Largest number of samples of a run (duration / dt): 10**6 is 13.9 h at
#: dt = 0.05 s, minutes through python-control; beyond, a typo (a dt of
#: 1e-9 s) would look like a hang and exhaust the memory.
MAX_SAMPLES = 10 ** 6

#: Largest number of RK4 substeps per sample: 1000 steps of dt / 1000 =
#: 50 µs at dt = 0.05 s, far below the rotor's time constant (J / (∂T/∂ω)
#: of seconds); more only costs time.
MAX_SUBSTEPS = 1000

#: The IEC load-case scenarios (their wind from the options).
LOAD_CASES = ("turbulent", "eog")

#: Every scenario :func:`run_scenario` runs.
ALL_SCENARIOS = SCENARIOS + LOAD_CASES

#: Half width (m/s) of the band around the rated wind speed in which a
#: load case is refused: neither the low- nor the high-wind loop applies.
RATED_BAND = 0.5

#: Lowest wind speed (m/s) of a turbulent record: lower samples are raised
#: to it (a one-mass model at 0 m/s leaves the Cp surface's domain).
MIN_WIND = 0.5

#: kN·m → N·m
KNM = 1e3

#: The paper's gains as printed, with the units windctl reads them in.
PAPER_GAINS = {
    "ip": {
        "low-wind": {"torque": dict(K_P=-0.45, alpha=5e-4, tau=20,
                                    alpha_unit="rad/s^2 per kN*m")},
        "high-wind": {"pitch": dict(K_P=-4.0, alpha=1.0, tau=20,
                                    alpha_unit="rad/s^2 per deg"),
                      "torque": dict(K_P=3.0, alpha=1000.0, tau=20,
                                     alpha_unit="kW/s per kN*m")},
    },
    "pi": {
        "low-wind": {"torque": dict(Kp=500.0, Ki=10.0,
                                    unit="kN*m per rad/s (Ki: per rad)")},
        "high-wind": {"pitch": dict(Kp=-0.006, Ki=0.52,
                                    unit="deg per rad/s (Ki: per rad)"),
                      "torque": dict(Kp=-0.0003, Ki=-0.00026,
                                     unit="kN*m per kW (Ki: per kW*s)")},
    },
}

#: Readings of the paper's iP signs (:attr:`ScenarioOptions.ip_signs`).
IP_SIGN_READINGS = ("plant", "literal")
#: Low-wind pitch modes (:attr:`ScenarioOptions.low_wind_pitch`).
LOW_WIND_PITCH_MODES = ("held", "optimal")
#: Winds of the fault runs (:attr:`ScenarioOptions.fault_wind`).
FAULT_WINDS = ("harmonic", "constant")
#: Mean wind speed of the fault runs (m/s).
FAULT_WIND_SPEED = 16.0


@dataclass(frozen=True)
class ScenarioOptions:
    """The choices the paper leaves open, each with a documented default.

    Parameters
    ----------
    dt : float
        Sample period (s), default 0.05 (see the module docstring).
    duration : float
        Length of a run (s), default 600.
    window_reading : str
        The paper's τ = 20: ``"seconds"`` (default) or ``"samples"``.
    estimator : str
        iP estimator of F: ``"algebraic"`` (default, the paper's first
        approach) or ``"mean"`` (the second approach's meaningful form).
    reference_filter : float or None
        Low-pass time constant (s) on the low-wind ω*; default None (as the
        paper).
    reference_derivative : bool
        iP uses dy*/dt (default True, the paper's law).
    pi_torque_unit : str
        Unit of the paper's low-wind PI gains: ``"kN*m"`` (default) or
        ``"N*m"``.
    initial_pitch : float
        Pitch at t = 0 in the high-wind and fault runs (deg), default 30
        (the paper's Fig. 9); within the turbine's pitch limits (refused
        outside them, not clipped).
    turbine : TurbineParams or None
        The turbine (default, or None: the paper's; ω_rated = 4.6 rad/s).
    omega_rated : float or None
        High-wind speed reference (rad/s), overriding
        ``turbine.omega_rated``.  The paper does not state it; 4.6 rad/s
        fits its text, 4.29 rad/s is the optimal-λ speed at rated wind.
    substeps : int
        RK4 steps per sample in the turbine block, 1 to
        :data:`MAX_SUBSTEPS`.
    zn_lags : str
        Lags the ``pi-zn`` gains are tuned with: ``"matched"`` (default:
        the lags of the simulated loop — the sample-and-hold of dt, plus
        the one-sample power measurement delay in the torque-power loop),
        ``"default"`` (:func:`windctl.design.lags.default_lags`, realistic
        actuators that the simulation does not have), or a
        :func:`windctl.design.lags.parse_lags` string.
    metric_window : (float, float) or None
        Evaluation window (s); default None: (60, duration) as the paper, or
        the whole run if it is not longer than 60 s.
    fault_time : float
        Time (s) of the actuator fault in the fault scenarios, default 300;
        must fall inside the run.
    ip_signs : str
        How the paper's iP signs are read: ``"plant"`` (default: α is a
        magnitude, K_P and α get the sign of the plant gain, see the
        module docstring) or ``"literal"`` (the printed (K_P, α) with
        e = y − y* and u = T_g or β, as the paper's formulas say).
    low_wind_pitch : str
        Low-wind pitch: ``"held"`` (default, at the fine pitch 0°) or
        ``"optimal"`` (β = argmax Cp(λ, β) over [0°, 2°] at the measured
        λ, :func:`windctl.control.references.optimal_pitch` — the paper's "β
        varies between 0 and 2 degrees … to recover the maximum energy").
    fault_wind : str
        Wind of the fault scenarios (the paper: "a wind speed equal to
        16 m/s"): ``"harmonic"`` (default, the harmonic wind with
        V_moy = 16 m/s and the Table III amplitudes) or ``"constant"``
        (V = 16 m/s).
    wind_mean : float
        Mean hub wind (m/s) of the load cases, default 8 (the middle of
        the paper's low-wind schedule); not within :data:`RATED_BAND` of
        the rated wind speed.
    turbulence_class : str
        IEC turbulence class of the load cases: ``"A+"``, ``"A"``,
        ``"B"`` (default), ``"C"``.
    wind_class : str
        IEC wind class ``"I"`` (default), ``"II"``, ``"III"``: V_e1 of the
        EOG (and V_ave of :func:`windctl.studies.compare.compare`'s AEP).
    seed : int
        Seed (>= 0) of the turbulent wind, default 0.
    rotor_filter : bool
        Rotor-effective turbulent wind (default True, see the module
        docstring); False: point wind.
    gust_time : float or None
        Start (s) of the EOG; default None: the gust (10.5 s) is centred
        in the metric window.  The gust must lie in the window.
    fault_value : float or None
        Size of the fault: the efficiency k of ``fault-efficiency``
        (T = k T_cmd) or the bias b (N·m) of ``fault-bias`` (T = T_cmd −
        b); default None: the paper's k = 0.85, b = 50 kN·m
        (:mod:`windctl.control.faults`).
    actuators : str or None
        The actuators the preset controllers (``ip``, ``pi``, ``pi-zn``)
        drive (:data:`windctl.config.ACTUATOR_READINGS`): ``"paper"`` (the
        paper's literal reading: no rate limit, a command may jump by any
        amount in one sample) or ``"realisable"`` (the pitch command rate
        limited at ``turbine.pitch_rate_max``, the torque command at
        ``turbine.torque_rate_max``, inside the controller, so that the
        iP's estimator and the PI's anti-windup see the applied command).
        Default None: ``windctl.config.defaults["paper.actuators"]``
        ("paper") for the paper's :data:`SCENARIOS`,
        ``defaults["study.actuators"]`` ("realisable") for the
        :data:`LOAD_CASES` (:func:`actuator_reading`).  Every run's
        metrics say whether its demands are realisable
        (:func:`windctl.analysis.metrics.actuator_metrics`).

    Raises
    ------
    ValueError
        For a value outside its rule (each message names the field and
        the rule), or more than :data:`MAX_SAMPLES` samples.
    TypeError
        For a value of the wrong type, e.g. a string for a number, a
        string for a bool, a `turbine` that is not a
        :class:`TurbineParams` (:class:`windctl._checks.InputTypeError`,
        also a ValueError).
    """

    dt: float = 0.05
    duration: float = 600.0
    window_reading: str = "seconds"
    estimator: str = "algebraic"
    reference_filter: float = None
    reference_derivative: bool = True
    pi_torque_unit: str = "kN*m"
    initial_pitch: float = 30.0
    turbine: TurbineParams = field(default_factory=TurbineParams)
    omega_rated: float = None
    substeps: int = 1
    zn_lags: str = "matched"
    metric_window: tuple = None
    fault_time: float = 300.0
    ip_signs: str = "plant"
    low_wind_pitch: str = "held"
    fault_wind: str = "harmonic"
    wind_mean: float = 8.0
    turbulence_class: str = "B"
    wind_class: str = "I"
    seed: int = 0
    rotor_filter: bool = True
    gust_time: float = None
    fault_value: float = None
    actuators: str = None

    def __post_init__(self):
        def put(name, value):
            object.__setattr__(self, name, value)

        put("dt", check_positive("dt", self.dt))
        put("duration", check_positive("duration", self.duration))
        check_choice("window_reading", self.window_reading,
                     ("seconds", "samples"))
        check_choice("estimator", self.estimator, ("algebraic", "mean"))
        check_choice("pi_torque_unit", self.pi_torque_unit, ("kN*m", "N*m"))
        if self.reference_filter is not None:
            put("reference_filter",
                check_positive("reference_filter", self.reference_filter))
        put("reference_derivative", check_bool("reference_derivative",
                                               self.reference_derivative))
        if self.turbine is None:            # as everywhere: the paper's
            put("turbine", TurbineParams())
        check_instance("turbine", self.turbine, TurbineParams)
        check_choice("ip_signs", self.ip_signs, IP_SIGN_READINGS)
        check_choice("low_wind_pitch", self.low_wind_pitch,
                     LOW_WIND_PITCH_MODES)
        check_choice("fault_wind", self.fault_wind, FAULT_WINDS)
        if self.omega_rated is not None:
            put("turbine", replace(self.turbine,
                                   omega_rated=self.omega_rated))
            put("omega_rated", self.turbine.omega_rated)
        t = self.turbine
        pitch = check_real("initial_pitch", self.initial_pitch)
        if not t.pitch_min <= pitch <= t.pitch_max:
            raise ValueError(
                f"initial_pitch = {pitch:g} deg must lie within the "
                f"turbine's pitch limits [{t.pitch_min:g}, {t.pitch_max:g}] "
                "deg")
        put("initial_pitch", pitch)
        put("substeps", check_int("substeps", self.substeps, 1, MAX_SUBSTEPS))
        if not isinstance(self.zn_lags, str):
            raise InputTypeError(f"zn_lags must be a string, got "
                                 f"{self.zn_lags!r}")
        if self.zn_lags != "matched":
            for loop in ("torque-speed", "pitch-speed", "torque-power"):
                parse_lags(self.zn_lags, loop)
        put("fault_time", check_real("fault_time", self.fault_time))
        if self.fault_value is not None:    # its rule: windctl.control.faults
            put("fault_value", check_real("fault_value", self.fault_value))
        n = self.duration / self.dt        # a float: may be huge, or inf
        if n < 9.5:
            raise ValueError(
                f"duration = {self.duration:g} s must be at least 10 "
                f"samples of dt = {self.dt:g} s")
        if n > MAX_SAMPLES:
            raise ValueError(
                f"duration / dt = {self.duration:g} s / {self.dt:g} s is "
                f"{n:.10g} samples; at most MAX_SAMPLES = {MAX_SAMPLES} are "
                "allowed (a larger dt or a shorter run)")
        if self.metric_window is not None:
            mw = self.metric_window
            if isinstance(mw, (str, bytes)) or not hasattr(mw, "__len__") \
                    or len(mw) != 2:
                raise InputTypeError(
                    f"metric_window must be a pair (start, end) in s, got "
                    f"{mw!r}")
            put("metric_window", (check_real("metric_window start", mw[0]),
                                  check_real("metric_window end", mw[1])))
        lo, hi = self.window
        if not 0 <= lo < hi <= self.duration + self.dt / 2:
            raise ValueError(f"metric_window {self.metric_window} must lie "
                             f"in [0, duration = {self.duration:g}] s")
        put("wind_mean", check_positive("wind_mean", self.wind_mean))
        check_choice("turbulence_class", self.turbulence_class,
                     tuple(TURBULENCE_CLASSES))
        check_choice("wind_class", self.wind_class, tuple(WIND_CLASSES))
        object.__setattr__(self, "seed", check_seed(self.seed))
        put("rotor_filter", check_bool("rotor_filter", self.rotor_filter))
        if self.actuators is not None:
            check_choice("actuators", self.actuators, ACTUATOR_READINGS)
        if self.gust_time is not None:
            g = check_real("gust_time", self.gust_time)
            if not (lo <= g and g + EOG_PERIOD <= hi):
                raise ValueError(
                    f"gust_time = {g:g} s: the gust [{g:g}, "
                    f"{g + EOG_PERIOD:g}] s must lie in the metric window "
                    f"{self.window}")
            object.__setattr__(self, "gust_time", g)

    @property
    def window(self):
        """The evaluation window in force (s): ``metric_window`` or its
        default."""
        if self.metric_window is not None:
            return tuple(float(x) for x in self.metric_window)
        lo = METRIC_WINDOW[0] if self.duration > METRIC_WINDOW[0] else 0.0
        return (lo, self.duration)


    @property
    def gust_start(self):
        """Start of the EOG in force (s): ``gust_time`` or the start that
        centres the gust in the metric window."""
        if self.gust_time is not None:
            return self.gust_time
        lo, hi = self.window
        return max(lo, (lo + hi - EOG_PERIOD) / 2)


def load_case_loop(wind_mean, turbine=None):
    """The paper's loop for a load case at mean wind `wind_mean`.

    Parameters
    ----------
    wind_mean : float
        Mean wind speed (m/s).
    turbine : TurbineParams, optional

    Returns
    -------
    loop : str
        ``"low"`` (torque loop) below the rated wind speed, ``"high"``
        (pitch and torque MIMO loop) above it.

    Raises
    ------
    ValueError
        If `wind_mean` is outside the turbine's operating envelope
        [cut-in, cut-out] (:meth:`TurbineParams.check_wind`), or within
        :data:`RATED_BAND` of the rated wind speed, where neither loop
        applies.

    Examples
    --------
    >>> load_case_loop(8.0), load_case_loop(16.0)
    ('low', 'high')
    """
    v = load_turbine(turbine).check_wind(wind_mean, "wind_mean")
    v_rated = rated_wind_speed(turbine)
    if abs(v - v_rated) < RATED_BAND:
        raise ValueError(
            f"wind_mean = {v:g} m/s is within {RATED_BAND:g} m/s of the "
            f"rated wind speed {v_rated:.2f} m/s: neither the low-wind "
            "torque loop (below rated) nor the high-wind loop (above) "
            "applies; the paper has no switching logic")
    return "low" if v < v_rated else "high"


def eog_wind_speeds(turbine=None):
    """The IEC 61400-1 means of the EOG (DLC 2.3-like): rated − 2, rated +
    2 m/s and the turbine's own cut-out ``v_cut_out``, in m/s.

    Examples
    --------
    >>> {k: round(v, 2) for k, v in eog_wind_speeds().items()}
    {'rated-2': 8.9, 'rated+2': 12.9, 'cut-out': 24.0}
    """
    p = load_turbine(turbine)
    v_rated = rated_wind_speed(p)
    return {"rated-2": v_rated - 2.0, "rated+2": v_rated + 2.0,
            "cut-out": p.v_cut_out}


def _hub_height(turbine):
    h = getattr(turbine, "hub_height", None)
    return TurbulenceParams.__dataclass_fields__["hub_height"].default \
        if h is None else h


def load_case_wind(scenario, options=None):
    """The wind (t, v) of a load case (m/s on the run's grid).

    ``turbulent``: :func:`windctl.wind.turbulent_wind` of the options'
    mean, classes and seed (NTM, hub height of the turbine or 60 m),
    rotor-effective with R = ``turbine.radius`` if ``rotor_filter``, over
    the run's duration at its dt, raised to :data:`MIN_WIND`.  ``eog``:
    :func:`windctl.wind.eog_wind` (D = 2R) starting at
    ``options.gust_start``.

    Examples
    --------
    >>> t, v = load_case_wind("eog", ScenarioOptions(wind_mean=12.9))
    >>> float(t[-1]), round(float(v.max()), 2)    # 12.9 + 0.74 * 6.3975
    (600.0, 17.63)
    """
    check_choice("scenario", scenario, LOAD_CASES)
    o = ScenarioOptions() if options is None else options
    p = o.turbine
    T = o.dt * np.arange(int(round(o.duration / o.dt)) + 1)
    if scenario == "eog":
        return T, eog_wind(T, o.wind_mean, 2 * p.radius, o.turbulence_class,
                           o.wind_class, _hub_height(p),
                           t_start=o.gust_start)
    params = TurbulenceParams(o.wind_mean, o.turbulence_class, o.wind_class,
                              "ntm", _hub_height(p))
    t, v = turbulent_wind(params, T[-1], o.dt, o.seed,
                          rotor_radius=p.radius if o.rotor_filter else None,
                          min_speed=MIN_WIND)
    if t.size != T.size:        # pragma: no cover - both floor(T/dt) + 1
        raise RuntimeError(f"turbulent record of {t.size} samples on a "
                           f"grid of {T.size}")
    return T, v


def _options(options):
    """`options`, or the defaults when it is None (checked at the entry of
    every public function).

    Raises
    ------
    TypeError
        If `options` is neither None nor a :class:`ScenarioOptions`.
    """
    if options is None:
        return ScenarioOptions()
    return check_instance("options", options, ScenarioOptions)


def loop_kind(scenario, options=None):
    """The loop a scenario runs: ``"low"`` (the torque loop below rated)
    or ``"high"`` (pitch and torque loops above rated); a load case's by
    its mean wind (:func:`load_case_loop`).

    Examples
    --------
    >>> windctl.studies.scenarios.loop_kind("fault-bias")
    'high'
    """
    if scenario in LOAD_CASES:
        o = ScenarioOptions() if options is None else options
        return load_case_loop(o.wind_mean, o.turbine)
    return "low" if scenario == "low-wind" else "high"


def actuator_reading(scenario, options=None):
    """The actuator reading a scenario runs with: ``options.actuators``,
    or its default (:attr:`ScenarioOptions.actuators`).

    Examples
    --------
    >>> actuator_reading("high-wind"), actuator_reading("turbulent")
    ('paper', 'realisable')
    >>> actuator_reading("high-wind", ScenarioOptions(actuators="realisable"))
    'realisable'
    """
    check_choice("scenario", scenario, ALL_SCENARIOS)
    o = _options(options)
    if o.actuators is not None:
        return o.actuators
    return default("paper.actuators" if scenario in SCENARIOS
                   else "study.actuators")


def rate_limits(scenario, options=None):
    """The rate limits of the preset controllers by loop name:
    ``{"pitch": deg/s, "torque": N·m/s}``, the turbine's
    ``pitch_rate_max`` and ``torque_rate_max`` in the ``"realisable"``
    reading (:func:`actuator_reading`), None (no limit) in the
    ``"paper"`` reading or where the turbine has none (inf).

    Examples
    --------
    >>> rate_limits("high-wind")
    {'pitch': None, 'torque': None}
    >>> rate_limits("high-wind", ScenarioOptions(actuators="realisable"))
    {'pitch': 10.0, 'torque': 120000.0}
    """
    o = _options(options)
    t = o.turbine
    if actuator_reading(scenario, o) == "paper":
        return {"pitch": None, "torque": None}
    return {name: (None if math.isinf(r) else r) for name, r in
            (("pitch", t.pitch_rate_max), ("torque", t.torque_rate_max))}


def paper_ip_params(scenario, options=None):
    """The paper's iP gains (Tables IV and VII) converted to windctl's SI
    convention.

    Parameters
    ----------
    scenario : str
        One of :data:`SCENARIOS`.
    options : ScenarioOptions, optional

    Returns
    -------
    params : dict
        ``{"torque": IPParams}`` (low wind) or ``{"pitch": IPParams,
        "torque": IPParams}``.

    Examples
    --------
    >>> p = windctl.studies.scenarios.paper_ip_params("low-wind")["torque"]
    >>> p.K_P, p.alpha, p.window
    (0.45, -5e-07, 20.0)
    """
    check_choice("scenario", scenario, ALL_SCENARIOS)
    o = _options(options)
    t = o.turbine
    common = dict(estimator=o.estimator,
                  reference_derivative=o.reference_derivative,
                  allow_negative_gain=o.ip_signs == "literal")

    def window(tau):
        return float(tau) if o.window_reading == "seconds" else tau * o.dt

    def convert(gains, sign, scale):
        # windctl: K_P = σ K_P', α = σ α' (σ = sign of the plant gain);
        # read literally, σ = 1
        if o.ip_signs == "literal":
            sign = 1
        return dict(K_P=sign * gains["K_P"],
                    alpha=sign * gains["alpha"] * scale,
                    window=window(gains["tau"]))

    g = PAPER_GAINS["ip"]
    rates = rate_limits(scenario, o)
    torque_limits = dict(u_min=0.0, u_max=t.torque_max,
                         rate_limit=rates["torque"])
    if loop_kind(scenario, o) == "low":
        return {"torque": IPParams(**convert(g["low-wind"]["torque"], -1,
                                             1 / KNM),
                                   **torque_limits, **common)}
    return {
        "pitch": IPParams(**convert(g["high-wind"]["pitch"], -1, 1.0),
                          u_min=t.pitch_min, u_max=t.pitch_max,
                          rate_limit=rates["pitch"], **common),
        "torque": IPParams(**convert(g["high-wind"]["torque"], +1, 1.0),
                           **torque_limits, **common),
    }


def paper_pi_params(scenario, options=None):
    """The paper's PI gains (Tables V and VIII) in windctl's SI convention.

    Returns
    -------
    params : dict
        ``{"torque": PIParams}`` or ``{"pitch": ..., "torque": ...}``.

    Examples
    --------
    >>> p = windctl.studies.scenarios.paper_pi_params("low-wind")["torque"]
    >>> p.Kp, p.Ki
    (500000.0, 10000.0)
    """
    check_choice("scenario", scenario, ALL_SCENARIOS)
    o = _options(options)
    t = o.turbine
    g = PAPER_GAINS["pi"]
    rates = rate_limits(scenario, o)
    torque_limits = dict(u_min=0.0, u_max=t.torque_max,
                         rate_limit=rates["torque"])
    if loop_kind(scenario, o) == "low":
        scale = KNM if o.pi_torque_unit == "kN*m" else 1.0
        lw = g["low-wind"]["torque"]
        return {"torque": PIParams(Kp=lw["Kp"] * scale, Ki=lw["Ki"] * scale,
                                   **torque_limits)}
    hp, ht = g["high-wind"]["pitch"], g["high-wind"]["torque"]
    return {"pitch": PIParams(Kp=hp["Kp"], Ki=hp["Ki"], u_min=t.pitch_min,
                              u_max=t.pitch_max, rate_limit=rates["pitch"]),
            # kN*m per kW is N*m per W: the same numbers in SI
            "torque": PIParams(Kp=ht["Kp"], Ki=ht["Ki"], **torque_limits)}


#: Wind speeds (m/s) the Ziegler–Nichols gains are tuned at: the middle of
#: the low-wind schedule, and the start of the high-wind one (and the
#: fault runs' mean wind).
ZN_TUNING_WINDS = {"torque-speed": 8.0, "pitch-speed": 16.0,
                   "torque-power": 16.0}
#: The controllers of each kind of loop (:func:`loop_kind`).
LOOP_NAMES = {"low": ("torque",), "high": ("pitch", "torque")}
#: The loops tuned by Ziegler–Nichols, by loop kind (:func:`loop_kind`)
#: and controller name.
ZN_LOOPS = {"low": {"torque": "torque-speed"},
            "high": {"pitch": "pitch-speed", "torque": "torque-power"}}


def zn_loop_lags(loop, options):
    """The lags a loop is tuned with by Ziegler–Nichols: those of
    ``options.zn_lags`` (:func:`windctl.design.lags.parse_lags`), where
    ``"matched"`` is the sampled loop's own ZOH at ``options.dt`` (and, for
    ``torque-power``, the power measurement's one-sample delay)."""
    if options.zn_lags != "matched":
        return parse_lags(options.zn_lags, loop)
    spec = f"zoh={options.dt}"
    if loop == "torque-power":       # P_e,meas(k) = η T_g(k−1) ω(k)
        spec += f",delay={options.dt}"
    return parse_lags(spec, loop)


def zn_tuning(scenario, options=None):
    """The Ziegler–Nichols (ultimate-gain) tuning behind ``pi-zn``.

    Returns
    -------
    tunings : dict
        :class:`windctl.design.tuning.TuningResult` by loop name (``"torque"``,
        ``"pitch"``), tuned at :data:`ZN_TUNING_WINDS` with the lags of
        ``options.zn_lags``, on the sampled loop (ZOH at ``options.dt``;
        the power-measurement delay as z⁻¹): Ku puts a closed-loop pole
        on the unit circle.
    """
    check_choice("scenario", scenario, ALL_SCENARIOS)
    o = _options(options)
    return {name: tune_loop(loop, ZN_TUNING_WINDS[loop], "zn-ultimate",
                            "PI", lags=zn_loop_lags(loop, o),
                            turbine=o.turbine, warn=False)
            for name, loop in ZN_LOOPS[loop_kind(scenario, o)].items()}


def zn_pi_params(scenario, options=None):
    """Ziegler–Nichols PI gains (:func:`zn_tuning`) as PI blocks with the
    paper PI's limits and anti-windup.

    Examples
    --------
    >>> p = windctl.studies.scenarios.zn_pi_params("low-wind")["torque"]
    >>> p.Kp > 0 and p.Ki > 0     # N*m per rad/s: more torque slows
    True
    """
    o = _options(options)
    t = o.turbine
    rates = rate_limits(scenario, o)
    limits = {"torque": dict(u_min=0.0, u_max=t.torque_max,
                             rate_limit=rates["torque"]),
              "pitch": dict(u_min=t.pitch_min, u_max=t.pitch_max,
                            rate_limit=rates["pitch"])}
    return {name: PIParams(Kp=r.gains.Kp, Ki=r.gains.Ki, **limits[name])
            for name, r in zn_tuning(scenario, o).items()}


_CONTROLLERS = {"ip": paper_ip_params, "pi": paper_pi_params,
                "pi-zn": zn_pi_params}
CONTROLLERS = tuple(_CONTROLLERS)
_BUILT_IN = CONTROLLERS


def register_controller(key, factory):
    """Add a controller preset: ``factory(scenario, options)`` returns the
    dict of controller parameters (or blocks) by loop name."""
    global CONTROLLERS
    if not isinstance(key, str) or not key:
        raise InputTypeError(f"the controller key must be a non-empty "
                             f"string, got {key!r}")
    if not callable(factory):
        raise InputTypeError(f"factory must be callable as factory(scenario, "
                             f"options), got {factory!r}")
    _CONTROLLERS[key] = factory
    CONTROLLERS = tuple(_CONTROLLERS)


def unregister_controller(key):
    """Remove a controller preset added by :func:`register_controller`.

    Raises
    ------
    ValueError
        If `key` is not a registered preset, or is one of windctl's own.
    """
    global CONTROLLERS
    if key in _BUILT_IN:
        raise ValueError(f"{key!r} is one of windctl's own presets")
    check_choice("controller", key, tuple(_CONTROLLERS))
    del _CONTROLLERS[key]
    CONTROLLERS = tuple(_CONTROLLERS)


def controller_params(scenario, controller, options=None):
    """The controller parameters a scenario runs with (see
    :func:`paper_ip_params`, :func:`paper_pi_params`)."""
    check_choice("scenario", scenario, ALL_SCENARIOS)
    check_choice("controller", controller, tuple(_CONTROLLERS))
    return _CONTROLLERS[controller](scenario, options)


def _wind(scenario, t, options=None):
    if scenario in LOAD_CASES:
        return load_case_wind(scenario, options)[1]
    if scenario == "low-wind":
        return paper_low_wind(t)
    if scenario == "high-wind":
        return paper_high_wind(t)
    if options is not None and options.fault_wind == "constant":
        return np.full_like(np.asarray(t, dtype=float), FAULT_WIND_SPEED)
    return harmonic_wind(t, FAULT_WIND_SPEED)



def run_scenario(scenario, controller="ip", options=None, controllers=None,
                 engine=None, **overrides):
    """Run one of the paper's scenarios.

    Parameters
    ----------
    scenario : str
        One of :data:`ALL_SCENARIOS` (the paper's :data:`SCENARIOS` and the
        :data:`LOAD_CASES`).
    controller : str
        One of :data:`CONTROLLERS` (``"ip"``, ``"pi"``, ``"pi-zn"``).
    options : ScenarioOptions, optional
        Open choices; default :class:`ScenarioOptions()`.
    controllers : dict, optional
        Controller parameters or blocks by loop name (``"torque"``,
        ``"pitch"``), overriding the preset of `controller`.
    engine : str, optional
        ``"control"``: :func:`control.input_output_response` on
        the loop of :mod:`windctl.sim.loops`; ``"fast"``: the same sampled loop
        stepped by :mod:`windctl.sim.fast` on the kernels of
        :mod:`windctl.kernels` (compiled with numba when installed), for
        many runs.  Both give the same samples to round-off.  Default
        None: ``windctl.config.defaults["run.engine"]`` ("control").
    **overrides
        Fields of :class:`ScenarioOptions` to change, e.g. ``dt=0.02``.

    Returns
    -------
    result : ScenarioResult

    Raises
    ------
    ValueError
        For an unknown scenario, controller, option or loop name in
        `controllers`, or bad option values (names the allowed values).
    TypeError
        If `options` is not a :class:`ScenarioOptions`, `controllers` not
        a dict, or an override of the wrong type, e.g. ``turbine="x"``
        (:class:`windctl._checks.InputTypeError`, also a ValueError).
    ModelDomainError
        If the simulation leaves the model's domain (names time and signal).

    Examples
    --------
    >>> r = windctl.studies.scenarios.run_scenario("low-wind", "pi", duration=20)
    >>> r.metrics["window"], round(r.metrics["pt_mean_kw"])
    ([0.0, 20.0], 205)
    """
    check_choice("scenario", scenario, ALL_SCENARIOS)
    check_choice("controller", controller, tuple(_CONTROLLERS))
    engine = check_choice("engine", default("run.engine", engine), ENGINES)
    o = _options(options)
    if controllers is not None and not isinstance(controllers, Mapping):
        raise InputTypeError(
            f"controllers must be a dict by loop name, got "
            f"{controllers!r} ({type(controllers).__name__})")
    if overrides:
        unknown = set(overrides) - set(ScenarioOptions.__dataclass_fields__)
        if unknown:
            raise ValueError(
                f"unknown option(s) {sorted(unknown)}; allowed: "
                + ", ".join(ScenarioOptions.__dataclass_fields__))
        o = replace(o, **overrides)
    p, dt = o.turbine, o.dt
    loops = LOOP_NAMES[loop_kind(scenario, o)]
    ctrl = dict(controllers or {})
    unknown = [k for k in ctrl if k not in loops]
    if unknown:
        raise ValueError(
            f"unknown loop {unknown[0]!r} in controllers for "
            f"{scenario!r}; allowed: " + ", ".join(repr(k) for k in loops))
    if any(loop not in ctrl for loop in loops):
        # the preset only where a loop is not given (pi-zn tunes)
        ctrl = {**controller_params(scenario, controller, o), **ctrl}
    missing = [loop for loop in loops if loop not in ctrl]
    if missing:
        raise ValueError(
            f"controller {controller!r} gives no {missing[0]!r} controller "
            f"for {scenario!r} (its loops: " + ", ".join(loops) + ")")

    T = dt * np.arange(int(round(o.duration / dt)) + 1)
    v = _wind(scenario, T, o)
    kind = loop_kind(scenario, o)
    fault = None
    if kind == "low":
        op = operating_point(v[0], p, envelope=False)
        signals = dict(v=v[0], omega=op.omega, omega_ref=op.omega,
                       Tg_cmd=op.Tg, Tg=op.Tg, beta=p.pitch_min)
        loop = Loop("low", {"torque": ctrl["torque"]}, p, dt,
                    start=signals, reference_filter=o.reference_filter,
                    optimal_pitch=o.low_wind_pitch == "optimal",
                    substeps=o.substeps)
        omega_ref, power_ref = region2_speed(v, p, clip=False), None
    else:
        fault = {"fault-efficiency": efficiency_fault,
                 "fault-bias": bias_fault}.get(scenario)
        if fault is not None:
            lo, hi = o.window
            if not lo < o.fault_time < hi:
                raise ValueError(
                    f"fault_time = {o.fault_time:g} s must fall inside the "
                    f"metric window {o.window} (shorten it or the "
                    "fault time for short runs)")
            fault = fault(time=o.fault_time) if o.fault_value is None \
                else fault(o.fault_value, time=o.fault_time)
        w0, tg0 = p.omega_rated, p.power_rated / p.omega_rated
        signals = dict(v=v[0], omega=w0, omega_ref=w0, Tg_cmd=tg0, Tg=tg0,
                       beta=o.initial_pitch,
                       Pe_meas=p.generator_efficiency * tg0 * w0,
                       Pe_ref=p.power_rated)
        if scenario in LOAD_CASES:      # the steady point at the first wind
            op = operating_point(v[0], p, envelope=False)
            signals.update(omega=op.omega, Tg_cmd=op.Tg, Tg=op.Tg,
                           beta=op.beta, Pe_meas=op.Pe)
        omega_ref, power_ref = np.full_like(T, w0), p.power_rated
        loop = Loop("high", {"pitch": ctrl["pitch"],
                             "torque": ctrl["torque"]}, p, dt,
                    start=signals, fault=fault, substeps=o.substeps)
    resp = simulate(loop, T, v, engine=engine)

    sig = {name: resp.outputs[name] for name in
           ("omega", "Pt", "Pe", "Tg_cmd", "Tg")}
    sig["beta"] = resp.outputs["beta"] if "beta" in resp.output_labels \
        else resp.inputs["beta"]
    kw = dict(power_ref=power_ref, torque_max=p.torque_max,
              pitch_limits=(p.pitch_min, p.pitch_max))
    metrics = run_metrics(T, sig, omega_ref, window=o.window, **kw)
    metrics.update(run_cost_metrics(
        T, resp.outputs["Tg"], sig["beta"], sig["Pe"], (0.0, p.torque_max),
        (p.pitch_min, p.pitch_max), window=o.window))
    metrics.update(actuator_metrics(
        T, sig["beta"], sig["Tg_cmd"], p.pitch_rate_max, p.torque_rate_max,
        window=o.window))
    metrics.update(overspeed_metrics(T, sig["omega"], p.omega_overspeed,
                                     p.omega_rated))
    metrics.update(structural_load_metrics(
        T, {n: resp.outputs[n] for n in resp.output_labels},
        window=o.window))
    metrics["window"] = list(o.window)
    if fault is not None:
        lo, hi = o.window
        metrics["before"] = run_metrics(T, sig, omega_ref,
                                        window=(lo, fault.time - dt / 2),
                                        **kw)
        metrics["after"] = run_metrics(T, sig, omega_ref,
                                       window=(fault.time, hi), **kw)
    return ScenarioResult(scenario=scenario, controller=controller,
                          options=o, controllers=ctrl, response=resp,
                          omega_ref=omega_ref, metrics=metrics)
