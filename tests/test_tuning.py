"""Tuning: ultimate gain, classical tables, FOPDT fit, the tuned loops."""

import dataclasses
import json
import math

import numpy as np
import pytest
import control as ct
from scipy.optimize import brentq

import windctl
from windctl.lags import LoopLags, first_order_lag, pade_delay
from windctl.linearize import plant_transfer_function
from windctl.tuning import (NoPhaseCrossoverError, PIDGains, fopdt_fit,
                            pole_placement_pi, simc_pi, tune_loop,
                            ultimate_gain, ziegler_nichols_step,
                            ziegler_nichols_ultimate)
from windctl.turbine import TurbineParams

P = TurbineParams()
LOOP_WINDS = [("torque-speed", 8.0), ("pitch-speed", 16.0),
              ("torque-power", 16.0)]


# --- ultimate gain ----------------------------------------------------------

@pytest.mark.parametrize("K, L, T", [(2.0, 0.5, 3.0), (4.07e-5, 0.045, 15.8)])
def test_ultimate_gain_of_fopdt_against_closed_form(K, L, T):
    """ω₁₈₀ L + atan(ω₁₈₀ T) = π, Ku = √(1 + (ω₁₈₀ T)²)/K (brentq);
    an 8th-order Padé is exact to rounding at ω L < π."""
    G = ct.tf([K], [T, 1]) * pade_delay(L, 8)
    w = brentq(lambda w: w * L + math.atan(w * T) - math.pi, 1e-9,
               math.pi / L, xtol=1e-15, rtol=1e-15)
    Ku, Tu, w180 = ultimate_gain(G)
    np.testing.assert_allclose(w180, w, rtol=1e-9)
    np.testing.assert_allclose(Tu, 2 * math.pi / w, rtol=1e-9)
    np.testing.assert_allclose(Ku, math.sqrt(1 + (w * T) ** 2) / K,
                               rtol=1e-9)
    # at Ku the closed loop has poles on the imaginary axis at ±jω₁₈₀
    poles = ct.feedback(Ku * G, 1).poles()
    i = np.argmin(np.abs(poles - 1j * w))
    np.testing.assert_allclose(poles[i], 1j * w, atol=1e-6 * w)
    assert np.max(poles.real) < 1e-6 * w


def test_ultimate_gain_of_three_lags_by_hand():
    """K/((T s + 1)(τ s + 1)(τ₂ s + 1)): tan(a+b+c) = 0 gives
    ω² = (T + τ + τ₂)/(T τ τ₂); Routh gives
    K Ku = (Tτ + Tτ₂ + ττ₂)(T + τ + τ₂)/(T τ τ₂) − 1."""
    K, T, t1, t2 = 0.5, 10.0, 1.0, 0.2
    G = ct.tf([K], [T, 1]) * first_order_lag(t1) * first_order_lag(t2)
    Ku, Tu, w180 = ultimate_gain(G)
    w2 = (T + t1 + t2) / (T * t1 * t2)
    np.testing.assert_allclose(w180, math.sqrt(w2), rtol=1e-12)
    np.testing.assert_allclose(
        K * Ku, (T * t1 + T * t2 + t1 * t2) * (T + t1 + t2) / (T * t1 * t2)
        - 1, rtol=1e-12)
    np.testing.assert_allclose(
        Ku, math.sqrt((1 + w2 * T ** 2) * (1 + w2 * t1 ** 2)
                      * (1 + w2 * t2 ** 2)) / K, rtol=1e-12)


def test_ultimate_gain_of_the_torque_loop_by_hand():
    """T_g → ω at 8 m/s with the default lags, independently:
    atan(ωJ/B) + 2 atan2(ωL/2, 1 − (ωL)²/12) + atan(ωτ) = π (L = Ts/2)."""
    op = windctl.operating_point(8.0)
    s = windctl.linearize.torque_sensitivities(op)
    J, B, L, tau = P.inertia, P.damping - s.dTt_domega, 0.025, 0.02

    def phase(w):
        return (math.atan(w * J / B) + 2 * math.atan2(w * L / 2,
                1 - (w * L) ** 2 / 12) + math.atan(w * tau) - math.pi)
    w = brentq(phase, 1.0, 100.0, xtol=1e-14)
    Ku = B * math.sqrt(1 + (w * J / B) ** 2) * math.sqrt(1 + (w * tau) ** 2)
    r = tune_loop("torque-speed", 8.0)
    np.testing.assert_allclose([r.Ku, r.Tu], [Ku, 2 * math.pi / w],
                               rtol=1e-8)
    np.testing.assert_allclose([r.Ku, r.Tu], [1.81021e7, 0.168452],
                               rtol=1e-5)


def test_no_phase_crossover_says_which_lag_to_add():
    G = plant_transfer_function("torque-speed", windctl.operating_point(8.0))
    with pytest.raises(NoPhaseCrossoverError,
                       match="never reaches -180 deg.*add a sampling/ZOH "
                       r"delay, an actuator lag or a pure delay \(--lags "
                       "default"):
        ultimate_gain(-G)
    with pytest.raises(ValueError, match="never reaches -180"):
        tune_loop("pitch-speed", 16.0, lags="none")
    assert issubclass(NoPhaseCrossoverError, ValueError)


def test_ultimate_gain_rejects_negative_gain_loops():
    G = plant_transfer_function("torque-speed", windctl.operating_point(8.0))
    with pytest.raises(ValueError, match="DC gain is -4.06648e-05 <= 0"):
        ultimate_gain(G * LoopLags(sample_period=0.05).transfer_function())
    with pytest.raises(ValueError, match="SISO"):
        ultimate_gain(ct.tf([[[1]], [[1]]], [[[1, 1]], [[1, 2]]]))


def test_margin_pitfall_of_negative_gain_loops():
    """control.stability_margins on the negative-gain loop G H reports a
    phase crossover at ω = 0 and a 'gain margin' 1/|G(0)| = B (where
    positive feedback would go unstable); the sign-normalised loop has its
    true crossover near 37 rad/s."""
    op = windctl.operating_point(8.0)
    G = plant_transfer_function("torque-speed", op)
    H = windctl.lags.default_lags("torque-speed").transfer_function()
    gm, _, _, wpc, _, _ = ct.stability_margins(G * H)
    B = P.damping - windctl.linearize.torque_sensitivities(op).dTt_domega
    assert wpc == 0.0
    np.testing.assert_allclose(gm, B, rtol=1e-6)
    Ku, _, w180 = ultimate_gain(-G * H)
    assert Ku > 500 * gm and 30 < w180 < 45
    # tune_loop reports the margin of the correctly signed loop
    r = tune_loop("torque-speed", 8.0, kind="P")
    np.testing.assert_allclose(r.gain_margin, 2.0, rtol=1e-6)


# --- tables -----------------------------------------------------------------

@pytest.mark.parametrize("kind, expected", [
    ("P", (5.0, 0.0, 0.0)),
    ("PI", (4.5, 4.5 * 1.2 / 2.0, 0.0)),
    ("PID", (6.0, 6.0, 6.0 * 0.25)),
])
def test_ziegler_nichols_ultimate_table(kind, expected):
    g = ziegler_nichols_ultimate(10.0, 2.0, kind)
    np.testing.assert_allclose([g.Kp, g.Ki, g.Kd], expected, rtol=1e-15)


@pytest.mark.parametrize("kind, expected", [
    ("P", (10.0, 0.0, 0.0)),                  # a = K L/T = 0.1
    ("PI", (9.0, 9.0 / (3.33 * 0.5), 0.0)),
    ("PID", (12.0, 12.0, 12.0 * 0.25)),
])
def test_ziegler_nichols_step_table(kind, expected):
    g = ziegler_nichols_step(2.0, 0.5, 10.0, kind)
    np.testing.assert_allclose([g.Kp, g.Ki, g.Kd], expected, rtol=1e-14)


def test_simc_rule():
    g = simc_pi(2.0, 0.5, 10.0)                     # τc = L
    np.testing.assert_allclose([g.Kp, g.Ti], [10 / (2 * 1.0), 4.0])
    g = simc_pi(2.0, 0.5, 10.0, tau_c=2.0)
    np.testing.assert_allclose([g.Kp, g.Ti], [10 / (2 * 2.5), 10.0])
    g = simc_pi(2.0, 0.5, 1.0)                      # Ti = T when T small
    np.testing.assert_allclose([g.Kp, g.Ti], [1 / 2, 1.0])
    assert simc_pi(2.0, 0.5, 10.0, kind="P") == PIDGains(5.0)
    with pytest.raises(ValueError, match="needs tau_c"):
        simc_pi(2.0, 0.0, 10.0)


def test_pole_placement_places_the_poles():
    """u = Kp (r − x) + Ki ∫(r − x) on ẋ = A x + b u: closed-loop poles
    are the roots of s² + 2ζω_n s + ω_n²."""
    A, b, zeta, wn = -0.0632, -1 / 3.89e5, 0.7, 0.5
    g = pole_placement_pi(A, b, zeta, wn)
    assert g.Kp < 0 and g.Ki < 0                # sign of b, as ROSCO
    cl = ct.feedback(ct.tf([b], [1, -A]) * g.transfer_function(), 1)
    np.testing.assert_allclose(sorted(cl.poles(), key=np.imag),
                               sorted(np.roots([1, 2 * zeta * wn, wn ** 2]),
                                      key=np.imag), rtol=1e-9)
    r = tune_loop("torque-speed", 8.0, "pole-placement", lags="none")
    # block convention e = y − r: the negatives, −(2ζω_n + A)/b and
    # −ω_n²/b with b = −1/J, positive for the torque
    A8 = windctl.linearize.linear_schedule([8.0])[0].A
    np.testing.assert_allclose([r.gains.Kp, r.gains.Ki],
                               [(0.7 + A8) * P.inertia, 0.25 * P.inertia],
                               rtol=1e-12)


@pytest.mark.parametrize("func, args, match", [
    (ziegler_nichols_ultimate, (0.0, 1.0), "Ku must be positive"),
    (ziegler_nichols_ultimate, (1.0, -1.0), "Tu must be positive"),
    (ziegler_nichols_ultimate, (1.0, 1.0, "PD"),
     "unknown kind 'PD'; allowed: 'P', 'PI', 'PID'"),
    (ziegler_nichols_step, (1.0, 0.0, 1.0), "L must be positive"),
    (ziegler_nichols_step, (1.0, 1.0, 1.0, "pi"), "unknown kind 'pi'"),
    (simc_pi, (1.0, 0.1, 1.0, None, "PID"),
     "unknown kind 'PID'; allowed: 'P', 'PI'"),
    (pole_placement_pi, (-1.0, 0.0, 0.7, 1.0), "b must be nonzero"),
    (pole_placement_pi, (-1.0, 1.0, 0.7, 0.0), "omega_n must be positive"),
])
def test_rule_errors(func, args, match):
    with pytest.raises(ValueError, match=match):
        func(*args)


def test_pid_gains():
    g = PIDGains(2.0, 0.5, 0.25)
    assert (g.Ti, g.Td) == (4.0, 0.125)
    assert -g == PIDGains(-2.0, -0.5, -0.25)
    assert PIDGains(1.0).Ti == math.inf
    assert math.copysign(1, g.scaled(-1.0).scaled(1.0).Kd) == -1
    assert math.copysign(1, PIDGains(1.0).scaled(-1).Ki) == 1   # no -0.0
    C = g.transfer_function()
    s = 2j
    np.testing.assert_allclose(C(s), 2 + 0.5 / s + 0.25 * s
                               / (1 + s * 0.125 / 10), rtol=1e-12)
    with pytest.raises(dataclasses.FrozenInstanceError):
        g.Kp = 1.0


# --- FOPDT fit --------------------------------------------------------------

def test_fopdt_fit_of_an_exact_fopdt_response():
    t = np.linspace(0, 30, 3001)
    y = 5.0 - 0.5 * 3.0 * (1 - np.exp(-np.maximum(t - 1.5, 0) / 2.0))
    K, L, T = fopdt_fit((t, y), amplitude=-0.5)     # offset, negative step
    np.testing.assert_allclose([K, L, T], [3.0, 1.5, 2.0], rtol=1e-8)


def test_fopdt_fit_of_a_simulated_exact_delay():
    """K/(T s + 1) driven by a step delayed by L on the grid: python-control
    interpolates the input linearly, so the step is a one-sample ramp and
    the delay L − dt/2 (notes: python-control pitfalls)."""
    K, L, T, dt = 2.0, 0.5, 3.0, 0.01
    t = np.arange(0, 30, dt)
    resp = ct.forced_response(ct.tf([K], [T, 1]), t, (t >= L - 1e-9) * 1.0)
    np.testing.assert_allclose(fopdt_fit((t, resp.outputs)),
                               [K, L - dt / 2, T], rtol=1e-5)


def test_fopdt_fit_of_a_pade_delay_system():
    """An order-10 Padé of e^(−0.5 s) times 2/(3 s + 1): within 0.1 %."""
    G = ct.tf([2.0], [3.0, 1.0]) * pade_delay(0.5, 10)
    np.testing.assert_allclose(fopdt_fit(G), [2.0, 0.5, 3.0], rtol=1e-3)
    resp = ct.step_response(G, np.linspace(0, 40, 8001))
    np.testing.assert_allclose(fopdt_fit(resp), [2.0, 0.5, 3.0], rtol=1e-3)


def test_fopdt_fit_errors():
    t = np.linspace(0, 1, 50)
    with pytest.raises(ValueError, match="does not move"):
        fopdt_fit((t, np.ones_like(t)))
    with pytest.raises(ValueError, match="same length"):
        fopdt_fit((t, t[:-1]))
    with pytest.raises(ValueError, match="amplitude must be nonzero"):
        fopdt_fit((t, t), amplitude=0.0)
    with pytest.raises(ValueError, match="unstable"):
        fopdt_fit(ct.tf([1], [1, -1]))
    with pytest.raises(ValueError, match="data must be"):
        fopdt_fit(3.0)


# --- the tuned loops --------------------------------------------------------

def actual_closed_loop(r):
    """The loop of the actual plant with the block gains: u = C_b (y − r)
    is u = −C_b (r − y) in negative feedback."""
    H = r.lags.transfer_function()
    return ct.feedback(r.plant * H * (-r.gains.transfer_function()), 1)


@pytest.mark.parametrize("loop, v, method", [
    (loop, v, method) for loop, v in LOOP_WINDS
    for method in ("zn-ultimate", "zn-step", "simc", "pole-placement")
    if not (method == "pole-placement" and loop == "torque-power")])
def test_tuned_loops_are_stable_with_the_block_signs(loop, v, method):
    r = tune_loop(loop, v, method)
    sign = -1.0 if loop == "torque-power" else 1.0
    assert r.sign == sign
    assert np.sign(r.gains.Kp) == sign and np.sign(r.gains.Ki) == sign
    cl = actual_closed_loop(r)
    assert r.stable and np.max(cl.poles().real) < 0
    # the opposite signs (the rule's gains taken literally) are unstable
    wrong = ct.feedback(r.plant * r.lags.transfer_function()
                        * r.gains.transfer_function(), 1)
    assert np.max(wrong.poles().real) > 0
    np.testing.assert_allclose(ct.step_info(cl)["Overshoot"], r.overshoot,
                               rtol=1e-9)


@pytest.mark.parametrize("loop, v, pm_range", [
    ("torque-speed", 8.0, (15, 25)),
    ("pitch-speed", 16.0, (25, 35)),
    # Kp ω₀ |H| < 1: the crossover is that of the integral action
    ("torque-power", 16.0, (80, 90)),
])
def test_zn_ultimate_pi_margins_are_the_classical_ones(loop, v, pm_range):
    r = tune_loop(loop, v)
    assert 1.5 < r.gain_margin < 2.5
    assert pm_range[0] < r.phase_margin < pm_range[1]
    # delay margin = PM/ω_c, checked by adding that delay (Padé 10)
    dm = r.delay_margin
    np.testing.assert_allclose(dm, np.radians(r.phase_margin)
                               / r.crossover_frequency, rtol=1e-9)
    for factor, stable in ((0.9, True), (1.1, False)):
        cl = ct.feedback(r.loop_tf * pade_delay(factor * dm, 10), 1)
        assert (np.max(cl.poles().real) < 0) == stable


def test_zn_ultimate_p_has_gain_margin_two():
    for loop, v in LOOP_WINDS:
        np.testing.assert_allclose(tune_loop(loop, v, kind="P").gain_margin,
                                   2.0, rtol=1e-6)


def test_zn_gains_of_the_paper_loops():
    expected = {   # Kp, Ki of the block (SI), measured
        "torque-speed": (8.14595e6, 5.80292e7),
        "pitch-speed": (146.772, 271.154),
        "torque-power": (-0.194368, -3.18666),
    }
    for loop, v in LOOP_WINDS:
        r = tune_loop(loop, v)
        np.testing.assert_allclose([r.gains.Kp, r.gains.Ki], expected[loop],
                                   rtol=1e-5)
        np.testing.assert_allclose(r.gains.Kp, -np.sign(
            r.plant.dcgain()) * 0.45 * r.Ku, rtol=1e-12)
        np.testing.assert_allclose(r.gains.Ti, r.Tu / 1.2, rtol=1e-12)


def test_zn_step_uses_the_fopdt_fit_of_plant_and_lags():
    r = tune_loop("torque-speed", 8.0, "zn-step")
    K, L, T = fopdt_fit(-r.plant * r.lags.transfer_function())
    np.testing.assert_allclose([r.K, r.L, r.T], [K, L, T], rtol=1e-6)
    np.testing.assert_allclose(r.K, 1 / 24591.28, rtol=1e-4)
    np.testing.assert_allclose(r.T, P.inertia / 24591.28, rtol=2e-3)
    assert 0.035 < r.L < 0.055         # Ts/2 + τ = 0.045 s
    g = ziegler_nichols_step(K, L, T)
    np.testing.assert_allclose(r.gains.Kp, g.Kp, rtol=1e-5)


def test_zn_step_on_the_nonlinear_model_agrees_with_the_linear():
    lin = tune_loop("pitch-speed", 16.0, "zn-step")
    nl = tune_loop("pitch-speed", 16.0, "zn-step", model="nonlinear")
    np.testing.assert_allclose([nl.K, nl.T], [lin.K, lin.T], rtol=5e-3)
    np.testing.assert_allclose(nl.L, lin.L, rtol=0.02)


def test_simc_on_the_bare_plant_with_tau_c():
    """Without lags SIMC needs τc; then, L ≈ 0, Kc = T/(K τc) ≈ J/τc and
    Ti = min(T, 4 τc) = 4 τc."""
    r = tune_loop("torque-speed", 8.0, "simc", lags="none", tau_c=1.0)
    assert r.L < 1e-3 and r.stable
    np.testing.assert_allclose(r.gains.Kp, P.inertia, rtol=2e-3)
    np.testing.assert_allclose(r.gains.Ti, 4 * (1.0 + r.L), rtol=1e-12)


def test_pid_and_p_kinds():
    r = tune_loop("pitch-speed", 16.0, kind="PID")
    np.testing.assert_allclose([r.gains.Ti, r.gains.Td],
                               [r.Tu / 2, r.Tu / 8], rtol=1e-12)
    assert r.stable and r.gains.Kd > 0
    p = tune_loop("pitch-speed", 16.0, kind="P")
    assert p.gains.Ki == 0 and p.gains.Kd == 0


def test_result_as_dict_is_json():
    r = tune_loop("torque-speed", 8.0)
    d = json.loads(json.dumps(r.as_dict(), allow_nan=False))
    assert {"Ku", "Tu", "Kp", "Ki", "Kd", "plant", "gain_margin",
            "phase_margin", "delay_margin", "rise_time", "overshoot",
            "settling_time", "lags", "op"} <= set(d)
    B = P.damping - windctl.linearize.torque_sensitivities(r.op).dTt_domega
    np.testing.assert_allclose(d["plant"]["num"], [-1.0])
    np.testing.assert_allclose(d["plant"]["den"], [P.inertia, B])
    assert d["K"] is None and d["units"]["Kp"] == "N*m/(rad/s)"
    pp = tune_loop("torque-speed", 8.0, "pole-placement", lags="none")
    assert pp.as_dict()["gain_margin"] is None        # inf: no crossover
    assert pp.as_dict()["Ku"] is None


@pytest.mark.parametrize("args, kwargs, match", [
    (("speed", 8.0), {}, "unknown loop 'speed'; allowed: 'torque-speed', "
     "'pitch-speed', 'torque-power'"),
    (("torque-speed", 8.0, "zn"), {}, "unknown method 'zn'; allowed: "
     "'zn-ultimate', 'zn-step', 'pole-placement', 'simc'"),
    (("torque-speed", 8.0, "zn-ultimate", "PD"), {},
     "unknown kind 'PD'; allowed: 'P', 'PI', 'PID'"),
    (("torque-speed", 8.0, "pole-placement", "PID"), {},
     "supports kind 'PI', not 'PID'"),
    (("torque-power", 16.0, "pole-placement"), {}, "speed loops"),
    (("torque-speed", 8.0), {"lags": "zoh=0.05,foo=1"},
     "unknown lag key 'foo'"),
    (("torque-speed", 8.0), {"lags": 0.05}, "lags must be"),
    (("torque-speed", 8.0), {"zeta": 0.7},
     "unknown option.* zeta for method 'zn-ultimate'; allowed: none"),
    (("torque-speed", 8.0, "simc"), {"model": "exact"},
     "unknown model 'exact'"),
    (("torque-speed", 0.0), {}, "v must be positive"),
    (("torque-speed", 8.0, "zn-step"), {"lags": "none"},
     "zn-step needs a delay.*--lags default"),
    (("torque-power", 16.0, "simc"), {"lags": "none"}, "or give tau_c"),
])
def test_tune_loop_errors(args, kwargs, match):
    with pytest.raises(ValueError, match=match):
        tune_loop(*args, **kwargs)
