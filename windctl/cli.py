"""The ``windctl`` command line.

::

    windctl --version
    windctl operating-points [--v-min 4] [--v-max 24] [--step 1]
                             [--omega-ref 4.6] [--turbine NAME|FILE.toml]
                             [--csv | --json]
    windctl schedule [--turbine NAME|FILE.toml] [--zeta 0.7]
                     [--omega-n 0.6] [--torque-law constant-power]
                     [--fit none|linear] [--step 1] [--csv | --json]
    windctl tune --loop torque-speed|pitch-speed|torque-power --wind V
                 [--method zn-ultimate|zn-step|pole-placement|simc]
                 [--kind P|PI|PID] [--lags none|default|key=value,...]
                 [--analysis sampled|continuous] [--omega-ref W] [--json]
    windctl run SCENARIO [--controller ip|pi|pi-zn] [--dt 0.05]
                [--duration 600] [--fault-time 300] [--csv FILE]
                [--plot FILE.png] [--wind-mean V] [--seed S] [--class B]
    windctl reproduce [--out DIR] [--report FILE.md] [--json FILE.json]
                      [--jobs 2] [--no-extras] [--duration S]
                      [--engine control|fast]
    windctl wind turbulent --mean V --class A+|A|B|C [--model ntm|etm]
                 [--hub-height Z] [--wind-class I|II|III] --seed S
                 --duration T --dt DT
                 [--rotor-filter [coherence|first-order] --radius R]
                 [--no-exact-sigma] [--stream per-wind|shared] --csv FILE
    windctl sweep SCENARIO [--controller ip] --vary PATH=START:STOP:STEP
                  [--vary PATH=A,B,...] [--jobs N | --scheduler ADDRESS]
                  [--duration S] [--engine fast|control] --out FILE.csv
    windctl compare [--turbine paper-600kw] [--controllers ip,pi,pi-zn]
                    [--winds 4:24:2] [--seeds 6] [--class B]
                    [--duration S] [--jobs N | --scheduler ADDRESS]
                    [--engine fast|control] [--baseline C] [--out FILE.csv]
                    [--figures DIR] [--failed-runs energy|zero|exclude]
                    [--practical-threshold FRACTION]
    windctl compare --paper [--seeds 20] [--jobs N] --report FILE.md

Heavy imports (python-control, matplotlib) are made inside the commands,
so that ``windctl --version`` and ``windctl --help`` start at once.

Every failure is one line on stderr and an exit status (:func:`run_guarded`;
the catalogue is ``docs/input-errors.md``); output paths and extensions are
checked before a run (:func:`check_output_file`, :func:`check_output_dir`).
"""

import argparse
import csv
import json
import os
import sys
import tempfile

from . import config
from ._version import __version__
from .config import ENGINES
from .design.schedule import pitch_gain_schedule
from .design.tuning import tune_loop
from .model.steady import (MAX_WIND_SPEED, operating_point, operating_points,
                           rated_wind_speed)
from .model.turbine import load_turbine
from .report.comparison import save_comparison_figures
from .report.envelope import (envelope_comparison, envelope_markdown,
                              plot_envelope, VARIANTS)
from .report.plots import FIGURE_FORMATS, plot_result, save_figure
from .report.reproduction import reproduce, format_tables, write_report
from .sim.result import METRIC_UNITS
from .analysis.stats import PRACTICAL_THRESHOLD
from .studies.compare import (compare, paper_comparison, write_paper_report,
                              FAILED_RUNS)
from .studies.envelope import (run_envelope, envelope_control,
                               ENVELOPE_SCENARIOS)
from .studies.scenarios import run_scenario, SCENARIOS
from .studies.sweep import parse_vary, sweep
from .wind import TurbulenceParams, turbulent_wind

__all__ = ["main", "build_parser", "run_guarded", "check_output_file",
           "check_output_dir"]

# operating-point table: (column, header, unit, scale from SI, format)
_OP_COLUMNS = (
    ("v", "V", "m/s", 1.0, "{:.2f}"),
    ("lam", "lambda", "-", 1.0, "{:.3f}"),
    ("beta", "beta", "deg", 1.0, "{:.3f}"),
    ("omega", "omega", "rad/s", 1.0, "{:.4f}"),
    ("Tg", "Tg", "kN*m", 1e-3, "{:.2f}"),
    ("Pe", "Pe", "kW", 1e-3, "{:.2f}"),
    ("Pt", "Pt", "kW", 1e-3, "{:.2f}"),
    ("region", "region", "", None, "{}"),
)

# operating-points: most points of a table (0.6 ms each: seconds)
_MAX_POINTS = 10_000

# SI units of the OperatingPoint fields (CSV headers, JSON is SI too)
_SI_UNITS = {"v": "m/s", "beta": "deg", "omega": "rad/s", "Tg": "N*m",
             "Pe": "W", "Pt": "W", "Tt": "N*m"}


def _positive_float(text):
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not value > 0 or value == float("inf"):
        raise argparse.ArgumentTypeError(
            f"must be a finite number > 0, got {text!r}")
    return value


def _nonnegative_float(text):
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not value >= 0 or value == float("inf"):
        raise argparse.ArgumentTypeError(
            f"must be a finite number >= 0, got {text!r}")
    return value


def _wind_speed(text):
    value = _positive_float(text)
    if value > MAX_WIND_SPEED:
        raise argparse.ArgumentTypeError(
            f"must be <= {MAX_WIND_SPEED:g} m/s (beyond any turbine's "
            f"operating range), got {text!r}")
    return value


def _positive_int(text):
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"not a whole number: {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {text!r}")
    return value


# ---- output paths, checked before a run -----------------------------------

def check_output_file(path, option, extensions=None, make_folder=False):
    """Check, before a run, that the file `path` of `option` can be
    written: its folder exists (or, with `make_folder`, can be created by
    the writer), it is not a folder, and its extension is one of
    `extensions` (if given).

    Raises
    ------
    ValueError
        Naming the option, the path and what is wrong.
    """
    if not path:
        raise ValueError(f"{option} needs a file name, got {path!r}")
    if os.path.isdir(path):
        raise ValueError(f"{option} {path!r} is a folder, not a file")
    if extensions is not None:
        ext = os.path.splitext(path)[1].lower()
        if ext not in extensions:
            raise ValueError(
                f"{option} {path!r}: the extension must be "
                + " or ".join(sorted(extensions)))
    folder = os.path.dirname(os.path.abspath(path))
    if make_folder and not os.path.exists(folder):
        check_output_dir(folder, option)
        return
    if not os.path.isdir(folder):
        what = "is not a folder" if os.path.exists(folder) \
            else "does not exist"
        raise ValueError(f"{option} {path!r}: {folder!r} {what}")
    existed = os.path.exists(path)
    try:                            # the real test (os.access trusts root)
        with open(path, "a"):
            pass
        if not existed:
            os.remove(path)
    except OSError as err:
        raise ValueError(f"{option} {path!r} is not writable: "
                         f"{err.strerror}") from None


def check_output_dir(path, option):
    """Check, before a run, that the folder `path` of `option` exists or
    can be created, and is writable.

    Raises
    ------
    ValueError
        Naming the option, the path and what is wrong.
    """
    if not path:
        raise ValueError(f"{option} needs a folder name, got {path!r}")
    if os.path.exists(path) and not os.path.isdir(path):
        raise ValueError(f"{option} {path!r} is a file, not a folder")
    parent = os.path.abspath(path)
    while not os.path.exists(parent):
        parent = os.path.dirname(parent)
    if not os.path.isdir(parent):
        raise ValueError(f"{option} {path!r}: {parent!r} is a file, "
                         "not a folder")
    try:                            # the real test (os.access trusts root)
        with tempfile.TemporaryFile(dir=parent):
            pass
    except OSError as err:
        raise ValueError(f"{option} {path!r}: {parent!r} is not writable: "
                         f"{err.strerror}") from None


def _cmd_operating_points(args, out):
    import numpy as np

    if args.v_max < args.v_min:
        raise ValueError(f"--v-max ({args.v_max:g}) must be >= --v-min "
                         f"({args.v_min:g})")
    n = np.floor((args.v_max - args.v_min) / args.step + 1e-9) + 1
    if n > _MAX_POINTS:
        raise ValueError(
            f"--step {args.step:g} gives {n:.6g} points between "
            f"{args.v_min:g} and {args.v_max:g} m/s; at most {_MAX_POINTS} "
            "are allowed (a larger --step or a shorter range)")
    speeds = args.v_min + args.step * np.arange(int(n))
    if args.turbine is not None and args.omega_ref is not None:
        raise ValueError("--omega-ref is not available with --turbine "
                         "(the turbine's omega_rated is held)")
    turbine = load_turbine(args.turbine)
    ops = operating_points(speeds, turbine, omega_ref=args.omega_ref)
    rated = rated_wind_speed(turbine)
    if args.omega_ref is not None:
        _check_omega_ref_held(ops, args, rated)
    if args.json:
        json.dump([op.as_dict() for op in ops], out, indent=2)
        out.write("\n")
        return
    if args.csv:
        writer = csv.writer(out, lineterminator="\n")
        fields = list(ops[0].as_dict())
        writer.writerow([f"{f} ({_SI_UNITS[f]})" if _SI_UNITS.get(f) else f
                         for f in fields])
        for op in ops:
            writer.writerow(op.as_dict().values())
        return
    heads = [f"{h} ({u})" if u else h for _, h, u, _, _ in _OP_COLUMNS]
    rows = [[_cell(op, c, s, f) for c, _, _, s, f in _OP_COLUMNS]
            for op in ops]
    widths = [max(len(h), *(len(r[i]) for r in rows))
              for i, h in enumerate(heads)]
    out.write("  ".join(h.rjust(w) for h, w in zip(heads, widths)) + "\n")
    for r in rows:
        out.write("  ".join(c.rjust(w) for c, w in zip(r, widths)) + "\n")
    out.write(f"rated wind speed {rated:.3f} m/s; SI values "
              "with --csv or --json\n")


def _check_omega_ref_held(ops, args, v_rated):
    """Refuse an ``--omega-ref`` that no point above rated wind holds
    (each is then a region-2.5 point, at a lower speed), naming the wind
    from which it would be held."""
    above = [op for op in ops if op.v >= v_rated]
    if not above or any(op.region != "2.5" for op in above):
        return
    top = above[-1]

    def held(v):
        try:
            return operating_point(v, omega_ref=args.omega_ref).region \
                == "3"
        except ValueError:          # more pitch or torque than allowed
            return None
    lo, hi, state = top.v, None, False
    for v in range(int(top.v) + 1, int(MAX_WIND_SPEED) + 1):
        state = held(float(v))
        if state is not False:
            hi = float(v)
            break
        lo = float(v)
    where = f"at no wind up to {MAX_WIND_SPEED:g} m/s"
    if state:
        while hi - lo > 0.01:
            mid = 0.5 * (lo + hi)
            lo, hi = (lo, mid) if held(mid) else (mid, hi)
        where = f"only from V = {hi:.2f} m/s"
    raise ValueError(
        f"--omega-ref {args.omega_ref:g} rad/s is held {where}: up to "
        f"{top.v:g} m/s P_rated cannot be reached at that speed, every point "
        f"above rated is a transition point at a lower speed "
        f"({top.omega:.4g} rad/s at {top.v:g} m/s); choose a lower "
        "--omega-ref or a higher --v-max")


def _cell(op, column, scale, fmt):
    value = getattr(op, column)
    return str(value) if scale is None else fmt.format(value * scale)


# gain-schedule table: (key, header, unit, format)
_SCHEDULE_COLUMNS = (
    ("v", "V", "m/s", "{:.2f}"),
    ("beta", "beta", "deg", "{:.3f}"),
    ("omega", "omega", "rad/s", "{:.4f}"),
    ("A", "A", "1/s", "{:.5f}"),
    ("B", "B", "rad/s^2/deg", "{:.6f}"),
    ("Kp", "Kp", "deg/(rad/s)", "{:.4g}"),
    ("Ki", "Ki", "deg/rad", "{:.4g}"),
    ("Kp_rosco", "Kp_rosco", "s", "{:.4e}"),
    ("Ki_rosco", "Ki_rosco", "-", "{:.4e}"),
)


def _cmd_schedule(args, out):

    sched = pitch_gain_schedule(args.turbine, zeta=args.zeta,
                                omega_n=args.omega_n,
                                torque_law=args.torque_law, fit=args.fit,
                                step=args.step)
    rows = sched.rows()
    if args.json:
        json.dump({"turbine": sched.turbine, "zeta": sched.zeta,
                   "omega_n": sched.omega_n, "torque_law": sched.torque_law,
                   "fit": sched.fit, "points": rows}, out, indent=2)
        out.write("\n")
        return
    if args.csv:
        writer = csv.writer(out, lineterminator="\n")
        writer.writerow([f"{k} ({u})" for k, _, u, _ in _SCHEDULE_COLUMNS])
        for r in rows:
            writer.writerow([r[k] for k, _, _, _ in _SCHEDULE_COLUMNS])
        return
    heads = [f"{h} ({u})" for _, h, u, _ in _SCHEDULE_COLUMNS]
    cells = [[f.format(r[k]) for k, _, _, f in _SCHEDULE_COLUMNS]
             for r in rows]
    widths = [max(len(h), *(len(c[i]) for c in cells))
              for i, h in enumerate(heads)]
    out.write(f"pitch PI gain schedule of {sched.turbine}: pole placement "
              f"zeta = {sched.zeta:g}, omega_n = {sched.omega_n:g} rad/s, "
              f"{sched.torque_law} torque, fit {sched.fit}\n")
    out.write("  ".join(h.rjust(w) for h, w in zip(heads, widths)) + "\n")
    for c in cells:
        out.write("  ".join(x.rjust(w) for x, w in zip(c, widths)) + "\n")
    out.write("Kp, Ki: windctl's PI block (e = omega - omega_ref, rotor "
              "shaft, pitch in deg); Kp_rosco, Ki_rosco: ROSCO's DISCON "
              "(e = r - y, rad per rad/s of generator speed)\n")


def _cmd_tune(args, out):

    options = {name: value for name, value in (
        ("zeta", args.zeta), ("omega_n", args.omega_n),
        ("tau_c", args.tau_c), ("model", args.model)) if value is not None}
    turbine = None
    if args.turbine is not None:
        turbine = load_turbine(args.turbine)
    res = tune_loop(args.loop, args.wind, method=args.method,
                    kind=args.kind, lags=args.lags, turbine=turbine,
                    omega_ref=args.omega_ref, analysis=args.analysis,
                    **options)
    unstable = (f"the tuned closed loop is UNSTABLE ({res.analysis} "
                f"analysis, gain margin {res.gain_margin:.4g})")
    if args.json:
        json.dump(res.as_dict(), out, indent=2)
        out.write("\n")
        if not res.stable:
            raise ValueError(unstable)
        return
    op, units = res.op, res.units
    u, y = res.plant.input_labels[0], res.plant.output_labels[0]
    num = " ".join(f"{c:.6g}" for c in res.plant.num[0][0])
    den = " ".join(f"{c:.6g}" for c in res.plant.den[0][0])
    lines = [
        f"{res.loop} loop at V = {res.v:g} m/s ({op.region}: omega = "
        f"{op.omega:.4f} rad/s, Tg = {op.Tg / 1e3:.2f} kN*m, beta = "
        f"{op.beta:.3f} deg)",
        f"plant {u} -> {y}: num [{num}] / den [{den}]  "
        f"({units['plant']}, powers of s from the highest)",
        f"lags: {res.lags.describe()}",
        (f"analysis: sampled (ZOH discretisation, Ts = "
         f"{res.lags.sample_period:g} s; margins of the discrete loop)"
         if res.analysis == "sampled" else
         "analysis: continuous (Pade delays)")]
    if res.Ku is not None:
        lines.append(f"{res.method} {res.kind}: Ku = {res.Ku:.6g} "
                     f"{units['Kp']}, Tu = {res.Tu:.6g} s")
    if res.K is not None:
        lines.append(f"{res.method} {res.kind}: FOPDT K = {res.K:.6g} "
                     f"{units['plant']} (sign-normalised), L = "
                     f"{res.L:.6g} s, T = {res.T:.6g} s")
    if res.method == "pole-placement":
        lines.append(f"{res.method} {res.kind} on the first-order model")
    lines.append("gains of the windctl PI block (e = y - y_ref):")
    lines += [f"  {k} = {getattr(res.gains, k):.6g} {units[k]}"
              for k in ("Kp", "Ki", "Kd")]
    lines.append(
        f"linear loop ({res.analysis}): gain margin {res.gain_margin:.4g}, "
        f"phase margin "
        f"{res.phase_margin:.4g} deg, delay margin {res.delay_margin:.4g} "
        f"s, crossover {res.crossover_frequency:.4g} rad/s")
    if res.stable:
        lines.append(
            f"closed-loop step: rise {res.rise_time:.4g} s, overshoot "
            f"{res.overshoot:.4g} %, settling (2 %) {res.settling_time:.4g} s")
    else:
        lines.append("closed loop: UNSTABLE")
    out.write("\n".join(lines) + "\n")
    if not res.stable:
        raise ValueError(unstable)


def _cmd_run_envelope(args, out):
    if args.plot is not None:
        check_output_file(args.plot, "--plot", (".png", ".pdf"))
    ctrl = args.controller or "baseline"
    res = run_envelope(args.scenario, ctrl, args.turbine or "paper-600kw",
                       engine=args.engine, dt=args.dt or 0.05,
                       duration=args.duration)
    m = res.metrics
    out.write(f"{args.scenario} with {ctrl} on {args.turbine or 'paper-600kw'}"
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


def _cmd_envelope(args, out):
    if args.report != "-":
        check_output_file(args.report, "--report", (".md",), make_folder=True)
    if args.json is not None:
        check_output_file(args.json, "--json", (".json",))
    if args.out is not None:
        check_output_dir(args.out, "--out")
    rows = envelope_comparison(turbines=args.turbine or ("paper-600kw",
                                                          "nrel-5mw"),
                               dt=args.dt)
    text = envelope_markdown(rows)
    if args.report == "-":
        out.write(text)
    else:
        folder = os.path.dirname(args.report)
        if folder:
            os.makedirs(folder, exist_ok=True)
        with open(args.report, "w", encoding="utf-8") as f:
            f.write(text)
        out.write(f"report written to {args.report} ({len(rows)} runs)\n")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as f:
            json.dump(rows, f, indent=2)
        out.write(f"metrics written to {args.json}\n")
    if args.out:
        _envelope_figures(args, out)


def _envelope_figures(args, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    os.makedirs(args.out, exist_ok=True)
    for name in args.turbine or ("paper-600kw", "nrel-5mw"):
        controls = {lab: envelope_control(kind, name, **opts)
                    for lab, (kind, opts) in VARIANTS.items()}
        for scenario in ENVELOPE_SCENARIOS:
            runs = {}
            for lab, c in controls.items():
                try:
                    runs[lab] = run_envelope(scenario, turbine=name,
                                             dt=args.dt, control=c)
                except ValueError:       # left the domain: in the report
                    pass
            fig = plot_envelope(runs, f"{name}, {scenario}")
            stem = os.path.basename(str(name)).replace(".toml", "")
            path = os.path.join(args.out, f"{stem}-{scenario}.png")
            fig.savefig(path, dpi=100)
            plt.close(fig)
            out.write(f"figure written to {path}\n")


def _cmd_run(args, out):

    if args.csv is not None:
        check_output_file(args.csv, "--csv", (".csv",))
    if args.scenario in ENVELOPE_SCENARIOS:
        return _cmd_run_envelope(args, out)
    if args.plot is not None:
        check_output_file(args.plot, "--plot", FIGURE_FORMATS)
    options = {name: value for name, value in (
        ("dt", args.dt), ("duration", args.duration),
        ("fault_time", args.fault_time)) if value is not None}
    if args.turbine is not None:
        options["turbine"] = load_turbine(args.turbine)
    args.controller = args.controller or "ip"
    options.update((k, v) for k, v in (("wind_mean", args.wind_mean),
                                       ("seed", args.seed),
                                       ("turbulence_class",
                                        args.turbulence_class))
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
            out.write(f"{indent}  {key:22s} {m[key]:12.4f}  {unit}\n")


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


def _cmd_reproduce(args, out):
    import time

    out_dir, report, data = _reproduce_paths(args)
    t0 = time.perf_counter()
    results = reproduce(out_dir, extras=not args.no_extras, jobs=args.jobs,
                        duration=args.duration, progress=_progress_line,
                        engine=args.engine)
    elapsed = time.perf_counter() - t0
    out.write(format_tables(results) + "\n")
    fig_dir = os.path.join(out_dir, "figures")
    write_report(results, report, fig_dir)
    os.makedirs(os.path.dirname(os.path.abspath(data)), exist_ok=True)
    with open(data, "w", encoding="utf-8") as f:
        json.dump(results, f, indent=2)
    out.write(f"figures written to {fig_dir}/, report to {report}, "
              f"metrics to {data} ({elapsed:.0f} s)\n")


def _cmd_wind(args, out):

    params = TurbulenceParams(args.mean, args.turbulence_class,
                              args.wind_class, args.model, args.hub_height)
    if args.rotor_filter and args.radius is None:
        raise ValueError("--rotor-filter needs --radius R (rotor radius, m)")
    if args.radius is not None and not args.rotor_filter:
        raise ValueError("--radius is only used with --rotor-filter")
    radius = args.radius if args.rotor_filter else None
    if args.seed < 0:
        raise ValueError(f"--seed must be an integer >= 0, got {args.seed}")
    rotor_filter = args.rotor_filter or "coherence"
    check_output_file(args.csv, "--csv")
    t, v = turbulent_wind(params, args.duration, args.dt, args.seed,
                          rotor_radius=radius, exact_sigma=args.exact_sigma,
                          rotor_filter=rotor_filter, stream=args.stream)
    try:
        with open(args.csv, "w", encoding="utf-8", newline="") as f:
            f.write("time,v\n")
            f.writelines(f"{a!r},{b!r}\n"
                         for a, b in zip(t.tolist(), v.tolist()))
    except OSError as err:
        raise ValueError(f"cannot write --csv {args.csv!r}: "
                         f"{err.strerror}") from None
    kind = (f"rotor-effective (R = {radius:g} m, {rotor_filter} filter)"
            if radius is not None else "point")
    out.write(f"{args.csv}: {t.size} samples, t = 0 .. {t[-1]:g} s, "
              f"{kind} turbulence, {params.model.upper()} class "
              f"{params.turbulence_class}: mean {v.mean():.4f} m/s, std "
              f"{v.std():.4f} m/s (sigma1 = {params.sigma1:.4f} m/s)\n")


def _cmd_sweep(args, out):

    folder = os.path.dirname(os.path.abspath(args.out))
    if not os.path.isdir(folder):
        raise ValueError(f"--out {args.out}: folder {folder} does not exist")
    axes = {}
    for spec in args.vary:
        path, values = parse_vary(spec)
        if path in axes:
            raise ValueError(f"--vary {path} is given twice")
        axes[path] = values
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
    kw = dict(controller=args.controller, engine=args.engine,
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


def _cmd_compare(args, out):

    if args.paper and not args.report:
        raise ValueError("--paper needs --report FILE.md (the Markdown "
                         "section it writes)")
    if args.report and not args.paper:
        raise ValueError("--report is written by --paper only")
    for option, path, ext in (("--out", args.out, (".csv",)),
                              ("--report", args.report, (".md",))):
        if path is not None:
            check_output_file(path, option, ext)
    seeds = args.seeds or (20 if args.paper else 6)
    kw = dict(duration=args.duration, engine=args.engine, progress=None,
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
        if args.paper:
            res = paper_comparison(**kw)
        else:
            res = compare(args.controllers, args.winds, turbine=args.turbine,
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
    if args.report:
        write_paper_report(res, args.report)
        out.write(f"report written to {args.report}\n")


def _engine_option(p, name):
    """``--engine`` of a command whose default is the config entry `name`
    (``run.engine`` for one run, ``study.engine`` for many)."""
    what = "one run" if name == "run.engine" else "many runs"
    p.add_argument("--engine", choices=ENGINES, default=None,
                   help=f"control (python-control's input_output_response) "
                        f"or fast (windctl's engine on the kernels, same "
                        f"samples to round-off); default "
                        f"{config.defaults[name]} ({what}: windctl.config "
                        f"{name})")


def build_parser():
    """The argument parser of the ``windctl`` command (for docs and tests)."""
    parser = argparse.ArgumentParser(
        prog="windctl",
        description="Control of variable-speed wind turbines "
                    "(Lafont et al. model-free control, with python-control).")
    parser.add_argument("--version", action="version",
                        version=f"windctl {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")

    p = sub.add_parser("operating-points",
                       help="steady operating points over a range of winds")
    p.add_argument("--v-min", type=_wind_speed, default=4.0,
                   help="lowest wind speed, m/s (default 4)")
    p.add_argument("--v-max", type=_wind_speed, default=24.0,
                   help="highest wind speed, m/s (default 24)")
    p.add_argument("--step", type=_positive_float, default=1.0,
                   help="wind speed step, m/s (default 1; at most "
                        f"{_MAX_POINTS} points)")
    p.add_argument("--omega-ref", type=_positive_float, default=None,
                   help="rotor speed held above rated wind, rad/s "
                        "(default: the turbine's omega_rated, 4.6); refused "
                        "if no wind of the range holds it")
    p.add_argument("--turbine", default=None, metavar="NAME|FILE.toml",
                   help="paper-600kw, nrel-5mw or a TOML turbine file: the "
                        "whole envelope (regions 1.5, 2, 2.5, 3); default "
                        "the paper's turbine with today's regions")
    fmt = p.add_mutually_exclusive_group()
    fmt.add_argument("--csv", action="store_true",
                     help="CSV in SI units (W, N*m) on standard output")
    fmt.add_argument("--json", action="store_true",
                     help="JSON list of objects, one per wind speed, SI")
    p.set_defaults(func=_cmd_operating_points, parser=p)

    p = sub.add_parser(
        "schedule", help="gain schedule of the pitch PI (pole placement)",
        description="ROSCO-style pole placement of the pitch PI on the "
                    "rotor linearised at each region-3 operating point; "
                    "prints the gains over wind speeds and pitch angles.")
    p.add_argument("--turbine", default="nrel-5mw", metavar="NAME|FILE.toml",
                   help="paper-600kw, nrel-5mw (default) or a TOML file")
    p.add_argument("--zeta", type=_positive_float, default=0.7,
                   help="closed-loop damping ratio (default 0.7)")
    p.add_argument("--omega-n", type=_positive_float, default=0.6,
                   help="closed-loop natural frequency, rad/s (default 0.6)")
    p.add_argument("--torque-law", default="constant-power",
                   help="constant-power (default) or constant-torque")
    p.add_argument("--fit", default="none",
                   help="none (default: exact A, B per point) or linear "
                        "(ROSCO's straight-line fit over wind speed)")
    p.add_argument("--step", type=_positive_float, default=1.0,
                   help="wind speed step above rated, m/s (default 1)")
    fmt = p.add_mutually_exclusive_group()
    fmt.add_argument("--csv", action="store_true",
                     help="CSV on standard output")
    fmt.add_argument("--json", action="store_true",
                     help="JSON object with the points, SI")
    p.set_defaults(func=_cmd_schedule, parser=p)

    p = sub.add_parser(
        "tune", help="PI(D) gains of one loop on the linearised turbine",
        description="Tune one loop on the turbine linearised at a wind "
                    "speed: Ziegler-Nichols (ultimate gain or reaction "
                    "curve), ROSCO-style pole placement or SIMC. Gains are "
                    "those of windctl's PI block (error y - y_ref), SI.")
    p.add_argument("--loop", required=True,
                   help="torque-speed (Tg -> omega, below rated), "
                        "pitch-speed (beta -> omega) or torque-power "
                        "(Tg -> Pe), above rated")
    p.add_argument("--wind", type=_positive_float, required=True,
                   help="wind speed of the operating point, m/s")
    p.add_argument("--method", default="zn-ultimate",
                   help="zn-ultimate (default), zn-step, pole-placement "
                        "or simc")
    p.add_argument("--kind", default="PI", help="P, PI (default) or PID")
    p.add_argument("--lags", default="default",
                   help="none (bare plant), default (ZOH of Ts = 0.05 s "
                        "and the actuator) or key=value,... with keys zoh, "
                        "actuator, actuator-wn, actuator-zeta, sensor, "
                        "delay, pade-order (s, rad/s)")
    p.add_argument("--omega-ref", type=_positive_float, default=None,
                   help="rotor speed held above rated wind, rad/s")
    p.add_argument("--analysis", default=None,
                   help="sampled (default with a zoh sample period: the "
                        "exact discrete loop) or continuous (Pade delays)")
    p.add_argument("--zeta", type=_positive_float, default=None,
                   help="pole-placement damping ratio (default 0.7)")
    p.add_argument("--omega-n", type=_positive_float, default=None,
                   help="pole-placement natural frequency, rad/s "
                        "(default 0.5)")
    p.add_argument("--tau-c", type=_positive_float, default=None,
                   help="SIMC closed-loop time constant, s (default L)")
    p.add_argument("--model", default=None,
                   help="zn-step/simc: step response of the linear "
                        "(default) or nonlinear model")
    p.add_argument("--json", action="store_true",
                   help="JSON object (SI units) on standard output")
    p.add_argument("--turbine", default=None, metavar="NAME|FILE.toml",
                   help="paper-600kw (default), nrel-5mw or a TOML turbine "
                        "file (pitch-speed pole placement = the constant-"
                        "torque schedule of `windctl schedule`)")
    p.set_defaults(func=_cmd_tune, parser=p)

    p = sub.add_parser(
        "run", help="run one scenario: metrics, CSV time series, figure",
        description="Run one of the paper's scenarios (600 s) and print "
                    "its metrics over t in [60, 600] s (or over the run's "
                    "window, for a shorter --duration).")
    p.add_argument("scenario", help="low-wind, high-wind, fault-efficiency, "
                                    "fault-bias, turbulent or eog; or the "
                                    "whole envelope: "
                                    "envelope-ramp, rated-crossing, "
                                    "gust-step")
    p.add_argument("--controller", default=None,
                   help="ip (default), pi (the paper's gains) or pi-zn "
                        "(Ziegler-Nichols gains); envelope scenarios: "
                        "baseline (default), ip or pi")
    p.add_argument("--turbine", default=None, metavar="NAME|FILE.toml",
                   help="paper-600kw (default), nrel-5mw or a TOML turbine "
                        "file")
    _engine_option(p, "run.engine")
    p.add_argument("--dt", type=_positive_float, default=None,
                   help="sample period, s (default 0.05)")
    p.add_argument("--duration", type=_positive_float, default=None,
                   help="length of the run, s (default 600)")
    p.add_argument("--fault-time", type=_positive_float, default=None,
                   help="time of the fault in the fault scenarios, s "
                        "(default 300; inside the metric window)")
    p.add_argument("--csv", metavar="FILE.csv",
                   help="write the time series (time, v, omega, omega_ref, "
                        "Pe, Pt, Tg, beta, Tg_cmd; SI units)")
    p.add_argument("--plot", metavar="FILE.png",
                   help="write a paper-style figure (.png or .pdf)")
    p.add_argument("--wind-mean", type=_positive_float, default=None,
                   help="turbulent, eog: mean wind, m/s (default 8)")
    p.add_argument("--seed", type=int, default=None,
                   help="turbulent: wind seed (default 0)")
    p.add_argument("--class", dest="turbulence_class", default=None,
                   help="turbulent, eog: IEC turbulence class A+, A, B "
                        "(default), C")
    p.set_defaults(func=_cmd_run, parser=p)

    p = sub.add_parser(
        "envelope", help="baseline, iP and PI over the whole envelope",
        description="Run the envelope scenarios (envelope-ramp, "
                    "rated-crossing, gust-step) with the baseline, iP and "
                    "PI variants on each turbine (fast engine) and write "
                    "the comparison as Markdown.")
    p.add_argument("--turbine", action="append", default=None,
                   metavar="NAME|FILE.toml",
                   help="a turbine (repeat for more); default paper-600kw "
                        "and nrel-5mw")
    p.add_argument("--dt", type=_positive_float, default=0.05,
                   help="sample period, s (default 0.05)")
    p.add_argument("--report", default=os.path.join("windctl-out",
                                                    "envelope.md"),
                   metavar="FILE.md",
                   help="Markdown report (default windctl-out/envelope.md; "
                        "--report docs/envelope.md regenerates the "
                        "committed one; - for "
                        "standard output)")
    p.add_argument("--json", metavar="FILE", help="write every metric as "
                                                  "JSON")
    p.add_argument("--out", metavar="DIR", default=None,
                   help="also write one figure per turbine and scenario "
                        "(PNG) into DIR")
    p.set_defaults(func=_cmd_envelope, parser=p)

    p = sub.add_parser(
        "reproduce", help="reproduce the paper: tables, figures, report",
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
    p.add_argument("--jobs", type=_positive_int, default=2,
                   help="worker processes (default 2)")
    p.add_argument("--no-extras", action="store_true",
                   help="skip the extra rows of the open choices")
    p.add_argument("--duration", type=_positive_float, default=None,
                   help="shorter runs for a quick look, s (default: the "
                        "paper's 600 s; the tables need 600 s)")
    _engine_option(p, "run.engine")
    p.set_defaults(func=_cmd_reproduce, parser=p)

    p = sub.add_parser("wind", help="generate wind series (IEC turbulence)")
    wind_sub = p.add_subparsers(dest="wind_command", metavar="KIND",
                                required=True)
    p = wind_sub.add_parser(
        "turbulent", help="IEC 61400-1 turbulent hub-height wind to CSV",
        description="Turbulent hub-height wind of IEC 61400-1 (Kaimal "
                    "spectrum, NTM or ETM) by the spectral representation "
                    "method (random phases, inverse FFT), written as CSV "
                    "columns time (s), v (m/s). The point record's std is "
                    "sigma1 unless --no-exact-sigma; point turbulence "
                    "unless --rotor-filter is given.")
    p.add_argument("--mean", type=_positive_float, required=True,
                   help="mean wind speed at hub height, m/s")
    p.add_argument("--class", dest="turbulence_class", required=True,
                   help="turbulence class A+, A, B or C")
    p.add_argument("--model", default="ntm",
                   help="ntm (normal, default) or etm (extreme)")
    p.add_argument("--hub-height", type=_positive_float, default=60.0,
                   help="hub height, m (default 60: the IEC length scale "
                        "of any hub at 60 m or higher)")
    p.add_argument("--wind-class", default="I",
                   help="wind class I (default), II or III (used by etm)")
    p.add_argument("--seed", type=int, required=True,
                   help="random seed (integer >= 0): same seed and --mean, "
                        "same series")
    p.add_argument("--duration", type=_positive_float, required=True,
                   help="duration, s")
    p.add_argument("--dt", type=_positive_float, required=True,
                   help="sample period, s")
    p.add_argument("--rotor-filter", nargs="?", const="coherence",
                   default=None, metavar="coherence|first-order",
                   help="rotor-effective wind (needs --radius): coherence "
                        "(default) the disc average under the IEC "
                        "exponential coherence; first-order a low-pass "
                        "with time constant R/V")
    p.add_argument("--radius", type=_positive_float, default=None,
                   help="rotor radius R for --rotor-filter, m")
    p.add_argument("--exact-sigma", action=argparse.BooleanOptionalAction,
                   default=True,
                   help="scale the spectrum so that the point series' std "
                        "is exactly sigma1 (default); --no-exact-sigma: "
                        "the unscaled discretised Kaimal spectrum, std "
                        "3-7 %% below sigma1 for 600 s at 8-20 m/s")
    p.add_argument("--stream", default="per-wind",
                   help="random stream: per-wind (default, one per mean "
                        "wind and seed) or shared (one per seed, the same "
                        "phases at every mean wind)")
    p.add_argument("--csv", metavar="FILE", required=True,
                   help="output CSV file (columns time, v)")
    p.set_defaults(func=_cmd_wind, parser=p)

    p = sub.add_parser(
        "sweep", help="run a scenario over a grid of parameters, to CSV",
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
    where = p.add_mutually_exclusive_group()
    where.add_argument("--jobs", type=_positive_int, default=None,
                       help="worker processes (default: one per core)")
    where.add_argument("--scheduler", metavar="ADDRESS",
                       help="run on a Dask cluster, e.g. tcp://host:8786")
    p.add_argument("--duration", type=_positive_float, default=None,
                   help="length of each run, s (default 600; the fault "
                        "then comes at half the run, the metrics are over "
                        "its last 90 %%)")
    _engine_option(p, "study.engine")
    p.add_argument("--out", required=True, metavar="FILE.csv",
                   help="CSV file of the results")
    p.set_defaults(func=_cmd_sweep, parser=p)

    p = sub.add_parser(
        "compare", help="compare controllers over turbulent seeds (IEC "
                        "DLC 1.2-like): table, CIs, paired differences, AEP",
        description="Run every controller on the same turbulent seeds at "
                    "each mean wind (the turbulent load case), print the "
                    "means with 95%% confidence intervals, the paired "
                    "differences against a baseline and the AEP; write the "
                    "runs as CSV and figures of each metric vs wind.")
    p.add_argument("--turbine", default="paper-600kw",
                   help="paper-600kw (default) or nrel-5mw; another turbine "
                        "than the paper's (or baseline) runs every "
                        "controller in the full-envelope loop")
    p.add_argument("--controllers", default="ip,pi",
                   help="comma list of ip, pi, pi-zn, baseline (default "
                        "ip,pi); the full-envelope loop: baseline, ip, pi")
    p.add_argument("--winds", default="4:24:2",
                   help="mean winds, m/s: START:STOP:STEP (STOP included) "
                        "or a comma list (default 4:24:2); means within "
                        "0.5 m/s of rated are refused")
    p.add_argument("--seeds", type=_positive_int, default=None,
                   help="seeds 0..N-1 per wind and controller (default 6; "
                        "20 with --paper)")
    p.add_argument("--class", dest="turbulence_class", default="B",
                   help="IEC turbulence class A+, A, B (default) or C")
    p.add_argument("--duration", type=_positive_float, default=600.0,
                   help="length of each run, s (default 600)")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--jobs", type=_positive_int, default=None,
                       help="worker processes (default: one per core)")
    where.add_argument("--scheduler", metavar="ADDRESS",
                       help="run on a Dask cluster, e.g. tcp://host:8786")
    _engine_option(p, "study.engine")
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
                   help="with --paper: write the Markdown verdict")
    p.add_argument("--failed-runs", choices=FAILED_RUNS, default="energy",
                   help="how a failed run counts in the energy metrics and "
                        "AEP: energy (default: the energy it produced "
                        "before failing), zero, or exclude (survivors "
                        "only)")
    p.add_argument("--practical-threshold", type=_nonnegative_float,
                   default=PRACTICAL_THRESHOLD, metavar="FRACTION",
                   help="a paired difference counts as better only when "
                        "resolved and larger than this fraction of the "
                        f"baseline's mean (default {PRACTICAL_THRESHOLD:g})")
    p.set_defaults(func=_cmd_compare, parser=p)
    return parser


def _error(command, message):
    """One line on stderr: ``windctl COMMAND: error: message``."""
    text = " ".join(str(message).split())
    prog = f"windctl {command}" if command else "windctl"
    print(f"{prog}: error: {text}", file=sys.stderr)


def _silence_stdout():
    """After a broken pipe: send what is left of stdout to /dev/null, so
    that Python's flush at exit does not fail again (Python docs, "Note on
    SIGPIPE")."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError, AttributeError):
        pass                        # stdout is not a file (tests)


def run_guarded(command, func, *args):
    """Run ``func(*args)`` the way every windctl command runs: any failure
    is one line on stderr and an exit status, never a traceback.

    ====================  ====  ==========================================
    failure               exit  message
    ====================  ====  ==========================================
    ValueError/TypeError  2     the check's message (bad input, model
    of windctl's checks         domain)
    OSError               1     the file and the system's reason
    BrokenPipeError       141   none (the reader closed the pipe, as
                                ``| head``; 128 + SIGPIPE)
    KeyboardInterrupt     130   ``interrupted``
    anything else         1     ``internal error: Type: message``
    ====================  ====  ==========================================

    Set the environment variable ``WINDCTL_TRACEBACK=1`` to get the
    traceback of an internal error instead.

    Returns
    -------
    status : int
    """
    try:
        func(*args)
        sys.stdout.flush()          # a broken pipe shows here, not at exit
    except BrokenPipeError:
        _silence_stdout()
        return 141
    except KeyboardInterrupt:
        _error(command, "interrupted")
        return 130
    except OSError as err:
        where = f"{err.filename!r}: " if err.filename else ""
        _error(command, f"{where}{err.strerror or err}")
        return 1
    except ValueError as err:
        _error(command, err)
        return 2
    except Exception as err:        # a bug: still one line, by default
        if os.environ.get("WINDCTL_TRACEBACK"):
            raise
        _error(command, f"internal error: {type(err).__name__}: {err} (set "
                        "WINDCTL_TRACEBACK=1 for the traceback)")
        return 1
    return 0


def main(argv=None, out=None):
    """Run the command line; returns the exit status (see
    :func:`run_guarded`; 2 for a bad argument, with the command's usage)."""
    out = sys.stdout if out is None else out
    try:
        parser = build_parser()
        args, extra = parser.parse_known_args(argv)
        if extra:                   # the subcommand's usage, not the top's
            getattr(args, "parser", parser).error(
                "unrecognized arguments: " + " ".join(extra))
    except KeyboardInterrupt:
        _error("", "interrupted")
        return 130
    if args.command is None:
        parser.print_help(out)
        return 0
    return run_guarded(args.command, args.func, args, out)


if __name__ == "__main__":      # pragma: no cover
    sys.exit(main())
