"""The rotor surface in TurbineParams: tables in the kernels and both
engines, the model's λ/β domain, η in P_e, generator-side helpers."""

import numpy as np
import pytest
import control as ct

import windctl
from windctl.model.steady import operating_point
from windctl import kernels
from windctl.sim import fast as engine
from windctl.control import PIParams
from windctl.sim.loops import low_wind_loop, initial_state
from windctl.model.rotor import AnalyticSurface
from windctl.model.turbine import (TurbineParams, aero_state, load_turbine,
                                   turbine_system)

NREL = load_turbine("nrel-5mw")


def test_from_spec_carries_the_drivetrain():
    t = load_turbine("nrel-5mw")
    assert NREL.rotor is t.rotor
    assert NREL.inertia == t.inertia
    assert (NREL.gearbox_ratio, NREL.generator_efficiency,
            NREL.omega_min) == (97.0, 0.944, t.omega_min)
    assert NREL.torque_rate_max == 40e3 * 97
    assert NREL.beta_limits == (-5.0, 30.0)
    # and back: the envelope of the params is the spec's
    a = operating_point(15.0, NREL)
    b = operating_point(15.0, t)
    assert a == b


def test_analytic_rotor_is_stored_as_coefficients():
    p = TurbineParams(rotor=AnalyticSurface())
    assert p == TurbineParams() and p.rotor is None
    assert isinstance(p.surface, AnalyticSurface)


@pytest.mark.parametrize("lam,beta", [(7.5, 0.0), (3.3, 12.4), (11.9, -2.2),
                                      (2.0, -5.0), (14.5, 30.0)])
def test_table_kernel_equals_the_spline(lam, beta):
    tp, kind, c = NREL.kernel_params()
    assert kind == kernels.CP_TABLE
    f, fl, fb = kernels.cp_table(lam, beta, c)
    np.testing.assert_allclose(f, NREL.rotor.cp(lam, beta), atol=1e-12)
    dl, db = NREL.rotor.gradient(lam, beta)
    np.testing.assert_allclose([fl, fb], [dl, db], atol=1e-11)


def test_generator_side_helpers():
    np.testing.assert_allclose(NREL.to_generator_speed(NREL.omega_rated),
                               97 * 1.26711, rtol=1e-15)
    assert NREL.to_rotor_speed(NREL.to_generator_speed(1.1)) == 1.1
    np.testing.assert_allclose(NREL.to_generator_torque(97 * 47403.0),
                               47403.0, rtol=1e-15)
    np.testing.assert_allclose(NREL.torque_rated,
                               5e6 / (0.944 * 1.26711), rtol=1e-15)


def test_pe_output_carries_the_efficiency():
    sys = turbine_system(NREL)
    y = sys.output(0, [1.0], [10.0, 3e6, 0.0])
    np.testing.assert_allclose(y[1], 0.944 * 3e6 * 1.0, rtol=1e-15)
    y0 = turbine_system().output(0, [4.0], [10.0, 1e5, 0.0])
    assert y0[1] == 1e5 * 4.0          # the paper: P_e = T_g ω exactly


def test_table_lambda_domain_is_checked_in_the_step():
    sys = turbine_system(NREL, dt=0.05)
    # λ = 63 · 2.4 / 10 = 15.1 > 14.5
    with pytest.raises(windctl.ModelDomainError,
                       match=r"lambda = 15\.12.*t = 1\.5.*\[2, 14\.5\]"):
        sys._rhs(1.5, [2.4], [10.0, 0.0, 0.0])
    with pytest.raises(windctl.ModelDomainError,
                       match=r"beta = 31.*covers beta in \[-5, 30\] deg"):
        sys._rhs(0.0, [1.0], [10.0, 0.0, 31.0])


@pytest.mark.parametrize("bad,match", [
    (dict(pitch_max=35.0), r"pitch_max must be <= 30 deg"),
    (dict(pitch_min=-6.0), r"pitch_min must be >= -5 deg"),
    (dict(generator_efficiency=1.2), r"generator_efficiency must be in"),
    (dict(gearbox_ratio=0.5), r"gearbox_ratio must be >= 1"),
    (dict(omega_min=2.0), r"omega_min .* must be < omega_rated"),
    (dict(v_cut_in=30.0), r"v_cut_in .* must be < v_cut_out"),
])
def test_bad_turbine_params(bad, match):
    from dataclasses import replace
    with pytest.raises(ValueError, match=match):
        replace(NREL, **bad)


def test_rotor_must_be_a_surface():
    with pytest.raises(TypeError, match="rotor must be None, an "
                                        "AnalyticSurface"):
        TurbineParams(rotor=1.0)


@pytest.mark.parametrize("jit", [False, True])
def test_nrel_5mw_runs_identically_on_both_engines(jit):
    if jit and not kernels.numba_available():
        pytest.skip("numba not installed")
    op = windctl.operating_point(8.0, NREL)
    np.testing.assert_allclose([op.lam, op.cp], [7.5, 0.465861], atol=1e-12)
    T = 0.05 * np.arange(401)
    v = 8.0 + np.sin(0.3 * T)
    ctrl = PIParams(Kp=5e7, Ki=5e6, u_min=0, u_max=NREL.torque_max)
    sig = dict(v=8.0, omega=op.omega, Tg_cmd=op.Tg, omega_ref=op.omega,
               beta=0.0)
    fast = engine.low_wind_response(ctrl, T, v, 0.0, sig, turbine=NREL,
                                    jit=jit)
    loop = low_wind_loop(ctrl, turbine=NREL)
    ref = ct.input_output_response(loop, T, [v, np.zeros_like(T)],
                                   X0=initial_state(loop, sig))
    for name in ("omega", "Pe", "Tg", "lambda", "Pt"):
        np.testing.assert_allclose(fast.outputs[name], ref.outputs[name],
                                   rtol=1e-13, atol=1e-9)
    np.testing.assert_allclose(ref.outputs["Pe"],
                               0.944 * ref.outputs["Tg"]
                               * ref.outputs["omega"], rtol=1e-15)


def test_fast_engine_names_the_lambda_violation():
    T = 0.05 * np.arange(201)
    sig = dict(v=10.0, omega=2.2, Tg_cmd=0.0)
    with pytest.raises(windctl.ModelDomainError,
                       match=r"lambda = 14\.5.*the rotor table covers"):
        engine.low_wind_response(PIParams(Kp=0.0, Ki=1e-9, u_min=0,
                                          u_max=0.0 + 1.0),
                                 T, 10.0, 0.0, sig, turbine=NREL, jit=False)


@pytest.mark.parametrize("scenario", ["low-wind", "high-wind"])
def test_paper_preset_through_the_protocol_gives_todays_run(scenario):
    from windctl.studies.scenarios import run_scenario
    a = run_scenario(scenario, "ip", engine="fast", duration=120.0)
    b = run_scenario(scenario, "ip", engine="fast", duration=120.0,
                     turbine=load_turbine("paper-600kw"))
    np.testing.assert_array_equal(a.response.outputs, b.response.outputs)
    assert a.metrics == b.metrics


def test_operating_point_at_the_rated_wind_speed_itself():
    v_r = windctl.rated_wind_speed()
    op = windctl.operating_point(v_r)
    lam, _ = windctl.optimal_tip_speed_ratio()
    np.testing.assert_allclose(op.omega, lam * v_r / 21.65, rtol=1e-12)
    np.testing.assert_allclose(op.Pe, 600e3, rtol=1e-9)
    assert op.beta == 0.0


@pytest.mark.parametrize("numba_off", ["", "1"])
@pytest.mark.parametrize("name", ["paper-600kw", "nrel-5mw"])
def test_aero_state_over_arrays_is_the_scalar_kernel(monkeypatch, name,
                                                      numba_off):
    """The array path of aero_state (the kernel looped, compiled when numba
    is there) gives the scalar kernel's numbers to the bit."""
    monkeypatch.setenv("WINDCTL_NO_NUMBA", numba_off)
    p = load_turbine(name)
    beta = np.linspace(p.beta_limits[0], 20.0, 41).reshape(1, -1)
    omega = np.array([[0.9], [1.0], [1.1]]) * p.omega_rated
    arrays = aero_state(omega, 15.0, beta, p)
    assert all(a.shape == (3, 41) for a in arrays)
    for (i, j), w in np.ndenumerate(np.broadcast_to(omega, (3, 41))):
        scalar = kernels.turbine_aero(float(w), 15.0, float(beta[0, j]),
                                      *p.kernel_params())
        assert [a[i, j] for a in arrays] == list(scalar)
