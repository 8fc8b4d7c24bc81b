"""Tuning: ultimate gain, classical tables, FOPDT fit, the tuned loops."""

import dataclasses
import json
import math

import numpy as np
import pytest
import control as ct
from scipy.optimize import brentq

import windctl
from windctl.design.lags import LoopLags, first_order_lag, pade_delay
from windctl.model.linear import plant_transfer_function
from windctl.design.tuning import (NoPhaseCrossoverError, PIDGains, fopdt_fit,
                            pole_placement_pi, simc_pi, tune_loop,
                            ultimate_gain, ziegler_nichols_step,
                            ziegler_nichols_ultimate)
from windctl.model.turbine import TurbineParams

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


def test_ultimate_gain_of_the_torque_loop_by_hand_continuous():
    """T_g → ω at 8 m/s with the default lags, continuous (Padé) analysis,
    independently: atan(ωJ/B) + 2 atan2(ωL/2, 1 − (ωL)²/12) + atan(ωτ) = π
    (L = Ts/2)."""
    op = windctl.operating_point(8.0)
    s = windctl.model.linear.torque_sensitivities(op)
    J, B, L, tau = P.inertia, P.damping - s.dTt_domega, 0.025, 0.02

    def phase(w):
        return (math.atan(w * J / B) + 2 * math.atan2(w * L / 2,
                1 - (w * L) ** 2 / 12) + math.atan(w * tau) - math.pi)
    w = brentq(phase, 1.0, 100.0, xtol=1e-14)
    Ku = B * math.sqrt(1 + (w * J / B) ** 2) * math.sqrt(1 + (w * tau) ** 2)
    r = tune_loop("torque-speed", 8.0, analysis="continuous")
    assert r.analysis == "continuous" and r.loop_tf.dt == 0
    np.testing.assert_allclose([r.Ku, r.Tu], [Ku, 2 * math.pi / w],
                               rtol=1e-8)
    np.testing.assert_allclose([r.Ku, r.Tu], [1.81021e7, 0.168452],
                               rtol=1e-5)


def zoh_by_hand(A, B, C, D, T):
    """Exact ZOH discretisation by the matrix exponential of
    [[A, B], [0, 0]] T (independent of python-control), as z-domain
    frequency response function."""
    from scipy.linalg import expm
    A, B, C = (np.atleast_2d(np.asarray(x, float)) for x in (A, B, C))
    n, m = A.shape[0], B.shape[1]
    M = expm(np.block([[A, B], [np.zeros((m, n + m))]]) * T)
    Ad, Bd = M[:n, :n], M[:n, n:]

    def H(z):
        return complex((C @ np.linalg.solve(z * np.eye(n) - Ad, Bd))[0, 0]
                       + D)
    return H


def test_ultimate_gain_of_the_torque_loop_by_hand_sampled():
    """T_g → ω at 8 m/s with the default lags (ZOH Ts = 0.05 s, actuator
    τ = 0.02 s), sampled: the plant-and-actuator states discretised by hand
    (expm), the phase crossover on the unit circle by brentq."""
    op = windctl.operating_point(8.0)
    s = windctl.model.linear.torque_sensitivities(op)
    J, B, T, tau = P.inertia, P.damping - s.dTt_domega, 0.05, 0.02
    # x = (ω, T_g): J ω̇ = −B ω + T_g·1 (sign-normalised), τ Ṫ_g = u − T_g
    H = zoh_by_hand([[-B / J, 1 / J], [0.0, -1 / tau]], [[0.0], [1 / tau]],
                    [[1.0, 0.0]], 0.0, T)
    w = brentq(lambda w: H(np.exp(1j * w * T)).imag, 10.0,
               0.99 * math.pi / T, xtol=1e-14)
    Ku = 1 / abs(H(np.exp(1j * w * T)))
    r = tune_loop("torque-speed", 8.0)
    assert r.analysis == "sampled" and r.loop_tf.dt == T
    np.testing.assert_allclose([r.Ku, r.Tu], [Ku, 2 * math.pi / w],
                               rtol=1e-8)
    np.testing.assert_allclose([r.Ku, r.Tu], [2.51164e7, 0.151597],
                               rtol=1e-5)
    # the half-sample Padé model is 1.39 times too low here
    np.testing.assert_allclose(
        r.Ku / tune_loop("torque-speed", 8.0, analysis="continuous").Ku,
        1.3875, rtol=1e-3)


@pytest.mark.parametrize("a, b, T", [(1.0, 1.0, 0.1), (0.0632, 2.57e-6,
                                                        0.05),
                                     (5.0, 3.0, 0.3), (0.5, 1e3, 0.01)])
def test_ultimate_gain_of_a_sampled_first_order_plant(a, b, T):
    """b/(s + a) with a ZOH of period T: Ku = a(1 + e^(−aT))/(b(1 −
    e^(−aT))), Tu = 2T (the closed-loop pole at z = −1)."""
    G = ct.tf([b], [1.0, a])
    p = math.exp(-a * T)
    Ku, Tu, w180 = ultimate_gain(LoopLags(sample_period=T).open_loop(G))
    np.testing.assert_allclose(Ku, a * (1 + p) / (b * (1 - p)), rtol=1e-8)
    np.testing.assert_allclose([Tu, w180], [2 * T, math.pi / T],
                               rtol=1e-12)
    if a * T < 0.1:     # Ku ≈ 2/(b T); the half-sample model: ≈ π/(b T)
        np.testing.assert_allclose(Ku * b * T, 2.0, rtol=0.01)
        Kc, _, _ = ultimate_gain(G * windctl.design.lags.zoh_delay(T, 8))
        np.testing.assert_allclose(Kc * b * T, math.pi, rtol=0.05)


@pytest.mark.parametrize("v", [5.0, 8.0, 8.5, 9.73])
def test_torque_loop_with_matched_lags_meets_the_closed_form(v):
    """The rotor T_g → ω is −1/(J s + B): a = B/J, b = 1/J."""
    row = windctl.model.linear.linear_schedule([v])[0]
    a, b, T = -row.A, 1 / P.inertia, 0.05
    p = math.exp(-a * T)
    r = tune_loop("torque-speed", v, lags="zoh=0.05")
    np.testing.assert_allclose(r.Ku, a * (1 + p) / (b * (1 - p)),
                               rtol=1e-8)
    np.testing.assert_allclose(r.Tu, 2 * T, rtol=1e-12)
    if v == 8.0:                    # 1.56e7 (not 2.46e7)
        np.testing.assert_allclose(r.Ku, 1.556e7, rtol=1e-3)
        # the half-sample Padé model crosses -180 deg at 63.3 rad/s, just
        # above Nyquist: the continuous analysis now refuses it ...
        with pytest.raises(NoPhaseCrossoverError,
                           match=r"\(63.34 >= 62.83 rad/s\)"):
            tune_loop("torque-speed", v, lags="zoh=0.05",
                      analysis="continuous")
        # ... where the old analysis took it: Ku = 2.46e7
        Ku, _, _ = ultimate_gain(-r.plant * r.lags.transfer_function())
        np.testing.assert_allclose(Ku, 2.464e7, rtol=1e-3)


def closed_loop_poles(L, K):
    """Roots of den + K num of a SISO loop (numpy, not python-control's
    feedback)."""
    num, den = np.asarray(L.num[0][0]), np.asarray(L.den[0][0])
    num = np.concatenate([np.zeros(len(den) - len(num)), num])
    return np.roots(den + K * num)


MATCHED = {"torque-speed": "zoh=0.05", "pitch-speed": "zoh=0.05",
           "torque-power": "zoh=0.05,delay=0.05"}
REAL_LOOPS = [("torque-speed", 8.0), ("torque-speed", 8.5),
              ("pitch-speed", 16.0), ("pitch-speed", 17.3),
              ("torque-power", 16.0)]


@pytest.mark.parametrize("lags", ["matched", "default"])
@pytest.mark.parametrize("loop, v", REAL_LOOPS)
def test_ultimate_gain_puts_a_pole_on_the_unit_circle(loop, v, lags):
    spec = MATCHED[loop] if lags == "matched" else "default"
    r = tune_loop(loop, v, "zn-ultimate", "P", lags=spec)
    L = r.lags.open_loop(-r.sign * r.plant)        # sign-normalised G_n H
    T = r.lags.sample_period
    poles = closed_loop_poles(L, r.Ku)
    i = np.argmax(np.abs(poles))
    np.testing.assert_allclose(abs(poles[i]), 1.0, atol=1e-7)
    # ... at the ultimate frequency, below or at Nyquist
    w180 = 2 * math.pi / r.Tu
    assert w180 <= math.pi / T * (1 + 1e-12)
    np.testing.assert_allclose(abs(np.angle(poles[i])), w180 * T,
                               atol=1e-6)
    assert np.max(np.abs(closed_loop_poles(L, 0.99 * r.Ku))) < 1 - 1e-5
    assert np.max(np.abs(closed_loop_poles(L, 1.01 * r.Ku))) > 1 + 1e-5
    # and the loop's own closed loop agrees
    cl = ct.feedback(r.Ku * L, 1)
    np.testing.assert_allclose(np.max(np.abs(cl.poles())), 1.0, atol=1e-7)


def test_torque_power_loop_oscillates_at_nyquist():
    """Matched lags: P_e,meas(k) = T_g(k−1) ω(k) makes the loop ≈ ω₀ z⁻¹,
    so the ultimate gain is ≈ 1/ω₀ at z = −1: Tu = 2 Ts = 0.1 s, not
    Tu ≈ 0.148 s: that is the continuous (Padé) crossover below
    Nyquist (1.5 samples of delay: Tu ≈ 3 Ts), not the sampled loop's."""
    r = tune_loop("torque-power", 16.0, lags=MATCHED["torque-power"])
    np.testing.assert_allclose(r.Tu, 0.1, rtol=1e-12)
    L = r.lags.open_loop(r.plant)
    np.testing.assert_allclose(r.Ku, 1 / abs(complex(L(-1.0))), rtol=1e-12)
    np.testing.assert_allclose(r.Ku * r.op.omega, 1.0, rtol=0.01)
    c = tune_loop("torque-power", 16.0, lags=MATCHED["torque-power"],
                  analysis="continuous")
    np.testing.assert_allclose(c.Tu, 0.148, rtol=0.005)
    # the old analysis took the crossover above Nyquist (225.8 rad/s)
    _, _, w180 = ultimate_gain(-c.sign * c.plant * c.lags.transfer_function())
    np.testing.assert_allclose(w180, 225.8, rtol=1e-3)
    # the exact sensor T_g(k−1)·ω0... differs from z⁻¹·ZOH(G) only in the
    # small T_g0 δω term: Ku within 0.4 %
    row = windctl.model.linear.linear_schedule([16.0])[0]
    Gw = ct.sample_system(ct.tf([-1.0], [P.inertia, row.damping]), 0.05)
    exact = row.op.omega * ct.tf([1.0], [1.0, 0.0], 0.05) + row.op.Tg * Gw
    np.testing.assert_allclose(r.Ku, 1 / abs(complex(exact(-1.0))),
                               rtol=4e-3)


def test_continuous_analysis_refuses_a_crossover_above_nyquist():
    with pytest.raises(NoPhaseCrossoverError,
                       match=r"only at or above the Nyquist frequency "
                       r"\(85.84 >= 62.83 rad/s\).*use the sampled"):
        tune_loop("torque-power", 16.0, analysis="continuous")
    G = ct.tf([1.0], [1.0, 1.0]) * pade_delay(0.1, 4)
    Ku, _, w = ultimate_gain(G)
    with pytest.raises(NoPhaseCrossoverError, match="Nyquist"):
        ultimate_gain(G, max_frequency=w)
    assert ultimate_gain(G, max_frequency=1.01 * w)[0] == Ku
    with pytest.raises(ValueError, match="max_frequency is for continuous"):
        ultimate_gain(ct.sample_system(G, 0.1), max_frequency=10.0)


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
    H = windctl.design.lags.default_lags("torque-speed").transfer_function()
    gm, _, _, wpc, _, _ = ct.stability_margins(G * H)
    B = P.damping - windctl.model.linear.torque_sensitivities(op).dTt_domega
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
    A8 = windctl.model.linear.linear_schedule([8.0])[0].A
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

def block_controller(r, gains):
    if r.analysis == "sampled":
        return gains.sampled_transfer_function(r.lags.sample_period)
    return gains.transfer_function()


def actual_closed_loop(r, gains=None):
    """The loop of the actual plant with the block gains: u = C_b (y − r)
    is u = −C_b (r − y) in negative feedback."""
    gains = -r.gains if gains is None else gains
    return ct.feedback(r.lags.open_loop(r.plant, r.analysis)
                       * block_controller(r, gains), 1)


def max_pole(cl):
    """Largest |z| (sampled) or real part (continuous) of the poles, as a
    number that is < 0 when stable."""
    p = cl.poles()
    return np.max(np.abs(p)) - 1 if cl.dt else np.max(p.real)


def test_sampled_pi_is_the_pi_block():
    """C(z) = Kp + Ki T z/(z − 1) is windctl's PI block (unsaturated)."""
    from windctl.control import PIParams
    from windctl.control.pi import pi_output, pi_update
    g, T = PIDGains(3.0, 2.0), 0.05
    prm = PIParams(Kp=g.Kp, Ki=g.Ki)
    e = np.sin(0.7 * np.arange(40)) + 0.3
    x, u = np.array([0.0, 0.0]), []
    for ek in e:
        u.append(pi_output(0, x, [ek, 0.0], prm, T)[0])
        x = pi_update(0, x, [ek, 0.0], prm, T)
    resp = ct.forced_response(g.sampled_transfer_function(T),
                              np.arange(40) * T, e)
    np.testing.assert_allclose(np.squeeze(resp.outputs), u, rtol=1e-12)
    d = PIDGains(1.0, 0.0, 0.5).sampled_transfer_function(T, 10.0)
    tf_ = 0.5 / 10                # backward Euler of Kd s/(1 + Tf s)
    z = np.exp(0.3j)
    np.testing.assert_allclose(complex(d(z)), 1 + 0.5 * (1 - 1 / z)
                               / (T + tf_ * (1 - 1 / z)), rtol=1e-12)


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
    # SIMC tuned on the Padé FOPDT fit of T_g → P_e is unstable in the
    # sampled loop (gain margin 0.989): its Kp ω0 is too high at Nyquist
    expected = not (method == "simc" and loop == "torque-power")
    assert r.stable == expected and (max_pole(cl) < 0) == expected
    if not expected:
        np.testing.assert_allclose(r.gain_margin, 0.989, rtol=1e-3)
        return
    # the opposite signs (the rule's gains taken literally) are unstable
    assert max_pole(actual_closed_loop(r, r.gains)) > 0
    np.testing.assert_allclose(ct.step_info(cl)["Overshoot"], r.overshoot,
                               rtol=1e-6)


def crossings_on_a_grid(L, n=400001):
    """Gain and phase crossovers of a discrete loop, by sign changes of
    |L| − 1 and Im L on a dense grid of the unit circle, refined by
    brentq (independent of python-control's polynomial method)."""
    T = L.dt
    w = np.linspace(1e-4, math.pi / T, n)

    def f(x):
        return complex(np.squeeze(L(np.exp(1j * x * T))))
    vals = np.squeeze(L(np.exp(1j * w * T)))
    out = {"gain": [], "phase": []}
    for key, g in (("gain", lambda x: abs(f(x)) - 1),
                   ("phase", lambda x: f(x).imag)):
        y = np.abs(vals) - 1 if key == "gain" else vals.imag
        for i in np.flatnonzero(np.diff(np.sign(y)) != 0):
            x = brentq(g, w[i], w[i + 1], xtol=1e-13)
            if key == "gain" or f(x).real < 0:
                out[key].append((x, f(x)))
    if f(math.pi / T).real < 0:
        out["phase"].append((math.pi / T, f(math.pi / T)))
    return out


@pytest.mark.parametrize("loop, v, pm_range", [
    ("torque-speed", 8.0, (10, 15)),
    ("torque-speed", 8.5, (10, 15)),
    ("pitch-speed", 16.0, (25, 35)),
    ("pitch-speed", 17.3, (25, 35)),
    # Kp ω₀ |H| < 1: the crossover is that of the integral action
    ("torque-power", 16.0, (100, 110)),
])
def test_zn_ultimate_pi_margins_of_the_sampled_loop(loop, v, pm_range):
    r = tune_loop(loop, v)
    assert r.analysis == "sampled" and r.loop_tf.dt == 0.05
    assert 1.4 < r.gain_margin < 1.8
    assert pm_range[0] < r.phase_margin < pm_range[1]
    grid = crossings_on_a_grid(r.loop_tf)
    gm = min(1 / abs(x) for _, x in grid["phase"])
    np.testing.assert_allclose(r.gain_margin, gm, rtol=1e-8)
    pms = [(180 + math.degrees(np.angle(x)), w) for w, x in grid["gain"]]
    pm, wc = min(pms)
    np.testing.assert_allclose([r.phase_margin, r.crossover_frequency],
                               [pm, wc], rtol=1e-7)
    np.testing.assert_allclose(r.delay_margin, math.radians(pm) / wc,
                               rtol=1e-7)
    # stable with the gain margin less 1 %, unstable with it plus 1 %
    for factor, stable in ((0.99, True), (1.01, False)):
        cl = ct.feedback(factor * r.gain_margin * r.loop_tf, 1)
        assert (np.max(np.abs(cl.poles())) < 1) == stable


def test_old_zn_gains_have_a_true_gain_margin_near_one():
    """The matched-lags torque-speed gains of the Padé analysis
    (Kp = 1.109e7, Ki = 1.341e8) have a gain margin of ≈ 1.08 in the
    sampled loop, not the 1.86 the continuous model reports."""
    r = tune_loop("torque-speed", 8.0, lags="zoh=0.05")
    Gn = -r.plant
    Lc = Gn * r.lags.transfer_function()
    Ku, Tu, _ = ultimate_gain(Lc)                 # the old, Padé analysis
    old = ziegler_nichols_ultimate(Ku, Tu)
    np.testing.assert_allclose([old.Kp, old.Ki], [1.109e7, 1.341e8],
                               rtol=1e-3)
    gm_c = windctl.design.tuning.loop_margins(Lc * old.transfer_function())[0]
    np.testing.assert_allclose(gm_c, 1.861, rtol=1e-3)
    L = r.lags.open_loop(Gn) * old.sampled_transfer_function(0.05)
    np.testing.assert_allclose(windctl.design.tuning.loop_margins(L)[0], 1.08,
                               rtol=0.01)


CONTINUOUS = {"torque-speed": "actuator=0.02,delay=0.025",
              "pitch-speed": "actuator-wn=11.11,actuator-zeta=0.6,"
              "delay=0.025",
              "torque-power": "actuator=0.02,delay=0.025"}


@pytest.mark.parametrize("loop, v, pm_range", [
    ("torque-speed", 8.0, (15, 25)),
    ("pitch-speed", 16.0, (25, 35)),
    ("torque-power", 16.0, (80, 90)),
])
def test_zn_ultimate_pi_margins_continuous(loop, v, pm_range):
    """A continuous loop (no sample period: the continuous analysis)."""
    r = tune_loop(loop, v, lags=CONTINUOUS[loop])
    assert r.analysis == "continuous" and r.loop_tf.dt == 0
    assert 1.5 < r.gain_margin < 2.5
    assert pm_range[0] < r.phase_margin < pm_range[1]
    # delay margin = PM/ω_c, checked by adding that delay (Padé 10)
    dm = r.delay_margin
    np.testing.assert_allclose(dm, np.radians(r.phase_margin)
                               / r.crossover_frequency, rtol=1e-9)
    for factor, stable in ((0.9, True), (1.1, False)):
        cl = ct.feedback(r.loop_tf * pade_delay(factor * dm, 10), 1)
        assert (np.max(cl.poles().real) < 0) == stable


@pytest.mark.parametrize("analysis", ["sampled", "continuous"])
def test_zn_ultimate_p_has_gain_margin_two(analysis):
    for loop, v in LOOP_WINDS:
        lags = CONTINUOUS[loop] if analysis == "continuous" else "default"
        np.testing.assert_allclose(
            tune_loop(loop, v, kind="P", lags=lags,
                      analysis=analysis).gain_margin, 2.0, rtol=1e-6)


def test_zn_gains_of_the_paper_loops():
    expected = {   # Kp, Ki of the block (SI), measured (sampled analysis)
        "torque-speed": (1.130238e7, 8.946670e7),
        "pitch-speed": (148.2024, 273.7809),
        "torque-power": (-0.1154023, -1.384827),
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
    # a Z–N PID where the ultimate gain sits near Nyquist: the derivative
    # raises the gain there past Ku, and the sampled loop is unstable
    d = tune_loop("torque-speed", 8.0, kind="PID")
    assert not d.stable and d.gain_margin < 1
    assert max_pole(actual_closed_loop(d)) > 0


def test_result_as_dict_is_json():
    r = tune_loop("torque-speed", 8.0)
    d = json.loads(json.dumps(r.as_dict(), allow_nan=False))
    assert {"Ku", "Tu", "Kp", "Ki", "Kd", "plant", "gain_margin",
            "phase_margin", "delay_margin", "rise_time", "overshoot",
            "settling_time", "lags", "op", "analysis",
            "sample_period"} <= set(d)
    assert d["analysis"] == "sampled" and d["sample_period"] == 0.05
    B = P.damping - windctl.model.linear.torque_sensitivities(r.op).dTt_domega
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
    (("torque-speed", 0.0), {}, "V must be positive"),
    (("torque-speed", 8.0, "zn-step"), {"lags": "none"},
     "zn-step needs a delay.*--lags default"),
    (("torque-power", 16.0, "simc"), {"lags": "none"}, "or give tau_c"),
    (("torque-speed", 8.0), {"analysis": "exact"},
     "unknown analysis 'exact'; allowed: 'sampled', 'continuous'"),
    (("torque-speed", 8.0), {"analysis": "sampled", "lags": "actuator=0.1"},
     "the sampled analysis needs a sample period"),
    (("torque-power", 16.0), {"lags": "zoh=0.05,delay=0.03"},
     "delay must be a whole number of sample periods: delay = 0.03 s"),
    (("torque-speed", 16.0), {}, "the torque-speed loop acts below rated "
     r"wind, cut-in 4 <= V < 10.9023 m/s; V = 16 m/s is in region 3 "
     r".above rated."),
    (("torque-speed", 11.5), {}, "V = 11.5 m/s is in region 3 .above rated."),
    (("pitch-speed", 5.0), {}, "the pitch-speed loop acts at or above "
     r"rated wind, V >= 10.9023 m/s; V = 5 m/s is in region 2 "
     r".below rated."),
    (("pitch-speed", 10.7), {}, "V = 10.7 m/s is in region 2 .below rated."),
    (("torque-power", 8.5), {}, "V = 8.5 m/s is in region 2 .below rated."),
    (("torque-speed", 2.5), {}, r"V = 2.5 m/s is below the turbine's "
     r"cut-in 4 m/s \(operating envelope \[4, 24\] m/s\)"),
    (("pitch-speed", 30.0), {}, r"V = 30 m/s is above the turbine's "
     r"cut-out 24 m/s \(operating envelope \[4, 24\] m/s\)"),
    (("pitch-speed", -16.0), {}, "V must be positive"),
])
def test_tune_loop_errors(args, kwargs, match):
    with pytest.raises(ValueError, match=match):
        tune_loop(*args, **kwargs)


def independent_sampled_loop(r):
    """ZOH(sign(G) G H)(z) C(z) built here from the result's plant and
    lags with python-control alone: the PI as Kp + Ki Ts z/(z - 1)."""
    s, Ts = ct.tf("s"), r.lags.sample_period
    if r.lags.actuator_tau is not None:
        act = 1 / (r.lags.actuator_tau * s + 1)
    else:
        wn, zeta = r.lags.actuator_omega_n, r.lags.actuator_zeta
        act = wn ** 2 / (s ** 2 + 2 * zeta * wn * s + wn ** 2)
    sg = np.sign(np.real(r.plant.dcgain()))
    P = ct.sample_system(sg * r.plant * act, Ts, "zoh")
    z = ct.tf([1.0, 0.0], [1.0], Ts)
    kp, ki = r.sign * r.gains.Kp, r.sign * r.gains.Ki
    return P * (kp + ki * Ts * z / (z - 1))


@pytest.mark.parametrize("loop, v", [("torque-speed", 8.0),
                                     ("pitch-speed", 16.0),
                                     ("pitch-speed", 20.0)])
def test_margins_and_step_against_python_control(loop, v):
    r = tune_loop(loop, v, warn=False)
    L = independent_sampled_loop(r)
    gm, pm = ct.stability_margins(L, method="frd")[:2]
    np.testing.assert_allclose([r.gain_margin, r.phase_margin], [gm, pm],
                               rtol=1e-6)
    info = ct.step_info(ct.feedback(L, 1))
    np.testing.assert_allclose(r.overshoot, info["Overshoot"], rtol=1e-9)
    np.testing.assert_allclose(r.settling_time, info["SettlingTime"],
                               rtol=1e-9)
    # a rise within one sample reads 0 in step_info: the sample period
    expected = max(info["RiseTime"], r.lags.sample_period)
    np.testing.assert_allclose(r.rise_time, expected, rtol=1e-9)
    assert r.rise_time > 0


def test_ziegler_nichols_defaults_warn_of_their_margins():
    # the paper turbine's torque loop at 8 m/s: GM 1.47, PM 11.1 deg,
    # 96 % overshoot (all three checked against python-control above)
    with pytest.warns(windctl.design.tuning.MarginWarning,
                      match=r"torque-speed loop at V = 8 m/s \(zn-ultimate "
                            r"PI\) has gain margin 1.47 < 2 and phase "
                            r"margin 11.1 deg < 30 deg"):
        r = tune_loop("torque-speed", 8.0)
    assert r.margin_warning == ("gain margin 1.47 < 2 and phase margin "
                                "11.1 deg < 30 deg")
    np.testing.assert_allclose(r.overshoot, 96.197, atol=1e-3)
    assert r.as_dict()["margin_warning"] == r.margin_warning


def test_margin_rules_are_options():
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("error")      # no warning under these rules
        r = tune_loop("torque-speed", 8.0, min_gain_margin=1.4,
                      min_phase_margin=10.0)
    assert r.margin_warning is None
    with pytest.warns(windctl.design.tuning.MarginWarning,
                      match=r"has phase margin 28.5 deg < 30 deg"):
        r = tune_loop("pitch-speed", 16.0, min_gain_margin=1.5)
    assert r.margin_warning == "phase margin 28.5 deg < 30 deg"
    r = tune_loop("pitch-speed", 16.0, warn=False)
    assert r.margin_warning == ("gain margin 1.76 < 2 and phase margin "
                                "28.5 deg < 30 deg")
    assert tune_loop("torque-speed", 8.0, method="pole-placement",
                     warn=False).margin_warning is None


@pytest.mark.parametrize("kw, match", [
    ({"min_gain_margin": 0.0}, "min_gain_margin must be positive, got 0.0"),
    ({"min_phase_margin": -30.0},
     "min_phase_margin must be positive, got -30.0"),
    ({"warn": "no"}, "warn must be"),
])
def test_margin_rules_refused(kw, match):
    with pytest.raises(ValueError, match=match):
        tune_loop("torque-speed", 8.0, **kw)
