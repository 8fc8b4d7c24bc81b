"""Figures of parameter sweeps (:func:`windctl.studies.sweep.sweep`).

* :func:`plot_heatmap` — a metric over a 2-D grid of two parameters, with
  a colour bar, failed runs shown as grey cells, the best run and (with
  ``marks="paper"``) the paper's gains marked;
* :func:`plot_metric_distribution` — the distribution of a metric over the
  runs of each group (e.g. over wind seeds, by controller), as box plots
  or histograms.

Both take the DataFrame of a sweep and read the units from its
``attrs["units"]``; both return the :class:`matplotlib.figure.Figure`.
"""

import numpy as np

from ..sim.result import METRIC_NAMES, METRIC_UNITS
from ..studies.sweep import preset_values
from .plots import new_figure, outside_legend

__all__ = ["plot_heatmap", "plot_metric_distribution"]


def _unit(df, column):
    unit = df.attrs.get("units", {}).get(column)
    if unit is None:
        name = column.rpartition(".")[2] if column.startswith(
            ("before.", "after.")) else column
        unit = METRIC_UNITS.get(name, "")
    return unit


def _label(df, column, long=False):
    name = column
    if long:
        base = column.rpartition(".")[2]
        prefix = column[:-len(base)] if base != column else ""
        name = prefix + METRIC_NAMES.get(base, base)
    unit = _unit(df, column)
    return f"{name} ({unit})" if unit and unit != "-" else name


def _check_columns(df, *columns):
    for c in columns:
        if c not in df.columns:
            raise ValueError(f"the sweep has no column {c!r}; columns: "
                             + ", ".join(map(str, df.columns)))


def _edges(values, scale="linear"):
    """Cell edges around sorted centres (midpoints; half a step out), in
    log space for a log axis."""
    v = np.asarray(values, dtype=float)
    if scale == "log":
        if not np.all(v > 0):
            raise ValueError("a log axis needs positive parameter values")
        return 10 ** _edges(np.log10(v))
    if v.size == 1:
        half = 0.5 * (abs(v[0]) or 1.0)
        return np.array([v[0] - half, v[0] + half])
    mid = 0.5 * (v[1:] + v[:-1])
    return np.concatenate([[v[0] - (mid[0] - v[0])], mid,
                           [v[-1] + (v[-1] - mid[-1])]])


def plot_heatmap(df, x, y, metric, marks="paper", best="min", norm=None,
                 xscale="linear", yscale="linear", cmap="viridis", ax=None,
                 title=None):
    """A metric over a 2-D grid of two swept parameters.

    Parameters
    ----------
    df : pandas.DataFrame
        A sweep (:func:`windctl.studies.sweep.sweep`) over a grid of `x` and `y`
        (any other parameter held fixed).
    x, y : str
        Parameter columns on the horizontal and vertical axes, e.g.
        ``"pitch.K_P"``, ``"torque.K_P"``.
    metric : str
        Metric column, e.g. ``"omega_mae"``.
    marks : "paper", dict or None
        Points to mark: ``"paper"`` (default) marks the preset gains of the
        sweep's scenario and controller (``df.attrs``; the paper's Tables
        IV–VI in windctl's sign convention,
        :func:`windctl.studies.sweep.preset_values`) if they are `x` and `y`
        parameters; a dict label → (x, y) marks those points.
    best : "min", "max" or None
        Mark the run with the lowest (default) or highest metric.
    norm : str or matplotlib.colors.Normalize, optional
        Colour scale, e.g. ``"log"`` for errors over decades.
    xscale, yscale : str
        ``"linear"`` (default) or ``"log"`` (for values spaced by a
        factor, e.g. integral gains 0.1, 0.3, 1, 3).
    cmap : str
    ax : matplotlib.axes.Axes, optional
        Axes to draw in (default a new figure).
    title : str, optional

    Returns
    -------
    fig : matplotlib.figure.Figure
        Cells centred on the grid values; the colour bar is labelled with
        the metric and its unit, the axes with the parameters and theirs;
        failed runs (NaN) are grey.

    Raises
    ------
    ValueError
        For a missing column, or several runs on one (x, y) cell.

    Examples
    --------
    >>> df = windctl.studies.sweep.sweep("high-wind", {"pitch.K_P": [3.0, 4.0],
    ...     "torque.K_P": [2.0, 3.0]}, jobs=1, duration=5)
    >>> fig = windctl.report.sweep_plots.plot_heatmap(df, "pitch.K_P",
    ...                                        "torque.K_P", "omega_mae")
    >>> fig.axes[0].get_xlabel(), fig.axes[1].get_ylabel()
    ('pitch.K_P (1/s)', 'ω MAE (rad/s)')
    """
    _check_columns(df, x, y, metric)
    if df.duplicated([x, y]).any():
        fixed = [c for c in df.columns if c not in (x, y, metric)
                 and df[c].nunique(dropna=False) > 1]
        raise ValueError(f"several runs on one ({x}, {y}) cell: select "
                         "one value of the other parameters first "
                         f"(varying: {', '.join(map(str, fixed)) or 'none'})")
    table = df.pivot(index=y, columns=x, values=metric).sort_index() \
        .sort_index(axis=1)
    xs = table.columns.to_numpy(dtype=float)
    ys = table.index.to_numpy(dtype=float)
    z = np.ma.masked_invalid(table.to_numpy(dtype=float))
    if ax is None:
        fig, axs = new_figure(figsize=(7.5, 5.5))
        ax = axs[0, 0]
    else:
        fig = ax.figure
    ax.set_facecolor("0.75")            # failed runs show as grey
    for scale in (xscale, yscale):
        if scale not in ("linear", "log"):
            raise ValueError(f"an axis scale is 'linear' or 'log', got "
                             f"{scale!r}")
    mesh = ax.pcolormesh(_edges(xs, xscale), _edges(ys, yscale), z,
                         cmap=cmap, norm=norm, shading="flat")
    ax.set_xscale(xscale)
    ax.set_yscale(yscale)
    cbar = fig.colorbar(mesh, ax=ax)
    cbar.set_label(_label(df, metric, long=True))
    ax.set_xlabel(_label(df, x))
    ax.set_ylabel(_label(df, y))
    handles = []
    if best is not None and z.count():
        if best not in ("min", "max"):
            raise ValueError(f"best must be 'min', 'max' or None, got "
                             f"{best!r}")
        k = np.ma.argmin(z) if best == "min" else np.ma.argmax(z)
        i, j = np.unravel_index(k, z.shape)
        handles += ax.plot(xs[j], ys[i], "wx", ms=10, mew=2.5, ls="none",
                           label=f"{best} {z[i, j]:.4g} at ({xs[j]:g}, "
                                 f"{ys[i]:g})")
    if isinstance(marks, str) and marks == "paper":
        marks = _paper_marks(df, x, y)
    for k, (label, (px, py)) in enumerate((marks or {}).items()):
        handles += ax.plot(px, py, marker="**^"[min(k, 2)], ms=16,
                           mfc=f"C{k + 1}", mec="w", mew=1.2, ls="none",
                           label=f"{label} ({px:g}, {py:g})")
    if np.ma.count_masked(z):
        from matplotlib.patches import Patch
        n_bad = int(np.ma.count_masked(z))
        handles.append(Patch(facecolor="0.75",
                             label=f"failed or missing ({n_bad})"))
    if handles:
        ax.legend(handles=handles, loc="upper center", fontsize="small",
                  bbox_to_anchor=(0.5, -0.13), ncol=min(len(handles), 2),
                  frameon=False)
    if title is None:
        title = f"{df.attrs.get('scenario', '')} " \
                f"{df.attrs.get('controller', '')}: " \
                f"{METRIC_NAMES.get(metric, metric)}".strip()
    ax.set_title(title)
    return fig


def _paper_marks(df, x, y):
    """The preset gains of the sweep's scenario and controller, if the
    axes are preset parameters."""
    scenario, controller = df.attrs.get("scenario"), df.attrs.get(
        "controller")
    if scenario is None or controller not in ("ip", "pi"):
        return {}
    try:
        p = preset_values(scenario, controller, [x, y])
    except ValueError:
        return {}
    if not all(isinstance(v, (int, float)) for v in p.values()):
        return {}
    return {f"paper's {controller} gains": (p[x], p[y])}


def plot_metric_distribution(df, metric, by=None, kind="box", bins=20,
                             ax=None, title=None):
    """The distribution of a metric over the runs of each group.

    Parameters
    ----------
    df : pandas.DataFrame
        A sweep, e.g. over wind seeds and controllers.
    metric : str
        Metric column.
    by : str or list of str, optional
        Columns whose values make the groups (e.g. ``"controller"``);
        default one group of every run.
    kind : str
        ``"box"`` (default; one box per group, the runs as dots) or
        ``"hist"`` (one step histogram per group, shared bins).
    bins : int
        Histogram bins.
    ax : matplotlib.axes.Axes, optional
    title : str, optional

    Returns
    -------
    fig : matplotlib.figure.Figure
        The metric's axis is labelled with its unit; each group is labelled
        with its value(s) and its number of runs (failed runs, NaN, are
        left out and counted).

    Raises
    ------
    ValueError
        For a missing column, an unknown kind, or no finite value.

    Examples
    --------
    >>> df = windctl.studies.sweep.sweep("high-wind", {"controller": ["ip", "pi"],
    ...     "dt": [0.05, 0.1]}, jobs=1, duration=5)
    >>> fig = windctl.report.sweep_plots.plot_metric_distribution(
    ...     df, "omega_mae", by="controller")
    >>> [t.get_text() for t in fig.axes[0].get_xticklabels()]
    ['ip (n=2)', 'pi (n=2)']
    """
    if kind not in ("box", "hist"):
        raise ValueError(f"kind must be 'box' or 'hist', got {kind!r}")
    by = [] if by is None else [by] if isinstance(by, str) else list(by)
    _check_columns(df, metric, *by)
    if by:
        groups = [(k if isinstance(k, tuple) else (k,), g[metric])
                  for k, g in df.groupby(by, sort=True)]
    else:
        groups = [((), df[metric])]
    data, labels = [], []
    for key, values in groups:
        v = values.to_numpy(dtype=float)
        ok = v[np.isfinite(v)]
        name = ", ".join(str(k) for k in key) or "all runs"
        bad = v.size - ok.size
        labels.append(f"{name} (n={ok.size}"
                      + (f", {bad} failed)" if bad else ")"))
        data.append(ok)
    if not any(d.size for d in data):
        raise ValueError(f"no finite value of {metric!r} to plot")
    if ax is None:
        fig, axs = new_figure(figsize=(7.5, 4.5))
        ax = axs[0, 0]
    else:
        fig = ax.figure
    mlabel = _label(df, metric, long=True)
    if kind == "box":
        pos = np.arange(1, len(data) + 1)
        ax.boxplot(data, positions=pos, widths=0.5, showmeans=True,
                   medianprops=dict(color="C1"),
                   meanprops=dict(marker="D", mfc="C3", mec="C3", ms=5))
        rng = np.random.default_rng(0)      # fixed jitter of the dots
        for p, d in zip(pos, data):
            ax.plot(p + rng.uniform(-0.12, 0.12, d.size), d, "o", ms=3,
                    color="0.3", alpha=0.6)
        ax.set_xticks(pos, labels)
        ax.set_ylabel(mlabel)
        if by:
            ax.set_xlabel(", ".join(by))
    else:
        finite = np.concatenate([d for d in data if d.size])
        edges = np.histogram_bin_edges(finite, bins=bins)
        for k, (d, label) in enumerate(zip(data, labels)):
            ax.hist(d, bins=edges, histtype="step", lw=1.5, color=f"C{k}",
                    label=label)
        ax.set_xlabel(mlabel)
        ax.set_ylabel("runs")
        outside_legend(ax, title=", ".join(by) if by else None)
    ax.grid(True, alpha=0.3)
    if title is None:
        title = f"{METRIC_NAMES.get(metric, metric)} over the runs"
        if df.attrs.get("scenario"):
            title = f"{df.attrs['scenario']}: {title}"
    ax.set_title(title)
    return fig
