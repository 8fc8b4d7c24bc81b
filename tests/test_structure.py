"""The structured turbine: drivetrain torsion and the tower's fore-aft mode."""

import csv
import dataclasses
import io
import json
import math

import numpy as np
import pytest
import control as ct
from scipy.integrate import solve_ivp

from windctl.analysis.loads import (structural_load_metrics,
                                    damage_equivalent_load)
from windctl.cli import main
from windctl.model.linear import modes
from windctl.model.steady import operating_point
from windctl.model.structure import StructureParams
from windctl.model.turbine import (load_turbine, turbine_system,
                                   steady_structure_state, TurbineParams)
from windctl.design.discon_in import rosco_control
from windctl.model.turbines import data_file
from windctl.model.turbines.presets import NREL_5MW_STRUCTURE
from windctl.studies.envelope import (envelope_control, envelope_wind,
                                      run_envelope)
from windctl.sim.fast import envelope_response
from windctl.control import PIParams
from windctl.sim.loops import Loop, envelope_loop, low_wind_loop, wiring
from windctl.sim.run import simulate

NREL = load_turbine("nrel-5mw")


def structured(structure, turbine=NREL, **changes):
    return dataclasses.replace(turbine, structure=structure, **changes)


# --- data and parameters -----------------------------------------------------

def test_nrel_5mw_structural_data_are_the_reports():
    s = NREL.structural
    assert s.shaft_stiffness == 867637000.0
    assert s.shaft_damping == 6215000.0
    assert NREL.generator_inertia == 534.116 and NREL.gearbox_ratio == 97.0
    assert s.hub_height == 90.0
    np.testing.assert_allclose(s.tower_mass, 350000 + 33 / 140 * 347460,
                               rtol=1e-15)
    np.testing.assert_allclose(
        math.sqrt(s.tower_stiffness / s.tower_mass) / (2 * math.pi), 0.324,
        rtol=1e-14)
    np.testing.assert_allclose(
        s.tower_damping / (2 * math.sqrt(s.tower_stiffness * s.tower_mass)),
        0.01, rtol=1e-14)
    assert NREL_5MW_STRUCTURE["tower_frequency"] == 0.324


def test_the_default_is_rigid_and_unchanged():
    assert TurbineParams().structure == "rigid"
    assert NREL.structure == "rigid"
    assert structured("rigid") == NREL
    sys = turbine_system(NREL)
    assert sys.state_labels == ["omega"]
    assert sys.output_labels == ["omega", "Pe", "Pt", "Tt", "lambda"]


@pytest.mark.parametrize("name, value, match", [
    ("shaft_stiffness", 0.0, "shaft_stiffness must be positive, got 0.0"),
    ("shaft_stiffness", -1.0, "shaft_stiffness must be positive"),
    ("shaft_stiffness", math.nan, "shaft_stiffness must be finite"),
    ("shaft_damping", 0.0, "shaft_damping must be positive"),
    ("tower_mass", -4e5, "tower_mass must be positive"),
    ("tower_stiffness", math.inf, "tower_stiffness must be finite"),
    ("tower_damping", -1.0, "tower_damping must be non-negative"),
    ("tower_damping", math.nan, "tower_damping must be finite"),
    ("hub_height", 0.0, "hub_height must be positive"),
])
def test_bad_structural_parameters_are_refused(name, value, match):
    with pytest.raises(ValueError, match=match):
        StructureParams(**{name: value})


def test_frequency_and_damping_ratio_give_stiffness_and_damping():
    s = StructureParams(tower_mass=2.0, tower_frequency=1.0,
                        tower_damping_ratio=0.5)
    np.testing.assert_allclose(s.tower_stiffness, 2.0 * (2 * np.pi) ** 2)
    np.testing.assert_allclose(s.tower_damping,
                               2 * 0.5 * math.sqrt(s.tower_stiffness * 2.0))
    with pytest.raises(ValueError, match="not both"):
        StructureParams(tower_mass=2.0, tower_frequency=1.0,
                        tower_stiffness=3.0)


def test_structure_needs_its_parameters():
    with pytest.raises(ValueError, match="unknown structure 'flexible'"):
        structured("flexible")
    with pytest.raises(ValueError, match="a Ct table missing where thrust "
                                         "is needed"):
        dataclasses.replace(TurbineParams(), structure="tower")
    with pytest.raises(ValueError, match="needs generator_inertia > 0"):
        structured("drivetrain", generator_inertia=0.0)
    with pytest.raises(ValueError, match="needs the structural parameters "
                                         "tower_mass, tower_stiffness"):
        structured("full", structural=StructureParams(
            shaft_stiffness=1e9, shaft_damping=1e6))


def test_a_tower_without_damping_is_allowed_but_said():
    s = dataclasses.replace(NREL.structural, tower_damping=0.0)
    with pytest.warns(UserWarning, match="tower_damping = 0, the tower mode "
                                         "has only its aerodynamic damping"):
        t = structured("tower", structural=s)
    assert t.structural.tower_damping == 0.0
    m = [m for m in modes(12.0, t) if m.name == "tower"][0]
    assert 0.02 < m.damping_ratio < 0.06          # aerodynamic only


def test_turbine_file_sections(tmp_path):
    path = tmp_path / "t.toml"
    path.write_text(f"""
cp_table = "{data_file('Cp_Ct_Cq.NREL5MW.txt')}"
radius = 63.0
rotor_inertia = 38677040.613
generator_inertia = 534.116
gearbox_ratio = 97.0
power_rated = 5e6
omega_rated = 1.26711
torque_max = 4598091.0
pitch_min = 0.0
pitch_max = 30.0
v_cut_in = 3.0
v_cut_out = 25.0
structure = "full"

[drivetrain]
stiffness = 867637000.0
damping = 6215000.0

[tower]
mass = 431901.2857142857
frequency = 0.324
damping_ratio = 0.01
hub_height = 90.0
""")
    t = load_turbine(str(path))
    assert t.structure == "full"
    assert t.structural == dataclasses.replace(
        NREL.structural, pitch_omega_n=None, pitch_damping_ratio=None)
    path.write_text(path.read_text().replace("hub_height = 90.0",
                                             "hub_height = -90.0"))
    with pytest.raises(ValueError, match="t.toml: hub_height must be "
                                         "positive, got -90.0"):
        load_turbine(str(path))
    path.write_text(path.read_text().replace("hub_height = -90.0",
                                             "height = 90.0"))
    with pytest.raises(ValueError, match=r"unknown key 'height' in \[tower\]"):
        load_turbine(str(path))


# --- the block ---------------------------------------------------------------

@pytest.mark.parametrize("structure", ["drivetrain", "tower", "full"])
@pytest.mark.parametrize("v", [8.0, 18.0])
def test_steady_state_is_an_equilibrium(structure, v):
    t = structured(structure)
    op = operating_point(v, t)
    x0 = steady_structure_state(t, op.omega, v, op.Tg, op.beta)
    sys = turbine_system(t)
    u = [v, op.Tg, op.beta]
    dx = sys._rhs(0.0, x0, u)
    assert np.max(np.abs(dx)) < 1e-9
    y = dict(zip(sys.output_labels, sys._out(0.0, x0, u)))
    np.testing.assert_allclose(y["omega_g"], op.omega, rtol=1e-15)
    np.testing.assert_allclose(y["T_lss"], op.Tg, rtol=1e-9)
    np.testing.assert_allclose(y["Pe"], op.Pe, rtol=1e-12)
    if structure != "drivetrain":
        lam = NREL.radius * op.omega / v
        thrust = 0.5 * NREL.rho * np.pi * NREL.radius ** 2 * float(
            NREL.rotor.ct(lam, op.beta)) * v ** 2
        np.testing.assert_allclose(y["thrust"], thrust, rtol=1e-9)
        # at rest the tower-base moment is the thrust's, H F
        np.testing.assert_allclose(y["M_tower_base"], 90.0 * thrust,
                                   rtol=1e-9)


def test_sampled_block_matches_a_tight_solver():
    """RK4 per 0.05 s sample on the 2.2 Hz shaft mode (h ω = 0.7) against
    solve_ivp (DOP853, rtol 1e-12) with the inputs held, 10 s from a
    disturbed state (a 2e-4 rad twist, 5 cm of tower): errors ~1e-4 of the
    oscillations' amplitude with one step per sample, 11 to 37 times smaller
    with two."""
    t = structured("full")
    op = operating_point(14.0, t)
    x0 = steady_structure_state(t, op.omega, 14.0, op.Tg, op.beta)
    x0 = x0 + np.array([0.0, 0.0, 2e-4, 0.05, 0.0])
    u = [14.0, op.Tg, op.beta]
    cont = turbine_system(t)
    ref = solve_ivp(lambda s, y: cont._rhs(s, y, u), (0.0, 10.0), x0,
                    rtol=1e-12, atol=1e-14, method="DOP853").y[:, -1]
    errors = []
    for substeps in (1, 2):
        step = turbine_system(t, dt=0.05, substeps=substeps)
        x = x0.copy()
        for _ in range(200):
            x = step._rhs(0.0, x, u)
        errors.append(np.abs(x - ref))
    # omega, omega_g (rad/s), twist (rad), x (m), xd (m/s)
    assert np.all(errors[0] < [1e-7, 1e-6, 1e-7, 1e-6, 1e-7])
    assert np.all(errors[1] < errors[0] / 8)


@pytest.mark.parametrize("structure", ["drivetrain", "full"])
def test_a_mode_the_step_cannot_resolve_is_refused(structure):
    t = structured(structure)
    with pytest.raises(ValueError, match=r"the drivetrain mode \(2.22 Hz\) "
                                         r"is not resolved .* h = "
                                         r"dt/substeps = 0.25 s .* use "
                                         r"dt/substeps <= 0.2 s"):
        turbine_system(t, dt=0.25)
    turbine_system(t, dt=0.25, substeps=2)               # h = 0.125 s
    c = envelope_control("baseline", t)
    T = 0.25 * np.arange(41)
    with pytest.raises(ValueError, match="the drivetrain mode"):
        envelope_response(c, T, envelope_wind("rated-crossing", T, t))


def test_the_controller_measures_the_generator_speed():
    t = structured("drivetrain")
    loop = envelope_loop(envelope_control("baseline", t), 0.05, 8.0)
    conns = wiring(loop)
    assert ("turbine.omega_g", "controller.omega_g") in conns
    assert not any(dst == "controller.omega" for _, dst in conns)


# --- modes -------------------------------------------------------------------

def _derivatives(v, t):
    """∂T_t/∂ω, ∂T_t/∂V, ∂F/∂ω, ∂F/∂V at the steady point, by central
    differences of the rotor table's spline (TableSurface.cp, .ct)."""
    op = operating_point(v, t)
    k = 0.5 * t.rho * np.pi * t.radius ** 2

    def torque(w, vv):
        return k * float(t.rotor.cp(t.radius * w / vv, op.beta)) * vv ** 3 / w

    def thrust(w, vv):
        return k * float(t.rotor.ct(t.radius * w / vv, op.beta)) * vv ** 2

    hw, hv = 1e-5 * op.omega, 1e-5 * v
    d = [(f(op.omega + hw, v) - f(op.omega - hw, v)) / (2 * hw)
         for f in (torque, thrust)]
    e = [(f(op.omega, v + hv) - f(op.omega, v - hv)) / (2 * hv)
         for f in (torque, thrust)]
    return op, d[0], e[0], d[1], e[1]


def _named(eigs):
    """(wn in Hz, ζ) of the complex pairs, by increasing frequency."""
    pairs = sorted((abs(s), s) for s in eigs if s.imag > 0)
    return [(w / (2 * np.pi), -s.real / w) for w, s in pairs]


@pytest.mark.parametrize("v", [8.0, 12.0, 18.0])
def test_modes_equal_the_hand_built_linear_model(v):
    s = NREL.structural
    jr = NREL.rotor_inertia
    jg = NREL.gearbox_ratio ** 2 * NREL.generator_inertia
    op, dtw, dtv, dfw, dfv = _derivatives(v, NREL)
    k, c = s.shaft_stiffness, s.shaft_damping
    m, kt, ctw = s.tower_mass, s.tower_stiffness, s.tower_damping
    # states ω, ω_g, θ, x, ẋ; V_rel = V − ẋ
    a = np.array([
        [(dtw - c) / jr, c / jr, -k / jr, 0.0, -dtv / jr],
        [c / jg, -c / jg, k / jg, 0.0, 0.0],
        [1.0, -1.0, 0.0, 0.0, 0.0],
        [0.0, 0.0, 0.0, 0.0, 1.0],
        [dfw / m, 0.0, 0.0, -kt / m, (-ctw - dfv) / m]])
    expected = _named(np.linalg.eigvals(a))
    got = {mo.name: mo for mo in modes(v, NREL, "full")}
    np.testing.assert_allclose(
        [got["tower"].frequency, got["tower"].damping_ratio,
         got["drivetrain"].frequency, got["drivetrain"].damping_ratio],
        [expected[0][0], expected[0][1], expected[1][0], expected[1][1]],
        rtol=1e-6)
    # and the closed forms they come from: √(k/m) with the aerodynamic
    # damping (c + ∂F/∂V)/(2√(k m)) for the tower; the free–free two-mass
    # frequency for the shaft
    np.testing.assert_allclose(got["tower"].frequency,
                               math.sqrt(kt / m) / (2 * np.pi), rtol=5e-3)
    np.testing.assert_allclose(got["tower"].damping_ratio,
                               (ctw + dfv) / (2 * math.sqrt(kt * m)),
                               rtol=0.05)
    np.testing.assert_allclose(
        got["drivetrain"].frequency,
        math.sqrt(k * (jr + jg) / (jr * jg)) / (2 * np.pi), rtol=5e-5)


def test_undamped_free_free_shaft_is_the_closed_form_to_1e_6():
    """With a shaft damping 1e-6 of the report's, at 4 m/s (the smallest
    aerodynamic ∂T_t/∂ω, whose coupling shifts the frequency by ~1e-7;
    1e-6 at 10 m/s) the drivetrain mode is the free–free two-mass
    frequency."""
    s = dataclasses.replace(NREL.structural, shaft_damping=6.215)
    t = structured("drivetrain", structural=s)
    jr = t.rotor_inertia
    jg = t.gearbox_ratio ** 2 * t.generator_inertia
    closed = math.sqrt(s.shaft_stiffness * (jr + jg) / (jr * jg)) \
        / (2 * np.pi)
    got = [m for m in modes(4.0, t) if m.name == "drivetrain"][0]
    np.testing.assert_allclose(got.frequency, closed, rtol=1e-6)
    np.testing.assert_allclose(t.structural_frequencies()["drivetrain"],
                               closed, rtol=1e-15)


def test_modes_come_from_control_damp():
    lin = ct.linearize(turbine_system(structured("tower")),
                       steady_structure_state(
                           structured("tower"), *_op_args(12.0)),
                       [12.0, *_op_args(12.0)[2:]])
    wn, zeta, poles = ct.damp(lin, doprint=False)
    tower = [m for m in modes(12.0, NREL, "tower") if m.name == "tower"][0]
    i = int(np.argmax(np.abs(poles.imag)))
    np.testing.assert_allclose([tower.frequency, tower.damping_ratio],
                               [wn[i] / (2 * np.pi), zeta[i]], rtol=1e-12)


def _op_args(v):
    op = operating_point(v, NREL)
    return op.omega, v, op.Tg, op.beta


# --- both engines ------------------------------------------------------------

def test_structured_run_metrics_and_csv(tmp_path):
    r = run_envelope("rated-crossing", "baseline", structured("full"),
                     engine="fast", duration=60)
    assert r.metrics["T_lss_del_knm"] > 0
    assert r.metrics["M_tower_base_del_mnm"] > 0
    # the DELs are those of the run's own signals
    np.testing.assert_allclose(
        r.metrics["T_lss_del_knm"],
        damage_equivalent_load(r.T, r.signals["T_lss"], 4.0) / 1e3,
        rtol=1e-14)
    path = tmp_path / "r.csv"
    r.to_csv(path)
    header = next(csv.reader(open(path)))
    for col in ("omega_g (rad/s)", "T_lss (N*m)", "x_top (m)",
                "xd_top (m/s)", "xdd_top (m/s^2)", "thrust (N)",
                "M_tower_base (N*m)"):
        assert col in header
    rigid = run_envelope("rated-crossing", "baseline", NREL, engine="fast",
                         duration=60)
    assert "T_lss_del_knm" not in rigid.metrics


# --- loads -------------------------------------------------------------------

@pytest.mark.parametrize("amplitude, cycles, m", [(5e4, 20, 4.0),
                                                  (1e6, 7, 4.0)])
def test_structural_del_of_a_sinusoid_is_the_closed_form(amplitude, cycles,
                                                         m):
    t = np.linspace(0.0, 100.0, 20001)
    y = 4e6 + amplitude * np.cos(2 * np.pi * cycles / 100.0 * t)
    got = structural_load_metrics(t, {"T_lss": y, "M_tower_base": y})
    # `cycles` full cycles of range 2 A over N_eq = 1 Hz x 100 s
    expected = 2 * amplitude * (cycles / 100.0) ** (1 / m)
    np.testing.assert_allclose(got["T_lss_del_knm"], expected / 1e3,
                               rtol=1e-6)
    np.testing.assert_allclose(got["M_tower_base_del_mnm"], expected / 1e6,
                               rtol=1e-6)
    assert structural_load_metrics(t, {"Tg": y}) == {}


# --- command line ------------------------------------------------------------

def run(argv):
    out = io.StringIO()
    status = main(argv, out=out)
    return status, out.getvalue()


def test_cli_modes_json_and_table():
    status, text = run(["modes", "--turbine", "nrel-5mw", "--structure",
                        "full", "--wind", "12", "--json"])
    assert status == 0
    data = json.loads(text)
    assert data["units"]["frequency"] == "Hz"
    got = {m["name"]: m for m in data["modes"]}
    ref = {m.name: m for m in modes(12.0, NREL, "full")}
    for name in ("tower", "drivetrain"):
        assert got[name]["frequency"] == ref[name].frequency
        assert got[name]["damping_ratio"] == ref[name].damping_ratio
    status, text = run(["modes", "--wind", "12"])
    assert status == 0 and "drivetrain" in text and "tower" in text


#: Structure options the CLI refuses (exit 2, one line naming the rule).
STRUCTURE_REFUSALS = [
    (["modes", "--turbine", "paper-600kw", "--structure", "tower", "--wind",
      "12"], "a Ct table missing where thrust is needed"),
    (["modes", "--structure", "rigid", "--wind", "12"],
     "--structure rigid has no structural mode"),
    (["run", "low-wind", "--structure", "drivetrain"],
     "--structure drivetrain on paper-600kw: structure 'drivetrain' needs "
     "the structural parameters shaft_stiffness, shaft_damping (Turbine"),
    (["sweep", "low-wind", "--vary", "torque.K_P=1,2", "--out", "x.csv",
      "--structure", "full"], "no structural data"),
]


def test_cli_run_envelope_with_structure_writes_the_signals(tmp_path):
    path = tmp_path / "r.csv"
    status, text = run(["run", "rated-crossing", "--turbine", "nrel-5mw",
                        "--structure", "full", "--duration", "20",
                        "--engine", "fast", "--csv", str(path)])
    assert status == 0
    assert "T_lss_del_knm" in text and "M_tower_base_del_mnm" in text
    assert "M_tower_base (N*m)" in path.read_text().splitlines()[0]


@pytest.mark.rosco
def test_roscos_library_on_the_structured_turbine_both_engines():
    t = structured("full")
    T = 0.05 * np.arange(801)
    v = np.where(T < 15, 10.0, 15.0) + 0.5 * np.sin(T)
    loop = Loop("envelope", {"envelope": rosco_control(t)}, t, 0.05)
    a = simulate(loop, T, v, engine="control")
    b = simulate(loop, T, v, engine="fast")
    assert a.output_labels == b.output_labels
    assert a.output_labels[-1] == "M_tower_base"
    np.testing.assert_allclose(b.outputs, a.outputs, rtol=1e-13, atol=1e-9)
    assert np.ptp(a.outputs[a.output_labels.index("x_top")]) > 0.05


# --- the second-order pitch actuator ----------------------------------------

def with_actuator(structure="rigid", turbine=NREL, **changes):
    return dataclasses.replace(turbine, structure=structure,
                               pitch_actuator="second-order", **changes)


def _actuator_response(t, beta0, beta_cmd, n=401, dt=0.05, substeps=20,
                       v=16.0):
    """The sampled turbine block with the actuator, the command stepped
    from `beta0` to `beta_cmd` at t = 0, the rotor held near its steady
    point (T_g at the steady torque)."""
    op = operating_point(v, t)
    sys = turbine_system(t, dt=dt, substeps=substeps)
    T = dt * np.arange(n)
    x0 = steady_structure_state(t, op.omega, v, op.Tg, beta0)
    U = [np.full_like(T, v), np.full_like(T, op.Tg),
         np.full_like(T, beta_cmd)]
    return T, ct.input_output_response(sys, T, U, X0=x0)


def test_nrel_5mw_actuator_values_are_roscos_example():
    s = NREL.structural
    assert (s.pitch_omega_n, s.pitch_damping_ratio) == (3.14, 0.707)
    assert NREL.pitch_actuator == "ideal"          # off by default
    assert TurbineParams().pitch_actuator == "ideal"


def test_the_actuator_block_signals_and_states():
    sys = turbine_system(with_actuator("full"), dt=0.05)
    assert sys.input_labels == ["v", "Tg", "beta_cmd"]
    assert sys.state_labels[-2:] == ["beta", "beta_rate"]
    assert sys.output_labels[-2:] == ["beta", "beta_rate"]


def test_small_step_is_the_closed_form_second_order_response():
    """A 1 deg command step (no limit reached) against
    1 - e^(-zeta wn t) (cos wd t + zeta/sqrt(1 - zeta^2) sin wd t)."""
    t = with_actuator()
    op = operating_point(16.0, t)
    T, r = _actuator_response(t, op.beta, op.beta + 1.0)
    wn, z = 3.14, 0.707
    wd = wn * math.sqrt(1 - z * z)
    step = 1 - np.exp(-z * wn * T) * (np.cos(wd * T) + z / math.sqrt(
        1 - z * z) * np.sin(wd * T))
    np.testing.assert_allclose(r.outputs["beta"], op.beta + step,
                               rtol=0, atol=1e-9)
    rate = wn / math.sqrt(1 - z * z) * np.exp(-z * wn * T) * np.sin(wd * T)
    np.testing.assert_allclose(r.outputs["beta_rate"], rate, rtol=0,
                               atol=1e-8)


def test_the_actuator_stays_inside_its_rate_and_angle_limits():
    t = with_actuator()
    op = operating_point(16.0, t)
    # a 12 deg step: the unlimited peak rate would be ~ 12 wn e^(..) > 20
    T, r = _actuator_response(t, op.beta, op.beta + 12.0)
    rate = r.outputs["beta_rate"]
    assert np.max(np.abs(rate)) == pytest.approx(t.pitch_rate_max,
                                                 rel=1e-12)
    assert np.all(np.abs(rate) <= t.pitch_rate_max * (1 + 1e-12))
    # the angle never moves faster than the rate bound over a sample
    assert np.all(np.abs(np.diff(r.outputs["beta"]))
                  <= t.pitch_rate_max * 0.05 * (1 + 1e-9))
    # a command beyond the stop: held at pitch_max with the rate zeroed
    T, r = _actuator_response(t, 29.0, 40.0, v=24.0)
    b = r.outputs["beta"]
    assert b.max() == t.pitch_max
    stop = np.flatnonzero(b == t.pitch_max)
    assert stop.size > 100 and np.all(r.outputs["beta_rate"][stop] == 0.0)


@pytest.mark.parametrize("structure", ["rigid", "full"])
@pytest.mark.parametrize("v", [8.0, 16.0])
def test_the_linearised_actuator_mode_is_the_closed_form(structure, v):
    t = with_actuator(structure)
    lin = modes(v, t)
    pitch = [m for m in lin if m.name == "pitch actuator"]
    assert len(pitch) == 1
    np.testing.assert_allclose(pitch[0].frequency * 2 * np.pi, 3.14,
                               rtol=1e-6)
    np.testing.assert_allclose(pitch[0].damping_ratio, 0.707, rtol=1e-6)
    # the other modes are those of the turbine without the actuator
    if structure == "full":
        ref = {m.name: m for m in modes(v, structured("full"))}
        for m in lin:
            if m.name in ("tower", "drivetrain"):
                np.testing.assert_allclose(m.frequency, ref[m.name].frequency,
                                           rtol=1e-6)


@pytest.mark.parametrize("name, value, match", [
    ("pitch_omega_n", 0.0, "pitch_omega_n must be positive, got 0.0"),
    ("pitch_omega_n", -3.0, "pitch_omega_n must be positive"),
    ("pitch_omega_n", math.nan, "pitch_omega_n must be finite"),
    ("pitch_damping_ratio", 0.0, "pitch_damping_ratio must be positive"),
    ("pitch_damping_ratio", -0.7, "pitch_damping_ratio must be positive"),
    ("pitch_damping_ratio", math.nan, "pitch_damping_ratio must be finite"),
])
def test_bad_actuator_parameters_are_refused(name, value, match):
    with pytest.raises(ValueError, match=match):
        StructureParams(**{name: value})


def test_the_actuator_needs_its_parameters_and_a_resolving_step():
    with pytest.raises(ValueError, match="unknown pitch_actuator 'third"):
        dataclasses.replace(NREL, pitch_actuator="third-order")
    with pytest.raises(ValueError, match="pitch_actuator 'second-order' "
                                         "needs pitch_omega_n, pitch_damping"):
        dataclasses.replace(TurbineParams(), pitch_actuator="second-order")
    fast = with_actuator(structural=dataclasses.replace(
        NREL.structural, pitch_omega_n=2 * np.pi * 12.0))
    with pytest.raises(ValueError, match=r"the pitch actuator mode \(12 Hz\) "
                                         r"is not resolved .* use "
                                         r"dt/substeps <= 0.03 s"):
        turbine_system(fast, dt=0.05)
    turbine_system(fast, dt=0.05, substeps=2)


def test_the_low_wind_loop_feeds_its_pitch_to_the_actuator():
    t = with_actuator()
    loop = low_wind_loop(PIParams(Kp=3e7, Ki=1e7), turbine=t)
    assert loop.input_labels == ["v", "beta"]
    assert ("input.beta", "pitch_command.beta_in") in wiring(loop)
    assert ("pitch_command.beta_cmd", "turbine.beta_cmd") in wiring(loop)
    assert loop.output_labels[-3:] == ["beta_cmd", "beta_rate", "beta"]


def test_turbine_file_pitch_actuator_section(tmp_path):
    path = tmp_path / "t.toml"
    path.write_text(f"""
cp_table = "{data_file('Cp_Ct_Cq.NREL5MW.txt')}"
radius = 63.0
rotor_inertia = 38677040.6
power_rated = 5e6
omega_rated = 1.26711
torque_max = 4598091.0
pitch_min = 0.0
pitch_max = 30.0
v_cut_in = 3.0
v_cut_out = 25.0
pitch_rate_max = 8.0

[pitch_actuator]
model = "second-order"
omega_n = 6.0
damping_ratio = 0.5
""")
    t = load_turbine(str(path))
    assert t.pitch_actuator == "second-order"
    assert (t.structural.pitch_omega_n,
            t.structural.pitch_damping_ratio) == (6.0, 0.5)
    m = [m for m in modes(12.0, t) if m.name == "pitch actuator"][0]
    np.testing.assert_allclose(m.frequency * 2 * np.pi, 6.0, rtol=1e-6)
    bad = path.read_text().replace("damping_ratio = 0.5",
                                   "damping_ratio = -0.5")
    path.write_text(bad)
    with pytest.raises(ValueError, match="pitch_damping_ratio must be "
                                         "positive"):
        load_turbine(str(path))


def test_cli_run_and_modes_with_the_pitch_actuator(tmp_path):
    path = tmp_path / "r.csv"
    status, text = run(["run", "rated-crossing", "--turbine", "nrel-5mw",
                        "--pitch-actuator", "second-order", "--duration",
                        "20", "--engine", "fast", "--csv", str(path)])
    assert status == 0 and "second-order pitch actuator" in text
    header = path.read_text().splitlines()[0]
    assert "beta_cmd (deg)" in header and "beta_rate (deg/s)" in header
    status, text = run(["modes", "--turbine", "nrel-5mw", "--structure",
                        "rigid", "--pitch-actuator", "second-order",
                        "--wind", "12", "--json"])
    assert status == 0
    got = {m["name"]: m for m in json.loads(text)["modes"]}
    np.testing.assert_allclose(got["pitch actuator"]["damping_ratio"], 0.707,
                               rtol=1e-6)


@pytest.mark.parametrize("argv, match", STRUCTURE_REFUSALS + [
    (["envelope", "--pitch-actuator", "second-order"],
     "--pitch-actuator second-order on paper-600kw: pitch_actuator "
     "'second-order' needs pitch_omega_n, pitch_damping_ratio"),
    (["sweep", "low-wind", "--vary", "torque.K_P=1,2", "--out", "x.csv",
      "--pitch-actuator", "second-order"],
     "--pitch-actuator second-order: the sweep's scenarios run the paper's "
     "turbine"),
    (["modes", "--structure", "rigid", "--wind", "12"],
     "give drivetrain, tower or full (or --pitch-actuator second-order)"),
])
def test_cli_structure_and_actuator_refusals(argv, match, capsys):
    status, _ = run(argv)
    assert status == 2
    assert match in capsys.readouterr().err


def test_cli_compare_with_the_pitch_actuator(tmp_path):
    path = tmp_path / "c.csv"
    status, text = run(["compare", "--turbine", "nrel-5mw",
                        "--pitch-actuator", "second-order", "--controllers",
                        "baseline", "--winds", "16", "--seeds", "1",
                        "--duration", "30", "--jobs", "1", "--out",
                        str(path)])
    assert status == 0 and "0 failed" in text


@pytest.mark.rosco
def test_a_controller_library_refuses_the_actuator():
    t = with_actuator()
    with pytest.raises(ValueError, match="not available with a controller "
                                         "library"):
        Loop("envelope", {"envelope": rosco_control(t)}, t, 0.05)
    with pytest.raises(ValueError, match="not available with a controller "
                                         "library"):
        envelope_loop(rosco_control(t), 0.05, 12.0)
