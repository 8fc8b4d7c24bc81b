"""Full-envelope control: a torque law and a pitch law with one switching rule.

One controller block runs the whole envelope, cut-in to cut-out, for any
turbine (signals on the rotor shaft, pitch in degrees).  Its math is
:func:`windctl.kernels.env_output` / :func:`~windctl.kernels.env_update`,
which the fast engine (:func:`windctl.studies.envelope.envelope_response`)
runs too.

Switching rule — "pitch at fine pitch ⇒ torque loop active", with its
converse:

* while the previous pitch command is at fine pitch β_min, the torque
  loop acts (region 2 / 2.5) and the pitch is held at β_min unless the
  torque is at rated (T_g(k−1) ≥ T_rated = P_rated/(η ω_rated));
* once the pitch leaves β_min (region 3) the torque follows the region-3
  law — constant power P_rated/(η ω) or constant torque T_rated — until
  the pitch is back at β_min, and the torque loop resumes from the
  applied torque (its integral, or the iP's window, holds the applied
  value: bumpless).

Why this rule and not ROSCO's set-point smoothing: the two loops can never
act at once (no tuning of a smoothing gain, no fight between the two
speed loops around rated), the hand-over happens only at a saturation of
the other actuator, so it is bumpless by construction, and the same rule
serves the three controllers compared here (baseline, iP, PI) unchanged.
The price: between "torque reaches rated" and "pitch leaves fine pitch"
the speed overshoots ω_rated a little (the pitch loop must first see a
positive speed error); set-point smoothing would start pitching earlier.

Each command is rate limited (the turbine's ``torque_rate_max``,
``pitch_rate_max``) and saturated (torque in [lower, T_rated] in the
torque loop, [0, T_max] in region 3; pitch in [β_min, β_max]).

The laws (:class:`EnvelopeControl`, built by
:func:`windctl.design.baseline.baseline_control`,
:func:`ip_envelope_control` and :func:`pi_envelope_control`):

torque ``"baseline"``
    PI on e = ω − ω_rated with ROSCO's integrator saturation, output in
    [K ω², T_rated]: at low speed the lower limit K ω² is the region-2
    law, near rated the PI holds ω_rated (region 2.5).  With ω_min > 0 a
    second PI (same gains) on e = ω − ω_min, between 0 and K ω², lowers
    that floor below ω_min (region 1.5); above ω_min it sits at K ω².
torque ``"track"``
    iP or PI on e = ω − ω*, ω* = clip(λ_opt V / R, ω_min, ω_rated) (the
    paper's reference, from the measured wind), output in [0, T_rated].
pitch
    PI on e = ω − ω_rated, gains scheduled on the previous pitch command
    (linear between points, constant beyond), or an iP.
"""

import math
from dataclasses import dataclass, field

import numpy as np
import control as ct

from .._checks import check_positive
from .ip import IPParams, ip_design
from .. import kernels

__all__ = ["EnvelopeControl", "envelope_controller", "controller_arrays",
           "TORQUE_LAWS", "ENVELOPE_OUTPUTS", "LAW_INPUTS"]

TORQUE_LAWS = ("constant-power", "constant-torque")

#: Outputs of :func:`envelope_controller`.
ENVELOPE_OUTPUTS = ("Tg", "beta", "omega_ref", "mode")


@dataclass(frozen=True, eq=False)
class EnvelopeControl:
    """A full-envelope controller bound to a turbine (see the module).

    Attributes
    ----------
    name : str
        ``"baseline"``, ``"ip"``, ``"pi"`` or a user's name.
    turbine : TurbineParams
    torque_mode : {"baseline", "track"}
    torque_law : {"constant-power", "constant-torque"}
        Region-3 torque law.
    K : float
        Region-2 gain K (N·m/(rad/s)², rotor shaft), baseline only (0
        otherwise).
    torque_gains : (float, float)
        (Kp, Ki) of the torque PI (N·m per rad/s, N·m per rad), e = ω − ω*;
        None with an iP.
    torque_ip : IPParams or None
    pitch_schedule : (ndarray, ndarray, ndarray)
        (β, Kp, Ki) of the pitch PI (deg; deg per rad/s; deg per rad); one
        point for fixed gains; None with an iP.
    pitch_ip : IPParams or None
    lam_opt : float
        λ_opt of the speed reference ω* of the ``"track"`` torque.
    pitch_alpha_schedule : (ndarray, ndarray) or None
        (β, α) of a pitch iP whose α is scheduled on the previous pitch
        command (linear between points, constant beyond); None: the iP's
        own α.
    torque_block, pitch_block : control.NonlinearIOSystem or None
        A user's own torque or pitch law as a block (python-control path
        only): a discrete-time block of the loop's sample period or a
        static one (``dt=None``) whose inputs are among
        ``omega``, ``v`` and ``omega_ref`` (the torque loop's speed
        reference) and whose output is ``Tg_law`` (N·m, rotor shaft) or
        ``beta_law`` (deg).  The controller applies it as its own laws:
        the same switching, limits and rate limits.  Its initial state is
        ``block.windctl_x0`` if it has states (else zeros).
    """

    name: str
    turbine: object
    torque_mode: str
    torque_law: str
    K: float = 0.0
    torque_gains: tuple = None
    torque_ip: IPParams = None
    pitch_schedule: tuple = None
    pitch_ip: IPParams = None
    lam_opt: float = 0.0
    pitch_alpha_schedule: tuple = None
    notes: dict = field(default_factory=dict)
    torque_block: object = None
    pitch_block: object = None

    def __post_init__(self):
        if self.torque_mode not in ("baseline", "track"):
            raise ValueError(f"torque_mode must be 'baseline' or 'track', "
                             f"got {self.torque_mode!r}")
        if self.torque_law not in TORQUE_LAWS:
            raise ValueError(f"torque_law must be one of {TORQUE_LAWS}, got "
                             f"{self.torque_law!r}")
        given = [x is not None for x in (self.torque_gains, self.torque_ip,
                                         self.torque_block)]
        if sum(given) != 1:
            raise ValueError("give exactly one of torque_gains, torque_ip "
                             "and torque_block")
        given = [x is not None for x in (self.pitch_schedule, self.pitch_ip,
                                         self.pitch_block)]
        if sum(given) != 1:
            raise ValueError("give exactly one of pitch_schedule, pitch_ip "
                             "and pitch_block")
        if self.torque_mode == "baseline" and self.torque_gains is None:
            raise ValueError("the baseline torque law is a PI")
        for name, out in (("torque_block", "Tg_law"),
                          ("pitch_block", "beta_law")):
            _check_law_block(name, getattr(self, name), out)
        if self.pitch_alpha_schedule is not None and self.pitch_ip is None:
            raise ValueError("pitch_alpha_schedule needs a pitch iP")

    def parameter_array(self, dt):
        """The ``EP_*`` float array of the kernels for sample period dt."""
        p = self.turbine
        ep = np.zeros(kernels.EP_SIZE)
        ep[kernels.EP_DT] = dt
        ep[kernels.EP_WRATED] = p.omega_rated
        ep[kernels.EP_TRATED] = p.torque_rated
        ep[kernels.EP_TMAX] = p.torque_max
        ep[kernels.EP_PRATED] = p.power_rated
        ep[kernels.EP_ETA] = p.generator_efficiency
        ep[kernels.EP_BMIN] = p.pitch_min
        ep[kernels.EP_BMAX] = p.pitch_max
        ep[kernels.EP_TSTEP] = p.torque_rate_max * dt
        ep[kernels.EP_BSTEP] = p.pitch_rate_max * dt
        ep[kernels.EP_K] = self.K
        ep[kernels.EP_WMIN] = p.omega_min
        ep[kernels.EP_LAMR] = self.lam_opt / p.radius
        ep[kernels.EP_TLAW] = (kernels.TLAW_POWER if self.torque_law ==
                          "constant-power" else kernels.TLAW_TORQUE)
        ep[kernels.EP_TMODE] = (kernels.TQ_BASELINE
                                if self.torque_mode == "baseline"
                                else kernels.TQ_TRACK)
        if self.torque_gains is not None:
            ep[kernels.EP_QKP], ep[kernels.EP_QKI] = self.torque_gains
        ep[kernels.EP_PKIND] = (kernels.CTRL_EXT if self.pitch_block
                                is not None else kernels.CTRL_IP
                                if self.pitch_ip else kernels.CTRL_PI)
        ep[kernels.EP_QKIND] = (kernels.CTRL_EXT if self.torque_block
                                is not None else kernels.CTRL_IP
                                if self.torque_ip else kernels.CTRL_PI)
        ep[kernels.EP_PALPHA] = float(self.pitch_alpha_schedule is not None)
        return ep


#: The signals a user's law block may take as inputs.
LAW_INPUTS = ("omega", "v", "omega_ref")


def _check_law_block(name, block, output):
    if block is None:
        return
    labels = getattr(block, "output_labels", None)
    if labels != [output]:
        raise ValueError(f"{name} must be a python-control block with the "
                         f"one output {output!r}, got outputs {labels!r}")
    extra = [s for s in block.input_labels if s not in LAW_INPUTS]
    if extra:
        raise ValueError(f"{name}'s inputs must be among {LAW_INPUTS}, got "
                         f"{extra[0]!r}")


def _ip_arrays(spec, dt, y0, u0):
    """(prm, a, b, ybuf, ubuf, st) of an iP started from (y0, u0) (the
    layout of :func:`windctl.kernels.run_loop`; direct estimator)."""
    if spec is None:
        z = np.zeros(2)
        return (np.zeros(kernels.IP_SIZE), z, z.copy(), z.copy(), z.copy(),
                np.zeros(kernels.IS_SIZE))
    d = ip_design(spec, dt)
    n = d.n
    est = (kernels.EST_ALGEBRAIC if spec.estimator == "algebraic"
           else kernels.EST_MEAN)
    prm = np.array([spec.K_P, spec.alpha, dt, spec.u_min, spec.u_max,
                    np.inf if d.max_step is None else d.max_step,
                    float(spec.reference_derivative), est, n, 0.0])
    st = np.zeros(kernels.IS_SIZE)
    st[kernels.IS_YREF] = y0
    return (prm, np.ascontiguousarray(d.y_weights),
            np.ascontiguousarray(d.u_weights), np.full(2 * n, float(y0)),
            np.full(2 * n, float(u0)), st)


def controller_arrays(control, dt, omega0, tg0, beta0):
    """The kernel arguments of a controller started at a steady point.

    Returns
    -------
    args : tuple
        ``(ep, sb, skp, ski, es, p_prm, p_a, p_b, p_ybuf, p_ubuf, p_st,
        q_prm, q_a, q_b, q_ybuf, q_ubuf, q_st)`` for
        :func:`windctl.kernels.env_output` (fresh, writable arrays).
    """
    dt = check_positive("dt", dt)
    ep = control.parameter_array(dt)
    if control.pitch_schedule is not None:
        sb, skp, ski = (np.array(a, dtype=float).ravel()
                        for a in control.pitch_schedule)
    elif control.pitch_alpha_schedule is not None:
        sb, skp = (np.array(a, dtype=float).ravel()
                   for a in control.pitch_alpha_schedule)
        ski = np.zeros_like(skp)
    else:
        sb = skp = ski = np.zeros(1)
    es = np.array([tg0, beta0, tg0, beta0, tg0], dtype=float)
    pitch = _ip_arrays(control.pitch_ip, dt, omega0, beta0)
    torque = _ip_arrays(control.torque_ip, dt, omega0, tg0)
    return (ep, sb, skp, ski, es) + pitch + torque


_STATE_PARTS = (4, 8, 9, 10, 14, 15, 16)     # mutable arrays among args


def envelope_controller(control, dt, omega0, tg0, beta0, name="controller"):
    """The full-envelope controller as a discrete-time python-control block.

    Parameters
    ----------
    control : EnvelopeControl
    dt : float
        Sample period (s).
    omega0, tg0, beta0 : float
        The steady point it starts from (rad/s, N·m, deg): previous
        commands, integrals and iP windows as if it had been there.
    name : str

    Returns
    -------
    sys : control.NonlinearIOSystem
        Inputs ``omega`` (rad/s) and ``v`` (m/s) (and ``Tg_law``,
        ``beta_law`` from a user's law blocks); outputs
        :data:`ENVELOPE_OUTPUTS` (T_g in N·m on the rotor shaft, β in deg,
        the torque loop's speed reference, 1 when the pitch is active);
        ``sys.windctl_x0`` its initial state.

    Examples
    --------
    >>> from windctl.design.baseline import baseline_control
    >>> c = baseline_control("paper-600kw")
    >>> sys = envelope_controller(c, 0.05, 3.0, 50e3, 0.0)
    >>> sys.input_labels, sys.output_labels
    (['omega', 'v'], ['Tg', 'beta', 'omega_ref', 'mode'])
    """
    args = controller_arrays(control, dt, omega0, tg0, beta0)
    sizes = [args[i].size for i in _STATE_PARTS]
    cuts = np.cumsum(sizes)[:-1]
    x0 = np.concatenate([args[i] for i in _STATE_PARTS])

    def unpack(x):
        a = list(args)
        for i, part in zip(_STATE_PARTS, np.split(np.array(x, float), cuts)):
            a[i] = part
        return a

    inputs = ["omega", "v"] + (["Tg_law"] if control.torque_block
                               is not None else []) \
        + (["beta_law"] if control.pitch_block is not None else [])
    i_tg = inputs.index("Tg_law") if "Tg_law" in inputs else None
    i_beta = inputs.index("beta_law") if "beta_law" in inputs else None

    def laws(u):
        return (math.nan if i_tg is None else float(u[i_tg]),
                math.nan if i_beta is None else float(u[i_beta]))

    def outfcn(t, x, u, params):
        a = unpack(x)
        tg, beta, w_ref, _, _, _, mode = kernels.env_output(
            *a, float(u[0]), float(u[1]), *laws(u))
        return np.array([tg, beta, w_ref, mode])

    def updfcn(t, x, u, params):
        a = unpack(x)
        kernels.env_update(*a, float(u[0]), float(u[1]), *laws(u))
        return np.concatenate([a[i] for i in _STATE_PARTS])

    sys = ct.nlsys(updfcn, outfcn, inputs=inputs,
                   outputs=list(ENVELOPE_OUTPUTS), states=x0.size, dt=dt,
                   name=name)
    sys.windctl_x0 = x0
    return sys
