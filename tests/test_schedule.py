"""The pitch-PI gain schedule: pole placement on the linearised rotor."""

import io
import json

import control as ct
import numpy as np
import pytest

from windctl.cli import main
from windctl.model.steady import operating_point, rated_wind_speed
from windctl.design.schedule import pitch_gain_schedule
from windctl.model.turbine import load_turbine

NREL = load_turbine("nrel-5mw")

# ROSCO's NREL-5MW DISCON.IN (github.com/NREL/ROSCO, Examples/Test_Cases/
# NREL-5MW, ROSCO 2.10.1 tuning: zeta 0.7, omega_n 0.6, constant power,
# gains fitted linearly over V = linspace(11.4, 25, 31)[1:]):
# PC_GS_angles (rad), PC_GS_KP (s), PC_GS_KI (-), per rad/s of generator
# speed, e = r - y.
ROSCO_ANGLES = np.array([
    0.057, 0.084, 0.106, 0.124, 0.141, 0.156, 0.170, 0.183, 0.196, 0.208,
    0.220, 0.232, 0.243, 0.253, 0.264, 0.274, 0.284, 0.294, 0.304, 0.314,
    0.323, 0.332, 0.341, 0.350, 0.359, 0.368, 0.377, 0.385, 0.394, 0.402])
ROSCO_KP = np.array([
    -2.075e-02, -1.823e-02, -1.619e-02, -1.450e-02, -1.308e-02, -1.187e-02,
    -1.082e-02, -9.913e-03, -9.113e-03, -8.404e-03, -7.772e-03, -7.204e-03,
    -6.692e-03, -6.227e-03, -5.803e-03, -5.415e-03, -5.059e-03, -4.731e-03,
    -4.427e-03, -4.146e-03, -3.884e-03, -3.640e-03, -3.411e-03, -3.198e-03,
    -2.997e-03, -2.809e-03, -2.631e-03, -2.463e-03, -2.305e-03, -2.155e-03])
ROSCO_KI = np.array([
    -8.417e-03, -7.536e-03, -6.822e-03, -6.232e-03, -5.735e-03, -5.312e-03,
    -4.947e-03, -4.629e-03, -4.350e-03, -4.102e-03, -3.881e-03, -3.682e-03,
    -3.503e-03, -3.341e-03, -3.192e-03, -3.057e-03, -2.932e-03, -2.818e-03,
    -2.712e-03, -2.613e-03, -2.522e-03, -2.436e-03, -2.357e-03, -2.282e-03,
    -2.212e-03, -2.146e-03, -2.084e-03, -2.025e-03, -1.970e-03, -1.917e-03])


def _closed_loop(A, B, Kp, Ki):
    """The linear rotor Δω' = A Δω + B Δβ under windctl's PI
    Δβ = Kp e + Ki ∫e with e = Δω (y − y*): positive feedback of C."""
    plant = ct.ss([[A]], [[B]], [[1.0]], [[0.0]])
    pi = ct.tf([Kp, Ki], [1.0, 0.0])
    return ct.feedback(plant, pi, sign=+1)


@pytest.mark.parametrize("turbine", ["nrel-5mw", "paper-600kw"])
@pytest.mark.parametrize("zeta, omega_n", [(0.7, 0.6), (1.0, 0.3),
                                           (0.4, 1.2)])
@pytest.mark.parametrize("law", ["constant-power", "constant-torque"])
def test_closed_loop_poles_are_the_requested_ones(turbine, zeta, omega_n,
                                                  law):
    s = pitch_gain_schedule(turbine, zeta=zeta, omega_n=omega_n,
                            torque_law=law, step=2.0)
    assert s.v.size >= 6
    assert np.all(s.Kp > 0) and np.all(s.Ki > 0) and np.all(s.B < 0)
    for i in range(s.v.size):
        cl = _closed_loop(s.A[i], s.B[i], s.Kp[i], s.Ki[i])
        wn, z, _ = ct.damp(cl, doprint=False)
        np.testing.assert_allclose(wn, omega_n, rtol=1e-8)
        np.testing.assert_allclose(z, zeta, rtol=1e-8)


@pytest.mark.parametrize("v", [12.0, 16.0, 24.0])
@pytest.mark.parametrize("law", ["constant-power", "constant-torque"])
def test_A_and_B_linearise_the_rotor(v, law):
    """Finite differences of the nonlinear rotor J ω' = T_t − K_t ω − T_g
    with the region-3 torque law."""
    t = NREL
    op = operating_point(v, t)
    s = pitch_gain_schedule(t, v=[v], torque_law=law)

    def accel(omega, beta):
        lam = t.radius * omega / v
        tt = 0.5 * t.rho * np.pi * t.radius ** 2 * v ** 3 \
            * t.rotor.cp(lam, beta) / omega
        tg = (t.power_rated / (t.generator_efficiency * omega)
              if law == "constant-power" else op.Tg)
        return (tt - t.damping * omega - tg) / t.inertia

    np.testing.assert_allclose(accel(op.omega, op.beta), 0.0, atol=1e-12)
    h = 1e-6
    a = (accel(op.omega + h, op.beta) - accel(op.omega - h, op.beta)) / (2 * h)
    b = (accel(op.omega, op.beta + h) - accel(op.omega, op.beta - h)) / (2 * h)
    np.testing.assert_allclose(s.A[0], a, rtol=1e-6)
    np.testing.assert_allclose(s.B[0], b, rtol=1e-6)


def test_gains_agree_with_roscos_discon():
    """ROSCO's table is at V = linspace(11.4, 25, 31)[1:] (running
    ``Controller.tune_controller`` of ROSCO's toolbox on this Cp file gives
    it back to its 4 digits).  With the same winds and ROSCO's straight-line
    fit of A and B, windctl's gains in DISCON units are within 3 % (the
    rest: ROSCO's operating pitch from a constant aerodynamic power, its
    finite-difference Cp gradient, no η in its constant-power term)."""
    v = np.linspace(11.4, 25.0, 31)[1:]
    s = pitch_gain_schedule(NREL, v=v, fit="linear")
    kp, ki = s.rosco_gains()
    np.testing.assert_allclose(kp, ROSCO_KP, rtol=0.03)
    np.testing.assert_allclose(ki, ROSCO_KI, rtol=0.03)
    # the pitch at each wind agrees within 0.25 deg
    np.testing.assert_allclose(s.beta, np.degrees(ROSCO_ANGLES), atol=0.25)
    # exact A, B per point: within 5 % from 14 m/s on (nearer rated the
    # spline's exact dCp/dbeta departs from ROSCO's 1-degree differences)
    far = v >= 14.0
    e = pitch_gain_schedule(NREL, v=v[far])
    kp, ki = e.rosco_gains()
    np.testing.assert_allclose(kp, ROSCO_KP[far], rtol=0.05)
    np.testing.assert_allclose(ki, ROSCO_KI[far], rtol=0.05)


def test_rosco_units_and_sign():
    s = pitch_gain_schedule(NREL, v=[15.0])
    kp, ki = s.rosco_gains()
    # Δβ [rad] = Kp_R (r − N ω) ⇔ Δβ [deg] = Kp (ω − r/N)
    np.testing.assert_allclose(kp, -s.Kp * np.pi / 180 / 97.0, rtol=1e-15)
    np.testing.assert_allclose(ki, -s.Ki * np.pi / 180 / 97.0, rtol=1e-15)


def test_default_grid_and_gains_at():
    s = pitch_gain_schedule(NREL)
    v_r = rated_wind_speed(NREL)
    np.testing.assert_array_equal(s.v, np.arange(12.0, 25.5, 1.0))
    assert s.v[0] > v_r and np.all(np.diff(s.beta) > 0)
    kp, ki = s.gains_at(s.beta[3])
    np.testing.assert_allclose([kp, ki], [s.Kp[3], s.Ki[3]])
    mid = 0.5 * (s.beta[3] + s.beta[4])
    np.testing.assert_allclose(s.gains_at(mid)[0],
                               0.5 * (s.Kp[3] + s.Kp[4]))
    with pytest.raises(ValueError, match="outside the schedule's"):
        s.gains_at(0.0)
    rows = s.rows()
    assert len(rows) == s.v.size and rows[0]["Kp"] == s.Kp[0]


@pytest.mark.parametrize("kwargs, match", [
    (dict(v=[10.0, 15.0]), r"V = 10 m/s is in region 2, not 3"),
    (dict(zeta=0.0), "zeta must be positive"),
    (dict(omega_n=-1.0), "omega_n must be positive"),
    (dict(torque_law="pi"), "unknown torque_law 'pi'"),
    (dict(fit="cubic"), "unknown fit 'cubic'"),
    (dict(v=[15.0], fit="linear"), "needs at least two wind speeds"),
])
def test_schedule_errors(kwargs, match):
    with pytest.raises(ValueError, match=match):
        pitch_gain_schedule(NREL, **kwargs)


def _run(argv):
    out = io.StringIO()
    status = main(argv, out=out)
    return status, out.getvalue()


def test_cli_schedule():
    status, text = _run(["schedule", "--turbine", "nrel-5mw"])
    assert status == 0
    assert "zeta = 0.7, omega_n = 0.6 rad/s" in text
    assert len([ln for ln in text.splitlines() if ln.strip()[:1].isdigit()]) \
        == 14
    status, text = _run(["schedule", "--json", "--zeta", "1.0",
                         "--omega-n", "0.3", "--fit", "linear"])
    data = json.loads(text)
    ref = pitch_gain_schedule(NREL, zeta=1.0, omega_n=0.3, fit="linear")
    np.testing.assert_allclose([p["Kp"] for p in data["points"]], ref.Kp)
    assert data["zeta"] == 1.0 and data["fit"] == "linear"
    assert data["units"]["Kp"] == "deg/(rad/s)"          # a units map
    assert set(data["points"][0]) <= set(data["units"])
    status, text = _run(["schedule", "--csv", "--turbine", "paper-600kw"])
    lines = text.splitlines()
    assert lines[0].startswith("v (m/s),beta (deg)")
    assert float(lines[1].split(",")[0]) == 11.0


def test_cli_schedule_errors(capsys):
    assert main(["schedule", "--turbine", "nope"]) == 2
    assert "unknown turbine 'nope'" in capsys.readouterr().err
    assert main(["schedule", "--torque-law", "x"]) == 2
    assert "unknown torque_law 'x'" in capsys.readouterr().err


def test_cli_operating_points_with_a_turbine():
    status, text = _run(["operating-points", "--turbine", "nrel-5mw",
                         "--v-min", "3", "--v-max", "25", "--json"])
    doc = json.loads(text)
    ops = doc["points"]
    assert doc["turbine"] == "nrel-5mw" and doc["units"]["Pe"] == "W"
    assert [o["region"] for o in ops[:2]] == ["1.5", "2"]
    assert ops[-1]["region"] == "3" and ops[-1]["v"] == 25.0
    np.testing.assert_allclose(ops[-1]["Pe"], 5e6)
    status, text = _run(["operating-points", "--turbine", "nrel-5mw"])
    assert "rated wind speed 11.451 m/s" in text
    status, text = _run(["operating-points", "--turbine", "paper-600kw",
                         "--csv"])
    status0, text0 = _run(["operating-points", "--csv"])
    # the same numbers as today's path, region labels aside
    rows = [r.split(",")[:-1] for r in text.splitlines()[1:]]
    rows0 = [r.split(",")[:-1] for r in text0.splitlines()[1:]]
    assert rows == rows0
    assert main(["operating-points", "--turbine", "nrel-5mw",
                 "--omega-ref", "1.0"], out=io.StringIO()) == 2


@pytest.mark.parametrize("kw, match", [
    (dict(zeta=1e6), r"zeta = 1e\+06 is above MAX_ZETA = 10: so damped a "
                     r"pole pair"),
    (dict(step=100.0), r"step = 100 m/s leaves no wind speed to schedule "
                       r"between rated 11.45 m/s and cut-out 25 m/s"),
])
def test_schedule_refuses_zeta_and_step(kw, match):
    with pytest.raises(ValueError, match=match):
        pitch_gain_schedule(NREL, **kw)


def test_pole_placement_refuses_a_huge_zeta():
    from windctl.design.tuning import pole_placement_pi
    with pytest.raises(ValueError, match="above MAX_ZETA = 10"):
        pole_placement_pi(-1.0, 2.0, 11.0, 2.0)
    assert pole_placement_pi(-1.0, 2.0, 10.0, 2.0).Kp == pytest.approx(19.5)
