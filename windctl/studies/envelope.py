"""Full-envelope runs: cut-in to cut-out with one controller, any turbine.

The loop is the turbine block and one full-envelope controller
(:mod:`windctl.control.envelope`: the baseline, the iPs or the PIs
with the rule "fine pitch ⇒ torque loop")::

    v ──► turbine ──omega──► controller ──Tg, beta──► turbine
    v ───────────────────► controller   (ω* of the tracking torque laws)

The loop is :func:`windctl.sim.loops.envelope_loop` (the envelope
:class:`~windctl.sim.loops.Loop`); :func:`windctl.sim.run.simulate` runs
it with python-control (``engine="control"``) or on the kernels
(``engine="fast"``, :func:`windctl.kernels.run_envelope`, compiled by
numba when installed): the same samples to round-off.

Scenarios (:data:`ENVELOPE_SCENARIOS`), for any turbine; `duration`
defaults in :data:`DEFAULT_DURATIONS`:

``envelope-ramp``   wind held at cut-in, ramped to cut-out, held, ramped
                    back to cut-in (each ramp 40 % of the run); on a
                    rotor table whose λ range ends below the minimum-speed
                    point at cut-in (ω_min R / V_cut-in > λ_max), from
                    :func:`lowest_wind` instead of cut-in.
``rated-crossing``  harmonic wind around the rated wind speed with the
                    paper's absolute amplitudes (0.2, 2, 1, 0.2 m/s at
                    0.1047, 0.2674, 1.309, 3.696 rad/s, Table III):
                    crossing rated all the time, the hardest case for the
                    switching.
``gust-step``       steps across rated: V_r − 2 → V_r + 3 → V_r − 2 →
                    V_r + 6 → V_r − 2 m/s, each a fifth of the run.

Metrics (:func:`envelope_metrics`) over the whole run: energy captured,
speed tracking against the steady speed of the instantaneous wind, power
error in region 3, time in each region, actuator travel and peak rates.
"""

import dataclasses

import numpy as np

from .._checks import check_choice, check_positive
from ..analysis.loads import structural_load_metrics
from ..analysis.metrics import (actuator_metrics, error_stats,
                                overspeed_metrics, travel)
from ..design.baseline import BaselineParams, baseline_control
from ..design.discon_in import rosco_envelope_control
from ..design.envelope import (ip_envelope_control, pi_envelope_control,
                               drivetrain_notch)
from ..model.steady import rated_wind_speed, region2_speed, REGIONS
from ..model.turbine import load_turbine
from ..sim.loops import Loop, ENVELOPE_SIGNALS
from ..sim.result import ScenarioResult
from ..sim.run import simulate
from ..wind import series_wind, harmonic_wind
from .scenarios import ScenarioOptions

__all__ = ["ENVELOPE_SCENARIOS", "ENVELOPE_CONTROLLERS", "DEFAULT_DURATIONS",
           "ENVELOPE_SIGNALS", "envelope_wind", "envelope_control",
           "envelope_response", "envelope_metrics", "run_envelope",
           "operating_region", "LOW_WIND_MARGIN", "lowest_wind",
           "CONTROLLER_VARIANTS", "controller_variant"]

ENVELOPE_SCENARIOS = ("envelope-ramp", "rated-crossing", "gust-step")
ENVELOPE_CONTROLLERS = ("baseline", "ip", "pi", "rosco")
#: Named variants of the envelope controllers, written after the
#: controller with ``+`` (``"ip+lpf"``, ``"baseline+nolpf"``): suffix ->
#: options of :func:`envelope_control`.  ``lpf``: ROSCO's first-order
#: generator-speed low-pass filter at the baseline's corner frequency
#: (1.5708 rad/s); ``nolpf``: no speed filter (whatever the controller's
#: default); ``notch``: ROSCO's notch filter on the speed at the
#: drivetrain mode (:func:`windctl.design.envelope.drivetrain_notch`).
CONTROLLER_VARIANTS = {"lpf": {"speed_filter": 1},
                       "nolpf": {"speed_filter": 0},
                       "notch": {"notch": "drivetrain"}}

DEFAULT_DURATIONS = {"envelope-ramp": 1200.0, "rated-crossing": 600.0,
                     "gust-step": 500.0}

#: The paper's absolute harmonic amplitudes (m/s): Table III's A_k V_moy.
PAPER_ABSOLUTE_AMPLITUDES = (0.2, 2.0, 1.0, 0.2)

#: Relative margin on the lowest wind of a rotor table's λ range
#: (:func:`lowest_wind`): room for the dips of the rotor speed below
#: ω_min in a run.
LOW_WIND_MARGIN = 0.02


def lowest_wind(turbine=None):
    """The lowest wind speed (m/s) of the envelope runs: cut-in, or the
    wind at which the minimum-speed point enters the rotor table,
    (1 + :data:`LOW_WIND_MARGIN`) ω_min R / λ_max, if that is higher (a
    turbine file with its own cut-in below the table's λ range: its
    steady state at cut-in is outside the model's domain).

    Examples
    --------
    >>> lowest_wind("nrel-5mw"), lowest_wind("paper-600kw")
    (3.0, 4.0)
    """
    p = load_turbine(turbine)
    lam_hi = p.surface.lambda_range[1]
    if p.omega_min <= 0 or not np.isfinite(lam_hi):
        return p.v_cut_in
    return max(p.v_cut_in, (1 + LOW_WIND_MARGIN) * p.omega_min * p.radius
               / lam_hi)



def envelope_wind(scenario, t, turbine=None):
    """The wind speed (m/s) of an envelope scenario on the grid `t`.

    Raises
    ------
    ValueError
        For an unknown scenario.

    Examples
    --------
    >>> t = np.linspace(0.0, 1200.0, 7)
    >>> [round(float(x), 2) for x in envelope_wind("envelope-ramp", t,
    ...                                            "nrel-5mw")]
    [3.0, 9.42, 18.58, 25.0, 18.58, 9.42, 3.0]
    """
    check_choice("scenario", scenario, ENVELOPE_SCENARIOS)
    p = load_turbine(turbine)
    t = np.asarray(t, dtype=float)
    d = t[-1] - t[0]
    v_in, v_out = lowest_wind(p), p.v_cut_out
    if scenario == "envelope-ramp":
        f = np.array([0.0, 0.05, 0.45, 0.55, 0.95, 1.0])
        return series_wind(t, t[0] + d * f,
                           [v_in, v_in, v_out, v_out, v_in, v_in])
    v_r = rated_wind_speed(p)
    if scenario == "rated-crossing":
        amps = np.array(PAPER_ABSOLUTE_AMPLITUDES) / v_r
        return harmonic_wind(t, v_r, amplitudes=amps)
    levels = np.array([-2.0, 3.0, -2.0, 6.0, -2.0]) + v_r
    k = np.minimum(((t - t[0]) / d * 5).astype(int), 4)
    return np.clip(levels[k], v_in, v_out)


def controller_variant(name):
    """The controller and the options of a name with variant suffixes.

    Parameters
    ----------
    name : str
        A controller of :data:`ENVELOPE_CONTROLLERS` (but ``"rosco"``),
        then any suffixes ``+<variant>`` of :data:`CONTROLLER_VARIANTS`
        (a later one overrides an earlier one's options).

    Returns
    -------
    (controller, options) : (str, dict)

    Raises
    ------
    ValueError
        For an unknown controller or variant.

    Examples
    --------
    >>> controller_variant("ip+lpf")
    ('ip', {'speed_filter': 1})
    >>> controller_variant("baseline")
    ('baseline', {})
    """
    parts = [x.strip() for x in str(name).split("+")]
    controller, variants = parts[0], parts[1:]
    check_choice("controller", controller, ENVELOPE_CONTROLLERS)
    options = {}
    for v in variants:
        if v not in CONTROLLER_VARIANTS:
            raise ValueError(f"controller {name!r}: unknown variant {v!r}; "
                             "allowed: " + ", ".join(CONTROLLER_VARIANTS))
        options.update(CONTROLLER_VARIANTS[v])
    if variants and controller == "rosco":
        raise ValueError(f"controller {name!r}: ROSCO's compiled controller "
                         "takes its filters from its DISCON.IN, no variant")
    return controller, options


def envelope_control(controller, turbine=None, **options):
    """The :class:`EnvelopeControl` of a controller name.

    ``"baseline"``: :func:`windctl.design.baseline.baseline_control`
    (`options`: ``params=BaselineParams(...)``, and fields of
    :class:`~windctl.design.baseline.BaselineParams` such as
    ``speed_filter=1``, which replace those of `params`); ``"ip"``:
    :func:`~windctl.design.envelope.ip_envelope_control`; ``"pi"``:
    :func:`~windctl.design.envelope.pi_envelope_control` (e.g.
    ``scheduled=True``); ``"rosco"``: ROSCO's compiled controller with
    ROSCO's DISCON.IN that fits the turbine, else the one windctl writes
    from its baseline design,
    :func:`windctl.design.discon_in.rosco_envelope_control` (a
    :class:`~windctl.control.discon.DisconControl`; `options`:
    ``infile=...``, ``params=BaselineParams(...)``, ``write=True`` or
    entries of the DISCON.IN).  A name may carry variant suffixes
    (:func:`controller_variant`: ``"ip+lpf"``); `options` override them.
    ``notch=(ω_n, β_num, β_den)`` or ``notch="drivetrain"``
    (:func:`windctl.design.envelope.drivetrain_notch`) adds ROSCO's notch
    filter on the speed to any of the first three.

    Examples
    --------
    >>> envelope_control("ip+lpf", "nrel-5mw").speed_filter
    (1, 1.5708, 0.7)
    >>> c = envelope_control("ip+notch", "nrel-5mw")
    >>> c.speed_filter[0], round(c.notch[0], 3), c.notch[1:]   # rad/s
    (0, 13.967, (0.0, 0.25))
    """
    controller, variant = controller_variant(controller)
    options = {**variant, **options}
    notch = options.pop("notch", None)
    if controller == "baseline":
        names = {f.name for f in dataclasses.fields(BaselineParams)}
        fields = {k: options.pop(k) for k in list(options) if k in names}
        if fields:
            params = options.pop("params", None)
            options["params"] = dataclasses.replace(
                BaselineParams() if params is None else params, **fields)
    factory = {"baseline": baseline_control, "ip": ip_envelope_control,
               "pi": pi_envelope_control,
               "rosco": rosco_envelope_control}[controller]
    control = factory(turbine, **options)
    if notch is None:
        return control
    if controller == "rosco":
        raise ValueError("ROSCO's compiled controller takes its notch from "
                         "its DISCON.IN (F_NotchType), not from notch=")
    if isinstance(notch, str):
        check_choice("notch", notch, ("drivetrain",))
        notch = drivetrain_notch(control.turbine)
    return dataclasses.replace(control, notch=tuple(map(float, notch)))


def envelope_response(control, T, v, engine=None, substeps=1, jit=None):
    """Run the full-envelope loop on the time grid `T` with wind `v`
    (:func:`windctl.sim.run.simulate` of the envelope
    :class:`~windctl.sim.loops.Loop`), started at the steady point of the
    first wind sample.

    Parameters
    ----------
    control : EnvelopeControl
    T : array_like
        Uniform time grid (s).
    v : array_like
        Wind speed (m/s) at the samples.
    engine : {"control", "fast"}, optional
        Default None: ``windctl.config.defaults["run.engine"]``.
    substeps : int
        RK4 steps per sample.
    jit : bool or None
        Fast engine: compiled (numba) or plain kernels.

    Returns
    -------
    signals : dict
        Arrays by name (:data:`ENVELOPE_SIGNALS`), SI, pitch in deg.

    Raises
    ------
    ModelDomainError
        If the run leaves the model's domain (names signal and time).
    """
    T = np.asarray(T, dtype=float)
    dt = float(T[1] - T[0])
    if not np.allclose(np.diff(T), dt):
        raise ValueError("T must be uniformly spaced")
    loop = Loop("envelope", {"envelope": control}, control.turbine, dt,
                substeps=substeps)
    resp = simulate(loop, T, v, engine=engine, jit=jit)
    return {name: resp.outputs[name] for name in ENVELOPE_SIGNALS}


def operating_region(p, signals):
    """Region label per sample from the simulated state.

    ``"3"`` while the pitch is active (mode 1); otherwise ``"2.5"`` if
    ω ≥ 0.99 ω_rated or T_g ≥ 0.999 T_rated, ``"1.5"`` if ω ≤ 1.01 ω_min
    (ω_min > 0), else ``"2"``.
    """
    w, tg = signals["omega"], signals["Tg"]
    out = np.full(w.shape, "2", dtype=object)
    if p.omega_min > 0:
        out[w <= 1.01 * p.omega_min] = "1.5"
    out[(w >= 0.99 * p.omega_rated) | (tg >= 0.999 * p.torque_rated)] = "2.5"
    out[signals["mode"] > 0.5] = "3"
    return out


def envelope_metrics(T, v, signals, turbine):
    """Metrics of a full-envelope run (whole run).

    Returns
    -------
    m : dict
        ``energy_mwh`` (∫P_e dt), ``omega_mae``, ``omega_std``,
        ``omega_rms`` (rad/s,
        against the steady speed clip(λ_opt V/R, ω_min, ω_rated) of the
        instantaneous wind, the same reference for every controller),
        ``omega_max`` (rad/s), ``pe_r3_mae_kw`` (|P_e − P_rated| where the
        wind is above rated), ``pe_max_kw``, ``time_region`` (s per region
        of :func:`operating_region`), ``pitch_travel_deg``,
        ``torque_travel_mnm`` (Σ|ΔT_g|, MN·m, rotor shaft),
        ``pitch_rate_max`` (deg/s), ``torque_rate_max`` (N·m/s); and
        what the run asks of its actuators against the turbine's rate
        limits, :func:`windctl.analysis.metrics.actuator_metrics` of β and
        T_g (``pitch_rate_demand_max``, ``torque_rate_demand_max_knm``,
        ``pitch_rate_limited``, ``torque_rate_limited``,
        ``actuators_realisable``); and the overspeed events of
        :func:`windctl.analysis.metrics.overspeed_metrics` against the
        turbine's :attr:`~windctl.TurbineParams.omega_overspeed`.
    """
    p = load_turbine(turbine)
    dt = float(T[1] - T[0])
    e = signals["omega"] - region2_speed(v, p)
    mae, std, rms = error_stats(e)
    r3 = v > rated_wind_speed(p)
    regions = operating_region(p, signals)
    demands = actuator_metrics(T, signals["beta"], signals["Tg"],
                               p.pitch_rate_max, p.torque_rate_max,
                               window=(float(T[0]), float(T[-1])))
    return dict(
        energy_mwh=float(np.trapezoid(signals["Pe"], T) / 3.6e9),
        omega_mae=mae, omega_std=std, omega_rms=rms,
        omega_max=float(np.max(signals["omega"])),
        pe_r3_mae_kw=(float(np.mean(np.abs(signals["Pe"][r3]
                                           - p.power_rated)) / 1e3)
                      if r3.any() else 0.0),
        pe_max_kw=float(np.max(signals["Pe"]) / 1e3),
        time_region={r: float(np.sum(regions == r) * dt) for r in REGIONS},
        pitch_travel_deg=travel(signals["beta"]),
        torque_travel_mnm=travel(signals["Tg"]) / 1e6,
        pitch_rate_max=float(np.max(np.abs(np.diff(signals["beta"]))) / dt),
        torque_rate_max=float(np.max(np.abs(np.diff(signals["Tg"]))) / dt),
        **demands,
        **overspeed_metrics(T, signals["omega"], p.omega_overspeed,
                            p.omega_rated))


def run_envelope(scenario, controller="baseline", turbine="paper-600kw",
                 engine=None, dt=0.05, duration=None, substeps=1,
                 control=None, jit=None, wind=None, **options):
    """Run an envelope scenario with one controller on one turbine.

    Parameters
    ----------
    scenario : str
        One of :data:`ENVELOPE_SCENARIOS`, or with `wind` any label (e.g.
        ``"turbulent"``).
    controller : str
        ``"baseline"``, ``"ip"``, ``"pi"`` or ``"rosco"``, with variant
        suffixes (``"ip+lpf"``; :func:`envelope_control`).
    turbine : str, TurbineParams
        Default ``"paper-600kw"``.
    engine : {"control", "fast"}, optional
        Default None: ``windctl.config.defaults["run.engine"]``
        ("control", python-control; "fast" for many runs).
    dt : float
        Sample period (s), default 0.05.
    duration : float, optional
        Default :data:`DEFAULT_DURATIONS`.
    substeps : int
    control : EnvelopeControl or DisconControl, optional
        A ready controller (overrides `controller` and `options`).
    jit : bool or None
    wind : array_like, optional
        The wind speed (m/s) on the run's grid ``dt * arange(n)``, n =
        round(duration / dt) + 1, instead of the scenario's (e.g. a
        turbulent record of :func:`windctl.studies.scenarios.load_case_wind`).
    **options
        For the controller factory (:func:`envelope_control`).

    Returns
    -------
    result : ScenarioResult
        Signals ``result.signals`` (:data:`ENVELOPE_SIGNALS`, ``v``, and a
        structured turbine's signals), metrics of :func:`envelope_metrics`
        over the whole run and, with a structure, the DELs of
        :func:`windctl.analysis.loads.structural_load_metrics`.

    Raises
    ------
    ValueError
        For an unknown scenario (without `wind`) or a `wind` of another
        length than the grid.

    Examples
    --------
    >>> r = run_envelope("gust-step", "baseline", "nrel-5mw", duration=100)
    >>> sorted(r.metrics)[:3]
    ['actuators_realisable', 'energy_mwh', 'omega_mae']
    >>> r.metrics["actuators_realisable"]      # within NREL 5MW's rates
    1.0
    """
    if wind is None or duration is None:
        check_choice("scenario", scenario, ENVELOPE_SCENARIOS)
    dt = check_positive("dt", dt)
    p = load_turbine(turbine)
    duration = DEFAULT_DURATIONS[scenario] if duration is None else \
        check_positive("duration", duration)
    if duration < 10 * dt:
        raise ValueError("duration must be at least 10 samples")
    if control is None:
        control = envelope_control(controller, p, **options)
    else:
        controller = control.name
    T = dt * np.arange(int(round(duration / dt)) + 1)
    if wind is None:
        v = envelope_wind(scenario, T, p)
    else:
        v = np.asarray(wind, dtype=float)
        if v.shape != T.shape:
            raise ValueError(f"wind has shape {v.shape}; the grid of "
                             f"duration {duration:g} s at dt {dt:g} s has "
                             f"{T.size} samples")
    loop = Loop("envelope", {"envelope": control}, p, dt,
                substeps=substeps)
    resp = simulate(loop, T, v, engine=engine, jit=jit)
    sig = {name: resp.outputs[name] for name in ENVELOPE_SIGNALS}
    metrics = envelope_metrics(T, v, sig, p)
    metrics.update(structural_load_metrics(
        T, {name: resp.outputs[name] for name in resp.output_labels}))
    metrics["window"] = [0.0, float(T[-1])]
    options = ScenarioOptions(turbine=p, dt=dt, duration=float(T[-1]),
                              substeps=substeps,
                              metric_window=(0.0, float(T[-1])))
    return ScenarioResult(scenario=scenario, controller=controller,
                          options=options, controllers={"envelope": control},
                          response=resp, omega_ref=region2_speed(v, p),
                          metrics=metrics)
