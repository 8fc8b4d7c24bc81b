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
                [--zeta 0.7 --omega-n 0.6 --torque-law constant-power
                 --torque-zeta 0.7 --torque-omega-n 0.15] (baseline)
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

One module per family of commands adds its sub-parsers
(``add_parsers``): :mod:`windctl.cli.steady` (operating-points, schedule,
tune), :mod:`windctl.cli.runs` (run, reproduce), :mod:`windctl.cli.studies`
(envelope, sweep, compare) and :mod:`windctl.cli.wind` (wind); the options
they share are defined once in :mod:`windctl.cli.options`.  No option takes
an abbreviation (``--wind`` is not ``--wind-mean``).  The reference of every
command, ``docs/cli.md``, is generated from the parser
(:mod:`windctl.cli.reference`).

Every failure is one line on stderr and an exit status (:func:`run_guarded`;
the catalogue is ``docs/input-errors.md``); output paths and extensions are
checked before a run (:func:`check_output_file`, :func:`check_output_dir`).
"""

import argparse
import os
import signal
import sys
import threading
import warnings

from .._version import __version__
from ..control.discon import ControllerLibraryError
from . import runs, steady, studies, wind
from .options import check_output_dir, check_output_file

__all__ = ["main", "build_parser", "run_guarded", "check_output_file",
           "check_output_dir"]

#: The modules of the commands, in the order of ``windctl --help``.
COMMAND_MODULES = (steady, runs, studies, wind)


def build_parser():
    """The argument parser of the ``windctl`` command (for docs and tests).

    Returns
    -------
    parser : argparse.ArgumentParser
        No option of it or of its commands takes an abbreviation.
    """
    parser = argparse.ArgumentParser(
        prog="windctl", allow_abbrev=False,
        description="Control of variable-speed wind turbines "
                    "(Lafont et al. model-free control, with python-control).")
    parser.add_argument("--version", action="version",
                        version=f"windctl {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for module in COMMAND_MODULES:
        module.add_parsers(sub)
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
    ImportError           1     what to install (an optional package)
    ControllerLibraryErr  1     the library, the call and its message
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
    except (ImportError, ControllerLibraryError) as err:
        _error(command, err)    # an optional package missing (it says
        return 1                # what to install), a library that failed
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
    shown = warnings.formatwarning
    warnings.formatwarning = _warning_line(args.command)
    try:
        status = run_guarded(args.command, args.func, args, out)
    finally:
        warnings.formatwarning = shown
    if status == 130 and argv is None:
        _quiet_exit()
    return status


def _warning_line(command):
    """A warning as a user reads it: one line ``windctl COMMAND: warning:
    message``, without the source line Python prints (the pools' workers,
    forked inside the command, inherit it)."""
    def formatwarning(message, category, filename, lineno, line=None):
        text = " ".join(str(message).split())
        return f"windctl {command}: warning: {text}\n"
    return formatwarning


def _quiet_exit():
    """After Ctrl-C on the real command line: a second Ctrl-C while the
    interpreter joins the pools' threads at exit would print an "Exception
    ignored in <module 'threading'>" traceback; the command has said its
    one line, so further Ctrl-Cs are ignored until it has exited (130)."""
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.SIG_IGN)
