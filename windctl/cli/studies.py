"""``windctl sweep``, ``compare`` and ``envelope``: studies of many runs
(the fast engine by default, ``windctl.config`` ``study.engine``).

:func:`add_parsers` adds the three commands to the ``windctl`` parser.
"""

import json
import os

from ..control.ip import ip_design
from ..design.envelope import ip_envelope_control
from ..model.turbine import load_turbine
from ..report.comparison import save_comparison_figures
from ..sim.result import METRIC_UNITS
from ..report.envelope import (VARIANTS, envelope_comparison,
                               envelope_markdown, plot_envelope,
                               safety_flags)
from ..report.loads import write_loads_report
from ..analysis.loads import STRUCTURAL_LOADS
from ..analysis.stats import PRACTICAL_THRESHOLD
from ..studies.compare import (compare, paper_comparison, write_paper_report,
                               FAILED_RUNS, DEFAULT_METRICS)
from ..studies.scenarios import SCENARIOS
from ..studies.sweep import (MAX_MAGNITUDE, MAX_RUNS, parse_vary,
                             resolve_run, sweep)
from .options import (add_structure, structured_turbine,
                      add_dt, add_duration, add_engine, add_turbine,
                      add_turbulence_class, add_workers, check_output_dir,
                      check_output_file, new_parser, nonnegative_float,
                      positive_int)

__all__ = ["add_parsers", "cmd_sweep", "cmd_compare", "cmd_envelope",
           "ENVELOPE_TURBINES", "loads_command"]

#: The turbines of ``windctl envelope`` without ``--turbine``.
ENVELOPE_TURBINES = ("paper-600kw", "nrel-5mw")


def cmd_sweep(args, out):
    """``windctl sweep``: a scenario over a grid of parameters, one CSV
    row per run."""
    check_output_file(args.out, "--out", (".csv",))
    if args.structure != "rigid" or args.pitch_actuator is not None:
        flag = f"--structure {args.structure}" if args.structure != "rigid" \
            else f"--pitch-actuator {args.pitch_actuator}"
        raise ValueError(f"{flag}: the sweep's "
                         "scenarios run the paper's turbine, which has no "
                         "structural data (no Ct table, no generator "
                         "inertia)")
    axes = {}
    for spec in args.vary:
        path, values = parse_vary(spec)
        if path in axes:
            raise ValueError(f"--vary {path} is given twice")
        axes[path] = values
    _check_sweep_values(args, axes)
    overrides = {}
    if args.duration is not None:
        overrides["duration"] = args.duration
        if args.scenario in SCENARIOS[2:] and "fault_time" not in axes:
            # as reproduce --duration: the fault at half the run, the
            # metrics over its last 90 %
            overrides.update(fault_time=args.duration / 2, metric_window=(
                0.1 * args.duration, args.duration))
    n = 1
    for values in axes.values():
        n *= len(values)
    kw = dict(controller=args.controller, engine=args.engine, progress=True,
              units_in_names=True, **overrides)
    if args.scheduler:
        try:
            from distributed import Client
        except ImportError:
            raise ValueError('--scheduler needs Dask: pip install '
                             '"windctl[dask]"') from None
        with Client(args.scheduler) as client:
            where = f"Dask scheduler {args.scheduler}"
            df = sweep(args.scenario, axes, executor=client.get_executor(),
                       jobs=sum(client.nthreads().values()), **kw)
    else:
        where = f"{args.jobs or os.cpu_count()} worker process(es)"
        df = sweep(args.scenario, axes, jobs=args.jobs, **kw)
    df.to_csv(args.out, index=False)
    failed = df.attrs["failed"]
    out.write(f"{args.scenario} with {args.controller}: {n} runs on "
              f"{where} in {df.attrs['elapsed_s']:.1f} s, {failed} failed; "
              f"written to {args.out}\n")
    if failed:
        first = df["error"].dropna().iloc[0]
        out.write(f"first error: {first}\n")


def _check_sweep_values(args, axes):
    """Every value of every ``--vary`` axis, set alone on the preset, must
    be one its field takes: refused here, before any run, not recorded as
    a failed run."""
    n = 1
    for values in axes.values():
        n *= len(values)
    if n > MAX_RUNS:
        raise ValueError(f"--vary gives {n} runs, above MAX_RUNS = "
                         f"{MAX_RUNS}: split the sweep (fewer values per "
                         "axis)")
    for path, values in axes.items():
        for value in values:
            where = f"--vary {path}={value}"
            if isinstance(value, str) and value.strip().lower() in (
                    "nan", "inf", "+inf", "-inf", "infinity"):
                raise ValueError(f"{where}: a value must be finite")
            if isinstance(value, (int, float)) and abs(value) > MAX_MAGNITUDE:
                raise ValueError(f"{where}: beyond MAX_MAGNITUDE = "
                                 f"{MAX_MAGNITUDE:g} in size, no design "
                                 "point")
            if path in ("scenario", "controller"):
                continue
            try:
                resolve_run(args.scenario, args.controller, {path: value})
            except (ValueError, TypeError) as err:
                raise ValueError(f"{where}: {err}") from None


def cmd_compare(args, out):
    """``windctl compare``: controllers over turbulent seeds, the summary
    on `out`, the runs as CSV, figures and (``--paper``) the report."""
    if args.paper and (args.structure != "rigid"
                       or args.pitch_actuator is not None):
        raise ValueError("--paper runs the paper's rigid turbine; "
                         "--structure and --pitch-actuator need another "
                         "turbine (--turbine nrel-5mw)")
    if args.paper and not args.report:
        raise ValueError("--paper needs --report FILE.md (the Markdown "
                         "section it writes)")
    if args.report and not args.paper and args.structure == "rigid":
        raise ValueError("--report is written by --paper, or on a "
                         "structured turbine (--structure drivetrain, tower "
                         "or full: the verdicts on physical loads)")
    for option, path, ext in (("--out", args.out, (".csv",)),
                              ("--report", args.report, (".md",))):
        if path is not None:
            check_output_file(path, option, ext)
    if args.figures is not None:
        check_output_dir(args.figures, "--figures")
    seeds = args.seeds or (20 if args.paper else 6)
    kw = dict(duration=args.duration, engine=args.engine, progress=True,
              seeds=seeds, turbulence_class=args.turbulence_class,
              failed_runs=args.failed_runs,
              practical_threshold=args.practical_threshold)
    client = None
    if args.scheduler:
        try:
            from distributed import Client
        except ImportError:
            raise ValueError('--scheduler needs Dask: pip install '
                             '"windctl[dask]"') from None
        client = Client(args.scheduler)
        kw["executor"] = client.get_executor()
        kw["jobs"] = sum(client.nthreads().values())
        where = f"Dask scheduler {args.scheduler}"
    else:
        kw["jobs"] = args.jobs
        where = f"{args.jobs or os.cpu_count()} worker process(es)"
    try:
        rigid = None
        if args.paper:
            res = paper_comparison(**kw)
        elif args.report:
            # the loads report: the structured turbine's comparison and
            # the same on the rigid turbine, its reference
            metrics = DEFAULT_METRICS + ("omega_std",)
            res = compare(args.controllers, args.winds,
                          turbine=structured_turbine(args.turbine,
                                                     args.structure),
                          baseline=args.baseline,
                          metrics=metrics + tuple(STRUCTURAL_LOADS), **kw)
            rigid = compare(args.controllers, args.winds,
                            turbine=structured_turbine(args.turbine,
                                                       "rigid"),
                            baseline=args.baseline, metrics=metrics, **kw)
        else:
            res = compare(args.controllers, args.winds,
                          turbine=structured_turbine(args.turbine,
                                                     args.structure,
                                                     args.pitch_actuator),
                          baseline=args.baseline, **kw)
    except ImportError as err:      # an optional extra is missing
        raise ValueError(str(err)) from None
    finally:
        if client is not None:
            client.close()
    out.write(f"{len(res.table)} runs on {where}, "
              f"{int(res.table['error'].notna().sum())} failed\n")
    out.write(res.format_summary() + "\n")
    if args.out:
        res.to_csv(args.out)
        out.write(f"runs written to {args.out}\n")
    if args.figures:
        paths = save_comparison_figures(res, args.figures)
        out.write(f"{len(paths)} figures written to {args.figures}/\n")
    if args.report and args.paper:
        write_paper_report(res, args.report)
        out.write(f"report written to {args.report}\n")
    elif args.report:
        write_loads_report(res, rigid, args.report, loads_command(args, seeds))
        out.write(f"report written to {args.report} (the verdicts on "
                  "physical loads, beside the rigid turbine's "
                  f"{len(rigid.table)} runs)\n")


def loads_command(args, seeds):
    """The ``windctl compare`` command line of a loads report (its first
    line), from the parsed arguments."""
    extra = "" if args.baseline is None else f" --baseline {args.baseline}"
    if args.failed_runs != "energy":
        extra += f" --failed-runs {args.failed_runs}"
    if args.practical_threshold != PRACTICAL_THRESHOLD:
        extra += f" --practical-threshold {args.practical_threshold:g}"
    return (f"windctl compare --turbine {args.turbine} --structure "
            f"{args.structure} --controllers {args.controllers} --winds "
            f"{args.winds} --seeds {seeds} --duration {args.duration:g} "
            f"--class {args.turbulence_class}{extra} --report {args.report}")


def cmd_envelope(args, out):
    """``windctl envelope``: the envelope comparison as Markdown, its
    metrics as JSON, and (``--out``) figures drawn from the same runs."""
    if args.report != "-":
        check_output_file(args.report, "--report", (".md",), make_folder=True)
    if args.json is not None:
        check_output_file(args.json, "--json", (".json",))
    if args.out is not None:
        check_output_dir(args.out, "--out")
    turbines = args.turbine or ENVELOPE_TURBINES
    _check_envelope_dt(turbines, args.dt)
    for turbine in turbines:             # refused before any run
        structured_turbine(turbine, args.structure, args.pitch_actuator)
    rows, runs = envelope_comparison(
        turbines=turbines, dt=args.dt, return_runs=True,
        structure=None if args.structure == "rigid" else args.structure,
        pitch_actuator=args.pitch_actuator)
    if args.structure == "rigid":
        text = envelope_markdown(rows)
    else:
        # the same comparison on the rigid turbines, for the load verdicts
        rigid = envelope_comparison(turbines=turbines, dt=args.dt)
        text = envelope_markdown(rows, rigid=rigid,
                                 command=_envelope_command(args, turbines))
    if args.report == "-":
        out.write(text)
    else:
        folder = os.path.dirname(args.report)
        if folder:
            os.makedirs(folder, exist_ok=True)
        with open(args.report, "w", encoding="utf-8") as f:
            f.write(text)
        flagged = sum(bool(safety_flags(r)) for r in rows if "error" not in r)
        out.write(f"report written to {args.report} ({len(rows)} runs, "
                  f"{flagged} flagged: overspeed or unrealisable "
                  "actuators)\n")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as f:
            json.dump({"units": _envelope_units(rows), "runs": rows}, f,
                      indent=2)
        out.write(f"metrics written to {args.json}\n")
    if args.out:
        _envelope_figures(runs, args.out, out)


def _envelope_command(args, turbines):
    """The ``windctl envelope`` command line of a structured report."""
    words = ["windctl envelope"]
    words += [f"--turbine {t}" for t in turbines]
    words.append(f"--structure {args.structure}")
    if args.pitch_actuator is not None:
        words.append(f"--pitch-actuator {args.pitch_actuator}")
    if args.dt != 0.05:
        words.append(f"--dt {args.dt:g}")
    if args.report != "-":
        words.append(f"--report {args.report}")
    return " ".join(words)


def _envelope_units(rows):
    """name -> unit of every number of the envelope rows (``-`` for a
    dimensionless one, ``""`` for a label)."""
    units = {"turbine": "", "scenario": "", "controller": "", "error": "",
             "duration": "s", "omega_overspeed": "rad/s", "window": "s",
             "time_region": "s"}
    for r in rows:
        for k in r:
            if k not in units:
                units[k] = METRIC_UNITS.get(k, "-")
    return units


def _check_envelope_dt(turbines, dt):
    """Refuse a ``--dt`` the iP estimators cannot sample before the
    comparison's runs (each iP's window must span two samples)."""
    for turbine in turbines:
        for label, (controller, options) in VARIANTS.items():
            if controller != "ip":
                continue
            control = ip_envelope_control(load_turbine(turbine), **options)
            for params in (control.torque_ip, control.pitch_ip):
                try:
                    ip_design(params, dt)
                except ValueError as err:
                    # the API's advice names an IPParams field, no option
                    text = str(err).split(" (use estimator=")[0]
                    raise ValueError(
                        f"--dt {dt:g} s is too coarse for the {label!r} "
                        f"controller on {turbine}: {text}") from None


def _envelope_figures(runs, folder, out):
    """One figure per turbine and scenario of the report's own `runs`
    (``envelope_comparison(..., return_runs=True)``), into `folder`."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    os.makedirs(folder, exist_ok=True)
    for (name, scenario), drawn in runs.items():
        fig = plot_envelope(drawn, f"{name}, {scenario}")
        stem = os.path.basename(str(name)).replace(".toml", "")
        path = os.path.join(folder, f"{stem}-{scenario}.png")
        fig.savefig(path, dpi=100)
        plt.close(fig)
        out.write(f"figure written to {path}\n")


def add_parsers(subparsers):
    """Add ``envelope``, ``sweep`` and ``compare`` to the ``windctl``
    sub-parsers."""
    p = new_parser(
        subparsers, "envelope",
        help="baseline, iP and PI over the whole envelope",
        description="Run the envelope scenarios (envelope-ramp, "
                    "rated-crossing, gust-step) with the baseline, iP and "
                    "PI variants on each turbine (fast engine) and write "
                    "the comparison as Markdown.")
    add_turbine(p, repeat=True, default_text=" and ".join(ENVELOPE_TURBINES))
    add_structure(p, note="(a turbine with structural data, not the "
                          "paper's; the report then adds the shaft and "
                          "tower-base DELs and their verdicts against the "
                          "same runs on the rigid turbine)")
    add_dt(p, default=0.05)
    p.add_argument("--report", default=os.path.join("windctl-out",
                                                    "envelope.md"),
                   metavar="FILE.md",
                   help="Markdown report (default windctl-out/envelope.md; "
                        "--report docs/envelope.md regenerates the "
                        "committed one; - for "
                        "standard output)")
    p.add_argument("--json", metavar="FILE", help="write every metric as "
                                                  "JSON (an object: units, "
                                                  "name -> unit, and runs)")
    p.add_argument("--out", metavar="DIR", default=None,
                   help="also write one figure per turbine and scenario "
                        "(PNG) into DIR, drawn from the report's runs")
    p.set_defaults(func=cmd_envelope)

    p = new_parser(
        subparsers, "sweep",
        help="run a scenario over a grid of parameters, to CSV",
        description="Run a scenario over the cartesian grid of the --vary "
                    "parameters, on worker processes or a Dask cluster; "
                    "one CSV row per run with its parameters and every "
                    "metric (units in the header). A failed run is a row "
                    "with its error.")
    p.add_argument("scenario", help="low-wind, high-wind, fault-efficiency, "
                                    "or fault-bias")
    p.add_argument("--controller", default="ip",
                   help="ip (default), pi or pi-zn: the preset the "
                        "parameters change")
    p.add_argument("--vary", action="append", required=True,
                   metavar="PATH=VALUES",
                   help="a parameter and its values: START:STOP:STEP (STOP "
                        "included) or a comma list; PATH is a controller "
                        "field by loop (pitch.K_P, torque.alpha, "
                        "torque.window, pitch.Kp, ...; windctl's SI "
                        "convention), an option (dt, estimator, duration, "
                        "fault_time, ...) or turbine.FIELD; repeat for a grid")
    add_workers(p)
    add_duration(p, "length of each run, s (default 600; the fault then "
                    "comes at half the run, the metrics are over its last "
                    "90 %%)")
    add_engine(p, "study.engine")
    add_structure(p, note="(the paper's turbine: rigid only)")
    p.add_argument("--out", required=True, metavar="FILE.csv",
                   help="CSV file of the results")
    p.set_defaults(func=cmd_sweep)

    p = new_parser(
        subparsers, "compare",
        help="compare controllers over turbulent seeds (IEC DLC 1.2-like): "
             "table, CIs, paired differences, AEP",
        description="Run every controller on the same turbulent seeds at "
                    "each mean wind (the turbulent load case), print the "
                    "means with 95 % confidence intervals, the paired "
                    "differences against a baseline and the AEP; write the "
                    "runs as CSV and figures of each metric vs wind.")
    add_turbine(p, default="paper-600kw",
                note="(another turbine than the paper's, or baseline, runs "
                     "every controller in the full-envelope loop)")
    add_structure(p, note="(full-envelope loop only; the load DELs in the "
                          "runs' metrics)")
    p.add_argument("--controllers", default="ip,pi",
                   help="comma list of ip, pi, pi-zn, baseline, rosco "
                        "(default ip,pi); the full-envelope loop: baseline, "
                        "ip, pi, rosco (ROSCO's compiled controller, on a "
                        "turbine with a DISCON.IN), and baseline, ip, pi "
                        "with variant suffixes: +lpf (ROSCO's "
                        "generator-speed low-pass filter, 1.5708 rad/s), "
                        "+nolpf (none), e.g. ip+lpf")
    p.add_argument("--winds", default="4:24:2",
                   help="mean winds, m/s: START:STOP:STEP (STOP included) "
                        "or a comma list (default 4:24:2); means within "
                        "0.5 m/s of rated are refused")
    p.add_argument("--seeds", type=positive_int, default=None,
                   help="seeds 0..N-1 per wind and controller (default 6; "
                        "20 with --paper)")
    add_turbulence_class(p, "IEC turbulence class A+, A, B (default) or C",
                         default="B")
    add_duration(p, "length of each run, s (default 600)", default=600.0)
    add_workers(p)
    add_engine(p, "study.engine")
    p.add_argument("--baseline", default=None,
                   help="controller of the paired differences (default "
                        "baseline, else pi if compared, else the first)")
    p.add_argument("--out", metavar="FILE.csv",
                   help="CSV of the runs (one row per run)")
    p.add_argument("--figures", metavar="DIR",
                   help="write one PNG per metric vs wind speed")
    p.add_argument("--paper", action="store_true",
                   help="the paper's comparisons (7, 8, 9, 16, 20 m/s; ip, "
                        "pi and the open choices) over --seeds (use 20)")
    p.add_argument("--report", metavar="FILE.md",
                   help="with --paper: write the Markdown verdict; with "
                        "--structure drivetrain|tower|full: run the same "
                        "comparison on the rigid turbine too and write the "
                        "verdicts on physical loads (shaft and tower-base "
                        "DELs) against the rigid T_g command DEL")
    p.add_argument("--failed-runs", choices=FAILED_RUNS, default="energy",
                   help="how a failed run counts in the energy metrics and "
                        "AEP: energy (default: the energy it produced "
                        "before failing), zero, or exclude (survivors "
                        "only)")
    p.add_argument("--practical-threshold", type=nonnegative_float,
                   default=PRACTICAL_THRESHOLD, metavar="FRACTION",
                   help="a paired difference counts as better only when "
                        "resolved and larger than this fraction of the "
                        f"baseline's mean (default {PRACTICAL_THRESHOLD:g})")
    p.set_defaults(func=cmd_compare)
