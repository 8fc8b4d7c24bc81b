"""Figures of a controller comparison over turbulent seeds
(:func:`windctl.studies.compare.compare`).

* :func:`plot_comparison` — a metric vs mean wind speed, one line per
  controller with its confidence band over the seeds;
* :func:`save_comparison_figures` — one PNG per metric into a folder
  (``windctl compare --figures DIR``).
"""

import os
import re

from .plots import new_figure, outside_legend, save_figure
from ..sim.result import METRIC_UNITS
from ..studies.compare import Comparison, metric_label

__all__ = ["plot_comparison", "save_comparison_figures", "PLOT_METRICS"]

#: Metrics drawn by :func:`save_comparison_figures` by default.
PLOT_METRICS = ("omega_mae", "pe_mean_kw", "tg_travel_rate_knm_s",
                "beta_travel_rate_deg_s", "tg_del_knm", "beta_del_deg")


#: Parts of the names of the metrics that cannot be negative (errors,
#: spreads, damage-equivalent loads, travels, rates, fractions, energy):
#: their interval bands are clipped at 0, their domain.
_NONNEGATIVE = re.compile(r"(mae|_std|_rms|del|travel|rate|saturation|"
                          r"energy|time_at_limits|direction_changes|"
                          r"overspeed|ratio)")


def _label(metric):
    unit = METRIC_UNITS.get(metric, "")
    name = metric_label(metric)
    return f"{name} ({unit})" if unit and unit != "-" else name


_COUNTED = {"energy": "counted by their energy", "zero": "counted as 0",
            "survivors only": "excluded: survivors only"}


def plot_comparison(summary, metric, ax=None, v_rated=None):
    """A metric vs mean wind speed: one line per controller with its
    confidence interval as whiskers at each wind and a band between winds.

    Parameters
    ----------
    summary : Comparison or pandas.DataFrame
        A :class:`~windctl.studies.compare.Comparison` (its ``summary``
        and, by default, its rated wind speed), or a
        :func:`windctl.analysis.stats.summarize` output.
    metric : str
    ax : matplotlib.axes.Axes, optional
    v_rated : float, optional
        Rated wind speed (m/s), drawn as a dotted line; the low-wind and
        high-wind loops on either side are drawn as separate lines.
        Default: the comparison's, or none for a summary.
        The interval of a metric that cannot be negative (an error, a DEL,
        a travel or rate, a fraction, an energy, an overspeed count) is
        clipped at 0, its domain (a t interval of few seeds reaches below
        it).  A loop with a single wind gets its whiskers only.

    Returns
    -------
    fig : matplotlib.figure.Figure

    Raises
    ------
    ValueError
        If the summary has no rows of `metric`.

    Examples
    --------
    >>> import pandas as pd
    >>> s = pd.DataFrame({"wind": [8.0, 16.0], "controller": "pi",
    ...     "metric": "tg_del_knm", "n": [20, 18], "n_failed": [0, 2],
    ...     "failed_runs": "left out", "mean": [55.0, 0.35],
    ...     "ci_low": [54.0, 0.3], "ci_high": [56.0, 0.4]})
    >>> ax = plot_comparison(s, "tg_del_knm", v_rated=10.9).axes[0]
    >>> ax.get_ylabel()
    'T_g DEL (generator-torque command; m = 4, 1 Hz) (kN*m)'
    >>> [t.get_text() for t in ax.get_legend().get_texts()][0]
    'pi (n = 18–20; 2 runs failed, left out)'
    """
    if isinstance(summary, Comparison):
        if v_rated is None:
            v_rated = summary.info.get("v_rated")
        summary = summary.summary
    s = summary[summary["metric"] == metric]
    if s.empty:
        raise ValueError(f"the summary has no metric {metric!r}; it has "
                         + ", ".join(sorted(set(summary["metric"]))))
    if ax is None:
        fig, axs = new_figure(figsize=(7.0, 3.8))
        ax = axs[0, 0]
    fig = ax.figure
    conf = summary.attrs.get("confidence", 0.95)
    for controller, g in s.groupby("controller", sort=False):
        failed = int(g["n_failed"].sum())
        how = _COUNTED.get(g["failed_runs"].iloc[0], "left out") \
            if "failed_runs" in g.columns else "left out"
        g = g[g["n"] > 0].sort_values("wind")     # winds where all failed
        if g.empty:
            continue
        n_lo, n_hi = int(g["n"].min()), int(g["n"].max())
        label = f"{controller} (n = {n_lo}" + (
            f"–{n_hi}" if n_lo != n_hi else "") + (
            f"; {failed} runs failed, {how})" if failed else ")")
        # the low- and high-wind loops are separate lines (no switching)
        parts = [g] if v_rated is None else [g[g["wind"] < v_rated],
                                             g[g["wind"] > v_rated]]
        color = None
        for part in parts:
            if part.empty:
                continue
            line, = ax.plot(part["wind"], part["mean"], marker="o", ms=4,
                            color=color, label=label)
            color, label = line.get_color(), None
            lo, hi = part["ci_low"], part["ci_high"]
            if _NONNEGATIVE.search(metric):     # t interval past 0: clip
                lo, hi = lo.clip(lower=0.0), hi.clip(lower=0.0)
            # whiskers at every wind (a loop run at one wind has no band)
            mean = part["mean"]
            ax.errorbar(part["wind"], mean,
                        yerr=[(mean - lo).clip(lower=0.0),
                              (hi - mean).clip(lower=0.0)],
                        fmt="none", ecolor=color, elinewidth=1.0,
                        capsize=3)
            if len(part) > 1:
                ax.fill_between(part["wind"], lo, hi, alpha=0.25,
                                color=color, lw=0)
    if v_rated is not None:
        ax.axvline(v_rated, color="0.5", ls=":", lw=1,
                   label=f"rated wind {v_rated:.1f} m/s")
    ax.set_xlabel("mean wind speed (m/s)")
    ax.set_ylabel(_label(metric))
    ax.set_title(f"{metric_label(metric)}: mean over seeds, "
                 f"{conf:.0%} CI", fontsize="medium")
    ax.grid(True, alpha=0.3)
    outside_legend(ax)
    return fig


def save_comparison_figures(comparison, folder, metrics=PLOT_METRICS):
    """Write one PNG per metric of a comparison into `folder`
    (``compare_<metric>.png``, :func:`plot_comparison`).

    Parameters
    ----------
    comparison : Comparison
    folder : str or os.PathLike
        An existing folder.
    metrics : sequence of str
        Default :data:`PLOT_METRICS`.

    Returns
    -------
    paths : list of str
    """
    import matplotlib.pyplot as plt
    paths = []
    for metric in metrics:
        fig = plot_comparison(comparison, metric)
        path = os.path.join(folder, f"compare_{metric}.png")
        save_figure(fig, path)
        plt.close(fig)
        paths.append(path)
    return paths
