"""A discrete-time PI controller with output limits and anti-windup.

    u_k = K_p e_k + I_k,    I_k = I_{k−1} + K_i dt e_k,    e = y − y*

The error is ``e = y − y*`` (as the iP block; NREL ROSCO uses
e = y* − y with negative gains, the same controller), so the gains carry
the sign of the plant: K_p, K_i > 0 for T_g → ω and β → ω (more
torque or more pitch slows the rotor), K_p, K_i < 0 for T_g → P_e.  The
integral uses the current error (backward Euler), which makes the block
exactly the velocity-form PI u_k = u_{k−1} + K_p Δe_k + K_i dt e_k while it
is not saturated — the PI that an iP with the crude estimator equals.

Anti-windup (``anti_windup``):

``"clamping"`` (default)
    Conditional integration: the integral is frozen while the output is
    saturated and the error would drive it further into saturation.
``"back-calculation"``
    I_k gets the extra term (dt/T_t)(u_k − ū_k), ū the unsaturated
    output; tracking time T_t defaults to T_i = K_p/K_i.
``"none"``
    Plain integration (winds up; for comparison only).

The integral state is the integral *term* I (in units of u), so the block
starts without a bump from any output u0 (I_0 = u0).
"""

from dataclasses import dataclass

import numpy as np
import control as ct

import math

from .._checks import check_real, check_positive, check_choice, \
    check_output
from .limits import freeze_limits
from .. import kernels

__all__ = ["PIParams", "pi_output", "pi_update", "pi_controller",
           "pi_kernel_arrays", "ANTI_WINDUP", "AW_CODES"]

ANTI_WINDUP = ("clamping", "back-calculation", "none")


@dataclass(frozen=True)
class PIParams:
    """Parameters of a PI controller (units of the loop's signals).

    Parameters
    ----------
    Kp : float
        Proportional gain (units of u per unit of e).
    Ki : float
        Integral gain (units of u per unit of e per second).
    u_min, u_max : float
        Output limits (default ±inf).
    rate_limit : float or None
        Largest output rate (units of u per second), default None.
    anti_windup : str
        ``"clamping"`` (default), ``"back-calculation"`` or ``"none"``.
    tracking_time : float or None
        Back-calculation tracking time T_t (s); default K_p/K_i.  Only for
        ``anti_windup="back-calculation"``: with another anti-windup it
        must stay None (it would be ignored).

    Raises
    ------
    ValueError
        If a gain is not finite, both gains are zero, u_min >= u_max,
        rate_limit <= 0, the anti-windup is unknown, back-calculation
        has no usable tracking time, or a tracking time is given without
        back-calculation.
    TypeError
        If a gain is a string or a bool
        (:class:`windctl._checks.InputTypeError`, also a ValueError).
    """

    Kp: float
    Ki: float
    u_min: float = -np.inf
    u_max: float = np.inf
    rate_limit: float = None
    anti_windup: str = "clamping"
    tracking_time: float = None

    def __post_init__(self):
        kp = check_real("Kp", self.Kp)
        ki = check_real("Ki", self.Ki)
        if kp == 0 and ki == 0:
            raise ValueError("Kp and Ki are both zero: the PI does nothing")
        object.__setattr__(self, "Kp", kp)
        object.__setattr__(self, "Ki", ki)
        freeze_limits(self)
        check_choice("anti_windup", self.anti_windup, ANTI_WINDUP)
        if self.anti_windup != "back-calculation" \
                and self.tracking_time is not None:
            raise ValueError(
                f"tracking_time = {self.tracking_time!r} is used only by "
                f"anti_windup='back-calculation', not "
                f"{self.anti_windup!r}; leave it None")
        if self.anti_windup == "back-calculation":
            tt = self.tracking_time
            if tt is None:
                if kp == 0 or ki == 0 or kp / ki <= 0:
                    raise ValueError(
                        "back-calculation needs tracking_time when Kp/Ki "
                        "is not a positive integral time")
                tt = kp / ki
            object.__setattr__(self, "tracking_time",
                               check_positive("tracking_time", tt))


#: The kernels' anti-windup code (``windctl.kernels.AW_*``) of each
#: :data:`ANTI_WINDUP` mode.
AW_CODES = {"clamping": kernels.AW_CLAMPING,
            "back-calculation": kernels.AW_BACK, "none": kernels.AW_NONE}


def _law(x, u, p, dt, t=None, name="pi"):
    """(applied u, unsaturated u, candidate integral, error):
    :func:`windctl.kernels.pi_law`; a non-finite value raises, naming the
    block."""
    max_step = math.inf if p.rate_limit is None else p.rate_limit * dt
    out, raw, integral, e = kernels.pi_law(
        float(x[0]), float(x[1]), float(u[0]), float(u[1]), p.Kp, p.Ki, dt,
        p.u_min, p.u_max, max_step)
    check_output(name, "u (unsaturated PI output)", raw, t)
    return out, raw, integral, e


def pi_output(t, x, u, p, dt, name="pi"):
    """Output ``[u_applied]`` of the PI (pure block function).

    Parameters
    ----------
    t : float
        Time (s), for error messages.
    x : array_like
        State ``[I, u_prev]``: integral term and previous applied output.
    u : array_like
        Inputs ``[y, y_ref]``.
    p : PIParams
    dt : float
        Sample period (s).
    name : str, optional
        Block name for error messages.

    Raises
    ------
    ModelDomainError
        If the PI law's output is not finite (names the block).
    """
    return np.array([_law(x, u, p, dt, t, name)[0]])


def pi_update(t, x, u, p, dt, name="pi"):
    """Next state ``[I, u_applied]`` of the PI, with anti-windup
    (:func:`windctl.kernels.pi_integral`)."""
    out, raw, integral, e = _law(x, u, p, dt, t, name)
    integral = kernels.pi_integral(
        float(x[0]), integral, out, raw, e, p.Ki, dt,
        AW_CODES[p.anti_windup],
        math.nan if p.tracking_time is None else p.tracking_time)
    check_output(name, f"{name}_I", integral, t)
    return np.array([integral, out])


def pi_controller(params, dt, y="omega", y_ref="omega_ref", u="Tg",
                  name="pi"):
    """A PI controller as a discrete-time :class:`control.NonlinearIOSystem`.

    Parameters
    ----------
    params : PIParams
        Gains, limits and anti-windup (bound to this block).
    dt : float
        Sample period (s), > 0.
    y, y_ref, u : str
        Signal names: measured output, reference, control.
    name : str
        System name.

    Returns
    -------
    sys : control.NonlinearIOSystem
        Inputs ``[y, y_ref]``, output ``[u]``, states ``[I, u_prev]``;
        attribute ``windctl_initial_state(signals)`` (a start without bump
        from the signal ``u``).

    Raises
    ------
    ValueError
        If dt <= 0.

    Examples
    --------
    >>> from windctl.control import PIParams, pi_controller
    >>> c = pi_controller(PIParams(Kp=5e5, Ki=1e4, u_min=0, u_max=162e3),
    ...                   dt=0.05)
    >>> c.input_labels, c.output_labels, c.state_labels
    (['omega', 'omega_ref'], ['Tg'], ['pi_I', 'pi_u_prev'])
    """
    if not isinstance(params, PIParams):
        raise TypeError(f"params must be PIParams, got "
                        f"{type(params).__name__}")
    dt = check_positive("dt", dt)

    def outfcn(t, x, u_, prm):
        return pi_output(t, x, u_, params, dt, name)

    def updfcn(t, x, u_, prm):
        return pi_update(t, x, u_, params, dt, name)

    sys = ct.nlsys(updfcn, outfcn, inputs=[y, y_ref], outputs=[u],
                   states=[f"{name}_I", f"{name}_u_prev"], dt=dt, name=name)
    sys.windctl_initial_state = lambda s: np.array([float(s[u]),
                                                    float(s[u])])
    return sys


def pi_kernel_arrays(params, dt, u0):
    """The kernel arrays of a PI started without bump from the output u0
    (the one packer of a :class:`PIParams` for the kernels).

    Returns
    -------
    (prm, st) : (ndarray, ndarray)
        The :data:`windctl.kernels.PI_FIELDS` array (by name, with
        :func:`windctl.kernels.pack_params`) and the state ``[I, u_prev]``
        = ``[u0, u0]``.

    Examples
    --------
    >>> prm, st = pi_kernel_arrays(PIParams(Kp=5e5, Ki=1e4, rate_limit=2e4),
    ...                            0.05, 6e4)
    >>> float(prm[kernels.PI_MAXSTEP]), st.tolist()
    (1000.0, [60000.0, 60000.0])
    """
    dt = check_positive("dt", dt)
    prm = kernels.pack_params(
        params, kernels.PI_FIELDS, dt=dt,
        max_step=math.inf if params.rate_limit is None
        else params.rate_limit * dt,
        anti_windup_code=AW_CODES[params.anti_windup])
    return prm, np.array([float(u0), float(u0)])
