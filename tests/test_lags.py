"""Loop elements: Padé and ZOH delays, lags, LoopLags and its parser."""

import dataclasses
import math

import control as ct
import numpy as np
import pytest
from scipy.linalg import expm

from windctl.design.lags import (ANALYSES, LAG_KEYS, LoopLags, default_lags,
                          first_order_lag, pade_delay, parse_lags,
                          second_order_lag,
                          sensor_filter, zoh_delay)

W = np.array([0.01, 0.3, 1.0, 5.0, 20.0])


def pade2_by_hand(L, s):
    return (1 - L * s / 2 + (L * s) ** 2 / 12) / \
        (1 + L * s / 2 + (L * s) ** 2 / 12)


def test_pade_delay_second_order_by_hand():
    H = pade_delay(0.1)
    np.testing.assert_allclose(H(1j * W), pade2_by_hand(0.1, 1j * W),
                               rtol=1e-12)
    np.testing.assert_allclose(abs(H(1j * W)), 1.0, rtol=1e-12)  # all-pass
    np.testing.assert_allclose(H.dcgain(), 1.0)


@pytest.mark.parametrize("order, tol", [(2, 2e-3), (6, 1e-12)])
def test_pade_delay_phase_is_that_of_the_delay(order, tol):
    L, w = 0.2, np.array([0.5, 2.0, 5.0])            # ωL up to 1
    phase = np.unwrap(np.angle(pade_delay(L, order)(1j * w)))
    np.testing.assert_allclose(phase, -w * L, atol=tol)


def test_zoh_delay_has_the_phase_of_a_zero_order_hold():
    """The exact ZOH (1 − e^(−jωTs))/(jωTs) has phase −ωTs/2."""
    Ts = 0.05
    w = np.array([0.5, 2.0, 8.0])                    # well below π/Ts
    zoh = (1 - np.exp(-1j * w * Ts)) / (1j * w * Ts)
    np.testing.assert_allclose(np.angle(zoh), -w * Ts / 2, rtol=1e-12)
    np.testing.assert_allclose(np.angle(zoh_delay(Ts)(1j * w)),
                               np.angle(zoh), atol=1e-6)
    np.testing.assert_allclose(zoh_delay(Ts)(1j * W),
                               pade_delay(Ts / 2)(1j * W))


def test_first_order_lag_and_sensor_filter():
    H = first_order_lag(0.5)
    np.testing.assert_allclose(H.poles(), [-2.0])
    np.testing.assert_allclose(abs(H(2j)), 1 / np.sqrt(2), rtol=1e-12)
    np.testing.assert_allclose(np.degrees(np.angle(H(2j))), -45.0)
    np.testing.assert_allclose(sensor_filter(0.5)(1j * W), H(1j * W))


def test_second_order_lag_by_hand():
    wn, z = 11.11, 0.6
    H = second_order_lag(wn, z)
    np.testing.assert_allclose(
        sorted(H.poles(), key=np.imag),
        [-z * wn - 1j * wn * np.sqrt(1 - z ** 2),
         -z * wn + 1j * wn * np.sqrt(1 - z ** 2)], rtol=1e-12)
    np.testing.assert_allclose(abs(H(1j * wn)), 1 / (2 * z), rtol=1e-12)
    np.testing.assert_allclose(np.degrees(np.angle(H(1j * wn))), -90.0)
    np.testing.assert_allclose(H.dcgain(), 1.0)


@pytest.mark.parametrize("func, args, match", [
    (pade_delay, (0.0,), "L must be positive"),
    (pade_delay, (0.1, 0), "order must be an integer from 1 to 10"),
    (pade_delay, (0.1, 2.5), "order must be an integer"),
    (zoh_delay, (-0.05,), "Ts must be positive"),
    (first_order_lag, (0.0,), "tau must be positive"),
    (second_order_lag, (0.0, 0.7), "omega_n must be positive"),
    (second_order_lag, (1.0, 0.0), "zeta must be positive"),
    (sensor_filter, (float("nan"),), "tau must be finite"),
])
def test_element_errors(func, args, match):
    with pytest.raises(ValueError, match=match):
        func(*args)


def test_no_lags_is_one():
    lags = LoopLags()
    assert lags.is_empty and lags.describe() == "none (bare plant)"
    np.testing.assert_allclose(lags.transfer_function()(1j * W), 1.0)


def test_loop_lags_is_the_product_of_its_elements():
    lags = LoopLags(sample_period=0.05, actuator_tau=0.2, sensor_tau=0.05,
                    delay=0.1)
    s = 1j * W
    by_hand = (pade2_by_hand(0.025, s) / (0.2 * s + 1) / (0.05 * s + 1)
               * pade2_by_hand(0.1, s))
    np.testing.assert_allclose(lags.transfer_function()(s), by_hand,
                               rtol=1e-10)
    second = LoopLags(actuator_omega_n=2 * np.pi, actuator_zeta=0.7)
    wn = 2 * np.pi
    np.testing.assert_allclose(second.transfer_function()(s),
                               wn ** 2 / (s ** 2 + 1.4 * wn * s + wn ** 2),
                               rtol=1e-12)
    assert not lags.is_empty


def test_loop_lags_errors_and_frozen():
    with pytest.raises(ValueError, match="actuator_tau must be positive"):
        LoopLags(actuator_tau=-0.1)
    with pytest.raises(ValueError, match="sample_period must be positive"):
        LoopLags(sample_period=0.0)
    with pytest.raises(ValueError, match="not both"):
        LoopLags(actuator_tau=0.1, actuator_omega_n=5.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        LoopLags().delay = 1.0


def test_default_lags_are_the_documented_ones():
    for loop in ("torque-speed", "torque-power"):
        assert default_lags(loop) == LoopLags(sample_period=0.05,
                                              actuator_tau=0.02)
    assert default_lags("pitch-speed") == LoopLags(
        sample_period=0.05, actuator_omega_n=11.11, actuator_zeta=0.6)
    with pytest.raises(ValueError, match="allowed: 'torque-speed'"):
        default_lags("yaw")


def test_parse_lags():
    assert parse_lags("none") == LoopLags()
    assert parse_lags(" Default ", "pitch-speed") == default_lags(
        "pitch-speed")
    assert parse_lags("zoh=0.05,actuator=0.2,sensor=0.05,delay=0.1") == \
        LoopLags(sample_period=0.05, actuator_tau=0.2, sensor_tau=0.05,
                 delay=0.1)
    assert parse_lags("actuator-wn=6.28, actuator-zeta=0.7, pade-order=4") \
        == LoopLags(actuator_omega_n=6.28, actuator_zeta=0.7, pade_order=4)
    assert set(LAG_KEYS) == {"zoh", "actuator", "actuator-wn",
                             "actuator-zeta", "sensor", "delay",
                             "pade-order"}


@pytest.mark.parametrize("text, match", [
    ("zoh=0.05,foo=1", "unknown lag key 'foo'; allowed: zoh, actuator, "
     "actuator-wn, actuator-zeta, sensor, delay, pade-order"),
    ("zoh=0", "lag zoh must be positive"),
    ("delay=-0.1", "lag delay must be positive"),
    ("sensor=fast", "lag sensor='fast' is not a number"),
    ("zoh", "lag 'zoh' needs a value"),
    ("", "no lags in ''"),
    ("pade-order=2.5", "pade-order must be an integer"),
    ("pade-order=12", "order must be an integer from 1 to 10"),
    ("default", "depend on the loop"),
    ("actuator=0.1,actuator-wn=3", "not both"),
])
def test_parse_lags_errors(text, match):
    with pytest.raises(ValueError, match=match):
        parse_lags(text)


# --- the sampled and continuous open loops ---------------------------------

def zoh_tf_by_hand(A, B, C, T, z):
    """C (zI − Ad)⁻¹ Bd with [Ad Bd] from expm([[A, B], [0, 0]] T)."""
    A, B, C = (np.atleast_2d(np.asarray(x, float)) for x in (A, B, C))
    n = A.shape[0]
    M = expm(np.block([[A, B], [np.zeros((1, n + 1))]]) * T)
    Ad, Bd = M[:n, :n], M[:n, n:]
    return np.array([(C @ np.linalg.solve(zk * np.eye(n) - Ad, Bd))[0, 0]
                     for zk in z])


Z = np.exp(1j * np.array([0.01, 0.5, 1.5, 3.0]))


@pytest.mark.parametrize("a, b, T", [(1.0, 2.0, 0.1), (0.063, 2.6e-6, 0.05)])
def test_sampled_first_order_plant_by_hand(a, b, T):
    """ZOH of b/(s + a): (b/a)(1 − p)/(z − p), p = e^(−aT)."""
    G = ct.tf([b], [1.0, a])
    L = LoopLags(sample_period=T).open_loop(G)
    p = math.exp(-a * T)
    assert L.dt == T
    np.testing.assert_allclose(L(Z), b / a * (1 - p) / (Z - p), rtol=1e-9)


def test_sampled_loop_discretises_plant_and_lags_together():
    """Plant 1/(s + 0.5) behind a second-order actuator and before a
    sensor filter: the three continuous states held together, then two
    whole-sample delays."""
    T, wn, zeta, tau_s = 0.05, 11.11, 0.6, 0.1
    lags = LoopLags(sample_period=T, actuator_omega_n=wn,
                    actuator_zeta=zeta, sensor_tau=tau_s, delay=2 * T)
    assert lags.delay_samples == 2
    L = lags.open_loop(ct.tf([1.0], [1.0, 0.5]))
    # x = (a, ȧ, y, m): ä = wn²(u − a) − 2ζwn ȧ, ẏ = −0.5 y + a,
    # τ ṁ = y − m
    A = [[0, 1, 0, 0], [-wn ** 2, -2 * zeta * wn, 0, 0], [1, 0, -0.5, 0],
         [0, 0, 1 / tau_s, -1 / tau_s]]
    H = zoh_tf_by_hand(A, [[0], [wn ** 2], [0], [0]], [[0, 0, 0, 1]], T, Z)
    np.testing.assert_allclose(L(Z), H * Z ** -2, rtol=1e-8)


def test_continuous_open_loop_is_the_pade_product():
    lags = default_lags("torque-speed")
    G = ct.tf([2.0], [1.0, 1.0])
    L = lags.open_loop(G, "continuous")
    assert L.dt == 0
    np.testing.assert_allclose(L(1j * W), G(1j * W)
                               * lags.transfer_function()(1j * W))


def test_analysis_choice():
    assert ANALYSES == ("sampled", "continuous")
    assert default_lags("pitch-speed").analysis == "sampled"
    assert LoopLags(actuator_tau=0.1).analysis == "continuous"
    assert LoopLags().check_analysis() == "continuous"
    assert LoopLags(sample_period=0.1).check_analysis("continuous") == \
        "continuous"
    assert parse_lags("zoh=0.05,delay=0.1").describe() == \
        "zoh Ts=0.05 s, delay 0.1 s (2 samples)"


@pytest.mark.parametrize("lags, analysis, match", [
    (LoopLags(actuator_tau=0.1), "sampled",
     "the sampled analysis needs a sample period"),
    (LoopLags(sample_period=0.1), "exact",
     "unknown analysis 'exact'; allowed: 'sampled', 'continuous'"),
    (LoopLags(sample_period=0.05, delay=0.03), None,
     r"delay must be a whole number of sample periods: delay = 0.03 s, "
     r"sample period = 0.05 s \(use analysis='continuous'"),
    (LoopLags(sample_period=0.05, delay=0.01), None,
     "whole number of sample periods"),
])
def test_open_loop_errors(lags, analysis, match):
    with pytest.raises(ValueError, match=match):
        lags.open_loop(ct.tf([1.0], [1.0, 1.0]), analysis)
