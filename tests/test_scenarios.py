"""Scenarios end to end, presets and their unit/sign conversions."""

import math

import numpy as np
import pytest

import windctl

from windctl.scenarios import (CONTROLLERS, SCENARIOS, ScenarioOptions,
                               paper_ip_params, paper_pi_params,
                               run_scenario)


def test_ip_presets_convert_units_and_signs():
    lw = paper_ip_params("low-wind")["torque"]
    assert (lw.K_P, lw.alpha, lw.window) == (0.45, -5e-4 / 1e3, 20.0)
    hw = paper_ip_params("high-wind")
    assert (hw["pitch"].K_P, hw["pitch"].alpha) == (4.0, -1.0)
    assert (hw["torque"].K_P, hw["torque"].alpha) == (3.0, 1000.0)
    assert (hw["pitch"].u_min, hw["pitch"].u_max) == (0.0, 45.0)
    s = paper_ip_params("low-wind", ScenarioOptions(window_reading="samples",
                                                    dt=0.05))["torque"]
    np.testing.assert_allclose(s.window, 1.0)


def test_pi_presets():
    assert (paper_pi_params("low-wind")["torque"].Kp,
            paper_pi_params("low-wind")["torque"].Ki) == (5e5, 1e4)
    nm = paper_pi_params("low-wind", ScenarioOptions(pi_torque_unit="N*m"))
    assert nm["torque"].Kp == 500.0
    hw = paper_pi_params("fault-bias")
    assert (hw["pitch"].Kp, hw["torque"].Ki) == (-0.006, -0.00026)


@pytest.mark.parametrize("scenario", SCENARIOS)
@pytest.mark.parametrize("controller", ["ip", "pi", "pi-zn"])
def test_every_scenario_runs_with_finite_metrics(scenario, controller):
    r = run_scenario(scenario, controller, duration=90.0, dt=0.1,
                     metric_window=(30.0, 90.0), fault_time=60.0)
    flat = {k: v for k, v in r.metrics.items()
            if k not in ("before", "after", "window")}
    assert all(math.isfinite(v) for v in flat.values())
    assert r.metrics["omega_mae"] < 1.0
    ts = r.timeseries()
    assert list(ts) == ["time", "v", "omega", "omega_ref", "Pe", "Pt", "Tg",
                        "beta", "Tg_cmd"]
    assert ts["time"][-1] == pytest.approx(90.0)
    if scenario.startswith("fault"):
        assert set(r.metrics["before"]) == set(r.metrics["after"])


def test_low_wind_starts_at_operating_point_and_tracks():
    r = run_scenario("low-wind", "pi", duration=60.0)
    np.testing.assert_allclose(r.signal("omega")[0],
                               r.omega_ref[0], rtol=1e-12)
    # Cp <= Cp_max at β = 0, so P_t never beats the ideal capture
    # ½ρπR² Cp_max V³; a good tracker gets most of it
    v = r.signal("v")
    cp_max = windctl.optimal_tip_speed_ratio()[1]     # tested elsewhere
    ideal = 0.5 * 1.29 * np.pi * 21.65 ** 2 * cp_max * v ** 3 / 1e3
    assert np.all(r.signal("Pt") / 1e3 <= ideal * (1 + 1e-12))
    assert r.metrics["pt_mean_kw"] > 0.9 * np.mean(ideal)


def test_high_wind_settles_near_paper_pitch():
    """Paper: β ≈ 21° until 300 s, ≈ 29° after, T_g ≈ 130 kN·m."""
    r = run_scenario("high-wind", "ip", window_reading="samples")
    t, beta = r.signal("time"), r.signal("beta")
    np.testing.assert_allclose(np.mean(beta[(t > 100) & (t < 300)]), 21.3,
                               atol=1.0)
    np.testing.assert_allclose(np.mean(beta[t > 400]), 29.3, atol=1.0)
    np.testing.assert_allclose(np.mean(r.signal("Tg")[t > 60]), 130.4e3,
                               rtol=0.01)


def test_fault_bias_saturates_torque_after_fault():
    """The bias needs ≈ 180 kN·m > 162 kN·m: saturation after 300 s."""
    r = run_scenario("fault-bias", "ip", window_reading="samples")
    assert r.metrics["before"]["tg_saturation"] == 0.0
    assert r.metrics["after"]["tg_saturation"] > 0.5


def test_csv_output(tmp_path):
    r = run_scenario("high-wind", "pi", duration=5.0)
    path = tmp_path / "run.csv"
    r.to_csv(path)
    header = path.read_text().splitlines()[0]
    assert header.startswith("time (s),v (m/s),omega (rad/s)")
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    np.testing.assert_allclose(data[:, 4], r.signal("Pe"), rtol=1e-9)


@pytest.mark.parametrize("args, kwargs, match", [
    (("storm", "ip"), {}, "unknown scenario 'storm'; allowed: 'low-wind'"),
    (("low-wind", "lqr"), {}, "unknown controller 'lqr'; allowed: 'ip'"),
    (("low-wind", "ip"), {"dt": 0.0}, "dt must be positive"),
    (("low-wind", "ip"), {"dt": -1.0}, "dt must be positive"),
    (("low-wind", "ip"), {"window_reading": "minutes"},
     "allowed: 'seconds', 'samples'"),
    (("low-wind", "ip"), {"sample_time": 0.1}, "unknown option"),
    (("fault-bias", "ip"), {"duration": 200.0}, "fault_time = 300 s"),
    (("low-wind", "ip"), {"metric_window": (60, 700)}, "must lie in"),
])
def test_bad_input(args, kwargs, match):
    with pytest.raises(ValueError, match=match):
        run_scenario(*args, **kwargs)


def test_controllers_listed():
    assert {"ip", "pi"} <= set(CONTROLLERS)


def test_omega_rated_option_moves_the_high_wind_reference():
    r = run_scenario("high-wind", "pi", duration=30.0, omega_rated=4.29)
    np.testing.assert_allclose(r.omega_ref, 4.29)
    np.testing.assert_allclose(r.signal("Tg_cmd")[0], 600e3 / 4.29)
    assert r.options.turbine.omega_rated == 4.29
