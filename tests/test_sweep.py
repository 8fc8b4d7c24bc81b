"""Parameter sweeps: value specs, grids, paths, executors, the CLI."""

import csv
import io
import os
import pathlib
import signal
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import replace

import numpy as np
import pytest

pd = pytest.importorskip("pandas")

from windctl.studies import scenarios  # noqa: E402
from windctl.cli import main  # noqa: E402
from windctl.studies.sweep import (parse_values, parse_vary, grid, resolve_run,  # noqa: E402
                           preset_values, parameter_unit, sweep)

# the module fixture small_grid and the session's dask_cluster (conftest)
# are computed once: one worker for the studies' modules
pytestmark = pytest.mark.xdist_group("studies")

#: short runs keep the suite quick; the metrics are over the whole run.
#: run_scenario by hand gets the sweep's engine and actuator reading.
SHORT = dict(duration=10.0)


def _run(*args, **kwargs):
    kwargs.setdefault("actuators", "realisable")
    return scenarios.run_scenario(*args, engine="fast", **kwargs)
METRICS = ("omega_mae", "omega_std", "omega_rms", "pt_mean_kw",
           "pe_mean_kw", "pe_mae_kw", "pe_std_kw", "pe_rms_kw",
           "tg_saturation", "beta_saturation", "tg_travel_knm",
           "beta_travel_deg")


# --- value specs ------------------------------------------------------

@pytest.mark.parametrize("spec, expected", [
    ("2:3:0.2", [2.0, 2.2, 2.4, 2.6, 2.8, 3.0]),
    ("0.1:0.3:0.1", [0.1, 0.2, 0.3]),          # 0.1 + 2*0.1 != 0.3
    ("-1:1:0.5", [-1.0, -0.5, 0.0, 0.5, 1.0]),
    ("1e-7:3e-7:1e-7", [1e-7, 2e-7, 3e-7]),
    ("1:7:3", [1, 4, 7]),
    ("4:4:1", [4]),
    ("1, 2.5 ,a", [1, 2.5, "a"]),
    ("algebraic,mean", ["algebraic", "mean"]),
    ("0.05", [0.05]),
])
def test_parse_values(spec, expected):
    values = parse_values(spec)
    assert values == expected
    assert [type(v) for v in values] == [type(v) for v in expected]


def test_long_range_has_no_float_accumulation():
    values = parse_values("2:6:0.2")
    assert len(values) == 21 and values[-1] == 6.0
    # the same values as the decimal literals 2.0, 2.2, ..., 6.0
    assert values == [float(f"{2 + 0.2 * i:.10f}") for i in range(21)]
    np.testing.assert_allclose(values, np.linspace(2, 6, 21), rtol=1e-15)


@pytest.mark.parametrize("spec, match", [
    ("2:6", r"'2:6': a range is START:STOP:STEP \(three numbers\), got 2"),
    ("1:2:3:4", "three numbers"),
    ("a:2:1", "'a' is not a number"),
    ("1:2:0", "STEP must be > 0"),
    ("1:2:-0.5", "STEP must be > 0"),
    ("3:1:1", "STOP must be >= START"),
    ("2:6:0.3", "whole number of STEPs"),
    ("0:inf:1", "must be finite"),
    ("0:1e7:1", "more than"),
    ("1,,2", "empty item"),
    ("", "got nothing"),
])
def test_parse_values_bad(spec, match):
    with pytest.raises(ValueError, match=match):
        parse_values(spec)


@pytest.mark.parametrize("spec, expected", [
    ("pitch.K_P=2:4:1", ("pitch.K_P", [2, 3, 4])),
    (" estimator = algebraic,mean", ("estimator", ["algebraic", "mean"])),
])
def test_parse_vary(spec, expected):
    assert parse_vary(spec) == expected


@pytest.mark.parametrize("spec, match", [
    ("pitch.K_P", "PATH=VALUES"),
    ("=1,2", "PATH=VALUES"),
    ("pitch.K_P=1:2", r"^pitch\.K_P='1:2': a range is START:STOP:STEP"),
])
def test_parse_vary_bad(spec, match):
    with pytest.raises(ValueError, match=match):
        parse_vary(spec)


def test_grid_is_the_cartesian_product_last_axis_fastest():
    runs = grid({"a": [1, 2, 3], "b": ["x", "y"], "c": 0.5})
    assert len(runs) == 6
    assert runs[:3] == [{"a": 1, "b": "x", "c": 0.5},
                        {"a": 1, "b": "y", "c": 0.5},
                        {"a": 2, "b": "x", "c": 0.5}]
    with pytest.raises(ValueError, match="axis 'b' has no values"):
        grid({"a": [1], "b": []})


# --- parameter paths --------------------------------------------------

def test_resolve_run_keeps_a_reading_given():
    _, _, o, ctrl = resolve_run("high-wind", "pi", {"actuators": "paper"})
    assert o.actuators == "paper"
    assert ctrl["pitch"].rate_limit is None is ctrl["torque"].rate_limit


def test_resolve_run_applies_options_then_presets():
    s, c, o, ctrl = resolve_run(
        "high-wind", "ip", {"window_reading": "samples", "dt": 0.1,
                            "turbine.torque_max": 150e3, "torque.K_P": 2.0})
    paper = scenarios.paper_ip_params(
        "high-wind", scenarios.ScenarioOptions(actuators="realisable"))
    assert (s, c, o.dt, o.turbine.torque_max) == ("high-wind", "ip", 0.1,
                                                  150e3)
    assert o.actuators == "realisable"     # a study's default
    assert (ctrl["pitch"].rate_limit, ctrl["torque"].rate_limit) == (
        o.turbine.pitch_rate_max, o.turbine.torque_rate_max) == (10.0,
                                                                  120e3)
    assert ctrl["pitch"] == replace(paper["pitch"], window=20 * 0.1)
    assert ctrl["torque"] == replace(paper["torque"], window=20 * 0.1,
                                     K_P=2.0, u_max=150e3)


def test_resolve_run_nested_turbine_path():
    _, _, o, _ = resolve_run("low-wind", "pi", {"turbine.cp.c1": 0.5})
    assert o.turbine.cp.c1 == 0.5
    assert o.turbine.cp.c2 == scenarios.ScenarioOptions().turbine.cp.c2


def test_preset_values_are_the_converted_paper_gains():
    assert preset_values("high-wind", "ip", ["pitch.K_P", "pitch.alpha",
                                             "torque.alpha"]) == {
        "pitch.K_P": 4.0, "pitch.alpha": -1.0, "torque.alpha": 1000.0}
    assert preset_values("high-wind", "pi", ["pitch.Kp", "pitch.Ki"]) == {
        "pitch.Kp": -0.006, "pitch.Ki": 0.52}


@pytest.mark.parametrize("path, unit", [
    ("pitch.K_P", "1/s"), ("pitch.alpha", "(rad/s)/s/deg"),
    ("torque.alpha", "W/s/(N*m)"), ("torque.Kp", "N*m/W"),
    ("pitch.Ki", "deg/(rad/s)/s"), ("turbine.inertia", "kg*m^2"),
    ("dt", "s"), ("estimator", "")])
def test_parameter_unit(path, unit):
    assert parameter_unit(path) == unit


def test_parameter_unit_by_scenario():
    assert parameter_unit("torque.alpha", "low-wind") == "(rad/s)/s/(N*m)"
    assert parameter_unit("fault_value", "fault-bias") == "N*m"
    assert parameter_unit("fault_value", "fault-efficiency") == "-"


@pytest.mark.parametrize("scenario, params, match", [
    ("high-wind", {"pitch.KP": [1.0]},
     r"unknown parameter 'pitch.KP': pitch \(IPParams\) has no field 'KP'"),
    ("high-wind", {"foo": [1.0]},
     r"unknown parameter 'foo': not a ScenarioOptions field nor a loop"),
    ("low-wind", {"pitch.K_P": [1.0]}, r"loops: torque;"),
    ("high-wind", {"pitch": [1.0]}, r"name a field of the pitch controller"),
    ("high-wind", {"turbine.mass": [1.0]}, r"turbine has no field 'mass'"),
    ("high-wind", {"dt.x": [1.0]}, r"'dt.x': dt is a value \(float\)"),
])
def test_unknown_paths_fail_before_any_run(scenario, params, match):
    with pytest.raises(ValueError, match=match):
        sweep(scenario, params, jobs=1, **SHORT)


@pytest.mark.parametrize("kwargs, match", [
    (dict(params=[]), "at least one parameter set"),
    (dict(params={"dt": [0.05]}, jobs=0), "jobs must be a whole number"),
    (dict(params={"dt": [0.05]}, engine="slow"), "unknown engine 'slow'"),
    (dict(params={"dt": [0.05]}, bogus=1), r"unknown option\(s\) \['bogus'"),
    (dict(params={"dt": [0.05]}, controller="pid"), "unknown controller"),
])
def test_bad_sweep_arguments(kwargs, match):
    with pytest.raises(ValueError, match=match):
        sweep("high-wind", **kwargs)


# --- results ----------------------------------------------------------

def _by_hand(scenario, pitch_kp, torque_window, **options):
    """run_scenario with the gains replaced by hand (not by sweep)."""
    paper = scenarios.paper_ip_params(scenario)
    ctrl = {"pitch": replace(paper["pitch"], K_P=pitch_kp),
            "torque": replace(paper["torque"], window=torque_window)}
    return _run(scenario, "ip", controllers=ctrl,
                                  **options)


@pytest.fixture(scope="module")
def small_grid():
    axes = {"pitch.K_P": [3.0, 5.0], "torque.window": [5.0, 20.0]}
    return axes, sweep("high-wind", axes, jobs=1, **SHORT)


def test_rows_equal_individual_runs_exactly(small_grid):
    axes, df = small_grid
    assert list(df["run"]) == [0, 1, 2, 3]
    assert df[["pitch.K_P", "torque.window"]].values.tolist() == [
        [3.0, 5.0], [3.0, 20.0], [5.0, 5.0], [5.0, 20.0]]
    assert df["error"].isna().all() and df.attrs["failed"] == 0
    for _, row in df.iterrows():
        m = _by_hand("high-wind", row["pitch.K_P"], row["torque.window"],
                     **SHORT).metrics
        assert [row[k] for k in METRICS] == [m[k] for k in METRICS]
        assert (row["window_start"], row["window_end"]) == (0.0, 10.0)
    # the gains matter: the rows differ
    assert df["omega_mae"].nunique() == 4


@pytest.mark.parametrize("engine", ["control", "fast"])
def test_either_engine(engine):
    df = sweep("fault-efficiency", {"torque.K_P": [2.0]}, jobs=1,
               engine=engine, duration=10.0, fault_time=5.0)
    m = scenarios.run_scenario(
        "fault-efficiency", "ip", engine=engine, duration=10.0,
        fault_time=5.0, controllers={"torque": replace(
            scenarios.paper_ip_params("high-wind")["torque"], K_P=2.0)})
    assert df.attrs["engine"] == engine
    assert df["after.omega_mae"][0] == m.metrics["after"]["omega_mae"]


def test_columns_units_and_attrs(small_grid):
    _, df = small_grid
    assert list(df.columns[:5]) == ["run", "scenario", "controller",
                                    "pitch.K_P", "torque.window"]
    assert df.columns[-1] == "error"
    units = df.attrs["units"]
    assert units["pitch.K_P"] == "1/s" and units["torque.window"] == "s"
    assert units["pe_mae_kw"] == "kW" and units["window_end"] == "s"
    assert df.attrs["options"] == {"duration": 10.0}
    assert df.attrs["scenario"] == "high-wind" and df.attrs["engine"]


def test_units_in_names():
    df = sweep("high-wind", {"pitch.K_P": [4.0]}, jobs=1,
               units_in_names=True, **SHORT)
    assert "pitch.K_P (1/s)" in df.columns and "omega_mae (rad/s)" in \
        df.columns
    assert df.attrs["units"]["omega_mae (rad/s)"] == "rad/s"


def test_fault_runs_flatten_before_and_after():
    opts = dict(duration=20.0, fault_time=10.0)
    df = sweep("fault-bias", {"torque.K_P": [3.0]}, jobs=1, **opts)
    paper = scenarios.paper_ip_params("fault-bias")
    m = _run("fault-bias", "ip", controllers=paper,
                               **opts).metrics
    row = df.iloc[0]
    for part in ("before", "after"):
        assert [row[f"{part}.{k}"] for k in METRICS] == [m[part][k]
                                                         for k in METRICS]
    assert row["omega_mae"] == m["omega_mae"]


def test_failed_runs_are_recorded_and_the_sweep_goes_on():
    runs = [{"torque.alpha": 0.0}, {"turbine.inertia": 1e3},
            {"pitch.K_P": 4.0}]
    df = sweep("high-wind", runs, jobs=1, **SHORT)
    assert df.attrs["failed"] == 2
    assert df["error"][0].startswith("ValueError: alpha must be non-zero")
    assert df["error"][1].startswith("ModelDomainError: ")
    assert "omega = " in df["error"][1]
    assert "rotor speed must be > 0" in df["error"][1]
    assert df[list(METRICS)].iloc[:2].isna().all().all()
    paper = _run("high-wind", "ip", **SHORT).metrics
    assert pd.isna(df["error"][2])
    assert df["omega_mae"][2] == paper["omega_mae"]


def test_list_of_runs_with_scenario_and_controller_paths():
    runs = [{"controller": "pi", "pitch.Kp": -0.01},
            {"controller": "ip", "pitch.K_P": 4.0},
            {"scenario": "low-wind", "controller": "pi"}]
    df = sweep("high-wind", runs, jobs=1, **SHORT)
    assert list(df["controller"]) == ["pi", "ip", "pi"]
    assert list(df["scenario"]) == ["high-wind", "high-wind", "low-wind"]
    assert df["error"].isna().all()
    pi = scenarios.paper_pi_params("high-wind")
    m = _run(
        "high-wind", "pi", controllers={"pitch": replace(pi["pitch"],
                                                         Kp=-0.01)},
        **SHORT).metrics
    assert df["omega_mae"][0] == m["omega_mae"]
    low = _run("low-wind", "pi", **SHORT).metrics
    assert df["pt_mean_kw"][2] == low["pt_mean_kw"]
    assert pd.isna(df["pitch.K_P"][0]) and pd.isna(df["pitch.Kp"][1])


def _metric_frame(df):
    return df.drop(columns=["run"]).reset_index(drop=True)


def test_run_order_does_not_change_results(small_grid):
    axes, df = small_grid
    runs = grid(axes)[::-1]
    rev = sweep("high-wind", runs, jobs=1, chunksize=3, **SHORT)
    pd.testing.assert_frame_equal(_metric_frame(rev),
                                  _metric_frame(df.iloc[::-1]))


def test_process_pool_gives_the_same_numbers(small_grid):
    axes, df = small_grid
    pool = sweep("high-wind", axes, jobs=2, chunksize=1, **SHORT)
    pd.testing.assert_frame_equal(pool, df)


def test_thread_pool_gives_the_same_numbers(small_grid):
    axes, df = small_grid
    with ThreadPoolExecutor(max_workers=2) as ex:
        threads = sweep("high-wind", axes, executor=ex, **SHORT)
        assert not ex._shutdown         # the caller's executor stays open
    pd.testing.assert_frame_equal(threads, df)


def test_dask_local_cluster_gives_the_same_numbers(small_grid, dask_cluster):
    from distributed import Client
    axes, df = small_grid
    with Client(dask_cluster) as client:
        dask = sweep("high-wind", axes, executor=client.get_executor(),
                     chunksize=1, **SHORT)
        # both worker processes took part
        workers = client.run(lambda: 1)
    assert len(workers) == 2
    pd.testing.assert_frame_equal(dask, df)


def test_progress_bar_does_not_change_results(small_grid, capsys):
    pytest.importorskip("tqdm")
    axes, df = small_grid
    shown = sweep("high-wind", axes, jobs=1, progress=True, **SHORT)
    pd.testing.assert_frame_equal(shown, df)
    assert "4/4" in capsys.readouterr().err


# --- command line -----------------------------------------------------

def _cli(argv):
    out = io.StringIO()
    return main(argv, out=out), out.getvalue()


def test_cli_sweep_to_csv(tmp_path, small_grid):
    _, df = small_grid
    path = tmp_path / "sweep.csv"
    status, text = _cli(["sweep", "high-wind", "--controller", "ip",
                         "--vary", "pitch.K_P=3:5:2", "--vary",
                         "torque.window=5,20", "--jobs", "2",
                         "--duration", "10", "--out", str(path)])
    assert status == 0
    assert "4 runs on 2 worker process(es)" in text and "0 failed" in text
    rows = list(csv.DictReader(io.StringIO(path.read_text())))
    assert len(rows) == 4
    assert list(rows[0])[:5] == ["run", "scenario", "controller",
                                 "pitch.K_P (1/s)", "torque.window (s)"]
    got = [[float(r[f"{k} ({df.attrs['units'][k]})"]) for k in METRICS]
           for r in rows]
    np.testing.assert_allclose(got, df[list(METRICS)].values, rtol=1e-15)
    assert [r["error"] for r in rows] == [""] * 4


def test_cli_sweep_on_a_dask_scheduler(tmp_path, dask_cluster):
    path = tmp_path / "sweep.csv"
    status, text = _cli(["sweep", "low-wind", "--controller", "pi",
                         "--vary", "torque.Kp=4e5,5e5", "--duration", "10",
                         "--scheduler", dask_cluster.scheduler_address,
                         "--out", str(path)])
    assert status == 0 and "Dask scheduler tcp://" in text
    rows = list(csv.DictReader(io.StringIO(path.read_text())))
    pi = scenarios.paper_pi_params("low-wind", scenarios.ScenarioOptions(
        actuators="realisable"))["torque"]
    m = _run("low-wind", "pi", controllers={
        "torque": replace(pi, Kp=4e5)}, **SHORT).metrics
    assert float(rows[0]["omega_mae (rad/s)"]) == m["omega_mae"]


@pytest.mark.parametrize("argv, match", [
    (["--vary", "pitch.K_P=2:6"], r"error: pitch\.K_P='2:6': a range is "),
    (["--vary", "pitch.KP=1"],
     r"error: --vary pitch.KP=1: unknown parameter 'pitch.KP'"),
    (["--vary", "dt=0.1", "--vary", "dt=0.2"], r"--vary dt is given twice"),
    (["--vary", "dt=0.1", "--out", "/nonexistent/x.csv"],
     r"--out '/nonexistent/x.csv': '/nonexistent' does not exist"),
    # every value is checked before any run, not recorded as a failed run
    (["--vary", "pitch.K_P=abc"],
     r"error: --vary pitch.K_P=abc: K_P must be a real number, got 'abc' "
     r"\(str\)$"),
    (["--vary", "pitch.K_P=nan"],
     r"error: --vary pitch.K_P=nan: a value must be finite$"),
    (["--vary", "turbine.inertia=-1,0"],
     r"error: --vary turbine.inertia=-1: inertia must be positive, got "
     r"-1.0$"),
    (["--vary", "pitch.K_P=1e308"],
     r"error: --vary pitch.K_P=1e\+308: beyond MAX_MAGNITUDE = 1e\+12 in "
     r"size, no design point$"),
    (["--vary", "pitch.K_P=1:20000:1"],
     r"error: --vary gives 20000 runs, above MAX_RUNS = 10000: split the "
     r"sweep"),
    (["--vary", "dt=0.1", "--out", "/proc/x.csv"],
     r"--out '/proc/x.csv' is not writable: No such file or directory"),
])
def test_cli_sweep_bad_specs_one_line(tmp_path, capsys, argv, match):
    path = tmp_path / "x.csv"
    status, _ = _cli(["sweep", "high-wind", "--out", str(path), *argv])
    err = capsys.readouterr().err
    assert status == 2 and err.count("\n") == 1
    assert err.startswith("windctl sweep: error: ")
    import re
    assert re.search(match, err)
    assert not path.exists()


def test_cli_sweep_refuses_a_bad_value_before_any_run(tmp_path, capsys):
    """alpha = 0 was a failed run in the CSV (exit 0); the API still
    records it as one (sweep's docstring)."""
    status, text = _cli(["sweep", "high-wind", "--vary",
                         "torque.alpha=0,1000", "--jobs", "1", "--duration",
                         "10", "--out", str(tmp_path / "f.csv")])
    assert status == 2 and text == ""
    assert capsys.readouterr().err.startswith(
        "windctl sweep: error: --vary torque.alpha=0: alpha must be non-zero")
    assert not (tmp_path / "f.csv").exists()


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")
def test_ctrl_c_stops_the_sweep_and_its_workers(tmp_path, wait_for_workers):
    """SIGINT to the process group (what Ctrl-C sends) ends the command
    at once, with a one-line message, and leaves no worker behind."""
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(pathlib.Path(__file__).resolve().parents[1])]
        + ([os.environ["PYTHONPATH"]] if os.environ.get("PYTHONPATH")
           else [])))
    out = tmp_path / "x.csv"
    # about 20 s of work on the python-control path
    proc = subprocess.Popen(
        [sys.executable, "-m", "windctl.cli", "sweep", "high-wind",
         "--vary", "pitch.K_P=2:6:0.2", "--duration", "100", "--engine",
         "control", "--jobs", "2", "--out", str(out)],
        env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        start_new_session=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    wait_for_workers(proc.pid)
    assert proc.poll() is None          # still running
    t0 = time.perf_counter()
    os.killpg(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=30)
    assert time.perf_counter() - t0 < 5.0
    assert proc.returncode == 130
    # the progress (on stderr) then one line, no traceback
    lines = [x for x in err.replace("\r", "\n").splitlines()
             if x.strip() and not x.startswith("runs:")]
    assert lines == ["windctl sweep: error: interrupted"]
    # the message on a line of its own (after the progress, if any)
    assert err == "windctl sweep: error: interrupted\n" or err.endswith(
        "\nwindctl sweep: error: interrupted\n")
    assert not out.exists()
    time.sleep(0.5)
    with pytest.raises(ProcessLookupError):     # no process left
        os.killpg(proc.pid, 0)


def test_fault_size_is_a_sweep_parameter():
    opts = dict(duration=20.0, fault_time=10.0)
    runs = [{"scenario": "fault-efficiency", "fault_value": 1.0},
            {"scenario": "fault-bias", "fault_value": 0.0},
            {"scenario": "fault-bias", "fault_value": 80e3},
            {"scenario": "fault-efficiency", "fault_value": -0.5}]
    df = sweep("fault-bias", runs, jobs=1, **opts)
    # no fault at all, either way: the same run
    assert [df.loc[0, f"after.{k}"] for k in METRICS] == [
        df.loc[1, f"after.{k}"] for k in METRICS]
    assert df["after.pe_mae_kw"][0] < df["after.pe_mae_kw"][2]
    paper = _run("fault-bias", "ip", **opts).metrics["after"]["pe_mae_kw"]
    assert df["after.pe_mae_kw"][1] < paper < df["after.pe_mae_kw"][2]
    assert df["error"][3] == ("ValueError: efficiency must be positive, "
                              "got -0.5")


def test_cli_sweep_short_fault_runs(tmp_path):
    path = tmp_path / "f.csv"
    status, text = _cli(["sweep", "fault-efficiency", "--vary",
                         "fault_value=0.7,0.85", "--jobs", "1", "--duration",
                         "100", "--out", str(path)])
    assert status == 0 and "0 failed" in text
    rows = list(csv.DictReader(io.StringIO(path.read_text())))
    m = _run("fault-efficiency", "ip", duration=100.0, fault_time=50.0,
             metric_window=(10.0, 100.0)).metrics
    assert float(rows[1]["after.omega_mae (rad/s)"]) == m["after"]["omega_mae"]
    assert float(rows[0]["window_start (s)"]) == 10.0
    assert "fault_value (-)" in rows[0]


def test_a_pi_zn_point_is_tuned_once(monkeypatch):
    """One Ziegler-Nichols tuning per loop and sweep point (resolve_run and
    run_scenario share it), plus one for the check of the paths before any
    run."""
    calls = []
    tune = scenarios.tune_loop

    def counting(loop, *args, **kwargs):
        calls.append(loop)
        return tune(loop, *args, **kwargs)
    monkeypatch.setattr(scenarios, "tune_loop", counting)
    table = sweep("high-wind", {"dt": [0.05, 0.1]}, controller="pi-zn",
                  jobs=1, progress=False, engine="fast", duration=5.0)
    assert table["error"].isna().all()
    assert sorted(calls) == sorted(["pitch-speed", "torque-power"] * 3)


@pytest.mark.parametrize("params, match", [
    ({"pitch.K_P": list(range(1, 10_002))},
     r"a sweep of 10001 runs is above MAX_RUNS = 10000: split it"),
    ({"pitch.K_P": [1e308]},
     r"pitch.K_P = 1e\+308 is beyond MAX_MAGNITUDE = 1e\+12 in size: no "
     r"design point"),
])
def test_sweep_caps_its_size_and_magnitudes(params, match):
    with pytest.raises(ValueError, match=match):
        sweep("high-wind", params, jobs=1, duration=5)


def test_cli_sweep_shows_progress_without_tqdm(tmp_path, capsys,
                                                monkeypatch):
    monkeypatch.setitem(sys.modules, "tqdm.auto", None)
    status, _ = _cli(["sweep", "high-wind", "--vary", "pitch.K_P=3,4",
                      "--jobs", "1", "--duration", "5", "--out",
                      str(tmp_path / "p.csv")])
    assert status == 0
    assert capsys.readouterr().err == "runs: 1/2\nruns: 2/2\n"
