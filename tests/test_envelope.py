"""Steady state over the envelope, on the analytic and tabulated rotors."""

import dataclasses

import numpy as np
import pytest

import windctl
from windctl import ModelDomainError
from windctl.model.linear import torque_sensitivities
from windctl.model.steady import (optimal_tip_speed_ratio, surface_maximum,
                                  grid_optimum, region2_gain,
                                  rated_wind_speed, operating_point,
                                  operating_points, REGIONS)
from windctl.model.turbine import load_turbine

NREL = load_turbine("nrel-5mw")
PAPER = load_turbine("paper-600kw")
ROSCO_RGN2K = 2.31055        # VS_Rgn2K of ROSCO's NREL-5MW DISCON.IN (HSS)


def test_design_optimum_is_the_brute_force_maximum_of_the_file():
    t = NREL.rotor.table
    i, j = np.unravel_index(np.argmax(t.cp), t.cp.shape)
    assert t.pitch[j] == NREL.pitch_min == 0.0   # the table's max: β = 0
    assert optimal_tip_speed_ratio(None, NREL) == (t.tsr[i], t.cp[i, j]) == (7.5, 0.465861)
    assert grid_optimum(t, 0.0) == (7.5, 0.465861)
    with pytest.raises(ValueError, match="beta = 0.5 deg is not a pitch"):
        grid_optimum(t, 0.5)


def test_continuous_optimum_agrees_with_the_file_and_a_fine_search():
    lam, cpm = surface_maximum(NREL.surface, 0.0)
    # within one grid step of the file's maximum, and above it
    assert abs(lam - 7.5) < 0.5 and 0 <= cpm - 0.465861 < 1e-3
    # a brute-force search of the spline on a fine grid
    grid = np.linspace(7.0, 8.5, 1_500_001)
    cps = NREL.rotor.cp(grid, 0.0)
    np.testing.assert_allclose(lam, grid[np.argmax(cps)], atol=2e-6)
    np.testing.assert_allclose(cpm, cps.max(), rtol=1e-12)
    np.testing.assert_allclose(NREL.rotor.gradient(lam, 0.0)[0], 0.0,
                               atol=1e-8)


class _Parabola:
    """A user's surface (not hashable, not one of windctl's):
    Cp = 0.4 − 0.01 (λ − 8)², whose maximum is (8, 0.4) at any pitch."""
    __hash__ = None
    lambda_range = (1.0, 15.0)
    beta_range = (-1.0, 30.0)

    def cp(self, lam, beta):
        return 0.4 - 0.01 * (np.asarray(lam, dtype=float) - 8.0) ** 2


@pytest.mark.parametrize("surface", ["paper", "nrel", "users"])
def test_a_remembered_optimum_is_the_computed_one(surface):
    s = {"paper": PAPER.surface, "nrel": NREL.surface,
         "users": _Parabola()}[surface]
    first = surface_maximum(s, 2.0)
    assert surface_maximum(s, 2.0) == first            # asked again
    if surface == "users":
        np.testing.assert_allclose(first, (8.0, 0.4), atol=1e-9)
    else:   # the same as a bounded search of the surface itself
        grid = np.linspace(max(s.lambda_range[0], 2.0),
                           min(s.lambda_range[1], 14.0), 200_001)
        cps = np.asarray(s.cp(grid, 2.0))
        np.testing.assert_allclose(first[0], grid[np.argmax(cps)], atol=1e-4)
        np.testing.assert_allclose(first[1], cps.max(), rtol=1e-9)


def test_analytic_optimum_is_todays():
    assert surface_maximum(PAPER.surface, 0.0) == \
        windctl.optimal_tip_speed_ratio()
    assert optimal_tip_speed_ratio(None, PAPER) == windctl.optimal_tip_speed_ratio()


def test_region2_gain_nrel_5mw():
    k_hss = region2_gain(NREL, "generator")
    # ROSCO's formula (controller.py, vs_rgn2K with GBoxEff = 100 %):
    # π ρ R⁵ Cp.max / (2 TSR_opt³ N³), Cp.max and TSR_opt the table's max
    t = NREL.rotor.table
    i = np.unravel_index(np.argmax(t.cp), t.cp.shape)[0]
    rosco = (np.pi * 1.225 * 63.0 ** 5 * t.cp.max()) / (2 * t.tsr[i] ** 3
                                                         * 97.0 ** 3)
    np.testing.assert_allclose(k_hss, rosco, rtol=1e-14)
    np.testing.assert_allclose(k_hss, ROSCO_RGN2K, rtol=2e-6)
    np.testing.assert_allclose(region2_gain(NREL), k_hss * 97.0 ** 3,
                               rtol=1e-14)
    with pytest.raises(ValueError, match="shaft must be 'rotor' or "
                                         "'generator'"):
        region2_gain(NREL, "hss")


def test_paper_rated_wind_speed_is_todays():
    np.testing.assert_allclose(rated_wind_speed(PAPER),
                               windctl.rated_wind_speed(), rtol=1e-10)


def test_nrel_envelope_regions_and_balances():
    ops = operating_points(turbine=NREL, v=np.arange(3.0, 25.01, 0.25))
    regions = [op.region for op in ops]
    # regions appear in order, each as one block
    order = [REGIONS.index(r) for r in regions]
    assert order == sorted(order)
    assert set(regions) >= {"2", "2.5", "3"}
    k = region2_gain(NREL)
    v_r = rated_wind_speed(NREL)
    for op in ops:
        # steady: T_t = K_t ω + T_g, P_e = η T_g ω
        np.testing.assert_allclose(op.Tt, op.Tg + NREL.damping * op.omega,
                                   rtol=1e-12)
        np.testing.assert_allclose(op.Pe, 0.944 * op.Tg * op.omega,
                                   rtol=1e-12)
        assert NREL.omega_min - 1e-12 <= op.omega <= NREL.omega_rated
        assert op.Tg <= NREL.torque_max
        if op.region == "2":
            np.testing.assert_allclose(op.Tg, k * op.omega ** 2, rtol=1e-12)
            assert op.lam == 7.5 and op.beta == 0.0
        if op.region == "2.5":
            assert op.omega == NREL.omega_rated and op.Pe < 5e6
        if op.region == "3":
            assert op.v >= v_r and op.beta > 0
            np.testing.assert_allclose(op.Pe, 5e6, rtol=1e-9)
        else:
            assert op.v <= v_r
    # P_e and β are continuous over the envelope (no jump at a switch)
    pe = np.array([op.Pe for op in ops])
    assert np.all(np.diff(pe) >= -1e-6)
    beta = np.array([op.beta for op in ops])
    assert np.all(np.diff(beta) >= 0)
    # ... and leaves the fine pitch continuously at rated
    assert operating_point(v_r + 1e-6, NREL).beta < 0.01
    assert operating_point(v_r - 1e-6, NREL).beta == 0.0


def test_nrel_rated_wind_speed():
    v_r = rated_wind_speed(NREL)
    # at rated, fine pitch and rated speed deliver P_rated
    lam = 63.0 * NREL.omega_rated / v_r
    pe = 0.944 * 0.5 * 1.225 * np.pi * 63.0 ** 2 * NREL.rotor.cp(lam, 0.0) \
        * v_r ** 3
    np.testing.assert_allclose(pe, 5e6, rtol=1e-10)
    assert 11.4 <= v_r < 11.5          # NREL's 11.4 m/s, with η = 94.4 %


def test_region_1_5_and_leaving_the_table():
    t = dataclasses.replace(NREL, omega_min=0.6)
    op = operating_point(4.0, t)
    assert op.region == "1.5" and op.omega == 0.6 and op.beta == 0.0
    np.testing.assert_allclose(op.lam, 0.6 * 63 / 4.0)
    assert operating_point(6.0, t).region == "2"
    t = dataclasses.replace(NREL, omega_min=0.72257)       # 6.9 rpm
    with pytest.raises(ModelDomainError, match=r"lambda = 15\.17.* the rotor "
                                               r"table covers lambda in "
                                               r"\[2, 14\.5\]"):
        operating_point(3.0, t)


def test_torque_and_pitch_limits_are_enforced():
    with pytest.raises(ValueError, match="needs Tg = .* > torque_max"):
        operating_point(11.0, dataclasses.replace(NREL, torque_max=3e6))
    with pytest.raises(ValueError, match="needs more pitch than pitch_max "
                                         "= 15 deg"):
        operating_point(20.0, dataclasses.replace(NREL, pitch_max=15.0))
    with pytest.raises(ValueError, match="v must be positive"):
        operating_point(0.0, NREL)


def test_rated_not_reached():
    with pytest.raises(ValueError, match="does not reach P_rated"):
        rated_wind_speed(dataclasses.replace(NREL, power_rated=50e6,
                                             torque_max=1e9))


@pytest.mark.parametrize("turbine, v", [("nrel-5mw", 8.0),
                                        ("nrel-5mw", 18.0),
                                        ("paper-600kw", 16.0)])
def test_torque_sensitivities_are_the_derivatives(turbine, v):
    t = load_turbine(turbine)
    op = operating_point(v, t)
    s = torque_sensitivities(op, t)

    def torque(omega, vv, beta):
        lam = t.radius * omega / vv
        return 0.5 * t.rho * np.pi * t.radius ** 2 * vv ** 3 \
            * t.surface.cp(lam, beta) / omega

    h = 1e-5
    for got, fd in (
            (s.dTt_domega, (torque(op.omega + h, v, op.beta)
                            - torque(op.omega - h, v, op.beta)) / (2 * h)),
            (s.dTt_dbeta, (torque(op.omega, v, op.beta + h)
                           - torque(op.omega, v, op.beta - h)) / (2 * h)),
            (s.dTt_dv, (torque(op.omega, v + h, op.beta)
                        - torque(op.omega, v - h, op.beta)) / (2 * h))):
        np.testing.assert_allclose(got, fd, rtol=1e-6)


def test_a_fine_pitch_within_the_tolerance_of_a_grid_pitch_gives_the_grid_optimum():
    # BAR_10's fine pitch -0.01745 rad is -0.99981 deg; the grid has -1 deg
    from windctl.model.steady import GRID_PITCH_TOLERANCE
    t = NREL.rotor.table
    col = t.cp[:, list(t.pitch).index(-1.0)]
    grid = (float(t.tsr[np.argmax(col)]), float(col.max()))
    for fine in (-0.99981, -1.0, -1.0 + 0.999 * GRID_PITCH_TOLERANCE,
                 -1.0 - 0.999 * GRID_PITCH_TOLERANCE):
        p = dataclasses.replace(NREL, pitch_min=fine)
        assert optimal_tip_speed_ratio(None, p) == grid, fine
        assert grid_optimum(t, fine) == grid
    k = region2_gain(dataclasses.replace(NREL, pitch_min=-0.99981))
    assert k == region2_gain(dataclasses.replace(NREL, pitch_min=-1.0))
    # beyond the tolerance: the continuous maximum, not a grid node
    off = dataclasses.replace(NREL, pitch_min=-1.0 + 2 * GRID_PITCH_TOLERANCE)
    lam, _ = optimal_tip_speed_ratio(None, off)
    assert lam not in t.tsr
    with pytest.raises(ValueError, match="not a pitch of the table grid"):
        grid_optimum(t, -1.0 + 2 * GRID_PITCH_TOLERANCE)


def test_envelope_ranking_skips_flagged_runs():
    from windctl.report.envelope import envelope_markdown, safety_flags
    base = dict(turbine="t", scenario="s", duration=10.0,
                omega_overspeed=1.2, omega_mae=0.1, omega_max=1.0,
                omega_max_ratio=1.0, pe_r3_mae_kw=0.0, pitch_travel_deg=5.0,
                torque_travel_mnm=0.1,
                time_region={"1.5": 0.0, "2": 10.0, "2.5": 0.0, "3": 0.0})
    rows = [dict(base, controller="fast", energy_mwh=2.0, omega_max=1.4,
                 overspeed_events=3.0, overspeed_time_s=4.5,
                 pitch_travel_deg=1.0),
            dict(base, controller="wild", energy_mwh=1.8,
                 overspeed_events=0.0, actuators_realisable=0.0),
            dict(base, controller="calm", energy_mwh=1.5,
                 overspeed_events=0.0, actuators_realisable=1.0)]
    assert safety_flags(rows[0]) == ["overspeed: 3 events, 4.5 s above "
                                     "the limit"]
    assert safety_flags(rows[1]) == ["actuators unrealisable"]
    assert safety_flags(rows[2]) == []
    text = envelope_markdown(rows)
    assert ("Most energy among the unflagged runs: calm (1.5000 MWh, omega "
            "max 1.000 rad/s; ahead of it but flagged: fast (overspeed: 3 "
            "events, 4.5 s above the limit), wild (actuators "
            "unrealisable))") in text
    assert "| fast | 2.0000 |" in text
    assert text.count("| overspeed: 3 events, 4.5 s above the limit |") == 1
    assert "least pitch travel among the unflagged runs: calm (5 deg; " \
        "ahead of it but flagged: fast" in text
    # every run flagged: none is called best
    text = envelope_markdown(rows[:2])
    assert "Most energy among the unflagged runs: none unflagged, every " \
        "run flagged (top: fast, overspeed: 3 events" in text
