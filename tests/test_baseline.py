"""The baseline against ROSCO: its pitch schedule and peak-shaving table
against ROSCO's own NREL-5MW DISCON.IN, ROSCO's filters against the
bilinear transform, and the closed loop against ROSCO's compiled library
(steady states 4-24 m/s, a 600 s turbulent record).

The tests that read ROSCO's files or run its library skip when the
``rosco`` package is not installed (``pip install --no-deps rosco``)."""

import math
import os

import numpy as np
import pytest
from scipy import signal

from windctl import kernels
from windctl.control.discon import (read_discon_in, rosco_control,
                                    rosco_test_case)
from windctl.design.baseline import (BaselineParams, baseline_control,
                                     has_thrust_table, peak_shaving_table,
                                     rosco_schedule_winds)
from windctl.model.turbine import load_turbine
from windctl.studies import scenarios
from windctl.model.steady import operating_point
from windctl.studies.envelope import run_envelope


#: ROSCO's library: skipped without the rosco package (conftest.py)
needs_rosco = pytest.mark.rosco

#: ROSCO's input rated wind speed of the NREL 5MW (its toolbox's
#: ``v_rated``); windctl's own is 11.45 m/s.
ROSCO_RATED_WIND = 11.4
NREL = load_turbine("nrel-5mw")


@pytest.fixture(scope="module")
def discon():
    return read_discon_in(os.path.join(rosco_test_case("NREL-5MW"),
                                       "DISCON.IN"))


# ------------------------------------------- the defaults are ROSCO's

def _schema_default(name):
    """The default of an option in ROSCO's toolbox schema."""
    import yaml
    from importlib import resources
    text = resources.files("rosco.toolbox.inputs").joinpath(
        "toolbox_schema.yaml").read_text()
    found = []

    def walk(node):
        if isinstance(node, dict):
            for k, v in node.items():
                if k == name and isinstance(v, dict) and "default" in v:
                    found.append(v["default"])
                walk(v)
    walk(yaml.safe_load(text))
    return found[0]


@needs_rosco
def test_the_defaults_are_roscos(discon):
    """BaselineParams() has ROSCO's features as its NREL-5MW DISCON.IN and
    its toolbox's defaults set them; plain() turns them off."""
    b = BaselineParams()
    assert b.speed_filter == discon["F_LPFType"] == _schema_default(
        "F_LPFType")
    # the corner: ROSCO's toolbox rule, a quarter of the blade edgewise
    # frequency of its NREL5MW.yaml (6.2831853 rad/s), as in its DISCON.IN
    order, corner, _ = b.speed_filter_of(NREL)
    assert order == 1 and b.filter_corner is None
    assert corner == discon["F_LPFCornerFreq"]
    assert b.speed_filter_of("paper-600kw")[0] == 0    # no blade frequency
    assert b.smoothing and discon["SS_Mode"] == _schema_default("SS_Mode")
    assert (b.smoothing_vs_gain, b.smoothing_pc_gain, b.smoothing_corner) \
        == (discon["SS_VSGain"], discon["SS_PCGain"],
            discon["F_SSCornerFreq"]) == (_schema_default("ss_vsgain"),
                                          _schema_default("ss_pcgain"),
                                          _schema_default("f_ss_cornerfreq"))
    assert discon["PS_Mode"] == 1
    assert b.peak_shaving == _schema_default("ps_percent")
    assert b.wind_filter_corner == discon["F_WECornerFreq"] == \
        _schema_default("f_we_cornerfreq")
    c = baseline_control(NREL)
    assert c.speed_filter[:2] == (1, 1.5708)
    assert c.smoothing == (1.0, 0.05, 0.6283)
    np.testing.assert_array_equal(c.min_pitch_table[1],
                                  peak_shaving_table(NREL, 0.8)[1])
    p = baseline_control(NREL, BaselineParams.plain())
    assert (p.speed_filter[0], p.min_pitch_table, p.smoothing) == (0, None,
                                                                   None)


def test_no_peak_shaving_without_ct():
    """The paper's analytic surface has no Ct: the default baseline has no
    minimum-pitch table there (not an error); nor a speed filter (the
    turbine states no blade edgewise frequency); the smoothing it has.
    A corner given sets the filter."""
    assert has_thrust_table(NREL) and not has_thrust_table("paper-600kw")
    c = baseline_control("paper-600kw")
    assert c.min_pitch_table is None
    assert c.speed_filter[0] == 0 and c.smoothing is not None
    c = baseline_control("paper-600kw", BaselineParams(filter_corner=3.0))
    assert c.speed_filter[:2] == (1, 3.0)


# ------------------------------------------------- the schedule (defect 1)

@needs_rosco
@pytest.mark.parametrize("rated_wind", [None, ROSCO_RATED_WIND])
def test_schedule_gains_are_roscos(discon, rated_wind):
    """ROSCO's schedule (its winds, A and B fitted by lines): windctl's
    gains at ROSCO's PC_GS_angles within 1 % of its PC_GS_KP, PC_GS_KI
    (windctl's exact dCp/dbeta of the spline, ROSCO's 1-degree
    differences and constant-aero-power pitch are the rest)."""
    c = baseline_control(NREL, BaselineParams(rated_wind=rated_wind))
    s = c.notes["schedule"]
    kp, ki = s.rosco_gains()
    angles = np.degrees(discon["PC_GS_angles"])
    np.testing.assert_allclose(np.interp(angles, s.beta, kp),
                               discon["PC_GS_KP"], rtol=0.01)
    np.testing.assert_allclose(np.interp(angles, s.beta, ki),
                               discon["PC_GS_KI"], rtol=0.01)
    # the schedule starts where ROSCO's does (3.27 deg), not at fine pitch
    # (windctl's steady pitch of the torque law, ROSCO's of a constant
    # aerodynamic power: within 0.25 deg)
    assert s.v.size == 30 and s.beta[0] == pytest.approx(angles[0],
                                                         abs=0.25)


@needs_rosco
def test_exact_point_schedule_is_the_old_one(discon):
    """schedule="points": the first point at rated + 0.01 m/s, where the
    pitch sensitivity is near zero: 5.8x and 6.0x ROSCO's lowest gains."""
    s = baseline_control(NREL, BaselineParams(schedule="points")).notes[
        "schedule"]
    kp, ki = s.rosco_gains()
    assert s.beta[0] < 0.25
    assert kp[0] / discon["PC_GS_KP"][0] == pytest.approx(5.78, abs=0.01)
    assert ki[0] / discon["PC_GS_KI"][0] == pytest.approx(5.99, abs=0.01)


def test_schedule_winds_are_roscos_linspace():
    np.testing.assert_allclose(rosco_schedule_winds(NREL, 11.4),
                               np.linspace(11.4, 25.0, 31)[1:], rtol=1e-15)


# -------------------------------------------------------- peak shaving

@needs_rosco
def test_peak_shaving_table_is_roscos(discon):
    """On ROSCO's rated wind the table's winds are ROSCO's PS_WindSpeeds
    (to its 4 decimals) and the minimum pitch is within 0.05 deg of its
    PS_BldPitchMin (windctl's Ct is the table's spline, ROSCO's a linear
    interpolation of it)."""
    v, b = peak_shaving_table(NREL, 0.8, ROSCO_RATED_WIND)
    np.testing.assert_allclose(v, discon["PS_WindSpeeds"], atol=5e-5)
    np.testing.assert_allclose(b, np.degrees(discon["PS_BldPitchMin"]),
                               atol=0.05)
    assert b.max() > 18.0 and np.all(b[v < 9.9] == NREL.pitch_min)


def test_peak_shaving_closed_form_at_the_cap():
    """Where the minimum pitch is above fine pitch the table's thrust at
    the unshaved speed is the cap: ½ ρ A V² Ct(λ, β_min) = 0.8 T_peak."""
    v, b = peak_shaving_table(NREL, 0.8)
    rotor = NREL.rotor
    c = baseline_control(NREL, BaselineParams(peak_shaving=0.8))
    np.testing.assert_array_equal(c.min_pitch_table[1], b)
    from_op = [operating_point(float(x), NREL, envelope=False) for x in v]
    area = 0.5 * NREL.rho * math.pi * NREL.radius ** 2
    thrust = np.array([area * x ** 2 * rotor.ct(op.lam, op.beta)
                       for x, op in zip(v, from_op)])
    cap = 0.8 * thrust.max()
    i = int(np.argmax(b > 1.0))                 # the first shaved wind
    shaved = area * v[i] ** 2 * rotor.ct(from_op[i].lam, b[i])
    assert shaved == pytest.approx(cap, rel=0.01)


def test_peak_shaving_needs_a_ct_table():
    with pytest.raises(ValueError, match="needs a rotor table with Ct"):
        peak_shaving_table("paper-600kw")


# ------------------------------------------------------------ filters

@pytest.mark.parametrize("corner", [0.2, 1.5708, 10.0])
def test_first_order_filter_is_the_bilinear_transform(corner):
    """ROSCO's LPFilter is ω_c/(s + ω_c) by Tustin's rule: scipy's
    bilinear + lfilter, started at steady state, give the same samples."""
    dt = 0.05
    rng = np.random.default_rng(1)
    x = 3.0 + rng.standard_normal(400)
    b, a = signal.bilinear([corner], [1.0, corner], fs=1 / dt)
    ref, _ = signal.lfilter(b, a, x, zi=signal.lfilter_zi(b, a) * x[0])
    y = np.empty_like(x)
    x1 = y1 = math.nan
    for k, xk in enumerate(x):
        y[k] = kernels.low_pass_first(xk, x1, y1, corner, dt)
        x1, y1 = xk, y[k]
    np.testing.assert_allclose(y, ref, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("corner, damping", [(1.5708, 0.7), (0.4, 0.3)])
def test_second_order_filter_is_the_bilinear_transform(corner, damping):
    dt = 0.05
    rng = np.random.default_rng(2)
    x = -1.0 + rng.standard_normal(400)
    b, a = signal.bilinear([corner ** 2],
                           [1.0, 2 * damping * corner, corner ** 2],
                           fs=1 / dt)
    ref, _ = signal.lfilter(b, a, x, zi=signal.lfilter_zi(b, a) * x[0])
    y = np.empty_like(x)
    x1 = x2 = y1 = y2 = math.nan
    for k, xk in enumerate(x):
        y[k] = kernels.low_pass_second(xk, x1, x2, y1, y2, corner, damping,
                                       dt)
        if k == 0:
            x1 = y1 = xk                    # ROSCO's reset: all at x
        x2, x1, y2, y1 = x1, xk, y1, y[k]
    np.testing.assert_allclose(y, ref, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("freq, num, den", [(13.967, 0.0, 0.25),
                                             (2.0, 0.1, 0.5)])
def test_notch_filter_is_the_bilinear_transform(freq, num, den):
    """ROSCO's NotchFilter is (s² + 2β_num ω s + ω²)/(s² + 2β_den ω s + ω²)
    by Tustin's rule: scipy's bilinear + lfilter, started at steady state,
    give the same samples; with β_num = 0 a sine at ω_n is removed."""
    dt = 0.05
    rng = np.random.default_rng(3)
    x = 1.2 + rng.standard_normal(400)
    b, a = signal.bilinear([1.0, 2 * num * freq, freq ** 2],
                           [1.0, 2 * den * freq, freq ** 2], fs=1 / dt)
    ref, _ = signal.lfilter(b, a, x, zi=signal.lfilter_zi(b, a) * x[0])

    def run(x):
        y = np.empty_like(x)
        x1 = x2 = y1 = y2 = math.nan
        for k, xk in enumerate(x):
            y[k] = kernels.notch_filter(xk, x1, x2, y1, y2, freq, num, den,
                                        dt)
            if k == 0:
                x1 = y1 = xk                    # ROSCO's reset: all at x
            x2, x1, y2, y1 = x1, xk, y1, y[k]
        return y

    np.testing.assert_allclose(run(x), ref, rtol=1e-12, atol=1e-12)
    if num == 0.0:
        # the digital notch sits at the pre-warped frequency of ω_n
        wd = 2 / dt * math.atan(freq * dt / 2)
        t = dt * np.arange(4000)
        y = run(np.sin(wd * t))
        assert np.max(np.abs(y[-400:])) < 1e-6


def test_smoothing_shift_is_roscos_formula():
    c = baseline_control(NREL)
    ep = c.parameter_array(0.05)
    # 10 deg above the minimum pitch at 4.5 MW
    got = kernels.smoothing_shift(12.0, 2.0, 4.5e6, ep)
    want = (math.radians(10.0) / 0.524 * 1.0
            - 0.5e6 / 5e6 * 0.05) * NREL.omega_rated
    assert got == pytest.approx(want, rel=1e-14)


# ----------------------------------------------------------- bad input

@pytest.mark.parametrize("changes, match", [
    (dict(speed_filter=3), "unknown speed_filter 3"),
    (dict(filter_corner=0.0), "filter_corner must be positive"),
    (dict(peak_shaving=1.2), r"peak_shaving = 1.2 must be in \(0, 1\]"),
    (dict(peak_shaving=0.0), "peak_shaving must be positive"),
    (dict(gearbox_efficiency=1.5),
     r"gearbox_efficiency = 1.5 must be in \(0, 1\]"),
    (dict(schedule="exact"), "unknown schedule 'exact'"),
    (dict(smoothing_pc_gain=-0.1), "smoothing_pc_gain must be non-negative"),
    (dict(rated_wind=-1.0), "rated_wind must be positive"),
])
def test_bad_options_are_refused(changes, match):
    with pytest.raises(ValueError, match=match):
        BaselineParams(**changes)


def test_smoothing_must_be_a_bool():
    with pytest.raises(TypeError, match="smoothing must be True or False"):
        BaselineParams(smoothing="yes")


def test_gearbox_efficiency_scales_the_region2_gain():
    k0 = baseline_control(NREL).K
    assert baseline_control(NREL, BaselineParams(
        gearbox_efficiency=0.95)).K == pytest.approx(0.95 * k0, rel=1e-15)


# ------------------------------------------------- against ROSCO itself

def _steady(control, v, duration):
    w = np.full(int(round(duration / 0.05)) + 1, float(v))
    s = run_envelope("steady", turbine=NREL, engine="fast", control=control,
                     duration=duration, wind=w).signals
    return s["beta"][-1], s["Pe"][-1]


@needs_rosco
def test_steady_states_match_rosco():
    """At every wind 4-24 m/s, after 60 s of steady wind: pitch within
    0.05 deg and power within 0.2 % of ROSCO's library with its NREL-5MW
    DISCON.IN (peak shaving sets the pitch at 10-12 m/s)."""
    base = baseline_control(NREL, BaselineParams(
        rated_wind=ROSCO_RATED_WIND))
    rosco = rosco_control(NREL)
    for v in range(4, 25):
        b, p = _steady(base, v, 60.0)
        rb, rp = _steady(rosco, v, 60.0)
        assert abs(b - rb) <= 0.05, (v, b, rb)
        assert abs(p / rp - 1) <= 2e-3, (v, p, rp)
        if v == 11:
            assert b > 2.3                  # shaved: not at fine pitch


@needs_rosco
def test_turbulent_record_matches_rosco():
    """600 s of class-B turbulence at 16 m/s (seed 0): energy within
    0.5 %, pitch travel and rotor-speed std within 15 %, no drop to fine
    pitch above rated."""
    o = scenarios.ScenarioOptions(turbine=NREL, wind_mean=16.0,
                                  turbulence_class="B", seed=0,
                                  duration=600.0)
    T, v = scenarios.load_case_wind("turbulent", o)
    out = {}
    params = BaselineParams(rated_wind=ROSCO_RATED_WIND)
    for c, kw in (("baseline", dict(params=params)), ("rosco", {})):
        s = run_envelope("turbulent", c, NREL, engine="fast", wind=v,
                         duration=600.0, dt=o.dt, **kw).signals
        at_fine = s["beta"] <= NREL.pitch_min + 1e-9
        out[c] = dict(energy=np.trapezoid(s["Pe"], T),
                      travel=np.sum(np.abs(np.diff(s["beta"]))),
                      wstd=np.std(s["omega"]),
                      drops=int(np.sum(at_fine[1:] & ~at_fine[:-1]
                                       & (v[1:] > ROSCO_RATED_WIND))))
    b, r = out["baseline"], out["rosco"]
    assert abs(b["energy"] / r["energy"] - 1) <= 0.005
    assert abs(b["travel"] / r["travel"] - 1) <= 0.15
    assert abs(b["wstd"] / r["wstd"] - 1) <= 0.15
    assert b["drops"] <= r["drops"]
