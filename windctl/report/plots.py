"""Figures of runs and of linearised loops, with units and legends.

* :func:`plot_result` — the paper's layout (Figs. 5–12): wind; ω and ω*;
  P_e (or P_t); β; T_g, for one run or several overlaid (iP vs PI);
* :func:`plot_error_distribution` — histograms or box plots of the signed
  error of several runs over their metric window;
* :func:`plot_bode`, :func:`plot_nyquist`, :func:`plot_step` — a tuned
  loop (:class:`windctl.design.tuning.TuningResult`) or any SISO LTI system
  through python-control's own plots (:func:`control.bode_plot`,
  :func:`control.nyquist_plot`, :func:`control.time_response_plot`),
  relabelled with units;
* :func:`save_figure` — PNG or PDF by the file's extension.

Every plotting function returns the :class:`matplotlib.figure.Figure` it
drew in.
matplotlib is imported when a function is called, so that importing
windctl stays light; the functions work with any backend (Agg included)
and in notebooks.  Legends sit outside the axes (to the right) or where
they hide the least data (``loc="best"``).
"""

import os

import numpy as np

from .._checks import check_instance, check_positive
from ..analysis.metrics import error_stats, window_mask
from ..sim.result import ScenarioResult

__all__ = ["plot_result", "plot_error_distribution", "plot_bode",
           "plot_nyquist", "plot_step", "save_figure", "moving_mean",
           "chatter", "PANELS", "FIGURE_FORMATS", "MOVING_MEAN_WINDOW",
           "CHATTER_THRESHOLD", "new_figure", "outside_legend"]

#: Panels of the paper-style figure: (key, y label).
PANELS = (("v", "wind V (m/s)"),
          ("omega", "rotor speed ω (rad/s)"),
          ("power", "power (kW)"),
          ("beta", "pitch β (deg)"),
          ("Tg", "torque T_g (kN·m)"))

#: File extensions :func:`save_figure` writes, and their formats.
FIGURE_FORMATS = {".png": "png", ".pdf": "pdf"}

_STYLES = ("-", "--", ":", "-.")

# y range of a histogram, in units of its highest bar (room for a legend)
_HEADROOM = 1.5


def new_figure(nrows=1, ncols=1, **kwargs):
    """A new figure and its axes as a 2-D array (``plt.subplots`` with
    ``squeeze=False`` and, by default, the constrained layout)."""
    import matplotlib.pyplot as plt
    kwargs.setdefault("layout", "constrained")
    return plt.subplots(nrows, ncols, squeeze=False, **kwargs)


def outside_legend(ax, **kwargs):
    """A legend to the right of the axes, so that it hides no data."""
    kwargs.setdefault("fontsize", "small")
    return ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0),
                     borderaxespad=0.0, **kwargs)


def _as_list(results):
    if isinstance(results, (list, tuple)):
        return list(results)
    return [results]


#: Window (s) of the moving mean drawn over a chattering signal.
MOVING_MEAN_WINDOW = 5.0
#: Window (s) of the min–max band drawn under a chattering signal.
BAND_WINDOW = 1.0
#: A signal chatters when its mean |Δu| per sample exceeds this fraction
#: of its limit range (e.g. 1.6 kN·m per sample for T_g in [0, 162]).
CHATTER_THRESHOLD = 0.01

_FAULT_TEXT = {"fault-efficiency": "T_applied = 0.85 T_cmd",
               "fault-bias": "T_applied = T_cmd − 50 kN·m"}


def moving_mean(t, y, window=MOVING_MEAN_WINDOW):
    """Centred moving mean of samples `y` on a uniform grid `t`.

    Parameters
    ----------
    t : array_like
        Uniform time grid (s).
    y : array_like
        Samples on `t`.
    window : float, optional
        Width of the window (s), default :data:`MOVING_MEAN_WINDOW`.

    Returns
    -------
    mean : ndarray
        Same length as `y`: the mean of the samples within ± window/2
        of each sample (fewer near the ends).

    Examples
    --------
    >>> windctl.report.plots.moving_mean(np.arange(6.0), [0, 2, 0, 2, 0, 2],
    ...                              window=2.0).round(3).tolist()
    [1.0, 0.667, 1.333, 0.667, 1.333, 1.0]
    """
    t, y = np.asarray(t, dtype=float), np.asarray(y, dtype=float)
    if t.size < 2:
        return y.copy()
    half = int(round(check_positive("window", window) / (t[1] - t[0]))) // 2
    c = np.concatenate([[0.0], np.cumsum(y)])
    i = np.arange(y.size)
    lo, hi = np.maximum(i - half, 0), np.minimum(i + half + 1, y.size)
    return (c[hi] - c[lo]) / (hi - lo)


def chatter(u, lo, hi):
    """How a control signal moves: (chatters, fraction at a limit,
    mean |Δu| per sample).

    It chatters when the mean |Δu| per sample exceeds
    :data:`CHATTER_THRESHOLD` of the range ``hi − lo``.

    Examples
    --------
    >>> windctl.report.plots.chatter(np.array([0.0, 10, 0, 10]), 0.0, 10.0)
    (True, 1.0, 10.0)
    """
    u = np.asarray(u, dtype=float)
    rng = float(hi - lo)
    step = float(np.mean(np.abs(np.diff(u)))) if u.size > 1 else 0.0
    tol = 1e-6 * rng
    at = float(np.mean((u <= lo + tol) | (u >= hi - tol)))
    return (bool(step > CHATTER_THRESHOLD * rng), at, step)


def _draw_control(ax, t, u, style, lw, label, lo, hi, unit, symbol,
                  first):
    """Draw a control signal; a chattering one as thin samples and a thick
    moving mean.  Returns a caption (or "")."""
    chatters, at, step = chatter(u, lo, hi)
    if not chatters:
        ax.plot(t, u, style, lw=lw, label=label)
        return ""
    from scipy.ndimage import maximum_filter1d, minimum_filter1d
    color = style[:2]
    n = max(1, int(round(BAND_WINDOW / (t[1] - t[0])))) if t.size > 1 else 1
    ax.fill_between(t, minimum_filter1d(u, n, mode="nearest"),
                    maximum_filter1d(u, n, mode="nearest"), color=color,
                    alpha=0.2, lw=0,
                    label=f"{label}, min–max over {BAND_WINDOW:g} s")
    ax.plot(t, u, color=color, lw=0.25, alpha=0.3)
    ax.plot(t, moving_mean(t, u), style, lw=1.6,
            label=f"{label}, {MOVING_MEAN_WINDOW:g} s moving mean")
    if not first:
        return ""
    return (f"{symbol} chatters: at a limit {100 * at:.0f} % of the time, "
            f"mean |Δ{symbol}| {step:.3g} {unit} per sample. Band: min–max "
            f"over {BAND_WINDOW:g} s; thick: {MOVING_MEAN_WINDOW:g} s "
            "moving mean")


def plot_result(result, fig=None, label=None, compare=None,
                compare_label=None, time_range=None):
    """Paper-style figure of a run: wind; ω and ω*; P_e (or P_t); β; T_g.

    Parameters
    ----------
    result : windctl.sim.result.ScenarioResult
        The run to draw (solid lines).
    fig : matplotlib.figure.Figure, optional
        Figure with five axes to draw in (default a new 5-panel figure).
    label : str, optional
        Legend label of the run (default its controller key).
    compare : ScenarioResult or sequence of ScenarioResult, optional
        Runs overlaid (e.g. PI over iP), dashed, dotted, dash-dotted.
    compare_label : str or sequence of str, optional
        Their legend labels (default their controller keys).
    time_range : (float, float), optional
        Draw only t in [t_start, t_end] (s), so that the axes scale to
        that part (e.g. ``(250, 400)`` around a fault); default the whole
        run.

    Returns
    -------
    fig : matplotlib.figure.Figure
        Five stacked axes sharing the time axis (s), each with its unit
        and a legend to its right.  On every panel the time outside the
        metric window is shaded grey.  A control signal that chatters
        (:func:`chatter`: T_g at its limits in low wind, the ``pi-zn``
        pitch) is drawn as thin samples with a thick
        :data:`MOVING_MEAN_WINDOW` moving mean, and its panel's caption
        says what happens; a pitch held constant is shown on a 3° scale
        with a caption saying so.  In the fault scenarios the torque panel
        shows the command and the applied torque, and a grey dashed line
        marks the fault time on every panel.

    Raises
    ------
    TypeError
        If `result` (or a run of `compare`) is not a ScenarioResult.

    Examples
    --------
    >>> r = windctl.studies.scenarios.run_scenario("low-wind", "pi", duration=5)
    >>> fig = windctl.report.plots.plot_result(r)
    >>> len(fig.axes), fig.axes[-1].get_xlabel()
    (5, 'time t (s)')
    >>> fig.axes[3].get_title(loc="left")
    'β held at 0° (not controlled in this run)'
    """
    check_instance("result", result, ScenarioResult)
    others = [] if compare is None else _as_list(compare)
    for other in others:
        check_instance("compare", other, ScenarioResult)
    if fig is None:
        fig, _ = new_figure(len(PANELS), 1, sharex=True, figsize=(10, 11))
    axes = fig.axes
    if compare_label is None:
        other_labels = [c.controller for c in others]
    else:
        other_labels = _as_list(compare_label)
        if len(other_labels) != len(others):
            raise ValueError(f"compare_label has {len(other_labels)} labels"
                             f" for {len(others)} compared runs")
    if len(others) >= len(_STYLES):
        raise ValueError(f"at most {len(_STYLES) - 1} runs can be compared "
                         "in one figure")
    runs = [(result, label or result.controller)] + list(zip(others,
                                                             other_labels))
    p = result.options.turbine
    fault = result.scenario in _FAULT_TEXT
    captions = {}
    held = []
    for k, (res, name) in enumerate(runs):
        t = res.signal("time")
        m = slice(None) if time_range is None else window_mask(
            t, tuple(float(x) for x in time_range), f"the {name} run")
        t = t[m]

        def sig(key, scale=1.0):
            return res.signal(key)[m] / scale

        style, lw = f"C{k + 1}{_STYLES[k]}", (0.9 if k == 0 else 0.8)
        if k == 0:
            axes[0].plot(t, sig("v"), "C0", lw=lw, label="V")
            axes[1].plot(t, np.asarray(res.omega_ref)[m], "k", lw=0.8,
                         alpha=0.6, label="ω* (reference)")
        axes[1].plot(t, sig("omega"), style, lw=lw, label=f"ω ({name})")
        if res.scenario == "low-wind":
            axes[2].plot(t, sig("Pt", 1e3), style, lw=lw,
                         label=f"P_t ({name})")
        else:
            axes[2].plot(t, sig("Pe", 1e3), style, lw=lw,
                         label=f"P_e ({name})")
            if k == 0:
                axes[2].axhline(p.power_rated / 1e3, color="k", lw=0.8,
                                alpha=0.6, label="P_rated")
        beta = sig("beta")
        if np.ptp(beta) < 1e-9:
            held.append(float(beta[0]))
            axes[3].plot(t, beta, style, lw=lw, label=f"β ({name}, held)")
        else:
            cap = _draw_control(axes[3], t, beta, style, lw, f"β ({name})",
                                p.pitch_min, p.pitch_max, "deg", "β",
                                k == 0)
            if cap:
                captions[3] = cap
        tg_label = (f"T_g command ({name})" if fault
                    else f"T_g ({name}, command = applied)")
        cap = _draw_control(axes[4], t, sig("Tg_cmd", 1e3), style, lw,
                            tg_label, 0.0, p.torque_max / 1e3, "kN·m",
                            "T_g", k == 0)
        if cap:
            captions[4] = cap
        if fault:
            axes[4].plot(t, sig("Tg", 1e3), f"C{k + 1}", lw=1.4, alpha=0.7,
                         ls=(0, (1, 1)), label=f"T_g applied ({name})")
    axes[4].axhline(p.torque_max / 1e3, color="k", ls=":", lw=0.8,
                    label="T_g command limit")
    if held and len(runs) == len(held):
        b0 = held[0]
        axes[3].set_ylim(b0 - 0.5, b0 + 2.5)
        captions[3] = f"β held at {b0:g}° (not controlled in this run)"
    t_all = result.signal("time")
    t0, t1 = (float(t_all[0]), float(t_all[-1])) if time_range is None \
        else tuple(float(x) for x in time_range)
    lo, hi = result.options.window
    for i, ax in enumerate(axes[:len(PANELS)]):
        for a, b in ((t0, lo), (hi, t1)):
            if b > a:
                ax.axvspan(a, b, color="0.5", alpha=0.12, lw=0,
                           label=(f"outside the metric window [{lo:g}, "
                                  f"{hi:g}] s") if i == 0 and a == t0
                           else None)
    tf = result.options.fault_time
    if fault and t0 <= tf <= t1:
        for i, ax in enumerate(axes[:len(PANELS)]):
            ax.axvline(tf, color="0.3", ls="--", lw=1.0,
                       label=(f"fault at {tf:g} s" if i in (0, 4)
                              else None))
        captions.setdefault(4, "")
        captions[4] = (f"fault at {tf:g} s: {_FAULT_TEXT[result.scenario]}"
                       + ("; " + captions[4] if captions[4] else ""))
    for i, (ax, (_, ylabel)) in enumerate(zip(axes, PANELS)):
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)
        if i in captions:
            ax.set_title(captions[i], loc="left", fontsize="small")
        outside_legend(ax)
    axes[len(PANELS) - 1].set_xlabel("time t (s)")
    title = f"{result.scenario}: {runs[0][1]}"
    if others:
        title += " vs " + ", ".join(other_labels)
    fig.suptitle(title)
    return fig


def _labelled(results, labels):
    """[(label, result)] from a result, a sequence or a dict."""
    if isinstance(results, dict):
        pairs = [(str(k), v) for k, v in results.items()]
    else:
        runs = _as_list(results)
        if labels is None:
            labels = [r.controller for r in runs]
        labels = _as_list(labels)
        if len(labels) != len(runs):
            raise ValueError(f"{len(labels)} labels for {len(runs)} results")
        pairs = list(zip(labels, runs))
    if not pairs:
        raise ValueError("no results to plot")
    return pairs


def _signed_error(res, signal, window):
    """(t, e, unit, symbol) of the run's signed error over a window."""
    t = res.signal("time")
    m = window_mask(t, res.options.window if window is None else window,
                    "the run")
    if signal == "omega":
        e = res.signal("omega") - np.asarray(res.omega_ref)
        return e[m], "rad/s", "ω − ω*"
    if res.scenario == "low-wind":
        raise ValueError("signal 'Pe' has no reference in the low-wind "
                         "scenario (P_t is maximised, not regulated): use "
                         "signal='omega'")
    e = (res.signal("Pe") - res.options.turbine.power_rated) / 1e3
    return e[m], "kW", "P_e − P_rated"


def plot_error_distribution(results, signal="omega", kind="hist",
                            labels=None, window=None, bins=60, ax=None):
    """Distribution of the signed error of several runs.

    The error is e = ω − ω* (rad/s) or e = P_e − P_rated (kW, high wind
    and faults), as the metrics (:mod:`windctl.analysis.metrics`), over each run's
    metric window.

    Parameters
    ----------
    results : ScenarioResult, sequence of them, or dict
        The runs; a dict maps legend labels to runs.
    signal : str, optional
        ``"omega"`` (default) or ``"Pe"``.
    kind : str, optional
        ``"hist"`` (default: step histograms, probability density, one
        per run) or ``"box"`` (box plots: median, quartiles, whiskers at
        the 1st and 99th percentiles, mean as a marker).
    labels : sequence of str, optional
        Legend labels (default the controller keys).
    window : (float, float), optional
        Time window (s); default each run's metric window.  E.g.
        ``(300, 600)`` for after the fault.
    bins : int, optional
        Number of histogram bins (shared by the runs), default 60.
    ax : matplotlib.axes.Axes, optional
        Axes to draw in (default a new figure).

    Returns
    -------
    fig : matplotlib.figure.Figure
        Histogram legends give each run's MAE and standard deviation,
        which are the metrics' ``*_mae`` and ``*_std``.

    Raises
    ------
    ValueError
        For an unknown signal or kind, ``"Pe"`` on a low-wind run, or a
        window without samples.

    Examples
    --------
    >>> r = windctl.studies.scenarios.run_scenario("low-wind", "pi", duration=5)
    >>> fig = windctl.report.plots.plot_error_distribution([r])
    >>> fig.axes[0].get_xlabel()
    'error ω − ω* (rad/s)'
    """
    if signal not in ("omega", "Pe"):
        raise ValueError(f"unknown signal {signal!r}; allowed: 'omega', "
                         "'Pe'")
    if kind not in ("hist", "box"):
        raise ValueError(f"unknown kind {kind!r}; allowed: 'hist', 'box'")
    pairs = _labelled(results, labels)
    errors = []
    for name, res in pairs:
        e, unit, symbol = _signed_error(res, signal, window)
        errors.append((name, e))
    if ax is None:
        fig, axs = new_figure(figsize=(8, 4.5))
        ax = axs[0, 0]
    fig = ax.figure
    xlabel = f"error {symbol} ({unit})"
    if kind == "hist":
        edges = np.histogram_bin_edges(np.concatenate([e for _, e in errors]),
                                       bins=bins)
        for k, (name, e) in enumerate(errors):
            mae, std, _ = error_stats(e)
            ax.hist(e, bins=edges, density=True, histtype="step", lw=1.3,
                    color=f"C{k + 1}", ls=_STYLES[k % len(_STYLES)],
                    label=f"{name}: MAE {mae:.3g}, std {std:.3g} {unit}")
        # headroom above the data for the legend, which "best" puts there
        top = max(p.get_xy()[:, 1].max() for p in ax.patches)
        ax.set_ylim(0.0, _HEADROOM * top)
        ax.axvline(0.0, ymax=1.0 / _HEADROOM, color="k", lw=0.8, alpha=0.6,
                   label="zero error")
        ax.set_xlabel(xlabel)
        ax.set_ylabel(f"probability density (1/{unit})" if "/" not in unit
                      else f"probability density (1/({unit}))")
        ax.legend(loc="best", fontsize="small")
    else:
        data = [e for _, e in errors]
        from matplotlib.lines import Line2D
        from matplotlib.patches import Patch
        ax.boxplot(data, whis=(1, 99), showfliers=False, showmeans=True,
                   medianprops=dict(color="C1"),
                   meanprops=dict(marker="D", markersize=4,
                                  markerfacecolor="C2",
                                  markeredgecolor="C2"))
        ax.set_xticks(np.arange(1, len(data) + 1),
                      [name for name, _ in errors])
        ax.axhline(0.0, color="k", lw=0.8, alpha=0.6)
        ax.set_ylabel(xlabel)
        ax.set_xlabel("run")
        outside_legend(ax, handles=[
            Line2D([], [], color="C1", label="median"),
            Line2D([], [], color="C2", marker="D", ls="none",
                   markersize=4, label="mean"),
            Patch(facecolor="none", edgecolor="k",
                  label="quartiles (box)"),
            Line2D([], [], color="k", label="1st–99th percentile"),
            Line2D([], [], color="k", alpha=0.6, lw=0.8,
                   label="zero error")])
    ax.grid(True, alpha=0.3)
    spans = ({tuple(r.options.window) for _, r in pairs} if window is None
             else {tuple(window)})
    span = (f"t in [{min(spans)[0]:g}, {min(spans)[1]:g}] s"
            if len(spans) == 1 else "each run's metric window")
    ax.set_title(f"{pairs[0][1].scenario}: signed error of "
                 f"{'ω' if signal == 'omega' else 'P_e'}, {span}")
    return fig


# --- linear loops through python-control's plots ----------------------

def _is_tuning(obj):
    return hasattr(obj, "loop_tf") and hasattr(obj, "gains")


def _describe(tr):
    return f"{tr.loop} {tr.kind}, {tr.v:g} m/s"


def _systems(systems, labels, closed_loop):
    """[(LTI, label, kind)] from tuning results and LTIs; kind is
    ``"loop"`` or ``"closed"`` (of a tuning result) or ``"given"``."""
    import control as ct

    items = _as_list(systems)
    if not items:
        raise ValueError("no system to plot")
    if labels is not None:
        labels = _as_list(labels)
        if len(labels) != len(items):
            raise ValueError(f"{len(labels)} labels for {len(items)} "
                             "systems")
    out = []
    for i, obj in enumerate(items):
        name = None if labels is None else labels[i]
        if _is_tuning(obj):
            name = name or _describe(obj)
            L = obj.loop_tf
            out.append((L.copy(name=f"L ({name})"), f"L: {name}", "loop"))
            if closed_loop:
                out.append((ct.feedback(L, 1).copy(name=f"T ({name})"),
                            f"T: {name}", "closed"))
        elif isinstance(obj, ct.LTI):
            if obj.ninputs != 1 or obj.noutputs != 1:
                raise ValueError("only SISO systems can be plotted, got "
                                 f"{obj.ninputs} inputs and {obj.noutputs}"
                                 " outputs")
            out.append((obj, name or obj.name, "given"))
        else:
            raise TypeError("systems must be TuningResult or control.LTI "
                            f"objects, got {type(obj).__name__}")
    return out


def _union_omega(systems):
    import control as ct
    resp = [ct.frequency_response(s) for s in systems]
    return (min(float(r.omega[0]) for r in resp),
            max(float(r.omega[-1]) for r in resp))


def plot_bode(systems, closed_loop=True, labels=None, magnitude_unit="–",
              margins=None, omega_limits=None, title=None):
    """Bode plot of linearised loops (:func:`control.bode_plot`).

    Parameters
    ----------
    systems : TuningResult, control.LTI, or a sequence of them
        A :class:`windctl.design.tuning.TuningResult` draws its loop
        L = G·H·C (:attr:`~windctl.design.tuning.TuningResult.loop_tf`) and, with
        `closed_loop`, the closed loop T = L/(1 + L).  A SISO LTI system
        is drawn as given.
    closed_loop : bool, optional
        Also draw T for tuning results (default True).
    labels : sequence of str, optional
        Legend labels, one per item of `systems`.
    magnitude_unit : str, optional
        Unit of |G(jω)| in the axis label.  Default ``"–"``: a loop and a
        closed loop are dimensionless; give e.g. ``"rad/s per N·m"`` for
        a bare plant.
    margins : bool, optional
        Mark the gain and phase margins on the plot (and give them in the
        title of the magnitude axes).  Default: for the loops L of tuning
        results (never for their closed loops); True also marks those of
        the LTI systems given, False none.
    omega_limits : (float, float), optional
        Frequency range (rad/s); default the union of python-control's
        ranges of every system.
    title : str, optional
        Figure title.

    Returns
    -------
    fig : matplotlib.figure.Figure
        Magnitude (log scale) and phase (deg) over frequency (rad/s);
        legend labels ``"L: <loop> <kind>, <V> m/s"`` and ``"T: ..."``;
        with `margins`, the margins in the title of the magnitude axes.

    Examples
    --------
    >>> tr = windctl.design.tuning.tune_loop("torque-speed", 8.0)
    >>> fig = windctl.report.plots.plot_bode(tr)
    >>> [line.get_label() for line in fig.axes[0].get_lines()
    ...  if not line.get_label().startswith("_")]
    ['L: torque-speed PI, 8 m/s', 'T: torque-speed PI, 8 m/s']
    """
    import control as ct

    items = _systems(systems, labels, closed_loop)
    if omega_limits is None:
        omega_limits = _union_omega([s for s, _, _ in items])
    fig, axes = new_figure(2, 1, sharex=True, figsize=(9, 6.5))
    with_margins = {"loop"} if margins is None else (
        {"loop", "given"} if margins else set())
    for group in (True, False):         # with margins first, then others
        chosen = [(s, lab) for s, lab, kind in items
                  if (kind in with_margins) == group]
        if chosen:
            ct.bode_plot([s for s, _ in chosen], ax=axes,
                         omega_limits=omega_limits,
                         label=[lab for _, lab in chosen],
                         display_margins=group, title=title or "Bode plot",
                         legend_loc=False)
    mag, phase = axes[0, 0], axes[1, 0]
    mag.set_ylabel(f"magnitude |G(jω)| ({magnitude_unit})")
    phase.set_ylabel("phase (deg)")
    phase.set_xlabel("frequency ω (rad/s)")
    named = [ln for ln in mag.get_lines() if not ln.get_label().startswith(
        "_")]
    for k, ln in enumerate(named):          # distinct styles per system
        ln.set_linestyle(_STYLES[k % len(_STYLES)])
        for other in phase.get_lines():
            if other.get_label() == ln.get_label():
                other.set_linestyle(ln.get_linestyle())
    outside_legend(mag, handles=named, title="L loop, T = L/(1+L)"
                    if any(k == "closed" for _, _, k in items) else None)
    fig.suptitle(title or "Bode plot")
    return fig


def plot_nyquist(systems, labels=None, zoom=2.5, unit_circle=True,
                 title=None, **kwargs):
    """Nyquist plot of linearised loops (:func:`control.nyquist_plot`).

    Parameters
    ----------
    systems : TuningResult, control.LTI, or a sequence of them
        A TuningResult draws its loop L = G·H·C; an LTI is drawn as
        given.  The closed loop is never drawn (its Nyquist plot says
        nothing about stability).
    labels : sequence of str, optional
        Legend labels, one per item of `systems`.
    zoom : float or None, optional
        Half-width of a second panel around the origin that shows the
        curve near the critical point −1 unscaled (default 2.5); None for
        the full plot only.
    unit_circle : bool, optional
        Draw the unit circle (|L| = 1, the gain crossover), default True.
    title : str, optional
        Figure title.
    **kwargs
        Passed to :func:`control.nyquist_plot` (e.g. ``omega_limits``,
        ``max_curve_magnitude``).

    Returns
    -------
    fig : matplotlib.figure.Figure
        Real and imaginary parts (dimensionless) with the critical point
        −1 (red +); solid: ω > 0, dashed: ω < 0; where |L| is large
        (at low frequency, from the integrator) python-control draws the
        curve scaled onto a circle (dash-dotted and dotted).

    Examples
    --------
    >>> tr = windctl.design.tuning.tune_loop("torque-speed", 8.0)
    >>> fig = windctl.report.plots.plot_nyquist(tr)
    >>> len(fig.axes), fig.axes[0].get_xlabel()
    (2, 'real part Re L(jω) (–)')
    """
    import control as ct

    items = _systems(systems, labels, closed_loop=False)
    half = None if zoom is None else check_positive("zoom", zoom)
    ncols = 1 if zoom is None else 2
    fig, axes = new_figure(1, ncols, figsize=(6 * ncols + 2, 5.5))
    for j, ax in enumerate(axes[0]):
        ct.nyquist_plot([s for s, _, _ in items], ax=ax,
                        label=[lab for _, lab, _ in items],
                        unit_circle=unit_circle, title=title or
                        "Nyquist plot", legend_loc=False, **kwargs)
        ax.set_xlabel("real part Re L(jω) (–)")
        ax.set_ylabel("imaginary part Im L(jω) (–)")
        if j == 1:
            ax.set_xlim(-half, half)
            ax.set_ylim(-half, half)
            ax.set_aspect("equal", adjustable="box")
            ax.set_title(f"near the critical point (|Re|, |Im| <= "
                         f"{half:g})", fontsize="medium")
        else:
            ax.set_aspect("equal", adjustable="datalim")
            ax.set_title("whole curve", fontsize="medium")
    last = axes[0, -1]
    named = [ln for ln in last.get_lines()
             if not ln.get_label().startswith("_")]
    outside_legend(last, handles=named)
    fig.suptitle(title or "Nyquist plot")
    return fig


def plot_step(systems, labels=None, t_final=None, unit="–", title=None):
    """Step responses of linearised closed loops
    (:func:`control.step_response`, :func:`control.time_response_plot`).

    Parameters
    ----------
    systems : TuningResult, control.LTI, or a sequence of them
        A TuningResult draws its closed loop y/r = L/(1 + L), with its
        overshoot and 2 % settling time in the legend; an LTI is drawn as
        given.
    labels : sequence of str, optional
        Legend labels, one per item of `systems`.
    t_final : float, optional
        Length of the responses (s); default the longest of
        python-control's choices for each system.
    unit : str, optional
        Unit of the response to a unit step, default ``"–"`` (y/r of a
        closed loop); give e.g. ``"rad/s per N·m"`` for a bare plant.
    title : str, optional
        Figure title.

    Returns
    -------
    fig : matplotlib.figure.Figure
        The responses over time (s), and the reference 1 for closed loops.

    Raises
    ------
    ValueError
        If a tuned closed loop is unstable (it has no step response to
        show).

    Examples
    --------
    >>> tr = windctl.design.tuning.tune_loop("torque-speed", 8.0)
    >>> fig = windctl.report.plots.plot_step(tr)
    >>> fig.axes[0].get_ylabel()
    'response to a unit step y/r (–)'
    """
    import control as ct

    items = []
    objs = _as_list(systems)
    if labels is not None:
        labels = _as_list(labels)
        if len(labels) != len(objs):
            raise ValueError(f"{len(labels)} labels for {len(objs)} "
                             "systems")
    closed = False
    for i, obj in enumerate(objs):
        name = None if labels is None else labels[i]
        if _is_tuning(obj):
            if not obj.stable:
                raise ValueError(f"the closed loop of {_describe(obj)} is "
                                 "unstable: no step response to show")
            T = ct.feedback(obj.loop_tf, 1).copy(name=f"T{i}")
            name = (name or _describe(obj)) + (
                f": overshoot {obj.overshoot:.0f} %, settling "
                f"{obj.settling_time:.3g} s")
            items.append((T, name))
            closed = True
        else:
            (s, lab, _), = _systems(obj, None if name is None else [name],
                                    closed_loop=False)
            items.append((s, lab))
    if t_final is None:
        t_final = max(float(ct.step_response(s).time[-1]) for s, _ in items)
    t = np.linspace(0.0, t_final, 2001)
    fig, axes = new_figure(figsize=(8, 4.5))
    ax = axes[0, 0]
    for k, (s, lab) in enumerate(items):
        # a sampled loop (TuningResult of the sampled analysis) steps on
        # its own sample grid
        resp = ct.step_response(s, np.arange(0.0, t_final + s.dt / 2, s.dt)
                                if s.isdtime(strict=True) else t)
        ct.time_response_plot(resp, f"C{k}{_STYLES[k % len(_STYLES)]}",
                              ax=axes, label=lab, title=title or
                              "Step response", legend_loc=False)
    if closed:
        ax.axhline(1.0, color="k", lw=0.8, alpha=0.6, label="reference r")
    ylabel = "y/r" if closed else "y/u"
    ax.set_ylabel(f"response to a unit step {ylabel} ({unit})")
    ax.set_xlabel("time t (s)")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize="small")
    fig.suptitle(title or "Step response")
    return fig


def save_figure(fig, path, dpi=150, **kwargs):
    """Save a figure as PNG or PDF, chosen by the file's extension.

    Parameters
    ----------
    fig : matplotlib.figure.Figure or control.ControlPlot
        The figure (anything with a ``figure`` attribute is unwrapped).
    path : str or os.PathLike
        File name ending in ``.png`` or ``.pdf`` (any case); its folder is
        created if needed.
    dpi : int, optional
        Resolution of a PNG (default 150).
    **kwargs
        Passed to :meth:`matplotlib.figure.Figure.savefig`.  A figure
        without a layout engine is saved with ``bbox_inches="tight"`` by
        default, so that nothing is clipped; one with a layout engine
        (``layout="constrained"``, as every windctl figure) already fits
        its canvas and is drawn once.

    Returns
    -------
    path : str
        The file written.

    Raises
    ------
    ValueError
        For another extension (the message lists the allowed ones).

    Examples
    --------
    >>> r = windctl.studies.scenarios.run_scenario("low-wind", "pi", duration=5)
    >>> windctl.report.plots.save_figure(windctl.report.plots.plot_result(r),
    ...                              "run.jpg")
    Traceback (most recent call last):
    ...
    ValueError: cannot save 'run.jpg': the extension must be .png or .pdf
    """
    path = os.fspath(path)
    ext = os.path.splitext(path)[1].lower()
    if ext not in FIGURE_FORMATS:
        raise ValueError(f"cannot save {path!r}: the extension must be "
                         + " or ".join(FIGURE_FORMATS))
    figure = getattr(fig, "figure", None) if not hasattr(fig, "savefig") \
        else fig
    if figure is None or not hasattr(figure, "savefig"):
        raise TypeError(f"fig must be a matplotlib Figure, got "
                        f"{type(fig).__name__}")
    folder = os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, exist_ok=True)
    if figure.get_layout_engine() is None:
        kwargs.setdefault("bbox_inches", "tight")
    figure.savefig(path, format=FIGURE_FORMATS[ext], dpi=dpi, **kwargs)
    return path
