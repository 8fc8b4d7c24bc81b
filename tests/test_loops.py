"""Loops: wiring, own gains per block, faults, references, sensors."""

import numpy as np
import pytest
import control as ct

import windctl
from windctl.control import IPParams, PIParams, ip_controller
from windctl.control.faults import (bias_fault, efficiency_fault, torque_actuator,
                            TorqueFault)
from windctl.sim.loops import (high_wind_loop, initial_state, low_wind_loop,
                           wiring)
from windctl.control.references import optimal_speed_reference, rated_reference
from windctl.control.sensors import power_sensor
from windctl.studies.scenarios import run_scenario

IP_T = IPParams(K_P=0.45, alpha=-5e-7, window=1.0, u_min=0, u_max=162e3)
PI_T = PIParams(Kp=5e5, Ki=1e4, u_min=0, u_max=162e3)


@pytest.mark.parametrize("ctrl", [IP_T, PI_T])
def test_low_wind_wiring(ctrl):
    loop = low_wind_loop(ctrl)
    assert wiring(loop) == sorted([
        ("actuator.Tg", "turbine.Tg"),
        ("input.beta", "turbine.beta"),
        ("input.v", "reference.v"), ("input.v", "turbine.v"),
        ("reference.omega_ref", "torque.omega_ref"),
        ("torque.Tg_cmd", "actuator.Tg_cmd"),
        ("turbine.omega", "torque.omega"),
    ])
    assert loop.input_labels == ["v", "beta"] and loop.dt == 0.05


def test_high_wind_wiring():
    loop = high_wind_loop(IPParams(K_P=4, alpha=-1, window=1.0),
                          IPParams(K_P=3, alpha=1000, window=1.0))
    assert wiring(loop) == sorted([
        ("actuator.Tg", "power_sensor.Tg"), ("actuator.Tg", "turbine.Tg"),
        ("input.v", "reference.v"), ("input.v", "turbine.v"),
        ("pitch.beta", "turbine.beta"),
        ("power_sensor.Pe_meas", "torque.Pe_meas"),
        ("reference.Pe_ref", "torque.Pe_ref"),
        ("reference.omega_ref", "pitch.omega_ref"),
        ("torque.Tg_cmd", "actuator.Tg_cmd"),
        ("turbine.omega", "pitch.omega"),
        ("turbine.omega", "power_sensor.omega"),
    ])
    assert {"pitch_F", "torque_F", "Pe", "beta"} <= set(loop.output_labels)


def test_two_controllers_keep_their_own_gains():
    """python-control merges the params of interconnected blocks; windctl
    binds gains at construction, so each iP keeps its own K_P and α."""
    pitch = IPParams(K_P=4, alpha=-1, window=1.0)
    torque = IPParams(K_P=3, alpha=1000, window=1.0)
    loop = high_wind_loop(pitch, torque)
    by_name = {s.name: s for s in loop.syslist}
    assert by_name["pitch"].windctl_design.params == pitch
    assert by_name["torque"].windctl_design.params == torque
    # the pitch block inside the loop computes the law with its own gains:
    # y constant (F_est = −α ū = 25), e = 0.2: u = −(25 + 4·0.2)/(−1)
    x = np.concatenate((np.full(20, 4.8), np.full(20, 25.0), [4.6]))
    y_pitch = by_name["pitch"].output(0, x, [4.8, 4.6])[0]
    np.testing.assert_allclose(y_pitch, 25.0 - 4 * 0.2 / -1, rtol=1e-12)
    # and the params dict at run time does not leak into the blocks
    T = 0.05 * np.arange(41)
    v = np.full_like(T, 16.0)
    sig = dict(v=16.0, omega=4.6, omega_ref=4.6, Tg_cmd=130e3, Tg=130e3,
               beta=21.27, Pe_meas=600e3, Pe_ref=600e3)
    x0 = initial_state(loop, sig)
    a = ct.input_output_response(loop, T, [v], X0=x0)
    b = ct.input_output_response(loop, T, [v], X0=x0,
                                 params={"K_P": 100.0, "alpha": 1.0})
    np.testing.assert_array_equal(a.outputs, b.outputs)


def test_user_block_in_a_loop():
    """A user's own controller block with the loop's signal names."""
    dt = 0.05

    def out(t, x, u, p):               # a plain proportional torque law
        return np.array([np.clip(60e3 + 4e5 * (u[0] - u[1]), 0, 162e3)])

    mine = ct.nlsys(None, out, inputs=["omega", "omega_ref"],
                    outputs=["Tg_cmd"], dt=dt, name="torque")
    loop = low_wind_loop(mine, dt=dt)
    T = dt * np.arange(201)
    r = ct.input_output_response(loop, T, [np.full_like(T, 8.0), 0 * T],
                                 X0=[3.0])
    np.testing.assert_allclose(r.outputs["Tg_cmd"][0], 60e3 + 4e5 * (
        3.0 - windctl.optimal_tip_speed_ratio()[0] * 8 / 21.65))


def test_controller_block_errors():
    bad = ct.nlsys(None, lambda t, x, u, p: u, inputs=["a", "b"],
                   outputs=["c"], dt=0.05, name="torque")
    with pytest.raises(ValueError, match="must have inputs 'omega'"):
        low_wind_loop(bad)
    with pytest.raises(TypeError, match="IPParams, PIParams"):
        low_wind_loop({"K_P": 1})
    other_dt = ip_controller(IP_T, 0.1, u="Tg_cmd", name="torque")
    with pytest.raises(ValueError, match="dt = 0.1"):
        low_wind_loop(other_dt, dt=0.05)


def test_initial_state_errors():
    loop = low_wind_loop(IP_T)
    with pytest.raises(ValueError, match="needs the signal 'Tg_cmd'"):
        initial_state(loop, {"omega": 3.0})


# ---- faults ------------------------------------------------------------------

@pytest.mark.parametrize("fault, before, after", [
    (efficiency_fault(), 100e3, 85e3),
    (bias_fault(), 100e3, 50e3),
    (TorqueFault("efficiency", 0.5, time=10.0), 100e3, 50e3),
])
def test_fault_changes_applied_torque_exactly_at_fault_time(fault, before,
                                                            after):
    act = torque_actuator(fault)
    t_f = fault.time
    for t, expected in [(t_f - 1e-9, before), (t_f, after),
                        (t_f + 100, after), (0.0, before)]:
        np.testing.assert_allclose(act.output(t, [], [100e3]), [expected])


def test_fault_in_a_loop_changes_torque_at_300s():
    """The torque reaching the turbine jumps at the sample t = 300 s."""
    dt = 0.05
    pitch = IPParams(K_P=4, alpha=-1, window=1.0, u_min=0, u_max=45)
    torque = PIParams(Kp=-3e-4, Ki=-2.6e-4, u_min=0, u_max=162e3)
    loop = high_wind_loop(pitch, torque, fault=efficiency_fault())
    T = np.arange(int(round(299 / dt)), int(round(301 / dt)) + 1) * dt
    sig = dict(v=16.0, omega=4.6, omega_ref=4.6, Tg_cmd=130e3, Tg=130e3,
               beta=21.27, Pe_meas=600e3, Pe_ref=600e3)
    r = ct.input_output_response(loop, T, [np.full_like(T, 16.0)],
                                 X0=initial_state(loop, sig))
    ratio = r.outputs["Tg"] / r.outputs["Tg_cmd"]
    k = np.searchsorted(T, 300.0 - 1e-9)
    np.testing.assert_allclose(ratio[:k], 1.0)
    np.testing.assert_allclose(ratio[k:], 0.85)
    # the measured power is the real one: applied torque × speed
    np.testing.assert_allclose(r.outputs["Pe"],
                               r.outputs["Tg"] * r.outputs["omega"])


@pytest.mark.parametrize("args, match", [
    (("slip", 1.0), "allowed: 'efficiency', 'bias'"),
    (("efficiency", 0.0), "efficiency must be positive"),
    (("bias", np.nan), "bias must be finite"),
])
def test_fault_errors(args, match):
    with pytest.raises(ValueError, match=match):
        TorqueFault(*args)


# ---- references and sensors ----------------------------------------------------

def test_optimal_reference_and_filter():
    lam = windctl.optimal_tip_speed_ratio()[0]
    ref = optimal_speed_reference()
    np.testing.assert_allclose(ref.output(0, [], [9.0]), [lam * 9 / 21.65])
    f = optimal_speed_reference(dt=0.1, filter_tau=2.0)
    T = 0.1 * np.arange(201)
    r = ct.input_output_response(f, T, [np.full_like(T, 9.0)],
                                 X0=[lam * 7 / 21.65])
    # first-order step response: 63 % after τ = 2 s (exact discretisation)
    y = r.outputs                       # SISO: squeezed to 1-D
    w7, w9 = lam * 7 / 21.65, lam * 9 / 21.65
    np.testing.assert_allclose((y[20] - w7) / (w9 - w7),
                               1 - np.exp(-2.1 / 2.0), rtol=1e-10)
    with pytest.raises(ValueError, match="needs the sample period"):
        optimal_speed_reference(filter_tau=2.0)


def test_rated_reference():
    r = rated_reference(omega_ref=4.3)
    np.testing.assert_allclose(r.output(0, [], [16.0]), [4.3, 600e3])


def test_power_sensor_is_previous_torque_times_speed():
    s = power_sensor(0.05)
    T = 0.05 * np.arange(4)
    r = ct.input_output_response(s, T, [[4.0, 4.1, 4.2, 4.3],
                                        [1e5, 2e5, 3e5, 4e5]], X0=[5e4])
    np.testing.assert_allclose(np.ravel(r.outputs), [4.0 * 5e4, 4.1 * 1e5,
                                              4.2 * 2e5, 4.3 * 3e5])


def test_power_sensor_applies_the_generator_efficiency():
    s = power_sensor(0.05, windctl.TurbineParams(generator_efficiency=0.9))
    T = 0.05 * np.arange(3)
    r = ct.input_output_response(s, T, [[4.0, 4.1, 4.2], [1e5, 2e5, 3e5]],
                                 X0=[5e4])
    np.testing.assert_allclose(np.ravel(r.outputs),
                               0.9 * np.array([4.0 * 5e4, 4.1 * 1e5,
                                               4.2 * 2e5]))


@pytest.mark.parametrize("engine, jit", [
    ("control", None), ("fast", False),
    pytest.param("fast", True, marks=pytest.mark.skipif(
        not windctl.kernels.numba_available(),
        reason="numba not installed"))])
@pytest.mark.parametrize("eta", [0.9, 0.944])
def test_measured_power_is_eta_torque_speed_on_both_engines(
        monkeypatch, engine, jit, eta):
    """P_e,meas(k) = η T_g(k−1) ω(k) and P_e(k) = η T_g(k) ω(k), from the
    run's own signals."""
    if jit is False:
        monkeypatch.setenv("WINDCTL_NO_NUMBA", "1")
    p = windctl.TurbineParams(generator_efficiency=eta)
    res = run_scenario("high-wind", "pi", engine=engine, duration=10.0,
                       metric_window=(1.0, 10.0), turbine=p)
    tg, omega = res.signal("Tg"), res.signal("omega")
    np.testing.assert_allclose(res.signal("Pe_meas")[1:],
                               eta * tg[:-1] * omega[1:], rtol=1e-12)
    np.testing.assert_allclose(res.signal("Pe"), eta * tg * omega,
                               rtol=1e-12)
