"""A turbine file with its own cut-in below the rotor table's λ range
(the minimum-speed point at cut-in is outside the table) loads,
schedules, gives its operating points and runs."""

import io

import numpy as np
import pytest

from windctl.cli import main
from windctl.model.steady import operating_point, rated_wind_speed
from windctl.model.turbine import load_turbine
from windctl.model.turbines.presets import data_file
from windctl.studies.envelope import (LOW_WIND_MARGIN, envelope_wind,
                                      lowest_wind, run_envelope)

OMEGA_MIN = 0.7226            # 6.9 rpm (TP-500-38060): λ = 15.17 at 3 m/s

TOML = f'''
name = "nrel-low-cut-in"
cp_table = "{data_file("Cp_Ct_Cq.NREL5MW.txt")}"
radius = 63.0
rotor_inertia = 38677040.613
generator_inertia = 534.116
gearbox_ratio = 97.0
power_rated = 5e6
omega_rated = 1.26711
omega_min = {OMEGA_MIN}
torque_max = 4598091.0
torque_rate_max = 3880000.0
pitch_rate_max = 9.998
pitch_min = 0.0
pitch_max = 30.0
v_cut_in = 3.0
v_cut_out = 25.0
rho = 1.225
generator_efficiency = 0.944
'''


@pytest.fixture
def turbine_file(tmp_path):
    path = tmp_path / "low-cut-in.toml"
    path.write_text(TOML)
    return str(path)


def cli(argv):
    out = io.StringIO()
    return main(argv, out=out), out.getvalue()


def test_the_file_is_what_the_defect_needs(turbine_file):
    p = load_turbine(turbine_file)
    assert p.radius * p.omega_min / p.v_cut_in > p.rotor.lambda_range[1]
    np.testing.assert_allclose(rated_wind_speed(p),
                               rated_wind_speed("nrel-5mw"), rtol=1e-9)


def test_schedule_and_operating_points(turbine_file):
    status, text = cli(["schedule", "--turbine", turbine_file])
    assert status == 0 and "25.00" in text
    status, text = cli(["operating-points", "--turbine", turbine_file,
                        "--v-min", "4", "--v-max", "25"])
    assert status == 0
    rows = [line.split() for line in text.splitlines()[1:-1]]
    assert rows[0][-1] == "1.5" and rows[-1][-1] == "3"
    assert float(rows[0][3]) == pytest.approx(OMEGA_MIN, abs=1e-4)


def test_the_cut_in_point_itself_is_refused_by_name(turbine_file):
    # the point is outside the table: a domain error, one line, status 2
    with pytest.raises(ValueError, match=r"lambda = 15\.17.* covers lambda"):
        operating_point(3.0, turbine_file)
    status, _ = cli(["operating-points", "--turbine", turbine_file,
                     "--v-min", "3"])
    assert status == 2


def test_the_envelope_winds_start_inside_the_table(turbine_file):
    p = load_turbine(turbine_file)
    v_lo = lowest_wind(p)
    assert v_lo == pytest.approx((1 + LOW_WIND_MARGIN) * OMEGA_MIN * 63.0
                                 / 14.5)
    assert lowest_wind("nrel-5mw") == 3.0
    t = np.linspace(0.0, 1200.0, 1201)
    for scenario in ("envelope-ramp", "gust-step"):
        assert envelope_wind(scenario, t, p).min() >= v_lo


@pytest.mark.parametrize("scenario", ["envelope-ramp", "rated-crossing",
                                      "gust-step"])
def test_runs(turbine_file, scenario):
    res = run_envelope(scenario, "baseline", turbine_file, engine="fast")
    assert np.all(np.isfinite(res.signals["omega"]))
    status, text = cli(["run", scenario, "--turbine", turbine_file,
                        "--controller", "baseline", "--engine", "fast",
                        "--duration", "200"])
    assert status == 0, text
