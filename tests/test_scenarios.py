"""Scenarios end to end, presets and their unit/sign conversions."""

import math

import numpy as np
import pytest

import windctl

from windctl.studies.scenarios import (CONTROLLERS, SCENARIOS, ScenarioOptions,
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
    # the fast engine (tests/test_engine.py runs each scenario and
    # controller on both engines, at dt = 0.05 s, and finds the same samples)
    r = run_scenario(scenario, controller, duration=90.0, dt=0.1,
                     metric_window=(30.0, 90.0), fault_time=60.0,
                     engine="fast")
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
    """Paper: β ≈ 21° until 300 s, ≈ 29° after, T_g ≈ 130 kN·m.

    On the fast engine: the same loop as on python-control to 1e-9 rad/s
    (tests/test_engine.py: this case over 10 s, the iP over 330 s)."""
    r = run_scenario("high-wind", "ip", window_reading="samples",
                     engine="fast")
    t, beta = r.signal("time"), r.signal("beta")
    np.testing.assert_allclose(np.mean(beta[(t > 100) & (t < 300)]), 21.3,
                               atol=1.0)
    np.testing.assert_allclose(np.mean(beta[t > 400]), 29.3, atol=1.0)
    np.testing.assert_allclose(np.mean(r.signal("Tg")[t > 60]), 130.4e3,
                               rtol=0.01)


def test_fault_bias_saturates_torque_after_fault():
    """The bias needs ≈ 180 kN·m > 162 kN·m: saturation after 300 s.

    On the fast engine, as the test above."""
    r = run_scenario("fault-bias", "ip", window_reading="samples",
                     engine="fast")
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


# ---- bad options, each refused at the boundary ---------------------------

@pytest.mark.parametrize("kwargs, error, match", [
    (dict(dt="0.1"), TypeError, r"dt must be a real number, got '0.1'"),
    (dict(duration=True), TypeError, "duration must be a real number"),
    (dict(reference_derivative="no"), TypeError,
     "reference_derivative must be True or False, got 'no'"),
    (dict(reference_filter=0), ValueError,
     "reference_filter must be positive, got 0.0"),
    (dict(reference_filter="2"), TypeError, "reference_filter must be a real"),
    (dict(initial_pitch=np.nan), ValueError, "initial_pitch must be finite"),
    (dict(initial_pitch=90), ValueError,
     r"initial_pitch = 90 deg must lie within the turbine's pitch limits "
     r"\[0, 45\] deg"),
    (dict(initial_pitch=-5), ValueError, "initial_pitch = -5 deg must lie"),
    (dict(initial_pitch="30"), TypeError, "initial_pitch must be a real"),
    (dict(turbine="x"), TypeError,
     r"turbine must be a TurbineParams, got 'x' \(str\)"),
    (dict(omega_rated="4.6"), TypeError, "omega_rated must be a real number"),
    (dict(substeps=0), ValueError, "substeps must be >= 1, got 0"),
    (dict(substeps=1.5), TypeError, "substeps must be an integer, got 1.5"),
    (dict(substeps=10 ** 9), ValueError, "substeps must be <= 1000"),
    (dict(zn_lags=3), TypeError, "zn_lags must be a string, got 3"),
    (dict(zn_lags="bogus=1"), ValueError, "unknown lag key 'bogus'"),
    (dict(metric_window=5), TypeError,
     r"metric_window must be a pair \(start, end\) in s, got 5"),
    (dict(metric_window=(1, 2, 3)), TypeError, "metric_window must be a pair"),
    (dict(metric_window=(np.nan, 5)), ValueError,
     "metric_window start must be finite"),
    (dict(fault_time="x"), TypeError, "fault_time must be a real number"),
    (dict(fault_time=np.inf), ValueError, "fault_time must be finite"),
    (dict(dt=1e-9, duration=1.0), ValueError,
     "is 1000000000 samples; at most MAX_SAMPLES = 1000000"),
    (dict(duration=1e308, dt=1e-300), ValueError, "is inf samples"),
    (dict(dt=100.0), ValueError,
     "duration = 600 s must be at least 10 samples of dt = 100 s"),
])
def test_bad_options(kwargs, error, match):
    with pytest.raises(error, match=match):
        ScenarioOptions(**kwargs)


def test_initial_pitch_follows_the_turbine_limits():
    t = windctl.TurbineParams(pitch_max=20.0)
    with pytest.raises(ValueError, match=r"limits \[0, 20\] deg"):
        ScenarioOptions(turbine=t)            # the default 30 deg is outside
    assert ScenarioOptions(turbine=t, initial_pitch=20).initial_pitch == 20.0


def test_options_normalise_values():
    o = ScenarioOptions(metric_window=[10, np.int64(20)], turbine=None,
                        reference_derivative=np.bool_(False),
                        substeps=np.int8(2))
    assert o.metric_window == (10.0, 20.0) and o.window == (10.0, 20.0)
    assert o.turbine == windctl.TurbineParams()          # None: the paper's
    assert o.reference_derivative is False and type(o.substeps) is int


@pytest.mark.parametrize("kwargs, error, match", [
    (dict(turbine="x"), TypeError, "turbine must be a TurbineParams"),
    (dict(options="x"), TypeError,
     r"options must be a ScenarioOptions, got 'x' \(str\)"),
    (dict(controllers="x"), TypeError,
     "controllers must be a dict by loop name, got 'x'"),
    (dict(controllers={"torq": None}), ValueError,
     "unknown loop 'torq' in controllers for 'low-wind'; allowed: 'torque'"),
])
def test_run_scenario_argument_types(kwargs, error, match):
    with pytest.raises(error, match=match):
        run_scenario("low-wind", "ip", **kwargs)


def test_run_scenario_high_wind_loop_names():
    with pytest.raises(ValueError, match="allowed: 'pitch', 'torque'"):
        run_scenario("high-wind", "pi", controllers={"yaw": None})


@pytest.mark.parametrize("func", [paper_ip_params, paper_pi_params,
                                  windctl.studies.scenarios.zn_pi_params])
def test_presets_check_options(func):
    with pytest.raises(TypeError, match="options must be a ScenarioOptions, "
                                        "got 'x'"):
        func("low-wind", "x")


@pytest.mark.parametrize("key, factory, match", [
    ("lqr", 5, "factory must be callable"),
    ("", paper_pi_params, "key must be a non-empty string"),
    (3, paper_pi_params, "key must be a non-empty string"),
])
def test_register_controller_checks(key, factory, match):
    with pytest.raises(TypeError, match=match):
        windctl.studies.scenarios.register_controller(key, factory)
    assert key not in CONTROLLERS


def test_a_preset_without_a_loop_is_named(monkeypatch):
    """A user's preset that gives only the low-wind torque controller: a
    high-wind run names the missing loop; unregistering removes it."""
    reg = windctl.studies.scenarios
    reg.register_controller("torque-only", lambda scenario, options:
                            reg.paper_pi_params("low-wind", options))
    try:
        with pytest.raises(ValueError, match="controller 'torque-only' gives "
                                             "no 'pitch' controller for "
                                             "'high-wind'"):
            reg.run_scenario("high-wind", "torque-only", duration=1.0)
    finally:
        reg.unregister_controller("torque-only")
    assert "torque-only" not in reg.CONTROLLERS
    with pytest.raises(ValueError, match="one of windctl's own presets"):
        reg.unregister_controller("ip")


# --- actuator readings ------------------------------------------------

def test_actuator_reading_defaults_and_choice():
    from windctl import config
    from windctl.studies.scenarios import actuator_reading, ScenarioOptions
    assert [actuator_reading(s) for s in ("low-wind", "fault-bias",
                                          "turbulent", "eog")] == [
        "paper", "paper", "realisable", "realisable"]
    config.set_defaults(**{"paper.actuators": "realisable"})
    try:
        assert actuator_reading("high-wind") == "realisable"
    finally:
        config.reset_defaults()
    with pytest.raises(ValueError, match=r"unknown actuators 'ideal'; "
                       r"allowed: 'paper', 'realisable'"):
        ScenarioOptions(actuators="ideal")
    with pytest.raises(ValueError, match="paper.actuators must be one of"):
        config.set_defaults(**{"paper.actuators": "fast"})


@pytest.mark.parametrize("controller", ["ip", "pi", "pi-zn"])
def test_realisable_reading_keeps_the_commands_within_the_rates(controller):
    """Every sample's |Δβ| and |ΔT_g,cmd| within rate × dt; the paper's
    reading of the same run exceeds a limit (pi-zn: the pitch; ip, pi: the
    low-wind torque)."""
    from windctl.studies.scenarios import run_scenario
    p = windctl.TurbineParams()
    for scen in ("low-wind", "high-wind"):
        r = run_scenario(scen, controller, engine="fast", duration=120.0,
                         actuators="realisable")
        dt = r.options.dt
        assert np.abs(np.diff(r.signal("beta"))).max() <= \
            p.pitch_rate_max * dt * (1 + 1e-12)
        assert np.abs(np.diff(r.signal("Tg_cmd"))).max() <= \
            p.torque_rate_max * dt * (1 + 1e-12)
        assert r.metrics["pitch_rate_demand_max"] <= p.pitch_rate_max * (
            1 + 1e-9)
    literal = run_scenario("high-wind" if controller == "pi-zn"
                           else "low-wind", controller, engine="fast")
    assert literal.metrics["actuators_realisable"] == 0.0
    assert (literal.metrics["pitch_rate_demand_max"] > 10.0
            if controller == "pi-zn" else
            literal.metrics["torque_rate_demand_max_knm"] > 120.0)
