"""Linearisation: control.linearize, closed-form sensitivities, plant TFs."""

import numpy as np
import pytest
import control as ct

import windctl
from windctl.model.linear import (LOOPS, linear_schedule, linearize_turbine,
                               plant_transfer_function, torque_sensitivities)
from windctl.model.turbine import (TURBINE_OUTPUTS, TurbineParams,
                                   load_turbine, turbine_system)

P = TurbineParams()
# below rated, transition side, above rated
WINDS = [5.0, 8.0, 10.5, 11.5, 12.0, 16.0, 20.0, 24.0]


def central_jacobian(f, z, steps):
    """Central differences of f at z, one column per entry of z."""
    z = np.asarray(z, float)
    cols = []
    for i, h in enumerate(steps):
        dz = np.zeros_like(z)
        dz[i] = h
        cols.append((np.asarray(f(z + dz)) - np.asarray(f(z - dz))) / (2 * h))
    return np.column_stack(cols)


def steps_for(op):
    # relative steps, absolute for the pitch (0 deg below rated)
    return ([1e-5 * op.omega],
            [1e-5 * op.v, 1e-5 * op.Tg, 1e-4])


@pytest.mark.parametrize("v", WINDS)
def test_linearize_matches_central_differences_of_the_block(v):
    op = windctl.operating_point(v)
    sys = windctl.turbine_system()
    x0, u0 = np.array([op.omega]), np.array([op.v, op.Tg, op.beta])
    hx, hu = steps_for(op)
    A = central_jacobian(lambda x: sys._rhs(0.0, x, u0), x0, hx)
    B = central_jacobian(lambda u: sys._rhs(0.0, x0, u), u0, hu)
    C = central_jacobian(lambda x: sys.output(0.0, x, u0), x0, hx)
    D = central_jacobian(lambda u: sys.output(0.0, x0, u), u0, hu)
    lin = linearize_turbine(op)
    # python-control uses forward differences with eps = 1e-6: good to
    # ~1e-5 of each entry, or of the row's natural scale |y|/|z| where an
    # entry vanishes (∂P_t/∂ω = 0 at λ_opt)
    np.testing.assert_allclose(lin.A, A, rtol=1e-4)
    np.testing.assert_allclose(lin.B, B, rtol=1e-4)
    y0 = sys.output(0.0, x0, u0)
    for got, ref, z0 in ((lin.C, C, x0), (lin.D, D, u0)):
        scale = np.max(np.abs(y0)[:, None]
                       / np.maximum(np.abs(z0), 1.0)[None, :], axis=1)
        err = np.abs(got - ref) - 1e-4 * np.abs(ref)
        assert np.all(err <= 1e-5 * scale[:, None]), (got, ref)
    np.testing.assert_allclose(sys._rhs(0.0, x0, u0), 0.0, atol=1e-12)


def test_linearize_keeps_signal_names():
    lin = linearize_turbine(windctl.operating_point(16.0))
    assert lin.input_labels == ["v", "Tg", "beta"]
    assert lin.state_labels == ["omega"]
    assert lin.output_labels == ["omega", "Pe", "Pt", "Tt", "lambda"]
    assert isinstance(lin, ct.StateSpace) and lin.dt == 0


@pytest.mark.parametrize("v", WINDS)
def test_closed_form_sensitivities_against_finite_differences(v):
    op = windctl.operating_point(v)
    s = torque_sensitivities(op)
    w, b = op.omega, op.beta
    hw, hv, hb = 1e-5 * w, 1e-5 * v, 1e-4

    def tt(omega=w, vv=v, beta=b):
        return windctl.aero_torque(omega, vv, beta)
    np.testing.assert_allclose(
        s.dTt_domega, (tt(omega=w + hw) - tt(omega=w - hw)) / (2 * hw),
        rtol=1e-7)
    np.testing.assert_allclose(
        s.dTt_dv, (tt(vv=v + hv) - tt(vv=v - hv)) / (2 * hv), rtol=1e-7)
    np.testing.assert_allclose(
        s.dTt_dbeta, (tt(beta=b + hb) - tt(beta=b - hb)) / (2 * hb),
        rtol=1e-6)
    lam, hl = op.lam, 1e-5 * op.lam
    np.testing.assert_allclose(
        s.dcp_dbeta, (windctl.cp(lam, b + hb) - windctl.cp(lam, b - hb))
        / (2 * hb), rtol=1e-6)
    np.testing.assert_allclose(
        s.dcp_dlam, (windctl.cp(lam + hl, b) - windctl.cp(lam - hl, b))
        / (2 * hl), rtol=1e-6, atol=1e-9)


@pytest.mark.parametrize("v", [8.0, 16.0])
def test_closed_form_agrees_with_control_linearize(v):
    op = windctl.operating_point(v)
    s = torque_sensitivities(op)
    lin = linearize_turbine(op)
    it = lin.output_labels.index("Tt")
    np.testing.assert_allclose(lin.C[it, 0], s.dTt_domega, rtol=1e-5)
    np.testing.assert_allclose(lin.D[it, [0, 2]], [s.dTt_dv, s.dTt_dbeta],
                               rtol=1e-5)
    np.testing.assert_allclose(lin.A[0, 0],
                               (s.dTt_domega - P.damping) / P.inertia,
                               rtol=1e-5)


def test_hand_values_at_optimal_tip_speed_ratio():
    """At λ_opt ∂Cp/∂λ = 0, so T_t ∝ V³/ω: ∂T_t/∂ω = −T_t/ω and
    ∂T_t/∂V = 3 T_t/V exactly."""
    op = windctl.operating_point(8.0)
    s = torque_sensitivities(op)
    np.testing.assert_allclose(s.dcp_dlam, 0.0, atol=1e-9)
    np.testing.assert_allclose(s.dTt_domega, -op.Tt / op.omega, rtol=1e-9)
    np.testing.assert_allclose(s.dTt_dv, 3 * op.Tt / op.v, rtol=1e-9)
    # β = 0: ∂x/∂β = −0.08/λ², ∂Cp/∂β = ∂Cp/∂x ∂x/∂β − c1 c3 e^(−c5 x)
    lam = op.lam
    x = 1 / lam - 0.035
    dcp_dx = 0.4 * (116 - 21 * (116 * x - 5)) * np.exp(-21 * x)
    np.testing.assert_allclose(
        s.dcp_dbeta, dcp_dx * (-0.08 / lam ** 2) - 0.16 * np.exp(-21 * x),
        rtol=1e-12)
    np.testing.assert_allclose(s.dTt_domega, -24191.28, rtol=1e-6)


def damping_fd(op):
    h = 1e-5 * op.omega
    d = (windctl.aero_torque(op.omega + h, op.v, op.beta)
         - windctl.aero_torque(op.omega - h, op.v, op.beta)) / (2 * h)
    return P.damping - d


@pytest.mark.parametrize("loop, v", [("torque-speed", 8.0),
                                     ("pitch-speed", 16.0),
                                     ("torque-power", 16.0),
                                     ("torque-speed", 20.0)])
def test_plant_poles_and_dc_gains_by_hand(loop, v):
    op = windctl.operating_point(v)
    G = plant_transfer_function(loop, op)
    B = damping_fd(op)
    hb = 1e-4
    dtdb = (windctl.aero_torque(op.omega, v, op.beta + hb)
            - windctl.aero_torque(op.omega, v, op.beta - hb)) / (2 * hb)
    dc = {"torque-speed": -1 / B, "pitch-speed": dtdb / B,
          "torque-power": op.omega - op.Tg / B}[loop]
    np.testing.assert_allclose(G.poles(), [-B / P.inertia], rtol=1e-7)
    np.testing.assert_allclose(G.dcgain(), dc, rtol=1e-6)
    assert (G.input_labels, G.output_labels) == ([LOOPS[loop][0]],
                                                 [LOOPS[loop][1]])
    # the same plant from control.linearize, at a few frequencies
    lin = linearize_turbine(op)
    sub = lin[lin.output_labels.index(LOOPS[loop][1]),
              lin.input_labels.index(LOOPS[loop][0])]
    for w in (0.0, 0.1, 1.0, 10.0):
        np.testing.assert_allclose(G(1j * w), sub(1j * w), rtol=1e-4)


def test_plant_signs_of_the_three_loops():
    g8 = plant_transfer_function("torque-speed", windctl.operating_point(8))
    op16 = windctl.operating_point(16.0)
    gb = plant_transfer_function("pitch-speed", op16)
    gp = plant_transfer_function("torque-power", op16)
    assert g8.dcgain() < 0 and gb.dcgain() < 0 and gp.dcgain() > 0
    # T_g -> P_e is biproper: its high-frequency gain is ω₀ (P_e = T_g ω)
    np.testing.assert_allclose(gp(1e9j), op16.omega, rtol=1e-6)
    np.testing.assert_allclose(gp.dcgain(), 2.1759, atol=1e-4)


def test_unknown_loop_lists_the_allowed_loops():
    op = windctl.operating_point(8.0)
    with pytest.raises(ValueError, match="unknown loop 'speed'; allowed: "
                       "'torque-speed', 'pitch-speed', 'torque-power'"):
        plant_transfer_function("speed", op)


def test_operating_point_must_be_one():
    with pytest.raises(TypeError, match="op must be an OperatingPoint"):
        torque_sensitivities({"v": 8.0})


def test_linear_schedule_rows():
    speeds = [6.0, 8.0, 14.0, 16.0, 20.0, 24.0]
    rows = linear_schedule(speeds)
    assert [r.v for r in rows] == speeds
    for r in rows:
        G = plant_transfer_function("pitch-speed", r.op)
        np.testing.assert_allclose(G.poles(), [r.A], rtol=1e-12)
        np.testing.assert_allclose(r.A, -r.damping / P.inertia, rtol=1e-15)
        np.testing.assert_allclose(r.b_torque, -1 / P.inertia, rtol=1e-15)
        np.testing.assert_allclose(r.b_pitch * P.inertia, r.sens.dTt_dbeta)
        np.testing.assert_allclose(r.dc_torque, -1 / r.damping)
        np.testing.assert_allclose(r.dc_pitch, G.dcgain(), rtol=1e-12)
        np.testing.assert_allclose(r.b_wind * P.inertia, r.sens.dTt_dv)
        assert r.A < 0                      # stable open loop everywhere
    above = [r for r in rows if r.op.region == "3"]
    # pitch sensitivity grows with the wind: why the pitch loop is scheduled
    assert np.all(np.diff([abs(r.b_pitch) for r in above]) > 0)


def test_linear_schedule_errors():
    with pytest.raises(ValueError, match="v must be positive"):
        linear_schedule([8.0, 0.0])
    with pytest.raises(ValueError, match="speeds must be finite"):
        linear_schedule([np.nan])


@pytest.mark.parametrize("loop", ["torque-speed", "pitch-speed",
                                  "torque-power"])
@pytest.mark.parametrize("v", [8.5, 13.25, 17.3])
def test_plant_names_at_fractional_winds(loop, v):
    """python-control refuses '.' in system names ('tune --wind 8.5'
    failed)."""
    from windctl.model.linear import system_name
    G = plant_transfer_function(loop, windctl.operating_point(v))
    assert G.name == system_name(loop, v) and "." not in G.name
    assert G.name == f"{loop}@{v:g}".replace(".", "p")
    ct.sample_system(G, 0.05)                    # names survive sampling


@pytest.mark.parametrize("turbine, v", [("nrel-5mw", 14.0),
                                        ("nrel-5mw", 18.0),
                                        ("nrel-5mw", 24.0),
                                        ("paper-600kw", 14.0),
                                        ("paper-600kw", 20.0)])
def test_torque_power_plant_against_control_linearize(turbine, v):
    """T_g → P_e carries the generator efficiency: P_e = η T_g ω.  The
    closed form against control.linearize of the turbine block."""
    p = load_turbine(turbine)
    op = windctl.operating_point(v, p)
    lin = ct.linearize(turbine_system(p), [op.omega], [op.v, op.Tg, op.beta])
    sub = lin[TURBINE_OUTPUTS.index("Pe"), 1]
    G = plant_transfer_function("torque-power", op, p)
    row = linear_schedule([v], p)[0]
    # control.linearize takes forward differences with a step of 1e-6 on
    # inputs of ~1e6 N·m: ~1e-3 of the terms η ω₀ and η T_g0/B (which
    # nearly cancel in the DC gain); the missing η would be 5.6 %
    scale = p.generator_efficiency * op.omega
    np.testing.assert_allclose(G.dcgain(), sub.dcgain(), rtol=1e-3,
                               atol=1e-3 * scale)
    np.testing.assert_allclose(row.dc_power, sub.dcgain(), rtol=1e-3,
                               atol=1e-3 * scale)
    for w in (0.1, 1.0, 1e3):
        np.testing.assert_allclose(G(1j * w), sub(1j * w), rtol=1e-3,
                                   atol=1e-3 * scale)
    # the direct feed-through ∂P_e/∂T_g = η ω₀
    np.testing.assert_allclose(sub.D[0, 0], scale, rtol=1e-3)
    np.testing.assert_allclose(G(1e9j), scale, rtol=1e-9)
