"""The ``windctl`` command line.

::

    windctl --version
    windctl operating-points [--v-min 4] [--v-max 24] [--step 1]
                             [--omega-ref 4.6] [--csv | --json]

Heavy imports (python-control, matplotlib) are made inside the commands,
so that ``windctl --version`` and ``windctl --help`` start at once.
"""

import argparse
import csv
import json
import sys

from ._version import __version__

__all__ = ["main", "build_parser"]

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

# SI units of the OperatingPoint fields (CSV headers, JSON is SI too)
_SI_UNITS = {"v": "m/s", "beta": "deg", "omega": "rad/s", "Tg": "N*m",
             "Pe": "W", "Pt": "W", "Tt": "N*m"}


def _positive_float(text):
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not value > 0 or value == float("inf"):
        raise argparse.ArgumentTypeError(f"must be > 0, got {text!r}")
    return value


def _cmd_operating_points(args, out):
    import numpy as np
    from .steady import operating_points, rated_wind_speed

    if args.v_max < args.v_min:
        raise ValueError(f"--v-max ({args.v_max}) must be >= --v-min "
                         f"({args.v_min})")
    n = int(np.floor((args.v_max - args.v_min) / args.step + 1e-9)) + 1
    speeds = args.v_min + args.step * np.arange(n)
    ops = operating_points(speeds, omega_ref=args.omega_ref)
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
    out.write(f"rated wind speed {rated_wind_speed():.3f} m/s; SI values "
              "with --csv or --json\n")


def _cell(op, column, scale, fmt):
    value = getattr(op, column)
    return str(value) if scale is None else fmt.format(value * scale)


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
    p.add_argument("--v-min", type=_positive_float, default=4.0,
                   help="lowest wind speed, m/s (default 4)")
    p.add_argument("--v-max", type=_positive_float, default=24.0,
                   help="highest wind speed, m/s (default 24)")
    p.add_argument("--step", type=_positive_float, default=1.0,
                   help="wind speed step, m/s (default 1)")
    p.add_argument("--omega-ref", type=_positive_float, default=None,
                   help="rotor speed held above rated wind, rad/s "
                        "(default: the turbine's omega_rated, 4.6)")
    fmt = p.add_mutually_exclusive_group()
    fmt.add_argument("--csv", action="store_true",
                     help="CSV in SI units (W, N*m) on standard output")
    fmt.add_argument("--json", action="store_true",
                     help="JSON list of objects, one per wind speed, SI")
    p.set_defaults(func=_cmd_operating_points)
    return parser


def main(argv=None, out=None):
    """Run the command line; returns the exit status."""
    out = sys.stdout if out is None else out
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help(out)
        return 0
    try:
        args.func(args, out)
    except ValueError as err:
        print(f"windctl {args.command}: error: {err}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":      # pragma: no cover
    sys.exit(main())
