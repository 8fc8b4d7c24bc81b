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

A *controller* is a preset name (``ip``, ``pi``, ``pi-zn``) or, in a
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
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from .._checks import check_choice, check_positive, check_seed
from ..analysis import stats
from ..analysis.loads import run_cost_metrics, require_rainflow
from ..analysis.metrics import window_mask
from ..config import ENGINES, default
from ..model.turbine import TurbineParams, load_turbine
from ..sim.result import METRIC_NAMES, METRIC_UNITS
from ..wind.turbulence import WIND_CLASSES
from . import scenarios
from .envelope import ENVELOPE_CONTROLLERS, run_envelope, envelope_metrics
from .runner import run_tasks
from .sweep import flatten_metrics, sweep, parse_values

__all__ = ["compare", "Comparison", "TURBINES", "DEFAULT_METRICS",
           "paper_comparison",
           "write_paper_report", "PAPER_WINDS", "PAPER_ARMS",
           "format_summary", "turbulent_envelope_run"]

#: Turbines known to :func:`compare` by name (or a TurbineParams).
TURBINES = ("paper-600kw", "nrel-5mw")

#: Metrics summarised, compared and tabulated by default.
DEFAULT_METRICS = ("omega_mae", "omega_rms", "pe_mae_kw", "pe_mean_kw",
                   "pt_mean_kw", "tg_travel_rate_knm_s",
                   "beta_travel_rate_deg_s", "tg_del_knm", "beta_del_deg",
                   "tg_time_at_limits_s", "beta_time_at_limits_s",
                   "energy_kwh")


def _turbine(turbine):
    if turbine is None or isinstance(turbine, TurbineParams):
        return TurbineParams() if turbine is None else turbine
    if turbine not in TURBINES:
        raise ValueError(f"unknown turbine {turbine!r}; allowed: "
                         + ", ".join(TURBINES) + " or a TurbineParams")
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
        check_choice("controller", preset,
                     tuple(scenarios.CONTROLLERS) + ("baseline",))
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
        winds = parse_values(winds)
    winds = [float(check_positive("wind", w)) for w in np.atleast_1d(winds)]
    if not winds:
        raise ValueError("compare needs at least one wind speed")
    if len(set(winds)) != len(winds):
        raise ValueError(f"a wind speed is given twice: {winds}")
    for w in winds:
        if not envelope:
            scenarios.load_case_loop(w, turbine)
        elif not turbine.v_cut_in <= w <= turbine.v_cut_out:
            raise ValueError(f"wind = {w:g} m/s must lie within the "
                             f"turbine's cut-in and cut-out "
                             f"[{turbine.v_cut_in:g}, "
                             f"{turbine.v_cut_out:g}] m/s")
    return sorted(winds)


def _envelope_arms(arms):
    """Check that every arm has a full-envelope form (no variants)."""
    for label, (preset, params) in arms.items():
        if preset not in ENVELOPE_CONTROLLERS:
            raise ValueError(
                f"controller {preset!r} has no full-envelope form; with "
                "another turbine than the paper's or with 'baseline' every "
                "controller runs the full-envelope loop: "
                + ", ".join(ENVELOPE_CONTROLLERS))
        if params:
            raise ValueError(
                f"controller {label!r}: parameter variants run on the "
                "paper turbine's load-case loop only")


def turbulent_envelope_run(controller, options, engine="fast"):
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

    Returns
    -------
    metrics : dict
        Over ``options.window``:
        :func:`~windctl.studies.envelope.envelope_metrics`, ``pe_mae_kw``
        (= ``pe_r3_mae_kw``), ``pe_mean_kw``, ``pt_mean_kw`` and
        :func:`windctl.analysis.loads.run_cost_metrics`.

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
                     wind=v)
    p, sig = r.turbine, r.signals
    mask = window_mask(T, o.window)
    m = envelope_metrics(T[mask], v[mask],
                         {k: x[mask] for k, x in sig.items()}, p)
    m["pe_mae_kw"] = m["pe_r3_mae_kw"]
    m["pe_mean_kw"] = float(np.mean(sig["Pe"][mask]) / 1e3)
    m["pt_mean_kw"] = float(np.mean(sig["Pt"][mask]) / 1e3)
    m.update(run_cost_metrics(T, sig["Tg"], sig["beta"], sig["Pe"],
                              (0.0, p.torque_max), (p.pitch_min, p.pitch_max),
                              window=o.window))
    return m


def _envelope_chunk(task):
    """Worker: [(index, row), ...] of turbulent envelope runs."""
    engine, items = task
    out = []
    for i, (controller, o) in items:
        try:
            row = {"seed": o.seed}
            row.update(flatten_metrics(
                turbulent_envelope_run(controller, o, engine)))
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
    from dataclasses import replace
    runs, keys = [], []
    for w in winds:
        o_w = [replace(base, wind_mean=w, seed=s) for s in seeds]
        for o in o_w:
            for label, (preset, _) in arms.items():
                runs.append((preset, o))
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


def _need_rainflow():
    require_rainflow()     # ImportError naming the extra


@dataclass(frozen=True)
class Comparison:
    """The result of :func:`compare` (see the module docstring).

    Attributes
    ----------
    table, summary, paired : pandas.DataFrame
    aep : pandas.DataFrame or None
        None if some wind has no run without error for some controller
        (``info["aep_note"]`` says where).
    baseline : str
        The controller the paired differences are taken against.
    metrics : tuple of str
        The metrics of ``summary`` and ``paired``.
    info : dict
        The setup: controllers, winds, seeds, classes, duration, dt,
        engine, turbine, confidence, V_ave.
    """

    table: object
    summary: object
    paired: object
    aep: object
    baseline: str
    metrics: tuple
    info: dict = field(default_factory=dict)

    def __repr__(self):
        i = self.info
        return (f"<Comparison of {', '.join(i['controllers'])} at "
                f"{len(i['winds'])} winds x {len(i['seeds'])} seeds "
                f"(class {i['turbulence_class']}, {i['duration']:g} s): "
                f"{len(self.table)} runs, "
                f"{int(self.table['error'].notna().sum())} failed>")

    def to_csv(self, path):
        """Write the tidy table (one row per run) as CSV."""
        self.table.to_csv(path, index=False)

    def format_summary(self, metrics=("omega_mae", "pe_mae_kw",
                                      "pe_mean_kw", "tg_del_knm",
                                      "beta_travel_rate_deg_s")):
        """The summary as a text table (see :func:`format_summary`)."""
        return format_summary(self, metrics)



def compare(controllers=("ip", "pi"), winds=(8.0, 16.0), seeds=6,
            turbulence_class="B", duration=600.0, turbine="paper-600kw",
            baseline=None, metrics=DEFAULT_METRICS, engine=None,
            executor=None, jobs=None, progress=None, options=None,
            confidence=0.95, **overrides):
    """Run every controller on the same turbulent seeds at each mean wind.

    Parameters
    ----------
    controllers : sequence of str, str or mapping
        Presets (``"ip,pi"`` or ``["ip", "pi", "pi-zn"]``), or
        ``{label: (preset, {path: value})}`` (see the module docstring).
        With ``"baseline"`` (or another turbine than the paper's) every
        controller runs the full-envelope loop: ``baseline``, ``ip``,
        ``pi`` only, no variants.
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
        Metrics to summarise and compare (default :data:`DEFAULT_METRICS`;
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
    **overrides
        Fields of the options, e.g. ``dt=0.1``, ``wind_class="II"``.

    Returns
    -------
    comparison : Comparison

    Raises
    ------
    ValueError
        For an unknown or not-yet-available controller or turbine, a mean
        wind near rated, bad seeds or options (before any run).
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
    p = _turbine(turbine)
    arms = _arms(controllers)
    envelope = (p != TurbineParams()
                or any(a[0] == "baseline" for a in arms.values()))
    if envelope:
        _envelope_arms(arms)
    winds = _winds(winds, p, envelope)
    seeds = _seeds(seeds)
    if baseline is None:
        baseline = next((b for b in ("baseline", "pi") if b in arms),
                        next(iter(arms)))
    elif baseline not in arms:
        raise ValueError(f"baseline {baseline!r} is not among the compared "
                         f"controllers {list(arms)}")
    metrics = (metrics,) if isinstance(metrics, str) else tuple(metrics)
    unknown = [m for m in metrics if m not in METRIC_UNITS]
    if unknown or not metrics:
        raise ValueError(f"unknown metric(s) {unknown}; allowed: "
                         + ", ".join(METRIC_UNITS))
    engine = check_choice("engine", default("study.engine", engine), ENGINES)
    base = scenarios.ScenarioOptions() if options is None else options
    from dataclasses import replace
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
    df.attrs = {"units": {c: units.get(c, "") for c in df.columns}}
    present = list(metrics)
    summary = stats.summarize(df, present, confidence=confidence)
    paired = _paired(df, present, baseline, confidence)
    v_ave = 0.2 * WIND_CLASSES[base.wind_class]
    cut_out = scenarios.eog_wind_speeds(p)["cut-out"]
    aep, aep_note = None, None
    if "pe_mean_kw" in present:
        pe = summary[summary["metric"] == "pe_mean_kw"]
        empty = pe[pe["n"] == 0]
        if len(empty):
            aep_note = (
                "AEP not computed: every run failed at "
                + ", ".join(f"{w:g} m/s ({c})" for w, c in
                            zip(empty["wind"], empty["controller"]))
                + " (see the error column)")
        else:
            aep = stats.annual_energy(summary, v_mean=v_ave,
                                      cut_out=cut_out)
    info = dict(controllers=list(arms), arms=arms, winds=winds, seeds=seeds,
                turbulence_class=turbulence_class,
                wind_class=base.wind_class, duration=float(base.duration),
                dt=base.dt, engine=engine, v_ave=v_ave, cut_out=cut_out,
                confidence=confidence, rotor_filter=base.rotor_filter,
                aep_note=aep_note,
                v_rated=scenarios.rated_wind_speed(p),
                turbine=turbine if isinstance(turbine, str) else "custom",
                loop="envelope" if envelope else "load-case")
    return Comparison(table=df, summary=summary, paired=paired, aep=aep,
                      baseline=baseline, metrics=tuple(present), info=info)


def _paired(df, metrics, baseline, confidence):
    import pandas as pd
    frames = [stats.paired_differences(df, m, baseline,
                                       confidence=confidence)
              for m in metrics if df[m].notna().any()]
    frames = [f for f in frames if len(f)]
    return pd.concat(frames, ignore_index=True) if frames else \
        pd.DataFrame()


def _pm(row, digits=4):
    h = (row["ci_high"] - row["ci_low"]) / 2
    if not math.isfinite(row["mean"]):
        return "—"
    if not math.isfinite(h):
        return f"{row['mean']:.{digits}g}"
    return f"{row['mean']:.{digits}g} ± {h:.2g}"


def format_summary(comparison, metrics=("omega_mae", "pe_mae_kw",
                                        "pe_mean_kw", "tg_del_knm",
                                        "beta_travel_rate_deg_s")):
    """Text tables: means ± CI half widths per wind and controller, the
    paired differences against the baseline, and the AEP.

    Returns
    -------
    text : str
    """
    c = comparison
    metrics = [m for m in metrics if m in c.metrics]
    s = c.summary
    conf = c.info["confidence"]
    lines = [f"mean ± {conf:.0%} CI half width over seeds "
             f"(n runs; failed runs left out)"]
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
        lines.append("")
        lines.append(f"paired differences vs {c.baseline} on the same "
                     f"seeds: mean [{conf:.0%} CI] (relative), p")
        d = c.paired[c.paired["metric"].isin(metrics)]
        for _, r in d.sort_values(["wind", "controller"]).iterrows():
            lines.append(
                f"{r['wind']:6g} {r['controller']:14s} {r['metric']:24s} "
                f"{r['mean_diff']:+.4g} [{r['ci_low']:+.3g}, "
                f"{r['ci_high']:+.3g}] ({r['relative']:+.1%}), "
                f"p = {r['p_value']:.2g}, n = {int(r['n_pairs'])}")
    if c.info.get("aep_note"):
        lines.append("")
        lines.append(c.info["aep_note"])
    if c.aep is not None:
        lines.append("")
        lines.append(f"AEP, Rayleigh V_ave = {c.info['v_ave']:g} m/s "
                     f"(wind class {c.info['wind_class']}), bins of the "
                     f"winds run:")
        for _, r in c.aep.iterrows():
            lines.append(f"  {r['controller']:14s} {r['aep_mwh']:10.1f} MWh "
                         f"[{r['ci_low']:.1f}, {r['ci_high']:.1f}]")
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
                     **overrides):
    """The paper's low-wind (7, 8, 9 m/s) and high-wind (16, 20 m/s)
    comparisons over turbulent seeds, with the open choices as extra arms.

    Returns
    -------
    comparison : Comparison
        Of :data:`PAPER_ARMS` at :data:`PAPER_WINDS` (baseline ``"pi"``).
    """
    return compare(PAPER_ARMS, PAPER_WINDS, seeds, turbulence_class,
                   duration, baseline="pi", engine=engine,
                   executor=executor, jobs=jobs, progress=progress,
                   **overrides)


def _diff(df, metric, arm, against, confidence):
    """Paired differences arm − against per wind (DataFrame by wind)."""
    sub = df[df["controller"].isin([arm, against])]
    d = stats.paired_differences(sub, metric, against,
                                 confidence=confidence)
    return d.set_index("wind")


def _fmt_ci(r, digits=3):
    return (f"{r['mean_diff']:+.{digits}g} [{r['ci_low']:+.{digits}g}, "
            f"{r['ci_high']:+.{digits}g}]")


def _verdict(r, lower_better):
    if not (math.isfinite(r["ci_low"]) and math.isfinite(r["ci_high"])):
        return "not resolved (too few pairs)"
    if r["ci_low"] > 0 or r["ci_high"] < 0:
        good = (r["ci_high"] < 0) == lower_better
        return "**iP better**" if good else "**PI better**"
    return "no resolved difference"


def write_paper_report(comparison, path):
    """Write the Markdown section of the paper's claim over turbulent seeds.

    Every number comes from `comparison` (:func:`paper_comparison`); the
    text holds no timing, so the same run writes the same file.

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
    """
    c = comparison
    missing = set(PAPER_ARMS) - set(c.info["controllers"])
    if missing:
        raise ValueError(f"the comparison lacks the arms {sorted(missing)} "
                         "of PAPER_ARMS: run paper_comparison()")
    i, df = c.info, c.table
    # a low-wind-only choice gives the default arm's runs in high wind
    df = df[~((df["loop"] == "high") & df["controller"].isin(_LOW_ONLY))]
    conf = i["confidence"]
    n_seeds = len(i["seeds"])
    L = []
    L.append("# The paper's claim over turbulent seeds\n")
    L.append(
        f"Generated by `windctl compare --paper --seeds {n_seeds} "
        f"--duration {i['duration']:g} --class {i['turbulence_class']} "
        f"--report {os.fspath(path)}` (`windctl.studies.compare."
        "write_paper_report`); every number below comes from that run.\n")
    L.append("## Setup\n")
    L.append(
        f"* Wind: IEC 61400-1 normal turbulence, Kaimal spectrum, class "
        f"{i['turbulence_class']}, "
        + ("rotor-effective (disc average under the IEC exponential "
           "coherence: the one-mass model feels the disc-averaged wind)"
           if i["rotor_filter"]
           else "point wind")
        + f"; {n_seeds} seeds (0 … {n_seeds - 1}) per mean wind, each "
        f"{i['duration']:g} s at dt = {i['dt']:g} s; metrics over "
        f"[60, {i['duration']:g}] s as the paper.  Seed s is the same wind "
        "for every controller, so differences are paired on the seeds.")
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
        "N*m`).")
    L.append(
        f"* Statistics: means with {conf:.0%} Student-t intervals over the "
        f"seeds; paired differences (same seeds) with {conf:.0%} intervals "
        "and the paired t-test p-value (`windctl.analysis.stats`). A difference is "
        "*resolved* when its interval excludes 0. Engine: "
        f"`{i['engine']}`.\n")

    fails = df[df["error"].notna()]
    L.append("## Failed runs\n")
    if fails.empty:
        L.append("No run failed.\n")
    else:
        stalls = int(fails["error"].str.contains(
            "omega = -", regex=False).sum())
        L.append(
            f"{len(fails)} of {len(df)} runs failed; {stalls} of them are "
            "rotor stalls (ω → 0 rad/s, a ModelDomainError). Neither "
            "paper loop has a fallback: in high wind a turbulent dip far "
            "below rated drives the power loop (P_e → P_rated) to full "
            "torque, in low wind a weak torque loop lets λ leave the "
            "optimum. Failed runs are left out of the means, and their "
            "seeds out of the pairs (so the high-wind means are over the "
            "seeds a controller survived).\n")
        L.append("| wind (m/s) | controller | failed / runs |")
        L.append("|---:|---|---:|")
        for (w, ctrl), g in df.groupby(["wind", "controller"], sort=True):
            nf = int(g["error"].notna().sum())
            if nf:
                L.append(f"| {w:g} | {ctrl} | {nf} / {len(g)} |")
        L.append("")

    L.append("## Means over the seeds\n")
    L.append(f"mean ± {conf:.0%} CI half width.\n")
    L.append("| wind (m/s) | loop | controller | n | ω MAE (rad/s) | "
             "P_t mean (kW) | P_e MAE (kW) | T_g DEL (kN·m) | "
             "β travel rate (deg/s) |")
    L.append("|---:|---|---|---:|---:|---:|---:|---:|---:|")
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
        L.append(f"| {w:g} | {loop} | {ctrl} | {int(row.iloc[0]['n'])} | "
                 f"{cell('omega_mae')} | {cell('pt_mean_kw')} | "
                 f"{cell('pe_mae_kw')} | {cell('tg_del_knm')} | "
                 f"{cell('beta_travel_rate_deg_s')} |")
    L.append("")

    L.append("## Does the iP beat the PI?\n")
    L.append(
        f"Paired differences on the same seeds, mean [{conf:.0%} CI]: iP − "
        "PI, the iP with τ read as 20 samples − PI, and the effect of each "
        "open choice measured the same way (variant − its default arm). "
        "For ω MAE and P_e MAE lower is better, for P_t higher. *ratio* = "
        "largest effect of an iP choice (τ reading, estimator) / abs(iP − "
        "PI).\n")
    L.append("| wind (m/s) | metric | iP − PI | relative | p | verdict | "
             "iP (τ samples) − PI | verdict | τ as samples − iP | "
             "mean estimator − iP | PI in N·m − PI | ratio |")
    L.append("|---:|---|---:|---:|---:|---|---:|---|---:|---:|---:|---:|")
    rows = []
    for w in i["winds"]:
        loop = "low" if w < i["v_rated"] else "high"
        for metric, lower_better in _PAPER_METRICS[loop]:
            d = _diff(df, metric, "ip", "pi", conf)
            if w not in d.index:
                continue
            r = d.loc[w]
            ds = _diff(df, metric, "ip tau=20 samples", "pi", conf)
            rs = ds.loc[w] if w in ds.index else None
            choice = {}
            for arm, against in _CHOICE_OF.items():
                if loop == "high" and arm in _LOW_ONLY:
                    continue
                dd = _diff(df, metric, arm, against, conf)
                choice[arm] = dd.loc[w] if w in dd.index else None
            eff = [abs(choice[a]["mean_diff"]) for a in
                   ("ip tau=20 samples", "ip mean estimator")
                   if choice.get(a) is not None]
            ratio = (max(eff) / abs(r["mean_diff"])
                     if eff and r["mean_diff"] else math.nan)
            v = _verdict(r, lower_better)
            vs = "—" if rs is None else _verdict(rs, lower_better)
            rows.append(dict(w=w, loop=loop, metric=metric, r=r, v=v,
                             vs=vs, ratio=ratio))

            def cc(x):
                return "—" if x is None else _fmt_ci(x)
            L.append(
                f"| {w:g} | {metric} | {_fmt_ci(r)} | "
                f"{r['relative']:+.1%} | {r['p_value']:.2g} | {v} | "
                f"{cc(rs)} | {vs} | {cc(choice.get('ip tau=20 samples'))} "
                f"| {cc(choice.get('ip mean estimator'))} | "
                f"{cc(choice.get('pi gains in N*m'))} | {ratio:.2g} |")
    L.append("")

    L.append("## Verdict\n")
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
                f"{min(rel):+.1%} to {max(rel):+.1%} of the PI's mean); "
                + (f"the largest iP open-choice effect is "
                   f"{min(ratios):.2g}–{max(ratios):.2g}× the iP − PI "
                   "difference" if ratios else "")
                + f"; with τ read as 20 samples: {' / '.join(alt)}")
        L.append(f"* **{name} ({', '.join(f'{w:g}' for w in winds)} "
                 f"m/s).** " + ". ".join(parts) + ".")
    cost = []
    for loop, metrics in (("low", ("tg_del_knm",)),
                          ("high", ("tg_del_knm", "beta_del_deg",
                                    "beta_travel_rate_deg_s"))):
        winds = [w for w in i["winds"] if (w < i["v_rated"]) == (loop ==
                                                                 "low")]
        for metric in metrics:
            d = _diff(df, metric, "ip", "pi", conf)
            d = d[d.index.isin(winds)]
            if d.empty:
                continue
            v = sorted({_verdict(r, True).replace("**", "")
                        for _, r in d.iterrows()})
            cost.append(
                f"{loop} wind {METRIC_NAMES.get(metric, metric)}: iP − PI "
                f"{d['relative'].min():+.0%} to {d['relative'].max():+.0%}"
                f" of the PI's ({' / '.join(v)})")
    if cost:
        L.append("* **Cost (lower is better).** " + "; ".join(cost) + ".")
    L.append(
        "\nA ratio above 1 means an unstated choice of the paper moves the "
        "metric more than the choice of controller does: the iP − PI "
        "difference is then not a property of the control law alone. The "
        "verdicts hold for this turbine model, these gains (the paper's, "
        "unretuned) and this wind; runs that stalled are not in them.\n")
    text = "\n".join(L)
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)
    return text
