"""Metrics against hand computations."""

import numpy as np
import pytest

from numpy.testing import assert_allclose

from windctl.analysis.metrics import (error_stats, run_metrics, saturation_fraction,
                             travel, overspeed_metrics)


def test_error_stats_by_hand():
    mae, std, rms = error_stats([1.0, -1.0, 3.0])
    np.testing.assert_allclose(mae, 5 / 3)
    np.testing.assert_allclose(std, np.sqrt(((1 - 1) ** 2 + (-1 - 1) ** 2
                                             + (3 - 1) ** 2) / 3))
    np.testing.assert_allclose(rms, np.sqrt(11 / 3))


def test_sinusoid_mae_and_std():
    """e = A sin: MAE = 2A/π, std = A/√2 (std/MAE = 1.11)."""
    t = np.linspace(0, 100, 100001)
    mae, std, _ = error_stats(2.0 * np.sin(2 * np.pi * t))
    np.testing.assert_allclose([mae, std], [4 / np.pi, 2 / np.sqrt(2)],
                               rtol=1e-4)


def test_saturation_and_travel():
    u = np.array([0.0, 5.0, 10.0, 10.0, 3.0])
    assert saturation_fraction(u, 0.0, 10.0) == 3 / 5
    assert travel(u) == 5 + 5 + 0 + 7


def test_run_metrics_window_and_units():
    t = np.arange(0, 601.0)
    sig = dict(omega=np.where(t >= 60, 4.7, 0.0), Pt=np.full_like(t, 610e3),
               Pe=np.where(t % 2 == 0, 620e3, 580e3),
               Tg_cmd=np.full_like(t, 162e3), beta=np.full_like(t, 20.0))
    m = run_metrics(t, sig, np.full_like(t, 4.6), power_ref=600e3)
    np.testing.assert_allclose([m["omega_mae"], m["omega_std"]], [0.1, 0.0],
                               atol=1e-12)
    np.testing.assert_allclose([m["pt_mean_kw"], m["pe_mae_kw"]],
                               [610.0, 20.0])
    assert m["tg_saturation"] == 1.0 and m["beta_saturation"] == 0.0


@pytest.mark.parametrize("window, match", [((600, 60), "t_start < t_end"),
                                           ((700, 800), "no samples")])
def test_run_metrics_errors(window, match):
    t = np.arange(0, 601.0)
    sig = {k: np.zeros_like(t) for k in ("omega", "Pt", "Pe", "Tg_cmd",
                                         "beta")}
    with pytest.raises(ValueError, match=match):
        run_metrics(t, sig, t, window=window)


def test_error_stats_rejects_nan():
    with pytest.raises(ValueError, match="finite"):
        error_stats([1.0, np.nan])


def test_ranges_rates_and_means_by_hand():
    t = np.arange(0.0, 11.0)
    cmd = np.linspace(130e3, 150e3, 11)
    sig = dict(omega=4.6 + 0.1 * (t % 2), Pt=np.full_like(t, 600e3),
               Pe=600e3 + 1e3 * t, Tg_cmd=cmd, Tg=cmd - 50e3,
               beta=np.full_like(t, 20.0))
    m = run_metrics(t, sig, np.full_like(t, 4.6), power_ref=600e3,
                    window=(0.0, 10.0))
    np.testing.assert_allclose([m["tg_cmd_min_knm"], m["tg_cmd_max_knm"],
                                m["tg_cmd_mean_knm"]], [130, 150, 140])
    np.testing.assert_allclose([m["tg_min_knm"], m["tg_max_knm"]],
                               [80, 100])
    np.testing.assert_allclose(m["omega_mean"], 4.6 + 0.1 * 5 / 11)
    np.testing.assert_allclose(m["omega_rate_rms"], 0.1)   # ±0.1 per s
    np.testing.assert_allclose(m["pe_rate_rms_kw"], 1.0)   # 1 kW/s
    np.testing.assert_allclose(m["beta_mean_deg"], 20.0)


def test_without_applied_torque_no_applied_range():
    t = np.arange(0.0, 11.0)
    sig = {k: np.ones_like(t) for k in ("omega", "Pt", "Pe", "Tg_cmd",
                                        "beta")}
    m = run_metrics(t, sig, t * 0 + 1, window=(0, 10))
    assert "tg_min_knm" not in m and m["tg_cmd_max_knm"] == 1e-3


def test_rate_rms_needs_two_samples():
    from windctl.analysis.metrics import rate_rms
    with pytest.raises(ValueError, match="at least 2 samples"):
        rate_rms([0.0], [1.0])


# --- actuator demands ---------------------------------------------------

def test_actuator_metrics_sinusoid_closed_form():
    """β = A sin(w t): the largest rate is A w (sampled finely), and the
    fraction of time with |A w cos(w t)| >= L is (2/π) arccos(L / (A w))."""
    from windctl.analysis.metrics import actuator_metrics
    dt, a, w, lim = 1e-3, 5.0, 4.0, 10.0           # A w = 20 deg/s
    t = np.arange(0.0, 100.0 * np.pi / w + dt / 2, dt)
    m = actuator_metrics(t, a * np.sin(w * t), np.zeros_like(t), lim, 1e5,
                         window=(0.0, t[-1]))
    np.testing.assert_allclose(m["pitch_rate_demand_max"], a * w, rtol=1e-6)
    np.testing.assert_allclose(m["pitch_rate_limited"],
                               2 / np.pi * np.arccos(lim / (a * w)),
                               atol=2e-4)
    assert m["torque_rate_demand_max_knm"] == 0.0 == m["torque_rate_limited"]
    assert m["actuators_realisable"] == 0.0        # 20 > 10 deg/s


def test_actuator_metrics_rate_limited_ramp_and_threshold():
    """A torque ramp at exactly its limit for 30 % of the window: within
    the limit, at the limit 30 % of the time; realisable only when the
    threshold allows 30 %."""
    from windctl.analysis.metrics import actuator_metrics, RATE_LIMITED_MAX
    t = np.arange(0.0, 10.05, 0.1)                 # 101 samples
    tg = np.where(t < 3.0 - 1e-9, 120e3 * t, 360e3)
    m = actuator_metrics(t, np.zeros_like(t), tg, 10.0, 120e3,
                         window=(0.0, 10.0))
    np.testing.assert_allclose(m["torque_rate_demand_max_knm"], 120.0)
    # 30 rates of 100 (the first sample's from the sample itself: none)
    np.testing.assert_allclose(m["torque_rate_limited"], 30 / 100)
    assert RATE_LIMITED_MAX == 0.10 and m["actuators_realisable"] == 0.0
    m = actuator_metrics(t, np.zeros_like(t), tg, 10.0, 120e3,
                         window=(0.0, 10.0), rate_limited_max=0.3)
    assert m["actuators_realisable"] == 1.0
    m = actuator_metrics(t, np.zeros_like(t), tg, 10.0, np.inf,
                         window=(0.0, 10.0))
    assert m["torque_rate_limited"] == 0.0 and m["actuators_realisable"] == 1.0


def test_actuator_metrics_window_takes_the_rate_into_its_first_sample():
    from windctl.analysis.metrics import actuator_metrics
    t = np.arange(0.0, 11.0)
    beta = np.where(t < 5, 0.0, 3.0)               # a 3 deg step at t = 5
    m = actuator_metrics(t, beta, 0 * t, 10.0, 1.0, window=(5.0, 10.0))
    assert m["pitch_rate_demand_max"] == 3.0
    m = actuator_metrics(t, beta, 0 * t, 10.0, 1.0, window=(6.0, 10.0))
    assert m["pitch_rate_demand_max"] == 0.0


@pytest.mark.parametrize("kw, match", [
    (dict(pitch_rate_max=0.0), r"pitch_rate_max must be > 0 \(inf: no "
     r"limit\), got 0.0"),
    (dict(torque_rate_max=float("nan")), "torque_rate_max must not be NaN"),
    (dict(pitch_rate_max="10"), r"pitch_rate_max must be a real number, "
     r"got '10' \(str\)"),
    (dict(rate_limited_max=1.5), r"rate_limited_max must be in \[0, 1\], "
     "got 1.5"),
    (dict(window=(9.5, 10.0)), "at least 2 samples|no samples"),
])
def test_actuator_metrics_refuses_bad_input(kw, match):
    from windctl.analysis.metrics import actuator_metrics
    t = np.arange(0.0, 10.0)
    args = dict(pitch_rate_max=10.0, torque_rate_max=1e5,
                window=(0.0, 9.0))
    args.update(kw)
    with pytest.raises(ValueError, match=match):
        actuator_metrics(t, 0 * t, 0 * t, **args)
def test_overspeed_metrics_against_a_loop_by_hand():
    # a sinusoid crossing the limit three times, counted by a plain loop
    t = np.linspace(0.0, 30.0, 3001)
    w = 1.0 + 0.3 * np.sin(2 * np.pi * t / 10.0)
    lim = 1.2
    events, held = 0, 0.0
    for k in range(len(t)):
        if w[k] > lim and (k == 0 or w[k - 1] <= lim):
            events += 1
        if w[k] > lim and k + 1 < len(t):
            held += t[k + 1] - t[k]
    m = overspeed_metrics(t, w, lim, 1.0)
    assert m["overspeed_events"] == events == 3
    assert_allclose(m["overspeed_time_s"], held, rtol=1e-12)
    # the closed form: sin > 2/3 for a fraction 1/2 - asin(2/3)/pi
    frac = 0.5 - np.arcsin(2.0 / 3.0) / np.pi
    # to one sample per crossing
    assert_allclose(m["overspeed_time_s"], 30.0 * frac, atol=3 * (t[1] - t[0]))
    assert_allclose(m["omega_max_ratio"], 1.3, rtol=1e-6)


def test_overspeed_metrics_start_above_and_never():
    t = np.arange(4.0)
    m = overspeed_metrics(t, [2.0, 2.0, 1.0, 1.0], 1.5, 1.0)
    assert (m["overspeed_events"], m["overspeed_time_s"]) == (1.0, 2.0)
    m = overspeed_metrics(t, [1.0, 1.5, 1.0, 1.5], 1.5, 1.0)   # at, not above
    assert (m["overspeed_events"], m["overspeed_time_s"]) == (0.0, 0.0)


@pytest.mark.parametrize("args, match", [
    (([0.0, 1.0], [1.0, np.nan], 1.2, 1.0), "omega"),
    (([0.0, 1.0], [1.0], 1.2, 1.0), "omega has shape"),
    (([0.0, 1.0], [1.0, 1.0], -1.2, 1.0), "omega_limit must be positive"),
    (([0.0, 1.0], [1.0, 1.0], 1.2, 0.0), "omega_rated must be positive"),
])
def test_overspeed_metrics_errors(args, match):
    with pytest.raises(ValueError, match=match):
        overspeed_metrics(*args)
