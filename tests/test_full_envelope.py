"""Full-envelope runs: switching, rate limits, domain, engines, baseline."""

import numpy as np
import pytest
from scipy import signal

import windctl
from windctl import kernels
from windctl.design.baseline import (baseline_control, BaselineParams,
                                          torque_pi_gains)
from windctl.design.envelope import ip_envelope_control
from windctl.model.steady import region2_gain
from windctl.studies.envelope import (run_envelope, envelope_control,
                                   envelope_response, envelope_wind,
                                   ENVELOPE_SCENARIOS)
from windctl.design.schedule import pitch_gain_schedule
from windctl.model.turbine import TurbineParams, load_turbine

# the module fixture (ramps: 600 s envelope runs) is computed once: one
# worker for the module
pytestmark = pytest.mark.xdist_group("full_envelope")

NREL = load_turbine("nrel-5mw")


@pytest.fixture(scope="module")
def ramps():
    runs = {(t, c): run_envelope("envelope-ramp", c, t, duration=600.0,
                                 engine="fast")
            for t in ("paper-600kw", "nrel-5mw")
            for c in ("baseline", "ip", "pi")}
    for t in ("paper-600kw", "nrel-5mw"):     # ROSCO's features off
        runs[(t, "baseline-plain")] = run_envelope(
            "envelope-ramp", "baseline", t, duration=600.0, engine="fast",
            params=BaselineParams.plain())
    return runs


@pytest.mark.parametrize("turbine", ["paper-600kw", "nrel-5mw"])
@pytest.mark.parametrize("controller", ["baseline", "baseline-plain", "ip",
                                        "pi"])
def test_ramp_crosses_rated_both_ways_within_the_rate_limits(
        ramps, turbine, controller):
    r = ramps[(turbine, controller)]
    p = r.turbine
    mode = r.signals["mode"]
    # crosses rated up (torque loop -> pitch) and down (pitch -> torque)
    changes = np.diff(mode)
    assert np.sum(changes > 0) >= 1 and np.sum(changes < 0) >= 1
    assert mode[0] == 0 and mode[-1] == 0 and mode[mode.size // 2] == 1
    dt = r.T[1] - r.T[0]
    dT = np.abs(np.diff(r.signals["Tg"]))
    db = np.abs(np.diff(r.signals["beta"]))
    # the turbine's rate limits (NREL: 3.88 MN*m/s, 10 deg/s) hold on
    # every sample, the switches included
    assert np.all(dT <= p.torque_rate_max * dt * (1 + 1e-12))
    assert np.all(db <= p.pitch_rate_max * dt * (1 + 1e-12))
    # never leaves the model's domain (the run would have raised) and the
    # table's ranges hold on every sample
    lam = r.signals["lambda"]
    lo, hi = p.surface.lambda_range
    assert np.all((lam >= lo) & (lam <= hi))
    assert np.all(r.signals["beta"] >= p.pitch_min)
    assert np.all(r.signals["beta"] <= p.pitch_max)
    # the mode (torque loop 0 / pitch active 1) of sample k + 1 is
    # "β(k) left the minimum pitch": with a fixed minimum (no peak-shaving
    # table) exactly "β(k) left fine pitch"; with the table (the default
    # baseline on a turbine with Ct) the minimum is at or above fine pitch
    above_fine = r.signals["beta"][:-1] > p.pitch_min
    if r.control.min_pitch_table is None:
        np.testing.assert_array_equal(mode[1:], above_fine)
    else:
        assert np.all(above_fine[mode[1:] == 1])
        assert np.sum(above_fine & (mode[1:] == 0)) > 0   # shaved at rest


def test_nrel_ramp_switching_without_jumps(ramps):
    r = ramps[("nrel-5mw", "baseline")]
    p = r.turbine
    i = np.flatnonzero(np.diff(r.signals["mode"]))
    dT = np.abs(np.diff(r.signals["Tg"]))
    assert np.all(dT[max(i[0] - 5, 0):i[0] + 5] <= p.torque_rate_max * 0.05
                  * (1 + 1e-12))
    # region 3: electrical power held at rated (constant-power law)
    m = r.signals["mode"] > 0.5
    pe = r.signals["Pe"][m][200:-200]
    assert abs(np.median(pe) / 5e6 - 1) < 2e-3


@pytest.mark.parametrize("controller", ["baseline-plain", "baseline"])
def test_baseline_region2_is_k_omega_squared(ramps, controller):
    r = ramps[("nrel-5mw", controller)]
    c = r.control
    K = region2_gain("nrel-5mw")
    assert c.K == K
    np.testing.assert_allclose(c.turbine.to_generator_torque(K) / 97 ** 2,
                               2.3105537, rtol=1e-7)
    # on the slow ramp, well below rated: T_g = K ω² exactly (the PI sits
    # at its lower saturation), ω the measured speed or, with ROSCO's
    # first-order filter (the default), the speed filtered by Tustin's
    # rule (scipy's bilinear + lfilter, started at steady state)
    w, tg, v = r.signals["omega"], r.signals["Tg"], r.v
    order, corner, _ = c.speed_filter
    if order:
        assert (order, corner) == (1, 1.5708)
        b, a = signal.bilinear([corner], [1.0, corner], fs=1 / 0.05)
        w, _ = signal.lfilter(b, a, w, zi=signal.lfilter_zi(b, a) * w[0])
    sel = (v > 5.0) & (v < 9.0)
    np.testing.assert_allclose(tg[sel], K * w[sel] ** 2, rtol=1e-12)


def test_baseline_pitch_schedule_is_the_pole_placement_schedule():
    c = baseline_control("nrel-5mw", BaselineParams(zeta=0.8, omega_n=0.5,
                                                    schedule="points"))
    beta, kp, ki = c.pitch_schedule
    s = pitch_gain_schedule("nrel-5mw", v=[14.0, 20.0], zeta=0.8,
                            omega_n=0.5)
    for j, b in enumerate(s.beta):
        got = (kernels.interp_clamped(b, beta, kp),
               kernels.interp_clamped(b, beta, ki))
        np.testing.assert_allclose(got, (s.Kp[j], s.Ki[j]), rtol=1e-12)
    # closed loop of the linearised rotor with these gains: poles at
    # s² + 2 ζ ω_n s + ω_n² (windctl's PI: e = y − r)
    for j in range(s.v.size):
        a, b = s.A[j], s.B[j]
        # ẋ = a x + b β, β = Kp x + Ki ∫x:  s² − (a + b Kp) s − b Ki
        poles = np.roots([1.0, -(a + b * s.Kp[j]), -b * s.Ki[j]])
        wn = np.sqrt(np.prod(poles).real)
        zeta = -np.sum(poles).real / (2 * wn)
        np.testing.assert_allclose([zeta, wn], [0.8, 0.5], rtol=1e-10)


def test_torque_pi_gains_by_pole_placement():
    kp, ki = torque_pi_gains(NREL, 0.7, 0.15)
    op = windctl.operating_point(1.26711 * 63 / 7.5, NREL)
    s = windctl.model.linear.torque_sensitivities(op, NREL)
    a = (s.dTt_domega - NREL.damping) / NREL.inertia
    b = -1.0 / NREL.inertia
    # closed loop s² − (a − b Kp') s + b Ki' with Kp' = −Kp (e = r − y)
    poles = np.roots([1.0, -(a + b * kp), -b * ki])
    wn = np.sqrt(np.prod(poles).real)
    np.testing.assert_allclose([-np.sum(poles).real / (2 * wn), wn],
                               [0.7, 0.15], rtol=1e-10)


@pytest.mark.parametrize("controller", ["baseline", "ip", "pi"])
@pytest.mark.parametrize("turbine", ["paper-600kw", "nrel-5mw"])
def test_engines_agree(controller, turbine):
    c = envelope_control(controller, turbine)
    T = 0.05 * np.arange(601)
    v = envelope_wind("rated-crossing", T, turbine)
    ref = envelope_response(c, T, v, engine="control")
    for jit in (False, True):
        if jit and not kernels.numba_available():
            continue
        fast = envelope_response(c, T, v, engine="fast", jit=jit)
        for name, x in ref.items():
            np.testing.assert_allclose(fast[name], x, rtol=1e-12,
                                       atol=1e-9, err_msg=name)


def test_envelope_metrics_energy_and_regions(ramps):
    r = ramps[("nrel-5mw", "baseline")]
    m = r.metrics
    e = np.sum(0.5 * (r.signals["Pe"][1:] + r.signals["Pe"][:-1])) * 0.05
    np.testing.assert_allclose(m["energy_mwh"], e / 3.6e9, rtol=1e-12)
    assert sum(m["time_region"].values()) == pytest.approx(600.05)
    np.testing.assert_allclose(
        m["pitch_travel_deg"],
        np.sum(np.abs(np.diff(r.signals["beta"]))), rtol=1e-12)


def test_ip_with_the_papers_window_stalls_nrel_after_a_step_down():
    """The paper's τ = 20 s on the 5 MW rotor: the pitch iP returns to
    fine pitch too slowly after the step down at 200 s, the constant-power
    torque stalls the rotor and λ leaves the table — a named error."""
    with pytest.raises(windctl.ModelDomainError,
                       match=r"lambda = 1\.9.*t = 216\..*covers lambda"):
        run_envelope("gust-step", "ip", "nrel-5mw", engine="fast")
    r = run_envelope("gust-step", "ip", "nrel-5mw", window=2.0, engine="fast")
    assert r.metrics["omega_max"] < 1.8


def test_bad_names():
    with pytest.raises(ValueError, match="scenario"):
        run_envelope("envelope", "baseline", engine="fast")
    with pytest.raises(ValueError, match="controller"):
        envelope_control("bladed", "nrel-5mw")
    with pytest.raises(ValueError, match="torque_law"):
        BaselineParams(torque_law="constant-speed")


@pytest.mark.parametrize("scenario", ENVELOPE_SCENARIOS)
def test_winds_stay_in_the_envelope(scenario):
    T = 0.05 * np.arange(12001)
    v = envelope_wind(scenario, T, NREL)
    assert np.all(v >= 3.0) and np.all(v <= 25.0)
    assert v.min() < windctl.rated_wind_speed(NREL) < v.max()


@pytest.mark.parametrize("kw,match", [
    (dict(torque_mode="fast"), "torque_mode must be"),
    (dict(torque_law="constant-speed"), "torque_law must be"),
    (dict(torque_gains=None), "exactly one of torque_gains"),
    (dict(pitch_schedule=None), "exactly one of pitch_schedule"),
])
def test_envelope_control_refuses_bad_laws(kw, match):
    from windctl.control.envelope import EnvelopeControl
    base = dict(name="x", turbine=NREL, torque_mode="baseline",
                torque_law="constant-power", torque_gains=(1.0, 1.0),
                pitch_schedule=(np.zeros(1), np.ones(1), np.ones(1)))
    base.update(kw)
    with pytest.raises(ValueError, match=match):
        EnvelopeControl(**base)


def test_envelope_loop_needs_an_envelope_control():
    from windctl.sim.loops import envelope_loop
    with pytest.raises(TypeError, match="control must be an EnvelopeControl"):
        envelope_loop("baseline", 0.05, 8.0)


@pytest.mark.parametrize("scenario", ["rated-crossing", "gust-step"])
@pytest.mark.parametrize("controller,opts", [("baseline", {}),
                                             ("ip", {"window": 2.0}),
                                             ("pi", {})])
def test_rate_limits_hold_when_crossing_rated_all_the_time(
        scenario, controller, opts):
    r = run_envelope(scenario, controller, "nrel-5mw", engine="fast", **opts)
    mode = r.signals["mode"]
    assert np.sum(np.diff(mode) > 0) >= 2 and np.sum(np.diff(mode) < 0) >= 2
    dT = np.abs(np.diff(r.signals["Tg"]))
    db = np.abs(np.diff(r.signals["beta"]))
    assert dT.max() <= 3.88e6 * 0.05 * (1 + 1e-12)
    assert db.max() <= np.degrees(0.1745) * 0.05 * (1 + 1e-12)
    lam = r.signals["lambda"]
    assert lam.min() >= 2.0 and lam.max() <= 14.5


def test_ip_alpha_schedule_keeps_the_papers_ratio():
    from windctl.model.linear import torque_sensitivities
    c = ip_envelope_control(NREL, window=2.0, scheduled=True)
    beta, alpha = c.pitch_alpha_schedule
    paper = TurbineParams()
    op0 = windctl.operating_point(16.0, paper)
    b0 = torque_sensitivities(op0, paper).dTt_dbeta / paper.inertia
    for v in (12.0, 18.0, 25.0):
        op = windctl.operating_point(v, NREL)
        b = torque_sensitivities(op, NREL).dTt_dbeta / NREL.inertia
        got = kernels.interp_clamped(op.beta, beta, alpha)
        np.testing.assert_allclose(got / b, -1.0 / b0, rtol=1e-9)
    # and the kernel uses it: the run differs from the fixed-alpha iP
    a = run_envelope("rated-crossing", control=c, turbine=NREL,
                     duration=100.0, engine="fast")
    f = run_envelope("rated-crossing", "ip", NREL, duration=100.0,
                     window=2.0, engine="fast")
    assert not np.array_equal(a.signals["beta"], f.signals["beta"])
    with pytest.raises(ValueError, match="needs a pitch iP"):
        from dataclasses import replace
        replace(baseline_control(NREL), pitch_alpha_schedule=(beta, alpha))


def test_kernel_lookup_is_the_schedules_gains_at():
    c = baseline_control("nrel-5mw")
    sched = c.notes["schedule"]
    beta, kp, ki = c.pitch_schedule
    for b in np.linspace(beta[0], beta[-1], 37):
        ref = sched.gains_at(b)
        got = (kernels.interp_clamped(b, beta, kp),
               kernels.interp_clamped(b, beta, ki))
        np.testing.assert_allclose(got, ref, rtol=1e-12)
    # beyond the ends the kernel holds the end gains (ROSCO), gains_at
    # refuses
    assert kernels.interp_clamped(-1.0, beta, kp) == kp[0]
    assert kernels.interp_clamped(40.0, beta, kp) == kp[-1]
    with pytest.raises(ValueError, match="outside the schedule"):
        sched.gains_at(40.0)


def test_baseline_region_15_holds_the_minimum_speed():
    """Below cut-in λ_opt V / R < ω_min: the baseline's region-1.5 PI
    lowers the torque so that the rotor settles at ω_min, where the
    torque balances the aerodynamic torque (K_t = 0)."""
    c = baseline_control(NREL)
    T = 0.05 * np.arange(12001)
    v = np.where(T < 20.0, 3.0, 2.5)
    s = envelope_response(c, T, v, engine="fast", jit=False)
    np.testing.assert_allclose(s["omega"][-200:], NREL.omega_min,
                               rtol=1e-4)
    tt = windctl.aero_torque(s["omega"][-1], 2.5, 0.0, NREL)
    np.testing.assert_allclose(s["Tg"][-1], tt, rtol=1e-3)
    assert s["Tg"][-1] < c.K * s["omega"][-1] ** 2     # below the K ω² law
    ref = envelope_response(c, T[:801], v[:801], engine="control")
    np.testing.assert_allclose(s["Tg"][:801], ref["Tg"], rtol=1e-12)


@pytest.mark.parametrize("controller", ["baseline", "pi"])
def test_a_given_wind_series_is_the_scenarios_run(controller):
    """``wind=`` runs the same loop: the gust-step's own wind passed as a
    series gives the gust-step run sample for sample."""
    ref = run_envelope("gust-step", controller, "nrel-5mw", duration=100, engine="fast")
    v = envelope_wind("gust-step", ref.T, "nrel-5mw")
    r = run_envelope("turbulent", controller, "nrel-5mw", duration=100,
                     wind=v, engine="fast")
    assert r.scenario == "turbulent"
    for name, x in ref.signals.items():
        np.testing.assert_array_equal(r.signals[name], x, err_msg=name)
    assert r.metrics["energy_mwh"] == ref.metrics["energy_mwh"]


def test_a_wind_series_of_another_length_is_refused():
    with pytest.raises(ValueError, match=r"wind has shape \(100,\); the "
                       "grid of duration 100 s at dt 0.05 s has 2001"):
        run_envelope("turbulent", "pi", "nrel-5mw", duration=100,
                     wind=np.full(100, 8.0), engine="fast")
    with pytest.raises(ValueError, match="scenario"):
        run_envelope("turbulent", "pi", "nrel-5mw", wind=np.full(100, 8.0), engine="fast")


def _users_torque_law(k):
    """A home-made region-2 law T_g = k ω² as a static python-control block."""
    import control as ct
    return ct.nlsys(None, lambda t, x, u, prm: np.array([k * u[0] ** 2]),
                    inputs=["omega"], outputs=["Tg_law"], dt=None,
                    name="my_torque")


def test_a_users_block_replaces_the_torque_law():
    """The envelope loop on python-control with a home-made torque law:
    while the torque loop acts (mode 0) the applied torque is that law,
    clipped to [0, T_rated] and then to the rate limit, recomputed here from
    the run's own ω; with the pitch active, the constant-power law."""
    import dataclasses
    lam = windctl.optimal_tip_speed_ratio(turbine=NREL)[0]
    k = region2_gain(NREL)
    c = dataclasses.replace(baseline_control(NREL, BaselineParams.plain()),
                            name="mine",
                            torque_mode="track", torque_gains=None,
                            torque_block=_users_torque_law(k), lam_opt=lam)
    r = run_envelope("rated-crossing", control=c, turbine=NREL,
                     engine="control", duration=60.0)
    w, tg, mode = r.signals["omega"], r.signals["Tg"], r.signals["mode"]
    step = NREL.torque_rate_max * 0.05
    acts = (mode[1:] == 0) & (mode[:-1] == 0)
    law = np.clip(k * w[1:] ** 2, 0.0, NREL.torque_rated)
    want = np.clip(law, tg[:-1] - step, tg[:-1] + step)
    assert acts.sum() > 100 and (~acts).sum() > 100   # both regimes
    np.testing.assert_allclose(tg[1:][acts], want[acts], rtol=1e-12)
    pitched = (mode[1:] == 1) & (mode[:-1] == 1)
    power = NREL.power_rated / (NREL.generator_efficiency * w[1:])
    want3 = np.clip(np.clip(power, 0.0, NREL.torque_max), tg[:-1] - step,
                    tg[:-1] + step)
    np.testing.assert_allclose(tg[1:][pitched], want3[pitched], rtol=1e-12)


def test_a_users_block_runs_on_python_control_only():
    import dataclasses
    c = dataclasses.replace(baseline_control(NREL), torque_mode="track",
                            torque_gains=None,
                            torque_block=_users_torque_law(1.0))
    with pytest.raises(TypeError, match="runs on python-control only"):
        run_envelope("gust-step", control=c, turbine=NREL, engine="fast",
                     duration=10.0)


def test_law_block_checks():
    import dataclasses
    import control as ct
    base = baseline_control(NREL)
    with pytest.raises(ValueError, match="exactly one of torque_gains"):
        dataclasses.replace(base, torque_block=_users_torque_law(1.0))
    wrong = ct.nlsys(None, lambda t, x, u, p: u, inputs=["omega"],
                     outputs=["Tg"], dt=None)
    with pytest.raises(ValueError, match="one output 'Tg_law'"):
        dataclasses.replace(base, torque_mode="track", torque_gains=None,
                            torque_block=wrong)
    wrong = ct.nlsys(None, lambda t, x, u, p: u, inputs=["Pe"],
                     outputs=["Tg_law"], dt=None)
    with pytest.raises(ValueError, match="inputs must be among"):
        dataclasses.replace(base, torque_mode="track", torque_gains=None,
                            torque_block=wrong)


# ------------------------------------------------ speed and notch filters

def test_ip_takes_the_baselines_speed_filter():
    """speed_filter is off by default; on, it is the baseline's filter (its
    corner and damping: ROSCO's NREL-5MW values) unless given (the PI's
    option is the same function: pi_envelope_control)."""
    make = ip_envelope_control
    b = BaselineParams()
    assert make("nrel-5mw").speed_filter[0] == 0
    assert make("nrel-5mw", speed_filter=1).speed_filter == \
        b.speed_filter_of("nrel-5mw") == (1, 1.5708, 0.7)
    # a turbine that states no blade edgewise frequency needs a corner
    with pytest.raises(ValueError, match="needs filter_corner: the turbine "
                       "states no blade_edgewise_frequency"):
        make("paper-600kw", speed_filter=1)
    assert make("paper-600kw", speed_filter=1,
                filter_corner=2.0).speed_filter == (1, 2.0, 0.7)
    assert make("nrel-5mw", speed_filter=2, filter_corner=3.0,
                filter_damping=0.5).speed_filter == (2, 3.0, 0.5)
    # the gains do not depend on the filter
    on, off = make("nrel-5mw", speed_filter=1), make("nrel-5mw")
    assert on.torque_ip == off.torque_ip and on.pitch_ip == off.pitch_ip


@pytest.mark.parametrize("kw, match", [
    (dict(speed_filter=3), "unknown speed_filter 3"),
    (dict(speed_filter=1, filter_corner=-1.0), "filter_corner"),
    (dict(speed_filter=2, filter_damping=0.0), "filter_damping"),
])
def test_ip_speed_filter_refuses_bad_values(kw, match):
    with pytest.raises(ValueError, match=match):
        ip_envelope_control("nrel-5mw", **kw)


def test_controller_variants():
    from windctl.studies.envelope import controller_variant
    assert controller_variant("pi+lpf+notch") == (
        "pi", {"speed_filter": 1, "notch": "drivetrain"})
    assert controller_variant("baseline+lpf+nolpf") == (
        "baseline", {"speed_filter": 0})
    c = envelope_control("baseline+lpf", NREL)
    assert c.speed_filter[0] == 1 and c.notes["params"].speed_filter == 1
    with pytest.raises(ValueError, match="unknown variant 'fast'; allowed: "
                                         "lpf, nolpf, notch"):
        controller_variant("ip+fast")
    with pytest.raises(ValueError, match="unknown controller 'pid'"):
        controller_variant("pid+lpf")
    with pytest.raises(ValueError, match="ROSCO's compiled controller"):
        controller_variant("rosco+lpf")


def test_drivetrain_notch_is_the_two_mass_frequency():
    """At the free–free two-mass frequency √(k (J_r + N² J_g)/(J_r N² J_g))
    of NREL 5MW's structural data, ROSCO's β (0, 0.25); a rigid turbine's
    controller carries the same notch."""
    from windctl.design.envelope import drivetrain_notch
    import dataclasses
    s = NREL.structural
    jr, jg = NREL.rotor_inertia, NREL.gearbox_ratio ** 2 * \
        NREL.generator_inertia
    w = np.sqrt(s.shaft_stiffness * (jr + jg) / (jr * jg))
    assert drivetrain_notch(NREL) == pytest.approx((w, 0.0, 0.25),
                                                   rel=1e-14)
    full = dataclasses.replace(NREL, structure="full")
    assert envelope_control("ip+notch", full).notch == \
        envelope_control("ip+notch", NREL).notch
    with pytest.raises(ValueError, match="beta_den"):
        drivetrain_notch(NREL, beta_den=0.0)


@pytest.mark.parametrize("notch, match", [
    ((100.0, 0.0, 0.25), r"the notch frequency 100 rad/s is above the "
                         r"Nyquist frequency pi/dt = 62.8319 rad/s of dt = "
                         r"0.05 s; dt < 0.0314159 s resolves it"),
    ((10.0, -0.1, 0.25), "F_NotchBetaNum"),
    ((10.0, 0.0, float("nan")), "F_NotchBetaDen"),
    ((0.0, 0.0, 0.25), "notch frequency"),
])
def test_notch_refuses_bad_values(notch, match):
    with pytest.raises(ValueError, match=match):
        envelope_control("ip", NREL, notch=notch).parameter_array(0.05)
