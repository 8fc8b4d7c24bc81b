"""Tests of windctl.analysis.stats against independent computations."""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

pd = pytest.importorskip("pandas")
scipy_stats = pytest.importorskip("scipy.stats")

from windctl.analysis.stats import (annual_energy, paired_differences, summarize,
                           wind_distribution, HOURS_PER_YEAR)


def _runs(seed=0, n_seeds=8, winds=(6.0, 10.0), shift=-0.05):
    """Two controllers on the same seeds: 'ip' = 'pi' + shift + small noise."""
    rng = np.random.default_rng(seed)
    rows = []
    for v in winds:
        for s in range(n_seeds):
            common = rng.normal(1.0, 0.3)            # what the seed does
            rows.append(dict(wind=v, seed=s, controller="pi",
                             omega_mae=common, pe_mean_kw=40 * v))
            rows.append(dict(wind=v, seed=s, controller="ip",
                             omega_mae=common + shift + rng.normal(0, 0.01),
                             pe_mean_kw=40 * v + 1))
    return pd.DataFrame(rows)


def test_summarize_matches_scipy_t_interval():
    df = _runs()
    s = summarize(df, ["omega_mae"])
    for (v, c), g in df.groupby(["wind", "controller"]):
        row = s[(s.wind == v) & (s.controller == c)].iloc[0]
        x = g["omega_mae"].to_numpy()
        lo, hi = scipy_stats.t.interval(0.95, x.size - 1, loc=x.mean(),
                                        scale=scipy_stats.sem(x))
        assert_allclose([row["mean"], row.ci_low, row.ci_high],
                        [x.mean(), lo, hi], rtol=1e-12)
        assert row.n == x.size and row.n_failed == 0


def test_summarize_leaves_out_failed_runs():
    df = _runs(n_seeds=3)
    df["error"] = ""
    df.loc[0, "error"] = "ModelDomainError: omega"
    df.loc[0, "omega_mae"] = np.nan
    s = summarize(df, "omega_mae")
    row = s[(s.wind == 6.0) & (s.controller == "pi")].iloc[0]
    assert (row.n, row.n_failed) == (2, 1)


def test_single_run_has_no_interval():
    df = pd.DataFrame(dict(wind=[8.0], controller=["ip"], omega_mae=[1.0]))
    row = summarize(df, "omega_mae").iloc[0]
    assert row["mean"] == 1.0 and math.isnan(row.ci_low)


def test_paired_difference_resolves_a_shift_that_means_cannot():
    df = _runs(shift=-0.05)
    d = paired_differences(df, "omega_mae", baseline="pi")
    assert set(d.controller) == {"ip"} and len(d) == 2
    for _, row in d.iterrows():
        assert row.n_pairs == 8
        assert row.ci_low < -0.05 < row.ci_high
        assert row.ci_high < 0 and row.p_value < 1e-6      # resolved
    # the unpaired intervals of the two means overlap: pairing matters
    s = summarize(df, "omega_mae")
    a = s[(s.wind == 6.0) & (s.controller == "ip")].iloc[0]
    b = s[(s.wind == 6.0) & (s.controller == "pi")].iloc[0]
    assert a.ci_high > b.ci_low


def test_paired_difference_equals_scipy_ttest_rel():
    df = _runs(seed=3)
    d = paired_differences(df, "omega_mae", baseline="pi")
    g = df[df.wind == 10.0]
    x = g[g.controller == "ip"].sort_values("seed")["omega_mae"].to_numpy()
    y = g[g.controller == "pi"].sort_values("seed")["omega_mae"].to_numpy()
    row = d[d.wind == 10.0].iloc[0]
    assert_allclose(row.mean_diff, np.mean(x - y), rtol=1e-12)
    assert_allclose(row.p_value, scipy_stats.ttest_rel(x, y).pvalue,
                    rtol=1e-10)
    assert_allclose(row.relative, np.mean(x - y) / np.mean(y), rtol=1e-12)


@pytest.mark.parametrize("kwargs, match", [
    (dict(metric="nope", baseline="pi"), "no column"),
    (dict(metric="omega_mae", baseline="baseline"), "baseline 'baseline'"),
    (dict(metric="omega_mae", baseline="pi", confidence=1.5),
     "confidence must be in"),
])
def test_paired_differences_bad_input(kwargs, match):
    with pytest.raises(ValueError, match=match):
        paired_differences(_runs(n_seeds=2), **kwargs)


def test_paired_differences_refuses_duplicate_seeds():
    df = _runs(n_seeds=2)
    df = pd.concat([df, df.iloc[[0]]])
    with pytest.raises(ValueError, match="appears twice"):
        paired_differences(df, "omega_mae", baseline="pi")


def test_summarize_refuses_non_frame():
    with pytest.raises(TypeError, match="DataFrame"):
        summarize({"wind": [1]}, "x")


@pytest.mark.parametrize("v_mean", [7.5, 8.5, 10.0])
def test_rayleigh_has_the_requested_mean(v_mean):
    # mean = ∫ (1 − F) dv, by the trapezoidal rule on a fine grid
    v = np.linspace(0, 12 * v_mean, 200001)
    mean = np.trapezoid(1 - wind_distribution(v, v_mean), v)
    assert_allclose(mean, v_mean, rtol=1e-8)


def test_weibull_k2_is_rayleigh_and_other_k_keeps_the_mean():
    v = np.linspace(0, 30, 7)
    assert_allclose(wind_distribution(v, 8.0, "weibull", k=2.0),
                    wind_distribution(v, 8.0))
    grid = np.linspace(0, 200, 400001)
    mean = np.trapezoid(1 - wind_distribution(grid, 8.0, "weibull", 1.6),
                        grid)
    assert_allclose(mean, 8.0, rtol=1e-7)


def test_annual_energy_of_constant_power_is_power_times_hours():
    # P = 1000 kW at every wind: AEP = 1 MW × 8760 h × P(bins)
    winds = np.arange(4.0, 26.0, 2.0)
    s = pd.DataFrame(dict(controller="x", metric="pe_mean_kw", wind=winds,
                          mean=1000.0, ci_low=1000.0, ci_high=1000.0))
    a = annual_energy(s, v_mean=8.5, cut_in=3.0, cut_out=25.0).iloc[0]
    F = wind_distribution(np.array([3.0, 25.0]), 8.5)
    assert_allclose(a.aep_mwh, HOURS_PER_YEAR * (F[1] - F[0]), rtol=1e-12)
    assert a.ci_low == a.ci_high == a.aep_mwh


def test_annual_energy_converges_to_the_integral():
    # P(v) = v^3 kW on a fine grid → 8760 ∫ v^3 f(v) dv / 1000 MWh
    winds = np.arange(0.05, 40.0, 0.1)
    s = pd.DataFrame(dict(controller="x", metric="pe_mean_kw", wind=winds,
                          mean=winds ** 3, ci_low=winds ** 3,
                          ci_high=winds ** 3))
    a = annual_energy(s, v_mean=8.0).iloc[0]
    c = 8.0 / math.gamma(1.5)
    exact = HOURS_PER_YEAR / 1e3 * c ** 3 * math.gamma(2.5)  # E[v^3]
    assert_allclose(a.aep_mwh, exact, rtol=1e-3)


def test_annual_energy_refuses_mismatched_winds():
    s = pd.DataFrame(dict(controller=["a", "a", "b"], metric="pe_mean_kw",
                          wind=[4.0, 6.0, 4.0], mean=1.0, ci_low=1.0,
                          ci_high=1.0))
    with pytest.raises(ValueError, match="other wind speeds"):
        annual_energy(s, v_mean=8.5)


@pytest.mark.parametrize("v_mean, kind, match", [
    (0.0, "rayleigh", "v_mean must be positive"),
    (float("nan"), "rayleigh", "v_mean must be finite"),
    (8.0, "gamma", "unknown distribution 'gamma'"),
])
def test_wind_distribution_bad_input(v_mean, kind, match):
    with pytest.raises(ValueError, match=match):
        wind_distribution(5.0, v_mean, kind)


def test_relative_difference_of_a_zero_baseline_is_nan():
    # a baseline error that is zero to round-off (1e-13) has no relative
    df = pd.DataFrame({"wind": 16, "seed": [0, 1, 0, 1],
                       "controller": ["b", "b", "x", "x"],
                       "pe_mae_kw": [2e-13, 3e-13, 200.0, 230.0]})
    row = paired_differences(df, "pe_mae_kw", baseline="b").iloc[0]
    assert_allclose(row.mean_diff, 215.0, rtol=1e-12)
    assert math.isnan(row.relative)
