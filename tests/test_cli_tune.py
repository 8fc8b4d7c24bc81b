"""The ``windctl tune`` command."""

import io
import json

import numpy as np
import pytest

from windctl.cli import main
from windctl.tuning import tune_loop


def run(argv):
    out = io.StringIO()
    status = main(argv, out=out)
    return status, out.getvalue()


@pytest.mark.parametrize("loop, wind", [("torque-speed", "8"),
                                        ("pitch-speed", "16"),
                                        ("torque-power", "16")])
def test_tune_json_matches_the_library(loop, wind):
    status, text = run(["tune", "--loop", loop, "--wind", wind,
                        "--method", "zn-ultimate", "--json"])
    assert status == 0
    data = json.loads(text)
    ref = tune_loop(loop, float(wind)).as_dict()
    assert {"Ku", "Tu", "Kp", "Ki", "Kd", "plant", "gain_margin",
            "phase_margin", "delay_margin", "rise_time", "overshoot",
            "settling_time"} <= set(data)
    for key in ("Ku", "Tu", "Kp", "Ki", "Kd", "gain_margin",
                "phase_margin", "delay_margin"):
        np.testing.assert_allclose(data[key], ref[key], rtol=1e-12)
    np.testing.assert_allclose(data["plant"]["num"], ref["plant"]["num"])
    np.testing.assert_allclose(data["plant"]["den"], ref["plant"]["den"])
    assert data["loop"] == loop and data["kind"] == "PI"
    assert data["K"] is None and data["Kd"] == 0.0
    assert (data["Kp"] < 0) == (loop == "torque-power")


def test_tune_text_output():
    status, text = run(["tune", "--loop", "torque-speed", "--wind", "8"])
    assert status == 0
    assert "Ku = 1.81021e+07 N*m/(rad/s), Tu = 0.168452 s" in text
    assert "Kp = 8.14595e+06 N*m/(rad/s)" in text
    assert "Ki = 5.80292e+07 N*m/(rad/s)/s" in text
    assert "lags: zoh Ts=0.05 s, actuator tau=0.02 s" in text
    assert "gain margin 1.737, phase margin 19.34 deg" in text
    assert "overshoot" in text and "settling" in text


def test_tune_step_method_prints_the_fopdt_model():
    status, text = run(["tune", "--loop", "pitch-speed", "--wind", "16",
                        "--method", "zn-step", "--kind", "PID"])
    ref = tune_loop("pitch-speed", 16.0, "zn-step", "PID")
    assert status == 0 and "FOPDT K = " in text and "Ku" not in text
    assert f"L = {ref.L:.6g} s, T = {ref.T:.6g} s" in text
    assert f"Kd = {ref.gains.Kd:.6g} deg*s/(rad/s)" in text


def test_tune_options_reach_the_library():
    status, text = run(["tune", "--loop", "torque-speed", "--wind", "8",
                        "--method", "pole-placement", "--omega-n", "0.3",
                        "--zeta", "0.8", "--lags", "zoh=0.1", "--json"])
    data = json.loads(text)
    ref = tune_loop("torque-speed", 8.0, "pole-placement", lags="zoh=0.1",
                    omega_n=0.3, zeta=0.8)
    assert status == 0
    np.testing.assert_allclose([data["Kp"], data["Ki"]],
                               [ref.gains.Kp, ref.gains.Ki], rtol=1e-12)
    assert data["lags"]["sample_period"] == 0.1
    assert data["lags"]["actuator_tau"] is None
    status, text = run(["tune", "--loop", "torque-power", "--wind", "16",
                        "--method", "simc", "--tau-c", "0.1", "--json"])
    assert status == 0 and json.loads(text)["Ku"] is None


def test_tune_omega_ref():
    status, text = run(["tune", "--loop", "pitch-speed", "--wind", "16",
                        "--omega-ref", "4.3", "--json"])
    assert status == 0
    np.testing.assert_allclose(json.loads(text)["op"]["omega"], 4.3)


@pytest.mark.parametrize("argv, message", [
    (["--loop", "torque-speed", "--wind", "8", "--lags", "none"],
     "add a sampling/ZOH delay, an actuator lag or a pure delay"),
    (["--loop", "speed", "--wind", "8"], "unknown loop 'speed'; allowed"),
    (["--loop", "torque-speed", "--wind", "8", "--method", "zn"],
     "unknown method 'zn'; allowed: 'zn-ultimate'"),
    (["--loop", "torque-speed", "--wind", "8", "--kind", "PD"],
     "unknown kind 'PD'; allowed: 'P', 'PI', 'PID'"),
    (["--loop", "torque-speed", "--wind", "8", "--lags", "zoh=1,x=2"],
     "unknown lag key 'x'; allowed: zoh, actuator"),
    (["--loop", "torque-speed", "--wind", "8", "--lags", "zoh=-1"],
     "lag zoh must be positive"),
    (["--loop", "torque-speed", "--wind", "8", "--zeta", "0.5"],
     "unknown option"),
    (["--loop", "torque-power", "--wind", "16", "--method",
      "pole-placement"], "speed loops"),
])
def test_tune_errors_exit_2_with_a_message(argv, message, capsys):
    status, text = run(["tune", *argv])
    assert status == 2 and text == ""
    assert message in capsys.readouterr().err


def test_tune_needs_loop_and_wind(capsys):
    with pytest.raises(SystemExit) as exc:
        run(["tune", "--wind", "8"])
    assert exc.value.code == 2
    assert "--loop" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        run(["tune", "--loop", "torque-speed", "--wind", "-3"])
