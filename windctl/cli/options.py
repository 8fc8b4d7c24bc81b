"""Options shared by several ``windctl`` commands, each defined once.

The argument types (:func:`positive_float`, :func:`positive_int`,
:func:`wind_speed`), the output-path checks made before any run
(:func:`check_output_file`, :func:`check_output_dir`) and one ``add_*``
function per shared option, which adds it to a command's parser:

========================  ====================================================
option                    commands
========================  ====================================================
``--turbine``             operating-points, schedule, tune, run, envelope
                          (repeatable), compare; a preset or a .toml file
``--engine``              run, reproduce, sweep, compare
``--dt``                  run, envelope, wind turbulent
``--duration``            run, reproduce, sweep, compare, wind turbulent
``--jobs``/``--scheduler``  reproduce (``--jobs`` only), sweep, compare
``--class``               run, compare, wind turbulent
``--seed``                run, wind turbulent
``--omega-ref``           operating-points, tune
``--zeta``/``--omega-n``  schedule, tune
baseline tuning           run (``--zeta``, ``--omega-n``, ``--torque-law``,
                          ``--torque-zeta``, ``--torque-omega-n``,
                          ``--schedule``, ``--wind-estimator``,
                          ``--estimator-gamma``, ``--torque-control``,
                          ``--tsr``)
``--csv``/``--json``      operating-points, schedule (a table on standard
                          output)
``--structure``           run, envelope, compare, modes
========================  ====================================================

Each ``add_*`` keeps the command's own default and help where they differ
(``schedule`` takes ``nrel-5mw`` by default, ``envelope`` several
turbines).
"""

import argparse
import dataclasses
import os
import tempfile

from .. import config
from ..config import ENGINES
from ..design.baseline import (BaselineParams, SCHEDULES, WIND_ESTIMATORS,
                               TORQUE_CONTROLS)
from ..design.schedule import TORQUE_LAWS
from ..model.steady import MAX_WIND_SPEED
from ..model.structure import STRUCTURES, PITCH_ACTUATORS
from ..model.turbine import load_turbine
from ..model.turbines import PRESETS

__all__ = ["positive_float", "positive_int", "wind_speed",
           "check_output_file", "check_output_dir", "new_parser",
           "add_turbine", "add_engine", "add_dt", "add_duration",
           "add_workers", "add_turbulence_class", "add_seed",
           "add_omega_ref", "add_pole_placement", "add_table_format",
           "BASELINE_TUNING", "add_baseline_tuning", "baseline_params",
           "add_structure", "structured_turbine"]


# ---- argument types --------------------------------------------------------

def positive_float(text):
    """Argument type: a finite number > 0.

    Raises
    ------
    argparse.ArgumentTypeError
        If `text` is not a number, or not finite and > 0.
    """
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not value > 0 or value == float("inf"):
        raise argparse.ArgumentTypeError(
            f"must be a finite number > 0, got {text!r}")
    return value


def nonnegative_float(text):
    """Argument type: a finite number >= 0.

    Raises
    ------
    argparse.ArgumentTypeError
    """
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not value >= 0 or value == float("inf"):
        raise argparse.ArgumentTypeError(
            f"must be a finite number >= 0, got {text!r}")
    return value


def wind_speed(text):
    """Argument type: a wind speed, m/s, > 0 and at most
    :data:`windctl.model.steady.MAX_WIND_SPEED`.

    Raises
    ------
    argparse.ArgumentTypeError
    """
    value = positive_float(text)
    if value > MAX_WIND_SPEED:
        raise argparse.ArgumentTypeError(
            f"must be <= {MAX_WIND_SPEED:g} m/s (beyond any turbine's "
            f"operating range), got {text!r}")
    return value


def positive_int(text):
    """Argument type: a whole number >= 1.

    Raises
    ------
    argparse.ArgumentTypeError
    """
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
    """Check, before a run, that a file can be written.

    Its folder exists (or, with `make_folder`, can be created by the
    writer), it is not a folder, and its extension is one of `extensions`
    (if given).  Nothing is left behind.

    Parameters
    ----------
    path : str
        The file.
    option : str
        The option that names it (``"--csv"``), for the message.
    extensions : collection of str, optional
        Allowed extensions, lower case with the dot (``(".csv",)``).
    make_folder : bool, optional
        The writer creates the missing folders (default False).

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
    """Check, before a run, that a folder exists or can be created, and is
    writable.

    Parameters
    ----------
    path : str
        The folder.
    option : str
        The option that names it (``"--out"``), for the message.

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


# ---- parsers and shared options --------------------------------------------

def new_parser(subparsers, name, **kwargs):
    """A command's parser: ``subparsers.add_parser(name, **kwargs)`` that
    takes no abbreviated option (``--wind`` is not ``--wind-mean``) and
    knows itself (``args.parser``, for the command's usage in errors).

    Returns
    -------
    parser : argparse.ArgumentParser
    """
    parser = subparsers.add_parser(name, allow_abbrev=False, **kwargs)
    parser.set_defaults(parser=parser)
    return parser


def add_turbine(parser, default=None, default_text=None, note=None,
                repeat=False, files=True):
    """``--turbine NAME|FILE.toml``: a preset or a TOML turbine file.

    Parameters
    ----------
    parser : argparse.ArgumentParser
    default : str, optional
        The value when not given (None: the command's own default).
    default_text : str, optional
        What the help says the default is (default: `default`).
    note : str, optional
        The command's own remark, after the accepted values (in
        parentheses, as ``"(the whole envelope)"``).
    repeat : bool, optional
        The option may be given several times (a list; default False).
    files : bool, optional
        A TOML file is taken too (default True; else presets only).
    """
    names = ", ".join(PRESETS)
    what = f"{names} or a TOML turbine file" if files else names
    text = (f"a turbine (repeat for more): {what}" if repeat
            else f"{what}")
    if note:
        text += f" {note}"
    shown = default if default_text is None else default_text
    if shown is not None:
        text += f"; default {shown}"
    parser.add_argument("--turbine", default=default,
                        action="append" if repeat else "store",
                        metavar="NAME|FILE.toml" if files else "NAME",
                        help=text)


def add_structure(parser, default="rigid", note=None):
    """``--structure rigid|drivetrain|tower|full``: the turbine's
    structural degrees of freedom (:data:`windctl.model.structure.STRUCTURES`)."""
    text = ("the turbine's structure: rigid (one mass), drivetrain "
            "(shaft torsion), tower (first fore-aft mode, thrust from the "
            "table's Ct) or full (both); the controllers then measure the "
            "generator speed")
    if note:
        text += f" {note}"
    if default is not None:
        text += f"; default {default}"
    parser.add_argument("--structure", choices=STRUCTURES, default=default,
                        help=text)
    parser.add_argument(
        "--pitch-actuator", choices=PITCH_ACTUATORS, default=None,
        help="the pitch actuator: ideal (the rotor sees the command) or "
             "second-order (natural frequency and damping from the turbine's "
             "structural data, inside its angle and rate limits; beta is then "
             "its angle, beta_cmd the command); default the turbine's own")


def structured_turbine(turbine, structure, pitch_actuator=None):
    """`turbine` (a name, a file or None) with `structure` and
    `pitch_actuator` (:data:`~windctl.model.structure.PITCH_ACTUATORS`):
    the turbine itself (unchanged, as given) when each is None or the one
    it has, else a :class:`~windctl.model.turbine.TurbineParams` with
    them.

    Raises
    ------
    ValueError
        If the turbine lacks the structure's parameters (the message names
        them, or the missing Ct table).
    """
    if structure is None and pitch_actuator is None:
        return turbine
    p = load_turbine(turbine)
    change = {k: v for k, v in (("structure", structure),
                                ("pitch_actuator", pitch_actuator))
              if v is not None and getattr(p, k) != v}
    if not change:
        return turbine
    try:
        return dataclasses.replace(p, **change)
    except ValueError as err:
        flags = " ".join(f"--{k.replace('_', '-')} {v}"
                         for k, v in change.items())
        raise ValueError(f"{flags} on {p.name}: {err}") from None


def add_engine(parser, name):
    """``--engine control|fast``, whose default is the config entry `name`
    (``run.engine`` for one run, ``study.engine`` for many)."""
    what = "one run" if name == "run.engine" else "many runs"
    parser.add_argument(
        "--engine", choices=ENGINES, default=None,
        help=f"control (python-control's input_output_response) or fast "
             f"(windctl's engine on the kernels, same samples to "
             f"round-off); default {config.defaults[name]} ({what}: "
             f"windctl.config {name})")


def add_dt(parser, default=None, default_text="0.05", required=False):
    """``--dt``: the sample period, s."""
    text = "sample period, s"
    if not required:
        text += f" (default {default_text})"
    parser.add_argument("--dt", type=positive_float, default=default,
                        required=required, help=text)


def add_duration(parser, help, default=None, required=False):
    """``--duration``: the length of a run, s, with the command's `help`."""
    parser.add_argument("--duration", type=positive_float, default=default,
                        required=required, help=help)


def add_workers(parser, default=None, default_text="one per core",
                scheduler=True):
    """``--jobs N`` worker processes and, with `scheduler`, the exclusive
    ``--scheduler ADDRESS`` of a Dask cluster."""
    group = parser.add_mutually_exclusive_group() if scheduler else parser
    group.add_argument("--jobs", type=positive_int, default=default,
                       help=f"worker processes (default: {default_text})"
                       if scheduler else
                       f"worker processes (default {default_text})")
    if scheduler:
        group.add_argument("--scheduler", metavar="ADDRESS",
                           help="run on a Dask cluster, e.g. "
                                "tcp://host:8786")


def add_turbulence_class(parser, help, default=None, required=False):
    """``--class``: the IEC turbulence class (``args.turbulence_class``)."""
    parser.add_argument("--class", dest="turbulence_class", default=default,
                        required=required, metavar="CLASS", help=help)


def add_seed(parser, help, required=False):
    """``--seed``: a wind seed, an integer."""
    parser.add_argument("--seed", type=int, default=None, required=required,
                        help=help)


def add_omega_ref(parser, help):
    """``--omega-ref``: the rotor speed held above rated wind, rad/s."""
    parser.add_argument("--omega-ref", type=positive_float, default=None,
                        help=help)


def add_pole_placement(parser, zeta=None, omega_n=None, what="closed-loop",
                       defaults=(0.7, 0.6)):
    """``--zeta`` and ``--omega-n``: the damping ratio and natural
    frequency of a pole placement (`zeta`, `omega_n` the values when not
    given; `defaults` those the help states)."""
    parser.add_argument("--zeta", type=positive_float, default=zeta,
                        help=f"{what} damping ratio (default "
                             f"{defaults[0]:g})")
    parser.add_argument("--omega-n", type=positive_float, default=omega_n,
                        help=f"{what} natural frequency, rad/s (default "
                             f"{defaults[1]:g})")


def add_table_format(parser, csv_help, json_help):
    """``--csv`` or ``--json`` (exclusive flags): the table on standard
    output as CSV or JSON instead of text."""
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--csv", action="store_true", help=csv_help)
    group.add_argument("--json", action="store_true", help=json_help)


#: The baseline's tuning options: (option, BaselineParams field).
BASELINE_TUNING = (("--zeta", "zeta"), ("--omega-n", "omega_n"),
                   ("--torque-law", "torque_law"),
                   ("--torque-zeta", "torque_zeta"),
                   ("--torque-omega-n", "torque_omega_n"),
                   ("--schedule", "schedule"),
                   ("--wind-estimator", "wind_estimator"),
                   ("--estimator-gamma", "estimator_gamma"),
                   ("--torque-control", "torque_control"),
                   ("--tsr", "tsr"))


def add_baseline_tuning(parser):
    """The baseline's tuning (:class:`windctl.design.baseline.BaselineParams`):
    ``--zeta`` and ``--omega-n`` of the pitch PI, ``--torque-law``,
    ``--torque-zeta`` and ``--torque-omega-n`` of the region-2.5 torque
    PI, ``--schedule``, ``--wind-estimator`` (and ``--estimator-gamma``),
    ``--torque-control`` and ``--tsr``; None when not given (the defaults of :class:`BaselineParams`,
    stated in the help).  Numbers must be finite and > 0 (NaN, inf, 0 and
    negative values are refused by the parser, one line and exit status
    2), the choices among theirs (:data:`~windctl.design.baseline.SCHEDULES`,
    :data:`~windctl.design.baseline.WIND_ESTIMATORS`,
    :data:`~windctl.design.baseline.TORQUE_CONTROLS`, the laws
    ``constant-power``, ``constant-torque``).
    :func:`baseline_params` makes the :class:`BaselineParams` (for
    ``baseline``, and for ``rosco``: the DISCON.IN that windctl writes,
    :func:`windctl.design.discon_in.rosco_envelope_control`)."""
    d = BaselineParams()
    group = parser.add_argument_group(
        "baseline tuning (--controller baseline; with --controller rosco "
        "the DISCON.IN that windctl writes from the baseline so tuned)")
    group.add_argument("--zeta", type=positive_float, default=None,
                       help=f"pitch PI: closed-loop damping ratio (default "
                            f"{d.zeta:g})")
    group.add_argument("--omega-n", type=positive_float, default=None,
                       help=f"pitch PI: closed-loop natural frequency, "
                            f"rad/s (default {d.omega_n:g})")
    group.add_argument("--torque-law", choices=TORQUE_LAWS, default=None,
                       help=f"region-3 torque law (default {d.torque_law})")
    group.add_argument("--torque-zeta", type=positive_float, default=None,
                       help=f"region-2.5 torque PI: closed-loop damping "
                            f"ratio (default {d.torque_zeta:g})")
    group.add_argument("--torque-omega-n", type=positive_float,
                       default=None,
                       help=f"region-2.5 torque PI: closed-loop natural "
                            f"frequency, rad/s (default "
                            f"{d.torque_omega_n:g})")
    group.add_argument("--schedule", choices=SCHEDULES, default=None,
                       help=f"pitch gain schedule: ROSCO's (its winds, a "
                            f"straight-line fit) or exact points (default "
                            f"{d.schedule})")
    group.add_argument("--wind-estimator", choices=WIND_ESTIMATORS,
                       default=None,
                       help=f"wind estimate: the filtered hub wind, "
                            f"ROSCO's extended Kalman filter (WE_Mode 2) or "
                            f"immersion and invariance estimator (WE_Mode "
                            f"1, with --estimator-gamma) (default "
                            f"{d.wind_estimator})")
    group.add_argument("--estimator-gamma", type=positive_float,
                       default=None,
                       help="adaption gain of --wind-estimator ii, m/rad "
                            "(ROSCO's WE_Gamma)")
    group.add_argument("--torque-control", choices=TORQUE_CONTROLS,
                       default=None,
                       help=f"torque law below rated: K omega^2 or ROSCO's "
                            f"TSR tracking (VS_ControlMode 2) (default "
                            f"{d.torque_control})")
    group.add_argument("--tsr", type=positive_float, default=None,
                       help="TSR that TSR tracking holds (default the "
                            "turbine's lambda_opt at fine pitch)")
    group.add_argument("--no-rosco-features", action="store_true",
                       help="without ROSCO's speed filter, peak shaving "
                            "and set-point smoothing (on by default, with "
                            "the values of ROSCO's toolbox and NREL-5MW "
                            "DISCON.IN): the measured speed, fine pitch "
                            "and the switching rule (BaselineParams.plain)")


def baseline_params(args, controller):
    """The :class:`BaselineParams` of the options of
    :func:`add_baseline_tuning`, or None if none is given.

    Parameters
    ----------
    args : argparse.Namespace
    controller : str
        The run's controller.

    Raises
    ------
    ValueError
        If an option is given with another controller than ``baseline``
        or ``rosco``.
    """
    given = {field: getattr(args, field.replace("-", "_"))
             for _, field in BASELINE_TUNING}
    given = {k: v for k, v in given.items() if v is not None}
    plain = getattr(args, "no_rosco_features", False)
    if not given and not plain:
        return None
    if controller not in ("baseline", "rosco"):
        option = ("--no-rosco-features" if plain else
                  next(o for o, f in BASELINE_TUNING if f in given))
        raise ValueError(f"{option} tunes the baseline: it needs "
                         f"--controller baseline (or rosco, with windctl's "
                         f"DISCON.IN), not {controller!r}")
    if plain:
        return BaselineParams.plain(**given)
    return BaselineParams(**given)
