"""The industry baseline controller (ROSCO-like) over the whole envelope.

* Region 1.5 (ω_min > 0): a PI (the torque PI's gains) on e = ω − ω_min
  between 0 and K ω² holds the minimum speed (ROSCO's VS_MinOMSpd).
* Region 2: T_g = K ω², K = ½ ρ π R⁵ Cp_max / λ_opt³
  (:func:`windctl.model.steady.region2_gain`, on the rotor shaft).
* Region 2.5: a torque PI on e = ω − ω_rated between K ω² and T_rated
  (ROSCO's VS PI with integrator saturation), tuned by pole placement on
  the rotor linearised just below rated (ζ = 0.7, ω_n = 0.15 rad/s as
  ROSCO's NREL 5MW tuning): its lower saturation K ω² *is* the region-2
  law.
* Region 3: constant power P_rated/(η ω) (default) or constant torque
  T_rated; a pitch PI on e = ω − ω_rated whose gains come from
  :func:`windctl.design.schedule.pitch_gain_schedule` (pole placement per
  operating point, ζ and ω_n options) and are looked up on the measured
  (previous commanded) pitch
  (:meth:`~windctl.design.schedule.PitchSchedule.gains_at`, constant beyond
  the ends), as ROSCO does.
* Minimum-pitch saturation at fine pitch (or at the peak-shaving table),
  torque and pitch rate limits of the turbine, anti-windup by integrator
  saturation, and ROSCO's set-point smoothing between the torque and the
  pitch loops (or, with ``smoothing=False``, the switching rule "fine
  pitch ⇒ torque loop" of :mod:`windctl.control.envelope`).

The pitch schedule is ROSCO's (``schedule="rosco"``, default): the
toolbox's 30 winds ``linspace(V_rated, V_cut-out, 31)[1:]`` with A and B
fitted by straight lines over them (``Controller.tune_controller``,
``linearize=True``), so that the gains near fine pitch come from the fit,
not from the near-zero pitch sensitivity just above rated;
``schedule="points"`` keeps exact A, B at rated + 0.01 m/s and at every
integer wind above.

ROSCO's features, each a named option (:class:`BaselineParams`), on by
default with the values of ROSCO's toolbox and its NREL-5MW DISCON.IN;
:meth:`BaselineParams.plain` turns them off (the measured speed, a fixed
fine pitch and the switching rule of :mod:`windctl.control.envelope`):

* ``speed_filter`` (``F_LPFType``, ``F_LPFCornerFreq``,
  ``F_LPFDamping``): the laws act on the low-pass filtered speed, the
  gains are looked up on the filtered pitch (ROSCO's ``BlPitchCMeasF``);
  default first order at 1.5708 rad/s;
* ``peak_shaving`` (``PS_Mode = 1``, ``ps_percent``): the minimum pitch
  of :func:`peak_shaving_table` (thrust capped at that fraction of the
  unshaved peak, from the rotor table's Ct), looked up on the hub wind
  low-pass filtered at ``wind_filter_corner`` (ROSCO's ``F_WECornerFreq``;
  ROSCO looks it up on its wind-speed estimate, which in steady wind is
  the wind: by default windctl's block takes the measured hub wind, with
  ``wind_estimator`` the estimate, below); default 0.8, applied where the
  turbine's rotor table has a thrust coefficient: a turbine without Ct
  (the paper's analytic Cp(λ, β)) runs without peak shaving, its minimum
  pitch fine pitch;
* ``smoothing`` (``SS_Mode = 1``, ``SS_VSGain``, ``SS_PCGain``,
  ``F_SSCornerFreq``): set-point smoothing in place of the switching
  rule; default on;
* ``gearbox_efficiency`` (``GBoxEff``): the region-2 gain
  K = ½ ρ π R⁵ Cp_max η_gb / λ_opt³, as ROSCO's ``VS_Rgn2K``; default 1.

Two of ROSCO's features are options that are off by default (windctl's
baseline keeps its K ω² law and the filtered measured hub wind):

* ``wind_estimator`` (``WE_Mode``): ``"hub"`` (default), the hub wind
  low-pass filtered at ``wind_filter_corner``; ``"ii"``, ROSCO's immersion
  and invariance estimator (``WE_Mode = 1``,
  :func:`windctl.kernels.ii_wind_step`, gain ``estimator_gamma``);
  ``"ekf"``, ROSCO's extended
  Kalman filter (``WE_Mode = 2``, :func:`windctl.kernels.ekf_wind_step`)
  on the filtered speed, the last pitch command and the last torque
  command filtered, with the turbine's inertia, radius, air density, the
  Cp table as ROSCO reads it (bilinear; the analytic surface tabulated,
  :func:`estimator_rotor_table`) and the poles of
  :func:`estimator_poles`; its last estimate, filtered at
  ``wind_filter_corner``, then looks up the peak-shaving minimum pitch
  (ROSCO's ``WE_Vw_F``), and the block has the extra output ``v_hat``;
* ``torque_control`` (``VS_ControlMode``): ``"k-omega-squared"`` (default,
  ``VS_ControlMode = 1``); ``"tsr-tracking"`` (``VS_ControlMode = 2``, and
  with ``torque_law`` ROSCO's ``VS_ConstPower``): the torque PI on
  e = ω − ω_ref, ω_ref = ``tsr`` v̂ / R low-pass filtered at
  ``tsr_reference_corner`` (``F_VSRefSpdCornerFreq``) in [ω_min, ω_rated],
  v̂ the estimate (or the filtered hub wind with ``"hub"``), torque floor 0,
  its ceiling the region-3 law; ``tsr`` (``VS_TSRopt``) default λ_opt at
  fine pitch.
"""

from dataclasses import dataclass

import numpy as np

from .._checks import check_positive, check_choice, check_bool
from ..control.envelope import (EnvelopeControl, WindEstimator, TORQUE_LAWS,
                                SPEED_FILTER_ORDERS)
from ..model.linear import plant_damping, torque_sensitivities
from ..model.rotor import RotorTable
from ..model.steady import (operating_point, optimal_tip_speed_ratio,
                            rated_wind_speed, region2_gain)
from ..model.turbine import load_turbine
from .schedule import pitch_gain_schedule
from .tuning import pole_placement_pi

__all__ = ["BaselineParams", "baseline_control", "torque_pi_gains",
           "peak_shaving_table", "has_thrust_table",
           "rosco_schedule_winds", "rosco_envelope_winds", "SCHEDULES",
           "ROSCO_SCHEDULE_POINTS", "WIND_ESTIMATORS", "TORQUE_CONTROLS",
           "ESTIMATOR_TSR", "ESTIMATOR_PITCH_STEP", "estimator_rotor_table",
           "estimator_poles", "wind_estimator"]

#: The baseline's wind estimates: the filtered hub wind, ROSCO's extended
#: Kalman filter, ROSCO's immersion and invariance estimator.
WIND_ESTIMATORS = ("hub", "ekf", "ii")

#: The baseline's torque control below rated: K ω², ROSCO's TSR tracking.
TORQUE_CONTROLS = ("k-omega-squared", "tsr-tracking")

#: λ grid of the wind estimator's table of an analytic surface (a turbine
#: without a rotor table): ROSCO's bilinear lookup on it is within 0.003 %
#: of the paper's Cp at fine pitch, λ 5-10.
ESTIMATOR_TSR = np.round(np.arange(1.0, 20.0 + 1e-9, 0.05), 10)
#: Pitch step (deg) of that table, pitch_min to pitch_max (at most 90°).
ESTIMATOR_PITCH_STEP = 0.25

#: The baseline's pitch schedules: ROSCO's fit, or exact points.
SCHEDULES = ("rosco", "points")

#: ROSCO's ``PC_GS_n``: points of its pitch schedule above rated.
ROSCO_SCHEDULE_POINTS = 30


@dataclass(frozen=True)
class BaselineParams:
    """Tuning of the baseline controller.

    Parameters
    ----------
    zeta, omega_n : float
        Pitch PI closed-loop damping and natural frequency (rad/s),
        default 0.7 and 0.6 (ROSCO's NREL 5MW).
    torque_zeta, torque_omega_n : float
        Region-2.5 torque PI, default 0.7 and 0.15 rad/s.
    torque_law : {"constant-power", "constant-torque"}
        Region-3 torque law, default constant power.
    schedule : {"rosco", "points"}
        The pitch schedule (see the module), default ROSCO's.
    speed_filter : {0, 1, 2}
        Order of ROSCO's generator-speed low-pass filter (0: off), default
        1 (ROSCO's toolbox ``F_LPFType`` and its NREL-5MW DISCON.IN).
    filter_corner : float or None
        Its corner frequency (rad/s); default None: as ROSCO's toolbox, a
        quarter of the turbine's
        :attr:`~windctl.TurbineParams.blade_edgewise_frequency` (1.5708
        rad/s for the NREL 5MW, its DISCON.IN's ``F_LPFCornerFreq``), and
        no filter on a turbine that does not state that frequency (the
        paper's: windctl does not invent a blade mode; ROSCO's toolbox
        would assume 4 rad/s, a 1 rad/s filter, which sets the paper
        turbine's pitch loop oscillating, docs/rosco.md).
    filter_damping : float
        Its damping (second order only), default 0.7 (ROSCO's toolbox).
    peak_shaving : float or None
        ROSCO's ``ps_percent`` (fraction of the unshaved peak thrust), in
        (0, 1], or None (off); default 0.8 (ROSCO's toolbox).  Applied
        only where the turbine's rotor table has a thrust coefficient: on
        a turbine without one (the paper's analytic surface) the baseline
        has no peak shaving, whatever this field says.
    wind_filter_corner : float
        Corner frequency (rad/s) of the wind filter of the minimum-pitch
        lookup, default 0.20944 (ROSCO's ``F_WECornerFreq``).
    smoothing : bool
        ROSCO's set-point smoothing in place of the switching rule,
        default True (ROSCO's toolbox ``SS_Mode`` and its NREL-5MW
        DISCON.IN).
    smoothing_vs_gain, smoothing_pc_gain, smoothing_corner : float
        ``SS_VSGain``, ``SS_PCGain`` and ``F_SSCornerFreq`` (rad/s),
        default ROSCO's 1.0, 0.05 and 0.6283.
    gearbox_efficiency : float
        In (0, 1], default 1 (ROSCO's NREL-5MW ``GBoxEff`` 100 %).
    wind_estimator : {"hub", "ekf", "ii"}
        The wind estimate (see the module), default ``"hub"``.
    estimator_gamma : float or None
        The adaption gain (m/rad) of ``"ii"`` (ROSCO's ``WE_Gamma``),
        positive; default None, which ``"ii"`` refuses (ROSCO's toolbox
        writes 0, which freezes the estimate at its start).
    torque_control : {"k-omega-squared", "tsr-tracking"}
        The torque law below rated (see the module), default
        ``"k-omega-squared"``.
    tsr : float or None
        The TSR that TSR tracking holds (ROSCO's ``VS_TSRopt``), positive;
        default None: the turbine's λ_opt at fine pitch.
    tsr_reference_corner : float
        Corner frequency (rad/s) of TSR tracking's reference filter,
        default 0.20944 (ROSCO's ``F_VSRefSpdCornerFreq``).
    rated_wind : float or None
        The rated wind speed (m/s) of ROSCO's grids (the schedule's winds
        and the peak-shaving table's): ROSCO's toolbox takes it as an
        input (``v_rated``, 11.4 m/s for the NREL 5MW: the turbine's
        nominal rated wind, not computed from its data); default None:
        as ROSCO, the turbine's published rated wind
        (:attr:`~windctl.TurbineParams.v_rated`, 11.4 m/s for the NREL
        5MW), or where the turbine gives none windctl's
        :func:`~windctl.model.steady.rated_wind_speed`, where the steady
        power reaches P_rated (10.90 m/s for the paper's turbine).

    Raises
    ------
    ValueError
        If a number is out of its range or a choice is unknown.

    Examples
    --------
    >>> b = BaselineParams()
    >>> b.schedule, b.speed_filter, b.peak_shaving, b.smoothing
    ('rosco', 1, 0.8, True)
    >>> p = BaselineParams.plain()
    >>> p.schedule, p.speed_filter, p.peak_shaving, p.smoothing
    ('rosco', 0, None, False)
    """

    zeta: float = 0.7
    omega_n: float = 0.6
    torque_zeta: float = 0.7
    torque_omega_n: float = 0.15
    torque_law: str = "constant-power"
    schedule: str = "rosco"
    speed_filter: int = 1
    filter_corner: float = None
    filter_damping: float = 0.7
    peak_shaving: float = 0.8
    wind_filter_corner: float = 0.20944
    smoothing: bool = True
    smoothing_vs_gain: float = 1.0
    smoothing_pc_gain: float = 0.05
    smoothing_corner: float = 0.6283
    gearbox_efficiency: float = 1.0
    rated_wind: float = None
    wind_estimator: str = "hub"
    estimator_gamma: float = None
    torque_control: str = "k-omega-squared"
    tsr: float = None
    tsr_reference_corner: float = 0.20944

    def __post_init__(self):
        for name in ("zeta", "omega_n", "torque_zeta", "torque_omega_n",
                     "filter_corner", "filter_damping", "wind_filter_corner",
                     "smoothing_corner"):
            if name == "filter_corner" and self.filter_corner is None:
                continue
            object.__setattr__(self, name,
                               check_positive(name, getattr(self, name)))
        for name in ("smoothing_vs_gain", "smoothing_pc_gain"):
            object.__setattr__(self, name, check_positive(
                name, getattr(self, name), allow_zero=True))
        check_choice("torque_law", self.torque_law, TORQUE_LAWS)
        check_choice("schedule", self.schedule, SCHEDULES)
        check_choice("speed_filter", self.speed_filter, SPEED_FILTER_ORDERS)
        object.__setattr__(self, "smoothing",
                           check_bool("smoothing", self.smoothing))
        for name in ("peak_shaving", "gearbox_efficiency"):
            value = getattr(self, name)
            if value is None and name == "peak_shaving":
                continue
            value = check_positive(name, value)
            if value > 1.0:
                raise ValueError(f"{name} = {value!r} must be in (0, 1]")
            object.__setattr__(self, name, value)
        if self.rated_wind is not None:
            object.__setattr__(self, "rated_wind", check_positive(
                "rated_wind", self.rated_wind))
        check_choice("wind_estimator", self.wind_estimator, WIND_ESTIMATORS)
        if self.estimator_gamma is not None:
            object.__setattr__(self, "estimator_gamma", check_positive(
                "estimator_gamma", self.estimator_gamma))
        elif self.wind_estimator == "ii":
            raise ValueError("wind_estimator 'ii' needs estimator_gamma (its "
                             "adaption gain, m/rad, > 0)")
        check_choice("torque_control", self.torque_control, TORQUE_CONTROLS)
        if self.tsr is not None:
            object.__setattr__(self, "tsr", check_positive("tsr", self.tsr))
            if self.torque_control != "tsr-tracking":
                raise ValueError(
                    f"tsr = {self.tsr:g} is the TSR that torque_control="
                    f"'tsr-tracking' holds; torque_control is "
                    f"{self.torque_control!r}")
        object.__setattr__(self, "tsr_reference_corner", check_positive(
            "tsr_reference_corner", self.tsr_reference_corner))

    def tsr_of(self, turbine=None):
        """The TSR of TSR tracking on `turbine`: `tsr`, else λ_opt at fine
        pitch.

        Examples
        --------
        >>> BaselineParams().tsr_of("nrel-5mw")
        7.5
        >>> BaselineParams(torque_control="tsr-tracking",
        ...                tsr=9.0).tsr_of("nrel-5mw")
        9.0

        Raises
        ------
        ValueError
            If `tsr` lies outside the λ range of the turbine's rotor table.
        """
        p = load_turbine(turbine)
        if self.tsr is not None:
            if p.rotor is not None:
                lo, hi = p.rotor.lambda_range
                if not lo <= self.tsr <= hi:
                    raise ValueError(
                        f"tsr = {self.tsr:g} is outside the rotor table of "
                        f"{p.name!r}: lambda in [{lo:g}, {hi:g}]")
            return self.tsr
        return float(optimal_tip_speed_ratio(p.pitch_min, p)[0])

    def speed_filter_of(self, turbine=None):
        """(order, corner in rad/s, damping) of the speed filter on
        `turbine`: order 0 where no corner is given or derived (see
        `filter_corner`).

        Examples
        --------
        >>> b = BaselineParams()
        >>> b.speed_filter_of("nrel-5mw"), b.speed_filter_of("paper-600kw")
        ((1, 1.5708, 0.7), (0, 0.0, 0.7))
        """
        corner = self.filter_corner
        if corner is None:
            f = load_turbine(turbine).blade_edgewise_frequency
            corner = None if f is None else f / 4.0
        if corner is None or self.speed_filter == 0:
            return 0, 0.0 if corner is None else corner, self.filter_damping
        return self.speed_filter, corner, self.filter_damping

    @classmethod
    def plain(cls, **changes):
        """Without ROSCO's features: no speed filter, no peak shaving, the
        switching rule in place of set-point smoothing (ROSCO's schedule
        fit stays); `changes` override fields.

        Examples
        --------
        >>> BaselineParams.plain(zeta=1.0).zeta
        1.0
        """
        values = dict(speed_filter=0, peak_shaving=None, smoothing=False)
        values.update(changes)
        return cls(**values)


def torque_pi_gains(p, zeta, omega_n):
    """(Kp, Ki) of the region-2.5 torque PI (e = ω − ω_rated, N·m per
    rad/s and per rad): pole placement on J Δω̇ = (∂T_t/∂ω − K_t) Δω − ΔT_g
    at the rated speed and fine pitch on the optimal-λ curve (ROSCO's
    ``vs`` tuning).

    Examples
    --------
    >>> from windctl.model.turbine import load_turbine
    >>> p = load_turbine("nrel-5mw")
    >>> kp, ki = torque_pi_gains(p, 0.7, 0.15)
    >>> round(kp / 97 ** 2), round(ki / 97 ** 2)   # generator shaft
    (703, 105)
    """
    lam = optimal_tip_speed_ratio(p.pitch_min, p)[0]
    v = p.omega_rated * p.radius / lam              # ω_rated on the curve
    op = operating_point(min(v, 0.999 * _v_rated(p)), p, envelope=False)
    a = -plant_damping(op, p) / p.inertia
    g = pole_placement_pi(a, -1.0 / p.inertia, zeta, omega_n)   # e = r − y
    return -g.Kp, -g.Ki                                          # e = y − r


def _v_rated(p):
    return rated_wind_speed(p)


def _grid_rated(p, rated_wind):
    """The rated wind of ROSCO's grids: `rated_wind`, else the turbine's
    published one, else windctl's steady-state one."""
    if rated_wind is not None:
        return rated_wind
    return p.v_rated if p.v_rated is not None else _v_rated(p)


def baseline_control(turbine=None, params=None):
    """The baseline controller of a turbine (see the module).

    Parameters
    ----------
    turbine : TurbineParams or str, optional
        Default the paper's turbine.
    params : BaselineParams, optional
        Default ``BaselineParams()``: ROSCO's features on (peak shaving
        only if the turbine's rotor table has Ct,
        :func:`has_thrust_table`).

    Returns
    -------
    control : EnvelopeControl
        ``torque_mode="baseline"``, K of :func:`windctl.model.steady.region2_gain`
        (times the gearbox efficiency), the pitch schedule of
        :func:`windctl.design.schedule.pitch_gain_schedule` (``"rosco"``:
        at ROSCO's winds, fitted; ``"points"``: just above the rated wind
        speed, the first of +0.01, 0.1, 0.25, 0.5 m/s in region 3, and at
        every integer wind speed above it to cut-out), for the chosen
        torque law; the speed filter, the minimum-pitch table (None
        without peak shaving) and the set-point smoothing of `params`.

    Examples
    --------
    >>> c = baseline_control("nrel-5mw")
    >>> round(c.turbine.to_generator_torque(c.K) / 97 ** 2, 5)   # K_g
    2.31055
    >>> c.min_pitch_table is None, c.smoothing is None
    (False, False)
    >>> baseline_control("paper-600kw").min_pitch_table is None   # no Ct
    True
    """
    p = load_turbine(turbine)
    b = BaselineParams() if params is None else params
    if not isinstance(b, BaselineParams):
        raise TypeError(f"params must be BaselineParams, got "
                        f"{type(b).__name__}")
    v_r = _v_rated(p)
    if b.schedule == "rosco":
        sched = pitch_gain_schedule(p, v=rosco_schedule_winds(
                                        p, b.rated_wind),
                                    zeta=b.zeta, omega_n=b.omega_n,
                                    torque_law=b.torque_law, fit="linear")
    else:
        near = [v_r + d for d in (0.01, 0.1, 0.25, 0.5)]
        near = [v for v in near if operating_point(v, p).region == "3"]
        winds = np.concatenate([near[:1], np.arange(np.floor(v_r) + 1.0,
                                                    p.v_cut_out + 1e-9)])
        sched = pitch_gain_schedule(p, v=winds, zeta=b.zeta,
                                    omega_n=b.omega_n,
                                    torque_law=b.torque_law)
    table = (None if b.peak_shaving is None or not has_thrust_table(p)
             else peak_shaving_table(p, b.peak_shaving, b.rated_wind))
    tsr = b.torque_control == "tsr-tracking"
    return EnvelopeControl(
        name="baseline", turbine=p, torque_mode="baseline",
        torque_law=b.torque_law, K=region2_gain(p) * b.gearbox_efficiency,
        torque_gains=torque_pi_gains(p, b.torque_zeta, b.torque_omega_n),
        pitch_schedule=(sched.beta, sched.Kp, sched.Ki),
        speed_filter=b.speed_filter_of(p),
        min_pitch_table=table, wind_filter_corner=b.wind_filter_corner,
        smoothing=((b.smoothing_vs_gain, b.smoothing_pc_gain,
                    b.smoothing_corner) if b.smoothing else None),
        wind_estimator=(wind_estimator(p, b.torque_law, b.rated_wind,
                                       b.tsr_of(p) if tsr else None,
                                       b.wind_estimator,
                                       b.estimator_gamma or 0.0)
                        if b.wind_estimator != "hub" else None),
        tsr_tracking=tsr, lam_opt=b.tsr_of(p) if tsr else 0.0,
        reference_corner=b.tsr_reference_corner,
        notes=dict(schedule=sched, params=b, min_pitch_table=table))


def estimator_rotor_table(turbine=None, tsr=ESTIMATOR_TSR,
                          pitch_step=ESTIMATOR_PITCH_STEP):
    """The Cp table of the wind estimator (ROSCO's ``PerfFileName``): the
    turbine's rotor table, or its analytic surface tabulated on the
    tip-speed ratios `tsr` (default :data:`ESTIMATOR_TSR`) and pitch_min …
    min(pitch_max, 90) deg in steps of at most `pitch_step` (deg, default
    :data:`ESTIMATOR_PITCH_STEP`) (Cq = Cp/λ, Ct = 0).

    Examples
    --------
    >>> t = estimator_rotor_table("paper-600kw")
    >>> t.cp.shape, float(t.pitch[-1])
    ((381, 181), 45.0)
    """
    p = load_turbine(turbine)
    table = getattr(p.surface, "table", None)
    if table is not None:
        return table
    top = min(p.pitch_max, 90.0)
    n = int(np.ceil((top - p.pitch_min) / pitch_step - 1e-9))
    pitch = np.linspace(p.pitch_min, top, max(n, 3) + 1)
    lam, beta = np.meshgrid(tsr, pitch, indexing="ij")
    cp = np.asarray(p.surface.cp(lam, beta), dtype=float)
    return RotorTable(pitch=pitch, tsr=np.asarray(tsr, dtype=float), cp=cp,
                      ct=np.zeros_like(cp), cq=cp / lam, wind_speed=0.0,
                      name=p.name)


def rosco_envelope_winds(turbine=None, rated_wind=None):
    """ROSCO's 60 winds of its toolbox's tables over the envelope (m/s): 29
    from cut-in to rated, 31 from rated to cut-out (``PS_WindSpeeds``,
    ``WE_FOPoles_v``).

    Examples
    --------
    >>> v = rosco_envelope_winds("nrel-5mw")
    >>> v.size, float(v[0]), float(v[29]), float(v[-1])
    (60, 3.0, 11.4, 25.0)
    """
    p = load_turbine(turbine)
    v_r = _grid_rated(p, rated_wind)
    return np.concatenate([
        np.linspace(p.v_cut_in, v_r, ROSCO_SCHEDULE_POINTS)[:-1],
        np.linspace(v_r, p.v_cut_out, ROSCO_SCHEDULE_POINTS + 1)])


def estimator_poles(turbine=None, torque_law="constant-power",
                    rated_wind=None, tsr=None):
    """The estimator's first-order poles A(v) = (∂T_aero/∂ω)/J (1/s) at
    ROSCO's winds (:func:`rosco_envelope_winds`), as ROSCO's toolbox
    (``Controller.tune_controller``: ``WE_FOPoles``): below rated at fine
    pitch and λ = min(tsr, ω_rated R / V), above rated at
    :func:`~windctl.model.steady.operating_point`; above rated with
    constant power plus P_rated/(J ω_rated²) (the torque law's slope).

    Parameters
    ----------
    turbine : TurbineParams or str
    torque_law : {"constant-power", "constant-torque"}
    rated_wind : float, optional
        As :func:`rosco_envelope_winds`.
    tsr : float, optional
        λ below rated; default λ_opt at fine pitch.

    Returns
    -------
    v, poles : ndarray

    Examples
    --------
    >>> v, a = estimator_poles("nrel-5mw")
    >>> round(float(a[0]), 4), round(float(a[-1]), 3)  # ROSCO: -0.0165, -0.454
    (-0.0166, -0.457)
    """
    p = load_turbine(turbine)
    check_choice("torque_law", torque_law, TORQUE_LAWS)
    v = rosco_envelope_winds(p, rated_wind)
    v_r = _grid_rated(p, rated_wind)
    lam_low = (optimal_tip_speed_ratio(p.pitch_min, p)[0] if tsr is None
               else check_positive("tsr", tsr))
    k = 0.5 * p.rho * np.pi * p.radius ** 3
    poles = np.empty(v.size)
    for i, x in enumerate(v):
        if x < v_r:
            lam = min(lam_low, p.omega_rated * p.radius / x)
            beta = p.pitch_min
            cp = float(p.surface.cp(lam, beta))
            dcl = float(p.surface.gradient(lam, beta)[0])
            dtdw = k * x * p.radius * (lam * dcl - cp) / lam ** 2
        else:
            op = operating_point(float(x), p, envelope=False)
            dtdw = torque_sensitivities(op, p).dTt_domega
        poles[i] = dtdw / p.inertia
        if x > v_r and torque_law == "constant-power":
            poles[i] += p.power_rated / (p.inertia * p.omega_rated ** 2)
    return v, poles


def wind_estimator(turbine=None, torque_law="constant-power",
                   rated_wind=None, tsr=None, method="ekf", gamma=0.0):
    """ROSCO's wind estimator for a turbine (its extended Kalman filter, or
    with `method` ``"ii"`` its immersion and invariance estimator of gain
    `gamma`, m/rad): the turbine's inertia, radius, air density, minimum
    speed, rated torque and fine pitch, the poles of
    :func:`estimator_poles` and the Cp table of
    :func:`estimator_rotor_table`.

    Returns
    -------
    estimator : windctl.control.envelope.WindEstimator

    Examples
    --------
    >>> e = wind_estimator("nrel-5mw")
    >>> e.inertia, e.radius, e.cp.shape
    (43702538.057, 63.0, (26, 36))
    """
    p = load_turbine(turbine)
    v, poles = estimator_poles(p, torque_law, rated_wind, tsr)
    t = estimator_rotor_table(p)
    return WindEstimator(
        inertia=p.inertia, radius=p.radius, rho=p.rho,
        omega_min=p.omega_min,
        torque_rated=p.torque_rated,
        pitch_min=p.pitch_min, poles_v=v, poles=poles, tsr=t.tsr,
        pitch=t.pitch, cp=t.cp, method=method, gamma=gamma)


def has_thrust_table(turbine=None):
    """Whether the turbine's rotor table has a thrust coefficient Ct (what
    peak shaving needs).

    Examples
    --------
    >>> has_thrust_table("nrel-5mw"), has_thrust_table("paper-600kw")
    (True, False)
    """
    rotor = load_turbine(turbine).rotor
    return rotor is not None and hasattr(rotor, "ct")


def rosco_schedule_winds(turbine=None, rated_wind=None):
    """The winds (m/s) of ROSCO's pitch schedule: its toolbox's
    ``linspace(V_rated, V_cut-out, PC_GS_n + 1)[1:]``, PC_GS_n = 30,
    V_rated `rated_wind` or, by default, the turbine's published one
    (:attr:`~windctl.TurbineParams.v_rated`), else windctl's.

    Examples
    --------
    >>> v = rosco_schedule_winds("nrel-5mw")
    >>> v.size, round(float(v[0]), 3), float(v[-1])
    (30, 11.853, 25.0)
    >>> round(float(rosco_schedule_winds("nrel-5mw", 11.4)[0]), 3)
    11.853
    """
    p = load_turbine(turbine)
    v_r = _grid_rated(p, rated_wind)
    return np.linspace(v_r, p.v_cut_out,
                       ROSCO_SCHEDULE_POINTS + 1)[1:]


def peak_shaving_table(turbine=None, percent=0.8, rated_wind=None):
    """ROSCO's minimum-pitch table for peak shaving (its toolbox's
    ``ControllerBlocks.peak_shaving``) from the rotor table's thrust
    coefficient.

    At ROSCO's 60 winds (29 from cut-in to rated, 31 from rated to
    cut-out) the unshaved steady states (below rated ROSCO's
    λ = min(λ_opt, ω_rated R / V) at fine pitch, with no minimum speed;
    above, :func:`operating_point`) give the thrust
    T = ½ ρ π R² V² Ct(λ, β); where T exceeds ``percent`` × its peak, Ct
    is capped at the value that gives that thrust; elsewhere at the
    largest Ct over the table's pitch grid at that λ.  The minimum
    pitch is the pitch at which Ct(λ, ·) on the grid reaches the cap
    (linear between the grid points), never below fine pitch.

    Parameters
    ----------
    turbine : TurbineParams or str
        A turbine with a rotor table (Ct).
    percent : float
        ROSCO's ``ps_percent``, in (0, 1], default 0.8.
    rated_wind : float, optional
        V_rated of the grid (m/s), default windctl's.

    Returns
    -------
    v, beta_min : ndarray
        Wind speeds (m/s) and minimum pitch (deg).

    Raises
    ------
    ValueError
        If `percent` is not in (0, 1] or the turbine has no Ct table.

    Examples
    --------
    >>> v, b = peak_shaving_table("nrel-5mw", rated_wind=11.4)
    >>> v.size, round(float(np.interp(11.0, v, b)), 2)    # ROSCO's: 2.41
    (60, 2.39)
    """
    p = load_turbine(turbine)
    percent = check_positive("percent", percent)
    if percent > 1.0:
        raise ValueError(f"percent = {percent!r} must be in (0, 1]")
    rotor = p.rotor
    if not has_thrust_table(p):
        raise ValueError(f"peak shaving needs a rotor table with Ct; "
                         f"turbine {p.name!r} has none")
    v_r = _grid_rated(p, rated_wind)
    v = np.concatenate([
        np.linspace(p.v_cut_in, v_r, ROSCO_SCHEDULE_POINTS)[:-1],
        np.linspace(v_r, p.v_cut_out, ROSCO_SCHEDULE_POINTS + 1)])
    # below rated ROSCO's toolbox tracks min(λ_opt, ω_rated R / V) at fine
    # pitch, with no minimum speed (λ stays on the table at cut-in)
    lam_opt = optimal_tip_speed_ratio(p.pitch_min, p)[0]
    lam = np.empty(v.size)
    beta_op = np.full(v.size, float(p.pitch_min))
    for i, x in enumerate(v):
        if x < v_r:
            lam[i] = min(lam_opt, p.omega_rated * p.radius / x)
        else:
            op = operating_point(float(x), p, envelope=False)
            lam[i], beta_op[i] = op.lam, op.beta
    ct_op = np.array([rotor.ct(a, b) for a, b in zip(lam, beta_op)])
    area = 0.5 * p.rho * np.pi * p.radius ** 2
    thrust = area * v ** 2 * ct_op
    t_max = percent * thrust.max()
    grid = np.asarray(rotor.table.pitch, dtype=float)
    beta_min = np.empty(v.size)
    for i in range(v.size):
        ct_grid = np.asarray(rotor.ct(np.full(grid.size, lam[i]), grid))
        cap = t_max / (area * v[i] ** 2)
        if thrust[i] <= t_max:
            cap = min(ct_grid.max(), cap)
        order = np.argsort(ct_grid, kind="stable")
        beta_min[i] = max(p.pitch_min, float(np.interp(
            cap, ct_grid[order], grid[order])))
    return v, beta_min
