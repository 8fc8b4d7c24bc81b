"""Metrics against hand computations."""

import numpy as np
import pytest

from windctl.analysis.metrics import (error_stats, run_metrics, saturation_fraction,
                             travel)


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
