"""The low-wind optimal-pitch option against a brute-force search."""

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from windctl.model.aero import cp
from windctl.model.turbine import load_turbine
from windctl.control.references import optimal_pitch, optimal_pitch_reference

NREL = load_turbine("nrel-5mw")           # a tabulated Cp surface


def brute_force(lam, lo=0.0, hi=2.0):
    """argmax of Cp on a 0.0005° grid, refined by a bounded scalar
    search around it (independent of windctl's grid and golden section)."""
    grid = np.linspace(lo, hi, 4001)
    i = int(np.argmax(cp(lam, grid)))
    a, b = grid[max(i - 1, 0)], grid[min(i + 1, grid.size - 1)]
    r = minimize_scalar(lambda x: -cp(lam, x), bounds=(a, b),
                        method="bounded", options={"xatol": 1e-10})
    return max((r.x, grid[i], lo, hi), key=lambda x: cp(lam, x))


@pytest.mark.parametrize("lam", [5.0, 8.524, 9.0, 9.3, 9.5, 10.0, 11.037,
                                 12.0, 14.0, 20.0])
def test_optimal_pitch_matches_brute_force(lam):
    beta = optimal_pitch(lam)
    np.testing.assert_allclose(beta, brute_force(lam), atol=1e-6)
    assert 0.0 <= beta <= 2.0


def table_brute_force(lam, surface, lo=0.0, hi=2.0):
    """argmax of the table's own spline Cp (model.rotor surface.cp) on a
    0.0001° grid."""
    grid = np.linspace(lo, hi, 20001)
    values = surface.cp(lam, grid)
    i = int(np.argmax(values))
    return grid[i], values[i]


@pytest.mark.parametrize("lam", [3.0, 7.0, 9.0, 10.0, 11.04, 12.0, 13.5])
def test_optimal_pitch_of_a_table_turbine_on_its_own_table(lam):
    """A tabulated turbine's optimal pitch is searched on its table, not
    on the paper's formula (at λ = 11.04: 1.62° on the NREL 5MW table,
    1.507° on the formula)."""
    beta_bf, cp_bf = table_brute_force(lam, NREL.surface)
    beta = optimal_pitch(lam, NREL)
    np.testing.assert_allclose(beta, beta_bf, atol=2e-4)
    np.testing.assert_allclose(NREL.surface.cp(lam, beta), cp_bf,
                               rtol=1e-9)
    blk = optimal_pitch_reference(NREL)
    np.testing.assert_allclose(blk.output(0, [], [lam])[0], beta,
                               rtol=1e-12)


def test_table_turbine_optimal_pitch_differs_from_the_formula():
    np.testing.assert_allclose(optimal_pitch(11.04, NREL), 1.62, atol=5e-3)
    np.testing.assert_allclose(optimal_pitch(11.04), 1.507, atol=5e-4)


def test_global_peak_of_the_surface():
    # the surface's global peak: Cp = 0.4995 at β ≈ 1.51°, λ ≈ 11.04
    from windctl.model.steady import max_power_coefficient
    lam, beta, cpm = max_power_coefficient()
    np.testing.assert_allclose([lam, beta, cpm], [11.04, 1.51, 0.4995],
                               atol=5e-3)
    np.testing.assert_allclose(optimal_pitch(lam), beta, atol=1e-6)


def test_block_reads_lambda_and_outputs_beta():
    blk = optimal_pitch_reference()
    for lam in (8.0, 10.0):
        np.testing.assert_allclose(blk.output(0, [], [lam])[0],
                                   optimal_pitch(lam))


@pytest.mark.parametrize("lam, rng, match", [
    (0.0, (0, 2), "lam must be positive"),
    (np.nan, (0, 2), "lam"),
    (8.0, (2, 0), "beta_range must be"),
    (8.0, (-1, 2), "beta_range must be"),
])
def test_optimal_pitch_bad_input(lam, rng, match):
    with pytest.raises(ValueError, match=match):
        optimal_pitch(lam, beta_range=rng)


def test_block_range_within_pitch_limits():
    with pytest.raises(ValueError, match="must lie within the pitch limits"):
        optimal_pitch_reference(beta_range=(-0.5, 2.0))


def test_low_wind_run_with_optimal_pitch():
    from windctl.studies.scenarios import run_scenario
    r = run_scenario("low-wind", "pi", duration=30, low_wind_pitch="optimal")
    beta, lam = r.signal("beta"), r.signal("lambda")
    assert 0.0 <= beta.min() and beta.max() <= 2.0
    # the applied pitch is the best pitch at the λ the turbine output
    k = np.argmax(beta)
    np.testing.assert_allclose(beta[k], optimal_pitch(lam[k]), atol=1e-9)
    assert beta.max() > 0.5       # it does move when λ runs high


@pytest.mark.parametrize("field, value", [("low_wind_pitch", "max"),
                                          ("fault_wind", "gusty"),
                                          ("ip_signs", "flipped")])
def test_new_options_refuse_unknown_values(field, value):
    from windctl.studies.scenarios import ScenarioOptions
    with pytest.raises(ValueError, match=f"{field}"):
        ScenarioOptions(**{field: value})


def test_constant_fault_wind_and_literal_signs():
    from windctl.studies.scenarios import run_scenario, paper_ip_params, \
        ScenarioOptions
    r = run_scenario("fault-bias", "pi", duration=20, fault_time=10,
                     fault_wind="constant")
    np.testing.assert_array_equal(r.signal("v"), 16.0)
    lit = paper_ip_params("low-wind", ScenarioOptions(ip_signs="literal"))
    assert (lit["torque"].K_P, lit["torque"].alpha) == (-0.45, 5e-7)
    lit = paper_ip_params("high-wind", ScenarioOptions(ip_signs="literal"))
    assert (lit["pitch"].K_P, lit["pitch"].alpha) == (-4.0, 1.0)
    assert (lit["torque"].K_P, lit["torque"].alpha) == (3.0, 1000.0)
