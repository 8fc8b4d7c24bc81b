"""The baseline's tuning on the command line (``windctl run --zeta
--omega-n --torque-law --torque-zeta --torque-omega-n`` and the rest),
through BaselineParams."""

import io

import pytest

from windctl.cli import main
from windctl.design.baseline import BaselineParams
from windctl.studies.envelope import run_envelope

TUNING = ["--zeta", "1.0", "--omega-n", "0.2", "--torque-law",
          "constant-torque", "--torque-zeta", "0.8", "--torque-omega-n",
          "0.12"]


def cli(argv):
    out = io.StringIO()
    return main(argv, out=out), out.getvalue()


def _metric(text, key):
    line = next(x for x in text.splitlines() if x.strip().startswith(key))
    return float(line.split(":")[1].split()[0])


def test_the_tuning_reaches_the_baseline():
    argv = ["run", "gust-step", "--turbine", "nrel-5mw", "--engine", "fast",
            "--duration", "100", "--controller", "baseline"]
    status, default = cli(argv)
    assert status == 0
    status, tuned = cli(argv + TUNING)
    assert status == 0
    api = run_envelope("gust-step", "baseline", "nrel-5mw", engine="fast",
                       duration=100, params=BaselineParams(
                           zeta=1.0, omega_n=0.2,
                           torque_law="constant-torque", torque_zeta=0.8,
                           torque_omega_n=0.12))
    key = "pitch_travel_deg"
    assert _metric(tuned, key) == pytest.approx(api.metrics[key], rel=1e-5)
    assert _metric(tuned, key) != pytest.approx(_metric(default, key),
                                                rel=1e-3)


@pytest.mark.parametrize("option", ["--zeta", "--omega-n", "--torque-zeta",
                                    "--torque-omega-n"])
@pytest.mark.parametrize("value", ["nan", "0", "-0.5", "inf", "x"])
def test_bad_numbers_are_refused(option, value, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["run", "gust-step", "--controller", "baseline", option,
              value])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert err.startswith(f"windctl run: error: argument {option}: ")


def test_an_unknown_law_is_refused(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["run", "gust-step", "--torque-law", "constant-speed"])
    assert exc.value.code == 2
    assert "invalid choice: 'constant-speed'" in capsys.readouterr().err


@pytest.mark.parametrize("argv", [
    ["run", "gust-step", "--controller", "ip", "--zeta", "1"],
    ["run", "low-wind", "--torque-law", "constant-torque"],
])
def test_the_tuning_needs_the_baseline(argv, capsys):
    status = main(argv, out=io.StringIO())
    assert status == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "needs --controller baseline" in err[0]


def test_baseline_params_refuse_bad_values():
    for field in ("zeta", "omega_n", "torque_zeta", "torque_omega_n"):
        for bad in (float("nan"), 0.0, -1.0):
            with pytest.raises(ValueError, match=field):
                BaselineParams(**{field: bad})
    with pytest.raises(ValueError, match="torque_law"):
        BaselineParams(torque_law="constant-speed")


def test_the_iea15mw_gust_step_runs_with_roscos_tuning(iea15_file,
                                                       capsys):
    # with NREL 5MW's tuning and the exact-point schedule it stalls
    # (lambda 1.99 at t = 214.85 s); with ROSCO's schedule fit (the
    # default) it runs, and so it does with ROSCO's tuning (zeta 1,
    # omega_n 0.2, constant torque)
    path = iea15_file
    argv = ["run", "gust-step", "--turbine", path, "--controller",
            "baseline", "--engine", "fast"]
    status, text = cli(argv)
    assert status == 0 and "energy_mwh" in text
    status, text = cli(argv + ["--zeta", "1.0", "--omega-n", "0.2",
                               "--torque-law", "constant-torque"])
    assert status == 0 and "energy_mwh" in text


@pytest.mark.parametrize("flags, params", [
    (["--no-rosco-features"], BaselineParams.plain()),
    (["--schedule", "points"], BaselineParams(schedule="points")),
    (["--no-rosco-features", "--zeta", "1.0"],
     BaselineParams.plain(zeta=1.0)),
])
def test_rosco_features_and_schedule_reach_the_baseline(flags, params):
    argv = ["run", "gust-step", "--turbine", "nrel-5mw", "--engine", "fast",
            "--duration", "100", "--controller", "baseline"]
    status, text = cli(argv + flags)
    assert status == 0
    api = run_envelope("gust-step", "baseline", "nrel-5mw", engine="fast",
                       duration=100, params=params)
    key = "pitch_travel_deg"
    assert _metric(text, key) == pytest.approx(api.metrics[key], rel=1e-5)


def test_no_rosco_features_needs_the_baseline(capsys):
    status, _ = cli(["run", "gust-step", "--controller", "pi",
                     "--no-rosco-features"])
    assert status == 2
    assert capsys.readouterr().err.strip().splitlines()[-1] == (
        "windctl run: error: --no-rosco-features tunes the baseline: it "
        "needs --controller baseline (or rosco, with windctl's DISCON.IN), "
        "not 'pi'")


def test_the_estimator_and_tsr_tracking_reach_the_baseline(tmp_path):
    """--wind-estimator ekf --torque-control tsr-tracking --tsr 7: the same
    metrics as the API, and the CSV has the estimate v_hat (m/s)."""
    out = tmp_path / "run.csv"
    argv = ["run", "gust-step", "--turbine", "nrel-5mw", "--engine", "fast",
            "--duration", "60", "--controller", "baseline",
            "--wind-estimator", "ekf", "--torque-control", "tsr-tracking",
            "--tsr", "7", "--csv", str(out)]
    status, text = cli(argv)
    assert status == 0
    api = run_envelope("gust-step", "baseline", "nrel-5mw", engine="fast",
                       duration=60, params=BaselineParams(
                           wind_estimator="ekf",
                           torque_control="tsr-tracking", tsr=7.0))
    key = "energy_mwh"
    assert _metric(text, key) == pytest.approx(api.metrics[key], rel=1e-5)
    head = out.read_text().splitlines()[0].split(",")
    assert head[-1] == "v_hat (m/s)"


@pytest.mark.parametrize("value", ["nan", "0", "-7", "inf", "x"])
def test_a_bad_tsr_is_refused(value, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["run", "gust-step", "--controller", "baseline", "--tsr",
              value])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert err.startswith("windctl run: error: argument --tsr: ")


@pytest.mark.parametrize("option, value", [
    ("--wind-estimator", "kalman"), ("--torque-control", "tsr")])
def test_an_unknown_estimator_or_torque_control_is_refused(option, value,
                                                           capsys):
    with pytest.raises(SystemExit) as exc:
        main(["run", "gust-step", "--controller", "baseline", option,
              value])
    assert exc.value.code == 2
    assert f"invalid choice: '{value}'" in capsys.readouterr().err


def test_the_estimator_needs_the_baseline(capsys):
    status = main(["run", "gust-step", "--controller", "ip",
                   "--wind-estimator", "ekf"], out=io.StringIO())
    assert status == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--wind-estimator tunes the baseline" in err[0]


def test_the_ii_estimator_needs_its_gain(capsys):
    """--wind-estimator ii without --estimator-gamma: one line, status 2;
    with it the run goes."""
    argv = ["run", "gust-step", "--turbine", "nrel-5mw", "--engine", "fast",
            "--duration", "20", "--controller", "baseline",
            "--wind-estimator", "ii"]
    status = main(argv, out=io.StringIO())
    assert status == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "needs estimator_gamma" in err[0]
    status, text = cli(argv + ["--estimator-gamma", "40"])
    assert status == 0 and "energy_mwh" in text
