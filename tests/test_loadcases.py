"""The IEC load-case scenarios (turbulent, EOG) and the cost metrics of
every run."""

import math
import sys
import warnings

import numpy as np
import pytest
from scipy.integrate import trapezoid

from windctl.analysis import loads
from windctl.studies.scenarios import (run_scenario, ScenarioOptions, eog_wind_speeds,
                               load_case_loop, load_case_wind, controller_params,
                               RATED_BAND, MIN_WIND)
from windctl.model.steady import operating_point, rated_wind_speed
from windctl.model.turbine import TurbineParams
from windctl.wind import TurbulenceParams, turbulent_wind

SHORT = dict(duration=40.0)
V_RATED = rated_wind_speed()


def _parity(a, b):
    np.testing.assert_array_equal(a.signal("time"), b.signal("time"))
    np.testing.assert_array_equal(a.signal("v"), b.signal("v"))
    np.testing.assert_allclose(b.signal("omega"), a.signal("omega"), rtol=0,
                               atol=1e-9)
    for s in ("Pe", "Tg", "Tg_cmd", "beta"):
        np.testing.assert_allclose(b.signal(s), a.signal(s), rtol=1e-6,
                                   atol=0, err_msg=s)


@pytest.mark.parametrize("scenario, wind, controller", [
    ("turbulent", 7.0, "ip"), ("turbulent", 16.0, "ip"),
    ("turbulent", 20.0, "pi"), ("eog", 12.9, "ip"), ("eog", 24.0, "pi"),
    ("eog", 8.9, "pi-zn")])
def test_both_engines_agree(scenario, wind, controller):
    kw = dict(SHORT, wind_mean=wind, seed=3)
    a = run_scenario(scenario, controller, **kw)
    b = run_scenario(scenario, controller, engine="fast", **kw)
    _parity(a, b)
    for key in ("omega_mae", "tg_del_knm", "beta_travel_rate_deg_s",
                "energy_kwh"):
        np.testing.assert_allclose(b.metrics[key], a.metrics[key],
                                   rtol=1e-6, atol=1e-12)


@pytest.mark.parametrize("rotor_filter", [True, False])
def test_turbulent_wind_in_the_run_is_turbulent_wind_of_the_seed(
        rotor_filter):
    r = run_scenario("turbulent", "pi", engine="fast", wind_mean=9.0,
                     seed=5, turbulence_class="A", rotor_filter=rotor_filter,
                     duration=30.0, dt=0.05)
    t, v = turbulent_wind(TurbulenceParams(9.0, "A", "I", "ntm", 60.0), 30.0,
                          0.05, 5, rotor_radius=21.65 if rotor_filter else None,
                          min_speed=MIN_WIND)
    np.testing.assert_allclose(r.signal("time"), t, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(r.signal("v"), v)


def test_same_seed_same_wind_for_every_controller():
    kw = dict(wind_mean=16.0, seed=2, duration=20.0, engine="fast")
    winds = [run_scenario("turbulent", c, **kw).signal("v")
             for c in ("ip", "pi", "pi-zn")]
    np.testing.assert_array_equal(winds[0], winds[1])
    np.testing.assert_array_equal(winds[0], winds[2])
    other = run_scenario("turbulent", "ip", **dict(kw, seed=3)).signal("v")
    assert np.abs(other - winds[0]).max() > 0.1


def test_rotor_filter_lowers_the_wind_variance():
    o = ScenarioOptions(wind_mean=8.0, seed=1)
    _, filtered = load_case_wind("turbulent", o)
    _, point = load_case_wind("turbulent", ScenarioOptions(
        wind_mean=8.0, seed=1, rotor_filter=False))
    assert filtered.std() < point.std()
    assert filtered.mean() == pytest.approx(point.mean(), abs=1e-12)


def test_eog_in_the_run_against_the_iec_formula():
    # hand values: sigma1 = 0.14 (0.75 V + 5.6), Lambda1 = 42 m, D = 43.3 m,
    # V_e1 = 0.8 * 1.4 * 50 = 56 m/s
    V = 12.9
    sigma1 = 0.14 * (0.75 * V + 5.6)
    gust = min(1.35 * (56.0 - V), 3.3 * sigma1 / (1 + 0.1 * 43.3 / 42.0))
    r = run_scenario("eog", "ip", engine="fast", wind_mean=V, duration=60.0)
    t, v = r.signal("time"), r.signal("v")
    # metric window (0, 60): the 10.5 s gust centred, starts at 24.75 s
    start = 24.75
    assert r.options.gust_start == pytest.approx(start)
    i = np.argmin(np.abs(t - (start + 5.25)))
    assert v[i] == pytest.approx(V + 0.74 * gust, rel=1e-12)
    j = np.argmin(np.abs(t - (start + 10.5 / 6)))
    assert v[j] == pytest.approx(V - 0.185 * gust, rel=1e-9)
    np.testing.assert_array_equal(v[t < start], V)
    np.testing.assert_array_equal(v[t > start + 10.5], V)


def test_eog_gust_time():
    r = run_scenario("eog", "pi", engine="fast", wind_mean=8.9,
                     duration=60.0, gust_time=10.0)
    t, v = r.signal("time"), r.signal("v")
    assert np.all(v[t < 10.0] == 8.9) and v[(t > 10) & (t < 20.5)].max() > 9


def test_eog_wind_speeds():
    w = eog_wind_speeds()
    assert w["rated-2"] == pytest.approx(V_RATED - 2)
    assert w["rated+2"] == pytest.approx(V_RATED + 2)
    # the turbine's own cut-out (the paper turbine's 24 m/s), not 25
    assert w["cut-out"] == TurbineParams().v_cut_out == 24.0
    assert eog_wind_speeds("nrel-5mw")["cut-out"] == 25.0


@pytest.mark.parametrize("wind, match", [
    (30.0, r"wind_mean = 30 m/s is above the turbine's cut-out 24 m/s "
           r"\(operating envelope \[4, 24\] m/s\)"),
    (2.0, r"wind_mean = 2 m/s is below the turbine's cut-in 4 m/s "
          r"\(operating envelope \[4, 24\] m/s\)")])
def test_a_load_case_outside_the_envelope_is_refused(wind, match):
    with pytest.raises(ValueError, match=match):
        run_scenario("turbulent", "ip", wind_mean=wind, duration=10)
    with pytest.raises(ValueError, match=match):
        load_case_loop(wind)


@pytest.mark.parametrize("wind, loops", [(4.0, {"torque"}),
                                         (V_RATED - 0.6, {"torque"}),
                                         (V_RATED + 0.6, {"pitch", "torque"}),
                                         (24.0, {"pitch", "torque"})])
def test_the_loop_follows_the_mean_wind(wind, loops):
    o = ScenarioOptions(wind_mean=wind)
    assert set(controller_params("turbulent", "ip", o)) == loops
    assert load_case_loop(wind) == ("low" if loops == {"torque"} else "high")


@pytest.mark.parametrize("wind", [V_RATED, V_RATED - 0.49, 11.0, 11.3])
def test_means_near_rated_are_refused(wind):
    with pytest.raises(ValueError, match="within 0.5 m/s of the rated"):
        run_scenario("turbulent", "ip", wind_mean=wind, duration=10)
    assert RATED_BAND == 0.5


@pytest.mark.parametrize("wind", [8.0, 16.0])
def test_the_run_starts_at_the_operating_point_of_the_first_sample(wind):
    r = run_scenario("turbulent", "pi", engine="fast", wind_mean=wind,
                     seed=4, duration=10.0)
    op = operating_point(r.signal("v")[0])
    assert r.signal("omega")[0] == pytest.approx(op.omega, rel=1e-12)
    assert r.signal("beta")[0] == pytest.approx(op.beta, abs=1e-9)
    assert r.signal("Tg")[0] == pytest.approx(op.Tg, rel=1e-9)


def test_high_wind_loop_can_stall_below_rated():
    """The paper's MIMO loop has no below-rated logic: in a dip far below
    rated the power loop drives the torque up and stalls the rotor; the
    run stops with a ModelDomainError naming the signal (seed 15 is the
    first of seeds 0-15 at 16 m/s that stalls, at t = 183 s)."""
    from windctl import ModelDomainError
    with pytest.raises(ModelDomainError, match="omega"):
        run_scenario("turbulent", "ip", engine="fast", wind_mean=16.0,
                     seed=15, duration=600.0)


@pytest.mark.parametrize("field, value, error, match", [
    ("wind_mean", -1.0, ValueError, "wind_mean"),
    ("wind_mean", "fast", ValueError, "wind_mean must be a real number"),
    ("wind_mean", math.nan, ValueError, "wind_mean"),
    ("turbulence_class", "D", ValueError, "turbulence_class"),
    ("wind_class", "IV", ValueError, "wind_class"),
    ("seed", -1, ValueError, "seed must be an integer >= 0"),
    ("seed", 1.5, TypeError, "seed must be an integer"),
    ("rotor_filter", "yes", TypeError, "rotor_filter must be True or False"),
    ("gust_time", 590.0, ValueError, "gust_time = 590 s"),
    ("gust_time", 10.0, ValueError, "metric window"),
    ("gust_time", math.inf, ValueError, "gust_time"),
])
def test_bad_options(field, value, error, match):
    with pytest.raises(error, match=match):
        ScenarioOptions(**{field: value})


def test_unknown_scenario_lists_the_load_cases():
    with pytest.raises(ValueError, match="turbulent"):
        run_scenario("gusty", "ip")


# --- cost metrics in every run ------------------------------------------

@pytest.mark.parametrize("scenario, kw", [
    ("low-wind", {}), ("high-wind", {}),
    ("fault-bias", dict(fault_time=30.0)),
    ("turbulent", dict(wind_mean=20.0))])
def test_cost_metrics_in_every_run(scenario, kw):
    r = run_scenario(scenario, "ip", engine="fast", duration=60.0,
                     metric_window=(10.0, 60.0), **kw)
    m = r.metrics
    assert set(loads.RUN_COST_UNITS) <= set(m)
    t = r.signal("time")
    w = (t >= 10.0) & (t <= 60.0)
    tg, beta, pe = r.signal("Tg")[w], r.signal("beta")[w], r.signal("Pe")[w]
    # independent sums: trapezoid energy, total variation over 50 s
    assert m["energy_kwh"] == pytest.approx(trapezoid(pe, t[w]) / 3.6e6,
                                            rel=1e-12)
    assert m["tg_travel_rate_knm_s"] == pytest.approx(
        np.abs(np.diff(tg)).sum() / 50.0 / 1e3, rel=1e-12)
    assert m["beta_travel_rate_deg_s"] == pytest.approx(
        np.abs(np.diff(beta)).sum() / 50.0, rel=1e-12, abs=1e-15)
    assert m["tg_del_knm"] == pytest.approx(
        loads.damage_equivalent_load(t[w], tg, m=4) / 1e3, rel=1e-12)
    assert m["beta_del_deg"] == pytest.approx(
        loads.damage_equivalent_load(t[w], beta, m=10), rel=1e-12, abs=0)
    if scenario == "low-wind":          # pitch held at its minimum
        assert m["beta_del_deg"] == 0.0
        assert m["beta_time_at_limits_s"] == pytest.approx(50.0)


def test_shaft_del_against_fatpack():
    """The torque DEL of a run against another rainflow library (fatpack:
    full cycles, and the residue as half cycles, ASTM E1049-85)."""
    fatpack = pytest.importorskip("fatpack")
    r = run_scenario("turbulent", "ip", engine="fast", wind_mean=8.0,
                     seed=1, duration=60.0, metric_window=(0.0, 60.0))
    tg = r.signal("Tg")
    reversals, _ = fatpack.find_reversals(tg, k=1_000_000)
    cycles, residue = fatpack.find_rainflow_cycles(reversals)
    full = np.abs(cycles[:, 1] - cycles[:, 0])
    half = np.abs(np.diff(residue))
    del_fatpack = ((np.sum(full ** 4) + 0.5 * np.sum(half ** 4)) / 60.0) \
        ** 0.25
    assert r.metrics["tg_del_knm"] * 1e3 == pytest.approx(del_fatpack,
                                                          rel=1e-4)


def test_without_rainflow_runs_warn_and_leave_out_the_dels(monkeypatch):
    monkeypatch.setitem(sys.modules, "rainflow", None)
    monkeypatch.setattr(loads, "_warned", [])
    with pytest.warns(RuntimeWarning,
                      match=r"a dependency of windctl: pip install rainflow"):
        r = run_scenario("low-wind", "pi", engine="fast", duration=10.0)
    assert "tg_del_knm" not in r.metrics and "beta_del_deg" not in r.metrics
    assert "energy_kwh" in r.metrics
    with warnings.catch_warnings():          # once per process
        warnings.simplefilter("error")
        run_scenario("low-wind", "pi", engine="fast", duration=10.0)


def test_turbine_preset_hook():
    """A turbine with hub_height and cut_out attributes (as the
    presets) sets the EOG's cut-out and the turbulence's hub height."""
    class Preset(TurbineParams):
        pass
    p = Preset()
    object.__setattr__(p, "cut_out", 24.0)
    object.__setattr__(p, "hub_height", 30.0)
    assert eog_wind_speeds(p)["cut-out"] == 24.0
    _, v = load_case_wind("turbulent", ScenarioOptions(turbine=p,
                                                       rotor_filter=False))
    _, v60 = turbulent_wind(TurbulenceParams(8.0, "B", "I", "ntm", 30.0),
                            600.0, 0.05, 0, min_speed=MIN_WIND)
    np.testing.assert_array_equal(v, v60)


def test_cli_run_load_case_errors(capsys):
    from windctl.cli import main
    assert main(["run", "turbulent", "--wind-mean", "11"]) == 2
    assert "within 0.5 m/s of the rated" in capsys.readouterr().err
    assert main(["run", "turbulent", "--seed", "-2"]) == 2
    assert "seed must be an integer >= 0" in capsys.readouterr().err
    assert main(["run", "eog", "--class", "Q"]) == 2
    assert "turbulence_class" in capsys.readouterr().err


def test_load_cases_run_with_realisable_actuators_by_default():
    """A study beyond the paper: the preset controllers are rate limited
    at the turbine's limits, and the run's demands stay within them."""
    r = run_scenario("turbulent", "pi-zn", engine="fast", wind_mean=16.0,
                     duration=120.0)
    assert r.controllers["pitch"].rate_limit == 10.0
    assert r.controllers["torque"].rate_limit == 120e3
    assert r.metrics["pitch_rate_demand_max"] <= 10.0 * (1 + 1e-9)
    literal = run_scenario("turbulent", "pi-zn", engine="fast",
                           wind_mean=16.0, duration=120.0,
                           actuators="paper")
    assert literal.controllers["pitch"].rate_limit is None
    assert literal.metrics["pitch_rate_demand_max"] > 10.0
    assert literal.metrics["actuators_realisable"] == 0.0
