"""The windctl command line."""

import csv
import io
import json
import subprocess
import sys

import numpy as np
import pytest

import windctl
from windctl.cli import main


def run(argv):
    out = io.StringIO()
    status = main(argv, out=out)
    return status, out.getvalue()


def test_version_is_fast_and_right():
    res = subprocess.run([sys.executable, "-m", "windctl.cli", "--version"],
                         capture_output=True, text=True, check=True)
    assert res.stdout.strip() == f"windctl {windctl.__version__}"


def test_operating_points_table():
    status, text = run(["operating-points", "--v-min", "8", "--v-max", "20",
                        "--step", "4"])
    assert status == 0
    lines = text.splitlines()
    assert lines[0].split()[:2] == ["V", "(m/s)"]
    assert len(lines) == 1 + 4 + 1
    row16 = lines[3].split()
    assert row16[0] == "16.00" and row16[-1] == "3"
    np.testing.assert_allclose(float(row16[2]), 21.27, atol=0.01)   # beta


def test_operating_points_json():
    status, text = run(["operating-points", "--v-min", "6", "--v-max", "20",
                        "--step", "14", "--json"])
    doc = json.loads(text)
    data = doc["points"]
    assert status == 0 and [d["v"] for d in data] == [6.0, 20.0]
    assert set(data[1]) >= {"v", "lam", "beta", "omega", "Tg", "Pe", "Pt"}
    op = windctl.operating_point(20.0)
    np.testing.assert_allclose([data[1]["beta"], data[1]["Pe"]],
                               [op.beta, op.Pe], rtol=1e-12)
    assert doc["turbine"] == "paper-600kw"
    assert set(doc["units"]) == set(data[0])
    assert (doc["units"]["Pe"], doc["units"]["Tg"], doc["units"]["beta"],
            doc["units"]["lam"], doc["units"]["region"]) == \
        ("W", "N*m", "deg", "-", "")


def test_operating_points_csv_is_si():
    status, text = run(["operating-points", "--v-min", "16", "--v-max",
                        "16", "--csv"])
    rows = list(csv.DictReader(io.StringIO(text)))
    assert status == 0 and len(rows) == 1
    np.testing.assert_allclose(float(rows[0]["Pe (W)"]), 600e3, rtol=1e-9)
    np.testing.assert_allclose(float(rows[0]["Tg (N*m)"]), 600e3 / 4.6,
                               rtol=1e-9)


def test_omega_ref_option():
    _, text = run(["operating-points", "--v-min", "16", "--v-max", "16",
                   "--omega-ref", "4.3", "--json"])
    np.testing.assert_allclose(json.loads(text)["points"][0]["omega"], 4.3)


@pytest.mark.parametrize("argv, match", [
    (["operating-points", "--step", "0"], "must be a finite number > 0"),
    (["operating-points", "--v-min", "abc"], "not a number"),
    (["operating-points", "--v-min", "-2"], "must be a finite number > 0"),
    (["operating-points", "--csv", "--json"], "not allowed with"),
    (["nonsense"], "invalid choice"),
])
def test_bad_arguments(argv, match, capsys):
    with pytest.raises(SystemExit) as info:
        main(argv)
    assert info.value.code == 2
    assert match in capsys.readouterr().err


@pytest.mark.parametrize("argv, match", [
    (["operating-points", "--v-min", "10", "--v-max", "5"], "--v-max"),
    (["operating-points", "--v-min", "50", "--v-max", "50"],
     "--v-min = 50 m/s is above the turbine's cut-out 24 m/s (operating "
     "envelope [4, 24] m/s)"),
    (["operating-points", "--turbine", "nrel-5mw", "--v-min", "1"],
     "--v-min = 1 m/s is below the turbine's cut-in 3 m/s (operating "
     "envelope [3, 25] m/s)"),
    (["operating-points", "--turbine", "nrel-5mw", "--v-max", "40"],
     "--v-max = 40 m/s is above the turbine's cut-out 25 m/s (operating "
     "envelope [3, 25] m/s)"),
    (["schedule", "--zeta", "1e6"], "zeta = 1e+06 is above MAX_ZETA = 10"),
    (["schedule", "--step", "100"],
     "step = 100 m/s leaves no wind speed to schedule between rated 11.45 "
     "m/s and cut-out 25 m/s"),
    (["run", "low-wind", "--controller", ""],
     "unknown controller ''; allowed: 'ip', 'pi', 'pi-zn'"),
    (["run", "envelope-ramp", "--controller", ""],
     "--controller '': the full-envelope loop runs baseline, ip, pi"),
    (["run", "turbulent", "--wind-mean", "30"],
     "wind_mean = 30 m/s is above the turbine's cut-out 24 m/s"),
    (["run", "turbulent", "--wind-mean", "2"],
     "wind_mean = 2 m/s is below the turbine's cut-in 4 m/s"),
    (["compare", "--winds", "abc"], "winds 'abc': 'abc' is not a number"),
    (["compare", "--winds", "30:40:2"],
     "wind_mean = 30 m/s is above the turbine's cut-out 24 m/s"),
    (["compare", "--winds", "8", "--seeds", "100000"],
     "2 controllers x 1 winds x 100000 seeds = 200000 runs, above MAX_RUNS "
     "= 10000: fewer seeds or winds"),
    (["compare", "--winds", "8", "--figures", "/proc/x"],
     "--figures '/proc/x': '/proc' is not writable"),
    (["wind", "turbulent", "--mean", "500", "--class", "B", "--seed", "0",
      "--duration", "60", "--dt", "0.1", "--csv", "w.csv"],
     "--mean 500 m/s is above 50 m/s, the extreme 10-min mean of IEC "
     "61400-1"),
])
def test_model_errors_exit_2_with_message(argv, match, capsys):
    status, _ = run(argv)
    assert status == 2 and match in capsys.readouterr().err


# ---- run and reproduce ---------------------------------------------------------

def test_run_writes_csv_and_plot(tmp_path, capsys):
    csv_path, png = tmp_path / "r.csv", tmp_path / "r.png"
    status, text = run(["run", "high-wind", "--controller", "pi", "--dt",
                        "0.1", "--duration", "60", "--csv", str(csv_path),
                        "--plot", str(png)])
    assert status == 0
    assert "omega_mae" in text and "pe_mae_kw" in text
    header = csv_path.read_text().splitlines()[0]
    assert header.split(",")[:3] == ["time (s)", "v (m/s)", "omega (rad/s)"]
    assert png.stat().st_size > 10_000 and png.read_bytes()[:4] == b"\x89PNG"


@pytest.mark.parametrize("argv, match", [
    (["run", "storm"], "unknown scenario 'storm'; allowed: 'low-wind'"),
    (["run", "low-wind", "--controller", "lqr"],
     "unknown controller 'lqr'; allowed: 'ip', 'pi', 'pi-zn'"),
])
def test_run_bad_names(argv, match, capsys):
    status, _ = run(argv)
    assert status == 2 and match in capsys.readouterr().err


def test_run_duration(capsys):
    status, text = run(["run", "low-wind", "--controller", "pi",
                        "--duration", "20", "--dt", "0.1"])
    assert status == 0
    assert "(dt = 0.1 s, metrics over t in [0, 20] s)" in text


# ---- bad input: one line on stderr, an exit status, never a traceback ------

def one_error_line(capsys):
    err = capsys.readouterr().err
    lines = err.splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


@pytest.mark.parametrize("argv, match", [
    (["reproduce", "--jobs", "0"], "argument --jobs: must be >= 1, got '0'"),
    (["reproduce", "--jobs", "-3"], "must be >= 1, got '-3'"),
    (["reproduce", "--jobs", "two"], "not a whole number: 'two'"),
    (["operating-points", "--v-max", "nan"], "must be a finite number > 0"),
    (["operating-points", "--v-max", "inf"], "must be a finite number > 0"),
    (["operating-points", "--v-max", "1e300"], "must be <= 100 m/s"),
    (["operating-points", "--omega-ref", "-1"], "must be a finite number"),
    (["run", "low-wind", "--duration", "-5"], "must be a finite number > 0"),
])
def test_bad_values_get_the_usage_and_one_line(argv, match, capsys):
    with pytest.raises(SystemExit) as info:
        main(argv)
    err = capsys.readouterr().err
    assert info.value.code == 2 and match in err
    assert err.startswith(f"usage: windctl {argv[0]}")


@pytest.mark.parametrize("argv", [
    ["run", "low-wind", "--bogus"],
    ["operating-points", "--v-min", "4", "extra"],
])
def test_unknown_arguments_show_the_subcommand_usage(argv, capsys):
    with pytest.raises(SystemExit) as info:
        main(argv)
    err = capsys.readouterr().err
    assert info.value.code == 2
    assert err.startswith(f"usage: windctl {argv[0]} ")
    assert err.splitlines()[-1].startswith(
        f"windctl {argv[0]}: error: unrecognized arguments: ")


@pytest.mark.parametrize("argv, match", [
    (["operating-points", "--step", "1e-6"],
     "--step 1e-06 gives 2e+07 points between 4 and 24 m/s; at most 10000 "
     "are allowed"),
    (["operating-points", "--v-min", "10", "--v-max", "5"],
     "--v-max (5) must be >= --v-min (10)"),
    (["operating-points", "--omega-ref", "50"],
     "--omega-ref 50 rad/s is held only from V = 32.7"),
    (["operating-points", "--omega-ref", "1"],
     "needs Tg = 164105 N*m > torque_max"),
    (["run", "low-wind", "--dt", "1e-9"], "at most MAX_SAMPLES = 1000000"),
    (["run", "low-wind", "--duration", "1e300"], "is 2e+301 samples"),
    (["run", "low-wind", "--plot", ""], "--plot needs a file name, got ''"),
    (["run", "low-wind", "--csv", ""], "--csv needs a file name, got ''"),
    (["reproduce", "--out", ""], "--out needs a folder name, got ''"),
    (["reproduce", "--json", ""], "--json needs a file name, got ''"),
    (["run", "fault-bias", "--duration", "100"],
     "fault_time = 300 s must fall inside the metric window"),
])
def test_model_and_range_errors(argv, match, capsys):
    status, _ = run(argv)
    assert status == 2 and match in one_error_line(capsys)


def test_omega_ref_held_is_honoured():
    # 8 rad/s is held from 11.38 m/s on: the points there are at 8 rad/s
    status, text = run(["operating-points", "--v-min", "11", "--v-max", "12",
                        "--step", "1", "--omega-ref", "8", "--json"])
    data = json.loads(text)["points"]
    assert status == 0 and [d["region"] for d in data] == [
        "2.5", "3"]
    np.testing.assert_allclose(data[1]["omega"], 8.0)
    np.testing.assert_allclose(data[1]["Pe"], 600e3, rtol=1e-9)


@pytest.mark.parametrize("make, option, match", [
    (lambda d: str(d / "x.txt"), "--plot", "the extension must be .pdf or "
                                           ".png"),
    (lambda d: str(d / "missing" / "x.png"), "--plot", "does not exist"),
    (lambda d: str(d), "--csv", "is a folder, not a file"),
    (lambda d: str(d / "f" / "x.csv"), "--csv", "is not a folder"),
])
def test_run_output_paths_checked_before_the_run(make, option, match,
                                                 tmp_path, capsys,
                                                 monkeypatch):
    (tmp_path / "f").write_text("a file")
    import windctl.studies.scenarios
    monkeypatch.setattr(windctl.studies.scenarios, "run_scenario",
                        lambda *a, **k: pytest.fail("the run started"))
    status, _ = run(["run", "low-wind", option, make(tmp_path)])
    line = one_error_line(capsys)
    assert status == 2 and line.startswith(f"windctl run: error: {option} ")
    assert match in line


@pytest.mark.parametrize("make, option, match", [
    (lambda d: ["--out", str(d / "f")], "--out", "is a file, not a folder"),
    (lambda d: ["--out", str(d / "f" / "sub")], "--out", "is a file"),
    (lambda d: ["--json", str(d / "no" / "m.json")], "--json",
     "does not exist"),
    (lambda d: ["--report", str(d)], "--report", "is a folder"),
])
def test_reproduce_output_paths_checked_before_the_run(make, option, match,
                                                       tmp_path, capsys,
                                                       monkeypatch):
    (tmp_path / "f").write_text("a file")
    import windctl.report.reproduction
    monkeypatch.setattr(windctl.report.reproduction, "reproduce",
                        lambda *a, **k: pytest.fail("the runs started"))
    argv = ["reproduce", "--out", str(tmp_path / "out"), "--report",
            str(tmp_path / "r.md")] + make(tmp_path)
    status, _ = run(argv)
    line = one_error_line(capsys)
    assert status == 2 and option in line and match in line


@pytest.mark.parametrize("exc, status, match", [
    (PermissionError(13, "Permission denied", "/x/r.csv"), 1,
     "windctl run: error: '/x/r.csv': Permission denied"),
    (IsADirectoryError(21, "Is a directory", "out"), 1,
     "windctl run: error: 'out': Is a directory"),
    (KeyboardInterrupt(), 130, "windctl run: error: interrupted"),
    (ValueError("bad\nvalue"), 2, "windctl run: error: bad value"),
    (ZeroDivisionError("oops"), 1,
     "windctl run: error: internal error: ZeroDivisionError: oops"),
])
def test_run_guarded_turns_failures_into_one_line(exc, status, match,
                                                  capsys, monkeypatch):
    from windctl.cli import run_guarded
    monkeypatch.delenv("WINDCTL_TRACEBACK", raising=False)

    def fail():
        raise exc
    assert run_guarded("run", fail) == status
    assert one_error_line(capsys).startswith(match)


def test_traceback_on_request(monkeypatch):
    from windctl.cli import run_guarded
    monkeypatch.setenv("WINDCTL_TRACEBACK", "1")
    with pytest.raises(ZeroDivisionError):
        run_guarded("run", lambda: 1 / 0)


def _env():
    """The environment of a child windctl: this windctl first on the path."""
    import os
    root = os.path.dirname(os.path.dirname(os.path.abspath(windctl.__file__)))
    path = os.environ.get("PYTHONPATH")
    return {**os.environ,
            "PYTHONPATH": root + (os.pathsep + path if path else "")}


def test_broken_pipe_is_silent(tmp_path):
    res = subprocess.run(
        f"{sys.executable} -m windctl.cli operating-points --step 0.01 "
        "2>err.txt | head -1; echo \"${PIPESTATUS[0]} ${PIPESTATUS[1]}\"; "
        "cat err.txt", shell=True, executable="/bin/bash",
        capture_output=True, text=True, cwd=tmp_path, env=_env())
    lines = res.stdout.splitlines()
    assert lines[0].startswith("V (m/s)")
    assert lines[1] == "141 0" and len(lines) == 2, res.stdout  # no stderr


def test_sigint_exits_130_with_one_line():
    import signal
    import time
    code = ("import signal, sys; "
            "signal.signal(signal.SIGINT, signal.default_int_handler); "
            "from windctl.cli import main; "
            "sys.stderr.write('ready\\n'); sys.stderr.flush(); "
            "sys.exit(main(['run', 'high-wind']))")
    proc = subprocess.Popen([sys.executable, "-c", code],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env=_env())
    assert proc.stderr.readline() == "ready\n"
    time.sleep(0.5)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 130
    assert err == "windctl run: error: interrupted\n" and out == ""


@pytest.mark.skipif(not __import__("os").path.isdir("/proc/self"),
                    reason="needs Linux /proc")
def test_unwritable_place_refused_before_the_run_even_as_root(capsys):
    # os.access says yes to root; the check opens the file for real
    status, _ = run(["run", "low-wind", "--csv", "/proc/windctl-x.csv"])
    assert status == 2
    assert "--csv '/proc/windctl-x.csv' is not writable" in one_error_line(
        capsys)


def test_output_file_in_a_folder_the_writer_creates(tmp_path):
    from windctl.cli import check_output_file
    path = str(tmp_path / "new" / "deeper" / "r.md")
    check_output_file(path, "--report", make_folder=True)   # can be created
    assert not (tmp_path / "new").exists()                  # nothing made
    with pytest.raises(ValueError, match="does not exist"):
        check_output_file(path, "--report")
    (tmp_path / "f").write_text("a file")
    with pytest.raises(ValueError, match="is a file, not a folder"):
        check_output_file(str(tmp_path / "f" / "x" / "r.md"), "--report",
                          make_folder=True)


def test_a_warning_is_one_line_without_its_source():
    import warnings
    from windctl.cli import _warning_line
    line = _warning_line("run")("no\n  DELs", RuntimeWarning, "loads.py", 9)
    assert line == "windctl run: warning: no DELs\n"
    shown = warnings.formatwarning
    main(["operating-points", "--v-min", "5", "--v-max", "5"],
         out=io.StringIO())
    assert warnings.formatwarning is shown        # restored after a command
