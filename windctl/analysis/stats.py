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
  intervals.

pandas is needed (``pip install "windctl[pandas]"``); it is imported
when a function is called.
"""

import math

import numpy as np

from .._checks import check_positive

__all__ = ["summarize", "paired_differences", "annual_energy",
           "wind_distribution", "HOURS_PER_YEAR"]

#: Hours in a (365-day) year, as IEC 61400-12-1 uses for the AEP.
HOURS_PER_YEAR = 8760.0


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
        runs) are left out and counted in ``n_failed``.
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
        ``n`` (runs), ``n_failed``, ``mean``, ``std`` (sample standard
        deviation, ddof = 1), ``ci_low``, ``ci_high`` (NaN if n < 2).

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
    failed = df["error"].notna() & (df["error"] != "") \
        if "error" in df.columns else pd.Series(False, index=df.index)
    rows = []
    for keys, group in df.groupby(by, sort=True):
        keys = keys if isinstance(keys, tuple) else (keys,)
        ok = group[~failed.loc[group.index]]
        for metric in metrics:
            x = ok[metric].astype(float).to_numpy()
            x = x[np.isfinite(x)]
            n = x.size
            mean = float(np.mean(x)) if n else math.nan
            std = float(np.std(x, ddof=1)) if n >= 2 else math.nan
            h = float(_t_half_width(std, n, conf))
            rows.append({**dict(zip(by, keys)), "metric": metric, "n": n,
                         "n_failed": int(len(group) - len(ok)),
                         "mean": mean, "std": std,
                         "ci_low": mean - h, "ci_high": mean + h})
    out = pd.DataFrame(rows)
    out.attrs["confidence"] = conf
    return out


def paired_differences(df, metric, baseline, by="wind", pair_on="seed",
                       controller_column="controller", confidence=0.95):
    """Difference of `metric` between each controller and `baseline`,
    paired on the same seeds.

    For each group of `by` and each controller c ≠ `baseline`, the
    differences d_s = metric(c, s) − metric(baseline, s) over the seeds s
    that both ran without error.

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

    Returns
    -------
    diffs : pandas.DataFrame
        One row per group and controller: the group columns,
        ``controller``, ``baseline``, ``metric``, ``n_pairs``,
        ``mean_diff``, ``ci_low``, ``ci_high``, ``relative`` (mean_diff
        over the baseline's mean; NaN where that mean is zero to
        round-off), ``p_value`` (two-sided paired t-test;
        NaN below two pairs or when every difference is equal).

    Raises
    ------
    ValueError
        If a column is missing, `baseline` is not in the table, or a seed
        appears twice for one controller in a group.

    Examples
    --------
    >>> import pandas as pd
    >>> df = pd.DataFrame({"wind": 8, "seed": [0, 1, 2, 0, 1, 2],
    ...     "controller": ["pi"] * 3 + ["ip"] * 3,
    ...     "omega_mae": [1.0, 2.0, 3.0, 0.9, 1.8, 2.9]})
    >>> d = windctl.analysis.stats.paired_differences(df, "omega_mae", "pi")
    >>> round(float(d["mean_diff"][0]), 6), int(d["n_pairs"][0])
    (-0.133333, 3)
    """
    pd = _pandas()
    from scipy.stats import ttest_rel
    by = [by] if isinstance(by, str) else list(by)
    _check_frame(df, by + [pair_on, controller_column, metric])
    conf = _confidence(confidence)
    if baseline not in set(df[controller_column]):
        raise ValueError(
            f"baseline {baseline!r} is not in the table; controllers: "
            + ", ".join(map(str, sorted(set(df[controller_column])))))
    ok = df
    if "error" in df.columns:
        ok = df[df["error"].isna() | (df["error"] == "")]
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
    for keys, group in wide.groupby(level=list(range(len(by))), sort=True):
        keys = keys if isinstance(keys, tuple) else (keys,)
        for c in group.columns:
            if c == baseline:
                continue
            pair = group[[c, baseline]].dropna()
            d = (pair[c] - pair[baseline]).to_numpy(dtype=float)
            n = d.size
            mean = float(np.mean(d)) if n else math.nan
            std = float(np.std(d, ddof=1)) if n >= 2 else math.nan
            h = float(_t_half_width(std, n, conf))
            p = math.nan
            if n >= 2 and np.ptp(d) > 0:
                p = float(ttest_rel(pair[c], pair[baseline]).pvalue)
            base_mean = float(pair[baseline].mean()) if n else math.nan
            rows.append({**dict(zip(by, keys)), "controller": c,
                         "baseline": baseline, "metric": metric,
                         "n_pairs": n, "mean_diff": mean,
                         "ci_low": mean - h, "ci_high": mean + h,
                         "relative": _relative(mean, base_mean),
                         "p_value": p})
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
    (independent bins): half width = (Σ (8760 h · Prob_i · h_i)²)^½, with
    h_i the half width of bin i's interval.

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
        weight = HOURS_PER_YEAR * prob / 1e3          # kW -> MWh
        mean = g["mean"].to_numpy(dtype=float)
        half = (g["ci_high"] - g["ci_low"]).to_numpy(dtype=float) / 2
        aep = float(np.sum(weight * mean))
        h = float(np.sqrt(np.sum((weight * half) ** 2)))
        rows.append({by: key, "aep_mwh": aep, "ci_low": aep - h,
                     "ci_high": aep + h,
                     "capacity_hours": float(HOURS_PER_YEAR * prob.sum()),
                     "winds": int(v.size)})
    return pd.DataFrame(rows)
