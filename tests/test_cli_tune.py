"""The ``windctl tune`` command."""

import io
import json
import sys
import warnings

import numpy as np
import pytest

from windctl._checks import MarginWarning
from windctl.cli import main
from windctl.design.tuning import tune_loop


def run(argv):
    out = io.StringIO()
    status = main(argv, out=out)
    return status, out.getvalue()


@pytest.mark.parametrize("loop, wind", [("torque-speed", "8"),
                                        ("torque-speed", "8.5"),
                                        ("torque-speed", "6.25"),
                                        ("pitch-speed", "16"),
                                        ("pitch-speed", "17.3"),
                                        ("torque-power", "16"),
                                        ("torque-power", "14.7")])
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
    assert data["v"] == float(wind) and data["analysis"] == "sampled"
    assert data["K"] is None and data["Kd"] == 0.0
    assert (data["Kp"] < 0) == (loop == "torque-power")


def test_tune_text_output():
    status, text = run(["tune", "--loop", "torque-speed", "--wind", "8"])
    ref = tune_loop("torque-speed", 8.0)
    assert status == 0
    assert "analysis: sampled (ZOH discretisation, Ts = 0.05 s" in text
    assert "Ku = 2.51164e+07 N*m/(rad/s), Tu = 0.151597 s" in text
    assert f"Kp = {ref.gains.Kp:.6g} N*m/(rad/s)" in text
    assert f"Ki = {ref.gains.Ki:.6g} N*m/(rad/s)/s" in text
    assert "lags: zoh Ts=0.05 s, actuator tau=0.02 s" in text
    assert "linear loop (sampled): gain margin 1.471, phase margin 11.1 " \
        "deg" in text
    assert "overshoot" in text and "settling" in text


def test_tune_continuous_analysis():
    status, text = run(["tune", "--loop", "torque-speed", "--wind", "8",
                        "--analysis", "continuous"])
    assert status == 0
    assert "analysis: continuous (Pade delays)" in text
    assert "Ku = 1.81021e+07 N*m/(rad/s), Tu = 0.168452 s" in text
    assert "linear loop (continuous): gain margin 1.737, phase margin " \
        "19.34 deg" in text


@pytest.mark.parametrize("json_flag", [[], ["--json"]])
def test_unstable_tuning_exits_non_zero(json_flag, capsys):
    """A Z–N PI with a slow actuator (τ = 0.2 s) is unstable in the
    sampled loop: the output is written, then one line on stderr."""
    status, text = run(["tune", "--loop", "torque-speed", "--wind", "8",
                        "--lags", "zoh=0.05,actuator=0.2", *json_flag])
    err = capsys.readouterr().err
    assert status == 2
    assert err == ("windctl tune: error: the tuned closed loop is UNSTABLE "
                   "(sampled analysis, gain margin 0.9877)\n")
    if json_flag:
        assert json.loads(text)["stable"] is False
    else:
        assert "closed loop: UNSTABLE" in text


def test_documented_lags_example_is_stable():
    import pathlib
    page = (pathlib.Path(__file__).parents[1] / "docs" / "tuning.md").read_text()
    example = "--lags zoh=0.05,actuator=0.05"
    assert f"windctl tune --loop torque-speed --wind 8 {example}" in page
    for loop, wind in (("torque-speed", "8"), ("pitch-speed", "16"),
                       ("torque-power", "16")):
        status, text = run(["tune", "--loop", loop, "--wind", wind,
                            *example.split()])
        assert status == 0 and "closed-loop step" in text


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
    (["--loop", "torque-speed", "--wind", "16.5"],
     "the torque-speed loop acts below rated wind, cut-in 4 <= V < "
     "10.9023 m/s; V = 16.5 m/s is in region 3 (above rated)"),
    (["--loop", "pitch-speed", "--wind", "5"],
     "the pitch-speed loop acts at or above rated wind"),
    (["--loop", "torque-speed", "--wind", "1.5"],
     "V = 1.5 m/s is below the turbine's cut-in 4 m/s (operating envelope "
     "[4, 24] m/s)"),
    (["--loop", "pitch-speed", "--wind", "30"],
     "V = 30 m/s is above the turbine's cut-out 24 m/s (operating envelope "
     "[4, 24] m/s)"),
    (["--loop", "pitch-speed", "--wind", "10.9"],
     "the pitch-speed loop acts at or above rated wind, V >= 10.9023 m/s; "
     "V = 10.9 m/s is in region 2 (below rated)"),
    (["--loop", "torque-power", "--wind", "16", "--analysis",
      "continuous"], "only at or above the Nyquist frequency"),
    (["--loop", "torque-power", "--wind", "16", "--analysis", "z"],
     "unknown analysis 'z'; allowed: 'sampled', 'continuous'"),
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


def _tune_with_warnings(argv, capsys):
    """`windctl tune ARGV` in this process with MarginWarning shown (the
    suite ignores it elsewhere): (status, stdout, stderr)."""
    stdout = io.StringIO()
    def show(message, category, filename, lineno, file=None, line=None):
        # as Python's own showwarning (pytest records warnings instead)
        sys.stderr.write(warnings.formatwarning(message, category, filename,
                                                lineno, line))

    with warnings.catch_warnings():
        warnings.simplefilter("always", MarginWarning)
        warnings.showwarning = show
        status = main(["tune", *argv], out=stdout)
    return status, stdout.getvalue(), capsys.readouterr().err


def test_tune_warns_of_margins_in_one_line(capsys):
    argv = ["--loop", "torque-speed", "--wind", "8"]
    status, out, err = _tune_with_warnings(argv, capsys)
    assert status == 0
    assert err == ("windctl tune: warning: the tuned torque-speed "
                   "loop at V = 8 m/s (zn-ultimate PI) has gain "
                   "margin 1.47 < 2 and phase margin 11.1 deg < 30 "
                   "deg: expect a poorly damped loop\n")
    assert ("closed-loop step at the samples: rise <= 0.05 s (within one "
            "sample), overshoot 96.2 %") in out
    assert ("margins below the rules (gain margin >= 2, phase margin >= 30 "
            "deg)") in out
    status, out, err = _tune_with_warnings(
        argv + ["--min-gain-margin", "1.4", "--min-phase-margin", "10"],
        capsys)
    assert status == 0 and err == ""
    assert "margins below" not in out


def test_tune_margin_rule_refused(capsys):
    with pytest.raises(SystemExit) as info:
        run(["tune", "--loop", "torque-speed", "--wind", "8",
             "--min-phase-margin", "-5"])
    assert info.value.code == 2
    assert "--min-phase-margin" in capsys.readouterr().err
