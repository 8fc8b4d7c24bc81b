"""``windctl reproduce``: every scenario with every controller, the paper's
Tables VI (low wind) and IX (high wind) side by side with windctl's values,
one figure per run and a Markdown report.

The runs are independent, so they are spread over worker processes
(``jobs``); each worker draws its own figure and sends back only the
metrics.  A callback reports each finished run as it comes; an interrupt
(Ctrl-C) stops the worker processes at once.

The report explains what the runs show from the runs' own numbers: every
sentence with a number in it is computed when the report is written.
"""

import json
import math
import os
import time
from dataclasses import dataclass, field

from .. import config
from .._checks import check_int, check_choice
from ..control.faults import bias_fault, efficiency_fault
from ..analysis.metrics import RATE_LIMITED_MAX
from ..design.tuning import loop_margins, tune_loop
from ..model.linear import torque_sensitivities
from ..model.steady import operating_point
from ..model.turbine import TurbineParams
from ..studies import scenarios
from ..studies.runner import run_tasks
from ..studies.scenarios import (SCENARIOS, PAPER_GAINS, run_scenario,
                                 zn_tuning, zn_pi_params, paper_pi_params,
                                 ZN_TUNING_WINDS, ScenarioOptions,
                                 zn_loop_lags)
from .plots import plot_result, save_figure

__all__ = ["PAPER_TABLES", "PAPER_TABLE_NUMBERS", "PAPER_WINDOW",
           "PAPER_DURATION", "EXTRA_ROWS", "Run", "reproduce", "REALISABLE",
           "REALISABLE_ENGINE", "UNREALISABLE_MARK", "OVERSPEED_MARK",
           "format_tables", "write_report", "report_text"]

#: The paper's metric tables, VI (low wind) and IX (high wind), by metric:
#: (iP, PI).
PAPER_TABLES = {
    "low-wind": {"omega_mae": (0.43, 0.61), "omega_std": (0.55, 0.70),
                 "pt_mean_kw": (279.0, 278.0)},
    "high-wind": {"omega_mae": (0.33, 0.38), "omega_std": (0.39, 0.45),
                  "pe_mae_kw": (32.0, 48.0), "pe_std_kw": (38.0, 56.0)},
}
#: Numbers of the paper's tables (in its LaTeX source): metrics, iP gains
#: and PI gains, by scenario.
PAPER_TABLE_NUMBERS = {
    "low-wind": {"metrics": "VI", "ip": "IV", "pi": "V"},
    "high-wind": {"metrics": "IX", "ip": "VII", "pi": "VIII"},
}
#: The paper's run length and metric window (s).
PAPER_DURATION = 600.0
PAPER_WINDOW = (60.0, 600.0)

_ROW_NAMES = {"omega_mae": "ω MAE (rad/s)", "omega_std": "ω std (rad/s)",
              "omega_rms": "ω RMS (rad/s)", "omega_mean": "mean ω (rad/s)",
              "pt_mean_kw": "mean P_t (kW)", "pe_mae_kw": "P_e MAE (kW)",
              "pe_mean_kw": "mean P_e (kW)",
              "pe_std_kw": "P_e std (kW)",
              "tg_saturation": "T_g cmd at a limit",
              "beta_saturation": "β at a limit",
              "tg_travel_knm": "T_g travel (kN·m)",
              "beta_travel_deg": "β travel (deg)",
              "tg_cmd_range": "T_g cmd range (kN·m)",
              "tg_range": "applied T_g range (kN·m)",
              "beta_mean_deg": "mean β (deg)",
              "pitch_rate_demand_max": "largest β rate (deg/s)",
              "torque_rate_demand_max_knm": "largest T_g rate (kN·m/s)",
              "rate_limited": "at a rate limit (β / T_g)",
              "actuators_realisable": "actuators realisable",
              "overspeed_events": "overspeed events",
              "omega_max_ratio": "highest ω / ω_rated"}
#: for each metric: does a larger value win?
_HIGHER_WINS = {"pt_mean_kw": True}

#: Label of the main runs in the realisable actuator reading (the
#: controllers rate limited at the turbine's ``pitch_rate_max`` and
#: ``torque_rate_max``: :attr:`windctl.studies.scenarios.ScenarioOptions.
#: actuators`), shown beside the paper's literal reading in Tables VI
#: and IX.
REALISABLE = "realisable"
#: Engine of the realisable runs: the fast engine, which gives the
#: python-control path's samples to round-off (``tests/test_engine.py``
#: checks the realisable reading on both), so that the twelve extra runs
#: add a second instead of a fifth of the reproduction's time.
REALISABLE_ENGINE = "fast"
#: The mark of a run whose actuator demands are not realisable
#: (``actuators_realisable`` = 0.0,
#: :func:`windctl.analysis.metrics.actuator_metrics`) in the tables.
UNREALISABLE_MARK = "†"
#: The mark of a run whose rotor crossed the turbine's overspeed safety
#: limit (``overspeed_events`` > 0,
#: :func:`windctl.analysis.metrics.overspeed_metrics`) in the tables.
OVERSPEED_MARK = "‡"

#: A run's T_g command counts as saturating when it is at a limit at
#: least this fraction of the time.
SATURATED = 0.01
#: A mean power within this many kW of P_rated is "held".
_HELD_KW = 5.0


@dataclass(frozen=True)
class Run:
    """One run of the reproduction: a scenario, a controller, options."""

    scenario: str
    controller: str
    label: str = ""
    overrides: dict = field(default_factory=dict)
    engine: str = None

    @property
    def key(self):
        tail = f"_{self.label}" if self.label else ""
        return f"{self.scenario}_{self.controller}{tail}".replace(
            " ", "-").replace("/", "-")

    @property
    def title(self):
        """``"scenario controller (label)"``, for progress lines."""
        tail = f" ({self.label})" if self.label else ""
        return f"{self.scenario} {self.controller}{tail}"


_FAULTS = ("fault-efficiency", "fault-bias")

#: The open choices of the paper, each shown as extra rows:
#: (label, description, overrides, [(scenario, controller), ...]).
EXTRA_ROWS = (
    ("tau-samples", "τ = 20 samples (20·dt = 1 s) instead of 20 s",
     {"window_reading": "samples"},
     [(s, "ip") for s in SCENARIOS]),
    ("estimator-mean", "F estimated by the window mean of dy/dt − αu "
     "(second approach) instead of the algebraic integral",
     {"estimator": "mean"}, [("high-wind", "ip")]),
    ("ip-signs-literal", "the paper's iP signs taken literally: (K_P, α) = "
     "(−0.45, 5e−4 per kN·m) and (−4, 1 per deg) with e = y − y* and "
     "u = T_g or β, instead of K_P and α signed by the plant gain",
     {"ip_signs": "literal"}, [("low-wind", "ip"), ("high-wind", "ip")]),
    ("ref-filter-2s", "ω* low-pass filtered, τ_f = 2 s (for both "
     "controllers)", {"reference_filter": 2.0},
     [("low-wind", "ip"), ("low-wind", "pi")]),
    ("no-ydot-ref", "iP without the dy*/dt term",
     {"reference_derivative": False}, [("low-wind", "ip")]),
    ("pitch-optimal", "low-wind pitch β = argmax Cp(λ, β) over [0°, 2°] at "
     "the measured λ (the paper's \"β varies between 0 and 2 degrees … to "
     "recover the maximum energy\") instead of held at 0°",
     {"low_wind_pitch": "optimal"}, [("low-wind", "ip"), ("low-wind", "pi")]),
    ("pi-gains-Nm", "low-wind PI gains read in N·m (500, 10) instead of "
     "kN·m", {"pi_torque_unit": "N*m"}, [("low-wind", "pi")]),
    ("omega-rated-4.29", "high-wind speed reference 4.29 rad/s (the "
     "optimal-λ speed at rated wind) instead of 4.6 rad/s",
     {"omega_rated": 4.29}, [("high-wind", "ip")]),
    ("fault-wind-constant", "fault runs in a constant 16 m/s wind (the "
     "paper: \"a wind speed equal to 16 m/s\") instead of the harmonic "
     "wind with V_moy = 16 m/s", {"fault_wind": "constant"},
     [(s, c) for s in _FAULTS for c in ("ip", "pi")]),
    ("dt-0.1", "sample period dt = 0.1 s instead of 0.05 s",
     {"dt": 0.1}, [("high-wind", "ip")]),
    ("zn-default-lags", "Ziegler–Nichols PI tuned with windctl's default "
     "(realistic actuator) lags instead of the simulated loop's lags",
     {"zn_lags": "default"}, [("high-wind", "pi-zn")]),
)


def _main_runs(controllers):
    return [Run(s, c) for s in SCENARIOS for c in controllers]


def _realisable_runs(controllers, engine):
    return [Run(s, c, REALISABLE, {"actuators": "realisable"}, engine)
            for s in SCENARIOS for c in controllers]


def _extra_runs(controllers):
    return [Run(s, c, label, dict(ov))
            for label, _, ov, pairs in EXTRA_ROWS for s, c in pairs
            if c in controllers]


def _cost(run):
    """Rough relative cost of a run (benchmarks/bench_scenarios.py)."""
    per_step = 1.0 if run.scenario == "low-wind" else 1.5
    if run.controller == "ip":
        per_step *= 1.5
    if run.overrides.get("low_wind_pitch") == "optimal":
        per_step *= 3.0
    if run.engine == "fast":         # ≈ 300× faster (config's study.engine)
        per_step /= 300.0
    dt = run.overrides.get("dt", 0.05)
    return per_step * run.overrides.get("duration", PAPER_DURATION) / dt


def _execute(run, fig_dir, engine="control"):
    """Worker: run one scenario, draw its figure, return its metrics."""
    t0 = time.perf_counter()
    res = run_scenario(run.scenario, run.controller,
                       engine=run.engine or engine, **run.overrides)
    elapsed = time.perf_counter() - t0
    fig_path = None
    if fig_dir is not None and not run.label:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig = plot_result(res)
        fig_path = os.path.join(fig_dir, f"{run.key}.png")
        save_figure(fig, fig_path, dpi=90)
        plt.close(fig)
    return run, res.metrics, elapsed, fig_path


def _execute_task(task):
    """Task of :func:`run_tasks`: ``(index, fig_dir, engine, [run])``."""
    i, fig_dir, engine, (run,) = task
    return [(i, _execute(run, fig_dir, engine))]


def reproduce(out_dir="windctl-out", controllers=None, extras=True,
              jobs=None, figures=True, duration=None, progress=None,
              engine=None, realisable=True, realisable_engine=None):
    """Run every scenario with every controller (and the extra rows).

    Parameters
    ----------
    out_dir : str
        Folder for the figures (``out_dir/figures``).
    controllers : sequence of str, optional
        Default every registered controller (``ip``, ``pi``, ``pi-zn``).
    extras : bool
        Also run the :data:`EXTRA_ROWS` (default True; only those of the
        chosen controllers).
    jobs : int, optional
        Worker processes, >= 1 (1 runs in this process); default None:
        ``windctl.config.defaults["study.jobs"]`` (one per core).
    figures : bool
        Draw one figure per scenario and controller (default True).
    duration : float, optional
        Shorter runs for a quick look (s): the fault then comes at half the
        run and the metrics are taken over its last 90 %; such runs are
        not comparable with the paper (the report says so).  Default None:
        the paper's 600 s, fault at 300 s, metrics over [60, 600] s.
    progress : callable, optional
        Called as ``progress(run, seconds, n_done, n_total)`` after each
        run finishes (in the order they finish).
    engine : str, optional
        ``"control"`` (python-control) or ``"fast"``
        (:mod:`windctl.sim.fast`); see :func:`windctl.studies.scenarios.run_scenario`.
        Default None: ``windctl.config.defaults["run.engine"]``
        ("control").
    realisable : bool
        Also run every scenario and controller in the realisable actuator
        reading (default True), for the columns beside the paper's
        literal reading in Tables VI and IX.
    realisable_engine : str, optional
        Engine of those runs; default None: :data:`REALISABLE_ENGINE`
        ("fast").

    Returns
    -------
    results : dict
        ``{scenario: {controller: metrics}}`` (the paper's literal
        reading: no actuator rate limits), ``"realisable"`` (the same in
        the realisable reading, with `realisable`), plus ``"extra-rows"`` (a list
        of ``{"label", "scenario", "controller", "overrides", "metrics"}``),
        ``"settings"`` (``duration``, ``fault_time``, ``window`` in s) and
        ``"runs"`` (key, seconds, figure path of every run).

    Raises
    ------
    KeyboardInterrupt
        On Ctrl-C, after the worker processes were stopped.
    """
    jobs = check_int("jobs", config.jobs(jobs), minimum=1)
    engine = check_choice("engine", config.default("run.engine", engine),
                          config.ENGINES)
    controllers = scenarios.CONTROLLERS if controllers is None \
        else tuple(controllers)
    for c in controllers:
        if c not in scenarios.CONTROLLERS:
            raise ValueError(f"unknown controller {c!r}; allowed: "
                             + ", ".join(scenarios.CONTROLLERS))
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise ValueError(f"jobs must be an integer >= 1, got {jobs!r}")
    r_engine = check_choice("realisable_engine",
                            REALISABLE_ENGINE if realisable_engine is None
                            else realisable_engine, config.ENGINES)
    runs = (_main_runs(controllers)
            + (_realisable_runs(controllers, r_engine) if realisable
               else [])
            + (_extra_runs(controllers) if extras else []))
    defaults = scenarios.ScenarioOptions()
    settings = dict(duration=defaults.duration,
                    fault_time=defaults.fault_time,
                    window=list(defaults.window))
    if duration is not None:
        d = float(duration)
        short = dict(duration=d, fault_time=d / 2,
                     metric_window=(0.1 * d, d))
        settings = dict(duration=d, fault_time=d / 2, window=[0.1 * d, d])
        runs = [Run(r.scenario, r.controller, r.label,
                    {**r.overrides, **short}, r.engine) for r in runs]
    fig_dir = None
    if figures:
        fig_dir = os.path.join(out_dir, "figures")
        os.makedirs(fig_dir, exist_ok=True)
    done = [None] * len(runs)

    def finished(i, out):
        done[i] = out
        if progress is not None:
            progress(out[0], out[2], sum(d is not None for d in done),
                     len(runs))

    # longest runs first (on a pool), so that no worker idles at the end
    order = range(len(runs)) if jobs == 1 else sorted(
        range(len(runs)), key=lambda i: -_cost(runs[i]))
    tasks = [(i, fig_dir, engine, [runs[i]]) for i in order]
    run_tasks(tasks, _execute_task, jobs=jobs, progress=False,
              callback=lambda item: finished(*item))
    results = {s: {} for s in SCENARIOS}
    if realisable:
        results[REALISABLE] = {s: {} for s in SCENARIOS}
    results["extra-rows"], results["runs"] = [], []
    results["settings"] = settings
    for run, metrics, elapsed, fig in done:
        if run.label == REALISABLE:
            results[REALISABLE][run.scenario][run.controller] = metrics
        elif run.label:
            results["extra-rows"].append(dict(
                label=run.label, scenario=run.scenario,
                controller=run.controller, overrides=run.overrides,
                metrics=metrics))
        else:
            results[run.scenario][run.controller] = metrics
        results["runs"].append(dict(key=run.key, seconds=elapsed,
                                    figure=fig))
    return results


def _fmt(x):
    if x is None:
        return "–"
    return f"{x:.3f}" if abs(x) < 10 else f"{x:.1f}"


def _pct(x):
    return f"{100 * x:.0f} %" if x is None or x >= 0.01 or x == 0 \
        else f"{100 * x:.1f} %"


def _winner(metric, a, b):
    if a is None or b is None or a == b:
        return "tie"
    higher = _HIGHER_WINS.get(metric, False)
    return "iP" if (a > b) == higher else "PI"


def _settings(results):
    """(duration, fault_time, window) of the runs, from the results."""
    st = results.get("settings")
    if st:
        return (float(st["duration"]), float(st["fault_time"]),
                tuple(float(x) for x in st["window"]))
    for scen in SCENARIOS:          # older results: read the metrics
        for m in results.get(scen, {}).values():
            if "window" in m:
                w = tuple(float(x) for x in m["window"])
                return w[1], PAPER_DURATION / 2, w
    return PAPER_DURATION, PAPER_DURATION / 2, PAPER_WINDOW


def _comparable(results):
    duration, _, window = _settings(results)
    return (math.isclose(duration, PAPER_DURATION)
            and all(math.isclose(a, b) for a, b in zip(window,
                                                        PAPER_WINDOW)))


def _span(window):
    return f"t in [{window[0]:g}, {window[1]:g}] s"


def not_comparable_note(results):
    """One line saying why the runs are not comparable with the paper, or
    ``""`` if they are."""
    if _comparable(results):
        return ""
    duration, _, window = _settings(results)
    return (f"Not comparable with the paper: runs of {duration:g} s with "
            f"metrics over {_span(window)} (the paper: "
            f"{PAPER_DURATION:g} s, {_span(PAPER_WINDOW)}).")


def format_tables(results, markdown=False):
    """The paper's Tables VI and IX beside windctl's values, as text.

    The headings give the metric window the runs actually used; runs that
    are not comparable with the paper's (shorter, or another window) get
    a line that says so.
    """
    lines = []
    _, _, window = _settings(results)
    note = not_comparable_note(results)
    if note:
        lines += [f"**{note}**" if markdown else note, ""]
    real = results.get(REALISABLE, {})
    flagged = overspeed = False
    for scen in ("low-wind", "high-wind"):
        table = PAPER_TABLE_NUMBERS[scen]["metrics"]
        # (column, metrics of the run) in order: the paper's literal
        # reading, each controller followed by its realisable reading
        cols = []
        for ctrl, name in (("ip", "iP"), ("pi", "PI"), ("pi-zn", "PI-ZN")):
            if ctrl == "pi-zn" and ctrl not in results[scen]:
                continue
            cols.append((f"windctl {name}", results[scen].get(ctrl, {})))
            if ctrl in real.get(scen, {}):
                cols.append((f"{name} realisable", real[scen][ctrl]))
        paper_col = {"windctl iP": 0, "windctl PI": 1}
        head = ["metric"]
        for col, _ in cols:
            if col in paper_col:
                head.append("paper " + col.split()[1])
            head.append(col)
        head.append("better (windctl iP vs PI)")
        if real.get(scen, {}).keys() >= {"ip", "pi"}:
            head.append("better, realisable")
        rows = [tuple(head)]
        for metric, paper in PAPER_TABLES[scen].items():
            row = [_ROW_NAMES[metric]]
            for col, m in cols:
                if col in paper_col:
                    row.append(_fmt(paper[paper_col[col]]))
                row.append(_flagged(m, _fmt(m.get(metric))))
            row.append(_winner_flagged(metric, results[scen]))
            if len(head) > len(row):
                row.append(_winner_flagged(metric, real[scen]))
            rows.append(tuple(row))
        for metric, cell in ([(x, _demand_cell) for x in _DEMAND_ROWS]
                             + [(x, _safety_cell) for x in _SAFETY_ROWS]):
            row = [_ROW_NAMES[metric]]
            for col, m in cols:
                if col in paper_col:
                    row.append("–")
                row.append(cell(m, metric))
            row += [""] * (len(head) - len(row))
            rows.append(tuple(row))
        flagged = flagged or any(m.get("actuators_realisable") == 0.0
                                 for _, m in cols)
        overspeed = overspeed or any(m.get("overspeed_events", 0) > 0
                                     for _, m in cols)
        title = (f"Table {table} ({scen}; windctl {_span(window)}, paper "
                 f"{_span(PAPER_WINDOW)})")
        lines += ([f"### {title}", ""] if markdown else [title])
        lines += _table(rows, markdown) + [""]
    if flagged:
        lines += [_unrealisable_note(), ""]
    if overspeed:
        lines += [_overspeed_note(), ""]
    return "\n".join(lines)


#: The rows of Tables VI and IX below the paper's metrics: what each run
#: asks of its actuators.
_DEMAND_ROWS = ("pitch_rate_demand_max", "torque_rate_demand_max_knm",
                "rate_limited", "actuators_realisable")


#: The rows of Tables VI and IX below the demands: the overspeed safety
#: events.
_SAFETY_ROWS = ("overspeed_events", "omega_max_ratio")


def _flagged(metrics, text):
    """`text`, marked when the run's actuator demands are unrealisable
    and when its rotor overspeeds."""
    if text == "–":
        return text
    if metrics.get("actuators_realisable") == 0.0:
        text += UNREALISABLE_MARK
    if metrics.get("overspeed_events", 0) > 0:
        text += OVERSPEED_MARK
    return text


def _safety_cell(m, metric):
    if not m or metric not in m:
        return "–"
    if metric == "overspeed_events":
        n = m[metric]
        return f"{n:.0f}" + (OVERSPEED_MARK if n > 0 else "")
    return f"{m[metric]:.3f}"


def _winner_flagged(metric, runs):
    """The better of the iP and the PI, marked if its run is unrealisable."""
    ip, pi = runs.get("ip", {}), runs.get("pi", {})
    w = _winner(metric, ip.get(metric), pi.get(metric))
    return _flagged({"iP": ip, "PI": pi}.get(w, {}), w)


def _demand_cell(m, metric):
    if not m or "actuators_realisable" not in m:
        return "–"
    if metric == "rate_limited":
        return (f"{_pct(m['pitch_rate_limited'])} / "
                f"{_pct(m['torque_rate_limited'])}")
    if metric == "actuators_realisable":
        return "yes" if m[metric] == 1.0 else "no" + UNREALISABLE_MARK
    return _fmt(m[metric])


def _actuator_section(results):
    """The two actuator readings of every main run side by side, and what
    the realisable limits cost each controller (from the runs)."""
    real = results.get(REALISABLE)
    if not real:
        return []
    t = TurbineParams()
    out = ["## Realisable actuators: the paper's literal reading and the "
           "realisable one", "",
           "The paper's controllers have no rate limits and its turbine "
           "none either: a command may jump from one limit to the other in "
           "one sample. windctl gives the paper turbine the rate limits of "
           f"its class of machine, {t.pitch_rate_max:g} deg/s for the pitch "
           f"and {t.torque_rate_max / 1e3:g} kN·m/s for the generator "
           "torque (`windctl.model.turbine.PAPER_PITCH_RATE_MAX`, "
           "`PAPER_TORQUE_RATE_MAX`, with their sources), and runs every "
           "scenario twice: in the paper's literal reading (no limits) and "
           "in the realisable one (each controller's output rate limited "
           "at those limits, inside the controller, so that the iP's "
           "estimator and the PI's anti-windup see the applied command; "
           f"`actuators=\"realisable\"`, on the {REALISABLE_ENGINE} "
           "engine). A run is *realisable* when no demanded rate exceeds a "
           "limit and neither actuator sits at its rate limit more than "
           f"{100 * RATE_LIMITED_MAX:g} % of the time "
           "(`windctl.analysis.metrics.actuator_metrics`).", "",
           "**Which reading heads the tables.** The paper's literal "
           "reading heads Tables VI and IX: it is the only one in which "
           "windctl's numbers can be set against the paper's (its "
           "simulations have no rate limits), and a reproduction compares "
           "like with like. The realisable reading stands beside it, "
           f"column by column, and every number of a run whose demands no "
           f"turbine could meet is marked {UNREALISABLE_MARK}, in both "
           "readings: a controller that is better only on unrealisable "
           "actuators is not better. Every study beyond the paper "
           "(load cases, sweeps, `compare`, the envelope) runs with the "
           "realisable limits by default.", ""]
    rows = [("scenario", "controller", "reading", "ω MAE (rad/s)",
             "P_e MAE (kW)", "mean P_t (kW)", "largest β rate (deg/s)",
             "largest T_g rate (kN·m/s)", "at a rate limit (β / T_g)",
             "realisable")]
    for scen in SCENARIOS:
        for ctrl in results[scen]:
            for reading, m in (("paper", results[scen][ctrl]),
                               (REALISABLE, real[scen].get(ctrl))):
                if not m:
                    continue
                rows.append((scen, ctrl, reading,
                             _fmt(m.get("omega_mae")),
                             _fmt(m.get("pe_mae_kw")),
                             _fmt(m.get("pt_mean_kw")),
                             _demand_cell(m, "pitch_rate_demand_max"),
                             _demand_cell(m, "torque_rate_demand_max_knm"),
                             _demand_cell(m, "rate_limited"),
                             _demand_cell(m, "actuators_realisable")))
    out += _table(rows, True) + [""]
    # what the limits cost, run by run (ω MAE, from the two readings)
    costs = []
    for scen in SCENARIOS:
        for ctrl, m in results[scen].items():
            r = real[scen].get(ctrl)
            if not r or not m.get("omega_mae"):
                continue
            change = r["omega_mae"] / m["omega_mae"] - 1
            costs.append(f"{scen} `{ctrl}` "
                         + f"{100 * change:+.0f} %".replace("-", "−"))
    def count(runs):
        ms = [m for scen in SCENARIOS for m in runs[scen].values()]
        return sum(m.get("actuators_realisable") == 1.0 for m in ms), len(ms)

    (n_lit, n_all), (n_real, n_rall) = count(results), count(real)
    out += [f"**What the limits cost.** Change of the ω MAE from the "
            f"literal to the realisable reading: "
            f"{', '.join(costs)}. Realisable: "
            f"{n_lit} of the {n_all} runs of the literal reading, "
            f"{n_real} of the {n_rall} of the realisable one.", ""]
    return out


def _unrealisable_note():
    t = TurbineParams()
    return (f"{UNREALISABLE_MARK} the run's actuator demands are not "
            "realisable (`actuators_realisable` = 0): it demands a rate "
            f"above the turbine's limit ({t.pitch_rate_max:g} deg/s pitch, "
            f"{t.torque_rate_max / 1e3:g} kN·m/s torque, those of a 600 kW "
            "machine; the paper gives none), or sits at a rate limit more "
            f"than {100 * RATE_LIMITED_MAX:g} % of the time. *windctl* "
            "columns: the paper's literal reading (no rate limits); "
            "*realisable*: the controllers rate limited at the turbine's "
            f"limits (run on the {REALISABLE_ENGINE} engine).")


def _overspeed_note():
    t = TurbineParams()
    return (f"{OVERSPEED_MARK} the run's rotor crossed the turbine's "
            "overspeed safety limit (`overspeed_events` > 0: "
            f"{t.overspeed_factor:g} x omega_rated = "
            f"{t.omega_overspeed:.3g} rad/s, the convention of ROSCO's "
            "shutdown threshold; a protection system would have tripped "
            "the turbine there).")


def _table(rows, markdown):
    if markdown:
        out = ["| " + " | ".join(rows[0]) + " |",
               "|" + "---|" * len(rows[0])]
        return out + ["| " + " | ".join(r) + " |" for r in rows[1:]]
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    return ["  ".join(c.ljust(w) if i == 0 else c.rjust(w)
                      for i, (c, w) in enumerate(zip(r, widths)))
            for r in rows]


def _cell(values, metric):
    if metric == "tg_cmd_range":
        lo, hi = values.get("tg_cmd_min_knm"), values.get("tg_cmd_max_knm")
    elif metric == "tg_range":
        lo, hi = values.get("tg_min_knm"), values.get("tg_max_knm")
    else:
        return _fmt(values.get(metric))
    return "–" if lo is None or hi is None else f"{lo:.1f}–{hi:.1f}"


def _metric_rows(entries, metrics):
    """Rows of (label, scenario, controller, metric values)."""
    rows = [("run", "scenario", "controller", *(_ROW_NAMES.get(m, m)
                                                for m in metrics))]
    for label, scen, ctrl, values in entries:
        rows.append((label, scen, ctrl, *(_cell(values, m)
                                          for m in metrics)))
    return rows


def _extra(results, label, scenario, controller):
    for e in results.get("extra-rows", []):
        if (e["label"], e["scenario"], e["controller"]) == (
                label, scenario, controller):
            return e["metrics"]
    return None


# --- what the fault runs show --------------------------------------------

def _needed_command(scenario, omega, turbine):
    """T_g command (kN·m) that delivers P_rated at speed ω under the
    fault."""
    applied = turbine.power_rated / omega
    if scenario == "fault-bias":
        return (applied + bias_fault().value) / 1e3
    return applied / efficiency_fault().value / 1e3


def _explain_fault(scenario, name, after, turbine):
    """One sentence: what limited P_e after the fault in this run."""
    limit = turbine.torque_max / 1e3
    rated = turbine.power_rated / 1e3
    shortfall = rated - after["pe_mean_kw"]
    need = _needed_command(scenario, after["omega_mean"], turbine)
    sat = after["tg_saturation"]
    lo, hi = after["tg_cmd_min_knm"], after["tg_cmd_max_knm"]
    head = (f"**{scenario}, {name}:** mean P_e {after['pe_mean_kw']:.1f} kW "
            f"after the fault")
    if abs(shortfall) <= _HELD_KW:
        return (f"{head}, within {_HELD_KW:g} kW of P_rated: the "
                f"accommodation works (T_g command {lo:.1f}–{hi:.1f} kN·m, "
                f"needed {need:.1f} kN·m at the mean ω "
                f"{after['omega_mean']:.3f} rad/s).")
    if sat >= SATURATED:
        return (f"{head}, {shortfall:.1f} kW short of P_rated. The command "
                f"is at the {limit:g} kN·m limit {_pct(sat)} of the time "
                f"after the fault; P_rated at the mean ω "
                f"{after['omega_mean']:.3f} rad/s needs {need:.1f} kN·m, "
                + ("so the torque limit explains the shortfall."
                   if need > limit else
                   "which is within the limit: the command saturates in "
                   "bursts, and the limit explains only part of the "
                   "shortfall."))
    tail = (f"the command reaches the {need:.1f} kN·m that P_rated needs "
            f"at the mean ω {after['omega_mean']:.3f} rad/s, but only "
            "slowly: the shortfall is the time the torque loop takes to "
            "get there." if hi >= need else
            f"the torque loop raises the command too slowly (P_rated at the "
            f"mean ω {after['omega_mean']:.3f} rad/s needs {need:.1f} kN·m"
            + (", above the limit, but the command never gets there)."
               if need > limit else ", within the limit)."))
    return (f"{head}, {shortfall:.1f} kW short of P_rated. The command "
            f"stays within {lo:.1f}–{hi:.1f} kN·m and never reaches the "
            f"{limit:g} kN·m limit, so the limit does not explain this "
            f"shortfall: " + tail)


def _fault_section(results, turbine):
    _, fault_time, window = _settings(results)
    out = [f"## Faults (Section IV.C): before and after t = "
           f"{fault_time:g} s", "",
           f"Before: {_span((window[0], fault_time))}; after: "
           f"{_span((fault_time, window[1]))}. The command is the "
           "controller's T_g; the applied T_g is what the faulty actuator "
           "gives the rotor (0.85 × command, or command − 50 kN·m).", ""]
    fm = ("omega_mae", "pe_mae_kw", "pe_mean_kw", "tg_cmd_range",
          "tg_range", "tg_saturation", "beta_mean_deg")
    entries = []
    for scen in _FAULTS:
        for ctrl, m in results[scen].items():
            for part in ("before", "after"):
                entries.append((part, scen, ctrl, m[part]))
    out += _table(_metric_rows(entries, fm), True) + [""]
    # why each run falls short, from its own numbers
    out += ["**What limited the power after the fault**, run by run "
            f"(the required command is P_rated/ω̄ + 50 kN·m for the bias, "
            f"P_rated/(0.85 ω̄) for the loss of efficiency, at the mean ω̄ "
            f"after the fault; the limit is {turbine.torque_max / 1e3:g} "
            "kN·m):", ""]
    for scen in _FAULTS:
        for ctrl, m in results[scen].items():
            out.append("* " + _explain_fault(scen, ctrl, m["after"],
                                             turbine))
        for e in results.get("extra-rows", []):
            if e["scenario"] == scen and "after" in e["metrics"]:
                out.append("* " + _explain_fault(
                    scen, f"{e['controller']} ({e['label']})",
                    e["metrics"]["after"], turbine))
    out += ["", "The paper's figures for these cases are not in the "
            "source; its text claims good accommodation for the iP.", ""]
    return out


def _torque_loop_note(results, turbine):
    """How much the high-wind torque loops move T_g (main runs)."""
    parts = []
    for ctrl in ("ip", "pi"):
        m = results["high-wind"].get(ctrl)
        if not m or "pe_mae_kw" not in m or not m.get("omega_mae"):
            continue
        parts.append(
            f"{ctrl}: T_g {m['tg_cmd_min_knm']:.1f}–"
            f"{m['tg_cmd_max_knm']:.1f} kN·m, P_e MAE / ω MAE = "
            f"{m['pe_mae_kw'] / m['omega_mae']:.1f} kN·m against a mean "
            f"T_g of {m['tg_cmd_mean_knm']:.1f} kN·m")
    if not parts:
        return []
    return ["**The high-wind torque loops barely act with the paper's "
            "gains** (" + "; ".join(parts) + "). P_e = T_g ω with T_g "
            "nearly constant, so the P_e error is the ω error times T_g: "
            "the P_e rows of Table IX measure the pitch loop.", ""]


# --- the α size argument --------------------------------------------------

def _alpha_section(results, turbine):
    """α·|u| against |dy/dt| for each iP loop, from the main iP runs."""
    g = PAPER_GAINS["ip"]
    low, high = results["low-wind"].get("ip"), results["high-wind"].get("ip")
    if low is None or high is None:
        return []
    op16 = operating_point(16.0, turbine)
    b_pitch = torque_sensitivities(op16, turbine).dTt_dbeta \
        / turbine.inertia
    b_torque = 1.0 / turbine.inertia
    loops = [
        ("low-wind T_g → ω", g["low-wind"]["torque"]["alpha"],
         low["tg_cmd_mean_knm"], "kN·m", low["omega_rate_rms"], "rad/s²",
         ("N·m", 1e3), f"∂ω̇/∂T_g = −1/J_t = −{b_torque * 1e3:.3g} per kN·m"),
        ("high-wind β → ω", g["high-wind"]["pitch"]["alpha"],
         high["beta_mean_deg"], "deg", high["omega_rate_rms"], "rad/s²",
         ("rad", 1 / math.degrees(1.0)),
         f"∂ω̇/∂β = {b_pitch:.3g} per deg at 16 m/s".replace("-", "−")),
        ("high-wind T_g → P_e", g["high-wind"]["torque"]["alpha"],
         high["tg_cmd_mean_knm"], "kN·m", high["pe_rate_rms_kw"], "kW/s",
         ("N·m and W", 1.0),
         f"P_e = T_g ω: relative degree 0, ∂P_e/∂T_g = ω = "
         f"{turbine.omega_rated:g} kW per kN·m, no ẏ = αu relation"),
    ]
    rows = [("loop", "α (paper)", "mean u", "α·u", "RMS of dy/dt",
             "ratio α·u / RMS dy/dt", "other unit of u: ratio",
             "the plant")]
    verdicts = []

    def ok(r):
        return 0.1 <= r <= 10

    for name, alpha, u, u_unit, ydot, y_unit, (alt, scale), plant in loops:
        au = abs(alpha * u)
        ratio = au / ydot
        alt_ratio = ratio * scale
        rows.append((name, f"{alpha:g} {y_unit} per {u_unit}",
                     f"{abs(u):.4g} {u_unit}", f"{au:.3g} {y_unit}",
                     f"{ydot:.3g} {y_unit}", f"{ratio:.3g}",
                     f"{alt}: {alt_ratio:.3g}", plant))
        first = (f"* {name}: " + ("holds" if ok(ratio) else "does not hold")
                 + f" in windctl's reading (α·u is {ratio:.3g}× the RMS of "
                 f"dy/dt with u in {u_unit}")
        if scale == 1.0:
            first += "; no other unit changes the ratio)."
        else:
            first += (f"; with u in {alt} it would be {alt_ratio:.3g}×, "
                      + ("also within" if ok(alt_ratio) else "outside")
                      + " a factor of 10).")
        if not ok(ratio):
            first += (" Here the reading of the gains rests on the runs "
                      "(they are stable and land near the paper's rows), "
                      "not on the size argument.")
        verdicts.append(first)
    return ["## The α size argument, loop by loop", "",
            "The paper chooses α \"such that the three terms in Equation (1) "
            "have the same magnitude\" (ẏ, F and αu); \"holds\" below means "
            "α·u within a factor of 10 of the RMS of ẏ. windctl reads the "
            "gains in kN·m and degrees because of the low-wind loop. "
            "Measured on the main iP runs over the metric window (mean "
            "command, RMS of the sampled rate Δy/Δt):", "", *_table(rows, True), "",
            *verdicts, ""]


# --- conventions, Z–N -----------------------------------------------------

def _notes(results, turbine):
    _, _, window = _settings(results)
    lit_low = _extra(results, "ip-signs-literal", "low-wind", "ip")
    lit_high = _extra(results, "ip-signs-literal", "high-wind", "ip")
    base_low = results["low-wind"].get("ip")
    if lit_low is not None and base_low is not None:
        literal = (
            "Taken literally (extra row `ip-signs-literal`), the low-wind "
            "speed loop stays bounded but degrades: ω MAE "
            f"{lit_low['omega_mae']:.3f} rad/s (against "
            f"{base_low['omega_mae']:.3f}) and the torque command at a "
            f"limit {_pct(lit_low['tg_saturation'])} of the time (against "
            f"{_pct(base_low['tg_saturation'])}), mean P_t "
            f"{lit_low['pt_mean_kw']:.1f} kW")
        base_high = results["high-wind"].get("ip")
        if lit_high is not None and base_high is not None:
            a, b = lit_high["omega_mae"], base_high["omega_mae"]
            literal += ("; the high-wind loops are "
                        + ("nearly unchanged" if abs(a - b) <= 0.1 * b
                           else "changed")
                        + f" (ω MAE {a:.3f} rad/s against {b:.3f}, P_e MAE "
                        f"{lit_high['pe_mae_kw']:.1f} kW against "
                        f"{base_high['pe_mae_kw']:.1f})")
        literal += "."
    else:
        literal = ("Taken literally, the signs give another controller "
                   "(extra row `ip-signs-literal`).")
    return f"""\
## Conventions and why

* **Units.** Blocks are SI (N·m, W, rad/s, m/s), pitch in degrees. The
  paper's controller gains are read in kN·m and degrees (α = 5e−4 with
  T_g in kN·m gives α·u of the size of dω/dt in low wind; see the α
  section for each loop) and converted explicitly in `windctl.studies.scenarios`
  (`PAPER_GAINS`, `paper_ip_params`, `paper_pi_params`).
* **Signs.** windctl's iP and PI use e = y − y*. The iP is stable for
  K_P > 0 with α signed like the plant gain. The paper prints
  (K_P, α) = (−0.45, 5e−4) and (−4, 1) for the speed loops (negative plant
  gain) and (3, 1000) for the power loop (positive plant gain): windctl
  reads α as a magnitude and gives K_P the plant's sign. {literal}
  windctl uses K_P = σK_P′ and α = σα′, where σ is the sign of the plant
  gain: (0.45, −5e−7 per N·m), (4, −1 per deg) and (3, 1000).
* **τ = 20.** Read as seconds (default). The reading τ = 20 samples is
  an extra row.
* **Estimator of F.** The algebraic integral (first approach), in the
  discrete form that is exact for the sampled ultra-local model. It is fed
  the applied (saturated) control. The window mean of dy/dt − αu (the
  meaningful form of the second approach) is an extra row. The paper's
  literal second-approach formula is degenerate (notes).
* **Sample period.** dt = 0.05 s: 34 samples per period of the fastest wind
  harmonic, and K_P·dt = 0.2 for the fastest loop. The turbine is
  integrated by RK4 over each held sample. dt = 0.1 s is an extra row.
* **References.** Low wind: ω* = λ_opt·V/R, unfiltered, as the paper; a
  low-pass filter on ω* is an extra row for both the iP and the PI. The
  iP uses dω*/dt (backward difference). High wind: ω* = ω_rated = 4.6 rad/s
  (fits the paper's text: β ≈ 21°/29°, T_g ≈ 130 kN·m) and P_e* = 600 kW.
  The error metrics always use the unfiltered reference.
* **Low-wind pitch.** Held at 0° (the optimum of Cp at λ_opt is at β = 0);
  the paper's "β varies between 0 and 2 degrees" read as β = argmax
  Cp(λ, β) on [0°, 2°] at the measured λ is the extra row `pitch-optimal`.
* **Fault wind.** The harmonic wind with V_moy = 16 m/s; the constant
  16 m/s of the paper's words is the extra row `fault-wind-constant`.
* **Initial state.** Low wind: the optimal-λ operating point at 7 m/s.
  High wind and faults: ω = 4.6 rad/s, T_g = 130.4 kN·m and β = 30°, as the
  paper's high-wind figure. Controllers start bumplessly.
* **Power feedback.** The high-wind torque controller gets the sampled
  power T_g(k−1)·ω(k). P_e = T_g·ω has no delay, so feeding back
  T_g(k)·ω(k) would be an algebraic loop.
* **PI gains.** Low wind (500, 10) read in kN·m: 5e5 N·m/(rad/s) and
  1e4 N·m/rad, stable. High-wind pitch (−0.006, 0.52) in deg/(rad/s) and
  deg/rad: the tiny K_P has the wrong sign, but the integral dominates and
  the loop is stable. Torque (−3e−4, −2.6e−4) in kN·m/kW = N·m/W. Every
  paper PI has a stable reading, so none is replaced. The PI has
  anti-windup by clamping.
* **Metrics.** MAE = mean|e|, std = standard deviation of the signed e
  (the std/MAE ratio of the paper's rows fits this reading), over
  {_span(window)}. Low-wind "P_t MAE" is the mean P_t. "T_g cmd at a
  limit" is the fraction of time the controller's torque command is at 0
  or at the {turbine.torque_max / 1e3:g} kN·m limit.
"""


def _default_lag_margins():
    """Gain margin of the default-lags Z–N gains on the simulated loop."""
    out = []
    for scen in ("low-wind", "high-wind"):
        for r in zn_tuning(scen, ScenarioOptions(zn_lags="default")).values():
            lags = zn_loop_lags(r.loop, ScenarioOptions())
            L = (lags.open_loop(-r.sign * r.plant) * r.gains.scaled(
                r.sign).sampled_transfer_function(lags.sample_period))
            out.append((r.loop, loop_margins(L)[0]))
    return out


def _ratio_range(pairs):
    vals = [abs(z / p) for p, z in pairs if p]
    return min(vals), max(vals)


def _zn_section(results):
    """Paper PI gains vs windctl's Ziegler–Nichols gains (SI)."""
    rows = [("loop", "V (m/s)", "lags", "Ku", "Tu (s)", "paper Kp",
             "Z–N Kp", "paper Ki", "Z–N Ki", "Kp ratio Z–N/paper",
             "Ki ratio Z–N/paper", "GM", "PM (deg)", "units")]
    pairs, tus = [], {}
    opts = ScenarioOptions()
    for scen in ("low-wind", "high-wind"):
        paper = paper_pi_params(scen)
        zn = zn_pi_params(scen)
        for name, r in zn_tuning(scen).items():
            pk, pi_ = paper[name].Kp, paper[name].Ki
            zk, zi = zn[name].Kp, zn[name].Ki
            pairs += [(pk, zk), (pi_, zi)]
            tus[r.loop] = r.Tu / opts.dt
            rows.append((r.loop, f"{ZN_TUNING_WINDS[r.loop]:g}",
                         r.lags.describe(), f"{r.Ku:.4g}", f"{r.Tu:.4g}",
                         f"{pk:.4g}", f"{zk:.4g}", f"{pi_:.4g}",
                         f"{zi:.4g}", f"{abs(zk / pk):.3g}",
                         f"{abs(zi / pi_):.3g}",
                         f"{r.gain_margin:.2f}", f"{r.phase_margin:.1f}",
                         r.units["Kp"]))
    lo, hi = _ratio_range(pairs)
    signs = [name for (p, z), name in zip(
        pairs, [f"{loop} {k}" for loop in ("torque-speed", "pitch-speed",
                                          "torque-power")
                for k in ("Kp", "Ki")]) if p * z < 0]
    out = ["## Ziegler–Nichols PI gains (controller `pi-zn`)", "",
           "Ultimate-gain method (PI: Kp = 0.45 Ku, Ti = Tu/1.2) on the "
           "turbine linearised at the wind speed shown (`windctl tune`), "
           "analysed as the sampled loop it is: plant discretised with a "
           "zero-order hold, delays as whole samples, windctl's discrete "
           "PI; Ku puts a closed-loop pole on the unit circle, and the "
           "margins are those of the same discrete loop. "
           f"The lags (`zn_lags = \"{opts.zn_lags}\"`) are those of the "
           "simulated loop: the sample-and-hold of dt, plus, in the "
           "torque-power loop, the one-sample delay of the sampled power "
           "measurement. Gains are in windctl's PI units (e = y − y*, SI, "
           "pitch in deg). Computed when this report was written.", "",
           f"* The Z–N gains are {lo:.3g}× to {hi:.3g}× the paper's PI "
           "gains in magnitude (the ratio columns)"
           + (f"; {', '.join(signs)} of the paper has the opposite sign"
              if signs else "")
           + ". Either the paper's PIs were not tuned by Z–N on this "
           "model, or they were tuned with lags it does not state.",
           "* Tu is " + ", ".join(f"{n:.3g} sample periods ({loop})"
                                  for loop, n in tus.items())
           + ": with only the sample-and-hold the ultimate gain sits near "
           "the Nyquist frequency (Tu = 2 dt), so these gains are as "
           "aggressive as the sampling allows. They also move the pitch "
           "and the torque far more than the paper's controllers (the "
           "travel columns), and they assume an ideal actuator."]
    short = [loop for loop, n in tus.items() if n < 1.9]
    if short:
        out.append(
            "* " + ", ".join(short) + ": Tu is shorter than two sample "
            "periods, a phase crossover above the Nyquist frequency π/dt, "
            "which a sampled loop does not have: the continuous analysis "
            "of this sampled loop is off there, and so are its Z–N gains.")
    out += _schedule_note()
    zn_def = _extra(results, "zn-default-lags", "high-wind", "pi-zn")
    base = results["high-wind"].get("pi-zn")
    if zn_def is not None and base is not None:
        out.append(
            "* Tuned with windctl's default lags (realistic actuators that "
            "the simulation does not model; extra row `zn-default-lags`), "
            f"the high-wind `pi-zn` gives P_e MAE {zn_def['pe_mae_kw']:.1f}"
            f" kW (against {base['pe_mae_kw']:.3g}) with the torque "
            f"command at a limit {_pct(zn_def['tg_saturation'])} of the "
            "time.")
    out.append(
        "* On the simulated sampled loop, the Z–N gains tuned with the "
        "default lags have gain margins "
        + ", ".join(f"{g:.2f} ({loop})" for loop, g in
                    _default_lag_margins()) + ".")
    out += ["", *_table(rows, True), ""]
    return out


def _schedule_note():
    """Ku of the pitch loop at several winds: the case for scheduling."""
    opts, winds = ScenarioOptions(), (16.0, 18.0, 20.0)
    lags = zn_loop_lags("pitch-speed", opts)
    kus = [tune_loop("pitch-speed", v, "zn-ultimate", "PI", lags=lags,
                     turbine=opts.turbine, warn=False).Ku for v in winds]
    text = ", ".join(f"{k:.4g} at {v:g} m/s" for k, v in zip(kus, winds))
    return [f"* The gains are fixed at one operating point, but the plant "
            f"gain is not: Ku of the pitch loop is {text} (deg/(rad/s)). "
            "This is the case for gain scheduling "
            "(`windctl.model.linear.linear_schedule`)."]


def report_text(results, fig_dir=None):
    """The Markdown reproduction report as a string (deterministic: the
    same results give the same text)."""
    turbine = TurbineParams()
    low, high = (PAPER_TABLE_NUMBERS[s]["metrics"] for s in ("low-wind",
                                                             "high-wind"))
    parts = ["# windctl reproduction of Lafont et al. (arXiv:2011.06415)",
             "", "Written by `windctl reproduce`; every number below comes "
             "from that run (or, for the Z–N gains, from the tuning when "
             "the report was written).", ""]
    parts += [f"## Tables {low} and {high}: paper vs windctl", "",
              format_tables(results, markdown=True)]
    verdict = []
    for scen in ("low-wind", "high-wind"):
        for metric in PAPER_TABLES[scen]:
            ip = results[scen].get("ip", {}).get(metric)
            pi = results[scen].get("pi", {}).get(metric)
            verdict.append(_winner(metric, ip, pi))
    n_ip = verdict.count("iP")
    parts += [
        f"**The paper's claim, checked.** The paper says the iP beats the PI "
        f"on every row. With the paper's gains, windctl finds the iP better "
        f"on {n_ip} of {len(verdict)} rows of Tables {low} and {high} "
        "(column *better (windctl iP vs PI)*). The differences between the two controllers "
        "are often smaller than the differences between the readings of "
        "the open choices below.", ""]
    real = results.get(REALISABLE, {})
    if all(real.get(s, {}).keys() >= {"ip", "pi"}
           for s in ("low-wind", "high-wind")):
        r_verdict = [_winner(metric, real[scen]["ip"].get(metric),
                             real[scen]["pi"].get(metric))
                     for scen in ("low-wind", "high-wind")
                     for metric in PAPER_TABLES[scen]]
        flagged = sorted({f"{scen} `{ctrl}`"
                          for scen in ("low-wind", "high-wind")
                          for ctrl in ("ip", "pi")
                          if results[scen].get(ctrl, {}).get(
                              "actuators_realisable") == 0.0
                          or real[scen][ctrl].get(
                              "actuators_realisable") == 0.0})
        parts += [
            f"With realisable actuators the iP is better on "
            f"{r_verdict.count('iP')} of {len(r_verdict)} rows. Runs whose "
            f"actuator demands are not realisable ({UNREALISABLE_MARK}): "
            + (", ".join(flagged) if flagged else "none")
            + " (see *Realisable actuators* below).", ""]
    over = [f"{scen} `{ctrl}` ({m['overspeed_events']:.0f} event(s), "
            f"peak {m['omega_max_ratio']:.3f} ω_rated)"
            for scen in ("low-wind", "high-wind")
            for ctrl, m in results[scen].items()
            if m.get("overspeed_events", 0) > 0]
    parts += [f"**Overspeed ({OVERSPEED_MARK}).** Runs whose rotor crosses "
              f"the overspeed safety limit ({turbine.overspeed_factor:g} "
              f"ω_rated = {turbine.omega_overspeed:.3g} rad/s), where a "
              "turbine's protection would trip: "
              + (", ".join(over) if over else "none")
              + ". Their rows in the tables are marked; a 'better' verdict "
              "on such a run is not a verdict a turbine could act on.", ""]
    parts += _torque_loop_note(results, turbine)
    if all(results[s] for s in _FAULTS):
        parts += _fault_section(results, turbine)
    # all metrics of the main runs
    allm = ("omega_mae", "omega_std", "omega_rms", "pt_mean_kw",
            "pe_mae_kw", "pe_std_kw", "tg_cmd_range", "tg_range",
            "tg_saturation", "beta_saturation", "tg_travel_knm",
            "beta_travel_deg")
    entries = [("main", s, c, m) for s in SCENARIOS
               for c, m in results[s].items()]
    parts += _actuator_section(results)
    parts += ["## Every metric of the main runs", "",
              "Saturation is the fraction of time at a limit; travel is "
              "Σ|Δu| (kN·m, deg); ranges are min–max over the metric "
              "window.", ""]
    parts += _table(_metric_rows(entries, allm), True) + [""]
    # extras
    if results.get("extra-rows"):
        parts += ["## Effect of each open choice (extra rows)", ""]
        for label, desc, _, _ in EXTRA_ROWS:
            rows = [e for e in results["extra-rows"] if e["label"] == label]
            if not rows:
                continue
            parts += [f"**{label}**: {desc}.", ""]
            ent = []
            for e in rows:
                base = results[e["scenario"]].get(e["controller"])
                if base is not None:
                    ent.append(("default", e["scenario"], e["controller"],
                                base))
                ent.append((label, e["scenario"], e["controller"],
                            e["metrics"]))
            mets = ("omega_mae", "omega_std", "pt_mean_kw", "pe_mae_kw",
                    "pe_std_kw", "tg_cmd_range", "tg_saturation",
                    "beta_mean_deg")
            parts += _table(_metric_rows(ent, mets), True) + [""]
    parts += _alpha_section(results, turbine)
    parts += [_notes(results, turbine), "## The paper's gains as printed", "",
              "iP: Tables IV (low wind) and VII (high wind); PI: Tables V "
              "and VIII.", "",
              "```", json.dumps(PAPER_GAINS, indent=1), "```", ""]
    if "pi-zn" in results.get("low-wind", {}):
        parts += _zn_section(results)
    parts += ["## Beyond the paper's two runs", "",
              "* Over turbulent seeds: `docs/turbulent-comparison.md` "
              "(`windctl compare --paper`) repeats the low- and high-wind "
              "comparisons over 20 IEC turbulent seeds, with confidence "
              "intervals, paired differences, failure rates with exact "
              "intervals, failed runs counted by the energy they produced, "
              "a 1 % practical-significance threshold and the open choices "
              "measured the same way.",
              "* Across the whole envelope, on the paper's turbine and on "
              "NREL 5MW, beside an industry (ROSCO-like) baseline: "
              "`docs/envelope.md` (`windctl envelope`).", ""]
    if fig_dir:
        parts += [f"Figures: `{fig_dir}/<scenario>_<controller>.png`, one "
                  "per scenario and controller (like the paper's "
                  "Figs. 5–12); not kept in git.", ""]
    return "\n".join(parts)


def write_report(results, path, fig_dir=None):
    """Write the Markdown reproduction report (:func:`report_text`)."""
    text = report_text(results, fig_dir)
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)
