"""``windctl operating-points``, ``schedule``, ``tune`` and ``modes``: the
steady state and the linear design, no simulation.

:func:`add_parsers` adds the four commands to the ``windctl`` parser.
"""

import csv
import json

import numpy as np

from ..design.schedule import pitch_gain_schedule
from ..design.tuning import MIN_GAIN_MARGIN, MIN_PHASE_MARGIN, tune_loop
from ..model.steady import (MAX_WIND_SPEED, operating_point, operating_points,
                            rated_wind_speed)
from ..model.linear import modes
from ..model.turbine import load_turbine
from .options import (add_omega_ref, add_pole_placement, add_table_format,
                      add_turbine, add_structure, structured_turbine,
                      new_parser, positive_float, wind_speed)

__all__ = ["add_parsers", "cmd_operating_points", "cmd_schedule", "cmd_tune",
           "cmd_modes"]

#: Units of ``windctl modes --json``.
MODE_UNITS = {"wind": "m/s", "frequency": "Hz", "damping_ratio": "-",
              "pole_real": "rad/s", "pole_imag": "rad/s"}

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


def cmd_operating_points(args, out):
    """``windctl operating-points``: the steady operating points over a
    range of winds, as a table, CSV or JSON on `out`."""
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
    turbine.check_wind(args.v_min, "--v-min")
    turbine.check_wind(args.v_max, "--v-max")
    ops = operating_points(speeds, turbine, omega_ref=args.omega_ref)
    rated = rated_wind_speed(turbine)
    if args.omega_ref is not None:
        _check_omega_ref_held(ops, args, rated)
    if args.json:
        fields = list(ops[0].as_dict())
        json.dump({"turbine": turbine.name,
                   "units": {f: _SI_UNITS.get(f, "" if f == "region"
                                              else "-") for f in fields},
                   "points": [op.as_dict() for op in ops]}, out, indent=2)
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
            return operating_point(v, omega_ref=args.omega_ref,
                                   envelope=False).region \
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


def cmd_schedule(args, out):
    """``windctl schedule``: the pitch PI gain schedule by pole placement,
    as a table, CSV or JSON on `out`."""
    sched = pitch_gain_schedule(args.turbine, zeta=args.zeta,
                                omega_n=args.omega_n,
                                torque_law=args.torque_law, fit=args.fit,
                                step=args.step)
    rows = sched.rows()
    if args.json:
        units = {k: u for k, _, u, _ in _SCHEDULE_COLUMNS}
        units.update(omega_n="rad/s", zeta="-")
        json.dump({"turbine": sched.turbine, "zeta": sched.zeta,
                   "omega_n": sched.omega_n, "torque_law": sched.torque_law,
                   "fit": sched.fit, "units": units, "points": rows}, out,
                  indent=2)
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


def cmd_tune(args, out):
    """``windctl tune``: the PI(D) gains of one loop, their margins and
    step response, as text or JSON on `out`.

    Raises
    ------
    ValueError
        If the tuned closed loop is unstable (after the output).
    """
    options = {name: value for name, value in (
        ("zeta", args.zeta), ("omega_n", args.omega_n),
        ("tau_c", args.tau_c), ("model", args.model)) if value is not None}
    turbine = None
    if args.turbine is not None:
        turbine = load_turbine(args.turbine)
    res = tune_loop(args.loop, args.wind, method=args.method,
                    kind=args.kind, lags=args.lags, turbine=turbine,
                    omega_ref=args.omega_ref, analysis=args.analysis,
                    min_gain_margin=args.min_gain_margin,
                    min_phase_margin=args.min_phase_margin, **options)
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
        ts = res.lags.sample_period if res.analysis == "sampled" else None
        rise = (f"<= {ts:g} s (within one sample)"
                if ts is not None and res.rise_time <= ts
                else f"{res.rise_time:.4g} s")
        lines.append(
            f"closed-loop step{' at the samples' if ts else ''}: rise "
            f"{rise}, overshoot {res.overshoot:.4g} %, settling (2 %) "
            f"{res.settling_time:.4g} s")
        if res.margin_warning:
            lines.append(f"margins below the rules (gain margin >= "
                         f"{args.min_gain_margin:g}, phase margin >= "
                         f"{args.min_phase_margin:g} deg): "
                         f"{res.margin_warning}")
    else:
        lines.append("closed loop: UNSTABLE")
    out.write("\n".join(lines) + "\n")
    if not res.stable:
        raise ValueError(unstable)


def cmd_modes(args, out):
    """``windctl modes``: the linearised turbine's modes at one wind
    (:func:`windctl.model.linear.modes`), as a table or JSON."""
    turbine = structured_turbine(args.turbine, args.structure,
                                 args.pitch_actuator)
    p = load_turbine(turbine)
    if not p.structured:
        raise ValueError("--structure rigid has no structural mode: give "
                         "drivetrain, tower or full (or --pitch-actuator "
                         "second-order)")
    p.check_wind(args.wind, "--wind")
    found = modes(args.wind, p)
    if args.json:
        json.dump({"turbine": p.name, "structure": p.structure,
                   "pitch_actuator": p.pitch_actuator, "wind": args.wind,
                   "units": MODE_UNITS,
                   "modes": [dict(name=m.name, frequency=m.frequency,
                                  damping_ratio=m.damping_ratio,
                                  pole_real=m.pole.real,
                                  pole_imag=m.pole.imag) for m in found]},
                  out, indent=2)
        out.write("\n")
        return
    actuator = "" if p.pitch_actuator == "ideal" \
        else f", {p.pitch_actuator} pitch actuator"
    out.write(f"modes of {p.name} ({p.structure} structure{actuator}) "
              f"linearised at V = {args.wind:g} m/s\n")
    w = max([12] + [len(m.name) + 2 for m in found])
    out.write(f"{'mode':<{w}}{'frequency (Hz)':>16}{'damping ratio':>15}\n")
    for m in found:
        out.write(f"{m.name:<{w}}{m.frequency:>16.4f}"
                  f"{m.damping_ratio:>15.4f}\n")


def add_parsers(subparsers):
    """Add ``operating-points``, ``schedule`` and ``tune`` to the
    ``windctl`` sub-parsers."""
    p = new_parser(subparsers, "operating-points",
                   help="steady operating points over a range of winds")
    p.add_argument("--v-min", type=wind_speed, default=4.0,
                   help="lowest wind speed, m/s (default 4)")
    p.add_argument("--v-max", type=wind_speed, default=24.0,
                   help="highest wind speed, m/s (default 24)")
    p.add_argument("--step", type=positive_float, default=1.0,
                   help="wind speed step, m/s (default 1; at most "
                        f"{_MAX_POINTS} points)")
    add_omega_ref(p, "rotor speed held above rated wind, rad/s (default: "
                     "the turbine's omega_rated, 4.6); refused if no wind "
                     "of the range holds it")
    add_turbine(p, default_text="the paper's turbine with today's regions",
                note="(the whole envelope: regions 1.5, 2, 2.5, 3)")
    add_table_format(p, "CSV in SI units (W, N*m) on standard output",
                     "JSON object: turbine, units (name -> unit) and "
                     "points, one per wind speed, SI")
    p.set_defaults(func=cmd_operating_points)

    p = new_parser(
        subparsers, "schedule",
        help="gain schedule of the pitch PI (pole placement)",
        description="ROSCO-style pole placement of the pitch PI on the "
                    "rotor linearised at each region-3 operating point; "
                    "prints the gains over wind speeds and pitch angles.")
    add_turbine(p, default="nrel-5mw")
    add_pole_placement(p, zeta=0.7, omega_n=0.6)
    p.add_argument("--torque-law", default="constant-power",
                   help="constant-power (default) or constant-torque")
    p.add_argument("--fit", default="none",
                   help="none (default: exact A, B per point) or linear "
                        "(ROSCO's straight-line fit over wind speed)")
    p.add_argument("--step", type=positive_float, default=1.0,
                   help="wind speed step above rated, m/s (default 1)")
    add_table_format(p, "CSV on standard output",
                     "JSON object with the points, SI")
    p.set_defaults(func=cmd_schedule)

    p = new_parser(
        subparsers, "tune",
        help="PI(D) gains of one loop on the linearised turbine",
        description="Tune one loop on the turbine linearised at a wind "
                    "speed: Ziegler-Nichols (ultimate gain or reaction "
                    "curve), ROSCO-style pole placement or SIMC. Gains are "
                    "those of windctl's PI block (error y - y_ref), SI.")
    p.add_argument("--loop", required=True,
                   help="torque-speed (Tg -> omega, below rated), "
                        "pitch-speed (beta -> omega) or torque-power "
                        "(Tg -> Pe), above rated")
    p.add_argument("--wind", type=positive_float, required=True,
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
    add_omega_ref(p, "rotor speed held above rated wind, rad/s")
    p.add_argument("--analysis", default=None,
                   help="sampled (default with a zoh sample period: the "
                        "exact discrete loop) or continuous (Pade delays)")
    add_pole_placement(p, what="pole-placement", defaults=(0.7, 0.5))
    p.add_argument("--tau-c", type=positive_float, default=None,
                   help="SIMC closed-loop time constant, s (default L)")
    p.add_argument("--model", default=None,
                   help="zn-step/simc: step response of the linear "
                        "(default) or nonlinear model")
    p.add_argument("--min-gain-margin", type=positive_float,
                   default=MIN_GAIN_MARGIN,
                   help="warn below this gain margin, a factor (default "
                        f"{MIN_GAIN_MARGIN:g})")
    p.add_argument("--min-phase-margin", type=positive_float,
                   default=MIN_PHASE_MARGIN,
                   help="warn below this phase margin, deg (default "
                        f"{MIN_PHASE_MARGIN:g})")
    p.add_argument("--json", action="store_true",
                   help="JSON object (SI units) on standard output")
    add_turbine(p, default_text="paper-600kw",
                note="(pitch-speed pole placement = the constant-torque "
                     "schedule of `windctl schedule`)")
    p.set_defaults(func=cmd_tune)

    p = new_parser(
        subparsers, "modes",
        help="the structural modes of the linearised turbine at one wind",
        description="Linearise the structured turbine (python-control's "
                    "linearize at its steady point, inputs held) and print "
                    "its modes: name, undamped frequency (Hz), damping "
                    "ratio (control.damp).")
    add_turbine(p, default="nrel-5mw")
    add_structure(p, default="full")
    p.add_argument("--wind", type=wind_speed, required=True,
                   help="wind speed of the operating point, m/s")
    p.add_argument("--json", action="store_true",
                   help="JSON object with a units map on standard output")
    p.set_defaults(func=cmd_modes)
