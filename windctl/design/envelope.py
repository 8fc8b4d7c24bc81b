"""Gains of the whole-envelope controller for the iP and the PI.

:func:`ip_envelope_control` transfers the paper's iPs to any turbine;
:func:`pi_envelope_control` tunes Ziegler–Nichols PIs on it.  Both return
an :class:`~windctl.control.envelope.EnvelopeControl` (the baseline's is
:func:`windctl.design.baseline.baseline_control`).
"""

import numpy as np

from ..control.envelope import EnvelopeControl
from ..control.ip import IPParams
from ..model.linear import torque_sensitivities
from ..model.steady import (operating_point, optimal_tip_speed_ratio,
                            rated_wind_speed)
from ..model.turbine import TurbineParams, load_turbine
from .tuning import tune_loop

__all__ = ["ip_envelope_control", "pi_envelope_control", "PAPER_ENVELOPE_IP"]


def _region3_mid(p):
    return 0.5 * (rated_wind_speed(p) + p.v_cut_out)


def _region2_mid(p):
    return 0.5 * (p.v_cut_in + rated_wind_speed(p))


#: The paper's iP gains (Tables IV, V; windctl's convention) and the
#: winds at which their α is compared with the plant's input gain b.
PAPER_ENVELOPE_IP = {"torque": dict(K_P=0.45, alpha=-5e-7, v=8.0),
                     "pitch": dict(K_P=4.0, alpha=-1.0, v=16.0)}


def _input_gains(p, v_torque, v_pitch):
    """(b_torque, b_pitch): ∂ω̇/∂T_g = −1/J and ∂ω̇/∂β = (∂T_t/∂β)/J."""
    op = operating_point(v_pitch, p)
    return -1.0 / p.inertia, torque_sensitivities(op, p).dTt_dbeta / p.inertia


def ip_envelope_control(turbine=None, window=20.0, torque_law="constant-power",
                        estimator="algebraic", scheduled=False):
    """The paper's iPs across the envelope (torque iP below rated, pitch iP
    above) with the switching rule of this module.

    The gains are the paper's (Tables IV, V: K_P = 0.45 and 4 1/s, τ =
    `window`), α transferred to the turbine by keeping the paper's ratio
    α/b to the plant's input gain b (−1/J for the torque at 8 m/s; the
    pitch's (∂T_t/∂β)/J at 16 m/s on the paper's turbine, at the middle of
    region 3 on another): on the paper's turbine α is the paper's.  With
    ``scheduled=True`` the pitch iP's α follows the plant's gain over the
    operating points (the same ratio α/b at every integer wind speed of
    region 3), scheduled on the pitch — issue 10, item 8 for the iP: the
    pitch gain b falls by an order of magnitude from rated to cut-out.

    Returns
    -------
    control : EnvelopeControl
    """
    p = load_turbine(turbine)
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
        pitch_alpha_schedule=alpha_sched, notes=dict(v_pitch=v_pitch))


def pi_envelope_control(turbine=None, torque_law="constant-power",
                        lags="default", scheduled=False, v_torque=None,
                        v_pitch=None):
    """Ziegler–Nichols PIs across the envelope (torque PI tracking ω*,
    pitch PI on ω_rated) with the switching rule of this module.

    Gains: :func:`windctl.design.tuning.tune_loop` (``"zn-ultimate"``, PI) on the
    turbine with `lags` (default: :func:`windctl.design.lags.default_lags`, the
    realistic actuator and sampling), the torque at `v_torque` (default the
    middle of region 2, rounded to m/s), the pitch at `v_pitch` (default
    the middle of region 3, rounded) — or, with ``scheduled=True``, the
    pitch gains tuned at each integer wind speed of region 3 and scheduled
    on the pitch (issue 10,
    item 8: Ku falls with the wind, fixed gains lose their margin).

    Returns
    -------
    control : EnvelopeControl
    """
    p = load_turbine(turbine)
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
        notes=dict(v_torque=v_torque, winds=winds.tolist(), lags=lags))
