"""The Monte Carlo controller comparison (windctl.studies.compare, windctl compare)."""

import math
import os
import sys

import numpy as np
import pytest
from numpy.testing import assert_allclose

pd = pytest.importorskip("pandas")

from windctl.cli import main
from windctl.studies.compare import (compare, paper_comparison,
                                     write_paper_report, run_until_failure,
                                     explain_failure, DEFAULT_METRICS,
                                     FAILURE_COLUMNS, PAPER_ARMS,
                                     PAPER_WINDS)
from windctl.report.comparison import plot_comparison, save_comparison_figures
from windctl.studies.scenarios import ScenarioOptions, run_scenario

# the module fixtures (tiny, nrel: compare runs) and the session's
# dask_cluster (conftest) are computed once: one worker for the studies'
# modules
pytestmark = pytest.mark.xdist_group("studies")

TINY = dict(controllers=("ip", "pi"), winds=(8.0, 16.0), seeds=2,
            duration=20.0, progress=False)


@pytest.fixture(scope="module")
def tiny():
    return compare(jobs=2, **TINY)


def test_every_column(tiny):
    df = tiny.table
    assert len(df) == 2 * 2 * 2
    for col in ("wind", "seed", "controller", "preset", "loop", "error",
                *DEFAULT_METRICS, "omega_std", "tg_direction_changes"):
        assert col in df.columns, col
    assert sorted(set(df["controller"])) == ["ip", "pi"]
    assert df["error"].isna().all()
    # pe_mae_kw only in the high-wind loop
    assert df.loc[df["wind"] == 8.0, "pe_mae_kw"].isna().all()
    assert df.loc[df["wind"] == 16.0, "pe_mae_kw"].notna().all()
    assert list(df["loop"].unique()) == ["low", "high"]
    assert df.attrs["units"]["tg_del_knm"] == "kN*m"


def test_rows_are_the_runs(tiny):
    """A row is run_scenario of its wind, seed and controller."""
    row = tiny.table.query("wind == 16.0 and seed == 1 and "
                           "controller == 'ip'").iloc[0]
    r = run_scenario("turbulent", "ip", engine="fast", wind_mean=16.0,
                     seed=1, duration=20.0)
    for key in ("omega_mae", "pe_mae_kw", "tg_del_knm", "energy_kwh"):
        assert row[key] == pytest.approx(r.metrics[key], rel=1e-12)


def test_summary_paired_and_aep_by_hand(tiny):
    df = tiny.table
    g = df[(df["wind"] == 8.0) & (df["controller"] == "ip")]["omega_mae"]
    s = tiny.summary.query("wind == 8.0 and controller == 'ip' and "
                           "metric == 'omega_mae'").iloc[0]
    assert s["mean"] == pytest.approx(g.mean())
    # t(0.975, 1 dof) = 12.7062
    half = 12.7062047 * g.std(ddof=1) / math.sqrt(2)
    assert s["ci_high"] - s["mean"] == pytest.approx(half, rel=1e-6)
    # paired on seeds: ip - pi for each seed
    a = df[(df["wind"] == 16.0) & (df["controller"] == "ip")].set_index(
        "seed")["pe_mae_kw"]
    b = df[(df["wind"] == 16.0) & (df["controller"] == "pi")].set_index(
        "seed")["pe_mae_kw"]
    d = tiny.paired.query("wind == 16.0 and metric == 'pe_mae_kw'").iloc[0]
    assert d["controller"] == "ip" and d["baseline"] == "pi"
    assert d["mean_diff"] == pytest.approx((a - b).mean())
    # AEP: bins [4, 12] and [12, 20] m/s of a Rayleigh wind, V_ave = 10 m/s
    F = [1 - math.exp(-math.pi / 4 * (v / 10.0) ** 2) for v in (4, 12, 20)]
    pe = {w: df[(df["wind"] == w) & (df["controller"] == "pi")][
        "pe_mean_kw"].mean() for w in (8.0, 16.0)}
    aep = 8760 * (pe[8.0] * (F[1] - F[0]) + pe[16.0] * (F[2] - F[1])) / 1e3
    row = tiny.aep.set_index("controller").loc["pi"]
    assert row["aep_mwh"] == pytest.approx(aep, rel=1e-9)


def test_dask_local_cluster_gives_the_same_numbers(tiny, tmp_path, capsys,
                                                   dask_cluster):
    from distributed import Client
    csv = tmp_path / "dask.csv"
    with Client(dask_cluster) as client:
        dask = compare(executor=client.get_executor(), **TINY)
    # the command line on the same cluster, by its address
    assert main(["compare", "--winds", "8,16", "--seeds", "2",
                 "--duration", "20", "--scheduler",
                 dask_cluster.scheduler_address, "--out", str(csv)]) == 0
    pd.testing.assert_frame_equal(dask.table, tiny.table)
    pd.testing.assert_frame_equal(dask.summary, tiny.summary)
    pd.testing.assert_frame_equal(dask.paired, tiny.paired)
    assert "on Dask scheduler tcp://" in capsys.readouterr().out
    cli = pd.read_csv(csv)
    np.testing.assert_allclose(cli["tg_del_knm (kN*m)"],
                               tiny.table["tg_del_knm"], rtol=1e-12)


def test_in_process_gives_the_same_numbers(tiny):
    one = compare(jobs=1, **TINY)
    pd.testing.assert_frame_equal(one.table, tiny.table)


def test_variants_as_arms():
    c = compare({"ip": ("ip", {}),
                 "ip samples": ("ip", {"window_reading": "samples"})},
                winds=[8.0], seeds=2, duration=20.0, jobs=1, progress=False)
    assert c.baseline == "ip"
    assert set(c.table["preset"]) == {"ip"}
    r = run_scenario("turbulent", "ip", engine="fast", wind_mean=8.0,
                     seed=0, duration=20.0, window_reading="samples")
    row = c.table.query("controller == 'ip samples' and seed == 0").iloc[0]
    assert row["omega_mae"] == pytest.approx(r.metrics["omega_mae"],
                                             rel=1e-12)


def test_summary_text_and_figure(tiny, tmp_path):
    text = tiny.format_summary()
    assert "paired differences vs pi" in text and "AEP" in text
    fig = plot_comparison(tiny.summary, "omega_mae", v_rated=10.9)
    ax = fig.axes[0]
    assert ax.get_xlabel() == "mean wind speed (m/s)"
    assert ax.get_ylabel() == "ω MAE (rad/s)"
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels[:2] == ["ip (n = 2)", "pi (n = 2)"]
    paths = save_comparison_figures(tiny, tmp_path, metrics=("tg_del_knm",))
    assert os.path.getsize(paths[0]) > 1000
    import matplotlib.pyplot as plt
    plt.close("all")


@pytest.mark.parametrize("kw, error, match", [
    (dict(controllers=["baseline", "pi-zn"]), ValueError,
     "'pi-zn' has no full-envelope form"),
    (dict(turbine="nrel-5mw", controllers=["ip", "pi-zn"]), ValueError,
     "'pi-zn' has no full-envelope form"),
    (dict(controllers={"b": ("baseline", {}),
                       "x": ("ip", {"window_reading": "samples"})}),
     ValueError, "parameter variants run on the paper turbine"),
    (dict(controllers=["baseline", "ip"], winds=[2.0]), ValueError,
     r"wind = 2 m/s is below the turbine's cut-in 4 m/s \(operating "
     r"envelope \[4, 24\] m/s\)"),
    (dict(winds=[30.0, 40.0]), ValueError,
     r"wind_mean = 30 m/s is above the turbine's cut-out 24 m/s "
     r"\(operating envelope \[4, 24\] m/s\)"),
    (dict(winds="abc"), ValueError,
     r"winds 'abc': 'abc' is not a number \(START:STOP:STEP, STOP "
     r"included, or a comma list\)"),
    (dict(controllers=["ip", "lqr"]), ValueError, "controller"),
    (dict(controllers=[]), ValueError, "at least one controller"),
    (dict(winds=[8.0, 11.0]), ValueError, "within 0.5 m/s of the rated"),
    (dict(winds=[8.0, 8.0]), ValueError, "given twice"),
    (dict(winds="4:24"), ValueError, "START:STOP:STEP"),
    (dict(winds=[-3.0]), ValueError, "wind"),
    (dict(seeds=0), ValueError, "seeds must be >= 1"),
    (dict(seeds=[1, -2]), ValueError, "seed must be an integer >= 0"),
    (dict(seeds=True), TypeError, "seeds must be a count"),
    (dict(turbine="vestas-v90"), ValueError,
     "unknown turbine 'vestas-v90'"),
    (dict(baseline="pi-zn"), ValueError, "baseline 'pi-zn' is not among"),
    (dict(turbulence_class="Z"), ValueError, "turbulence_class"),
    (dict(metrics=["omega_mea"]), ValueError,
     r"unknown metric\(s\) \['omega_mea'\]"),
    (dict(controllers={"x": ("ip", {"seed": 3})}), ValueError,
     "set by compare itself"),
])
def test_bad_inputs(kw, error, match):
    args = dict(TINY, jobs=1)
    args.update(kw)
    with pytest.raises(error, match=match):
        compare(**args)


def test_without_rainflow_compare_says_how_to_mend(monkeypatch, capsys):
    """rainflow is a core dependency: only a broken install lacks it."""
    monkeypatch.setitem(sys.modules, "rainflow", None)
    with pytest.raises(ImportError, match=r"a dependency of windctl: pip "
                                          r"install rainflow"):
        compare(jobs=1, **TINY)
    assert main(["compare", "--winds", "8", "--seeds", "1"]) == 2
    assert "pip install rainflow" in capsys.readouterr().err


def test_rainflow_is_a_core_dependency():
    import tomllib
    from pathlib import Path
    meta = tomllib.loads((Path(__file__).parents[1] / "pyproject.toml")
                         .read_text(encoding="utf-8"))
    assert any(d.startswith("rainflow") for d in
               meta["project"]["dependencies"])


def test_cli_tiny_grid(tmp_path, capsys):
    out = tmp_path / "runs.csv"
    figs = tmp_path / "figs"
    assert main(["compare", "--controllers", "ip,pi", "--winds", "8:16:8",
                 "--seeds", "2", "--class", "B", "--duration", "20",
                 "--jobs", "2", "--out", str(out), "--figures",
                 str(figs)]) == 0
    text = capsys.readouterr().out
    assert "8 runs on 2 worker process(es), 0 failed" in text
    df = pd.read_csv(out)
    # every number with its unit, name (unit) as run --csv
    assert len(df) == 8 and {"wind (m/s)", "seed", "controller",
                             "tg_del_knm (kN*m)", "omega_mae (rad/s)",
                             "pe_mae_kw (kW)", "error"} <= set(df.columns)
    assert sorted(os.listdir(figs))[0].endswith(".png")


@pytest.mark.parametrize("argv, match", [
    (["--controllers", "baseline,pi-zn"], "no full-envelope form"),
    (["--winds", "10:12:1"], "rated wind speed"),
    (["--turbine", "vestas-v90"], "unknown turbine"),
    (["--paper"], "--paper needs --report"),
    (["--report", "x.md"], "--report is written by --paper, or on a "
                           "structured turbine (--structure drivetrain, "
                           "tower or full"),
    (["--out", "/nonexistent/dir/x.csv"], "does not exist"),
])
def test_cli_errors(argv, match, capsys):
    assert main(["compare", "--seeds", "1", "--duration", "20"] + argv) == 2
    err = capsys.readouterr().err
    assert match in err and "Traceback" not in err


@pytest.fixture(scope="module")
def paper():
    """The paper's comparison, 3 seeds of 120 s: PI better at 7 m/s, iP
    (tau as samples) at 8 and 16."""
    return paper_comparison(seeds=3, duration=120.0, jobs=1, progress=False)


def test_paper_report_numbers_come_from_the_run(tmp_path, paper):
    c = paper
    assert c.info["winds"] == list(PAPER_WINDS)
    assert set(c.info["controllers"]) == set(PAPER_ARMS)
    path = tmp_path / "report.md"
    text = write_paper_report(c, path)
    assert path.read_text(encoding="utf-8") == text
    d = c.paired.query("wind == 7.0 and controller == 'ip' and "
                       "metric == 'omega_mae'").iloc[0]
    assert f"{d['mean_diff']:+.3g} [{d['ci_low']:+.3g}, " in text
    assert "3 seeds (0 … 2)" in text
    # deterministic: the same comparison writes the same text
    assert write_paper_report(c, path) == text
    # no nan printed, honest names, the threshold stated
    import re
    assert not re.search(r"\bnan\b", text.lower())
    assert "generator-torque command" in text and "LSS" not in text
    assert "larger than 1% of the baseline's mean" in text
    assert "exact (Clopper–Pearson)" in text
    assert "## Annual energy" in text
    with pytest.raises(ValueError, match="run paper_comparison"):
        write_paper_report(compare(jobs=1, **TINY), tmp_path / "x.md")


@pytest.fixture(scope="module")
def stall():
    """At 12 m/s (1.1 m/s above rated) the paper's high-wind loop stalls
    the rotor in class B turbulence."""
    return compare(["ip", "pi"], winds=[12.0], seeds=[0, 1],
                   duration=600.0, jobs=1, progress=False)


def test_every_failed_run_is_in_the_table_with_its_error(stall):
    df = stall.table
    assert len(df) == 4 and df["error"].str.contains("omega = -").all()
    for col in FAILURE_COLUMNS:
        assert df[col].notna().all(), col
    r = stall.failures.set_index("controller").loc["ip"]
    assert (r["n_runs"], r["n_failed"], r["rate"]) == (2, 2, 1.0)
    # Clopper-Pearson of 2 / 2: [0.025^(1/2), 1]
    assert_allclose([r["ci_low"], r["ci_high"]], [0.025 ** 0.5, 1.0],
                    rtol=1e-9)
    q = stall.paired_failures.iloc[0]
    assert (q["both_failed"], q["p_value"]) == (2, 1.0)
    s = stall.summary.query("metric == 'omega_mae'")
    assert (s["n"] == 0).all() and (s["n_failed"] == 2).all()


def test_the_rerun_reproduces_the_failure_and_its_energy(stall):
    row = stall.table.query("controller == 'ip' and seed == 1").iloc[0]
    o = ScenarioOptions(wind_mean=12.0, seed=1, duration=600.0)
    rec = run_until_failure("ip", o)            # without the time
    assert rec["error"] == row["error"]
    assert rec["T"][-1] < rec["time"] <= rec["T"][-1] + o.dt
    assert rec["time"] == pytest.approx(row["fail_time_s"])
    facts = explain_failure(rec, o.turbine, o.window)
    for k in FAILURE_COLUMNS:
        assert_allclose(facts[k], row[k], rtol=1e-12)
    # by hand: the energy of P_e over [60, t_fail], and T_g's range
    T, Pe, Tg = rec["T"], rec["Pe"], rec["Tg"]
    m = T >= 60.0
    e = np.sum((Pe[m][1:] + Pe[m][:-1]) / 2 * np.diff(T[m])) / 3.6e6
    assert_allclose(row["fail_energy_kwh"], e, rtol=1e-12)
    assert_allclose(row["fail_pe_mean_kw"], e * 3.6e6 / 540.0 / 1e3,
                    rtol=1e-12)
    assert_allclose([row["fail_tg_min_knm"], row["fail_tg_max_knm"]],
                    [Tg.min() / 1e3, Tg.max() / 1e3], rtol=1e-12)
    assert row["fail_tg_saturated"] == float(Tg.max() >= 0.999 * 162e3)
    assert rec["omega"][-1] < 0.05          # the rotor has stopped


@pytest.mark.parametrize("wind, controller", [(16.0, "ip"), (8.0, "pi")])
def test_the_rerun_is_the_run(wind, controller):
    """On a run that completes, run_until_failure steps the same samples as
    run_scenario on the fast engine."""
    o = ScenarioOptions(wind_mean=wind, seed=1, duration=20.0)
    rec = run_until_failure(controller, o)
    r = run_scenario("turbulent", controller, engine="fast", options=o)
    assert rec["time"] is None and rec["error"] is None
    for k in ("omega", "Tg", "Pe", "Pt"):
        assert_allclose(rec[k], r.response.outputs[k], rtol=1e-13)


@pytest.mark.parametrize("mode", ["energy", "zero", "exclude"])
def test_failed_runs_in_energy_and_aep(stall, mode):
    c = compare(["ip", "pi"], winds=[12.0], seeds=[0, 1], duration=600.0,
                jobs=1, progress=False, failed_runs=mode)
    df = c.table
    pe = c.summary.query("metric == 'pe_mean_kw' and controller == 'ip'"
                         ).iloc[0]
    fill = {"energy": df.query("controller == 'ip'")["fail_pe_mean_kw"],
            "zero": pd.Series([0.0, 0.0])}.get(mode)
    if mode == "exclude":
        assert pe["n"] == 0 and pe["failed_runs"] == "survivors only"
        assert c.aep.set_index("controller").loc["ip", "n_seeds"] == 0
        assert "AEP not computed for ip, pi" in c.format_summary()
        assert "survivors only" in c.format_summary()
    else:
        assert pe["n"] == 2 and pe["n_failed"] == 2
        assert_allclose(pe["mean"], fill.mean(), rtol=1e-12)
        # per-seed AEP by hand: one bin [11.5, 12.5] m/s, V_ave = 10 m/s
        F = [1 - math.exp(-math.pi / 4 * (v / 10.0) ** 2)
             for v in (11.5, 12.5)]
        aep = 8760 * fill.to_numpy() * (F[1] - F[0]) / 1e3
        a = c.aep.set_index("controller").loc["ip"]
        assert_allclose(a["aep_mwh"], aep.mean(), rtol=1e-12)
        assert a["n_seeds"] == 2
    assert c.info["failed_runs"] == mode


def test_a_nonfinite_metric_fails_the_run(monkeypatch):
    real = run_scenario

    def nan_at_seed_1(*args, **kw):
        r = real(*args, **kw)
        if kw["options"].seed == 1:
            r.metrics["omega_mae"] = float("nan")
        return r
    monkeypatch.setattr("windctl.studies.scenarios.run_scenario",
                        nan_at_seed_1)
    c = compare(["ip", "pi"], winds=[8.0], seeds=3, duration=20.0, jobs=1,
                progress=False)
    bad = c.table[c.table["seed"] == 1]
    assert bad["error"].str.startswith("NonFiniteMetric: omega_mae = nan"
                                       ).all()
    assert c.table.loc[c.table["seed"] != 1, "error"].isna().all()
    s = c.summary.query("metric == 'omega_mae'")
    assert (s["n"] == 2).all() and (s["n_failed"] == 1).all()
    f = c.failures.set_index("controller")
    assert (f["n_failed"] == 1).all()
    # the run completed: its energy counts in full
    row = bad.iloc[0]
    assert math.isnan(row["fail_time_s"]) and row["fail_energy_kwh"] > 0


def test_practical_threshold_decides_better(tiny):
    d = tiny.paired.query("wind == 8.0 and metric == 'pe_mean_kw'").iloc[0]
    assert_allclose(d["threshold"], 0.01 * abs(
        tiny.table.query("wind == 8.0 and controller == 'pi'")[
            "pe_mean_kw"].mean()), rtol=1e-12)
    assert d["practical"] == (d["resolved"]
                              and abs(d["mean_diff"]) > d["threshold"])
    big = compare(practical_threshold=10.0, jobs=1, **TINY)
    assert not big.paired["practical"].any()
    assert big.info["practical_threshold"] == 10.0


@pytest.mark.parametrize("kw, error, match", [
    (dict(failed_runs="none"), ValueError,
     "unknown failed_runs 'none'; allowed: 'energy', 'zero', 'exclude'"),
    (dict(failed_runs=0), TypeError, "failed_runs must be one of"),
    (dict(failed_runs=None), TypeError, "failed_runs must be one of"),
    (dict(practical_threshold=-0.01), ValueError,
     "practical_threshold must be non-negative"),
    (dict(practical_threshold=float("nan")), ValueError,
     "practical_threshold must be finite"),
    (dict(practical_threshold="1%"), TypeError,
     "practical_threshold must be a real number"),
])
def test_bad_failure_options(kw, error, match):
    with pytest.raises(error, match=match):
        compare(jobs=1, **TINY, **kw)


@pytest.mark.parametrize("argv, match", [
    (["--failed-runs", "none"], "invalid choice: 'none'"),
    (["--practical-threshold", "-1"], "must be a finite number >= 0"),
    (["--practical-threshold", "nan"], "must be a finite number >= 0"),
])
def test_cli_failure_options_errors(argv, match, capsys):
    with pytest.raises(SystemExit) as info:
        main(["compare", "--seeds", "1", "--duration", "20"] + argv)
    assert info.value.code == 2
    assert match in capsys.readouterr().err


def test_cli_failure_options(tmp_path, capsys):
    assert main(["compare", "--winds", "8", "--seeds", "2", "--duration",
                 "20", "--jobs", "1", "--failed-runs", "exclude",
                 "--practical-threshold", "0.05"]) == 0
    text = capsys.readouterr().out
    assert "survivors only (failed runs excluded)" in text
    assert "|Δ| > 5% of the baseline's mean" in text


# --- the full-envelope loop: any turbine, the baseline controller ---------

NREL = dict(winds=[8, 16], seeds=2, duration=60, turbine="nrel-5mw",
            jobs=1, progress=False)


@pytest.fixture(scope="module")
def nrel():
    return compare(["baseline", "ip", "pi"], **NREL)


def _nrel_wind(seed, wind=16.0, duration=60.0):
    from windctl.studies.scenarios import ScenarioOptions, load_case_wind
    from windctl.model.turbine import load_turbine
    o = ScenarioOptions(turbine=load_turbine("nrel-5mw"), wind_mean=wind,
                        seed=seed, duration=duration)
    return load_case_wind("turbulent", o)


def test_nrel_every_column(nrel):
    df = nrel.table
    assert len(df) == 2 * 2 * 3
    for col in ("wind", "seed", "controller", "preset", "loop", "error",
                *DEFAULT_METRICS, "omega_std", "tg_direction_changes",
                "time_region.3"):
        assert col in df.columns, col
    assert df["error"].isna().all()
    assert df[list(DEFAULT_METRICS)].notna().all().all()
    assert set(df["loop"]) == {"envelope"}
    assert df[["wind", "seed", "controller"]].values.tolist()[:4] == [
        [8.0, 0, "baseline"], [8.0, 0, "ip"], [8.0, 0, "pi"],
        [8.0, 1, "baseline"]]
    assert nrel.baseline == "baseline" and nrel.info["loop"] == "envelope"
    assert df.attrs["units"]["tg_del_knm"] == "kN*m"
    # the NREL 5MW's rated power caps the mean electrical power
    assert (df["pe_mean_kw"] <= 5000.0 + 1e-6).all()


@pytest.mark.parametrize("controller", ["baseline", "ip", "pi"])
def test_nrel_same_seed_same_wind_for_every_controller(nrel, controller):
    """Each controller's row at seed 1 is the envelope run on the seed-1
    wind (by hand: ω error against clip(λ_opt V/R, ω_min, ω_rated)), and
    not the run on the seed-0 wind."""
    from windctl.studies.envelope import run_envelope
    from windctl.model.steady import optimal_tip_speed_ratio
    row = nrel.table.query(f"wind == 16.0 and seed == 1 and "
                           f"controller == '{controller}'").iloc[0]

    def by_hand(seed):
        T, v = _nrel_wind(seed)
        r = run_envelope("turbulent", controller, "nrel-5mw", dt=0.05,
                         duration=60.0, wind=v, engine="fast")
        p = r.turbine
        lam = optimal_tip_speed_ratio(p.pitch_min, p)[0]
        ref = np.clip(lam * v / p.radius, p.omega_min, p.omega_rated)
        s = r.signals
        return (np.mean(np.abs(s["omega"] - ref)), np.mean(s["Pe"]) / 1e3,
                np.mean(s["Pt"]) / 1e3)

    mae, pe, pt = by_hand(1)
    assert row["omega_mae"] == pytest.approx(mae, rel=1e-12)
    assert row["pe_mean_kw"] == pytest.approx(pe, rel=1e-12)
    assert row["pt_mean_kw"] == pytest.approx(pt, rel=1e-12)
    assert row["omega_mae"] != pytest.approx(by_hand(0)[0], rel=1e-6)
    # the wind is the seed's: the same record for any controller
    np.testing.assert_array_equal(_nrel_wind(1)[1], _nrel_wind(1)[1])
    assert not np.allclose(_nrel_wind(0)[1], _nrel_wind(1)[1])


def test_nrel_paired_and_aep_by_hand(nrel):
    df = nrel.table
    a = df[(df["wind"] == 8.0) & (df["controller"] == "ip")].set_index(
        "seed")["omega_mae"]
    b = df[(df["wind"] == 8.0) & (df["controller"] == "baseline")
           ].set_index("seed")["omega_mae"]
    d = nrel.paired.query("wind == 8.0 and controller == 'ip' and "
                          "metric == 'omega_mae'").iloc[0]
    assert d["baseline"] == "baseline"
    assert d["mean_diff"] == pytest.approx((a - b).mean(), rel=1e-12)
    # AEP: bins [4, 12] and [12, 20] m/s of a Rayleigh wind, V_ave = 10 m/s
    F = [1 - math.exp(-math.pi / 4 * (v / 10.0) ** 2) for v in (4, 12, 20)]
    pe = {w: df[(df["wind"] == w) & (df["controller"] == "pi")][
        "pe_mean_kw"].mean() for w in (8.0, 16.0)}
    aep = 8760 * (pe[8.0] * (F[1] - F[0]) + pe[16.0] * (F[2] - F[1])) / 1e3
    row = nrel.aep.set_index("controller").loc["pi"]
    assert row["aep_mwh"] == pytest.approx(aep, rel=1e-9)
    assert "paired differences vs baseline" in nrel.format_summary()


def test_baseline_on_the_paper_turbine_in_a_pool():
    """'baseline' puts the paper turbine in the envelope loop too; a
    process pool gives the same numbers as this process."""
    kw = dict(controllers=["baseline", "ip"], winds=[8.0], seeds=2,
              duration=20.0, progress=False)
    one = compare(jobs=1, **kw)
    assert set(one.table["loop"]) == {"envelope"}
    assert one.table["error"].isna().all()
    pool = compare(jobs=2, **kw)
    pd.testing.assert_frame_equal(pool.table, one.table)


def test_cli_nrel(nrel, tmp_path, capsys):
    out = tmp_path / "x.csv"
    assert main(["compare", "--turbine", "nrel-5mw", "--controllers",
                 "baseline,ip", "--winds", "8,16", "--seeds", "2",
                 "--duration", "60", "--jobs", "1", "--out",
                 str(out)]) == 0
    text = capsys.readouterr().out
    assert "8 runs on 1 worker process(es), 0 failed" in text
    assert "paired differences vs baseline" in text and "AEP" in text
    cli = pd.read_csv(out)
    ref = nrel.table[nrel.table["controller"] != "pi"]
    assert cli["controller"].tolist() == ref["controller"].tolist()
    np.testing.assert_allclose(cli["tg_del_knm (kN*m)"], ref["tg_del_knm"],
                               rtol=1e-12)


def test_compare_takes_a_turbine_file(tmp_path, capsys):
    """--turbine FILE.toml, as the README's usage line shows (was
    "unknown turbine")."""
    from windctl.model.turbines import data_file
    path = tmp_path / "my.toml"
    path.write_text(
        f'name = "my-5mw"\ncp_table = "'
        f'{data_file("Cp_Ct_Cq.NREL5MW.txt")}"\n'
        "radius = 63.0\nrotor_inertia = 43702538.057\npower_rated = 5e6\n"
        "omega_rated = 1.26711\ntorque_max = 4598091.0\npitch_min = 0.0\n"
        "pitch_max = 30.0\nv_cut_in = 3.0\nv_cut_out = 25.0\n"
        "gearbox_ratio = 97.0\n", encoding="utf-8")
    assert main(["compare", "--turbine", str(path), "--controllers",
                 "baseline,ip", "--winds", "8", "--seeds", "1",
                 "--duration", "20", "--jobs", "1"]) == 0
    assert "2 runs on 1 worker process(es), 0 failed" in \
        capsys.readouterr().out
    with pytest.raises(ValueError, match=r"wind = 30 m/s is above the "
                                         r"turbine's cut-out 25 m/s"):
        compare(turbine=str(path), controllers=["baseline"], winds=[30.0],
                seeds=1, jobs=1)


def test_ctrl_c_to_compare_is_one_line_and_130(tmp_path, wait_for_workers):
    """Ctrl-C (twice, as an impatient user) to a running compare: its one
    line, exit 130, no "Exception ignored in <module 'threading'>"
    traceback."""
    import pathlib
    import signal
    import subprocess
    import time
    env = dict(os.environ, PYTHONPATH=str(
        pathlib.Path(__file__).resolve().parents[1]))
    proc = subprocess.Popen(
        [sys.executable, "-m", "windctl.cli", "compare", "--seeds", "30",
         "--jobs", "2"], cwd=tmp_path, env=env, stdout=subprocess.PIPE,
        stderr=subprocess.PIPE, text=True, start_new_session=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    wait_for_workers(proc.pid)
    assert proc.poll() is None
    for _ in range(3):
        try:
            os.killpg(proc.pid, signal.SIGINT)
        except ProcessLookupError:
            break
        time.sleep(0.02)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130
    lines = [x for x in err.replace("\r", "\n").splitlines()
             if x.strip() and not x.startswith("runs:")]
    assert lines == ["windctl compare: error: interrupted"]


def test_single_wind_loops_get_whiskers_within_the_domain():
    import matplotlib.pyplot as plt
    import pandas as pd
    # 8 m/s (low loop) and 16 m/s (high loop): one wind each side of rated;
    # the t interval of 16 m/s reaches below 0
    s = pd.DataFrame({"wind": [8.0, 16.0], "controller": "pi",
                      "metric": "tg_del_knm", "n": [3, 3], "n_failed": 0,
                      "failed_runs": "left out", "mean": [55.0, 0.35],
                      "ci_low": [54.0, -0.2], "ci_high": [56.0, 0.9]})
    ax = plot_comparison(s, "tg_del_knm", v_rated=10.9).axes[0]
    bars = [c for c in ax.containers
            if type(c).__name__ == "ErrorbarContainer"]
    assert len(bars) == 2                  # one per loop, both single winds
    segs = [seg for b in bars for coll in b.lines[2]
            for seg in coll.get_segments()]
    ends = sorted((float(x[0][0]), float(x[0][1]), float(x[1][1]))
                  for x in segs)
    np.testing.assert_allclose(ends, [(8.0, 54.0, 56.0), (16.0, 0.0, 0.9)])
    from matplotlib.collections import PolyCollection
    assert not any(isinstance(c, PolyCollection)   # no band of one point
                   for c in ax.collections)
    plt.close("all")


def test_safety_events_and_flags():
    import pandas as pd
    from windctl.studies.compare import safety_events, safety_note
    t = pd.DataFrame({"wind": [16.0] * 4, "controller": ["ip", "ip", "pi",
                                                          "pi"],
                      "overspeed_events": [2.0, 0.0, np.nan, 0.0],
                      "omega_max_ratio": [1.3, 1.1, np.nan, 1.05],
                      "actuators_realisable": [1.0, 1.0, 0.0, 1.0]})
    s = safety_events(t)
    assert s[["n_runs", "n_overspeed", "n_unrealisable"]].values.tolist() \
        == [[2, 1, 0], [2, 0, 1]]
    np.testing.assert_allclose(s["overspeed_events"], [2.0, 0.0])
    np.testing.assert_allclose(s["omega_max_ratio"], [1.3, 1.05])
    assert safety_note(s, 16.0, "ip") == "overspeeds in 1/2 runs"
    assert safety_note(s, 16.0, "pi") == "actuators unrealisable in 1/2 runs"
    # without the columns (a table of another branch): no event
    s = safety_events(t[["wind", "controller"]])
    assert s["n_overspeed"].sum() == 0 and s["n_unrealisable"].sum() == 0


def test_tiny_comparison_counts_overspeed(tiny):
    s = tiny.safety
    assert set(s.columns) >= {"n_overspeed", "n_unrealisable"}
    # every run's own overspeed metrics, summed by hand
    for _, r in s.iterrows():
        g = tiny.table[(tiny.table["wind"] == r["wind"])
                       & (tiny.table["controller"] == r["controller"])]
        assert r["n_overspeed"] == int((g["overspeed_events"] > 0).sum())
        assert r["omega_max_ratio"] == g["omega_max_ratio"].max()


def test_paper_report_flags_overspeeding_winners(tmp_path, paper):
    import dataclasses
    import re
    c = paper
    t = c.table.copy()
    t.attrs = c.table.attrs
    # every run overspeeds once (a table to test the flags)
    t["overspeed_events"] = 1.0
    flagged = dataclasses.replace(c, table=t)
    text = write_paper_report(flagged, tmp_path / "r.md")
    rows = [line for line in text.splitlines()
            if re.match(r"\| (7|8|9|16|20) \| (omega_mae|pe_mae_kw|"
                        r"pt_mean_kw) \|", line)]
    verdicts = re.findall(r"\*\*(?:iP|PI) better\*\*[^|]*", " ".join(rows))
    assert len(verdicts) >= 3, rows
    for v in verdicts:
        assert "(flagged: " in v and "overspeeds in 3/3 runs" in v, v
    assert "16 m/s `ip` overspeeds in 3/3 runs" in text
    assert "| 16 | high | ip | 3 | 0/3 | 3/3 |" in text
    # the comparison as run: its own counts, by hand from the table
    text = write_paper_report(c, tmp_path / "s.md")
    n = int((c.table.query("wind == 16.0 and controller == 'ip'")
             ["overspeed_events"] > 0).sum())
    assert f"| 16 | high | ip | 3 | 0/3 | {n}/3 |" in text
