"""``--turbine`` on tune and run; the envelope scenarios and report."""

import io
import json

import numpy as np
import pytest

from windctl.cli import main
from windctl.design.schedule import pitch_gain_schedule
from windctl.studies.envelope import run_envelope

TOML = """
name = "my-5mw"
cp_table = "{table}"
radius = 63.0
rotor_inertia = 43702538.057
power_rated = 5e6
omega_rated = 1.26711
torque_max = 4598091.0
pitch_min = 0.0
pitch_max = 30.0
v_cut_in = 3.0
v_cut_out = 25.0
generator_efficiency = 0.944
torque_rate_max = 3.88e6
pitch_rate_max = 10.0
"""


def run(argv):
    out = io.StringIO()
    status = main(argv, out=out)
    return status, out.getvalue()


@pytest.mark.parametrize("wind", [14.0, 20.0])
def test_tune_pole_placement_is_the_constant_torque_schedule(wind):
    status, text = run(["tune", "--turbine", "nrel-5mw", "--loop",
                        "pitch-speed", "--method", "pole-placement",
                        "--zeta", "0.7", "--omega-n", "0.6", "--wind",
                        str(wind), "--lags", "none", "--json"])
    assert status == 0
    data = json.loads(text)
    s = pitch_gain_schedule("nrel-5mw", v=[wind], zeta=0.7, omega_n=0.6,
                            torque_law="constant-torque")
    np.testing.assert_allclose([data["Kp"], data["Ki"]], [s.Kp[0], s.Ki[0]],
                               rtol=1e-12)


@pytest.fixture
def toml_turbine(tmp_path):
    from windctl.model.turbines import data_file
    path = tmp_path / "my5mw.toml"
    path.write_text(TOML.format(
        table=data_file("Cp_Ct_Cq.NREL5MW.txt").replace("\\", "/")))
    return str(path)


@pytest.mark.parametrize("turbine", ["paper-600kw", "nrel-5mw", "toml"])
@pytest.mark.parametrize("controller", ["baseline", "ip", "pi"])
def test_run_envelope_scenario(turbine, controller, toml_turbine, tmp_path):
    name = toml_turbine if turbine == "toml" else turbine
    csv = tmp_path / "out.csv"
    png = tmp_path / "out.png"
    status, text = run(["run", "rated-crossing", "--turbine", name,
                        "--controller", controller, "--csv", str(csv),
                        "--plot", str(png), "--duration", "40",
                        "--engine", "fast" if turbine == "toml" else "control"])
    assert status == 0, text
    assert png.stat().st_size > 10000
    assert f"rated-crossing with {controller}" in text
    assert "energy_mwh" in text and "time in regions" in text
    head = csv.read_text().splitlines()[0]
    assert head.startswith("time (s),v (m/s),omega (rad/s),omega_ref (rad/s),"
                           "Pe (W)")


def test_run_envelope_domain_error_is_one_line(capsys):
    # python-control; a 100 s run (steps each 20 s) leaves the rotor
    # table's lambda range at t = 62.7 s
    status, _ = run(["run", "gust-step", "--turbine", "nrel-5mw",
                     "--controller", "ip", "--duration", "100"])
    assert status == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("windctl run: error: block 'turbine': lambda = ")
    assert "\n" not in err


def test_envelope_dt_too_coarse_is_refused_before_any_run(capsys):
    """It came after the baseline's runs, naming an IPParams field."""
    status, text = run(["envelope", "--dt", "10", "--report", "-"])
    assert status == 2 and text == ""
    assert capsys.readouterr().err == (
        "windctl envelope: error: --dt 10 s is too coarse for the 'ip (tau "
        "2 s)' controller on paper-600kw: the window (2 s) must span at "
        "least two samples of dt = 10 s\n")


def test_run_paper_scenario_takes_a_turbine(capsys):
    status, text = run(["run", "low-wind", "--controller", "pi", "--turbine",
                        "paper-600kw", "--engine", "fast"])
    assert status == 0
    ref_status, ref = run(["run", "low-wind", "--controller", "pi",
                           "--engine", "fast"])
    assert text == ref


def test_envelope_report_is_deterministic(tmp_path):
    a, b = tmp_path / "a.md", tmp_path / "b.md"
    js = tmp_path / "m.json"
    for path in (a, b):
        status, text = run(["envelope", "--turbine", "nrel-5mw", "--report",
                            str(path), "--json", str(js)])
        assert status == 0 and "report written" in text
    assert a.read_text() == b.read_text()
    body = a.read_text()
    assert "## nrel-5mw, envelope-ramp" in body
    # the baseline's energy (MWh) is the trapezoid of its P_e on the ramp
    r = run_envelope("envelope-ramp", "baseline", "nrel-5mw", engine="fast")
    energy = np.trapezoid(r.signals["Pe"], r.T) / 3.6e9
    assert f"| baseline | {energy:.4f} |" in body
    doc = json.loads(js.read_text())
    rows = doc["runs"]
    # the runs flagged, counted from their metrics
    n = sum(r.get("overspeed_events", 0) > 0
            or r.get("actuators_realisable", 1.0) == 0.0 for r in rows)
    assert f"(18 runs, {n} flagged: overspeed or unrealisable " \
        "actuators)" in text and n > 0
    assert len(rows) == 18
    assert sum("error" in r for r in rows) == 1    # ip, gust-step
    units = doc["units"]
    assert {k for r in rows for k in r} <= set(units)
    assert (units["energy_mwh"], units["omega_max"], units["overspeed_events"],
            units["overspeed_time_s"], units["omega_max_ratio"],
            units["omega_overspeed"]) == ("MWh", "rad/s", "count", "s", "-",
                                          "rad/s")
    assert {r["turbine"] for r in rows} == {"nrel-5mw"}


def test_envelope_out_runs_each_run_once_and_draws_those(tmp_path,
                                                         monkeypatch):
    import windctl.cli.studies
    import windctl.report.envelope
    import windctl.studies.envelope

    made, drawn = [], []
    real_run = windctl.report.envelope.run_envelope
    real_plot = windctl.cli.studies.plot_envelope

    def counted_run(*args, **kwargs):
        made.append(real_run(*args, **kwargs))
        return made[-1]

    def recorded_plot(results, title=None):
        drawn.append((title, dict(results)))
        return real_plot(results, title)

    for module in (windctl.report.envelope, windctl.studies.envelope):
        monkeypatch.setattr(module, "run_envelope", counted_run)
    monkeypatch.setattr(windctl.cli.studies, "plot_envelope", recorded_plot)
    out = tmp_path / "figs"
    status, text = run(["envelope", "--turbine", "paper-600kw", "--report",
                        str(tmp_path / "e.md"), "--out", str(out)])
    assert status == 0
    assert "report written to" in text and "(18 runs" in text
    assert sorted(p.name for p in out.iterdir()) == [
        "paper-600kw-envelope-ramp.png", "paper-600kw-gust-step.png",
        "paper-600kw-rated-crossing.png"]
    assert len(made) == 18               # 3 scenarios x 6 variants, once
    assert [t for t, _ in drawn] == [f"paper-600kw, {s}" for s in (
        "envelope-ramp", "rated-crossing", "gust-step")]
    figured = [r for _, runs in drawn for r in runs.values()]
    assert len(figured) == 18
    assert all(any(r is m for m in made) for r in figured)   # the same runs


def test_envelope_report_names_the_turbine_by_its_name(toml_turbine):
    from windctl.report.envelope import envelope_comparison, envelope_markdown
    rows = envelope_comparison(turbines=[toml_turbine],
                               scenarios=("gust-step",),
                               variants=["baseline"])
    assert [r["turbine"] for r in rows] == ["my-5mw"]
    text = envelope_markdown(rows)
    assert "## my-5mw, gust-step" in text and "my5mw.toml" not in text
    # the turbine's own overspeed limit: 1.2 x 1.26711 rad/s
    assert "Overspeed safety limit 1.521 rad/s." in text


def _rows(turbine, scenario, labels, duration):
    """Envelope rows (as :func:`envelope_comparison` makes them) of short
    runs, and the runs."""
    rows, runs = [], []
    for label in labels:
        r = run_envelope(scenario, label, turbine, duration=duration,
                         engine="fast")
        rows.append(dict(turbine=turbine.name, scenario=scenario,
                         controller=label, duration=duration,
                         omega_overspeed=turbine.omega_overspeed,
                         **r.metrics))
        runs.append(r)
    return rows, runs


def test_envelope_markdown_on_a_structured_turbine_shows_the_load_dels():
    import dataclasses

    import rainflow

    from windctl.model.turbine import load_turbine
    from windctl.report.envelope import envelope_markdown
    rigid_p = load_turbine("nrel-5mw")
    p = dataclasses.replace(rigid_p, structure="full")
    labels = ["baseline", "pi"]
    rows, runs = _rows(p, "gust-step", labels, 60.0)
    rigid, _ = _rows(rigid_p, "gust-step", labels, 60.0)
    text = envelope_markdown(rows, rigid=rigid, command="windctl envelope "
                             "--turbine nrel-5mw --structure full")
    assert text.startswith("# The whole envelope")
    assert "Generated by `windctl envelope --turbine nrel-5mw --structure " \
        "full` (fast engine" in text
    assert "| shaft DEL (kN m) | tower-base DEL (MN m) | regions (s) |" in text
    assert "Woehler exponent m = 4 (steel), N_eq = 1 Hz x the duration" in text
    # the DELs from the rainflow package on the runs' signals, m = 4,
    # N_eq = 1 Hz x 60 s
    dels = {}
    for label, r in zip(labels, runs):
        for key, name, scale in (("T_lss", "shaft", 1e-3),
                                 ("M_tower_base", "tower", 1e-6)):
            c = np.array([(rng, n) for rng, _, n, _, _ in
                          rainflow.extract_cycles(r.signals[key])])
            dels[label, name] = scale * (np.sum(c[:, 1] * c[:, 0] ** 4)
                                         / 60.0) ** 0.25
        assert f"| {dels[label, 'shaft']:.1f} | " \
            f"{dels[label, 'tower']:.2f} |" in text
    clean = [lab for lab, r in zip(labels, rows)
             if r["overspeed_events"] == 0 and r["actuators_realisable"]]
    assert clean
    shaft = min(clean, key=lambda lab: dels[lab, "shaft"])
    assert f"Least shaft DEL among the unflagged runs: {shaft} " \
        f"({dels[shaft, 'shaft']:.1f} kN m" in text
    assert "Against the rigid turbine: the rigid turbine's least pitch " \
        "travel, " in text
    assert "the unflagged runs' shaft-DEL ranking is" in text
    # without the DELs (the rigid rows), no load column nor sentence
    plain = envelope_markdown(rigid)
    assert "shaft DEL" not in plain and "Loads (structured" not in plain


def test_envelope_structure_refuses_the_paper_turbine(capsys):
    status, text = run(["envelope", "--structure", "full", "--report", "-"])
    assert status == 2 and text == ""
    err = capsys.readouterr().err
    assert err.startswith("windctl envelope: error: --structure full on "
                          "paper-600kw: structure 'full': a Ct table missing")
    assert err.count("\n") == 1
