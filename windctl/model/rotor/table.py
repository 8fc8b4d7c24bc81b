"""Tabulated rotor performance: ROSCO ``Cp_Ct_Cq`` files and their spline.

File layout (the text format of NREL's ROSCO toolbox,
``rosco.toolbox.utilities.write_rotor_performance``)::

    # ----- Rotor performance tables for the NREL-5MW wind turbine -----
    # Pitch angle vector, 36 entries - x axis (matrix columns) (deg)
    -5.0   -4.0   ...   30.0
    # TSR vector, 26 entries - y axis (matrix rows) (-)
    2.0    2.5    ...   14.5
    # Wind speed vector - z axis (m/s)
    11.4
    # Power coefficient
    <26 rows of 36 numbers>
    #  Thrust coefficient
    <26 rows of 36 numbers>
    # Torque coefficient
    <26 rows of 36 numbers>

Comment lines start with ``#``; the section comments are recognised by
their words (``pitch angle``, ``tsr``, ``wind speed``, ``power
coefficient``, ``thrust coefficient``, ``torque coefficient``), other
comments and blank lines are skipped.  :func:`read_rotor_table` refuses a
malformed file with a :class:`RotorTableError` naming the file, the line
and what was expected.

:class:`TableSurface` interpolates a table with a bicubic interpolating
spline (:class:`scipy.interpolate.RectBivariateSpline`, ``s=0``): it goes
through every grid value, is C² between them, and raises
:class:`windctl.ModelDomainError` outside the table's λ and β ranges.
For a numba engine, :func:`hermite_patches` exports the same spline as
one bicubic polynomial per grid cell and :func:`bicubic_eval` evaluates
them with plain loops on float arrays.
"""

import os
import re
from dataclasses import dataclass

import numpy as np

from ..._checks import check_finite, ModelDomainError
from ... import kernels
from ...kernels import bicubic_eval_point

__all__ = ["BETZ_LIMIT", "RotorTable", "RotorTableError", "read_rotor_table",
           "write_rotor_table", "TableSurface", "hermite_patches",
           "bicubic_eval", "bicubic_eval_point", "bicubic_kernels"]

# section key -> (words of its comment line, what it holds)
_SECTIONS = {
    "pitch": ("pitch angle", "the pitch angle vector (deg)"),
    "tsr": ("tsr", "the TSR vector"),
    "wind": ("wind speed", "the wind speed"),
    "cp": ("power coefficient", "the power coefficient matrix"),
    "ct": ("thrust coefficient", "the thrust coefficient matrix"),
    "cq": ("torque coefficient", "the torque coefficient matrix"),
}
_ENTRIES = re.compile(r"(\d+)\s+entries")

#: Betz's limit 16/27 on the power coefficient of any rotor: a table above
#: it is refused when read.
BETZ_LIMIT = 16.0 / 27.0


class RotorTableError(ValueError):
    """A rotor-performance file that does not follow the ROSCO layout.

    The message names the file, the line (1-based) and what was expected.
    """


@dataclass(frozen=True, eq=False)
class RotorTable:
    """A rotor-performance table (the content of a ``Cp_Ct_Cq`` file).

    Parameters
    ----------
    pitch : array_like
        Pitch angles β (deg), strictly increasing (the matrix columns).
    tsr : array_like
        Tip-speed ratios λ, strictly increasing, > 0 (the matrix rows).
    cp, ct, cq : array_like
        Power, thrust and torque coefficients, shape (len(tsr),
        len(pitch)).
    wind_speed : float
        Wind speed at which the table was computed (m/s).
    name : str, optional
        Turbine name for the file header.

    Raises
    ------
    ValueError
        If an axis is not strictly increasing, λ ≤ 0, a matrix has the
        wrong shape or a value is not finite.
    """

    pitch: np.ndarray
    tsr: np.ndarray
    cp: np.ndarray
    ct: np.ndarray
    cq: np.ndarray
    wind_speed: float
    name: str = "windctl"

    def __post_init__(self):
        for axis in ("pitch", "tsr"):
            arr = check_finite(axis, getattr(self, axis))
            if arr.ndim != 1 or arr.size < 4:
                raise ValueError(f"{axis} must be a 1-D vector of at least "
                                 f"4 values (bicubic spline), got shape "
                                 f"{arr.shape}")
            bad = np.flatnonzero(np.diff(arr) <= 0)
            if bad.size:
                i = int(bad[0])
                raise ValueError(f"{axis} must strictly increase: "
                                 f"{arr[i]!r} is followed by {arr[i + 1]!r}")
            arr.setflags(write=False)
            object.__setattr__(self, axis, arr)
        if self.tsr[0] <= 0:
            raise ValueError(f"tsr must be > 0, got {self.tsr[0]!r}")
        shape = (self.tsr.size, self.pitch.size)
        for key in ("cp", "ct", "cq"):
            arr = check_finite(key, getattr(self, key))
            if arr.shape != shape:
                raise ValueError(f"{key} must have shape (len(tsr), "
                                 f"len(pitch)) = {shape}, got {arr.shape}")
            arr.setflags(write=False)
            object.__setattr__(self, key, arr)
        object.__setattr__(self, "wind_speed",
                           float(check_finite("wind_speed", self.wind_speed)))

    def __eq__(self, other):
        if not isinstance(other, RotorTable):
            return NotImplemented
        return (self.wind_speed == other.wind_speed and all(
            np.array_equal(getattr(self, k), getattr(other, k))
            for k in ("pitch", "tsr", "cp", "ct", "cq")))

    __hash__ = None


def _fail(path, line, message):
    where = f"{path}" if line is None else f"{path}, line {line}"
    raise RotorTableError(f"{where}: {message}")


def _numbers(path, lineno, text, what):
    out = []
    for cell in text.split():
        try:
            value = float(cell)
        except ValueError:
            _fail(path, lineno, f"expected numbers in {what}, got "
                                f"{cell!r}")
        if not np.isfinite(value):
            _fail(path, lineno, f"expected finite numbers in {what}, got "
                                f"{cell!r}")
        out.append(value)
    return out


def _read_text(path):
    try:
        with open(path, "rb") as f:
            raw = f.read()
    except OSError as err:
        raise RotorTableError(f"{path}: cannot read the rotor-performance "
                              f"file ({err.strerror})") from None
    if not raw.strip():
        _fail(path, None, "the file is empty; expected a rotor-performance "
                          "table (ROSCO Cp_Ct_Cq text format)")
    nul = raw.find(b"\x00")
    if nul >= 0:
        _fail(path, None, f"not a text file (a NUL byte at offset {nul}); "
                          "expected a rotor-performance table (ROSCO "
                          "Cp_Ct_Cq text format)")
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as err:
        _fail(path, None, f"not a UTF-8 text file (byte {err.start}); "
                          "expected a rotor-performance table (ROSCO "
                          "Cp_Ct_Cq text format)")


def _section_of(comment):
    low = comment.lower()
    for key, (words, _) in _SECTIONS.items():
        if key == "tsr":
            if re.search(r"\btsr\b", low):
                return key
        elif words in low:
            return key
    return None


def read_rotor_table(path):
    """Read a rotor-performance table in ROSCO's ``Cp_Ct_Cq`` text format.

    Parameters
    ----------
    path : str or os.PathLike
        The file.

    Returns
    -------
    table : RotorTable

    Raises
    ------
    RotorTableError
        (a ValueError) if the file is empty, binary, or misses a vector or
        matrix, if a vector's length differs from the count its comment
        states, a matrix has the wrong number of rows or columns, a cell is
        not a finite number, an axis does not strictly increase or the
        power coefficient exceeds :data:`BETZ_LIMIT`; the message names
        the file and the line.

    Examples
    --------
    >>> from windctl.model.turbines import data_file
    >>> t = read_rotor_table(data_file("Cp_Ct_Cq.NREL5MW.txt"))
    >>> t.cp.shape, float(t.pitch[0]), float(t.tsr[-1]), t.wind_speed
    ((26, 36), -5.0, 14.5, 11.4)
    """
    path = os.fspath(path)
    text = _read_text(path)
    # key -> (comment line number, stated count, [(line, numbers), ...])
    found, current, name = {}, None, "windctl"
    for lineno, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        if not stripped:
            continue
        if stripped.startswith("#"):
            key = _section_of(stripped)
            if key is None:
                m = re.search(r"tables for the (.+?) wind turbine", stripped)
                if m:
                    name = m.group(1)
                if current is not None and found[current][2]:
                    current = None
                continue
            if key in found:
                _fail(path, lineno, f"{_SECTIONS[key][1]} appears twice "
                                    f"(first at line {found[key][0]})")
            m = _ENTRIES.search(stripped)
            found[key] = (lineno, int(m.group(1)) if m else None, [])
            current = key
            continue
        if current is None:
            _fail(path, lineno, "expected a '#' comment naming a section "
                                "(pitch angle, TSR, wind speed, power, "
                                "thrust or torque coefficient), got data")
        what = _SECTIONS[current][1]
        found[current][2].append((lineno, _numbers(path, lineno, stripped,
                                                   what)))
    tsr_rows = found.get("tsr", (None, None, []))[2]
    for key in ("cp", "ct", "cq"):      # a short matrix before a missing one
        if key in found and tsr_rows and found[key][2] and \
                len(found[key][2]) < len(tsr_rows[0][1]):
            line, _, rows = found[key]
            _fail(path, rows[-1][0], f"expected {len(tsr_rows[0][1])} rows "
                                     f"(one per TSR) in {_SECTIONS[key][1]} "
                                     f"(from line {line}), got {len(rows)}")
    for key in _SECTIONS:
        if key not in found:
            _fail(path, None, f"missing {_SECTIONS[key][1]} (expected a "
                              f"'# ... {_SECTIONS[key][0]} ...' comment "
                              "followed by its values)")
        line, _, rows = found[key]
        if not rows:
            _fail(path, line, f"expected the values of {_SECTIONS[key][1]} "
                              "after this comment, got none")
    vectors = {}
    for key in ("pitch", "tsr", "wind"):
        line, stated, rows = found[key]
        if len(rows) != 1:
            _fail(path, rows[1][0], f"expected {_SECTIONS[key][1]} on one "
                                    "line, got a second line")
        lineno, values = rows[0]
        if stated is not None and len(values) != stated:
            _fail(path, lineno, f"expected {stated} entries in "
                                f"{_SECTIONS[key][1]} (line {line} says "
                                f"so), got {len(values)}")
        if key != "wind":
            bad = np.flatnonzero(np.diff(values) <= 0)
            if bad.size:
                i = int(bad[0])
                _fail(path, lineno, f"expected {_SECTIONS[key][1]} to "
                                    f"strictly increase, got {values[i]!r} "
                                    f"followed by {values[i + 1]!r}")
        vectors[key] = np.array(values)
    if len(vectors["wind"]) != 1:
        _fail(path, found["wind"][2][0][0], "expected one wind speed, got "
                                            f"{len(vectors['wind'])}")
    if vectors["tsr"][0] <= 0:
        _fail(path, found["tsr"][2][0][0], "expected tip-speed ratios > 0, "
                                           f"got {vectors['tsr'][0]!r}")
    n_rows, n_cols = len(vectors["tsr"]), len(vectors["pitch"])
    matrices = {}
    for key in ("cp", "ct", "cq"):
        line, _, rows = found[key]
        for lineno, values in rows:
            if len(values) != n_cols:
                _fail(path, lineno, f"expected {n_cols} values (one per "
                                    f"pitch angle) in a row of "
                                    f"{_SECTIONS[key][1]}, got {len(values)}")
        if len(rows) != n_rows:
            at = rows[-1][0] if len(rows) < n_rows else rows[n_rows][0]
            _fail(path, at, f"expected {n_rows} rows (one per TSR) in "
                            f"{_SECTIONS[key][1]} (from line {line}), got "
                            f"{len(rows)}")
        matrices[key] = np.array([values for _, values in rows])
    cp = matrices["cp"]
    i, j = np.unravel_index(int(np.argmax(cp)), cp.shape)
    if cp[i, j] > BETZ_LIMIT:
        _fail(path, found["cp"][2][i][0],
              f"the power coefficient reaches Cp = {cp[i, j]:.4g} (TSR "
              f"{vectors['tsr'][i]:g}, pitch {vectors['pitch'][j]:g} deg), "
              f"above the Betz limit 16/27 = {BETZ_LIMIT:.4f}: no rotor "
              "extracts more")
    try:
        return RotorTable(pitch=vectors["pitch"], tsr=vectors["tsr"],
                          wind_speed=float(vectors["wind"][0]), name=name,
                          **matrices)
    except ValueError as err:            # pragma: no cover (checked above)
        _fail(path, None, str(err))


def write_rotor_table(table, path):
    """Write `table` in ROSCO's ``Cp_Ct_Cq`` text format.

    Numbers are written with Python's shortest round-trip repr, so that
    :func:`read_rotor_table` gives back an identical table.

    Parameters
    ----------
    table : RotorTable
    path : str or os.PathLike

    Raises
    ------
    TypeError
        If `table` is not a :class:`RotorTable`.
    """
    if not isinstance(table, RotorTable):
        raise TypeError(f"table must be a RotorTable, got "
                        f"{type(table).__name__}")

    def row(values):
        return "   ".join(repr(float(v)) for v in values) + "\n"

    lines = [
        f"# ----- Rotor performance tables for the {table.name} wind "
        "turbine ----- \n",
        "# ------------ Written by windctl in the ROSCO toolbox format "
        "------------ \n\n",
        f"# Pitch angle vector, {table.pitch.size} entries - x axis (matrix "
        "columns) (deg)\n", row(table.pitch),
        f"# TSR vector, {table.tsr.size} entries - y axis (matrix rows) "
        "(-)\n", row(table.tsr),
        "# Wind speed vector - z axis (m/s)\n", row([table.wind_speed]),
    ]
    for title, key in (("Power coefficient", "cp"),
                       (" Thrust coefficient", "ct"),
                       ("Torque coefficient", "cq")):
        lines.append(f"\n# {title}\n\n")
        lines += [row(r) for r in getattr(table, key)]
        lines.append("\n")
    with open(os.fspath(path), "w", encoding="utf-8") as f:
        f.writelines(lines)


class TableSurface:
    """A tabulated rotor surface: bicubic interpolating splines of a table.

    Implements :class:`windctl.model.rotor.RotorSurface` (``cp``, ``gradient``,
    ``lambda_range``, ``beta_range``) and offers ``ct`` and ``cq`` too.

    Parameters
    ----------
    table : RotorTable or str or os.PathLike
        A table, or the path of a ``Cp_Ct_Cq`` file.

    Attributes
    ----------
    table : RotorTable
    lambda_range, beta_range : tuple of float
        The table's λ and β (deg) ranges, closed.

    Raises
    ------
    RotorTableError
        If a path is given and the file is malformed.

    Examples
    --------
    >>> from windctl.model.turbines import data_file
    >>> s = TableSurface(data_file("Cp_Ct_Cq.NREL5MW.txt"))
    >>> s.cp(7.5, 0.0)            # a grid value, reproduced
    0.465861
    >>> s.lambda_range, s.beta_range
    ((2.0, 14.5), (-5.0, 30.0))
    >>> s.cp(1.5, 0.0)
    Traceback (most recent call last):
    ...
    windctl._checks.ModelDomainError: lambda = 1.5 is outside the model's domain: the rotor table covers lambda in [2, 14.5]
    """

    def __init__(self, table):
        from scipy.interpolate import RectBivariateSpline
        if not isinstance(table, RotorTable):
            table = read_rotor_table(table)
        self.table = table
        self.lambda_range = (float(table.tsr[0]), float(table.tsr[-1]))
        self.beta_range = (float(table.pitch[0]), float(table.pitch[-1]))
        self._splines = {
            key: RectBivariateSpline(table.tsr, table.pitch,
                                     getattr(table, key), kx=3, ky=3, s=0)
            for key in ("cp", "ct", "cq")}

    def __repr__(self):
        return (f"TableSurface({self.table.name!r}, lambda in "
                f"[{self.lambda_range[0]:g}, {self.lambda_range[1]:g}], "
                f"beta in [{self.beta_range[0]:g}, {self.beta_range[1]:g}] "
                "deg)")

    def check_domain(self, lam, beta):
        """Return `lam`, `beta` as broadcast float arrays after checking
        they are finite and inside the table.

        Raises
        ------
        ModelDomainError
            Naming the first value outside the table's range and the range.
        """
        lam = check_finite("lam", lam)
        beta = check_finite("beta", beta)
        for name, arr, (lo, hi) in (("lambda", lam, self.lambda_range),
                                    ("beta", beta, self.beta_range)):
            out = (arr < lo) | (arr > hi)
            if np.any(out):
                value = float(arr[out].flat[0])
                unit = " deg" if name == "beta" else ""
                raise ModelDomainError(
                    name, value, f"the rotor table covers {name} in "
                                 f"[{lo:g}, {hi:g}]{unit}")
        return np.broadcast_arrays(lam, beta)

    def _eval(self, key, lam, beta, dx=0, dy=0):
        lam, beta = self.check_domain(lam, beta)
        out = self._splines[key].ev(lam, beta, dx=dx, dy=dy)
        return out if out.ndim else float(out)

    def cp(self, lam, beta):
        """Power coefficient (spline), broadcast over `lam` and `beta`.

        Raises
        ------
        ModelDomainError
            Outside the table's λ or β range.
        """
        return self._eval("cp", lam, beta)

    def gradient(self, lam, beta):
        """(∂Cp/∂λ, ∂Cp/∂β per degree) of the spline.

        Raises
        ------
        ModelDomainError
            Outside the table's λ or β range.
        """
        return (self._eval("cp", lam, beta, dx=1),
                self._eval("cp", lam, beta, dy=1))

    def ct(self, lam, beta):
        """Thrust coefficient (spline), like :meth:`cp`."""
        return self._eval("ct", lam, beta)

    def cq(self, lam, beta):
        """Torque coefficient (spline), like :meth:`cp`."""
        return self._eval("cq", lam, beta)

    def spline(self, key="cp"):
        """The :class:`scipy.interpolate.RectBivariateSpline` of ``"cp"``,
        ``"ct"`` or ``"cq"`` (x = λ, y = β in degrees)."""
        return self._splines[key]

    def hermite_patches(self, key="cp"):
        """The spline of `key` as per-cell bicubic patches, see
        :func:`hermite_patches`.

        Returns
        -------
        lam_nodes, beta_nodes, coeffs : ndarray
        """
        t = self.table
        return t.tsr.copy(), t.pitch.copy(), hermite_patches(
            self._splines[key], t.tsr, t.pitch)


# Hermite basis in the local coordinate t in [0, 1]: the cubic with
# p(0), p(1), p'(0), p'(1) given is [1 t t² t³] · _M · [p0 p1 d0 d1]ᵀ.
_M = np.array([[1.0, 0.0, 0.0, 0.0],
               [0.0, 0.0, 1.0, 0.0],
               [-3.0, 3.0, -2.0, -1.0],
               [2.0, -2.0, 1.0, 1.0]])


def hermite_patches(spline, x, y):
    """Per-cell bicubic coefficients of a bicubic spline on the grid x × y.

    In the cell [x_i, x_i+1] × [y_j, y_j+1], with t = (x − x_i)/h_x and
    u = (y − y_j)/h_y,

        f(x, y) = Σ_{p, q = 0..3} c[i, j, p, q] t^p u^q.

    The coefficients come from f, f_x, f_y and f_xy of the spline at the
    cell's four corners (bicubic Hermite interpolation).  That is exact for
    an interpolating spline whose knots are grid points (FITPACK with
    ``s=0``): each cell lies inside one knot interval, where the spline is
    one bicubic polynomial, and 16 corner values fix a bicubic.

    Parameters
    ----------
    spline : scipy.interpolate.RectBivariateSpline
        Cubic in both directions.
    x, y : array_like
        Strictly increasing grid nodes (at least 2 each).

    Returns
    -------
    coeffs : ndarray, shape (len(x) − 1, len(y) − 1, 4, 4)
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    X, Y = np.meshgrid(x, y, indexing="ij")
    f = spline.ev(X, Y)
    fx = spline.ev(X, Y, dx=1)
    fy = spline.ev(X, Y, dy=1)
    fxy = spline.ev(X, Y, dx=1, dy=1)
    hx = np.diff(x)[:, None]
    hy = np.diff(y)[None, :]
    # F[p, q]: p over (f(0,.), f(1,.), f_t(0,.), f_t(1,.)), q likewise in u
    F = np.empty((x.size - 1, y.size - 1, 4, 4))
    for p, (di, deriv_x) in enumerate(((0, False), (1, False),
                                       (0, True), (1, True))):
        for q, (dj, deriv_y) in enumerate(((0, False), (1, False),
                                           (0, True), (1, True))):
            src = (fxy if deriv_x and deriv_y else fx if deriv_x
                   else fy if deriv_y else f)
            block = src[di:src.shape[0] - 1 + di, dj:src.shape[1] - 1 + dj]
            scale = (hx if deriv_x else 1.0) * (hy if deriv_y else 1.0)
            F[:, :, p, q] = block * scale
    return np.ascontiguousarray(np.einsum("ap,ijpq,bq->ijab", _M, F, _M))


def bicubic_kernels(jit=None):
    """The point and array evaluators of bicubic patches, compiled by `jit`.

    Parameters
    ----------
    jit : callable, optional
        A compiler such as ``numba.njit`` for the array evaluator (the
        point evaluator is then :func:`windctl.kernels.compiled`'s);
        default none (pure Python).

    Returns
    -------
    point, evaluate : callable
        ``point(coeffs, x_nodes, y_nodes, x, y) -> (f, f_x, f_y)``
        (:func:`bicubic_eval_point`) and ``evaluate(coeffs, x_nodes,
        y_nodes, x, y)`` on 1-D float arrays of the same length ->
        three arrays (it calls the compiled `point`).
    """
    if jit is None:
        point = bicubic_eval_point
        jit = (lambda f: f)
    else:       # the kernels' compiled copy (it calls its own helpers)
        point = kernels.compiled().bicubic_eval_point

    def evaluate(coeffs, x_nodes, y_nodes, x, y):
        n = x.shape[0]
        f = np.empty(n)
        fx = np.empty(n)
        fy = np.empty(n)
        for k in range(n):
            f[k], fx[k], fy[k] = point(coeffs, x_nodes, y_nodes, x[k], y[k])
        return f, fx, fy

    return point, jit(evaluate)


def bicubic_eval(coeffs, x_nodes, y_nodes, x, y):
    """:func:`bicubic_eval_point` over 1-D float arrays `x`, `y` (same
    length); returns three arrays (f, f_x, f_y).  Pure Python; for numba,
    ``bicubic_kernels(numba.njit)``."""
    return _PY_EVAL(coeffs, x_nodes, y_nodes, np.asarray(x, dtype=float),
                    np.asarray(y, dtype=float))


_PY_EVAL = bicubic_kernels()[1]
