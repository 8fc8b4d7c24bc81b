"""Statistics of many runs: confidence intervals, paired differences and
annual energy.

A controller comparison an engineer can quote is made over many turbulent
seeds at each mean wind speed.  These functions turn the tidy table of a
Monte Carlo comparison (one row per run: ``wind``, ``seed``,
``controller`` and the run's metrics) into

* :func:`summarize` — per wind speed and controller, the mean of a metric
  with its two-sided confidence interval (Student's t on the seeds: the
  runs of one group are independent, their mean is asymptotically normal
  and t is exact for normal data);
* :func:`paired_differences` — the difference of a metric between two
  controllers **run on the same seeds** (so the turbulence each one saw is
  the same), with its confidence interval and the paired t-test p-value:
  pairing removes the seed-to-seed variance that both controllers share,
  so it resolves much smaller differences than comparing two means;
* :func:`annual_energy` — the annual energy production (AEP) from the
  mean power per wind speed weighted by a Rayleigh or Weibull distribution
  of the hub-height wind (IEC 61400-1: Rayleigh with the class's annual
  mean V_ave), with a confidence interval propagated from the per-wind
  intervals (valid only when the wind bins are independent);
* :func:`annual_energy_over_seeds` — the AEP of each seed (its runs at
  every wind weighted by the bins' probabilities) and a t interval over
  the seeds: it holds whatever the correlation between the wind bins;
* :func:`failure_rates` — per group the fraction of failed runs with its
  exact (Clopper–Pearson) binomial interval;
* :func:`paired_failures` — failures of two controllers on the same seeds
  compared by the exact McNemar test (:func:`mcnemar_exact`, a binomial
  test on the discordant pairs).

A run is *failed* when its ``error`` column holds a message.  A metric
that is NaN or ±inf in a run without error is counted as a failure of
that metric, unless no run of the group has it at all (a metric the loop
does not measure, e.g. the P_e error of the low-wind loop).

pandas is needed (``pip install "windctl[pandas]"``); it is imported
when a function is called.
"""

import math

import numpy as np

from .._checks import check_positive

__all__ = ["summarize", "paired_differences", "annual_energy",
           "annual_energy_over_seeds", "failure_rates", "mcnemar_exact",
           "paired_failures", "failed_mask", "wind_distribution",
           "HOURS_PER_YEAR", "PRACTICAL_THRESHOLD"]

#: Hours in a (365-day) year, as IEC 61400-12-1 uses for the AEP.
HOURS_PER_YEAR = 8760.0

#: Default practical-significance threshold of :func:`paired_differences`:
#: a difference counts only when it exceeds 1 % of the baseline's mean.
#: A one-mass model with a fitted C_p surface and a turbulence model does
#: not predict power or tracking to better than a few per cent (the
#: standard uncertainty of a measured power curve, IEC 61400-12-1, is of
#: that order), so a smaller difference, however well resolved over the
#: seeds, says nothing about a real turbine.
PRACTICAL_THRESHOLD = 0.01


def _pandas():
    try:
        import pandas as pd
    except ImportError:      # pragma: no cover - pandas is in the test extra
        raise ImportError('windctl.analysis.stats needs pandas: pip install '
                          '"windctl[pandas]"') from None
    return pd


def _check_frame(df, columns):
    pd = _pandas()
    if not isinstance(df, pd.DataFrame):
        raise TypeError(f"expected a pandas DataFrame, got "
                        f"{type(df).__name__}")
    missing = [c for c in columns if c not in df.columns]
    if missing:
        raise ValueError(f"the table has no column(s) {missing}; it has "
                         + ", ".join(map(str, df.columns)))


def _confidence(confidence):
    c = check_positive("confidence", confidence)
    if not c < 1:
        raise ValueError(f"confidence must be in (0, 1), got {c!r}")
    return c


def _t_half_width(std, n, confidence):
    """Half width of the t interval of a mean (NaN for n < 2)."""
    from scipy.stats import t as student_t
    n = np.asarray(n, dtype=float)
    with np.errstate(invalid="ignore", divide="ignore"):
        q = student_t.ppf(0.5 + confidence / 2, n - 1)
        return np.where(n >= 2, q * np.asarray(std, float) / np.sqrt(n),
                        np.nan)


def summarize(df, metrics, by=("wind", "controller"), confidence=0.95):
    """Mean of each metric by group, with its confidence interval.

    Parameters
    ----------
    df : pandas.DataFrame
        One row per run.  Rows with a non-empty ``error`` column (failed
        runs) are left out and counted in ``n_failed``; so are NaN or
        ±inf values of a metric the group's other runs have (counted in
        ``n_failed`` and ``n_nonfinite``).
    metrics : str or sequence of str
        Metric columns to summarise.
    by : sequence of str
        Grouping columns (default ``("wind", "controller")``).
    confidence : float
        Two-sided confidence level (default 0.95).

    Returns
    -------
    summary : pandas.DataFrame
        One row per group and metric: the group columns, ``metric``,
        ``n`` (runs in the mean), ``n_failed`` (runs with an error or a
        non-finite value), ``n_nonfinite`` (of those, runs without error
        whose value is NaN or ±inf), ``mean``, ``std`` (sample standard
        deviation, ddof = 1), ``ci_low``, ``ci_high`` (NaN if n < 2: no
        interval from fewer than two runs).

    Raises
    ------
    ValueError
        If a column is missing or `confidence` is not in (0, 1).

    Examples
    --------
    >>> import pandas as pd
    >>> df = pd.DataFrame({"wind": [8, 8, 8], "controller": "ip",
    ...                    "omega_mae": [1.0, 2.0, 3.0]})
    >>> s = windctl.analysis.stats.summarize(df, "omega_mae")
    >>> float(s["mean"][0]), round(float(s["ci_high"][0]), 4)
    (2.0, 4.4841)
    """
    pd = _pandas()
    metrics = [metrics] if isinstance(metrics, str) else list(metrics)
    by = [by] if isinstance(by, str) else list(by)
    _check_frame(df, by + metrics)
    conf = _confidence(confidence)
    df = _bare(df, by + metrics)
    failed = failed_mask(df)
    rows = []
    for keys, group in df.groupby(by, sort=True):
        keys = keys if isinstance(keys, tuple) else (keys,)
        ok = group[~failed.loc[group.index]]
        for metric in metrics:
            x = ok[metric].astype(float).to_numpy()
            finite = np.isfinite(x)
            # a metric no run of the group has is not measured there
            applicable = bool(finite.any() or np.isinf(x).any())
            bad = int((~finite).sum()) if applicable else 0
            x = x[finite]
            n = x.size
            mean = float(np.mean(x)) if n else math.nan
            std = float(np.std(x, ddof=1)) if n >= 2 else math.nan
            h = float(_t_half_width(std, n, conf))
            rows.append({**dict(zip(by, keys)), "metric": metric, "n": n,
                         "n_failed": int(len(group) - len(ok)) + bad,
                         "n_nonfinite": bad,
                         "mean": mean, "std": std,
                         "ci_low": mean - h, "ci_high": mean + h})
    out = pd.DataFrame(rows)
    out.attrs["confidence"] = conf
    return out


def _bare(df, columns):
    """The `columns` of `df` (and ``error`` if it has one) without the
    table's attrs: pandas deep-copies attrs at every operation, which on a
    comparison's table (its units map) costs more than the statistics."""
    cols = list(dict.fromkeys(columns))
    out = df[cols + (["error"] if "error" in df.columns
                     and "error" not in cols else [])]
    out.attrs = {}
    return out


def failed_mask(df):
    """Boolean Series: the rows of `df` whose ``error`` holds a message.

    None, NaN and ``""`` mean no error; a table without an ``error``
    column has no failed run.

    Examples
    --------
    >>> import pandas as pd
    >>> df = pd.DataFrame({"error": [None, "ModelDomainError: omega", ""]})
    >>> windctl.analysis.stats.failed_mask(df).tolist()
    [False, True, False]
    """
    pd = _pandas()
    if "error" not in df.columns:
        return pd.Series(False, index=df.index)
    e = df["error"]
    return e.notna() & (e.astype(str) != "")


def paired_differences(df, metric, baseline, by="wind", pair_on="seed",
                       controller_column="controller", confidence=0.95,
                       practical_threshold=PRACTICAL_THRESHOLD):
    """Difference of `metric` between each controller and `baseline`,
    paired on the same seeds.

    For each group of `by` and each controller c ≠ `baseline`, the
    differences d_s = metric(c, s) − metric(baseline, s) over the seeds s
    that both ran without error and with a finite value.

    A difference is *resolved* when its confidence interval excludes 0,
    and *practical* when it is resolved and its size |mean_diff| exceeds
    ``practical_threshold`` × |baseline's mean| (default
    :data:`PRACTICAL_THRESHOLD`, 1 %: a model of this fidelity cannot
    tell smaller differences from its own error).  Where the baseline's
    mean is 0 the threshold is 0.

    Parameters
    ----------
    df : pandas.DataFrame
        One row per run, with the columns `by`, `pair_on`,
        `controller_column` and `metric`.
    metric : str
        Metric column.
    baseline : str
        Controller the others are compared with.
    by : str or sequence of str
        Grouping columns (default ``"wind"``).
    pair_on : str
        Column that pairs runs (default ``"seed"``).
    controller_column : str
        Column naming the controller (default ``"controller"``).
    confidence : float
        Two-sided confidence level (default 0.95).
    practical_threshold : float
        Smallest difference that counts, as a fraction of the baseline's
        mean (>= 0; default 0.01).

    Returns
    -------
    diffs : pandas.DataFrame
        One row per group and controller: the group columns,
        ``controller``, ``baseline``, ``metric``, ``n_pairs``,
        ``mean_diff``, ``ci_low``, ``ci_high`` (NaN below two pairs),
        ``relative`` (mean_diff over the baseline's mean; NaN where that
        mean is zero to round-off), ``p_value`` (two-sided paired t-test;
        NaN below two pairs or when every difference is equal),
        ``threshold`` (the practical threshold in the metric's unit),
        ``resolved`` and ``practical`` (bools, see above).

    Raises
    ------
    ValueError
        If a column is missing, `baseline` is not in the table, a seed
        appears twice for one controller in a group, or
        `practical_threshold` is negative or NaN.
    TypeError
        If `practical_threshold` is not a real number.

    Examples
    --------
    >>> import pandas as pd
    >>> df = pd.DataFrame({"wind": 8, "seed": [0, 1, 2, 0, 1, 2],
    ...     "controller": ["pi"] * 3 + ["ip"] * 3,
    ...     "omega_mae": [1.0, 2.0, 3.0, 0.9, 1.85, 2.9]})
    >>> d = windctl.analysis.stats.paired_differences(df, "omega_mae", "pi")
    >>> round(float(d["mean_diff"][0]), 6), int(d["n_pairs"][0])
    (-0.116667, 3)
    >>> bool(d["resolved"][0]), bool(d["practical"][0])   # 5.8 % > 1 %
    (True, True)
    """
    pd = _pandas()
    from scipy.stats import t as student_t
    by = [by] if isinstance(by, str) else list(by)
    _check_frame(df, by + [pair_on, controller_column, metric])
    conf = _confidence(confidence)
    threshold = check_positive("practical_threshold", practical_threshold,
                               allow_zero=True)
    if baseline not in set(df[controller_column]):
        raise ValueError(
            f"baseline {baseline!r} is not in the table; controllers: "
            + ", ".join(map(str, sorted(set(df[controller_column])))))
    df = _bare(df, by + [pair_on, controller_column, metric])
    ok = df[~failed_mask(df)].copy()
    ok[metric] = ok[metric].astype(float).where(
        np.isfinite(ok[metric].astype(float)))      # NaN/inf: no pair
    dup = ok.duplicated(by + [pair_on, controller_column])
    if dup.any():
        row = ok[dup].iloc[0]
        raise ValueError(
            f"{pair_on} = {row[pair_on]!r} appears twice for controller "
            f"{row[controller_column]!r} in one group: runs cannot be "
            "paired")
    wide = ok.pivot_table(index=by + [pair_on], columns=controller_column,
                          values=metric, aggfunc="first")
    rows = []
    columns = list(wide.columns)
    for keys, group in wide.groupby(level=list(range(len(by))), sort=True):
        keys = keys if isinstance(keys, tuple) else (keys,)
        values = group.to_numpy(dtype=float)        # seeds x controllers
        base = values[:, columns.index(baseline)]
        for i, c in enumerate(columns):
            if c == baseline:
                continue
            both = ~(np.isnan(values[:, i]) | np.isnan(base))
            d = values[both, i] - base[both]
            n = d.size
            mean = float(np.mean(d)) if n else math.nan
            std = float(np.std(d, ddof=1)) if n >= 2 else math.nan
            h = float(_t_half_width(std, n, conf))
            p = math.nan
            if n >= 2 and np.ptp(d) > 0:
                # the paired t test (scipy's ttest_rel) on the differences
                # themselves: differences equal but for round-off (two
                # controllers apart by a constant) lose nothing more
                p = float(2.0 * student_t.sf(abs(mean) / (std / math.sqrt(n)),
                                             n - 1))
            base_mean = float(np.mean(base[both])) if n else math.nan
            lo, hi = mean - h, mean + h
            resolved = bool(lo > 0 or hi < 0)       # False for NaN
            size = threshold * abs(base_mean)
            rows.append({**dict(zip(by, keys)), "controller": c,
                         "baseline": baseline, "metric": metric,
                         "n_pairs": n, "mean_diff": mean,
                         "ci_low": lo, "ci_high": hi,
                         "relative": _relative(mean, base_mean),
                         "p_value": p, "threshold": size,
                         "resolved": resolved,
                         "practical": bool(resolved and abs(mean) > size)})
    out = pd.DataFrame(rows)
    out.attrs["confidence"] = conf
    return out


def _relative(diff, base):
    """diff / base, or NaN where the baseline is zero to round-off against
    the difference (a relative change of a zero error means nothing)."""
    if not abs(base) > 1e-9 * abs(diff):
        return math.nan
    return diff / base


def wind_distribution(v, v_mean, kind="rayleigh", k=2.0):
    """Cumulative distribution F(v) of the hub-height wind speed.

    Parameters
    ----------
    v : array_like
        Wind speeds (m/s).
    v_mean : float
        Annual mean wind speed (m/s); IEC 61400-1: V_ave of the wind
        class (10, 8.5, 7.5 m/s for classes I, II, III).
    kind : str
        ``"rayleigh"`` (default, IEC 61400-1) or ``"weibull"``.
    k : float
        Weibull shape (default 2, which is the Rayleigh distribution).

    Returns
    -------
    F : ndarray
        P(V ≤ v) = 1 − exp(−(v/c)^k) with scale c = v_mean / Γ(1 + 1/k).

    Examples
    --------
    >>> float(windctl.analysis.stats.wind_distribution(10.0, 10.0))   # Rayleigh
    0.54406
    """
    v_mean = check_positive("v_mean", v_mean)
    if kind not in ("rayleigh", "weibull"):
        raise ValueError(f"unknown distribution {kind!r}; allowed: "
                         "'rayleigh', 'weibull'")
    k = 2.0 if kind == "rayleigh" else check_positive("k", k)
    c = v_mean / math.gamma(1 + 1 / k)
    v = np.clip(np.asarray(v, dtype=float), 0.0, None)
    return 1.0 - np.exp(-(v / c) ** k)


def _bin_weights(v, v_mean, kind, k, cut_in, cut_out):
    """MWh per kW of each wind bin (8760 h · Prob_i / 1000) and Prob_i."""
    if v.size >= 2:
        mid = (v[1:] + v[:-1]) / 2
        edges = np.concatenate(([v[0] - (mid[0] - v[0])], mid,
                                [v[-1] + (v[-1] - mid[-1])]))
    else:
        edges = np.array([v[0] - 0.5, v[0] + 0.5])
    if cut_in is not None:
        edges[0] = max(edges[0], cut_in)
    if cut_out is not None:
        edges[-1] = min(edges[-1], cut_out)
    edges = np.clip(edges, 0.0, None)
    F = wind_distribution(edges, v_mean, kind, k)
    prob = np.diff(F)
    return HOURS_PER_YEAR * prob / 1e3, prob


def annual_energy(summary, v_mean, kind="rayleigh", k=2.0,
                  power_metric="pe_mean_kw", by="controller",
                  wind_column="wind", cut_in=None, cut_out=None):
    """Annual energy production from the mean power at each wind speed.

    The simulated wind speeds v_1 < … < v_n are the centres of bins with
    edges half-way between them (the first and last bins extend by half a
    spacing, clipped to `cut_in` and `cut_out` when given); each bin's
    probability comes from :func:`wind_distribution`, and

        AEP = 8760 h · Σ_i P̄(v_i) · Prob(bin i).

    The interval propagates the per-bin intervals of the mean power
    assuming independent bins: half width = (Σ (8760 h · Prob_i ·
    h_i)²)^½, with h_i the half width of bin i's interval.  When the same
    seeds run at every wind and their records are correlated across the
    bins, use :func:`annual_energy_over_seeds` instead.

    Parameters
    ----------
    summary : pandas.DataFrame
        Output of :func:`summarize` holding `power_metric` (kW).
    v_mean : float
        Annual mean wind speed (m/s).
    kind, k
        As :func:`wind_distribution`.
    power_metric : str
        Metric with the mean power in kW (default ``"pe_mean_kw"``).
    by : str
        Column with one AEP per value (default ``"controller"``).
    wind_column : str
        Column with the wind speeds (default ``"wind"``).
    cut_in, cut_out : float, optional
        Operating range (m/s) the outer bins are clipped to.

    Returns
    -------
    aep : pandas.DataFrame
        One row per value of `by`: ``aep_mwh`` (MWh per year),
        ``ci_low``, ``ci_high``, ``capacity_hours`` of the bins covered
        (the probability mass of the bins × 8760 h), ``winds`` (number of
        wind speeds).

    Raises
    ------
    ValueError
        If `summary` has no rows of `power_metric`, or the groups do not
        share one set of wind speeds.

    Examples
    --------
    >>> import pandas as pd
    >>> s = pd.DataFrame({"controller": "ip", "metric": "pe_mean_kw",
    ...     "wind": [4.0, 6.0], "mean": [100.0, 300.0],
    ...     "ci_low": [90.0, 290.0], "ci_high": [110.0, 310.0]})
    >>> a = windctl.analysis.stats.annual_energy(s, v_mean=8.5)
    >>> round(float(a["aep_mwh"][0]), 1)
    586.7
    """
    _check_frame(summary, [by, wind_column, "metric", "mean", "ci_low",
                           "ci_high"])
    pd = _pandas()
    s = summary[summary["metric"] == power_metric]
    if s.empty:
        raise ValueError(f"the summary has no rows of {power_metric!r}")
    winds = None
    rows = []
    for key, group in s.groupby(by, sort=True):
        g = group.sort_values(wind_column)
        v = g[wind_column].to_numpy(dtype=float)
        if winds is None:
            winds = v
        elif v.shape != winds.shape or not np.allclose(v, winds):
            raise ValueError(f"{by} = {key!r} was run at other wind speeds "
                             "than the others: AEP is not comparable")
        weight, prob = _bin_weights(v, v_mean, kind, k, cut_in, cut_out)
        mean = g["mean"].to_numpy(dtype=float)
        half = (g["ci_high"] - g["ci_low"]).to_numpy(dtype=float) / 2
        aep = float(np.sum(weight * mean))
        h = float(np.sqrt(np.sum((weight * half) ** 2)))
        rows.append({by: key, "aep_mwh": aep, "ci_low": aep - h,
                     "ci_high": aep + h,
                     "capacity_hours": float(HOURS_PER_YEAR * prob.sum()),
                     "winds": int(v.size)})
    return pd.DataFrame(rows)


def annual_energy_over_seeds(df, v_mean, power_column="pe_mean_kw",
                             by="controller", pair_on="seed",
                             wind_column="wind", kind="rayleigh", k=2.0,
                             cut_in=None, cut_out=None, confidence=0.95):
    """Annual energy production of each seed, and its mean with a t
    interval over the seeds.

    For each seed s that has a finite `power_column` at every wind of its
    group, AEP_s = Σ_i w_i P_{s,i} with the bin weights w_i of
    :func:`annual_energy` (8760 h · Prob_i); the AEP is the mean of the
    AEP_s and its interval the Student-t interval of that mean.  The
    interval needs no assumption about the correlation between the wind
    bins (a seed's runs at different winds may share turbulence or
    controller behaviour): the seeds are the independent replicates.

    Parameters
    ----------
    df : pandas.DataFrame
        One row per run with `by`, `pair_on`, `wind_column` and
        `power_column` (kW).  Rows with an error are left out, so a seed
        that failed somewhere is not in its group's AEP unless the caller
        has filled its power (e.g. with the energy it produced).
    v_mean : float
        Annual mean wind speed (m/s).
    power_column : str
        Mean power per run (kW), default ``"pe_mean_kw"``.
    by, pair_on, wind_column : str
        Group column (one AEP per value), seed column, wind column.
    kind, k, cut_in, cut_out
        As :func:`annual_energy`.
    confidence : float
        Two-sided confidence level (default 0.95).

    Returns
    -------
    aep : pandas.DataFrame
        One row per group: ``aep_mwh`` (mean of the per-seed AEPs, MWh per
        year), ``ci_low``, ``ci_high`` (NaN below two seeds), ``std`` (of
        the per-seed AEPs), ``n_seeds`` (seeds with every wind),
        ``n_seeds_left_out``, ``capacity_hours``, ``winds``.

    Raises
    ------
    ValueError
        If a column is missing, `confidence` is not in (0, 1), or the
        groups do not share one set of wind speeds.

    Examples
    --------
    >>> import pandas as pd
    >>> df = pd.DataFrame({"controller": "ip", "seed": [0, 0, 1, 1],
    ...     "wind": [4.0, 6.0, 4.0, 6.0],
    ...     "pe_mean_kw": [90.0, 290.0, 110.0, 310.0]})
    >>> a = windctl.analysis.stats.annual_energy_over_seeds(df, v_mean=8.5)
    >>> round(float(a["aep_mwh"][0]), 1), int(a["n_seeds"][0])
    (586.7, 2)
    """
    pd = _pandas()
    _check_frame(df, [by, pair_on, wind_column, power_column])
    conf = _confidence(confidence)
    ok = df[~failed_mask(df)]
    winds = None
    rows = []
    for key, group in df.groupby(by, sort=True):
        v = np.unique(group[wind_column].to_numpy(dtype=float))
        if winds is None:
            winds = v
        elif v.shape != winds.shape or not np.allclose(v, winds):
            raise ValueError(f"{by} = {key!r} was run at other wind speeds "
                             "than the others: AEP is not comparable")
        weight, prob = _bin_weights(v, v_mean, kind, k, cut_in, cut_out)
        g = ok[ok[by] == key]
        wide = g.pivot_table(index=pair_on, columns=wind_column,
                             values=power_column, aggfunc="first")
        wide = wide.reindex(columns=v).astype(float)
        wide = wide.where(np.isfinite(wide))
        seeds_all = pd.unique(group[pair_on])
        complete = wide.dropna()
        per_seed = complete.to_numpy() @ weight
        n = per_seed.size
        mean = float(np.mean(per_seed)) if n else math.nan
        std = float(np.std(per_seed, ddof=1)) if n >= 2 else math.nan
        h = float(_t_half_width(std, n, conf))
        rows.append({by: key, "aep_mwh": mean, "ci_low": mean - h,
                     "ci_high": mean + h, "std": std, "n_seeds": n,
                     "n_seeds_left_out": int(len(seeds_all) - n),
                     "capacity_hours": float(HOURS_PER_YEAR * prob.sum()),
                     "winds": int(v.size)})
    out = pd.DataFrame(rows)
    out.attrs["confidence"] = conf
    return out


def failure_rates(df, by=("wind", "controller"), confidence=0.95):
    """Fraction of failed runs by group, with its exact binomial interval.

    The interval is the Clopper–Pearson interval of k failures in n runs
    (:meth:`scipy.stats.binomtest(k, n).proportion_ci
    <scipy.stats._result_classes.BinomTestResult.proportion_ci>` with
    ``method="exact"``): it holds its level for any n, also for k = 0 or
    k = n where a normal interval collapses.

    Parameters
    ----------
    df : pandas.DataFrame
        One row per run, with the `by` columns (and ``error``: a row with
        a message is a failed run).
    by : str or sequence of str
        Grouping columns (default ``("wind", "controller")``).
    confidence : float
        Two-sided confidence level (default 0.95).

    Returns
    -------
    rates : pandas.DataFrame
        One row per group: the group columns, ``n_runs``, ``n_failed``,
        ``rate`` (n_failed / n_runs), ``ci_low``, ``ci_high``.

    Raises
    ------
    ValueError
        If a column is missing or `confidence` is not in (0, 1).

    Examples
    --------
    >>> import pandas as pd
    >>> df = pd.DataFrame({"wind": 16.0, "controller": "pi",
    ...                    "error": [None] * 16 + ["ModelDomainError"] * 4})
    >>> r = windctl.analysis.stats.failure_rates(df).iloc[0]
    >>> float(r["rate"]), round(float(r["ci_low"]), 4), round(float(r["ci_high"]), 4)
    (0.2, 0.0573, 0.4366)
    """
    pd = _pandas()
    from scipy.stats import binomtest
    by = [by] if isinstance(by, str) else list(by)
    _check_frame(df, by)
    conf = _confidence(confidence)
    df = _bare(df, by)
    failed = failed_mask(df)
    rows = []
    for keys, group in df.groupby(by, sort=True):
        keys = keys if isinstance(keys, tuple) else (keys,)
        n = int(len(group))
        k = int(failed.loc[group.index].sum())
        ci = binomtest(k, n).proportion_ci(confidence_level=conf,
                                           method="exact")
        rows.append({**dict(zip(by, keys)), "n_runs": n, "n_failed": k,
                     "rate": k / n, "ci_low": float(ci.low),
                     "ci_high": float(ci.high)})
    out = pd.DataFrame(rows)
    out.attrs["confidence"] = conf
    return out


def mcnemar_exact(failed, failed_baseline):
    """Exact McNemar test of paired failures.

    Of n pairs (the same seed run by two controllers), only the discordant
    ones tell the controllers apart: b pairs where only the first failed,
    c where only the baseline failed.  Under the hypothesis that both fail
    equally often, b ~ Binomial(b + c, ½); the p-value is the two-sided
    exact binomial test (:func:`scipy.stats.binomtest`), 1 when no pair is
    discordant.

    Parameters
    ----------
    failed, failed_baseline : array_like of bool
        Per pair, whether the controller and the baseline failed.

    Returns
    -------
    b, c : int
        Pairs where only the controller / only the baseline failed.
    p_value : float

    Raises
    ------
    ValueError
        If the arrays differ in length.
    TypeError
        If they are not boolean.

    Examples
    --------
    >>> windctl.analysis.stats.mcnemar_exact([True, True, False, False],
    ...                                      [False, False, False, True])
    (2, 1, 1.0)
    """
    from scipy.stats import binomtest
    a = np.asarray(failed)
    z = np.asarray(failed_baseline)
    for name, x in (("failed", a), ("failed_baseline", z)):
        if x.dtype != bool:
            raise TypeError(f"{name} must be booleans (one per pair), got "
                            f"dtype {x.dtype}")
    if a.shape != z.shape:
        raise ValueError(f"failed and failed_baseline must pair up, got "
                         f"{a.size} and {z.size} values")
    b = int(np.sum(a & ~z))
    c = int(np.sum(~a & z))
    p = 1.0 if b + c == 0 else float(binomtest(b, b + c, 0.5).pvalue)
    return b, c, p


def paired_failures(df, baseline, by="wind", pair_on="seed",
                    controller_column="controller"):
    """Failures of each controller against `baseline` on the same seeds
    (exact McNemar test, :func:`mcnemar_exact`).

    Parameters
    ----------
    df : pandas.DataFrame
        One row per run with `by`, `pair_on`, `controller_column` (and
        ``error``).
    baseline : str
        Controller the others are compared with.
    by, pair_on, controller_column : str
        As :func:`paired_differences`.

    Returns
    -------
    pairs : pandas.DataFrame
        One row per group and controller: the group columns,
        ``controller``, ``baseline``, ``n_pairs``, ``both_failed``,
        ``only_controller_failed``, ``only_baseline_failed``,
        ``p_value``.

    Raises
    ------
    ValueError
        If a column is missing or `baseline` is not in the table.

    Examples
    --------
    >>> import pandas as pd
    >>> df = pd.DataFrame({"wind": 16.0, "seed": [0, 1, 2, 0, 1, 2],
    ...     "controller": ["pi"] * 3 + ["ip"] * 3,
    ...     "error": ["stall", "stall", None, None, None, None]})
    >>> r = windctl.analysis.stats.paired_failures(df, "pi").iloc[0]
    >>> int(r["only_baseline_failed"]), float(r["p_value"])
    (2, 0.5)
    """
    pd = _pandas()
    by = [by] if isinstance(by, str) else list(by)
    _check_frame(df, by + [pair_on, controller_column])
    if baseline not in set(df[controller_column]):
        raise ValueError(
            f"baseline {baseline!r} is not in the table; controllers: "
            + ", ".join(map(str, sorted(set(df[controller_column])))))
    f = df[by + [pair_on, controller_column]].copy()
    f["_failed"] = failed_mask(df)
    wide = f.pivot_table(index=by + [pair_on], columns=controller_column,
                         values="_failed", aggfunc="max")
    rows = []
    for keys, group in wide.groupby(level=list(range(len(by))), sort=True):
        keys = keys if isinstance(keys, tuple) else (keys,)
        for c in group.columns:
            if c == baseline:
                continue
            pair = group[[c, baseline]].dropna().astype(bool)
            b, cc, p = mcnemar_exact(pair[c].to_numpy(),
                                     pair[baseline].to_numpy())
            rows.append({**dict(zip(by, keys)), "controller": c,
                         "baseline": baseline, "n_pairs": int(len(pair)),
                         "both_failed": int((pair[c] & pair[baseline]).sum()),
                         "only_controller_failed": b,
                         "only_baseline_failed": cc, "p_value": p})
    return pd.DataFrame(rows)
