"""Gains of the whole-envelope controller for the iP and the PI.

:func:`ip_envelope_control` transfers the paper's iPs to any turbine;
:func:`pi_envelope_control` tunes Ziegler–Nichols PIs on it.  Both return
an :class:`~windctl.control.envelope.EnvelopeControl` (the baseline's is
:func:`windctl.design.baseline.baseline_control`).
"""

import dataclasses
import math

import numpy as np

from .._checks import check_choice, check_positive
from ..control.envelope import EnvelopeControl, SPEED_FILTER_ORDERS
from ..control.ip import IPParams
from ..model.linear import torque_sensitivities
from ..model.steady import (operating_point, optimal_tip_speed_ratio,
                            rated_wind_speed)
from ..model.turbine import TurbineParams, load_turbine
from .baseline import BaselineParams
from .tuning import tune_loop

__all__ = ["ip_envelope_control", "pi_envelope_control", "PAPER_ENVELOPE_IP",
           "drivetrain_notch", "NOTCH_BETAS"]

#: ROSCO's damping constants of its notch filter (``F_NotchBetaNum``,
#: ``F_NotchBetaDen``: its toolbox's values, ``rosco.toolbox.controller``).
NOTCH_BETAS = (0.0, 0.25)


def _region3_mid(p):
    return 0.5 * (rated_wind_speed(p) + p.v_cut_out)


def _region2_mid(p):
    return 0.5 * (p.v_cut_in + rated_wind_speed(p))


#: The paper's iP gains (Tables IV, V; windctl's convention) and the
#: winds at which their α is compared with the plant's input gain b.
PAPER_ENVELOPE_IP = {"torque": dict(K_P=0.45, alpha=-5e-7, v=8.0),
                     "pitch": dict(K_P=4.0, alpha=-1.0, v=16.0)}


def _speed_filter(p, order, corner, damping):
    """The ``EnvelopeControl.speed_filter`` triple of the options on
    turbine `p`, checked; the corner frequency and damping default to the
    baseline's rule (:meth:`~windctl.design.baseline.BaselineParams.
    speed_filter_of`: a quarter of the turbine's blade edgewise
    frequency, 1.5708 rad/s on the NREL 5MW; damping 0.7)."""
    check_choice("speed_filter", order, SPEED_FILTER_ORDERS)
    b = BaselineParams(
        speed_filter=order, filter_corner=corner,
        filter_damping=(BaselineParams.filter_damping if damping is None
                        else damping))
    lpf = b.speed_filter_of(p)
    if order and not lpf[0]:
        raise ValueError(
            f"speed_filter = {order} on turbine {p.name!r} needs "
            "filter_corner: the turbine states no blade_edgewise_frequency "
            "(the default corner is a quarter of it)")
    return lpf


def _input_gains(p, v_torque, v_pitch):
    """(b_torque, b_pitch): ∂ω̇/∂T_g = −1/J and ∂ω̇/∂β = (∂T_t/∂β)/J."""
    op = operating_point(v_pitch, p)
    return -1.0 / p.inertia, torque_sensitivities(op, p).dTt_dbeta / p.inertia


def ip_envelope_control(turbine=None, window=20.0, torque_law="constant-power",
                        estimator="algebraic", scheduled=False,
                        speed_filter=0, filter_corner=None,
                        filter_damping=None):
    """The paper's iPs across the envelope (torque iP below rated, pitch iP
    above) with the switching rule of this module.

    The gains are the paper's (Tables IV, V: K_P = 0.45 and 4 1/s, τ =
    `window`), α transferred to the turbine by keeping the paper's ratio
    α/b to the plant's input gain b (−1/J for the torque at 8 m/s; the
    pitch's (∂T_t/∂β)/J at 16 m/s on the paper's turbine, at the middle of
    region 3 on another): on the paper's turbine α is the paper's.  With
    ``scheduled=True`` the pitch iP's α follows the plant's gain over the
    operating points (the same ratio α/b at every integer wind speed of
    region 3), scheduled on the pitch: the pitch gain b falls by an
    order of magnitude from rated to cut-out.

    Parameters
    ----------
    turbine : TurbineParams or str, optional
        Default the paper's turbine.
    window : float
        The iPs' estimation window τ (s), default 20.
    torque_law : {"constant-power", "constant-torque"}
        Region-3 torque law.
    estimator : str
        The iPs' estimator (:data:`windctl.control.ip.ESTIMATORS`).
    scheduled : bool
        Schedule the pitch iP's α on the pitch (default False).
    speed_filter : {0, 1, 2}
        Order of ROSCO's generator-speed low-pass filter in front of both
        iPs (``EnvelopeControl.speed_filter``, the baseline's filter,
        :func:`windctl.kernels.env_filtered`): 0 (off, default), 1 or 2.
    filter_corner, filter_damping : float, optional
        Its corner frequency (rad/s) and damping (second order only);
        default the baseline's: a quarter of the turbine's
        ``blade_edgewise_frequency`` (1.5708 rad/s on the NREL 5MW, ROSCO's
        ``F_LPFCornerFreq``; a turbine without it needs `filter_corner`)
        and 0.7.

    Returns
    -------
    control : EnvelopeControl

    Raises
    ------
    ValueError
        If the filter's order is not 0, 1 or 2, or its corner frequency or
        damping is not > 0.

    Examples
    --------
    >>> c = ip_envelope_control("nrel-5mw", speed_filter=1)
    >>> c.speed_filter
    (1, 1.5708, 0.7)
    """
    p = load_turbine(turbine)
    lpf = _speed_filter(p, speed_filter, filter_corner, filter_damping)
    paper = TurbineParams()
    bt0, bp0 = _input_gains(paper, 8.0, 16.0)
    v_pitch = 16.0 if p == paper else float(round(_region3_mid(p)))
    bt, bp = _input_gains(p, 8.0, v_pitch)
    g = PAPER_ENVELOPE_IP
    common = dict(window=window, estimator=estimator)
    torque = IPParams(K_P=g["torque"]["K_P"],
                      alpha=g["torque"]["alpha"] * bt / bt0,
                      u_min=0.0, u_max=p.torque_max, **common)
    pitch = IPParams(K_P=g["pitch"]["K_P"],
                     alpha=g["pitch"]["alpha"] * bp / bp0,
                     u_min=p.pitch_min, u_max=p.pitch_max, **common)
    alpha_sched = None
    if scheduled:
        v_r = rated_wind_speed(p)
        winds = np.arange(np.floor(v_r) + 1.0, p.v_cut_out + 1e-9)
        ops = [operating_point(float(v), p) for v in winds]
        b = np.array([torque_sensitivities(op, p).dTt_dbeta / p.inertia
                      for op in ops])
        alpha_sched = (np.array([op.beta for op in ops]),
                       g["pitch"]["alpha"] * b / bp0)
    return EnvelopeControl(
        name="ip", turbine=p, torque_mode="track", torque_law=torque_law,
        torque_ip=torque, pitch_ip=pitch,
        lam_opt=optimal_tip_speed_ratio(p.pitch_min, p)[0],
        pitch_alpha_schedule=alpha_sched, notes=dict(v_pitch=v_pitch),
        speed_filter=lpf)


def pi_envelope_control(turbine=None, torque_law="constant-power",
                        lags="default", scheduled=False, v_torque=None,
                        v_pitch=None, speed_filter=0, filter_corner=None,
                        filter_damping=None):
    """Ziegler–Nichols PIs across the envelope (torque PI tracking ω*,
    pitch PI on ω_rated) with the switching rule of this module.

    Gains: :func:`windctl.design.tuning.tune_loop` (``"zn-ultimate"``, PI) on the
    turbine with `lags` (default: :func:`windctl.design.lags.default_lags`, the
    realistic actuator and sampling), the torque at `v_torque` (default the
    middle of region 2, rounded to m/s), the pitch at `v_pitch` (default
    the middle of region 3, rounded) — or, with ``scheduled=True``, the
    pitch gains tuned at each integer wind speed of region 3 and scheduled
    on the pitch (Ku falls with the wind: fixed gains lose their
    margin).
    `speed_filter`, `filter_corner`, `filter_damping`: ROSCO's
    generator-speed low-pass filter in front of both PIs, as
    :func:`ip_envelope_control` (default off; the gains are tuned without
    it).

    Returns
    -------
    control : EnvelopeControl
    """
    p = load_turbine(turbine)
    lpf = _speed_filter(p, speed_filter, filter_corner, filter_damping)
    v_torque = round(_region2_mid(p)) if v_torque is None else v_torque
    v_pitch = round(_region3_mid(p)) if v_pitch is None else v_pitch
    tq = tune_loop("torque-speed", v_torque, "zn-ultimate", "PI", lags=lags,
                   turbine=p, warn=False).gains
    if scheduled:
        v_r = rated_wind_speed(p)
        winds = np.arange(np.floor(v_r) + 1.0, p.v_cut_out + 1e-9)
    else:
        winds = np.array([v_pitch])
    gains = [tune_loop("pitch-speed", float(v), "zn-ultimate", "PI",
                       lags=lags, turbine=p, warn=False).gains
             for v in winds]
    beta = np.array([operating_point(float(v), p).beta for v in winds])
    sched = (beta, np.array([g.Kp for g in gains]),
             np.array([g.Ki for g in gains]))
    return EnvelopeControl(
        name="pi", turbine=p, torque_mode="track", torque_law=torque_law,
        torque_gains=(tq.Kp, tq.Ki), pitch_schedule=sched,
        lam_opt=optimal_tip_speed_ratio(p.pitch_min, p)[0],
        notes=dict(v_torque=v_torque, winds=winds.tolist(), lags=lags),
        speed_filter=lpf)


def drivetrain_notch(turbine, beta_num=NOTCH_BETAS[0],
                     beta_den=NOTCH_BETAS[1]):
    """ROSCO's notch filter at the turbine's drivetrain mode: the
    ``EnvelopeControl.notch`` triple (ω_n in rad/s, β_num, β_den).

    ω_n is the free–free two-mass drivetrain frequency of the turbine's
    structural data (:meth:`~windctl.model.turbine.TurbineParams.structural_frequencies`,
    taken with the drivetrain on whatever the turbine's `structure`, so
    that a rigid turbine's controller carries the same notch).

    Parameters
    ----------
    turbine : TurbineParams or str
        With structural data (shaft stiffness, generator inertia).
    beta_num, beta_den : float
        ``F_NotchBetaNum`` (>= 0: the notch's depth, 0 a zero at ω_n) and
        ``F_NotchBetaDen`` (> 0: its width); default ROSCO's
        :data:`NOTCH_BETAS`.

    Returns
    -------
    (frequency, beta_num, beta_den) : (float, float, float)

    Raises
    ------
    ValueError
        If the turbine has no drivetrain data, or a β is out of range.

    Examples
    --------
    >>> w, bn, bd = drivetrain_notch("nrel-5mw")
    >>> round(w / (2 * np.pi), 3), bn, bd                 # Hz
    (2.223, 0.0, 0.25)
    """
    p = load_turbine(turbine)
    if p.structure not in ("drivetrain", "full"):
        p = dataclasses.replace(p, structure="drivetrain")
    w = 2 * math.pi * p.structural_frequencies()["drivetrain"]
    return (w, check_positive("beta_num", beta_num, allow_zero=True),
            check_positive("beta_den", beta_den))
