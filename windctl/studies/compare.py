"""Monte Carlo comparison of controllers over turbulent seeds (IEC DLC 1.2).

:func:`compare` runs the ``turbulent`` load case
(:mod:`windctl.studies.scenarios`) for every controller × mean wind speed × seed,
through the sweep machinery (:func:`windctl.studies.sweep.sweep`: any
:mod:`concurrent.futures` executor — a process pool by default, Dask's
``Client.get_executor()`` for a cluster — with a progress bar), and
returns a :class:`Comparison`:

* ``table`` — the tidy table, one row per run: ``wind``, ``seed``,
  ``controller``, ``preset``, ``loop``, every metric of the run (tracking
  and the cost metrics of :mod:`windctl.analysis.loads`) and ``error`` (None or the
  message of a failed run);
* ``summary`` — per wind and controller, the mean of each metric with its
  confidence interval over the seeds (:func:`windctl.analysis.stats.summarize`);
* ``paired`` — the paired differences of each metric against the baseline
  controller on the same seeds (:func:`windctl.analysis.stats.paired_differences`);
* ``aep`` — the annual energy of each controller with the Rayleigh wind of
  the wind class (V_ave = 0.2 V_ref, :data:`windctl.wind.WIND_CLASSES`;
  :func:`windctl.analysis.stats.annual_energy`).

Every controller runs on the same seeds: seed s gives the same wind for
every controller (the wind depends on the mean, the class, the seed, the
duration and dt only), so the paired differences remove the seed-to-seed
variance the controllers share.

A *controller* is a preset name (``ip``, ``pi``, ``pi-zn``), a
full-envelope controller with variant suffixes
(:func:`windctl.studies.envelope.controller_variant`: ``ip+lpf``, the iP
behind ROSCO's generator-speed low-pass filter; it runs the full-envelope
loop) or, in a
mapping ``label -> (preset, {path: value})``, a preset with changed
parameters (the paths of :mod:`windctl.studies.sweep`: options such as
``window_reading`` or controller fields such as ``torque.K_P``), e.g. to
measure the effect of an open choice the same way as a controller
difference.

:func:`paper_comparison` and :func:`write_paper_report` repeat the paper's
low- and high-wind comparisons this way and write the verdict as Markdown
(``windctl compare --paper --report FILE.md``).

**Any turbine, the baseline controller.**  With a turbine other than the
paper's (``turbine="nrel-5mw"``), or when ``"baseline"`` is compared,
every controller (``baseline``, ``ip``, ``pi`` of
:mod:`windctl.studies.envelope`) runs the full-envelope switching loop on
the same turbulent wind (:func:`turbulent_envelope_run`; column ``loop``
= ``"envelope"``).  Its tracking metrics are
:func:`windctl.studies.envelope.envelope_metrics` over the metric window
(ω against clip(λ_opt V/R, ω_min, ω_rated) of the instantaneous wind;
``pe_mae_kw`` is the envelope's ``pe_r3_mae_kw``, |P_e − P_rated| over
the samples whose wind is above rated, 0 when there are none), its cost
metrics those of :func:`windctl.analysis.loads.run_cost_metrics`, as in the load
cases.  Means near rated are allowed there (the loop switches).

pandas and the optional ``rainflow`` (DELs) are needed
(``pip install "windctl[sweep,loads]"``).
"""

import math
import os
import re
from collections.abc import Mapping
from dataclasses import dataclass, field, replace

import numpy as np

from .._checks import (check_choice, check_positive, check_seed,
                       InputTypeError, ModelDomainError)
from ..analysis import stats
from ..analysis.loads import (energy, run_cost_metrics, require_rainflow,
                              structural_load_metrics, STRUCTURAL_LOADS)
from ..analysis.metrics import overspeed_metrics, window_mask
from ..config import ENGINES, default
from ..model.steady import operating_point
from ..model.turbine import TurbineParams, load_turbine
from ..sim.fast import low_wind_response, high_wind_response
from ..sim.result import METRIC_NAMES, METRIC_UNITS
from ..wind.turbulence import WIND_CLASSES
from . import scenarios
from .envelope import (ENVELOPE_CONTROLLERS, envelope_control, envelope_metrics,
                       run_envelope, controller_variant)
from .runner import run_tasks
from .sweep import (MAX_RUNS, flatten_metrics, sweep, parse_values,
                    resolve_run)

__all__ = ["compare", "Comparison", "TURBINES", "DEFAULT_METRICS",
           "paper_comparison",
           "write_paper_report", "PAPER_WINDS", "PAPER_ARMS",
           "format_summary", "turbulent_envelope_run", "FAILED_RUNS",
           "ENERGY_METRICS", "METRIC_LABELS", "FAILURE_COLUMNS",
           "run_until_failure", "explain_failure", "metric_label",
           "MOSTLY_FAILED", "safety_events", "safety_note"]

#: Turbines known to :func:`compare` by name (or a TurbineParams).
TURBINES = ("paper-600kw", "nrel-5mw")

#: Metrics summarised, compared and tabulated by default.
DEFAULT_METRICS = ("omega_mae", "omega_rms", "pe_mae_kw", "pe_mean_kw",
                   "pt_mean_kw", "tg_travel_rate_knm_s",
                   "beta_travel_rate_deg_s", "tg_del_knm", "beta_del_deg",
                   "tg_time_at_limits_s", "beta_time_at_limits_s",
                   "energy_kwh")


#: How :func:`compare` counts a failed run in the energy metrics and AEP:
#: by the energy it produced before it failed (default), as zero, or not
#: at all (survivors only).
FAILED_RUNS = ("energy", "zero", "exclude")

#: Metrics that are energy (mean power over the metric window, or its
#: integral): a failed run has a value for them, the energy it produced.
ENERGY_METRICS = ("energy_kwh", "pe_mean_kw", "pt_mean_kw")

#: Labels of the comparison's tables and figures.  The one-mass model has
#: no shaft: the "torque" DEL is that of the generator-torque command T_g,
#: and the pitch metrics measure the actuator's motion, not a blade load.
METRIC_LABELS = {
    "tg_del_knm": "T_g DEL (generator-torque command; m = 4, 1 Hz)",
    "tg_travel_rate_knm_s": "T_g command travel rate",
    "beta_del_deg": "β DEL (pitch-actuator travel; m = 10, 1 Hz)",
    "beta_travel_rate_deg_s": "β travel rate (pitch-actuator duty)",
}

#: A wind where a controller fails in more than this fraction of its runs
#: is flagged in the verdict.
MOSTLY_FAILED = 0.5

#: Columns of the tidy table that describe a failed run (NaN for the
#: others), read from its record up to the failure
#: (:func:`run_until_failure`, :func:`explain_failure`).
FAILURE_COLUMNS = ("fail_time_s", "fail_energy_kwh", "fail_pe_mean_kw",
                   "fail_pt_mean_kw", "fail_tg_min_knm", "fail_tg_max_knm",
                   "fail_tg_limit_knm", "fail_tg_saturated",
                   "fail_tg_rise_knm", "fail_beta_min_deg",
                   "fail_dip_time_s", "fail_dip_wind", "fail_dip_omega",
                   "fail_dip_tg_knm")


def metric_label(metric):
    """The label of a metric in the comparison's tables and figures.

    Examples
    --------
    >>> metric_label("tg_del_knm")
    'T_g DEL (generator-torque command; m = 4, 1 Hz)'
    >>> metric_label("omega_mae")
    'ω MAE'
    """
    return METRIC_LABELS.get(metric, METRIC_NAMES.get(metric, metric))


def _turbine(turbine):
    if turbine is None or isinstance(turbine, TurbineParams):
        return TurbineParams() if turbine is None else turbine
    if isinstance(turbine, (str, os.PathLike)) and os.fspath(
            turbine).lower().endswith(".toml"):
        return load_turbine(turbine)            # a turbine file
    if turbine not in TURBINES:
        raise ValueError(f"unknown turbine {turbine!r}; allowed: "
                         + ", ".join(TURBINES)
                         + ", a .toml turbine file or a TurbineParams")
    return load_turbine(turbine)


def _arms(controllers):
    """{label: (preset, params)} of the controllers."""
    if isinstance(controllers, str):
        controllers = [c.strip() for c in controllers.split(",")]
    if isinstance(controllers, Mapping):
        items = list(controllers.items())
    else:
        items = [(c, (c, {})) for c in controllers]
    if not items:
        raise ValueError("compare needs at least one controller")
    arms = {}
    for label, spec in items:
        preset, params = (spec, {}) if isinstance(spec, str) else spec
        if "+" in str(preset):
            controller_variant(preset)       # a full-envelope variant
        else:
            check_choice("controller", preset,
                         tuple(scenarios.CONTROLLERS) + ("baseline", "rosco"))
        if label in arms:
            raise ValueError(f"controller {label!r} is given twice")
        bad = {"scenario", "controller", "wind_mean", "seed"} & set(params)
        if bad:
            raise ValueError(f"controller {label!r}: {sorted(bad)} are set "
                             "by compare itself")
        arms[str(label)] = (preset, dict(params))
    return arms


def _winds(winds, turbine, envelope=False):
    if isinstance(winds, str):
        spec, winds = winds, parse_values(winds)
        for w in winds:
            if isinstance(w, str):
                raise ValueError(
                    f"winds {spec!r}: {w!r} is not a number "
                    "(START:STOP:STEP, STOP included, or a comma list)")
    winds = [float(check_positive("wind", w)) for w in np.atleast_1d(winds)]
    if not winds:
        raise ValueError("compare needs at least one wind speed")
    if len(set(winds)) != len(winds):
        raise ValueError(f"a wind speed is given twice: {winds}")
    for w in winds:
        if not envelope:
            scenarios.load_case_loop(w, turbine)
        else:
            turbine.check_wind(w, "wind")
    return sorted(winds)


def _envelope_arms(arms):
    """Check that every arm has a full-envelope form (no variants)."""
    for label, (preset, params) in arms.items():
        if str(preset).split("+")[0] not in ENVELOPE_CONTROLLERS:
            raise ValueError(
                f"controller {preset!r} has no full-envelope form; with "
                "another turbine than the paper's or with 'baseline' every "
                "controller runs the full-envelope loop: "
                + ", ".join(ENVELOPE_CONTROLLERS))
        if params:
            raise ValueError(
                f"controller {label!r}: parameter variants run on the "
                "paper turbine's load-case loop only")


def turbulent_envelope_run(controller, options, engine="fast", control=None):
    """Metrics of one turbulent run of the full-envelope loop.

    The wind is :func:`windctl.studies.scenarios.load_case_wind` ``("turbulent",
    options)`` (mean, classes, seed, rotor filter, duration and dt of
    `options`); the run is :func:`windctl.studies.envelope.run_envelope`
    with that wind on ``options.turbine``.

    Parameters
    ----------
    controller : str
        ``"baseline"``, ``"ip"`` or ``"pi"``.
    options : ScenarioOptions
    engine : {"fast", "control"}
    control : EnvelopeControl, optional
        The controller's design for ``options.turbine``, made once for
        many runs (default: designed here, ``envelope_control(controller,
        options.turbine)``).

    Returns
    -------
    metrics : dict
        Over ``options.window``:
        :func:`~windctl.studies.envelope.envelope_metrics`, ``pe_mae_kw``
        (= ``pe_r3_mae_kw``), ``pe_mean_kw``, ``pt_mean_kw`` and
        :func:`windctl.analysis.loads.run_cost_metrics` (and, on a
        structured turbine, :func:`~windctl.analysis.loads.structural_load_metrics`);
        the overspeed metrics over the whole run.

    Raises
    ------
    ModelDomainError
        If the run leaves the model's domain.

    Examples
    --------
    >>> o = scenarios.ScenarioOptions(wind_mean=8.0, seed=0, duration=20.0)
    >>> m = turbulent_envelope_run("baseline", o)
    >>> m["omega_mae"] >= 0 and m["energy_kwh"] > 0
    True
    """
    o = options
    T, v = scenarios.load_case_wind("turbulent", o)
    r = run_envelope("turbulent", controller, o.turbine, engine=engine,
                     dt=o.dt, duration=o.duration, substeps=o.substeps,
                     wind=v, control=control)
    p, sig = r.turbine, r.signals
    mask = window_mask(T, o.window)
    m = envelope_metrics(T[mask], v[mask],
                         {k: x[mask] for k, x in sig.items()}, p)
    # a safety event counts over the whole run, as in every other run
    m.update(overspeed_metrics(T, sig["omega"], p.omega_overspeed,
                               p.omega_rated))
    m["pe_mae_kw"] = m["pe_r3_mae_kw"]
    m["pe_mean_kw"] = float(np.mean(sig["Pe"][mask]) / 1e3)
    m["pt_mean_kw"] = float(np.mean(sig["Pt"][mask]) / 1e3)
    m.update(run_cost_metrics(T, sig["Tg"], sig["beta"], sig["Pe"],
                              (0.0, p.torque_max), (p.pitch_min, p.pitch_max),
                              window=o.window))
    m.update(structural_load_metrics(T, sig, window=o.window))
    return m


_TIME = re.compile(r" at t = ([-+0-9.eE]+) s")


def run_until_failure(controller, options, params=None, envelope=False,
                      error=None):
    """The signals of a turbulent run up to the time it failed, on the fast
    engine.

    The fast engine stops a run that leaves the model's domain with a
    :class:`~windctl.ModelDomainError` that names the time but keeps no
    signal, so the run is stepped again on the same wind record (the
    record of the full duration, cut before the failure time): the samples
    are those of the failed run up to the failure.

    Parameters
    ----------
    controller : str
        Preset (``"ip"``, ``"pi"``, ``"pi-zn"``; with ``envelope=True``
        ``"baseline"``, ``"ip"``, ``"pi"``).
    options : ScenarioOptions
        The run's options (mean wind, seed, duration, dt, turbine, ...).
    params : dict, optional
        Parameter paths of the run (as :func:`compare`'s arms).
    envelope : bool
        The full-envelope loop (:func:`turbulent_envelope_run`) instead of
        the paper turbine's load-case loop.
    error : str, optional
        The failed run's message; its time (``"at t = … s"``) saves one
        run.  Without it the full record is run first to find the time.

    Returns
    -------
    record : dict
        ``T``, ``v``, ``omega``, ``Tg``, ``beta``, ``Pe``, ``Pt`` (arrays
        up to the last sample before the failure), ``time`` (the failure
        time, s; None if the run completes), ``error`` (the message of
        the re-run's failure, None if it completes), ``loop``.

    Examples
    --------
    >>> o = scenarios.ScenarioOptions(wind_mean=8.0, seed=0, duration=20.0)
    >>> r = run_until_failure("pi", o)
    >>> r["time"] is None, r["T"].size
    (True, 401)
    """
    o = options
    params = {} if params is None else dict(params)
    if envelope:
        o = replace(o, **params)
        T, v = scenarios.load_case_wind("turbulent", o)

        def respond(k):
            r = run_envelope("turbulent", controller, o.turbine,
                             engine="fast", dt=o.dt,
                             duration=float(T[k - 1]),
                             substeps=o.substeps, wind=v[:k])
            return {n: r.signals[n] for n in ("omega", "Tg", "beta", "Pe",
                                              "Pt")}
        loop = "envelope"
    else:
        _, _, o, ctrl = resolve_run("turbulent", controller, params, o)
        T, v = scenarios.load_case_wind("turbulent", o)
        p = o.turbine
        loop = scenarios.load_case_loop(o.wind_mean, p)
        # the run's initial steady point (a sample: not checked)
        op = operating_point(v[0], p, envelope=False)
        if loop == "low":
            signals = dict(v=v[0], omega=op.omega, omega_ref=op.omega,
                           Tg_cmd=op.Tg, Tg=op.Tg, beta=p.pitch_min)

            def respond(k):
                r = low_wind_response(
                    ctrl["torque"], T[:k], v[:k], p.pitch_min, signals,
                    dt=o.dt, turbine=p, substeps=o.substeps,
                    reference_filter=o.reference_filter)
                out = {n: r.outputs[n] for n in ("omega", "Tg", "Pe", "Pt")}
                out["beta"] = np.full(k, p.pitch_min)
                return out
        else:
            signals = dict(v=v[0], omega=op.omega,
                           omega_ref=p.omega_rated, Tg_cmd=op.Tg, Tg=op.Tg,
                           beta=op.beta, Pe_meas=op.Pe,
                           Pe_ref=p.power_rated)

            def respond(k):
                r = high_wind_response(
                    ctrl["pitch"], ctrl["torque"], T[:k], v[:k], signals,
                    dt=o.dt, turbine=p, substeps=o.substeps)
                return {n: r.outputs[n] for n in ("omega", "Tg", "beta",
                                                  "Pe", "Pt")}
    m = _TIME.search(error or "")
    t_fail, message = (float(m.group(1)), error) if m else (None, None)
    if t_fail is None:
        try:
            return dict(T=T, v=v, time=None, error=None, loop=loop,
                        **respond(T.size))
        except ModelDomainError as err:
            t_fail, message = err.time, f"{type(err).__name__}: {err}"
    k = int(np.searchsorted(T, t_fail - 1e-9 * o.dt))   # samples before
    while k >= 2:
        try:
            sig = respond(k)
            break
        except ModelDomainError:      # a substep of sample k - 1 failed
            k -= 1
    else:
        sig = {n: np.full(k, np.nan) for n in ("omega", "Tg", "beta", "Pe",
                                               "Pt")}
    return dict(T=T[:k], v=v[:k], time=t_fail, error=message, loop=loop,
                **sig)


def explain_failure(record, turbine, window=(60.0, 600.0), lookback=60.0):
    """What the signals of a failed run show, and the energy it produced.

    Parameters
    ----------
    record : dict
        :func:`run_until_failure`.
    turbine : TurbineParams
    window : (float, float)
        The metric window (s): the energy counts from its start to the
        failure, the mean powers divide it by the window's length.
    lookback : float
        Span (s) before the failure in which the dip (the wind's minimum)
        is sought and the torque's rise measured (default 60).

    Returns
    -------
    facts : dict
        The :data:`FAILURE_COLUMNS`: ``fail_time_s``; ``fail_energy_kwh``
        (∫P_e dt over the window up to the failure), ``fail_pe_mean_kw``
        and ``fail_pt_mean_kw`` (that energy over the window's length: the
        run's mean power with 0 after the failure); ``fail_tg_min_knm``,
        ``fail_tg_max_knm`` (T_g over the whole run), ``fail_tg_limit_knm``
        (the turbine's torque_max), ``fail_tg_saturated`` (1.0 if T_g
        came within 0.1 % of it), ``fail_tg_rise_knm`` (T_g at the last
        sample − T_g `lookback` before); ``fail_beta_min_deg`` (over the
        last `lookback`); ``fail_dip_time_s``, ``fail_dip_wind``,
        ``fail_dip_omega``, ``fail_dip_tg_knm`` (time of the wind's
        minimum within the last `lookback`, and wind, ω and T_g then).

    Examples
    --------
    >>> T = np.arange(0.0, 100.0, 1.0)
    >>> rec = dict(T=T, v=10 - 0.05 * T, omega=3 - 0.03 * T,
    ...            Tg=130e3 + 10 * T, beta=0 * T, Pe=3e5 + 0 * T,
    ...            Pt=3e5 + 0 * T, time=99.5)
    >>> f = explain_failure(rec, TurbineParams())
    >>> round(f["fail_dip_wind"], 6), f["fail_tg_saturated"]
    (5.05, 0.0)
    >>> round(f["fail_tg_rise_knm"], 6)      # kN*m over the last 60 s
    0.6
    >>> round(f["fail_pe_mean_kw"], 2)     # 300 kW over 39 s of 540 s
    21.67
    """
    T = np.asarray(record["T"], dtype=float)
    t_fail = record["time"]
    out = dict.fromkeys(FAILURE_COLUMNS, math.nan)
    out.update(fail_energy_kwh=0.0, fail_pe_mean_kw=0.0,
               fail_pt_mean_kw=0.0)            # no sample: no energy
    out["fail_tg_limit_knm"] = turbine.torque_max / 1e3
    if t_fail is not None:
        out["fail_time_s"] = float(t_fail)
    if T.size < 2 or not np.isfinite(record["Tg"]).all():
        return out
    lo, hi = window
    length = hi - lo
    mask = (T >= lo) & (T <= hi)
    e_pe = energy(T[mask], record["Pe"][mask]) if mask.sum() >= 2 else 0.0
    e_pt = energy(T[mask], record["Pt"][mask]) if mask.sum() >= 2 else 0.0
    tg = record["Tg"] / 1e3
    last = T >= T[-1] - lookback
    i = np.flatnonzero(last)[np.argmin(record["v"][last])]
    j = np.flatnonzero(last)[0]
    out.update(
        fail_energy_kwh=e_pe / 3.6e6, fail_pe_mean_kw=e_pe / length / 1e3,
        fail_pt_mean_kw=e_pt / length / 1e3,
        fail_tg_min_knm=float(tg.min()), fail_tg_max_knm=float(tg.max()),
        fail_tg_saturated=float(tg.max() >= 0.999
                                * out["fail_tg_limit_knm"]),
        fail_tg_rise_knm=float(tg[-1] - tg[j]),
        fail_beta_min_deg=float(np.min(record["beta"][last])),
        fail_dip_time_s=float(T[i]), fail_dip_wind=float(record["v"][i]),
        fail_dip_omega=float(record["omega"][i]),
        fail_dip_tg_knm=float(tg[i]))
    return out


def _failure_chunk(task):
    """Worker: [(index, facts), ...] of failed runs (re-run, explained)."""
    items, = task
    out = []
    for i, (preset, params, o, envelope, error) in items:
        try:
            rec = run_until_failure(preset, o, params, envelope, error)
            p = o.turbine
            facts = explain_failure(rec, p, o.window)
        except Exception:         # no record: nothing to read, 0 energy
            facts = dict.fromkeys(FAILURE_COLUMNS, math.nan)
            facts.update(fail_energy_kwh=0.0, fail_pe_mean_kw=0.0,
                         fail_pt_mean_kw=0.0)
        out.append((i, facts))
    return out


def _envelope_chunk(task):
    """Worker: [(index, row), ...] of turbulent envelope runs."""
    engine, items = task
    out = []
    for i, (controller, o, control) in items:
        try:
            row = {"seed": o.seed}
            row.update(flatten_metrics(
                turbulent_envelope_run(controller, o, engine, control)))
            row["error"] = None
        except Exception as err:       # recorded, the comparison goes on
            row = {"seed": o.seed, "error": f"{type(err).__name__}: {err}"}
        out.append((i, row))
    return out


def _load_case_table(arms, winds, seeds, base, engine, executor, jobs,
                     progress, p):
    """The tidy table of the paper turbine's load-case loops (sweep)."""
    runs, labels = [], []
    for w in winds:
        for s in seeds:
            for label, (preset, params) in arms.items():
                runs.append({"controller": preset, "wind_mean": w,
                             "seed": s, **params})
                labels.append(label)
    df = sweep("turbulent", runs, controller=next(iter(arms.values()))[0],
               options=base, engine=engine, executor=executor, jobs=jobs,
               progress=progress)
    units = dict(df.attrs.get("units", {}))
    df = df.rename(columns={"wind_mean": "wind", "controller": "preset"})
    df.insert(0, "controller", labels)
    df["loop"] = [scenarios.load_case_loop(w, p) for w in df["wind"]]
    first = ["wind", "seed", "controller", "preset", "loop"]
    df = df[first + [c for c in df.columns if c not in first]]
    df = df.drop(columns=["run", "scenario"])
    units.update(wind="m/s", seed="", controller="", preset="", loop="")
    df.attrs = {"units": units}
    return df


def _envelope_table(arms, winds, seeds, base, engine, executor, jobs,
                    progress):
    """The tidy table of the envelope comparison (the sweep's executor)."""
    import pandas as pd
    # each controller designed once (the same design for every wind and
    # seed); ROSCO's library is loaded by each run; a design that fails is
    # tried again, and recorded, by each of its runs
    designs = {}
    for preset, _ in arms.values():
        if preset != "rosco" and preset not in designs:
            try:
                designs[preset] = envelope_control(preset, base.turbine)
            except Exception:
                designs[preset] = None
    runs, keys = [], []
    for w in winds:
        o_w = [replace(base, wind_mean=w, seed=s) for s in seeds]
        for o in o_w:
            for label, (preset, _) in arms.items():
                runs.append((preset, o, designs.get(preset)))
                keys.append((w, o.seed, label, preset))
    tasks = [(engine, [(i, run)]) for i, run in enumerate(runs)]
    rows = dict(run_tasks(tasks, _envelope_chunk, executor, jobs,
                          progress))
    df = pd.DataFrame([rows[i] for i in range(len(runs))])
    df = df.drop(columns=["seed"])
    head = pd.DataFrame(keys, columns=["wind", "seed", "controller",
                                       "preset"])
    head["loop"] = "envelope"
    df = pd.concat([head, df.drop(columns=["error"]), df[["error"]]],
                   axis=1)
    df.attrs = {"units": {c: METRIC_UNITS.get(c, "m/s" if c == "wind" else "")
                          for c in df.columns}}
    return df


def _seeds(seeds):
    if isinstance(seeds, bool):
        raise TypeError(f"seeds must be a count or a list of seeds, got "
                        f"{seeds!r}")
    if isinstance(seeds, (int, np.integer)):
        if seeds < 1:
            raise ValueError(f"seeds must be >= 1, got {seeds}")
        return list(range(int(seeds)))
    seeds = [check_seed(s) for s in seeds]
    if not seeds:
        raise ValueError("compare needs at least one seed")
    if len(set(seeds)) != len(seeds):
        raise ValueError(f"a seed is given twice: {seeds}")
    return seeds


def safety_events(table):
    """The safety events of a comparison's runs, per wind and controller.

    A run overspeeds when its ``overspeed_events`` (the upward crossings
    of the turbine's overspeed safety limit,
    :func:`windctl.analysis.metrics.overspeed_metrics`) is above 0, and is
    unrealisable when its ``actuators_realisable`` is 0.0.  A column the
    table lacks counts no event; a failed run (NaN) counts none either.

    Parameters
    ----------
    table : pandas.DataFrame
        The tidy table of :class:`Comparison` (columns ``wind``,
        ``controller`` and the run metrics).

    Returns
    -------
    safety : pandas.DataFrame
        Columns ``wind``, ``controller``, ``n_runs``, ``n_overspeed``
        (runs with an overspeed event), ``overspeed_events`` (their sum),
        ``omega_max_ratio`` (the highest over the runs, NaN without the
        column), ``n_unrealisable``.

    Examples
    --------
    >>> import pandas as pd
    >>> t = pd.DataFrame({"wind": [8.0, 8.0], "controller": ["a", "a"],
    ...                   "overspeed_events": [0.0, 3.0]})
    >>> s = safety_events(t)
    >>> int(s["n_overspeed"][0]), int(s["overspeed_events"][0])
    (1, 3)
    >>> int(s["n_unrealisable"][0])
    0
    """
    import pandas as pd
    rows = []
    for (w, ctrl), g in table.groupby(["wind", "controller"], sort=True):
        ev = g.get("overspeed_events")
        ev = (np.zeros(len(g)) if ev is None else
              np.nan_to_num(ev.to_numpy(dtype=float), nan=0.0))
        ratio = g.get("omega_max_ratio")
        ratio = (math.nan if ratio is None or ratio.isna().all()
                 else float(ratio.max()))
        real = g.get("actuators_realisable")
        n_unreal = 0 if real is None else int(
            (real.to_numpy(dtype=float) == 0.0).sum())
        rows.append(dict(wind=w, controller=ctrl, n_runs=len(g),
                         n_overspeed=int((ev > 0).sum()),
                         overspeed_events=float(ev.sum()),
                         omega_max_ratio=ratio,
                         n_unrealisable=n_unreal))
    return pd.DataFrame(rows, columns=["wind", "controller", "n_runs",
                                       "n_overspeed", "overspeed_events",
                                       "omega_max_ratio", "n_unrealisable"])


def safety_note(safety, wind, controller):
    """"" if the runs of `controller` at `wind` had no safety event, else
    a short flag such as ``"overspeeds in 3/20 runs"``.

    Examples
    --------
    >>> import pandas as pd
    >>> s = pd.DataFrame([dict(wind=8.0, controller="ip", n_runs=20,
    ...                        n_overspeed=3, overspeed_events=4.0,
    ...                        omega_max_ratio=1.3, n_unrealisable=0)])
    >>> safety_note(s, 8.0, "ip")
    'overspeeds in 3/20 runs'
    >>> safety_note(s, 8.0, "pi")
    ''
    """
    if safety is None:
        return ""
    r = safety[(safety["wind"] == wind) & (safety["controller"] == controller)]
    if r.empty:
        return ""
    r = r.iloc[0]
    parts = []
    if r["n_overspeed"]:
        parts.append(f"overspeeds in {int(r['n_overspeed'])}/"
                     f"{int(r['n_runs'])} runs")
    if r["n_unrealisable"]:
        parts.append(f"actuators unrealisable in {int(r['n_unrealisable'])}"
                     f"/{int(r['n_runs'])} runs")
    return ", ".join(parts)


def _need_rainflow():
    require_rainflow()     # ImportError naming the extra


@dataclass(frozen=True)
class Comparison:
    """The result of :func:`compare` (see the module docstring).

    Attributes
    ----------
    table : pandas.DataFrame
        One row per run (every run, failed or not), with ``error`` and,
        for a failed run, the :data:`FAILURE_COLUMNS`.
    summary, paired : pandas.DataFrame
        :func:`windctl.analysis.stats.summarize` and
        :func:`~windctl.analysis.stats.paired_differences`; the
        :data:`ENERGY_METRICS` count failed runs as ``info["failed_runs"]``
        says (column ``failed_runs`` of the summary), the other metrics
        leave them out.
    aep : pandas.DataFrame or None
        :func:`windctl.analysis.stats.annual_energy_over_seeds` (per-seed
        AEP and a t interval over the seeds); None without ``pe_mean_kw``.
    baseline : str
        The controller the paired differences are taken against.
    metrics : tuple of str
        The metrics of ``summary`` and ``paired``.
    info : dict
        The setup: controllers, winds, seeds, classes, duration, dt,
        engine, turbine (the name given, or ``"custom"``), turbine_name
        (the turbine's own), structure, confidence, V_ave, failed_runs,
        practical_threshold.
    failures : pandas.DataFrame
        :func:`windctl.analysis.stats.failure_rates` per wind and
        controller (exact binomial intervals).
    paired_failures : pandas.DataFrame
        :func:`windctl.analysis.stats.paired_failures` against the
        baseline (exact McNemar test).
    safety : pandas.DataFrame
        :func:`safety_events` per wind and controller: overspeeding and
        unrealisable runs.
    """

    table: object
    summary: object
    paired: object
    aep: object
    baseline: str
    metrics: tuple
    info: dict = field(default_factory=dict)
    failures: object = None
    paired_failures: object = None
    safety: object = None

    def __repr__(self):
        i = self.info
        return (f"<Comparison of {', '.join(i['controllers'])} at "
                f"{len(i['winds'])} winds x {len(i['seeds'])} seeds "
                f"(class {i['turbulence_class']}, {i['duration']:g} s): "
                f"{len(self.table)} runs, "
                f"{int(self.table['error'].notna().sum())} failed>")

    def to_csv(self, path):
        """Write the tidy table (one row per run) as CSV, each header
        ``name (unit)`` as ``windctl run --csv`` (``name`` alone for a
        label such as ``controller``)."""
        units = self.table.attrs.get("units", {})
        names = []
        for c in self.table.columns:
            u = units.get(c) or METRIC_UNITS.get(c, "")
            names.append(f"{c} ({u})" if u else c)
        self.table.to_csv(path, index=False, header=names)

    def format_summary(self, metrics=("omega_mae", "pe_mae_kw",
                                      "pe_mean_kw", "tg_del_knm",
                                      "beta_travel_rate_deg_s",
                                      "T_lss_del_knm",
                                      "M_tower_base_del_mnm")):
        """The summary as a text table (see :func:`format_summary`)."""
        return format_summary(self, metrics)



def compare(controllers=("ip", "pi"), winds=(8.0, 16.0), seeds=6,
            turbulence_class="B", duration=600.0, turbine="paper-600kw",
            baseline=None, metrics=DEFAULT_METRICS, engine=None,
            executor=None, jobs=None, progress=None, options=None,
            confidence=0.95, failed_runs="energy",
            practical_threshold=stats.PRACTICAL_THRESHOLD, **overrides):
    """Run every controller on the same turbulent seeds at each mean wind.

    Every run is a row of the table, failed or not.  A run fails when it
    leaves the model's domain (e.g. the rotor stalls, ω → 0) or when a
    metric its loop measures comes out NaN or ±inf (its ``error`` then
    names the metric).  Each failed run is stepped again on the fast
    engine up to its failure (:func:`run_until_failure`) and its record
    read (:func:`explain_failure`): the energy it produced and what its
    signals show go into the :data:`FAILURE_COLUMNS`.

    Parameters
    ----------
    controllers : sequence of str, str or mapping
        Presets (``"ip,pi"`` or ``["ip", "pi", "pi-zn"]``), or
        ``{label: (preset, {path: value})}`` (see the module docstring).
        With ``"baseline"``, a variant (``"ip+lpf"``) or another turbine
        than the paper's every controller runs the full-envelope loop:
        ``baseline``, ``ip``, ``pi``, ``rosco`` and the variants of
        :data:`windctl.studies.envelope.CONTROLLER_VARIANTS` only, no
        parameter paths.
    winds : sequence of float or str
        Mean wind speeds (m/s), or a range ``"4:24:2"``
        (:func:`windctl.studies.sweep.parse_values`).  Means within
        :data:`windctl.studies.scenarios.RATED_BAND` of rated are refused in the
        paper's load-case loops; the envelope loop takes any mean within
        cut-in … cut-out.
    seeds : int or sequence of int
        Number of seeds (0 … n−1) or the seeds.
    turbulence_class : str
        IEC turbulence class (default ``"B"``).
    duration : float
        Length of each run (s), default 600 (metrics over [60, 600] s).
    turbine : str or TurbineParams
        ``"paper-600kw"`` (default), ``"nrel-5mw"`` or a
        :class:`~windctl.TurbineParams`.
    baseline : str, optional
        Controller of the paired differences (default ``"baseline"`` if
        compared, else ``"pi"`` if compared, else the first controller).
    metrics : sequence of str
        Metrics to summarise and compare (default :data:`DEFAULT_METRICS`,
        and on a structured turbine the DELs of
        :data:`~windctl.analysis.loads.STRUCTURAL_LOADS` too;
        the table has every metric).
    engine : str, optional
        ``"fast"`` or ``"control"``; default None:
        ``windctl.config.defaults["study.engine"]`` ("fast").
    executor : concurrent.futures.Executor, optional
        Where the runs go (e.g. ``distributed.Client(...).get_executor()``);
        default a process pool of `jobs` workers (``jobs=1``: this process).
    jobs : int, optional
        Workers of the default pool (default one per core); with
        `executor`, the number of its workers (to size the sweep's
        chunks).
    progress : bool, optional
        Progress bar (tqdm): True, False or None (on a terminal).
    options : ScenarioOptions, optional
        Base options (dt, wind class, rotor filter, ...).
    confidence : float
        Level of the intervals (default 0.95).
    failed_runs : {"energy", "zero", "exclude"}
        How a failed run counts in the :data:`ENERGY_METRICS` and the AEP:
        by the energy it produced before it failed (default: the mean
        power over the metric window with 0 after the failure), as zero,
        or not at all (``"exclude"``: survivors only, labelled so).  The
        other metrics always leave failed runs out.
    practical_threshold : float
        A paired difference counts as better or worse only when resolved
        and larger than this fraction of the baseline's mean (default
        0.01, :data:`windctl.analysis.stats.PRACTICAL_THRESHOLD`: the
        model cannot tell smaller differences from its own error).
    **overrides
        Fields of the options, e.g. ``dt=0.1``, ``wind_class="II"``.

    Returns
    -------
    comparison : Comparison

    Raises
    ------
    ValueError
        For an unknown or not-yet-available controller or turbine, a mean
        wind near rated, bad seeds or options, an unknown `failed_runs`,
        a negative or NaN `practical_threshold` (before any run).
    TypeError
        If `failed_runs` is not a string or `practical_threshold` not a
        real number.
    ImportError
        Without pandas or rainflow (the extras to install are named).

    Examples
    --------
    >>> c = compare(["ip", "pi"], winds=[8.0], seeds=2, duration=20,
    ...             jobs=1, progress=False)
    >>> c.table[["wind", "seed", "controller"]].values.tolist()
    [[8.0, 0, 'ip'], [8.0, 0, 'pi'], [8.0, 1, 'ip'], [8.0, 1, 'pi']]
    >>> c.baseline, list(c.paired["controller"].unique())
    ('pi', ['ip'])
    """
    _need_rainflow()
    if not isinstance(failed_runs, str):
        raise InputTypeError(f"failed_runs must be one of "
                             f"{', '.join(map(repr, FAILED_RUNS))}, got "
                             f"{failed_runs!r} "
                             f"({type(failed_runs).__name__})")
    check_choice("failed_runs", failed_runs, FAILED_RUNS)
    threshold = check_positive("practical_threshold", practical_threshold,
                               allow_zero=True)
    p = _turbine(turbine)
    arms = _arms(controllers)
    envelope = (p != TurbineParams()
                or any(a[0] in ("baseline", "rosco") or "+" in a[0]
                       for a in arms.values()))
    if envelope:
        _envelope_arms(arms)
    winds = _winds(winds, p, envelope)
    seeds = _seeds(seeds)
    n_runs = len(winds) * len(seeds) * len(arms)
    if n_runs > MAX_RUNS:
        raise ValueError(
            f"{len(arms)} controllers x {len(winds)} winds x {len(seeds)} "
            f"seeds = {n_runs} runs, above MAX_RUNS = {MAX_RUNS}: fewer "
            "seeds or winds")
    if baseline is None:
        baseline = next((b for b in ("baseline", "pi") if b in arms),
                        next(iter(arms)))
    elif baseline not in arms:
        raise ValueError(f"baseline {baseline!r} is not among the compared "
                         f"controllers {list(arms)}")
    metrics = (metrics,) if isinstance(metrics, str) else tuple(metrics)
    if metrics == DEFAULT_METRICS and p.structure != "rigid":
        metrics += tuple(STRUCTURAL_LOADS)     # the structure's own loads
    unknown = [m for m in metrics if m not in METRIC_UNITS]
    if unknown or not metrics:
        raise ValueError(f"unknown metric(s) {unknown}; allowed: "
                         + ", ".join(METRIC_UNITS))
    engine = check_choice("engine", default("study.engine", engine), ENGINES)
    base = scenarios.ScenarioOptions() if options is None else options
    base = replace(base, turbine=p, turbulence_class=turbulence_class,
                   duration=duration, **overrides)
    if envelope:
        df = _envelope_table(arms, winds, seeds, base, engine, executor,
                             jobs, progress)
    else:
        df = _load_case_table(arms, winds, seeds, base, engine, executor,
                              jobs, progress, p)
    # every asked metric is a column, NaN where no run has it (a loop
    # without it, or every run failed)
    for m in metrics:
        if m not in df.columns:
            df.insert(len(df.columns) - 1, m, np.nan)
    units = df.attrs["units"]
    df = _mark_nonfinite(df, metrics)
    df = _add_failures(df, arms, base, envelope, executor, jobs)
    units.update({c: "kWh" if c == "fail_energy_kwh" else
                  "kW" if c.endswith("_kw") else
                  "kN*m" if c.endswith("_knm") else
                  "s" if c.endswith("_s") else
                  "m/s" if c == "fail_dip_wind" else
                  "rad/s" if c == "fail_dip_omega" else
                  "deg" if c.endswith("_deg") else "-"
                  for c in FAILURE_COLUMNS})
    df.attrs = {"units": {c: units.get(c, "") for c in df.columns}}
    present = list(metrics)
    counted = _counted(df, failed_runs)
    failures = stats.failure_rates(df, confidence=confidence)
    summary = _summary(df, counted, present, failures, failed_runs,
                       confidence)
    paired = _paired(df, counted, present, baseline, confidence, threshold)
    pfail = stats.paired_failures(df, baseline)
    v_ave = 0.2 * WIND_CLASSES[base.wind_class]
    cut_out = scenarios.eog_wind_speeds(p)["cut-out"]
    aep, aep_note = None, None
    if "pe_mean_kw" in present:
        aep = stats.annual_energy_over_seeds(counted, v_mean=v_ave,
                                             cut_out=cut_out,
                                             confidence=confidence)
        none = aep[aep["n_seeds"] == 0]["controller"].tolist()
        if none:
            aep_note = ("AEP not computed for " + ", ".join(none)
                        + ": no seed ran at every wind without failing "
                        "(failed runs excluded; see the error column)")
    info = dict(controllers=list(arms), arms=arms, winds=winds, seeds=seeds,
                turbulence_class=turbulence_class,
                wind_class=base.wind_class, duration=float(base.duration),
                dt=base.dt, engine=engine, v_ave=v_ave, cut_out=cut_out,
                confidence=confidence, rotor_filter=base.rotor_filter,
                aep_note=aep_note, failed_runs=failed_runs,
                practical_threshold=threshold, window=tuple(base.window),
                v_rated=scenarios.rated_wind_speed(p),
                turbine=turbine if isinstance(turbine, str) else "custom",
                turbine_name=p.name, structure=p.structure,
                loop="envelope" if envelope else "load-case",
                actuators=("realisable" if envelope
                           else base.actuators
                           or default("study.actuators")))
    return Comparison(table=df, summary=summary, paired=paired, aep=aep,
                      baseline=baseline, metrics=tuple(present), info=info,
                      failures=failures, paired_failures=pfail,
                      safety=safety_events(df))


def _mark_nonfinite(df, metrics):
    """A run without error whose loop measures a metric (some error-free
    run of the same loop has it finite) but that is NaN or ±inf in the run
    fails: its error names the metric."""
    ok = ~stats.failed_mask(df)
    df = df.copy()
    for loop, g in df[ok].groupby("loop", sort=False):
        vals = g[list(metrics)].astype(float)
        fin = np.isfinite(vals)
        measured = [m for m in metrics
                    if fin[m].any() or np.isinf(vals[m]).any()]
        for i in g.index[~fin[measured].all(axis=1)]:
            bad = [f"{m} = {float(df.at[i, m])!r}" for m in measured
                   if not np.isfinite(float(df.at[i, m]))]
            df.at[i, "error"] = "NonFiniteMetric: " + ", ".join(bad)
    return df


def _add_failures(df, arms, base, envelope, executor, jobs):
    """The FAILURE_COLUMNS of the failed runs (re-run up to the failure)."""
    failed = stats.failed_mask(df)
    for c in FAILURE_COLUMNS:
        df.insert(len(df.columns) - 1, c, np.nan)
    if not failed.any():
        return df
    tasks = []
    for i in df.index[failed]:
        r = df.loc[i]
        preset, params = arms[r["controller"]]
        o = replace(base, wind_mean=float(r["wind"]), seed=int(r["seed"]))
        tasks.append(([(i, (preset, params, o, envelope, r["error"]))],))
    for i, facts in run_tasks(tasks, _failure_chunk, executor, jobs,
                              progress=False, desc="failed runs"):
        for c in FAILURE_COLUMNS:
            df.at[i, c] = facts[c]
    return df


def _counted(df, failed_runs):
    """The table with the energy metrics of the failed runs filled as
    `failed_runs` says (and their error cleared), or `df` for
    ``"exclude"``."""
    if failed_runs == "exclude":
        return df
    c = df.copy()
    f = stats.failed_mask(df)
    for m in ENERGY_METRICS:
        if m in c.columns:
            c.loc[f, m] = (c.loc[f, f"fail_{m}"] if failed_runs == "energy"
                           else 0.0)
    c.loc[f, "error"] = None
    return c


def _summary(df, counted, metrics, failures, failed_runs, confidence):
    """summarize() of the metrics: energy metrics on `counted`."""
    import pandas as pd
    en = [m for m in metrics if m in ENERGY_METRICS]
    other = [m for m in metrics if m not in ENERGY_METRICS]
    parts = []
    if other:
        s = stats.summarize(df, other, confidence=confidence)
        s["failed_runs"] = "left out"
        parts.append(s)
    if en:
        s = stats.summarize(counted, en, confidence=confidence)
        if failed_runs != "exclude":       # n_failed: the real failures
            k = failures.set_index(["wind", "controller"])["n_failed"]
            s["n_failed"] = [int(k.loc[x]) for x in
                             zip(s["wind"], s["controller"])]
        s["failed_runs"] = ("survivors only" if failed_runs == "exclude"
                            else failed_runs)
        parts.append(s)
    out = pd.concat(parts, ignore_index=True)
    order = {m: i for i, m in enumerate(metrics)}
    out["_o"] = out["metric"].map(order)
    out = out.sort_values(["wind", "controller", "_o"], kind="stable")
    out = out.drop(columns="_o").reset_index(drop=True)
    out.attrs["confidence"] = confidence
    return out


def _paired(df, counted, metrics, baseline, confidence, threshold):
    import pandas as pd
    frames = [stats.paired_differences(
        counted if m in ENERGY_METRICS else df, m, baseline,
        confidence=confidence, practical_threshold=threshold)
        for m in metrics if df[m].notna().any()
        or (m in ENERGY_METRICS and counted[m].notna().any())]
    frames = [f for f in frames if len(f)]
    return pd.concat(frames, ignore_index=True) if frames else \
        pd.DataFrame()


def _pm(row, digits=4):
    """mean ± half width, "mean (n < 2)" without an interval."""
    h = (row["ci_high"] - row["ci_low"]) / 2
    if not math.isfinite(row["mean"]):
        return "—"
    if not math.isfinite(h):
        return f"{row['mean']:.{digits}g} (n < 2)"
    return f"{row['mean']:.{digits}g} ± {h:.2g}"



def _relative(relative, diff):
    """The relative difference, or why there is none (a baseline mean of
    0: "0 of 0" for a zero difference)."""
    if math.isfinite(relative):
        return f"{relative:+.1%}"
    return "0 of a zero baseline" if diff == 0 else "baseline mean 0"


def _p_value(p, n):
    """p, or why there is none: fewer than two pairs, or no spread."""
    if math.isfinite(p):
        return f"{p:.2g}"
    return "n/a (n < 2)" if n < 2 else "n/a (no spread)"


def _ci(lo, hi, n, digits=3, sign="+"):
    """[lo, hi], or "[n < 2]" where there is no interval."""
    if n < 2 or not (math.isfinite(lo) and math.isfinite(hi)):
        return "[n < 2]"
    return f"[{lo:{sign}.{digits}g}, {hi:{sign}.{digits}g}]"


def _rate(r, conf=None):
    """k / n (rate, exact CI)."""
    ci = "" if conf is None else f"; {conf:.0%} CI"
    return (f"{int(r['n_failed'])} / {int(r['n_runs'])} "
            f"({r['rate']:.0%}{ci} {r['ci_low']:.0%}–{r['ci_high']:.0%})")


def _counting(c):
    return {"energy": "failed runs counted by the energy they produced "
                      "before failing",
            "zero": "failed runs counted as zero",
            "exclude": "survivors only (failed runs excluded)"}[
        c.info["failed_runs"]]


def _explain(r):
    """One line of what a failed run's signals show."""
    if not math.isfinite(r["fail_tg_max_knm"]):
        return f"no record to read ({r['error']})"
    t = r["fail_time_s"]
    sat = ("saturated at its limit" if r["fail_tg_saturated"] else
           f"never at its {r['fail_tg_limit_knm']:.0f} kN·m limit")
    when = (f"failed at t = {t:.1f} s" if math.isfinite(t) else
            "completed with a non-finite metric")
    return (f"{when}; T_g {r['fail_tg_min_knm']:.1f}–"
            f"{r['fail_tg_max_knm']:.1f} kN·m ({sat}), "
            f"{r['fail_tg_rise_knm']:+.1f} kN·m over the last 60 s; "
            f"dip: wind {r['fail_dip_wind']:.2f} m/s, ω "
            f"{r['fail_dip_omega']:.2f} rad/s, T_g "
            f"{r['fail_dip_tg_knm']:.1f} kN·m at t = "
            f"{r['fail_dip_time_s']:.1f} s; β ≥ "
            f"{r['fail_beta_min_deg']:.2f}° then; energy produced "
            f"{r['fail_energy_kwh']:.1f} kWh")


def format_summary(comparison, metrics=("omega_mae", "pe_mae_kw",
                                        "pe_mean_kw", "tg_del_knm",
                                        "beta_travel_rate_deg_s",
                                        "T_lss_del_knm",
                                        "M_tower_base_del_mnm")):
    """Text tables: failure rates, means ± CI half widths per wind and
    controller, the paired differences against the baseline, the failed
    runs and what their signals show, and the AEP over seeds.

    Returns
    -------
    text : str
    """
    c = comparison
    metrics = [m for m in metrics if m in c.metrics]
    s = c.summary
    conf = c.info["confidence"]
    lines = []
    if c.failures is not None:
        lines.append(f"failed runs per wind and controller: k / n (rate; "
                     f"{conf:.0%} exact binomial CI)")
        for _, r in c.failures.iterrows():
            lines.append(f"{r['wind']:6g} {r['controller']:18s} "
                         f"{_rate(r)}")
        lines.append("")
    sf = c.safety
    if sf is not None and len(sf) and (sf["n_overspeed"].any()
                                       or sf["n_unrealisable"].any()):
        lines.append("safety events per wind and controller: runs that "
                     "crossed the overspeed limit / runs (events), highest "
                     "ω/ω_rated; runs with unrealisable actuators")
        for _, r in sf.iterrows():
            lines.append(f"{r['wind']:6g} {r['controller']:18s} "
                         f"overspeed {int(r['n_overspeed'])} / "
                         f"{int(r['n_runs'])} ({r['overspeed_events']:.0f}"
                         f" events), ω max {_ratio(r['omega_max_ratio'])}"
                         f"; unrealisable {int(r['n_unrealisable'])}")
        lines.append("")
    lines.append(f"mean ± {conf:.0%} CI half width over seeds (n runs; "
                 f"failed runs left out; {', '.join(ENERGY_METRICS)}: "
                 f"{_counting(c)})")
    head = f"{'wind':>6} {'controller':14s} {'n':>3} {'fail':>4}" + "".join(
        f" {m + ' (' + METRIC_UNITS.get(m, '') + ')':>24s}" for m in metrics)
    lines.append(head)
    for (w, ctrl), g in s.groupby(["wind", "controller"], sort=True):
        row = g.set_index("metric")
        first = row.iloc[0]
        lines.append(f"{w:6g} {ctrl:14s} {int(first['n']):3d} "
                     f"{int(first['n_failed']):4d}" + "".join(
                         f" {_pm(row.loc[m]):>24s}" for m in metrics))
    if len(c.paired):
        thr = c.info.get("practical_threshold", stats.PRACTICAL_THRESHOLD)
        lines.append("")
        lines.append(f"paired differences vs {c.baseline} on the same "
                     f"seeds: mean [{conf:.0%} CI] (relative), p; "
                     f"practical = resolved and |Δ| > {thr:.0%} of the "
                     f"baseline's mean")
        d = c.paired[c.paired["metric"].isin(metrics)]
        for _, r in d.sort_values(["wind", "controller"]).iterrows():
            n = int(r["n_pairs"])
            tag = ("practical" if r["practical"] else
                   "resolved, below threshold" if r["resolved"] else
                   "not resolved")
            lines.append(
                f"{r['wind']:6g} {r['controller']:14s} {r['metric']:24s} "
                f"{r['mean_diff']:+.4g} "
                f"{_ci(r['ci_low'], r['ci_high'], n)} "
                f"({_relative(r['relative'], r['mean_diff'])}), "
                f"p = {_p_value(r['p_value'], n)}, n = {n}: {tag}")
    if c.paired_failures is not None and len(c.paired_failures):
        pf = c.paired_failures
        pf = pf[(pf["only_controller_failed"] + pf["only_baseline_failed"]
                 + pf["both_failed"]) > 0]
        if len(pf):
            lines.append("")
            lines.append(f"paired failures vs {c.baseline} (same seeds; "
                         "exact McNemar p):")
            for _, r in pf.iterrows():
                lines.append(
                    f"{r['wind']:6g} {r['controller']:14s} only it failed "
                    f"{int(r['only_controller_failed'])}, only "
                    f"{c.baseline} {int(r['only_baseline_failed'])}, both "
                    f"{int(r['both_failed'])} of {int(r['n_pairs'])}: "
                    f"p = {r['p_value']:.2g}")
    fails = c.table[stats.failed_mask(c.table)]
    if len(fails):
        lines.append("")
        lines.append("what the failed runs' signals show (re-run on the "
                     "fast engine up to the failure):")
        for _, r in fails.iterrows():
            lines.append(f"{r['wind']:6g} {r['controller']:14s} seed "
                         f"{int(r['seed']):3d}: {_explain(r)}")
    if c.info.get("aep_note"):
        lines.append("")
        lines.append(c.info["aep_note"])
    if c.aep is not None:
        lines.append("")
        lines.append(f"AEP, Rayleigh V_ave = {c.info['v_ave']:g} m/s "
                     f"(wind class {c.info['wind_class']}), bins of the "
                     f"winds run; mean of the per-seed AEPs [{conf:.0%} t "
                     f"interval over the seeds]; {_counting(c)}:")
        for _, r in c.aep.iterrows():
            lines.append(f"  {r['controller']:18s} {r['aep_mwh']:10.1f} MWh "
                         f"{_ci(r['ci_low'], r['ci_high'], r['n_seeds'], 5, '')}"
                         f" (n = {int(r['n_seeds'])} seeds)")
    return "\n".join(lines)


# --- the paper's claim, tested over turbulent seeds ---------------------

#: The paper's comparisons: low wind (torque loop) and high wind (MIMO).
PAPER_WINDS = (7.0, 8.0, 9.0, 16.0, 20.0)

#: The arms of :func:`paper_comparison`: the paper's controllers and the
#: open choices, each measured against its default arm.
PAPER_ARMS = {
    "pi": ("pi", {}),
    "ip": ("ip", {}),
    "ip tau=20 samples": ("ip", {"window_reading": "samples"}),
    "ip mean estimator": ("ip", {"estimator": "mean"}),
    "pi gains in N*m": ("pi", {"pi_torque_unit": "N*m"}),
}

# arms whose choice changes the low-wind loop only
_LOW_ONLY = ("pi gains in N*m",)

# open choice -> the arm it is measured against
_CHOICE_OF = {"ip tau=20 samples": "ip", "ip mean estimator": "ip",
              "pi gains in N*m": "pi"}

# (metric, better when lower?) of each loop: the paper's Tables IV, VII
_PAPER_METRICS = {"low": (("omega_mae", True), ("pt_mean_kw", False)),
                  "high": (("omega_mae", True), ("pe_mae_kw", True))}


def paper_comparison(seeds=20, duration=600.0, turbulence_class="B",
                     engine=None, executor=None, jobs=None, progress=None,
                     failed_runs="energy",
                     practical_threshold=stats.PRACTICAL_THRESHOLD,
                     **overrides):
    """The paper's low-wind (7, 8, 9 m/s) and high-wind (16, 20 m/s)
    comparisons over turbulent seeds, with the open choices as extra arms.

    Parameters
    ----------
    seeds, duration, turbulence_class, engine, executor, jobs, progress
        As :func:`compare`.
    failed_runs, practical_threshold
        As :func:`compare` (defaults ``"energy"`` and 0.01).
    **overrides
        Fields of the options.

    Returns
    -------
    comparison : Comparison
        Of :data:`PAPER_ARMS` at :data:`PAPER_WINDS` (baseline ``"pi"``).
    """
    return compare(PAPER_ARMS, PAPER_WINDS, seeds, turbulence_class,
                   duration, baseline="pi", engine=engine,
                   executor=executor, jobs=jobs, progress=progress,
                   failed_runs=failed_runs,
                   practical_threshold=practical_threshold, **overrides)


def _diff(df, metric, arm, against, confidence, threshold):
    """Paired differences arm − against per wind (DataFrame by wind)."""
    sub = df[df["controller"].isin([arm, against])]
    d = stats.paired_differences(sub, metric, against,
                                 confidence=confidence,
                                 practical_threshold=threshold)
    return d.set_index("wind")


def _fmt_ci(r, digits=3):
    return (f"{r['mean_diff']:+.{digits}g} "
            + _ci(r["ci_low"], r["ci_high"], int(r["n_pairs"]), digits))


def _verdict(r, lower_better, names=("iP", "PI")):
    """better / no practical difference / not resolved."""
    if int(r["n_pairs"]) < 2:
        return "not resolved (n < 2)"
    if not r["resolved"]:
        return "no resolved difference"
    if not r["practical"]:
        return "no practical difference"
    good = (r["mean_diff"] < 0) == lower_better
    return f"**{names[0]} better**" if good else f"**{names[1]} better**"


def _ratio(x, unit=" × rated"):
    """ω max / ω_rated, or "—" where no run has it (every run failed)."""
    return f"{x:.3f}{unit}" if math.isfinite(x) else "—"


def _flag(verdict, safety, w, arms):
    """`verdict` with the safety notes of both arms when it calls one
    better and that one has flagged runs (arms: the (first, second) of
    :func:`_verdict`'s names)."""
    for i, name in enumerate(("iP", "PI")):
        if f"{name} better" in verdict and safety_note(safety, w, arms[i]):
            notes = [f"{a} {safety_note(safety, w, a)}" for a in
                     (arms[i], arms[1 - i]) if safety_note(safety, w, a)]
            return f"{verdict} (flagged: {'; '.join(notes)})"
    return verdict


def _fail_cell(rates, w, arm):
    r = rates.get((w, arm))
    return "—" if r is None else f"{int(r['n_failed'])}/{int(r['n_runs'])}"


def _range(x, fmt=".1f", sep="–"):
    """"lo–hi" of the finite values (one value if they agree)."""
    x = np.asarray(x, dtype=float)
    x = x[np.isfinite(x)]
    if not x.size:
        return "—"
    lo, hi = f"{x.min():{fmt}}", f"{x.max():{fmt}}"
    return lo if lo == hi else f"{lo}{sep}{hi}"


def _stall_paragraph(fails, loop, p):
    """What the failed runs of one loop show, in numbers from their
    records."""
    f = fails[np.isfinite(fails["fail_tg_max_knm"].astype(float))]
    if f.empty:
        return (f"{len(fails)} failed runs left no record to read.")
    n_sat = int(f["fail_tg_saturated"].sum())
    limit = p.torque_max / 1e3
    arms = ", ".join(f"`{a}` {k}" for a, k in
                     f["controller"].value_counts().sort_index().items())
    span = (f["fail_tg_max_knm"] - f["fail_tg_min_knm"]).astype(float)
    text = (
        f"**{'Low' if loop == 'low' else 'High'}-wind loop, {len(f)} "
        f"failed runs ({arms}), mean winds "
        f"{', '.join(f'{w:g}' for w in sorted(set(f['wind'])))} m/s.** "
        f"They stop at t = {_range(f['fail_time_s'])} s with "
        "ω → 0 (a ModelDomainError). T_g peaks at "
        f"{_range(f['fail_tg_max_knm'])} kN·m in a run and moves by "
        f"{_range(span)} kN·m within a run (its maximum − minimum); ")
    if n_sat == 0:
        text += (f"it never reaches its {limit:.0f} kN·m limit. ")
    else:
        text += (f"it reaches its {limit:.0f} kN·m limit in {n_sat} of "
                 f"the {len(f)} runs. ")
    rise = f["fail_tg_rise_knm"].astype(float)
    text += (
        f"In the last 60 s before the failure T_g changes by "
        f"{_range(rise, '+.1f', ' to ')} kN·m, while the wind dips to "
        f"{_range(f['fail_dip_wind'], '.2f')} m/s (its minimum in those "
        f"60 s, {_range(f['fail_time_s'] - f['fail_dip_time_s'])} s "
        f"before the failure) with ω = "
        f"{_range(f['fail_dip_omega'], '.2f')} rad/s and T_g = "
        f"{_range(f['fail_dip_tg_knm'])} kN·m then")
    if loop != "low":
        at_min = int((f["fail_beta_min_deg"].astype(float)
                      <= p.pitch_min + 1e-6).sum())
        text += (f"; the pitch reaches its lower limit ({p.pitch_min:g}°) "
                 f"in those 60 s in {at_min} of the {len(f)} runs")
    text += ". "
    if n_sat:
        text += ("Where T_g saturates, the loop asks for more torque than "
                 "the generator gives while the rotor slows.")
        return text
    if (rise > 0).all():
        text += ("So the loop does not drive the torque to its limit: T_g "
                 f"rises by at most {rise.max():.1f} kN·m as the power "
                 "loop tries to hold P_e while ω falls, ")
    elif (rise < 0).all():
        text += ("So the loop barely moves the torque: T_g falls by at "
                 f"most {-rise.min():.1f} kN·m while the aerodynamic "
                 "torque drops with the wind, ")
    else:
        text += ("So T_g stays within "
                 f"{np.nanmax(np.abs(rise)):.1f} kN·m of its value 60 s "
                 "before, ")
    text += ("nothing in the loop lowers the torque enough at low speed, "
             "and the rotor decelerates under a nearly constant T_g until "
             "ω reaches 0.")
    return text


def write_paper_report(comparison, path):
    """Write the Markdown section of the paper's claim over turbulent seeds.

    Every number comes from `comparison` (:func:`paper_comparison`); the
    text holds no timing, so the same run writes the same file.  The
    verdicts call a controller better on a metric only when the paired
    difference is resolved (its interval excludes 0) and larger than the
    comparison's practical threshold; they state the failure rates beside
    the differences and flag every wind where an arm fails in more than
    :data:`MOSTLY_FAILED` of its runs.  The paragraphs on the failed runs
    are written from the failed runs' records (the
    :data:`FAILURE_COLUMNS`).

    Parameters
    ----------
    comparison : Comparison
        With the arms of :data:`PAPER_ARMS`.
    path : str or os.PathLike
        Markdown file (its folder must exist).

    Returns
    -------
    text : str
        The Markdown written.

    Raises
    ------
    ValueError
        If the comparison lacks an arm of :data:`PAPER_ARMS`.
    """
    c = comparison
    missing = set(PAPER_ARMS) - set(c.info["controllers"])
    if missing:
        raise ValueError(f"the comparison lacks the arms {sorted(missing)} "
                         "of PAPER_ARMS: run paper_comparison()")
    i, df = c.info, c.table
    p = _turbine(i["turbine"]) if i["turbine"] != "custom" else \
        TurbineParams()
    # a low-wind-only choice gives the default arm's runs in high wind
    df = df[~((df["loop"] == "high") & df["controller"].isin(_LOW_ONLY))]
    conf = i["confidence"]
    thr = i["practical_threshold"]
    mode = i["failed_runs"]
    counted = _counted(df, mode)
    rates = {(r["wind"], r["controller"]): r for _, r in
             stats.failure_rates(df, confidence=conf).iterrows()}
    n_seeds = len(i["seeds"])
    extra = ("" if mode == "energy" else f" --failed-runs {mode}") + (
        "" if thr == stats.PRACTICAL_THRESHOLD
        else f" --practical-threshold {thr:g}")
    L = []
    L.append("# The paper's claim over turbulent seeds\n")
    L.append(
        f"Generated by `windctl compare --paper --seeds {n_seeds} "
        f"--duration {i['duration']:g} --class {i['turbulence_class']}"
        f"{extra} --report {os.fspath(path)}` (`windctl.studies.compare."
        "write_paper_report`); every number below comes from that run.\n")
    L.append("## Setup\n")
    L.append(
        f"* Wind: IEC 61400-1 normal turbulence, Kaimal spectrum, class "
        f"{i['turbulence_class']}, record σ scaled to σ₁, "
        + ("rotor-effective (disc average under the IEC exponential "
           "coherence: the one-mass model feels the disc-averaged wind)"
           if i["rotor_filter"]
           else "point wind")
        + f"; {n_seeds} seeds (0 … {n_seeds - 1}) per mean wind, each "
        f"{i['duration']:g} s at dt = {i['dt']:g} s; metrics over "
        f"[{i['window'][0]:g}, {i['window'][1]:g}] s"
        + (" as the paper" if tuple(i["window"]) == (60.0, 600.0) else
           " (the run's window; the paper's is [60, 600] s)")
        + ".  Seed s "
        "at a mean wind is the same record for every controller, so "
        "differences are paired on the seeds; each (mean wind, seed) has "
        "its own random stream, so the wind bins are independent.")
    L.append(
        f"* Means: {', '.join(f'{w:g}' for w in i['winds'] if w < i['v_rated'])}"
        f" m/s with the paper's low-wind torque loop (objective: mean "
        f"aerodynamic power P_t and ω tracking of λ_opt V/R), "
        f"{', '.join(f'{w:g}' for w in i['winds'] if w > i['v_rated'])} m/s "
        f"with the high-wind MIMO loop (ω tracking of ω_rated and P_e "
        f"tracking of P_rated); rated wind {i['v_rated']:.2f} m/s.")
    L.append(
        "* Controllers: the paper's iP (`ip`: τ = 20 s, algebraic "
        "estimator) and PI (`pi`: low-wind gains in kN·m); the open "
        "choices as extra arms: τ = 20 read as samples (`ip tau=20 "
        "samples`, 1 s at dt = 0.05 s), the mean estimator of F (`ip mean "
        "estimator`), the PI's low-wind gains read in N·m (`pi gains in "
        "N*m`)."
        + (f" Actuators realisable: every controller's output rate limited "
           f"at the turbine's {p.pitch_rate_max:g} deg/s (pitch) and "
           f"{p.torque_rate_max / 1e3:g} kN·m/s (torque)."
           if i.get("actuators") == "realisable" else
           " Actuators as the paper's: no rate limits."))
    L.append(
        f"* Statistics: means with {conf:.0%} Student-t intervals over the "
        f"seeds; paired differences (same seeds) with {conf:.0%} intervals "
        "and the paired t-test p-value (`windctl.analysis.stats`); "
        f"failure rates with {conf:.0%} exact (Clopper–Pearson) binomial "
        "intervals, paired failures by the exact McNemar test. An "
        "interval from fewer than two runs is written \"n < 2\". A "
        "difference is *resolved* when its interval excludes 0, and a "
        "controller is called *better* only when the difference is "
        f"resolved and larger than {thr:.0%} of the baseline's mean "
        "(`practical_threshold`); a resolved difference below that is "
        "*no practical difference*. The "
        f"{thr:.0%} default: a one-mass model with a fitted C_p surface "
        "and a turbulence model does not predict power or speed tracking "
        "to better than a few per cent (of the order of the standard "
        "uncertainty of a measured power curve, IEC 61400-12-1), so "
        f"a smaller difference says nothing about a turbine. Engine: "
        f"`{i['engine']}`.")
    L.append(
        "* Failed runs are outcomes: every run is in the table with its "
        "error. The tracking and load metrics leave failed runs out (their "
        "means are over the survivors, their pairs over the seeds both "
        "arms survived); the energy metrics (P_t, P_e mean, energy) and "
        "the AEP count a failed run "
        + {"energy": "by the energy it produced before it failed (its "
                     "mean power over the window, 0 after the failure; "
                     "`failed_runs=\"energy\"`)",
           "zero": "as zero (`failed_runs=\"zero\"`)",
           "exclude": "not at all: **survivors only** "
                      "(`failed_runs=\"exclude\"`)"}[mode] + ".")
    L.append(
        "* Load metrics: the one-mass model has no shaft, so the "
        "\"torque DEL\" is the damage-equivalent range of the "
        "generator-torque command T_g (m = 4, 1 Hz), a measure of how much "
        "the torque command varies, not a shaft load; the pitch metrics "
        "(β travel rate, β DEL with m = 10) measure the pitch actuator's "
        "travel and duty, not a blade load.\n")

    L.append(
        f"* Safety: a run *overspeeds* when ω crosses the turbine's "
        f"overspeed safety limit ({p.omega_overspeed:.3f} rad/s = "
        f"{p.overspeed_factor:g} × ω_rated, "
        "`TurbineParams.overspeed_factor`: the convention of ROSCO's "
        "generator-speed shutdown threshold "
        "`SD_MaxGenSpd`, 20 % above rated) at any time of the run, where "
        "a protection system would have tripped the turbine; the run "
        "still counts in the means (flagged, not ended). A run whose "
        "actuators could not follow its demands (`actuators_realisable` "
        "= 0) is flagged too. No verdict calls a controller better "
        "without naming its flagged runs.\n")

    safety = safety_events(df)
    fails = df[stats.failed_mask(df)]
    L.append("## Failed runs\n")
    if fails.empty:
        L.append("No run failed.\n")
    else:
        stalls = int(fails["error"].str.contains(
            "omega = -", regex=False).sum())
        L.append(
            f"{len(fails)} of {len(df)} runs failed; {stalls} of them are "
            "rotor stalls (ω → 0 rad/s, a ModelDomainError). Per wind and "
            f"arm, failed / runs with the failure rate and its {conf:.0%} "
            "exact interval; *vs default arm* compares the failures on "
            "the same seeds with the arm it is measured against (iP and "
            "variants of the PI against `pi`, variants of the iP against "
            "`ip`): seeds where only this arm failed / only the other / "
            "both, and the exact McNemar p.\n")
        L.append("| wind (m/s) | controller | failed / runs | rate "
                 f"[{conf:.0%} CI] | vs default arm: only this / only "
                 "other / both | McNemar p |")
        L.append("|---:|---|---:|---|---|---:|")
        against = dict(_CHOICE_OF, ip="pi")
        for (w, ctrl), r in sorted(rates.items()):
            other = against.get(ctrl)
            if r["n_failed"] == 0 and (other is None or rates[
                    (w, other)]["n_failed"] == 0):
                continue
            cell, pv = "—", "—"
            if other is not None:
                pf = stats.paired_failures(
                    df[(df["wind"] == w)
                       & df["controller"].isin([ctrl, other])], other)
                if len(pf):
                    q = pf.iloc[0]
                    cell = (f"{int(q['only_controller_failed'])} / "
                            f"{int(q['only_baseline_failed'])} / "
                            f"{int(q['both_failed'])} (vs `{other}`)")
                    pv = f"{q['p_value']:.2g}"
            L.append(f"| {w:g} | {ctrl} | {int(r['n_failed'])} / "
                     f"{int(r['n_runs'])} | {r['rate']:.0%} "
                     f"[{r['ci_low']:.0%}, {r['ci_high']:.0%}] | {cell} | "
                     f"{pv} |")
        n0 = [r for r in rates.values() if r["n_failed"] == 0]
        if n0:
            L.append(
                f"\nEvery other arm and wind: 0 / {int(n0[0]['n_runs'])} "
                f"failed ({conf:.0%} CI 0 – {n0[0]['ci_high']:.0%}).\n")
        L.append("### What the failed runs' signals show\n")
        L.append(
            "Each failed run was stepped again on the fast engine on the "
            "same wind record up to the sample before its failure (the "
            "engine stops a run that leaves the model's domain without "
            "keeping its signals; `run_until_failure`), and its record "
            "read (`explain_failure`). The *dip* is the wind's minimum in "
            "the last 60 s before the failure.\n")
        for loop in ("low", "high"):
            f = fails[fails["loop"] == loop]
            if len(f):
                L.append(_stall_paragraph(f, loop, p) + "\n")
        L.append("| wind (m/s) | controller | seed | failed at (s) | "
                 "T_g min–max (kN·m) | T_g change, last 60 s (kN·m) | "
                 "dip: wind (m/s) | ω (rad/s) | at t (s) | energy before "
                 "failure (kWh) |")
        L.append("|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|")
        for _, r in fails.sort_values(["wind", "controller",
                                       "seed"]).iterrows():
            L.append(
                f"| {r['wind']:g} | {r['controller']} | {int(r['seed'])} | "
                f"{r['fail_time_s']:.1f} | {r['fail_tg_min_knm']:.1f}–"
                f"{r['fail_tg_max_knm']:.1f} | "
                f"{r['fail_tg_rise_knm']:+.1f} | "
                f"{r['fail_dip_wind']:.2f} | {r['fail_dip_omega']:.2f} | "
                f"{r['fail_dip_time_s']:.1f} | "
                f"{r['fail_energy_kwh']:.1f} |")
        L.append("")

    L.append("## Means over the seeds\n")
    L.append(
        f"mean ± {conf:.0%} CI half width; *n* = runs in the tracking and "
        "load means (the survivors), *failed* = failed runs; P_t mean: "
        + _counting(c) + ".\n")
    L.append("| wind (m/s) | loop | controller | n | failed | overspeed "
             "runs | highest ω / ω_rated | ω MAE (rad/s) "
             "| P_t mean (kW) | P_e MAE (kW) | T_g DEL, generator-torque "
             "command (kN·m) | β travel rate, pitch-actuator duty "
             "(deg/s) |")
    L.append("|---:|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    sidx = safety.set_index(["wind", "controller"])
    s = c.summary
    for (w, ctrl), g in s.groupby(["wind", "controller"], sort=True):
        row = g.set_index("metric")
        loop = "low" if w < i["v_rated"] else "high"
        if loop == "high" and ctrl in _LOW_ONLY:
            continue            # the same runs as its default arm

        def cell(m, digits=4):
            if m not in row.index:
                return "—"
            if loop == "low" and m in ("pe_mae_kw", "beta_travel_rate_deg_s"):
                return "—"
            return _pm(row.loc[m], digits)
        r0 = row.loc["omega_mae"] if "omega_mae" in row.index else \
            row.iloc[0]
        q = sidx.loc[(w, ctrl)]
        unreal = (f", {int(q['n_unrealisable'])} unrealisable"
                  if q["n_unrealisable"] else "")
        L.append(f"| {w:g} | {loop} | {ctrl} | {int(r0['n'])} | "
                 f"{_fail_cell(rates, w, ctrl)} | "
                 f"{int(q['n_overspeed'])}/{int(q['n_runs'])}{unreal} | "
                 f"{_ratio(q['omega_max_ratio'], '')} | "
                 f"{cell('omega_mae')} | {cell('pt_mean_kw')} | "
                 f"{cell('pe_mae_kw')} | {cell('tg_del_knm')} | "
                 f"{cell('beta_travel_rate_deg_s')} |")
    L.append("")

    L.append("## Does the iP beat the PI?\n")
    L.append(
        f"Paired differences on the same seeds, mean [{conf:.0%} CI]: iP − "
        "PI, the iP with τ read as 20 samples − PI, and the effect of each "
        "open choice measured the same way (variant − its default arm). "
        "For ω MAE and P_e MAE lower is better, for P_t higher. *failed* = "
        "failed runs of iP / PI at that wind. *ratio* = largest effect of "
        "an iP choice (τ reading, estimator) / abs(iP − PI). Verdicts: "
        f"better only when resolved and |Δ| > {thr:.0%} of the PI's "
        "mean.\n")
    L.append("| wind (m/s) | metric | failed iP / PI | iP − PI | relative "
             "| p | verdict | iP (τ samples) − PI | verdict | τ as samples "
             "− iP | mean estimator − iP | PI in N·m − PI | ratio |")
    L.append("|---:|---|---|---:|---:|---:|---|---:|---|---:|---:|---:|"
             "---:|")
    rows = []
    for w in i["winds"]:
        loop = "low" if w < i["v_rated"] else "high"
        for metric, lower_better in _PAPER_METRICS[loop]:
            src = counted if metric in ENERGY_METRICS else df
            d = _diff(src, metric, "ip", "pi", conf, thr)
            if w not in d.index:
                continue
            r = d.loc[w]
            ds = _diff(src, metric, "ip tau=20 samples", "pi", conf, thr)
            rs = ds.loc[w] if w in ds.index else None
            choice = {}
            for arm, against in _CHOICE_OF.items():
                if loop == "high" and arm in _LOW_ONLY:
                    continue
                dd = _diff(src, metric, arm, against, conf, thr)
                choice[arm] = dd.loc[w] if w in dd.index else None
            eff = [abs(choice[a]["mean_diff"]) for a in
                   ("ip tau=20 samples", "ip mean estimator")
                   if choice.get(a) is not None]
            ratio = (max(eff) / abs(r["mean_diff"])
                     if eff and r["mean_diff"] else math.nan)
            v = _flag(_verdict(r, lower_better), safety, w,
                      ("ip", "pi"))
            vs = "—" if rs is None else _flag(
                _verdict(rs, lower_better), safety, w,
                ("ip tau=20 samples", "pi"))
            rows.append(dict(w=w, loop=loop, metric=metric, r=r, v=v,
                             vs=vs, ratio=ratio))

            def cc(x):
                return "—" if x is None else _fmt_ci(x)
            L.append(
                f"| {w:g} | {metric} | {_fail_cell(rates, w, 'ip')} / "
                f"{_fail_cell(rates, w, 'pi')} | {_fmt_ci(r)} | "
                f"{r['relative']:+.2%} | {r['p_value']:.2g} | {v} | "
                f"{cc(rs)} | {vs} | {cc(choice.get('ip tau=20 samples'))} "
                f"| {cc(choice.get('ip mean estimator'))} | "
                f"{cc(choice.get('pi gains in N*m'))} | {ratio:.2g} |")
    L.append("")

    L.append("## Annual energy\n")
    L.append(
        f"AEP with the Rayleigh wind of class {i['wind_class']} (V_ave = "
        f"{i['v_ave']:g} m/s), bins of the winds run (so it is not a full "
        "AEP: the bins near rated are not run). Each seed's AEP is the "
        "weighted sum of its runs at every wind; the AEP is the mean over "
        f"the seeds with a {conf:.0%} t interval over the seeds (no "
        "assumption about the correlation between the wind bins). The "
        "three ways of counting a failed run side by side; the report's "
        "choice is *" + {"energy": "energy before failure", "zero": "zero",
                         "exclude": "survivors only"}[mode] + "*.\n")
    L.append(f"| controller | energy before failure: MWh [{conf:.0%} CI] "
             "| failed runs as zero | survivors only (seeds that never "
             "failed) |")
    L.append("|---|---:|---:|---:|")
    aeps = {m: stats.annual_energy_over_seeds(
        _counted(c.table, m), v_mean=i["v_ave"], cut_out=i["cut_out"],
        confidence=conf).set_index("controller") for m in FAILED_RUNS}

    def acell(a, unit=""):
        if a["n_seeds"] == 0:
            return "— (no seed)"
        return (f"{a['aep_mwh']:.1f}{unit} "
                + _ci(a["ci_low"], a["ci_high"], int(a["n_seeds"]), 5, "")
                + f", n = {int(a['n_seeds'])}")
    for arm in i["controllers"]:
        L.append(f"| {arm} | {acell(aeps['energy'].loc[arm])} | "
                 f"{acell(aeps['zero'].loc[arm])} | "
                 f"{acell(aeps['exclude'].loc[arm])} |")
    L.append("")

    L.append("## Verdict\n")
    flagged = [(w, a, r) for (w, a), r in sorted(rates.items())
               if r["rate"] > MOSTLY_FAILED]
    for loop, name in (("low", "Low wind"), ("high", "High wind")):
        sel = [x for x in rows if x["loop"] == loop]
        if not sel:
            continue
        winds = sorted({x["w"] for x in sel})
        parts = []
        for metric, _ in _PAPER_METRICS[loop]:
            m = [x for x in sel if x["metric"] == metric]
            if not m:
                continue
            verdicts = sorted({x["v"].replace("**", "") for x in m})
            rel = [x["r"]["relative"] for x in m]
            ratios = [x["ratio"] for x in m if math.isfinite(x["ratio"])]
            alt = sorted({x["vs"].replace("**", "") for x in m})
            parts.append(
                f"{metric}: {' / '.join(verdicts)} (iP − PI "
                f"{min(rel):+.2%} to {max(rel):+.2%} of the PI's mean)"
                + (f"; the largest iP open-choice effect is "
                   f"{min(ratios):.2g}–{max(ratios):.2g}× the iP − PI "
                   "difference" if ratios else "")
                + f"; with τ read as 20 samples: {' / '.join(alt)}")
        fr = [f"{w:g} m/s iP {_rate(rates[(w, 'ip')])}, PI "
              f"{_rate(rates[(w, 'pi')])}" for w in winds
              if rates[(w, "ip")]["n_failed"] or rates[(w, "pi")][
                  "n_failed"]]
        n_runs = sum(int(rates[(w, a)]["n_runs"]) for w in winds
                     for a in ("ip",))
        fr = ("; ".join(fr) if fr else
              f"none of iP or PI (0 / {n_runs} each)")
        L.append(f"* **{name} ({', '.join(f'{w:g}' for w in winds)} "
                 f"m/s).** " + ". ".join(parts) + ". Failed runs: "
                 + fr + ".")
    cost = []
    for loop, metrics in (("low", ("tg_del_knm",)),
                          ("high", ("tg_del_knm", "beta_del_deg",
                                    "beta_travel_rate_deg_s"))):
        winds = [w for w in i["winds"] if (w < i["v_rated"]) == (loop ==
                                                                 "low")]
        for metric in metrics:
            d = _diff(df, metric, "ip", "pi", conf, thr)
            d = d[d.index.isin(winds)]
            if d.empty:
                continue
            v = sorted({_verdict(r, True).replace("**", "")
                        for _, r in d.iterrows()})
            cost.append(
                f"{loop} wind {metric_label(metric)}: iP − PI "
                f"{d['relative'].min():+.0%} to {d['relative'].max():+.0%}"
                f" of the PI's ({' / '.join(v)})")
    if cost:
        L.append("* **Cost (lower is better; survivors).** "
                 + "; ".join(cost) + ".")
    ae = aeps[mode]
    L.append(
        "* **AEP (" + {"energy": "failed runs by their energy",
                       "zero": "failed runs as zero",
                       "exclude": "survivors only"}[mode] + ").** "
        + "; ".join(f"{a} {acell(ae.loc[a], ' MWh')} seeds"
                    for a in ("ip", "pi")) + ".")
    events = [(r["wind"], r["controller"],
               safety_note(safety, r["wind"], r["controller"]))
              for _, r in safety.iterrows()]
    events = [e for e in events if e[2]]
    L.append(
        "* **Safety events (overspeed above "
        f"{p.omega_overspeed:.3f} rad/s, unrealisable actuators).** "
        + ("; ".join(f"{w:g} m/s `{a}` {n}" for w, a, n in events)
           + ". A verdict above that calls such an arm better is flagged "
           "with it: its tracking or energy was had at a speed where the "
           "turbine would have tripped." if events else
           "none: no run of any arm crossed the overspeed limit or was "
           "flagged unrealisable."))
    if flagged:
        L.append(
            f"* **Winds where an arm fails in most runs (> "
            f"{MOSTLY_FAILED:.0%}).** "
            + "; ".join(f"{w:g} m/s `{a}`: {_rate(r, conf)}"
                        for w, a, r in flagged)
            + ". There the arm's tracking and load means are of the few "
            "survivors, and most of its runs end in a stall.")
    L.append(
        "\nA ratio above 1 means an unstated choice of the paper moves the "
        "metric more than the choice of controller does: the iP − PI "
        "difference is then not a property of the control law alone. The "
        "verdicts hold for this turbine model, these gains (the paper's, "
        "unretuned) and this wind.\n")
    text = "\n".join(L)
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)
    return text
