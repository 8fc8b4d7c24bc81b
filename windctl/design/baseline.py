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
* Minimum-pitch saturation at fine pitch, torque and pitch rate limits of
  the turbine, anti-windup by integrator saturation, and the switching
  rule "fine pitch ⇒ torque loop" of :mod:`windctl.control.envelope`.
"""

from dataclasses import dataclass

import numpy as np

from .._checks import check_positive, check_choice
from ..control.envelope import EnvelopeControl, TORQUE_LAWS
from ..model.linear import plant_damping
from ..model.steady import (operating_point, optimal_tip_speed_ratio,
                            rated_wind_speed, region2_gain)
from ..model.turbine import load_turbine
from .schedule import pitch_gain_schedule
from .tuning import pole_placement_pi

__all__ = ["BaselineParams", "baseline_control", "torque_pi_gains"]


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

    Raises
    ------
    ValueError
        If a number is not positive or the law is unknown.
    """

    zeta: float = 0.7
    omega_n: float = 0.6
    torque_zeta: float = 0.7
    torque_omega_n: float = 0.15
    torque_law: str = "constant-power"

    def __post_init__(self):
        for name in ("zeta", "omega_n", "torque_zeta", "torque_omega_n"):
            object.__setattr__(self, name,
                               check_positive(name, getattr(self, name)))
        check_choice("torque_law", self.torque_law, TORQUE_LAWS)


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


def baseline_control(turbine=None, params=None):
    """The baseline controller of a turbine (see the module).

    Parameters
    ----------
    turbine : TurbineParams or str, optional
        Default the paper's turbine.
    params : BaselineParams, optional

    Returns
    -------
    control : EnvelopeControl
        ``torque_mode="baseline"``, K of :func:`windctl.model.steady.region2_gain`,
        the pitch schedule of :func:`windctl.design.schedule.pitch_gain_schedule`
        just above the rated wind speed (the first of +0.01, 0.1, 0.25,
        0.5 m/s in region 3) and at every integer wind speed above it to
        cut-out, for the chosen torque law.

    Examples
    --------
    >>> c = baseline_control("nrel-5mw")
    >>> round(c.turbine.to_generator_torque(c.K) / 97 ** 2, 5)   # K_g
    2.31055
    """
    p = load_turbine(turbine)
    b = BaselineParams() if params is None else params
    if not isinstance(b, BaselineParams):
        raise TypeError(f"params must be BaselineParams, got "
                        f"{type(b).__name__}")
    v_r = _v_rated(p)
    near = [v_r + d for d in (0.01, 0.1, 0.25, 0.5)]
    near = [v for v in near if operating_point(v, p).region == "3"]
    winds = np.concatenate([near[:1], np.arange(np.floor(v_r) + 1.0,
                                                p.v_cut_out + 1e-9)])
    sched = pitch_gain_schedule(p, v=winds, zeta=b.zeta,
                                omega_n=b.omega_n, torque_law=b.torque_law)
    return EnvelopeControl(
        name="baseline", turbine=p, torque_mode="baseline",
        torque_law=b.torque_law, K=region2_gain(p),
        torque_gains=torque_pi_gains(p, b.torque_zeta, b.torque_omega_n),
        pitch_schedule=(sched.beta, sched.Kp, sched.Ki),
        notes=dict(schedule=sched, params=b))
