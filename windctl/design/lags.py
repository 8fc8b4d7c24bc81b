"""Loop elements: the lags that a real control loop adds to the rotor.

Linearised, the rotor is first order (:mod:`windctl.model.linear`): its phase
never reaches −180°, so the ultimate gain of Ziegler–Nichols does not exist
for the bare plant.  A real loop has lags — the sampling and zero-order
hold of a digital controller, the actuator, the speed-sensor filter,
transport delays — and they set the phase crossover.  Each continuous
element here is a SISO :class:`control.TransferFunction` with unit DC gain,
and :class:`LoopLags` composes them.

Two analyses (:data:`ANALYSES`, :meth:`LoopLags.open_loop`)
------------------------------------------------------------
``"sampled"`` (the default whenever a sample period is set)
    The loop as windctl simulates it: the plant and the continuous lags
    (actuator, sensor filter) discretised exactly with a zero-order hold
    (:func:`control.sample_system` with ``'zoh'``), and the delays as
    whole samples z⁻ᵏ (e.g. the one-sample delay of the power
    measurement).  Exact at every frequency up to Nyquist, π/Ts.
``"continuous"``
    For continuous controllers: the loop G(s)·H(s), with the delays as
    Padé approximants and, if a sample period is given, the zero-order
    hold as a half-sample delay Ts/2 (:func:`zoh_delay`) — an
    approximation that is only fair well below Nyquist (at a first-order
    plant's ultimate gain it is 1.57 times too high).

Default lags (:func:`default_lags`, ``--lags default``)
-------------------------------------------------------
* Sampling: Ts = 0.05 s, the sample period of windctl's sampled loops.
* Torque actuator (``torque-speed``, ``torque-power``): first order,
  τ = 0.02 s — the converter model of the wind-turbine fault-tolerant
  control benchmark (Odgaard, Stoustrup & Kinnaert, IEEE TCST 21(4),
  2013: α_gc = 50 rad/s).
* Pitch actuator (``pitch-speed``): second order, ω_n = 11.11 rad/s,
  ζ = 0.6 — the hydraulic pitch model of the same benchmark.
* No speed-sensor filter and no extra transport delay: the paper's model
  has neither.

The defaults fix Tu and Ku of the ultimate-gain method: change them
(``zoh=...,actuator=...``) to match the controller actually used.
"""

from dataclasses import dataclass, asdict

import numpy as np
import control as ct

from .._checks import check_choice, check_positive

__all__ = ["zoh_delay", "pade_delay", "first_order_lag", "second_order_lag",
           "sensor_filter", "LoopLags", "default_lags", "parse_lags",
           "LAG_KEYS", "DEFAULT_SAMPLE_PERIOD", "ANALYSES"]

#: Sample period of the default lags (s).
DEFAULT_SAMPLE_PERIOD = 0.05

#: The analyses of :meth:`LoopLags.open_loop`.
ANALYSES = ("sampled", "continuous")

#: ``key=value`` keys of :func:`parse_lags` → :class:`LoopLags` field.
LAG_KEYS = {"zoh": "sample_period", "actuator": "actuator_tau",
            "actuator-wn": "actuator_omega_n",
            "actuator-zeta": "actuator_zeta", "sensor": "sensor_tau",
            "delay": "delay", "pade-order": "pade_order"}


def _check_order(order):
    if isinstance(order, bool) or not isinstance(order, (int, np.integer)) \
            or not 1 <= order <= 10:
        raise ValueError(
            f"order must be an integer from 1 to 10, got {order!r}")
    return int(order)


def pade_delay(L, order=2):
    """A pure delay e^(−L s) as a Padé approximant.

    Parameters
    ----------
    L : float
        Delay (s), > 0.
    order : int, optional
        Order of the (order, order) Padé approximant, 1–10 (default 2).

    Returns
    -------
    H : control.TransferFunction
        Unit DC gain; all-pass; phase ≈ −ωL for ωL ≲ order.

    Raises
    ------
    ValueError
        If L ≤ 0 or the order is not an integer from 1 to 10.

    Examples
    --------
    >>> H = windctl.design.lags.pade_delay(0.1)
    >>> float(H.dcgain()), round(float(abs(H(2j))), 12)
    (1.0, 1.0)
    """
    L = check_positive("L", L)
    num, den = ct.pade(L, _check_order(order))
    return ct.tf(num, den)


def zoh_delay(Ts, order=2):
    """The average delay Ts/2 of a zero-order hold, as a Padé approximant.

    A sampled controller followed by a zero-order hold behaves, below the
    Nyquist frequency, like a delay of half a sample:
    (1 − e^(−Ts s))/(Ts s) ≈ e^(−Ts s/2).

    Parameters
    ----------
    Ts : float
        Sample period (s), > 0.
    order : int, optional
        Padé order (default 2).

    Returns
    -------
    H : control.TransferFunction
        :func:`pade_delay` of Ts/2.

    Examples
    --------
    >>> H = windctl.design.lags.zoh_delay(0.05)
    >>> round(float(-np.angle(H(1j))), 6)        # ≈ ω Ts/2 at 1 rad/s
    0.025
    """
    Ts = check_positive("Ts", Ts)
    return pade_delay(Ts / 2, order)


def first_order_lag(tau):
    """First-order lag 1/(τ s + 1).

    Parameters
    ----------
    tau : float
        Time constant (s), > 0.

    Returns
    -------
    H : control.TransferFunction

    Examples
    --------
    >>> windctl.design.lags.first_order_lag(0.2).poles()
    array([-5.+0.j])
    """
    tau = check_positive("tau", tau)
    return ct.tf([1.0], [tau, 1.0])


def second_order_lag(omega_n, zeta):
    """Second-order lag ω_n²/(s² + 2ζω_n s + ω_n²).

    Parameters
    ----------
    omega_n : float
        Natural frequency (rad/s), > 0.
    zeta : float
        Damping ratio, > 0.

    Returns
    -------
    H : control.TransferFunction

    Examples
    --------
    >>> H = windctl.design.lags.second_order_lag(10.0, 0.5)
    >>> round(float(np.degrees(np.angle(H(10j)))), 6)   # −90° at ω_n
    -90.0
    """
    omega_n = check_positive("omega_n", omega_n)
    zeta = check_positive("zeta", zeta)
    return ct.tf([omega_n ** 2], [1.0, 2 * zeta * omega_n, omega_n ** 2])


def sensor_filter(tau):
    """First-order low-pass filter of a measurement, 1/(τ s + 1).

    The same transfer function as :func:`first_order_lag`, named for its
    place in the loop (after the plant); τ = 1/(2π f_c) for a corner
    frequency f_c in Hz.
    """
    return first_order_lag(tau)


@dataclass(frozen=True)
class LoopLags:
    """The lags of one control loop; every element is optional.

    Parameters
    ----------
    sample_period : float or None
        Ts (s) of a sampled controller with a zero-order hold.  The
        sampled analysis discretises the loop at this period; the
        continuous one models the hold as the delay Ts/2
        (:func:`zoh_delay`).
    actuator_tau : float or None
        First-order actuator time constant (s).
    actuator_omega_n : float or None
        Natural frequency (rad/s) of a second-order actuator (exclusive
        with `actuator_tau`).
    actuator_zeta : float
        Damping ratio of the second-order actuator (default 0.7).
    sensor_tau : float or None
        Time constant (s) of a first-order sensor filter.
    delay : float or None
        Extra pure delay (s), e.g. computation, communication or a
        measurement taken one sample late.  In the sampled analysis it
        must be a whole number of sample periods (z⁻ᵏ).
    pade_order : int
        Padé order of the delays (default 2).

    Raises
    ------
    ValueError
        If a time or frequency is not positive, or both actuator models
        are given.

    Examples
    --------
    >>> LoopLags = windctl.design.lags.LoopLags
    >>> H = LoopLags().transfer_function()           # the bare plant: 1
    >>> H.num[0][0], H.den[0][0]
    (array([1.]), array([1.]))
    >>> LoopLags(actuator_tau=0.2).transfer_function().poles()
    array([-5.+0.j])
    """

    sample_period: float | None = None
    actuator_tau: float | None = None
    actuator_omega_n: float | None = None
    actuator_zeta: float = 0.7
    sensor_tau: float | None = None
    delay: float | None = None
    pade_order: int = 2

    def __post_init__(self):
        for name in ("sample_period", "actuator_tau", "actuator_omega_n",
                     "sensor_tau", "delay"):
            value = getattr(self, name)
            if value is not None:
                object.__setattr__(self, name, check_positive(name, value))
        object.__setattr__(self, "actuator_zeta", check_positive(
            "actuator_zeta", self.actuator_zeta))
        object.__setattr__(self, "pade_order", _check_order(self.pade_order))
        if self.actuator_tau is not None and \
                self.actuator_omega_n is not None:
            raise ValueError("give either actuator_tau (first-order "
                             "actuator) or actuator_omega_n (second-order "
                             "actuator), not both")

    @property
    def is_empty(self):
        """True if no element is set (the bare plant)."""
        return all(getattr(self, f) is None for f in (
            "sample_period", "actuator_tau", "actuator_omega_n",
            "sensor_tau", "delay"))

    @property
    def analysis(self):
        """The default analysis: ``"sampled"`` if a sample period is set,
        else ``"continuous"``."""
        return "continuous" if self.sample_period is None else "sampled"

    def check_analysis(self, analysis=None):
        """The analysis to use: `analysis`, checked, or the default.

        Raises
        ------
        ValueError
            If `analysis` is unknown, or ``"sampled"`` without a sample
            period.
        """
        if analysis is None:
            return self.analysis
        check_choice("analysis", analysis, ANALYSES)
        if analysis == "sampled" and self.sample_period is None:
            raise ValueError("the sampled analysis needs a sample period: "
                             "give one (zoh=Ts) or use analysis="
                             "'continuous'")
        return analysis

    @property
    def delay_samples(self):
        """The delay as a whole number k of sample periods (0 if none).

        Raises
        ------
        ValueError
            If there is no sample period, or the delay is not a whole
            number of them.
        """
        if self.delay is None:
            return 0
        if self.sample_period is None:
            raise ValueError("a delay in samples needs a sample period")
        k = round(self.delay / self.sample_period)
        if k < 1 or abs(k * self.sample_period - self.delay) > \
                1e-9 * self.sample_period:
            raise ValueError(
                f"in the sampled analysis the delay must be a whole number "
                f"of sample periods: delay = {self.delay:g} s, sample "
                f"period = {self.sample_period:g} s (use analysis="
                "'continuous' for a Pade delay)")
        return int(k)

    def continuous_lags(self):
        """Product of the continuous elements only (actuator and sensor
        filter; 1 when neither is set): what the sampled analysis
        discretises together with the plant."""
        H = ct.tf([1.0], [1.0])
        if self.actuator_tau is not None:
            H = H * first_order_lag(self.actuator_tau)
        if self.actuator_omega_n is not None:
            H = H * second_order_lag(self.actuator_omega_n,
                                     self.actuator_zeta)
        if self.sensor_tau is not None:
            H = H * sensor_filter(self.sensor_tau)
        return H

    def open_loop(self, G, analysis=None):
        """The plant G with these lags, as the chosen analysis sees it.

        Parameters
        ----------
        G : control.TransferFunction
            SISO continuous-time plant.
        analysis : str, optional
            ``"sampled"``: ZOH(G·H_c)(z)·z⁻ᵏ, with H_c the continuous lags
            (:meth:`continuous_lags`) discretised together with the
            plant by :func:`control.sample_system` (``'zoh'``) and k =
            :attr:`delay_samples`.  ``"continuous"``: G(s)·H(s)
            (:meth:`transfer_function`).  Default :attr:`analysis`.

        Returns
        -------
        L : control.TransferFunction
            Discrete-time (dt = Ts) or continuous-time.

        Raises
        ------
        ValueError
            As :meth:`check_analysis` and :attr:`delay_samples`.

        Examples
        --------
        >>> lags = windctl.design.lags.LoopLags(sample_period=0.1, delay=0.1)
        >>> L = lags.open_loop(windctl.design.lags.first_order_lag(1.0))
        >>> L.dt, [round(float(z.real), 6) for z in L.poles()]  # e^(-0.1), 0
        (0.1, [0.904837, 0.0])
        """
        analysis = self.check_analysis(analysis)
        if analysis == "continuous":
            return G * self.transfer_function()
        T, k = self.sample_period, self.delay_samples
        L = ct.sample_system(G * self.continuous_lags(), T, "zoh")
        if k:
            L = L * ct.tf([1.0], [1.0] + [0.0] * k, T)
        return L

    def transfer_function(self):
        """Product of the elements set (1 when none is), continuous: the
        hold and the delays as Padé approximants.

        Returns
        -------
        H : control.TransferFunction
            SISO, unit DC gain.
        """
        H = ct.tf([1.0], [1.0])
        if self.sample_period is not None:
            H = H * zoh_delay(self.sample_period, self.pade_order)
        if self.actuator_tau is not None:
            H = H * first_order_lag(self.actuator_tau)
        if self.actuator_omega_n is not None:
            H = H * second_order_lag(self.actuator_omega_n,
                                     self.actuator_zeta)
        if self.sensor_tau is not None:
            H = H * sensor_filter(self.sensor_tau)
        if self.delay is not None:
            H = H * pade_delay(self.delay, self.pade_order)
        return H

    def describe(self):
        """One line of text, e.g. ``"zoh Ts=0.05 s, actuator tau=0.02 s"``."""
        parts = []
        if self.sample_period is not None:
            parts.append(f"zoh Ts={self.sample_period:g} s")
        if self.actuator_tau is not None:
            parts.append(f"actuator tau={self.actuator_tau:g} s")
        if self.actuator_omega_n is not None:
            parts.append(f"actuator wn={self.actuator_omega_n:g} rad/s "
                         f"zeta={self.actuator_zeta:g}")
        if self.sensor_tau is not None:
            parts.append(f"sensor tau={self.sensor_tau:g} s")
        if self.delay is not None:
            parts.append(f"delay {self.delay:g} s")
            if self.sample_period is not None:
                k = self.delay / self.sample_period
                if abs(k - round(k)) <= 1e-9 * k:
                    parts[-1] += f" ({round(k)} sample{'s' * (k > 1.5)})"
        return ", ".join(parts) if parts else "none (bare plant)"

    def as_dict(self):
        """The fields as a plain dict (JSON-friendly)."""
        return asdict(self)


def default_lags(loop):
    """The documented default lags of a loop (see the module docstring).

    Parameters
    ----------
    loop : str
        ``"torque-speed"``, ``"pitch-speed"`` or ``"torque-power"``.

    Returns
    -------
    lags : LoopLags

    Raises
    ------
    ValueError
        If the loop is unknown.

    Examples
    --------
    >>> windctl.design.lags.default_lags("pitch-speed").describe()
    'zoh Ts=0.05 s, actuator wn=11.11 rad/s zeta=0.6'
    """
    if loop in ("torque-speed", "torque-power"):
        return LoopLags(sample_period=DEFAULT_SAMPLE_PERIOD,
                        actuator_tau=0.02)
    if loop == "pitch-speed":
        return LoopLags(sample_period=DEFAULT_SAMPLE_PERIOD,
                        actuator_omega_n=11.11, actuator_zeta=0.6)
    raise ValueError(f"unknown loop {loop!r}; allowed: 'torque-speed', "
                     "'pitch-speed', 'torque-power'")


def parse_lags(text, loop=None):
    """Lags from a command-line string.

    Parameters
    ----------
    text : str
        ``"none"`` (the bare plant), ``"default"`` (:func:`default_lags`
        of `loop`) or a comma-separated ``key=value`` list with keys
        ``zoh`` (Ts, s), ``actuator`` (τ, s), ``actuator-wn`` (rad/s),
        ``actuator-zeta``, ``sensor`` (τ, s), ``delay`` (s) and
        ``pade-order``, e.g. ``"zoh=0.05,actuator=0.2,delay=0.1"``.
    loop : str, optional
        Needed for ``"default"``.

    Returns
    -------
    lags : LoopLags

    Raises
    ------
    ValueError
        For an unknown key (the message lists the allowed keys), a value
        that is not a number, a non-positive time, or ``"default"``
        without a loop.

    Examples
    --------
    >>> windctl.design.lags.parse_lags("zoh=0.1,sensor=0.05").describe()
    'zoh Ts=0.1 s, sensor tau=0.05 s'
    >>> windctl.design.lags.parse_lags("none").is_empty
    True
    """
    if not isinstance(text, str):
        raise ValueError(f"lags must be a string, got {text!r}")
    spec = text.strip().lower()
    if spec == "none":
        return LoopLags()
    if spec == "default":
        if loop is None:
            raise ValueError("'default' lags depend on the loop: give loop")
        return default_lags(loop)
    values = {}
    for item in filter(None, (s.strip() for s in spec.split(","))):
        key, sep, value = item.partition("=")
        key = key.strip()
        if key not in LAG_KEYS:
            raise ValueError(
                f"unknown lag key {key!r}; allowed: "
                + ", ".join(LAG_KEYS) + " (or 'none', 'default')")
        if not sep:
            raise ValueError(f"lag {key!r} needs a value: {key}=...")
        try:
            number = float(value)
        except ValueError:
            raise ValueError(f"lag {key}={value.strip()!r} is not a "
                             "number") from None
        if key != "pade-order":
            number = check_positive(f"lag {key}", number)
        elif number != int(number):
            raise ValueError(f"pade-order must be an integer, got "
                             f"{value.strip()!r}")
        else:
            number = int(number)
        values[LAG_KEYS[key]] = number
    if not values:
        raise ValueError(f"no lags in {text!r}: use 'none', 'default' or "
                         "key=value pairs with keys " + ", ".join(LAG_KEYS))
    return LoopLags(**values)

