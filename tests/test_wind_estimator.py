"""ROSCO's wind-speed estimator (extended Kalman filter) and TSR tracking
in windctl's baseline: against ROSCO's own library, closed forms and
ROSCO's IEA-15MW operating point."""

import math
import os
import tempfile

import numpy as np
import pytest
from scipy.optimize import brentq

from windctl import kernels
from windctl.control.envelope import WindEstimator, controller_arrays
from windctl.design.baseline import (BaselineParams, baseline_control,
                                     estimator_poles, estimator_rotor_table,
                                     wind_estimator)
from windctl.model.rotor import read_rotor_table
from windctl.model.turbine import load_turbine
from windctl.sim.fast import envelope_response
from windctl.sim.loops import envelope_start
from windctl.studies import scenarios
from windctl.studies.envelope import run_envelope

try:
    from windctl.control.discon import (ControllerLibrary, read_discon_in,
                                        rosco_discon_in, rosco_library_path,
                                        rosco_test_case)
    rosco_library_path()
    HAVE_ROSCO = True
except (ModuleNotFoundError, FileNotFoundError):
    HAVE_ROSCO = False

needs_rosco = pytest.mark.skipif(not HAVE_ROSCO,
                                 reason="the rosco package is not installed")

NREL = load_turbine("nrel-5mw")
DT = 0.05


def _read_debug(path):
    """{column: array} of a ROSCO debug file (.dbg, .dbg2)."""
    with open(path, encoding="utf-8") as fh:
        lines = fh.read().splitlines()
    names = lines[1].split()
    data = np.array([[float(x) for x in line.split()] for line in lines[3:]])
    return {n: data[:, i] for i, n in enumerate(names)}


#: The I&I estimator's gain of the tests (m/rad): ROSCO's toolbox writes
#: WE_Gamma = 0; 40 settles the NREL 5MW's estimate in about 2 s.
II_GAMMA = 40.0


def _rosco_run(**changes):
    """ROSCO's library (NREL-5MW DISCON.IN with `changes`, LoggingLevel 2)
    in windctl's envelope loop (rigid NREL 5MW, the loop of
    windctl.sim.fast.library_response) on 300 s of class-B turbulence at
    10 m/s (seed 0): its debug outputs."""
    o = scenarios.ScenarioOptions(turbine=NREL, wind_mean=10.0,
                                  turbulence_class="B", seed=0,
                                  duration=300.0)
    T, v = scenarios.load_case_wind("turbulent", o)
    tp, kind, coeffs = NREL.kernel_params()
    with tempfile.TemporaryDirectory() as tmp:
        infile = rosco_discon_in(tmp, LoggingLevel=2, **changes)
        values = read_discon_in(infile)
        w, tg, beta = envelope_start(baseline_control(NREL), v[0])
        with ControllerLibrary(rosco_library_path(), infile, DT) as lib:
            for i in range(T.size - 1):
                demands = lib.step(float(T[i]), w, float(v[i]), tg, beta)
                w, code, _, _ = kernels.turbine_step(
                    w, float(v[i]), tg, beta, DT, 1, tp, kind, coeffs)
                assert code == kernels.DOM_OK
                tg, beta = demands
            lib.finish(float(T[-1]), w, float(v[-1]), tg, beta)
            dbg = _read_debug(lib.root_name + ".RO.dbg")
            dbg2 = _read_debug(lib.root_name + ".RO.dbg2")
        table = read_rotor_table(os.path.join(
            os.path.dirname(infile), values["PerfFileName"]))
    return T, v, values, table, dbg, dbg2


@pytest.fixture(scope="module")
def rosco_turbulent_run():
    """:func:`_rosco_run` with ROSCO's file (WE_Mode = 2, the EKF)."""
    return _rosco_run()


def _rosco_estimator(values, table):
    """windctl's estimator with the parameters of ROSCO's DISCON.IN and
    Cp table (rotor shaft: ROSCO's generator-shaft values times N)."""
    n = values["WE_GearboxRatio"]
    return WindEstimator(
        inertia=values["WE_Jtot"], radius=values["WE_BladeRadius"],
        rho=values["WE_RhoAir"], omega_min=values["VS_MinOMSpd"] / n,
        torque_rated=values["VS_RtTq"] * n,
        pitch_min=math.degrees(values["PC_MinPit"]),
        poles_v=values["WE_FOPoles_v"], poles=values["WE_FOPoles"],
        tsr=table.tsr, pitch=table.pitch, cp=table.cp,
        method="ii" if values["WE_Mode"] == 1 else "ekf",
        gamma=values["WE_Gamma"])


@needs_rosco
def test_ekf_step_matches_roscos_estimator_on_its_own_inputs(
        rosco_turbulent_run):
    """windctl's ekf_wind_step fed, sample by sample, the inputs ROSCO's
    estimator logged (RotSpeedF, BlPitchCMeas, VS_LastGenTrqF, HorWindV in
    its .dbg2) gives ROSCO's WE_Vw (.dbg) to 7.4e-5 m/s over 300 s (8.3 …
    12.0 m/s): the logs' resolution (6 significant digits, 5e-5 m/s on
    WE_Vw).  The run includes one of ROSCO's restarts (WE_Op = 0 for a
    sample at t = 30.1 s, when its pitch command fell to −1.4e-20 rad,
    below PC_MinPit), which the kernel reproduces."""
    T, v, values, table, dbg, dbg2 = rosco_turbulent_run
    n_log = dbg["Time"].size                # (not the last call's)
    assert n_log == T.size - 1
    np.testing.assert_allclose(dbg["Time"], T[:n_log], atol=1e-4)
    wp = _rosco_estimator(values, table).array()
    ws = np.full(kernels.WS_SIZE, np.nan)
    n = values["WE_GearboxRatio"]
    est = np.array([kernels.ekf_wind_step(
        wp, ws, ws, dbg2["RotSpeedF"][k],
        math.degrees(dbg2["BlPitchCMeas"][k]),
        n * dbg2["VS_LastGenTrqF"][k], dbg2["HorWindV"][k], DT,
        values["F_WECornerFreq"] / kernels.EKF_HUB_RATIO)
        for k in range(n_log)])
    assert np.sum(dbg2["WE_Op"] == 0) >= 1          # the restart is covered
    assert np.ptp(dbg["WE_Vw"]) > 3.0
    np.testing.assert_allclose(est, dbg["WE_Vw"], rtol=0, atol=2e-4)


@needs_rosco
def test_ii_step_matches_roscos_estimator_on_its_own_inputs():
    """ROSCO's immersion and invariance estimator (WE_Mode = 1, WE_Gamma =
    40 m/rad) on the same record: windctl's ii_wind_step fed ROSCO's logged
    inputs (the last torque command VS_LastGenTrq of the previous call, as
    ROSCO's law takes it) gives its WE_Vw to 2.6e-4 m/s (8.2 … 12.2 m/s):
    the logs' resolution times the gain's direct term γ ω (40 × 5e-6
    rad/s); windctl's baseline with wind_estimator="ii" in its own loop
    within 0.09 m/s (the first seconds, from the two controllers' start),
    0.001 m/s on average."""
    T, v, values, table, dbg, dbg2 = _rosco_run(WE_Mode=1,
                                                WE_Gamma=II_GAMMA)
    n_log = dbg["Time"].size
    wp = _rosco_estimator(values, table).array()
    assert wp[kernels.WP_GAMMA] == II_GAMMA
    ws = np.full(kernels.WS_SIZE, np.nan)
    n = values["WE_GearboxRatio"]
    last = np.concatenate([dbg2["VS_LastGenTrqF"][:1],
                           dbg2["VS_LastGenTrq"][:-1]])
    est = np.array([kernels.ii_wind_step(
        wp, ws, ws, dbg2["RotSpeedF"][k],
        math.degrees(dbg2["BlPitchCMeas"][k]), n * last[k],
        n * dbg2["VS_LastGenTrqF"][k], dbg2["HorWindV"][k], DT,
        values["F_WECornerFreq"] / kernels.EKF_HUB_RATIO)
        for k in range(n_log)])
    assert np.ptp(dbg["WE_Vw"]) > 3.0
    np.testing.assert_allclose(est, dbg["WE_Vw"], rtol=0, atol=5e-4)
    c = baseline_control(NREL, BaselineParams(
        rated_wind=11.4, wind_estimator="ii", estimator_gamma=II_GAMMA,
        torque_control="tsr-tracking", tsr=values["VS_TSRopt"]))
    err = envelope_response(c, T[:n_log], v[:n_log]).outputs["v_hat"] \
        - dbg["WE_Vw"]
    assert np.abs(err).max() < 0.1 and abs(err.mean()) < 0.002


@needs_rosco
def test_ekf_in_the_loop_follows_rosco(rosco_turbulent_run):
    """windctl's baseline with ROSCO's torque control (TSR tracking at
    ROSCO's 7.5) and wind_estimator="ekf" on the same record, in its own
    loop (rotor speeds within 1.7 %): until ROSCO's restart at 30.1 s the
    estimates agree within 0.042 m/s (mean −0.007); after it ROSCO's
    restarted filter runs up to 0.21 m/s apart, decaying (mean 0.12 m/s
    over 30-60 s, 0.05 over 150-300 s); both estimates are 0.32 m/s rms
    from the hub wind."""
    T, v, values, table, dbg, dbg2 = rosco_turbulent_run
    c = baseline_control(NREL, BaselineParams(
        rated_wind=11.4, wind_estimator="ekf",
        torque_control="tsr-tracking", tsr=values["VS_TSRopt"]))
    n_log = dbg["Time"].size
    T, v = T[:n_log], v[:n_log]
    v_hat = envelope_response(c, T, v).outputs["v_hat"]
    err = v_hat - dbg["WE_Vw"]
    before = T < 30.0
    assert np.abs(err[before]).max() < 0.05
    assert abs(np.mean(err[before])) < 0.01
    assert np.abs(err).max() < 0.25
    assert abs(np.mean(err[T >= 150.0])) < 0.07
    for x in (v_hat, dbg["WE_Vw"]):
        assert np.sqrt(np.mean((x - v) ** 2)) == pytest.approx(0.32, abs=0.02)


@needs_rosco
def test_estimator_poles_and_table_are_roscos():
    """windctl's poles A(v) of the NREL 5MW (its own Cp surface and
    operating points) are ROSCO's WE_FOPoles within 1.5 % of the largest
    (ROSCO's gradients are 1-degree and 0.5-λ grid differences), at
    ROSCO's winds; the Cp table is ROSCO's."""
    values = read_discon_in(os.path.join(rosco_test_case(), "DISCON.IN"))
    v, a = estimator_poles(NREL, rated_wind=11.4)
    np.testing.assert_allclose(v, values["WE_FOPoles_v"], atol=5e-4)
    ref = np.asarray(values["WE_FOPoles"])
    assert np.abs(a - ref).max() < 0.015 * np.abs(ref).max()
    table = read_rotor_table(os.path.join(rosco_test_case(),
                                          values["PerfFileName"]))
    e = wind_estimator(NREL)
    np.testing.assert_array_equal(e.cp, table.cp)
    assert e.inertia == values["WE_Jtot"]


def _balance_wind(turbine, estimator, omega, beta, tg):
    """The wind at which the estimator's model is in equilibrium:
    ½ ρ π R² v³/ω · Cp_table(ω R/v, β) = T_g (closed form, by a root)."""
    wp = estimator.array()
    area = 0.5 * estimator.rho * math.pi * estimator.radius ** 2

    def f(x):
        cp = kernels.estimator_cp(wp, omega * estimator.radius / x, beta)
        return area * x ** 3 / omega * cp - tg
    return brentq(f, 3.0, 40.0, xtol=1e-12)


@pytest.mark.parametrize("estimator", [
    dict(wind_estimator="ekf"),
    dict(wind_estimator="ii", estimator_gamma=II_GAMMA)])
@pytest.mark.parametrize("turbine, v, bias", [
    ("nrel-5mw", 8.0, 1e-9), ("nrel-5mw", 16.0, 3e-4),
    ("paper-600kw", 8.0, 6e-3), ("paper-600kw", 14.0, 5e-3)])
def test_estimators_converge_to_their_balance_in_steady_wind(turbine, v,
                                                           bias, estimator):
    """In steady wind the estimate settles at the wind of the estimator's
    torque balance (closed form, from the torque and speed it measures):
    within 2e-6 m/s after 1200 s (the mean-wind state settles slowly: 1e-4
    m/s still at 100 s at 16 m/s).  That wind is the wind itself up to
    `bias` (relative): the NREL 5MW's bilinear Cp lookup vs the plant's
    spline (0 at 8 m/s, λ = 7.5 and β = 0 on the grid; 1.9e-4 at 16 m/s),
    the paper turbine's friction B ω, which ROSCO's model has not (−0.54 %
    at 8 m/s, −0.44 % at 14 m/s).  The I&I estimator (γ = 40 m/rad)
    settles on the same balance."""
    p = load_turbine(turbine)
    c = baseline_control(p, BaselineParams(**estimator))
    T = DT * np.arange(int(1200 / DT) + 1)
    out = envelope_response(c, T, np.full(T.size, v)).outputs
    v_hat = out["v_hat"][-1]
    assert np.ptp(out["omega"][-200:]) < 1e-8
    balance = _balance_wind(p, c.wind_estimator, out["omega"][-1],
                            out["beta"][-1], out["Tg"][-1])
    assert v_hat == pytest.approx(balance, rel=0, abs=2e-6)
    assert abs(v_hat / v - 1.0) < bias


def test_estimator_table_of_an_analytic_surface_is_the_surface():
    """The paper turbine's estimator table is its analytic Cp at the
    nodes; between λ nodes (at fine pitch, region 2's, and at 5.1 deg)
    within 0.003 % of it; between pitch nodes next to fine pitch within
    0.4 % (the analytic surface bends sharply there: −10 % from 0 to 1
    deg at λ = 7)."""
    p = load_turbine("paper-600kw")
    t = estimator_rotor_table(p)
    lam, beta = np.meshgrid(t.tsr, t.pitch, indexing="ij")
    np.testing.assert_allclose(t.cp, p.surface.cp(lam, beta), rtol=1e-12)
    wp = wind_estimator(p).array()
    x = np.linspace(5.0, 10.0, 41) + 0.0123
    for b, rel in ((0.0, 3e-5), (5.1, 3e-5), (0.1, 4e-3), (0.3, 4e-3)):
        got = [kernels.estimator_cp(wp, a, b) for a in x]
        np.testing.assert_allclose(got, p.surface.cp(x, b), rtol=rel)


@pytest.mark.parametrize("turbine, v, tsr", [
    ("nrel-5mw", 7.0, 7.0), ("nrel-5mw", 9.0, 8.0),
    ("paper-600kw", 7.0, 7.5)])
@pytest.mark.parametrize("estimator", ["hub", "ekf"])
def test_tsr_tracking_settles_at_the_tsr(turbine, v, tsr, estimator):
    """TSR tracking in steady region-2 wind: ω = tsr V / R (closed form),
    to 1e-7 with the filtered hub wind, to the estimate's bias with the
    estimator (ω = tsr v̂ / R exactly; v̂ −0.63 % on the paper turbine at 7
    m/s, its friction)."""
    p = load_turbine(turbine)
    c = baseline_control(p, BaselineParams(
        torque_control="tsr-tracking", tsr=tsr, wind_estimator=estimator))
    T = DT * np.arange(int(1200 / DT) + 1)
    out = envelope_response(c, T, np.full(T.size, v)).outputs
    w = out["omega"][-1]
    if estimator == "hub":
        assert w == pytest.approx(tsr * v / p.radius, rel=1e-7)
    else:
        assert w == pytest.approx(tsr * out["v_hat"][-1] / p.radius,
                                  rel=1e-7)
        assert w == pytest.approx(tsr * v / p.radius, rel=7e-3)
    assert out["omega_ref"][-1] == pytest.approx(w, rel=1e-7)


@needs_rosco
@pytest.mark.parametrize("estimator", ["hub", "ekf"])
def test_iea15mw_tsr_tracking_gives_roscos_rotor_speed(iea15_file,
                                                       estimator):
    """IEA-15MW at 9 m/s (200 s from the K ω² steady state): K ω² tracks
    λ 8.50 (6.039 rpm); TSR tracking at tsr = 9.0 gives 6.3941 rpm with
    the hub wind and 6.3942 with the estimator, ROSCO's 6.3941 (its
    VS_ControlMode = 2 with its estimator, docs/rosco.md)."""
    path = iea15_file
    p = load_turbine(path)
    n = int(round(200 / DT)) + 1
    rpm = 30 / math.pi
    speeds = {}
    for label, b in (("k", BaselineParams()), ("tsr", BaselineParams(
            torque_control="tsr-tracking", tsr=9.0,
            wind_estimator=estimator))):
        s = run_envelope("steady", turbine=p, control=baseline_control(
            p, b), engine="fast", duration=200, wind=np.full(n, 9.0)).signals
        speeds[label] = s["omega"][-1] * rpm
    assert speeds["k"] == pytest.approx(6.039, abs=5e-4)
    assert speeds["tsr"] == pytest.approx(6.3941, abs=2e-4)


@pytest.mark.parametrize("field, value, match", [
    ("tsr", -1.0, r"tsr must be positive, got -1\.0"),
    ("tsr", float("nan"), r"tsr"),
    ("tsr", 0.0, r"tsr must be positive"),
    ("wind_estimator", "kalman", r"unknown wind_estimator 'kalman'"),
    ("torque_control", "tsr", r"unknown torque_control 'tsr'"),
    ("tsr_reference_corner", 0.0, r"tsr_reference_corner must be positive"),
    ("wind_estimator", "ii", r"wind_estimator 'ii' needs estimator_gamma"),
    ("estimator_gamma", -1.0, r"estimator_gamma must be positive"),
])
def test_bad_estimator_and_tsr_options_are_refused(field, value, match):
    with pytest.raises(ValueError, match=match):
        BaselineParams(**{field: value})


def test_a_tsr_without_tsr_tracking_is_refused():
    with pytest.raises(ValueError, match=r"tsr = 9 is the TSR that "
                       r"torque_control='tsr-tracking' holds; torque_control "
                       r"is 'k-omega-squared'"):
        BaselineParams(tsr=9.0)


@pytest.mark.parametrize("tsr", [1.0, 30.0])
def test_a_tsr_outside_the_rotor_table_is_refused(tsr):
    b = BaselineParams(torque_control="tsr-tracking", tsr=tsr)
    with pytest.raises(ValueError, match=rf"tsr = {tsr:g} is outside the "
                       r"rotor table of 'nrel-5mw': lambda in \[2, 14\.5\]"):
        baseline_control("nrel-5mw", b)


def test_v_hat_is_in_the_result_with_its_unit(tmp_path):
    """With the estimator the run's result has the signal v_hat (m/s),
    also in its CSV; without it, not (the defaults' outputs unchanged)."""
    on = run_envelope("gust-step", "baseline", "nrel-5mw", engine="fast",
                      duration=20.0, params=BaselineParams(
                          wind_estimator="ekf"))
    off = run_envelope("gust-step", "baseline", "nrel-5mw", engine="fast",
                       duration=20.0)
    assert on.unit("v_hat") == "m/s"
    assert on.signal("v_hat")[0] == pytest.approx(on.v[0])
    assert "v_hat" not in off.signals
    on.to_csv(tmp_path / "on.csv")
    off.to_csv(tmp_path / "off.csv")
    head = (tmp_path / "on.csv").read_text().splitlines()[0]
    assert head.endswith(",v_hat (m/s)")
    assert "v_hat" not in (tmp_path / "off.csv").read_text().splitlines()[0]


@pytest.mark.parametrize("estimator, looked_up", [("hub", 8.0),
                                                  ("ekf", 12.0)])
def test_the_minimum_pitch_follows_the_estimate(estimator, looked_up):
    """With the estimator the peak-shaving table is looked up on its last
    estimate (ROSCO's WE_Vw_F; at the filter's first call the filter's
    output is its input), with the hub estimate on the hub wind: a state
    whose last estimate is 12 m/s with a hub wind of 8 m/s."""
    c = baseline_control(NREL, BaselineParams(wind_estimator=estimator))
    args = dict(zip(kernels.ENV_ARGS, controller_arrays(
        c, DT, *envelope_start(c, 8.0))))
    args["ws"][kernels.WS_VW] = 12.0
    args["ws"][kernels.WS_OP] = 1.0
    pw, pb = c.min_pitch_table
    *_, vf, bmin, _ = kernels.env_filtered(args["ep"], args["pw"],
                                           args["pb"], args["es"],
                                           args["ws"], 0.9, 8.0)
    assert vf == looked_up
    assert bmin == max(NREL.pitch_min, float(np.interp(looked_up, pw, pb)))
    assert bmin > 0.5 if estimator == "ekf" else bmin == 0.0


GOOD = dict(inertia=4e7, radius=63.0, rho=1.225, omega_min=0.7,
            torque_rated=4.2e6, pitch_min=0.0, poles_v=[3.0, 25.0],
            poles=[-0.02, -0.4], tsr=[2.0, 12.0], pitch=[0.0, 30.0],
            cp=[[0.1, 0.0], [0.3, 0.0]])


@pytest.mark.parametrize("changes, match", [
    (dict(inertia=0.0), r"inertia must be positive, got 0\.0"),
    (dict(omega_min=float("nan")), r"omega_min"),
    (dict(method="kalman"), r"unknown method 'kalman'"),
    (dict(method="ii"), r"gamma must be positive, got 0\.0"),
    (dict(poles=[-0.02]), r"poles_v and poles must be vectors of one "
                          r"length"),
    (dict(tsr=[12.0, 2.0]), r"tsr must be an increasing vector"),
    (dict(cp=[[0.1, 0.0, 0.0], [0.3, 0.0, 0.0]]),
     r"cp must have shape \(len\(tsr\), len\(pitch\)\) = \(2, 2\)"),
])
def test_bad_estimator_parameters_are_refused(changes, match):
    with pytest.raises(ValueError, match=match):
        WindEstimator(**{**GOOD, **changes})
    WindEstimator(**GOOD)
