"""The result object: time series, pandas, metrics with units, repr."""

import sys

import numpy as np
import pytest

import windctl
from windctl.analysis.metrics import run_metrics
from windctl.sim.result import (METRIC_NAMES, METRIC_UNITS, TIMESERIES_COLUMNS,
                            TIMESERIES_UNITS, ScenarioResult)
from windctl.studies.scenarios import run_scenario


@pytest.fixture(scope="module")
def low():
    return run_scenario("low-wind", "ip", duration=20.0, dt=0.1)


@pytest.fixture(scope="module")
def fault():
    return run_scenario("fault-efficiency", "pi", duration=20.0, dt=0.1,
                        fault_time=10.0, window_reading="samples")


def test_moved_but_still_exported_by_scenarios():
    import windctl.studies.scenarios as sc
    assert sc.ScenarioResult is ScenarioResult
    assert sc.TIMESERIES_COLUMNS is TIMESERIES_COLUMNS
    assert set(TIMESERIES_UNITS) == set(TIMESERIES_COLUMNS)
    assert set(METRIC_NAMES) == set(METRIC_UNITS)


def _independent_metrics(res, window):
    """run_metrics on the time series, with references built here."""
    ts = res.timeseries()
    p = windctl.TurbineParams()
    if res.scenario == "low-wind":
        lam = windctl.optimal_tip_speed_ratio()[0]
        omega_ref, power_ref = lam * ts["v"] / p.radius, None
    else:
        omega_ref = np.full_like(ts["time"], p.omega_rated)
        power_ref = p.power_rated
    return run_metrics(ts["time"], ts, omega_ref, power_ref=power_ref,
                       torque_max=p.torque_max,
                       pitch_limits=(p.pitch_min, p.pitch_max),
                       window=window)


@pytest.mark.parametrize("name", ["low", "fault"])
def test_metrics_match_the_metrics_module(name, request):
    res = request.getfixturevalue(name)
    expected = _independent_metrics(res, tuple(res.metrics["window"]))
    assert expected["omega_mae"] > 0          # a real, non-trivial run
    for key, value in expected.items():
        np.testing.assert_allclose(res.metrics[key], value, rtol=1e-12,
                                   err_msg=key)
    if name == "fault":
        dt = res.options.dt
        after = _independent_metrics(res, (10.0, 20.0))
        before = _independent_metrics(res, (0.0, 10.0 - dt / 2))
        for key in expected:
            np.testing.assert_allclose(res.metrics["after"][key], after[key],
                                       rtol=1e-12, err_msg=key)
            np.testing.assert_allclose(res.metrics["before"][key],
                                       before[key], rtol=1e-12, err_msg=key)
        # the 15 % loss of torque efficiency costs power at first
        assert after["pe_mae_kw"] > before["pe_mae_kw"]


@pytest.mark.parametrize("name", ["low", "fault"])
def test_metrics_table_rows_carry_values_and_units(name, request):
    res = request.getfixturevalue(name)
    rows = res.metrics_table()
    by_key = {r["metric"]: r for r in rows}
    flat = {k for k, v in res.metrics.items() if isinstance(v, float)}
    assert set(by_key) == flat
    for key, row in by_key.items():
        assert row["value"] == res.metrics[key]
        assert row["unit"] == METRIC_UNITS[key]
        assert row["name"] == METRIC_NAMES[key]
    assert by_key["omega_mae"]["unit"] == "rad/s"
    if name == "fault":
        assert by_key["pe_std_kw"]["unit"] == "kW"
        assert by_key["pe_std_kw"]["after"] == \
            res.metrics["after"]["pe_std_kw"]
        assert by_key["omega_mae"]["before"] == \
            res.metrics["before"]["omega_mae"]
    else:
        assert "pe_mae_kw" not in by_key        # no power reference
        assert "after" not in by_key["omega_mae"]


@pytest.mark.parametrize("name, scenario, headline", [
    ("low", "low-wind", "pt_mean_kw"),
    ("fault", "fault-efficiency", "pe_mae_kw"),
])
def test_repr_is_short_and_names_the_run(name, scenario, headline, request):
    res = request.getfixturevalue(name)
    text = repr(res)
    assert len(text) < 1000
    assert text.startswith(f"ScenarioResult(scenario={scenario!r}")
    assert "dt=0.1 s" in text and "duration=20 s" in text
    assert f"omega_mae={res.metrics['omega_mae']:.4g} rad/s" in text
    assert f"{headline}={res.metrics[headline]:.4g} kW" in text
    assert "array" not in text and "TimeResponseData" not in text
    if name == "fault":
        assert "after the fault at 10 s" in text
        assert "window_reading='samples'" in text


def test_repr_html_is_a_table_with_units(fault):
    page = fault._repr_html_()
    assert page.count("<tr>") == 1 + len(fault.metrics_table())
    assert "<th>after t = 10 s</th>" in page
    assert "<td>P_e MAE</td><td>kW</td>" in page
    assert f"<td>{fault.metrics['omega_std']:.4g}</td>" in page
    assert len(page) < 5000


def test_units_of_signals(low, fault):
    assert low.unit("omega") == "rad/s" and low.unit("beta") == "deg"
    assert low.unit("torque_F") == "rad/s^2"      # d(omega)/dt
    assert fault.unit("Pe_meas") == "W"
    assert low.unit("lambda") == "-" and low.unit("nonsense") == ""


def test_to_pandas_columns_units_and_values(low):
    pd = pytest.importorskip("pandas")
    df = low.to_pandas()
    assert isinstance(df, pd.DataFrame)
    assert list(df.columns) == list(TIMESERIES_COLUMNS[1:])
    assert df.index.name == "time"
    assert len(df) == 201
    np.testing.assert_allclose(df.index.to_numpy(), low.signal("time"))
    np.testing.assert_allclose(df["Tg"].to_numpy(), low.signal("Tg"))
    assert df.attrs["units"] == TIMESERIES_UNITS
    assert df.attrs["scenario"] == "low-wind" and df.attrs["dt"] == 0.1


def test_to_pandas_units_in_names_and_all_signals(low):
    pytest.importorskip("pandas")
    df = low.to_pandas(units_in_names=True)
    assert df.index.name == "time (s)"
    assert list(df.columns)[:3] == ["v (m/s)", "omega (rad/s)",
                                    "omega_ref (rad/s)"]
    assert df.attrs["units"]["Tg_cmd (N*m)"] == "N*m"
    full = low.to_pandas("all")
    assert {"lambda", "Tt", "torque_F"} <= set(full.columns)
    assert full.attrs["units"]["torque_F"] == "rad/s^2"
    np.testing.assert_allclose(full["lambda"].to_numpy(),
                               low.signal("lambda"))
    one = low.to_pandas(["omega"])
    assert list(one.columns) == ["omega"]
    with pytest.raises(KeyError, match="no signal 'nope'"):
        low.to_pandas(["nope"])


def test_to_pandas_without_pandas_says_how_to_install(low, monkeypatch):
    monkeypatch.setitem(sys.modules, "pandas", None)     # import fails
    with pytest.raises(ImportError, match=r'pip install "windctl\[pandas\]"'):
        low.to_pandas()
