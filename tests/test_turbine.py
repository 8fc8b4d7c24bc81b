"""The turbine block: parameters, continuous and sampled blocks, domain."""

import dataclasses

import numpy as np
import pytest
import control as ct
from scipy.integrate import solve_ivp

import windctl
from windctl.model.turbine import (TurbineParams, load_turbine, turbine_step,
                                   OVERSPEED_TRIP_FACTOR)


def omega_dot_by_hand(omega, v, tg, beta):
    lam = 21.65 * omega / v
    inv = 1.0 / (lam + 0.08 * beta) - 0.035 / (beta ** 3 + 1.0)
    cp = 0.4 * (116 * inv - 0.4 * beta - 5) * np.exp(-21 * inv) + 0.02 * lam
    tt = 0.5 * 1.29 * np.pi * 21.65 ** 3 * v ** 2 * cp / lam
    return (tt - 400.0 * omega - tg) / 3.89e5


def test_defaults_are_the_papers():
    p = TurbineParams()
    assert (p.inertia, p.damping, p.rho, p.radius, p.torque_max,
            p.power_rated) == (3.89e5, 400.0, 1.29, 21.65, 162e3, 600e3)
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.inertia = 1.0


@pytest.mark.parametrize("field, value, match", [
    ("inertia", 0.0, "inertia must be positive"),
    ("inertia", -1.0, "inertia must be positive"),
    ("radius", 0.0, "radius must be positive"),
    ("rho", float("nan"), "rho must be finite"),
    ("torque_max", -5.0, "torque_max must be positive"),
    ("power_rated", 0.0, "power_rated must be positive"),
    ("damping", -1.0, "damping must be non-negative"),
    ("pitch_min", -1.0, "pitch_min must be >= -0.5"),
    ("pitch_min", -0.99, "pitch_min must be >= -0.5"),
    ("pitch_max", -0.5, "pitch_min .* must be < pitch_max"),
    ("inertia", "big", "inertia must be a real number"),
])
def test_bad_parameters(field, value, match):
    with pytest.raises(ValueError, match=match):
        TurbineParams(**{field: value})


def test_block_signals():
    sys = windctl.turbine_system()
    assert sys.input_labels == ["v", "Tg", "beta"]
    assert sys.state_labels == ["omega"]
    assert sys.output_labels == ["omega", "Pe", "Pt", "Tt", "lambda"]
    assert sys.dt == 0 and windctl.turbine_system(dt=0.1).dt == 0.1


def test_outputs_by_hand():
    sys = windctl.turbine_system()
    y = sys.output(0.0, [3.0], [8.0, 50e3, 2.0])
    lam = 21.65 * 3.0 / 8.0
    pt = windctl.aero_power(3.0, 8.0, 2.0)
    np.testing.assert_allclose(y, [3.0, 150e3, pt, pt / 3.0, lam],
                               rtol=1e-13)
    np.testing.assert_allclose(sys._rhs(0.0, [3.0], [8.0, 50e3, 2.0]),
                               omega_dot_by_hand(3.0, 8.0, 50e3, 2.0),
                               rtol=1e-12)


def _wind(t):
    return 8.0 + 1.5 * np.sin(0.2674 * t) + 0.6 * np.sin(1.309 * t)


def test_continuous_block_against_solve_ivp():
    # inputs linear in t, so python-control's linear interpolation of the
    # grid is exact and both solvers integrate the same smooth ODE
    T = np.linspace(0, 60, 61)
    tg = 50e3 + 500.0 * T
    U = [8.0 + 0.03 * T, tg, np.full_like(T, 1.0)]
    resp = ct.input_output_response(
        windctl.turbine_system(), T, U, X0=[3.0],
        solve_ivp_method="DOP853",
        solve_ivp_kwargs=dict(rtol=1e-11, atol=1e-12))
    def f(t, x):       # the same ODE, written independently
        return [omega_dot_by_hand(x[0], 8.0 + 0.03 * t, 50e3 + 500.0 * t,
                                  1.0)]
    ref = solve_ivp(f, (0, 60), [3.0], t_eval=T, method="Radau",
                    rtol=1e-12, atol=1e-13)
    np.testing.assert_allclose(resp.outputs[0], ref.y[0], atol=1e-8)


@pytest.mark.parametrize("dt, substeps, tol", [(0.05, 1, 1e-9),
                                               (0.5, 1, 1e-6),
                                               (0.5, 4, 1e-9)])
def test_sampled_block_against_continuous(dt, substeps, tol):
    """With inputs held over each sample (zero-order hold), the sampled
    block equals the continuous ODE solved sample by sample."""
    T = np.arange(0, 60 + dt / 2, dt)
    v, tg = _wind(T), 60e3 + 10e3 * np.sin(0.5 * T)
    beta = np.full_like(T, 1.0)
    resp = ct.input_output_response(
        windctl.turbine_system(dt=dt, substeps=substeps), T,
        [v, tg, beta], X0=[3.0])
    x, ref = 3.0, [3.0]
    for k in range(len(T) - 1):
        sol = solve_ivp(lambda t, y: [omega_dot_by_hand(y[0], v[k], tg[k],
                                                        1.0)],
                        (T[k], T[k + 1]), [x], rtol=1e-12, atol=1e-13)
        x = sol.y[0, -1]
        ref.append(x)
    np.testing.assert_allclose(resp.states[0], ref, atol=tol)


def test_rk4_error_is_fourth_order():
    p = TurbineParams()
    u = [9.0, 40e3, 0.0]
    exact = solve_ivp(lambda t, y: [omega_dot_by_hand(y[0], *u)], (0, 8),
                      [2.0], rtol=1e-13, atol=1e-14).y[0, -1]
    errs = [abs(turbine_step(0, [2.0], u, p, 8.0, n)[0] - exact)
            for n in (2, 4)]
    np.testing.assert_allclose(errs[0] / errs[1], 16, rtol=0.25)


@pytest.mark.parametrize("u, x0, signal", [
    ([-1.0, 0.0, 0.0], 3.0, "v"),
    ([0.0, 0.0, 0.0], 3.0, "v"),
    ([8.0, 0.0, -1.0], 3.0, "beta"),
    ([8.0, np.nan, 0.0], 3.0, "Tg"),
    ([8.0, 0.0, 0.0], 0.0, "omega"),
])
def test_domain_errors_in_simulation_name_time_and_signal(u, x0, signal):
    T = np.arange(0, 1.0001, 0.1)
    U = np.tile(np.array(u)[:, None], (1, len(T)))
    U[:, :5] = np.array([[8.0], [0.0], [0.0]])     # fine until t = 0.5 s
    X0 = [x0 if signal == "omega" else 3.0]
    with pytest.raises(windctl.ModelDomainError,
                       match=rf"{signal} = .* at t = "):
        ct.input_output_response(windctl.turbine_system(dt=0.1), T, U,
                                 X0=X0)


def test_domain_error_names_the_time():
    T = np.arange(0, 1.0001, 0.1)
    v = np.where(T < 0.45, 8.0, -1.0)
    with pytest.raises(windctl.ModelDomainError, match=r"t = 0\.5 s"):
        ct.input_output_response(windctl.turbine_system(dt=0.1), T,
                                 [v, 0 * T, 0 * T], X0=[3.0])


def test_rotor_that_stops_fails_clearly():
    """A torque far above T_t brakes the rotor to ω ≤ 0: a clear error."""
    T = np.linspace(0, 30, 301)
    with pytest.raises(windctl.ModelDomainError, match="omega"):
        ct.input_output_response(
            windctl.turbine_system(dt=0.1), T,
            [np.full_like(T, 5.0), np.full_like(T, 162e3), 0 * T], X0=[1.0])


@pytest.mark.parametrize("kwargs, match", [
    ({"dt": -0.1}, "dt must be non-negative"),
    ({"substeps": 0}, "substeps must be a positive integer"),
    ({"substeps": 1.5}, "substeps must be a positive integer"),
])
def test_bad_block_arguments(kwargs, match):
    with pytest.raises(ValueError, match=match):
        windctl.turbine_system(**kwargs)


@pytest.mark.parametrize("kwargs, match", [
    (dict(omega_max=4.0), r"omega_max \(4.0\) must be > omega_rated"),
    (dict(omega_max=-1.0), "omega_max must be positive"),
    (dict(pitch_min="0"), "pitch_min must be a number"),
])
def test_bad_overspeed_and_pitch(kwargs, match):
    with pytest.raises(ValueError, match=match):
        TurbineParams(**kwargs)


def test_overspeed_default_is_justified():
    """ω_max = 2 ω_rated lies above every speed the loops aim at and
    below the free-wheeling speed λ0 V / R for V > 13.1 m/s."""
    from scipy.optimize import brentq
    p = TurbineParams()
    assert p.omega_limit == 2 * p.omega_rated == 9.2
    lam0 = brentq(lambda lam: windctl.cp(lam, 0.0, physical=False), 9.0,
                  30.0)
    np.testing.assert_allclose(lam0, 15.24, atol=0.01)
    assert lam0 * 13.1 / p.radius > p.omega_limit > lam0 * 13.0 / p.radius
    assert dataclasses.replace(p, omega_max=12.0).omega_limit == 12.0


def test_motoring_torque_stops_with_overspeed():
    sys = windctl.turbine_system(dt=0.05)
    T = 0.05 * np.arange(200)
    U = [np.full_like(T, 8.0), np.full_like(T, -1e8), np.zeros_like(T)]
    with pytest.raises(windctl.ModelDomainError,
                       match=r"block 'turbine': omega = .* at t = 0.0.* "
                             r"overspeed: .* omega_max = 9.2 rad/s"):
        ct.input_output_response(sys, T, U, X0=[3.0])
    # a larger bound lets it run further, then stops it too
    p = TurbineParams(omega_max=50.0)
    with pytest.raises(windctl.ModelDomainError, match="omega_max = 50"):
        ct.input_output_response(windctl.turbine_system(p, dt=0.05), T, U,
                                 X0=[3.0])


def test_negative_torque_within_bounds_runs():
    """Negative (motoring) torque is allowed inside the domain."""
    sys = windctl.turbine_system(dt=0.05)
    T = 0.05 * np.arange(21)
    U = [np.full_like(T, 8.0), np.full_like(T, -1e4), np.zeros_like(T)]
    r = ct.input_output_response(sys, T, U, X0=[3.0])
    assert np.all(np.diff(r.outputs[0]) > 0)
    assert np.all(r.outputs[1] < 0)           # P_e = T_g ω < 0


def test_pitch_below_domain_in_a_run():
    sys = windctl.turbine_system(dt=0.05)
    T = 0.05 * np.arange(5)
    U = [np.full_like(T, 8.0), np.full_like(T, 5e4), np.full_like(T, -0.9)]
    with pytest.raises(windctl.ModelDomainError,
                       match=r"block 'turbine': beta = -0.9 at t = 0 s .* "
                             r">= -0.5 deg"):
        ct.input_output_response(sys, T, U, X0=[3.0])


def test_overspeed_limit_default_and_checks():
    p = TurbineParams()
    assert p.overspeed_factor == OVERSPEED_TRIP_FACTOR == 1.2
    assert p.omega_overspeed == pytest.approx(1.2 * 4.6)
    assert TurbineParams(overspeed_factor=1.1).omega_overspeed == \
        pytest.approx(1.1 * 4.6)
    with pytest.raises(ValueError, match=r"overspeed_factor \(1.0\) must "
                       "be > 1"):
        TurbineParams(overspeed_factor=1.0)
    with pytest.raises(ValueError, match=r"overspeed_factor \(1.6\) must "
                       r"be > 1 and at most omega_limit / omega_rated = 1.5"):
        TurbineParams(overspeed_factor=1.6, omega_max=1.5 * 4.6)
    with pytest.raises(ValueError, match=r"at most omega_limit / "
                       r"omega_rated = 2 \(the safety limit lies inside "
                       r"the model's domain\)"):
        TurbineParams(overspeed_factor=2.5)


@pytest.mark.parametrize("name", ["paper-600kw", "nrel-5mw"])
def test_a_pickled_turbine_keeps_its_kernel_arrays_read_only(name):
    """A process pool's worker unpickles the turbine: its packed arrays
    stay read-only (numba types a writable array apart, and would compile
    every kernel again in each worker)."""
    import pickle
    p = load_turbine(name)
    q = pickle.loads(pickle.dumps(p))
    for a, b in zip((p.kernel_params()[2], *p.structure_params()),
                    (q.kernel_params()[2], *q.structure_params())):
        assert not a.flags.writeable and not b.flags.writeable
        np.testing.assert_array_equal(a, b)
