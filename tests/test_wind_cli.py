"""The ``windctl wind turbulent`` command."""

import io
import os

import numpy as np
import pytest

from windctl.cli import main
from windctl.wind import TurbulenceParams, turbulent_wind, read_wind_csv

BASE = ["wind", "turbulent", "--mean", "10", "--class", "B", "--seed", "4",
        "--duration", "120", "--dt", "0.1"]


def run(argv):
    out = io.StringIO()
    return main(argv, out=out), out.getvalue()


def test_writes_time_v(tmp_path):
    path = tmp_path / "w.csv"
    status, text = run(BASE + ["--csv", str(path)])
    assert status == 0
    assert text.startswith(f"{path}: 1201 samples, t = 0 .. 120 s, point "
                           "turbulence, NTM class B: mean 10.0000 m/s")
    assert path.read_text().splitlines()[0] == "time,v"
    t, v = read_wind_csv(path)
    t0, v0 = turbulent_wind(TurbulenceParams(10.0, "B"), 120.0, 0.1, 4)
    np.testing.assert_array_equal(t, t0)
    np.testing.assert_array_equal(v, v0)
    # the same seed writes the same file
    again = tmp_path / "again.csv"
    assert run(BASE + ["--csv", str(again)])[0] == 0
    assert again.read_bytes() == path.read_bytes()


def test_options_reach_the_generator(tmp_path):
    path = tmp_path / "w.csv"
    argv = ["wind", "turbulent", "--mean", "14", "--class", "A+", "--model",
            "etm", "--wind-class", "II", "--hub-height", "36.6", "--seed",
            "9", "--duration", "60", "--dt", "0.05", "--rotor-filter",
            "--radius", "21", "--csv", str(path)]
    status, text = run(argv)
    assert status == 0 and "rotor-effective (R = 21 m)" in text
    p = TurbulenceParams(14.0, "A+", "II", "etm", 36.6)
    _, v0 = turbulent_wind(p, 60.0, 0.05, 9, rotor_radius=21.0)
    np.testing.assert_array_equal(read_wind_csv(path)[1], v0)


@pytest.mark.parametrize("extra, match", [
    (["--class", "Z"], "unknown turbulence class 'Z'; allowed: 'A+', 'A', "
                       "'B', 'C'"),
    (["--model", "gust"], "unknown turbulence model 'gust'"),
    (["--wind-class", "IV"], "unknown wind class 'IV'"),
    (["--dt", "200"], "dt must be < duration, got dt = 200 s and duration = "
                      "120 s"),
    (["--seed", "-2"], "--seed must be an integer >= 0, got -2"),
    (["--rotor-filter"], "--rotor-filter needs --radius R"),
    (["--radius", "20"], "--radius is only used with --rotor-filter"),
    (["--duration", "1e9", "--dt", "0.01"], "exceeds the limit of 1e+07"),
])
def test_bad_values_one_line(tmp_path, capsys, extra, match):
    path = tmp_path / "w.csv"
    status, _ = run(BASE + extra + ["--csv", str(path)])
    err = capsys.readouterr().err
    assert status == 2
    assert err.count("\n") == 1 and err.startswith("windctl wind: error: ")
    assert match in err
    assert not path.exists()


def test_bad_values_keep_an_existing_file(tmp_path, capsys):
    path = tmp_path / "w.csv"
    path.write_text("keep me\n")
    assert run(BASE + ["--dt", "500", "--csv", str(path)])[0] == 2
    assert path.read_text() == "keep me\n"


@pytest.mark.parametrize("where, match", [
    ("missing/w.csv", "--csv .*missing' does not exist"),
    (".", "is a folder, not a file"),
])
def test_unwritable_paths(tmp_path, capsys, where, match):
    status, _ = run(BASE + ["--csv", str(tmp_path / where)])
    err = capsys.readouterr().err
    assert status == 2 and err.count("\n") == 1
    assert __import__("re").search(match, err)


@pytest.mark.skipif(os.geteuid() == 0, reason="root may write anywhere")
def test_read_only_folder(tmp_path, capsys):
    folder = tmp_path / "ro"
    folder.mkdir()
    folder.chmod(0o500)
    status, _ = run(BASE + ["--csv", str(folder / "w.csv")])
    assert status == 2
    assert "is not writable" in capsys.readouterr().err


def test_no_traceback_from_a_bad_value(tmp_path, capsys):
    # in process: main() is what `python -m windctl.cli` and the `windctl`
    # script call (test_cli.py runs the module as a process for --version)
    with pytest.raises(SystemExit) as info:     # argparse's exit
        run(BASE + ["--mean", "nan", "--csv", str(tmp_path / "w")])
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err
    assert "--mean: must be a finite number > 0, got 'nan'" in err
    assert not (tmp_path / "w").exists()
