"""The intelligent proportional (iP) controller of model-free control.

Section III of Lafont et al.: the plant is replaced by the *ultra-local
model*

    dy/dt = F + α u,

F is estimated from the recent past of y and of the *applied* u, and the
loop is closed with the iP law

    u = −(F_est − dy*/dt + K_P e) / α,    e = y − y*,

which gives de/dt + K_P e = F − F_est.

Sign convention (``e = y − y*``, as the paper writes it): the loop is
stable for **K_P > 0**, and **α carries the sign of the plant's input
gain** ∂(dy/dt)/∂u (negative for T_g → ω and β → ω, positive for T_g →
P_e).  The paper's tables print (K_P, α) = (−0.45, 5e−4) and (−4, 1) for
the speed loops; read with u = −T_g (or u = −β) and e = y* − y they are
this convention with both signs flipped — see
:mod:`windctl.studies.scenarios` for the presets and the documented conversion.

Estimators of F over a window of N = round(window/dt) samples
(τ = N dt), all fed with the applied (saturated, rate-limited) u, which is
the iP's natural anti-windup:

``"algebraic"`` (the paper's first approach)
    The discrete, exact form of
    F_est = −(6/τ³) ∫₀^τ [(τ − 2σ) y(σ) + α σ(τ − σ) u(σ)] dσ:
    F_est = Σ a_j y_{k−N+j} − α Σ b_i u_{k−N+i}, with a_j the
    least-squares slope weights over the N + 1 samples and
    b_i = dt Σ_{j>i} a_j.  These weights tend to the integral's kernels as
    dt → 0, and they make the estimate *exact* for the sampled ultra-local
    model y_{k+1} = y_k + dt (F + α u_k) with constant F and any u.
``"mean"`` (the meaningful form of the second approach)
    The window mean of dy/dt − α u:
    F_est = (y_k − y_{k−N})/τ − α mean(u_{k−N}, …, u_{k−1}).
``"crude"``
    One-sample estimate F_est = (y_k − y_{k−1})/dt − α u_{k−1} (N = 1).
    With it the iP *is* a velocity-form PI with K_p = −1/(α dt) and
    K_i = −K_P/(α dt) (Fliess & Join's iP–PI correspondence).

The block math is in the pure functions :func:`ip_output` and
:func:`ip_update`; the parameters are bound when the block is built, so
that two iP blocks in one :func:`control.interconnect` keep their own
gains.
"""

from dataclasses import dataclass

import numpy as np
import control as ct

from .._checks import check_real, check_positive, check_bool, \
    check_choice, check_output
from .limits import freeze_limits, apply_limits
from .. import kernels

__all__ = ["IPParams", "IPDesign", "ip_design", "ip_output", "ip_update",
           "ip_controller", "ip_initial_state", "ip_kernel_arrays",
           "ESTIMATORS", "ESTIMATOR_FORMS", "SLIDING_MIN_N"]

ESTIMATORS = ("algebraic", "mean", "crude")

#: Forms of the estimate on the kernels: ``"direct"`` (the weighted sums
#: of the window, O(N) per sample, the form of :func:`ip_controller`),
#: ``"sliding"`` (O(1) running sums, re-synchronised once per window) and
#: ``"auto"`` (sliding for windows longer than :data:`SLIDING_MIN_N`).
ESTIMATOR_FORMS = ("auto", "direct", "sliding")

#: Window length (samples) above which ``estimator_form="auto"`` uses the
#: O(1) sliding sums.
SLIDING_MIN_N = 64

#: The kernels' estimator code (``windctl.kernels.EST_*``) of each
#: estimator ("crude" is the mean over its one-sample window).
EST_CODES = {"algebraic": kernels.EST_ALGEBRAIC, "mean": kernels.EST_MEAN,
             "crude": kernels.EST_MEAN}


@dataclass(frozen=True)
class IPParams:
    """Parameters of an iP controller (units of the loop's signals).

    Parameters
    ----------
    K_P : float
        Proportional gain (1/s); the error decays as exp(−K_P t) when
        F_est = F, so K_P > 0 for a stable loop.
    alpha : float
        Input gain of the ultra-local model ((units of y)/s per unit of u);
        non-zero, with the sign of the plant's input gain.
    window : float
        Estimation window τ in seconds (rounded to whole samples); unused by
        the ``"crude"`` estimator.
    estimator : str
        ``"algebraic"`` (default), ``"mean"`` or ``"crude"``.
    u_min, u_max : float
        Output limits (default ±inf).
    rate_limit : float or None
        Largest output rate (units of u per second), default None.
    reference_derivative : bool
        Use dy*/dt (backward difference of the reference) in the law
        (default True, as the paper's iP).
    allow_negative_gain : bool
        Accept K_P <= 0 (default False).  The error then does not decay
        (de/dt = K_P' e with K_P' = −K_P >= 0 when F_est = F): only for
        showing such a reading, e.g. the paper's printed signs taken
        literally (``ScenarioOptions(ip_signs="literal")``).

    Raises
    ------
    ValueError
        If K_P <= 0 (without `allow_negative_gain`), α = 0, a value is not finite, u_min >= u_max,
        window <= 0, rate_limit <= 0 or the estimator is unknown.
    TypeError
        If a number is a string or a bool, or `reference_derivative` is
        not a bool (:class:`windctl._checks.InputTypeError`, also a
        ValueError).
    """

    K_P: float
    alpha: float
    window: float = 1.0
    estimator: str = "algebraic"
    u_min: float = -np.inf
    u_max: float = np.inf
    rate_limit: float = None
    reference_derivative: bool = True
    allow_negative_gain: bool = False

    def __post_init__(self):
        k_p = check_real("K_P", self.K_P)
        object.__setattr__(self, "allow_negative_gain", check_bool(
            "allow_negative_gain", self.allow_negative_gain))
        if not (k_p > 0 or self.allow_negative_gain):
            raise ValueError(f"K_P must be > 0 (the error decays as "
                             f"exp(-K_P t); the sign of the plant goes in "
                             f"alpha; allow_negative_gain=True to run it anyway), "
                             f"got K_P = {k_p!r}")
        object.__setattr__(self, "K_P", k_p)
        alpha = check_real("alpha", self.alpha)
        if alpha == 0:
            raise ValueError("alpha must be non-zero (it divides the iP "
                             "law); give it the sign of the plant's gain")
        object.__setattr__(self, "alpha", alpha)
        object.__setattr__(self, "window",
                           check_positive("window", self.window))
        check_choice("estimator", self.estimator, ESTIMATORS)
        object.__setattr__(self, "reference_derivative", check_bool(
            "reference_derivative", self.reference_derivative))
        freeze_limits(self)


@dataclass(frozen=True)
class IPDesign:
    """An iP bound to a sample period: what the block functions use.

    Attributes
    ----------
    params : IPParams
    dt : float
        Sample period (s).
    n : int
        Window length in samples (1 for the crude estimator).
    y_weights : ndarray
        Weights a_j of y_{k−n}, …, y_k (n + 1 values).
    u_weights : ndarray
        Weights b_i of u_{k−n}, …, u_{k−1} (n values), sum 1.
    max_step : float or None
        Largest output change per sample.
    """

    params: IPParams
    dt: float
    n: int
    y_weights: np.ndarray
    u_weights: np.ndarray
    max_step: float


def ip_design(params, dt):
    """Bind an :class:`IPParams` to the sample period `dt`.

    Parameters
    ----------
    params : IPParams
    dt : float
        Sample period (s), > 0.

    Returns
    -------
    design : IPDesign

    Raises
    ------
    ValueError
        If dt <= 0, or the window is shorter than two samples (for the
        ``"algebraic"`` and ``"mean"`` estimators).

    Examples
    --------
    >>> d = windctl.control.ip_design(
    ...     windctl.control.IPParams(K_P=1, alpha=1, window=0.5), 0.1)
    >>> d.n, float(d.u_weights.sum())
    (5, 1.0)
    """
    if not isinstance(params, IPParams):
        raise TypeError(f"params must be IPParams, got "
                        f"{type(params).__name__}")
    dt = check_positive("dt", dt)
    if params.estimator == "crude":
        n = 1
    else:
        n = int(round(params.window / dt))
        if n < 2:
            raise ValueError(
                f"the window ({params.window:g} s) must span at least two "
                f"samples of dt = {dt:g} s (use estimator='crude' for the "
                "one-sample estimate)")
    j = np.arange(n + 1, dtype=float)
    if params.estimator == "mean" or n == 1:
        a = np.zeros(n + 1)
        a[0], a[-1] = -1.0 / (n * dt), 1.0 / (n * dt)
        b = np.full(n, 1.0 / n)
    else:
        c = j - n / 2.0
        a = c / (dt * np.sum(c ** 2))
        b = dt * np.cumsum(a[::-1])[::-1][1:]     # b_i = dt Σ_{j>i} a_j
    max_step = None if params.rate_limit is None else params.rate_limit * dt
    return IPDesign(params=params, dt=dt, n=n, y_weights=a, u_weights=b,
                    max_step=max_step)


def _law(x, u, d, t=None, name="ip"):
    """(applied u, F_est) at the current sample (the kernels of
    :mod:`windctl.kernels`); non-finite values raise, naming the block."""
    p, n = d.params, d.n
    y, y_ref = float(u[0]), float(u[1])
    f_est = kernels.ip_estimate(d.y_weights, d.u_weights, p.alpha, x[:n],
                                x[n:2 * n], y)
    check_output(name, f"{name}_F", f_est, t)
    command = kernels.ip_law(f_est, y, y_ref, float(x[2 * n]), p.K_P,
                             p.alpha, d.dt, p.reference_derivative)
    check_output(name, "u (iP law)", command, t)
    return apply_limits(command, float(x[2 * n - 1]), p.u_min, p.u_max,
                        d.max_step), f_est


def ip_output(t, x, u, design, name="ip"):
    """Outputs ``[u, F_est]`` of the iP (pure block function).

    Parameters
    ----------
    t : float
        Time (s), unused.
    x : array_like
        State: y_{k−n}, …, y_{k−1}, u_{k−n}, …, u_{k−1}, y*_{k−1}.
    u : array_like
        Inputs ``[y, y_ref]``.
    design : IPDesign
    name : str, optional
        Block name for error messages.

    Returns
    -------
    y : ndarray
        ``[u_applied, F_est]``.

    Raises
    ------
    ModelDomainError
        If F_est or the law's output is not finite (names the block).
    """
    return np.array(_law(x, u, design, t, name))


def ip_update(t, x, u, design, name="ip"):
    """Next state of the iP: the windows shifted by one sample."""
    n = design.n
    u_applied, _ = _law(x, u, design, t, name)
    return np.concatenate((x[1:n], [u[0]], x[n + 1:2 * n], [u_applied],
                           [u[1]]))


def ip_initial_state(design, y0, u0, y_ref0=None):
    """State of an iP that has seen y = y0 and u = u0 for a whole window.

    Parameters
    ----------
    design : IPDesign
    y0 : float
        Past output value.
    u0 : float
        Past applied control.
    y_ref0 : float, optional
        Past reference (default y0).

    Returns
    -------
    x0 : ndarray
    """
    n = design.n
    y_ref0 = y0 if y_ref0 is None else y_ref0
    return np.concatenate((np.full(n, float(y0)), np.full(n, float(u0)),
                           [float(y_ref0)]))


def ip_controller(params, dt, y="omega", y_ref="omega_ref", u="Tg",
                  name="ip"):
    """An iP controller as a discrete-time :class:`control.NonlinearIOSystem`.

    Parameters
    ----------
    params : IPParams
        Gains, window, estimator and limits (bound to this block).
    dt : float
        Sample period (s), > 0.
    y, y_ref, u : str
        Signal names: measured output, reference, control.
    name : str
        System name.

    Returns
    -------
    sys : control.NonlinearIOSystem
        Inputs ``[y, y_ref]``; outputs ``[u, "<name>_F"]``: the applied
        control and the estimate F_est; 2n + 1 states (the windows of y and of the
        applied u, and the previous reference).  The block has an
        attribute ``windctl_initial_state(signals)`` (signals: a dict of
        signal values at t = 0) used by
        :func:`windctl.sim.loops.initial_state`.

    Raises
    ------
    ValueError
        As :func:`ip_design`.

    Examples
    --------
    >>> from windctl.control import IPParams, ip_controller
    >>> c = ip_controller(IPParams(K_P=0.45, alpha=-5e-7, window=1.0,
    ...                            u_min=0, u_max=162e3), dt=0.05)
    >>> c.input_labels, c.output_labels
    (['omega', 'omega_ref'], ['Tg', 'ip_F'])
    """
    d = ip_design(params, dt)
    n = d.n

    def outfcn(t, x, u_, p):
        return ip_output(t, x, u_, d, name)

    def updfcn(t, x, u_, p):
        return ip_update(t, x, u_, d, name)

    states = ([f"{y}[k-{n - i}]" for i in range(n)]
              + [f"{u}[k-{n - i}]" for i in range(n)] + [f"{y_ref}[k-1]"])
    sys = ct.nlsys(updfcn, outfcn, inputs=[y, y_ref],
                   outputs=[u, f"{name}_F"], states=states, dt=d.dt,
                   name=name)
    sys.windctl_design = d
    sys.windctl_initial_state = lambda s: ip_initial_state(
        d, s[y], s[u], s.get(y_ref))
    return sys


def ip_kernel_arrays(params, dt, y0, u0, y_ref0=None, estimator_form="direct"):
    """The kernel arrays of an iP that has seen y = y0 and u = u0 for a
    whole window (the one packer of an :class:`IPParams` for the kernels).

    Parameters
    ----------
    params : IPParams
    dt : float
        Sample period (s).
    y0, u0 : float
        Past output and applied control.
    y_ref0 : float, optional
        Past reference (default y0).
    estimator_form : str
        One of :data:`ESTIMATOR_FORMS` (default ``"direct"``, the form of
        the python-control block).

    Returns
    -------
    (prm, a, b, ybuf, ubuf, st) : tuple of ndarray
        The :data:`windctl.kernels.IP_FIELDS` array (by name, with
        :func:`windctl.kernels.pack_params`), the weights of
        :func:`ip_design`, the windows as ring buffers of 2N values and
        the :data:`windctl.kernels.IS_FIELDS` state (sliding sums of the
        windows filled: they are read in the sliding form only).  Fresh,
        writable arrays.

    Raises
    ------
    ValueError
        As :func:`ip_design`, or if the form is unknown.

    Examples
    --------
    >>> prm, a, b, ybuf, ubuf, st = ip_kernel_arrays(
    ...     IPParams(K_P=1, alpha=1, window=0.5), 0.1, 2.0, 3.0)
    >>> int(prm[kernels.IP_N]), ybuf.size, float(st[kernels.IS_SY0])
    (5, 10, 10.0)
    """
    check_choice("estimator_form", estimator_form, ESTIMATOR_FORMS)
    d = ip_design(params, dt)
    n = d.n
    sliding = estimator_form == "sliding" or (estimator_form == "auto"
                                              and n > SLIDING_MIN_N)
    prm = kernels.pack_params(
        params, kernels.IP_FIELDS, dt=d.dt,
        max_step=np.inf if d.max_step is None else d.max_step,
        estimator_code=EST_CODES[params.estimator], n=n, sliding=sliding)
    ybuf, ubuf = np.full(2 * n, float(y0)), np.full(2 * n, float(u0))
    st = np.zeros(kernels.IS_SIZE)
    st[kernels.IS_YREF] = y0 if y_ref0 is None else y_ref0
    kernels.ip_sliding_sums(ybuf[:n], ubuf[:n],
                            st[kernels.IS_SY0:kernels.IS_SU2 + 1])
    return (prm, np.ascontiguousarray(d.y_weights),
            np.ascontiguousarray(d.u_weights), ybuf, ubuf, st)
