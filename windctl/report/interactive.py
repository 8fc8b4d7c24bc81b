"""Live tuning of a scenario's controllers in Jupyter, with ipywidgets.

:class:`LiveTuner` shows one slider per gain of the scenario's controller
preset — K_P, |α| (its sign is the plant gain's, kept) and the window τ of
each iP; K_p and K_i of each PI — and, as a slider is released, re-runs
the scenario (on the fast engine by default), redraws the paper-style
figure (:func:`windctl.report.plots.plot_result`, the preset run dashed
beneath) and the table of metrics beside the preset's.  A *reset* button
brings the preset gains back.

The sliders update on release (``continuous_update=False``), so a drag
costs one run.  The figure is rendered to PNG in an
:class:`ipywidgets.Image`, so the tuner works with any matplotlib backend
and can be driven headless (set a slider's ``value``: the callbacks run
at once; :attr:`LiveTuner.metrics` and :attr:`LiveTuner.result` follow).

ipywidgets is an optional extra: ``pip install "windctl[interactive]"``.
"""

import html
import io
from dataclasses import replace
from .._checks import check_choice
from ..config import ENGINES, default
from ..control import IPParams, PIParams
from ..sim.result import METRIC_NAMES, METRIC_UNITS
from ..studies import scenarios
from ..studies.sweep import resolve_run
from .plots import PANELS, plot_result

__all__ = ["LiveTuner", "live_tuner", "TUNED_FIELDS"]

#: The fields that get a slider, by controller type.
TUNED_FIELDS = {IPParams: ("K_P", "alpha", "window"),
                PIParams: ("Kp", "Ki")}

_IPYWIDGETS_HINT = ('windctl.report.interactive needs ipywidgets, an optional '
                    'dependency: pip install "windctl[interactive]" (or '
                    'pip install ipywidgets)')


def _ipywidgets():
    try:
        import ipywidgets
    except ImportError as err:
        raise ImportError(_IPYWIDGETS_HINT) from err
    return ipywidgets


def _slider(w, path, field, value):
    """A slider around the preset value of one gain."""
    common = dict(description=path, continuous_update=False,
                  style={"description_width": "8em"},
                  layout=w.Layout(width="32em"))
    if field == "alpha":        # magnitude on a log scale, sign kept
        mag = abs(value)
        from math import log10
        e = log10(mag)
        return w.FloatLogSlider(value=mag, base=10, min=e - 2, max=e + 2,
                                step=0.05, readout_format=".3g",
                                **{**common, "description": f"|{path}|"})
    if field == "window":
        return w.FloatSlider(value=value, min=0.5, max=max(60.0, 3 * value),
                             step=0.5, readout_format=".3g", **common)
    if field == "K_P":
        hi = max(4 * value, 1.0)
        return w.FloatSlider(value=value, min=0.0, max=hi, step=hi / 200,
                             readout_format=".3g", **common)
    lim = 4 * abs(value) or 1.0       # PI gains: either sign
    return w.FloatSlider(value=value, min=-lim, max=lim, step=lim / 200,
                         readout_format=".3g", **common)


class LiveTuner:
    """Sliders for a scenario's controller gains, a live figure and metrics.

    Parameters
    ----------
    scenario : str
        One of :data:`windctl.studies.scenarios.SCENARIOS` (default
        ``"high-wind"``).
    controller : str
        The preset the sliders start from (``"ip"``, ``"pi"``,
        ``"pi-zn"``).
    options : ScenarioOptions, optional
        As a sweep's (:func:`windctl.studies.sweep.resolve_run`): without
        ``actuators``, the runs have realisable actuators
        (``windctl.config.defaults["study.actuators"]``).
    engine : str, optional
        Engine of the runs; default None:
        ``windctl.config.defaults["study.engine"]`` (the fast engine).
    compare : bool
        Draw the preset run beneath the tuned one (default True).
    **overrides
        Fields of the options, e.g. ``duration=300``.

    Attributes
    ----------
    sliders : dict
        Parameter path (``"pitch.K_P"``, ``"torque.alpha"``, ...) →
        slider.  The ``alpha`` sliders hold |α|.
    widget : ipywidgets.VBox
        The whole tuner (it is what a notebook displays).
    result : ScenarioResult
        The last run; :attr:`preset_result` is the preset's.
    metrics : dict
        Its metrics (:attr:`windctl.sim.result.ScenarioResult.metrics`).
    error : str or None
        The message of the last run if it failed (its figure and metrics
        are then those of the run before).
    figure : matplotlib.figure.Figure
        The figure behind the image.

    Raises
    ------
    ImportError
        If ipywidgets is not installed.
    ValueError
        For an unknown scenario, controller or option, or a preset whose
        loops are blocks rather than parameters.

    Examples
    --------
    >>> t = windctl.report.interactive.LiveTuner("high-wind", "ip", duration=10)
    >>> sorted(t.sliders)
    ['pitch.K_P', 'pitch.alpha', 'pitch.window', 'torque.K_P', \
'torque.alpha', 'torque.window']
    >>> t.sliders["pitch.K_P"].value = 2.0      # re-runs the scenario
    >>> t.params()["pitch.K_P"], t.result.controllers["pitch"].K_P
    (2.0, 2.0)
    """

    def __init__(self, scenario="high-wind", controller="ip", options=None,
                 engine=None, compare=True, **overrides):
        w = _ipywidgets()
        engine = check_choice("engine", default("study.engine", engine),
                              ENGINES)
        o = scenarios.ScenarioOptions() if options is None else options
        self.options = replace(o, **overrides) if overrides else o
        self.scenario, self.controller, self.engine = (scenario, controller,
                                                       engine)
        preset = scenarios.controller_params(scenario, controller,
                                             self.options)
        self.preset = {}
        self._signs = {}
        self.sliders = {}
        for loop, p in preset.items():
            tuned = TUNED_FIELDS.get(type(p))
            if tuned is None:
                raise ValueError(f"the {loop} controller of {controller!r} "
                                 f"is a {type(p).__name__}, not iP or PI "
                                 "parameters: nothing to tune")
            for name in tuned:
                path, value = f"{loop}.{name}", getattr(p, name)
                self.preset[path] = value
                if name == "alpha":
                    self._signs[path] = 1.0 if value > 0 else -1.0
                s = _slider(w, path, name, value)
                s.observe(self._on_change, names="value")
                self.sliders[path] = s
        self.reset_button = w.Button(description="reset to preset",
                                     tooltip="the preset's gains")
        self.reset_button.on_click(self.reset)
        self.status = w.HTML()
        self.table = w.HTML()
        self.image = w.Image(format="png",
                             layout=w.Layout(width="100%", max_width="60em"))
        self.figure = self._new_figure()
        self.compare = compare
        self._busy = False
        self.error = None
        self.preset_result = self._run(self.preset)
        self.result = self.preset_result
        self._draw()
        controls = w.VBox(list(self.sliders.values())
                          + [self.reset_button, self.status])
        self.widget = w.VBox([w.HBox([controls, self.table]), self.image])

    # --- running ------------------------------------------------------

    def params(self):
        """The gains the sliders set: path → value (α signed)."""
        return {path: self._signs.get(path, 1.0) * s.value
                for path, s in self.sliders.items()}

    def _run(self, params):
        s, c, o, ctrl = resolve_run(self.scenario, self.controller, params,
                                    self.options)
        return scenarios.run_scenario(s, c, options=o, controllers=ctrl,
                                      engine=self.engine)

    @property
    def metrics(self):
        return self.result.metrics

    def update(self):
        """Run the scenario with the sliders' gains and redraw."""
        try:
            self.result = self._run(self.params())
            self.error = None
        except ValueError as err:       # ModelDomainError included
            self.error = f"{type(err).__name__}: {err}"
        self._draw()

    def _on_change(self, change):
        if not self._busy:
            self.update()

    def reset(self, _button=None):
        """Back to the preset's gains (one run)."""
        self._busy = True
        try:
            for path, s in self.sliders.items():
                s.value = abs(self.preset[path]) if path in self._signs \
                    else self.preset[path]
        finally:
            self._busy = False
        self.update()

    # --- drawing ------------------------------------------------------

    def _new_figure(self):
        from matplotlib.figure import Figure
        fig = Figure(figsize=(10, 9), layout="constrained")
        fig.subplots(len(PANELS), 1, sharex=True)
        return fig

    def _draw(self):
        if self.error is None:
            for ax in self.figure.axes:
                ax.clear()
            compare = self.preset_result if self.compare and \
                self.result is not self.preset_result else None
            plot_result(self.result, fig=self.figure, label="tuned",
                        compare=compare, compare_label=None if compare is
                        None else "preset")
            buf = io.BytesIO()
            self.figure.savefig(buf, format="png", dpi=80)
            self.image.value = buf.getvalue()
            self.status.value = (f"<span>{self.scenario}, "
                                 f"{self.options.duration:g} s on the "
                                 f"{self.engine} engine</span>")
        else:
            self.status.value = ("<span style='color:#b00'>run failed: "
                                 f"{html.escape(self.error)}</span>")
        self.table.value = self._table_html()

    def _table_html(self):
        m, p = self.result.metrics, self.preset_result.metrics
        rows = "".join(
            f"<tr><td>{html.escape(METRIC_NAMES[k])}</td>"
            f"<td>{html.escape(u)}</td><td>{m[k]:.4g}</td>"
            f"<td>{p[k]:.4g}</td></tr>"
            for k, u in METRIC_UNITS.items() if k in m)
        return ("<table><tr><th>metric</th><th>unit</th><th>tuned</th>"
                f"<th>preset</th></tr>{rows}</table>")

    def _ipython_display_(self):
        from IPython.display import display
        display(self.widget)


def live_tuner(scenario="high-wind", controller="ip", **kwargs):
    """A :class:`LiveTuner` (display it, or its ``widget``, in a notebook).
    """
    return LiveTuner(scenario, controller, **kwargs)
