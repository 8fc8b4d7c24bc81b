"""Bladed-style controller libraries (DISCON) as python-control blocks.

A turbine controller is commonly delivered as a shared library with the
Bladed "DISCON" interface: one call per sample,
``DISCON(avrSWAP, aviFAIL, accINFILE, avcOUTNAME, avcMSG)``, with a float32
exchange record ``avrSWAP`` that carries the measurements in and the
demands out, a parameter file (``DISCON.IN``), a root name for the
library's own output files and a message buffer.  ROSCO's compiled
controller (``libdiscon.so`` of the ``rosco`` package) is one.

:class:`ControllerLibrary` loads one library with :mod:`ctypes` and calls
it sample by sample; :func:`discon_controller` wraps it as a discrete-time
:class:`control.NonlinearIOSystem` with the signals of windctl's
full-envelope controller (inputs ``omega``, ``v``; outputs
:data:`DISCON_OUTPUTS`), so that it can take that controller's place in a
loop run by :func:`control.input_output_response`.

The record (0-based indices, as the Bladed interface and ROSCO use it):

====  ==========================================================  =====
 idx  entry                                                        unit
====  ==========================================================  =====
   0  status: 0 first call, 1 running, −1 last call
   1  time                                                         s
   2  sample period                                                s
   3  blade 1 pitch (32, 33: blades 2, 3)                          rad
   9  pitch actuator: 0 position (the only one supported here)
  13  shaft power                                                  W
  14  electrical power                                             W
  19  generator speed                                              rad/s
  20  rotor speed                                                  rad/s
  22  generator torque (high-speed shaft)                          N·m
  26  hub wind speed                                               m/s
  27  pitch control: 0 collective
  44  demanded collective pitch (output)                           rad
  46  demanded generator torque, high-speed shaft (output)         N·m
  48  length of the message buffer ``avcMSG``
  49  length of ``accINFILE`` (with its terminating NUL)
  50  length of ``avcOUTNAME`` (with its terminating NUL)
  59  rotor azimuth                                                rad
  60  number of blades
====  ==========================================================  =====

The record has :data:`RECORD_LENGTH` entries: ROSCO reads entries past
1000 (the extended interface) and copies 2000 to an external controller.

Units at the interface are windctl's: SI on the rotor (low-speed) shaft,
pitch in degrees.  The class converts with the gearbox ratio N: generator
speed N ω, generator torque T_g / N on the high-speed shaft; the torque
demand comes back multiplied by N.

One library file per instance: a controller library keeps its state in
static (Fortran ``SAVE``) variables, so two controllers loaded from the
same file in one process would share, and corrupt, one state.  Each
:class:`ControllerLibrary` therefore copies the file into its own
temporary directory and loads the copy; the directory (which also
receives the library's own output files) is removed when the instance is
closed or garbage collected.  The original file is loaded once per
process, never called, only so that the libraries it depends on (e.g.
ROSCO's ``libgfortran`` in ``rosco.libs/``, found through the original's
relative run path) are resolved for the copies.

Failures: ``aviFAIL < 0`` raises :class:`ControllerLibraryError` naming
the library, the call (time and status) and the library's message;
``aviFAIL > 0`` issues the message as a :class:`ControllerLibraryWarning`.
A compiled library may also stop the whole process on an error it does
not catch (a Fortran runtime error on a file it cannot open); the files
it is known to read are therefore checked beforehand, and with
``probe=True`` the first call is tried in a child process first, so that
such an abort is reported as an exception.

A library may print to the process's standard output (ROSCO prints a
banner on its first call and, with ``LoggingLevel`` > 0, a status line
every 10 s of simulated time and writes ``.dbg`` files, here into the
instance's directory); it writes through its own buffers, not Python's.
"""

import ctypes
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import warnings
import weakref
from dataclasses import dataclass, field

import numpy as np
import control as ct

from .._checks import check_positive, check_int, check_real
from ..model.turbine import load_turbine

__all__ = ["RECORD_LENGTH", "MESSAGE_LENGTH", "DISCON_OUTPUTS",
           "MODE_PITCH_MARGIN", "ControllerLibraryError",
           "ControllerLibraryWarning", "ControllerLibrary",
           "discon_controller", "read_discon_in", "edit_discon_in",
           "format_discon_value", "rosco_library_path",
           "rosco_test_case", "rosco_discon_in", "check_discon_turbine",
           "DisconControl", "rosco_control", "rosco_example_for"]

#: Entries of the ``avrSWAP`` record (float32).
RECORD_LENGTH = 3000

#: Bytes of the message buffer ``avcMSG`` (with its terminating NUL).
MESSAGE_LENGTH = 1025

#: Outputs of :func:`discon_controller` (those of windctl's full-envelope
#: controller).
DISCON_OUTPUTS = ("Tg", "beta", "omega_ref", "mode")

# record entries, 0-based
_STATUS, _TIME, _DT, _PITCH1 = 0, 1, 2, 3
_PITCH_ACTUATOR, _SHAFT_POWER, _ELECTRICAL_POWER = 9, 13, 14
_GEN_SPEED, _ROTOR_SPEED, _GEN_TORQUE, _WIND = 19, 20, 22, 26
_PITCH_CONTROL, _PITCH2, _PITCH3 = 27, 32, 33
_PITCH_DEMAND, _TORQUE_DEMAND = 44, 46
_MSG_LEN, _INFILE_LEN, _OUTNAME_LEN = 48, 49, 50
_AZIMUTH, _BLADES = 59, 60

#: Files that ROSCO reads: key -> (mode key, the mode value from which on
#: it is read, relative to the DISCON.IN's directory (else to the working
#: directory)).  A missing one stops ROSCO with a Fortran runtime error.
_ROSCO_FILES = {"PerfFileName": ("WE_Mode", 1, True),
                "OL_Filename": ("OL_Mode", 1, True),
                "DLL_FileName": ("Ext_Mode", 1, False)}

#: Difference of sample periods accepted as equal (s).
_DT_TOLERANCE = 1e-9

#: Pitch demand above the fine pitch (deg) from which ``mode`` is 1.
MODE_PITCH_MARGIN = 0.01


class ControllerLibraryError(RuntimeError):
    """A controller library reported a failure (``aviFAIL < 0``), or could
    not run.

    Attributes
    ----------
    library : str
        Path of the library file (the original, not the private copy).
    time : float or None
        Time of the failed call (s), None outside a call.
    status : int or None
        The call's status entry (0 first, 1 running, −1 last).
    message : str
        The library's own message.
    """

    def __init__(self, library, message, time=None, status=None):
        self.library, self.message = library, message
        self.time, self.status = time, status
        where = ("" if time is None else
                 f" in the call at t = {time:.6g} s (status {status})")
        super().__init__(f"controller library {library!r} failed{where}: "
                         f"{message}")


class ControllerLibraryWarning(UserWarning):
    """A controller library's message with ``aviFAIL > 0``."""


# ---------------------------------------------------------------- DISCON.IN

_INT = re.compile(r"[+-]?\d+$")


def _number(token):
    """An int or a float from one token, or None."""
    if _INT.match(token):
        return int(token)
    try:
        return float(token.replace("d", "e").replace("D", "e"))
    except ValueError:
        return None


def _parse_value(text):
    """The value of one entry: a quoted string, a number or an array.

    Returns None if the text is neither."""
    text = text.strip()
    if text.startswith('"'):
        end = text.find('"', 1)
        return None if end < 0 else text[1:end]
    numbers = [_number(tok) for tok in text.split()]
    if not numbers or any(x is None for x in numbers):
        return None
    if len(numbers) == 1:
        return numbers[0]
    if all(isinstance(x, int) for x in numbers):
        return np.array(numbers, dtype=int)
    return np.array(numbers, dtype=float)


def read_discon_in(path):
    """The named values of a controller parameter file (``DISCON.IN``).

    Each entry is a line ``value(s) ! Name - description`` (ROSCO's
    format): the value is a number, an array of numbers (separated by
    blanks) or a quoted string; lines that start with ``!`` and blank
    lines are comments.  The first entry of a name is kept.

    Parameters
    ----------
    path : str or path-like

    Returns
    -------
    values : dict
        By name as in the file (e.g. ``"VS_Rgn2K"``): an int, a float, a
        1-D ndarray (int or float) or a str.  The file's units (ROSCO's:
        radians, generator shaft).

    Raises
    ------
    FileNotFoundError
        If there is no such file.
    ValueError
        If a line has values but no ``! Name``, a value that is neither a
        number nor a quoted string, or the file has no entry at all.

    Examples
    --------
    >>> import os, tempfile
    >>> tmp = tempfile.TemporaryDirectory()
    >>> f = os.path.join(tmp.name, "DISCON.IN")
    >>> with open(f, "w") as fh:
    ...     _ = fh.write('! header\\n2.31055e+00  ! VS_Rgn2K - gain\\n'
    ...                  '0.1 0.2   ! PC_GS_angles - schedule\\n'
    ...                  '"Cp.txt"  ! PerfFileName - table\\n')
    >>> v = read_discon_in(f)
    >>> v["VS_Rgn2K"], v["PC_GS_angles"].tolist(), v["PerfFileName"]
    (2.31055, [0.1, 0.2], 'Cp.txt')
    >>> tmp.cleanup()
    """
    path = os.fspath(path)
    if not os.path.isfile(path):
        raise FileNotFoundError(f"DISCON.IN {path!r} does not exist")
    values = {}
    with open(path, encoding="utf-8", errors="replace") as fh:
        for number, line in enumerate(fh, start=1):
            entry = _parse_line(path, number, line)
            if entry is not None and entry[0] not in values:
                values[entry[0]] = entry[1]
    if not values:
        raise ValueError(f"DISCON.IN {path!r} has no entry 'value ! Name'")
    return values


def _parse_line(path, number, line):
    """(name, value) of one line, None for a comment or a blank line."""
    text = line.strip()
    if not text or text.startswith("!"):
        return None
    head, bang, comment = _split_comment(text)
    name = comment.split()[0] if comment.split() else ""
    if not bang or not name:
        raise ValueError(f"DISCON.IN {path!r}, line {number}: {text[:40]!r} "
                         f"has no '! Name' after its value")
    value = _parse_value(head)
    if value is None:
        raise ValueError(f"DISCON.IN {path!r}, line {number}: {name} = "
                         f"{head.strip()[:40]!r} is not a number, an array "
                         f"of numbers or a quoted string")
    return name, value


def _split_comment(text):
    """(value part, "!" or "", name and description) of one line; a "!"
    inside a quoted string does not count."""
    quoted = False
    for i, ch in enumerate(text):
        if ch == '"':
            quoted = not quoted
        elif ch == "!" and not quoted:
            return text[:i], "!", text[i + 1:]
    return text, "", ""


def _try_read(path):
    """The values of `path`, or {} if it is not in DISCON.IN format (the
    library may read another format; it will judge)."""
    try:
        return read_discon_in(path)
    except ValueError:
        return {}


def _check_discon_in(infile, values, dt):
    """Refuse a sample period that differs from the file's ``DT`` and a
    missing file that ROSCO would read."""
    if "DT" in values:
        file_dt = check_real(f"DT of DISCON.IN {infile!r}", values["DT"])
        if abs(file_dt - dt) > _DT_TOLERANCE:
            raise ValueError(f"dt = {dt:g} s differs from DT = {file_dt:g} s "
                             f"of DISCON.IN {infile!r}: they must be equal")
    for key, (mode, first, beside) in _ROSCO_FILES.items():
        name = values.get(key)
        on = values.get(mode, first)
        if not isinstance(name, str) or not isinstance(on, (int, float)) \
                or on < first:
            continue
        target = os.path.abspath(os.path.join(
            os.path.dirname(infile) if beside else os.getcwd(), name))
        if not os.path.isfile(target):
            raise FileNotFoundError(
                f"{key} = {name!r} of DISCON.IN {infile!r} does not exist "
                f"(looked for {target!r}; it is read when {mode} >= {first})")


# ---------------------------------------------------------------- loading

_ANCHORS = {}          # realpath of an original library -> its CDLL

#: Environment variable of the gfortran runtime that makes its standard
#: output unbuffered.  A Fortran library (ROSCO's) prints its banner and
#: its warnings about the parameter file there at the first call; buffered,
#: they would reach the terminal only when the process ends, far from the
#: run.  Unbuffered, :class:`ControllerLibrary` keeps them in its
#: ``console`` instead of the user's output.
_FORTRAN_UNBUFFERED = "GFORTRAN_UNBUFFERED_PRECONNECTED"


def _cdll(path):
    """``ctypes.CDLL(path)``, with the gfortran runtime's standard output
    unbuffered (read by the runtime when it is first loaded)."""
    os.environ.setdefault(_FORTRAN_UNBUFFERED, "y")
    return ctypes.CDLL(path)


def _console(call):
    """Run `call()` with the process's standard output (file descriptor 1)
    sent to a temporary file: (its result, what was written there)."""
    try:
        sys.stdout.flush()
    except (AttributeError, ValueError, OSError):
        pass
    try:
        saved = os.dup(1)
    except OSError:                     # no file descriptor 1
        return call(), ""
    with tempfile.TemporaryFile() as f:
        os.dup2(f.fileno(), 1)
        try:
            result = call()
        finally:
            os.dup2(saved, 1)
            os.close(saved)
        f.seek(0)
        text = f.read().decode("utf-8", "replace")
    return result, text


def _check_library_file(library):
    """The absolute path of `library` after checking it is a file that
    loads and has a DISCON function (loads it once as the anchor)."""
    path = os.path.abspath(os.fspath(library))
    if not os.path.isfile(path):
        raise FileNotFoundError(f"controller library {path!r} does not "
                                f"exist")
    real = os.path.realpath(path)
    if real not in _ANCHORS:
        try:
            lib = _cdll(real)
        except OSError as exc:
            raise ValueError(f"controller library {path!r} is not a "
                             f"shared library that loads: {exc}") from None
        if not hasattr(lib, "DISCON"):
            raise ValueError(f"controller library {path!r} has no DISCON "
                             f"function: not a Bladed-style controller")
        _ANCHORS[real] = lib
    return path


def _load_copy(path, directory):
    """Copy the library into `directory` and load the copy: (CDLL, DISCON
    function)."""
    copy = os.path.join(directory, os.path.basename(path))
    shutil.copy2(path, copy)
    lib = _cdll(copy)
    fn = lib.DISCON
    fn.restype = None
    fn.argtypes = [ctypes.POINTER(ctypes.c_float),
                   ctypes.POINTER(ctypes.c_int), ctypes.c_char_p,
                   ctypes.c_char_p, ctypes.c_char_p]
    return lib, fn


def _unload(lib):
    """Unload a library loaded by :func:`ctypes.CDLL` (best effort)."""
    import _ctypes
    close = getattr(_ctypes, "dlclose", None) or getattr(
        _ctypes, "FreeLibrary", None)
    if close is not None and lib is not None:
        try:
            close(lib._handle)
        except OSError:
            pass


def _release(state):
    """Unload the copy and remove the instance's directory."""
    _unload(state.pop("lib", None))
    state.pop("fn", None)
    directory = state.pop("directory", None)
    if directory:
        shutil.rmtree(directory, ignore_errors=True)


_PROBE = r"""
import ctypes, sys
lib, infile, outname, recfile, resfile = sys.argv[1:6]
raw = open(recfile, "rb").read()
rec = (ctypes.c_float * (len(raw) // 4)).from_buffer_copy(raw)
fail, msg = ctypes.c_int(0), ctypes.create_string_buffer(int(rec[48]))
fn = ctypes.CDLL(lib).DISCON
fn.restype = None
fn(rec, ctypes.byref(fail), infile.encode(), outname.encode(), msg)
with open(resfile, "w") as fh:
    fh.write("%d\n%s" % (fail.value, " ".join(msg.raw.replace(
        b"\0", b"").decode("utf-8", "replace").split())))
"""


def _message_text(raw):
    """The library's message on one line: NUL bytes (a C string's end, or
    one embedded in a Fortran string) dropped, blanks collapsed."""
    return " ".join(raw.replace(b"\0", b"").decode("utf-8",
                                                    "replace").split())


# ---------------------------------------------------------------- the class

def _check_measurements(t, omega, v, Tg, beta):
    """Refuse a non-finite measurement (named, with the time)."""
    for name, value in (("omega", omega), ("v", v), ("Tg", Tg),
                        ("beta", beta)):
        if not math.isfinite(value):
            raise ValueError(f"{name} = {value!r} at t = {t:.6g} s: the "
                             f"measurements must be finite")


class ControllerLibrary:
    """One Bladed-style controller library, called sample by sample.

    Parameters
    ----------
    library : str or path-like
        The shared library (``.so``, ``.dll``, ``.dylib``) with a
        ``DISCON`` function.  It is copied: this instance calls its own
        copy (see the module).
    infile : str or path-like
        Its parameter file (``DISCON.IN``), passed as ``accINFILE``
        (absolute path).
    dt : float
        Sample period (s), record entry 2.  If the file states a ``DT``,
        they must be equal.
    gearbox_ratio : float, optional
        N (≥ 1 for a speed-up gearbox); default the file's
        ``WE_GearboxRatio``.
    generator_efficiency : float, optional
        η for the electrical power η T_g ω; default the file's
        ``VS_GenEff`` / 100, else 1.
    n_blades : int
        Record entry 60, default 3.
    probe : bool
        Try the first call in a child process at construction (default
        True): the library's refusal of its parameter file, and an abort
        of the library, are raised here as :class:`ControllerLibraryError`
        instead of at the first sample (an abort would end this process).

    Attributes
    ----------
    library, infile : str
        Absolute paths of the original library and of the parameter file.
    values : dict
        :func:`read_discon_in` of the parameter file ({} if it is not in
        that format).
    dt, gearbox_ratio, generator_efficiency : float
    calls : int
        Calls made on the current copy.
    time : float or None
        Time of the last call.
    console : str
        What the library printed on its standard output at its first and
        last calls (ROSCO: its banner and its notes on the parameter
        file), kept here instead of the user's output.

    Raises
    ------
    FileNotFoundError
        If the library, the parameter file or a file it names that ROSCO
        reads (``PerfFileName`` with ``WE_Mode`` > 0, ...) does not exist.
    ValueError
        If the library does not load or has no ``DISCON``, dt is not
        positive or differs from the file's ``DT``, or the gearbox ratio
        is neither given nor in the file.
    ControllerLibraryError
        With ``probe=True``, if the first call fails (the library's
        message) or aborts its process (its error output).

    Examples
    --------
    >>> import tempfile
    >>> tmp = tempfile.TemporaryDirectory()
    >>> infile = rosco_discon_in(tmp.name, LoggingLevel=0)  # doctest: +SKIP
    >>> with ControllerLibrary(rosco_library_path(), infile,
    ...                        0.05) as c:                  # doctest: +SKIP
    ...     tg, beta = c.step(0.0, 0.9, 8.0, 2.0e6, 0.0)
    ...     tg, beta = c.step(0.05, 0.9, 8.0, tg, beta)
    ...     c.calls
    2
    >>> tmp.cleanup()
    """

    def __init__(self, library, infile, dt, gearbox_ratio=None,
                 generator_efficiency=None, n_blades=3, probe=True):
        self.library = _check_library_file(library)
        self.infile = os.path.abspath(os.fspath(infile))
        self.dt = check_positive("dt", dt)
        if not os.path.isfile(self.infile):
            raise FileNotFoundError(f"DISCON.IN {self.infile!r} does not "
                                    f"exist")
        self.values = _try_read(self.infile)
        _check_discon_in(self.infile, self.values, self.dt)
        self.gearbox_ratio = self._gearbox_ratio(gearbox_ratio)
        self.generator_efficiency = self._efficiency(generator_efficiency)
        self.n_blades = check_int("n_blades", n_blades, minimum=1)
        self._state = {}
        self._finalizer = None
        self._open()
        if probe:
            self._probe()

    # -- set-up
    def _gearbox_ratio(self, value):
        if value is None:
            value = self.values.get("WE_GearboxRatio")
            if value is None:
                raise ValueError(f"gearbox_ratio is not given and DISCON.IN "
                                 f"{self.infile!r} has no WE_GearboxRatio")
        return check_positive("gearbox_ratio", value)

    def _efficiency(self, value):
        if value is None:
            value = self.values.get("VS_GenEff", 100.0) / 100.0
        value = check_positive("generator_efficiency", value)
        if value > 1:
            raise ValueError(f"generator_efficiency must be in (0, 1], got "
                             f"{value!r}")
        return value

    def _open(self):
        """A fresh copy of the library in a fresh directory."""
        directory = tempfile.mkdtemp(prefix="windctl-discon-")
        state = self._state = {"directory": directory}
        self._finalizer = weakref.finalize(self, _release, state)
        state["lib"], state["fn"] = _load_copy(self.library, directory)
        self._infile = self.infile.encode()
        self._outname = os.path.join(directory, "discon.SrvD").encode()
        self._record = np.zeros(RECORD_LENGTH, dtype=np.float32)
        self._pointer = self._record.ctypes.data_as(
            ctypes.POINTER(ctypes.c_float))
        self._fail = ctypes.c_int(0)
        self._message = ctypes.create_string_buffer(MESSAGE_LENGTH)
        self.calls, self.time, self._azimuth = 0, None, 0.0
        self.console = ""
        self._finished = self._failed = False

    def _probe(self):
        """The first call, on a neutral record (rotor speed 1 rad/s, wind
        10 m/s, zero torque and pitch, as ROSCO's own Python interface
        sends), in a child process."""
        directory = self._state["directory"]
        probe_dir = tempfile.mkdtemp(prefix="probe-", dir=directory)
        try:
            outname = os.path.join(probe_dir, "probe.SrvD")
            self._fill(0, 0.0, 1.0, 10.0, 0.0, 0.0, None)
            self._record[_OUTNAME_LEN] = len(outname.encode()) + 1
            rec, res = (os.path.join(probe_dir, n) for n in ("rec", "res"))
            self._record.tofile(rec)
            args = [sys.executable, "-c", _PROBE, self.library, self.infile,
                    outname, rec, res]
            done = subprocess.run(args, capture_output=True, cwd=probe_dir,
                                  timeout=120)
            if done.returncode != 0 or not os.path.isfile(res):
                err = done.stderr.decode("utf-8", "replace").strip()
                last = err.splitlines()[-1] if err else "(no message)"
                raise ControllerLibraryError(
                    self.library, f"its first call ended the process (exit "
                    f"code {done.returncode}): {last}", 0.0, 0)
            with open(res, encoding="utf-8") as fh:
                code, _, msg = fh.read().partition("\n")
            if int(code) < 0:
                raise ControllerLibraryError(self.library, msg, 0.0, 0)
        finally:
            self._record[:] = 0.0
            shutil.rmtree(probe_dir, ignore_errors=True)

    # -- calls
    def _fill(self, status, t, omega, v, tg, beta, extra):
        """Write the measurements (windctl units) into the record."""
        r, n = self._record, self.gearbox_ratio
        pitch = math.radians(beta)
        r[_STATUS], r[_TIME], r[_DT] = status, t, self.dt
        r[_PITCH1] = r[_PITCH2] = r[_PITCH3] = pitch
        r[_PITCH_ACTUATOR] = r[_PITCH_CONTROL] = 0.0
        r[_SHAFT_POWER] = tg * omega
        r[_ELECTRICAL_POWER] = self.generator_efficiency * tg * omega
        r[_GEN_SPEED], r[_ROTOR_SPEED] = n * omega, omega
        r[_GEN_TORQUE], r[_WIND] = tg / n, v
        r[_MSG_LEN] = MESSAGE_LENGTH
        r[_INFILE_LEN] = len(self._infile) + 1
        r[_OUTNAME_LEN] = len(self._outname) + 1
        r[_AZIMUTH], r[_BLADES] = self._azimuth, self.n_blades
        for index, value in (extra or {}).items():
            r[check_int("record index", index, 0, RECORD_LENGTH - 1)] = value

    def _call(self, status, t):
        """One DISCON call on the filled record; raise or warn on aviFAIL."""
        if "fn" not in self._state:
            raise ControllerLibraryError(self.library, "it is closed", t,
                                         status)
        self._fail.value = 0
        ctypes.memset(self._message, 0, MESSAGE_LENGTH)

        def call():
            self._state["fn"](self._pointer, ctypes.byref(self._fail),
                              self._infile, self._outname, self._message)
        if status == 1:
            call()
        else:                   # the first and last calls print
            _, text = _console(call)
            self.console += text
        self.calls += 1
        self.time = t
        code = self._fail.value
        if code != 0:
            msg = _message_text(self._message.raw)
            if code < 0:
                self._failed = True
                raise ControllerLibraryError(self.library, msg, t, status)
            warnings.warn(f"controller library {self.library!r} at t = "
                          f"{t:.6g} s: {msg}", ControllerLibraryWarning,
                          stacklevel=3)

    def _demands(self):
        """(T_g demand on the rotor shaft in N·m, pitch demand in deg)."""
        r = self._record
        return (float(r[_TORQUE_DEMAND]) * self.gearbox_ratio,
                math.degrees(float(r[_PITCH_DEMAND])))

    def _check_running(self, t):
        if self._failed or self._finished:
            why = "failed" if self._failed else "finished"
            raise ControllerLibraryError(
                self.library, f"it has {why}; reset() or a new instance "
                f"starts a new run", t, None)
        if self.time is not None and not t > self.time:
            raise ValueError(f"t = {t!r} s must be later than the last call's "
                             f"t = {self.time!r} s")

    def step(self, t, omega, v, Tg, beta, extra=None):
        """Call the library for one sample.

        The first call of a run has status 0, the others status 1.

        Parameters
        ----------
        t : float
            Time (s), later than the previous call's.
        omega : float
            Measured rotor speed (rad/s).
        v : float
            Hub wind speed (m/s).
        Tg : float
            Measured generator torque on the rotor shaft (N·m): the applied
            demand.
        beta : float
            Measured (collective) blade pitch (deg).
        extra : dict, optional
            Further record entries {0-based index: value}, written last
            (e.g. 23, the yaw error in rad).

        Returns
        -------
        Tg_demand : float
            Generator torque demand on the rotor shaft (N·m).
        beta_demand : float
            Collective pitch demand (deg).

        Raises
        ------
        ControllerLibraryError
            If the library reports a failure (its message, the time) or
            returns a non-finite demand, or the run has failed, finished or
            been closed.
        ValueError
            If t is not later than the previous call's, or a measurement
            is not finite.
        """
        t = check_real("t", t)
        self._check_running(t)
        _check_measurements(t, omega, v, Tg, beta)
        status = 0 if self.calls == 0 else 1
        if status:
            self._azimuth = (self._azimuth + omega * self.dt) % (2 * math.pi)
        self._fill(status, t, omega, v, Tg, beta, extra)
        self._call(status, t)
        tg, beta = self._demands()
        if not (math.isfinite(tg) and math.isfinite(beta)):
            self._failed = True
            raise ControllerLibraryError(
                self.library, f"it returned a non-finite demand (T_g = "
                f"{tg!r} N·m, pitch = {beta!r} deg)", t, status)
        return tg, beta

    def finish(self, t, omega, v, Tg, beta):
        """The last call of a run (status −1): the library closes its
        files.  Returns the demands left in the record (a library need not
        compute them on the last call).  Nothing is called if the run has
        not started."""
        t = check_real("t", t)
        self._check_running(t)
        if self.calls == 0:
            self._finished = True
            return self._demands()
        self._fill(-1, t, omega, v, Tg, beta, None)
        self._finished = True
        self._call(-1, t)
        return self._demands()

    def reset(self):
        """Start a new run on a fresh copy of the library (the current copy
        is finished and closed)."""
        self.close()
        self._open()

    def close(self):
        """Finish the run (a last call, status −1, on the last record, if
        the run started and did not fail or finish), unload the copy and
        remove its directory.  Idempotent."""
        if "fn" in self._state and self.calls and not (
                self._failed or self._finished):
            self._record[_STATUS] = -1
            self._finished = True
            try:
                self._call(-1, self.time)
            finally:
                self._finalizer()
        elif self._finalizer is not None:
            self._finalizer()

    @property
    def fine_pitch(self):
        """The file's fine pitch ``PC_FinePit`` (deg), else 0."""
        return _file_default(self.values, "PC_FinePit", 180 / math.pi, 0.0)

    @property
    def speed_reference(self):
        """The file's rated generator speed ``PC_RefSpd`` on the rotor
        shaft (rad/s), else 0: the library does not return its speed
        reference."""
        return _file_default(self.values, "PC_RefSpd",
                             1 / self.gearbox_ratio, 0.0)

    @property
    def closed(self):
        """True once the copy is unloaded."""
        return "fn" not in self._state

    @property
    def record(self):
        """A copy of the record after the last call (float32)."""
        return self._record.copy()

    @property
    def root_name(self):
        """The root of the files the library writes (``avcOUTNAME``
        without its extension, in the instance's directory: ROSCO's
        ``<root_name>.RO.dbg`` with ``LoggingLevel`` > 0); they are removed
        with the instance at :meth:`close`."""
        return os.path.splitext(self._outname.decode())[0]

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __repr__(self):
        if not hasattr(self, "_state"):
            return "ControllerLibrary(<not loaded>)"
        state = "closed" if self.closed else f"{self.calls} calls"
        return (f"ControllerLibrary({os.path.basename(self.library)!r}, "
                f"{os.path.basename(self.infile)!r}, dt={self.dt:g}, "
                f"{state})")


# ---------------------------------------------------------------- the block

def _file_default(values, key, scale, default):
    value = values.get(key)
    return default if not isinstance(value, (int, float)) else value * scale


def discon_controller(controller, omega0, tg0, beta0, fine_pitch=None,
                      omega_ref=None, name="controller"):
    """A controller library as a discrete-time python-control block.

    The block has the signals of windctl's full-envelope controller, so it
    can replace it in the envelope loop.  Its state is the demand it
    holds, ``[T_g, β]``; the library's own state stays inside the library.

    One sample, at t_k: the outputs are the held demands x_k; the update
    calls the library once with the measurements at t_k — rotor speed
    ω_k, wind v_k, and the applied demands x_k as measured torque and
    pitch — and holds its new demands as x_{k+1}, applied from t_{k+1}.
    The output function does not call the library (python-control calls
    it several times per sample, with provisional inputs); the update is
    called once per sample.  So the loop has one sample of computation
    delay: a digital controller that samples at t_k and acts at the next
    sample.  (OpenFAST's ServoDyn also calls the library in its state
    update, for t_{k+1} with its inputs extrapolated to t_{k+1}; ROSCO's
    own one-mass simulator applies the demand from the sample it was
    computed at.  A stateful library cannot be called with provisional
    inputs, so a block without that delay would need the plant's
    prediction of ω_{k+1}.)  Steady states do not depend on the delay.

    A new run (an update at a time not later than the last call) starts
    on a fresh copy of the library (:meth:`ControllerLibrary.reset`); the
    block cannot be linearised (its state is inside the library).

    Parameters
    ----------
    controller : ControllerLibrary
        Not yet called; its ``dt`` is the block's sample period.
    omega0, tg0, beta0 : float
        The steady point it starts from (rad/s, N·m on the rotor shaft,
        deg): ``tg0``, ``beta0`` are the demands held at t_0.  (``omega0``
        is checked only: the library's own state starts at its first call.)
    fine_pitch : float, optional
        Pitch (deg) above which ``mode`` is 1; default the file's
        ``PC_FinePit`` (rad), else 0.
    omega_ref : float, optional
        The ``omega_ref`` output (rad/s, rotor shaft): the library does not
        return its speed reference; default the file's ``PC_RefSpd`` / N,
        else 0.
    name : str

    Returns
    -------
    sys : control.NonlinearIOSystem
        Inputs ``omega`` (rad/s) and ``v`` (m/s); outputs
        :data:`DISCON_OUTPUTS` (T_g demand in N·m on the rotor shaft, β
        demand in deg, `omega_ref`, 1 when the pitch demand is more than
        0.01° above the fine pitch); ``sys.windctl_x0`` its initial state,
        ``sys.windctl_library`` the controller.

    Raises
    ------
    TypeError
        If `controller` is not a :class:`ControllerLibrary`.
    ValueError
        If it has been called already, or a start value is not finite.

    Examples
    --------
    >>> import tempfile
    >>> tmp = tempfile.TemporaryDirectory()
    >>> infile = rosco_discon_in(tmp.name)                # doctest: +SKIP
    >>> c = ControllerLibrary(rosco_library_path(), infile,
    ...                       0.05)                          # doctest: +SKIP
    >>> sys = discon_controller(c, 1.0, 2.0e6, 0.0)      # doctest: +SKIP
    >>> sys.input_labels, sys.output_labels              # doctest: +SKIP
    (['omega', 'v'], ['Tg', 'beta', 'omega_ref', 'mode'])
    >>> c.close(); tmp.cleanup()                         # doctest: +SKIP
    """
    if not isinstance(controller, ControllerLibrary):
        raise TypeError(f"controller must be a ControllerLibrary, got "
                        f"{type(controller).__name__}")
    if controller.calls:
        raise ValueError(f"controller has been called {controller.calls} "
                         f"times: give one that has not started")
    check_real("omega0", omega0)
    x0 = np.array([check_real("tg0", tg0), check_real("beta0", beta0)])
    fine = (controller.fine_pitch if fine_pitch is None
            else check_real("fine_pitch", fine_pitch))
    w_ref = (controller.speed_reference if omega_ref is None
             else check_real("omega_ref", omega_ref))
    dt = controller.dt

    def updfcn(t, x, u, params):
        t = float(t)
        if controller.closed or (controller.time is not None
                                 and t <= controller.time):
            controller.reset()                   # a new run
        elif controller.time is not None and \
                abs(t - controller.time - dt) > 1e-6 * dt:
            raise ValueError(f"{name}: update at t = {t!r} s, the next "
                             f"sample is t = {controller.time + dt!r} s")
        return np.array(controller.step(t, float(u[0]), float(u[1]),
                                        float(x[0]), float(x[1])))

    def outfcn(t, x, u, params):
        return np.array([x[0], x[1], w_ref,
                         float(x[1] > fine + MODE_PITCH_MARGIN)])

    sys = ct.nlsys(updfcn, outfcn, inputs=["omega", "v"],
                   outputs=list(DISCON_OUTPUTS), states=["Tg", "beta"],
                   dt=dt, name=name)
    sys.windctl_x0 = x0
    sys.windctl_library = controller
    return sys


# ---------------------------------------------------------------- ROSCO

_ROSCO_MISSING = ("the rosco package is not installed: pip install "
                  "--no-deps rosco (its compiled controller and examples)")


def rosco_library_path():
    """Path of ROSCO's compiled controller (``libdiscon``) of the installed
    ``rosco`` package.

    Raises
    ------
    ModuleNotFoundError
        If ``rosco`` is not installed (the message says what to install).
    FileNotFoundError
        If the package has no compiled library.

    Examples
    --------
    >>> os.path.basename(rosco_library_path())  # doctest: +SKIP
    'libdiscon.so'
    """
    try:
        import rosco
    except ImportError:
        raise ModuleNotFoundError(_ROSCO_MISSING, name="rosco") from None
    paths = list(getattr(rosco, "lib_path", []))
    for path in paths:
        if os.path.isfile(path):
            return path
    raise FileNotFoundError("the rosco package has no compiled controller; "
                            "looked in " + ", ".join(map(repr, paths)))


def _rosco_examples():
    from importlib import metadata
    try:
        dist = metadata.distribution("rosco")
    except metadata.PackageNotFoundError:
        raise ModuleNotFoundError(_ROSCO_MISSING, name="rosco") from None
    return os.fspath(dist.locate_file(os.path.join("Examples",
                                                   "Test_Cases")))


def rosco_test_case(turbine="NREL-5MW"):
    """Directory of one of ROSCO's example turbines (its ``DISCON.IN`` and
    Cp table), as installed by the ``rosco`` package (under
    ``Examples/Test_Cases`` beside the package).

    Parameters
    ----------
    turbine : str
        ``"NREL-5MW"`` (default), ``"IEA-15-240-RWT"``, ``"NREL_2p8_127"``,
        ``"BAR_10"``...

    Raises
    ------
    ModuleNotFoundError
        If ``rosco`` is not installed.
    ValueError
        If there is no such example (the message lists those with a
        ``DISCON.IN``).
    """
    root = _rosco_examples()
    path = os.path.join(root, turbine)
    if not os.path.isfile(os.path.join(path, "DISCON.IN")):
        known = sorted(n for n in (os.listdir(root) if os.path.isdir(root)
                                   else [])
                       if os.path.isfile(os.path.join(root, n, "DISCON.IN")))
        raise ValueError(f"unknown ROSCO example {turbine!r}; with a "
                         f"DISCON.IN: " + ", ".join(map(repr, known)))
    return path


def format_discon_value(value):
    """The text of one DISCON.IN value: a string quoted, a number by its
    shortest round-trip repr (so :func:`read_discon_in` gives it back
    exactly), an array as its numbers separated by blanks.

    Raises
    ------
    ValueError
        If a number is not finite, or a string holds a double quote.

    Examples
    --------
    >>> format_discon_value(0.1), format_discon_value([1, 2])
    ('0.1', '1   2')
    >>> format_discon_value("Cp.txt")
    '"Cp.txt"'
    """
    if isinstance(value, str):
        if '"' in value:
            raise ValueError(f"a DISCON.IN string cannot hold '\"': "
                             f"{value!r}")
        return f'"{value}"'
    if np.ndim(value):
        return "   ".join(format_discon_value(x) for x in np.ravel(value))
    value = value.item() if isinstance(value, np.generic) else value
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f"a DISCON.IN value must be a number, an array of "
                         f"numbers or a string, got {value!r}")
    if not math.isfinite(value):
        raise ValueError(f"a DISCON.IN number must be finite, got "
                         f"{value!r}")
    return repr(value)


def edit_discon_in(template, path, changes=None, new=None):
    """Write `path`: a copy of the DISCON.IN `template` with entries
    replaced and entries added, every other line as it is.

    Parameters
    ----------
    template : str or path-like
        An existing DISCON.IN (not `path` itself).
    path : str or path-like
        The file to write.
    changes : dict, optional
        {name: value} of entries of the template (numbers, arrays,
        strings: :func:`format_discon_value`).
    new : dict, optional
        {name: (value, description, after)}: entries that the template
        lacks, each written as ``value ! name - description`` after the
        line of the entry `after`.

    Returns
    -------
    path : str

    Raises
    ------
    FileNotFoundError
        If `template` does not exist.
    ValueError
        If `path` is the template, an entry of `changes` (or the `after`
        of an entry of `new`) is not in the template, an entry of `new` is
        in it, or a value cannot be written.
    """
    template = os.path.abspath(os.fspath(template))
    path = os.path.abspath(os.fspath(path))
    if not os.path.isfile(template):
        raise FileNotFoundError(f"DISCON.IN {template!r} does not exist")
    if os.path.exists(path) and os.path.samefile(path, template):
        raise ValueError(f"{path!r} is the template itself: write "
                         f"elsewhere")
    with open(template, encoding="utf-8") as fh:
        lines = fh.read().splitlines(keepends=True)
    lines = _apply_changes(lines, dict(changes or {}), template,
                           dict(new or {}))
    with open(path, "w", encoding="utf-8") as fh:
        fh.writelines(lines)
    return path


def rosco_discon_in(directory, turbine="NREL-5MW", **changes):
    """A scratch copy of one of ROSCO's example ``DISCON.IN`` files.

    Written as ``DISCON.IN`` in `directory` (e.g. a temporary directory;
    ROSCO's installed files are not touched), with its ``PerfFileName`` set
    to the absolute path of the example's Cp table and each entry of
    `changes` replaced.

    Parameters
    ----------
    directory : str or path-like
        An existing directory.
    turbine : str
        See :func:`rosco_test_case`.
    **changes
        Values by entry name (e.g. ``LoggingLevel=0``): numbers, arrays or
        strings (written quoted).

    Returns
    -------
    path : str

    Raises
    ------
    ModuleNotFoundError
        If ``rosco`` is not installed.
    ValueError
        If `directory` is not a directory or is the example's own, or an
        entry of `changes` is not in the file.

    Examples
    --------
    >>> import tempfile
    >>> tmp = tempfile.TemporaryDirectory()
    >>> f = rosco_discon_in(tmp.name, LoggingLevel=0)  # doctest: +SKIP
    >>> read_discon_in(f)["LoggingLevel"]              # doctest: +SKIP
    0
    >>> tmp.cleanup()
    """
    source = rosco_test_case(turbine)
    directory = os.path.abspath(os.fspath(directory))
    if not os.path.isdir(directory):
        raise ValueError(f"directory {directory!r} is not a directory")
    if os.path.realpath(directory) == os.path.realpath(source):
        raise ValueError(f"directory {directory!r} is ROSCO's example "
                         f"itself: give a scratch directory")
    infile = os.path.join(source, "DISCON.IN")
    table = read_discon_in(infile).get("PerfFileName")
    if isinstance(table, str):
        changes.setdefault("PerfFileName", os.path.join(source, table))
    return edit_discon_in(infile, os.path.join(directory, "DISCON.IN"),
                          changes)


def _apply_changes(lines, changes, infile, new=None):
    """The lines with the value of each named entry replaced and the
    entries of `new` inserted after theirs."""
    todo, new = dict(changes), dict(new or {})
    after = {}
    for name, (value, description, anchor) in new.items():
        after.setdefault(anchor, []).append(
            f"{format_discon_value(value):<19} ! {name} - {description}\n")
    out, seen = [], set()
    for line in lines:
        head, bang, comment = _split_comment(line.strip())
        words = comment.split()
        key = words[0] if bang and words and head.strip() else None
        if key is not None:
            seen.add(key)
        if key in todo:
            # a blank before "!": ROSCO reads the value up to it
            line = f"{format_discon_value(todo.pop(key)):<19} !{comment}\n"
        out.append(line)
        if key in after:
            out += after.pop(key)
    if todo:
        raise ValueError(f"no entry {sorted(todo)[0]!r} in {infile!r}")
    if after:
        raise ValueError(f"no entry {sorted(after)[0]!r} in {infile!r} to "
                         f"write a new entry after")
    there = sorted(set(new) & seen)
    if there:
        raise ValueError(f"entry {there[0]!r} is in {infile!r} already: "
                         f"change it instead")
    return out


# ---------------------------------------------------------------- a turbine

#: Relative difference accepted between a DISCON.IN's value and the
#: turbine's (rated speed, radius, gearbox ratio).
TURBINE_RTOL = 1e-3

#: DISCON.IN entries compared with the turbine: (name, what, the
#: turbine's value, the file's value on windctl's scale).
_TURBINE_KEYS = (
    ("PC_RefSpd", "rated rotor speed", "rad/s",
     lambda p: p.omega_rated,
     lambda v: v["PC_RefSpd"] / v["WE_GearboxRatio"]),
    ("WE_BladeRadius", "rotor radius", "m", lambda p: p.radius,
     lambda v: v["WE_BladeRadius"]),
    ("WE_GearboxRatio", "gearbox ratio", "", lambda p: p.gearbox_ratio,
     lambda v: v["WE_GearboxRatio"]),
)


def _turbine_mismatch(values, turbine):
    """The first mismatch of a DISCON.IN's values with the turbine, as a
    phrase, or None if they fit."""
    for key, what, unit, ours, theirs in _TURBINE_KEYS:
        needed = {key, "WE_GearboxRatio"}
        missing = [k for k in sorted(needed) if not isinstance(
            values.get(k), (int, float))]
        if missing:
            return f"it has no {missing[0]} (the {what})"
        mine, file_value = ours(turbine), theirs(values)
        if mine is None:
            return f"the turbine has no {what}"
        if abs(file_value - mine) > TURBINE_RTOL * abs(mine):
            return (f"its {what} is {file_value:.6g} {unit} ({key}), the "
                    f"turbine's {mine:.6g} {unit}").replace("  ", " ")
    return None


def check_discon_turbine(values, turbine, infile="DISCON.IN"):
    """Refuse a DISCON.IN made for another turbine.

    Compares the file's rated speed (``PC_RefSpd`` / ``WE_GearboxRatio``),
    rotor radius (``WE_BladeRadius``) and gearbox ratio
    (``WE_GearboxRatio``) with the turbine's, within a relative
    :data:`TURBINE_RTOL`.

    Parameters
    ----------
    values : dict
        :func:`read_discon_in` of the file.
    turbine : TurbineParams
    infile : str
        The file's name, for the message.

    Raises
    ------
    ValueError
        Naming the first value that does not match (or is missing).
    """
    why = _turbine_mismatch(values, turbine)
    if why is not None:
        raise ValueError(f"DISCON.IN {infile!r} is not for turbine "
                         f"{turbine.name!r}: {why}")


def _rosco_examples_with_discon():
    root = _rosco_examples()
    names = os.listdir(root) if os.path.isdir(root) else []
    return [n for n in sorted(names)
            if os.path.isfile(os.path.join(root, n, "DISCON.IN"))]


def rosco_example_for(turbine):
    """The name of ROSCO's example turbine whose ``DISCON.IN`` fits
    `turbine` (:func:`check_discon_turbine`), e.g. ``"NREL-5MW"`` for
    ``nrel-5mw``.

    Raises
    ------
    ModuleNotFoundError
        If ``rosco`` is not installed.
    ValueError
        If none fits (the message names the turbine and the examples).
    """
    names = _rosco_examples_with_discon()
    for name in names:
        values = _try_read(os.path.join(rosco_test_case(name), "DISCON.IN"))
        if _turbine_mismatch(values, turbine) is None:
            return name
    raise ValueError(
        f"controller 'rosco': no DISCON.IN fits turbine {turbine.name!r} "
        f"(rated speed {turbine.omega_rated:g} rad/s, radius "
        f"{turbine.radius:g} m, gearbox {turbine.gearbox_ratio}); ROSCO "
        f"ships them for " + ", ".join(names) + " only: give one with "
        "rosco_control(turbine, infile=...), or let windctl write one from "
        "its baseline design (windctl.design.discon_in.write_discon_in; "
        "the controller 'rosco' of the envelope runs does)")


@dataclass(frozen=True, eq=False)
class DisconControl:
    """A controller library and its DISCON.IN for one turbine: the
    whole-envelope controller of the envelope loop
    (:class:`windctl.sim.loops.Loop`) when the controller is a compiled
    library.

    Each run opens its own :class:`ControllerLibrary` (:meth:`open`), so
    runs share no state.  With `example` the parameter file is a scratch
    copy of ROSCO's example (:func:`rosco_discon_in`: its Cp table's path
    set, `changes` applied) written into a temporary directory for the
    run; with `writer` it is the file that `writer` writes into such a
    directory (e.g. windctl's own, from its baseline design:
    :class:`windctl.design.discon_in.DisconInWriter`); otherwise `infile`
    is used as it is.

    Attributes
    ----------
    turbine : TurbineParams
        The plant; the file must fit it (:func:`check_discon_turbine`).
    library : str
        The shared library.
    infile : str, optional
        A DISCON.IN (absolute path); None with `example`.
    example : str, optional
        ROSCO's example turbine (:func:`rosco_test_case`).
    changes : dict
        Entries replaced in the scratch copy of `example`.
    name : str
        The controller's name in results (``"rosco"``).
    writer : callable, optional
        ``writer(directory, dt)`` writes a DISCON.IN (and the files it
        names) into the existing `directory` for the sample period `dt`
        (s; None for a file for any sample period) and returns its path;
        called once at construction (the file is checked against the
        turbine, then removed) and once per run.

    Raises
    ------
    FileNotFoundError
        If the library or `infile` does not exist.
    ValueError
        If not exactly one of `infile`, `example` and `writer` is given,
        `writer` is not callable, or the file does not fit the turbine.
    """

    turbine: object
    library: str
    infile: str = None
    example: str = None
    changes: dict = field(default_factory=dict)
    name: str = "rosco"
    writer: object = None

    # envelope-loop fields of EnvelopeControl that a library has not
    torque_block = None
    pitch_block = None

    def __post_init__(self):
        object.__setattr__(self, "turbine", load_turbine(self.turbine))
        object.__setattr__(self, "library",
                           _check_library_file(self.library))
        given = [k for k in ("infile", "example", "writer")
                 if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError("DisconControl needs one of infile (a "
                             "DISCON.IN), example (ROSCO's) or writer, got "
                             + (" and ".join(given) or "none"))
        object.__setattr__(self, "changes", dict(self.changes))
        object.__setattr__(self, "_probed", {"done": False})
        if self.writer is not None:
            if not callable(self.writer):
                raise ValueError(f"writer must be callable, got "
                                 f"{type(self.writer).__name__}")
            scratch = tempfile.mkdtemp(prefix="windctl-discon-in-")
            try:
                source = os.fspath(self.writer(scratch, None))
                values = _try_read(source)
            finally:
                shutil.rmtree(scratch, ignore_errors=True)
            if not values:
                raise ValueError(f"the DISCON.IN of {self.writer!r} is not "
                                 f"in DISCON.IN format")
            check_discon_turbine(values, self.turbine, "written by "
                                 + repr(self.writer))
            return
        if self.infile is not None:
            infile = os.path.abspath(os.fspath(self.infile))
            if not os.path.isfile(infile):
                raise FileNotFoundError(f"DISCON.IN {infile!r} does not "
                                        f"exist")
            object.__setattr__(self, "infile", infile)
            source = infile
        else:
            source = os.path.join(rosco_test_case(self.example), "DISCON.IN")
        values = _try_read(source)
        if not values:
            raise ValueError(f"DISCON.IN {source!r} is not in DISCON.IN "
                             f"format ('value ! Name' lines)")
        check_discon_turbine(values, self.turbine, source)

    def open(self, dt):
        """A :class:`ControllerLibrary` for one run at the sample period
        `dt` (s), with the turbine's gearbox ratio and generator
        efficiency; its scratch DISCON.IN (with `example` or `writer`) is
        removed with it.  The first call is probed in a child process on the first
        open only."""
        scratch = None
        if self.example is not None or self.writer is not None:
            scratch = tempfile.mkdtemp(prefix="windctl-discon-in-")
            try:
                if self.writer is not None:
                    infile = os.fspath(self.writer(scratch, dt))
                else:
                    infile = rosco_discon_in(scratch, self.example,
                                             **self.changes)
            except BaseException:
                shutil.rmtree(scratch, ignore_errors=True)
                raise
        else:
            infile = self.infile
        p = self.turbine
        try:
            c = ControllerLibrary(
                self.library, infile, dt, gearbox_ratio=p.gearbox_ratio,
                generator_efficiency=p.generator_efficiency,
                probe=not self._probed["done"])
        except BaseException:
            if scratch:
                shutil.rmtree(scratch, ignore_errors=True)
            raise
        self._probed["done"] = True
        if scratch:
            weakref.finalize(c, shutil.rmtree, scratch, True)
        return c

    def __repr__(self):
        what = (f"example={self.example!r}" if self.example
                else f"writer={self.writer!r}" if self.writer is not None
                else f"infile={self.infile!r}")
        return (f"DisconControl({self.name!r}, {self.turbine.name!r}, "
                f"{os.path.basename(self.library)!r}, {what})")


def rosco_control(turbine, infile=None, **changes):
    """ROSCO's compiled controller with the DISCON.IN that fits `turbine`:
    the controller ``"rosco"`` of the envelope runs.

    Parameters
    ----------
    turbine : str or TurbineParams
    infile : str or path-like, optional
        A DISCON.IN for the turbine; default ROSCO's own example that fits
        it (:func:`rosco_example_for`; ``nrel-5mw``: ``NREL-5MW``), as a
        scratch copy per run with ``LoggingLevel`` 0 and `changes`.
    **changes
        Entries replaced in that scratch copy (only without `infile`).

    Returns
    -------
    control : DisconControl

    Raises
    ------
    ModuleNotFoundError
        If ``rosco`` is not installed (the message says what to install).
    ValueError
        If no DISCON.IN of ROSCO's fits the turbine, `infile` does not fit
        it, or `changes` come with `infile`.

    Examples
    --------
    >>> c = rosco_control("nrel-5mw")              # doctest: +SKIP
    >>> c.example, c.name                          # doctest: +SKIP
    ('NREL-5MW', 'rosco')
    """
    p = load_turbine(turbine)
    library = rosco_library_path()
    if infile is not None:
        if changes:
            raise ValueError(f"changes {sorted(changes)} apply to ROSCO's "
                             f"own DISCON.IN only: edit {infile!r} instead")
        return DisconControl(p, library, infile=infile)
    changes.setdefault("LoggingLevel", 0)
    return DisconControl(p, library, example=rosco_example_for(p),
                         changes=changes)
