"""The reproduction tables and report, and ``windctl reproduce``."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from windctl.report.reproduction import (PAPER_TABLES, PAPER_TABLE_NUMBERS, format_tables,
                            report_text, reproduce, write_report)

ROOT = Path(__file__).resolve().parents[1]

#: Engine the committed-report test runs the scenarios with: "control"
#: (python-control, ≈ 2–5 min for every run on 2 cores, so the test is
#: marked slow and runs only with WINDCTL_SLOW=1) or "fast" (seconds).
ENGINE = "fast"

METRICS = dict(omega_mae=0.3, omega_std=0.4, omega_rms=0.4, omega_mean=4.6,
               pt_mean_kw=270.0, pe_mean_kw=600.0, pe_mae_kw=30.0,
               pe_std_kw=40.0, pe_rms_kw=40.0, tg_saturation=0.0,
               beta_saturation=0.0, tg_travel_knm=1.0, beta_travel_deg=1.0,
               tg_cmd_min_knm=130.0, tg_cmd_max_knm=131.0,
               tg_cmd_mean_knm=130.5, tg_min_knm=130.0, tg_max_knm=131.0,
               beta_mean_deg=21.0, omega_rate_rms=0.1, pe_rate_rms_kw=13.0,
               window=[60.0, 600.0])


def fake_results(window=(60.0, 600.0), duration=600.0):
    base = dict(METRICS, window=list(window))
    worse = {k: (2 * v if isinstance(v, float) else v)
             for k, v in base.items()}
    res = {s: {"ip": dict(base), "pi": dict(worse)}
           for s in ("low-wind", "high-wind")}
    for s in ("fault-efficiency", "fault-bias"):
        res[s] = {c: dict(m, before=dict(m), after=dict(m))
                  for c, m in (("ip", base), ("pi", worse))}
    res["extra-rows"], res["runs"] = [], []
    res["settings"] = dict(duration=duration, fault_time=duration / 2,
                           window=list(window))
    return res


def test_table_numbers_are_the_papers():
    # the LaTeX source numbers its tables I–IX in this order
    assert PAPER_TABLE_NUMBERS == {
        "low-wind": {"metrics": "VI", "ip": "IV", "pi": "V"},
        "high-wind": {"metrics": "IX", "ip": "VII", "pi": "VIII"}}


def test_tables_show_paper_and_windctl_values():
    text = format_tables(fake_results())
    lines = text.splitlines()
    assert lines[0] == ("Table VI (low-wind; windctl t in [60, 600] s, "
                        "paper t in [60, 600] s)")
    assert "Not comparable" not in text
    row = next(x for x in lines if x.startswith("ω MAE") and "0.430" in x)
    assert row.split()[3:7] == ["0.430", "0.300", "0.610", "0.600"]
    # lower error wins; higher mean power wins
    assert row.split()[-1] == "iP"
    pt = next(x for x in lines if x.startswith("mean P_t"))
    assert pt.split()[-1] == "PI"          # 540 kW (PI) beats 270 kW
    assert len(PAPER_TABLES["high-wind"]) == 4


def test_short_runs_show_their_window_and_say_not_comparable():
    text = format_tables(fake_results((2.0, 20.0), 20.0), markdown=True)
    assert text.splitlines()[0] == (
        "**Not comparable with the paper: runs of 20 s with metrics over "
        "t in [2, 20] s (the paper: 600 s, t in [60, 600] s).**")
    assert "### Table IX (high-wind; windctl t in [2, 20] s, paper t in " \
        "[60, 600] s)" in text
    assert "[60, 600] s)" in text and "windctl t in [60" not in text


def test_report_counts_rows_won(tmp_path):
    path = tmp_path / "r.md"
    write_report(fake_results(), path)
    text = path.read_text()
    assert "better on 6 of 7 rows of Tables VI and IX" in text
    assert "| before | fault-bias | ip |" in text
    assert "Table IV" not in text.split("## The paper's gains")[0]


@pytest.mark.parametrize("sat, cmd_max, expect", [
    (0.0, 148.0, "never reaches the 162 kN·m limit, so the limit does not "
                 "explain this shortfall"),
    (0.9, 162.0, "at the 162 kN·m limit 90 % of the time after the fault; "
                 "P_rated at the mean ω 4.600 rad/s needs 180.4 kN·m, so "
                 "the torque limit explains the shortfall"),
])
def test_fault_shortfall_explained_by_what_happened(sat, cmd_max, expect):
    res = fake_results()
    after = res["fault-bias"]["ip"]["after"]
    after.update(tg_saturation=sat, tg_cmd_max_knm=cmd_max,
                 pe_mean_kw=416.2, omega_mean=4.6)
    text = report_text(res)
    line = next(x for x in text.splitlines()
                if x.startswith("* **fault-bias, ip:**"))
    # 600 kW / 4.6 rad/s + 50 kN·m = 180.43 kN·m; 600 − 416.2 = 183.8 kW
    assert "mean P_e 416.2 kW after the fault, 183.8 kW short" in line
    assert expect in line


def test_literal_signs_sentence_uses_the_extra_row():
    res = fake_results()
    lit = dict(METRICS, omega_mae=0.687, tg_saturation=0.922)
    res["extra-rows"] = [dict(label="ip-signs-literal", scenario="low-wind",
                              controller="ip", overrides={}, metrics=lit)]
    text = report_text(res)
    assert ("the low-wind speed loop stays bounded but degrades: ω MAE "
            "0.687 rad/s (against 0.300) and the torque command at a limit "
            "92 % of the time") in text
    assert "run away" not in text


def test_zn_ratios_computed_from_the_gains():
    from windctl.studies.scenarios import paper_pi_params, zn_pi_params
    ratios = []
    for scen in ("low-wind", "high-wind"):
        paper, zn = paper_pi_params(scen), zn_pi_params(scen)
        for name in paper:
            ratios += [abs(zn[name].Kp / paper[name].Kp),
                       abs(zn[name].Ki / paper[name].Ki)]
    res = fake_results()
    for s in ("low-wind", "high-wind"):
        res[s]["pi-zn"] = dict(res[s]["pi"])
    text = report_text(res)
    assert (f"The Z–N gains are {min(ratios):.3g}× to {max(ratios):.3g}× "
            "the paper's PI gains") in text
    assert "10² to 10⁴" not in text


def _cli(args, cwd, **kw):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.Popen([sys.executable, "-m", "windctl.cli", *args],
                            cwd=cwd, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, **kw)


def test_reproduce_writes_only_under_out_with_progress(tmp_path,
                                                      monkeypatch, capsys):
    import io
    from windctl.cli import main
    monkeypatch.chdir(tmp_path)
    stdout = io.StringIO()
    # on the fast engine: reproduce passes --engine to run_scenario, whose
    # python-control path tests/test_engine.py checks sample by sample
    status = main(["reproduce", "--no-extras", "--duration", "20",
                   "--engine", "fast", "--json", "m.json"], out=stdout)
    out, err = stdout.getvalue(), capsys.readouterr().err
    assert status == 0, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.json",
                                                          "windctl-out"]
    out_dir = tmp_path / "windctl-out"
    assert sorted(p.name for p in out_dir.iterdir()) == [
        "figures", "reproduction.md"]
    figs = sorted(p.name for p in (out_dir / "figures").iterdir())
    assert len(figs) == 12 and "low-wind_ip.png" in figs
    assert "Table VI (" in out and "Table IX (" in out
    data = json.loads((tmp_path / "m.json").read_text())
    for scen in ("low-wind", "high-wind", "fault-efficiency", "fault-bias"):
        assert set(data[scen]) == {"ip", "pi", "pi-zn"}
        assert {"omega_mae", "omega_std", "pt_mean_kw"} <= set(
            data[scen]["ip"])
    assert {"pe_mae_kw", "pe_std_kw"} <= set(data["high-wind"]["pi"])
    assert "before" in data["fault-bias"]["ip"]
    md = (out_dir / "reproduction.md").read_text()
    assert "## Conventions and why" in md and "Ziegler" in md
    lines = err.splitlines()
    # a first line at once (the first run takes ~50 s on python-control),
    # then one per finished run; no warning
    assert lines[0] == ("windctl reproduce: starting on 2 worker process(es), "
                        "engine fast (the realisable reading on fast); one "
                        "line per finished run")
    assert len(lines) == 25        # 12 runs in each actuator reading
    assert lines[-1].startswith("windctl reproduce: [24/24] ")
    assert all(x.endswith(" s") for x in lines[1:])
    assert "Not comparable with the paper: runs of 20 s" in out


@pytest.mark.parametrize("args, match", [
    (["--report", "r.txt"], "--report 'r.txt': the extension must be .md"),
    (["--json", "m.csv"], "--json 'm.csv': the extension must be .json"),
    (["--out", "afile"], "--out 'afile' is a file, not a folder"),
])
def test_reproduce_checks_paths_before_running(tmp_path, args, match,
                                               monkeypatch, capsys):
    import windctl.cli.runs
    from windctl.cli import main

    def no_run(*a, **k):
        raise AssertionError("the runs started before the paths were checked")

    monkeypatch.setattr(windctl.cli.runs, "reproduce", no_run)
    (tmp_path / "afile").write_text("x")
    monkeypatch.chdir(tmp_path)
    assert main(["reproduce", *args]) == 2
    captured = capsys.readouterr()
    assert captured.err.strip() == f"windctl reproduce: error: {match}"
    assert captured.out == ""
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile"]


@pytest.mark.parametrize("args, match", [
    (["--plot", "fig.jpg"], "--plot 'fig.jpg': the extension must be .pdf or .png"),
    (["--csv", "sub"], "--csv 'sub': the extension must be .csv"),
    (["--csv", "afile/x.csv"], "--csv 'afile/x.csv': "),
])
def test_run_checks_output_paths_before_running(tmp_path, args, match,
                                                monkeypatch, capsys):
    import windctl.studies.scenarios
    from windctl.cli import main

    def no_run(*a, **k):
        raise AssertionError("the run started before the paths were checked")

    monkeypatch.setattr(windctl.studies.scenarios, "run_scenario", no_run)
    (tmp_path / "afile").write_text("x")
    monkeypatch.chdir(tmp_path)
    assert main(["run", "low-wind", *args]) == 2
    assert capsys.readouterr().err.startswith(
        f"windctl run: error: {match}")


def _alive(pid):
    try:
        state = Path(f"/proc/{pid}/stat").read_text().split(")")[-1].split()
    except OSError:
        return False
    return state[0] != "Z"


@pytest.mark.skipif(not Path("/proc/self/task").exists(),
                    reason="needs /proc to find the worker processes")
def test_ctrl_c_exits_130_and_stops_the_workers(tmp_path, wait_for_workers):
    # SIGINT at its default in the command, even where pytest was started
    # with it ignored (a background job of a shell)
    proc = _cli(["reproduce", "--jobs", "2", "--out", "o"], tmp_path,
                preexec_fn=lambda: signal.signal(signal.SIGINT,
                                                 signal.SIG_DFL))
    # the pool's two workers, given 1 s to start their runs
    workers = wait_for_workers(proc.pid, settle=1.0)
    assert len(workers) >= 2, "the worker processes did not start"
    proc.send_signal(signal.SIGINT)       # the parent alone
    _, err = proc.communicate(timeout=20)
    assert proc.returncode == 130
    assert "windctl reproduce: error: interrupted" in err
    assert "Traceback" not in err
    deadline = time.monotonic() + 5
    while time.monotonic() < deadline and any(map(_alive, workers)):
        time.sleep(0.1)
    assert not any(map(_alive, workers))


def _tables(text):
    return [line for line in text.splitlines() if line.startswith("|")
            or line.startswith("### ") or line.startswith("**Not")]


@pytest.mark.slow
@pytest.mark.skipif(ENGINE == "control" and not os.environ.get(
    "WINDCTL_SLOW"), reason="every 600 s run on python-control (minutes): "
    "set WINDCTL_SLOW=1")
def test_committed_report_tables_come_from_the_committed_code():
    committed = (ROOT / "docs" / "reproduction.md").read_text(
        encoding="utf-8")
    results = reproduce(figures=False, jobs=2,
                        engine=ENGINE)
    fresh = report_text(results, os.path.join("windctl-out", "figures"))
    assert _tables(committed) == _tables(fresh)


@pytest.mark.parametrize("jobs, error, match", [
    (0, ValueError, "jobs must be >= 1, got 0"),
    (-3, ValueError, "jobs must be >= 1, got -3"),
    (1.5, TypeError, "jobs must be an integer, got 1.5"),
    ("2", TypeError, "jobs must be an integer, got '2'"),
])
def test_reproduce_refuses_bad_jobs(jobs, error, match, tmp_path):
    from windctl.report.reproduction import reproduce
    with pytest.raises(error, match=match):
        reproduce(str(tmp_path), jobs=jobs)
    assert not any(tmp_path.iterdir())          # refused before any work


def _with_realisable(res):
    """fake_results with a realisable reading: the PI of the literal
    reading demands 40 deg/s (unrealisable), the realisable PI 10 deg/s
    at its limit 5 % of the time (realisable), with a 10 % worse ω MAE."""
    ok = dict(pitch_rate_demand_max=1.0, torque_rate_demand_max_knm=2.0,
              pitch_rate_limited=0.0, torque_rate_limited=0.0,
              actuators_realisable=1.0)
    bad = dict(ok, pitch_rate_demand_max=40.0, pitch_rate_limited=0.3,
               actuators_realisable=0.0)
    limited = dict(ok, pitch_rate_demand_max=10.0, pitch_rate_limited=0.05)
    res["realisable"] = {}
    for s in ("low-wind", "high-wind", "fault-efficiency", "fault-bias"):
        res[s]["ip"].update(ok)
        res[s]["pi"].update(bad)
        res["realisable"][s] = {
            "ip": dict(res[s]["ip"]),
            "pi": dict(res[s]["pi"], **limited,
                       omega_mae=1.1 * res[s]["pi"]["omega_mae"])}
    return res


def test_tables_flag_unrealisable_runs_beside_the_realisable_reading():
    text = format_tables(_with_realisable(fake_results()))
    lines = text.splitlines()
    assert lines[1].split() == [
        "metric", "paper", "iP", "windctl", "iP", "iP", "realisable",
        "paper", "PI", "windctl", "PI", "PI", "realisable", "better",
        "(windctl", "iP", "vs", "PI)", "better,", "realisable"]
    row = next(x for x in lines if x.startswith("ω MAE") and "0.430" in x)
    # the literal PI (0.600) is marked, its realisable run (0.660) is not
    assert row.split()[4:10] == ["0.300", "0.300", "0.610", "0.600†",
                                 "0.660", "iP"]
    demand = next(x for x in lines if x.startswith("largest β rate"))
    assert demand.split()[4:] == ["–", "1.000", "1.000", "–", "40.0",
                                  "10.0"]
    flag = next(x for x in lines if x.startswith("actuators realisable"))
    assert flag.split()[2:] == ["–", "yes", "yes", "–", "no†", "yes"]
    limited = next(x for x in lines if x.startswith("at a rate limit"))
    assert "30 % / 0 %" in limited and "5 % / 0 %" in limited
    assert text.rstrip().splitlines()[-1].startswith(
        "† the run's actuator demands are not realisable")
    assert "10 deg/s pitch, 120 kN·m/s torque" in text


def test_tables_mark_overspeeding_runs():
    """A run whose rotor crossed the overspeed limit is marked in every
    cell of its column, its events and peak are rows, and a note and the
    report's paragraph name it."""
    res = fake_results()
    res["high-wind"]["pi"].update(overspeed_events=2.0, omega_max_ratio=1.3)
    res["high-wind"]["ip"].update(overspeed_events=0.0, omega_max_ratio=1.1)
    text = format_tables(res)
    lines = text.splitlines()
    # Table IX (high wind), the last of each row
    row = [x for x in lines if x.startswith("overspeed events")][-1]
    assert row.split()[2:] == ["–", "0", "–", "2‡"]
    row = [x for x in lines if x.startswith("highest ω / ω_rated")][-1]
    assert row.split()[-2:] == ["–", "1.300"]
    mae = [x for x in lines if x.startswith("ω MAE")][-1]   # Table IX
    assert mae.split()[6].endswith("‡") and not mae.split()[4].endswith("‡")
    assert text.rstrip().splitlines()[-1].startswith(
        "‡ the run's rotor crossed the turbine's overspeed safety limit")
    report = report_text(res)
    assert ("high-wind `pi` (2 event(s), peak 1.300 ω_rated)" in report)


def test_report_gives_what_the_limits_cost():
    text = report_text(_with_realisable(fake_results()))
    assert "low-wind `pi` +10 %" in text and "low-wind `ip` +0 %" in text
    assert ("Realisable: 4 of the 8 runs of the literal reading, 8 of the 8 "
            "of the realisable one.") in text
    assert "heads Tables VI and IX" in text
    assert "| high-wind | pi | paper | 0.600 |" in text
