"""Optimal λ, rated wind speed and operating points."""

import dataclasses

import numpy as np
import pytest
import control as ct
from scipy.optimize import brentq

import windctl
from windctl.model.steady import surface_maximum
from windctl.model.turbine import load_turbine, turbine_rhs, TurbineParams


def test_lambda_opt_and_cp_max():
    lam, cpm = windctl.optimal_tip_speed_ratio()
    # independent: dCp/dλ = 0 by a fine grid around the optimum
    grid = np.linspace(8.0, 9.0, 200001)
    cps = windctl.cp(grid, 0.0)
    np.testing.assert_allclose(lam, grid[np.argmax(cps)], atol=1e-5)
    np.testing.assert_allclose(cpm, cps.max(), rtol=1e-10)
    np.testing.assert_allclose([lam, cpm], [8.5236, 0.49348], atol=1e-4)


def test_cp_max_over_pitch_is_higher_than_at_zero():
    lam, beta, cpm = windctl.max_power_coefficient()
    lams = np.linspace(9, 13, 401)[:, None]
    betas = np.linspace(0, 4, 401)[None, :]
    cps = windctl.cp(lams, betas)
    np.testing.assert_allclose(cpm, cps.max(), atol=1e-6)
    assert 0 < beta < 4 and cpm > windctl.optimal_tip_speed_ratio()[1]


def test_rated_wind_speed():
    p = TurbineParams()
    v = windctl.rated_wind_speed()
    np.testing.assert_allclose(v, 10.90, atol=0.01)
    lam, cpm = windctl.optimal_tip_speed_ratio()
    w = lam * v / p.radius
    pt = 0.5 * p.rho * np.pi * p.radius ** 2 * cpm * v ** 3
    np.testing.assert_allclose(pt - p.damping * w ** 2, 600e3, rtol=1e-9)
    np.testing.assert_allclose([w, 600e3 / w], [4.29, 139.8e3], rtol=2e-3)


@pytest.mark.parametrize("v", [4.0, 7.0, 9.0, 10.5, 11.0, 16.0, 20.0, 24.0])
def test_operating_point_is_an_equilibrium(v):
    p = TurbineParams()
    op = windctl.operating_point(v)
    tt = windctl.aero_torque(op.omega, v, op.beta)
    np.testing.assert_allclose(tt, p.damping * op.omega + op.Tg, rtol=1e-10)
    xdot = turbine_rhs(0.0, [op.omega], [v, op.Tg, op.beta], p)
    np.testing.assert_allclose(xdot, 0.0, atol=1e-12)
    sys = windctl.turbine_system()
    np.testing.assert_allclose(
        sys._rhs(0.0, [op.omega], [v, op.Tg, op.beta]), 0.0, atol=1e-12)
    np.testing.assert_allclose(op.Pe, op.Tg * op.omega, rtol=1e-12)


@pytest.mark.parametrize("v, beta_paper", [(16.0, 21.0), (20.0, 29.0)])
def test_high_wind_points_match_paper_text(v, beta_paper):
    op = windctl.operating_point(v)
    assert op.region == "3"
    np.testing.assert_allclose(op.omega, 4.6)
    np.testing.assert_allclose(op.beta, beta_paper, atol=0.5)   # "≈ 21°"
    np.testing.assert_allclose(op.Tg, 130e3, rtol=0.01)         # "≈ 130"
    np.testing.assert_allclose(op.Pe, 600e3, rtol=1e-9)


def test_high_wind_pitch_against_independent_root():
    p = TurbineParams()
    need = p.power_rated + p.damping * 4.6 ** 2
    def f(b):
        return windctl.aero_power(4.6, 16.0, b) - need
    np.testing.assert_allclose(windctl.operating_point(16.0).beta,
                               brentq(f, 10, 40, xtol=1e-13), atol=1e-9)


def test_below_rated_point():
    op = windctl.operating_point(8.0)
    lam, cpm = windctl.optimal_tip_speed_ratio()
    assert op.region == "2" and op.beta == 0.0
    np.testing.assert_allclose([op.lam, op.cp], [lam, cpm], rtol=1e-12)


def test_find_operating_point_agrees():
    """python-control's solver, pitch free, starts near the answer.

    Pitfall of python-control 0.10.2 shown here: index lists without y0
    give a spurious "number of constraints" warning (the solve is right).
    """
    op = windctl.operating_point(16.0)
    sys = windctl.turbine_system()
    with pytest.warns(UserWarning, match="number of constraints"):
        res = ct.find_operating_point(
            sys, x0=[op.omega], u0=[16.0, op.Tg, 20.0], ix=[0], iu=[0, 1],
            return_result=True)
    assert res.result.success
    np.testing.assert_allclose(res.inputs[2], op.beta, atol=1e-6)


def test_omega_ref_option_changes_point():
    op = windctl.operating_point(16.0, omega_ref=4.3)
    np.testing.assert_allclose([op.omega, op.Pe], [4.3, 600e3], rtol=1e-9)
    assert op.beta > windctl.operating_point(16.0).beta   # lower λ


@pytest.mark.parametrize("v, kwargs, match", [
    (0.0, {}, "v must be positive"),
    (-3.0, {}, "v must be positive"),
    (float("nan"), {}, "finite"),
    (16.0, {"omega_ref": 0.0}, "omega_ref must be positive"),
    (16.0, {"omega_ref": 3.0}, "Tg"),
    (20.0, {"turbine": TurbineParams(pitch_max=25.0)}, "pitch_max = 25"),
])
def test_operating_point_errors(v, kwargs, match):
    with pytest.raises(ValueError, match=match):
        windctl.operating_point(v, **kwargs)


def test_operating_points_vectorised():
    ops = windctl.operating_points([6.0, 16.0])
    assert [o.region for o in ops] == ["2", "3"]


@pytest.mark.parametrize("call, error, match", [
    (lambda: windctl.operating_point("8"), TypeError,
     r"v must be a real number, got '8' \(str\)"),
    (lambda: windctl.operating_point(True), TypeError, "v must be a real"),
    (lambda: windctl.operating_point(1e200), ValueError,
     "v = 1e[+]200 m/s is above MAX_WIND_SPEED = 100 m/s"),
    (lambda: windctl.operating_point(8, omega_ref="4"), TypeError,
     "omega_ref must be a real number"),
    (lambda: windctl.operating_points(["8", "9"]), TypeError,
     "v must be a wind speed or a 1-D sequence of them"),
    (lambda: windctl.operating_points(np.full((2, 2), 8.0)), TypeError,
     r"got shape \(2, 2\)"),
    (lambda: windctl.optimal_tip_speed_ratio("1"), TypeError,
     "beta must be a real number"),
])
def test_bad_input_types(call, error, match):
    with pytest.raises(error, match=match):
        call()


@pytest.mark.parametrize("v, turbine, match", [
    (30.0, None, r"v = 30 m/s is above the turbine's cut-out 24 m/s "
                 r"\(operating envelope \[4, 24\] m/s\)"),
    (1.0, "nrel-5mw", r"v = 1 m/s is below the turbine's cut-in 3 m/s "
                      r"\(operating envelope \[3, 25\] m/s\)")])
def test_operating_point_outside_the_envelope_is_refused(v, turbine, match):
    with pytest.raises(ValueError, match=match):
        windctl.operating_point(v, turbine)
    if turbine is None:     # a sample of a simulated wind is not checked
        assert windctl.operating_point(v, envelope=False).region == "3"


@pytest.mark.parametrize("beta", [20.0, 45.0, 53.0])
def test_surface_maximum_is_the_brute_force_one(beta):
    surface = load_turbine("paper-600kw").surface
    lam = np.linspace(0.1, 30.0, 298_001)          # steps of 1e-4
    cp = surface.cp(lam, beta)
    k = int(np.argmax(cp))
    assert 0 < k < lam.size - 1                     # an interior maximum
    got = surface_maximum(surface, beta)
    np.testing.assert_allclose(got, (lam[k], cp[k]), atol=1e-4)
    assert got[1] >= cp[k]


@pytest.mark.parametrize("beta", [54.0, 60.0, 90.0, 1e9])
def test_a_pitch_without_a_maximum_over_lambda_is_refused(beta):
    surface = load_turbine("paper-600kw").surface
    # brute force: the largest Cp of the search range is at one of its ends
    lam = np.linspace(0.1, 30.0, 2_001)
    lam = lam[lam > -surface.coeffs.x1 * beta + 0.1]
    if lam.size:
        assert np.argmax(surface.cp(lam, beta)) in (0, lam.size - 1)
    match = (f"beta = {beta!r} is outside the model's domain: the Cp "
             r"surface has no maximum over λ in \(.*\) at this pitch")
    with pytest.raises(windctl.ModelDomainError, match=match):
        surface_maximum(surface, beta)
    with pytest.raises(windctl.ModelDomainError, match=match):
        windctl.optimal_tip_speed_ratio(beta)


def test_max_power_coefficient_skips_pitches_without_a_maximum():
    wide = dataclasses.replace(load_turbine("paper-600kw"), pitch_max=90.0)
    np.testing.assert_allclose(windctl.max_power_coefficient(wide),
                               windctl.max_power_coefficient(), rtol=1e-6)
