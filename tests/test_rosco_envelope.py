"""``rosco`` as a whole-envelope controller: ROSCO's compiled library with
the DISCON.IN that fits the turbine, in the one engine seam
(:class:`windctl.sim.loops.Loop`, both engines), ``windctl run --wind
FILE``, and ROSCO's own one-mass simulation of the same wind.

The tests that need ROSCO skip when the ``rosco`` package is not
installed (``pip install --no-deps rosco``)."""

import io
import math
import os
import re

import numpy as np
import pytest

from windctl.cli import main
from windctl.control import discon
from windctl.control.discon import (DisconControl, check_discon_turbine,
                                    rosco_control,
                                    rosco_discon_in)
from windctl.model.turbine import load_turbine
from windctl.sim.loops import ENVELOPE_SIGNALS, Loop, envelope_start
from windctl.sim.result import ScenarioResult
from windctl.sim.run import simulate
from windctl.studies.envelope import (ENVELOPE_CONTROLLERS, envelope_control,
                                      run_envelope)
from windctl.wind import wind_file_series


#: ROSCO's library: skipped without the rosco package (conftest.py)
needs_rosco = pytest.mark.rosco

DT = 0.05


@pytest.fixture(scope="module")
def nrel5mw():
    return load_turbine("nrel-5mw")


@pytest.fixture(scope="module")
def wind_csv(tmp_path_factory):
    """A short turbulent wind around rated, as ``windctl wind`` writes it
    (columns time, v)."""
    t = DT * np.arange(1201)                        # 60 s
    v = 12.0 + 2.0 * np.sin(2 * np.pi * t / 30.0) + 0.8 * np.sin(
        2 * np.pi * t / 7.0)
    path = tmp_path_factory.mktemp("wind") / "wind.csv"
    with open(path, "w") as fh:
        fh.write("time,v\n")
        for a, b in zip(t, v):
            fh.write(f"{a:.10g},{b:.10g}\n")
    return path


def run(argv):
    out = io.StringIO()
    status = main(argv, out=out)
    return status, out.getvalue()


# ------------------------------------------------------------- the name

def test_rosco_is_an_envelope_controller():
    assert "rosco" in ENVELOPE_CONTROLLERS


def test_without_rosco_says_what_to_install(monkeypatch, capsys):
    monkeypatch.setitem(__import__("sys").modules, "rosco", None)
    with pytest.raises(ModuleNotFoundError, match="pip install --no-deps "
                       "rosco"):
        envelope_control("rosco", "nrel-5mw")
    status, _ = run(["run", "gust-step", "--turbine", "nrel-5mw",
                     "--controller", "rosco", "--duration", "10"])
    err = capsys.readouterr().err
    assert status == 1 and err.count("\n") == 1
    assert "pip install --no-deps rosco" in err


@needs_rosco
def test_no_discon_in_of_roscos_fits_the_turbine(capsys):
    # rosco_control takes ROSCO's files only; the envelope's "rosco" then
    # writes windctl's own (tests/test_discon_in.py)
    with pytest.raises(ValueError, match="no DISCON.IN fits turbine "
                       "'paper-600kw'.*write_discon_in"):
        rosco_control("paper-600kw")
    c = envelope_control("rosco", "paper-600kw")
    assert c.writer is not None and c.example is None


@needs_rosco
def test_rosco_uses_a_scratch_copy_of_its_own_discon_in(nrel5mw):
    c = rosco_control(nrel5mw)
    assert c.example == "NREL-5MW" and c.name == "rosco"
    lib = c.open(DT)
    try:
        source = os.path.join(discon.rosco_test_case("NREL-5MW"),
                              "DISCON.IN")
        assert lib.infile != source
        assert os.path.isabs(lib.values["PerfFileName"])
        assert lib.values["LoggingLevel"] == 0
        scratch = os.path.dirname(lib.infile)
    finally:
        lib.close()
    del lib
    import gc
    gc.collect()
    assert not os.path.exists(scratch)           # removed with the library


@needs_rosco
@pytest.mark.parametrize("change, match", [
    (dict(WE_BladeRadius=70.0), r"rotor radius is 70 m \(WE_BladeRadius\), "
                                r"the turbine's 63 m"),
    (dict(WE_GearboxRatio=1.0), r"rated rotor speed is 122\.91 rad/s"),
    (dict(PC_RefSpd=100.0), r"rated rotor speed is 1\.03093 rad/s "
                            r"\(PC_RefSpd\), the turbine's 1\.26711"),
])
def test_discon_in_for_another_turbine(tmp_path, nrel5mw, change, match):
    infile = rosco_discon_in(tmp_path, **change)
    with pytest.raises(ValueError, match="DISCON.IN .* is not for turbine "
                       "'nrel-5mw': its " + match):
        rosco_control(nrel5mw, infile=infile)


def test_check_discon_turbine_names_a_missing_value(nrel5mw):
    with pytest.raises(ValueError, match="it has no WE_BladeRadius"):
        check_discon_turbine({"PC_RefSpd": 122.9, "WE_GearboxRatio": 97.0},
                             nrel5mw)


@needs_rosco
def test_missing_library(nrel5mw, tmp_path):
    with pytest.raises(FileNotFoundError, match="controller library .*nope"
                       r"\.so' does not exist"):
        DisconControl(nrel5mw, tmp_path / "nope.so", example="NREL-5MW")


# ------------------------------------------------------------- the seam

@needs_rosco
def test_both_engines_give_the_same_samples(nrel5mw):
    T = DT * np.arange(801)
    v = np.where(T < 15, 10.0, 15.0) + 0.5 * np.sin(T)
    loop = Loop("envelope", {"envelope": rosco_control(nrel5mw)}, nrel5mw,
                DT)
    a = simulate(loop, T, v, engine="control")
    b = simulate(loop, T, v, engine="fast")
    assert a.output_labels == b.output_labels == list(ENVELOPE_SIGNALS)
    np.testing.assert_allclose(b.outputs, a.outputs, rtol=1e-13, atol=0)
    assert a.outputs[ENVELOPE_SIGNALS.index("mode"), -1] == 1.0


@needs_rosco
def test_run_envelope_with_rosco_is_a_scenario_result(nrel5mw):
    r = run_envelope("gust-step", "rosco", nrel5mw, engine="fast",
                     duration=60.0)
    b = run_envelope("gust-step", "baseline", nrel5mw, engine="fast",
                     duration=60.0)
    assert isinstance(r, ScenarioResult) and r.controller == "rosco"
    assert set(r.metrics) == set(b.metrics)
    assert set(ENVELOPE_SIGNALS) <= set(r.signals)
    # the start is windctl's steady point of the first wind sample
    w0, tg0, b0 = envelope_start(r.control, r.v[0])
    assert r.signals["omega"][0] == w0 and r.signals["Tg"][0] == tg0
    assert r.metrics["time_region"]["3"] > 0 and r.metrics["energy_mwh"] > 0


# ------------------------------------------------------------- --wind FILE

@pytest.mark.parametrize("controller", ["baseline", "ip", "pi", pytest.param(
    "rosco", marks=needs_rosco)])
def test_run_wind_file(wind_csv, tmp_path, controller):
    out = tmp_path / "out.csv"
    status, text = run(["run", "--wind", str(wind_csv), "--turbine",
                        "nrel-5mw", "--controller", controller, "--csv",
                        str(out), "--engine", "fast"])
    assert status == 0, text
    assert f"wind.csv with {controller} on nrel-5mw" in text
    with open(out) as fh:
        header = fh.readline().strip().split(",")
    assert header[:3] == ["time (s)", "v (m/s)", "omega (rad/s)"]
    assert "beta (deg)" in header and "Pe (W)" in header
    data = np.loadtxt(out, delimiter=",", skiprows=1)
    T, v = wind_file_series(wind_csv, DT)
    np.testing.assert_allclose(data[:, 0], T)
    np.testing.assert_allclose(data[:, 1], v, rtol=1e-9)
    w0, _, _ = envelope_start(envelope_control("baseline", "nrel-5mw"), v[0])
    assert data[0, 2] == pytest.approx(w0, rel=1e-9)   # steady start


def test_run_turbsim_hh_file(tmp_path):
    t = np.arange(0.0, 30.01, 0.5)
    path = tmp_path / "inflow.hh"
    with open(path, "w") as fh:
        fh.write("! Time HorSpd WndDir VerSpd HorShr VerShr LnVShr GstSpd\n")
        for a in t:
            fh.write(f"{a:g} {9.0 + 0.1 * a:g} 0 0 0 0.14 0 0.5\n")
    status, text = run(["run", "--wind", str(path), "--turbine", "nrel-5mw",
                        "--engine", "fast"])
    assert status == 0 and "inflow.hh with baseline" in text


@pytest.mark.parametrize("content, match, code", [
    (None, "no such wind file", 1),
    ("time,speed\n0,8\n1,9\n", "no column 'v' in the header", 2),
    ("time,v\n0,8\n1,abc\n", "line 3 .*'abc' is not a finite number", 2),
    ("time,v\n0,8\n0,9\n", "must strictly increase", 2),
    ("time,v\n0,8\n0.2,9\n", "a run needs at least 10 samples", 2),
])
def test_bad_wind_file(tmp_path, capsys, content, match, code):
    path = tmp_path / "w.csv"
    if content is not None:
        path.write_text(content)
    status, _ = run(["run", "--wind", str(path), "--turbine", "nrel-5mw"])
    err = capsys.readouterr().err
    assert status == code and err.count("\n") == 1
    assert re.search(match, err), err


def test_wind_file_and_scenario_exclude_each_other(wind_csv, capsys):
    status, _ = run(["run", "gust-step", "--wind", str(wind_csv)])
    assert status == 2 and "not both" in capsys.readouterr().err
    status, _ = run(["run"])
    assert status == 2 and "give a scenario or --wind FILE" in \
        capsys.readouterr().err


def test_wind_file_duration_beyond_its_span(wind_csv):
    with pytest.raises(ValueError, match="duration = 100 s exceeds the span "
                       "60 s of the wind file"):
        wind_file_series(wind_csv, DT, 100.0)


# ------------------------------------------- ROSCO's own one-mass loop

def rosco_one_mass(lib, T, v, omega0, tg0, beta0, table):
    """ROSCO's ``sim.py`` (``Sim.sim_ws_series``), written out: forward
    Euler of the rigid rotor, the aerodynamic torque from the wind of the
    new sample and the previous speed and pitch, ROSCO's Cp table through
    a bicubic spline (its ``interp_surface``); the library called at t_i
    with the new speed and the previous demands, its demands applied
    over the next sample.  Returns ω, T_g (rotor shaft), β (deg), P_e."""
    from scipy.interpolate import RectBivariateSpline
    pitch, tsr, cp = table
    spline = RectBivariateSpline(np.radians(pitch), tsr, cp.T)
    values = lib.values
    n, R, J = values["WE_GearboxRatio"], values["WE_BladeRadius"], \
        values["WE_Jtot"]
    rho, eta = values["WE_RhoAir"], values["VS_GenEff"] / 100
    dt = T[1] - T[0]
    w, tg, b = (np.empty(T.size) for _ in range(3))
    w[0], tg[0], b[0] = omega0, tg0 / n, math.radians(beta0)
    for i in range(1, T.size):
        lam = w[i - 1] * R / v[i]
        c = float(spline(b[i - 1], lam)[0, 0])
        ta = 0.5 * rho * math.pi * R ** 3 * c / lam * v[i] ** 2
        w[i] = w[i - 1] + dt / J * (ta - n * tg[i - 1])
        t_dem, b_dem = lib.step(T[i], w[i], v[i], tg[i - 1] * n,
                                math.degrees(b[i - 1]))
        tg[i], b[i] = t_dem / n, math.radians(b_dem)
    lib.close()
    return w, tg * n, np.degrees(b), eta * w * tg * n


def read_rosco_cp(path):
    """(pitch deg, TSR, Cp[TSR, pitch]) of ROSCO's ``Cp_Ct_Cq`` file."""
    with open(path) as fh:
        lines = [ln.strip() for ln in fh]
    numbers = [ln for ln in lines if ln and not ln.startswith("#")]
    pitch = np.array(numbers[0].split(), float)
    tsr = np.array(numbers[1].split(), float)
    cp = np.array([ln.split() for ln in numbers[3:3 + tsr.size]], float)
    return pitch, tsr, cp


def agreement(wind_file, T_run=None):
    """(windctl's run, ROSCO's one-mass loop) on one wind file, with the
    relative energy difference and the largest rotor-speed and pitch
    differences."""
    p = load_turbine("nrel-5mw")
    T, v = wind_file_series(wind_file, DT, T_run)
    control = rosco_control(p)
    r = run_envelope(os.path.basename(wind_file), control=control,
                     turbine=p, engine="fast", dt=DT,
                     duration=float(T[-1]), wind=v)
    lib = control.open(DT)
    table = read_rosco_cp(lib.values["PerfFileName"])
    w0, tg0, b0 = envelope_start(control, v[0])
    w, tg, b, pe = rosco_one_mass(lib, T, v, w0, tg0, b0, table)
    e_ref = np.trapezoid(pe, T)
    e = np.trapezoid(r.signals["Pe"], T)
    return dict(energy=e / e_ref - 1,
                omega=np.max(np.abs(r.signals["omega"] - w)),
                omega_mean=np.mean(np.abs(r.signals["omega"] - w)),
                beta=np.max(np.abs(r.signals["beta"] - b)),
                beta_mean=np.mean(np.abs(r.signals["beta"] - b)),
                travel=(np.sum(np.abs(np.diff(r.signals["beta"])))
                        / np.sum(np.abs(np.diff(b))) - 1))


@needs_rosco
def test_run_reproduces_roscos_one_mass_simulation(tmp_path):
    path = tmp_path / "wind.csv"               # 120 s of class B turbulence
    status, _ = run(["wind", "turbulent", "--mean", "14", "--class", "B",
                     "--seed", "1", "--duration", "120", "--dt", str(DT),
                     "--csv", str(path)])
    assert status == 0
    a = agreement(path)
    assert abs(a["energy"]) < 3e-3                # the done-when target
    # the plants differ (windctl: RK4 over the sample with its wind, a
    # bicubic Cp; ROSCO: forward Euler with the next sample's wind, a
    # spline of its table), by a few hundredths of a degree / rpm on mean
    assert a["omega_mean"] < 5e-3                 # rad/s
    assert a["beta_mean"] < 0.2                   # deg
    assert abs(a["travel"]) < 0.1


@needs_rosco
def test_compare_runs_rosco_beside_the_baseline():
    status, text = run(["compare", "--turbine", "nrel-5mw", "--controllers",
                        "rosco,baseline", "--winds", "16", "--seeds", "1",
                        "--duration", "20", "--jobs", "1"])
    assert status == 0, text
    assert re.search(r"16 rosco +1 +0", text)
