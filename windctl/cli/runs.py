"""``windctl run`` and ``reproduce``: one scenario, and every run of the
paper.

:func:`add_parsers` adds the two commands to the ``windctl`` parser.
"""

import json
import os
import sys
import time

from ..config import ACTUATOR_READINGS, default
from ..model.turbine import load_turbine
from ..report.envelope import plot_envelope
from ..report.plots import FIGURE_FORMATS, plot_result, save_figure
from ..report.reproduction import (reproduce, format_tables, write_report,
                                   REALISABLE_ENGINE)
from ..sim.result import METRIC_UNITS
from ..studies.envelope import (run_envelope, ENVELOPE_SCENARIOS,
                                ENVELOPE_CONTROLLERS)
from ..studies.scenarios import run_scenario
from ..wind.files import wind_file_series
from .options import (add_baseline_tuning, add_dt, add_duration,
                      add_engine, add_seed, add_turbine, add_structure,
                      structured_turbine,
                      add_turbulence_class, add_workers, baseline_params,
                      check_output_dir, check_output_file, new_parser,
                      positive_float)

__all__ = ["add_parsers", "cmd_run", "cmd_reproduce"]


def _run_envelope_scenario(args, out):
    """``windctl run`` of an envelope scenario or of a wind file
    (``--wind``): the full-envelope loop."""
    if args.plot is not None:
        check_output_file(args.plot, "--plot", (".png", ".pdf"))
    ctrl = "baseline" if args.controller is None else args.controller
    if ctrl not in ENVELOPE_CONTROLLERS:
        raise ValueError(f"--controller {ctrl!r}: the full-envelope loop "
                         f"runs " + ", ".join(ENVELOPE_CONTROLLERS))
    params = baseline_params(args, ctrl)
    options = {} if params is None else {"params": params}
    dt = args.dt or 0.05
    label = args.turbine or "paper-600kw"
    turbine = structured_turbine(label, args.structure, args.pitch_actuator)
    if args.structure != "rigid":
        label += f" ({args.structure} structure)"
    if args.pitch_actuator is not None:
        label += f" ({args.pitch_actuator} pitch actuator)"
    if args.wind is not None:
        T, v = wind_file_series(args.wind, dt, args.duration)
        scenario = os.path.basename(args.wind)
        res = run_envelope(scenario, ctrl, turbine, engine=args.engine,
                           dt=dt, duration=float(T[-1]), wind=v, **options)
    else:
        scenario = args.scenario
        res = run_envelope(scenario, ctrl, turbine, engine=args.engine,
                           dt=dt, duration=args.duration, **options)
    m = res.metrics
    out.write(f"{scenario} with {ctrl} on {label}"
              f" (dt = {res.T[1] - res.T[0]:g} s, whole run)\n")
    for key, value in m.items():
        unit = METRIC_UNITS.get(key, "")
        if key == "window":
            continue
        if key == "time_region":
            value = " / ".join(f"{value[r]:.1f}" for r in value)
            key, unit = "time in regions 1.5 / 2 / 2.5 / 3", "s"
        elif isinstance(value, float):
            value = f"{value:.6g}"
        out.write(f"  {key}: {value} {unit}".rstrip() + "\n")
    if args.csv:
        res.to_csv(args.csv)
        out.write(f"time series written to {args.csv}\n")
    if args.plot:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig = plot_envelope({ctrl: res}, f"{res.scenario} with {ctrl}")
        fig.savefig(args.plot, dpi=100)
        plt.close(fig)
        out.write(f"figure written to {args.plot}\n")


def cmd_run(args, out):
    """``windctl run``: one scenario, its metrics on `out`, its time
    series (``--csv``) and figure (``--plot``); the baseline's tuning
    from ``--zeta``, ``--omega-n``, ``--torque-law``, ``--torque-zeta``,
    ``--torque-omega-n`` (:func:`~windctl.cli.options.baseline_params`)."""
    if args.csv is not None:
        check_output_file(args.csv, "--csv", (".csv",))
    if args.wind is not None and args.scenario is not None:
        raise ValueError(f"give a scenario ({args.scenario!r}) or --wind "
                         f"FILE, not both")
    if args.wind is None and args.scenario is None:
        raise ValueError("give a scenario or --wind FILE (a CSV with "
                         "columns time, v, or a TurbSim .hh file)")
    if args.wind is not None or args.scenario in ENVELOPE_SCENARIOS:
        return _run_envelope_scenario(args, out)
    if args.plot is not None:
        check_output_file(args.plot, "--plot", FIGURE_FORMATS)
    baseline_params(args, args.controller or "ip")   # refused here
    options = {name: value for name, value in (
        ("dt", args.dt), ("duration", args.duration),
        ("fault_time", args.fault_time)) if value is not None}
    if args.turbine is not None or args.structure != "rigid" \
            or args.pitch_actuator is not None:
        options["turbine"] = load_turbine(structured_turbine(
            args.turbine or "paper-600kw", args.structure,
            args.pitch_actuator))
    if args.controller is None:
        args.controller = "ip"
    options.update((k, v) for k, v in (("wind_mean", args.wind_mean),
                                       ("seed", args.seed),
                                       ("turbulence_class",
                                        args.turbulence_class),
                                       ("actuators", args.actuators))
                   if v is not None)
    res = run_scenario(args.scenario, args.controller,
                       engine=args.engine, **options)
    m = res.metrics
    out.write(f"{args.scenario} with {args.controller} "
              f"(dt = {res.options.dt:g} s, metrics over "
              f"t in [{m['window'][0]:g}, {m['window'][1]:g}] s)\n")
    _write_metrics(m, out)
    for part in ("before", "after"):
        if part in m:
            out.write(f"{part} the fault:\n")
            _write_metrics(m[part], out, indent="  ")
    if args.csv:
        res.to_csv(args.csv)
        out.write(f"time series written to {args.csv}\n")
    if args.plot:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig = plot_result(res)
        save_figure(fig, args.plot)
        plt.close(fig)
        out.write(f"figure written to {args.plot}\n")


def _write_metrics(m, out, indent=""):
    for key, unit in METRIC_UNITS.items():
        if key in m:
            out.write(f"{indent}  {key:26s} {m[key]:12.4f}  {unit}\n")


def _reproduce_paths(args):
    """(out folder, report, JSON) of ``reproduce``, checked before the run:
    everything goes under ``--out`` unless ``--report``/``--json`` say
    otherwise."""
    check_output_dir(args.out, "--out")
    report = os.path.join(args.out, "reproduction.md") \
        if args.report is None else args.report
    check_output_file(report, "--report", (".md",), make_folder=True)
    data = os.path.join(args.out, "results.json") \
        if args.json is None else args.json
    out_dir = os.path.abspath(args.out)     # a folder inside --out will exist
    inside = os.path.commonpath([out_dir, os.path.abspath(data)]) == out_dir
    check_output_file(data, "--json", (".json",), make_folder=inside)
    return args.out, report, data


def _progress_line(run, seconds, n_done, n_total):
    print(f"windctl reproduce: [{n_done}/{n_total}] {run.title} "
          f"{seconds:.1f} s", file=sys.stderr, flush=True)


def cmd_reproduce(args, out):
    """``windctl reproduce``: every run of the paper, the tables on `out`,
    the figures, report and JSON under ``--out``."""
    out_dir, report, data = _reproduce_paths(args)
    # at once: the first run takes a while on python-control
    tail = "" if args.no_realisable else \
        f" (the realisable reading on {REALISABLE_ENGINE})"
    print(f"windctl reproduce: starting on {args.jobs} worker process(es), "
          f"engine {args.engine or default('run.engine')}{tail}; one line "
          "per finished run", file=sys.stderr, flush=True)
    t0 = time.perf_counter()
    results = reproduce(out_dir, extras=not args.no_extras, jobs=args.jobs,
                        duration=args.duration, progress=_progress_line,
                        engine=args.engine,
                        realisable=not args.no_realisable)
    elapsed = time.perf_counter() - t0
    out.write(format_tables(results) + "\n")
    fig_dir = os.path.join(out_dir, "figures")
    write_report(results, report, fig_dir)
    os.makedirs(os.path.dirname(os.path.abspath(data)), exist_ok=True)
    with open(data, "w", encoding="utf-8") as f:
        json.dump(results, f, indent=2)
    out.write(f"figures written to {fig_dir}/, report to {report}, "
              f"metrics to {data} ({elapsed:.0f} s)\n")


def add_parsers(subparsers):
    """Add ``run`` and ``reproduce`` to the ``windctl`` sub-parsers."""
    p = new_parser(
        subparsers, "run",
        help="run one scenario: metrics, CSV time series, figure",
        description="Run one of the paper's scenarios (600 s) and print "
                    "its metrics over t in [60, 600] s (or over the run's "
                    "window, for a shorter --duration).")
    p.add_argument("scenario", nargs="?", default=None,
                   help="low-wind, high-wind, fault-efficiency, "
                        "fault-bias, turbulent or eog; or the "
                        "whole envelope: "
                        "envelope-ramp, rated-crossing, "
                        "gust-step (none with --wind)")
    p.add_argument("--wind", default=None, metavar="FILE",
                   help="run the whole-envelope loop on this wind instead "
                        "of a scenario, from the steady state of its first "
                        "sample: a CSV with columns time, v (as windctl "
                        "wind writes it) or a TurbSim .hh file")
    p.add_argument("--controller", default=None,
                   help="ip (default), pi (the paper's gains) or pi-zn "
                        "(Ziegler-Nichols gains); envelope scenarios and "
                        "--wind: baseline (default), ip, pi or rosco "
                        "(ROSCO's compiled controller: pip install "
                        "--no-deps rosco)")
    add_turbine(p, default_text="paper-600kw")
    add_structure(p, note="(its signals in --csv; whole-envelope runs: its "
                          "load DELs in the metrics)")
    add_engine(p, "run.engine")
    add_dt(p)
    add_duration(p, "length of the run, s (default 600)")
    p.add_argument("--fault-time", type=positive_float, default=None,
                   help="time of the fault in the fault scenarios, s "
                        "(default 300; inside the metric window)")
    p.add_argument("--csv", metavar="FILE.csv",
                   help="write the time series (time, v, omega, omega_ref, "
                        "Pe, Pt, Tg, beta, Tg_cmd, and with --structure "
                        "omega_g, T_lss, x_top, xd_top, xdd_top, thrust, "
                        "M_tower_base, with --pitch-actuator second-order "
                        "beta_cmd, beta_rate; SI units, named in the "
                        "header)")
    p.add_argument("--plot", metavar="FILE.png",
                   help="write a paper-style figure (.png or .pdf)")
    p.add_argument("--wind-mean", type=positive_float, default=None,
                   help="turbulent, eog: mean wind, m/s (default 8)")
    p.add_argument("--actuators", choices=ACTUATOR_READINGS, default=None,
                   help="the paper's scenarios and load cases: paper (no "
                        "rate limits, the paper's literal controllers) or "
                        "realisable (the controllers rate limited at the "
                        "turbine's pitch_rate_max, torque_rate_max); "
                        "default paper for the paper's scenarios, "
                        "realisable for turbulent and eog")
    add_seed(p, "turbulent: wind seed (default 0)")
    add_turbulence_class(p, "turbulent, eog: IEC turbulence class A+, A, B "
                            "(default), C")
    add_baseline_tuning(p)
    p.set_defaults(func=cmd_run)

    p = new_parser(
        subparsers, "reproduce",
        help="reproduce the paper: tables, figures, report",
        description="Run every scenario with every controller and the "
                    "extra rows of the open choices; print the paper's "
                    "Tables VI and IX beside windctl's values; write one "
                    "figure per run, the Markdown report and every metric "
                    "as JSON, all under --out (nothing else is written "
                    "unless asked). One line per finished run goes to "
                    "stderr.")
    p.add_argument("--out", default="windctl-out", metavar="DIR",
                   help="folder for the figures, report and JSON (default "
                        "windctl-out)")
    p.add_argument("--report", default=None, metavar="FILE.md",
                   help="Markdown report (default DIR/reproduction.md; "
                        "--report docs/reproduction.md regenerates the "
                        "committed one)")
    p.add_argument("--json", default=None, metavar="FILE.json",
                   help="every metric as JSON (default DIR/results.json)")
    add_workers(p, default=2, default_text="2", scheduler=False)
    p.add_argument("--no-extras", action="store_true",
                   help="skip the extra rows of the open choices")
    p.add_argument("--no-realisable", action="store_true",
                   help="skip the realisable actuator reading (the runs "
                        "with the turbine's pitch and torque rate limits, "
                        "beside the paper's literal reading in Tables VI "
                        "and IX)")
    add_duration(p, "shorter runs for a quick look, s (default: the "
                    "paper's 600 s; the tables need 600 s)")
    add_engine(p, "run.engine")
    p.set_defaults(func=cmd_reproduce)
