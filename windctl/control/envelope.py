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
serves the iP and the PI unchanged (and the baseline with ROSCO's
features off; by default it has ROSCO's set-point smoothing).
The price: between "torque reaches rated" and "pitch leaves fine pitch"
the speed overshoots ω_rated a little (the pitch loop must first see a
positive speed error); set-point smoothing would start pitching earlier.

ROSCO's set-point smoothing is an option (``smoothing``): both loops then
act at every sample, the torque PI between its floor and the region-3 law
on ω_rated − max(Δω, 0), the pitch PI on ω_rated − min(Δω, 0), Δω ROSCO's
filtered shift (:func:`windctl.kernels.smoothing_shift`).  So are ROSCO's
generator-speed low-pass filter (``speed_filter``) and a minimum-pitch
table on the filtered wind (``min_pitch_table``, peak shaving); with a
moving minimum pitch use set-point smoothing: the switching rule hands the
torque to the region-3 law as soon as the pitch is above the minimum.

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

from .._checks import check_positive, check_choice, check_real
from .ip import IPParams, ip_kernel_arrays, ESTIMATOR_FORMS
from .. import kernels

__all__ = ["EnvelopeControl", "WindEstimator", "ESTIMATOR_METHODS",
           "envelope_controller",
           "controller_arrays", "TORQUE_LAWS", "SPEED_FILTER_ORDERS",
           "ENVELOPE_OUTPUTS", "ESTIMATE_OUTPUT", "LAW_INPUTS",
           "STATE_POSITIONS"]

TORQUE_LAWS = ("constant-power", "constant-torque")

#: Orders of the speed filter (ROSCO's ``F_LPFType``; 0: off).
SPEED_FILTER_ORDERS = (0, 1, 2)

#: Outputs of :func:`envelope_controller`.
ENVELOPE_OUTPUTS = ("Tg", "beta", "omega_ref", "mode")

#: The extra output of :func:`envelope_controller` with a wind estimator:
#: the estimate (m/s).
ESTIMATE_OUTPUT = "v_hat"


#: The wind estimators of :class:`WindEstimator`: ROSCO's extended Kalman
#: filter and immersion and invariance estimator.
ESTIMATOR_METHODS = ("ekf", "ii")


@dataclass(frozen=True, eq=False)
class WindEstimator:
    """ROSCO's wind-speed estimator: its extended Kalman filter
    (``WE_Mode = 2``, :func:`windctl.kernels.ekf_wind_step`) or its
    immersion and invariance estimator (``WE_Mode = 1``,
    :func:`windctl.kernels.ii_wind_step`), with its parameters on the
    rotor shaft.

    Attributes
    ----------
    inertia : float
        Drivetrain inertia on the rotor shaft (kg·m², ``WE_Jtot``).
    radius : float
        Rotor radius (m, ``WE_BladeRadius``).
    rho : float
        Air density (kg/m³, ``WE_RhoAir``).
    omega_min : float
        Minimum rotor speed (rad/s, ``VS_MinOMSpd`` / N): the speed input
        is held above a quarter of it.
    torque_rated : float
        Rated torque on the rotor shaft (N·m, ``VS_RtTq`` N): the torque
        input is held above 1e-4 of it.
    pitch_min : float
        Fine pitch (deg, ``PC_MinPit``): the pitch input is held between it
        and the table's last pitch.
    poles_v, poles : array_like
        The first-order poles A(v) (1/s) at winds v (m/s)
        (``WE_FOPoles_v``, ``WE_FOPoles``), v increasing.
    tsr, pitch : array_like
        The Cp table's λ and pitch (deg) vectors, increasing.
    cp : array_like
        Cp, shape (len(tsr), len(pitch)) (``PerfFileName``'s Cp_mat),
        interpolated as ROSCO's ``interp2d``.
    method : {"ekf", "ii"}
        The estimator, default ``"ekf"``.
    gamma : float
        The adaption gain of ``"ii"`` (m/rad, ``WE_Gamma``), > 0 with it;
        default 0 (unused by ``"ekf"``).

    Examples
    --------
    >>> e = WindEstimator(4e7, 63.0, 1.225, 0.7, 4.2e6, 0.0, [3, 25],
    ...                   [-0.02, -0.4], [2, 12], [0, 30],
    ...                   [[0.1, 0.0], [0.3, 0.0]])
    >>> e.array().size          # WP_FIELDS, 2 + 2 poles, 2 + 2 + 4 Cp
    23
    """

    inertia: float
    radius: float
    rho: float
    omega_min: float
    torque_rated: float
    pitch_min: float
    poles_v: object
    poles: object
    tsr: object
    pitch: object
    cp: object
    method: str = "ekf"
    gamma: float = 0.0

    def __post_init__(self):
        for name in ("inertia", "radius", "rho", "torque_rated"):
            object.__setattr__(self, name, check_positive(
                name, getattr(self, name)))
        check_choice("method", self.method, ESTIMATOR_METHODS)
        object.__setattr__(self, "gamma", check_positive(
            "gamma", self.gamma, allow_zero=self.method != "ii"))
        object.__setattr__(self, "omega_min", check_positive(
            "omega_min", self.omega_min, allow_zero=True))
        object.__setattr__(self, "pitch_min", check_real(
            "pitch_min", self.pitch_min))
        for name in ("poles_v", "poles", "tsr", "pitch", "cp"):
            object.__setattr__(self, name, np.array(
                getattr(self, name), dtype=float))
        if self.poles_v.ndim != 1 or self.poles.shape != self.poles_v.shape:
            raise ValueError(f"poles_v and poles must be vectors of one "
                             f"length, got shapes {self.poles_v.shape} and "
                             f"{self.poles.shape}")
        for name in ("poles_v", "tsr", "pitch"):
            x = getattr(self, name)
            if x.ndim != 1 or x.size < 2 or np.any(np.diff(x) <= 0.0):
                raise ValueError(f"{name} must be an increasing vector of "
                                 f"at least 2 values")
        if self.cp.shape != (self.tsr.size, self.pitch.size):
            raise ValueError(f"cp must have shape (len(tsr), len(pitch)) = "
                             f"{(self.tsr.size, self.pitch.size)}, got "
                             f"{self.cp.shape}")

    def array(self):
        """The kernels' estimator array (:data:`windctl.kernels.WP_FIELDS`,
        then the poles and the Cp table)."""
        head = kernels.pack(
            kernels.WP_FIELDS, inertia=self.inertia, radius=self.radius,
            rho=self.rho, speed_floor=0.25 * self.omega_min,
            torque_floor=1e-4 * self.torque_rated,
            pitch_min=self.pitch_min, pitch_max=float(self.pitch[-1]),
            gamma=self.gamma, n_poles=self.poles.size, n_tsr=self.tsr.size,
            n_pitch=self.pitch.size)
        return np.concatenate([head, self.poles_v, self.poles, self.tsr,
                               self.pitch, self.cp.ravel()])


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
        λ_opt of the speed reference ω* of the ``"track"`` torque, and the
        TSR of TSR tracking.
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
    speed_filter : (int, float, float)
        ROSCO's generator-speed low-pass filter (``F_LPFType``,
        ``F_LPFCornerFreq`` in rad/s, ``F_LPFDamping``): order 0 (off,
        default), 1 or 2; on, the laws act on the filtered speed and the
        pitch gains are looked up on the filtered pitch
        (:func:`windctl.kernels.env_filtered`).
    min_pitch_table : (ndarray, ndarray) or None
        (wind in m/s, minimum pitch in deg): ROSCO's peak shaving
        (``PS_WindSpeeds``, ``PS_BldPitchMin``), looked up on the wind
        low-pass filtered at `wind_filter_corner`; None (default): fine
        pitch.
    wind_filter_corner : float
        Corner frequency (rad/s) of that wind filter, default ROSCO's
        ``F_WECornerFreq`` 0.20944.
    smoothing : (float, float, float) or None
        ROSCO's set-point smoothing (``SS_VSGain``, ``SS_PCGain``,
        ``F_SSCornerFreq`` in rad/s) in place of the switching rule; None
        (default): the switching rule.
    wind_estimator : WindEstimator or None
        ROSCO's wind-speed estimator (its extended Kalman filter or its
        immersion and invariance estimator): the estimate
        replaces the filtered hub wind of the minimum-pitch table (its last
        value, filtered at `wind_filter_corner`, as ROSCO's ``WE_Vw_F``)
        and of TSR tracking, and is the block's extra output
        :data:`ESTIMATE_OUTPUT`; None (default): the hub wind.
    tsr_tracking : bool
        ROSCO's TSR tracking torque (``VS_ControlMode = 2``, baseline torque
        mode): the torque PI (`torque_gains`, floor 0) on e = ω − ω_ref,
        ω_ref = `lam_opt` v̂ / R low-pass filtered at `reference_corner`,
        in [ω_min, ω_rated] (v̂ the wind estimate, or the hub wind filtered
        at `wind_filter_corner`); default False (K ω²).
    reference_corner : float
        Corner frequency (rad/s) of that reference's filter, default
        ROSCO's ``F_VSRefSpdCornerFreq`` 0.20944.
    notch : (float, float, float) or None
        ROSCO's notch filter on the measured speed after the low-pass
        filter (``F_NotchType = 1``: ``F_NotchFreqs`` in rad/s,
        ``F_NotchBetaNum``, ``F_NotchBetaDen``;
        :func:`windctl.kernels.notch_filter`), e.g. at the drivetrain
        mode; None (default): no notch.  Its frequency must lie below the
        sample rate's Nyquist frequency π/dt.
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
    speed_filter: tuple = (0, 0.0, 0.0)
    min_pitch_table: tuple = None
    wind_filter_corner: float = 0.20944
    smoothing: tuple = None
    notch: tuple = None
    wind_estimator: WindEstimator = None
    tsr_tracking: bool = False
    reference_corner: float = 0.20944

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
        order, corner, damping = self.speed_filter
        check_choice("speed filter order", order, SPEED_FILTER_ORDERS)
        if order:
            check_positive("speed filter corner frequency", corner)
            if order == 2:
                check_positive("speed filter damping", damping)
        check_positive("wind_filter_corner", self.wind_filter_corner)
        if self.smoothing is not None:
            vs, pc, w = self.smoothing
            check_positive("smoothing gain SS_VSGain", vs, allow_zero=True)
            check_positive("smoothing gain SS_PCGain", pc, allow_zero=True)
            check_positive("smoothing corner frequency", w)
        if self.wind_estimator is not None and not isinstance(
                self.wind_estimator, WindEstimator):
            raise TypeError(f"wind_estimator must be a WindEstimator or "
                            f"None, got {type(self.wind_estimator).__name__}")
        if self.tsr_tracking:
            if self.torque_mode != "baseline":
                raise ValueError("tsr_tracking needs the baseline torque "
                                 "mode (its torque PI)")
            check_positive("TSR of TSR tracking (lam_opt)", self.lam_opt)
        check_positive("reference_corner", self.reference_corner)
        if self.notch is not None:
            w, num, den = self.notch
            check_positive("notch frequency", w)
            check_positive("notch F_NotchBetaNum", num, allow_zero=True)
            check_positive("notch F_NotchBetaDen", den)

    def parameter_array(self, dt):
        """The :data:`windctl.kernels.EP_FIELDS` float array of the kernels
        for sample period dt: the turbine's values by name
        (:func:`windctl.kernels.pack_params`), the law's by keyword."""
        p = self.turbine
        kp, ki = (0.0, 0.0) if self.torque_gains is None \
            else self.torque_gains
        order, corner, damping = self.speed_filter
        vs, pc, w_ss = (0.0, 0.0, 0.0) if self.smoothing is None \
            else self.smoothing
        w_n, b_num, b_den = (0.0, 0.0, 0.0) if self.notch is None \
            else self.notch
        if w_n >= math.pi / dt:
            raise ValueError(
                f"the notch frequency {w_n:g} rad/s is above the Nyquist "
                f"frequency pi/dt = {math.pi / dt:g} rad/s of dt = {dt:g} s; "
                f"dt < {math.pi / w_n:g} s resolves it")
        return kernels.pack_params(
            p, kernels.EP_FIELDS, dt=dt,
            torque_step=p.torque_rate_max * dt,
            pitch_step=p.pitch_rate_max * dt,
            K=self.K, speed_gain=self.lam_opt / p.radius,
            torque_law_code=(kernels.TLAW_POWER if self.torque_law ==
                             "constant-power" else kernels.TLAW_TORQUE),
            torque_mode_code=(kernels.TQ_BASELINE
                              if self.torque_mode == "baseline"
                              else kernels.TQ_TRACK),
            torque_kp=kp, torque_ki=ki,
            pitch_kind=_law_kind(self.pitch_block, self.pitch_ip),
            torque_kind=_law_kind(self.torque_block, self.torque_ip),
            alpha_scheduled=self.pitch_alpha_schedule is not None,
            speed_filter_code=order, speed_filter_corner=corner,
            speed_filter_damping=damping,
            min_pitch_code=self.min_pitch_table is not None,
            wind_filter_corner=self.wind_filter_corner,
            smoothing=self.smoothing is not None, smoothing_vs_gain=vs,
            smoothing_pc_gain=pc, smoothing_corner=w_ss,
            notch=self.notch is not None, notch_frequency=w_n,
            notch_beta_num=b_num, notch_beta_den=b_den,
            estimator_code=(kernels.WE_HUB if self.wind_estimator is None
                            else kernels.WE_II
                            if self.wind_estimator.method == "ii"
                            else kernels.WE_EKF),
            tsr_tracking=bool(self.tsr_tracking),
            reference_corner=self.reference_corner)


def _law_kind(block, ip):
    """The ``CTRL_*`` kind of a law: a user's block, an iP or a PI."""
    if block is not None:
        return kernels.CTRL_EXT
    return kernels.CTRL_IP if ip is not None else kernels.CTRL_PI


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


def _ip_args(prefix, spec, dt, y0, u0, estimator_form):
    """The ``<prefix>prm, a, b, ybuf, ubuf, st`` arguments of an iP law
    (:func:`windctl.control.ip.ip_kernel_arrays`), placeholders without
    one."""
    names = [prefix + n for n in ("prm", "a", "b", "ybuf", "ubuf", "st")]
    if spec is None:
        arrays = (np.zeros(kernels.IP_SIZE),) + tuple(
            np.zeros(2) for _ in range(4)) + (np.zeros(kernels.IS_SIZE),)
    else:
        arrays = ip_kernel_arrays(spec, dt, y0, u0, y0, estimator_form)
    return dict(zip(names, arrays))


def controller_arrays(control, dt, omega0, tg0, beta0,
                      estimator_form="direct"):
    """The kernel arguments of a controller started at a steady point.

    Parameters
    ----------
    control : EnvelopeControl
    dt : float
        Sample period (s).
    omega0, tg0, beta0 : float
        The steady point (rad/s, N·m, deg).
    estimator_form : str
        The iPs' form (:data:`windctl.control.ip.ESTIMATOR_FORMS`),
        default ``"direct"``.

    Returns
    -------
    args : tuple
        The arrays named by :data:`windctl.kernels.ENV_ARGS`, in that
        order, for :func:`windctl.kernels.env_output` (fresh, writable
        arrays).
    """
    dt = check_positive("dt", dt)
    check_choice("estimator_form", estimator_form, ESTIMATOR_FORMS)
    if control.pitch_schedule is not None:
        sb, skp, ski = (np.array(a, dtype=float).ravel()
                        for a in control.pitch_schedule)
    elif control.pitch_alpha_schedule is not None:
        sb, skp = (np.array(a, dtype=float).ravel()
                   for a in control.pitch_alpha_schedule)
        ski = np.zeros_like(skp)
    else:
        sb = skp = ski = np.zeros(1)
    if control.min_pitch_table is not None:
        pw, pb = (np.array(a, dtype=float).ravel()
                  for a in control.min_pitch_table)
    else:
        pw = pb = np.zeros(1)
    filters = {name: None for name in kernels.ES_FIELDS[kernels.ES_SX1:]}
    wp = (np.zeros(kernels.WP_SIZE) if control.wind_estimator is None
          else control.wind_estimator.array())
    args = dict(ep=control.parameter_array(dt), sb=sb, skp=skp, ski=ski,
                pw=pw, pb=pb, wp=wp,
                ws=np.full(kernels.WS_SIZE, np.nan),
                es=kernels.pack(kernels.ES_FIELDS, tg=tg0, beta=beta0,
                                torque_integral=tg0, pitch_integral=beta0,
                                min_speed_integral=tg0, **filters),
                **_ip_args("p_", control.pitch_ip, dt, omega0, beta0,
                           estimator_form),
                **_ip_args("q_", control.torque_ip, dt, omega0, tg0,
                           estimator_form))
    return tuple(args[name] for name in kernels.ENV_ARGS)


#: Positions in :data:`windctl.kernels.ENV_ARGS` of the controller's state
#: (:data:`windctl.kernels.ENV_STATE`), the block's state vector.
STATE_POSITIONS = tuple(kernels.ENV_ARGS.index(name)
                        for name in kernels.ENV_STATE)


def envelope_controller(control, dt, omega0, tg0, beta0, name="controller",
                        estimator_form="direct"):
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
    estimator_form : str
        As :func:`controller_arrays`.

    Returns
    -------
    sys : control.NonlinearIOSystem
        Inputs ``omega`` (rad/s) and ``v`` (m/s) (and ``Tg_law``,
        ``beta_law`` from a user's law blocks); outputs
        :data:`ENVELOPE_OUTPUTS` (T_g in N·m on the rotor shaft, β in deg,
        the torque loop's speed reference, 1 when the pitch is active), and
        with a wind estimator :data:`ESTIMATE_OUTPUT` (m/s);
        ``sys.windctl_x0`` its initial state.

    Examples
    --------
    >>> from windctl.design.baseline import baseline_control
    >>> c = baseline_control("paper-600kw")
    >>> sys = envelope_controller(c, 0.05, 3.0, 50e3, 0.0)
    >>> sys.input_labels, sys.output_labels
    (['omega', 'v'], ['Tg', 'beta', 'omega_ref', 'mode'])
    """
    args = controller_arrays(control, dt, omega0, tg0, beta0,
                             estimator_form)
    # the state vector: the ENV_STATE arrays end to end
    ends = np.cumsum([args[i].size for i in STATE_POSITIONS]).tolist()
    parts = [(i, slice(lo, hi)) for i, lo, hi
             in zip(STATE_POSITIONS, [0] + ends[:-1], ends)]
    x0 = np.concatenate([args[i] for i in STATE_POSITIONS])

    def unpack(x):
        a = list(args)
        x = np.array(x, float)              # a copy: the kernels write it
        for i, part in parts:
            a[i] = x[part]
        return a

    inputs = ["omega", "v"] + (["Tg_law"] if control.torque_block
                               is not None else []) \
        + (["beta_law"] if control.pitch_block is not None else [])
    i_tg = inputs.index("Tg_law") if "Tg_law" in inputs else None
    i_beta = inputs.index("beta_law") if "beta_law" in inputs else None

    def laws(u):
        return (math.nan if i_tg is None else float(u[i_tg]),
                math.nan if i_beta is None else float(u[i_beta]))

    estimate = control.wind_estimator is not None
    outputs = list(ENVELOPE_OUTPUTS) + ([ESTIMATE_OUTPUT] if estimate
                                        else [])

    def outfcn(t, x, u, params):
        a = unpack(x)
        tg, beta, w_ref, _, _, _, mode, v_hat = kernels.env_output(
            *a, float(u[0]), float(u[1]), *laws(u))
        if estimate:
            return np.array([tg, beta, w_ref, mode, v_hat])
        return np.array([tg, beta, w_ref, mode])

    def updfcn(t, x, u, params):
        a = unpack(x)
        kernels.env_update(*a, float(u[0]), float(u[1]), *laws(u))
        return np.concatenate([a[i] for i in STATE_POSITIONS])

    sys = ct.nlsys(updfcn, outfcn, inputs=inputs,
                   outputs=outputs, states=x0.size, dt=dt,
                   name=name)
    sys.windctl_x0 = x0
    return sys
