"""``windctl wind``: wind series (IEC 61400-1 turbulence) to CSV.

:func:`add_parsers` adds the command to the ``windctl`` parser.
"""

import argparse

from ..wind import TurbulenceParams, turbulent_wind
from ..wind.turbulence import MAX_MEAN
from .options import (add_dt, add_duration, add_seed, add_turbulence_class,
                      check_output_file, new_parser, positive_float)

__all__ = ["add_parsers", "cmd_wind"]


def cmd_wind(args, out):
    """``windctl wind turbulent``: an IEC turbulent hub-height wind
    series, written as CSV."""
    if args.mean > MAX_MEAN:
        raise ValueError(f"--mean {args.mean:g} m/s is above {MAX_MEAN:g} "
                         "m/s, the extreme 10-min mean of IEC 61400-1 (V_ref "
                         "of wind class I): no turbine faces such a mean")
    check_output_file(args.csv, "--csv")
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
    t, v = turbulent_wind(params, args.duration, args.dt, args.seed,
                          rotor_radius=radius, exact_sigma=args.exact_sigma,
                          rotor_filter=rotor_filter, stream=args.stream)
    try:
        with open(args.csv, "w", encoding="utf-8", newline="") as f:
            f.write("time (s),v (m/s)\n")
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


def add_parsers(subparsers):
    """Add ``wind`` (and its kind ``turbulent``) to the ``windctl``
    sub-parsers."""
    p = new_parser(subparsers, "wind",
                   help="generate wind series (IEC turbulence)")
    kinds = p.add_subparsers(dest="wind_command", metavar="KIND",
                             required=True)
    p = new_parser(
        kinds, "turbulent",
        help="IEC 61400-1 turbulent hub-height wind to CSV",
        description="Turbulent hub-height wind of IEC 61400-1 (Kaimal "
                    "spectrum, NTM or ETM) by the spectral representation "
                    "method (random phases, inverse FFT), written as CSV "
                    "columns time (s), v (m/s). The point record's std is "
                    "sigma1 unless --no-exact-sigma; point turbulence "
                    "unless --rotor-filter is given.")
    p.add_argument("--mean", type=positive_float, required=True,
                   help="mean wind speed at hub height, m/s")
    add_turbulence_class(p, "turbulence class A+, A, B or C", required=True)
    p.add_argument("--model", default="ntm",
                   help="ntm (normal, default) or etm (extreme)")
    p.add_argument("--hub-height", type=positive_float, default=60.0,
                   help="hub height, m (default 60: the IEC length scale "
                        "of any hub at 60 m or higher)")
    p.add_argument("--wind-class", default="I",
                   help="wind class I (default), II or III (used by etm)")
    add_seed(p, "random seed (integer >= 0): same seed and --mean, same "
                "series", required=True)
    add_duration(p, "duration, s", required=True)
    add_dt(p, required=True)
    p.add_argument("--rotor-filter", nargs="?", const="coherence",
                   default=None, metavar="coherence|first-order",
                   help="rotor-effective wind (needs --radius): coherence "
                        "(default) the disc average under the IEC "
                        "exponential coherence; first-order a low-pass "
                        "with time constant R/V")
    p.add_argument("--radius", type=positive_float, default=None,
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
                   help="output CSV file (columns time (s), v (m/s))")
    p.set_defaults(func=cmd_wind)
