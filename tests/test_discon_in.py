"""DISCON.IN written by windctl from its baseline design: round trip,
ROSCO's template for every other entry, the ``rosco`` controller on a
turbine without a DISCON.IN of ROSCO's.

The tests that need ROSCO's template or library skip without the ``rosco``
package (``pip install --no-deps "rosco==2.10.6"``)."""

import gc
import io
import math
import os
from dataclasses import replace

import numpy as np
import pytest

from windctl.cli import main
from windctl.control.discon import (ControllerLibrary, DisconControl,
                                    edit_discon_in, format_discon_value,
                                    read_discon_in, rosco_library_path,
                                    rosco_test_case)
from windctl.design.baseline import BaselineParams, baseline_control
from windctl.design.discon_in import (UNLIMITED_RATE, DisconInWriter,
                                      discon_in_values,
                                      rosco_envelope_control,
                                      turbine_file_from_discon_in,
                                      write_discon_in)
from windctl.model.rotor import read_rotor_table
from windctl.model.steady import operating_point, region2_gain
from windctl.model.turbine import load_turbine
from windctl.studies import scenarios
from windctl.studies.envelope import run_envelope


#: ROSCO's library: skipped without the rosco package (conftest.py)
needs_rosco = pytest.mark.rosco

NREL = load_turbine("nrel-5mw")
PAPER = load_turbine("paper-600kw")
N = 97.0


def _shipped():
    return os.path.join(rosco_test_case("NREL-5MW"), "DISCON.IN")


def _equal(a, b):
    return np.shape(a) == np.shape(b) and np.array_equal(np.asarray(a),
                                                         np.asarray(b))


# ----------------------------------------------------------- round trip

@needs_rosco
@pytest.mark.parametrize("turbine", ["nrel-5mw", "paper-600kw"])
def test_round_trip_gives_windctls_values(turbine, tmp_path):
    path = write_discon_in(turbine, tmp_path / "DISCON.IN")
    back = read_discon_in(path)
    mine = discon_in_values(turbine)
    for key, value in mine.items():
        assert _equal(back[key], value), key        # exact: shortest repr
    # every other entry is the template's
    template = read_discon_in(_shipped())
    assert set(back) == set(template)
    for key in set(template) - set(mine) - {"PerfFileName"}:
        assert _equal(back[key], template[key]), key


@needs_rosco
def test_written_values_are_the_baselines_on_nrel5mw(tmp_path):
    v = read_discon_in(write_discon_in(NREL, tmp_path / "DISCON.IN"))
    c = baseline_control(NREL)
    sched = c.notes["schedule"]
    assert v["VS_Rgn2K"] == region2_gain(NREL, "generator")
    assert v["VS_Rgn2K"] == pytest.approx(2.31055, rel=1e-5)   # ROSCO's
    assert v["VS_RefSpd"] == v["PC_RefSpd"] == N * 1.26711
    assert v["VS_RtTq"] == v["VS_ArSatTq"] == 5e6 / (0.944 * N * 1.26711)
    assert v["VS_MaxTq"] == 47403.0 and v["VS_MinTq"] == 0.0
    assert v["VS_MaxRat"] == pytest.approx(40e3)
    assert v["VS_MinOMSpd"] == pytest.approx(34.64286)
    assert v["VS_GenEff"] == pytest.approx(94.4)
    # the torque PI: windctl's gains on the generator shaft, e = r - y
    kp, ki = c.torque_gains
    assert v["VS_KP"] == -kp / N ** 2 and v["VS_KI"] == -ki / N ** 2
    assert v["VS_KP"] == pytest.approx(-697.771, rel=0.01)      # ROSCO's
    assert v["VS_KI"] == pytest.approx(-104.507, rel=1e-4)
    np.testing.assert_array_equal(v["PC_GS_angles"], np.radians(sched.beta))
    kpr, kir = sched.rosco_gains()
    np.testing.assert_array_equal(v["PC_GS_KP"], kpr)
    np.testing.assert_array_equal(v["PC_GS_KI"], kir)
    assert v["PC_GS_n"] == sched.beta.size == v["PC_GS_KD"].size
    assert v["PC_MinPit"] == v["PC_FinePit"] == 0.0
    assert v["PC_MaxPit"] == math.radians(30.0)
    assert v["PC_MaxRat"] == -v["PC_MinRat"] == pytest.approx(0.1745)
    assert v["WE_BladeRadius"] == 63.0 and v["WE_GearboxRatio"] == N
    assert v["WE_Jtot"] == pytest.approx(43702538.057)
    assert v["WE_RhoAir"] == 1.225 and v["VS_TSRopt"] == 7.5
    # the default baseline has ROSCO's set-point smoothing and peak
    # shaving (SS_Mode and PS_Mode 1, as ROSCO's own NREL-5MW file), the
    # filtered hub wind in place of its estimator (WE_Mode 0)
    assert (v["VS_ControlMode"], v["VS_ConstPower"], v["SS_Mode"],
            v["PS_Mode"], v["WE_Mode"]) == (1, 1, 1, 1, 0)
    assert "DT" not in v
    # the Cp table beside it, the turbine's own
    table = read_rotor_table(tmp_path / v["PerfFileName"])
    assert table == NREL.rotor.table
    assert v["PerfTableSize"].tolist() == [table.pitch.size, table.tsr.size]


@needs_rosco
def test_the_tuning_and_the_torque_law_are_written(tmp_path):
    b = BaselineParams(zeta=1.0, omega_n=0.2, torque_law="constant-torque",
                       torque_zeta=0.8, torque_omega_n=0.1)
    v = read_discon_in(write_discon_in(NREL, tmp_path / "DISCON.IN", b))
    c = baseline_control(NREL, b)
    assert v["VS_ConstPower"] == 0
    assert v["VS_KP"] == -c.torque_gains[0] / N ** 2
    np.testing.assert_array_equal(v["PC_GS_KP"],
                                  c.notes["schedule"].rosco_gains()[0])


@needs_rosco
def test_the_rosco_options_are_written(tmp_path):
    b = BaselineParams(speed_filter=2, rated_wind=11.4)
    v = read_discon_in(write_discon_in(NREL, tmp_path / "DISCON.IN", b))
    c = baseline_control(NREL, b)
    wind, beta = c.min_pitch_table
    assert (v["F_LPFType"], v["SS_Mode"], v["PS_Mode"], v["WE_Mode"]) == (
        2, 1, 1, 0)
    assert (v["F_LPFCornerFreq"], v["F_LPFDamping"]) == (1.5708, 0.7)
    assert (v["SS_VSGain"], v["SS_PCGain"], v["F_SSCornerFreq"]) == (
        1.0, 0.05, 0.6283)
    assert v["PS_BldPitchMin_N"] == wind.size == 60
    np.testing.assert_array_equal(v["PS_WindSpeeds"], wind)
    np.testing.assert_array_equal(v["PS_BldPitchMin"], np.radians(beta))
    # off (BaselineParams.plain()): ROSCO's modes 0, its filter kept from
    # the template
    d = read_discon_in(write_discon_in(NREL, tmp_path / "D2.IN",
                                       BaselineParams.plain()))
    assert (d["F_LPFType"], d["SS_Mode"], d["PS_Mode"]) == (1, 0, 0)


@needs_rosco
def test_rosco_with_the_written_options_holds_the_baselines_steady_state():
    """ROSCO's library on the file written from BaselineParams():
    at 11 m/s (shaved) the baseline's pitch and power to 0.005 deg, 0.01 %
    (ROSCO looks the same table up on the filtered hub wind, WE_Mode 0)."""
    b = BaselineParams(rated_wind=11.4)
    w = np.full(2401, 11.0)
    base, lib = (run_envelope("steady", turbine=NREL, control=c,
                              engine="fast", duration=120.0,
                              wind=w).signals
                 for c in (baseline_control(NREL, b),
                           rosco_envelope_control(NREL, params=b,
                                                  write=True)))
    assert base["beta"][-1] > 2.3
    assert abs(lib["beta"][-1] - base["beta"][-1]) < 0.005
    assert lib["Pe"][-1] == pytest.approx(base["Pe"][-1], rel=1e-4)


@needs_rosco
def test_the_analytic_surface_is_tabulated_and_rates_written(tmp_path):
    v = read_discon_in(write_discon_in(PAPER, tmp_path / "DISCON.IN"))
    table = read_rotor_table(tmp_path / v["PerfFileName"])
    lam, beta = np.meshgrid(table.tsr, table.pitch, indexing="ij")
    np.testing.assert_allclose(table.cp, PAPER.surface.cp(lam, beta),
                               rtol=0, atol=1e-15)
    np.testing.assert_allclose(table.cq, table.cp / lam, atol=1e-15)
    assert table.pitch[0] == 0.0 and table.pitch[-1] == 45.0
    # the paper turbine's rate limits (N = 1): 120 kN*m/s, 10 deg/s
    np.testing.assert_allclose([v["VS_MaxRat"], v["PC_MaxRat"]],
                               [120e3, math.radians(10.0)], rtol=1e-9)
    assert v["VS_MinOMSpd"] == 0.0 and v["WE_GearboxRatio"] == 1.0
    unlimited = replace(PAPER, pitch_rate_max=math.inf,
                        torque_rate_max=math.inf)
    v = read_discon_in(write_discon_in(unlimited, tmp_path / "U.IN"))
    assert v["VS_MaxRat"] == UNLIMITED_RATE == v["PC_MaxRat"]


@needs_rosco
def test_dt_and_changes(tmp_path):
    path = write_discon_in(NREL, tmp_path / "DISCON.IN", dt=0.05,
                           LoggingLevel=0)
    v = read_discon_in(path)
    assert v["DT"] == 0.05 and v["LoggingLevel"] == 0
    with pytest.raises(ValueError, match="dt = 0.01 s differs from DT = "
                       "0.05 s"):
        ControllerLibrary(rosco_library_path(), path, 0.01, probe=False)


@needs_rosco
def test_a_template_of_ones_own(tmp_path):
    own = edit_discon_in(_shipped(), tmp_path / "mine.IN",
                         {"F_LPFCornerFreq": 3.0})
    (tmp_path / "out").mkdir()
    # the baseline's speed filter off: the template's filter is kept
    v = read_discon_in(write_discon_in(NREL, tmp_path / "out" / "DISCON.IN",
                                       BaselineParams.plain(),
                                       template=own))
    assert v["F_LPFCornerFreq"] == 3.0


# ----------------------------------------------------------- bad input

@needs_rosco
def test_bad_input(tmp_path):
    with pytest.raises(ValueError, match="folder of .* does not exist"):
        write_discon_in(NREL, tmp_path / "no" / "DISCON.IN")
    with pytest.raises(ValueError, match="no entry 'NoSuchEntry'"):
        write_discon_in(NREL, tmp_path / "DISCON.IN", NoSuchEntry=1)
    with pytest.raises(FileNotFoundError, match="template DISCON.IN"):
        write_discon_in(NREL, tmp_path / "DISCON.IN",
                        template=tmp_path / "missing.IN")
    with pytest.raises(TypeError, match="params must be BaselineParams"):
        write_discon_in(NREL, tmp_path / "DISCON.IN", params={"zeta": 1})
    for dt in (0.0, -0.05, float("nan")):
        with pytest.raises(ValueError, match="dt must be a finite number"):
            write_discon_in(NREL, tmp_path / "DISCON.IN", dt=dt)
    own = edit_discon_in(_shipped(), tmp_path / "own.IN")
    with pytest.raises(ValueError, match="is the template itself"):
        write_discon_in(NREL, own, template=own)
    with pytest.raises(ValueError, match="no entry 'Nope'"):
        DisconInWriter(NREL, changes={"Nope": 1})


def test_format_discon_value_refuses_what_it_cannot_write():
    assert format_discon_value(np.float64(0.1)) == "0.1"
    for bad in (float("nan"), float("inf"), None, True):
        with pytest.raises(ValueError, match="DISCON.IN"):
            format_discon_value(bad)
    with pytest.raises(ValueError, match="cannot hold"):
        format_discon_value('a"b')


@needs_rosco
def test_edit_discon_in_new_entries(tmp_path):
    path = edit_discon_in(_shipped(), tmp_path / "D.IN",
                          new={"DT": (0.05, "sample period", "DT_Out")})
    lines = open(path).read().splitlines()
    k = next(i for i, x in enumerate(lines) if "! DT_Out" in x)
    assert "! DT - sample period" in lines[k + 1]
    with pytest.raises(ValueError, match="'VS_Rgn2K' is in .* already"):
        edit_discon_in(_shipped(), tmp_path / "E.IN",
                       new={"VS_Rgn2K": (1.0, "x", "DT_Out")})
    with pytest.raises(ValueError, match="no entry 'Nowhere'"):
        edit_discon_in(_shipped(), tmp_path / "E.IN",
                       new={"X": (1.0, "x", "Nowhere")})


# ----------------------------------------------------- the rosco controller

@needs_rosco
def test_which_discon_in_the_rosco_controller_takes(tmp_path):
    assert rosco_envelope_control("nrel-5mw").example == "NREL-5MW"
    c = rosco_envelope_control("paper-600kw")
    assert isinstance(c, DisconControl) and c.example is None
    assert isinstance(c.writer, DisconInWriter)
    tuned = rosco_envelope_control("nrel-5mw", params=BaselineParams(
        zeta=1.0))
    assert tuned.writer is not None
    assert rosco_envelope_control("nrel-5mw", write=True).writer is not None
    with pytest.raises(ValueError, match="no DISCON.IN fits turbine"):
        rosco_envelope_control("paper-600kw", write=False)
    with pytest.raises(ValueError, match="params tune windctl's own"):
        rosco_envelope_control("nrel-5mw", params=BaselineParams(),
                               write=False)
    with pytest.raises(ValueError, match="infile is used as it is"):
        rosco_envelope_control("nrel-5mw", infile=_shipped(),
                               params=BaselineParams())


@needs_rosco
def test_each_run_writes_its_own_scratch_file():
    c = rosco_envelope_control("paper-600kw")
    lib = c.open(0.05)
    try:
        folder = os.path.dirname(lib.infile)
        assert os.path.basename(lib.infile) == "DISCON.IN"
        assert lib.values["DT"] == 0.05 and lib.values["LoggingLevel"] == 0
        assert os.path.isfile(os.path.join(folder, lib.values[
            "PerfFileName"]))
    finally:
        lib.close()
    del lib
    gc.collect()
    assert not os.path.exists(folder)


@needs_rosco
@pytest.mark.parametrize("engine", ["fast", "control"])
def test_rosco_runs_the_paper_turbine_with_windctls_file(engine):
    duration = 300.0 if engine == "fast" else 40.0
    r = run_envelope("rated-crossing", "rosco", "paper-600kw", engine=engine,
                     duration=duration)
    omega = r.signals["omega"]
    assert np.all(np.isfinite(omega))
    assert omega.max() < 1.1 * PAPER.omega_rated
    if engine == "fast":
        assert r.metrics["time_region"]["3"] > 30.0      # it pitches


@needs_rosco
@pytest.mark.parametrize("v", [8.0, 18.0])
def test_rosco_with_windctls_file_holds_windctls_steady_state(v):
    # the written file on nrel-5mw: ROSCO's steady state is windctl's
    n = 1201
    r = run_envelope("steady", "rosco", "nrel-5mw", engine="fast",
                     duration=60.0, wind=np.full(n, v), write=True)
    op = operating_point(v, NREL)
    s = r.signals
    assert s["omega"][-1] == pytest.approx(op.omega, rel=2e-4)
    assert s["beta"][-1] == pytest.approx(op.beta, abs=0.05)
    assert s["Pe"][-1] == pytest.approx(op.Pe, rel=2e-3)


@needs_rosco
def test_cli_runs_rosco_on_the_paper_turbine_with_a_tuning(capsys):
    out = io.StringIO()
    status = main(["run", "rated-crossing", "--controller", "rosco",
                   "--engine", "fast", "--duration", "100", "--zeta", "1.0",
                   "--omega-n", "0.5"], out=out)
    assert status == 0, capsys.readouterr().err
    assert "rated-crossing with rosco on paper-600kw" in out.getvalue()


@needs_rosco
def test_a_turbine_file_from_a_discon_in_round_trips(tmp_path):
    """write_discon_in and back: the NREL 5MW's own numbers (to the
    DISCON.IN's printed digits), its Cp table, the envelope as given."""
    infile = write_discon_in(NREL, tmp_path / "DISCON.IN")
    t = load_turbine(turbine_file_from_discon_in(
        infile, tmp_path / "back.toml", name="back", v_cut_out=25.0))
    assert t.name == "back" and (t.v_cut_in, t.v_cut_out) == (3.0, 25.0)
    for key in ("radius", "gearbox_ratio", "power_rated", "omega_rated",
                "omega_min", "torque_max", "torque_rate_max",
                "pitch_rate_max", "rho", "generator_efficiency"):
        assert getattr(t, key) == pytest.approx(getattr(NREL, key),
                                                rel=1e-4), key
    assert t.inertia == pytest.approx(NREL.inertia, rel=1e-4)
    assert t.rotor.cp(8.0, 2.0) == pytest.approx(NREL.rotor.cp(8.0, 2.0),
                                                 rel=1e-6)


def test_a_turbine_file_needs_the_discon_in_entries(tmp_path):
    bad = tmp_path / "DISCON.IN"
    bad.write_text("0.05  ! DT - time step [s]\n")
    with pytest.raises(ValueError, match="has no PerfFileName"):
        turbine_file_from_discon_in(bad, tmp_path / "t.toml")


@needs_rosco
def test_written_file_has_the_estimator_and_tsr_tracking(tmp_path):
    """wind_estimator="ekf" and TSR tracking in windctl's DISCON.IN:
    WE_Mode 2 with the estimator's poles, VS_ControlMode 2 with the TSR
    and the reference filter's corner; without them ROSCO's modes 0 and
    1; with wind_estimator="ii" WE_Mode 1 and its gain."""
    b = BaselineParams(wind_estimator="ekf", torque_control="tsr-tracking",
                       tsr=7.2, tsr_reference_corner=0.3)
    values = read_discon_in(write_discon_in(NREL, tmp_path / "a.IN",
                                            params=b))
    e = baseline_control(NREL, b).wind_estimator
    assert (values["WE_Mode"], values["VS_ControlMode"]) == (2, 2)
    assert values["VS_TSRopt"] == 7.2
    assert values["F_VSRefSpdCornerFreq"] == 0.3
    assert values["WE_FOPoles_N"] == e.poles.size
    np.testing.assert_array_equal(values["WE_FOPoles_v"], e.poles_v)
    np.testing.assert_array_equal(values["WE_FOPoles"], e.poles)
    plain = read_discon_in(write_discon_in(NREL, tmp_path / "b.IN"))
    assert (plain["WE_Mode"], plain["VS_ControlMode"]) == (0, 1)
    ii = read_discon_in(write_discon_in(NREL, tmp_path / "c.IN", params=(
        BaselineParams(wind_estimator="ii", estimator_gamma=40.0))))
    assert (ii["WE_Mode"], ii["WE_Gamma"]) == (1, 40.0)


@needs_rosco
def test_rosco_runs_windctls_estimator_and_tsr_tracking():
    """ROSCO's library with windctl's DISCON.IN (EKF, TSR tracking at
    λ_opt) and windctl's baseline so tuned, 100 s of class-B turbulence at
    10 m/s (seed 0), the same loop: energy +0.25 %, rotor speed within
    3.3 % (with the defaults, K ω² and the hub wind, WE_Mode 0: −0.39 % and
    1.8 %)."""
    o = scenarios.ScenarioOptions(turbine=NREL, wind_mean=10.0,
                                  turbulence_class="B", seed=0,
                                  duration=100.0)
    T, v = scenarios.load_case_wind("turbulent", o)
    b = BaselineParams(rated_wind=11.4, wind_estimator="ekf",
                       torque_control="tsr-tracking")
    runs = [run_envelope("turbulent", control=c, turbine=NREL,
                         engine="fast", wind=v, duration=100.0)
            for c in (rosco_envelope_control(NREL, params=b),
                      baseline_control(NREL, b))]
    lib, base = runs
    assert base.metrics["energy_mwh"] == pytest.approx(
        lib.metrics["energy_mwh"], rel=4e-3)
    np.testing.assert_allclose(base.signal("omega"), lib.signal("omega"),
                               rtol=0.035)
