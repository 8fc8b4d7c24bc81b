"""Input validation shared by every windctl module.

Every public function of windctl checks its arguments with these helpers, so
that a bad input gets a clear :class:`ValueError` that names the argument,
instead of a NaN or an error from deep inside numpy.
"""

import math
import numbers

import numpy as np

__all__ = ["ModelDomainError", "InputTypeError", "check_output",
           "check_finite",
           "check_real", "check_positive", "check_bool", "check_int",
           "check_instance", "check_time_grid", "check_choice",
           "check_seed", "MarginWarning", "margin_shortfall",
           "check_mode_resolved", "RK4_MODE_LIMIT"]


class InputTypeError(TypeError, ValueError):
    """An argument of the wrong type (a string or a bool for a number...).

    A :class:`TypeError` that is also a :class:`ValueError` (as numpy's
    ``AxisError`` is both a ValueError and an IndexError), so that code
    catching the ValueError of windctl's checks catches it too.
    """


class MarginWarning(UserWarning):
    """A tuned loop whose stability margins are below the usual rules
    (:func:`margin_shortfall`)."""


def margin_shortfall(gain_margin, phase_margin, min_gain_margin,
                     min_phase_margin):
    """The one-line reason a loop's margins fall short, or None.

    Parameters
    ----------
    gain_margin : float
        Gain margin (factor; inf if none).
    phase_margin : float
        Phase margin (deg; inf if no gain crossover).
    min_gain_margin, min_phase_margin : float
        The rules (factor, deg).

    Examples
    --------
    >>> margin_shortfall(1.47, 11.1, 2.0, 30.0)
    'gain margin 1.47 < 2 and phase margin 11.1 deg < 30 deg'
    >>> margin_shortfall(3.0, 45.0, 2.0, 30.0) is None
    True
    """
    parts = []
    if gain_margin < min_gain_margin:
        parts.append(f"gain margin {gain_margin:.3g} < {min_gain_margin:g}")
    if phase_margin < min_phase_margin:
        parts.append(f"phase margin {phase_margin:.3g} deg < "
                     f"{min_phase_margin:g} deg")
    return " and ".join(parts) or None


class ModelDomainError(ValueError):
    """A signal left the domain where the turbine model is defined.

    Raised inside a simulation (the message names the time and the signal)
    and at the API (the message names the argument).

    Attributes
    ----------
    signal : str
        Name of the offending signal or argument.
    value : float
        Offending value.
    time : float or None
        Simulation time at which it happened, if known.
    block : str or None
        Name of the block that produced the value, if known.
    """

    def __init__(self, signal, value, requirement, time=None, block=None):
        self.signal, self.value, self.time = signal, value, time
        self.block = block
        where = "" if time is None else f" at t = {time:.6g} s"
        who = "" if block is None else f"block {block!r}: "
        super().__init__(
            f"{who}{signal} = {value!r}{where} is outside the model's "
            f"domain: {requirement}")


def check_output(block, signal, value, t):
    """Return `value` (a float) if it is finite, else raise a
    :class:`ModelDomainError` naming the block, signal and time."""
    if not math.isfinite(value):
        raise ModelDomainError(signal, float(value),
                               "the block produced a non-finite value", t,
                               block=block)
    return value


def check_finite(name, value):
    """Return `value` as a float array after checking it is finite.

    Raises
    ------
    InputTypeError
        If `value` is not numeric (strings are refused, not converted).
    ValueError
        If `value` holds NaN or infinity.
    """
    try:
        raw = np.asarray(value)
        if raw.dtype.kind == "c" or (raw.dtype.kind in "USO"
                                     and not _numeric_objects(raw)):
            raise TypeError
        arr = raw.astype(float)
    except (TypeError, ValueError):
        raise InputTypeError(f"{name} must be numeric, got "
                             f"{value!r}") from None
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return arr


def _numeric_objects(value):
    """True for an object array of numbers only (e.g. a list mixing
    ints and numpy floats)."""
    flat = np.asarray(value, dtype=object).ravel()
    return all(isinstance(x, numbers.Real) and not isinstance(x, bool)
               for x in flat)


def check_real(name, value, finite=True):
    """Return `value` as a float after checking it is one real number.

    A real number is a Python or numpy int or float, or a 0-d numeric
    array; a bool, a string or a sequence is refused (no silent
    ``float("1")`` or ``True`` read as 1).

    Parameters
    ----------
    name : str
        Name of the argument (for the message).
    value : object
    finite : bool
        Also refuse NaN and ±inf (default True); with False only NaN.

    Returns
    -------
    value : float

    Raises
    ------
    InputTypeError
        If `value` is not a real number (a TypeError and a ValueError).
    ValueError
        If it is NaN, or infinite with ``finite=True``.

    Examples
    --------
    >>> from windctl._checks import check_real
    >>> check_real("Kp", 2)
    2.0
    >>> check_real("Kp", "1")
    Traceback (most recent call last):
    ...
    windctl._checks.InputTypeError: Kp must be a real number, got '1' (str)
    """
    ok = (isinstance(value, numbers.Real)
          or (isinstance(value, np.ndarray) and value.ndim == 0
              and value.dtype.kind in "iuf"))
    if not ok or isinstance(value, (bool, np.bool_)):
        raise InputTypeError(f"{name} must be a real number, got {value!r} "
                             f"({type(value).__name__})")
    val = float(value)
    if finite and not math.isfinite(val):
        raise ValueError(f"{name} must be finite, got {val!r}")
    if math.isnan(val):
        raise ValueError(f"{name} must not be NaN")
    return val


def check_positive(name, value, allow_zero=False):
    """Return `value` as a float after checking it is finite and > 0.

    Raises
    ------
    InputTypeError
        If `value` is not a real number (:func:`check_real`).
    ValueError
        If `value` is not a finite positive number (or non-negative, with
        ``allow_zero=True``).
    """
    val = check_real(name, value)
    if val < 0 or (val == 0 and not allow_zero):
        kind = "non-negative" if allow_zero else "positive"
        raise ValueError(f"{name} must be {kind}, got {val!r}")
    return val


def check_bool(name, value):
    """Return `value` as a bool after checking it is one (``True``,
    ``False`` or a numpy bool): a string such as ``"no"`` is refused, not
    read as True.

    Raises
    ------
    InputTypeError
        If `value` is not a bool.
    """
    if not isinstance(value, (bool, np.bool_)):
        raise InputTypeError(f"{name} must be True or False, got {value!r} "
                             f"({type(value).__name__})")
    return bool(value)


def check_int(name, value, minimum=None, maximum=None):
    """Return `value` as an int after checking it is a whole number in
    [minimum, maximum] (either bound optional); a bool, a float such as
    1.5 or a string is refused.

    Raises
    ------
    InputTypeError
        If `value` is not an integer.
    ValueError
        If it lies outside the bounds.
    """
    if isinstance(value, (bool, np.bool_)) or not isinstance(
            value, numbers.Integral):
        raise InputTypeError(f"{name} must be an integer, got {value!r} "
                             f"({type(value).__name__})")
    value = int(value)
    if minimum is not None and value < minimum:
        raise ValueError(f"{name} must be >= {minimum}, got {value}")
    if maximum is not None and value > maximum:
        raise ValueError(f"{name} must be <= {maximum}, got {value}")
    return value


def check_instance(name, value, cls):
    """Return `value` after checking it is an instance of `cls`.

    Raises
    ------
    InputTypeError
        Naming the expected and the given type.
    """
    if not isinstance(value, cls):
        raise InputTypeError(f"{name} must be a {cls.__name__}, got "
                             f"{value!r} ({type(value).__name__})")
    return value


def check_time_grid(t, name="t"):
    """Return `t` as a 1-D float array after checking it strictly increases.

    Raises
    ------
    ValueError
        If `t` is not 1-D, has fewer than two points, is not finite or does
        not strictly increase.
    """
    arr = check_finite(name, t)
    if arr.ndim != 1 or arr.size < 2:
        raise ValueError(
            f"{name} must be a 1-D time grid with at least two points, "
            f"got shape {arr.shape}")
    bad = np.flatnonzero(np.diff(arr) <= 0)
    if bad.size:
        i = int(bad[0])
        raise ValueError(
            f"{name} must strictly increase: {name}[{i}] = {arr[i]!r} is "
            f"followed by {name}[{i + 1}] = {arr[i + 1]!r}")
    return arr


def check_choice(name, value, allowed):
    """Return `value` if it is one of `allowed`, else raise a ValueError
    that lists the allowed values."""
    if value not in allowed:
        raise ValueError(
            f"unknown {name} {value!r}; allowed: "
            + ", ".join(repr(a) for a in allowed))
    return value


def check_seed(seed):
    """Return a random seed as an int after checking it is an integer
    >= 0 (not a bool).

    Raises
    ------
    TypeError
        If `seed` is not an integer.
    ValueError
        If `seed` < 0.

    Examples
    --------
    >>> check_seed(3)
    3
    """
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral):
        raise TypeError(f"seed must be an integer >= 0, got {seed!r}")
    if seed < 0:
        raise ValueError(f"seed must be an integer >= 0, got {seed!r}")
    return int(seed)


#: The largest f·h (mode frequency × integration step) that classical RK4
#: integrates stably: its stability region reaches 2√2 on the imaginary
#: axis, so 2π f h < 2√2, f h < √2/π ≈ 0.45 (below the Nyquist 0.5).
RK4_MODE_LIMIT = math.sqrt(2.0) / math.pi


def check_mode_resolved(mode, frequency, h):
    """Check that the mode `mode` at `frequency` (Hz) is resolved by the
    integration step `h` (s): f h < :data:`RK4_MODE_LIMIT`, below the
    Nyquist frequency 1/(2h) of the step.

    Raises
    ------
    ValueError
        Naming the mode, its frequency and the step that would resolve it.

    Examples
    --------
    >>> check_mode_resolved("drivetrain", 2.2, 0.25)
    Traceback (most recent call last):
    ...
    ValueError: the drivetrain mode (2.2 Hz) is not resolved by the turbine's step h = dt/substeps = 0.25 s (Nyquist 2 Hz): RK4 needs f*h < 0.45; use dt/substeps <= 0.2 s
    """
    if frequency * h < RK4_MODE_LIMIT:
        return
    need = RK4_MODE_LIMIT / frequency
    digits = 10 ** math.floor(math.log10(need))
    need = math.floor(need / digits) * digits
    raise ValueError(
        f"the {mode} mode ({frequency:.3g} Hz) is not resolved by the "
        f"turbine's step h = dt/substeps = {h:g} s (Nyquist "
        f"{0.5 / h:.3g} Hz): RK4 needs f*h < {RK4_MODE_LIMIT:.2f}; use "
        f"dt/substeps <= {need:.3g} s")
