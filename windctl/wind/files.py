"""Wind speed series from files: CSV and TurbSim/OpenFAST hub-height files.

* :func:`read_wind_csv` / :func:`csv_wind`: a CSV file with a header row
  naming a time column (s) and a wind speed column (m/s).
* :func:`read_hh` / :func:`hh_wind`: a hub-height wind file of TurbSim or
  OpenFAST's InflowWind (uniform wind, ``WindType = 2``), the ``.hh``
  format: whitespace-separated columns ``Time HorSpd WndDir VerSpd HorShr
  VerShr LnVShr GstSpd`` (s, m/s, deg, m/s, -, -, -, m/s), comment lines
  starting with ``!``.  The hub speed felt by a one-mass model is
  ``HorSpd + GstSpd`` (InflowWind adds the gust speed to the horizontal
  speed); the shears and the direction are kept but not used by windctl's
  loops.

Files are read as UTF-8 text; a file that is not text (e.g. binary) gets
a :class:`ValueError` naming it, never a ``UnicodeDecodeError``.
"""

import csv
import math
import os
from dataclasses import dataclass

import numpy as np

from .._checks import check_time_grid, check_positive
from ._common import check_wind
from .paper import series_wind

__all__ = ["read_wind_csv", "csv_wind", "HH_COLUMNS", "HubHeightWind",
           "read_hh", "hh_wind", "read_wind_file", "wind_file_series"]

#: Columns of a TurbSim/OpenFAST hub-height (``.hh``) file, in order.
HH_COLUMNS = ("Time", "HorSpd", "WndDir", "VerSpd", "HorShr", "VerShr",
              "LnVShr", "GstSpd")


def _read_text_lines(path):
    """Lines of the UTF-8 text file `path` (a BOM is dropped).

    Raises ValueError if the file is not UTF-8 text or holds NUL bytes.
    """
    try:
        with open(path, newline="", encoding="utf-8-sig") as f:
            text = f.read()
    except UnicodeDecodeError as err:
        raise ValueError(f"{path}: not a UTF-8 text file (byte "
                         f"{err.object[err.start]:#04x} at offset "
                         f"{err.start} cannot be decoded)") from None
    if "\x00" in text:
        raise ValueError(f"{path}: not a text file (it holds NUL bytes at "
                         f"offset {text.index(chr(0))})")
    return text.splitlines()


def _finite_field(where, name, field):
    try:
        value = float(field)
    except ValueError:
        value = None
    if value is None or not np.isfinite(value):
        raise ValueError(f"{where}: column {name!r}: {field!r} is not a "
                         "finite number")
    return value


def read_wind_csv(path, time_column="time", speed_column="v"):
    """Read a wind speed series from a CSV file with a header row.

    Parameters
    ----------
    path : str or path-like
        CSV file (UTF-8, a BOM is allowed); the first non-blank row names
        the columns.  Blank lines (also before the header) are skipped.
    time_column, speed_column : str, optional
        Names of the time (s) and wind speed (m/s) columns; a header
        ``time (s)`` answers to ``time`` (windctl's ``name (unit)``).

    Returns
    -------
    times, speeds : ndarray
        The two columns as float arrays.

    Raises
    ------
    ValueError
        If the file is not UTF-8 text, is empty, a column is missing (the
        message lists the columns found), a field is empty, missing or not
        a finite number, there are fewer than 2 data rows, or the time does
        not strictly increase.  Messages name the file, the line, the data
        row and the column.
    OSError
        If the file cannot be read.

    Examples
    --------
    >>> times, speeds = read_wind_csv("wind.csv")  # doctest: +SKIP
    """
    columns = (time_column, speed_column)
    lines = _read_text_lines(path)
    try:
        rows = list(csv.reader(lines))
    except csv.Error as err:
        raise ValueError(f"{path}: not a valid CSV file ({err})") from None
    numbered = [(n, row) for n, row in enumerate(rows, start=1)
                if any(field.strip() for field in row)]
    if not numbered:
        raise ValueError(f"{path}: a header row naming the columns is "
                         "required, got an empty file")
    header = [name.strip() for name in numbered[0][1]]
    # a header "name (unit)" (windctl's CSV convention) answers to its name
    bare = [h.split(" (")[0] if h.endswith(")") else h for h in header]
    index = []
    for name in columns:
        if name not in header and name not in bare:
            found = ", ".join(repr(h) for h in header)
            raise ValueError(f"{path}: no column {name!r} in the header; "
                             f"columns found: {found}")
        index.append(header.index(name) if name in header
                     else bare.index(name))
    data = []
    for line, row in numbered[1:]:
        where = f"{path}, line {line} (data row {len(data) + 1})"
        values = []
        for name, i in zip(columns, index):
            field = row[i].strip() if i < len(row) else ""
            if not field:
                raise ValueError(f"{where}: empty or missing field in "
                                 f"column {name!r}")
            values.append(_finite_field(where, name, field))
        if data and values[0] <= data[-1][0]:
            raise ValueError(f"{where}: column {time_column!r} must "
                             f"strictly increase, got {values[0]:g} after "
                             f"{data[-1][0]:g}")
        data.append(values)
    if len(data) < 2:
        raise ValueError(f"{path}: at least 2 data rows are needed, got "
                         f"{len(data)}")
    data = np.array(data)
    return data[:, 0], data[:, 1]


def csv_wind(t, path, time_column="time", speed_column="v"):
    """Wind speed interpolated from a CSV file (see :func:`read_wind_csv`).

    Parameters
    ----------
    t : array_like
        Time grid (s).
    path : str or path-like
        CSV file with a header row.
    time_column, speed_column : str, optional
        Names of the time (s) and wind speed (m/s) columns.

    Returns
    -------
    V : ndarray
        :func:`series_wind` of the file's series on `t`.

    Raises
    ------
    ValueError
        As :func:`read_wind_csv` and :func:`series_wind`.

    Examples
    --------
    >>> V = csv_wind(np.linspace(0, 600, 6001), "wind.csv")  # doctest: +SKIP
    """
    t = check_time_grid(t)
    times, speeds = read_wind_csv(path, time_column, speed_column)
    return series_wind(t, times, speeds)


@dataclass(frozen=True)
class HubHeightWind:
    """The columns of a hub-height (``.hh``) wind file, SI units.

    Attributes
    ----------
    time : ndarray
        Time (s), strictly increasing.
    speed : ndarray
        ``HorSpd``, horizontal wind speed (m/s).
    direction : ndarray
        ``WndDir``, wind direction (deg).
    vertical : ndarray
        ``VerSpd``, vertical wind speed (m/s).
    horizontal_shear, vertical_shear, linear_vertical_shear : ndarray
        ``HorShr``, ``VerShr`` (power-law exponent), ``LnVShr`` (-).
    gust : ndarray
        ``GstSpd``, gust speed added to the horizontal speed (m/s).
    """

    time: np.ndarray
    speed: np.ndarray
    direction: np.ndarray
    vertical: np.ndarray
    horizontal_shear: np.ndarray
    vertical_shear: np.ndarray
    linear_vertical_shear: np.ndarray
    gust: np.ndarray

    @property
    def hub_speed(self):
        """Hub wind speed ``HorSpd + GstSpd`` (m/s)."""
        return self.speed + self.gust


def read_hh(path):
    """Read a TurbSim/OpenFAST hub-height wind file (``.hh``).

    Parameters
    ----------
    path : str or path-like
        Text file; lines whose first non-blank character is ``!`` are
        comments, blank lines are skipped.  Every other line holds at least
        the 8 numbers of :data:`HH_COLUMNS` separated by blanks (more
        columns, such as the upflow angle of recent InflowWind versions, are
        ignored).

    Returns
    -------
    wind : HubHeightWind
        The file's columns; ``wind.hub_speed`` is HorSpd + GstSpd.

    Raises
    ------
    ValueError
        If the file is not UTF-8 text, a data line has fewer than 8 fields
        or a field is not a finite number (the message names the line and
        the column), the time does not strictly increase, there are fewer
        than 2 data lines, or the hub speed is <= 0 somewhere.
    OSError
        If the file cannot be read.

    Examples
    --------
    >>> wind = read_hh("inflow.hh")  # doctest: +SKIP
    >>> t, v = wind.time, wind.hub_speed  # doctest: +SKIP
    """
    rows = []
    for line, text in enumerate(_read_text_lines(path), start=1):
        fields = text.split()
        if not fields or fields[0].startswith("!"):
            continue
        where = f"{path}, line {line}"
        if len(fields) < len(HH_COLUMNS):
            raise ValueError(
                f"{where}: {len(fields)} fields, expected the "
                f"{len(HH_COLUMNS)} columns {' '.join(HH_COLUMNS)}")
        values = [_finite_field(where, name, field)
                  for name, field in zip(HH_COLUMNS, fields)]
        if rows and values[0] <= rows[-1][0]:
            raise ValueError(f"{where}: column 'Time' must strictly "
                             f"increase, got {values[0]:g} after "
                             f"{rows[-1][0]:g}")
        rows.append(values)
    if len(rows) < 2:
        raise ValueError(f"{path}: at least 2 data lines are needed, got "
                         f"{len(rows)}")
    cols = np.array(rows).T
    wind = HubHeightWind(*cols)
    check_wind(wind.time, wind.hub_speed, "HorSpd + GstSpd")
    return wind


def hh_wind(t, path):
    """Hub wind speed HorSpd + GstSpd of a ``.hh`` file on the grid `t`.

    Parameters
    ----------
    t : array_like
        Time grid (s), within the file's time span.
    path : str or path-like
        Hub-height wind file (see :func:`read_hh`).

    Returns
    -------
    V : ndarray
        :func:`series_wind` of the file's hub speed on `t` (linear
        interpolation, as InflowWind does between the file's lines).

    Raises
    ------
    ValueError
        As :func:`read_hh` and :func:`series_wind`.

    Examples
    --------
    >>> V = hh_wind(np.arange(0.0, 600.0, 0.05), "inflow.hh")  # doctest: +SKIP
    """
    t = check_time_grid(t)
    wind = read_hh(path)
    return series_wind(t, wind.time, wind.hub_speed)


def read_wind_file(path):
    """(times, speeds) of a wind file: a TurbSim/OpenFAST ``.hh`` file
    (:func:`read_hh`, hub speed HorSpd + GstSpd) by its extension, else a
    CSV file with columns ``time, v`` (:func:`read_wind_csv`, as ``windctl
    wind`` writes it).

    Raises
    ------
    FileNotFoundError
        If there is no such file.
    ValueError
        As :func:`read_hh` / :func:`read_wind_csv`, or a speed <= 0.
    """
    path = os.fspath(path)
    if not os.path.isfile(path):
        raise FileNotFoundError(2, "no such wind file (a CSV with columns "
                                "time, v, or a TurbSim .hh file)", path)
    if path.lower().endswith(".hh"):
        wind = read_hh(path)
        return wind.time, wind.hub_speed
    times, speeds = read_wind_csv(path)
    check_wind(times, speeds, f"{path}: column 'v'")
    return times, speeds


def wind_file_series(path, dt, duration=None):
    """A wind file (:func:`read_wind_file`) on a run's grid.

    Parameters
    ----------
    path : str or path-like
    dt : float
        Sample period of the run (s).
    duration : float, optional
        Length of the run (s), at most the file's span; default the
        file's span (whole samples of `dt`).

    Returns
    -------
    T, v : ndarray
        The grid ``dt * arange(n)`` (time from the file's first time) and
        the wind interpolated on it (linearly, :func:`series_wind`).

    Raises
    ------
    ValueError
        As :func:`read_wind_file`; if `duration` exceeds the file's span
        or the span is shorter than 10 samples.

    Examples
    --------
    >>> T, v = wind_file_series("wind.csv", 0.05)  # doctest: +SKIP
    """
    dt = check_positive("dt", dt)
    times, speeds = read_wind_file(path)
    span = float(times[-1] - times[0])
    if duration is None:
        duration = span
    elif check_positive("duration", duration) > span * (1 + 1e-12):
        raise ValueError(f"duration = {duration:g} s exceeds the span "
                         f"{span:g} s of the wind file {os.fspath(path)!r}")
    n = int(math.floor(duration / dt + 1e-9)) + 1
    if n < 11:
        raise ValueError(f"the wind file {os.fspath(path)!r} spans "
                         f"{span:g} s: a run needs at least 10 samples of "
                         f"dt = {dt:g} s")
    T = dt * np.arange(n)
    v = series_wind(T, times - times[0], speeds)
    return T, v
