"""The fast engine against the python-control path, sample by sample."""

import dataclasses
import functools

import numpy as np
import pytest

import windctl
from windctl import kernels
from windctl.control import IPParams, PIParams, ip_design
from windctl.control.references import optimal_pitch
from windctl.design.baseline import BaselineParams, baseline_control
from windctl.model.structure import structure_signals
from windctl.model.turbine import load_turbine
from windctl.model.steady import operating_point
from windctl.sim.fast import (low_wind_response, high_wind_response,
                              loop_response)
from windctl.sim.fast import envelope_response as fast_envelope_response
from windctl.sim.loops import Loop
from windctl.sim.run import simulate
from windctl.studies.envelope import (envelope_control, envelope_response,
                                      envelope_wind)
from windctl.studies.scenarios import run_scenario, SCENARIOS

# the python-control runs of the parity tests are cached (_control) and
# shared by the compiled and the plain engine's test: one worker for those
# (the other tests of the module compare both engines in one test)
SHARED = pytest.mark.xdist_group("engine")

HAS_NUMBA = kernels.numba_available()
JITS = [pytest.param(True, id="compiled", marks=pytest.mark.skipif(
    not HAS_NUMBA, reason="numba not installed")),
    pytest.param(False, id="plain")]

#: The fast engine's flavours a test that compares both engines runs:
#: plain Python, and compiled where numba is installed.
ENGINE_JITS = [False] + ([True] if HAS_NUMBA else [])


def _assert_same_outputs(fast, ref, what=""):
    """The fast engine's response `fast` has the python-control path's
    signals `ref`, sample by sample (1e-12 relative, 1e-9 absolute)."""
    assert fast.output_labels == ref.output_labels
    for name in ref.output_labels:
        np.testing.assert_allclose(fast.outputs[name], ref.outputs[name],
                                   rtol=1e-12, atol=1e-9,
                                   err_msg=f"{what} {name}".strip())


# shortened runs for most of the matrix: 10 s, fault at 5 s (the long
# runs below cover the wind schedule's switch)
SHORT = dict(duration=10.0, fault_time=5.0, metric_window=(2.0, 10.0))

#: The long parity runs: 330 s of the high-wind scenario, past the wind's
#: switch to 20 m/s at 300 s and the iP's overspeed near t = 310 s.
LONG = dict(duration=330.0)

CASES = ([(s, c, ()) for s in SCENARIOS for c in ("ip", "pi", "pi-zn")]
         + [(s, "ip", (("window_reading", "samples"),)) for s in SCENARIOS]
         + [("high-wind", "ip", (("estimator", "mean"),)),
            ("low-wind", "ip", (("reference_filter", 2.0),)),
            ("low-wind", "pi", (("reference_filter", 2.0),))]
         + [("low-wind", c, (("low_wind_pitch", "optimal"),))
            for c in ("ip", "pi")]
         # the controllers rate limited at the turbine's actuator limits
         + [(s, c, (("actuators", "realisable"),))
            for s in ("low-wind", "high-wind", "fault-bias")
            for c in ("ip", "pi", "pi-zn")])


@functools.lru_cache(maxsize=None)
def _control(scenario, controller, options, long=False):
    kw = dict(LONG) if long else dict(SHORT)
    return run_scenario(scenario, controller, **kw, **dict(options))


def _fast(monkeypatch, jit, scenario, controller, options, long=False):
    if not jit:
        monkeypatch.setenv("WINDCTL_NO_NUMBA", "1")
    kw = dict(LONG) if long else dict(SHORT)
    return run_scenario(scenario, controller, engine="fast", **kw,
                        **dict(options))


def _assert_parity(a, b):
    ra, rb = a.response, b.response
    assert ra.output_labels == rb.output_labels
    assert ra.input_labels == rb.input_labels
    np.testing.assert_array_equal(ra.time, rb.time)
    np.testing.assert_allclose(rb.outputs["omega"], ra.outputs["omega"],
                               rtol=0, atol=1e-9)
    for s in ("Pe", "Tg", "Tg_cmd"):
        np.testing.assert_allclose(b.signal(s), a.signal(s), rtol=1e-6,
                                   atol=0, err_msg=s)
    if a.options.low_wind_pitch == "optimal":
        # β = argmax Cp(λ, β): Cp is flat to second order at an inner
        # optimum, so a round-off difference in λ (ω agrees to 1e-9) moves
        # the argmax by up to ~1e-7 deg; each engine's β is the exact
        # argmax at its own λ, and the two agree to 1e-6 deg
        lam, beta = b.signal("lambda"), b.signal("beta")
        assert all(beta[k] == optimal_pitch(lam[k])
                   for k in range(0, lam.size, 7))
        np.testing.assert_allclose(b.signal("beta"), a.signal("beta"),
                                   rtol=0, atol=1e-6)
        assert b.signal("beta").max() > 0.5     # the pitch does move
    else:
        np.testing.assert_allclose(b.signal("beta"), a.signal("beta"),
                                   rtol=1e-6, atol=0, err_msg="beta")


@SHARED
@pytest.mark.parametrize("jit", JITS)
@pytest.mark.parametrize("scenario, controller, options", CASES)
def test_parity(monkeypatch, jit, scenario, controller, options):
    a = _control(scenario, controller, options)
    b = _fast(monkeypatch, jit, scenario, controller, options)
    _assert_parity(a, b)
    for key in ("omega_mae", "omega_std", "pt_mean_kw",
                "pitch_rate_limited", "torque_rate_limited",
                "actuators_realisable"):
        np.testing.assert_allclose(b.metrics[key], a.metrics[key],
                                   rtol=1e-9, err_msg=key)
    # a rate is a difference of samples that agree to 1e-6 (beta, Tg_cmd)
    for key in ("pitch_rate_demand_max", "torque_rate_demand_max_knm"):
        np.testing.assert_allclose(b.metrics[key], a.metrics[key],
                                   rtol=1e-6, err_msg=key)


@SHARED
@pytest.mark.parametrize("jit", JITS)
@pytest.mark.parametrize("controller", ["ip", "pi-zn"])
def test_parity_long_run(monkeypatch, jit, controller):
    """Long runs with the paper's sampling: the iP (N = 400 windows,
    sliding sums), and the Z-N PI whose pitch chatters between its limits
    — a loop that amplifies a one-ulp difference to 1e-3 rad/s within 4 s,
    so the engines must agree to the bit (they do: same kernels, same libm
    exp)."""
    a = _control("high-wind", controller, (), long=True)
    b = _fast(monkeypatch, jit, "high-wind", controller, (), long=True)
    _assert_parity(a, b)
    assert b.response.time.size == 6601
    # the overspeed safety metrics agree; the iP crosses 1.2 omega_rated
    # once near t = 310 s, the chattering Z-N PI never does
    for key in ("overspeed_events", "overspeed_time_s", "omega_max_ratio"):
        np.testing.assert_allclose(b.metrics[key], a.metrics[key],
                                   rtol=1e-9, err_msg=key)
    assert a.metrics["overspeed_events"] == (1.0 if controller == "ip"
                                             else 0.0)


def test_result_works_for_both_engines():
    r = run_scenario("fault-bias", "ip", engine="fast", **SHORT)
    df = r.to_pandas(signals="all")
    assert {"torque_F", "pitch_F", "Pe_meas"} <= set(df.columns)
    assert set(r.metrics) >= {"before", "after", "window"}
    assert r.unit("torque_F") == "W/s"


def test_unknown_engine():
    with pytest.raises(ValueError, match="unknown engine 'numba'"):
        run_scenario("low-wind", "pi", engine="numba", duration=5)


def test_custom_block_is_refused():
    block = windctl.control.pi_controller(PIParams(Kp=5e5, Ki=1e4),
                                              0.05, u="Tg_cmd",
                                              name="mine")
    with pytest.raises(TypeError, match="fast engine runs windctl's "
                       "IPParams/PIParams controllers.*engine='control'"):
        run_scenario("low-wind", "pi", controllers={"torque": block},
                     engine="fast", duration=5)
    # the python-control path runs it
    run_scenario("low-wind", "pi", controllers={"torque": block},
                 duration=1)


# --- the O(1) estimator --------------------------------------------------

def _windows(n, steps, seed=0):
    rng = np.random.default_rng(seed)
    t = np.arange(steps + n)
    y = 4.6 + 0.3 * np.sin(0.01 * t) + 0.01 * rng.standard_normal(t.size)
    u = 1.3e5 + 2e4 * np.sin(0.003 * t) + 1e3 * rng.standard_normal(t.size)
    return y, u


@pytest.mark.parametrize("estimator", ["algebraic", "mean"])
def test_sliding_estimator_drift(estimator):
    """Sliding sums (re-synchronised once per window) against the direct
    O(N) form over 60,000 samples, N = 2000 (τ = 20 s at dt = 0.01 s)."""
    dt, n, steps = 0.01, 2000, 60_000
    d = ip_design(IPParams(K_P=0.45, alpha=-5e-7, window=n * dt,
                           estimator=estimator), dt)
    k = kernels.compiled() if HAS_NUMBA else kernels
    y, u = _windows(n, steps)
    est = kernels.EST_ALGEBRAIC if estimator == "algebraic" \
        else kernels.EST_MEAN
    ybuf, ubuf = np.r_[y[:n], y[:n]], np.r_[u[:n], u[:n]]
    sums = np.zeros(5)
    k.ip_sliding_sums(ybuf[:n], ubuf[:n], sums)
    fs, fd = np.empty(steps), np.empty(steps)
    head = 0
    for i in range(steps):
        yk = y[n + i]
        fs[i] = k.ip_sliding_estimate(est, n, dt, d.params.alpha, sums,
                                      ybuf[head], yk)
        fd[i] = k.ip_estimate(d.y_weights, d.u_weights, d.params.alpha,
                              ybuf[head:head + n], ubuf[head:head + n], yk)
        y_old, u_old, u_new = ybuf[head], ubuf[head], u[n + i]
        ybuf[head] = ybuf[head + n] = yk
        ubuf[head] = ubuf[head + n] = u_new
        head = (head + 1) % n
        if (i + 1) % n == 0:
            k.ip_sliding_sums(ybuf[head:head + n], ubuf[head:head + n],
                              sums)
        else:
            k.ip_sliding_push(sums, n, y_old, yk, u_old, u_new)
    # |F| ~ 0.07 rad/s^2 here; the drift is ~1e-13 (measured)
    np.testing.assert_allclose(fs, fd, rtol=0, atol=1e-11)
    # and the estimate is the closed form for a ramp: exact slope
    assert np.max(np.abs(fd)) > 1e-3


@pytest.mark.skipif(not HAS_NUMBA, reason="numba not installed")
def test_sliding_matches_direct_in_a_long_run():
    """600 s at dt = 0.01 s (60,000 samples, N = 2000): the engine with
    the sliding estimator against the engine with the direct one."""
    o = dict(dt=0.01, duration=600.0)
    from windctl.studies.scenarios import ScenarioOptions, paper_ip_params
    opts = ScenarioOptions(**o)
    ctrl = paper_ip_params("high-wind", opts)
    T = 0.01 * np.arange(60_001)
    v = windctl.wind.paper_high_wind(T)
    p = opts.turbine
    w0, tg0 = p.omega_rated, p.power_rated / p.omega_rated
    sig = dict(v=v[0], omega=w0, omega_ref=w0, Tg_cmd=tg0, Tg=tg0,
               beta=30.0, Pe_meas=tg0 * w0, Pe_ref=p.power_rated)
    a, b = (high_wind_response(ctrl["pitch"], ctrl["torque"], T, v, sig,
                               dt=0.01, estimator_form=form)
            for form in ("direct", "sliding"))
    np.testing.assert_allclose(b.outputs["omega"], a.outputs["omega"],
                               rtol=0, atol=1e-9)
    for s in ("Pe", "Tg", "beta"):
        np.testing.assert_allclose(b.outputs[s], a.outputs[s], rtol=1e-6)


# --- errors: block, signal and time ------------------------------------

@pytest.mark.parametrize("engine", ["control", "fast"])
def test_nonfinite_controller_output_names_the_block(engine):
    with pytest.raises(windctl.ModelDomainError,
                       match=r"block 'torque': u \(unsaturated PI output\) "
                             r"= -?inf at t = "):
        run_scenario("high-wind", "pi", engine=engine, duration=5,
                     controllers={"torque": PIParams(Kp=1e308, Ki=1.0)})


@pytest.mark.parametrize("engine", ["control", "fast"])
def test_motoring_torque_stops_at_overspeed(engine):
    motoring = PIParams(Kp=1.0, Ki=0.0, u_min=-1e8, u_max=-0.99e8)
    with pytest.raises(windctl.ModelDomainError,
                       match=r"block 'turbine': omega = .* overspeed.*"
                             r"omega_max = 9.2 rad/s"):
        run_scenario("low-wind", "pi", engine=engine, duration=5,
                     controllers={"torque": motoring})


@pytest.mark.parametrize("jit", [False] + ([True] if HAS_NUMBA else []))
def test_engine_refuses_pitch_below_domain(jit):
    T = 0.05 * np.arange(11)
    with pytest.raises(windctl.ModelDomainError,
                       match=r"beta = -0.9 at t = 0 s .* >= -0.5 deg"):
        low_wind_response(PIParams(Kp=5e5, Ki=1e4), T, 8.0, -0.9,
                          dict(v=8.0, omega=3.1, Tg_cmd=6e4), jit=jit)


def test_engine_bad_grid():
    with pytest.raises(ValueError, match="uniformly spaced"):
        low_wind_response(PIParams(Kp=5e5, Ki=1e4), [0, 0.05, 0.2], 8.0,
                          0.0, dict(v=8.0, omega=3.1, Tg_cmd=6e4))
    with pytest.raises(ValueError, match="initial signal 'Tg_cmd'"):
        low_wind_response(PIParams(Kp=5e5, Ki=1e4), [0, 0.05], 8.0, 0.0,
                          dict(v=8.0, omega=3.1))
    with pytest.raises(ValueError, match="unknown estimator_form"):
        low_wind_response(PIParams(Kp=5e5, Ki=1e4), [0, 0.05], 8.0, 0.0,
                          dict(v=8.0, omega=3.1, Tg_cmd=6e4),
                          estimator_form="fast")


def test_kernels_import_nothing_of_windctl():
    import ast
    import inspect
    for mod in (kernels, windctl.model.aero):
        tree = ast.parse(inspect.getsource(mod))
        names = [n.module or "" for n in ast.walk(tree)
                 if isinstance(n, ast.ImportFrom) and n.level > 0]
        if mod is kernels:
            assert names == []
        else:       # aero -> _checks and kernels only, never turbine
            assert set(names) <= {"_checks", ""}, names


@pytest.mark.parametrize("engine", ["control", "fast"])
def test_nan_initial_pitch_is_refused_at_the_boundary(engine):
    with pytest.raises(ValueError, match="initial_pitch must be finite"):
        run_scenario("high-wind", "ip", engine=engine, duration=5,
                     initial_pitch=float("nan"))


ROSCO_OPTIONS = [
    pytest.param(dict(), id="rosco-settings"),
    pytest.param(dict(speed_filter=2), id="second-order-filter"),
    pytest.param(dict(smoothing=False), id="switching-with-min-pitch"),
    pytest.param(dict(speed_filter=0, peak_shaving=None, smoothing=False),
                 id="plain"),
    pytest.param(dict(wind_estimator="ekf"), id="ekf"),
    pytest.param(dict(torque_control="tsr-tracking"), id="tsr-tracking"),
    pytest.param(dict(wind_estimator="ekf", torque_control="tsr-tracking",
                      tsr=7.0), id="ekf-tsr-tracking"),
    pytest.param(dict(wind_estimator="ekf", torque_control="tsr-tracking",
                      smoothing=False, torque_law="constant-torque"),
                 id="ekf-tsr-switching-constant-torque"),
    pytest.param(dict(wind_estimator="ekf", speed_filter=0),
                 id="ekf-unfiltered"),
    pytest.param(dict(wind_estimator="ii", estimator_gamma=40.0,
                      torque_control="tsr-tracking"), id="ii-tsr-tracking"),
]


@pytest.mark.parametrize("changes", ROSCO_OPTIONS)
def test_parity_baseline_rosco_options(changes):
    """The baseline with ROSCO's options (speed and pitch filters, the
    minimum-pitch table on the filtered wind, set-point smoothing) on the
    rated crossing (20 s), both engines (plain and compiled), sample by
    sample."""
    c = baseline_control("nrel-5mw", BaselineParams(**changes))
    T = 0.05 * np.arange(401)
    v = envelope_wind("rated-crossing", T, "nrel-5mw")
    ref = envelope_response(c, T, v, engine="control")
    assert np.ptp(ref["beta"]) > 1.0 and np.ptp(ref["Tg"]) > 1e4
    for jit in ENGINE_JITS:
        fast = envelope_response(c, T, v, engine="fast", jit=jit)
        for name, x in ref.items():
            np.testing.assert_allclose(fast[name], x, rtol=1e-12, atol=1e-9,
                                       err_msg=f"{name} (jit={jit})")
@pytest.mark.parametrize("structure", ["rigid", "full"])
@pytest.mark.parametrize("changes", [
    dict(wind_estimator="ekf"),
    dict(wind_estimator="ekf", torque_control="tsr-tracking", tsr=7.0),
    dict(wind_estimator="ii", estimator_gamma=40.0)])
def test_engines_agree_on_the_wind_estimate(structure, changes):
    """The estimate v_hat (the loop's extra output with the estimator, after
    the structure's) on both engines, sample by sample, 20 s of the rated
    crossing (the estimate moves by more than 1 m/s); round-off relative to
    each signal's scale (the tower-base moment crosses zero)."""
    t = dataclasses.replace(load_turbine("nrel-5mw"), structure=structure)
    c = baseline_control(t, BaselineParams(**changes))
    T = 0.05 * np.arange(401)
    v = envelope_wind("rated-crossing", T, t)
    ref = simulate(Loop("envelope", {"envelope": c}, t, 0.05), T, v,
                   engine="control")
    assert ref.output_labels[-1] == "v_hat"
    assert np.ptp(ref.outputs["v_hat"]) > 1.0
    for jit in ENGINE_JITS:
        fast = fast_envelope_response(c, T, v, jit=jit)
        assert fast.output_labels == ref.output_labels
        for name in ref.output_labels:
            x = ref.outputs[name]
            np.testing.assert_allclose(
                fast.outputs[name], x, rtol=1e-12,
                atol=max(1e-9, 1e-12 * np.abs(x).max()),
                err_msg=f"{name} (jit={jit})")


# --- the structured turbine (drivetrain torsion, tower fore-aft mode) -------

@pytest.mark.parametrize("structure", ["drivetrain", "tower", "full"])
@pytest.mark.parametrize("controller", ["baseline", "ip", "pi"])
def test_engines_agree_on_the_structured_turbine(structure, controller):
    """NREL 5MW's envelope loop on both engines, 20 s across rated, to the
    rigid loop's tolerances (tests/test_full_envelope.py), every signal
    including the structure's."""
    t = dataclasses.replace(load_turbine("nrel-5mw"),
                            structure=structure)
    c = envelope_control(controller, t)
    T = 0.05 * np.arange(401)
    v = envelope_wind("rated-crossing", T, t)
    ref = simulate(Loop("envelope", {"envelope": c}, t, 0.05), T, v,
                   engine="control")
    extra = list(structure_signals(structure))
    assert ref.output_labels[-len(extra):] == extra
    for jit in ENGINE_JITS:
        _assert_same_outputs(fast_envelope_response(c, T, v, jit=jit), ref)


@pytest.mark.parametrize("controller", ["ip+lpf+notch"])
def test_engines_agree_with_the_speed_filters(controller):
    """The speed low-pass and notch filters in front of the envelope iP,
    baseline and PI on the full structure (the controller measures the
    generator speed): both engines, sample by sample, 15 s across rated."""
    t = dataclasses.replace(load_turbine("nrel-5mw"), structure="full")
    c = envelope_control(controller, t)
    assert (c.speed_filter[0] == 1) == ("lpf" in controller)
    assert (c.notch is not None) == ("notch" in controller)
    T = 0.05 * np.arange(301)
    v = envelope_wind("rated-crossing", T, t)
    ref = simulate(Loop("envelope", {"envelope": c}, t, 0.05), T, v,
                   engine="control")
    plain = simulate(Loop("envelope", {"envelope": envelope_control(
        controller.split("+")[0] + "+nolpf", t)}, t, 0.05), T, v,
        engine="fast")
    # the filters change the run (they are not inert)
    assert np.max(np.abs(plain.outputs["Tg"] - ref.outputs["Tg"])) > 1.0
    for jit in (False, True):
        if jit and not HAS_NUMBA:
            continue
        fast = fast_envelope_response(c, T, v, jit=jit)
        for name in ref.output_labels:
            np.testing.assert_allclose(fast.outputs[name], ref.outputs[name],
                                       rtol=1e-12, atol=1e-9, err_msg=name)


def _nrel_loops(structure):
    """The paper's low- and high-wind loops on NREL 5MW with `structure`
    and PIs sized for it (400 samples, two periods of a sine around 8 and
    16 m/s)."""
    t = dataclasses.replace(load_turbine("nrel-5mw"), structure=structure)
    T = 0.05 * np.arange(401)
    op = operating_point(8.0, t)
    v_low = 8.0 + np.sin(2 * np.pi * T / 10)
    low = Loop("low", {"torque": PIParams(Kp=3e7, Ki=1e7, u_min=0.0,
                                          u_max=t.torque_max)}, t, 0.05,
               start=dict(v=v_low[0], omega=op.omega, Tg_cmd=op.Tg,
                          beta=op.beta))
    op = operating_point(16.0, t)
    high = Loop("high", {"pitch": PIParams(Kp=60.0, Ki=30.0, u_min=0.0,
                                           u_max=30.0),
                         "torque": PIParams(Kp=-0.1, Ki=-1.0, u_min=0.0,
                                            u_max=t.torque_max)}, t, 0.05,
                start=dict(v=16.0, omega=op.omega, omega_ref=op.omega,
                           Tg_cmd=op.Tg, Tg=op.Tg, beta=op.beta,
                           Pe_meas=op.Pe, Pe_ref=op.Pe))
    return T, ((low, v_low, np.full_like(T, op.beta)),
               (high, 16.0 + np.sin(2 * np.pi * T / 10), None))


@pytest.mark.parametrize("structure", ["drivetrain", "tower", "full"])
def test_engines_agree_on_the_structured_paper_loops(structure):
    T, loops = _nrel_loops(structure)
    extra = list(structure_signals(structure))
    for loop, v, beta in loops:
        ref = simulate(loop, T, v, beta=beta, engine="control")
        assert [s for s in ref.output_labels if s in extra] == extra
        for jit in ENGINE_JITS:
            _assert_same_outputs(loop_response(loop, T, v, beta=beta,
                                               jit=jit), ref, loop.kind)


# --- the second-order pitch actuator -----------------------------------------

@pytest.mark.parametrize("structure", ["rigid", "full"])
@pytest.mark.parametrize("controller", ["baseline", "ip", "pi"])
def test_engines_agree_with_the_pitch_actuator(structure, controller):
    """NREL 5MW's envelope loop with the second-order pitch actuator on
    both engines, 30 s across rated, to the rigid loop's tolerances;
    ``beta`` (the actuator's angle) differs from ``beta_cmd``."""
    t = dataclasses.replace(load_turbine("nrel-5mw"), structure=structure,
                            pitch_actuator="second-order")
    c = envelope_control(controller, t)
    T = 0.05 * np.arange(601)
    v = envelope_wind("rated-crossing", T, t)
    ref = simulate(Loop("envelope", {"envelope": c}, t, 0.05), T, v,
                   engine="control")
    extra = list(structure_signals(structure, "second-order"))
    assert ref.output_labels[-2:] == ["beta_cmd", "beta_rate"]
    assert ref.output_labels[-len(extra):] == extra
    assert np.max(np.abs(ref.outputs["beta"] - ref.outputs["beta_cmd"])) \
        > 0.1
    for jit in ENGINE_JITS:
        _assert_same_outputs(fast_envelope_response(c, T, v, jit=jit), ref)


@pytest.mark.parametrize("structure", ["rigid", "full"])
def test_engines_agree_on_the_paper_loops_with_the_pitch_actuator(
        structure):
    """The paper's loops on NREL 5MW with the second-order actuator: the
    high-wind loop's pitch PI, the low-wind loop's held pitch (stepped by
    1 deg at 10 s) and its optimal pitch, both engines."""
    t = dataclasses.replace(load_turbine("nrel-5mw"), structure=structure,
                            pitch_actuator="second-order")
    T, loops = _nrel_loops(structure)
    (low, v_low, beta), (high, v, _) = loops
    held = low.start["beta"] + np.where(T < 10.0, 0.0, 1.0)
    cases = [(dataclasses.replace(high, turbine=t), v, None, 0.01),
             (dataclasses.replace(low, turbine=t), v_low, held, 0.1),
             (dataclasses.replace(low, turbine=t, optimal_pitch=True), v_low,
              None, 0.0)]
    for loop, vk, bk, moved in cases:
        ref = simulate(loop, T, vk, beta=bk, engine="control")
        assert {"beta", "beta_cmd", "beta_rate"} <= set(ref.output_labels)
        gap = np.max(np.abs(ref.outputs["beta"] - ref.outputs["beta_cmd"]))
        assert gap > moved or (moved == 0.0 and gap >= 0.0)
        for jit in ENGINE_JITS:
            _assert_same_outputs(loop_response(loop, T, vk, beta=bk,
                                               jit=jit), ref, loop.kind)
