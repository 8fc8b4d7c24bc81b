"""Parameter dataclasses packed into the kernels' arrays by name."""

import inspect
import math

import numpy as np
import pytest

from windctl import kernels
from windctl.control import IPParams, PIParams
from windctl.control.ip import ip_design, ip_kernel_arrays, SLIDING_MIN_N
from windctl.control.pi import pi_kernel_arrays
from windctl.control.envelope import (controller_arrays, envelope_controller,
                                      STATE_POSITIONS)
from windctl.design.baseline import BaselineParams, baseline_control
from windctl.design.envelope import ip_envelope_control
from windctl.model.turbine import load_turbine
from windctl.sim.fast import envelope_response
from windctl.sim.loops import (envelope_start, LOW_WIND_OUTPUTS,
                               HIGH_WIND_OUTPUTS, ENVELOPE_SIGNALS)
from windctl.studies.envelope import envelope_wind

LAYOUTS = {"TP": kernels.TP_FIELDS, "IP": kernels.IP_FIELDS,
           "IS": kernels.IS_FIELDS, "PI": kernels.PI_FIELDS,
           "EP": kernels.EP_FIELDS, "ES": kernels.ES_FIELDS,
           "WP": kernels.WP_FIELDS, "WS": kernels.WS_FIELDS}


def by_name(layout, array):
    """The slots of a packed array as a dict, by name."""
    assert array.shape == (len(layout),)
    return dict(zip(layout, array.tolist()))


def assert_slots(layout, array, expected):
    got = by_name(layout, array)
    assert set(expected) == set(layout)
    for name, value in expected.items():
        assert got[name] == pytest.approx(value, rel=0, abs=0, nan_ok=True), \
            name


# --- the layouts ------------------------------------------------------

@pytest.mark.parametrize("prefix", sorted(LAYOUTS))
def test_each_layout_has_unique_names_and_its_size(prefix):
    layout = LAYOUTS[prefix]
    assert len(set(layout)) == len(layout)
    assert getattr(kernels, f"{prefix}_SIZE") == len(layout)
    # every index constant of the prefix is a distinct slot of the layout
    idx = {n: v for n, v in vars(kernels).items()
           if n.startswith(prefix + "_") and isinstance(v, int)
           and not n.endswith("_SIZE")}
    assert sorted(idx.values()) == list(range(len(layout)))


def test_index_constants_are_the_slots_of_their_names():
    pairs = [(kernels.IP_KP, kernels.IP_FIELDS, "K_P"),
             (kernels.IP_SLIDING, kernels.IP_FIELDS, "sliding"),
             (kernels.PI_AW, kernels.PI_FIELDS, "anti_windup_code"),
             (kernels.EP_LAMR, kernels.EP_FIELDS, "speed_gain"),
             (kernels.EP_PALPHA, kernels.EP_FIELDS, "alpha_scheduled"),
             (kernels.TP_OMEGA_MAX, kernels.TP_FIELDS, "omega_limit"),
             (kernels.ES_MI, kernels.ES_FIELDS, "min_speed_integral")]
    for index, layout, name in pairs:
        assert layout[index] == name
    # the sliding sums stay contiguous (st[IS_SY0:IS_SU2 + 1])
    assert kernels.IS_FIELDS[kernels.IS_SY0:kernels.IS_SU2 + 1] == (
        "sy0", "sy1", "su0", "su1", "su2")


@pytest.mark.parametrize("prefix, signals, size", [
    ("ROW", kernels.ROW_SIGNALS, kernels.N_ROWS),
    ("EROW", kernels.EROW_SIGNALS, kernels.N_EROWS)])
def test_output_rows_are_signal_names(prefix, signals, size):
    assert len(set(signals)) == len(signals) == size
    idx = [v for n, v in vars(kernels).items()
           if n.startswith(prefix + "_") and isinstance(v, int)]
    assert sorted(idx) == list(range(size))
    assert kernels.ROW_SIGNALS[kernels.ROW_PE_MEAS] == "Pe_meas"
    assert kernels.EROW_SIGNALS[kernels.EROW_MODE] == "mode"


def test_the_loops_signals_have_rows():
    assert set(LOW_WIND_OUTPUTS) | set(HIGH_WIND_OUTPUTS) <= set(
        kernels.ROW_SIGNALS)
    # (and the wind estimate, an output only with an estimator)
    assert set(ENVELOPE_SIGNALS) | {"v_hat"} == set(kernels.EROW_SIGNALS)


def test_env_args_are_the_kernels_arguments():
    names = tuple(inspect.signature(kernels.env_output).parameters)
    assert names[:len(kernels.ENV_ARGS)] == kernels.ENV_ARGS
    assert tuple(inspect.signature(kernels.env_update).parameters)[
        :len(kernels.ENV_ARGS)] == kernels.ENV_ARGS
    run = tuple(inspect.signature(kernels.run_envelope).parameters)
    i = run.index("ep")
    assert run[i:i + len(kernels.ENV_ARGS)] == kernels.ENV_ARGS
    assert [kernels.ENV_ARGS[i] for i in STATE_POSITIONS] == list(
        kernels.ENV_STATE)


def test_the_turbine_array_matches_its_layout_by_name():
    """TurbineParams packs its own array (model layer); its slots are the
    names of TP_FIELDS."""
    p = load_turbine("nrel-5mw")
    tp = p.kernel_params()[0]
    b_lo, b_hi = p.beta_limits
    lam_lo, lam_hi = p.rotor.lambda_range
    assert_slots(kernels.TP_FIELDS, tp, dict(
        inertia=p.inertia, damping=p.damping, rho=p.rho, radius=p.radius,
        beta_min=b_lo, omega_limit=p.omega_limit, lambda_min=lam_lo,
        lambda_max=lam_hi, beta_max=b_hi,
        generator_efficiency=p.generator_efficiency))


# --- PI ---------------------------------------------------------------

def test_pi_packed_by_name():
    spec = PIParams(Kp=5e5, Ki=1e4, u_min=0.0, u_max=162e3, rate_limit=2e4,
                    anti_windup="back-calculation", tracking_time=3.0)
    prm, st = pi_kernel_arrays(spec, 0.05, 6e4)
    assert_slots(kernels.PI_FIELDS, prm, dict(
        Kp=5e5, Ki=1e4, dt=0.05, u_min=0.0, u_max=162e3, max_step=1000.0,
        anti_windup_code=kernels.AW_BACK, tracking_time=3.0))
    assert st.tolist() == [6e4, 6e4]
    prm, _ = pi_kernel_arrays(PIParams(Kp=1.0, Ki=2.0), 0.1, 0.0)
    assert_slots(kernels.PI_FIELDS, prm, dict(
        Kp=1.0, Ki=2.0, dt=0.1, u_min=-math.inf, u_max=math.inf,
        max_step=math.inf, anti_windup_code=kernels.AW_CLAMPING,
        tracking_time=math.nan))


# --- iP ---------------------------------------------------------------

@pytest.mark.parametrize("form, window, sliding", [
    ("direct", 1.0, 0.0), ("sliding", 1.0, 1.0), ("auto", 1.0, 0.0),
    ("auto", 0.05 * (SLIDING_MIN_N + 1), 1.0)])
def test_ip_packed_by_name(form, window, sliding):
    spec = IPParams(K_P=0.45, alpha=-5e-7, window=window, u_min=0.0,
                    u_max=162e3, rate_limit=15e3, reference_derivative=False)
    prm, a, b, ybuf, ubuf, st = ip_kernel_arrays(spec, 0.05, 3.0, 6e4, 3.1,
                                                 form)
    n = int(round(window / 0.05))
    assert_slots(kernels.IP_FIELDS, prm, dict(
        K_P=0.45, alpha=-5e-7, dt=0.05, u_min=0.0, u_max=162e3,
        max_step=15e3 * 0.05, reference_derivative=0.0,
        estimator_code=kernels.EST_ALGEBRAIC, n=n, sliding=sliding))
    d = ip_design(spec, 0.05)
    np.testing.assert_array_equal(a, d.y_weights)
    np.testing.assert_array_equal(b, d.u_weights)
    assert ybuf.tolist() == [3.0] * (2 * n)
    assert ubuf.tolist() == [6e4] * (2 * n)
    j = np.arange(n)
    assert_slots(kernels.IS_FIELDS, st, dict(
        head=0, y_ref=3.1, sy0=3.0 * n, sy1=3.0 * j.sum(), su0=6e4 * n,
        su1=6e4 * j.sum(), su2=6e4 * (j ** 2).sum(), count=0))


@pytest.mark.parametrize("estimator, code, n", [
    ("mean", kernels.EST_MEAN, 20), ("crude", kernels.EST_MEAN, 1)])
def test_ip_estimator_codes(estimator, code, n):
    spec = IPParams(K_P=1.0, alpha=1.0, estimator=estimator)
    prm = ip_kernel_arrays(spec, 0.05, 0.0, 0.0)[0]
    got = by_name(kernels.IP_FIELDS, prm)
    assert (got["estimator_code"], got["n"], got["max_step"],
            got["reference_derivative"]) == (code, n, math.inf, 1.0)


def test_unknown_estimator_form_is_refused():
    with pytest.raises(ValueError, match="estimator_form"):
        ip_kernel_arrays(IPParams(K_P=1.0, alpha=1.0), 0.05, 0.0, 0.0,
                         estimator_form="fast")


# --- envelope ---------------------------------------------------------

@pytest.mark.parametrize("plain", [False, True])
def test_envelope_baseline_packed_by_name(plain):
    """The default baseline (ROSCO's features: first-order speed filter at
    1.5708 rad/s, the peak-shaving table, set-point smoothing 1.0, 0.05,
    0.6283 rad/s, as ROSCO's NREL-5MW DISCON.IN) and BaselineParams.plain()
    (all three off)."""
    c = baseline_control("nrel-5mw",
                         BaselineParams.plain() if plain else None)
    p, dt = c.turbine, 0.05
    kp, ki = c.torque_gains
    on = 0.0 if plain else 1.0
    assert_slots(kernels.EP_FIELDS, c.parameter_array(dt), dict(
        dt=dt, omega_rated=p.omega_rated, torque_rated=p.torque_rated,
        torque_max=p.torque_max, power_rated=p.power_rated,
        generator_efficiency=p.generator_efficiency, pitch_min=p.pitch_min,
        pitch_max=p.pitch_max, torque_step=p.torque_rate_max * dt,
        pitch_step=p.pitch_rate_max * dt, K=c.K, omega_min=p.omega_min,
        speed_gain=c.lam_opt / p.radius,
        torque_law_code=kernels.TLAW_POWER
        if c.torque_law == "constant-power" else kernels.TLAW_TORQUE,
        torque_mode_code=kernels.TQ_BASELINE, torque_kp=kp, torque_ki=ki,
        pitch_kind=kernels.CTRL_PI, torque_kind=kernels.CTRL_PI,
        alpha_scheduled=0.0,
        speed_filter_code=kernels.LPF_NONE if plain else kernels.LPF_FIRST,
        speed_filter_corner=1.5708, speed_filter_damping=0.7,
        min_pitch_code=on,
        wind_filter_corner=0.20944, smoothing=on,
        smoothing_vs_gain=1.0 * on, smoothing_pc_gain=0.05 * on,
        smoothing_corner=0.6283 * on, notch=0.0, notch_frequency=0.0,
        notch_beta_num=0.0, notch_beta_den=0.0,
        estimator_code=kernels.WE_HUB, tsr_tracking=0.0,
        reference_corner=0.20944))


def test_envelope_estimator_and_tsr_tracking_packed_by_name():
    """wind_estimator="ekf" and TSR tracking: the codes, λ/R in
    speed_gain, the estimator's array by name (ROSCO's input floors) with
    its tables after the head, and its state NaN (first call)."""
    b = BaselineParams(wind_estimator="ekf", torque_control="tsr-tracking",
                       tsr=7.0, tsr_reference_corner=0.3)
    c = baseline_control("nrel-5mw", b)
    p, dt = c.turbine, 0.05
    ep = by_name(kernels.EP_FIELDS, c.parameter_array(dt))
    assert (ep["estimator_code"], ep["tsr_tracking"],
            ep["reference_corner"]) == (kernels.WE_EKF, 1.0, 0.3)
    assert ep["speed_gain"] == 7.0 / p.radius
    args = dict(zip(kernels.ENV_ARGS, controller_arrays(
        c, dt, *envelope_start(c, 8.0))))
    e = c.wind_estimator
    wp = args["wp"]
    assert_slots(kernels.WP_FIELDS, wp[:kernels.WP_SIZE], dict(
        inertia=p.inertia, radius=p.radius, rho=p.rho,
        speed_floor=0.25 * p.omega_min,
        torque_floor=1e-4 * p.torque_rated,
        pitch_min=p.pitch_min, pitch_max=30.0, gamma=0.0, n_poles=60,
        n_tsr=26, n_pitch=36))
    np.testing.assert_array_equal(wp[kernels.WP_SIZE:], np.concatenate(
        [e.poles_v, e.poles, e.tsr, e.pitch, e.cp.ravel()]))
    assert np.isnan(args["ws"]).all() and args["ws"].size == kernels.WS_SIZE


def test_envelope_ip_packed_by_name():
    c = ip_envelope_control("paper-600kw", torque_law="constant-torque")
    p, dt = c.turbine, 0.05
    ep = by_name(kernels.EP_FIELDS, c.parameter_array(dt))
    assert (ep["torque_kp"], ep["torque_ki"]) == (0.0, 0.0)
    assert (ep["pitch_kind"], ep["torque_kind"]) == (kernels.CTRL_IP,
                                                      kernels.CTRL_IP)
    assert ep["torque_law_code"] == kernels.TLAW_TORQUE
    assert ep["torque_mode_code"] == kernels.TQ_TRACK
    assert ep["speed_gain"] == c.lam_opt / p.radius
    args = dict(zip(kernels.ENV_ARGS,
                    controller_arrays(c, dt, 3.0, 5e4, 1.0)))
    assert_slots(kernels.ES_FIELDS, args["es"], dict(
        tg=5e4, beta=1.0, torque_integral=5e4, pitch_integral=1.0,
        min_speed_integral=5e4,
        **{name: math.nan for name in kernels.ES_FIELDS[kernels.ES_SX1:]}))
    for prefix, spec, u0 in (("p_", c.pitch_ip, 1.0), ("q_", c.torque_ip,
                                                        5e4)):
        ref = ip_kernel_arrays(spec, dt, 3.0, u0, 3.0)
        for name, x in zip(("prm", "a", "b", "ybuf", "ubuf", "st"), ref):
            np.testing.assert_array_equal(args[prefix + name], x)


def test_envelope_state_is_the_named_arrays():
    c = ip_envelope_control("paper-600kw")
    args = controller_arrays(c, 0.05, 3.0, 5e4, 1.0)
    sys = envelope_controller(c, 0.05, 3.0, 5e4, 1.0)
    named = dict(zip(kernels.ENV_ARGS, args))
    np.testing.assert_array_equal(sys.windctl_x0, np.concatenate(
        [named[n] for n in kernels.ENV_STATE]))


def test_envelope_sliding_form_runs_and_matches_direct():
    """The envelope's iPs take the sliding form through the same packer
    (it was hard-coded off); over 30 s with N = 400 it stays within
    round-off of the direct form."""
    c = ip_envelope_control("paper-600kw")
    T = 0.05 * np.arange(601)
    v = envelope_wind("rated-crossing", T, "paper-600kw")
    direct, sliding = (envelope_response(c, T, v, jit=False,
                                         estimator_form=f)
                       for f in ("direct", "sliding"))
    args = dict(zip(kernels.ENV_ARGS, controller_arrays(
        c, 0.05, *envelope_start(c, v[0]), estimator_form="sliding")))
    assert args["p_prm"][kernels.IP_SLIDING] == 1.0
    assert args["q_prm"][kernels.IP_SLIDING] == 1.0
    for s in ("omega", "Tg", "beta"):
        np.testing.assert_allclose(sliding.outputs[s], direct.outputs[s],
                                   rtol=1e-6, atol=1e-9, err_msg=s)


# --- errors -----------------------------------------------------------

def test_a_missing_slot_is_named():
    spec = PIParams(Kp=1.0, Ki=1.0)
    with pytest.raises(TypeError, match=r"missing slot 'max_step' .*not an "
                                        r"attribute of PIParams"):
        kernels.pack_params(spec, kernels.PI_FIELDS, dt=0.1,
                            anti_windup_code=0)
    with pytest.raises(TypeError, match="missing slot 'min_speed_integral'"):
        kernels.pack(kernels.ES_FIELDS, tg=1.0, beta=0.0,
                     torque_integral=1.0, pitch_integral=0.0)


def test_keywords_must_be_slots_and_not_shadow_fields():
    spec = PIParams(Kp=1.0, Ki=1.0)
    extra = dict(dt=0.1, max_step=1.0, anti_windup_code=0)
    with pytest.raises(TypeError, match="'max_stp' is not a slot"):
        kernels.pack_params(spec, kernels.PI_FIELDS, max_stp=1.0, **extra)
    with pytest.raises(TypeError, match="slot 'Kp' is an attribute of "
                                        "PIParams"):
        kernels.pack_params(spec, kernels.PI_FIELDS, Kp=2.0, **extra)


def test_a_string_field_needs_its_code():
    spec = IPParams(K_P=1.0, alpha=1.0)
    with pytest.raises(TypeError, match=r"slot 'estimator' .* got str "
                                        r"'algebraic' from IPParams"):
        kernels.pack_params(spec, ("K_P", "estimator"))
