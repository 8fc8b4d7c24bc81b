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
    assert path.read_text().splitlines()[0] == "time (s),v (m/s)"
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
    assert status == 0 and "rotor-effective (R = 21 m, coherence " \
                           "filter)" in text
    p = TurbulenceParams(14.0, "A+", "II", "etm", 36.6)
    _, v0 = turbulent_wind(p, 60.0, 0.05, 9, rotor_radius=21.0)
    np.testing.assert_array_equal(read_wind_csv(path)[1], v0)
    # the named alternatives reach the generator too
    status, text = run(argv[:-4] + ["first-order", "--radius", "21",
                                    "--no-exact-sigma", "--stream",
                                    "shared", "--csv", str(path)])
    assert status == 0 and "first-order filter" in text
    _, v1 = turbulent_wind(p, 60.0, 0.05, 9, rotor_radius=21.0,
                           rotor_filter="first-order", exact_sigma=False,
                           stream="shared")
    np.testing.assert_array_equal(read_wind_csv(path)[1], v1)


def _cli_record(tmp_path, mean, seed, extra=()):
    path = tmp_path / f"w{mean:g}-{seed}-{len(extra)}.csv"
    status, text = run(["wind", "turbulent", "--mean", f"{mean:g}", "--class",
                        "B", "--seed", str(seed), "--duration", "600",
                        "--dt", "0.05", *extra, "--csv", str(path)])
    assert status == 0, text
    return read_wind_csv(path)[1], text


@pytest.mark.parametrize("mean", [8.0, 10.0, 16.0, 20.0])
def test_record_sigma_is_sigma1(tmp_path, mean):
    """The default record's std is σ₁ = 0.14 (0.75 V + 5.6) within 1 %
    (to round-off: the scaling is exact)."""
    sigma1 = 0.14 * (0.75 * mean + 5.6)
    for seed in (0, 5):
        v, text = _cli_record(tmp_path, mean, seed)
        assert v.std() == pytest.approx(sigma1, rel=0.01)
        assert v.std() == pytest.approx(sigma1, rel=1e-12)
        assert f"std {sigma1:.4f} m/s (sigma1 = {sigma1:.4f} m/s)" in text


@pytest.mark.parametrize("radius, hub, mean, disc_average", [
    (21.65, 60.0, 8.0, 0.7897), (21.65, 60.0, 16.0, 0.8028),
    (63.0, 90.0, 8.0, 0.6454), (63.0, 90.0, 16.0, 0.6646)])
def test_rotor_filter_sigma_ratio(tmp_path, radius, hub, mean, disc_average):
    """--rotor-filter: σ_rotor/σ_point within 3 % of the IEC-coherence disc
    average of the record's spectrum (the values checked against a Monte
    Carlo disc average in test_wind_turbulence.py)."""
    hub_arg = ["--hub-height", f"{hub:g}"]
    point, _ = _cli_record(tmp_path, mean, 2, hub_arg)
    rotor, _ = _cli_record(tmp_path, mean, 2, hub_arg + [
        "--rotor-filter", "--radius", f"{radius:g}"])
    assert rotor.std() / point.std() == pytest.approx(disc_average, rel=0.03)
    assert rotor.std() / point.std() == pytest.approx(disc_average, abs=1e-4)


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
    (["--rotor-filter", "tau", "--radius", "20"],
     "unknown rotor_filter 'tau'; allowed: 'coherence', 'first-order'"),
    (["--stream", "global"],
     "unknown stream 'global'; allowed: 'per-wind', 'shared'"),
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
