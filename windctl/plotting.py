"""Figures in the paper's layout (Figs. 5–12), with units and legends.

matplotlib is imported when a function is called, so that importing
windctl stays light; the functions work with any backend (Agg included).
"""

import numpy as np

__all__ = ["plot_result", "PANELS"]

#: Panels of the paper-style figure: (key, y label).
PANELS = (("v", "wind V (m/s)"),
          ("omega", "rotor speed ω (rad/s)"),
          ("power", "power (kW)"),
          ("beta", "pitch β (deg)"),
          ("Tg", "torque T_g (kN·m)"))


def plot_result(result, fig=None, label=None, compare=None):
    """Paper-style figure of a run: wind; ω and ω*; P_e (or P_t); β; T_g.

    Parameters
    ----------
    result : windctl.scenarios.ScenarioResult
        The run to draw.
    fig : matplotlib.figure.Figure, optional
        Figure to draw in (default a new 5-panel figure).
    label : str, optional
        Legend label of the run (default its controller key).
    compare : ScenarioResult, optional
        A second run overlaid (e.g. PI over iP), dashed.

    Returns
    -------
    fig : matplotlib.figure.Figure
        Five stacked axes sharing the time axis (s).

    Examples
    --------
    >>> r = windctl.scenarios.run_scenario("low-wind", "pi", duration=5)
    >>> fig = windctl.plotting.plot_result(r)
    >>> len(fig.axes)
    5
    """
    import matplotlib.pyplot as plt

    if fig is None:
        fig, _ = plt.subplots(len(PANELS), 1, sharex=True, figsize=(8, 10),
                              layout="constrained")
    axes = fig.axes
    runs = [(result, "-", label or result.controller)]
    if compare is not None:
        runs.append((compare, "--", compare.controller))
    for k, (res, style, name) in enumerate(runs):
        t = res.signal("time")
        lw = 0.9 if k == 0 else 0.8
        if k == 0:
            axes[0].plot(t, res.signal("v"), "C0", lw=lw, label="V")
            axes[1].plot(t, res.omega_ref, "k", lw=0.8, alpha=0.6,
                         label="ω* (reference)")
        axes[1].plot(t, res.signal("omega"), f"C{k + 1}{style}", lw=lw,
                     label=f"ω ({name})")
        if res.scenario == "low-wind":
            axes[2].plot(t, res.signal("Pt") / 1e3, f"C{k + 1}{style}",
                         lw=lw, label=f"P_t ({name})")
        else:
            axes[2].plot(t, res.signal("Pe") / 1e3, f"C{k + 1}{style}",
                         lw=lw, label=f"P_e ({name})")
            if k == 0:
                axes[2].axhline(res.options.turbine.power_rated / 1e3,
                                color="k", lw=0.8, alpha=0.6,
                                label="P_rated")
        axes[3].plot(t, res.signal("beta"), f"C{k + 1}{style}", lw=lw,
                     label=f"β ({name})")
        axes[4].plot(t, res.signal("Tg") / 1e3, f"C{k + 1}{style}", lw=lw,
                     label=f"T_g applied ({name})")
    axes[4].axhline(result.options.turbine.torque_max / 1e3, color="k",
                    ls=":", lw=0.8, label="max T_g")
    for ax, (_, ylabel) in zip(axes, PANELS):
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right", fontsize="small", ncols=3)
    axes[-1].set_xlabel("time t (s)")
    title = f"{result.scenario}: {label or result.controller}"
    if compare is not None:
        title += f" vs {compare.controller}"
    fig.suptitle(title)
    return fig
