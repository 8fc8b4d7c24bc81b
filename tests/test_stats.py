"""Tests of windctl.analysis.stats against independent computations."""

import math

import warnings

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


def test_differences_equal_to_round_off_give_the_t_test_without_a_warning():
    """Differences of 3 apart by 2 ulp (two controllers apart by a
    constant): scipy's ttest_rel warns of catastrophic cancellation; the
    test on the differences is the closed form t = mean / (s / sqrt(n)),
    and says nothing."""
    x = np.array([10.0, 11.0, 12.0])
    y = x - np.array([3.0, 3.0 + 2 * np.finfo(float).eps * 2, 3.0])
    assert np.ptp(x - y) > 0
    with pytest.warns(RuntimeWarning, match="catastrophic cancellation"):
        scipy_stats.ttest_rel(x, y)
    df = pd.DataFrame({"wind": 10.0, "seed": [0, 1, 2, 0, 1, 2],
                       "controller": ["ip"] * 3 + ["pi"] * 3,
                       "omega_mae": np.concatenate([x, y])})
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        row = paired_differences(df, "omega_mae", baseline="pi").iloc[0]
    d = x - y
    t = np.mean(d) / (np.std(d, ddof=1) / np.sqrt(3))
    assert_allclose(row.p_value, 2 * scipy_stats.t.sf(t, 2), rtol=1e-9)
    assert row.p_value < 1e-10 and row.resolved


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


# --- failures, exact tests, AEP over seeds, practical significance -------

from windctl.analysis.stats import (annual_energy_over_seeds,  # noqa: E402
                                    failure_rates, mcnemar_exact,
                                    paired_failures, PRACTICAL_THRESHOLD)


def _failing(n=20, k=4, wind=16.0, controller="pi"):
    return pd.DataFrame({"wind": wind, "controller": controller,
                         "seed": range(n),
                         "error": [None] * (n - k) + ["stall"] * k})


@pytest.mark.parametrize("n, k", [(20, 0), (20, 4), (20, 20), (1, 1),
                                  (6, 3)])
def test_failure_rate_is_clopper_pearson(n, k):
    r = failure_rates(_failing(n, k)).iloc[0]
    assert (r.n_runs, r.n_failed) == (n, k)
    # Clopper-Pearson by hand: beta quantiles
    lo = 0.0 if k == 0 else scipy_stats.beta.ppf(0.025, k, n - k + 1)
    hi = 1.0 if k == n else scipy_stats.beta.ppf(0.975, k + 1, n - k)
    assert_allclose([r.rate, r.ci_low, r.ci_high], [k / n, lo, hi],
                    rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("b, c", [(0, 0), (2, 0), (4, 1), (0, 7), (3, 3)])
def test_mcnemar_is_the_binomial_test_of_the_discordant_pairs(b, c):
    a = np.array([True] * b + [False] * c + [True, False, False])
    z = np.array([False] * b + [True] * c + [True, False, False])
    got = mcnemar_exact(a, z)
    # two-sided exact p by hand: 2 * P(X <= min(b, c)), X ~ Bin(b + c, 1/2)
    m = b + c
    p = 1.0 if m == 0 else min(1.0, 2 * sum(math.comb(m, i) for i in
                                           range(min(b, c) + 1)) / 2 ** m)
    assert got[:2] == (b, c)
    assert_allclose(got[2], p, rtol=1e-12)


@pytest.mark.parametrize("a, z, error, match", [
    ([1, 0], [True, False], TypeError, "failed must be booleans"),
    ([True], [True, False], ValueError, "must pair up, got 1 and 2"),
])
def test_mcnemar_bad_input(a, z, error, match):
    with pytest.raises(error, match=match):
        mcnemar_exact(a, z)


def test_paired_failures_count_the_seeds():
    pi, ip = _failing(6, 3), _failing(6, 0, controller="ip")
    d = paired_failures(pd.concat([pi, ip]), "pi").iloc[0]
    assert (d.n_pairs, d.both_failed, d.only_controller_failed,
            d.only_baseline_failed) == (6, 0, 0, 3)
    assert_allclose(d.p_value, 0.25)     # 2 / 2**3
    with pytest.raises(ValueError, match="baseline 'pj' is not in"):
        paired_failures(pi, "pj")


def test_nonfinite_metric_of_a_run_without_error_is_a_failure():
    df = _runs(n_seeds=4)
    df["error"] = None
    i = df.index[(df.wind == 6.0) & (df.controller == "ip")]
    df.loc[i[0], "omega_mae"] = np.nan
    df.loc[i[1], "omega_mae"] = np.inf
    df["pe_mae_kw"] = np.nan            # a metric no run has: not measured
    s = summarize(df, ["omega_mae", "pe_mae_kw"])
    row = s.query("wind == 6.0 and controller == 'ip' and "
                  "metric == 'omega_mae'").iloc[0]
    assert (row.n, row.n_failed, row.n_nonfinite) == (2, 2, 2)
    assert np.isfinite(row["mean"])
    na = s.query("metric == 'pe_mae_kw'")
    assert (na["n"] == 0).all() and (na["n_failed"] == 0).all()
    d = paired_differences(df, "omega_mae", "pi").query("wind == 6.0")
    assert int(d["n_pairs"].iloc[0]) == 2
    assert np.isfinite(d["mean_diff"].iloc[0])


def test_intervals_below_two_runs_are_nan_not_numbers():
    df = _runs(n_seeds=1)
    s = summarize(df, "omega_mae")
    assert s["ci_low"].isna().all()
    d = paired_differences(df, "omega_mae", "pi")
    assert d["ci_low"].isna().all() and not d["resolved"].any()


@pytest.mark.parametrize("shift, threshold, resolved, practical", [
    (-0.05, 0.01, True, True),        # 5 % of a mean of 1: practical
    (-0.05, 0.10, True, False),       # resolved but below 10 %
    (-0.002, 0.01, True, False),      # 0.2 %: resolved, not practical
    (0.0, 0.01, False, False),
])
def test_practical_significance(shift, threshold, resolved, practical):
    df = _runs(n_seeds=30, shift=shift)
    df.loc[df.controller == "ip", "omega_mae"] = (
        df.loc[df.controller == "pi", "omega_mae"].to_numpy() + shift
        + np.tile([1e-4, -1e-4], 30))
    d = paired_differences(df, "omega_mae", "pi",
                           practical_threshold=threshold).iloc[0]
    base = df[(df.wind == 6.0) & (df.controller == "pi")]["omega_mae"]
    assert_allclose(d.threshold, threshold * abs(base.mean()), rtol=1e-12)
    assert (bool(d.resolved), bool(d.practical)) == (resolved, practical)
    assert PRACTICAL_THRESHOLD == 0.01


@pytest.mark.parametrize("value, error, match", [
    (-0.01, ValueError, "practical_threshold must be non-negative"),
    (math.nan, ValueError, "practical_threshold must be finite"),
    ("1%", TypeError, "practical_threshold must be a real number"),
    (True, TypeError, "practical_threshold must be a real number"),
])
def test_practical_threshold_bad_input(value, error, match):
    with pytest.raises(error, match=match):
        paired_differences(_runs(), "omega_mae", "pi",
                           practical_threshold=value)


def test_aep_over_seeds_is_the_t_interval_of_per_seed_aep():
    df = _runs(n_seeds=8, winds=(6.0, 10.0, 14.0))
    rng = np.random.default_rng(3)
    common = rng.normal(0, 20, 8)          # bins fully correlated per seed
    for v in (6.0, 10.0, 14.0):
        for c in ("ip", "pi"):
            m = (df.wind == v) & (df.controller == c)
            df.loc[m, "pe_mean_kw"] = 30 * v + common
    a = annual_energy_over_seeds(df, v_mean=8.5).set_index("controller")
    # by hand: bins [4, 8], [8, 12], [12, 16] of a Rayleigh, V_ave = 8.5
    F = wind_distribution(np.array([4.0, 8.0, 12.0, 16.0]), 8.5)
    w = HOURS_PER_YEAR * np.diff(F) / 1e3
    per_seed = sum(w[i] * (30 * v + common)
                   for i, v in enumerate((6.0, 10.0, 14.0)))
    lo, hi = scipy_stats.t.interval(0.95, 7, loc=per_seed.mean(),
                                    scale=scipy_stats.sem(per_seed))
    assert_allclose(a.loc["pi", ["aep_mwh", "ci_low", "ci_high"]],
                    [per_seed.mean(), lo, hi], rtol=1e-12)
    assert a.loc["pi", "n_seeds"] == 8
    # the independent-bins interval of the same runs is narrower here
    s = summarize(df, "pe_mean_kw")
    ind = annual_energy(s, v_mean=8.5).set_index("controller")
    assert_allclose(ind.loc["pi", "aep_mwh"], per_seed.mean(), rtol=1e-12)
    assert (ind.loc["pi", "ci_high"] - ind.loc["pi", "aep_mwh"]
            < 0.8 * (hi - per_seed.mean()))


def test_aep_over_seeds_leaves_out_a_seed_that_failed():
    df = _runs(n_seeds=4)
    df["error"] = None
    df.loc[(df.wind == 10.0) & (df.seed == 2) & (df.controller == "ip"),
           "error"] = "stall"
    a = annual_energy_over_seeds(df, v_mean=8.5).set_index("controller")
    assert (a.loc["ip", "n_seeds"], a.loc["ip", "n_seeds_left_out"]) == (3, 1)
    assert a.loc["pi", "n_seeds"] == 4
    with pytest.raises(ValueError, match="other wind speeds"):
        annual_energy_over_seeds(df[~((df.controller == "ip")
                                      & (df.wind == 10.0))], v_mean=8.5)
